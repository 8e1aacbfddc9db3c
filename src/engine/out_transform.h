/* out_transform.h - the output grid's transform when it is the user's choice (--voxel-size,
 * --like; OpenVDB's resamplers likewise take the target transform from the caller).
 *
 *   vw_out_transform_spec spec = {.voxel_size = 0.05};
 *   opts.out_transform = vw_out_transform_apply;
 *   opts.out_transform_user = &spec;
 */
#ifndef VW_OUT_TRANSFORM_H
#define VW_OUT_TRANSFORM_H

#include "vw_volume.h"

typedef struct vw_out_transform_spec {
    double voxel_size; /* > 0: the input grid's transform with voxels of this size */
    int has_like;      /* 1: every output grid takes `like` (then voxel_size is ignored) */
    double like[3][4]; /* index -> world */
} vw_out_transform_spec;

/* The voxel size of an index-to-world matrix: the cube root of |det|, the edge of a cube of
 * the voxel's volume (the edge itself for cubic voxels). */
double vw_transform_voxel_size(const double m[3][4]);
/* m with its linear part scaled about the world origin so that its voxel size is `voxel`
 * (index 0 stays where it is; rotations and axis ratios are kept). */
void vw_transform_with_voxel_size(const double m[3][4], double voxel, double out[3][4]);
/* The callback of vw_warp_opts.out_transform for a vw_out_transform_spec: 1 with out set
 * when the spec changes grid `grid` of `in`, 0 when the input's transform stays. */
int vw_out_transform_apply(void *spec, const vw_file *in, int grid, double out[3][4]);
/* Reads the transform of the first float or vec3 grid (else the first grid) of `path`:
 * --like REF.vdb. Errors name the file (code 2: no grid, a frustum transform). */
int vw_out_transform_read_like(const char *path, double out[3][4], char *err, size_t errlen);

#endif
