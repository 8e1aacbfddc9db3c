/* vw_warp_file_releasing_input (src/engine/warp.h, volume/vw_release.h): the command's warp
 * frees each warped grid's input data once its group is warped. Checked: the result is the
 * same voxel for voxel as vw_warp_file's, for a fog grid and for a level set (whose finish
 * runs after the release); the warped grid's input data is gone afterwards and the input
 * of vw_warp_file is untouched; writing the released grid copied through unchanged fails
 * with one line naming it instead of writing an empty grid. Grids are converted to NanoVDB
 * on first use only. */
#include "same_grid.h"
#include "test_util.h"

#include "core/nano_reader.h"
#include "engine/warp.h"
#include "vw_release.h"
#include "vw_volume.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

static char tmpdir[64];

static void path_in(char *out, size_t n, const char *name) {
    snprintf(out, n, "%s/%s", tmpdir, name);
}

static vw_file *warp_and_write(const char *in_path, const vw_scene *scene, int releasing,
                               const char *out_path) {
    vw_file *in = tu_open_file(in_path);
    vw_warp_opts o = vw_warp_opts_default();
    o.threads = 2;
    vw_warp_result r;
    vw_error err = {0};
    int rc = releasing ? vw_warp_file_releasing_input(in, scene, &o, &r, &err)
                       : vw_warp_file(in, scene, &o, &r, &err);
    if (rc) fail_msg("warp: %s", err.message);
    assert_int_equal(r.count, 1);
    const vw_grid_info *g = vw_file_grid(in, 0);
    if (releasing) {
        assert_null(g->nano_data);
        assert_int_equal(g->nano_bytes, 0);
    } else {
        assert_non_null(g->nano_data);
    }
    char msg[512];
    if (vw_file_write(out_path, in, r.outs, r.count, msg, sizeof msg)) fail_msg("write: %s", msg);
    if (releasing) { /* the grid copied through unchanged: its data is gone, so refused */
        char again[512];
        path_in(again, sizeof again, "unchanged.vdb");
        assert_int_not_equal(vw_file_write(again, in, NULL, 0, msg, sizeof msg), 0);
        if (!strstr(msg, "released") || !strstr(msg, g->name) || strchr(msg, '\n'))
            fail_msg("message \"%s\" should name the released grid, on one line", msg);
        assert_int_not_equal(access(again, F_OK), 0);
    }
    vw_warp_result_free(&r);
    vw_file_close(in);
    return tu_open_file(out_path);
}

static void expect_release_changes_nothing(const char *in_path, const char *scene_json) {
    vw_scene scene;
    vw_error err = {0};
    if (vw_scene_parse(scene_json, "test", 0.0, &scene, &err)) fail_msg("%s", err.message);
    char kept[256], released[256];
    path_in(kept, sizeof kept, "kept.vdb");
    path_in(released, sizeof released, "released.vdb");
    vw_file *a = warp_and_write(in_path, &scene, 0, kept);
    vw_file *b = warp_and_write(in_path, &scene, 1, released);
    expect_same_grid(a, b);
    vw_file_close(a);
    vw_file_close(b);
    unlink(kept);
    unlink(released);
    vw_scene_free(&scene);
}

static const char *NON_RIGID = "{\"voxwarp\": 1, \"warps\": [{\"type\": \"affine\", \"matrix\": "
                               "[[1.2, 0.1, 0, 0.01], [0, 0.9, 0, 0.02], [0, 0, 1.05, -0.01]]}]}";

static void test_fog(void **state) {
    (void)state;
    char path[256], err[512];
    path_in(path, sizeof path, "fog.vdb");
    const double c[3] = {0.1, -0.2, 0.05};
    if (vw_make_demo_volume(path, c, 0.6, 0.05, err, sizeof err)) fail_msg("%s", err);
    expect_release_changes_nothing(path, NON_RIGID);
    unlink(path);
}

/* A level set (the fuzz seed: a sphere's narrow band, 2 070 voxels): the finish (the band
 * renormalised after the non-rigid map) runs after the input's copy is gone, so it must not
 * read it. */
static void test_level_set(void **state) {
    (void)state;
    expect_release_changes_nothing(VW_SOURCE_DIR "/tests/fuzz/corpus_vdb/levelset.vdb", NON_RIGID);
}

/* Grids are converted to NanoVDB on first use (vw_grid_load), not when the file is read: a
 * warp of one grid of a file converts that grid only, the others are written through
 * from their trees as read; a released grid cannot be loaded again. */
static void write_fog_and_velocity(const char *path) {
    char fog_path[256], err[512];
    path_in(fog_path, sizeof fog_path, "fog-for-two.vdb");
    const double c[3] = {0.1, -0.2, 0.05};
    if (vw_make_demo_volume(fog_path, c, 0.6, 0.05, err, sizeof err)) fail_msg("%s", err);
    vw_file *fog = tu_open_file(fog_path);
    vw_out_grid *outs[2] = {
        vw_out_grid_create(fog, 0),
        vw_out_grid_create_vec3(fog, 0, "velocity", VW_VEC_CONTRAVARIANT_RELATIVE, NULL, NULL, 0)};
    const int32_t at[3] = {8, -16, 0};
    const float density = 0.5f, velocity[3] = {1.0f, 2.0f, 3.0f};
    vw_out_grid_add_tile(outs[0], at, &density);
    vw_out_grid_add_tile(outs[1], at, velocity);
    if (vw_file_write_only(path, fog, outs, 2, err, sizeof err)) fail_msg("%s", err);
    vw_out_grid_free(outs[0]);
    vw_out_grid_free(outs[1]);
    vw_file_close(fog);
    unlink(fog_path);
}

static void test_grids_converted_on_first_use(void **state) {
    (void)state;
    char two[256];
    path_in(two, sizeof two, "fog-and-velocity.vdb");
    write_fog_and_velocity(two);
    vw_file *in = tu_open_file(two);
    unlink(two);
    int warpable = -1, others = 0;
    for (int i = 0; i < vw_file_grid_count(in); ++i) {
        const vw_grid_info *g = vw_file_grid(in, i);
        assert_null(g->nano_data);
        if (g->kind == VW_GRID_OTHER) continue;
        if (warpable < 0)
            warpable = i;
        else
            ++others;
    }
    if (warpable < 0 || others == 0) fail_msg("the file should hold two float/vec3 grids");
    const char *name = vw_file_grid(in, warpable)->name;
    vw_scene scene;
    vw_error err = {0};
    if (vw_scene_parse(NON_RIGID, "test", 0.0, &scene, &err)) fail_msg("%s", err.message);
    vw_warp_opts o = vw_warp_opts_default();
    o.grids = &name;
    o.grid_count = 1;
    vw_warp_result r;
    if (vw_warp_file(in, &scene, &o, &r, &err)) fail_msg("warp: %s", err.message);
    for (int i = 0; i < vw_file_grid_count(in); ++i)
        if (i == warpable)
            assert_non_null(vw_file_grid(in, i)->nano_data);
        else
            assert_null(vw_file_grid(in, i)->nano_data);
    char out_path[256], msg[512];
    path_in(out_path, sizeof out_path, "one-grid-warped.vdb");
    if (vw_file_write(out_path, in, r.outs, r.count, msg, sizeof msg)) fail_msg("write: %s", msg);
    vw_file *out = tu_open_file(out_path);
    assert_int_equal(vw_file_grid_count(out), vw_file_grid_count(in));
    for (int i = 0; i < vw_file_grid_count(in); ++i) {
        const vw_grid_info *a = vw_file_grid(in, i), *b = vw_file_grid(out, i);
        assert_string_equal(a->name, b->name);
        if (i == warpable || a->kind == VW_GRID_OTHER) continue;
        assert_int_equal(a->active_voxels, b->active_voxels); /* copied through as read */
        assert_memory_equal(&a->active_bbox, &b->active_bbox, sizeof a->active_bbox);
        assert_int_equal(vw_grid_load(a, msg, sizeof msg), 0);
        assert_int_equal(vw_grid_load(b, msg, sizeof msg), 0);
        assert_int_equal(a->nano_bytes, b->nano_bytes);
    }
    vw_file_close(out);
    unlink(out_path);
    assert_true(vw_file_release_grid_data(in, warpable) > 0);
    assert_int_not_equal(vw_grid_load(vw_file_grid(in, warpable), msg, sizeof msg), 0);
    if (!strstr(msg, "released") || !strstr(msg, name) || strchr(msg, '\n'))
        fail_msg("message \"%s\" should name the released grid, on one line", msg);
    vw_warp_result_free(&r);
    vw_file_close(in);
    vw_scene_free(&scene);
}

static void test_release_out_of_range(void **state) {
    (void)state;
    assert_int_equal(vw_file_release_grid_data(NULL, 0), 0);
}

static int setup(void **state) {
    (void)state;
    return tu_make_tmpdir(tmpdir, sizeof tmpdir, "vw_test_warp_release");
}

static int teardown(void **state) {
    (void)state;
    return rmdir(tmpdir);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fog),
        cmocka_unit_test(test_level_set),
        cmocka_unit_test(test_grids_converted_on_first_use),
        cmocka_unit_test(test_release_out_of_range),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
