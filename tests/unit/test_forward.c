/* Warps defined forward (src/warps/ffd*.c, barr_*.c) and the engine's inversion of them
 * (src/core/inverse.c, stack.c): each inverse-mapped point x must satisfy F(x) = y for
 * the warp's own forward definition, re-derived here from the contract's formulas; an
 * FFD whose control points are an affine image of the rest lattice is that affine map;
 * "invert": true gives the true inverse; "space": "bbox" conjugates by the box's map. */
#include "test_util.h"

#include "core/bvh.h"
#include "core/inverse.h"

#include <stdio.h>
#include <string.h>

static double dist(const double a[3], const double b[3]) {
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                (a[2] - b[2]) * (a[2] - b[2]));
}

/* A 3x3x3 Bernstein lattice on [-1, 1]^3 whose points are M P + t (printed into json). */
static void affine_lattice_scene(char *buf, size_t n, const char *basis, const double M[3][4],
                                 int count) {
    int len = snprintf(buf, n,
                       "{\"voxwarp\":1,\"warps\":[{\"type\":\"ffd\",\"basis\":\"%s\","
                       "\"lattice\":{\"origin\":[-1,-1,-1],\"u\":[2,0,0],\"v\":[0,2,0],"
                       "\"w\":[0,0,2],\"count\":[%d,%d,%d]},\"points\":[",
                       basis, count, count, count);
    for (int i = 0; i < count; ++i)
        for (int j = 0; j < count; ++j)
            for (int k = 0; k < count; ++k) {
                double P[3] = {-1 + 2.0 * i / (count - 1), -1 + 2.0 * j / (count - 1),
                               -1 + 2.0 * k / (count - 1)},
                       Q[3];
                for (int r = 0; r < 3; ++r)
                    Q[r] = M[r][0] * P[0] + M[r][1] * P[1] + M[r][2] * P[2] + M[r][3];
                len += snprintf(buf + len, n - (size_t)len, "%s[%.17g,%.17g,%.17g]",
                                i + j + k ? "," : "", Q[0], Q[1], Q[2]);
            }
    snprintf(buf + len, n - (size_t)len, "]}]}");
}

static const double shear[3][4] = {
    {1.1, 0.2, 0.0, 0.05}, {0.0, 0.9, 0.1, -0.1}, {0.1, 0.0, 1.05, 0.02}};

/* The inverse of an FFD made from an affine lattice is the affine map's inverse. */
static void check_affine_lattice(const char *basis, int count, double inner) {
    static char json[1 << 16];
    affine_lattice_scene(json, sizeof json, basis, shear, count);
    vw_scene scene;
    vw_stack stack;
    tu_build(json, 0.01, &scene, &stack);
    vw_affine fwd, inv;
    memcpy(fwd.m, shear, sizeof fwd.m);
    assert_int_equal(vw_affine_invert(&fwd, &inv), 0);
    uint64_t seed = 7;
    double worst = 0.0;
    for (int n = 0; n < 300; ++n) {
        double x[3] = {tu_rand(&seed, -inner, inner), tu_rand(&seed, -inner, inner),
                       tu_rand(&seed, -inner, inner)},
               y[3], got[3], want[3];
        vw_affine_apply(&fwd, x, y);
        assert_int_equal(vw_stack_evaluate_ex(&stack, y, NULL, got, NULL), 0);
        vw_affine_apply(&inv, y, want);
        worst = fmax(worst, dist(got, want));
    }
    printf("%s %d^3, affine lattice: max |x - M^-1 y| = %.3g\n", basis, count, worst);
    assert_true(worst < 1e-6);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

static void test_ffd_affine_lattice(void **state) {
    (void)state;
    /* y = M x stays inside the lattice: outside it F is the identity, so a y outside has
     * itself as a second preimage (the contract's F is discontinuous at the border) */
    check_affine_lattice("bernstein", 3, 0.7);
    check_affine_lattice("bernstein", 5, 0.7);
    /* B-splines reproduce linear maps one cell inside the border: 6 points, cells of 0.4 */
    check_affine_lattice("bspline", 6, 0.5);
}

/* The B-spline FFD's whole-set evaluate (its 4x4x4 neighbourhood) equals Eq. 3 over its
 * terms found through the core's support index, and its Jacobian equals differences. */
static void test_bspline_terms(void **state) {
    (void)state;
    static char json[1 << 16];
    affine_lattice_scene(json, sizeof json, "bspline", shear, 5);
    /* perturb: a smooth non-affine lattice (the scene's points, then moved by sin) */
    vw_scene scene;
    vw_stack stack;
    tu_build(json, 0.01, &scene, &stack);
    vw_fieldset *f = &stack.levels[0].fields;
    uint64_t seed = 21;
    for (int n = 0; n < f->count - 1; ++n)
        f->terms[n].transform.m[1][3] += 0.1 * sin(3.0 * n);
    double worst = 0.0, worst_j = 0.0;
    for (int n = 0; n < 300; ++n) {
        double x[3] = {tu_rand(&seed, -2, 2), tu_rand(&seed, -2, 2), tu_rand(&seed, -2, 2)}, a[3],
               b[3], J[3][3], h = 1e-6;
        vw_fieldset_evaluate(f, x, a);
        vw_fieldset_evaluate_terms(f, x, b);
        worst = fmax(worst, dist(a, b));
        f->methods->jacobian(f, x, J);
        for (int c = 0; c < 3; ++c) {
            double p[3] = {x[0], x[1], x[2]}, m[3] = {x[0], x[1], x[2]}, fp[3], fm[3];
            p[c] += h, m[c] -= h;
            vw_fieldset_evaluate(f, p, fp);
            vw_fieldset_evaluate(f, m, fm);
            for (int r = 0; r < 3; ++r)
                worst_j = fmax(worst_j, fabs(J[r][c] - (fp[r] - fm[r]) / (2 * h)));
        }
    }
    printf("bspline: whole-set vs terms %.3g, Jacobian vs differences %.3g\n", worst, worst_j);
    assert_true(worst < 1e-12);
    assert_true(worst_j < 1e-6);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* Contract: F(x) = Σ B B B P' inside the lattice, x outside. Every solved x maps to y. */
static double bernstein(int n, int i, double s) {
    double c = 1.0;
    for (int k = 1; k <= i; ++k)
        c = c * (n - i + k) / k;
    return c * pow(s, i) * pow(1 - s, n - i);
}

static void test_ffd_inverse_satisfies_forward(void **state) {
    (void)state;
    const char *json =
        "{\"voxwarp\":1,\"warps\":[{\"type\":\"ffd\",\"lattice\":{\"origin\":[0,0,0],"
        "\"u\":[1,0,0],\"v\":[0,1,0],\"w\":[0,0,1],\"count\":[2,2,3]},\"points\":["
        "[0,0,0],[0,0,0.5],[0,0,1],[0,1,0],[0.1,1.2,0.5],[0,1,1],"
        "[1,0,0],[1.2,0.1,0.6],[1,0,1],[1,1,0],[1.3,1.3,0.4],[1,1,1]]}]}";
    vw_scene scene;
    vw_stack stack;
    tu_build(json, 0.01, &scene, &stack);
    const double P[12][3] = {/* the points above, index (i·M + j)·N + k */
                             {0, 0, 0},       {0, 0, 0.5}, {0, 0, 1},       {0, 1, 0},
                             {0.1, 1.2, 0.5}, {0, 1, 1},   {1, 0, 0},       {1.2, 0.1, 0.6},
                             {1, 0, 1},       {1, 1, 0},   {1.3, 1.3, 0.4}, {1, 1, 1}};
    uint64_t seed = 3;
    vw_stack_eval e;
    vw_stack_eval_init(&e);
    double worst = 0.0;
    for (int n = 0; n < 400; ++n) {
        double y[3] = {tu_rand(&seed, 0.05, 1.1), tu_rand(&seed, 0.05, 1.1),
                       tu_rand(&seed, 0.05, 0.95)},
               x[3], F[3] = {0, 0, 0};
        assert_int_equal(vw_stack_evaluate_ex(&stack, y, NULL, x, &e), 0);
        int inside = x[0] >= 0 && x[0] <= 1 && x[1] >= 0 && x[1] <= 1 && x[2] >= 0 && x[2] <= 1;
        if (!inside) {
            memcpy(F, x, sizeof F);
        } else {
            for (int i = 0; i < 2; ++i)
                for (int j = 0; j < 2; ++j)
                    for (int k = 0; k < 3; ++k) {
                        double w =
                            bernstein(1, i, x[0]) * bernstein(1, j, x[1]) * bernstein(2, k, x[2]);
                        for (int q = 0; q < 3; ++q)
                            F[q] += w * P[(i * 2 + j) * 3 + k][q];
                    }
        }
        worst = fmax(worst, dist(F, y));
    }
    printf("ffd 2x2x3: max |F(x) - y| = %.3g (world; tolerance 1e-5 x 0.01); %llu solves\n", worst,
           (unsigned long long)e.solves);
    assert_true(worst <= 1e-6);
    assert_int_equal(e.unresolved, 0);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* Twist and taper against the contract's formulas; the taper's far side has no preimage. */
/* A 4x4x4 Bernstein lattice on [0, 1]^3, its inner 2x2x2 points moved by `inner` and its
 * point (0, 0, 0) by `corner`, built with a fields' tolerance of 0.001 (the sampler's:
 * 0.004). */
static void near_sharp_lattice(const double inner[3], const double corner[3], vw_scene *scene,
                               vw_stack *stack) {
    static char json[1 << 14];
    int len = snprintf(json, sizeof json,
                       "{\"voxwarp\":1,\"warps\":[{\"type\":\"ffd\",\"lattice\":{\"origin\":"
                       "[0,0,0],\"u\":[1,0,0],\"v\":[0,1,0],\"w\":[0,0,1],\"count\":[4,4,4]},"
                       "\"points\":[");
    for (int n = 0; n < 64; ++n) {
        int ijk[3] = {n / 16, (n / 4) % 4, n % 4}, in = 1;
        double P[3];
        for (int q = 0; q < 3; ++q)
            P[q] = ijk[q] / 3.0, in &= ijk[q] == 1 || ijk[q] == 2;
        for (int q = 0; q < 3; ++q)
            P[q] += in ? inner[q] : n == 0 ? corner[q] : 0.0;
        len += snprintf(json + len, sizeof json - (size_t)len, "%s[%.17g,%.17g,%.17g]",
                        n ? "," : "", P[0], P[1], P[2]);
    }
    snprintf(json + len, sizeof json - (size_t)len, "]}]}");
    vw_error err = {0};
    if (vw_scene_parse(json, "test", 0.0, scene, &err)) fail_msg("scene: %s", err.message);
    vw_construct_ctx ctx = {.struct_size = sizeof ctx, .voxel_size = 0.01, .tolerance = 0.001};
    if (vw_stack_build(scene, &ctx, stack, &err)) fail_msg("stack: %s", err.message);
}

/* The Bernstein set's near_sharp (ffd.c): with the outer layer at rest F is continuous
 * across the faces, with a kink of strength K <= k / (1 - k), k = 3 |inner move| = 0.03
 * here; balls up to 0.004 / K (0.129) at a face are left to the sampler's checks, larger
 * ones are sharp, and so is a face with a moved point even for a tiny ball. The bound k is
 * checked against the Jacobian just inside the face. */
static void test_ffd_near_sharp(void **state) {
    (void)state;
    const double inner[3] = {0.01, 0, 0}, none[3] = {0, 0, 0}, moved[3] = {-0.01, 0.0, 0.0};
    vw_scene scene;
    vw_stack stack;
    near_sharp_lattice(inner, none, &scene, &stack);
    const vw_fieldset *f = &stack.levels[0].fields;
    const double face[3] = {0.0, 0.5, 0.5}, mid[3] = {0.5, 0.5, 0.5}, top[3] = {0.5, 1.0, 0.3};
    assert_false(vw_fieldset_near_sharp(f, face, 0.1));
    assert_true(vw_fieldset_near_sharp(f, face, 0.2));
    assert_false(vw_fieldset_near_sharp(f, top, 0.1));
    assert_true(vw_fieldset_near_sharp(f, top, 0.2));
    assert_false(vw_fieldset_near_sharp(f, mid, 0.3)); /* inside: a polynomial */
    double worst = 0.0;
    uint64_t seed = 11;
    for (int n = 0; n < 200; ++n) { /* |J - I| just inside the faces s = 0 and t = 1 */
        double x[3] = {1e-9, tu_rand(&seed, 0, 1), tu_rand(&seed, 0, 1)}, J[3][3], fro = 0.0;
        if (n % 2) x[0] = x[1], x[1] = 1 - 1e-9;
        vw_fieldset_jacobian(f, x, 1e-6, J);
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                fro += (J[a][b] - (a == b)) * (J[a][b] - (a == b));
        worst = fmax(worst, sqrt(fro));
    }
    printf("ffd near_sharp: |J - I| at the faces <= %.4g (bound k = 0.03)\n", worst);
    assert_true(worst <= 0.03 + 1e-9);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
    near_sharp_lattice(inner, moved, &scene, &stack); /* F jumps at the faces through (0,0,0) */
    f = &stack.levels[0].fields;
    assert_true(vw_fieldset_near_sharp(f, face, 1e-3));
    /* outside the rest lattice, inside F(face s = 0), which bulges out to x = -0.01 */
    assert_true(vw_fieldset_near_sharp(f, (const double[3]){-0.005, 0.3, 0.3}, 1e-3));
    assert_false(vw_fieldset_near_sharp(f, (const double[3]){-0.02, 0.3, 0.3}, 1e-3));
    assert_false(vw_fieldset_near_sharp(f, top, 0.1)); /* the face y = 1 did not move */
    assert_false(vw_fieldset_near_sharp(f, mid, 0.3));
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

static void test_barr(void **state) {
    (void)state;
    vw_scene scene;
    vw_stack stack;
    tu_build("{\"voxwarp\":1,\"warps\":[{\"type\":\"twist\",\"origin\":[0.1,0,0],\"axis\":[0,0,2],"
             "\"rate\":0.7}]}",
             0.01, &scene, &stack);
    uint64_t seed = 11;
    for (int n = 0; n < 100; ++n) {
        double y[3] = {tu_rand(&seed, -1, 1), tu_rand(&seed, -1, 1), tu_rand(&seed, -1, 1)}, x[3];
        assert_int_equal(vw_stack_evaluate_ex(&stack, y, NULL, x, NULL), 0);
        double t = 0.7 * x[2], rx = x[0] - 0.1,
               F[3] = {0.1 + cos(t) * rx - sin(t) * x[1], sin(t) * rx + cos(t) * x[1], x[2]};
        assert_true(dist(F, y) < 1e-6);
    }
    vw_stack_free(&stack);
    vw_scene_free(&scene);
    tu_build("{\"voxwarp\":1,\"warps\":[{\"type\":\"taper\",\"origin\":[0,0,0],\"axis\":[1,0,0],"
             "\"rate\":0.5}]}",
             0.01, &scene, &stack);
    for (int n = 0; n < 100; ++n) {
        double y[3] = {tu_rand(&seed, -1.5, 1.5), tu_rand(&seed, -1, 1), tu_rand(&seed, -1, 1)},
               x[3];
        assert_int_equal(vw_stack_evaluate_ex(&stack, y, NULL, x, NULL), 0);
        double k = 1 + 0.5 * x[0], F[3] = {x[0], k * x[1], k * x[2]};
        assert_true(dist(F, y) < 1e-6);
    }
    double far[3] = {-2.5, 0.3, 0.1}, x[3]; /* 1 + R h <= 0 for every h <= -2 */
    vw_stack_eval e;
    vw_stack_eval_init(&e);
    assert_int_equal(vw_stack_evaluate_ex(&stack, far, NULL, x, &e), -1);
    assert_true(isnan(x[0]));
    assert_int_equal(e.unresolved, 1);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* The bend's near_sharp (barr_bend.c): F's derivative along the axis jumps at the range's
 * ends by the factor 1 − kz (checked here by one-sided differences), and a ball is sharp
 * where it reaches the kink's image, the plane through the centre of curvature normal to
 * the end's tangent, unless the kink is too weak there for the sampler's tolerance. */
static void test_bend_near_sharp(void **state) {
    (void)state;
    vw_scene scene;
    vw_stack stack;
    tu_build("{\"voxwarp\":1,\"warps\":[{\"type\":\"bend\",\"origin\":[0,0,0],\"axis\":[0,0,1],"
             "\"toward\":[1,0,0],\"rate\":0.5,\"range\":[-1,1]}]}",
             0.01, &scene, &stack);
    const vw_fieldset *f = &stack.levels[0].fields;
    const double eps = 1e-6, z = 0.3, k = 0.5;
    double at_end[3] = {z, 0.2, 1.0}, below[3] = {z, 0.2, 1.0 - eps},
           above[3] = {z, 0.2, 1.0 + eps};
    double y[3], yb[3], ya[3];
    f->methods->evaluate(f, at_end, y);
    f->methods->evaluate(f, below, yb);
    f->methods->evaluate(f, above, ya);
    double inside = dist(y, yb) / eps, beyond = dist(ya, y) / eps;
    assert_true(fabs(inside - (1.0 - k * z)) < 1e-4 && fabs(beyond - 1.0) < 1e-4);
    /* y lies on the kink's image; t = cos θ Â + sin θ N̂ = (sin 0.5, 0, cos 0.5) */
    const double t[3] = {sin(0.5), 0.0, cos(0.5)};
    double off[3] = {y[0] + 0.05 * t[0], y[1], y[2] + 0.05 * t[2]};
    assert_true(vw_fieldset_near_sharp(f, y, 0.01));
    assert_false(vw_fieldset_near_sharp(f, off, 0.01));
    assert_true(vw_fieldset_near_sharp(f, off, 0.06));
    const double middle[3] = {0.0, 0.0, 0.0}; /* inside the range, far from both ends */
    assert_false(vw_fieldset_near_sharp(f, middle, 0.5));
    vw_stack_free(&stack);
    /* With a tolerance (the sampler's: 4 x 0.001), a ball on the plane is left to the error
     * check where the kink is weak, K r <= 0.004 with K = g / (1 − g), g = k (|z| + 2r):
     * at z = 0.3, r = 0.01 gives K r = 0.0019, r = 0.05 gives 0.0125; on the neutral line
     * (z = 0) r = 0.05 gives 0.0026 and r = 0.1 gives 0.011. (z is the preimage's: the
     * output's own coordinate along N̂ there is 0.245, which would make r = 0.05 sharp.) */
    vw_construct_ctx ctx = {.struct_size = sizeof ctx, .voxel_size = 0.01, .tolerance = 0.001};
    vw_error err = {0};
    if (vw_stack_build(&scene, &ctx, &stack, &err)) fail_msg("stack: %s", err.message);
    f = &stack.levels[0].fields;
    double neutral[3] = {0.0, 0.2, 1.0}, yn[3];
    f->methods->evaluate(f, neutral, yn);
    assert_false(vw_fieldset_near_sharp(f, y, 0.01));
    assert_true(vw_fieldset_near_sharp(f, y, 0.05));
    assert_false(vw_fieldset_near_sharp(f, yn, 0.05));
    assert_true(vw_fieldset_near_sharp(f, yn, 0.1));
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* The bend's analytic Jacobian (barr_bend.c) against central differences of its own F,
 * inside the range and beyond both ends (not within 1e-3 of an end, where F has a kink),
 * and evaluate_jacobian's F against evaluate's. */
static void test_bend_jacobian(void **state) {
    (void)state;
    vw_scene scene;
    vw_stack stack;
    tu_build("{\"voxwarp\":1,\"warps\":[{\"type\":\"bend\",\"origin\":[0.1,-0.2,0.3],"
             "\"axis\":[1,2,2],\"toward\":[0,1,0],\"rate\":0.6,\"range\":[-0.8,0.5]}]}",
             0.01, &scene, &stack);
    const vw_fieldset *f = &stack.levels[0].fields;
    uint64_t seed = 5;
    int inside = 0, beyond = 0;
    for (int n = 0; n < 200; ++n) {
        double x[3] = {tu_rand(&seed, -1.5, 1.5), tu_rand(&seed, -1, 1), tu_rand(&seed, -1.5, 1.5)};
        double h = ((x[0] - 0.1) * 1 + (x[1] + 0.2) * 2 + (x[2] - 0.3) * 2) / 3.0;
        if (fabs(h + 0.8) < 1e-3 || fabs(h - 0.5) < 1e-3) continue;
        (h > -0.8 && h < 0.5) ? ++inside : ++beyond;
        double J[3][3], F[3], F2[3], JF[3][3];
        f->methods->jacobian(f, x, J);
        f->methods->evaluate(f, x, F);
        f->methods->evaluate_jacobian(f, x, F2, JF);
        assert_true(dist(F, F2) == 0.0);
        for (int c = 0; c < 3; ++c) {
            double a[3] = {x[0], x[1], x[2]}, b[3] = {x[0], x[1], x[2]}, fa[3], fb[3];
            a[c] += 1e-6, b[c] -= 1e-6;
            f->methods->evaluate(f, a, fa);
            f->methods->evaluate(f, b, fb);
            for (int r = 0; r < 3; ++r) {
                assert_true(fabs((fa[r] - fb[r]) / 2e-6 - J[r][c]) < 1e-6);
                assert_true(JF[r][c] == J[r][c]);
            }
        }
    }
    assert_true(inside > 20 && beyond > 20);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* The frame of test_bend_inverse's bends: origin C, axis Â = (1, 2, 2)/3, N̂ the toward
 * (0, 1, 0) made perpendicular to Â, and Â × N̂. */
static const double kBendC[3] = {0.1, -0.2, 0.3}, kBendA[3] = {1 / 3.0, 2 / 3.0, 2 / 3.0};
static void bend_frame(double N[3], double B[3]) {
    const double n = sqrt(45.0) / 9.0, *A = kBendA;
    N[0] = -2 / 9.0 / n, N[1] = 5 / 9.0 / n, N[2] = -4 / 9.0 / n;
    B[0] = A[1] * N[2] - A[2] * N[1], B[1] = A[2] * N[0] - A[0] * N[2],
    B[2] = A[0] * N[1] - A[1] * N[0];
}

/* F⁻¹(F(x)) = x for 300 points x placed in the bend's frame, h in [h_lo, h_hi] (over both
 * ends of the range [h0, h1] and its inside), z in [z_lo, z_hi] (unfolded: k z < 1). */
static void check_bend_round_trip(const vw_fieldset *f, double h0, double h1, double h_lo,
                                  double h_hi, double z_lo, double z_hi) {
    double N[3], B[3], x[3];
    bend_frame(N, B);
    uint64_t seed = 9;
    int inside = 0, before = 0, after = 0;
    for (int m = 0; m < 300; ++m) {
        double h = tu_rand(&seed, h_lo, h_hi), z = tu_rand(&seed, z_lo, z_hi),
               b = tu_rand(&seed, -0.5, 0.5), p[3], y[3];
        for (int q = 0; q < 3; ++q)
            p[q] = kBendC[q] + h * kBendA[q] + z * N[q] + b * B[q];
        if (h < h0)
            ++before;
        else if (h > h1)
            ++after;
        else
            ++inside;
        f->methods->evaluate(f, p, y);
        assert_int_equal(f->methods->inverse(f, y, x), 0);
        if (dist(x, p) > 1e-12)
            fail_msg("F^-1(F(x)) off by %g at h = %g, z = %g", dist(x, p), h, z);
    }
    assert_true(inside > 50 && before > 50 && after > 50);
}

static void build_with_volume(vw_scene *scene, double half, double y_hi, vw_stack *stack) {
    vw_construct_ctx ctx = {.struct_size = sizeof ctx, .voxel_size = 0.01, .has_volume = 1};
    for (int q = 0; q < 3; ++q)
        ctx.volume_lo[q] = -half, ctx.volume_hi[q] = q == 1 ? y_hi : half;
    vw_error err = {0};
    if (vw_stack_build(scene, &ctx, stack, &err)) fail_msg("stack: %s", err.message);
}

/* The bend's closed-form inverse (barr_bend.c, vw__bend_inverse): with the volume known and
 * nothing in it folded, every point F(x), inside the range and beyond either end, gives x
 * back, for a positive rate and for a negative one over a range away from h = 0; a point
 * whose preimage would be folded is left to Newton; and no volume, or one that reaches past
 * the centre of curvature, turns it off. */
static void test_bend_inverse(void **state) {
    (void)state;
    const char *json = "{\"voxwarp\":1,\"warps\":[{\"type\":\"bend\",\"origin\":[0.1,-0.2,0.3],"
                       "\"axis\":[1,2,2],\"toward\":[0,1,0],\"rate\":0.6,\"range\":[-0.4,0.3]}]}";
    vw_scene scene;
    vw_stack stack;
    tu_build(json, 0.01, &scene, &stack); /* no volume: no closed form */
    const vw_fieldset *f = &stack.levels[0].fields;
    double y0[3] = {0.2, 0.1, 0.4}, x[3], N[3], B[3];
    assert_int_equal(f->methods->inverse(f, y0, x), -1);
    vw_stack_free(&stack);
    build_with_volume(&scene, 0.6, 0.6, &stack); /* k z <= 0.81 over the box */
    f = &stack.levels[0].fields;
    check_bend_round_trip(f, -0.4, 0.3, -1.2, 1.1, -0.8, 0.5);
    /* past the upper end's kink plane but beyond the centre of curvature P = C + N̂/k: its
     * preimage would have z > 1/k, folded: left to Newton */
    const double th = 0.6 * 0.3;
    double folded[3];
    bend_frame(N, B);
    for (int q = 0; q < 3; ++q)
        folded[q] = kBendC[q] + N[q] / 0.6 + 0.2 * (cos(th) * kBendA[q] + sin(th) * N[q]) -
                    0.3 * (sin(th) * kBendA[q] - cos(th) * N[q]);
    assert_int_equal(f->methods->inverse(f, folded, x), -1);
    vw_stack_free(&stack);
    build_with_volume(&scene, 0.6, 2.0, &stack); /* the corner (-0.6, 2, -0.6): k z = 1.4 */
    f = &stack.levels[0].fields;
    assert_int_equal(f->methods->inverse(f, y0, x), -1);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
    /* a negative rate, over a range that does not hold h = 0 */
    tu_build("{\"voxwarp\":1,\"warps\":[{\"type\":\"bend\",\"origin\":[0.1,-0.2,0.3],"
             "\"axis\":[1,2,2],\"toward\":[0,1,0],\"rate\":-0.9,\"range\":[0.2,1.0]}]}",
             0.01, &scene, &stack);
    vw_stack_free(&stack);
    build_with_volume(&scene, 0.3, 0.3, &stack); /* k z <= 0.77 over the box */
    check_bend_round_trip(&stack.levels[0].fields, 0.2, 1.0, -0.5, 1.6, -0.5, 0.8);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* "invert": true on a feature warp is its true inverse: D(D⁻¹(y)) = y. */
static void test_invert(void **state) {
    (void)state;
    const char *warp = "{\"type\":\"features\",\"weight\":{\"a\":0.5},\"features\":["
                       "{\"kind\":\"point\",\"source\":{\"origin\":[0,0,0]},"
                       "\"target\":{\"origin\":[0.2,0.1,0]}},"
                       "{\"kind\":\"point\",\"source\":{\"origin\":[1,0,0]},"
                       "\"target\":{\"origin\":[1,0.1,0.05]}}]";
    char a[1024], b[1024];
    snprintf(a, sizeof a, "{\"voxwarp\":1,\"warps\":[%s}]}", warp);
    snprintf(b, sizeof b, "{\"voxwarp\":1,\"warps\":[%s,\"invert\":true}]}", warp);
    vw_scene sa, sb;
    vw_stack ta, tb;
    tu_build(a, 0.01, &sa, &ta);
    tu_build(b, 0.01, &sb, &tb);
    uint64_t seed = 5;
    for (int n = 0; n < 100; ++n) {
        double y[3] = {tu_rand(&seed, -1, 2), tu_rand(&seed, -1, 1), tu_rand(&seed, -1, 1)}, x[3],
               back[3];
        assert_int_equal(vw_stack_evaluate_ex(&tb, y, NULL, x, NULL), 0);
        vw_stack_evaluate(&ta, x, back);
        assert_true(dist(back, y) < 1e-6);
    }
    vw_stack_free(&ta), vw_stack_free(&tb);
    vw_scene_free(&sa), vw_scene_free(&sb);
}

/* "space": "bbox": world = c + L (u − ½); a bbox-space translation by (0.1, 0, 0) moves a
 * box of largest side 4 by 0.4 world units, and a bbox-space warp without a volume is an
 * error naming the warp. */
static void test_bbox_space(void **state) {
    (void)state;
    vw_scene scene;
    vw_stack stack;
    vw_error err = {0};
    assert_int_equal(vw_scene_parse("{\"voxwarp\":1,\"warps\":[{\"type\":\"affine\",\"space\":"
                                    "\"bbox\",\"matrix\":[[1,0,0,0.1],[0,2,0,0],[0,0,1,0]]}]}",
                                    "t", 0, &scene, &err),
                     0);
    vw_construct_ctx ctx = {.struct_size = sizeof ctx, .voxel_size = 0.1};
    assert_int_equal(vw_stack_build(&scene, &ctx, &stack, &err), 2);
    assert_non_null(strstr(err.message, "warps[0]"));
    vw_scene_box box = {{-1, 0, 0}, {3, 2, 1}}; /* centre (1, 1, 0.5), L = 4 */
    assert_int_equal(vw_stack_build_for(&scene, &ctx, &box, &stack, &err), 0);
    /* forward in bbox units: u' = (u_x + 0.1, 2 u_y, u_z); inverse-mapped at the centre
     * u = (½, ½, ½): x_u = (0.4, 0.25, 0.5) → world c + L (x_u − ½) */
    double y[3] = {1, 1, 0.5}, x[3];
    vw_stack_evaluate(&stack, y, x);
    assert_near(x[0], 1 + 4 * (0.4 - 0.5), 1e-12);
    assert_near(x[1], 1 + 4 * (0.25 - 0.5), 1e-12);
    assert_near(x[2], 0.5, 1e-12);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* The core BVH visits exactly the boxes within the ball (brute force agrees). */
typedef struct hits {
    int n, seen[256];
} hits;
static int count_hit(void *user, int prim) {
    hits *h = user;
    h->seen[prim]++;
    h->n++;
    return 0;
}

static void test_bvh(void **state) {
    (void)state;
    double lo[256][3], hi[256][3];
    uint64_t seed = 9;
    for (int i = 0; i < 256; ++i)
        for (int q = 0; q < 3; ++q) {
            lo[i][q] = tu_rand(&seed, -10, 10);
            hi[i][q] = lo[i][q] + tu_rand(&seed, 0, 2);
        }
    vw_bvh b;
    assert_int_equal(vw_bvh_build(&b, (const double(*)[3])lo, (const double(*)[3])hi, 256), 0);
    for (int t = 0; t < 50; ++t) {
        double c[3] = {tu_rand(&seed, -10, 10), tu_rand(&seed, -10, 10), tu_rand(&seed, -10, 10)};
        double r = tu_rand(&seed, 0, 4);
        hits h = {0};
        vw_bvh_query_ball(&b, c, r, count_hit, &h);
        for (int i = 0; i < 256; ++i) {
            int in = vw_box_distance2(lo[i], hi[i], c) <= r * r;
            assert_int_equal(h.seen[i], in);
        }
    }
    vw_bvh_free(&b);
}

/* Bad input names the JSON path. */
static void expect_error(const char *json, const char *fragment) {
    vw_scene scene;
    vw_error err = {0};
    int rc = vw_scene_parse(json, "bad.json", 0.0, &scene, &err);
    if (rc == 0) {
        vw_scene_free(&scene);
        fail_msg("accepted: %s", json);
    }
    assert_int_equal(rc, 2);
    if (!strstr(err.message, fragment))
        fail_msg("message \"%s\" lacks \"%s\"", err.message, fragment);
}

static void test_bad_input(void **state) {
    (void)state;
    expect_error("{\"voxwarp\":1,\"warps\":[{\"type\":\"ffd\",\"lattice\":{\"origin\":[0,0,0],"
                 "\"u\":[1,0,0],\"v\":[2,0,0],\"w\":[0,0,1],\"count\":[2,2,2]},\"points\":[]}]}",
                 "warps[0].lattice: u, v and w do not span a volume");
    expect_error("{\"voxwarp\":1,\"warps\":[{\"type\":\"ffd\",\"lattice\":{\"origin\":[0,0,0],"
                 "\"u\":[1,0,0],\"v\":[0,1,0],\"w\":[0,0,1],\"count\":[2,2,2]},\"points\":["
                 "[0,0,0]]}]}",
                 "warps[0].points: expected 8 points (2 x 2 x 2), got 1");
    expect_error("{\"voxwarp\":1,\"warps\":[{\"type\":\"ffd\",\"lattice\":{\"origin\":[0,0,0],"
                 "\"u\":[1,0,0],\"v\":[0,1,0],\"w\":[0,0,1],\"count\":[1,2,2]},\"points\":[]}]}",
                 "warps[0].lattice.count[0]: expected an integer from 2");
    expect_error(
        "{\"voxwarp\":1,\"warps\":[{\"type\":\"twist\",\"origin\":[0,0,0],\"axis\":[0,0,0],"
        "\"rate\":1}]}",
        "warps[0].axis: zero axis");
    expect_error(
        "{\"voxwarp\":1,\"warps\":[{\"type\":\"taper\",\"origin\":[0,0,0],\"axis\":[0,1,0],"
        "\"rate\":\"fast\"}]}",
        "warps[0].rate");
    expect_error("{\"voxwarp\":1,\"warps\":[{\"type\":\"bend\",\"origin\":[0,0,0],\"axis\":[0,1,0],"
                 "\"toward\":[0,2,0],\"rate\":1}]}",
                 "warps[0].toward: must not be parallel");
    expect_error("{\"voxwarp\":1,\"warps\":[{\"type\":\"affine\",\"invert\":1,"
                 "\"matrix\":[[1,0,0,0],[0,1,0,0],[0,0,1,0]]}]}",
                 "warps[0].invert: expected true or false");
    expect_error("{\"voxwarp\":1,\"warps\":[{\"type\":\"affine\",\"space\":\"uv\","
                 "\"matrix\":[[1,0,0,0],[0,1,0,0],[0,0,1,0]]}]}",
                 "warps[0].space: expected one of world | bbox");
}

/* A taper that folds the whole volume is refused at construction, naming its rate. */
static void test_folding_rate(void **state) {
    (void)state;
    vw_scene scene;
    vw_stack stack;
    vw_error err = {0};
    assert_int_equal(vw_scene_parse("{\"voxwarp\":1,\"warps\":[{\"type\":\"taper\",\"origin\":"
                                    "[0,0,0],\"axis\":[1,0,0],\"rate\":-2}]}",
                                    "t.json", 0, &scene, &err),
                     0);
    vw_construct_ctx ctx = {.struct_size = sizeof ctx, .voxel_size = 0.1};
    vw_scene_box box = {{1, -1, -1}, {3, 1, 1}}; /* h in [1, 3]: 1 − 2h <= −1 */
    assert_int_equal(vw_stack_build_for(&scene, &ctx, &box, &stack, &err), 2);
    assert_non_null(strstr(err.message, "t.json: warps[0].rate: the taper folds the whole volume"));
    vw_scene_box near = {{-1, -1, -1}, {1, 1, 1}};
    assert_int_equal(vw_stack_build_for(&scene, &ctx, &near, &stack, &err), 0);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* Morph: a class's interpolate (version >= 2) gives the warp between a and b. A twist at
 * t = 0.25 between rates 0 and 0.8 is the twist of rate 0.2; an ffd halfway between a
 * rest lattice and a moved one moves its points halfway. */
static void test_interpolate(void **state) {
    (void)state;
    vw_scene a, b;
    vw_error err = {0};
    assert_int_equal(vw_scene_parse("{\"voxwarp\":1,\"warps\":[{\"type\":\"twist\",\"origin\":"
                                    "[0,0,0],\"axis\":[0,0,1],\"rate\":0}]}",
                                    "a", 0, &a, &err),
                     0);
    assert_int_equal(vw_scene_parse("{\"voxwarp\":1,\"warps\":[{\"type\":\"twist\",\"origin\":"
                                    "[0,0,0],\"axis\":[0,0,1],\"rate\":0.8}]}",
                                    "b", 0, &b, &err),
                     0);
    const vw_warp_class *cls = a.warps[0].cls;
    int (*interp)(const void *, const void *, double, void **, vw_error *) =
        vw_warp_class_method(cls, interpolate, 2);
    assert_non_null(interp);
    void *mid = NULL;
    assert_int_equal(interp(a.warps[0].params, b.warps[0].params, 0.25, &mid, &err), 0);
    vw_scene s = {&(vw_scene_warp){.cls = cls, .params = mid}, 1};
    vw_construct_ctx ctx = {.struct_size = sizeof ctx, .voxel_size = 0.01};
    vw_stack stack;
    assert_int_equal(vw_stack_build(&s, &ctx, &stack, &err), 0);
    double x[3] = {0.5, 0.2, 1.0}, F[3];
    vw_fieldset_evaluate(&stack.levels[0].fields, x, F); /* the forward map: rate 0.2 */
    double t = 0.2, want[3] = {cos(t) * 0.5 - sin(t) * 0.2, sin(t) * 0.5 + cos(t) * 0.2, 1.0};
    assert_true(dist(F, want) < 1e-12);
    vw_stack_free(&stack);
    cls->destroy_params(mid);
    vw_scene_free(&a), vw_scene_free(&b);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ffd_affine_lattice),
        cmocka_unit_test(test_ffd_inverse_satisfies_forward),
        cmocka_unit_test(test_bspline_terms),
        cmocka_unit_test(test_ffd_near_sharp),
        cmocka_unit_test(test_barr),
        cmocka_unit_test(test_bend_near_sharp),
        cmocka_unit_test(test_bend_jacobian),
        cmocka_unit_test(test_bend_inverse),
        cmocka_unit_test(test_invert),
        cmocka_unit_test(test_bbox_space),
        cmocka_unit_test(test_bvh),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_folding_rate),
        cmocka_unit_test(test_interpolate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
