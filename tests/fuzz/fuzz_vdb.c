/* libFuzzer target through the public library (include/voxwarp.h): the input bytes as a
 * .vdb file image -> voxwarp_volume_open_memory (no file: the harness used to write every
 * input to disk first, ~40 inputs/s); if it opens, every grid's description is read, a
 * small affine warp runs through voxwarp_warp and, for one input in VW_FUZZ_WRITE_EVERY
 * (default 16), the result is written with voxwarp_volume_write (atomically, to a scratch
 * folder of this process).
 *
 * Checked beyond "no crash, no sanitizer report": every failure returns a result code and
 * exactly one non-empty line, and a write leaves no temporary file behind.
 * VW_FUZZ_KNOWN=region (see fuzz_scene.c) skips the warp of grids with active voxels beyond
 * index +-5e8, which hang in vw_output_region's inverted box (docs/reliability.md). */
#include "voxwarp.h"

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char vw__dir[64], vw__out[96];
static int vw__skip_far;
static long vw__write_every = 16, vw__count;
static voxwarp_scene_t vw__scene;

static void vw__cleanup(void) {
    unlink(vw__out);
    rmdir(vw__dir);
    voxwarp_scene_free(vw__scene);
}

static void vw__check_failure(voxwarp_result_t r, const char *what) {
    const char *msg = voxwarp_last_message();
    size_t n = strnlen(msg, 512);
    if (r == VOXWARP_OK || n == 0 || n >= 512 || memchr(msg, '\n', n)) {
        fprintf(stderr, "fuzz_vdb: %s: bad failure report (result %d) \"%.*s\"\n", what, (int)r,
                (int)n, msg);
        abort();
    }
}

static void vw__check_no_temporaries(void) {
    DIR *d = opendir(vw__dir);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d)))
        if (strstr(e->d_name, ".vwtmp.")) {
            fprintf(stderr, "fuzz_vdb: temporary file %s/%s left behind\n", vw__dir, e->d_name);
            abort();
        }
    closedir(d);
}

int LLVMFuzzerInitialize(int *argc, char ***argv) {
    (void)argc, (void)argv;
    snprintf(vw__dir, sizeof vw__dir, "/tmp/vw_fuzz_vdb.%ld.XXXXXX", (long)getpid());
    if (!mkdtemp(vw__dir)) {
        perror("fuzz_vdb: mkdtemp");
        abort();
    }
    snprintf(vw__out, sizeof vw__out, "%s/out.vdb", vw__dir);
    atexit(vw__cleanup);
    const char *known = getenv("VW_FUZZ_KNOWN");
    vw__skip_far = known && strstr(known, "region") != NULL;
    const char *every = getenv("VW_FUZZ_WRITE_EVERY");
    if (every && atol(every) > 0) vw__write_every = atol(every);
    /* a rotation about z by 30 degrees, a fractional translation */
    static const char scene[] =
        "{\"voxwarp\": 1, \"warps\": [{\"type\": \"affine\", \"matrix\": "
        "[[0.8660254, -0.5, 0, 0.0123], [0.5, 0.8660254, 0, -0.031], [0, 0, 1, 0.047]]}]}";
    if (voxwarp_scene_parse(scene, "fuzz_vdb scene", &vw__scene)) {
        fprintf(stderr, "fuzz_vdb: %s\n", voxwarp_last_message());
        abort();
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    voxwarp_volume_t in = NULL;
    voxwarp_result_t r = voxwarp_volume_open_memory(data, size, "fuzz.vdb", &in);
    if (r) {
        vw__check_failure(r, "voxwarp_volume_open_memory");
        return 0;
    }
    uint64_t sink = 0;
    int far = 0;
    for (int i = 0; i < voxwarp_volume_grid_count(in); ++i) {
        voxwarp_grid_info_t g = {.struct_size = sizeof g};
        if (voxwarp_volume_grid_info(in, i, &g)) abort();
        for (int a = 0; a < 3 && !g.empty; ++a)
            far |= g.active_min[a] < -500000000 || g.active_max[a] > 500000000;
        sink += strlen(g.name) + strlen(g.type_name) + (uint64_t)g.kind + g.active_voxels;
    }
    (void)sink;
    if (far && vw__skip_far) {
        voxwarp_volume_close(in);
        return 0;
    }

    voxwarp_warp_options_t o;
    voxwarp_warp_options_init(&o);
    o.threads = 1;
    o.max_voxels = 2000000; /* keep each run short: larger grids are refused */
    o.max_memory = 256u << 20;
    voxwarp_volume_t out = NULL;
    voxwarp_stats_t stats = {.struct_size = sizeof stats};
    r = voxwarp_warp(vw__scene, in, &o, &out, &stats);
    voxwarp_volume_close(in); /* the result keeps what it needs */
    if (r) {
        vw__check_failure(r, "voxwarp_warp");
        return 0;
    }
    if (++vw__count % vw__write_every == 0) {
        r = voxwarp_volume_write(out, vw__out);
        if (r) vw__check_failure(r, "voxwarp_volume_write");
        vw__check_no_temporaries();
        unlink(vw__out);
    }
    voxwarp_volume_close(out);
    return 0;
}
