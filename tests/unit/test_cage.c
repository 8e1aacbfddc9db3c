/* The cage warps (tets, mesh) and wires against what they must reproduce: an affinely
 * deformed cage is the affine warp (through TetGen, the harmonic solve and both warps), an
 * undeformed one the identity, tets' inverse agrees with its forward definition (checked
 * by a brute-force search over the rest tetrahedra), bad cages are refused with one line
 * naming the file, and wires move, twist and fall off as Singh–Fiume's formula says. */
#include "test_util.h"

#include "cage/tetgen_bridge.h"
#include "cage/tetmesh.h"
#include "warps/cage_source.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

static char tmpdir[256];

static const char *tmp(const char *name) {
    static char buf[8][512];
    static int k;
    char *b = buf[k++ % 8];
    snprintf(b, 512, "%s/%s", tmpdir, name);
    return b;
}

/* M x = A x + t: a shear, stretch and turn */
static const double M[3][4] = {{1.2, 0.3, 0.0, 0.5}, {-0.2, 0.9, 0.1, -0.3}, {0.1, 0.0, 1.1, 0.2}};

static void apply_m(const double p[3], double out[3]) {
    for (int r = 0; r < 3; ++r)
        out[r] = M[r][0] * p[0] + M[r][1] * p[1] + M[r][2] * p[2] + M[r][3];
}

/* A cube surface with shared vertices: points on the grid {-1..1}^3 boundary, n per side. */
typedef struct cube {
    int np, nt;
    double p[2000][3];
    int t[4000][3];
} cube;

static int cube_point(cube *c, const double p[3]) {
    for (int i = 0; i < c->np; ++i)
        if (fabs(c->p[i][0] - p[0]) + fabs(c->p[i][1] - p[1]) + fabs(c->p[i][2] - p[2]) < 1e-12)
            return i;
    memcpy(c->p[c->np], p, sizeof c->p[0]);
    return c->np++;
}

static void make_cube(cube *c, int n) {
    c->np = c->nt = 0;
    for (int face = 0; face < 6; ++face) {
        int axis = face / 2, a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        double side = face % 2 ? 1.0 : -1.0;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                int v[4];
                for (int k = 0; k < 4; ++k) {
                    double p[3];
                    p[axis] = side;
                    p[a1] = -1.0 + 2.0 * (i + (k == 1 || k == 2)) / n;
                    p[a2] = -1.0 + 2.0 * (j + (k >= 2)) / n;
                    v[k] = cube_point(c, p);
                }
                /* outward orientation does not matter to TetGen */
                int t1[3] = {v[0], v[1], v[2]}, t2[3] = {v[0], v[2], v[3]};
                memcpy(c->t[c->nt++], t1, sizeof t1);
                memcpy(c->t[c->nt++], t2, sizeof t2);
            }
    }
}

static void write_off(const char *path, const cube *c, int deform, int skip_tris) {
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "OFF\n# a cube\n%d %d 0\n", c->np, c->nt - skip_tris);
    for (int i = 0; i < c->np; ++i) {
        double q[3];
        if (deform == 1)
            apply_m(c->p[i], q);
        else
            memcpy(q, c->p[i], sizeof q);
        fprintf(f, "%.17g %.17g %.17g\n", q[0], q[1], q[2]);
    }
    for (int t = skip_tris; t < c->nt; ++t)
        fprintf(f, "3 %d %d %d\n", c->t[t][0], c->t[t][1], c->t[t][2]);
    fclose(f);
}

static char scene_buf[4096];

static const char *cage_scene(const char *type, const char *rest, const char *def) {
    snprintf(
        scene_buf, sizeof scene_buf,
        "{\"voxwarp\":1,\"warps\":[{\"type\":\"%s\",\"cage\":\"%s\",\"deformed_cage\":\"%s\"}]}",
        type, rest, def);
    return scene_buf;
}

static int setup(void **state) {
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/vw_test_cage_XXXXXX");
    assert_non_null(mkdtemp(tmpdir));
    cube c;
    make_cube(&c, 4);
    write_off(tmp("rest.off"), &c, 0, 0);
    write_off(tmp("affine.off"), &c, 1, 0);
    write_off(tmp("open.off"), &c, 0, 1);
    return 0;
}

static int teardown(void **state) {
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

/* TetGen adds interior points; the harmonic solve puts them at their affine images. */
static void test_harmonic_is_affine_for_affine_cages(void **state) {
    (void)state;
    if (!vw_tetgen_available()) skip();
    vw_tetmesh m;
    char msg[512];
    int rc =
        vw_cage_build(&m, tmp("rest.off"), tmp("affine.off"), "pq1.2a0.01YQz", msg, sizeof msg);
    if (rc) fail_msg("%s", msg);
    assert_true(m.point_count > m.given_count); /* otherwise this tests nothing */
    for (int i = 0; i < m.point_count; ++i) {
        double q[3];
        apply_m(m.rest[i], q);
        for (int k = 0; k < 3; ++k)
            assert_near(m.deformed[i][k], q[k], 1e-9);
    }
    vw_tetmesh_free(&m);
}

static void check_affine_inverse(const char *type) {
    vw_scene scene;
    vw_stack stack;
    tu_build(cage_scene(type, tmp("rest.off"), tmp("affine.off")), 0.01, &scene, &stack);
    double A[3][3], Ai[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            A[r][c] = M[r][c];
    vw_mat3_invert(A, Ai);
    uint64_t s = 3;
    for (int n = 0; n < 300; ++n) {
        /* y inside the deformed cube: M of a point inside the rest one */
        double p[3] = {tu_rand(&s, -0.95, 0.95), tu_rand(&s, -0.95, 0.95),
                       tu_rand(&s, -0.95, 0.95)};
        double y[3], x[3];
        apply_m(p, y);
        vw_stack_evaluate(&stack, y, x);
        for (int k = 0; k < 3; ++k)
            assert_near(x[k], p[k], 1e-6);
    }
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

static void test_tets_affine_cage_is_affine(void **state) {
    (void)state;
    if (!vw_tetgen_available()) skip();
    check_affine_inverse("tets");
}

static void test_mesh_affine_cage_is_affine(void **state) {
    (void)state;
    if (!vw_tetgen_available()) skip();
    check_affine_inverse("mesh");
}

static void test_undeformed_is_identity(void **state) {
    (void)state;
    if (!vw_tetgen_available()) skip();
    const char *types[] = {"tets", "mesh"};
    for (int t = 0; t < 2; ++t) {
        vw_scene scene;
        vw_stack stack;
        tu_build(cage_scene(types[t], tmp("rest.off"), tmp("rest.off")), 0.01, &scene, &stack);
        assert_true(vw_scene_is_identity(&scene));
        uint64_t s = 9;
        for (int n = 0; n < 100; ++n) {
            double y[3] = {tu_rand(&s, -2, 2), tu_rand(&s, -2, 2), tu_rand(&s, -2, 2)}, x[3];
            vw_stack_evaluate(&stack, y, x);
            for (int k = 0; k < 3; ++k)
                assert_near(x[k], y[k], 1e-9);
        }
        vw_stack_free(&stack);
        vw_scene_free(&scene);
    }
}

/* A hand-made .node/.ele mesh (no TetGen): a cube of 5 tetrahedra, its corners moved to Q. */
static const double cube_P[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0},
                                    {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
static const int cube_T[5][4] = {
    {0, 1, 2, 4}, {1, 3, 2, 7}, {1, 4, 5, 7}, {2, 4, 7, 6}, {1, 2, 4, 7}};

static void write_cube_mesh(double Q[8][3], uint64_t *s) {
    const double(*P)[3] = cube_P;
    const int(*T)[4] = cube_T;
    for (int i = 0; i < 8; ++i)
        for (int k = 0; k < 3; ++k)
            Q[i][k] = P[i][k] + tu_rand(s, -0.15, 0.15);
    FILE *f = fopen(tmp("c.node"), "w");
    fprintf(f, "8 3 0 0\n");
    for (int i = 0; i < 8; ++i)
        fprintf(f, "%d %g %g %g\n", i + 1, P[i][0], P[i][1], P[i][2]);
    fclose(f);
    f = fopen(tmp("d.node"), "w");
    fprintf(f, "# deformed\n8 3 0 0\n");
    for (int i = 0; i < 8; ++i)
        fprintf(f, "%d %.17g %.17g %.17g\n", i + 1, Q[i][0], Q[i][1], Q[i][2]);
    fclose(f);
    f = fopen(tmp("c.ele"), "w");
    fprintf(f, "5 4 0\n");
    for (int i = 0; i < 5; ++i)
        fprintf(f, "%d %d %d %d %d\n", i + 1, T[i][0] + 1, T[i][1] + 1, T[i][2] + 1, T[i][3] + 1);
    fclose(f);
}

/* A warp of `type` (tets, mesh) over the cube mesh write_cube_mesh wrote. */
static void build_cube_scene(const char *type, vw_scene *scene, vw_stack *stack) {
    char json[2048];
    snprintf(json, sizeof json,
             "{\"voxwarp\":1,\"warps\":[{\"type\":\"%s\",\"mesh\":{\"node\":\"%s\",\"ele\":"
             "\"%s\"},\"deformed\":\"%s\"}]}",
             type, tmp("c.node"), tmp("c.ele"), tmp("d.node"));
    tu_build(json, 0.01, scene, stack);
}

/* The forward map of the cube mesh, found by brute force over the rest tetrahedra, must be
 * undone by D. */
static void test_tets_node_ele_inverse_matches_forward(void **state) {
    (void)state;
    const double(*P)[3] = cube_P;
    const int(*T)[4] = cube_T;
    double Q[8][3];
    uint64_t s = 17;
    write_cube_mesh(Q, &s);
    vw_scene scene;
    vw_stack stack;
    build_cube_scene("tets", &scene, &stack);
    int checked = 0;
    for (int n = 0; n < 500; ++n) {
        double x[3] = {tu_rand(&s, 0.01, 0.99), tu_rand(&s, 0.01, 0.99), tu_rand(&s, 0.01, 0.99)};
        double y[3] = {0, 0, 0}, back[3];
        int found = 0;
        for (int t = 0; t < 5 && !found; ++t) { /* barycentric by Cramer's rule */
            double E[3][3], Ei[3][3], l[3], d[3];
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c)
                    E[r][c] = P[T[t][c + 1]][r] - P[T[t][0]][r];
            vw_mat3_invert(E, Ei);
            for (int k = 0; k < 3; ++k)
                d[k] = x[k] - P[T[t][0]][k];
            vw_mat3_apply(Ei, d, l);
            if (l[0] < 0 || l[1] < 0 || l[2] < 0 || l[0] + l[1] + l[2] > 1) continue;
            double l0 = 1 - l[0] - l[1] - l[2];
            for (int k = 0; k < 3; ++k)
                y[k] = l0 * Q[T[t][0]][k] + l[0] * Q[T[t][1]][k] + l[1] * Q[T[t][2]][k] +
                       l[2] * Q[T[t][3]][k];
            found = 1;
        }
        assert_true(found);
        vw_stack_evaluate(&stack, y, back);
        for (int k = 0; k < 3; ++k)
            assert_near(back[k], x[k], 1e-9);
        checked++;
    }
    assert_int_equal(checked, 500);
    /* far outside both meshes: the identity */
    double y[3] = {3, 3, 3}, x[3];
    vw_stack_evaluate(&stack, y, x);
    assert_near(x[0], 3, 0);
    assert_near(x[1], 3, 0);
    assert_near(x[2], 3, 0);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* The mesh warp's Jacobian in closed form (the weights' gradients, vw_term.weight_grad_fn,
 * src/core/evaluator.c) against central differences of its own map, at points inside, on
 * the edge of and outside the cage, where the supports overlap and fall off. */
static void test_mesh_jacobian_closed_form(void **state) {
    (void)state;
    double Q[8][3];
    uint64_t s = 29;
    write_cube_mesh(Q, &s);
    vw_scene scene;
    vw_stack stack;
    build_cube_scene("mesh", &scene, &stack);
    const vw_fieldset *f = &stack.levels[0].fields;
    double worst = 0.0, largest = 0.0, coarse = 0.0;
    for (int n = 0; n < 400; ++n) {
        double p[3] = {tu_rand(&s, -0.6, 1.6), tu_rand(&s, -0.6, 1.6), tu_rand(&s, -0.6, 1.6)};
        double J[3][3], x[3], plain[3];
        /* a coarse step: differencing with it would be far off, the closed form ignores it */
        vw_fieldset_evaluate_jacobian(f, p, 0.3, x, J);
        vw_fieldset_evaluate(f, p, plain);
        for (int k = 0; k < 3; ++k) /* the map itself, bit for bit */
            assert_true(x[k] == plain[k]);
        const double h = 1e-5;
        for (int c = 0; c < 3; ++c) {
            double a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]}, fa[3], fb[3];
            a[c] += h, b[c] -= h;
            vw_fieldset_evaluate(f, a, fa);
            vw_fieldset_evaluate(f, b, fb);
            double ca[3] = {p[0], p[1], p[2]}, cb[3] = {p[0], p[1], p[2]}, ga[3], gb[3];
            ca[c] += 0.3, cb[c] -= 0.3;
            vw_fieldset_evaluate(f, ca, ga);
            vw_fieldset_evaluate(f, cb, gb);
            for (int r = 0; r < 3; ++r) {
                double fd = (fa[r] - fb[r]) / (2.0 * h);
                worst = fmax(worst, fabs(fd - J[r][c]));
                largest = fmax(largest, fabs(J[r][c] - (r == c)));
                coarse = fmax(coarse, fabs((ga[r] - gb[r]) / 0.6 - fd));
            }
        }
    }
    assert_true(coarse > 1e-3); /* what differencing at the coarse step would have given */
    print_message("mesh warp: closed-form J off central differences by at most %.2g (largest "
                  "|J - I| entry %.2f)\n",
                  worst, largest);
    assert_true(largest > 0.05); /* the warp does bend here */
    assert_true(worst < 1e-6);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

static void expect_refused(const char *json, const char *needle) {
    vw_scene scene;
    vw_error err = {0};
    int rc = vw_scene_parse(json, "test", 0.0, &scene, &err);
    if (rc == 0) {
        vw_scene_free(&scene);
        fail_msg("accepted; expected an error with \"%s\"", needle);
    }
    assert_int_equal(rc, 2);
    assert_int_equal(err.code, 2);
    if (!strstr(err.message, needle)) fail_msg("message \"%s\" lacks \"%s\"", err.message, needle);
    assert_null(strchr(err.message, '\n'));
}

static void test_bad_cages_refused(void **state) {
    (void)state;
    if (!vw_tetgen_available()) skip();
    expect_refused(cage_scene("tets", tmp("open.off"), tmp("open.off")), "open cage");
    /* a deformed cage with other vertices */
    cube c;
    make_cube(&c, 2);
    write_off(tmp("small.off"), &c, 0, 0);
    expect_refused(cage_scene("mesh", tmp("rest.off"), tmp("small.off")), "vertices, but");
    /* two cubes through each other: self-intersecting */
    FILE *f = fopen(tmp("cross.off"), "w");
    make_cube(&c, 1);
    fprintf(f, "OFF\n%d %d 0\n", 2 * c.np, 2 * c.nt);
    for (int i = 0; i < 2 * c.np; ++i) {
        const double *p = c.p[i % c.np];
        double o = i < c.np ? 0.0 : 1.0;
        fprintf(f, "%g %g %g\n", p[0] + o, p[1] + 0.5 * o, p[2] + 0.25 * o);
    }
    for (int t = 0; t < 2 * c.nt; ++t) {
        int o = t < c.nt ? 0 : c.np;
        fprintf(f, "3 %d %d %d\n", c.t[t % c.nt][0] + o, c.t[t % c.nt][1] + o,
                c.t[t % c.nt][2] + o);
    }
    fclose(f);
    expect_refused(cage_scene("tets", tmp("cross.off"), tmp("cross.off")), "self-intersecting");
    /* a zero-area triangle */
    f = fopen(tmp("flat.off"), "w");
    fprintf(f, "OFF\n4 4 0\n0 0 0\n1 0 0\n2 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n3 1 2 3\n3 0 2 3\n");
    fclose(f);
    expect_refused(cage_scene("tets", tmp("flat.off"), tmp("flat.off")), "degenerate cage");
    expect_refused(cage_scene("tets", tmp("missing.off"), tmp("missing.off")),
                   "missing.off: cannot open");
    expect_refused(cage_scene("tets", tmp("rest.node"), tmp("rest.off")), "unknown cage format");
}

static void test_bad_meshes_refused(void **state) {
    (void)state;
    FILE *f = fopen(tmp("bad.ele"), "w");
    fprintf(f, "1 4 0\n0 0 1 2 9\n");
    fclose(f);
    f = fopen(tmp("four.node"), "w");
    fprintf(f, "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n");
    fclose(f);
    f = fopen(tmp("three.node"), "w");
    fprintf(f, "3 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n");
    fclose(f);
    f = fopen(tmp("good.ele"), "w");
    fprintf(f, "1 4 0\n0 0 1 2 3\n");
    fclose(f);
    char json[2048];
    snprintf(
        json, sizeof json,
        "{\"voxwarp\":1,\"warps\":[{\"type\":\"tets\",\"mesh\":{\"node\":\"%s\",\"ele\":\"%s\"},"
        "\"deformed\":\"%s\"}]}",
        tmp("four.node"), tmp("bad.ele"), tmp("four.node"));
    expect_refused(json, "is not a point of the .node file");
    snprintf(
        json, sizeof json,
        "{\"voxwarp\":1,\"warps\":[{\"type\":\"tets\",\"mesh\":{\"node\":\"%s\",\"ele\":\"%s\"},"
        "\"deformed\":\"%s\"}]}",
        tmp("four.node"), tmp("good.ele"), tmp("three.node"));
    expect_refused(json, "3 points, but the rest mesh");
    expect_refused("{\"voxwarp\":1,\"warps\":[{\"type\":\"tets\",\"cage\":\"a.off\"}]}",
                   "warps[0].deformed_cage: missing");
}

/* The same cube read from .off, .obj, .ply, ascii .stl and binary .stl: one surface. */
static void test_readers_agree(void **state) {
    (void)state;
    cube c;
    make_cube(&c, 1);
    FILE *f = fopen(tmp("c.obj"), "w");
    for (int i = 0; i < c.np; ++i)
        fprintf(f, "v %g %g %g\n", c.p[i][0], c.p[i][1], c.p[i][2]);
    for (int t = 0; t < c.nt; ++t)
        fprintf(f, "f %d/1 %d/1 %d/1\n", c.t[t][0] + 1, c.t[t][1] + 1, c.t[t][2] + 1);
    fclose(f);
    f = fopen(tmp("c.ply"), "w");
    fprintf(f,
            "ply\nformat ascii 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nelement face %d\nproperty list uchar int vertex_indices\n"
            "end_header\n",
            c.np, c.nt);
    for (int i = 0; i < c.np; ++i)
        fprintf(f, "%g %g %g\n", c.p[i][0], c.p[i][1], c.p[i][2]);
    for (int t = 0; t < c.nt; ++t)
        fprintf(f, "3 %d %d %d\n", c.t[t][0], c.t[t][1], c.t[t][2]);
    fclose(f);
    f = fopen(tmp("c.stl"), "w");
    fprintf(f, "solid cube\n");
    for (int t = 0; t < c.nt; ++t) {
        fprintf(f, "facet normal 0 0 0\nouter loop\n");
        for (int k = 0; k < 3; ++k)
            fprintf(f, "vertex %g %g %g\n", c.p[c.t[t][k]][0], c.p[c.t[t][k]][1],
                    c.p[c.t[t][k]][2]);
        fprintf(f, "endloop\nendfacet\n");
    }
    fprintf(f, "endsolid cube\n");
    fclose(f);
    f = fopen(tmp("b.stl"), "wb");
    unsigned char head[80] = "solid binary but not ascii";
    fwrite(head, 1, 80, f);
    uint32_t nt = (uint32_t)c.nt;
    fwrite(&nt, 4, 1, f); /* little-endian machine */
    for (int t = 0; t < c.nt; ++t) {
        float rec[12] = {0};
        for (int k = 0; k < 3; ++k)
            for (int q = 0; q < 3; ++q)
                rec[3 + 3 * k + q] = (float)c.p[c.t[t][k]][q];
        uint16_t attr = 0;
        fwrite(rec, 4, 12, f);
        fwrite(&attr, 2, 1, f);
    }
    fclose(f);
    write_off(tmp("c.off"), &c, 0, 0);
    const char *files[] = {"c.off", "c.obj", "c.ply", "c.stl", "b.stl"};
    for (int i = 0; i < 5; ++i) {
        vw_surface s;
        char msg[512];
        if (vw_surface_read(tmp(files[i]), &s, msg, sizeof msg)) fail_msg("%s", msg);
        assert_int_equal(s.point_count, c.np);
        assert_int_equal(s.tri_count, c.nt);
        if (vw_surface_check(&s, files[i], msg, sizeof msg)) fail_msg("%s", msg);
        for (int t = 0; t < c.nt; ++t) /* same corners (STL numbers by first appearance) */
            for (int k = 0; k < 3; ++k)
                for (int q = 0; q < 3; ++q)
                    assert_near(s.points[s.tris[t][k]][q], c.p[c.t[t][k]][q], 0);
        vw_surface_free(&s);
    }
}

#define WIRE(EXTRA, W) "{\"voxwarp\":1,\"warps\":[{\"type\":\"wires\"" EXTRA ",\"wires\":[" W "]}]}"

/* Forward map of a wires scene at x (the set's own evaluate). */
static void wire_forward(const char *json, const double x[3], double out[3]) {
    vw_scene scene;
    vw_stack stack;
    tu_build(json, 0.01, &scene, &stack);
    assert_int_equal(stack.levels[0].fields.direction, VW_DEFINES_FORWARD);
    vw_fieldset_evaluate(&stack.levels[0].fields, x, out);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

static void test_wire_translates_and_falls_off(void **state) {
    (void)state;
    const char *json = WIRE("", "{\"reference\":[[0,0,0],[0,0,4]],\"deformed\":[[1,0,0],[1,0,4]],"
                                "\"radius\":2}");
    double x[3] = {0, 0, 2}, y[3];
    wire_forward(json, x, y); /* on the wire: f = 1, moved by W − R */
    assert_near(y[0], 1, 1e-12);
    assert_near(y[1], 0, 1e-12);
    assert_near(y[2], 2, 1e-12);
    double x2[3] = {0, 1, 2};
    wire_forward(json, x2, y); /* d/r = 1/2: f = (1 − 1/4)² */
    assert_near(y[0], 0.5625, 1e-12);
    assert_near(y[1], 1, 1e-12);
    double x3[3] = {0, 2.5, 2};
    wire_forward(json, x3, y); /* beyond r: unmoved */
    assert_near(y[0], 0, 0);
    assert_near(y[1], 2.5, 0);
    /* inverse-mapped, the engine finds the input point */
    vw_scene scene;
    vw_stack stack;
    tu_build(json, 0.01, &scene, &stack);
    double yy[3] = {0.5625, 1, 2}, back[3];
    vw_stack_evaluate(&stack, yy, back);
    assert_near(back[0], 0, 1e-6);
    assert_near(back[1], 1, 1e-6);
    assert_near(back[2], 2, 1e-6);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

static void test_wire_twist_and_scale(void **state) {
    (void)state;
    /* twist π/2 about the z axis wire at full strength on it; at d = r/2 the angle is f·θ */
    const char *json = WIRE("", "{\"reference\":[[0,0,-4],[0,0,4]],\"deformed\":[[0,0,-4],[0,0,4]],"
                                "\"radius\":2,\"twist\":1.5707963267948966,\"scale\":2}");
    double x[3] = {1, 0, 0}, y[3];
    wire_forward(json, x, y);
    double f = 0.5625, ang = f * M_PI / 2, sc = 1 + f;
    assert_near(y[0], sc * cos(ang), 1e-12);
    assert_near(y[1], sc * sin(ang), 1e-12);
    assert_near(y[2], 0, 1e-12);
}

/* Two wires pulling the same point: Singh–Fiume's |Δ|^m blend. */
static void test_two_wires_blend(void **state) {
    (void)state;
    const char *json =
        WIRE(",\"m\":1",
             "{\"reference\":[[0,0,0],[0,0,4]],\"deformed\":[[1,0,0],[1,0,4]],\"radius\":2},"
             "{\"reference\":[[0,0,0],[0,0,4]],\"deformed\":[[0,3,0],[0,3,4]],\"radius\":2}");
    double x[3] = {0, 0, 2}, y[3];
    wire_forward(json, x, y);
    /* Δ1 = (1,0,0), Δ2 = (0,3,0); weights 1 and 3 */
    assert_near(y[0], 0.25, 1e-12);
    assert_near(y[1], 2.25, 1e-12);
}

/* The smooth variant: continuous where the closest point jumps (a right-angle bend). */
static void test_smooth_wire_is_continuous(void **state) {
    (void)state;
    const char *classic = WIRE("", "{\"reference\":[[-4,0,0],[0,0,0],[0,4,0]],"
                                   "\"deformed\":[[-4,0,1],[0,0,1],[0,4,-1]],\"radius\":3}");
    const char *smooth = WIRE(",\"smooth\":true", "{\"reference\":[[-4,0,0],[0,0,0],[0,4,0]],"
                                                  "\"deformed\":[[-4,0,1],[0,0,1],[0,4,-1]],"
                                                  "\"radius\":3,\"curve\":\"catmull-rom\"}");
    /* across the bisector x = −y the classic wire's closest point jumps between the legs */
    double a[3] = {-1.001, 1, 0}, b[3] = {-0.999, 1, 0}, ya[3], yb[3];
    wire_forward(classic, a, ya);
    wire_forward(classic, b, yb);
    double jump_classic = fabs(ya[2] - yb[2]);
    wire_forward(smooth, a, ya);
    wire_forward(smooth, b, yb);
    double jump_smooth = fabs(ya[2] - yb[2]);
    assert_true(jump_classic > 0.1);
    assert_true(jump_smooth < 0.01);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_harmonic_is_affine_for_affine_cages),
        cmocka_unit_test(test_tets_affine_cage_is_affine),
        cmocka_unit_test(test_mesh_affine_cage_is_affine),
        cmocka_unit_test(test_undeformed_is_identity),
        cmocka_unit_test(test_tets_node_ele_inverse_matches_forward),
        cmocka_unit_test(test_mesh_jacobian_closed_form),
        cmocka_unit_test(test_bad_cages_refused),
        cmocka_unit_test(test_bad_meshes_refused),
        cmocka_unit_test(test_readers_agree),
        cmocka_unit_test(test_wire_translates_and_falls_off),
        cmocka_unit_test(test_wire_twist_and_scale),
        cmocka_unit_test(test_two_wires_blend),
        cmocka_unit_test(test_smooth_wire_is_continuous),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
