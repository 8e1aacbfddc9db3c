/* libFuzzer target: the input bytes as a .vdb file -> vw_file_open; if it opens, every
 * grid's description is read, a small affine warp runs through vw_warp_file and the result
 * is written with vw_file_write (atomically, to a scratch folder of this process).
 *
 * Checked beyond "no crash, no sanitizer report": every failure reports exactly one
 * non-empty line, and vw_file_write leaves no temporary file behind.
 * VW_FUZZ_KNOWN=region (see fuzz_scene.c) skips the warp of grids with active voxels beyond
 * index +-5e8, which hang in vw_output_region's inverted box (docs/reliability.md). */
#include "engine/warp.h"
#include "scene/scene.h"
#include "vw_volume.h"

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char vw__dir[64], vw__in[96], vw__out[96];
static int vw__skip_far;
static vw_scene vw__scene;

static void vw__cleanup(void) {
    unlink(vw__in);
    unlink(vw__out);
    rmdir(vw__dir);
}

static void vw__check_message(const char *msg, const char *what) {
    size_t n = strnlen(msg, VW_ERROR_MAX);
    if (n == 0 || n >= VW_ERROR_MAX || memchr(msg, '\n', n)) {
        fprintf(stderr, "fuzz_vdb: %s: bad error message \"%.*s\"\n", what, (int)n, msg);
        abort();
    }
}

static void vw__check_no_temporaries(void) {
    DIR *d = opendir(vw__dir);
    if (!d)
        return;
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
    snprintf(vw__in, sizeof vw__in, "%s/in.vdb", vw__dir);
    snprintf(vw__out, sizeof vw__out, "%s/out.vdb", vw__dir);
    atexit(vw__cleanup);
    const char *known = getenv("VW_FUZZ_KNOWN");
    vw__skip_far = known && strstr(known, "region") != NULL;
    /* a rotation about z by 30 degrees, a fractional translation */
    static const char scene[] =
        "{\"voxwarp\": 1, \"warps\": [{\"type\": \"affine\", \"matrix\": "
        "[[0.8660254, -0.5, 0, 0.0123], [0.5, 0.8660254, 0, -0.031], [0, 0, 1, 0.047]]}]}";
    vw_error err = {0};
    if (vw_scene_parse(scene, "fuzz_vdb scene", 0.0, &vw__scene, &err)) {
        fprintf(stderr, "fuzz_vdb: %s\n", err.message);
        abort();
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    FILE *f = fopen(vw__in, "wb");
    if (!f)
        abort();
    if (size && fwrite(data, 1, size, f) != size)
        abort();
    fclose(f);

    vw_file *in = NULL;
    char msg[VW_ERROR_MAX] = "";
    if (vw_file_open(vw__in, &in, msg, sizeof msg)) {
        vw__check_message(msg, "vw_file_open");
        return 0;
    }
    uint64_t sink = 0;
    int far = 0;
    for (int i = 0; i < vw_file_grid_count(in); ++i) {
        const vw_grid_info *g = vw_file_grid(in, i);
        for (int a = 0; a < 3 && !g->empty; ++a)
            far |= g->active_bbox.min[a] < -500000000 || g->active_bbox.max[a] > 500000000;
        sink += strlen(g->name) + strlen(g->type_name) + (uint64_t)g->components + g->active_voxels;
        if (g->nano_data && g->nano_bytes >= 4)
            sink += ((const uint8_t *)g->nano_data)[g->nano_bytes - 1];
    }
    (void)sink;
    if (far && vw__skip_far) {
        vw_file_close(in);
        return 0;
    }

    vw_warp_opts o = vw_warp_opts_default();
    o.threads = 1;
    o.max_voxels = 2000000;         /* keep each run short: larger grids are refused */
    o.max_memory = 256u << 20;
    vw_warp_result r;
    vw_error err = {0};
    if (vw_warp_file(in, &vw__scene, &o, &r, &err)) {
        vw__check_message(err.message, "vw_warp_file");
    } else {
        if (vw_file_write(vw__out, in, r.outs, r.count, msg, sizeof msg))
            vw__check_message(msg, "vw_file_write");
        vw_warp_result_free(&r);
        vw__check_no_temporaries();
        unlink(vw__out);
    }
    vw_file_close(in);
    return 0;
}
