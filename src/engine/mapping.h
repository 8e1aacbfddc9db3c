/* mapping.h - the deforming function in index space: output voxel index y -> input index x.
 * x = W2I ∘ D_0 ∘ ... ∘ D_{n-1} ∘ I2W (y): a stack of warps inverse-mapped in reverse
 * order (contract), between the grids' own transforms. The sampler asks the mapping only
 * for evaluations and for "could this cube be sharp?" (vw_mapping_near_sharp); it never
 * looks at the warps' terms. */
#ifndef VW_MAPPING_H
#define VW_MAPPING_H

#include "core/stack.h"

typedef struct vw_mapping {
    const vw_stack *stack;
    vw_affine out_index_to_world;
    vw_affine world_to_in_index;
    vw_affine in_index_to_world;
    int affine;             /* the whole mapping is one affine map: */
    vw_affine composite;    /* output index -> input index */
    int solves;             /* some level is inverted by Newton (a warp defined forward) */
    double world_per_voxel; /* an upper bound of the output's voxel stretch (world) */
    int piecewise_affine;   /* some level's set has affine_over (vw_mapping_affine_over) */
    int has_pieces;         /* some level's set has affine_pieces (vw_mapping_affine_pieces) */
    int bounds_range;       /* every level can bound its map over a box (vw_mapping_range_box) */
} vw_mapping;

int vw_mapping_init(vw_mapping *m, const vw_stack *stack, const vw_affine *index_to_world,
                    const vw_affine *world_to_index);
void vw_mapping_free(vw_mapping *m);
/* One exact evaluation of the deforming function (x NaN where a forward warp has no
 * preimage). */
void vw_mapping_eval(const vw_mapping *m, const double y[3], double x[3]);
/* The same, seeded with a guess of x (input index; may be NULL), counting the inversion's
 * work in e (may be NULL). Returns 0, or -1 where there is no preimage. */
int vw_mapping_eval_ex(const vw_mapping *m, const double y[3], const double *hint, double x[3],
                       vw_stack_eval *e);
/* 1 if the mapping may have a kink, or vary too fast for trilinear interpolation, in the
 * ball (centre, radius) of output index space: each warp's near_sharp, asked in its own
 * space (the outermost exactly; inner ones at the centre mapped through the outer ones). */
int vw_mapping_near_sharp(const vw_mapping *m, const double centre[3], double radius);
/* 1 and A (output index -> input index) if the mapping is exactly affine over the box
 * [lo, hi] of output index space: every level is, over the bbox of the image of the box
 * under the levels before it (vw_stack_level_affine_over). 0 when it is not or no level
 * can tell (always 0 unless m->piecewise_affine). */
int vw_mapping_affine_over(const vw_mapping *m, const double lo[3], const double hi[3],
                           vw_affine *A);
/* 1 and a box [out_lo, out_hi] of input index space holding the mapping of every point of
 * the box [lo, hi] of output index space: each level's vw_stack_level_range_box over the
 * box the levels before it give. 0 when a level cannot bound its map so. */
int vw_mapping_range_box(const vw_mapping *m, const double lo[3], const double hi[3],
                         double out_lo[3], double out_hi[3]);

/* The pieces of the mapping over the box [lo, hi] of output index space (maps: output index
 * -> input index; planes: of output index points), at most `max`: one level's
 * vw_stack_level_affine_pieces over the bbox of the box's image under the levels before it,
 * every other level exactly affine there (vw_stack_level_affine_over; the levels after it
 * over the bbox of every piece's image of that box). Returns the count, or -1 when the
 * mapping cannot be described so (always -1 unless m->has_pieces; -1 too when no level is
 * piecewise over the box: vw_mapping_affine_over says yes then). */
int vw_mapping_affine_pieces(const vw_mapping *m, const double lo[3], const double hi[3], int max,
                             vw_affine_piece *pieces, vw_pieces_outside *outside);

#endif
