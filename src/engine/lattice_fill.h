/* lattice_fill.h - what the block's hierarchical fill (adaptive.c) shares with its
 * piecewise-affine fill (piece_fill.c); internal to src/engine. */
#ifndef VW_LATTICE_FILL_H
#define VW_LATTICE_FILL_H

#include "core/box3.h"
#include "engine/adaptive.h"

/* The piecewise fill takes cubes that cross at most this many pieces. */
enum { VW_PIECES_MAX = 512 };
/* Room for the pieces' row lists (vw_lattice.row_items): pieces times the rows each
 * reaches, summed over a cube; a cube that needs more searches every piece. */
enum { VW_ROW_ITEMS = 1 << 16 };

typedef struct vw_fill_ctx {
    vw_lattice *l;
    const vw_mapping *m;
    const int32_t *origin;
    const vw_adaptive_opts *o;
} vw_fill_ctx;

/* An exact evaluation at lattice point (i, j, k) (none if it has one already). */
void vw_fill_exact(vw_fill_ctx *c, int i, int j, int k);
/* 1 if the box of mapped positions, padded by `extra`, the tolerance and the sampler's
 * reach, misses every input grid's active region. */
int vw_fill_misses_input(const vw_fill_ctx *c, const vw_box3 *box, double extra);
/* Marks the cube's voxels culled (background). */
void vw_fill_mark_culled(vw_fill_ctx *c, int i, int j, int k, int s);
/* Marks the leaf at (i, j, k) uniform (vw_lattice.uniform) if the owner's uniform_fn says
 * the input shows one value over the box of its 512 filled positions; see adaptive.c for
 * corners_bound and holds (0 and NULL: the box of its corners first, then of all). */
void vw_fill_mark_uniform(vw_fill_ctx *c, int i, int j, int k, int corners_bound,
                          const vw_box3 *holds);
/* The piecewise-affine fill of a cube the refinement would split (piece_fill.c): 1 if it
 * filled (or culled) the cube, 0 if the mapping cannot describe it so. */
int vw_fill_pieces(vw_fill_ctx *c, int i, int j, int k, int s);

#endif
