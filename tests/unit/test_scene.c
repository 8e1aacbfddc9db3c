/* Scene files: each error names the JSON path and what is wrong; unknown keys are errors. */
#include "test_util.h"

#include <string.h>

static void expect_error(const char *json, const char *fragment) {
    vw_scene scene;
    vw_error err = {0};
    int rc = vw_scene_parse(json, "s.json", 0.0, &scene, &err);
    if (rc == 0) {
        vw_scene_free(&scene);
        fail_msg("accepted a bad scene, expected an error containing \"%s\"", fragment);
    }
    assert_int_equal(rc, 2);
    if (!strstr(err.message, fragment))
        fail_msg("message \"%s\" lacks \"%s\"", err.message, fragment);
    assert_non_null(strstr(err.message, "s.json: "));
    assert_null(strchr(err.message, '\n'));
}

#define AFFINE(M) "{\"voxwarp\":1,\"warps\":[{\"type\":\"affine\",\"matrix\":" M "}]}"
#define FEATURES(F) "{\"voxwarp\":1,\"warps\":[{\"type\":\"features\",\"features\":[" F "]}]}"
#define SEG(A, B) "{\"from\":" A ",\"to\":" B "}"

static void test_bad_json(void **state) {
    (void)state;
    expect_error("{\"voxwarp\": 1, \"warps\": [", "invalid JSON");
    expect_error("[]", "expected an object");
    expect_error("{\"warps\": []}", "voxwarp: missing");
    expect_error("{\"voxwarp\": 2, \"warps\": []}", "unsupported scene version");
    expect_error("{\"voxwarp\": 1, \"warps\": [], \"extra\": 1}", "extra: unknown key");
    expect_error("{\"voxwarp\": 1, \"warps\": [{\"type\": \"nope\"}]}", "warps[0].type: unknown warp type");
    expect_error("{\"voxwarp\": 1, \"warps\": {}}", "warps: expected an array");
    expect_error("{\"voxwarp\": 1, \"voxwarp\": 1, \"warps\": []}", "invalid JSON");
}

static void test_affine_errors(void **state) {
    (void)state;
    expect_error(AFFINE("[[1,0,0,0],[0,1,0,0],[0,0,1]]"), "warps[0].matrix[2]: expected a row of 4 numbers");
    expect_error(AFFINE("[[1,0,0,0],[0,1,0,\"x\"],[0,0,1,0]]"), "warps[0].matrix[1][3]: expected a number");
    expect_error(AFFINE("[[1,0,0,0],[0,1,0,0],[0,0,0,0]]"), "warps[0].matrix: singular matrix");
    expect_error(AFFINE("[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]"), "warps[0].matrix[3][2]: the 4th row");
    expect_error("{\"voxwarp\":1,\"warps\":[{\"type\":\"affine\",\"matrix\":[[1,0,0,0],[0,1,0,0],[0,0,1,0]],\"scale\":2}]}",
                 "warps[0].scale: unknown key");
    /* non-finite numbers: JSON has none, but a huge exponent overflows to infinity */
    expect_error(AFFINE("[[1e999,0,0,0],[0,1,0,0],[0,0,1,0]]"), "");
}

static void test_feature_errors(void **state) {
    (void)state;
    expect_error(FEATURES("{\"kind\":\"segment\",\"source\":" SEG("[0,0,0]", "[0,0,0]") ",\"target\":" SEG("[0,0,0]", "[1,0,0]") "}"),
                 "warps[0].features[0].source.to: zero-length segment");
    expect_error(FEATURES("{\"kind\":\"rectangle\",\"source\":{\"origin\":[0,0,0],\"u\":[1,0,0],\"v\":[2,0,0]},"
                          "\"target\":{\"origin\":[0,0,0],\"u\":[1,0,0],\"v\":[0,1,0]}}"),
                 "warps[0].features[0].source.v: degenerate rectangle");
    expect_error(FEATURES("{\"kind\":\"box\",\"source\":{\"origin\":[0,0,0],\"u\":[1,0,0],\"v\":[0,1,0],\"w\":[0,0,1]},"
                          "\"target\":{\"origin\":[0,0,0],\"u\":[1,0,0],\"v\":[0,1,0],\"w\":[1,1,0]}}"),
                 "warps[0].features[0].target.w: degenerate box");
    expect_error(FEATURES("{\"kind\":\"point\",\"source\":{\"origin\":[0,0,0]},\"target\":{\"origin\":[0,0]}}"),
                 "warps[0].features[0].target.origin: expected an array of 3 numbers");
    expect_error(FEATURES("{\"kind\":\"point\",\"source\":{\"origin\":[0,0,0]},\"target\":{\"origin\":[0,0,0]},"
                          "\"weight\":{\"a\":0}}"),
                 "warps[0].features[0].weight.a: must be > 0");
    expect_error(FEATURES("{\"kind\":\"point\",\"source\":{\"origin\":[0,0,0]},\"target\":{\"origin\":[0,0,0]},"
                          "\"weight\":{\"a\":-1}}"),
                 "weight.a: must be > 0");
    expect_error(FEATURES("{\"kind\":\"point\",\"source\":{\"origin\":[0,0,0]},\"target\":{\"kind\":\"segment\",\"origin\":[0,0,0]}}"),
                 "warps[0].features[0].target.kind: source and target must be of the feature's kind");
    expect_error(FEATURES("{\"kind\":\"blob\",\"source\":{},\"target\":{}}"), "warps[0].features[0].kind: expected one of");
    expect_error(FEATURES("{\"kind\":\"point\",\"source\":{\"origin\":[0,0,0]}}"), "warps[0].features[0].target: missing");
    expect_error(FEATURES("{\"kind\":\"point\",\"source\":{\"origin\":[0,0,0],\"u\":[1,0,0]},\"target\":{\"origin\":[0,0,0]}}"),
                 "warps[0].features[0].source.u: unknown key");
    expect_error("{\"voxwarp\":1,\"warps\":[{\"type\":\"features\",\"axes\":\"sideways\",\"features\":[]}]}",
                 "warps[0].axes: expected one of perpendicular | global");
}

static void test_keyframes(void **state) {
    (void)state;
    const char *json = "{\"voxwarp\":1,\"warps\":[{\"type\":\"affine\",\"matrix\":[[1,0,0,"
                       "{\"keys\":[[1,0],[11,10]]}],[0,1,0,0],[0,0,1,0]]}]}";
    double frames[] = {0, 1, 6, 11, 20}, expect[] = {0, 0, 5, 10, 10};
    for (int i = 0; i < 5; ++i) {
        vw_scene scene;
        vw_error err = {0};
        assert_int_equal(vw_scene_parse(json, "k.json", frames[i], &scene, &err), 0);
        vw_construct_ctx ctx = {.struct_size = sizeof ctx, .voxel_size = 1.0, .time = frames[i]};
        vw_stack stack;
        assert_int_equal(vw_stack_build(&scene, &ctx, &stack, &err), 0);
        double y[3] = {0, 0, 0}, x[3];
        vw_stack_evaluate(&stack, y, x);
        assert_near(x[0], -expect[i], 1e-12); /* inverse of a translation by +t */
        vw_stack_free(&stack);
        vw_scene_free(&scene);
    }
    expect_error("{\"voxwarp\":1,\"warps\":[{\"type\":\"affine\",\"matrix\":[[1,0,0,{\"keys\":[[2,0],[1,1]]}],[0,1,0,0],[0,0,1,0]]}]}",
                 "warps[0].matrix[0][3].keys[1][0]: key frames must increase");
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bad_json),
        cmocka_unit_test(test_affine_errors),
        cmocka_unit_test(test_feature_errors),
        cmocka_unit_test(test_keyframes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
