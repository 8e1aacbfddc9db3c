/* Bend (Barr 1984): {"type": "bend", "origin": C, "axis": Â, "toward": N̂, "rate": k,
 * "range": [h0, h1]} bends the axis line, inside h ∈ [h0, h1], into a circular arc of
 * radius ρ = 1/k whose centre lies at C + ρN̂ (N̂ is made perpendicular to Â); beyond the
 * range the ends continue straight along the arc's tangents. With h = (x − C)·Â, z = (x −
 * C)·N̂, the third coordinate along Â × N̂ unchanged, ĥ = clamp(h, h0, h1), θ = k ĥ:
 *     F(x) = C + ρN̂ + (ρ − z)(sin θ Â − cos θ N̂) + (h − ĥ)(cos θ Â + sin θ N̂) + b-part
 * so the neutral line z = 0 keeps its length (arc length ρθ = ĥ) and k → 0 is the
 * identity. Points beyond the centre of curvature (k z ≥ 1) are turned inside out: the
 * map folds there, and --stats counts them. Defined forward (a whole-set evaluate); the
 * engine inverts it. */
#include "warps/barr.h"

#include "warps/json_read.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* F at x and, where J is not NULL, its Jacobian. With g = 1 − kz inside the range and 1
 * beyond it (where θ is that end's, and the rest h − ĥ runs along its tangent):
 *     ∂F/∂h = g (cos θ Â + sin θ N̂),  ∂F/∂z = −sin θ Â + cos θ N̂,
 * and the part along Â × N̂ is carried unchanged, so
 *     J = ∂F/∂h Âᵀ + ∂F/∂z N̂ᵀ + (I − ÂÂᵀ − N̂N̂ᵀ). */
static void vw__bend_at(const vw_barr_params *p, const double x[3], double out[3], double J[3][3]) {
    const double *A = p->axis, *N = p->toward;
    double d[3] = {x[0] - p->origin[0], x[1] - p->origin[1], x[2] - p->origin[2]};
    double h = d[0] * A[0] + d[1] * A[1] + d[2] * A[2], z = d[0] * N[0] + d[1] * N[1] + d[2] * N[2];
    double hc = fmin(fmax(h, p->range[0]), p->range[1]), k = p->rate, th = k * hc;
    double s = sin(th), c = cos(th);
    /* (ρ − z) sin θ and ρ − (ρ − z) cos θ, written to stay exact as k → 0 */
    double along = k == 0.0 ? hc : (1.0 - k * z) * (s / k);
    double across = z * c + (k == 0.0 ? 0.0 : (1.0 - c) / k);
    double rest = h - hc;
    for (int q = 0; q < 3; ++q) {
        double b = d[q] - h * A[q] - z * N[q]; /* the part along Â × N̂ */
        out[q] = p->origin[q] + (along + rest * c) * A[q] + (across + rest * s) * N[q] + b;
    }
    if (!J) return;
    double g = h == hc ? 1.0 - k * z : 1.0;
    for (int r = 0; r < 3; ++r) {
        double dh = g * (c * A[r] + s * N[r]), dz = -s * A[r] + c * N[r];
        for (int q = 0; q < 3; ++q)
            J[r][q] = dh * A[q] + dz * N[q] + (r == q) - A[r] * A[q] - N[r] * N[q];
    }
}

/* One finite end of the range, as near_sharp reads it (vw__near_sharp): the unit tangent
 * t = cos θe Â + sin θe N̂ and radial n̂e = sin θe Â − cos θe N̂ at θe = k he, sin θe / k
 * and (1 − cos θe) / k. */
typedef struct vw__bend_end {
    double tangent[3], radial[3], shift, lift;
} vw__bend_end;

/* A bend's fields: its params, the sampler's tolerance (world), which says how strong a
 * kink the error check can be left with, and the ends of the range where F has one. */
typedef struct vw__bend_set {
    const vw_barr_params *p;
    double tolerance; /* 0: every kink is sharp */
    int ends;         /* finite ends (none for k = 0: the identity) */
    vw__bend_end end[2];
    int closed_form; /* vw__bend_inverse applies (vw__closed_form_holds) */
} vw__bend_set;

static const vw_barr_params *vw__params(const vw_fieldset *f) {
    return ((const vw__bend_set *)f->self)->p;
}

static void vw__bend(const vw_fieldset *f, const double x[3], double out[3]) {
    vw__bend_at(vw__params(f), x, out, NULL);
}

static void vw__bend_jacobian(const vw_fieldset *f, const double x[3], double J[3][3]) {
    double out[3];
    vw__bend_at(vw__params(f), x, out, J);
}

static void vw__bend_both(const vw_fieldset *f, const double x[3], double out[3], double J[3][3]) {
    vw__bend_at(vw__params(f), x, out, J);
}

/* F is not differentiable across the ends of the range, except on the neutral line: inside,
 * dF/dh = (1 − kz)(cos θ Â + sin θ N̂); beyond, the tangent cos θ Â + sin θ N̂ alone. The
 * kink's image is the plane through the centre of curvature P = C + ρN̂ normal to the end's
 * tangent t = cos θe Â + sin θe N̂ (θe = k he); (y − P)·t = (y − C)·t − sin θe / k, which
 * tends to (y − C)·Â − he as k → 0. A ball that reaches it is sharp (refined down to exact
 * evaluations, src/core/sharpness.c), unless the kink is too weak to matter there: the
 * slope jumps by g = |k z| at a point of the plane whose preimage has coordinate z, and
 * z = (1 − cos θe)/k − (y − C)·n̂e with n̂e = sin θe Â − cos θe N̂ (the plane's points are
 * P + (ρ − z) n̂e + the part along Â × N̂), within 2r of the centre's over the ball. As for
 * the FFD's faces (ffd.c), a ball with K r <= tolerance, K = g / (1 − g), is left to the
 * error check. */
static int vw__near_sharp(const vw_fieldset *f, const double c[3], double radius) {
    const vw__bend_set *set = f->self;
    const vw_barr_params *p = set->p;
    for (int e = 0; e < set->ends; ++e) {
        const vw__bend_end *end = &set->end[e];
        double along = 0.0, radial = 0.0;
        for (int q = 0; q < 3; ++q) {
            along += (c[q] - p->origin[q]) * end->tangent[q];
            radial += (c[q] - p->origin[q]) * end->radial[q];
        }
        if (fabs(along - end->shift) > radius) continue;
        double g = fabs(p->rate) * (fabs(end->lift - radial) + 2.0 * radius);
        if (!(g < 1.0) || g / (1.0 - g) * radius > set->tolerance) return 1;
    }
    return 0;
}

/* F⁻¹ in closed form. With e = y − C, H = e·Â, Z = e·N̂ and P = C + ρN̂ the centre of
 * curvature, the kink planes split the output: beyond end e's plane, (y − P)·t_e > 0 past
 * the upper end or < 0 before the lower one (the s of near_sharp: (y − C)·t_e − sin θe/k),
 * the preimage runs straight along that end's tangent,
 *     h = he + (y − P)·t_e,   z = (1 − cos θe)/k − e·n̂e;
 * between them F − P = (1 − kz)/k (sin θ Â − cos θ N̂), so kH = (1 − kz) sin θ and
 * 1 − kZ = (1 − kz) cos θ:
 *     θ = atan2(kH, 1 − kZ),  h = θ/k,
 *     z = (1 − √(1 + ε))/k = −(kH² − 2Z + kZ²) / (1 + √(1 + ε)),  ε = (kH)² − 2kZ + (kZ)²
 * (the second form exact as k → 0). The preimage must have 1 − kz > 0 (else it lies
 * beyond the centre of curvature, folded: -1, Newton). Unique there: the three regions'
 * images are disjoint when the bent part turns by less than π (vw__closed_form_holds). */
static int vw__bend_inverse(const vw_fieldset *f, const double y[3], double x[3]) {
    const vw__bend_set *set = f->self;
    if (!set->closed_form) return -1;
    const vw_barr_params *p = set->p;
    const double *A = p->axis, *N = p->toward, k = p->rate;
    double e[3] = {y[0] - p->origin[0], y[1] - p->origin[1], y[2] - p->origin[2]};
    double H = e[0] * A[0] + e[1] * A[1] + e[2] * A[2], Z = e[0] * N[0] + e[1] * N[1] + e[2] * N[2];
    double h = 0.0, z = 0.0;
    int beyond = -1;
    for (int end = 0; end < 2; ++end) {
        const vw__bend_end *t = &set->end[end];
        double s = e[0] * t->tangent[0] + e[1] * t->tangent[1] + e[2] * t->tangent[2] - t->shift;
        if (end == 0 ? s < 0.0 : s > 0.0) {
            beyond = end;
            h = p->range[end] + s;
            z = t->lift - (e[0] * t->radial[0] + e[1] * t->radial[1] + e[2] * t->radial[2]);
        }
    }
    if (beyond < 0) {
        double kh = k * H, kz = k * Z, eps = kh * kh - 2.0 * kz + kz * kz;
        h = atan2(kh, 1.0 - kz) / k;
        z = -(k * H * H - 2.0 * Z + k * Z * Z) / (1.0 + sqrt(1.0 + eps));
        if (!(h >= p->range[0] && h <= p->range[1])) return -1; /* rounding at a plane */
    }
    if (!(1.0 - k * z > 0.0)) return -1;
    for (int q = 0; q < 3; ++q)
        x[q] = p->origin[q] + h * A[q] + z * N[q] + (e[q] - H * A[q] - Z * N[q]);
    return 0;
}

/* vw__bend_inverse holds where every point of the volume (the ctx's box) lies before the
 * centre of curvature (k z < 1: nothing folds, so no output point has a second, folded
 * preimage in the volume), the range is finite and turns the axis by less than π either
 * way from h = 0 (θ = atan2(...) does not wrap). Else the engine keeps to Newton. */
static int vw__closed_form_holds(const vw_barr_params *p, const vw_construct_ctx *ctx) {
    const double kHalfTurn = 3.14159265358979323846;
    double z[8];
    if (p->rate == 0.0 || !isfinite(p->range[0]) || !isfinite(p->range[1])) return 0;
    if (!(fabs(p->rate * p->range[0]) < kHalfTurn && fabs(p->rate * p->range[1]) < kHalfTurn))
        return 0;
    if (!vw_barr_volume_heights(p, ctx, p->toward, z)) return 0;
    for (int c = 0; c < 8; ++c)
        if (!(p->rate * z[c] < 1.0)) return 0;
    return 1;
}

static const vw_fieldset_methods vw__methods = {.evaluate = vw__bend,
                                                .jacobian = vw__bend_jacobian,
                                                .near_sharp = vw__near_sharp,
                                                .evaluate_jacobian = vw__bend_both,
                                                .inverse = vw__bend_inverse};

static int vw__parse(const json_t *json, const char *path, void **params, vw_error *err) {
    static const char *const extra[] = {"toward", "range", NULL};
    vw_barr_params *p = calloc(1, sizeof *p);
    if (!p) return vw_fail(err, 1, "out of memory");
    char sub[96], el[128];
    int rc = vw_barr_parse(json, path, extra, p, err);
    if (!rc) rc = vw_json_vec3_key(json, "toward", path, p->toward, err);
    if (!rc) {
        double t =
            p->toward[0] * p->axis[0] + p->toward[1] * p->axis[1] + p->toward[2] * p->axis[2];
        for (int q = 0; q < 3; ++q)
            p->toward[q] -= t * p->axis[q];
        double n = sqrt(p->toward[0] * p->toward[0] + p->toward[1] * p->toward[1] +
                        p->toward[2] * p->toward[2]);
        if (!(n > 1e-9))
            rc = vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "toward"),
                              "must not be parallel to the axis (the bend needs a direction)");
        else
            for (int q = 0; q < 3; ++q)
                p->toward[q] /= n;
    }
    p->range[0] = -INFINITY, p->range[1] = INFINITY;
    const json_t *range = json_object_get(json, "range");
    if (!rc && range) {
        vw_json_path_key(sub, sizeof sub, path, "range");
        if (!json_is_array(range) || json_array_size(range) != 2)
            rc = vw_json_fail(err, sub, "expected [h0, h1], the bent part of the axis");
        for (size_t i = 0; i < 2 && !rc; ++i)
            rc = vw_json_number(json_array_get(range, i), vw_json_path_index(el, sizeof el, sub, i),
                                &p->range[i], err);
        if (!rc && !(p->range[0] <= p->range[1]))
            rc = vw_json_fail(err, sub, "h0 must not exceed h1");
    }
    if (rc) {
        free(p);
        return rc;
    }
    *params = p;
    return 0;
}

static int vw__construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                         vw_error *err) {
    const vw_barr_params *p = params;
    double z[8];
    if (p->rate != 0.0 && vw_barr_volume_heights(p, ctx, p->toward, z)) {
        int any = 0; /* k z is linear in x: its smallest value is at a corner */
        for (int c = 0; c < 8; ++c)
            any |= p->rate * z[c] < 1.0;
        if (!any)
            return vw_fail(err, 2,
                           "%s.rate: the bend folds the whole volume (every point lies beyond "
                           "the centre of curvature, rate * z >= 1)",
                           p->where);
    }
    vw__bend_set *set = calloc(1, sizeof *set);
    if (!set) return vw_fail(err, 1, "out of memory");
    set->p = p;
    /* the sampler's tolerance (world): four times what the fields may cost themselves */
    set->tolerance = VW_CTX_HAS(ctx, tolerance) && ctx->tolerance > 0 ? 4.0 * ctx->tolerance : 0.0;
    for (int e = 0; e < 2 && p->rate != 0.0; ++e) {
        double k = p->rate, th = k * p->range[e];
        if (!isfinite(p->range[e])) continue;
        vw__bend_end *end = &set->end[set->ends++];
        for (int q = 0; q < 3; ++q) {
            end->tangent[q] = cos(th) * p->axis[q] + sin(th) * p->toward[q];
            end->radial[q] = sin(th) * p->axis[q] - cos(th) * p->toward[q];
        }
        end->shift = sin(th) / k, end->lift = (1.0 - cos(th)) / k;
    }
    set->closed_form = vw__closed_form_holds(p, ctx);
    *out = (vw_fieldset){.method = VW_SCALE_DISPLACEMENT,
                         .direction = VW_DEFINES_FORWARD,
                         .methods = &vw__methods,
                         .storage = set,
                         .self = set};
    return 0;
}

static void vw__destroy_fields(vw_fieldset *f) {
    free(f->storage);
    f->storage = NULL;
}

static int vw__interpolate(const void *a, const void *b, double t, void **out, vw_error *err) {
    return vw_barr_interpolate(a, b, t, sizeof(vw_barr_params), 0, out, err);
}

const vw_warp_class vw_warp_bend = {
    .version = VW_WARP_CLASS_VERSION,
    .name = "bend",
    .parse = vw__parse,
    .construct = vw__construct,
    .destroy_fields = vw__destroy_fields,
    .destroy_params = vw_barr_destroy_params,
    .is_identity = vw_barr_is_identity,
    .interpolate = vw__interpolate,
};
