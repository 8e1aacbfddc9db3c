/* The B-spline FFD as the framework's terms (Milliron et al. 2002 §4.2): control point ijk
 * is a term with T_ijk(x) = P'_ijk + A_ijk (x − P_ijk) and weight
 * N(u − i) N(v − j) N(w − k), where (u, v, w) = ((L−1)s, (M−1)t, (N−1)r) are lattice
 * coordinates and N the uniform cubic B-spline (support |t| < 2). Each term has compact
 * support — the two lattice cells around its point — so the core's index makes an
 * evaluation visit the 4·4·4 = 64 terms that reach x, not all L·M·N.
 *
 * The weights sum to one only where all 64 neighbours exist; one more term, the identity
 * with weight 1 − Σ N_i N_j N_k = 1 − S_u S_v S_w (the sum is separable), makes Eq. 3's
 * normalisation exact everywhere: F(x) = x + Σ N_i N_j N_k (T_ijk(x) − x). So F is C²,
 * equals x where no control point reaches (two cells beyond the lattice), and reproduces
 * an affine image of the rest lattice exactly in its interior (one cell from the border
 * inwards), where the B-splines have linear precision. */
#include "warps/ffd.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct vw__bspline_term {
    const vw_ffd_lattice *lattice;
    int ijk[3];
} vw__bspline_term;

typedef struct vw__bspline_storage {
    vw_term *terms;
    vw__bspline_term *ctx;
} vw__bspline_storage;

/* The uniform cubic B-spline centred on 0. */
static double vw__cubic(double t) {
    t = fabs(t);
    if (t < 1.0) return (4.0 - 6.0 * t * t + 3.0 * t * t * t) / 6.0;
    if (t < 2.0) return (2.0 - t) * (2.0 - t) * (2.0 - t) / 6.0;
    return 0.0;
}

static void vw__lattice_coords(const vw_ffd_lattice *l, const double x[3], double uvw[3]) {
    vw_ffd_local(l, x, uvw);
    for (int a = 0; a < 3; ++a)
        uvw[a] *= l->count[a] - 1;
}

static double vw__weight(const void *ctx, const double x[3]) {
    const vw__bspline_term *t = ctx;
    double uvw[3];
    vw__lattice_coords(t->lattice, x, uvw);
    return vw__cubic(uvw[0] - t->ijk[0]) * vw__cubic(uvw[1] - t->ijk[1]) *
           vw__cubic(uvw[2] - t->ijk[2]);
}

/* 1 − S_u S_v S_w: the identity's share where the lattice's terms do not sum to one. */
static double vw__complement(const void *ctx, const double x[3]) {
    const vw__bspline_term *t = ctx;
    double uvw[3], prod = 1.0;
    vw__lattice_coords(t->lattice, x, uvw);
    for (int a = 0; a < 3 && prod > 0.0; ++a) {
        double s = 0.0;
        int first = (int)floor(uvw[a]) - 1;
        for (int i = first; i <= first + 3; ++i)
            if (i >= 0 && i < t->lattice->count[a]) s += vw__cubic(uvw[a] - i);
        prod *= s;
    }
    return fmax(0.0, 1.0 - prod);
}

/* T_ijk as an affine map: x ↦ A x + (P' − A P). */
static vw_affine vw__term_transform(const vw_ffd_lattice *l, int n, const double P[3]) {
    vw_affine T = vw_affine_identity();
    for (int r = 0; r < 3; ++r) {
        double c = l->points[n][r];
        for (int q = 0; q < 3; ++q) {
            double a = l->frames ? l->frames[n][r][q] : (double)(r == q);
            T.m[r][q] = a;
            c -= a * P[q];
        }
        T.m[r][3] = c;
    }
    return T;
}

/* World bbox of the lattice-coordinate box [i−2, i+2] × [j−2, j+2] × [k−2, k+2]. */
static void vw__support(const vw_ffd_lattice *l, const int ijk[3], double lo[3], double hi[3]) {
    for (int q = 0; q < 3; ++q)
        lo[q] = INFINITY, hi[q] = -INFINITY;
    for (int c = 0; c < 8; ++c) {
        double f[3], p[3];
        for (int a = 0; a < 3; ++a)
            f[a] = (ijk[a] + (((c >> a) & 1) ? 2.0 : -2.0)) / (l->count[a] - 1);
        for (int r = 0; r < 3; ++r)
            p[r] = l->origin[r] + l->B[r][0] * f[0] + l->B[r][1] * f[1] + l->B[r][2] * f[2];
        for (int q = 0; q < 3; ++q)
            lo[q] = fmin(lo[q], p[q]), hi[q] = fmax(hi[q], p[q]);
    }
}

int vw_ffd_bspline_construct(const vw_ffd_params *p, vw_fieldset *out, vw_error *err) {
    const vw_ffd_lattice *l = &p->lattice;
    int n = l->count[0] * l->count[1] * l->count[2];
    vw__bspline_storage *s = calloc(1, sizeof *s);
    if (s) {
        s->terms = calloc((size_t)n + 1, sizeof *s->terms);
        s->ctx = calloc((size_t)n + 1, sizeof *s->ctx);
    }
    if (!s || !s->terms || !s->ctx) {
        if (s) free(s->terms), free(s->ctx);
        free(s);
        return vw_fail(err, 1, "out of memory for %d lattice terms", n);
    }
    for (int i = 0; i < l->count[0]; ++i)
        for (int j = 0; j < l->count[1]; ++j)
            for (int k = 0; k < l->count[2]; ++k) {
                int m = vw_ffd_index(l, i, j, k);
                double P[3];
                vw_ffd_rest_point(l, i, j, k, P);
                s->ctx[m] = (vw__bspline_term){l, {i, j, k}};
                vw_term *t = &s->terms[m];
                t->transform = vw__term_transform(l, m, P);
                t->strength = 1.0;
                t->weight_fn = vw__weight;
                t->ctx = &s->ctx[m];
                t->has_support = 1;
                vw__support(l, s->ctx[m].ijk, t->support_min, t->support_max);
            }
    s->ctx[n] = (vw__bspline_term){l, {0, 0, 0}};
    s->terms[n] = (vw_term){.transform = vw_affine_identity(),
                            .strength = 1.0,
                            .weight_fn = vw__complement,
                            .ctx = &s->ctx[n]};
    *out = (vw_fieldset){.terms = s->terms,
                         .count = n + 1,
                         .method = VW_SCALE_DISPLACEMENT,
                         .storage = s,
                         .direction = VW_DEFINES_FORWARD};
    return 0;
}

void vw_ffd_bspline_destroy(vw_fieldset *f) {
    vw__bspline_storage *s = f->storage;
    if (s) free(s->terms), free(s->ctx);
    free(s);
    memset(f, 0, sizeof *f);
}
