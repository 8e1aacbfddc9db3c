/* sampler.h - the three samplers of the contract, with OpenVDB 10's tools::PointSampler,
 * BoxSampler and QuadraticSampler (tools/Interpolation.h) for the values:
 *   point:     the voxel at round(x) (half away from zero)
 *   linear:    trilinear over floor(x) .. floor(x)+1
 *   quadratic: per axis a parabola through floor(x)-1 .. floor(x)+1 evaluated at the
 *              fractional part (OpenVDB's form)
 * Values come from the tree as it stands (tile values and background included).
 * Each returns 1 if a stencil voxel that carries a non-zero weight is active (tiles count),
 * 0 otherwise: at an integer coordinate only the layer floor(x) weighs, so a one-voxel shift
 * keeps the input's active voxel count (contract, "Sampling and the output grid").
 * A stencil whose interpolation is not finite (it holds +-inf: a level set's "far" voxels)
 * gives the nearest voxel's value instead of NaN. */
#ifndef VW_SAMPLER_H
#define VW_SAMPLER_H

#include "core/nano_reader.h"

#include <stdint.h>

typedef enum vw_sampler_kind {
    VW_SAMPLER_POINT = 0,
    VW_SAMPLER_LINEAR = 1,
    VW_SAMPLER_QUADRATIC = 2
} vw_sampler_kind;

enum {
    /* quadratic: clamp each component to the range of the stencil voxels that weigh (fog
     * densities and temperatures stay within their neighbours', never negative) */
    VW_SAMPLE_CLAMP = 1
};

/* Voxels the stencil reaches beyond floor(x) (for bounding the output domain). */
int vw_sampler_radius(vw_sampler_kind kind);
/* x in input index space; out gets r->grid->components floats. */
int vw_sample(vw_nano_reader *r, vw_sampler_kind kind, const double x[3], float *out);
/* The same with VW_SAMPLE_* flags. */
int vw_sample_flags(vw_nano_reader *r, vw_sampler_kind kind, int flags, const double x[3],
                    float *out);
/* The linear sampler on a scalar grid at the 512 voxels of an output leaf, voxel
 * n = (x<<6)|(y<<3)|z at position p[x * sx + y * sy + z], for the n whose bit n of
 * want[n >> 6] is set: out[n] and bit n of on[n >> 6] are what vw_sample(r,
 * VW_SAMPLER_LINEAR, position, &out[n]) gives and returns. The other voxels get the
 * background, inactive. (The voxel loop's common case: when the positions' stencils fit a
 * small box, the input over it is read into a dense copy first, one lookup per leaf.) Where
 * that box holds no active voxel, every voxel comes out inactive and every value is the
 * background, unsampled: the voxel loop drops a leaf with no active voxel, whatever its
 * values, and a level set's band lies in a few of the leaves its box touches. */
void vw_sample_linear_leaf(vw_nano_reader *r, const double (*p)[3], int sx, int sy,
                           const uint64_t want[8], float out[512], uint64_t on[8]);
/* 1 if the linear sampler gives one value and active state at every position in the box
 * [lo, hi] (input index space), in *value and *active: the box's stencils read tiles of
 * one value alone, as vw_sample_linear_leaf's shortcut for a leaf whose positions lie in
 * the box (so a leaf known to map into the box needs no positions). 0 if not, or if the
 * box is not a finite one of at most 128^3 voxels. */
int vw_sample_linear_uniform(vw_nano_reader *r, const double lo[3], const double hi[3],
                             float *value, int *active);
/* 1 if the linear sampler's stencil at every position in the box [lo, hi] weighs no
 * active voxel (every position comes out inactive), as vw_sample_linear_leaf's shortcut
 * for a leaf whose positions lie in the box. 0 if one may, or if the box is not a finite
 * one of at most 128^3 voxels. */
int vw_sample_linear_inactive(vw_nano_reader *r, const double lo[3], const double hi[3]);
/* 1 if every position in the box comes out of the linear sampler as one value and state,
 * as vw_sample_linear_leaf gives a leaf whose positions lie there: the tiles' one value
 * (vw_sample_linear_uniform), or the background, inactive, where no stencil weighs an
 * active voxel (vw_sample_linear_inactive). */
int vw_sample_linear_one_value(vw_nano_reader *r, const double lo[3], const double hi[3],
                               float *value, int *active);
/* A staggered (MAC) vec3 grid, as OpenVDB's StaggeredBoxSampler reads one: component c of
 * voxel i sits on the face at i - 1/2 e_c, so the vector at index point x takes component
 * c from a sample at x + 1/2 e_c. */
int vw_sample_staggered(vw_nano_reader *r, vw_sampler_kind kind, const double x[3], float out[3]);
/* Parses "point" | "linear" | "quadratic"; returns -1 if unknown. */
int vw_sampler_parse(const char *name);

#endif
