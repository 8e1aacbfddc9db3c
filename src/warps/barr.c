#include "warps/barr.h"

#include "warps/json_read.h"
#include "warps/warps.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int vw_barr_parse(const json_t *json, const char *path, const char *const *extra, vw_barr_params *p,
                  vw_error *err) {
    const char *keys[16] = {"type", "origin", "axis", "rate", "comment"};
    int n = 5;
    for (int i = 0; extra && extra[i] && n < 15; ++i)
        keys[n++] = extra[i];
    keys[n] = NULL;
    memset(p, 0, sizeof *p);
    const vw_json_ctx *jc = vw_json_current();
    snprintf(p->where, sizeof p->where, "%s: %s", jc && jc->file ? jc->file : "scene", path);
    char sub[96];
    if (vw_json_check_keys(json, path, keys, err) ||
        vw_json_vec3_key(json, "origin", path, p->origin, err) ||
        vw_json_vec3_key(json, "axis", path, p->axis, err) ||
        vw_json_number_key(json, "rate", path, NULL, &p->rate, err))
        return 2;
    double len = sqrt(p->axis[0] * p->axis[0] + p->axis[1] * p->axis[1] + p->axis[2] * p->axis[2]);
    if (!(len > 0.0) || !isfinite(len))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "axis"),
                            "zero axis (it needs a direction)");
    for (int q = 0; q < 3; ++q)
        p->axis[q] /= len;
    return 0;
}

double vw_barr_height(const vw_barr_params *p, const double x[3]) {
    return (x[0] - p->origin[0]) * p->axis[0] + (x[1] - p->origin[1]) * p->axis[1] +
           (x[2] - p->origin[2]) * p->axis[2];
}

int vw_barr_field_parse(const json_t *json, const char *path, void **params, vw_error *err) {
    vw_barr_field *f = calloc(1, sizeof *f);
    if (!f) return vw_fail(err, 1, "out of memory");
    if (vw_barr_parse(json, path, NULL, &f->p, err)) {
        free(f);
        return 2;
    }
    *params = f;
    return 0;
}

int vw_barr_field_fieldset(const vw_barr_field *f, vw_transform_field_fn T,
                           const vw_fieldset_methods *methods, vw_fieldset *out, vw_error *err) {
    *out = (vw_fieldset){.method = VW_SCALE_DISPLACEMENT,
                         .direction = VW_DEFINES_FORWARD,
                         .methods = methods,
                         .self = &f->p};
    vw_term term = {.strength = 1.0, .transform_fn = T, .ctx = &f->p};
    return vw_fieldset_one_term(&term, out, err);
}

int vw_barr_is_identity(const void *params) {
    return ((const vw_barr_params *)params)->rate == 0.0;
}

int vw_barr_volume_heights(const vw_barr_params *p, const vw_construct_ctx *ctx,
                           const double dir[3], double h[8]) {
    if (!VW_CTX_HAS(ctx, volume_hi) || !ctx->has_volume) return 0;
    for (int c = 0; c < 8; ++c) {
        h[c] = 0.0;
        for (int q = 0; q < 3; ++q)
            h[c] +=
                (((c >> q) & 1 ? ctx->volume_hi[q] : ctx->volume_lo[q]) - p->origin[q]) * dir[q];
    }
    return 1;
}

void vw_barr_destroy_params(void *params) {
    free(params);
}

int vw_barr_interpolate(const void *pa, const void *pb, double t, size_t size, int reversible,
                        void **out, vw_error *err) {
    const vw_barr_params *a = pa, *b = pb;
    *out = NULL;
    if (!b && !reversible)
        return vw_fail(err, 2,
                       "%s: this Barr warp has no reverse of its kind (undone with "
                       "\"invert\" instead)",
                       a->where);
    vw_barr_params from, to;
    if (!a) { /* from the identity: the same axis with rate 0 */
        to = *b, from = *b, from.rate = 0.0;
    } else if (!b) { /* a twist's reverse is the twist of rate −R; to the identity */
        from = *a, from.rate = -a->rate, to = *a, to.rate = 0.0;
    } else {
        from = *a, to = *b;
    }
    if (memcmp(from.origin, to.origin, sizeof from.origin) ||
        memcmp(from.axis, to.axis, sizeof from.axis) ||
        memcmp(from.toward, to.toward, sizeof from.toward))
        return vw_fail(err, 2,
                       "%s: morphs only between warps about the same axis (origin, axis, toward); "
                       "the rate and range are interpolated",
                       from.where);
    vw_barr_params *p = calloc(1, size);
    if (!p) return vw_fail(err, 1, "out of memory");
    *p = from;
    p->rate = t >= 1.0 ? to.rate : (1.0 - t) * from.rate + t * to.rate;
    for (int i = 0; i < 2; ++i) /* an unbounded end of either takes the nearer side's */
        p->range[i] = isfinite(from.range[i]) && isfinite(to.range[i])
                          ? (1.0 - t) * from.range[i] + t * to.range[i]
                          : (t < 0.5 ? from.range[i] : to.range[i]);
    *out = p;
    return 0;
}
