/* stack.h - the constructed fields of every warp of a scene, and their composition.
 * warps[0] is applied first (forward); inverse-mapping runs the stack in reverse order:
 * x = D_0(D_1(...D_{n−1}(y))). A level whose fields define F (forward) is inverted there
 * by Newton (core/inverse.h); "invert": true swaps a level's role (§7.4). A level in
 * "bbox" space evaluates its fields in units of the volume's bounding box:
 * world = S(u), S(u) = c + L (u − ½), so its map in world space is S ∘ map ∘ S⁻¹. */
#ifndef VW_STACK_H
#define VW_STACK_H

#include "core/framework.h"
#include "core/inverse.h"

#include <stdint.h>

enum { VW_STACK_MAX = 256 };

typedef struct vw_stack_level {
    vw_fieldset fields;
    void (*destroy)(vw_fieldset *fields); /* the class's destroy_fields (may be NULL) */
    int inverted;                         /* "invert": true */
    int local;                            /* fields in bbox units: */
    vw_affine to_local, to_world;         /* S⁻¹ and S */
    double local_scale;                   /* L: world length per bbox unit */
} vw_stack_level;

typedef struct vw_stack {
    vw_stack_level *levels;
    int count;
    vw_solve_opts solve; /* world units; set by vw_stack_set_resolution */
} vw_stack;

/* Per-thread state of evaluations: the previous solution of each solved level (the seed of
 * the next, a lattice neighbour), and the counters --stats reports. The seeds are cleared
 * at the start of every block (vw_stack_eval_new_block): a solution carried over from
 * another block, which depends on which thread ran what before, may lead Newton to another
 * preimage of a map that is not one-to-one (a bend winding round), and the output must not
 * depend on the number of threads. */
typedef struct vw_stack_eval {
    double last[VW_STACK_MAX][3];
    uint8_t have_last[VW_STACK_MAX];
    uint64_t solves, unresolved, folded;
    double max_residual; /* world */
    int folded_now;      /* the last evaluation found a fold */
} vw_stack_eval;

static inline void vw_stack_eval_new_block(vw_stack_eval *e) {
    for (int i = 0; i < VW_STACK_MAX; ++i)
        e->have_last[i] = 0;
}

/* 1 if inverse-mapping this level solves F(x) = y. */
int vw_stack_level_solves(const vw_stack_level *l);
/* 1 if the level is a warp defined forward: solved, or inverted exactly by its own set
 * (which then says where it folds, folds_at). --stats reports inversions for these. */
int vw_stack_level_defined_forward(const vw_stack_level *l);
/* Sets the inversion's tolerance and finite-difference step from the output voxel size. */
void vw_stack_set_resolution(vw_stack *s, double voxel_size);
void vw_stack_eval_init(vw_stack_eval *e);
/* x = D_0(...D_{n−1}(y)). `hint` (may be NULL) guesses x: the seed of level 0's solve.
 * Returns 0, or -1 if a level had no solution (x is then NaN). e may be NULL. */
int vw_stack_evaluate_ex(const vw_stack *s, const double y[3], const double *hint, double x[3],
                         vw_stack_eval *e);
void vw_stack_evaluate(const vw_stack *s, const double y[3], double x[3]);
/* One level's inverse-mapping step, world to world (what vw_stack_evaluate_ex composes). */
int vw_stack_level_apply(const vw_stack *s, int level, const double p[3], const double *hint,
                         double out[3], vw_stack_eval *e);
/* 1 and the composite (output world -> input world) if every level is affine. */
int vw_stack_as_affine(const vw_stack *s, vw_affine *out);
/* The level's near_sharp for a world ball. */
int vw_stack_level_near_sharp(const vw_stack *s, int level, const double centre[3], double radius);
/* 1 and the level's inverse-mapping step as one affine map (world to world) if it is
 * exactly affine over the world box [lo, hi]: an affine level, or one whose set says so
 * (vw_fieldset_affine_over; never a level that is solved). 0 otherwise. */
int vw_stack_level_affine_over(const vw_stack *s, int level, const double lo[3], const double hi[3],
                               vw_affine *A);
/* 1 and a world box holding the level's inverse-mapping step of every point of the world
 * box [lo, hi] (vw_fieldset_range_box; never a level that is solved). 0 otherwise. */
int vw_stack_level_range_box(const vw_stack *s, int level, const double lo[3], const double hi[3],
                             double out_lo[3], double out_hi[3]);
/* The level's pieces over the world box [lo, hi] (vw_fieldset_affine_pieces, in world
 * space): their count, or -1 (no such set, too many, or a level that is solved). */
int vw_stack_level_affine_pieces(const vw_stack *s, int level, const double lo[3],
                                 const double hi[3], int max, vw_affine_piece *pieces,
                                 vw_pieces_outside *outside);
/* A world box holding the forward image (input -> output) of [lo, hi] under the level. */
void vw_stack_level_image(const vw_stack *s, int level, const double lo[3], const double hi[3],
                          double out_lo[3], double out_hi[3]);
/* Frees every level's fields (through its destroy) and the core's indices. */
void vw_stack_free(vw_stack *s);

#endif
