/* framework.h - the framework of Milliron, Jensen, Barzel and Finkelstein (ACM TOG 2002):
 * construction functions turn a warp's controls into transformations T_i, strength fields
 * s_i and weighting fields w_i; one evaluator computes the deforming function
 *
 *     D(y) = Σ_i ŵ_i(y) · (s_i(y) · T_i(y))(y),   ŵ_i = w_i / Σ_j w_j      (Eq. 3, Eq. 4)
 *
 * With the displacement method this is y + Σ_i ŵ_i s_i (T_i(y) − y). A total weight of
 * zero means the identity. voxwarp inverse-maps (§8.3): y is a point of the output and
 * D(y) the point of the input it comes from, so the T_i of a warp defined the usual way
 * map output to input. A warp may instead be *defined forward* (FFD, Barr, cages): its
 * fields compute F, input to output, and the engine inverts F per evaluation
 * (src/core/inverse.c).
 *
 * A construction function is a versioned table (in the manner of SQLite's sqlite3_vfs):
 *
 *     static const vw_warp_class my_class = {
 *         .version = VW_WARP_CLASS_VERSION, .name = "mywarp",
 *         .parse = ..., .construct = ..., .destroy_fields = ..., .destroy_params = ...};
 *
 * registered by name in the table of src/warps/registry.c. The core reads a member added
 * in version N only from tables whose version is at least N (vw_warp_class_method), so a
 * table written against an older header keeps working.
 *
 * What a construction function may give its fieldset beyond the terms (all optional):
 *   - a whole-set `evaluate` (NULL: the Eq. 3 loop over the terms), and its `jacobian`;
 *   - `near_sharp`: "may D fail to be smooth inside this ball?" — the hierarchical sampler
 *     asks it instead of looking at the terms (like OpenVDB's GridResampler asking a
 *     transformer only isAffine/transform);
 *   - `image_bounds`: a box holding the image of a box (the output region);
 *   - per term: a transformation field (Eq. 4) and compact support bounds, which the core
 *     indexes (src/core/bvh.h) so an evaluation visits only the terms that reach y.
 */
#ifndef VW_FRAMEWORK_H
#define VW_FRAMEWORK_H

#include "core/affine.h"
#include "core/error.h"
#include "core/scaled_transform.h"

#include <stddef.h>
#include <stdint.h>

struct json_t; /* jansson's; only src/warps and src/scene read JSON */

/* A weighting or strength field: value at world point y. */
typedef double (*vw_field_fn)(const void *ctx, const double y[3]);
/* A weighting field with its gradient: returns w(y) and writes ∇w(y) (world units). */
typedef double (*vw_field_grad_fn)(const void *ctx, const double y[3], double grad[3]);
/* A transformation field (Eq. 4): the affine map T_i(y) that applies at y. */
typedef void (*vw_transform_field_fn)(const void *ctx, const double y[3], vw_affine *T);

typedef struct vw_term {
    vw_affine transform; /* T_i, when transform_fn is NULL */
    double strength;     /* s_i when strength_fn is NULL */
    vw_field_fn strength_fn;
    vw_field_fn weight_fn; /* w_i; NULL means the constant 1 */
    /* w_i (the same bits as weight_fn) and ∇w_i, optional: where every weighted term that
     * reaches y has one (and no term has a strength or transformation field), J of the
     * set's map is computed in closed form with the map (vw_fieldset_evaluate_jacobian:
     * Newton's steps for a forward warp) instead of by central differences. */
    vw_field_grad_fn weight_grad_fn;
    /* The range of w_i over the world box [lo, hi], optional: 1 and *wmin <= w_i <= *wmax
     * there, or 0. With it on every term, vw_fieldset_range_box bounds each normalized
     * weight, not only their sum. */
    int (*weight_range_fn)(const void *ctx, const double lo[3], const double hi[3], double *wmin,
                           double *wmax);
    /* ln w_i, optional: the evaluator falls back on it when Σ w_j overflows or
     * underflows double (steep weights, e.g. large p or b), since ŵ_i = w_i / Σ w_j
     * only depends on the differences of the logarithms. */
    vw_field_fn log_weight_fn;
    const void *ctx; /* handed to every field */
    /* Where the weighting field is sharp: a world bbox around the geometry it measures
     * distance to, and its smoothing length a (world). The default near_sharp refines
     * near it (src/core/sharpness.c). has_focus = 0 for smooth or constant fields. */
    int has_focus;
    double focus_min[3], focus_max[3];
    double focus_scale;
    /* World distance from y to the set where the weighting field is not smooth (a
     * feature's geometry; a box's surface). Optional: without it the distance to the
     * focus box is used, which is a lower bound and so refines more. */
    vw_field_fn focus_distance_fn;
    /* Eq. 4: T_i varies with y (then `transform` is unused). */
    vw_transform_field_fn transform_fn;
    /* Compact support: w_i(y) = 0 outside [support_min, support_max] (world). */
    int has_support;
    double support_min[3], support_max[3];
} vw_term;

typedef enum vw_direction {
    VW_DEFINES_INVERSE = 0, /* the fields compute D: output -> input (§8.3) */
    VW_DEFINES_FORWARD = 1  /* the fields compute F: input -> output; the engine inverts */
} vw_direction;

typedef struct vw_fieldset vw_fieldset;

/* One convex piece of a piecewise-affine map: the points p with
 * plane[r][0] p0 + plane[r][1] p1 + plane[r][2] p2 + plane[r][3] >= 0 for r = 0..3 (a
 * tetrahedron's barycentric coordinates; a row {0, 0, 0, 1} holds everywhere), on which the
 * map is `map` exactly. next[r]: the piece (its index in the same list) across plane r, or
 * -1 if it is not in the list or not known (a hint: the sampler walks with it), or
 * VW_PIECE_BOUNDARY if the set has no piece across it at all (the face lies on the set's
 * boundary: a box that meets no boundary piece lies inside the pieces or outside all). */
enum { VW_PIECE_BOUNDARY = -2 };
typedef struct vw_affine_piece {
    vw_affine map;
    double plane[4][4];
    int next[4];
} vw_affine_piece;

/* What the map is at the points of a box that lie in none of the pieces affine_pieces
 * listed for it (and not on one within rounding: see the sampler). described = 1: at each
 * such p, map(p) = `map`(p), or no point maps to p (NaN), without saying which (a cage's
 * outside: the identity off the rest mesh, nothing on it). Where the box's image under
 * `map` misses the input, both readings show background, so the sampler culls those points
 * without evaluating them. described = 0: not described (they are evaluated). */
typedef struct vw_pieces_outside {
    int described;
    vw_affine map;
} vw_pieces_outside;

/* Whole-set methods, each optional; they receive the set (and its `self`). */
typedef struct vw_fieldset_methods {
    /* out = the map the set defines, at p (D for inverse sets, F for forward ones). */
    void (*evaluate)(const vw_fieldset *f, const double p[3], double out[3]);
    /* J = d(evaluate)/dp. NULL: central differences. */
    void (*jacobian)(const vw_fieldset *f, const double p[3], double J[3][3]);
    /* 1 if the map may have a kink, or change faster than a trilinear interpolant over
     * the ball's diameter can follow, somewhere in the ball (centre, radius), world units
     * of the set's own space. NULL: the default over the terms' focus data. */
    int (*near_sharp)(const vw_fieldset *f, const double centre[3], double radius);
    /* A box holding the forward image of [lo, hi] (F of it for forward sets, D⁻¹ of it for
     * inverse ones). Returns 0, or -1 if unknown (the engine then samples the map). */
    int (*image_bounds)(const vw_fieldset *f, const double lo[3], const double hi[3],
                        double out_lo[3], double out_hi[3]);
    /* 1 and A if the map is exactly affine over the box [lo, hi] (world, the set's own
     * space): map(p) = A(p) for every p in the box, so the hierarchical sampler fills a
     * lattice cube there from A without checking it. 0: not affine there, or the set cannot
     * tell. NULL: never known (the sampler checks its samples). A piecewise-affine set
     * answers 1 where the box's 8 corners lie in one of its convex pieces (tets). */
    int (*affine_over)(const vw_fieldset *f, const double lo[3], const double hi[3], vw_affine *A);
    /* For an inverse-defined set that is the exact inverse of a warp the contract defines
     * forward (tets): 1 if the forward map folds onto p (p has several preimages; --stats
     * counts such voxels, and reports the "inverse" object for the set). NULL: never. */
    int (*folds_at)(const vw_fieldset *f, const double p[3]);
    /* evaluate and jacobian at p in one call, for a set that computes both at once (the
     * engine's Newton needs both at every step). NULL: the two calls. */
    void (*evaluate_jacobian)(const vw_fieldset *f, const double p[3], double out[3],
                              double J[3][3]);
    /* The pieces of a piecewise-affine map that meet the box [lo, hi] (world, the set's own
     * space), at most `max` of them: for every point p of the box that lies in piece n,
     * map(p) = pieces[n].map(p) (a point on a face between pieces may take either: the map
     * is continuous there). Points of the box in no piece are described by *outside if
     * the set can (it starts zeroed: not described, the sampler evaluates them). Returns
     * the count, or -1: more than max, or the box cannot be described this way (near a
     * fold). The sampler fills a lattice cube that crosses a few pieces from them, exactly,
     * where affine_over would say no. NULL: never. */
    int (*affine_pieces)(const vw_fieldset *f, const double lo[3], const double hi[3], int max,
                         vw_affine_piece *pieces, vw_pieces_outside *outside);
    /* For a forward-defined set whose inverse it knows in closed form: 0 and x = F⁻¹(y),
     * where y has exactly one preimage and F does not fold there; -1 where the set cannot
     * say so (the engine then solves by Newton from its seeds, as without this method).
     * NULL: always Newton. */
    int (*inverse)(const vw_fieldset *f, const double y[3], double x[3]);
} vw_fieldset_methods;

struct vw_term_index; /* src/core/term_index.c: the core's BVH over supports and foci */

/* The fields of one warp: what a construction function produces. */
struct vw_fieldset {
    vw_term *terms;
    int count;
    vw_scale_method method;
    void *storage; /* owned by the construction function, freed by its destroy */
    vw_direction direction;
    const vw_fieldset_methods *methods; /* NULL: every default */
    const void *self;                   /* the methods' own data */
    /* Made by vw_fieldset_prepare, freed by vw_fieldset_release: the core's. */
    struct vw_term_index *index;
};

/* What a construction function may need to know. Fields are only ever added at the end;
 * read one through VW_CTX_HAS, which checks that the caller's struct has it. */
typedef struct vw_construct_ctx {
    size_t struct_size; /* sizeof(vw_construct_ctx) of the caller */
    double voxel_size;  /* output voxel size (world), the default of a */
    double time;        /* animation time (morph/batch), 0 otherwise */
    int exact;          /* --exact: no approximation inside the fields either */
    double tolerance;   /* world units the fields' own approximations may cost */
    int has_volume;     /* the world box of the grids being warped is known: */
    double volume_lo[3], volume_hi[3];
} vw_construct_ctx;

#define VW_CTX_HAS(ctx, field)                                                                     \
    ((ctx)->struct_size >= offsetof(vw_construct_ctx, field) + sizeof((ctx)->field))

/* The version of vw_warp_class this header describes. 1: name .. is_identity;
 * 2: interpolate. */
enum { VW_WARP_CLASS_VERSION = 2 };

typedef struct vw_warp_class {
    int version; /* VW_WARP_CLASS_VERSION when the table was written */
    const char *name;
    /* Reads the warp's JSON object into private params. `path` names it in errors
     * (e.g. "warps[0]"). */
    int (*parse)(const struct json_t *json, const char *path, void **params, vw_error *err);
    /* Builds the fields; `out` stays valid until destroy_fields. Reads params only: every
     * warp of the scene shares them, and two warps may run at once from two threads
     * (what the fields need of their own goes in out->storage). */
    int (*construct)(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                     vw_error *err);
    void (*destroy_fields)(vw_fieldset *fields);
    void (*destroy_params)(void *params);
    /* Returns 1 if the warp moves nothing (identity); may be NULL. */
    int (*is_identity)(const void *params);
    /* version >= 2. The warp between a (t = 0) and b (t = 1) of the same class, as new
     * params (morph), freed with destroy_params; t = 0 and t = 1 give the ends exactly.
     * NULL: the class cannot be interpolated. Either end may be NULL (not both), which a
     * morph uses (docs/morph.md):
     *   params_a NULL: the path from the identity to params_b (A's side of a morph);
     *   params_b NULL: the path from the reverse of params_a (the warp that takes its
     *   output back: swapped features, the inverse matrix) to the identity, meeting the
     *   first path: B's side of a morph.
     * Errors (ends that do not match) name what differs, code 2. */
    int (*interpolate)(const void *params_a, const void *params_b, double t, void **params_out,
                       vw_error *err);
} vw_warp_class;

/* A class's member added in `version`, or NULL for older tables. */
#define vw_warp_class_method(cls, member, min_version)                                             \
    ((cls)->version >= (min_version) ? (cls)->member : NULL)

/* Indexes the terms' supports and foci; call once after construct. Returns -1 on no
 * memory. */
int vw_fieldset_prepare(vw_fieldset *f);
void vw_fieldset_release(vw_fieldset *f);

/* The map the set defines, at p: its `evaluate`, or the evaluator of Eq. 3/4. */
void vw_fieldset_evaluate(const vw_fieldset *f, const double p[3], double out[3]);
/* Eq. 3/4 over the terms alone, even when the set has its own `evaluate` (a set may give
 * both: terms that say what it is, a whole-set evaluate that is faster; tests compare). */
void vw_fieldset_evaluate_terms(const vw_fieldset *f, const double p[3], double out[3]);
/* Its Jacobian: the set's `jacobian`, or central differences with step h (world). */
void vw_fieldset_jacobian(const vw_fieldset *f, const double p[3], double h, double J[3][3]);
/* Both at p: the set's `evaluate_jacobian`, or the two above. */
void vw_fieldset_evaluate_jacobian(const vw_fieldset *f, const double p[3], double h, double out[3],
                                   double J[3][3]);
/* The set's near_sharp, or the default over the terms' foci. */
int vw_fieldset_near_sharp(const vw_fieldset *f, const double centre[3], double radius);

/* If every term's transform is the same affine map with constant strength, or there is
 * a single term with constant weight, the set's map is affine: writes it and returns 1.
 * (Sets with a whole-set evaluate or transformation fields are never affine here.) */
int vw_fieldset_as_affine(const vw_fieldset *f, vw_affine *out);
/* 1 and a box [out_lo, out_hi] holding the set's map of every point of the box [lo, hi],
 * for a set evaluated by Eq. 3 whose terms have constant transforms and strengths (the
 * hull of the terms' displacements, whatever the weights); 0 for any other set. */
int vw_fieldset_range_box(const vw_fieldset *f, const double lo[3], const double hi[3],
                          double out_lo[3], double out_hi[3]);
/* The set's affine_over (0 without one). */
int vw_fieldset_affine_over(const vw_fieldset *f, const double lo[3], const double hi[3],
                            vw_affine *A);
/* The piece moved between spaces: its map becomes post ∘ map ∘ pre and its planes are read
 * at pre(p) (pre: where the piece's points come from; post: where its values go). */
void vw_affine_piece_conjugate(vw_affine_piece *piece, const vw_affine *pre, const vw_affine *post);
/* The same move for the map of the points in no piece. */
void vw_pieces_outside_conjugate(vw_pieces_outside *outside, const vw_affine *pre,
                                 const vw_affine *post);
/* The set's affine_pieces (-1 without one); *outside is zeroed first. */
int vw_fieldset_affine_pieces(const vw_fieldset *f, const double lo[3], const double hi[3], int max,
                              vw_affine_piece *pieces, vw_pieces_outside *outside);

#endif
