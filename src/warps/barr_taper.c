/* Taper (contract; Barr 1984): with r = x − C, h = r·Â,
 *     F(x) = C + hÂ + (1 + R h)(r − hÂ),
 * the part of r across the axis scaled by 1 + R h. Where 1 + R h ≤ 0 nothing maps (the
 * map returns NaN there, so those output voxels are unresolved: background). In the
 * framework: one term whose transformation (Eq. 4) is the scaling across the axis line by
 * 1 + R h(x). Defined forward; the engine inverts it. */
#include "warps/barr.h"
#include "warps/warps.h"

#include <math.h>
#include <string.h>

/* T(x): x' ↦ C + ÂÂᵀ(x' − C) + k (I − ÂÂᵀ)(x' − C), k = 1 + R h(x) */
static void vw__transform(const void *ctx, const double x[3], vw_affine *T) {
    const vw_barr_params *p = ctx;
    double k = 1.0 + p->rate * vw_barr_height(p, x);
    if (!(k > 0.0)) k = NAN; /* nothing maps here */
    const double *a = p->axis;
    for (int r = 0; r < 3; ++r) {
        double c = p->origin[r];
        for (int q = 0; q < 3; ++q) {
            double aa = a[r] * a[q];
            T->m[r][q] = aa + k * ((r == q) - aa);
            c -= T->m[r][q] * p->origin[q];
        }
        T->m[r][3] = c;
    }
}

/* J = ÂÂᵀ + k (I − ÂÂᵀ) + R (r − hÂ) Âᵀ */
static void vw__jacobian(const vw_fieldset *f, const double x[3], double J[3][3]) {
    const vw_barr_params *p = f->self;
    double h = vw_barr_height(p, x), k = 1.0 + p->rate * h;
    const double *a = p->axis;
    for (int r = 0; r < 3; ++r) {
        double perp = x[r] - p->origin[r] - h * a[r];
        for (int q = 0; q < 3; ++q)
            J[r][q] = a[r] * a[q] + k * ((r == q) - a[r] * a[q]) + p->rate * perp * a[q];
    }
}

/* Toward the plane k = 1 + R h = 0 the inverse x⊥ = y⊥ / k has a pole (F preserves h, so
 * output points see the same k): a ball is sharp where it reaches within a few of its
 * diameters of the pole, as the feature weights are near their geometry (src/core/
 * sharpness.c). */
static int vw__near_sharp(const vw_fieldset *f, const double c[3], double radius) {
    const vw_barr_params *p = f->self;
    if (p->rate == 0.0) return 0;
    double gap = (1.0 + p->rate * vw_barr_height(p, c)) / fabs(p->rate) - radius;
    return gap <= 0.0 || 2.0 * radius > 4.0 * gap;
}

static const vw_fieldset_methods vw__methods = {.jacobian = vw__jacobian,
                                                .near_sharp = vw__near_sharp};

static int vw__construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                         vw_error *err) {
    const vw_barr_field *t = params;
    double h[8];
    if (vw_barr_volume_heights(&t->p, ctx, t->p.axis, h)) {
        int any = 0; /* 1 + R h is linear in x: its largest value is at a corner */
        for (int c = 0; c < 8; ++c)
            any |= 1.0 + t->p.rate * h[c] > 0.0;
        if (!any)
            return vw_fail(err, 2,
                           "%s.rate: the taper folds the whole volume (1 + rate * h <= 0 "
                           "everywhere in it: nothing would map)",
                           t->p.where);
    }
    return vw_barr_field_fieldset(t, vw__transform, &vw__methods, out, err);
}

static int vw__interpolate(const void *a, const void *b, double t, void **out, vw_error *err) {
    return vw_barr_interpolate(a, b, t, sizeof(vw_barr_field), 0, out, err);
}

const vw_warp_class vw_warp_taper = {
    .version = VW_WARP_CLASS_VERSION,
    .name = "taper",
    .parse = vw_barr_field_parse,
    .construct = vw__construct,
    .destroy_fields = vw_fieldset_free_storage,
    .destroy_params = vw_barr_destroy_params,
    .is_identity = vw_barr_is_identity,
    .interpolate = vw__interpolate,
};
