/* The FFD warp: {"type": "ffd", "basis": "bernstein" | "bspline", "lattice": {"origin": C,
 * "u": U, "v": V, "w": W, "count": [L, M, N]}, "points": [P'...], "frames": [A...]}.
 *
 * In the framework's terms (Milliron et al. 2002 §4.2) the Bernstein FFD is one term per
 * control point: T_ijk the translation P'_ijk − P_ijk (with frames, the affine map
 * x ↦ P'_ijk + A_ijk (x − P_ijk), §5.1), weight the Bernstein product B_i(s)B_j(t)B_k(r),
 * strength 1. The weights sum to one and reproduce linear functions, so Eq. 3 is
 * F(x) = Σ B_i B_j B_k P'_ijk — which this file evaluates as one tensor product (a
 * whole-set evaluate) with its exact Jacobian, instead of L·M·N separate terms. */
#include "warps/ffd.h"

#include "warps/json_read.h"
#include "warps/warps.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Bernstein polynomials of degree above ~30 cancel catastrophically, and every point of
 * the lattice reaches every x: 32 per axis and 8192 points in all. */
enum { VW_BERNSTEIN_MAX = 32, VW_BERNSTEIN_MAX_POINTS = 8192, VW_BSPLINE_MAX = 512 };

void vw_ffd_term_apply(const vw_ffd_lattice *l, int n, const double P[3], const double x[3],
                       double out[3]) {
    if (!l->frames) {
        for (int q = 0; q < 3; ++q)
            out[q] = l->points[n][q] + (x[q] - P[q]);
        return;
    }
    double d[3] = {x[0] - P[0], x[1] - P[1], x[2] - P[2]}, ad[3];
    vw_mat3_apply(l->frames[n], d, ad);
    for (int q = 0; q < 3; ++q)
        out[q] = l->points[n][q] + ad[q];
}

/* Bernstein polynomials of degree n at s, b[i] = C(n,i) s^i (1−s)^(n−i), by the
 * de Casteljau recurrence, and their derivatives db[i] = n (B_{i−1}^{n−1} − B_i^{n−1}). */
static void vw__bernstein(int n, double s, double *b, double *db) {
    double lower[VW_BERNSTEIN_MAX];
    b[0] = 1.0;
    for (int d = 1; d <= n; ++d) {
        if (d == n) memcpy(lower, b, (size_t)n * sizeof *b);
        b[d] = s * b[d - 1];
        for (int i = d - 1; i > 0; --i)
            b[i] = (1.0 - s) * b[i] + s * b[i - 1];
        b[0] = (1.0 - s) * b[0];
    }
    for (int i = 0; i <= n; ++i)
        db[i] = n * ((i > 0 ? lower[i - 1] : 0.0) - (i < n ? lower[i] : 0.0));
}

static int vw__inside(const double str[3]) {
    return str[0] >= 0.0 && str[0] <= 1.0 && str[1] >= 0.0 && str[1] <= 1.0 && str[2] >= 0.0 &&
           str[2] <= 1.0;
}

/* Σ B_i(s) B_j(t) B_k(r) P'_ijk and, if G, its derivatives in s, t, r (G's columns), for
 * a lattice without frames, summed axis by axis (over k for each row of points, then j,
 * then i: 6 multiply-adds per point with the derivatives, 3 without, instead of a weight
 * product per point). b, db: the three axes' Bernstein values and derivatives. */
static void vw__bernstein_sum(const vw_ffd_lattice *l, const double (*b)[VW_BERNSTEIN_MAX + 1],
                              const double (*db)[VW_BERNSTEIN_MAX + 1], double F[3],
                              double G[3][3]) {
    const int M = l->count[1], N = l->count[2];
    const double(*row)[3] = (const double(*)[3])l->points;
    for (int i = 0; i < l->count[0]; ++i) {
        double Fi[3] = {0, 0, 0}, Ti[3] = {0, 0, 0}, Ri[3] = {0, 0, 0}; /* Σ_j of S, dS/dt, dS/dr */
        for (int j = 0; j < M; ++j, row += N) {
            double S[3] = {0, 0, 0}, Sr[3] = {0, 0, 0}; /* Σ_k B_k P', Σ_k B_k' P' */
            for (int k = 0; k < N; ++k)
                for (int q = 0; q < 3; ++q)
                    S[q] += b[2][k] * row[k][q];
            if (G)
                for (int k = 0; k < N; ++k)
                    for (int q = 0; q < 3; ++q)
                        Sr[q] += db[2][k] * row[k][q];
            for (int q = 0; q < 3; ++q) {
                Fi[q] += b[1][j] * S[q];
                Ti[q] += db[1][j] * S[q];
                Ri[q] += b[1][j] * Sr[q];
            }
        }
        for (int q = 0; q < 3; ++q) {
            F[q] += b[0][i] * Fi[q];
            if (!G) continue;
            G[q][0] += db[0][i] * Fi[q];
            G[q][1] += b[0][i] * Ti[q];
            G[q][2] += b[0][i] * Ri[q];
        }
    }
}

/* F(x) and, if J is non-NULL, dF/dx, for the Bernstein lattice. */
static void vw__bernstein_map(const vw_ffd_lattice *l, const double x[3], double out[3],
                              double J[3][3]) {
    double str[3];
    vw_ffd_local(l, x, str);
    if (!vw__inside(str)) {
        memmove(out, x, 3 * sizeof(double));
        if (J)
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    J[a][b] = a == b;
        return;
    }
    double b[3][VW_BERNSTEIN_MAX + 1], db[3][VW_BERNSTEIN_MAX + 1];
    for (int a = 0; a < 3; ++a)
        vw__bernstein(l->count[a] - 1, str[a], b[a], db[a]);
    double F[3] = {0, 0, 0}, G[3][3] = {{0}}; /* G columns: dF/ds, dF/dt, dF/dr */
    if (!l->frames) {
        vw__bernstein_sum(l, b, db, F, J ? G : NULL);
        memcpy(out, F, sizeof F);
        if (J) vw_mat3_mul(G, l->Binv, J); /* d(s,t,r)/dx = Binv */
        return;
    }
    double Asum[3][3] = {{0}};
    for (int i = 0; i < l->count[0]; ++i)
        for (int j = 0; j < l->count[1]; ++j)
            for (int k = 0; k < l->count[2]; ++k) {
                int n = vw_ffd_index(l, i, j, k);
                double t[3];
                if (l->frames) {
                    double P[3];
                    vw_ffd_rest_point(l, i, j, k, P);
                    vw_ffd_term_apply(l, n, P, x, t);
                } else {
                    memcpy(t, l->points[n], sizeof t);
                }
                double w = b[0][i] * b[1][j] * b[2][k];
                for (int q = 0; q < 3; ++q)
                    F[q] += w * t[q];
                if (!J) continue;
                double g[3] = {db[0][i] * b[1][j] * b[2][k], b[0][i] * db[1][j] * b[2][k],
                               b[0][i] * b[1][j] * db[2][k]};
                for (int q = 0; q < 3; ++q)
                    for (int c = 0; c < 3; ++c)
                        G[q][c] += t[q] * g[c];
                if (l->frames)
                    for (int q = 0; q < 3; ++q)
                        for (int c = 0; c < 3; ++c)
                            Asum[q][c] += w * l->frames[n][q][c];
            }
    memcpy(out, F, sizeof F);
    if (!J) return;
    vw_mat3_mul(G, l->Binv, J); /* d(s,t,r)/dx = Binv */
    for (int q = 0; q < 3; ++q)
        for (int c = 0; c < 3; ++c)
            J[q][c] += Asum[q][c];
}

/* What the Bernstein set keeps beside its lattice: where its map is not smooth. F is a
 * polynomial inside the lattice and the identity outside, so the map the engine samples
 * (F⁻¹) may have a kink or a jump only on the lattice's boundary ∂L and on its image
 * F(∂L). On the face s = 0 only the i = 0 terms are nonzero, so F(face) lies in the box of
 * that face's terms over its corners: T_0jk(c) = P'_0jk + A_0jk (c − P_0jk), or P'_0jk
 * without frames (the Bézier patch of the face's points): a moved face.
 *
 * A face whose points are all at rest (no frames) is its own image, and F is continuous
 * across it: F⁻¹ has a kink there, of strength K = |J⁻¹ − I| ≤ k / (1 − k) with
 * k = |J − I| just inside. There J − I = (∂F/∂s − U) ⊗ ∇s (the tangential derivatives
 * are the identity's) and ∂F/∂s = n Σ B_j B_k (P'_1jk − P'_0jk) on the face s = 0, so
 * k ≤ n |∇s| max_jk |P'_1jk − P_1jk|: the next layer's largest move (the face s = 1
 * likewise). Trilinear interpolation across a kink of strength K is off by at most K d / 2
 * over a cube of diagonal d (D minus one of its linear parts is (K/2)-Lipschitz, as for
 * the tets' faces); the sampler interpolates the half-size cubes of a ball of radius r,
 * of diagonal r, so a ball with r ≤ tolerance / K (half the tolerance for the kink, the
 * rest for the polynomial's curvature, which the check points follow) is not sharp. */
typedef struct vw__bernstein_set {
    const vw_ffd_lattice *l;
    double row_norm[3];                  /* |row a of Binv| = |∇s_a| */
    int face_moved[6];                   /* face 2a (s_a = 0) and 2a + 1 (s_a = 1) */
    double face_lo[6][3], face_hi[6][3]; /* moved: a box holding F of that face */
    double kink_radius[6];               /* unmoved: balls up to this radius interpolate */
} vw__bernstein_set;

static void vw__bernstein_evaluate(const vw_fieldset *f, const double p[3], double out[3]) {
    const vw__bernstein_set *b = f->self;
    vw__bernstein_map(b->l, p, out, NULL);
}

static void vw__bernstein_jacobian(const vw_fieldset *f, const double p[3], double J[3][3]) {
    const vw__bernstein_set *b = f->self;
    double out[3];
    vw__bernstein_map(b->l, p, out, J);
}

static void vw__bernstein_both(const vw_fieldset *f, const double p[3], double out[3],
                               double J[3][3]) {
    const vw__bernstein_set *b = f->self;
    vw__bernstein_map(b->l, p, out, J);
}

/* The lattice indices (i, j, k) of face `face`'s m-th point. */
static void vw__face_point(const vw_ffd_lattice *l, int face, int m, int ijk[3]) {
    int a = face / 2, b = (a + 1) % 3, c = (a + 2) % 3;
    ijk[a] = face % 2 ? l->count[a] - 1 : 0;
    ijk[b] = m / l->count[c];
    ijk[c] = m % l->count[c];
}

static int vw__face_points(const vw_ffd_lattice *l, int face) {
    return l->count[(face / 2 + 1) % 3] * l->count[(face / 2 + 2) % 3];
}

static void vw__face_image(vw__bernstein_set *set, int face) {
    const vw_ffd_lattice *l = set->l;
    int a = face / 2, b = (a + 1) % 3, c = (a + 2) % 3;
    double *lo = set->face_lo[face], *hi = set->face_hi[face];
    for (int q = 0; q < 3; ++q)
        lo[q] = INFINITY, hi[q] = -INFINITY;
    set->face_moved[face] = l->frames != NULL;
    for (int m = 0; m < vw__face_points(l, face); ++m) {
        int ijk[3], corner[3];
        vw__face_point(l, face, m, ijk);
        int id = vw_ffd_index(l, ijk[0], ijk[1], ijk[2]);
        double P[3];
        vw_ffd_rest_point(l, ijk[0], ijk[1], ijk[2], P);
        for (int q = 0; q < 3; ++q)
            if (l->points[id][q] != P[q]) set->face_moved[face] = 1;
        for (int k = 0; k < (l->frames ? 4 : 0); ++k) { /* the face's corners (frames only) */
            double x[3], t[3];
            corner[a] = ijk[a];
            corner[b] = (k & 1) ? l->count[b] - 1 : 0;
            corner[c] = (k & 2) ? l->count[c] - 1 : 0;
            vw_ffd_rest_point(l, corner[0], corner[1], corner[2], x);
            vw_ffd_term_apply(l, id, P, x, t);
            for (int q = 0; q < 3; ++q)
                lo[q] = fmin(lo[q], t[q]), hi[q] = fmax(hi[q], t[q]);
        }
        if (!l->frames)
            for (int q = 0; q < 3; ++q) /* the translation's image is the point itself */
                lo[q] = fmin(lo[q], l->points[id][q]), hi[q] = fmax(hi[q], l->points[id][q]);
    }
}

/* k of the comment above for an unmoved face: n |∇s| times the next layer's largest move. */
static double vw__face_kink(const vw__bernstein_set *set, int face) {
    const vw_ffd_lattice *l = set->l;
    int a = face / 2, n = l->count[a] - 1;
    double most = 0.0;
    for (int m = 0; m < vw__face_points(l, face); ++m) {
        int ijk[3];
        vw__face_point(l, face, m, ijk);
        ijk[a] = face % 2 ? n - 1 : 1;
        double P[3];
        vw_ffd_rest_point(l, ijk[0], ijk[1], ijk[2], P);
        const double *Q = l->points[vw_ffd_index(l, ijk[0], ijk[1], ijk[2])];
        double d[3] = {Q[0] - P[0], Q[1] - P[1], Q[2] - P[2]};
        most = fmax(most, sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
    }
    return n * most * set->row_norm[a];
}

/* Sharp where the ball may reach a moved face or its image, or an unmoved face with a ball
 * too large for its kink. Inside the lattice F is a polynomial the 27 points follow. */
static int vw__bernstein_near_sharp(const vw_fieldset *f, const double centre[3], double radius) {
    const vw__bernstein_set *set = f->self;
    double str[3], lo[3], hi[3];
    vw_ffd_local(set->l, centre, str);
    int overlaps = 1; /* the ball's local box meets the unit cube */
    for (int a = 0; a < 3; ++a) {
        lo[a] = str[a] - radius * set->row_norm[a], hi[a] = str[a] + radius * set->row_norm[a];
        overlaps &= lo[a] <= 1.0 && hi[a] >= 0.0;
    }
    for (int face = 0; overlaps && face < 6; ++face) {
        double side = face % 2; /* the face is s_a = side */
        if (lo[face / 2] <= side && hi[face / 2] >= side &&
            (set->face_moved[face] || radius > set->kink_radius[face]))
            return 1;
    }
    for (int face = 0; face < 6; ++face) {
        if (!set->face_moved[face]) continue;
        double d2 = 0.0;
        for (int q = 0; q < 3; ++q) {
            double e = fmax(set->face_lo[face][q] - centre[q], centre[q] - set->face_hi[face][q]);
            if (e > 0.0) d2 += e * e;
        }
        if (d2 <= radius * radius) return 1;
    }
    return 0;
}

/* F(box) lies in box ∪ hull(P'): inside the lattice F is a convex combination of the
 * P'_ijk, outside it the identity. With frames the terms move with x: unknown here. */
static int vw__bernstein_image(const vw_fieldset *f, const double lo[3], const double hi[3],
                               double out_lo[3], double out_hi[3]) {
    const vw_ffd_lattice *l = ((const vw__bernstein_set *)f->self)->l;
    if (l->frames) return -1;
    memcpy(out_lo, lo, 3 * sizeof(double));
    memcpy(out_hi, hi, 3 * sizeof(double));
    int n = l->count[0] * l->count[1] * l->count[2];
    for (int i = 0; i < n; ++i)
        for (int q = 0; q < 3; ++q)
            out_lo[q] = fmin(out_lo[q], l->points[i][q]),
            out_hi[q] = fmax(out_hi[q], l->points[i][q]);
    return 0;
}

static const vw_fieldset_methods vw__bernstein_methods = {
    .evaluate = vw__bernstein_evaluate,
    .jacobian = vw__bernstein_jacobian,
    .near_sharp = vw__bernstein_near_sharp,
    .evaluate_jacobian = vw__bernstein_both,
    .image_bounds = vw__bernstein_image,
};

/* ---- the class ------------------------------------------------------------------- */

static void vw__destroy_params(void *params) {
    vw_ffd_params *p = params;
    if (p) vw_ffd_lattice_free(&p->lattice);
    free(p);
}

static int vw__parse(const json_t *json, const char *path, void **params, vw_error *err) {
    static const char *const keys[] = {"type",   "basis",   "lattice", "points",
                                       "frames", "comment", NULL};
    static const char *const bases[] = {"bernstein", "bspline", NULL};
    int basis;
    if (vw_json_check_keys(json, path, keys, err) ||
        vw_json_choice_key(json, "basis", path, bases, 0, &basis, err))
        return 2;
    vw_ffd_params *p = calloc(1, sizeof *p);
    if (!p) return vw_fail(err, 1, "out of memory");
    p->basis = (vw_ffd_basis)basis;
    int rc = vw_ffd_lattice_parse(json, path,
                                  basis == VW_FFD_BERNSTEIN ? VW_BERNSTEIN_MAX : VW_BSPLINE_MAX,
                                  &p->lattice, err);
    if (!rc && basis == VW_FFD_BERNSTEIN &&
        p->lattice.count[0] * p->lattice.count[1] * p->lattice.count[2] > VW_BERNSTEIN_MAX_POINTS) {
        char sub[96];
        vw_json_path_key(sub, sizeof sub, path, "lattice");
        rc = vw_json_fail(err, sub,
                          "a Bernstein lattice of at most %d control points (every one reaches "
                          "every point); \"basis\": \"bspline\" takes larger ones",
                          VW_BERNSTEIN_MAX_POINTS);
        vw_ffd_lattice_free(&p->lattice);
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
    const vw_ffd_params *p = params;
    if (p->basis == VW_FFD_BSPLINE) return vw_ffd_bspline_construct(p, out, err);
    /* the sampler's tolerance (world): four times what the fields may cost themselves */
    double tol = VW_CTX_HAS(ctx, tolerance) && ctx->tolerance > 0 ? 4.0 * ctx->tolerance : 0.0;
    vw__bernstein_set *set = calloc(1, sizeof *set);
    if (!set) return vw_fail(err, 1, "out of memory");
    set->l = &p->lattice;
    for (int a = 0; a < 3; ++a)
        set->row_norm[a] = sqrt(p->lattice.Binv[a][0] * p->lattice.Binv[a][0] +
                                p->lattice.Binv[a][1] * p->lattice.Binv[a][1] +
                                p->lattice.Binv[a][2] * p->lattice.Binv[a][2]);
    for (int face = 0; face < 6; ++face) {
        vw__face_image(set, face);
        double k = set->face_moved[face] ? INFINITY : vw__face_kink(set, face);
        double K = k < 1.0 ? k / (1.0 - k) : INFINITY;
        set->kink_radius[face] = K > 0.0 ? tol / K : INFINITY;
    }
    *out = (vw_fieldset){.method = VW_SCALE_DISPLACEMENT,
                         .direction = VW_DEFINES_FORWARD,
                         .methods = &vw__bernstein_methods,
                         .storage = set,
                         .self = set};
    return 0;
}

static void vw__destroy_fields(vw_fieldset *f) {
    if (f->count > 0)
        vw_ffd_bspline_destroy(f);
    else
        free(f->storage); /* the Bernstein set */
}

/* Moves nothing: every P' equals its P and every frame is the identity. */
static int vw__is_identity(const void *params) {
    const vw_ffd_lattice *l = &((const vw_ffd_params *)params)->lattice;
    for (int i = 0; i < l->count[0]; ++i)
        for (int j = 0; j < l->count[1]; ++j)
            for (int k = 0; k < l->count[2]; ++k) {
                int n = vw_ffd_index(l, i, j, k);
                double P[3];
                vw_ffd_rest_point(l, i, j, k, P);
                for (int q = 0; q < 3; ++q)
                    if (fabs(l->points[n][q] - P[q]) > 1e-12 * (1.0 + fabs(P[q]))) return 0;
                if (l->frames)
                    for (int a = 0; a < 3; ++a)
                        for (int b = 0; b < 3; ++b)
                            if (l->frames[n][a][b] != (a == b)) return 0;
            }
    return 1;
}

/* Morph: the control points (and frames) interpolated linearly on the same lattice. A NULL
 * start is the rest lattice (the identity); an FFD has no reverse FFD, so a NULL end is
 * refused and the morph undoes the warp with "invert" (framework.h). */
static int vw__interpolate(const void *pa, const void *pb, double t, void **out, vw_error *err) {
    const vw_ffd_params *a = pa, *b = pb;
    *out = NULL;
    if (!b) return vw_fail(err, 2, "an ffd has no reverse ffd (undone with \"invert\" instead)");
    if (!a) a = b; /* the same lattice; its points replaced by the rest points below */
    if (a->basis != b->basis || !vw_ffd_lattice_compatible(&a->lattice, &b->lattice))
        return vw_fail(err, 2,
                       "ffd warps interpolate only between the same rest lattice (origin, u, v, "
                       "w, count, basis, frames or none)");
    vw_ffd_params *p = calloc(1, sizeof *p);
    if (!p || vw_ffd_lattice_copy(&a->lattice, &p->lattice)) {
        free(p);
        return vw_fail(err, 1, "out of memory");
    }
    p->basis = a->basis;
    int n = a->lattice.count[0] * a->lattice.count[1] * a->lattice.count[2];
    const int from_rest = pa == NULL;
    for (int i = 0; i < n; ++i) {
        double rest[3];
        const int *c3 = a->lattice.count;
        vw_ffd_rest_point(&a->lattice, i / (c3[1] * c3[2]), (i / c3[2]) % c3[1], i % c3[2], rest);
        for (int q = 0; q < 3; ++q) {
            double from = from_rest ? rest[q] : a->lattice.points[i][q];
            p->lattice.points[i][q] =
                t >= 1.0 ? b->lattice.points[i][q] : (1.0 - t) * from + t * b->lattice.points[i][q];
            if (p->lattice.frames)
                for (int c = 0; c < 3; ++c) {
                    double f0 = from_rest ? (double)(q == c) : a->lattice.frames[i][q][c];
                    p->lattice.frames[i][q][c] =
                        t >= 1.0 ? b->lattice.frames[i][q][c]
                                 : (1.0 - t) * f0 + t * b->lattice.frames[i][q][c];
                }
        }
    }
    *out = p;
    return 0;
}

const vw_warp_class vw_warp_ffd = {
    .version = VW_WARP_CLASS_VERSION,
    .name = "ffd",
    .parse = vw__parse,
    .construct = vw__construct,
    .destroy_fields = vw__destroy_fields,
    .destroy_params = vw__destroy_params,
    .is_identity = vw__is_identity,
    .interpolate = vw__interpolate,
};
