/* libFuzzer target through the public library (include/voxwarp.h): the input bytes as a
 * .vdb file image -> voxwarp_volume_open_memory (no file: the harness used to write every
 * input to disk first, ~40 inputs/s); if it opens, every grid's description is read, a
 * small affine warp runs through voxwarp_warp and, for one input in VW_FUZZ_WRITE_EVERY
 * (default 64), the result is written with voxwarp_volume_write (atomically, to a scratch
 * folder of this process).
 *
 * Kept fast (docs/reliability.md, "Fuzzing"): one thread everywhere (threads = 1 and
 * fuzz_serial.cpp for TBB), and a warp whose output would hold more than
 * VW_FUZZ_MAX_VOXELS (default 4096) active voxels is refused by the library's own
 * max_voxels check before any work (a mutated input that grows a grid tests that refusal,
 * not the sampler on millions of voxels; the seeds hold 500-2 000). VW_FUZZ_TRACE=1
 * prints one line per input: result, voxels evaluated, blocks, CPU milliseconds per stage.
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
#include <time.h>
#include <unistd.h>

static char vw__dir[64], vw__out[96];
static int vw__skip_far;
static long vw__write_every = 64, vw__count;
static uint64_t vw__max_voxels = 4096;
static int vw__trace;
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
    const char *max = getenv("VW_FUZZ_MAX_VOXELS");
    if (max && strtoull(max, NULL, 10) > 0) vw__max_voxels = strtoull(max, NULL, 10);
    vw__trace = getenv("VW_FUZZ_TRACE") != NULL;
    /* A rotation about z by 30 degrees, a fractional translation and a uniform scale of
     * VW_FUZZ_SCALE (default 0.25): the output is 1/64 of the input's size, so a valid
     * input evaluates a leaf or a few (512 voxels each) instead of whole 16^3 blocks
     * (the warp was ~70 % of the time at scale 1). Every stage still runs: rotated
     * trilinear sampling between input voxels, culling, output leaves. */
    double k = 0.25;
    const char *scale = getenv("VW_FUZZ_SCALE");
    if (scale && atof(scale) > 0) k = atof(scale);
    char scene[320];
    snprintf(scene, sizeof scene,
             "{\"voxwarp\": 1, \"warps\": [{\"type\": \"affine\", \"matrix\": "
             "[[%.9g, %.9g, 0, 0.0123], [%.9g, %.9g, 0, -0.031], [0, 0, %.9g, 0.047]]}]}",
             0.8660254 * k, -0.5 * k, 0.5 * k, 0.8660254 * k, k);
    if (voxwarp_scene_parse(scene, "fuzz_vdb scene", &vw__scene)) {
        fprintf(stderr, "fuzz_vdb: %s\n", voxwarp_last_message());
        abort();
    }
    return 0;
}

static double vw__ms(void) {
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t); /* CPU time: the machine may be shared */
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    voxwarp_volume_t in = NULL;
    double t0 = vw__trace ? vw__ms() : 0.0;
    voxwarp_result_t r = voxwarp_volume_open_memory(data, size, "fuzz.vdb", &in);
    if (vw__trace) fprintf(stderr, "fuzz_vdb: open %d %.2f ms\n", (int)r, vw__ms() - t0);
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
    o.max_voxels = vw__max_voxels; /* keep each run short: larger grids are refused */
    o.max_memory = 256u << 20;
    voxwarp_volume_t out = NULL;
    voxwarp_stats_t stats = {.struct_size = sizeof stats};
    t0 = vw__trace ? vw__ms() : 0.0;
    r = voxwarp_warp(vw__scene, in, &o, &out, &stats);
    voxwarp_volume_close(in); /* the result keeps what it needs */
    if (vw__trace)
        fprintf(stderr,
                "fuzz_vdb: warp %d %.2f ms, %llu voxels evaluated, %llu blocks (%llu culled)\n",
                (int)r, vw__ms() - t0, (unsigned long long)stats.voxels_evaluated,
                (unsigned long long)stats.blocks, (unsigned long long)stats.blocks_culled);
    if (r) {
        vw__check_failure(r, "voxwarp_warp");
        return 0;
    }
    if (++vw__count % vw__write_every == 0) {
        t0 = vw__trace ? vw__ms() : 0.0;
        r = voxwarp_volume_write(out, vw__out);
        if (vw__trace) fprintf(stderr, "fuzz_vdb: write %d %.2f ms\n", (int)r, vw__ms() - t0);
        if (r) vw__check_failure(r, "voxwarp_volume_write");
        vw__check_no_temporaries();
        unlink(vw__out);
    }
    voxwarp_volume_close(out);
    return 0;
}
