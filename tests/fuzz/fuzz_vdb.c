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
 * not the sampler on millions of voxels; the seeds hold 500-2 000), and grids whose active
 * box would make the warp visit more than VW_FUZZ_MAX_BLOCKS (default 64) output blocks
 * are not warped at all (a sparse grid spread over a large box: a few thousand output
 * voxels but 1.6 million evaluated, docs/reliability.md). VW_FUZZ_TRACE=1
 * prints one line per input: result, voxels evaluated, blocks, CPU milliseconds per stage.
 *
 * Checked beyond "no crash, no sanitizer report": every failure returns a result code and
 * exactly one non-empty line, and a write leaves no temporary file behind.
 * VW_FUZZ_KNOWN=region (see fuzz_scene.c) skips the warp of grids with active voxels beyond
 * index +-5e8, which hang in vw_output_region's inverted box (docs/reliability.md). */
#include "voxwarp.h"

#include <dirent.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static char vw__dir[64], vw__out[96];
static int vw__skip_far;
static long vw__write_every = 64, vw__count;
static uint64_t vw__max_voxels = 4096, vw__max_blocks = 64;
static double vw__matrix[3][4]; /* the scene's affine map, world to world */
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
     * VW_FUZZ_SCALE (default 0.125): the output is 1/512 of the input's size, so a valid
     * input evaluates a leaf or a few (512 voxels each) instead of whole 16^3 blocks
     * (the warp was ~70 % of the time at scale 1; on the campaign corpus of 2026-12-16
     * scale 0.25 evaluated 2.2 times the voxels of 0.125 and took 1.8 times its warp
     * time, docs/reliability.md). Every stage still runs: rotated
     * trilinear sampling between input voxels, culling, output leaves. */
    double k = 0.125;
    const char *scale = getenv("VW_FUZZ_SCALE");
    if (scale && atof(scale) > 0) k = atof(scale);
    const char *max_blocks = getenv("VW_FUZZ_MAX_BLOCKS");
    if (max_blocks && strtoull(max_blocks, NULL, 10) > 0)
        vw__max_blocks = strtoull(max_blocks, NULL, 10);
    const double m[3][4] = {{0.8660254 * k, -0.5 * k, 0, 0.0123},
                            {0.5 * k, 0.8660254 * k, 0, -0.031},
                            {0, 0, k, 0.047}};
    memcpy(vw__matrix, m, sizeof m);
    char scene[320];
    snprintf(scene, sizeof scene,
             "{\"voxwarp\": 1, \"warps\": [{\"type\": \"affine\", \"matrix\": "
             "[[%.17g, %.17g, 0, %.17g], [%.17g, %.17g, 0, %.17g], [0, 0, %.17g, %.17g]]}]}",
             m[0][0], m[0][1], m[0][3], m[1][0], m[1][1], m[1][3], m[2][2], m[2][3]);
    if (voxwarp_scene_parse(scene, "fuzz_vdb scene", &vw__scene)) {
        fprintf(stderr, "fuzz_vdb: %s\n", voxwarp_last_message());
        abort();
    }
    return 0;
}

/* An upper bound on the 16^3 output blocks the harness's warp visits for grid g: the
 * corners of its active box taken to world space, through the scene's affine map, and
 * back to the grid's index space (the output keeps the input's transform, which may be
 * far from uniform: a rotation in world space then mixes a fine axis into a coarse one);
 * the box of those points rounded out to whole blocks plus one per axis. Infinite for a
 * transform that cannot be inverted. */
static double vw__output_blocks(const voxwarp_grid_info_t *g) {
    const double(*T)[4] = g->index_to_world;
    double inv[3][3], det = 0.0;
    for (int r = 0; r < 3; ++r) /* adjugate over determinant */
        for (int c = 0; c < 3; ++c) {
            int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
            inv[r][c] = T[r1][c1] * T[r2][c2] - T[r1][c2] * T[r2][c1];
        }
    for (int c = 0; c < 3; ++c)
        det += T[0][c] * inv[c][0];
    if (!(fabs(det) > 1e-300) || !isfinite(det)) return INFINITY;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int corner = 0; corner < 8; ++corner) {
        double idx[3], world[3], moved[3];
        for (int a = 0; a < 3; ++a)
            idx[a] = (corner >> a & 1) ? (double)g->active_max[a] + 1.0 : (double)g->active_min[a];
        for (int r = 0; r < 3; ++r)
            world[r] = T[r][0] * idx[0] + T[r][1] * idx[1] + T[r][2] * idx[2] + T[r][3];
        for (int r = 0; r < 3; ++r)
            moved[r] = vw__matrix[r][0] * world[0] + vw__matrix[r][1] * world[1] +
                       vw__matrix[r][2] * world[2] + vw__matrix[r][3] - T[r][3];
        for (int r = 0; r < 3; ++r) {
            double back =
                (inv[r][0] * moved[0] + inv[r][1] * moved[1] + inv[r][2] * moved[2]) / det;
            lo[r] = fmin(lo[r], back), hi[r] = fmax(hi[r], back);
        }
    }
    double n = 1.0;
    for (int a = 0; a < 3; ++a)
        n *= ceil((hi[a] - lo[a] + 8.0) / 16.0) + 1.0; /* + the sampler's reach, generously */
    return isfinite(n) ? n : INFINITY;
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
    double blocks = 0.0;
    for (int i = 0; i < voxwarp_volume_grid_count(in); ++i) {
        voxwarp_grid_info_t g = {.struct_size = sizeof g};
        if (voxwarp_volume_grid_info(in, i, &g)) abort();
        for (int a = 0; a < 3 && !g.empty; ++a)
            far |= g.active_min[a] < -500000000 || g.active_max[a] > 500000000;
        if (!g.empty) blocks += vw__output_blocks(&g);
        sink += strlen(g.name) + strlen(g.type_name) + (uint64_t)g.kind + g.active_voxels;
    }
    (void)sink;
    /* Too much work for one input (a sparse grid spread far: few output voxels, hundreds
     * of blocks to evaluate), or a known open bug: not warped. */
    if (vw__trace) fprintf(stderr, "fuzz_vdb: at most %.0f blocks\n", blocks);
    if (blocks > (double)vw__max_blocks || (far && vw__skip_far)) {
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
