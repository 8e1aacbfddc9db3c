/* framework.h - the framework of Milliron, Jensen, Barzel and Finkelstein (ACM TOG 2002):
 * construction functions turn a warp's controls into transformations T_i, strength fields
 * s_i and weighting fields w_i; one evaluator computes the deforming function
 *
 *     D(y) = Σ_i ŵ_i(y) · (s_i(y) · T_i)(y),   ŵ_i = w_i / Σ_j w_j      (Eq. 3)
 *
 * With the displacement method this is y + Σ_i ŵ_i s_i (T_i(y) − y). A total weight of
 * zero means the identity. voxwarp inverse-maps (§8.3): y is a point of the output and
 * D(y) the point of the input it comes from, so T_i maps output to input.
 *
 * A construction function is a versioned table (in the manner of SQLite's sqlite3_vfs):
 *
 *     static const vw_warp_class my_class = {"mywarp", 1, parse, construct, destroy};
 *
 * registered by name in the table of src/core/registry.c.
 */
#ifndef VW_FRAMEWORK_H
#define VW_FRAMEWORK_H

#include "core/affine.h"
#include "core/error.h"
#include "core/scaled_transform.h"

#include <jansson.h>

/* A weighting or strength field: value at world point y. */
typedef double (*vw_field_fn)(const void *ctx, const double y[3]);

typedef struct vw_term {
    vw_affine transform; /* T_i (output world -> input world) */
    double strength;     /* s_i when strength_fn is NULL */
    vw_field_fn strength_fn;
    vw_field_fn weight_fn; /* w_i; NULL means the constant 1 */
    /* ln w_i, optional: the evaluator falls back on it when Σ w_j overflows or
     * underflows double (steep weights, e.g. large p or b), since ŵ_i = w_i / Σ w_j
     * only depends on the differences of the logarithms. */
    vw_field_fn log_weight_fn;
    const void *ctx; /* handed to every field */
    /* Where the weighting field is sharp: a world bbox around the geometry it measures
     * distance to, and its smoothing length a (world). The hierarchical sampler refines
     * near it (src/engine/adaptive.c). has_focus = 0 for smooth or constant fields. */
    int has_focus;
    double focus_min[3], focus_max[3];
    double focus_scale;
    /* World distance from y to the set where the weighting field is not smooth (a
     * feature's geometry; a box's surface). Optional: without it the sampler measures
     * distance to the focus box, which is a lower bound and so refines more. */
    vw_field_fn focus_distance_fn;
} vw_term;

/* The fields of one warp: what a construction function produces. */
typedef struct vw_fieldset {
    vw_term *terms;
    int count;
    vw_scale_method method;
    void *storage; /* owned by the construction function, freed by its destroy */
} vw_fieldset;

/* What a construction function may need to know about the output. */
typedef struct vw_construct_ctx {
    size_t struct_size; /* sizeof(vw_construct_ctx): fields may be added later */
    double voxel_size;  /* output voxel size (world), the default of a */
    double time;        /* animation time (morph/batch), 0 otherwise */
} vw_construct_ctx;

typedef struct vw_warp_class {
    const char *name;
    int version;
    /* Reads the warp's JSON object into private params. `path` names it in errors
     * (e.g. "warps[0]"). */
    int (*parse)(const json_t *json, const char *path, void **params, vw_error *err);
    /* Builds the fields; `out` stays valid until destroy_fields. */
    int (*construct)(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                     vw_error *err);
    void (*destroy_fields)(vw_fieldset *fields);
    void (*destroy_params)(void *params);
    /* Returns 1 if the warp moves nothing (identity); may be NULL. */
    int (*is_identity)(const void *params);
    /* Optional, read only when version >= 2 (NULL: the class cannot be interpolated): new
     * params of this class for time t on the way from warp params_a (t = 0) to params_b
     * (t = 1), freed with destroy_params. t = 0 and t = 1 give the ends exactly. Either end
     * may be NULL (not both), which a morph uses (docs/morph.md):
     *   params_a NULL: the path from the identity to params_b (A's side of a morph);
     *   params_b NULL: the path from the reverse of params_a (the warp that takes its
     *   output back: swapped features, the inverse matrix) to the identity, meeting the
     *   first path: B's side of a morph.
     * Errors (ends that do not match) name what differs, code 2. */
    int (*interpolate)(const void *params_a, const void *params_b, double t, void **params_out,
                       vw_error *err);
} vw_warp_class;

const vw_warp_class *vw_warp_class_find(const char *name);
/* Comma-separated list of registered names, for error messages. */
const char *vw_warp_class_names(void);

/* The evaluator of Eq. 3: x = D(y) for one warp. */
void vw_fieldset_evaluate(const vw_fieldset *f, const double y[3], double x[3]);

/* If every term's transform is the same affine map with constant strength, or there is
 * a single term with constant weight, D is affine: writes it and returns 1. */
int vw_fieldset_as_affine(const vw_fieldset *f, vw_affine *out);

#endif
