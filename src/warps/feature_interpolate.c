/* A features warp at time t (framework.h, vw_warp_class.interpolate): every feature's
 * geometry on the way between two warps' (vw_feature_lerp_geom), weights and strengths
 * linearly. A morph (docs/morph.md) uses the two one-sided paths: from the identity (each
 * target at its source) to the scene's warp, which moves A's features S_i to F_i(t), and
 * from its reverse (source and target swapped) to the identity, which moves B's features
 * G_i to the same F_i(t). */
#include "warps/features.h"

#include "core/rotation.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const vw__kind_names[] = {"point", "segment", "rectangle", "box"};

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

int vw_feature_lerp_geom(vw_feature_kind kind, const vw_feature_geom *a, const vw_feature_geom *b,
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

static double vw__lerp(double a, double b, double t) {
    return t <= 0.0 || a == b ? a : (t >= 1.0 ? b : a + t * (b - a));
}

static int vw__handedness(int i, vw_feature_kind kind, vw_error *err) {
    return vw_fail(err, 2,
                   "feature %d (%s): source and target have opposite handedness (one is the "
                   "mirror image of the other), so no rotation turns one into the other; flip "
                   "one of its axes",
                   i, vw__kind_names[kind]);
}

/* One feature at t between ends fa and fb (already oriented: source to source, target to
 * target). */
static int vw__feature_at(int i, const vw_feature *fa, const vw_feature *fb, double t,
                          vw_feature *out, vw_error *err) {
    if (fa->kind != fb->kind)
        return vw_fail(err, 2, "feature %d: a %s at one end, a %s at the other", i,
                       vw__kind_names[fa->kind], vw__kind_names[fb->kind]);
    *out = *fa;
    if (vw_feature_lerp_geom(fa->kind, &fa->source, &fb->source, t, &out->source) ||
        vw_feature_lerp_geom(fa->kind, &fa->target, &fb->target, t, &out->target))
        return vw__handedness(i, fa->kind, err);
    /* a <= 0 stands for "the output voxel size": kept unless both ends give a length */
    out->weight.a = fa->weight.a > 0.0 && fb->weight.a > 0.0
                        ? vw__lerp(fa->weight.a, fb->weight.a, t)
                        : (t >= 1.0 ? fb->weight.a : fa->weight.a);
    out->weight.b = vw__lerp(fa->weight.b, fb->weight.b, t);
    out->weight.p = vw__lerp(fa->weight.p, fb->weight.p, t);
    out->strength = vw__lerp(fa->strength, fb->strength, t);
    return 0;
}

int vw_features_interpolate(const void *params_a, const void *params_b, double t, void **params_out,
                            vw_error *err) {
    const vw_features_params *a = params_a, *b = params_b, *shape = a ? a : b;
    *params_out = NULL;
    if (!shape) return vw_fail(err, 2, "features: nothing to interpolate");
    if (a && b && (a->count != b->count || a->axes != b->axes))
        return vw_fail(err, 2,
                       a->count != b->count
                           ? "features: %d features at one end, %d at the other"
                           : "features: \"axes\" differs between the two ends (%d, %d features)",
                       a->count, b->count);
    vw_features_params *p = calloc(1, sizeof *p);
    vw_feature *list = calloc(shape->count ? (size_t)shape->count : 1, sizeof *list);
    if (!p || !list) {
        free(p), free(list);
        return vw_fail(err, 1, "out of memory");
    }
    p->axes = shape->axes;
    p->count = shape->count;
    p->features = list;
    for (int i = 0; i < shape->count; ++i) {
        vw_feature ea, eb;
        if (a && b) {
            ea = a->features[i], eb = b->features[i];
        } else if (!a) {
            /* from the identity (targets at their sources) to b */
            eb = b->features[i];
            ea = eb, ea.target = eb.source;
        } else {
            /* from a's reverse (source G, target S) to the identity (target G): the
             * target moves from S to G on the same path as in the case above */
            ea = a->features[i];
            ea.source = a->features[i].target, ea.target = a->features[i].source;
            eb = ea, eb.target = ea.source;
        }
        if (vw__feature_at(i, &ea, &eb, t, &list[i], err)) {
            free(list), free(p);
            return 2;
        }
    }
    *params_out = p;
    return 0;
}
