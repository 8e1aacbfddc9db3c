/* Transformations, scalar·transformation (§3.3), the evaluator of Eq. 3, a piece's change
 * of frame, the shared scheduler (work queue, block grid). */
#include "test_util.h"

#include "core/affine.h"
#include "core/framework.h"
#include "core/parallel.h"
#include "core/rotation.h"
#include "core/scaled_transform.h"

#include <string.h>

static vw_affine random_affine(uint64_t *s) {
    vw_affine a;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            a.m[r][c] = tu_rand(s, -1, 1) + (r == c ? 2.0 : 0.0);
    return a;
}

static void test_invert_compose(void **state) {
    (void)state;
    uint64_t s = 1;
    for (int n = 0; n < 50; ++n) {
        vw_affine a = random_affine(&s), inv;
        assert_int_equal(vw_affine_invert(&a, &inv), 0);
        vw_affine id = vw_affine_compose(&a, &inv);
        assert_true(vw_affine_is_identity(&id, 1e-10));
        double p[3] = {tu_rand(&s, -5, 5), tu_rand(&s, -5, 5), tu_rand(&s, -5, 5)}, q[3], r[3];
        vw_affine b = random_affine(&s), ab = vw_affine_compose(&a, &b);
        vw_affine_apply(&b, p, q);
        vw_affine_apply(&a, q, q);
        vw_affine_apply(&ab, p, r);
        for (int k = 0; k < 3; ++k)
            assert_near(q[k], r[k], 1e-10);
    }
    vw_affine flat = vw_affine_zero(), inv;
    assert_int_equal(vw_affine_invert(&flat, &inv), -1);
}

static void test_decompose_roundtrip(void **state) {
    (void)state;
    uint64_t s = 7;
    for (int n = 0; n < 50; ++n) {
        vw_affine a = random_affine(&s);
        if (n % 5 == 0) /* a reflection */
            for (int r = 0; r < 3; ++r)
                a.m[r][0] = -a.m[r][0];
        vw_affine_parts p;
        assert_int_equal(vw_affine_decompose(&a, &p), 0);
        vw_affine b = vw_affine_from_parts(&p);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
                assert_near(b.m[r][c], a.m[r][c], 1e-9);
    }
}

/* §3.3: scaling a rotation by the composition method turns by s θ; by the displacement
 * method it shrinks towards the centre (|T(y)| < |y| half-way). */
static void test_composition_vs_displacement(void **state) {
    (void)state;
    const double axis[3] = {0, 0, 1};
    double R[3][3];
    vw_quat_to_matrix(vw_quat_from_axis_angle(axis, M_PI / 2), R);
    vw_affine rot = vw_affine_identity();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            rot.m[r][c] = R[r][c];
    double y[3] = {1, 0, 0}, c[3], d[3];
    vw_affine half_c = vw_affine_scaled(&rot, 0.5, VW_SCALE_COMPOSITION);
    vw_affine half_d = vw_affine_scaled(&rot, 0.5, VW_SCALE_DISPLACEMENT);
    vw_affine_apply(&half_c, y, c);
    vw_affine_apply(&half_d, y, d);
    assert_near(c[0], cos(M_PI / 4), 1e-12);
    assert_near(c[1], sin(M_PI / 4), 1e-12);
    assert_near(d[0], 0.5, 1e-12);
    assert_near(d[1], 0.5, 1e-12);
    /* s = 0 is the identity and s = 1 is T for both */
    for (int m = 0; m < 2; ++m) {
        vw_affine z = vw_affine_scaled(&rot, 0.0, (vw_scale_method)m);
        vw_affine o = vw_affine_scaled(&rot, 1.0, (vw_scale_method)m);
        assert_true(vw_affine_is_identity(&z, 1e-12));
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k)
                assert_near(o.m[r][k], rot.m[r][k], 1e-12);
    }
}

static void test_quat_between(void **state) {
    (void)state;
    uint64_t s = 3;
    for (int n = 0; n < 100; ++n) {
        double a[3] = {tu_rand(&s, -1, 1), tu_rand(&s, -1, 1), tu_rand(&s, -1, 1)};
        double b[3] = {tu_rand(&s, -1, 1), tu_rand(&s, -1, 1), tu_rand(&s, -1, 1)};
        if (n == 0) b[0] = -a[0], b[1] = -a[1], b[2] = -a[2]; /* opposite: a half turn */
        double R[3][3], ra[3];
        vw_quat_to_matrix(vw_quat_between(a, b), R);
        vw_mat3_apply(R, a, ra);
        double la = sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        double lb = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        for (int k = 0; k < 3; ++k)
            assert_near(ra[k] / la, b[k] / lb, 1e-9);
        /* smallest: the axis is perpendicular to both, so a × b is kept */
        if (n > 0) {
            double c[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                           a[0] * b[1] - a[1] * b[0]},
                   rc[3];
            vw_mat3_apply(R, c, rc);
            for (int k = 0; k < 3; ++k)
                assert_near(rc[k], c[k], 1e-9);
        }
    }
}

static double constant_weight(const void *ctx, const double y[3]) {
    (void)y;
    return *(const double *)ctx;
}

static double zero_weight(const void *ctx, const double y[3]) {
    (void)ctx, (void)y;
    return 0.0;
}

/* Eq. 3: D(y) = Σ ŵ_i T_i(y) with normalized weights; zero total weight is the identity. */
static void test_evaluator(void **state) {
    (void)state;
    double w1 = 1.0, w3 = 3.0;
    double t1[3] = {4, 0, 0}, t2[3] = {0, 8, 0};
    vw_term terms[2] = {
        {.transform = vw_affine_translation(t1),
         .strength = 1.0,
         .weight_fn = constant_weight,
         .ctx = &w1},
        {.transform = vw_affine_translation(t2),
         .strength = 1.0,
         .weight_fn = constant_weight,
         .ctx = &w3},
    };
    vw_fieldset f = {.terms = terms, .count = 2, .method = VW_SCALE_DISPLACEMENT};
    double y[3] = {1, 2, 3}, x[3];
    vw_fieldset_evaluate(&f, y, x);
    assert_near(x[0], 1 + 0.25 * 4, 1e-12);
    assert_near(x[1], 2 + 0.75 * 8, 1e-12);
    assert_near(x[2], 3, 1e-12);
    /* strength scales each transformation (displacement method) */
    terms[1].strength = 0.5;
    vw_fieldset_evaluate(&f, y, x);
    assert_near(x[1], 2 + 0.75 * 4, 1e-12);
    terms[0].weight_fn = terms[1].weight_fn = zero_weight;
    vw_fieldset_evaluate(&f, y, x);
    for (int k = 0; k < 3; ++k)
        assert_near(x[k], y[k], 0.0);
}

/* ---- the shared scheduler (core/parallel.h) ---- */

typedef struct pq_worker {
    vw_work_queue *q;
    atomic_int *seen; /* per item: how many times it was handed out */
    uint64_t fail_at; /* this worker fails the queue when it takes this item */
    int taken;
} pq_worker;

static void *pq_work(void *arg) {
    pq_worker *w = arg;
    for (uint64_t i; vw_work_queue_take(w->q, &i);) {
        atomic_fetch_add(&w->seen[i], 1);
        w->taken++;
        if (i == w->fail_at) vw_work_queue_fail(w->q);
        vw_work_queue_done(w->q);
    }
    return NULL;
}

static void pq_run(uint64_t n, int threads, uint64_t fail_at, volatile sig_atomic_t *cancel,
                   atomic_int *seen, int *total_taken) {
    vw_work_queue q;
    vw_work_queue_init(&q, n, cancel);
    pq_worker ws[8];
    for (uint64_t i = 0; i < n; ++i)
        atomic_init(&seen[i], 0);
    for (int t = 0; t < threads; ++t)
        ws[t] = (pq_worker){.q = &q, .seen = seen, .fail_at = fail_at};
    int missing = -1;
    vw_parallel_run(threads, pq_work, ws, sizeof *ws, &missing);
    assert_int_equal(missing, 0);
    *total_taken = 0;
    for (int t = 0; t < threads; ++t)
        *total_taken += ws[t].taken;
}

static void test_work_queue(void **state) {
    (void)state;
    enum { N = 20000 };
    static atomic_int seen[N];
    int taken;
    /* every item exactly once, on 1 and on 8 threads */
    for (int threads = 1; threads <= 8; threads += 7) {
        pq_run(N, threads, UINT64_MAX, NULL, seen, &taken);
        assert_int_equal(taken, N);
        for (int i = 0; i < N; ++i)
            assert_int_equal(atomic_load(&seen[i]), 1);
    }
    /* a failure stops the others at their next take: items after it are mostly left, none
     * twice; one thread stops right after the failing item */
    pq_run(N, 1, 100, NULL, seen, &taken);
    assert_int_equal(taken, 101);
    pq_run(N, 8, 100, NULL, seen, &taken);
    assert_true(taken >= 101 && taken < N);
    for (int i = 0; i < N; ++i)
        assert_true(atomic_load(&seen[i]) <= 1);
    /* a set cancel flag hands out nothing */
    volatile sig_atomic_t cancel = 1;
    pq_run(N, 4, UINT64_MAX, &cancel, seen, &taken);
    assert_int_equal(taken, 0);
    assert_int_equal(vw_thread_count(3, 2), 2);
    assert_int_equal(vw_thread_count(-5, 1), 1);
    assert_true(vw_thread_count(0, 1024) >= 1);
}

static void test_block_grid(void **state) {
    (void)state;
    vw_block_grid g = {.lo = {-64, 0, 32}, .count = {3, 2, 5}, .edge = 32};
    assert_int_equal(vw_block_grid_total(&g), 30);
    int hit[3][2][5] = {{{0}}};
    for (uint64_t b = 0; b < vw_block_grid_total(&g); ++b) {
        int64_t ijk[3], o[3];
        vw_block_grid_block(&g, b, ijk, o);
        for (int a = 0; a < 3; ++a) {
            assert_true(ijk[a] >= 0 && ijk[a] < g.count[a]);
            assert_int_equal(o[a], g.lo[a] + ijk[a] * g.edge);
        }
        /* z fastest */
        assert_int_equal((uint64_t)((ijk[0] * 2 + ijk[1]) * 5 + ijk[2]), b);
        hit[ijk[0]][ijk[1]][ijk[2]]++;
    }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 2; ++j)
            for (int k = 0; k < 5; ++k)
                assert_int_equal(hit[i][j][k], 1);
}

/* vw_affine_piece_conjugate against its definition, map ← post ∘ map ∘ pre and each plane
 * ← plane ∘ pre, written out with vw_affine_compose: bit for bit where pre and post scale
 * and shift each axis alone (its shortcut for the grids' index-to-world), and to rounding
 * where pre turns. */
static void conjugate_by_definition(const vw_affine_piece *in, const vw_affine *pre,
                                    const vw_affine *post, vw_affine_piece *out) {
    vw_affine t = vw_affine_compose(&in->map, pre);
    *out = *in;
    out->map = vw_affine_compose(post, &t);
    for (int r = 0; r < 4; ++r) {
        double n[4] = {0.0, 0.0, 0.0, in->plane[r][3]};
        for (int q = 0; q < 3; ++q) {
            for (int c = 0; c < 3; ++c)
                n[c] += in->plane[r][q] * pre->m[q][c];
            n[3] += in->plane[r][q] * pre->m[q][3];
        }
        memcpy(out->plane[r], n, sizeof n);
    }
}

static void test_piece_conjugate(void **state) {
    (void)state;
    uint64_t seed = 0x5eed2026u;
    for (int trial = 0; trial < 200; ++trial) {
        vw_affine_piece piece, fast, want;
        piece.map = random_affine(&seed);
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                piece.plane[r][c] = tu_rand(&seed, -3, 3);
        vw_affine pre = vw_affine_zero(), post = vw_affine_zero();
        for (int q = 0; q < 3; ++q) { /* a voxel size (signed: a flipped axis) and an origin */
            pre.m[q][q] = tu_rand(&seed, -0.5, 0.5), pre.m[q][3] = tu_rand(&seed, -20, 20);
            post.m[q][q] = tu_rand(&seed, -8, 8), post.m[q][3] = tu_rand(&seed, -90, 90);
        }
        fast = piece;
        vw_affine_piece_conjugate(&fast, &pre, &post);
        conjugate_by_definition(&piece, &pre, &post, &want);
        assert_memory_equal(&fast.map, &want.map, sizeof want.map);
        assert_memory_equal(fast.plane, want.plane, sizeof want.plane);
        pre = vw_affine_compose(&pre,
                                &(vw_affine){{{0.8, -0.6, 0, 0}, {0.6, 0.8, 0, 0}, {0, 0, 1, 0}}});
        fast = piece;
        vw_affine_piece_conjugate(&fast, &pre, &post);
        conjugate_by_definition(&piece, &pre, &post, &want);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
                assert_near(fast.map.m[r][c], want.map.m[r][c],
                            1e-9 * (1 + fabs(want.map.m[r][c])));
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                assert_near(fast.plane[r][c], want.plane[r][c],
                            1e-12 * (1 + fabs(want.plane[r][c])));
    }
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_invert_compose),
        cmocka_unit_test(test_decompose_roundtrip),
        cmocka_unit_test(test_composition_vs_displacement),
        cmocka_unit_test(test_quat_between),
        cmocka_unit_test(test_evaluator),
        cmocka_unit_test(test_piece_conjugate),
        cmocka_unit_test(test_work_queue),
        cmocka_unit_test(test_block_grid),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
