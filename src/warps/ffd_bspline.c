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
 * inwards), where the B-splines have linear precision.
 *
 * The set also has a whole-set evaluate and an exact Jacobian that walk the 4·4·4
 * neighbourhood of x directly: the same sum as the terms (a unit test compares them),
 * without the index's visits, and J = I + Σ ∇w_ijk ⊗ (T_ijk(x) − x) + w_ijk (A_ijk − I)
 * (the complement's T is the identity, so it adds nothing) instead of finite differences
 * inside every Newton step. */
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
        if (!(fabs(uvw[a]) < 1e9)) return 1.0;
        double s = 0.0;
        int first = (int)floor(uvw[a]) - 1;
        for (int i = first; i <= first + 3; ++i)
            if (i >= 0 && i < t->lattice->count[a]) s += vw__cubic(uvw[a] - i);
        prod *= s;
    }
    return fmax(0.0, 1.0 - prod);
}

static double vw__cubic_slope(double t) {
    double a = fabs(t), s = t < 0.0 ? -1.0 : 1.0;
    if (a < 1.0) return s * (-12.0 * a + 9.0 * a * a) / 6.0;
    if (a < 2.0) return s * -3.0 * (2.0 - a) * (2.0 - a) / 6.0;
    return 0.0;
}

/* F(x) = x + Σ w (T(x) − x) over the neighbourhood, and J if non-NULL. */
static void vw__neighbourhood(const vw_fieldset *f, const double x[3], double out[3],
                              double J[3][3]) {
    const vw__bspline_storage *s = f->storage;
    const vw_ffd_lattice *l = s->ctx[0].lattice;
    double uvw[3], b[3][4], db[3][4];
    int first[3];
    vw__lattice_coords(l, x, uvw);
    if (!(fabs(uvw[0]) < 1e9 && fabs(uvw[1]) < 1e9 && fabs(uvw[2]) < 1e9)) {
        memmove(out, x, 3 * sizeof(double)); /* far beyond every control point (or NaN) */
        if (J)
            for (int q = 0; q < 3; ++q)
                for (int c = 0; c < 3; ++c)
                    J[q][c] = q == c;
        return;
    }
    for (int a = 0; a < 3; ++a) {
        first[a] = (int)floor(uvw[a]) - 1;
        for (int i = 0; i < 4; ++i) {
            double t = uvw[a] - (first[a] + i);
            b[a][i] = vw__cubic(t), db[a][i] = vw__cubic_slope(t) * (l->count[a] - 1);
        }
    }
    double acc[3] = {0, 0, 0}, G[3][3] = {{0}}; /* G: Σ (T(x) − x) ⊗ ∇_uvw-scaled w */
    double A[3][3] = {{0}};                     /* Σ w (A − I) */
    for (int i = 0; i < 4; ++i) {
        int gi = first[0] + i;
        if (gi < 0 || gi >= l->count[0] || b[0][i] == 0.0) continue;
        for (int j = 0; j < 4; ++j) {
            int gj = first[1] + j;
            if (gj < 0 || gj >= l->count[1] || b[1][j] == 0.0) continue;
            for (int k = 0; k < 4; ++k) {
                int gk = first[2] + k;
                if (gk < 0 || gk >= l->count[2]) continue;
                const vw_term *t = &s->terms[vw_ffd_index(l, gi, gj, gk)];
                double w = b[0][i] * b[1][j] * b[2][k], tx[3], d[3];
                vw_affine_apply(&t->transform, x, tx);
                for (int q = 0; q < 3; ++q)
                    d[q] = tx[q] - x[q], acc[q] += w * d[q];
                if (!J) continue;
                double g[3] = {db[0][i] * b[1][j] * b[2][k], b[0][i] * db[1][j] * b[2][k],
                               b[0][i] * b[1][j] * db[2][k]};
                for (int q = 0; q < 3; ++q)
                    for (int c = 0; c < 3; ++c) {
                        G[q][c] += d[q] * g[c];
                        A[q][c] += w * (t->transform.m[q][c] - (q == c));
                    }
            }
        }
    }
    for (int q = 0; q < 3; ++q)
        out[q] = x[q] + acc[q];
    if (!J) return;
    vw_mat3_mul(G, l->Binv, J); /* ∇_x w = Binvᵀ ∇_str w */
    for (int q = 0; q < 3; ++q)
        for (int c = 0; c < 3; ++c)
            J[q][c] += A[q][c] + (q == c);
}

static void vw__evaluate(const vw_fieldset *f, const double x[3], double out[3]) {
    vw__neighbourhood(f, x, out, NULL);
}

static void vw__jacobian(const vw_fieldset *f, const double x[3], double J[3][3]) {
    double out[3];
    vw__neighbourhood(f, x, out, J);
}

static const vw_fieldset_methods vw__methods = {.evaluate = vw__evaluate, .jacobian = vw__jacobian};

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
                         .direction = VW_DEFINES_FORWARD,
                         .methods = &vw__methods};
    return 0;
}

void vw_ffd_bspline_destroy(vw_fieldset *f) {
    vw__bspline_storage *s = f->storage;
    if (s) free(s->terms), free(s->ctx);
    free(s);
    memset(f, 0, sizeof *f);
}
