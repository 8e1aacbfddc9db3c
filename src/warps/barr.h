/* barr.h - Barr's global deformations (Barr 1984, "Global and local deformations of solid
 * primitives"), defined forward about an axis line through C with unit direction Â:
 * twist (barr_twist.c), taper (barr_taper.c) and bend (barr_bend.c). With r = x − C and
 * h = r·Â the height along the axis. */
#ifndef VW_BARR_H
#define VW_BARR_H

#include "core/framework.h"

#include <jansson.h>

typedef struct vw_barr_params {
    double origin[3], axis[3]; /* axis normalised */
    double rate;               /* radians per world unit (twist, bend), 1/world (taper) */
    double toward[3];          /* bend: unit direction of the centre of curvature, ⊥ Â */
    double range[2];           /* bend: the bent part of the axis, h in [range[0], range[1]] */
    char where[320];           /* "SCENE: warps[i]", for construct-time errors */
} vw_barr_params;

/* h = (x − C)·Â, the height along the axis. */
double vw_barr_height(const vw_barr_params *p, const double x[3]);

/* Twist and taper are one transformation-field term (Eq. 4) each, built by construct from
 * these params (vw_barr_field_fieldset). */
typedef struct vw_barr_field {
    vw_barr_params p;
} vw_barr_field;
/* Parses a vw_barr_field (origin, axis, rate). */
int vw_barr_field_parse(const json_t *json, const char *path, void **params, vw_error *err);
/* The one-term forward fieldset whose transformation at x is T(x) (its term its own:
 * vw_fieldset_one_term). Returns 0, or 1 (err set) if out of memory. */
int vw_barr_field_fieldset(const vw_barr_field *f, vw_transform_field_fn T,
                           const vw_fieldset_methods *methods, vw_fieldset *out, vw_error *err);

/* Reads origin, axis and rate (and the keys in `extra`, which the caller reads itself). */
int vw_barr_parse(const json_t *json, const char *path, const char *const *extra, vw_barr_params *p,
                  vw_error *err);
/* 1 if the rate is zero (the warp moves nothing). */
int vw_barr_is_identity(const void *params);
/* Heights h of the 8 corners of the construct context's volume box; returns 0 if the
 * context knows no volume. */
int vw_barr_volume_heights(const vw_barr_params *p, const vw_construct_ctx *ctx,
                           const double dir[3], double h[8]);
void vw_barr_destroy_params(void *params);
/* The class `interpolate` of the Barr warps (framework.h's convention for NULL ends),
 * whose params structs (of `size` bytes) start with vw_barr_params: the same axis line (and
 * bend direction) required, the rate and the bend's range interpolated linearly; a NULL
 * start is the rate 0; a NULL end needs a reverse of the same kind (`reversible`: a
 * twist's is the rate −R; a taper or bend has none). */
int vw_barr_interpolate(const void *a, const void *b, double t, size_t size, int reversible,
                        void **out, vw_error *err);

#endif
