/* Features at time t and the two warps of a morph frame (morph.h). */
#include "sequence/morph.h"

#include "core/rotation.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void vw__lerp3(const double a[3], const double b[3], double t, double out[3]) {
    for (int k = 0; k < 3; ++k)
        out[k] = a[k] + t * (b[k] - a[k]);
}

static double vw__norm3(const double v[3]) {
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

/* The frame matrix whose rotation is interpolated: [u v n] (rectangle), [u v w] (box). */
static void vw__frame_matrix(vw_feature_kind kind, const vw_feature_geom *g, double M[3][3]) {
    double n[3] = {g->u[1] * g->v[2] - g->u[2] * g->v[1], g->u[2] * g->v[0] - g->u[0] * g->v[2],
                   g->u[0] * g->v[1] - g->u[1] * g->v[0]};
    double l = vw__norm3(n);
    const double *c2 = g->w;
    if (kind == VW_FEATURE_RECTANGLE) {
        for (int k = 0; k < 3; ++k)
            n[k] = l > 0.0 ? n[k] / l : 0.0;
        c2 = n;
    }
    for (int r = 0; r < 3; ++r)
        M[r][0] = g->u[r], M[r][1] = g->v[r], M[r][2] = c2[r];
}

/* Centre of the geometry: origin (point), midpoint (segment), origin + (u + v [+ w]) / 2. */
static void vw__centre(const vw_feature_geom *g, double c[3]) {
    for (int k = 0; k < 3; ++k)
        c[k] = g->origin[k] + 0.5 * (g->u[k] + g->v[k] + g->w[k]);
}

int vw_morph_lerp_geom(vw_feature_kind kind, const vw_feature_geom *a, const vw_feature_geom *b,
                       double t, vw_feature_geom *out) {
    double Ma[3][3], Mb[3][3], Ra[3][3], Rb[3][3], Ua[3][3], Ub[3][3];
    int framed = kind == VW_FEATURE_RECTANGLE || kind == VW_FEATURE_BOX;
    if (framed) {
        vw__frame_matrix(kind, a, Ma);
        vw__frame_matrix(kind, b, Mb);
        if (vw_mat3_rotation_upper(Ma, Ra, Ua) || vw_mat3_rotation_upper(Mb, Rb, Ub)) return -1;
        if (Ua[2][2] * Ub[2][2] < 0.0) return -1; /* a box and its mirror image */
    }
    if (t <= 0.0 || memcmp(a, b, sizeof *a) == 0) {
        *out = *a;
        return 0;
    }
    if (t >= 1.0) {
        *out = *b;
        return 0;
    }
    memset(out, 0, sizeof *out);
    double ca[3], cb[3], c[3];
    vw__centre(a, ca);
    vw__centre(b, cb);
    vw__lerp3(ca, cb, t, c);
    switch (kind) {
    case VW_FEATURE_POINT:
        vw__lerp3(a->origin, b->origin, t, out->origin);
        return 0;
    case VW_FEATURE_SEGMENT: {
        double la = vw__norm3(a->u), lb = vw__norm3(b->u), l = la + t * (lb - la), R[3][3];
        double da[3] = {a->u[0] / la, a->u[1] / la, a->u[2] / la}, d[3];
        vw_quat q = vw_quat_slerp(vw_quat_identity(), vw_quat_between(a->u, b->u), t);
        vw_quat_to_matrix(q, R);
        vw_mat3_apply(R, da, d);
        for (int k = 0; k < 3; ++k) {
            out->u[k] = l * d[k];
            out->origin[k] = c[k] - 0.5 * out->u[k];
        }
        return 0;
    }
    case VW_FEATURE_RECTANGLE:
    case VW_FEATURE_BOX: {
        double R[3][3], U[3][3], M[3][3];
        vw_quat q = vw_quat_slerp(vw_quat_from_matrix(Ra), vw_quat_from_matrix(Rb), t);
        vw_quat_to_matrix(q, R);
        for (int r = 0; r < 3; ++r)
            for (int s = 0; s < 3; ++s)
                U[r][s] = Ua[r][s] + t * (Ub[r][s] - Ua[r][s]);
        vw_mat3_mul(R, U, M);
        for (int k = 0; k < 3; ++k) {
            out->u[k] = M[k][0];
            out->v[k] = M[k][1];
            out->w[k] = kind == VW_FEATURE_BOX ? M[k][2] : 0.0;
        }
        for (int k = 0; k < 3; ++k)
            out->origin[k] = c[k] - 0.5 * (out->u[k] + out->v[k] + out->w[k]);
        return 0;
    }
    }
    return 0;
}

int vw_time_control_parse(const char *name) {
    static const char *const names[] = {"animate-targets", "interpolate-d", "strength",
                                        "per-feature"};
    for (int i = 0; i < 4; ++i)
        if (strcmp(name, names[i]) == 0) return i;
    return -1;
}

const char *vw_time_control_name(vw_time_control tc) {
    switch (tc) {
    case VW_TIME_ANIMATE_TARGETS:
        return "animate-targets";
    case VW_TIME_INTERPOLATE_D:
        return "interpolate-d";
    case VW_TIME_STRENGTH:
        return "strength";
    case VW_TIME_PER_FEATURE:
        return "per-feature";
    }
    return "?";
}

void vw_morph_side_free(vw_morph_side *s) {
    free(s->params.features);
    memset(s, 0, sizeof *s);
}

static const char *const vw__kind_names[] = {"point", "segment", "rectangle", "box"};

int vw_morph_sides(const vw_features_params *scene, vw_time_control tc, double t, vw_morph_side *a,
                   vw_morph_side *b, vw_error *err) {
    memset(a, 0, sizeof *a);
    memset(b, 0, sizeof *b);
    int n = scene->count;
    a->params.features = calloc(n ? (size_t)n : 1, sizeof(vw_feature));
    b->params.features = calloc(n ? (size_t)n : 1, sizeof(vw_feature));
    if (!a->params.features || !b->params.features) {
        vw_morph_side_free(a), vw_morph_side_free(b);
        return vw_fail(err, 1, "out of memory");
    }
    a->params.axes = b->params.axes = scene->axes;
    a->params.count = b->params.count = n;
    a->method = b->method = tc == VW_TIME_STRENGTH ? VW_SCALE_COMPOSITION : VW_SCALE_DISPLACEMENT;
    for (int i = 0; i < n; ++i) {
        const vw_feature *f = &scene->features[i];
        vw_feature *fa = &a->params.features[i], *fb = &b->params.features[i];
        *fa = *f;
        *fb = *f;
        if (tc == VW_TIME_INTERPOLATE_D || tc == VW_TIME_STRENGTH) {
            /* A by the full warp towards B's features, B by the reverse one */
            fb->source = f->target;
            fb->target = f->source;
            fa->strength = f->strength * t;
            fb->strength = f->strength * (1.0 - t);
            continue;
        }
        double tau = t;
        if (tc == VW_TIME_PER_FEATURE) {
            /* strength read as the delay before the feature starts; 1 (the default) is 0 */
            double d = f->strength == 1.0 ? 0.0 : f->strength;
            if (!(d >= 0.0 && d < 1.0)) {
                vw_morph_side_free(a), vw_morph_side_free(b);
                return vw_fail(err, 2,
                               "feature %d: --time-control per-feature reads \"strength\" as the "
                               "delay before the feature moves, in [0, 1) (or 1 for none); got %g",
                               i, f->strength);
            }
            tau = t <= d ? 0.0 : (t >= 1.0 ? 1.0 : (t - d) / (1.0 - d));
            fa->strength = fb->strength = 1.0;
        }
        vw_feature_geom mid;
        if (vw_morph_lerp_geom(f->kind, &f->source, &f->target, tau, &mid)) {
            vw_morph_side_free(a), vw_morph_side_free(b);
            return vw_fail(err, 2,
                           "feature %d (%s): source and target have opposite handedness (one is "
                           "the mirror image of the other), so no rotation turns one into the "
                           "other; flip one of its axes",
                           i, vw__kind_names[f->kind]);
        }
        fa->source = f->source;
        fa->target = mid;
        fb->source = f->target;
        fb->target = mid;
    }
    return 0;
}

/* ---- the engine's view of a side: a construction function ----------------------- */

static int vw__side_construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                              vw_error *err) {
    const vw_morph_side *s = params;
    int rc = vw_features_construct(&s->params, ctx, out, err);
    if (rc == 0) out->method = s->method;
    return rc;
}

static int vw__side_is_identity(const void *params) {
    const vw_morph_side *s = params;
    for (int i = 0; i < s->params.count; ++i) {
        const vw_feature *f = &s->params.features[i];
        if (f->strength != 0.0 && memcmp(&f->source, &f->target, sizeof f->source) != 0) return 0;
    }
    return 1;
}

const vw_warp_class vw_morph_warp_class = {
    .version = 1,
    .name = "morph-features",
    .parse = NULL, /* built by vw_morph_sides, never read from a scene file */
    .construct = vw__side_construct,
    .destroy_fields = vw_features_destroy_fields,
    .destroy_params = NULL, /* the caller owns the side */
    .is_identity = vw__side_is_identity,
};

vw_scene vw_morph_side_scene(vw_morph_side *side, vw_scene_warp *storage) {
    *storage = (vw_scene_warp){.cls = &vw_morph_warp_class, .params = side};
    return (vw_scene){storage, 1};
}
