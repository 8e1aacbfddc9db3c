/* mapping.h - the deforming function in index space: output voxel index y -> input index x.
 * x = W2I ∘ D_0 ∘ ... ∘ D_{n-1} ∘ I2W (y): a stack of warps inverse-mapped in reverse
 * order (contract), between the grids' own transforms. */
#ifndef VW_MAPPING_H
#define VW_MAPPING_H

#include "scene/scene.h"

typedef struct vw_mapping {
    const vw_stack *stack;
    vw_affine out_index_to_world;
    vw_affine world_to_in_index;
    int affine;          /* the whole mapping is one affine map: */
    vw_affine composite; /* output index -> input index */
    /* Where the weighting fields are sharp, in output index space (see framework.h). */
    int focus_count;
    struct vw_focus *focus;
    double voxels_per_world; /* a lower bound, for focus distances */
} vw_mapping;

/* A sharp weighting field as the sampler sees it (src/engine/adaptive.c). */
typedef struct vw_focus {
    double lo[3], hi[3]; /* output-index bbox of the geometry */
    double scale;        /* smoothing length a, voxels */
    /* The term whose focus_distance_fn measures the exact distance; set for the fields of
     * the warp applied first to output points (the last in the stack), whose world space
     * is the output's. NULL for the others: the bbox distance is used. */
    const vw_term *term;
} vw_focus;

/* Distance (voxels) from output index point y to where focus f's field is not smooth
 * (f->term must be set); never more than the true distance. */
double vw_focus_distance(const vw_mapping *m, const vw_focus *f, const double y[3]);
/* Distance (voxels) from y to f's bbox: a lower bound of vw_focus_distance. */
double vw_focus_box_distance(const vw_focus *f, const double y[3]);

int vw_mapping_init(vw_mapping *m, const vw_stack *stack, const vw_affine *index_to_world,
                    const vw_affine *world_to_index);
void vw_mapping_free(vw_mapping *m);
/* One exact evaluation of the deforming function. */
void vw_mapping_eval(const vw_mapping *m, const double y[3], double x[3]);

#endif
