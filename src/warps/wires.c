/* "type": "wires": Singh and Fiume's wires (1998) as the framework frames them (Milliron et
 * al. 2002 §4.5), with the smooth variant of §5.3; defined forward (input -> output).
 *
 * One wire: a reference curve R and a deformed curve W over the same parameter u, radius
 * r, scale s, twist θ(u) and a falloff F(t) (1 at t = 0, 0 for t ≥ 1). At x, with p the
 * parameter of the point of R closest to x and f = F(|x − R(p)| / r):
 *     x_i = R(p) + f (W(p) − R(p)) + Q (x − R(p)),
 *     Q = Rot(R'×W', f φ) · Rot(R', f θ(p)) · (1 + (s − 1) f)
 * (φ the angle from R'(p) to W'(p)). Several wires combine as Singh–Fiume do: with
 * Δ_i = x_i − x, F(x) = x + Σ_i Δ_i |Δ_i|^m / Σ_i |Δ_i|^m — the framework's Eq. 3 with
 * T_i the wire's map at x (a transformation field) and weights w_i = |Δ_i|^m.
 *
 * The closest point jumps across R's medial axis, so the classic wire has a crease there.
 * "smooth": true (§5.3) replaces the closest point by a blend over the samples u_k of the
 * curve: Δ(x) = Σ_k ω_k Δ_k(x) / Σ_k ω_k, with Δ_k the wire's displacement taking
 * p = u_k and ω_k = ℓ_k F(|x − R(u_k)| / r)^4 (ℓ_k the sample's share of arc length),
 * which is as smooth as F. */
#include "warps/warps.h"

#include "core/rotation.h"
#include "core/vec3.h"
#include "warps/json_read.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { VW_MAX_WIRES = 1024, VW_MAX_WIRE_POINTS = 4096, VW_CR_SAMPLES = 16 };

typedef enum { VW_FALL_SMOOTH = 0, VW_FALL_LINEAR = 1, VW_FALL_GAUSS = 2 } vw__falloff_kind;

typedef struct vw__wire {
    int n;                     /* samples (polyline vertices) */
    double (*R)[3], (*W)[3];   /* the curves, sampled at the same parameters */
    double (*TR)[3], (*TW)[3]; /* unit tangents at the samples */
    double *len;               /* arc-length share of each sample (smooth variant) */
    double radius, scale, twist0, twist1;
    vw__falloff_kind falloff;
    double lo[3], hi[3]; /* bbox of R padded by r */
    double img_lo[3], img_hi[3];
} vw__wire;

typedef struct vw__wires {
    vw__wire *w;
    int count;
    double m;
    int smooth;
} vw__wires;

static double vw__fall(vw__falloff_kind k, double t) {
    if (t >= 1.0) return 0.0;
    if (t < 0.0) t = 0.0;
    switch (k) {
    case VW_FALL_LINEAR:
        return 1.0 - t;
    case VW_FALL_GAUSS: /* exp(−4t²), shifted and scaled to reach 0 at t = 1 */
        return (exp(-4.0 * t * t) - exp(-4.0)) / (1.0 - exp(-4.0));
    default:
        return (1.0 - t * t) * (1.0 - t * t); /* Singh–Fiume's (1 − t²)² */
    }
}

/* The wire's displacement at x for curve parameter (segment k, local s in [0, 1]). */
static void vw__displace(const vw__wire *w, int k, double s, double f, const double x[3],
                         double out[3]) {
    int k1 = k + 1 < w->n ? k + 1 : k;
    double R[3], W[3], tr[3], tw[3];
    for (int q = 0; q < 3; ++q) {
        R[q] = (1 - s) * w->R[k][q] + s * w->R[k1][q];
        W[q] = (1 - s) * w->W[k][q] + s * w->W[k1][q];
        tr[q] = (1 - s) * w->TR[k][q] + s * w->TR[k1][q];
        tw[q] = (1 - s) * w->TW[k][q] + s * w->TW[k1][q];
    }
    double u = w->n > 1 ? ((double)k + s) / (double)(w->n - 1) : 0.0;
    double theta = w->twist0 + (w->twist1 - w->twist0) * u;
    double axis[3], phi, rel[3], a[3], b[3], M1[3][3], M2[3][3];
    for (int q = 0; q < 3; ++q)
        rel[q] = (x[q] - R[q]) * (1.0 + (w->scale - 1.0) * f);
    double ntr = vw_norm(tr);
    if (ntr > 0.0 && theta != 0.0) {
        for (int q = 0; q < 3; ++q)
            axis[q] = tr[q] / ntr;
        vw_quat_to_matrix(vw_quat_from_axis_angle(axis, f * theta), M1);
        vw_mat3_apply(M1, rel, a);
    } else {
        memcpy(a, rel, sizeof a);
    }
    if (ntr > 0.0 && vw_norm(tw) > 0.0) {
        vw_quat_to_axis_angle(vw_quat_between(tr, tw), axis, &phi);
        vw_quat_to_matrix(vw_quat_from_axis_angle(axis, f * phi), M2);
        vw_mat3_apply(M2, a, b);
    } else {
        memcpy(b, a, sizeof b);
    }
    for (int q = 0; q < 3; ++q)
        out[q] = R[q] + f * (W[q] - R[q]) + b[q] - x[q];
}

/* closest point of the polyline R to x: segment and local parameter; returns distance */
static double vw__closest(const vw__wire *w, const double x[3], int *seg, double *sp) {
    double best = INFINITY;
    *seg = 0, *sp = 0.0;
    for (int k = 0; k + 1 < w->n || (w->n == 1 && k == 0); ++k) {
        int k1 = k + 1 < w->n ? k + 1 : k;
        double d[3], e[3];
        for (int q = 0; q < 3; ++q)
            d[q] = w->R[k1][q] - w->R[k][q], e[q] = x[q] - w->R[k][q];
        double dd = vw_dot(d, d), s = dd > 0.0 ? vw_dot(e, d) / dd : 0.0;
        s = s < 0.0 ? 0.0 : s > 1.0 ? 1.0 : s;
        double r[3] = {e[0] - s * d[0], e[1] - s * d[1], e[2] - s * d[2]}, dist = vw_norm(r);
        if (dist < best) best = dist, *seg = k, *sp = s;
        if (w->n == 1) break;
    }
    return best;
}

static int vw__outside(const vw__wire *w, const double x[3]) {
    for (int q = 0; q < 3; ++q)
        if (x[q] < w->lo[q] || x[q] > w->hi[q]) return 1;
    return 0;
}

static void vw__wire_delta(const vw__wires *p, const vw__wire *w, const double x[3],
                           double delta[3]) {
    delta[0] = delta[1] = delta[2] = 0.0;
    if (vw__outside(w, x)) return;
    if (!p->smooth) {
        int k;
        double s, d = vw__closest(w, x, &k, &s);
        double f = vw__fall(w->falloff, d / w->radius);
        if (f > 0.0) vw__displace(w, k, s, f, x, delta);
        return;
    }
    double sum = 0.0, acc[3] = {0, 0, 0};
    for (int k = 0; k < w->n; ++k) {
        double e[3] = {x[0] - w->R[k][0], x[1] - w->R[k][1], x[2] - w->R[k][2]};
        double f = vw__fall(w->falloff, vw_norm(e) / w->radius);
        if (!(f > 0.0)) continue;
        double om = w->len[k] * f * f * f * f, d[3];
        vw__displace(w, k, 0.0, f, x, d);
        for (int q = 0; q < 3; ++q)
            acc[q] += om * d[q];
        sum += om;
    }
    if (sum > 0.0)
        for (int q = 0; q < 3; ++q)
            delta[q] = acc[q] / sum;
}

static void vw__evaluate(const vw_fieldset *f, const double x[3], double out[3]) {
    const vw__wires *p = f->self;
    double acc[3] = {0, 0, 0}, wsum = 0.0;
    for (int i = 0; i < p->count; ++i) {
        double d[3];
        vw__wire_delta(p, &p->w[i], x, d);
        double n = vw_norm(d);
        if (!(n > 0.0)) continue;
        double wt = p->m == 1.0 ? n : pow(n, p->m);
        for (int q = 0; q < 3; ++q)
            acc[q] += wt * d[q];
        wsum += wt;
    }
    for (int q = 0; q < 3; ++q)
        out[q] = x[q] + (wsum > 0.0 && isfinite(wsum) ? acc[q] / wsum : 0.0);
}

/* F(x) is a convex blend of the wires' x_i: within the box and the hulls of the curves
 * padded by the scaled radius, for the wires whose reach meets the box */
static int vw__image_bounds(const vw_fieldset *f, const double lo[3], const double hi[3],
                            double out_lo[3], double out_hi[3]) {
    const vw__wires *p = f->self;
    memcpy(out_lo, lo, 3 * sizeof(double));
    memcpy(out_hi, hi, 3 * sizeof(double));
    for (int i = 0; i < p->count; ++i) {
        const vw__wire *w = &p->w[i];
        int meets = 1;
        for (int q = 0; q < 3; ++q)
            meets &= lo[q] <= w->hi[q] && hi[q] >= w->lo[q];
        if (!meets) continue;
        for (int q = 0; q < 3; ++q)
            out_lo[q] = fmin(out_lo[q], w->img_lo[q]), out_hi[q] = fmax(out_hi[q], w->img_hi[q]);
    }
    return 0;
}

/* Near a wire the map changes over the radius r (the falloff) and more abruptly across a
 * bent wire's medial axis (the classic closest point): a ball that reaches a wire's
 * influence (or its image) and is not small against r is refined without trusting the
 * check points, which can step over a pulled tip thinner than their spacing. */
static int vw__near_sharp(const vw_fieldset *f, const double c[3], double radius) {
    const vw__wires *p = f->self;
    for (int i = 0; i < p->count; ++i) {
        const vw__wire *w = &p->w[i];
        if (!(8.0 * radius > w->radius)) continue;
        int near = 1, near_image = 1;
        for (int q = 0; q < 3; ++q) {
            near &= c[q] + radius >= w->lo[q] && c[q] - radius <= w->hi[q];
            near_image &= c[q] + radius >= w->img_lo[q] && c[q] - radius <= w->img_hi[q];
        }
        if (near || near_image) return 1;
    }
    return 0;
}

static const vw_fieldset_methods vw__methods = {
    .evaluate = vw__evaluate, .near_sharp = vw__near_sharp, .image_bounds = vw__image_bounds};

/* ---- parsing ---------------------------------------------------------------------- */

static void vw__free_wire(vw__wire *w) {
    free(w->R), free(w->W), free(w->TR), free(w->TW), free(w->len);
}

static void vw__destroy_params(void *params) {
    vw__wires *p = params;
    if (!p) return;
    for (int i = 0; i < p->count; ++i)
        vw__free_wire(&p->w[i]);
    free(p->w);
    free(p);
}

static int vw__read_points(const json_t *obj, const char *key, const char *path, double (**out)[3],
                           int *n, vw_error *err) {
    const json_t *a;
    char apath[288], epath[320];
    if (vw_json_array_key(obj, key, path, VW_MAX_WIRE_POINTS, &a, err)) return 2;
    vw_json_path_key(apath, sizeof apath, path, key);
    *n = (int)json_array_size(a);
    if (*n < 2) return vw_json_fail(err, apath, "a wire curve needs 2 or more points");
    *out = malloc((size_t)*n * sizeof **out);
    if (!*out) return vw_fail(err, 1, "out of memory");
    for (int i = 0; i < *n; ++i)
        if (vw_json_vec3(json_array_get(a, (size_t)i),
                         vw_json_path_index(epath, sizeof epath, apath, (size_t)i), (*out)[i], err))
            return 2;
    return 0;
}

/* uniform Catmull–Rom through P (ends doubled), VW_CR_SAMPLES samples per span */
static double (*vw__catmull_rom(const double (*P)[3], int n, int *out_n))[3] {
    int m = (n - 1) * VW_CR_SAMPLES + 1;
    double(*S)[3] = malloc((size_t)m * sizeof *S);
    if (!S) return NULL;
    for (int k = 0; k + 1 < n; ++k) {
        const double *p0 = P[k > 0 ? k - 1 : 0], *p1 = P[k], *p2 = P[k + 1],
                     *p3 = P[k + 2 < n ? k + 2 : n - 1];
        for (int j = 0; j < VW_CR_SAMPLES; ++j) {
            double t = (double)j / VW_CR_SAMPLES, t2 = t * t, t3 = t2 * t;
            for (int q = 0; q < 3; ++q)
                S[k * VW_CR_SAMPLES + j][q] =
                    0.5 * (2 * p1[q] + (-p0[q] + p2[q]) * t +
                           (2 * p0[q] - 5 * p1[q] + 4 * p2[q] - p3[q]) * t2 +
                           (-p0[q] + 3 * p1[q] - 3 * p2[q] + p3[q]) * t3);
        }
    }
    memcpy(S[m - 1], P[n - 1], sizeof S[0]);
    *out_n = m;
    return S;
}

static int vw__tangents(const double (*P)[3], int n, double (*T)[3]) {
    for (int k = 0; k < n; ++k) {
        const double *a = P[k > 0 ? k - 1 : 0], *b = P[k + 1 < n ? k + 1 : n - 1];
        double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, l = vw_norm(d);
        if (!(l > 0.0)) return -1;
        for (int q = 0; q < 3; ++q)
            T[k][q] = d[q] / l;
    }
    return 0;
}

static int vw__parse_wire(const json_t *j, const char *path, vw__wire *w, vw_error *err) {
    static const char *const keys[] = {"reference", "deformed", "curve",   "radius", "scale",
                                       "twist",     "falloff",  "comment", NULL};
    static const char *const curves[] = {"polyline", "catmull-rom", NULL};
    static const char *const falls[] = {"smooth", "linear", "gaussian", NULL};
    char sub[320];
    int curve, fall, nr, nw;
    double(*R)[3] = NULL, (*W)[3] = NULL, one = 1.0;
    if (vw_json_expect_object(j, path, err) || vw_json_check_keys(j, path, keys, err) ||
        vw_json_choice_key(j, "curve", path, curves, 0, &curve, err) ||
        vw_json_choice_key(j, "falloff", path, falls, 0, &fall, err) ||
        vw_json_number_key(j, "radius", path, NULL, &w->radius, err) ||
        vw_json_number_key(j, "scale", path, &one, &w->scale, err))
        return 2;
    if (!(w->radius > 0.0))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "radius"), "must be > 0");
    w->falloff = (vw__falloff_kind)fall;
    const json_t *tw = json_object_get(j, "twist");
    vw_json_path_key(sub, sizeof sub, path, "twist");
    if (json_is_array(tw)) {
        if (json_array_size(tw) != 2)
            return vw_json_fail(err, sub, "expected a number or [start, end] (radians)");
        char e[340];
        if (vw_json_number(json_array_get(tw, 0), vw_json_path_index(e, sizeof e, sub, 0),
                           &w->twist0, err) ||
            vw_json_number(json_array_get(tw, 1), vw_json_path_index(e, sizeof e, sub, 1),
                           &w->twist1, err))
            return 2;
    } else {
        double zero = 0.0;
        if (vw_json_number_key(j, "twist", path, &zero, &w->twist0, err)) return 2;
        w->twist1 = w->twist0;
    }
    int rc = vw__read_points(j, "reference", path, &R, &nr, err);
    if (!rc) rc = vw__read_points(j, "deformed", path, &W, &nw, err);
    if (!rc && nr != nw)
        rc = vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "deformed"),
                          "%d points, but \"reference\" has %d (the same parameters)", nw, nr);
    if (!rc && curve == 1) {
        int m1 = 0, m2 = 0;
        double(*R2)[3] = vw__catmull_rom((const double(*)[3])R, nr, &m1);
        double(*W2)[3] = vw__catmull_rom((const double(*)[3])W, nw, &m2);
        free(R), free(W);
        R = R2, W = W2, nr = m1;
        if (!R || !W) rc = vw_fail(err, 1, "out of memory");
    }
    if (rc) {
        free(R), free(W);
        return rc;
    }
    w->R = R, w->W = W, w->n = nr;
    w->TR = malloc((size_t)nr * sizeof *w->TR);
    w->TW = malloc((size_t)nr * sizeof *w->TW);
    w->len = calloc((size_t)nr, sizeof *w->len);
    if (!w->TR || !w->TW || !w->len) return vw_fail(err, 1, "out of memory");
    if (vw__tangents((const double(*)[3])R, nr, w->TR) ||
        vw__tangents((const double(*)[3])W, nr, w->TW))
        return vw_json_fail(err, path, "a wire curve repeats a point (no tangent there)");
    double pad = w->radius, ipad = w->radius * fmax(1.0, fabs(w->scale));
    for (int q = 0; q < 3; ++q)
        w->lo[q] = w->img_lo[q] = INFINITY, w->hi[q] = w->img_hi[q] = -INFINITY;
    for (int k = 0; k < nr; ++k) {
        for (int q = 0; q < 3; ++q) {
            w->lo[q] = fmin(w->lo[q], R[k][q] - pad), w->hi[q] = fmax(w->hi[q], R[k][q] + pad);
            double a = fmin(R[k][q], W[k][q]), b = fmax(R[k][q], W[k][q]);
            w->img_lo[q] = fmin(w->img_lo[q], a - ipad),
            w->img_hi[q] = fmax(w->img_hi[q], b + ipad);
        }
        if (k + 1 < nr) {
            double d[3] = {R[k + 1][0] - R[k][0], R[k + 1][1] - R[k][1], R[k + 1][2] - R[k][2]};
            w->len[k] += 0.5 * vw_norm(d), w->len[k + 1] += 0.5 * vw_norm(d);
        }
    }
    return 0;
}

static int vw__parse(const json_t *json, const char *path, void **params, vw_error *err) {
    static const char *const keys[] = {"type", "wires", "m", "smooth", "comment", NULL};
    if (vw_json_check_keys(json, path, keys, err)) return 2;
    const json_t *list, *sm = json_object_get(json, "smooth");
    char sub[256], wpath[288];
    double two = 2.0;
    vw__wires *p = calloc(1, sizeof *p);
    if (!p) return vw_fail(err, 1, "out of memory");
    if (vw_json_array_key(json, "wires", path, VW_MAX_WIRES, &list, err) ||
        vw_json_number_key(json, "m", path, &two, &p->m, err)) {
        free(p);
        return 2;
    }
    if (!(p->m >= 0.0)) {
        free(p);
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "m"), "must be >= 0");
    }
    if (sm && !json_is_boolean(sm)) {
        free(p);
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "smooth"),
                            "expected true or false");
    }
    p->smooth = sm && json_is_true(sm);
    size_t n = json_array_size(list);
    p->w = calloc(n ? n : 1, sizeof *p->w);
    if (!p->w) {
        free(p);
        return vw_fail(err, 1, "out of memory");
    }
    vw_json_path_key(sub, sizeof sub, path, "wires");
    for (size_t i = 0; i < n; ++i) {
        p->count = (int)i + 1;
        if (vw__parse_wire(json_array_get(list, i), vw_json_path_index(wpath, sizeof wpath, sub, i),
                           &p->w[i], err)) {
            int code = err->code;
            vw__destroy_params(p);
            return code;
        }
    }
    p->count = (int)n;
    *params = p;
    return 0;
}

static int vw__construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                         vw_error *err) {
    (void)ctx, (void)err;
    *out = (vw_fieldset){.count = 0,
                         .method = VW_SCALE_DISPLACEMENT,
                         .direction = VW_DEFINES_FORWARD,
                         .methods = &vw__methods,
                         .self = params};
    return 0;
}

static int vw__is_identity(const void *params) {
    const vw__wires *p = params;
    for (int i = 0; i < p->count; ++i) {
        const vw__wire *w = &p->w[i];
        if (w->scale != 1.0 || w->twist0 != 0.0 || w->twist1 != 0.0 ||
            memcmp(w->R, w->W, (size_t)w->n * sizeof *w->R) != 0)
            return 0;
    }
    return 1;
}

const vw_warp_class vw_warp_wires = {
    .name = "wires",
    .version = VW_WARP_CLASS_VERSION,
    .parse = vw__parse,
    .construct = vw__construct,
    .destroy_fields = NULL,
    .destroy_params = vw__destroy_params,
    .is_identity = vw__is_identity,
};
