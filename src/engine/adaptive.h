/* adaptive.h - hierarchical approximation of the mapping over one output block
 * (Milliron et al. 2002 §8.5; Lerios et al. 1995 §6).
 *
 * The block is a cube of N = 2^k voxels whose lattice has (N+1)^3 points (the last layer
 * is the next block's first, so every voxel has forward neighbours for the Jacobian).
 * Starting from the whole cube: evaluate D exactly at its 8 corners and at the 19
 * points of the next finer level (edge midpoints, face centres, centre); if trilinear
 * interpolation of the corners matches all 19 within the tolerance, and the cube is not
 * too close to a sharp weighting field (see VW_FOCUS_RATIO), the cube's voxels are
 * interpolated from its 27 exact points (see VW_CHECK_FRACTION in adaptive.c);
 * otherwise it splits into 8 and each half-size cube repeats, down to single voxels,
 * which are exact. A cube whose mapped bounds (corners' bbox, widened by the tolerance
 * and the sampler's reach) miss every input grid's active region is culled. Before its
 * check, a cube whose image the mapping can bound (vw_mapping_range_box) in a region where
 * every grid reads one value is interpolated from its corners alone: its values are exact
 * whatever its positions' error (vw_lattice.by_value). */
#ifndef VW_ADAPTIVE_H
#define VW_ADAPTIVE_H

#include "engine/mapping.h"
#include "engine/occupancy.h"

#include <stdint.h>

enum { VW_BLOCK_LOG2 = 5, VW_BLOCK = 1 << VW_BLOCK_LOG2, VW_LATTICE = VW_BLOCK + 1 };
enum {
    VW_LEAVES_PER_AXIS = VW_BLOCK / 8,
    VW_LEAVES = VW_LEAVES_PER_AXIS * VW_LEAVES_PER_AXIS * VW_LEAVES_PER_AXIS
};

typedef struct vw_lattice {
    double (*pos)[3];    /* VW_LATTICE^3 input index positions, x-major */
    uint8_t *state;      /* 0 unknown, 1 interpolated, 2 exact */
    uint8_t *culled;     /* VW_BLOCK^3 voxels: 1 if culled */
    uint8_t *by_value;   /* VW_BLOCK^3 voxels: 1 if filled where only the values were
                          * proved, not the positions (adaptive.c, vw__fill_by_value) */
    uint8_t *folded;     /* per lattice point: 1 if a forward warp folds there */
    vw_stack_eval *eval; /* the thread's inversion state and counters */
    /* the piecewise fill's scratch (piece_fill.c, lattice_fill.h) */
    vw_affine_piece *pieces;   /* room for VW_PIECES_MAX */
    uint8_t *no_piece;         /* per lattice point: in no piece / in the pieces' outside */
    int *row_start, *row_fill; /* VW_LATTICE^2 + 1: the rows' piece lists, */
    int *row_items;            /* VW_ROW_ITEMS of them, */
    int *all_pieces;           /* and 0 .. VW_PIECES_MAX - 1 for a cube without them */
    uint64_t evaluations;
    uint64_t culled_voxels;
    uint64_t by_value_voxels;  /* counter: voxels of the cubes vw__fill_by_value filled */
    uint64_t by_value_cleared; /* by_value_voxels when `by_value` was last all zero */
    /* Leaves (8³ voxels, leaf (a, b, c) of the block at (a * 4 + b) * 4 + c) that the fill
     * proved to show one value: every voxel of the leaf has a preimage, in
     * uniform_box[leaf] (input index space), and uniform_fn said the input is uniform over
     * that box. The piecewise fill then sets none of the leaf's lattice points (except
     * those it shares with other leaves); the other fills have set them already.
     * uniform_fn is the owner's (NULL: never; the voxel loop sets it only where a leaf's
     * values follow from that box alone); it may keep what it read for `leaf` (>= 0): the
     * last call for a leaf that is marked is the one that marked it. With leaf -1 it
     * keeps nothing: the fill asks about a cube's image (vw__fill_by_value). */
    int (*uniform_fn)(void *user, int leaf, const double lo[3], const double hi[3]);
    /* 1 (vw_lattice_alloc's default): a voxel may read its forward neighbours' points too
     * (vw_lattice_jacobian); 0: its own point alone, so the piecewise fill sets no more */
    int forward_neighbours;
    void *uniform_user;
    uint8_t uniform[VW_LEAVES];
    double uniform_box[VW_LEAVES][2][3];
    uint64_t uniform_leaves; /* counter */
} vw_lattice;

typedef struct vw_adaptive_opts {
    double tolerance; /* max error of the approximated position, output voxels */
    int exact;        /* evaluate every lattice point */
    int margin;       /* stencil reach of the sampler, voxels */
    const vw_occupancy *const *occupancy; /* input grids' active regions (NULL: no culling) */
    int occupancy_count;
} vw_adaptive_opts;

int vw_lattice_alloc(vw_lattice *l);
void vw_lattice_free(vw_lattice *l);
/* Fills l->pos for the block whose voxel (0,0,0) is `origin`; returns 1 if the whole
 * block is culled (nothing in it can be active). */
int vw_lattice_fill(vw_lattice *l, const vw_mapping *m, const int32_t origin[3],
                    const vw_adaptive_opts *opts);

static inline int vw_lattice_index(int i, int j, int k) {
    return (i * VW_LATTICE + j) * VW_LATTICE + k;
}

/* The number of the block's leaf that holds voxel (i, j, k) of the block. */
static inline int vw_lattice_leaf(int i, int j, int k) {
    return ((i >> 3) * VW_LEAVES_PER_AXIS + (j >> 3)) * VW_LEAVES_PER_AXIS + (k >> 3);
}

#endif
