/* Hierarchical approximation of the mapping (src/engine/adaptive.c): on every voxel of
 * the blocks it covers, the approximated input position is within the tolerance of the
 * exact one — for sharp weights (small a, large b) as well as smooth ones — and smooth
 * warps need far fewer exact evaluations than voxels. */
#include "test_util.h"

#include "engine/adaptive.h"
#include "engine/lattice_fill.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct result {
    double max_error;
    uint64_t evaluations, voxels;
} result;

/* A scene's mapping, with the scene and the stack it is built from. */
typedef struct scene_mapping {
    vw_scene scene;
    vw_stack stack;
    vw_mapping m;
} scene_mapping;

/* The scene's mapping over a grid of 0.05 world units a voxel, index origin at the world's. */
static void build_mapping(const char *json, scene_mapping *sm) {
    const double voxel = 0.05;
    tu_build(json, voxel, &sm->scene, &sm->stack);
    vw_affine i2w = vw_affine_identity(), w2i = vw_affine_identity();
    for (int k = 0; k < 3; ++k)
        i2w.m[k][k] = voxel, w2i.m[k][k] = 1.0 / voxel;
    assert_int_equal(vw_mapping_init(&sm->m, &sm->stack, &i2w, &w2i), 0);
}

static void scene_mapping_free(scene_mapping *sm) {
    vw_mapping_free(&sm->m);
    vw_stack_free(&sm->stack);
    vw_scene_free(&sm->scene);
}

/* The fill's largest error over every voxel's own point; `forward_neighbours` as the voxel
 * loop sets it (0: only a voxel's own point is read), and in *unset the lattice points on the
 * blocks' far faces (forward neighbours alone) left without a position. */
static result measure_points(const char *json, double tolerance, int blocks_per_axis,
                             int forward_neighbours, uint64_t *unset) {
    scene_mapping sm;
    build_mapping(json, &sm);
    vw_lattice l;
    assert_int_equal(vw_lattice_alloc(&l), 0);
    l.forward_neighbours = forward_neighbours;
    vw_adaptive_opts o = {tolerance, 0, 1, NULL, 0};
    result r = {0, 0, 0};
    *unset = 0;
    int half = blocks_per_axis * VW_BLOCK / 2;
    for (int bx = 0; bx < blocks_per_axis; ++bx)
        for (int by = 0; by < blocks_per_axis; ++by)
            for (int bz = 0; bz < blocks_per_axis; ++bz) {
                int32_t origin[3] = {bx * VW_BLOCK - half, by * VW_BLOCK - half,
                                     bz * VW_BLOCK - half};
                vw_lattice_fill(&l, &sm.m, origin, &o);
                for (int i = 0; i <= VW_BLOCK; ++i)
                    for (int j = 0; j <= VW_BLOCK; ++j)
                        for (int k = 0; k <= VW_BLOCK; ++k)
                            if (i == VW_BLOCK || j == VW_BLOCK || k == VW_BLOCK)
                                *unset += !l.state[vw_lattice_index(i, j, k)];
                for (int i = 0; i < VW_BLOCK; ++i)
                    for (int j = 0; j < VW_BLOCK; ++j)
                        for (int k = 0; k < VW_BLOCK; ++k) {
                            double y[3] = {origin[0] + i, origin[1] + j, origin[2] + k}, x[3];
                            vw_mapping_eval(&sm.m, y, x);
                            const double *p = l.pos[vw_lattice_index(i, j, k)];
                            double e =
                                sqrt((p[0] - x[0]) * (p[0] - x[0]) + (p[1] - x[1]) * (p[1] - x[1]) +
                                     (p[2] - x[2]) * (p[2] - x[2]));
                            if (e > r.max_error) r.max_error = e;
                            r.voxels++;
                        }
            }
    r.evaluations = l.evaluations;
    vw_lattice_free(&l);
    scene_mapping_free(&sm);
    return r;
}

static result measure(const char *json, double tolerance, int blocks_per_axis) {
    uint64_t unset;
    return measure_points(json, tolerance, blocks_per_axis, 1, &unset);
}

/* Feature scenes in a 4x4x4-block (128^3 voxel, 6.4 world units) cube around the origin. */
static const char smooth[] =
    "{\"voxwarp\":1,\"warps\":[{\"type\":\"features\",\"weight\":{\"a\":1.0,\"b\":2},\"features\":["
    "{\"kind\":\"point\",\"source\":{\"origin\":[-1,0,0]},\"target\":{\"origin\":[-1.3,0.2,0]}},"
    "{\"kind\":\"point\",\"source\":{\"origin\":[1,0,0]},\"target\":{\"origin\":[1.2,0,0.3]}},"
    "{\"kind\":\"segment\",\"source\":{\"from\":[0,-1,0],\"to\":[0,1,0]},\"target\":{\"from\":[0,-"
    "1,0],\"to\":[0.3,1,0]}}]}]}";
static const char sharp[] =
    "{\"voxwarp\":1,\"warps\":[{\"type\":\"features\",\"weight\":{\"a\":0.05,\"b\":4},\"features\":"
    "["
    "{\"kind\":\"point\",\"source\":{\"origin\":[-1,0,0]},\"target\":{\"origin\":[-1.3,0.2,0]}},"
    "{\"kind\":\"point\",\"source\":{\"origin\":[1.013,0.37,-0.55]},\"target\":{\"origin\":[1.2,0."
    "41,-0.3]}},"
    "{\"kind\":\"box\",\"source\":{\"origin\":[0,-2,0],\"u\":[0.5,0,0],\"v\":[0,0.5,0],\"w\":[0,0,"
    "0.5]},"
    "\"target\":{\"origin\":[0.2,-2,0.1],\"u\":[0.5,0.2,0],\"v\":[0,0.5,0],\"w\":[0,0,0.7]}},"
    "{\"kind\":\"segment\",\"source\":{\"from\":[0,-1,0],\"to\":[0,1,0]},\"target\":{\"from\":[0,-"
    "1,0],\"to\":[0.6,1,0.2]}}]}]}";

static void test_error_bound_smooth(void **state) {
    (void)state;
    result r = measure(smooth, 0.1, 4);
    print_message("smooth: max error %.4f voxels, %llu evaluations for %llu voxels (1 per %.0f)\n",
                  r.max_error, (unsigned long long)r.evaluations, (unsigned long long)r.voxels,
                  (double)r.voxels / (double)r.evaluations);
    assert_true(r.max_error <= 0.1);
    assert_true(r.evaluations * 50 <= r.voxels);
}

static void test_error_bound_sharp(void **state) {
    (void)state;
    double tolerances[] = {0.5, 0.1, 0.02};
    for (int t = 0; t < 3; ++t) {
        result r = measure(sharp, tolerances[t], 4);
        print_message(
            "sharp, tolerance %.2f: max error %.4f voxels, 1 evaluation per %.1f voxels\n",
            tolerances[t], r.max_error, (double)r.voxels / (double)r.evaluations);
        assert_true(r.max_error <= tolerances[t]);
    }
}

/* Many sharp features close together (the benchmark's scene at small scale: 64 points and
 * segments in a ball of radius 54 voxels, a = 4 voxels, b = 2, each moved up to 3 voxels).
 * The map has a kink on every feature's geometry; without refining cubes that may contain
 * one, this scene's error reached 0.18 voxels at tolerance 0.1. */
static void test_error_bound_many_sharp_features(void **state) {
    (void)state;
    static char json[32768];
    uint64_t seed = 12345;
    double R = 2.7; /* world units (voxel 0.05) */
#define VW_RAND()                                                                                  \
    ((double)((seed = seed * 6364136223846793005ull + 1442695040888963407ull) >> 11) /             \
     9007199254740992.0)
    int n = snprintf(json, sizeof json,
                     "{\"voxwarp\":1,\"warps\":[{\"type\":\"features\",\"weight\":{\"a\":0.2,\"b\":"
                     "2},\"features\":[");
    for (int f = 0; f < 64; ++f) {
        double c[3], d[3], e[3];
        for (int k = 0; k < 3; ++k) {
            c[k] = (2 * VW_RAND() - 1) * 0.5 * R;
            d[k] = (2 * VW_RAND() - 1) * 0.085; /* up to ~3 voxels in all */
            e[k] = (2 * VW_RAND() - 1) * 0.1 * R;
        }
        if (f % 2 == 0)
            n += snprintf(json + n, sizeof json - (size_t)n,
                          "%s{\"kind\":\"point\",\"source\":{\"origin\":[%.6f,%.6f,%.6f]},"
                          "\"target\":{\"origin\":[%.6f,%.6f,%.6f]}}",
                          f ? "," : "", c[0] + d[0], c[1] + d[1], c[2] + d[2], c[0], c[1], c[2]);
        else
            n += snprintf(json + n, sizeof json - (size_t)n,
                          ",{\"kind\":\"segment\",\"source\":{\"from\":[%.6f,%.6f,%.6f],\"to\":[%."
                          "6f,%.6f,%.6f]},"
                          "\"target\":{\"from\":[%.6f,%.6f,%.6f],\"to\":[%.6f,%.6f,%.6f]}}",
                          c[0] - e[0] + d[0], c[1] - e[1] + d[1], c[2] - e[2] + d[2],
                          c[0] + e[0] + d[0], c[1] + e[1] - d[1], c[2] + e[2] + d[2], c[0] - e[0],
                          c[1] - e[1], c[2] - e[2], c[0] + e[0], c[1] + e[1], c[2] + e[2]);
    }
#undef VW_RAND
    snprintf(json + n, sizeof json - (size_t)n, "]}]}");
    result r = measure(json, 0.1, 4);
    print_message("64 sharp features: max error %.4f voxels, 1 evaluation per %.1f voxels\n",
                  r.max_error, (double)r.voxels / (double)r.evaluations);
    assert_true(r.max_error <= 0.1);
}

/* The affine case is exact whatever the tolerance: trilinear interpolation reproduces it. */
static void test_affine_exact(void **state) {
    (void)state;
    result r = measure("{\"voxwarp\":1,\"warps\":[{\"type\":\"affine\",\"matrix\":"
                       "[[0.8,0.3,0,0.11],[-0.2,1.1,0.1,0.05],[0,0.2,0.9,-0.3]]}]}",
                       1.0, 2);
    assert_true(r.max_error < 1e-9);
    assert_true(r.evaluations <= 8 * 27);
}

/* A twisted and bent structured tetrahedral mesh (n^3 cubes of 6 Kuhn tetrahedra over
 * [-1.4, 1.4]^3, 14 voxels a cube edge) written as .node/.ele files: the lattice cubes that
 * cross its faces are filled from the tetrahedra's own maps (vw_mapping_affine_pieces), so
 * the default mode is exact there, and needs few exact evaluations. The deformed mesh is
 * moved by `shift` world units along x. */
/* The deformed mesh: the rest one twisted about z, scaled by `scale` about the origin and
 * moved by `shift` along x (world units; 0.05 a voxel). */
static void write_deformed_twisted_mesh(const char *dir, char *json, size_t size, double shift,
                                        double scale) {
    enum { n = 4 };
    /* off the voxel lattice: no voxel on a boundary face, where D jumps (to the identity) */
    const double h = 2.8 / n, o[3] = {-1.3877, -1.3929, -1.3963};
    char path[3][512];
    snprintf(path[0], sizeof path[0], "%s/m.node", dir);
    snprintf(path[1], sizeof path[1], "%s/m.ele", dir);
    snprintf(path[2], sizeof path[2], "%s/d.node", dir);
    FILE *f[3];
    for (int q = 0; q < 3; ++q)
        assert_non_null(f[q] = fopen(path[q], "w"));
    fprintf(f[0], "%d 3 0 0\n", (n + 1) * (n + 1) * (n + 1));
    fprintf(f[2], "%d 3 0 0\n", (n + 1) * (n + 1) * (n + 1));
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j)
            for (int k = 0; k <= n; ++k) {
                int id = (i * (n + 1) + j) * (n + 1) + k;
                double x = o[0] + h * i, y = o[1] + h * j, z = o[2] + h * k, a = 0.35 * z;
                fprintf(f[0], "%d %.17g %.17g %.17g\n", id, x, y, z);
                fprintf(f[2], "%d %.17g %.17g %.17g\n", id,
                        scale * (x * cos(a) - y * sin(a) + 0.08 * z * z) + shift,
                        scale * (x * sin(a) + y * cos(a)), scale * z);
            }
    static const int perm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                   {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    fprintf(f[1], "%d 4 0\n", 6 * n * n * n);
    int t = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k)
                for (int p = 0; p < 6; ++p) {
                    int c[3] = {i, j, k};
                    fprintf(f[1], "%d %d", t++, (c[0] * (n + 1) + c[1]) * (n + 1) + c[2]);
                    for (int s = 0; s < 3; ++s) {
                        c[perm[p][s]]++;
                        fprintf(f[1], " %d", (c[0] * (n + 1) + c[1]) * (n + 1) + c[2]);
                    }
                    fprintf(f[1], "\n");
                }
    for (int q = 0; q < 3; ++q)
        fclose(f[q]);
    snprintf(json, size,
             "{\"voxwarp\":1,\"warps\":[{\"type\":\"tets\",\"mesh\":{\"node\":\"%s\","
             "\"ele\":\"%s\"},\"deformed\":\"%s\"}]}",
             path[0], path[1], path[2]);
}

static void write_shifted_twisted_mesh(const char *dir, char *json, size_t size, double shift) {
    write_deformed_twisted_mesh(dir, json, size, shift, 1.0);
}

static void write_twisted_mesh(const char *dir, char *json, size_t size) {
    write_shifted_twisted_mesh(dir, json, size, 0.0);
}

static void remove_mesh(const char *dir) {
    const char *names[] = {"m.node", "m.ele", "d.node"};
    for (int q = 0; q < 3; ++q) {
        char path[512];
        snprintf(path, sizeof path, "%s/%s", dir, names[q]);
        remove(path);
    }
    rmdir(dir);
}

static void test_tets_pieces_exact(void **state) {
    (void)state;
    char dir[] = "/tmp/vw_test_adaptive_XXXXXX", json[2048];
    assert_non_null(mkdtemp(dir));
    write_twisted_mesh(dir, json, sizeof json);
    /* 64^3 voxels over [-1.6, 1.6]^3: the mesh, its boundary and around */
    result r = measure(json, 0.1, 2);
    print_message("twisted tets: max error %.2g voxels, 1 evaluation per %.1f voxels\n",
                  r.max_error, (double)r.voxels / (double)r.evaluations);
    assert_true(r.max_error <= 1e-9);
    /* 32^3 voxels over [-0.8, 0.8]^3, inside the mesh: no evaluation where a piece holds */
    r = measure(json, 0.1, 1);
    print_message("inside: max error %.2g voxels, 1 evaluation per %.1f voxels\n", r.max_error,
                  (double)r.voxels / (double)r.evaluations);
    assert_true(r.max_error <= 1e-9);
    assert_true(r.evaluations * 8 <= r.voxels);
    /* where voxels read their own points alone (no Jacobian), the piece fill leaves the
     * blocks' far faces (forward neighbours only) unset, and the own points stay exact */
    uint64_t unset_closed, unset_own;
    result closed = measure_points(json, 0.1, 2, 1, &unset_closed);
    result own = measure_points(json, 0.1, 2, 0, &unset_own);
    print_message("own points only: max error %.2g voxels, far-face points unset %llu (closed "
                  "leaves: %llu)\n",
                  own.max_error, (unsigned long long)unset_own, (unsigned long long)unset_closed);
    assert_true(own.max_error <= 1e-9 && closed.max_error <= 1e-9);
    assert_true(unset_own > unset_closed);
    remove_mesh(dir);
}

/* The same mesh over an input whose only active voxels are one occupancy cell: the cubes
 * that cross the deformed mesh's boundary away from it have their outside points culled
 * unevaluated (the identity or no preimage: background either way, vw_pieces_outside).
 * Every voxel the fill keeps must hold D exactly, and every voxel it culls must show
 * nothing of the input: no preimage, or one whose stencil, padded as the sampler pads it,
 * misses the active cell. */
typedef struct culled_result {
    uint64_t kept, culled, wrongly_culled, evaluations;
    double max_error;
} culled_result;

static culled_result fill_over_cell(const char *json, const int32_t cell_origin[3], int log2cell) {
    scene_mapping sm;
    build_mapping(json, &sm);
    const double tolerance = 0.1;
    uint32_t sat[8] = {0, 0, 0, 0, 0, 0, 0, 1}; /* prefix sums of the one occupied cell */
    vw_occupancy occ = {
        {cell_origin[0], cell_origin[1], cell_origin[2]}, {1, 1, 1}, log2cell, sat, 0};
    const vw_occupancy *grids[1] = {&occ};
    vw_adaptive_opts o = {tolerance, 0, 1, grids, 1};
    vw_lattice l;
    assert_int_equal(vw_lattice_alloc(&l), 0);
    culled_result r = {0, 0, 0, 0, 0.0};
    for (int b = 0; b < 8; ++b) { /* 64^3 voxels over [-1.6, 1.6]^3 */
        int32_t origin[3] = {(b & 1) ? 0 : -VW_BLOCK, (b & 2) ? 0 : -VW_BLOCK,
                             (b & 4) ? 0 : -VW_BLOCK};
        vw_lattice_fill(&l, &sm.m, origin, &o);
        for (int i = 0; i < VW_BLOCK; ++i)
            for (int j = 0; j < VW_BLOCK; ++j)
                for (int k = 0; k < VW_BLOCK; ++k) {
                    double y[3] = {origin[0] + i, origin[1] + j, origin[2] + k}, x[3];
                    vw_mapping_eval(&sm.m, y, x);
                    if (l.culled[(i * VW_BLOCK + j) * VW_BLOCK + k]) {
                        r.culled++;
                        if (!isfinite(x[0])) continue;
                        int64_t lo[3],
                            hi[3]; /* the stencil's reach (1), padded as vw_fill_misses_input */
                        for (int q = 0; q < 3; ++q) {
                            lo[q] = (int64_t)floor(x[q] - (tolerance + 1 + 1));
                            hi[q] = (int64_t)ceil(x[q] + (tolerance + 1 + 1));
                        }
                        r.wrongly_culled += (uint64_t)vw_occupancy_any(&occ, lo, hi);
                        continue;
                    }
                    r.kept++;
                    const double *p = l.pos[vw_lattice_index(i, j, k)];
                    for (int q = 0; q < 3; ++q)
                        r.max_error = fmax(r.max_error, fabs(p[q] - x[q]));
                }
    }
    r.evaluations = l.evaluations;
    print_message("cell at %d,%d,%d (%d voxels): %llu voxels kept (max error %.2g), %llu "
                  "culled, %llu evaluations\n",
                  cell_origin[0], cell_origin[1], cell_origin[2], 1 << log2cell,
                  (unsigned long long)r.kept, r.max_error, (unsigned long long)r.culled,
                  (unsigned long long)r.evaluations);
    vw_lattice_free(&l);
    scene_mapping_free(&sm);
    return r;
}

static void test_tets_outside_culled(void **state) {
    (void)state;
    char dir[] = "/tmp/vw_test_adaptive_XXXXXX", json[2048];
    assert_non_null(mkdtemp(dir));
    write_twisted_mesh(dir, json, sizeof json);
    /* a 16^3 cell about the centre, deep in the rest mesh (its faces near ±28 voxels): the
     * boundary's cubes all cull their outside, so evaluations are few */
    const int32_t centre[3] = {-8, -8, -8};
    culled_result r = fill_over_cell(json, centre, 4);
    assert_int_equal(r.wrongly_culled, 0);
    assert_true(r.max_error <= 1e-9);
    assert_true(r.kept > 0 && r.culled > r.kept);
    /* 42 043 evaluations without the outside; 520 with it asked of whole cubes alone (the
     * cubes whose image meets the cell refined to 4-cubes); 64 asked point by point too */
    assert_true(r.evaluations * 1000 <= r.kept + r.culled);
    /* a 32^3 cell across the +x face (x from 16 to 48): outside points that the identity
     * takes into it must be kept (a rule that culled every outside point fails here) */
    const int32_t across[3] = {16, -16, -16};
    r = fill_over_cell(json, across, 5);
    assert_int_equal(r.wrongly_culled, 0);
    assert_true(r.max_error <= 1e-9);
    assert_true(r.kept > 0 && r.culled > 0);
    remove_mesh(dir);
}

/* Leaves the piecewise fill marks uniform (vw_lattice.uniform) are not filled: each must
 * be one whose every voxel lies in a piece (not in the pieces' outside, unless a cube wholly
 * in the outside was filled as its affine map) and maps inside the box it hands on, and that box
 * must be one the owner's uniform_fn accepted. Here uniform_fn accepts boxes within a region about
 * the centre; the twisted mesh's boundary (±28 voxels, NaN or the identity beyond it) must keep
 * leaves across it out. */
typedef struct uniform_region {
    double lo[3], hi[3];
    int calls;
} uniform_region;

static int uniform_inside(void *user, int leaf, const double lo[3], const double hi[3]) {
    uniform_region *u = user;
    assert_true(leaf >= -1 && leaf < VW_LEAVES); /* -1: a cube's image (vw__fill_by_value) */
    u->calls++;
    for (int q = 0; q < 3; ++q)
        if (!(lo[q] >= u->lo[q] && hi[q] <= u->hi[q])) return 0;
    return 1;
}

/* The input: one occupied cell of 2^log2cell voxels from index `lo` on each axis; the
 * lattice's uniform_fn accepts boxes in [-40, 40]² × [-40, 8], so some leaves are refused. */
typedef struct uniform_fixture {
    uint32_t sat[8];
    vw_occupancy occ;
    const vw_occupancy *grids[1];
    vw_adaptive_opts o;
    uniform_region u;
    vw_lattice l;
} uniform_fixture;

static void uniform_fixture_init(uniform_fixture *f, int32_t lo, int log2cell) {
    memset(f, 0, sizeof *f);
    f->sat[7] = 1; /* the prefix sums of one occupied cell */
    f->occ = (vw_occupancy){{lo, lo, lo}, {1, 1, 1}, log2cell, f->sat, 0};
    f->grids[0] = &f->occ;
    f->o = (vw_adaptive_opts){0.1, 0, 1, f->grids, 1};
    f->u = (uniform_region){{-40.0, -40.0, -40.0}, {40.0, 40.0, 8.0}, 0};
    assert_int_equal(vw_lattice_alloc(&f->l), 0);
    f->l.uniform_fn = uniform_inside, f->l.uniform_user = &f->u;
}

/* Is output voxel y in one of the cage's pieces (a deformed tetrahedron), not in their
 * outside? (The set's own pieces, in world units: 0.05 a voxel, build_mapping.) */
static int in_some_piece(const vw_stack *stack, const double y[3]) {
    static vw_affine_piece pieces[64];
    vw_pieces_outside outside;
    double w[3] = {0.05 * y[0], 0.05 * y[1], 0.05 * y[2]};
    int n = vw_stack_level_affine_pieces(stack, 0, w, w, 64, pieces, &outside);
    assert_true(n >= 0);
    for (int p = 0; p < n; ++p) {
        int inside = 1;
        for (int r = 0; r < 4; ++r)
            inside &= pieces[p].plane[r][0] * w[0] + pieces[p].plane[r][1] * w[1] +
                          pieces[p].plane[r][2] * w[2] + pieces[p].plane[r][3] >=
                      -1e-12;
        if (inside) return 1;
    }
    return 0;
}

static void test_tets_uniform_leaves(void **state) {
    (void)state;
    char dir[] = "/tmp/vw_test_adaptive_XXXXXX", json[2048];
    assert_non_null(mkdtemp(dir));
    /* the deformed mesh moved by 76 voxels along x, off its rest place: the identity of
     * the output around it (its outside) misses the input, which fills the rest mesh's
     * region, so the cubes across its boundary cull their outside and reach the leaves */
    write_shifted_twisted_mesh(dir, json, sizeof json, 76 * 0.05);
    scene_mapping sm;
    build_mapping(json, &sm);
    uniform_fixture f; /* the input over [-32, 32)³ */
    uniform_fixture_init(&f, -32, 6);
    uint64_t uniform = 0, filled = 0;
    double max_error = 0.0;
    for (int b = 0; b < 12; ++b) { /* x from 32 to 128, y and z from -32 to 32 */
        int32_t origin[3] = {32 + (b % 3) * VW_BLOCK, (b / 3) & 1 ? 0 : -VW_BLOCK,
                             (b / 6) & 1 ? 0 : -VW_BLOCK};
        vw_lattice_fill(&f.l, &sm.m, origin, &f.o);
        for (int leaf = 0; leaf < VW_LEAVES; ++leaf) {
            int at[3] = {(leaf / (VW_LEAVES_PER_AXIS * VW_LEAVES_PER_AXIS)) * 8,
                         (leaf / VW_LEAVES_PER_AXIS) % VW_LEAVES_PER_AXIS * 8,
                         leaf % VW_LEAVES_PER_AXIS * 8};
            assert_int_equal(vw_lattice_leaf(at[0], at[1], at[2]), leaf);
            const double(*box)[3] = f.l.uniform_box[leaf];
            if (f.l.uniform[leaf]) {
                uniform++;
                for (int q = 0; q < 3; ++q)
                    assert_true(box[0][q] >= f.u.lo[q] && box[1][q] <= f.u.hi[q]);
            }
            for (int n = 0; n < 512; ++n) {
                int i = at[0] + (n >> 6), j = at[1] + ((n >> 3) & 7), k = at[2] + (n & 7);
                double y[3] = {origin[0] + i, origin[1] + j, origin[2] + k}, x[3];
                vw_mapping_eval(&sm.m, y, x);
                if (f.l.uniform[leaf]) {
                    /* in a piece; or in the outside, where a cube that lies wholly in it
                     * is filled as the affine map it is (vw__cull_leaves marks those) */
                    if (!in_some_piece(&sm.stack, y)) {
                        const double *p = f.l.pos[vw_lattice_index(i, j, k)];
                        for (int q = 0; q < 3; ++q)
                            assert_true(fabs(p[q] - x[q]) <= 1e-9);
                    }
                    /* (a filled leaf's box holds its filled positions, which are the map's
                     * up to rounding: test_uniform_leaves_filled) */
                    for (int q = 0; q < 3; ++q)
                        if (!(x[q] >= box[0][q] - 1e-9 && x[q] <= box[1][q] + 1e-9))
                            fail_msg("voxel (%g, %g, %g) of a uniform leaf maps to %.17g, outside "
                                     "[%.17g, %.17g]",
                                     y[0], y[1], y[2], x[q], box[0][q], box[1][q]);
                    continue;
                }
                if (f.l.culled[(i * VW_BLOCK + j) * VW_BLOCK + k]) continue;
                filled++;
                const double *p = f.l.pos[vw_lattice_index(i, j, k)];
                for (int q = 0; q < 3; ++q)
                    max_error = fmax(max_error, fabs(p[q] - x[q]));
            }
        }
    }
    print_message("uniform leaves %llu (%d boxes asked), %llu voxels filled, max error %.2g\n",
                  (unsigned long long)uniform, f.u.calls, (unsigned long long)filled, max_error);
    assert_true(uniform >= 3 && (int)uniform < f.u.calls && uniform == f.l.uniform_leaves);
    assert_true(filled > 0 && max_error <= 1e-9);
    vw_lattice_free(&f.l);
    scene_mapping_free(&sm);
    remove_mesh(dir);
}

/* A leaf whose filled positions lie in the region uniform_fn accepts is marked uniform by
 * the box of its positions (vw_fill_mark_uniform, which the piecewise fill asks again of
 * a kept leaf after filling it); not if one of them has no preimage (NaN, as in a cage's
 * rest mesh that the deformed one left): that voxel is background, not the region's value.
 * A box that ignored the NaN (vw_box3_grow does) would mark it. */
static void test_mark_uniform_refuses_no_preimage(void **state) {
    (void)state;
    uniform_fixture f; /* accepts boxes in [-40, 40]² × [-40, 8] */
    uniform_fixture_init(&f, -32, 6);
    const int32_t origin[3] = {0, 0, 0};
    vw_fill_ctx c = {&f.l, NULL, origin, &f.o};
    const int nan_at[3][3] = {{-1, -1, -1}, {3, 4, 5}, {7, 7, 7}}; /* none, inside, a corner */
    for (int t = 0; t < 3; ++t) {
        for (int i = 0; i <= 8; ++i)
            for (int j = 0; j <= 8; ++j)
                for (int k = 0; k <= 8; ++k) {
                    double *p = f.l.pos[vw_lattice_index(i, j, k)];
                    p[0] = 0.5 * i - 2.0, p[1] = 0.5 * j + 1.0, p[2] = 0.5 * k - 3.0;
                    if (i == nan_at[t][0] && j == nan_at[t][1] && k == nan_at[t][2])
                        p[0] = p[1] = p[2] = NAN;
                    f.l.state[vw_lattice_index(i, j, k)] = 1;
                    f.l.folded[vw_lattice_index(i, j, k)] = 0;
                }
        f.l.uniform[0] = 0;
        vw_fill_mark_uniform(&c, 0, 0, 0, 0, NULL);
        if (t == 0)
            assert_int_equal(f.l.uniform[0], 1);
        else if (f.l.uniform[0])
            fail_msg("a leaf with no preimage at (%d, %d, %d) was marked uniform", nan_at[t][0],
                     nan_at[t][1], nan_at[t][2]);
    }
    vw_lattice_free(&f.l);
}

/* A leaf across the boundary of a shrunken cage: its points inside map into the input's
 * uniform region, those in the shell between the deformed and the rest mesh have no
 * preimage (NaN: background). No leaf with such a voxel may be marked uniform: every voxel
 * of every uniform leaf has a preimage, inside the leaf's box. (Such leaves are mostly
 * filled in small cubes, whose check points find the shell; test_mark_uniform_refuses_no_preimage
 * asks the marking itself.) */
static void test_tets_no_preimage_not_uniform(void **state) {
    (void)state;
    char dir[] = "/tmp/vw_test_adaptive_XXXXXX", json[2048];
    assert_non_null(mkdtemp(dir));
    write_deformed_twisted_mesh(dir, json, sizeof json, 0.0, 0.8); /* faces near ±22 voxels */
    scene_mapping sm;
    build_mapping(json, &sm);
    uniform_fixture f; /* the input over [-32, 32)³ */
    uniform_fixture_init(&f, -32, 6);
    uint64_t uniform = 0, mixed = 0; /* mixed: kept leaves with voxels with and without one */
    for (int b = 0; b < 8; ++b) {
        int32_t origin[3] = {(b & 1) ? 0 : -VW_BLOCK, (b & 2) ? 0 : -VW_BLOCK,
                             (b & 4) ? 0 : -VW_BLOCK};
        vw_lattice_fill(&f.l, &sm.m, origin, &f.o);
        for (int leaf = 0; leaf < VW_LEAVES; ++leaf) {
            int at[3] = {(leaf / (VW_LEAVES_PER_AXIS * VW_LEAVES_PER_AXIS)) * 8,
                         (leaf / VW_LEAVES_PER_AXIS) % VW_LEAVES_PER_AXIS * 8,
                         leaf % VW_LEAVES_PER_AXIS * 8};
            const double(*box)[3] = f.l.uniform_box[leaf];
            int none = 0, some = 0;
            for (int n = 0; n < 512; ++n) {
                int i = at[0] + (n >> 6), j = at[1] + ((n >> 3) & 7), k = at[2] + (n & 7);
                double y[3] = {origin[0] + i, origin[1] + j, origin[2] + k}, x[3];
                vw_mapping_eval(&sm.m, y, x);
                int has = x[0] == x[0];
                none |= !has, some |= has;
                if (!f.l.uniform[leaf]) continue;
                for (int q = 0; q < 3; ++q)
                    if (!(x[q] >= box[0][q] - 1e-9 && x[q] <= box[1][q] + 1e-9))
                        fail_msg("voxel (%g, %g, %g) of a uniform leaf maps to %.17g, outside "
                                 "[%.17g, %.17g]",
                                 y[0], y[1], y[2], x[q], box[0][q], box[1][q]);
            }
            uniform += f.l.uniform[leaf];
            mixed += none && some && !f.l.culled[(at[0] * VW_BLOCK + at[1]) * VW_BLOCK + at[2]];
        }
    }
    print_message("uniform leaves %llu, kept leaves across the shell's inner face %llu\n",
                  (unsigned long long)uniform, (unsigned long long)mixed);
    assert_true(uniform >= 8 && mixed >= 8 && uniform == f.l.uniform_leaves);
    vw_lattice_free(&f.l);
    scene_mapping_free(&sm);
    remove_mesh(dir);
}

/* A map with no preimage anywhere (NaN at every point, as inside a cage's rest mesh that the
 * deformed one left) culls the block whole: the box of its points is empty, which must not
 * reach floor(±inf) → int64 (UB). Before the fix this test ran into "runtime error: inf is
 * outside the range of representable values of type 'long int'" with UBSan's
 * float-cast-overflow check (part of clang's -fsanitize=undefined; gcc's needs it named). */
static void vw__nowhere(const vw_fieldset *f, const double p[3], double out[3]) {
    (void)f, (void)p;
    out[0] = out[1] = out[2] = NAN;
}

/* The affine and interpolated fills mark leaves uniform too (vw__cull_leaves): their
 * positions are filled, and every one of a uniform leaf's 512 must lie in the box it hands
 * on, a box uniform_fn accepted; leaves reaching beyond the accepted region stay sampled.
 * An affine map (the whole-block fill) and the smooth feature scene (cubes interpolated
 * between exact points, whose faces may hold a neighbour's exact evaluations). */
static void check_uniform_leaves_filled(const char *json, const char *what) {
    scene_mapping sm;
    build_mapping(json, &sm);
    uniform_fixture f; /* the input over [-64, 64)³ */
    uniform_fixture_init(&f, -64, 7);
    uint64_t uniform = 0, sampled = 0;
    for (int b = 0; b < 64; ++b) { /* the 4x4x4 blocks over [-64, 64)³ */
        int32_t origin[3] = {(b & 3) * VW_BLOCK - 64, (b >> 2 & 3) * VW_BLOCK - 64,
                             (b >> 4 & 3) * VW_BLOCK - 64};
        vw_lattice_fill(&f.l, &sm.m, origin, &f.o);
        for (int leaf = 0; leaf < VW_LEAVES; ++leaf) {
            int at[3] = {(leaf / (VW_LEAVES_PER_AXIS * VW_LEAVES_PER_AXIS)) * 8,
                         (leaf / VW_LEAVES_PER_AXIS) % VW_LEAVES_PER_AXIS * 8,
                         leaf % VW_LEAVES_PER_AXIS * 8};
            if (!f.l.uniform[leaf]) {
                sampled += !f.l.culled[(at[0] * VW_BLOCK + at[1]) * VW_BLOCK + at[2]];
                continue;
            }
            uniform++;
            const double(*box)[3] = f.l.uniform_box[leaf];
            for (int q = 0; q < 3; ++q)
                assert_true(box[0][q] >= f.u.lo[q] && box[1][q] <= f.u.hi[q]);
            for (int n = 0; n < 512; ++n) {
                int i = at[0] + (n >> 6), j = at[1] + ((n >> 3) & 7), k = at[2] + (n & 7);
                const double *p = f.l.pos[vw_lattice_index(i, j, k)];
                for (int q = 0; q < 3; ++q)
                    if (!(p[q] >= box[0][q] && p[q] <= box[1][q]))
                        fail_msg("%s: voxel (%d, %d, %d) of a uniform leaf reads at %g, outside "
                                 "[%g, %g]",
                                 what, origin[0] + i, origin[1] + j, origin[2] + k, p[q], box[0][q],
                                 box[1][q]);
            }
        }
    }
    print_message("%s: uniform leaves %llu, sampled %llu (%d boxes asked)\n", what,
                  (unsigned long long)uniform, (unsigned long long)sampled, f.u.calls);
    assert_true(uniform >= 8 && sampled >= 8 && uniform == f.l.uniform_leaves);
    vw_lattice_free(&f.l);
    scene_mapping_free(&sm);
}

static void test_uniform_leaves_filled(void **state) {
    (void)state;
    check_uniform_leaves_filled("{\"voxwarp\": 1, \"warps\": [{\"type\": \"affine\", \"matrix\": "
                                "[[0.98, -0.17, 0.05, 0.013], "
                                "[0.17, 0.98, 0, -0.02], [0, 0.03, 1.04, 0.031]]}]}",
                                "affine");
    check_uniform_leaves_filled(smooth, "smooth features");
}

/* vw_mapping_range_box holds the map of every point of the box: random boxes of 1 to 32
 * voxels, each sampled at its corners and at 64 random points, for the smooth and sharp
 * feature scenes (boxes and segments turn and scale). A warp defined forward gives no box. */
static double check_range_box(const char *json, const char *what) {
    scene_mapping sm;
    build_mapping(json, &sm);
    uint64_t seed = 7;
    double widest = 0.0;
    for (int b = 0; b < 400; ++b) {
        double s = (double)(1 << (b % 6)), lo[3], hi[3], rlo[3], rhi[3];
        for (int q = 0; q < 3; ++q) {
            lo[q] = tu_rand(&seed, -70.0, 40.0);
            hi[q] = lo[q] + s;
        }
        assert_int_equal(vw_mapping_range_box(&sm.m, lo, hi, rlo, rhi), 1);
        for (int n = 0; n < 72; ++n) {
            double y[3], x[3];
            for (int q = 0; q < 3; ++q)
                y[q] = n < 8 ? ((n >> q & 1) ? hi[q] : lo[q]) : tu_rand(&seed, lo[q], hi[q]);
            vw_mapping_eval(&sm.m, y, x);
            for (int q = 0; q < 3; ++q)
                if (!(x[q] >= rlo[q] - 1e-9 && x[q] <= rhi[q] + 1e-9))
                    fail_msg("%s: the map of (%g, %g, %g) has %g on axis %d, outside [%g, %g]",
                             what, y[0], y[1], y[2], x[q], q, rlo[q], rhi[q]);
        }
        for (int q = 0; q < 3; ++q)
            widest = fmax(widest, rhi[q] - rlo[q] - s);
    }
    print_message("%s: range boxes at most %.1f voxels wider than their boxes\n", what, widest);
    scene_mapping_free(&sm);
    return widest;
}

static void test_range_box(void **state) {
    (void)state;
    /* the smooth scene's terms move points by at most 0.36 world units (7 voxels) within
     * the boxes, turning little: its boxes are not much wider */
    assert_true(check_range_box(smooth, "smooth features") < 24.0);
    check_range_box(sharp, "sharp features");
    scene_mapping sm;
    build_mapping(
        "{\"voxwarp\": 1, \"warps\": [{\"type\": \"bend\", \"origin\": [0, 0, 0], "
        "\"axis\": [0, 0, 1], \"toward\": [1, 0, 0], \"rate\": 0.2, \"range\": [-1, 1]}]}",
        &sm);
    double lo[3] = {0, 0, 0}, hi[3] = {4, 4, 4}, rlo[3], rhi[3];
    assert_int_equal(vw_mapping_range_box(&sm.m, lo, hi, rlo, rhi), 0);
    scene_mapping_free(&sm);
}

/* Cubes filled by value (vw__fill_by_value): wherever the fill says a voxel's values were
 * proved, not its position, both its exact position and the one filled lie in the region
 * the fixture's uniform_fn accepts, so they read the same input; every other voxel is
 * within the tolerance; and the fill takes fewer evaluations than without uniform_fn. */
static void test_fill_by_value(void **state) {
    (void)state;
    scene_mapping sm;
    build_mapping(sharp, &sm);
    uint64_t evaluations[2] = {0, 0}, by_value = 0;
    for (int pass = 0; pass < 2; ++pass) { /* without, then with, uniform_fn */
        uniform_fixture f;
        uniform_fixture_init(&f, -64, 7);
        if (!pass) f.l.uniform_fn = NULL;
        f.l.forward_neighbours = 0; /* as the voxel loop sets it with a uniform_fn */
        double worst = 0.0;
        for (int b = 0; b < 64; ++b) {
            int32_t origin[3] = {(b & 3) * VW_BLOCK - 64, (b >> 2 & 3) * VW_BLOCK - 64,
                                 (b >> 4 & 3) * VW_BLOCK - 64};
            vw_lattice_fill(&f.l, &sm.m, origin, &f.o);
            for (int v = 0; v < VW_BLOCK * VW_BLOCK * VW_BLOCK; ++v) {
                if (f.l.culled[v]) continue;
                int i = v / (VW_BLOCK * VW_BLOCK), j = v / VW_BLOCK % VW_BLOCK, k = v % VW_BLOCK;
                double y[3] = {origin[0] + i, origin[1] + j, origin[2] + k}, x[3];
                vw_mapping_eval(&sm.m, y, x);
                const double *p = f.l.pos[vw_lattice_index(i, j, k)];
                if (!f.l.by_value[v]) {
                    worst = fmax(worst, sqrt((p[0] - x[0]) * (p[0] - x[0]) +
                                             (p[1] - x[1]) * (p[1] - x[1]) +
                                             (p[2] - x[2]) * (p[2] - x[2])));
                    continue;
                }
                assert_int_equal(pass, 1);
                by_value++;
                for (int q = 0; q < 3; ++q)
                    if (!(x[q] >= f.u.lo[q] && x[q] <= f.u.hi[q] && p[q] >= f.u.lo[q] &&
                          p[q] <= f.u.hi[q]))
                        fail_msg("voxel (%g, %g, %g) filled by value: exact %g, filled %g on axis "
                                 "%d, the region [%g, %g]",
                                 y[0], y[1], y[2], x[q], p[q], q, f.u.lo[q], f.u.hi[q]);
            }
        }
        evaluations[pass] = f.l.evaluations;
        print_message("pass %d: max error %.4f\n", pass, worst);
        assert_true(worst <= 0.1);
        assert_true(pass == 0 || by_value == f.l.by_value_voxels);
        vw_lattice_free(&f.l);
    }
    print_message("by value: %llu voxels; %llu evaluations, %llu without\n",
                  (unsigned long long)by_value, (unsigned long long)evaluations[1],
                  (unsigned long long)evaluations[0]);
    assert_true(by_value > 100000 && evaluations[1] < evaluations[0]);
    scene_mapping_free(&sm);
}

/* A block's fill depends on that block alone, not on what the lattice held before: the
 * same blocks filled by one lattice in turn and by one whose positions are overwritten
 * with NaN (which a box grown by it ignores) before each fill give the same culled,
 * by-value and uniform flags and the same positions wherever the voxel loop reads them (the
 * threads take blocks in any order). A cube filled by value sets its own points, not its
 * far faces: its leaves' culling must not read those. */
static void test_fill_independent_of_history(void **state) {
    (void)state;
    scene_mapping sm;
    build_mapping(sharp, &sm);
    uniform_fixture reused, poisoned;
    uniform_fixture_init(&reused, -16, 5); /* one occupied cell of 32³: leaves beside it cull */
    uniform_fixture_init(&poisoned, -16, 5);
    reused.l.forward_neighbours = poisoned.l.forward_neighbours = 0;
    const size_t points = (size_t)VW_LATTICE * VW_LATTICE * VW_LATTICE;
    const size_t voxels = (size_t)VW_BLOCK * VW_BLOCK * VW_BLOCK;
    for (int b = 0; b < 64; ++b) {
        int32_t origin[3] = {(b & 3) * VW_BLOCK - 64, (b >> 2 & 3) * VW_BLOCK - 64,
                             (b >> 4 & 3) * VW_BLOCK - 64};
        for (size_t n = 0; n < points; ++n)
            for (int q = 0; q < 3; ++q)
                poisoned.l.pos[n][q] = NAN;
        vw_lattice_fill(&reused.l, &sm.m, origin, &reused.o);
        vw_lattice_fill(&poisoned.l, &sm.m, origin, &poisoned.o);
        assert_memory_equal(reused.l.culled, poisoned.l.culled, voxels);
        assert_memory_equal(reused.l.by_value, poisoned.l.by_value, voxels);
        assert_memory_equal(reused.l.uniform, poisoned.l.uniform, sizeof reused.l.uniform);
        for (size_t v = 0; v < voxels; ++v) {
            int i = (int)(v / (VW_BLOCK * VW_BLOCK)), j = (int)(v / VW_BLOCK % VW_BLOCK),
                k = (int)(v % VW_BLOCK);
            if (reused.l.culled[v] || reused.l.uniform[vw_lattice_leaf(i, j, k)]) continue;
            assert_memory_equal(reused.l.pos[vw_lattice_index(i, j, k)],
                                poisoned.l.pos[vw_lattice_index(i, j, k)], 3 * sizeof(double));
        }
    }
    assert_true(reused.l.by_value_voxels > 0);
    vw_lattice_free(&reused.l);
    vw_lattice_free(&poisoned.l);
    scene_mapping_free(&sm);
}

/* The mapping of one level whose fields are `methods` alone, in index space, with the
 * level and stack it points to. */
typedef struct one_field {
    vw_stack_level level;
    vw_stack stack;
    vw_mapping m;
} one_field;

static void one_field_init(one_field *f, const vw_fieldset_methods *methods) {
    memset(f, 0, sizeof *f);
    f->level.fields.methods = methods;
    f->level.fields.method = VW_SCALE_DISPLACEMENT;
    f->stack.levels = &f->level, f->stack.count = 1;
    vw_affine id = vw_affine_identity();
    assert_int_equal(vw_mapping_init(&f->m, &f->stack, &id, &id), 0);
}

static void test_no_preimage_block_culled(void **state) {
    (void)state;
    static const vw_fieldset_methods methods = {.evaluate = vw__nowhere};
    one_field field;
    one_field_init(&field, &methods);
    vw_occupancy occ;
    memset(&occ, 0, sizeof occ);
    occ.empty = 1;
    const vw_occupancy *grids[1] = {&occ};
    vw_adaptive_opts o = {0.1, 0, 1, grids, 1};
    vw_lattice l;
    assert_int_equal(vw_lattice_alloc(&l), 0);
    int32_t origin[3] = {0, 0, 0};
    assert_int_equal(vw_lattice_fill(&l, &field.m, origin, &o), 1);
    assert_int_equal(l.culled_voxels, (uint64_t)VW_BLOCK * VW_BLOCK * VW_BLOCK);
    vw_lattice_free(&l);
    vw_mapping_free(&field.m);
}

/* The identity, but no preimage (NaN) within 2.5 voxels of the block's centre (16, 16,
 * 16): a hole that only the 27-point check's centre point sees. */
static void vw__holed(const vw_fieldset *f, const double p[3], double out[3]) {
    (void)f;
    double d2 = 0.0;
    for (int q = 0; q < 3; ++q)
        d2 += (p[q] - 16.0) * (p[q] - 16.0);
    for (int q = 0; q < 3; ++q)
        out[q] = d2 < 2.5 * 2.5 ? NAN : p[q];
}

/* An exact point with no preimage fails the interpolant's check (its error is not a number,
 * not 0): a cube interpolated over the hole would give its voxels positions, hence values,
 * where they have none (background). Every voxel of the block that is not culled has the
 * exact map's answer there: a position within the tolerance, or NaN. */
static void test_no_preimage_point_not_interpolated(void **state) {
    (void)state;
    static const vw_fieldset_methods methods = {.evaluate = vw__holed};
    one_field field;
    one_field_init(&field, &methods);
    uniform_fixture f; /* one occupied cell over the block */
    uniform_fixture_init(&f, 0, 6);
    f.l.uniform_fn = NULL; /* positions alone: no leaf left unfilled as of one value */
    const vw_lattice *l = &f.l;
    int32_t origin[3] = {0, 0, 0};
    vw_lattice_fill(&f.l, &field.m, origin, &f.o);
    uint64_t holes = 0;
    for (int i = 0; i < VW_BLOCK; ++i)
        for (int j = 0; j < VW_BLOCK; ++j)
            for (int k = 0; k < VW_BLOCK; ++k) {
                if (l->culled[(i * VW_BLOCK + j) * VW_BLOCK + k]) continue;
                double y[3] = {i, j, k}, x[3];
                vw_mapping_eval(&field.m, y, x);
                const double *p = l->pos[vw_lattice_index(i, j, k)];
                if (x[0] != x[0]) {
                    holes++;
                    if (p[0] == p[0])
                        fail_msg("voxel (%d, %d, %d) has no preimage but was given (%g, %g, %g)", i,
                                 j, k, p[0], p[1], p[2]);
                    continue;
                }
                for (int q = 0; q < 3; ++q)
                    if (!(fabs(p[q] - x[q]) <= 0.1))
                        fail_msg("voxel (%d, %d, %d) maps to (%g, %g, %g) but was given (%g, %g, "
                                 "%g)",
                                 i, j, k, x[0], x[1], x[2], p[0], p[1], p[2]);
            }
    assert_true(holes > 0);
    vw_lattice_free(&f.l);
    vw_mapping_free(&field.m);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_error_bound_smooth),
        cmocka_unit_test(test_error_bound_sharp),
        cmocka_unit_test(test_error_bound_many_sharp_features),
        cmocka_unit_test(test_affine_exact),
        cmocka_unit_test(test_tets_pieces_exact),
        cmocka_unit_test(test_tets_outside_culled),
        cmocka_unit_test(test_tets_uniform_leaves),
        cmocka_unit_test(test_tets_no_preimage_not_uniform),
        cmocka_unit_test(test_mark_uniform_refuses_no_preimage),
        cmocka_unit_test(test_uniform_leaves_filled),
        cmocka_unit_test(test_no_preimage_block_culled),
        cmocka_unit_test(test_no_preimage_point_not_interpolated),
        cmocka_unit_test(test_range_box),
        cmocka_unit_test(test_fill_by_value),
        cmocka_unit_test(test_fill_independent_of_history),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
