/* same_grid.h - what the unit tests that read volumes share: opening a file, and comparing
 * two warps' outputs. */
#ifndef VW_TEST_SAME_GRID_H
#define VW_TEST_SAME_GRID_H

#include "test_util.h"

#include "core/nano_reader.h"
#include "vw_volume.h"

/* The volume at path; fails the test with vw_file_open's message (which names the file). */
static inline vw_file *tu_open_file(const char *path) {
    vw_file *f = NULL;
    char err[512];
    if (vw_file_open(path, &f, err, sizeof err)) fail_msg("%s", err);
    return f;
}

/* Every active voxel of grid 0 of a and b, both ways: same set, same values. */
static inline void expect_same_grid(const vw_file *a, const vw_file *b) {
    const vw_grid_info *ga = vw_file_grid(a, 0), *gb = vw_file_grid(b, 0);
    assert_int_equal(ga->active_voxels, gb->active_voxels);
    assert_memory_equal(&ga->active_bbox, &gb->active_bbox, sizeof ga->active_bbox);
    vw_nano_grid na, nb;
    assert_int_equal(vw_grid_load(ga, NULL, 0) + vw_grid_load(gb, NULL, 0), 0);
    assert_int_equal(vw_nano_grid_init(&na, ga->nano_data, ga->nano_bytes), 0);
    assert_int_equal(vw_nano_grid_init(&nb, gb->nano_data, gb->nano_bytes), 0);
    vw_nano_reader ra, rb;
    vw_nano_reader_init(&ra, &na);
    vw_nano_reader_init(&rb, &nb);
    uint64_t seen = 0;
    for (int32_t i = ga->active_bbox.min[0]; i <= ga->active_bbox.max[0]; ++i)
        for (int32_t j = ga->active_bbox.min[1]; j <= ga->active_bbox.max[1]; ++j)
            for (int32_t k = ga->active_bbox.min[2]; k <= ga->active_bbox.max[2]; ++k) {
                float va, vb;
                int on_a = vw_nano_get(&ra, i, j, k, &va), on_b = vw_nano_get(&rb, i, j, k, &vb);
                if (on_a != on_b) fail_msg("voxel (%d %d %d) active in one result only", i, j, k);
                if (!on_a) continue;
                ++seen;
                if (va != vb) fail_msg("voxel (%d %d %d): %.9g and %.9g", i, j, k, va, vb);
            }
    assert_int_equal(seen, ga->active_voxels);
}

#endif
