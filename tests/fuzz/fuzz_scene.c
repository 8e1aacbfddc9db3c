/* libFuzzer target: a scene file's bytes -> vw_scene_parse -> vw_stack_build -> a few
 * vw_stack_evaluate calls, plus the output-region computation the engine does next.
 *
 * Checked beyond "no crash, no sanitizer report":
 *   - a failed parse or build reports code 1 or 2 and exactly one non-empty line;
 *   - vw_output_region returns an ordered box inside the engine's +-1e9 clamp.
 * VW_FUZZ_KNOWN (a comma-separated list) tolerates reported, not yet fixed bugs so that a
 * campaign can look past them (docs/reliability.md, "Open bugs"):
 *   multiline  a line break inside an error message (keys and strings are echoed raw);
 *   region     vw_output_region's boxes (the call is skipped; fixed, kept for the next bug).
 * With VW_FUZZ_STRICT_FINITE=1 in the environment it also aborts when a scene that parsed
 * maps a finite point near the origin to a non-finite one (a robustness probe, off by
 * default: see docs/reliability.md). */
#include "engine/mapping.h"
#include "engine/region.h"
#include "scene/scene.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int vw__known(const char *bug) {
    const char *p = getenv("VW_FUZZ_KNOWN");
    size_t n = strlen(bug);
    while (p && *p) {
        size_t len = strcspn(p, ",");
        if (len == n && strncmp(p, bug, n) == 0) return 1;
        p += len;
        if (*p == ',') ++p;
    }
    return 0;
}

static int vw__allow_multiline = -1, vw__skip_region = -1;

static void vw__check_error(const vw_error *err, const char *what) {
    size_t n = strnlen(err->message, sizeof err->message);
    if ((err->code != 1 && err->code != 2) || n == 0 || n >= sizeof err->message ||
        (!vw__allow_multiline && memchr(err->message, '\n', n))) {
        fprintf(stderr, "fuzz_scene: %s: bad error report (code %d): \"%.*s\"\n", what, err->code,
                (int)n, err->message);
        abort();
    }
}

static int vw__strict_finite = -1;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (vw__strict_finite < 0) {
        const char *e = getenv("VW_FUZZ_STRICT_FINITE");
        vw__strict_finite = e && *e == '1';
        vw__allow_multiline = vw__known("multiline");
        vw__skip_region = vw__known("region");
    }
    /* vw_scene_read refuses NUL bytes before parsing; do the same so that every input
     * the fuzzer keeps reproduces through the command line. */
    if (size > (1u << 20) || memchr(data, 0, size)) return 0;
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = '\0';

    vw_scene scene;
    vw_error err = {0};
    if (vw_scene_parse(text, "fuzz.json", 0.0, &scene, &err)) {
        vw__check_error(&err, "vw_scene_parse");
        free(text);
        return 0;
    }
    (void)vw_scene_is_identity(&scene);

    vw_construct_ctx ctx = {.struct_size = sizeof ctx, .voxel_size = 0.1};
    vw_stack stack;
    memset(&err, 0, sizeof err);
    if (vw_stack_build(&scene, &ctx, &stack, &err)) {
        vw__check_error(&err, "vw_stack_build");
    } else {
        static const double pts[][3] = {{0, 0, 0},        {0.5, -0.25, 0.125}, {1, 1, 1},
                                        {-1.3, 0.7, 2.1}, {1e-12, 0, 0},       {3.7, -8.1, 0.05},
                                        {0.1, 0.2, 0.3},  {-0.7, -0.7, -0.7}};
        for (size_t i = 0; i < sizeof pts / sizeof pts[0]; ++i) {
            double x[3];
            vw_stack_evaluate(&stack, pts[i], x);
            if (vw__strict_finite && !(isfinite(x[0]) && isfinite(x[1]) && isfinite(x[2]))) {
                fprintf(stderr, "fuzz_scene: (%g %g %g) maps to (%g %g %g)\n", pts[i][0], pts[i][1],
                        pts[i][2], x[0], x[1], x[2]);
                abort();
            }
        }
        vw_affine a;
        (void)vw_stack_as_affine(&stack, &a);
        /* what vw_warp_file does next: the mapping and the output region of a small grid
         * (voxel 0.1, index box [-20, 20]^3) */
        vw_affine i2w = vw_affine_identity(), w2i = vw_affine_identity();
        for (int k = 0; k < 3; ++k)
            i2w.m[k][k] = 0.1, w2i.m[k][k] = 10.0;
        vw_mapping m;
        if (vw_mapping_init(&m, &stack, &i2w, &w2i) == 0) {
            vw_ibox64 in = {{-20, -20, -20}, {20, 20, 20}};
            vw_ibox64 r = {{0, 0, 0}, {0, 0, 0}};
            if (!vw__skip_region && vw_output_region(&m, &in, 11, &r))
                r = in; /* entirely beyond the index limit: vw_warp_file refuses it */
            for (int k = 0; k < 3; ++k)
                if (!(r.lo[k] <= r.hi[k]) || r.lo[k] < -1000000011LL || r.hi[k] > 1000000011LL) {
                    fprintf(stderr, "fuzz_scene: bad output region axis %d: [%lld, %lld]\n", k,
                            (long long)r.lo[k], (long long)r.hi[k]);
                    abort();
                }
            double y[3] = {1.5, -2.25, 3.0}, x[3];
            vw_mapping_eval(&m, y, x);
            vw_mapping_free(&m);
        }
        vw_stack_free(&stack);
    }
    vw_scene_free(&scene);

    /* keyframed numbers at another frame */
    if (vw_scene_parse(text, "fuzz.json", 2.5, &scene, &err) == 0) vw_scene_free(&scene);
    free(text);
    return 0;
}
