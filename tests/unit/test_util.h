/* test_util.h - small helpers shared by the unit tests. */
#ifndef VW_TEST_UTIL_H
#define VW_TEST_UTIL_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/affine.h"
#include "scene/scene.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define assert_near(a, b, tol)                                                                     \
    do {                                                                                           \
        double a_ = (a), b_ = (b);                                                                 \
        if (!(fabs(a_ - b_) <= (tol)))                                                             \
            fail_msg("%s = %.12g, expected %.12g (tolerance %g)", #a, a_, b_, (double)(tol));      \
    } while (0)

/* Makes a fresh directory /tmp/NAME_XXXXXX into dir (n bytes) for a test group's files;
 * 0 on success (a cmocka group setup's answer). */
static inline int tu_make_tmpdir(char *dir, size_t n, const char *name) {
    snprintf(dir, n, "/tmp/%s_XXXXXX", name);
    return mkdtemp(dir) ? 0 : -1;
}

/* Parses a scene from text and builds its stack; fails the test on error. */
static inline void tu_build(const char *json, double voxel, vw_scene *scene, vw_stack *stack) {
    vw_error err = {0};
    if (vw_scene_parse(json, "test", 0.0, scene, &err)) fail_msg("scene: %s", err.message);
    vw_construct_ctx ctx = {.struct_size = sizeof ctx, .voxel_size = voxel};
    if (vw_stack_build(scene, &ctx, stack, &err)) fail_msg("stack: %s", err.message);
}

/* Deterministic pseudo-random numbers in [lo, hi). */
static inline double tu_rand(uint64_t *s, double lo, double hi) {
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(*s >> 11) / 9007199254740992.0;
}

#endif
