/* Twist (contract; Barr 1984): F(x) = C + Rot(Â, R·h)(x − C), h = (x − C)·Â, R in radians
 * per world unit, right-handed about Â. In the framework it is one term whose
 * transformation varies with the point (Eq. 4): T(x) the rotation by R·h(x) about the
 * axis line, weight 1, so D = T(x)(x). Defined forward; the engine inverts it. */
#include "warps/barr.h"
#include "warps/warps.h"

#include "core/rotation.h"

#include <math.h>
#include <string.h>

static void vw__rotation(const vw_barr_params *p, double angle, double R[3][3]) {
    double c = cos(angle), s = sin(angle), t = 1.0 - c;
    const double *a = p->axis;
    R[0][0] = c + a[0] * a[0] * t, R[0][1] = a[0] * a[1] * t - a[2] * s;
    R[0][2] = a[0] * a[2] * t + a[1] * s;
    R[1][0] = a[1] * a[0] * t + a[2] * s, R[1][1] = c + a[1] * a[1] * t;
    R[1][2] = a[1] * a[2] * t - a[0] * s;
    R[2][0] = a[2] * a[0] * t - a[1] * s, R[2][1] = a[2] * a[1] * t + a[0] * s;
    R[2][2] = c + a[2] * a[2] * t;
}

/* T(x): x' ↦ C + Rot(Â, R h(x)) (x' − C) */
static void vw__transform(const void *ctx, const double x[3], vw_affine *T) {
    const vw_barr_params *p = ctx;
    double R[3][3];
    vw__rotation(p, p->rate * vw_barr_height(p, x), R);
    for (int r = 0; r < 3; ++r) {
        double c = p->origin[r];
        for (int q = 0; q < 3; ++q) {
            T->m[r][q] = R[r][q];
            c -= R[r][q] * p->origin[q];
        }
        T->m[r][3] = c;
    }
}

/* J = Rot + R (Â × Rot (x − C)) Âᵀ: the rotation, plus the turn of the angle with h. */
static void vw__jacobian(const vw_fieldset *f, const double x[3], double J[3][3]) {
    const vw_barr_params *p = f->self;
    double R[3][3], d[3] = {x[0] - p->origin[0], x[1] - p->origin[1], x[2] - p->origin[2]}, rd[3];
    vw__rotation(p, p->rate * vw_barr_height(p, x), R);
    vw_mat3_apply(R, d, rd);
    const double *a = p->axis;
    double cr[3] = {a[1] * rd[2] - a[2] * rd[1], a[2] * rd[0] - a[0] * rd[2],
                    a[0] * rd[1] - a[1] * rd[0]};
    for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q)
            J[r][q] = R[r][q] + p->rate * cr[r] * a[q];
}

static const vw_fieldset_methods vw__methods = {.jacobian = vw__jacobian};

static int vw__construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                         vw_error *err) {
    (void)ctx;
    return vw_barr_field_fieldset(params, vw__transform, &vw__methods, out, err);
}

static int vw__interpolate(const void *a, const void *b, double t, void **out, vw_error *err) {
    return vw_barr_interpolate(a, b, t, sizeof(vw_barr_field), 1, out, err);
}

const vw_warp_class vw_warp_twist = {
    .version = VW_WARP_CLASS_VERSION,
    .name = "twist",
    .parse = vw_barr_field_parse,
    .construct = vw__construct,
    .destroy_fields = vw_fieldset_free_storage,
    .destroy_params = vw_barr_destroy_params,
    .is_identity = vw_barr_is_identity,
    .interpolate = vw__interpolate,
};
