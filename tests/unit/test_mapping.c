/* The mapping (src/engine/mapping.c): output index -> input index through the grids'
 * transforms and the stack; what the hierarchical sampler asks of it (near_sharp) and the
 * seeded, counted evaluation of warps defined forward. */
#include "test_util.h"

#include "engine/mapping.h"

#include <string.h>

static vw_affine scaled(double s) {
    vw_affine a = vw_affine_identity();
    for (int k = 0; k < 3; ++k)
        a.m[k][k] = s;
    return a;
}

/* An affine stack collapses to one composite (index to index); a feature stack does not. */
static void test_affine_composite(void **state) {
    (void)state;
    vw_scene scene;
    vw_stack stack;
    tu_build("{\"voxwarp\":1,\"warps\":[{\"type\":\"affine\",\"matrix\":[[2,0,0,1],[0,1,0,0],"
             "[0,0,1,0]]},{\"type\":\"affine\",\"invert\":true,\"matrix\":[[1,0,0,0],[0,1,0,3],"
             "[0,0,1,0]]}]}",
             0.5, &scene, &stack);
    vw_affine i2w = scaled(0.5), w2i = scaled(2.0);
    vw_mapping m;
    assert_int_equal(vw_mapping_init(&m, &stack, &i2w, &w2i), 0);
    assert_true(m.affine);
    /* forward: x -> 2x+1 then (inverted translation) y - 3 in y; inverse-mapped, output
     * world (1, 1, 1) = index (2, 2, 2) comes from world ((1 - 1)/2, 1 + 3, 1) */
    double y[3] = {2, 2, 2}, x[3];
    vw_mapping_eval(&m, y, x);
    assert_near(x[0], 0.0, 1e-12);
    assert_near(x[1], 8.0, 1e-12);
    assert_near(x[2], 2.0, 1e-12);
    vw_mapping_free(&m);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* near_sharp: a ball holding a point feature's target is sharp (the kink), one far from
 * every feature with a smoothing length larger than it is not. */
static void test_near_sharp(void **state) {
    (void)state;
    vw_scene scene;
    vw_stack stack;
    tu_build(
        "{\"voxwarp\":1,\"warps\":[{\"type\":\"features\",\"weight\":{\"a\":0.5},\"features\":["
        "{\"kind\":\"point\",\"source\":{\"origin\":[0,0,0]},\"target\":{\"origin\":[1,0,0]}},"
        "{\"kind\":\"point\",\"source\":{\"origin\":[5,0,0]},\"target\":{\"origin\":[5,0,0]}}"
        "]}]}",
        0.1, &scene, &stack);
    vw_affine i2w = scaled(0.1), w2i = scaled(10.0);
    vw_mapping m;
    assert_int_equal(vw_mapping_init(&m, &stack, &i2w, &w2i), 0);
    assert_false(m.affine);
    double at_target[3] = {10.5, 0, 0}, far[3] = {25, 40, 0};
    assert_true(vw_mapping_near_sharp(&m, at_target, 2.0));
    assert_false(vw_mapping_near_sharp(&m, far, 2.0));
    /* 30 voxels from the target: a small ball there is smooth, one that reaches it is not */
    double side[3] = {10, 30, 0};
    assert_false(vw_mapping_near_sharp(&m, side, 1.0));
    assert_true(vw_mapping_near_sharp(&m, side, 40.0));
    vw_mapping_free(&m);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

/* A forward warp: eval_ex counts solves, a good hint takes fewer Newton steps than none
 * (the counts are the stack's), and a point without a preimage is NaN and unresolved. */
static void test_forward_eval(void **state) {
    (void)state;
    vw_scene scene;
    vw_stack stack;
    tu_build("{\"voxwarp\":1,\"warps\":[{\"type\":\"taper\",\"origin\":[0,0,0],\"axis\":[1,0,0],"
             "\"rate\":0.5}]}",
             0.1, &scene, &stack);
    vw_affine i2w = scaled(0.1), w2i = scaled(10.0);
    vw_mapping m;
    assert_int_equal(vw_mapping_init(&m, &stack, &i2w, &w2i), 0);
    assert_true(m.solves);
    vw_stack_eval e;
    vw_stack_eval_init(&e);
    double y[3] = {10, 6, 3}, x[3], hint[3];
    assert_int_equal(vw_mapping_eval_ex(&m, y, NULL, x, &e), 0);
    /* F: h = x0 kept, across scaled by 1 + 0.5 h = 1.5 (world h = 1) */
    assert_near(x[0], 10, 1e-6);
    assert_near(x[1], 4, 1e-6);
    assert_near(x[2], 2, 1e-6);
    memcpy(hint, x, sizeof hint);
    assert_int_equal(vw_mapping_eval_ex(&m, y, hint, x, &e), 0);
    assert_int_equal(e.solves, 2);
    double none[3] = {-30, 1, 1}; /* world h = −3: 1 + 0.5 h < 0 */
    assert_int_equal(vw_mapping_eval_ex(&m, none, NULL, x, &e), -1);
    assert_true(isnan(x[0]));
    assert_int_equal(e.unresolved, 1);
    vw_mapping_free(&m);
    vw_stack_free(&stack);
    vw_scene_free(&scene);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_affine_composite),
        cmocka_unit_test(test_near_sharp),
        cmocka_unit_test(test_forward_eval),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
