/* The feature warp as a construction function: each feature pair i gives a transformation
 * T_i (target frame -> source frame), strength s_i and the weighting field
 * w_i(y) = (l_i^p / (a + d_i(y)))^b (contract; Lerios et al. 1995 §4). */
#include "warps/features.h"

#include "core/rotation.h"
#include "warps/json_read.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { VW_MAX_FEATURES = 100000 };

static const char *const vw__kind_names[] = {"point", "segment", "rectangle", "box", NULL};

/* ---- parsing -------------------------------------------------------------------- */

static int vw__parse_weight(const json_t *obj, const char *path, const vw_feature_weight *fallback,
                            vw_feature_weight *out, vw_error *err) {
    static const char *const keys[] = {"a", "b", "p", NULL};
    const json_t *w = json_object_get(obj, "weight");
    char wpath[256], sub[288];
    *out = *fallback;
    if (!w) return 0;
    vw_json_path_key(wpath, sizeof wpath, path, "weight");
    if (vw_json_expect_object(w, wpath, err) || vw_json_check_keys(w, wpath, keys, err)) return 2;
    if (vw_json_number_key(w, "a", wpath, &fallback->a, &out->a, err) ||
        vw_json_number_key(w, "b", wpath, &fallback->b, &out->b, err) ||
        vw_json_number_key(w, "p", wpath, &fallback->p, &out->p, err))
        return 2;
    if (json_object_get(w, "a") && !(out->a > 0.0))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, wpath, "a"),
                            "must be > 0 (the smoothing length of the weights, world units)");
    if (!(out->b >= 0.0))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, wpath, "b"), "must be >= 0");
    return 0;
}

static double vw__len(const double v[3]) {
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static int vw__parse_geom(const json_t *obj, const char *key, const char *path,
                          vw_feature_kind kind, vw_feature_geom *g, vw_error *err) {
    static const char *const point_keys[] = {"kind", "origin", NULL};
    static const char *const segment_keys[] = {"kind", "from", "to", NULL};
    static const char *const rect_keys[] = {"kind", "origin", "u", "v", NULL};
    static const char *const box_keys[] = {"kind", "origin", "u", "v", "w", NULL};
    static const char *const *const keys[] = {point_keys, segment_keys, rect_keys, box_keys};
    char gpath[256], sub[288];
    const json_t *j = json_object_get(obj, key);
    vw_json_path_key(gpath, sizeof gpath, path, key);
    memset(g, 0, sizeof *g);
    if (!j) return vw_json_fail(err, gpath, "missing (the %s's geometry)", vw__kind_names[kind]);
    if (vw_json_expect_object(j, gpath, err) || vw_json_check_keys(j, gpath, keys[kind], err))
        return 2;
    const json_t *own_kind = json_object_get(j, "kind");
    if (own_kind && !(json_is_string(own_kind) &&
                      strcmp(json_string_value(own_kind), vw__kind_names[kind]) == 0))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, gpath, "kind"),
                            "source and target must be of the feature's kind \"%s\"",
                            vw__kind_names[kind]);
    if (kind == VW_FEATURE_SEGMENT) {
        double to[3];
        if (vw_json_vec3_key(j, "from", gpath, g->origin, err) ||
            vw_json_vec3_key(j, "to", gpath, to, err))
            return 2;
        for (int k = 0; k < 3; ++k)
            g->u[k] = to[k] - g->origin[k];
        double scale = fmax(vw__len(g->origin), vw__len(to));
        if (!(vw__len(g->u) > 1e-9 * fmax(scale, 1e-300)))
            return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, gpath, "to"),
                                "zero-length segment (\"to\" equals \"from\")");
        return 0;
    }
    if (vw_json_vec3_key(j, "origin", gpath, g->origin, err)) return 2;
    if (kind == VW_FEATURE_POINT) return 0;
    if (vw_json_vec3_key(j, "u", gpath, g->u, err) || vw_json_vec3_key(j, "v", gpath, g->v, err))
        return 2;
    vw_feature_frame f;
    if (kind == VW_FEATURE_RECTANGLE) {
        double n[3] = {g->u[1] * g->v[2] - g->u[2] * g->v[1], g->u[2] * g->v[0] - g->u[0] * g->v[2],
                       g->u[0] * g->v[1] - g->u[1] * g->v[0]};
        if (!(vw__len(n) > 1e-9 * vw__len(g->u) * vw__len(g->v)) || vw__len(n) == 0.0)
            return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, gpath, "v"),
                                "degenerate rectangle (u and v are zero or parallel)");
        return 0;
    }
    if (vw_json_vec3_key(j, "w", gpath, g->w, err)) return 2;
    vw_feature_frame_of(VW_FEATURE_BOX, g, &f);
    double vol = vw__len(g->u) * vw__len(g->v) * vw__len(g->w);
    if (!(f.size > 0.0) || !(f.size * f.size * f.size > 1e-9 * vol))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, gpath, "w"),
                            "degenerate box (u, v and w do not span a volume)");
    return 0;
}

static int vw__parse_feature(const json_t *j, const char *path, const vw_feature_weight *warp_w,
                             vw_feature *f, vw_error *err) {
    static const char *const keys[] = {"kind",     "source",  "target", "weight",
                                       "strength", "comment", NULL};
    int kind;
    if (vw_json_expect_object(j, path, err) || vw_json_check_keys(j, path, keys, err) ||
        vw_json_choice_key(j, "kind", path, vw__kind_names, -1, &kind, err))
        return 2;
    f->kind = (vw_feature_kind)kind;
    double one = 1.0;
    if (vw__parse_geom(j, "source", path, f->kind, &f->source, err) ||
        vw__parse_geom(j, "target", path, f->kind, &f->target, err) ||
        vw__parse_weight(j, path, warp_w, &f->weight, err) ||
        vw_json_number_key(j, "strength", path, &one, &f->strength, err))
        return 2;
    return 0;
}

static void vw__destroy_params(void *params) {
    vw_features_params *p = params;
    if (p) free(p->features);
    free(p);
}

static int vw__parse(const json_t *json, const char *path, void **params, vw_error *err) {
    static const char *const keys[] = {"type", "weight", "axes", "features", "comment", NULL};
    static const char *const axes[] = {"perpendicular", "global", NULL};
    static const vw_feature_weight defaults = {0.0, 2.0, 0.0};
    if (vw_json_check_keys(json, path, keys, err)) return 2;
    vw_features_params *p = calloc(1, sizeof *p);
    if (!p) return vw_fail(err, 1, "out of memory");
    vw_feature_weight warp_w;
    const json_t *list;
    int mode, rc = 0;
    if (vw__parse_weight(json, path, &defaults, &warp_w, err) ||
        vw_json_choice_key(json, "axes", path, axes, 0, &mode, err) ||
        vw_json_array_key(json, "features", path, VW_MAX_FEATURES, &list, err)) {
        vw__destroy_params(p);
        return 2;
    }
    p->axes = (vw_axes_mode)mode;
    size_t n = json_array_size(list);
    p->features = calloc(n ? n : 1, sizeof *p->features);
    if (!p->features) {
        vw__destroy_params(p);
        return vw_fail(err, 1, "out of memory");
    }
    char fpath[256], lpath[224];
    vw_json_path_key(lpath, sizeof lpath, path, "features");
    for (size_t i = 0; i < n && !rc; ++i)
        rc = vw__parse_feature(json_array_get(list, i),
                               vw_json_path_index(fpath, sizeof fpath, lpath, i), &warp_w,
                               &p->features[i], err);
    if (rc) {
        vw__destroy_params(p);
        return rc;
    }
    p->count = (int)n;
    *params = p;
    return 0;
}

static int vw__is_identity(const void *params) {
    const vw_features_params *p = params;
    for (int i = 0; i < p->count; ++i)
        if (memcmp(&p->features[i].source, &p->features[i].target, sizeof(vw_feature_geom)) != 0)
            return 0;
    return 1;
}

/* ---- construction ----------------------------------------------------------------- */

typedef struct vw__weight_ctx {
    vw_feature_kind kind;
    vw_feature_geom target;
    vw_feature_shape shape;  /* the target, prepared for distances */
    double a, b, lp, log_lp; /* lp = l^p (may overflow to inf), log_lp = p ln l */
    double lo[3], hi[3];     /* the target's bbox */
} vw__weight_ctx;

typedef struct vw__storage {
    vw_term *terms;
    vw__weight_ctx *ctx;
} vw__storage;

static double vw__kink_distance(const void *ctx, const double y[3]) {
    const vw__weight_ctx *c = ctx;
    return vw_feature_kink_distance(c->shape.kind, &c->shape.g, y);
}

static double vw__weight(const void *ctx, const double y[3]) {
    const vw__weight_ctx *c = ctx;
    double d = vw_feature_shape_distance(&c->shape, y);
    double base = c->lp / (c->a + d);
    return c->b == 2.0 ? base * base : pow(base, c->b);
}

/* w over a box: w is monotone in d, the distance to the feature's geometry, which is
 * 1-Lipschitz: over the box d lies within d at the centre plus or minus the half diagonal
 * (and is at least the distance between the box and the geometry's bbox). */
static int vw__weight_range(const void *ctx, const double lo[3], const double hi[3], double *wmin,
                            double *wmax) {
    const vw__weight_ctx *c = ctx;
    double centre[3], half2 = 0.0, gap2 = 0.0;
    for (int q = 0; q < 3; ++q) {
        double gap = fmax(0.0, fmax(c->lo[q] - hi[q], lo[q] - c->hi[q]));
        gap2 += gap * gap;
        centre[q] = 0.5 * (lo[q] + hi[q]);
        half2 += 0.25 * (hi[q] - lo[q]) * (hi[q] - lo[q]);
    }
    double d = vw_feature_shape_distance(&c->shape, centre), half = sqrt(half2);
    double near = c->lp / (c->a + fmax(sqrt(gap2), d - half)), far = c->lp / (c->a + d + half);
    near = c->b == 2.0 ? near * near : pow(near, c->b);
    far = c->b == 2.0 ? far * far : pow(far, c->b);
    *wmin = fmin(near, far), *wmax = fmax(near, far);
    return isfinite(*wmax) && *wmin > 0.0;
}

/* ln w = b (p ln l − ln(a + d)): the evaluator's fallback when the weights overflow */
static double vw__log_weight(const void *ctx, const double y[3]) {
    const vw__weight_ctx *c = ctx;
    double d = vw_feature_shape_distance(&c->shape, y);
    return c->b * (c->log_lp - log(c->a + d));
}

/* The rotation a feature applies (target -> source): segments the minimal rotation of b1;
 * rectangles and boxes the rotation between their Gram–Schmidt frames; points none. */
static vw_quat vw__feature_rotation(const vw_feature *f, const vw_feature_frame *s,
                                    const vw_feature_frame *t) {
    if (f->kind == VW_FEATURE_POINT) return vw_quat_identity();
    if (f->kind == VW_FEATURE_SEGMENT) {
        double bt[3] = {t->B[0][0], t->B[1][0], t->B[2][0]},
               bs[3] = {s->B[0][0], s->B[1][0], s->B[2][0]};
        return vw_quat_between(bt, bs);
    }
    double rs[3][3], rt[3][3], us[3][3], ut[3][3], rtT[3][3], r[3][3];
    vw_mat3_rotation_upper(s->B, rs, us);
    vw_mat3_rotation_upper(t->B, rt, ut);
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            rtT[a][b] = rt[b][a];
    vw_mat3_mul(rs, rtT, r);
    return vw_quat_from_matrix(r);
}

/* Linear part A of T_i(y) = o_s + A (y − o_t), given the rotation R that the directions
 * the feature leaves free follow (its own for "perpendicular", a blend for "global").
 *   point:     A = R                         (no direction constrained)
 *   segment:   A = b1_s b1_tᵀ/‖b1_t‖² + R (I − b1_t b1_tᵀ/‖b1_t‖²)   (Beier–Neely in 3-D)
 *   rectangle: A = [u_s v_s R n_t] [u_t v_t n_t]⁻¹; for its own R, R n_t = n_s
 *   box:       A = B_s B_t⁻¹                 (every direction constrained) */
static void vw__linear_part(const vw_feature *f, const vw_feature_frame *s,
                            const vw_feature_frame *t, vw_quat rotation, int own, double A[3][3]) {
    double R[3][3], Bt_inv[3][3], Bs[3][3];
    vw_quat_to_matrix(rotation, R);
    switch (f->kind) {
    case VW_FEATURE_POINT:
        memcpy(A, R, sizeof R);
        return;
    case VW_FEATURE_SEGMENT: {
        double bt[3] = {t->B[0][0], t->B[1][0], t->B[2][0]},
               bs[3] = {s->B[0][0], s->B[1][0], s->B[2][0]};
        double ll = bt[0] * bt[0] + bt[1] * bt[1] + bt[2] * bt[2], P[3][3], RP[3][3];
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                P[a][b] = (a == b) - bt[a] * bt[b] / ll;
        vw_mat3_mul(R, P, RP);
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                A[a][b] = bs[a] * bt[b] / ll + RP[a][b];
        return;
    }
    case VW_FEATURE_RECTANGLE:
        memcpy(Bs, s->B, sizeof Bs);
        if (!own) {
            double nt[3] = {t->B[0][2], t->B[1][2], t->B[2][2]}, rn[3];
            vw_mat3_apply(R, nt, rn);
            for (int r = 0; r < 3; ++r)
                Bs[r][2] = rn[r];
        }
        break;
    case VW_FEATURE_BOX:
        memcpy(Bs, s->B, sizeof Bs);
        break;
    }
    vw_mat3_invert(t->B, Bt_inv);
    vw_mat3_mul(Bs, Bt_inv, A);
}

/* "global" axes (§5.2 of the paper, carried to 3-D): the free directions of feature i
 * follow the blend of the other features' rotations, weighted by their weighting fields
 * at i's target centre, so that features that squeeze or shear a region shear it. */
static vw_quat vw__blended_rotation(const vw_features_params *p, int i, const vw_quat *rot,
                                    const vw__weight_ctx *ctx) {
    double lo[3], hi[3], c[3];
    vw_feature_bounds(p->features[i].kind, &p->features[i].target, lo, hi);
    for (int k = 0; k < 3; ++k)
        c[k] = 0.5 * (lo[k] + hi[k]);
    /* the weights in log form, rescaled by the largest: the blend is normalized anyway */
    double top = -INFINITY;
    for (int j = 0; j < p->count; ++j)
        if (j != i) top = fmax(top, vw__log_weight(&ctx[j], c));
    vw_quat acc = {0, 0, 0, 0}, ref = {0, 0, 0, 0};
    int have_ref = 0;
    for (int j = 0; j < p->count && isfinite(top); ++j) {
        if (j == i) continue;
        double w = exp(vw__log_weight(&ctx[j], c) - top);
        vw_quat q = rot[j];
        if (!have_ref) ref = q, have_ref = 1;
        if (q.w * ref.w + q.x * ref.x + q.y * ref.y + q.z * ref.z < 0.0)
            q = (vw_quat){-q.w, -q.x, -q.y, -q.z};
        acc.w += w * q.w, acc.x += w * q.x, acc.y += w * q.y, acc.z += w * q.z;
    }
    if (!have_ref) return rot[i];
    return vw_quat_normalize(acc);
}

void vw_features_destroy_fields(vw_fieldset *fields) {
    vw__storage *s = fields->storage;
    if (s) {
        free(s->terms);
        free(s->ctx);
        free(s);
    }
    memset(fields, 0, sizeof *fields);
}

int vw_features_construct(const vw_features_params *p, const vw_construct_ctx *cctx,
                          vw_fieldset *out, vw_error *err) {
    int n = p->count;
    vw__storage *s = calloc(1, sizeof *s);
    vw_quat *rot = calloc(n ? n : 1, sizeof *rot);
    vw_feature_frame *fs = calloc(n ? n : 1, sizeof *fs), *ft = calloc(n ? n : 1, sizeof *ft);
    if (s) {
        s->terms = calloc(n ? n : 1, sizeof *s->terms);
        s->ctx = calloc(n ? n : 1, sizeof *s->ctx);
    }
    if (!s || !rot || !fs || !ft || !s->terms || !s->ctx) {
        free(rot), free(fs), free(ft);
        out->storage = s;
        vw_features_destroy_fields(out);
        return vw_fail(err, 1, "out of memory building feature fields");
    }
    for (int i = 0; i < n; ++i) {
        const vw_feature *f = &p->features[i];
        vw_feature_frame_of(f->kind, &f->source, &fs[i]);
        vw_feature_frame_of(f->kind, &f->target, &ft[i]);
        double a = f->weight.a > 0.0 ? f->weight.a : cctx->voxel_size;
        s->ctx[i] = (vw__weight_ctx){.a = a,
                                     .b = f->weight.b,
                                     .lp = pow(ft[i].size, f->weight.p),
                                     .log_lp = f->weight.p * log(ft[i].size)};
        vw_feature_shape_init(&s->ctx[i].shape, f->kind, &f->target);
        vw_feature_bounds(f->kind, &f->target, s->ctx[i].lo, s->ctx[i].hi);
        rot[i] = vw__feature_rotation(f, &fs[i], &ft[i]);
    }
    for (int i = 0; i < n; ++i) {
        const vw_feature *f = &p->features[i];
        int own = p->axes == VW_AXES_PERPENDICULAR || n == 1 || f->kind == VW_FEATURE_BOX;
        vw_quat r = own ? rot[i] : vw__blended_rotation(p, i, rot, s->ctx);
        double A[3][3];
        vw__linear_part(f, &fs[i], &ft[i], r, own, A);
        vw_term *t = &s->terms[i];
        /* T_i(y) = o_s + A (y − o_t) */
        for (int row = 0; row < 3; ++row) {
            double c = fs[i].o[row];
            for (int col = 0; col < 3; ++col) {
                t->transform.m[row][col] = A[row][col];
                c -= A[row][col] * ft[i].o[col];
            }
            t->transform.m[row][3] = c;
        }
        t->strength = f->strength;
        t->weight_fn = vw__weight;
        t->log_weight_fn = vw__log_weight;
        t->weight_range_fn = vw__weight_range;
        t->ctx = &s->ctx[i];
        t->has_focus = 1;
        vw_feature_bounds(f->kind, &f->target, t->focus_min, t->focus_max);
        t->focus_scale = s->ctx[i].a;
        t->focus_distance_fn = vw__kink_distance;
    }
    free(rot), free(fs), free(ft);
    *out =
        (vw_fieldset){.terms = s->terms, .count = n, .method = VW_SCALE_DISPLACEMENT, .storage = s};
    return 0;
}

static int vw__construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                         vw_error *err) {
    return vw_features_construct(params, ctx, out, err);
}

const vw_warp_class vw_warp_features = {
    .name = "features",
    .version = VW_WARP_CLASS_VERSION,
    .parse = vw__parse,
    .construct = vw__construct,
    .destroy_fields = vw_features_destroy_fields,
    .destroy_params = vw__destroy_params,
    .is_identity = vw__is_identity,
    .interpolate = vw_features_interpolate,
};
