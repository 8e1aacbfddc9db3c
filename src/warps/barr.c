#include "warps/barr.h"

#include "warps/json_read.h"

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

int vw_barr_interpolate(const void *pa, const void *pb, double t, size_t size, void **out,
                        vw_error *err) {
    const vw_barr_params *a = pa, *b = pb;
    if (memcmp(a->origin, b->origin, sizeof a->origin) ||
        memcmp(a->axis, b->axis, sizeof a->axis) || memcmp(a->toward, b->toward, sizeof a->toward))
        return vw_fail(err, 2,
                       "%s: morphs only between warps about the same axis (origin, axis, toward); "
                       "the rate and range are interpolated",
                       a->where);
    vw_barr_params *p = calloc(1, size);
    if (!p) return vw_fail(err, 1, "out of memory");
    memcpy(p, a, sizeof *p);
    p->rate = (1.0 - t) * a->rate + t * b->rate;
    for (int i = 0; i < 2; ++i) /* an unbounded end of either takes the nearer side's */
        p->range[i] = isfinite(a->range[i]) && isfinite(b->range[i])
                          ? (1.0 - t) * a->range[i] + t * b->range[i]
                          : (t < 0.5 ? a->range[i] : b->range[i]);
    *out = p;
    return 0;
}
