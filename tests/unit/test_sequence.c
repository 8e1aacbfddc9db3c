/* Sequences (src/sequence): frame patterns, ranges, shares and Slurm arrays, keyframes read
 * through vw_scene_read at several frames, feature interpolation (slerped axes), the blend
 * schedules, and whole morph frames: end frames equal the inputs, an identity morph of A
 * with itself is A at every t, in-between features carry the density to the in-between
 * place, and the opacity schedule's measured transmittance is closer to a straight line. */
#include "same_grid.h"
#include "test_util.h"

#include "core/rotation.h"
#include "core/nano_reader.h"
#include "preview/preview.h"
#include "sequence/frame_pattern.h"
#include "sequence/frame_range.h"
#include "sequence/morph.h"
#include "warps/warps.h"

#include <dirent.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* ---- patterns ---------------------------------------------------------------------- */

static void expect_name(const char *pattern, long frame, const char *expected) {
    vw_frame_pattern p;
    vw_error err = {0};
    char out[256];
    if (vw_frame_pattern_parse(pattern, &p, &err)) fail_msg("pattern %s: %s", pattern, err.message);
    if (vw_frame_pattern_format(&p, frame, out, sizeof out, &err))
        fail_msg("pattern %s, frame %ld: %s", pattern, frame, err.message);
    if (strcmp(out, expected) != 0)
        fail_msg("pattern %s, frame %ld: \"%s\", expected \"%s\"", pattern, frame, out, expected);
}

static void expect_bad_pattern(const char *pattern, const char *fragment) {
    vw_frame_pattern p;
    vw_error err = {0};
    if (vw_frame_pattern_parse(pattern, &p, &err) == 0)
        fail_msg("pattern %s accepted, expected an error with \"%s\"", pattern, fragment);
    assert_int_equal(err.code, 2);
    if (!strstr(err.message, fragment) || !strstr(err.message, pattern))
        fail_msg("pattern %s: message \"%s\" lacks \"%s\" or the pattern", pattern, err.message,
                 fragment);
}

static void test_patterns(void **state) {
    (void)state;
    expect_name("smoke_####.vdb", 7, "smoke_0007.vdb");
    expect_name("smoke_#.vdb", 7, "smoke_7.vdb");
    expect_name("smoke_######.vdb", 123, "smoke_000123.vdb");
    expect_name("smoke_##.vdb", 12345, "smoke_12345.vdb"); /* wider than the width: all digits */
    expect_name("s_%04d.vdb", 42, "s_0042.vdb");
    expect_name("s_%d.vdb", 42, "s_42.vdb");
    expect_name("s_%06d.vdb", 0, "s_000000.vdb");
    expect_name("s.$F4.vdb", 9, "s.0009.vdb");
    expect_name("s.$F.vdb", 9, "s.9.vdb");
    expect_name("s.${F3}.vdb", 9, "s.009.vdb");
    expect_name("s.${F}x.vdb", 9, "s.9x.vdb");
    expect_name("dir_$F2/v.vdb", 5, "dir_05/v.vdb");
    /* negative frames: the width counts the sign, as printf does */
    expect_name("n_####.vdb", -7, "n_-007.vdb");
    expect_name("n_%04d.vdb", -7, "n_-007.vdb");
    expect_name("n_$F.vdb", -7, "n_-7.vdb");
    expect_name("n_$F4.vdb", -1234, "n_-1234.vdb");
    /* literals: %%, a lone %, other $ variables; no token at all */
    expect_name("p%%_####.vdb", 3, "p%_0003.vdb");
    expect_name("100%_$F.vdb", 3, "100%_3.vdb");
    expect_name("$HOME_#.vdb", 3, "$HOME_3.vdb");
    expect_name("plain.vdb", 3, "plain.vdb");
    vw_frame_pattern p;
    vw_error err = {0};
    assert_int_equal(vw_frame_pattern_parse("plain.vdb", &p, &err), 0);
    assert_int_equal(p.has_token, 0);
    assert_int_equal(vw_frame_pattern_parse("a_####.vdb", &p, &err), 0);
    assert_int_equal(p.has_token, 1);
    assert_int_equal(p.width, 4);
    assert_int_equal(vw_frame_pattern_parse("a_$F.vdb", &p, &err), 0);
    assert_int_equal(p.width, 0);
    /* bad ones */
    expect_bad_pattern("a_####_%04d.vdb", "more than one frame token");
    expect_bad_pattern("a_##_##.vdb", "more than one frame token");
    expect_bad_pattern("a_$F.$F4.vdb", "more than one frame token");
    expect_bad_pattern("a_$F_v2.vdb", "unsupported variable \"$F_v2\""); /* Houdini reads $F_v2 */
    expect_bad_pattern("a_%4d.vdb", "pads with spaces");
    expect_bad_pattern("a_$FF.vdb", "unsupported variable \"$FF\"");
    expect_bad_pattern("a_$FPS.vdb", "unsupported variable \"$FPS\"");
    expect_bad_pattern("a_${F4.vdb", "is not a frame token");
    expect_bad_pattern("a_%099d.vdb", "wider than");
    expect_bad_pattern("a_#################################.vdb", "wider than");
    /* a name that does not fit */
    char small[8];
    assert_int_equal(vw_frame_pattern_parse("abcd_####", &p, &err), 0);
    assert_int_not_equal(vw_frame_pattern_format(&p, 1, small, sizeof small, &err), 0);
    assert_non_null(strstr(err.message, "too long"));
}

/* ---- ranges and shares ------------------------------------------------------------- */

static void expect_range(const char *text, long first, long last, long step, size_t count) {
    vw_frame_range r;
    vw_error err = {0};
    if (vw_frame_range_parse(text, &r, &err)) fail_msg("range %s: %s", text, err.message);
    assert_int_equal(r.first, first);
    assert_int_equal(r.last, last);
    assert_int_equal(r.step, step);
    assert_int_equal(r.count, count);
    assert_int_equal(vw_frame_range_at(&r, count - 1), last);
}

static void expect_bad_range(const char *text, const char *fragment) {
    vw_frame_range r;
    vw_error err = {0};
    if (vw_frame_range_parse(text, &r, &err) == 0) fail_msg("range %s accepted", text);
    assert_int_equal(err.code, 2);
    if (!strstr(err.message, fragment))
        fail_msg("range %s: \"%s\" lacks \"%s\"", text, err.message, fragment);
}

static void test_ranges(void **state) {
    (void)state;
    expect_range("1-240", 1, 240, 1, 240);
    expect_range("1-240:5", 1, 236, 5, 48);
    expect_range("1-241:5", 1, 241, 5, 49);
    expect_range("7", 7, 7, 1, 1);
    expect_range("-3", -3, -3, 1, 1);
    expect_range("0-0", 0, 0, 1, 1);
    expect_range("-10--2", -10, -2, 1, 9);
    expect_range("-5-5:5", -5, 5, 5, 3);
    expect_range("3-4:10", 3, 3, 10, 1);
    expect_bad_range("240-1", "before the first");
    expect_bad_range("-2--10", "before the first");
    expect_bad_range("1-10:0", "step must be > 0");
    expect_bad_range("1-10:-2", "step must be > 0");
    expect_bad_range("1-10:", "expected a step");
    expect_bad_range("1-", "expected a last frame");
    expect_bad_range("a-b", "expected A-B");
    expect_bad_range("1-5x", "unexpected");
    expect_bad_range("", "expected A-B");
}

static void test_shards_cover_every_frame_once(void **state) {
    (void)state;
    const char *ranges[] = {"1-240", "1-17:2", "-5-5", "7", "0-3"};
    for (size_t r = 0; r < sizeof ranges / sizeof ranges[0]; ++r) {
        vw_frame_range range;
        vw_error err = {0};
        assert_int_equal(vw_frame_range_parse(ranges[r], &range, &err), 0);
        for (long n = 1; n <= 5; ++n) {
            int *seen = calloc(range.count, sizeof *seen);
            size_t total = 0;
            for (long k = 1; k <= n; ++k) {
                vw_shard s;
                char text[32];
                snprintf(text, sizeof text, "%ld/%ld", k, n);
                assert_int_equal(vw_shard_parse(text, &s, &err), 0);
                size_t mine = 0;
                for (size_t i = 0; i < range.count; ++i)
                    if (vw_shard_takes(&s, i)) seen[i]++, mine++;
                assert_int_equal(mine, vw_shard_size(&s, &range));
                total += mine;
                /* interleaved: the share's first frame is the range's (k-1)-th */
                if (mine) assert_true(vw_shard_takes(&s, (size_t)(k - 1)));
            }
            assert_int_equal(total, range.count);
            for (size_t i = 0; i < range.count; ++i)
                if (seen[i] != 1)
                    fail_msg("range %s, %ld shares: frame %ld taken %d times", ranges[r], n,
                             vw_frame_range_at(&range, i), seen[i]);
            free(seen);
        }
    }
    vw_shard s;
    vw_error err = {0};
    const char *bad[] = {"0/3", "4/3", "3", "a/b", "1/0", "1/2/3", "-1/2"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        if (vw_shard_parse(bad[i], &s, &err) == 0) fail_msg("shard %s accepted", bad[i]);
        assert_non_null(strstr(err.message, "--shard"));
    }
}

/* A stub environment for the Slurm variables. */
static const char *env_names[8], *env_values[8];
static int env_count;
static const char *stub_getenv(const char *name) {
    for (int i = 0; i < env_count; ++i)
        if (strcmp(env_names[i], name) == 0) return env_values[i];
    return NULL;
}
static void set_env(const char *spec) { /* "ID=3 COUNT=8 MIN=1" */
    static char buf[256];
    snprintf(buf, sizeof buf, "%s", spec);
    env_count = 0;
    static char names[8][64];
    for (char *tok = strtok(buf, " "); tok && env_count < 8; tok = strtok(NULL, " ")) {
        char *eq = strchr(tok, '=');
        *eq = '\0';
        snprintf(names[env_count], sizeof names[env_count], "SLURM_ARRAY_TASK_%s", tok);
        env_names[env_count] = names[env_count];
        env_values[env_count] = eq + 1;
        ++env_count;
    }
}

static void expect_slurm(const char *spec, int rc, long k, long n) {
    set_env(spec);
    vw_shard s = {0, 0};
    vw_error err = {0};
    char why[128] = "";
    int got = vw_shard_from_slurm(stub_getenv, &s, why, sizeof why, &err);
    if (got != rc) fail_msg("%s: returned %d (%s), expected %d", spec, got, err.message, rc);
    if (rc == 1) {
        if (s.index != k || s.count != n)
            fail_msg("%s: share %ld/%ld, expected %ld/%ld", spec, s.index, s.count, k, n);
        assert_non_null(strstr(why, "SLURM_ARRAY_TASK_ID="));
    }
    if (rc < 0) assert_int_equal(err.code, 2);
}

static void test_slurm(void **state) {
    (void)state;
    /* --array=1-8: ids 1..8 */
    expect_slurm("ID=1 COUNT=8 MIN=1 MAX=8", 1, 1, 8);
    expect_slurm("ID=3 COUNT=8 MIN=1 MAX=8", 1, 3, 8);
    expect_slurm("ID=8 COUNT=8 MIN=1 MAX=8", 1, 8, 8);
    /* --array=0-3 without MIN set: MIN defaults to 0 */
    expect_slurm("ID=0 COUNT=4", 1, 1, 4);
    expect_slurm("ID=3 COUNT=4", 1, 4, 4);
    /* --array=0-28:4: a step */
    expect_slurm("ID=8 COUNT=8 MIN=0 MAX=28 STEP=4", 1, 3, 8);
    /* --array=10-12 */
    expect_slurm("ID=12 COUNT=3 MIN=10 MAX=12 STEP=1", 1, 3, 3);
    /* not in an array, or half of it */
    expect_slurm("", 0, 0, 0);
    expect_slurm("ID=3", 0, 0, 0);
    expect_slurm("COUNT=3", 0, 0, 0);
    /* a list (--array=1,5,9): no step maps it */
    expect_slurm("ID=5 COUNT=3 MIN=1 MAX=9 STEP=1", -1, 0, 0);
    /* an id outside 1..COUNT, malformed numbers */
    expect_slurm("ID=9 COUNT=4 MIN=1", -1, 0, 0);
    expect_slurm("ID=x COUNT=4", -1, 0, 0);
    expect_slurm("ID=1 COUNT=0", -1, 0, 0);
}

/* ---- keyframes through vw_scene_read ----------------------------------------------- */

static char tmpdir[64];

static void path_in(char *out, size_t n, const char *name) {
    snprintf(out, n, "%s/%s", tmpdir, name);
}

static void write_text(const char *path, const char *text) {
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static void test_keyframes_by_frame(void **state) {
    (void)state;
    char path[128];
    path_in(path, sizeof path, "keys.json");
    write_text(path,
               "{\"voxwarp\": 1, \"warps\": [{\"type\": \"features\", \"features\": [{\"kind\": "
               "\"point\", \"source\": {\"origin\": [0, 0, 0]}, \"target\": {\"origin\": "
               "[{\"keys\": [[1, 0], [11, 10]]}, {\"keys\": [[1, 0], [11, 10]], \"interp\": "
               "\"smooth\"}, {\"keys\": [[1, 0], [11, 10]], \"interp\": \"step\"}]}}]}]}");
    const double frames[] = {-5, 1, 3.5, 6, 11, 40};
    for (size_t i = 0; i < sizeof frames / sizeof frames[0]; ++i) {
        vw_scene scene;
        vw_error err = {0};
        if (vw_scene_read(path, frames[i], &scene, &err))
            fail_msg("frame %g: %s", frames[i], err.message);
        assert_ptr_equal(scene.warps[0].cls, &vw_warp_features);
        const vw_features_params *p = scene.warps[0].params;
        const double *o = p->features[0].target.origin;
        double f = frames[i], u = f <= 1 ? 0.0 : (f >= 11 ? 1.0 : (f - 1) / 10.0);
        assert_near(o[0], 10.0 * u, 1e-12);
        assert_near(o[1], 10.0 * u * u * (3 - 2 * u), 1e-12);
        assert_near(o[2], f >= 11 ? 10.0 : 0.0, 1e-12);
        vw_scene_free(&scene);
    }
    unlink(path);
}

/* ---- feature interpolation --------------------------------------------------------- */

static double len3(const double v[3]) {
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}
static double angle_xy(const double v[3]) {
    return atan2(v[1], v[0]);
}

static void test_rotation_interpolation(void **state) {
    (void)state;
    /* a box turned by 90 degrees about z (and moved): at t = 1/2 its axes are turned by 45
     * degrees with their lengths kept; a plain lerp would shrink u to 1/sqrt2 of it */
    vw_feature_geom a = {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0, 0, 3}};
    vw_feature_geom b = {{5, 0, 0}, {0, 2, 0}, {-1, 0, 0}, {0, 0, 3}};
    vw_feature_geom m;
    assert_int_equal(vw_feature_lerp_geom(VW_FEATURE_BOX, &a, &b, 0.5, &m), 0);
    assert_near(len3(m.u), 2.0, 1e-12);
    assert_near(len3(m.v), 1.0, 1e-12);
    assert_near(len3(m.w), 3.0, 1e-12);
    assert_near(angle_xy(m.u), M_PI / 4, 1e-12);
    assert_near(angle_xy(m.v), 3 * M_PI / 4, 1e-12);
    /* the centre moves linearly: centres (1, .5, 1.5) and (4.5, 1, 1.5) */
    double c[3];
    for (int k = 0; k < 3; ++k)
        c[k] = m.origin[k] + 0.5 * (m.u[k] + m.v[k] + m.w[k]);
    assert_near(c[0], 2.75, 1e-12);
    assert_near(c[1], 0.75, 1e-12);
    assert_near(c[2], 1.5, 1e-12);
    /* the same through the quaternions: slerp midpoint of the two frames' rotations */
    double Ra[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
           Rb[3][3] = {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}};
    vw_quat q = vw_quat_slerp(vw_quat_from_matrix(Ra), vw_quat_from_matrix(Rb), 0.5);
    double axis[3], ang;
    vw_quat_to_axis_angle(q, axis, &ang);
    assert_near(ang, M_PI / 4, 1e-12);
    assert_near(axis[2], 1.0, 1e-12);
    /* quarter steps turn evenly */
    for (int s = 1; s < 4; ++s) {
        assert_int_equal(vw_feature_lerp_geom(VW_FEATURE_BOX, &a, &b, s / 4.0, &m), 0);
        assert_near(angle_xy(m.u), s * M_PI / 8, 1e-12);
        assert_near(len3(m.u), 2.0, 1e-12);
    }
    /* a segment: direction by the minimal rotation, length linearly, midpoint linearly */
    vw_feature_geom sa = {{0, 0, 0}, {1, 0, 0}, {0}, {0}}, sb = {{0, 0, 0}, {0, 3, 0}, {0}, {0}};
    assert_int_equal(vw_feature_lerp_geom(VW_FEATURE_SEGMENT, &sa, &sb, 0.5, &m), 0);
    assert_near(len3(m.u), 2.0, 1e-12);
    assert_near(angle_xy(m.u), M_PI / 4, 1e-12);
    assert_near(m.origin[0] + 0.5 * m.u[0], 0.25, 1e-12);
    assert_near(m.origin[1] + 0.5 * m.u[1], 0.75, 1e-12);
    /* a rectangle turned about x: its normal turns, its sides keep their lengths */
    vw_feature_geom ra = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {0}},
                    rb = {{0, 0, 0}, {1, 0, 0}, {0, 0, 2}, {0}};
    assert_int_equal(vw_feature_lerp_geom(VW_FEATURE_RECTANGLE, &ra, &rb, 0.5, &m), 0);
    assert_near(len3(m.v), 2.0, 1e-12);
    assert_near(m.v[1], sqrt(2.0), 1e-12);
    assert_near(m.v[2], sqrt(2.0), 1e-12);
    assert_near(len3(m.w), 0.0, 0.0);
    /* ends are exact, equal geometry is returned bit for bit */
    assert_int_equal(vw_feature_lerp_geom(VW_FEATURE_BOX, &a, &b, 0.0, &m), 0);
    assert_memory_equal(&m, &a, sizeof m);
    assert_int_equal(vw_feature_lerp_geom(VW_FEATURE_BOX, &a, &b, 1.0, &m), 0);
    assert_memory_equal(&m, &b, sizeof m);
    assert_int_equal(vw_feature_lerp_geom(VW_FEATURE_BOX, &a, &a, 0.37, &m), 0);
    assert_memory_equal(&m, &a, sizeof m);
    /* a box and its mirror image cannot be turned into one another */
    vw_feature_geom mirror = {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0, 0, -3}};
    assert_int_equal(vw_feature_lerp_geom(VW_FEATURE_BOX, &a, &mirror, 0.5, &m), -1);
}

/* The features warp of a side built by animate-targets (the class's interpolate). */
static const vw_features_params *side_features(const vw_morph_side *s, int k) {
    assert_true(k < s->scene.count);
    assert_ptr_equal(s->scene.warps[k].cls, &vw_warp_features);
    return s->scene.warps[k].params;
}

static void test_time_controls(void **state) {
    (void)state;
    vw_feature f[2] = {
        {VW_FEATURE_POINT, {{0, 0, 0}, {0}, {0}, {0}}, {{4, 0, 0}, {0}, {0}, {0}}, {0, 2, 0}, 1.0},
        {VW_FEATURE_POINT, {{0, 1, 0}, {0}, {0}, {0}}, {{0, 5, 0}, {0}, {0}, {0}}, {0, 2, 0}, 0.5},
    };
    vw_features_params fp = {VW_AXES_PERPENDICULAR, f, 2};
    vw_scene_warp sw = {.cls = &vw_warp_features, .params = &fp};
    vw_scene scene = {&sw, 1};
    vw_morph_side a, b;
    vw_error err = {0};
    /* animate-targets: both sides land on the in-between features, strengths kept */
    assert_int_equal(vw_morph_sides(&scene, VW_TIME_ANIMATE_TARGETS, 0.25, &a, &b, &err), 0);
    assert_near(side_features(&a, 0)->features[0].target.origin[0], 1.0, 1e-12);
    assert_near(side_features(&a, 0)->features[0].source.origin[0], 0.0, 0);
    assert_near(side_features(&b, 0)->features[0].target.origin[0], 1.0, 1e-12);
    assert_near(side_features(&b, 0)->features[0].source.origin[0], 4.0, 1e-12);
    assert_near(side_features(&a, 0)->features[1].strength, 0.5, 0);
    vw_morph_side_free(&a), vw_morph_side_free(&b);
    /* a stack of two: B is undone warp by warp (reverses, last first), then taken as far
     * as A's side */
    vw_scene_warp two[2] = {sw, sw};
    vw_scene stack = {two, 2};
    assert_int_equal(vw_morph_sides(&stack, VW_TIME_ANIMATE_TARGETS, 0.25, &a, &b, &err), 0);
    assert_int_equal(a.scene.count, 2);
    assert_int_equal(b.scene.count, 4);
    assert_near(side_features(&b, 0)->features[0].source.origin[0], 4.0, 0);
    assert_near(side_features(&b, 0)->features[0].target.origin[0], 0.0, 0);
    assert_near(side_features(&b, 3)->features[0].target.origin[0], 1.0, 1e-12);
    vw_morph_side_free(&a), vw_morph_side_free(&b);
    /* per-feature: feature 1 waits until t = 0.5 (its strength), then catches up */
    assert_int_equal(vw_morph_sides(&scene, VW_TIME_PER_FEATURE, 0.25, &a, &b, &err), 0);
    assert_near(a.features->params.features[0].target.origin[0], 1.0, 1e-12);
    assert_near(a.features->params.features[1].target.origin[1], 1.0, 1e-12);
    assert_near(a.features->params.features[1].strength, 1.0, 0);
    assert_int_equal(a.features->method, VW_SCALE_DISPLACEMENT);
    vw_morph_side_free(&a), vw_morph_side_free(&b);
    assert_int_equal(vw_morph_sides(&scene, VW_TIME_PER_FEATURE, 0.75, &a, &b, &err), 0);
    assert_near(a.features->params.features[1].target.origin[1], 3.0, 1e-12);
    vw_morph_side_free(&a), vw_morph_side_free(&b);
    /* interpolate-d and strength: full warps, strengths t and 1 - t */
    assert_int_equal(vw_morph_sides(&scene, VW_TIME_STRENGTH, 0.25, &a, &b, &err), 0);
    assert_near(a.features->params.features[0].target.origin[0], 4.0, 0);
    assert_near(b.features->params.features[0].target.origin[0], 0.0, 0);
    assert_near(a.features->params.features[0].strength, 0.25, 1e-15);
    assert_near(b.features->params.features[1].strength, 0.5 * 0.75, 1e-15);
    assert_int_equal(a.features->method, VW_SCALE_COMPOSITION);
    vw_morph_side_free(&a), vw_morph_side_free(&b);
    assert_int_equal(vw_morph_sides(&scene, VW_TIME_INTERPOLATE_D, 0.0, &a, &b, &err), 0);
    assert_int_equal(a.features->method, VW_SCALE_DISPLACEMENT);
    assert_true(vw_scene_is_identity(&a.scene)); /* strength 0 moves nothing */
    assert_false(vw_scene_is_identity(&b.scene));
    vw_morph_side_free(&a), vw_morph_side_free(&b);
    /* the features-only controls refuse other warps, naming the control */
    vw_scene_warp aff = {.cls = vw_warp_class_find("affine")};
    vw_scene other = {&aff, 1};
    assert_int_equal(vw_morph_scene_check(&other, VW_TIME_PER_FEATURE, &err), 2);
    assert_non_null(strstr(err.message, "per-feature"));
    /* a delay outside [0, 1) */
    f[1].strength = 1.5;
    assert_int_not_equal(vw_morph_sides(&scene, VW_TIME_PER_FEATURE, 0.5, &a, &b, &err), 0);
    assert_non_null(strstr(err.message, "feature 1"));
    assert_int_equal(vw_time_control_parse("strength"), VW_TIME_STRENGTH);
    assert_int_equal(vw_time_control_parse("nope"), -1);
}

/* ---- schedules --------------------------------------------------------------------- */

static void test_schedules(void **state) {
    (void)state;
    for (int i = 0; i <= 20; ++i) {
        double t = i / 20.0;
        assert_near(vw_blend_weight(VW_BLEND_LINEAR, t), t, 1e-15);
        double s = vw_blend_weight(VW_BLEND_SMOOTHSTEP, t);
        assert_near(s, 3 * t * t - 2 * t * t * t, 1e-15);
        assert_near(s + vw_blend_weight(VW_BLEND_SMOOTHSTEP, 1 - t), 1.0, 1e-12); /* symmetric */
        if (i > 0) assert_true(s >= vw_blend_weight(VW_BLEND_SMOOTHSTEP, (i - 1) / 20.0));
        /* opacity: equal densities stay, the ends are the inputs */
        assert_near(vw_blend_opacity(0.7, 0.7, t, 3.0), 0.7, 0);
    }
    assert_near(vw_blend_opacity(2.0, 0.5, 0.0, 3.0), 2.0, 0);
    assert_near(vw_blend_opacity(2.0, 0.5, 1.0, 3.0), 0.5, 0);
    /* K -> 0: the linear blend */
    assert_near(vw_blend_opacity(2.0, 0.5, 0.3, 1e-7), 0.7 * 2.0 + 0.3 * 0.5, 1e-6);
    /* large K stays finite (soft minimum) */
    double big = vw_blend_opacity(50.0, 0.0, 0.5, 100.0);
    assert_true(isfinite(big) && big >= 0.0 && big < 0.01);

    /* A slab of thickness L (K = sigma L = 1 per unit density) fading from density 4 to
     * nothing, and one fading in: the opacity schedule's transmittance is the straight
     * line, the linear schedule's sags (exponential in t), far from it mid-way. */
    const double pairs[][2] = {{4.0, 0.0}, {0.0, 4.0}, {3.0, 0.5}};
    for (int p = 0; p < 3; ++p) {
        double a = pairs[p][0], b = pairs[p][1], K = 1.0, dev_lin = 0, dev_op = 0;
        for (int i = 0; i <= 100; ++i) {
            double t = i / 100.0;
            double line = (1 - t) * exp(-K * a) + t * exp(-K * b);
            double lin = exp(-K * ((1 - t) * a + t * b));
            double op = exp(-K * vw_blend_opacity(a, b, t, K));
            dev_lin = fmax(dev_lin, fabs(lin - line));
            dev_op = fmax(dev_op, fabs(op - line));
        }
        print_message("slab %g -> %g: max |T - line|: linear %.4f, opacity %.2g\n", a, b, dev_lin,
                      dev_op);
        assert_true(dev_op < 1e-12);
        assert_true(dev_lin > 0.1);
    }
    vw_blend bl;
    vw_error err = {0};
    assert_int_equal(vw_blend_parse("opacity:2.5", &bl, &err), 0);
    assert_int_equal(bl.kind, VW_BLEND_OPACITY);
    assert_near(bl.depth, 2.5, 0);
    assert_int_equal(vw_blend_parse("smoothstep", &bl, &err), 0);
    assert_int_equal(bl.kind, VW_BLEND_SMOOTHSTEP);
    assert_int_not_equal(vw_blend_parse("opacity:-1", &bl, &err), 0);
    assert_int_not_equal(vw_blend_parse("cubic", &bl, &err), 0);
    assert_non_null(strstr(err.message, "cubic"));
}

/* ---- whole frames ------------------------------------------------------------------ */

static const double VOXEL = 0.05;

static void make_sphere(const char *name, double x, double y, double z, double radius, char *path,
                        size_t n) {
    char err[512];
    path_in(path, n, name);
    double c[3] = {x, y, z};
    if (vw_make_demo_volume(path, c, radius, VOXEL, err, sizeof err)) fail_msg("%s: %s", path, err);
}

/* Density sums of grid 0: mass, centroid (world), active count. */
typedef struct moments {
    double mass, c[3];
    uint64_t active;
} moments;

static moments measure(const vw_file *f) {
    const vw_grid_info *g = vw_file_grid(f, 0);
    vw_nano_grid ng;
    assert_int_equal(vw_grid_load(g, NULL, 0), 0);
    assert_int_equal(vw_nano_grid_init(&ng, g->nano_data, g->nano_bytes), 0);
    vw_nano_reader r;
    vw_nano_reader_init(&r, &ng);
    moments m = {0, {0, 0, 0}, 0};
    for (int32_t i = g->active_bbox.min[0]; i <= g->active_bbox.max[0]; ++i)
        for (int32_t j = g->active_bbox.min[1]; j <= g->active_bbox.max[1]; ++j)
            for (int32_t k = g->active_bbox.min[2]; k <= g->active_bbox.max[2]; ++k) {
                float v;
                if (!vw_nano_get(&r, i, j, k, &v)) continue;
                m.active++;
                double w[3];
                for (int a = 0; a < 3; ++a)
                    w[a] = g->index_to_world[a][0] * i + g->index_to_world[a][1] * j +
                           g->index_to_world[a][2] * k + g->index_to_world[a][3];
                m.mass += v;
                for (int a = 0; a < 3; ++a)
                    m.c[a] += v * w[a];
            }
    for (int a = 0; a < 3; ++a)
        m.c[a] /= m.mass;
    return m;
}

/* Every voxel of grid 0 of x and y: same active state, values within tol. */
static void expect_same(const vw_file *x, const vw_file *y, double tol) {
    const vw_grid_info *gx = vw_file_grid(x, 0), *gy = vw_file_grid(y, 0);
    assert_int_equal(gx->active_voxels, gy->active_voxels);
    vw_nano_grid nx, ny;
    assert_int_equal(vw_grid_load(gx, NULL, 0) + vw_grid_load(gy, NULL, 0), 0);
    vw_nano_grid_init(&nx, gx->nano_data, gx->nano_bytes);
    vw_nano_grid_init(&ny, gy->nano_data, gy->nano_bytes);
    vw_nano_reader rx, ry;
    vw_nano_reader_init(&rx, &nx);
    vw_nano_reader_init(&ry, &ny);
    for (int a = 0; a < 3; ++a)
        assert_int_equal(gx->active_bbox.min[a], gy->active_bbox.min[a]);
    for (int32_t i = gx->active_bbox.min[0] - 1; i <= gx->active_bbox.max[0] + 1; ++i)
        for (int32_t j = gx->active_bbox.min[1] - 1; j <= gx->active_bbox.max[1] + 1; ++j)
            for (int32_t k = gx->active_bbox.min[2] - 1; k <= gx->active_bbox.max[2] + 1; ++k) {
                float a, b;
                int ax = vw_nano_get(&rx, i, j, k, &a), ay = vw_nano_get(&ry, i, j, k, &b);
                if (ax != ay || fabs((double)a - b) > tol)
                    fail_msg("voxel (%d,%d,%d): %g (%d) vs %g (%d)", i, j, k, a, ax, b, ay);
            }
}

static vw_morph_opts morph_opts(void) {
    vw_morph_opts o;
    memset(&o, 0, sizeof o);
    o.warp = vw_warp_opts_default();
    o.warp.threads = 2;
    o.time_control = VW_TIME_ANIMATE_TARGETS;
    return o;
}

static void plan_for(const vw_file *a, const vw_file *b, const vw_morph_rule *rules, int n,
                     vw_morph_plan *plan) {
    vw_error err = {0};
    if (vw_morph_plan_build(a, b, NULL, 0, NULL, 0, rules, n, plan, &err))
        fail_msg("plan: %s", err.message);
}

static void run_frame(const vw_features_params *fp, const vw_morph_plan *plan, const vw_file *a,
                      const vw_file *b, double t, const char *out, const vw_morph_opts *o) {
    vw_error err = {0};
    vw_morph_stats st;
    vw_scene_warp w = {.cls = &vw_warp_features, .params = (void *)fp};
    vw_scene scene = {&w, 1};
    if (vw_morph_frame(&scene, plan, a, b, t, out, o, &st, &err))
        fail_msg("morph at t = %g: %s", t, err.message);
}

static void test_morph_moves_density_to_the_inbetween(void **state) {
    (void)state;
    /* A: a ball at P, B: the same ball at Q; one point feature P -> Q. At t the morph is
     * the ball at P + t (Q - P): its centroid there within a voxel, its mass kept. */
    const double P[3] = {-1.0, 0.0, 0.0}, Q[3] = {1.0, 0.5, -0.25};
    char pa[128], pb[128], out[128];
    make_sphere("pa.vdb", P[0], P[1], P[2], 0.6, pa, sizeof pa);
    make_sphere("pb.vdb", Q[0], Q[1], Q[2], 0.6, pb, sizeof pb);
    vw_file *a = tu_open_file(pa), *b = tu_open_file(pb);
    vw_feature f = {VW_FEATURE_POINT,
                    {{P[0], P[1], P[2]}, {0}, {0}, {0}},
                    {{Q[0], Q[1], Q[2]}, {0}, {0}, {0}},
                    {0, 2, 0},
                    1.0};
    vw_features_params fp = {VW_AXES_PERPENDICULAR, &f, 1};
    vw_morph_plan plan;
    plan_for(a, b, NULL, 0, &plan);
    vw_morph_opts o = morph_opts();
    moments ma = measure(a);
    path_in(out, sizeof out, "mid.vdb");
    const double ts[] = {0.0, 0.25, 0.5, 1.0};
    for (int i = 0; i < 4; ++i) {
        run_frame(&fp, &plan, a, b, ts[i], out, &o);
        vw_file *m = tu_open_file(out);
        moments mm = measure(m);
        for (int k = 0; k < 3; ++k)
            assert_near(mm.c[k], P[k] + ts[i] * (Q[k] - P[k]), VOXEL);
        assert_near(mm.mass, ma.mass, 1e-4 * ma.mass);
        if (ts[i] == 0.0) expect_same(m, a, 0.0);
        if (ts[i] == 1.0) expect_same(m, b, 0.0);
        print_message("t = %.2f: centroid (%.4f, %.4f, %.4f), expected (%.4f, %.4f, %.4f)\n", ts[i],
                      mm.c[0], mm.c[1], mm.c[2], P[0] + ts[i] * (Q[0] - P[0]),
                      P[1] + ts[i] * (Q[1] - P[1]), P[2] + ts[i] * (Q[2] - P[2]));
        vw_file_close(m);
    }
    /* nothing but the inputs and the frame is left in the folder (the warped volumes stay
     * in memory) */
    DIR *d = opendir(tmpdir);
    assert_non_null(d);
    int files = 0;
    for (struct dirent *e; (e = readdir(d));)
        if (e->d_name[0] != '.' || (strcmp(e->d_name, ".") && strcmp(e->d_name, ".."))) ++files;
    closedir(d);
    assert_int_equal(files, 3);
    vw_morph_plan_free(&plan);
    vw_file_close(a), vw_file_close(b);
    unlink(pa), unlink(pb), unlink(out);
}

static void test_identity_morph_is_a(void **state) {
    (void)state;
    char pa[128], out[128];
    make_sphere("ida.vdb", 0.1, 0.0, 0.0, 0.7, pa, sizeof pa);
    vw_file *a = tu_open_file(pa);
    /* identity features (every source equals its target) */
    vw_feature f[2] = {
        {VW_FEATURE_POINT, {{0, 0, 0}, {0}, {0}, {0}}, {{0, 0, 0}, {0}, {0}, {0}}, {0, 2, 0}, 1.0},
        {VW_FEATURE_SEGMENT,
         {{0, 0, 0}, {0, 1, 0}, {0}, {0}},
         {{0, 0, 0}, {0, 1, 0}, {0}, {0}},
         {0, 2, 0},
         1.0},
    };
    vw_features_params fp = {VW_AXES_PERPENDICULAR, f, 2};
    vw_morph_rule rule = {NULL, 1, 0, {VW_BLEND_OPACITY, 0.0}, VW_MISSING_ERROR};
    for (int sched = 0; sched < 2; ++sched) {
        vw_morph_plan plan;
        plan_for(a, a, &rule, sched, &plan); /* linear, then opacity */
        for (int tc = 0; tc < 4; ++tc) {
            vw_morph_opts o = morph_opts();
            o.time_control = (vw_time_control)tc;
            path_in(out, sizeof out, "id_out.vdb");
            for (int i = 0; i <= 4; ++i) {
                run_frame(&fp, &plan, a, a, i / 4.0, out, &o);
                vw_file *m = tu_open_file(out);
                expect_same(m, a, 0.0);
                vw_file_close(m);
            }
        }
        vw_morph_plan_free(&plan);
    }
    vw_file_close(a);
    unlink(pa), unlink(out);
}

/* The transmittance through the middle of a ball that fades out while another, elsewhere,
 * fades in, rendered by the previewer (Beer-Lambert) at 11 times: the opacity schedule's
 * curve stays near the straight line between the end values, the linear schedule's sags. */
static void test_measured_transmittance(void **state) {
    (void)state;
    char pa[128], pb[128], out[128];
    make_sphere("ta.vdb", -0.8, 0.0, 0.0, 0.6, pa, sizeof pa);
    make_sphere("tb.vdb", 0.8, 0.0, 0.0, 0.6, pb, sizeof pb);
    vw_file *a = tu_open_file(pa), *b = tu_open_file(pb);
    vw_feature f = {
        VW_FEATURE_POINT, {{0, 0, 0}, {0}, {0}, {0}}, {{0, 0, 0}, {0}, {0}, {0}}, {0, 2, 0}, 1.0};
    vw_features_params fp = {VW_AXES_PERPENDICULAR, &f, 1};
    path_in(out, sizeof out, "tr.vdb");
    double dev[2];
    for (int sched = 0; sched < 2; ++sched) {
        vw_morph_rule rule = {
            NULL, 1, 0, {sched ? VW_BLEND_OPACITY : VW_BLEND_LINEAR, 0.0}, VW_MISSING_ERROR};
        vw_morph_plan plan;
        plan_for(a, b, &rule, 1, &plan);
        vw_morph_opts o = morph_opts();
        double T[11];
        for (int i = 0; i <= 10; ++i) {
            run_frame(&fp, &plan, a, b, i / 10.0, out, &o);
            vw_file *m = tu_open_file(out);
            vw_preview_opts po = vw_preview_opts_default();
            po.axis = 2;
            vw_image img;
            vw_preview_frame fr;
            vw_error err = {0};
            if (vw_preview_render(m, &po, &img, &fr, &err)) fail_msg("render: %s", err.message);
            /* the pixel of A's centre, index (-16, 0); outside the framing: nothing there */
            int col = -16 - fr.u0, row = fr.v0 - 0;
            int inside = col >= 0 && col < img.width && row >= 0 && row < img.height;
            T[i] = inside ? 1.0 - img.rgba[((size_t)row * img.width + col) * 4 + 3] : 1.0;
            vw_image_free(&img);
            vw_file_close(m);
        }
        dev[sched] = 0.0;
        for (int i = 0; i <= 10; ++i)
            dev[sched] = fmax(dev[sched], fabs(T[i] - (T[0] + i / 10.0 * (T[10] - T[0]))));
        print_message("%s: T(t) at A's centre %.4f %.4f %.4f %.4f %.4f %.4f ... %.4f; max "
                      "deviation from the line %.4f (depth K = %.3f)\n",
                      sched ? "opacity" : "linear", T[0], T[1], T[2], T[3], T[4], T[5], T[10],
                      dev[sched], plan.grids[0].blend.depth);
        vw_morph_plan_free(&plan);
    }
    assert_true(dev[1] < 0.5 * dev[0]);
    vw_file_close(a), vw_file_close(b);
    unlink(pa), unlink(pb), unlink(out);
}

static void test_plan_errors(void **state) {
    (void)state;
    char pa[128], pb[128];
    make_sphere("ea.vdb", 0, 0, 0, 0.6, pa, sizeof pa);
    make_sphere("eb.vdb", 0, 0, 0, 0.6, pb, sizeof pb);
    vw_file *a = tu_open_file(pa), *b = tu_open_file(pb);
    vw_morph_plan plan;
    vw_error err = {0};
    const char *nope[] = {"nope"};
    assert_int_equal(vw_morph_plan_build(a, b, nope, 1, NULL, 0, NULL, 0, &plan, &err), 2);
    assert_non_null(strstr(err.message, "\"nope\""));
    vw_morph_rule rule = {"nope", 1, 0, {VW_BLEND_LINEAR, 0}, VW_MISSING_ERROR};
    assert_int_equal(vw_morph_plan_build(a, b, NULL, 0, NULL, 0, &rule, 1, &plan, &err), 2);
    assert_non_null(strstr(err.message, "--blend nope"));
    assert_int_equal(vw_morph_plan_build(a, b, NULL, 0, NULL, 0, NULL, 0, &plan, &err), 0);
    assert_int_equal(plan.count, 1);
    assert_string_equal(plan.grids[0].name, "density");
    assert_int_equal(plan.base_b, 0);
    assert_true(plan.grids[0].blend.kind == VW_BLEND_LINEAR);
    vw_morph_plan_free(&plan);
    vw_file_close(a), vw_file_close(b);
    unlink(pa), unlink(pb);
}

static int setup(void **state) {
    (void)state;
    return tu_make_tmpdir(tmpdir, sizeof tmpdir, "vw_test_sequence");
}

static int teardown(void **state) {
    (void)state;
    return rmdir(tmpdir);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_patterns),
        cmocka_unit_test(test_ranges),
        cmocka_unit_test(test_shards_cover_every_frame_once),
        cmocka_unit_test(test_slurm),
        cmocka_unit_test(test_keyframes_by_frame),
        cmocka_unit_test(test_rotation_interpolation),
        cmocka_unit_test(test_time_controls),
        cmocka_unit_test(test_schedules),
        cmocka_unit_test(test_morph_moves_density_to_the_inbetween),
        cmocka_unit_test(test_identity_morph_is_a),
        cmocka_unit_test(test_measured_transmittance),
        cmocka_unit_test(test_plan_errors),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
