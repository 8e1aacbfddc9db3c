/* The linear sampler's fast paths (src/core/sampler.c) against the plain per-voxel sampler
 * they replace, value for value and bit for bit: vw_sample's one-lookup-per-leaf gathering
 * of stencils that straddle leaves and tiles, and vw_sample_linear_leaf's dense box (and
 * its fallbacks) for a whole output leaf. The reference below is that plain sampler: the
 * position snapped with nearbyint, a stencil inside one tile taking the tile's value, else
 * the 8 corners read one by one with vw_nano_get and OpenVDB's BoxSampler order of
 * operations, the active state of the corners that weigh, the nearest voxel where the lerp
 * is not finite.
 *
 * The input is made for it: a 64³ region of leaves with random values (some ±inf, some
 * -0.0) and random active masks, active tiles (one -0.0, one +inf), background cells and
 * blocks of tiles of one value (see block_value),
 * written through the volume layer from the empty fuzz seed's grid and read back, so the
 * samplers see it through NanoVDB as the warp does. Positions: random, on leaf and tile
 * boundaries (floor ≡ 7 mod 8), at integers and within 1e-9 of them (snapping; weight-zero
 * layers whose corners are active but do not count), -0.0 and tiny negatives, out of range. */
#include "test_util.h"

#include "core/nano_reader.h"
#include "core/sampler.h"
#include "vw_volume.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

enum { CELLS = 8, LO = -32 }; /* cells of 8³ from LO along each axis */

/* Four blocks of 3³ cells of one tile value each, where a leaf's dense box can lie in one
 * value: 0.75 active; -0.0 (a lerp gives +0.0, the one-tile path -0.0); 0.0 = the
 * background, active in two layers and background (inactive) in the third; +inf. */
static const float block_value[4] = {0.75f, -0.0f, 0.0f, INFINITY};
static const int block_cell[4][3] = {{0, 0, 0}, {0, 0, 5}, {5, 0, 0}, {5, 5, 5}};

static int block_of(int a, int b, int c) {
    for (int q = 0; q < 4; ++q)
        if (a - block_cell[q][0] >= 0 && a - block_cell[q][0] < 3 && b - block_cell[q][1] >= 0 &&
            b - block_cell[q][1] < 3 && c - block_cell[q][2] >= 0 && c - block_cell[q][2] < 3)
            return q;
    return -1;
}

typedef struct fixture {
    vw_file *file;
    vw_nano_grid nano;
    int nc;
} fixture;

/* The cell kind at cell (a, b, c): 0 background, 1 leaf, 2 tile. */
static int cell_kind(int a, int b, int c) {
    int h = (a * 7 + b * 13 + c * 29) % 10;
    return h < 6 ? 1 : h < 8 ? 2 : 0;
}

/* A leaf cell whose voxels x = 3 .. 7 are all inactive (their values stay). */
static int half_active(int a, int b, int c) {
    return (a + b + c) % 4 == 0;
}

static float random_value(uint64_t *s) {
    double r = tu_rand(s, 0.0, 1.0);
    if (r < 0.02) return INFINITY;
    if (r < 0.03) return -INFINITY;
    if (r < 0.05) return -0.0f;
    return (float)tu_rand(s, -2.0, 2.0);
}

/* Writes the fixture's grid (components nc) to a temporary file and opens it. */
static void make_fixture(fixture *fx, const char *seed, int nc) {
    char err[512], dir[] = "/tmp/vw_test_sampler_XXXXXX", path[128];
    vw_file *empty = NULL;
    if (vw_file_open(seed, &empty, err, sizeof err)) fail_msg("%s", err);
    vw_out_grid *g = vw_out_grid_create(empty, 0);
    assert_non_null(g);
    uint64_t s = 12345;
    int tiles = 0;
    for (int a = 0; a < CELLS; ++a)
        for (int b = 0; b < CELLS; ++b)
            for (int c = 0; c < CELLS; ++c) {
                int32_t origin[3] = {LO + 8 * a, LO + 8 * b, LO + 8 * c};
                int kind = cell_kind(a, b, c), block = block_of(a, b, c);
                if (block >= 0) {
                    float v[3] = {block_value[block], block_value[block], block_value[block]};
                    if (block != 2 || c - block_cell[2][2] < 2) vw_out_grid_add_tile(g, origin, v);
                } else if (kind == 2) {
                    float v[3];
                    for (int q = 0; q < nc; ++q)
                        v[q] = (float)tu_rand(&s, -1.0, 1.0);
                    if (tiles == 1) v[0] = -0.0f; /* the dense box must not lerp it to +0 */
                    if (tiles == 2) v[0] = INFINITY;
                    ++tiles;
                    vw_out_grid_add_tile(g, origin, v);
                } else if (kind == 1) {
                    float *values;
                    vw_leaf *leaf = vw_leaf_new(g, origin, &values);
                    assert_non_null(leaf);
                    uint64_t mask[8];
                    for (int n = 0; n < 512 * nc; ++n)
                        values[n] = random_value(&s);
                    for (int w = 0; w < 8; ++w) {
                        mask[w] = 0;
                        for (int t = 0; t < 64; ++t)
                            if (tu_rand(&s, 0.0, 1.0) < 0.7) mask[w] |= (uint64_t)1 << t;
                        if (half_active(a, b, c) && w >= 3) mask[w] = 0;
                    }
                    vw_leaf_set_mask(leaf, mask);
                    vw_out_grid_add_leaf(g, leaf);
                }
            }
    assert_true(tiles >= 3);
    vw_finish_opts keep = {0}; /* no pruning: inactive voxels and -0.0 tiles stay */
    assert_int_equal(vw_out_grid_finish(g, &keep, err, sizeof err), 0);
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/grid.vdb", dir);
    vw_out_grid *outs[1] = {g};
    if (vw_file_write(path, empty, outs, 1, err, sizeof err)) fail_msg("%s", err);
    vw_out_grid_free(g);
    vw_file_close(empty);
    if (vw_file_open(path, &fx->file, err, sizeof err)) fail_msg("%s", err);
    unlink(path);
    rmdir(dir);
    const vw_grid_info *info = vw_file_grid(fx->file, 0);
    assert_int_equal(vw_grid_load(info, NULL, 0), 0);
    assert_int_equal(vw_nano_grid_init(&fx->nano, info->nano_data, info->nano_bytes), 0);
    assert_int_equal(fx->nano.components, nc);
    fx->nc = nc;
}

/* ---- the reference: the plain per-voxel linear sampler ---------------------------- */

static int ref_linear(vw_nano_reader *r, const double x_in[3], float *out) {
    int nc = r->grid->components;
    double x[3];
    for (int a = 0; a < 3; ++a) {
        double n = nearbyint(x_in[a]);
        x[a] = fabs(x_in[a] - n) < 1e-9 ? n : x_in[a];
    }
    if (!(fabs(x[0]) < 1e9 && fabs(x[1]) < 1e9 && fabs(x[2]) < 1e9)) {
        memcpy(out, r->grid->background, (size_t)nc * sizeof(float));
        return 0;
    }
    int32_t i = (int32_t)floor(x[0]), j = (int32_t)floor(x[1]), k = (int32_t)floor(x[2]);
    double u = x[0] - i, v = x[1] - j, w = x[2] - k;
    if ((i & 7) != 7 && (j & 7) != 7 && (k & 7) != 7) {
        /* the whole stencil in one tile: its value as it is (-0.0 stays -0.0) */
        vw_nano_region *c = vw_nano_slot(r, i, j, k);
        if (!vw_nano_region_contains(c, i, j, k)) vw_nano_reader_lookup(r, c, i, j, k);
        if (!c->values) {
            memcpy(out, c->tile, (size_t)nc * sizeof(float));
            return c->tile_active;
        }
    }
    float d[2][2][2][3];
    int active = 0;
    for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
            for (int e = 0; e < 2; ++e) {
                int on = vw_nano_get(r, i + a, j + b, k + e, d[a][b][e]);
                int weighs = (a == 0 || u > 0.0) && (b == 0 || v > 0.0) && (e == 0 || w > 0.0);
                if (weighs) active |= on;
            }
    int finite = 1;
    for (int q = 0; q < nc; ++q) { /* OpenVDB's BoxSampler: z, then y, then x */
        float e[2][2];
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b)
                e[a][b] = d[a][b][0][q] + (float)((d[a][b][1][q] - d[a][b][0][q]) * w);
        float f0 = e[0][0] + (float)((e[0][1] - e[0][0]) * v);
        float f1 = e[1][0] + (float)((e[1][1] - e[1][0]) * v);
        out[q] = f0 + (float)((f1 - f0) * u);
        finite &= isfinite(out[q]) != 0;
    }
    if (!finite)
        vw_nano_get(r, (int32_t)round(x[0]), (int32_t)round(x[1]), (int32_t)round(x[2]), out);
    return active;
}

/* ---- positions ---------------------------------------------------------------------- */

/* One coordinate of the kinds the fast paths treat differently. */
static double coordinate(uint64_t *s) {
    double lo = LO - 2, hi = LO + 8 * CELLS + 2;
    int c = (int)tu_rand(s, 0.0, 10.0);
    double n = floor(tu_rand(s, lo, hi));
    switch (c) {
    case 0: /* a leaf's last voxel: the stencil straddles */
        return 8.0 * floor(n / 8.0) + 7.0 + tu_rand(s, 0.0, 1.0);
    case 1: /* an integer: layer 1 does not weigh */
        return n;
    case 2: /* within the snap of an integer, either side */
        return n + (tu_rand(s, 0.0, 1.0) < 0.5 ? -1 : 1) * tu_rand(s, 0.0, 9e-10);
    case 3: /* a leaf's last voxel at an integer, or just below the next leaf */
        return 8.0 * floor(n / 8.0) + (tu_rand(s, 0.0, 1.0) < 0.5 ? 7.0 : 8.0 - 1e-10);
    case 4: /* around zero: -0.0, tiny negatives snap to -0.0 */
        return tu_rand(s, 0.0, 1.0) < 0.5 ? -0.0 : -tu_rand(s, 0.0, 1e-10);
    default:
        return tu_rand(s, lo, hi);
    }
}

static void random_position(uint64_t *s, double x[3]) {
    for (int a = 0; a < 3; ++a)
        x[a] = coordinate(s);
    if (tu_rand(s, 0.0, 1.0) < 0.01) x[(int)tu_rand(s, 0.0, 3.0)] = 3e9; /* far outside */
}

static void expect_same(const float *got, int got_on, const float *want, int want_on, int nc,
                        const double x[3], const char *path) {
    if (got_on != want_on || memcmp(got, want, (size_t)nc * sizeof(float)) != 0)
        fail_msg("%s at (%.17g, %.17g, %.17g): %.9g active %d, expected %.9g active %d", path, x[0],
                 x[1], x[2], (double)got[0], got_on, (double)want[0], want_on);
}

/* What the positions exercised: the test means something only if all of these occur. */
typedef struct coverage {
    int straddled, inactive_with_active_corner, not_finite, negative_zero, active;
} coverage;

static void count(coverage *cv, vw_nano_reader *r, const double x[3], const float *v, int on) {
    int32_t f[3];
    int any_on = 0;
    for (int a = 0; a < 3; ++a) {
        double n = nearbyint(x[a]), s = fabs(x[a] - n) < 1e-9 ? n : x[a];
        if (!(fabs(s) < 1e9)) return;
        f[a] = (int32_t)floor(s);
    }
    cv->straddled += (f[0] & 7) == 7 || (f[1] & 7) == 7 || (f[2] & 7) == 7;
    for (int q = 0; q < 8; ++q) {
        float d[3];
        int c = vw_nano_get(r, f[0] + (q >> 2), f[1] + ((q >> 1) & 1), f[2] + (q & 1), d);
        any_on |= c;
    }
    cv->inactive_with_active_corner += !on && any_on;
    cv->active += on;
    for (int q = 0; q < r->grid->components; ++q) {
        cv->not_finite += !isfinite(v[q]);
        cv->negative_zero += v[q] == 0.0f && signbit(v[q]);
    }
}

static void expect_coverage(const coverage *cv) {
    assert_true(cv->straddled > 100);
    assert_true(cv->inactive_with_active_corner > 10);
    assert_true(cv->not_finite > 10);
    assert_true(cv->negative_zero > 0);
    assert_true(cv->active > 100);
}

/* vw_sample (and vw_sample_flags) at single positions. */
static void check_voxels(const fixture *fx) {
    vw_nano_reader r, ref;
    vw_nano_reader_init(&r, &fx->nano);
    vw_nano_reader_init(&ref, &fx->nano);
    uint64_t s = 777;
    coverage cv = {0};
    for (int t = 0; t < 200000; ++t) {
        double x[3];
        float got[3], want[3];
        random_position(&s, x);
        int on = vw_sample(&r, VW_SAMPLER_LINEAR, x, got);
        int want_on = ref_linear(&ref, x, want);
        expect_same(got, on, want, want_on, fx->nc, x, "vw_sample");
        count(&cv, &ref, x, want, want_on);
    }
    expect_coverage(&cv);
}

/* vw_sample_linear_leaf over leaves of positions: an affine map's (stepped along z, y,
 * x: the dense box), scattered ones (too far apart for a box: one by one), with some
 * voxels not wanted; strides as the voxel loop's lattice has them (33) and packed. */
static void check_leaves(const fixture *fx) {
    vw_nano_reader r, ref;
    vw_nano_reader_init(&r, &fx->nano);
    vw_nano_reader_init(&ref, &fx->nano);
    uint64_t s = 4242;
    static double pos[8 * 33 * 33][3];
    coverage cv = {0};
    int in_blocks[4] = {0}, all_background_leaves = 0;
    for (int t = 0; t < 3000; ++t) {
        int sx = t % 2 ? 33 * 33 : 64, sy = t % 2 ? 33 : 8, scattered = t % 5 == 4;
        double x0[3], m[3][3];
        random_position(&s, x0);
        int in_block = t % 4 == 1 ? (t / 4) % 4 : -1; /* a leaf's box inside block in_block */
        for (int a = 0; a < 3 && in_block >= 0; ++a)
            x0[a] = LO + 8 * block_cell[in_block][a] + 6 + tu_rand(&s, 0.0, 3.0);
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                m[a][b] = (a == b ? 1.0 : 0.0) + tu_rand(&s, -0.4, 0.4);
        if (in_block >= 0) scattered = 0;
        if (t % 7 == 3) /* integer steps from an integer or near-integer corner: snapping */
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    m[a][b] = a == b;
        for (int n = 0; n < 512; ++n) {
            int v[3] = {n >> 6, (n >> 3) & 7, n & 7};
            double *p = pos[v[0] * sx + v[1] * sy + v[2]];
            if (scattered) {
                random_position(&s, p);
                continue;
            }
            for (int a = 0; a < 3; ++a)
                p[a] = x0[a] + m[a][0] * v[0] + m[a][1] * v[1] + m[a][2] * v[2];
        }
        if (t % 11 == 5) pos[3 * sx + 4 * sy + 5][t % 3] = NAN; /* no box: one by one */
        uint64_t want[8], on[8];
        float out[512];
        for (int w = 0; w < 8; ++w)
            want[w] = t % 3 ? ~(uint64_t)0 : (s ^ (uint64_t)w) * 0x9E3779B97F4A7C15ull;
        if (t % 13 == 7) memset(want, 0, sizeof want); /* nothing wanted: all background */
        vw_sample_linear_leaf(&r, (const double(*)[3])pos, sx, sy, want, out, on);
        if (in_block >= 0) { /* does the dense box lie in the block? */
            int inside = 1;
            for (int n = 0; n < 512; ++n) {
                const double *p = pos[(n >> 6) * sx + ((n >> 3) & 7) * sy + (n & 7)];
                for (int a = 0; a < 3; ++a) {
                    double lo = LO + 8 * block_cell[in_block][a];
                    inside &= floor(p[a]) >= lo && floor(p[a]) + 2 < lo + 24;
                }
            }
            in_blocks[in_block] += inside;
        }
        /* a leaf that comes out all inactive may come out all background too (its dense
         * box held no active voxel), but then every value is, and it may not if one voxel
         * of it is active */
        float ref_v[512], bg = fx->nano.background[0];
        int ref_on[512], any_on = 0, all_bg = 1;
        for (int n = 0; n < 512; ++n) {
            const double *p = pos[(n >> 6) * sx + ((n >> 3) & 7) * sy + (n & 7)];
            ref_on[n] = 0, ref_v[n] = bg;
            if (want[n >> 6] >> (n & 63) & 1u) {
                ref_on[n] = ref_linear(&ref, p, &ref_v[n]);
                count(&cv, &ref, p, &ref_v[n], ref_on[n]);
            }
            any_on |= ref_on[n];
            all_bg &= memcmp(&out[n], &bg, sizeof bg) == 0;
        }
        all_background_leaves += !any_on && all_bg;
        for (int n = 0; n < 512; ++n) {
            const double *p = pos[(n >> 6) * sx + ((n >> 3) & 7) * sy + (n & 7)];
            int got_on = (int)(on[n >> 6] >> (n & 63) & 1u);
            if (!any_on && all_bg)
                assert_int_equal(got_on, 0);
            else
                expect_same(&out[n], got_on, &ref_v[n], ref_on[n], 1, p, "vw_sample_linear_leaf");
        }
    }
    expect_coverage(&cv);
    for (int q = 0; q < 4; ++q)
        assert_true(in_blocks[q] > 5);
    assert_true(all_background_leaves > 5); /* the shortcut was taken */
}

/* vw_sample_linear_uniform over boxes: where it says one value, the plain sampler gives
 * that value and state at the box's corners and at random points in it; it must say so
 * for boxes inside the blocks of one value (but the -0.0 one, where a lerp gives +0.0),
 * and not for boxes not a number or far out. */
static void check_uniform_boxes(const fixture *fx) {
    vw_nano_reader r, ref;
    vw_nano_reader_init(&r, &fx->nano);
    vw_nano_reader_init(&ref, &fx->nano);
    uint64_t s = 9191;
    int uniform_in[4] = {0}, uniform = 0;
    for (int t = 0; t < 4000; ++t) {
        double lo[3], hi[3];
        int in_block = t % 2 ? (t / 2) % 4 : -1;
        random_position(&s, lo);
        for (int a = 0; a < 3; ++a) {
            if (in_block >= 0) lo[a] = LO + 8 * block_cell[in_block][a] + tu_rand(&s, 0.0, 10.0);
            hi[a] = lo[a] + (t % 7 == 0 ? 0.0 : tu_rand(&s, 0.0, 12.0));
        }
        float value = 0.0f;
        int active = 0;
        if (!vw_sample_linear_uniform(&r, lo, hi, &value, &active)) continue;
        uniform++;
        if (in_block >= 0) uniform_in[in_block]++;
        for (int n = 0; n < 208; ++n) {
            double x[3];
            for (int a = 0; a < 3; ++a)
                x[a] = n < 8 ? (n >> a & 1 ? hi[a] : lo[a]) : tu_rand(&s, lo[a], hi[a]);
            float want;
            int want_on = ref_linear(&ref, x, &want);
            expect_same(&value, active, &want, want_on, 1, x, "vw_sample_linear_uniform");
        }
    }
    print_message("uniform boxes: %d, in the blocks %d %d %d %d\n", uniform, uniform_in[0],
                  uniform_in[1], uniform_in[2], uniform_in[3]);
    assert_true(uniform_in[0] > 20 && uniform_in[2] > 20 && uniform_in[3] > 20);
    assert_int_equal(uniform_in[1], 0); /* -0.0 */
    double lo[3] = {LO + 2.0, LO + 2.0, NAN}, hi[3] = {LO + 3.0, LO + 3.0, LO + 3.0}, far = 2e9;
    float value;
    int active;
    assert_int_equal(vw_sample_linear_uniform(&r, lo, hi, &value, &active), 0);
    lo[2] = -far, hi[2] = far;
    assert_int_equal(vw_sample_linear_uniform(&r, lo, hi, &value, &active), 0);
}

/* vw_sample_linear_inactive over boxes: where it says nothing active, the plain sampler
 * gives an inactive voxel at the box's corners and at random points in it; it must say so
 * for boxes beside active voxels in leaves that hold some (where no tile rule could), and
 * not for boxes not a number or far out. */
static void check_inactive_boxes(const fixture *fx) {
    vw_nano_reader r, ref;
    vw_nano_reader_init(&r, &fx->nano);
    vw_nano_reader_init(&ref, &fx->nano);
    uint64_t s = 4242;
    int inactive = 0, beside_leaves = 0;
    for (int t = 0; t < 4000; ++t) {
        double lo[3], hi[3];
        random_position(&s, lo);
        for (int a = 0; a < 3; ++a)
            hi[a] = lo[a] + (t % 7 == 0 ? 0.0 : tu_rand(&s, 0.0, 6.0));
        int cell[3] = {(int)tu_rand(&s, 0.0, CELLS), (int)tu_rand(&s, 0.0, CELLS),
                       (int)tu_rand(&s, 0.0, CELLS)};
        if (t % 2 && cell_kind(cell[0], cell[1], cell[2]) == 1 &&
            block_of(cell[0], cell[1], cell[2]) < 0 && half_active(cell[0], cell[1], cell[2]))
            for (int a = 0; a < 3; ++a) { /* the stencils stay in x = 3 .. 7 of the leaf */
                lo[a] = LO + 8 * cell[a] + (a ? tu_rand(&s, 0.0, 4.0) : tu_rand(&s, 3.0, 4.0));
                hi[a] = lo[a] + tu_rand(&s, 0.0, 2.5);
            }
        if (!vw_sample_linear_inactive(&r, lo, hi)) continue;
        inactive++;
        float value;
        int on;
        beside_leaves += !vw_sample_linear_uniform(&r, lo, hi, &value, &on);
        for (int n = 0; n < 208; ++n) {
            double x[3];
            for (int a = 0; a < 3; ++a)
                x[a] = n < 8 ? (n >> a & 1 ? hi[a] : lo[a]) : tu_rand(&s, lo[a], hi[a]);
            float want;
            if (ref_linear(&ref, x, &want))
                fail_msg("vw_sample_linear_inactive: active at (%g, %g, %g)", x[0], x[1], x[2]);
        }
    }
    print_message("inactive boxes: %d, %d of them not of one tile value\n", inactive,
                  beside_leaves);
    assert_true(inactive > 50 && beside_leaves > 20);
    double lo[3] = {LO + 2.0, LO + 2.0, NAN}, hi[3] = {LO + 3.0, LO + 3.0, LO + 3.0}, far = 2e9;
    assert_int_equal(vw_sample_linear_inactive(&r, lo, hi), 0);
    lo[2] = -far, hi[2] = far;
    assert_int_equal(vw_sample_linear_inactive(&r, lo, hi), 0);
}

static void test_scalar(void **state) {
    (void)state;
    fixture fx;
    make_fixture(&fx, VW_SOURCE_DIR "/tests/fuzz/corpus_vdb/empty.vdb", 1);
    check_voxels(&fx);
    check_leaves(&fx);
    check_uniform_boxes(&fx);
    check_inactive_boxes(&fx);
    vw_file_close(fx.file);
}

static void test_vec3(void **state) {
    (void)state;
    fixture fx;
    make_fixture(&fx, VW_SOURCE_DIR "/tests/fuzz/corpus_vdb/vec3.vdb", 3);
    check_voxels(&fx);
    vw_file_close(fx.file);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_scalar),
        cmocka_unit_test(test_vec3),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
