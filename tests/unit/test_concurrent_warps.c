/* Two warps at once from one scene and one input (docs/library.md, "Threads": handles may
 * be shared between threads). A construction function builds a warp's fields from its
 * parsed parameters, which every warp of the scene shares: it must not write to them.
 * Checked for the scenes/ folder's affine, Barr, feature, FFD and cage (tets, mesh) warps
 * (wires, a forward warp inverted by Newton, takes seconds a warp on this input; it only
 * reads its parameters): two threads, each warping the same input by the same parsed scene
 * twice (1 worker each), get voxel for voxel the output of one warp alone. The affine and
 * the Barr twist and taper once wrote their term into the shared parameters: a warp once
 * refused with an estimate of 2.5e13 MiB (most likely from a matrix read half written), and
 * ThreadSanitizer reports the race, which is how CI runs this test. */
#include "same_grid.h"
#include "test_util.h"

#include "cage/tetgen_bridge.h"
#include "engine/warp.h"
#include "vw_volume.h"

#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

enum { VW_ROUNDS = 2 };

static char tmpdir[64];

typedef struct warper {
    const vw_file *in;
    const vw_scene *scene;
    char out[256];
    char failure[512]; /* "" or what went wrong (cmocka's checks are not thread-safe) */
} warper;

static int warp_to(const vw_file *in, const vw_scene *scene, const char *out, char *why, size_t n) {
    vw_warp_opts o = vw_warp_opts_default();
    o.threads = 1;
    vw_warp_result r;
    vw_error err = {0};
    if (vw_warp_file(in, scene, &o, &r, &err)) {
        snprintf(why, n, "warp: %s", err.message);
        return 1;
    }
    int rc = vw_file_write(out, in, r.outs, r.count, why, n);
    vw_warp_result_free(&r);
    return rc;
}

static void *warp_rounds(void *arg) {
    warper *w = arg;
    char path[300];
    for (int k = 0; k < VW_ROUNDS && !w->failure[0]; ++k) {
        snprintf(path, sizeof path, "%s-%d.vdb", w->out, k);
        warp_to(w->in, w->scene, path, w->failure, sizeof w->failure);
    }
    return NULL;
}

static void expect_concurrent_same(const char *scene_file) {
    char in_path[256], alone[256], err[512];
    snprintf(in_path, sizeof in_path, "%s/fog.vdb", tmpdir);
    const double c[3] = {0.1, -0.2, 0.05};
    if (vw_make_demo_volume(in_path, c, 0.25, 0.05, err, sizeof err)) fail_msg("%s", err);
    vw_scene scene;
    vw_error e = {0};
    if (vw_scene_read(scene_file, 0.0, &scene, &e)) fail_msg("%s", e.message);
    vw_file *in = tu_open_file(in_path);
    snprintf(alone, sizeof alone, "%s/alone.vdb", tmpdir);
    if (warp_to(in, &scene, alone, err, sizeof err)) fail_msg("%s: %s", scene_file, err);
    warper w[2];
    pthread_t th[2];
    for (int t = 0; t < 2; ++t) {
        w[t] = (warper){.in = in, .scene = &scene};
        snprintf(w[t].out, sizeof w[t].out, "%s/thread%d", tmpdir, t);
        if (pthread_create(&th[t], NULL, warp_rounds, &w[t])) fail_msg("pthread_create");
    }
    for (int t = 0; t < 2; ++t)
        pthread_join(th[t], NULL);
    vw_file *a = tu_open_file(alone);
    for (int t = 0; t < 2; ++t) {
        if (w[t].failure[0]) fail_msg("%s, thread %d: %s", scene_file, t, w[t].failure);
        for (int k = 0; k < VW_ROUNDS; ++k) {
            char path[300];
            snprintf(path, sizeof path, "%s-%d.vdb", w[t].out, k);
            vw_file *b = tu_open_file(path);
            expect_same_grid(a, b);
            vw_file_close(b);
            unlink(path);
        }
    }
    vw_file_close(a);
    vw_file_close(in);
    vw_scene_free(&scene);
    unlink(alone);
    unlink(in_path);
}

/* state: the scene's file, under scenes/ (the cage scenes mesh a surface: TetGen) */
static void test_scene(void **state) {
    if (strstr((const char *)*state, "cage") && !vw_tetgen_available()) skip();
    char path[512];
    snprintf(path, sizeof path, "%s/scenes/%s", VW_SOURCE_DIR, (const char *)*state);
    print_message("scene %s\n", (const char *)*state); /* cmocka names the test only */
    expect_concurrent_same(path);
}

static int setup(void **state) {
    (void)state;
    return tu_make_tmpdir(tmpdir, sizeof tmpdir, "vw_concurrent");
}

static int teardown(void **state) {
    (void)state;
    return rmdir(tmpdir);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_prestate(test_scene, "rotate-affine.json"),
        cmocka_unit_test_prestate(test_scene, "barr-twist.json"),
        cmocka_unit_test_prestate(test_scene, "barr-taper.json"),
        cmocka_unit_test_prestate(test_scene, "barr-bend.json"),
        cmocka_unit_test_prestate(test_scene, "pull-points.json"),
        cmocka_unit_test_prestate(test_scene, "ffd-dome.json"),
        cmocka_unit_test_prestate(test_scene, "ffd-bspline-wobble.json"),
        cmocka_unit_test_prestate(test_scene, "bunny-cage-tets.json"),
        cmocka_unit_test_prestate(test_scene, "bunny-cage-mesh.json"),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
