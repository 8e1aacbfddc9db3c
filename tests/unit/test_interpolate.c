/* The warp classes' interpolate (framework.h): ends exact, the affine path by the §3.3
 * composition method, a morph's two sides meeting at every t, refusals that name what is
 * wrong; and the morph's refusal of a class without interpolate. */
#include "test_util.h"

#include "sequence/morph.h"
#include "warps/warps.h"

#include <string.h>

static const char *const turn_scene =
    "{\"voxwarp\": 1, \"warps\": [{\"type\": \"affine\", \"matrix\": "
    "[[0, -1.5, 0, 1.0], [1.5, 0, 0, 0.5], [0, 0, 1.5, 0]]}]}";

/* The inverse map (output -> input) of a one-warp scene of params p of class c. */
static vw_affine inverse_of(const vw_warp_class *c, void *p) {
    vw_scene_warp w = {.cls = c, .params = p};
    vw_scene s = {&w, 1};
    vw_construct_ctx ctx = {.struct_size = sizeof ctx, .voxel_size = 0.1};
    vw_stack st;
    vw_error err = {0};
    if (vw_stack_build(&s, &ctx, &st, &err)) fail_msg("stack: %s", err.message);
    vw_affine a;
    assert_true(vw_stack_as_affine(&st, &a));
    vw_stack_free(&st);
    return a;
}

static void expect_affine(const vw_affine *a, const double m[3][4], double tol) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            assert_near(a->m[r][c], m[r][c], tol);
}

static void test_affine_path(void **state) {
    (void)state;
    vw_scene scene;
    vw_error err = {0};
    assert_int_equal(vw_scene_parse(turn_scene, "t.json", 0.0, &scene, &err), 0);
    const vw_warp_class *c = scene.warps[0].cls;
    void *P = scene.warps[0].params, *h = NULL;
    assert_true(c->version >= 2 && c->interpolate);
    /* half-way: turned by 45 degrees, grown 1.25x, moved half as far (its forward map) */
    assert_int_equal(c->interpolate(NULL, P, 0.5, &h, &err), 0);
    vw_affine fwd, inv = inverse_of(c, h);
    assert_int_equal(vw_affine_invert(&inv, &fwd), 0);
    double k = 1.25 * sqrt(0.5);
    const double half[3][4] = {{k, -k, 0, 0.5}, {k, k, 0, 0.25}, {0, 0, 1.25, 0}};
    expect_affine(&fwd, half, 1e-12);
    c->destroy_params(h);
    /* the ends are exact: the identity and P */
    assert_int_equal(c->interpolate(NULL, P, 0.0, &h, &err), 0);
    assert_true(c->is_identity(h));
    c->destroy_params(h);
    assert_int_equal(c->interpolate(NULL, P, 1.0, &h, &err), 0);
    vw_affine p_inv = inverse_of(c, P), h_inv = inverse_of(c, h);
    assert_memory_equal(&p_inv, &h_inv, sizeof p_inv);
    c->destroy_params(h);
    /* B's side meets A's: B's inverse map is P's forward map after A's inverse map */
    vw_affine p_fwd;
    assert_int_equal(vw_affine_invert(&p_inv, &p_fwd), 0);
    for (int i = 0; i <= 4; ++i) {
        double t = i / 4.0;
        void *a = NULL, *b = NULL;
        assert_int_equal(c->interpolate(NULL, P, t, &a, &err), 0);
        assert_int_equal(c->interpolate(P, NULL, t, &b, &err), 0);
        vw_affine ai = inverse_of(c, a), bi = inverse_of(c, b),
                  want = vw_affine_compose(&p_fwd, &ai);
        expect_affine(&bi, (const double(*)[4])want.m, 1e-12);
        c->destroy_params(a), c->destroy_params(b);
    }
    vw_scene_free(&scene);
    /* a mirror has no path of turns and stretches: refused, saying so */
    const char *mirror = "{\"voxwarp\": 1, \"warps\": [{\"type\": \"affine\", \"matrix\": "
                         "[[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]}]}";
    assert_int_equal(vw_scene_parse(mirror, "m.json", 0.0, &scene, &err), 0);
    assert_int_equal(c->interpolate(NULL, scene.warps[0].params, 0.5, &h, &err), 2);
    assert_non_null(strstr(err.message, "mirrors"));
    assert_null(h);
    vw_scene_free(&scene);
}

static void test_features_path(void **state) {
    (void)state;
    const char *json =
        "{\"voxwarp\": 1, \"warps\": [{\"type\": \"features\", \"features\": ["
        "{\"kind\": \"point\", \"source\": {\"origin\": [0, 0, 0]}, \"target\": {\"origin\": [4, "
        "0, 0]}},"
        "{\"kind\": \"segment\", \"source\": {\"from\": [0, 0, 0], \"to\": [1, 0, 0]},"
        " \"target\": {\"from\": [0, 0, 0], \"to\": [0, 3, 0]}}]}]}";
    vw_scene scene;
    vw_error err = {0};
    assert_int_equal(vw_scene_parse(json, "f.json", 0.0, &scene, &err), 0);
    const vw_warp_class *c = scene.warps[0].cls;
    const vw_features_params *P = scene.warps[0].params;
    void *a = NULL, *b = NULL, *both = NULL;
    assert_int_equal(c->interpolate(NULL, P, 0.5, &a, &err), 0);
    assert_int_equal(c->interpolate(P, NULL, 0.5, &b, &err), 0);
    const vw_features_params *fa = a, *fb = b;
    /* A's side: sources in A, targets half-way; B's: sources in B, the same targets */
    assert_memory_equal(&fa->features[0].source, &P->features[0].source, sizeof(vw_feature_geom));
    assert_memory_equal(&fb->features[0].source, &P->features[0].target, sizeof(vw_feature_geom));
    assert_memory_equal(&fa->features[1].target, &fb->features[1].target, sizeof(vw_feature_geom));
    assert_near(fa->features[0].target.origin[0], 2.0, 1e-15);
    assert_near(sqrt(fa->features[1].target.u[0] * fa->features[1].target.u[0] +
                     fa->features[1].target.u[1] * fa->features[1].target.u[1]),
                2.0, 1e-12); /* the segment's length goes linearly: 1 -> 3 */
    /* between two warps: sources and targets both move */
    assert_int_equal(c->interpolate(a, b, 0.5, &both, &err), 0);
    const vw_features_params *fm = both;
    assert_near(fm->features[0].source.origin[0], 2.0, 1e-15);
    assert_near(fm->features[0].target.origin[0], 2.0, 1e-15);
    c->destroy_params(both);
    /* ends that do not match */
    vw_features_params one = *P;
    one.count = 1;
    assert_int_equal(c->interpolate(&one, P, 0.5, &both, &err), 2);
    assert_non_null(strstr(err.message, "1 features at one end, 2 at the other"));
    c->destroy_params(a), c->destroy_params(b);
    vw_scene_free(&scene);
}

/* Classes with no reverse of their own kind (Barr's, the FFD): a NULL start is the
 * identity, a NULL end is refused (the morph then undoes them with "invert"). */
static void test_ends_without_reverse(void **state) {
    (void)state;
    const char *const scenes[] = {
        "{\"voxwarp\": 1, \"warps\": [{\"type\": \"taper\", \"origin\": [0, 0, 0], "
        "\"axis\": [0, 0, 1], \"rate\": 0.5}]}",
        "{\"voxwarp\": 1, \"warps\": [{\"type\": \"ffd\", \"basis\": \"bernstein\", "
        "\"lattice\": {\"origin\": [0, 0, 0], \"u\": [1, 0, 0], \"v\": [0, 1, 0], "
        "\"w\": [0, 0, 1], \"count\": [2, 2, 2]}, \"points\": [[0, 0, 0], [0, 0, 1], "
        "[0, 1, 0], [0, 1, 1], [1.5, 0, 0], [1.5, 0, 1], [1.5, 1, 0], [1.5, 1, 1]]}]}"};
    for (int i = 0; i < 2; ++i) {
        vw_scene scene;
        vw_error err = {0};
        if (vw_scene_parse(scenes[i], "r.json", 0.0, &scene, &err)) fail_msg("%s", err.message);
        const vw_warp_class *c = scene.warps[0].cls;
        void *P = scene.warps[0].params, *h = NULL;
        assert_int_equal(c->interpolate(NULL, P, 0.0, &h, &err), 0);
        assert_true(c->is_identity(h)); /* the start is the identity */
        c->destroy_params(h);
        assert_int_equal(c->interpolate(NULL, P, 0.5, &h, &err), 0);
        assert_false(c->is_identity(h));
        c->destroy_params(h);
        h = NULL;
        assert_int_equal(c->interpolate(P, NULL, 0.5, &h, &err), 2);
        assert_null(h);
        assert_non_null(strstr(err.message, "invert"));
        /* a morph of it: B's side is the warp inverted, then A's side */
        vw_morph_side a, b;
        assert_int_equal(vw_morph_sides(&scene, VW_TIME_ANIMATE_TARGETS, 0.5, &a, &b, &err), 0);
        assert_int_equal(b.scene.count, 2);
        assert_true(b.scene.warps[0].invert);
        assert_false(b.scene.warps[1].invert);
        vw_morph_side_free(&a), vw_morph_side_free(&b);
        /* at t = 1, B's side moves nothing: the last frame is B itself */
        assert_int_equal(vw_morph_sides(&scene, VW_TIME_ANIMATE_TARGETS, 1.0, &a, &b, &err), 0);
        assert_true(vw_scene_is_identity(&b.scene));
        vw_morph_side_free(&a), vw_morph_side_free(&b);
        vw_scene_free(&scene);
    }
}

static int no_construct(const void *p, const vw_construct_ctx *c, vw_fieldset *f, vw_error *e) {
    (void)p, (void)c, (void)f;
    return vw_fail(e, 1, "never built");
}

static void test_morph_needs_interpolate(void **state) {
    (void)state;
    /* a version-1 class, and a version-2 class without the method */
    vw_warp_class old = {.name = "oldwarp", .version = 1, .construct = no_construct};
    vw_warp_class none = {.name = "rigid", .version = 2, .construct = no_construct};
    vw_scene_warp w[2] = {{.cls = &vw_warp_affine}, {.cls = &old}};
    vw_scene s = {w, 2};
    vw_error err = {0};
    assert_int_equal(vw_morph_scene_check(&s, VW_TIME_ANIMATE_TARGETS, &err), 2);
    assert_non_null(strstr(err.message, "warps[1] (oldwarp)"));
    assert_non_null(strstr(err.message, "cannot be interpolated"));
    w[1].cls = &none;
    assert_int_equal(vw_morph_scene_check(&s, VW_TIME_ANIMATE_TARGETS, &err), 2);
    assert_non_null(strstr(err.message, "warps[1] (rigid)"));
    w[1].cls = &vw_warp_affine;
    assert_int_equal(vw_morph_scene_check(&s, VW_TIME_ANIMATE_TARGETS, &err), 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_affine_path),
        cmocka_unit_test(test_features_path),
        cmocka_unit_test(test_ends_without_reverse),
        cmocka_unit_test(test_morph_needs_interpolate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
