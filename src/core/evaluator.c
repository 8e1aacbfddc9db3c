/* The evaluator of Eq. 3 (Milliron et al. 2002): D(y) = Σ ŵ_i (s_i · T_i)(y). */
#include "core/framework.h"

#include <math.h>
#include <string.h>

static double vw__strength(const vw_term *t, const double y[3]) {
    return t->strength_fn ? t->strength_fn(t->ctx, y) : t->strength;
}

/* acc += w · s_i · (T_i(y) − y): the displacement form of one term (§3.3) */
static void vw__accumulate(const vw_fieldset *f, const vw_term *t, double w, const double y[3],
                           double acc[3]) {
    double s = vw__strength(t, y), ty[3];
    if (f->method == VW_SCALE_COMPOSITION && s != 1.0) {
        vw_affine st = vw_affine_scaled(&t->transform, s, VW_SCALE_COMPOSITION);
        vw_affine_apply(&st, y, ty);
        s = 1.0;
    } else {
        vw_affine_apply(&t->transform, y, ty);
    }
    for (int k = 0; k < 3; ++k)
        acc[k] += w * s * (ty[k] - y[k]);
}

static int vw__has_log_weights(const vw_fieldset *f) {
    for (int i = 0; i < f->count; ++i)
        if (!f->terms[i].log_weight_fn) return 0;
    return f->count > 0;
}

/* Eq. 3 with every w_i rescaled by exp(−max_j ln w_j): the same ŵ_i, no overflow. */
static double vw__accumulate_log(const vw_fieldset *f, const double y[3], double acc[3]) {
    double top = -INFINITY, wsum = 0.0;
    for (int i = 0; i < f->count; ++i)
        top = fmax(top, f->terms[i].log_weight_fn(f->terms[i].ctx, y));
    if (!isfinite(top)) return 0.0;
    for (int i = 0; i < f->count; ++i) {
        const vw_term *t = &f->terms[i];
        double w = exp(t->log_weight_fn(t->ctx, y) - top);
        if (!(w > 0.0)) continue;
        vw__accumulate(f, t, w, y, acc);
        wsum += w;
    }
    return wsum;
}

void vw_fieldset_evaluate(const vw_fieldset *f, const double y[3], double x[3]) {
    double acc[3] = {0.0, 0.0, 0.0}, wsum = 0.0;
    for (int i = 0; i < f->count; ++i) {
        const vw_term *t = &f->terms[i];
        double w = t->weight_fn ? t->weight_fn(t->ctx, y) : 1.0;
        if (!(w > 0.0)) continue;
        vw__accumulate(f, t, w, y, acc);
        wsum += w;
    }
    if (!(wsum > 0.0 && wsum < INFINITY) && vw__has_log_weights(f)) {
        acc[0] = acc[1] = acc[2] = 0.0;
        wsum = vw__accumulate_log(f, y, acc);
    }
    if (!(wsum > 0.0 && wsum < INFINITY)) { /* zero total weight: the identity */
        memmove(x, y, 3 * sizeof(double));
        return;
    }
    for (int k = 0; k < 3; ++k)
        x[k] = y[k] + acc[k] / wsum;
}

int vw_fieldset_as_affine(const vw_fieldset *f, vw_affine *out) {
    if (f->count == 0) {
        *out = vw_affine_identity();
        return 1;
    }
    for (int i = 0; i < f->count; ++i)
        if (f->terms[i].strength_fn) return 0;
    int same = 1;
    for (int i = 1; i < f->count && same; ++i)
        same = memcmp(&f->terms[i].transform, &f->terms[0].transform, sizeof(vw_affine)) == 0 &&
               f->terms[i].strength == f->terms[0].strength;
    if (!same && !(f->count == 1 && f->terms[0].weight_fn == NULL)) return 0;
    *out = vw_affine_scaled(&f->terms[0].transform, f->terms[0].strength, f->method);
    return 1;
}
