/* The warps that take A and B to frame t (morph.h, docs/morph.md "One frame" and "Time
 * controls"). */
#include "sequence/morph.h"

#include "warps/warps.h"

#include <stdlib.h>
#include <string.h>

int vw_time_control_parse(const char *name) {
    static const char *const names[] = {"animate-targets", "interpolate-d", "strength",
                                        "per-feature"};
    for (int i = 0; i < 4; ++i)
        if (strcmp(name, names[i]) == 0) return i;
    return -1;
}

const char *vw_time_control_name(vw_time_control tc) {
    switch (tc) {
    case VW_TIME_ANIMATE_TARGETS:
        return "animate-targets";
    case VW_TIME_INTERPOLATE_D:
        return "interpolate-d";
    case VW_TIME_STRENGTH:
        return "strength";
    case VW_TIME_PER_FEATURE:
        return "per-feature";
    }
    return "?";
}

/* ---- the features-only time controls ----------------------------------------------- */

static int vw__side_construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                              vw_error *err) {
    const vw_morph_feature_side *s = params;
    int rc = vw_features_construct(&s->params, ctx, out, err);
    if (rc == 0) out->method = s->method;
    return rc;
}

static int vw__side_is_identity(const void *params) {
    const vw_morph_feature_side *s = params;
    for (int i = 0; i < s->params.count; ++i) {
        const vw_feature *f = &s->params.features[i];
        if (f->strength != 0.0 && memcmp(&f->source, &f->target, sizeof f->source) != 0) return 0;
    }
    return 1;
}

static const vw_warp_class vw__feature_side_class = {
    .name = "morph-features",
    .version = 1,
    .parse = NULL, /* built here, never read from a scene file */
    .construct = vw__side_construct,
    .destroy_fields = vw_features_destroy_fields,
    .destroy_params = NULL, /* the side owns it */
    .is_identity = vw__side_is_identity,
};

static const char *const vw__kind_names[] = {"point", "segment", "rectangle", "box"};

static int vw__feature_sides(const vw_features_params *scene, vw_time_control tc, double t,
                             vw_morph_feature_side *a, vw_morph_feature_side *b, vw_error *err) {
    int n = scene->count;
    a->params.features = calloc(n ? (size_t)n : 1, sizeof(vw_feature));
    b->params.features = calloc(n ? (size_t)n : 1, sizeof(vw_feature));
    if (!a->params.features || !b->params.features) return vw_fail(err, 1, "out of memory");
    a->params.axes = b->params.axes = scene->axes;
    a->params.count = b->params.count = n;
    a->method = b->method = tc == VW_TIME_STRENGTH ? VW_SCALE_COMPOSITION : VW_SCALE_DISPLACEMENT;
    for (int i = 0; i < n; ++i) {
        const vw_feature *f = &scene->features[i];
        vw_feature *fa = &a->params.features[i], *fb = &b->params.features[i];
        *fa = *f;
        *fb = *f;
        if (tc == VW_TIME_INTERPOLATE_D || tc == VW_TIME_STRENGTH) {
            /* A by the full warp towards B's features, B by the reverse one */
            fb->source = f->target;
            fb->target = f->source;
            fa->strength = f->strength * t;
            fb->strength = f->strength * (1.0 - t);
            continue;
        }
        /* per-feature: strength read as the delay before the feature starts; 1 (the
         * default) is 0 */
        double d = f->strength == 1.0 ? 0.0 : f->strength;
        if (!(d >= 0.0 && d < 1.0))
            return vw_fail(err, 2,
                           "feature %d: --time-control per-feature reads \"strength\" as the "
                           "delay before the feature moves, in [0, 1) (or 1 for none); got %g",
                           i, f->strength);
        double tau = t <= d ? 0.0 : (t >= 1.0 ? 1.0 : (t - d) / (1.0 - d));
        fa->strength = fb->strength = 1.0;
        vw_feature_geom mid;
        if (vw_feature_lerp_geom(f->kind, &f->source, &f->target, tau, &mid))
            return vw_fail(err, 2,
                           "feature %d (%s): source and target have opposite handedness (one is "
                           "the mirror image of the other), so no rotation turns one into the "
                           "other; flip one of its axes",
                           i, vw__kind_names[f->kind]);
        fa->target = mid;
        fb->source = f->target;
        fb->target = mid;
    }
    return 0;
}

/* ---- sides ------------------------------------------------------------------------- */

void vw_morph_side_free(vw_morph_side *s) {
    for (int i = 0; i < s->scene.count; ++i) {
        const vw_warp_class *c = s->scene.warps[i].cls;
        if (c && c->destroy_params) c->destroy_params(s->scene.warps[i].params);
    }
    free(s->scene.warps);
    if (s->features) free(s->features->params.features);
    free(s->features);
    memset(s, 0, sizeof *s);
}

int vw_morph_scene_check(const vw_scene *scene, vw_time_control tc, vw_error *err) {
    if (scene->count == 0)
        return vw_fail(err, 2, "warps: a morph needs at least one warp, the scene has none");
    if (tc != VW_TIME_ANIMATE_TARGETS) {
        if (scene->count != 1 || scene->warps[0].cls != &vw_warp_features)
            return vw_fail(err, 2,
                           "warps: --time-control %s needs exactly one features warp (the scene "
                           "has %d warps, the first a %s warp); animate-targets morphs any warp",
                           vw_time_control_name(tc), scene->count, scene->warps[0].cls->name);
        return 0;
    }
    for (int k = 0; k < scene->count; ++k) {
        const vw_warp_class *c = scene->warps[k].cls;
        if (scene->warps[k].invert)
            return vw_fail(err, 2,
                           "warps[%d] (%s): a morph does not take \"invert\" (its two sides "
                           "interpolate the warp itself); swap A and B instead",
                           k, c->name);
        if (scene->warps[k].space != VW_SPACE_WORLD)
            return vw_fail(err, 2,
                           "warps[%d] (%s): a morph takes world coordinates (\"space\": "
                           "\"bbox\" would mean A's box on one side and B's on the other)",
                           k, c->name);
        if (!vw_warp_class_method(c, interpolate, 2))
            return vw_fail(err, 2,
                           "warps[%d] (%s): a morph interpolates every warp between A and B, and "
                           "a %s warp cannot be interpolated",
                           k, c->name, c->name);
    }
    return 0;
}

static int vw__alloc(vw_morph_side *s, int n, vw_error *err) {
    s->scene.warps = calloc((size_t)(n ? n : 1), sizeof *s->scene.warps);
    return s->scene.warps ? 0 : vw_fail(err, 1, "out of memory");
}

/* Appends class c's interpolate(pa, pb, t) to side s (inverted if `invert`); the error
 * names warps[k]. */
static int vw__push(vw_morph_side *s, const vw_scene_warp *w, int k, const void *pa,
                    const void *pb, double t, int invert, vw_error *err) {
    void *params = NULL;
    vw_error e = {0};
    if (vw_warp_class_method(w->cls, interpolate, 2)(pa, pb, t, &params, &e))
        return vw_fail(err, e.code ? e.code : 2, "warps[%d] (%s): %s", k, w->cls->name, e.message);
    s->scene.warps[s->scene.count++] =
        (vw_scene_warp){.cls = w->cls, .params = params, .invert = invert};
    return 0;
}

/* Appends the reverse of warp k, P⁻¹: the class's own (interpolate(P, NULL, 0), e.g.
 * swapped features) or, for a class without one (an FFD), P itself with "invert". */
static int vw__push_reverse(vw_morph_side *s, const vw_scene_warp *w, int k, vw_error *err) {
    vw_error ignored = {0};
    if (vw__push(s, w, k, w->params, NULL, 0.0, 0, &ignored) == 0) return 0;
    return vw__push(s, w, k, NULL, w->params, 1.0, 1, err);
}

int vw_morph_sides(const vw_scene *scene, vw_time_control tc, double t, vw_morph_side *a,
                   vw_morph_side *b, vw_error *err) {
    memset(a, 0, sizeof *a);
    memset(b, 0, sizeof *b);
    int rc = vw_morph_scene_check(scene, tc, err);
    if (rc) return rc;
    int n = scene->count;
    if (tc != VW_TIME_ANIMATE_TARGETS) {
        a->features = calloc(1, sizeof *a->features);
        b->features = calloc(1, sizeof *b->features);
        if (!a->features || !b->features || vw__alloc(a, 1, err) || vw__alloc(b, 1, err))
            rc = err->code ? err->code : vw_fail(err, 1, "out of memory");
        if (!rc)
            rc = vw__feature_sides(scene->warps[0].params, tc, t, a->features, b->features, err);
        if (!rc) {
            a->scene.warps[0] =
                (vw_scene_warp){.cls = &vw__feature_side_class, .params = a->features};
            b->scene.warps[0] =
                (vw_scene_warp){.cls = &vw__feature_side_class, .params = b->features};
            a->scene.count = b->scene.count = 1;
        }
    } else {
        /* A: every warp from the identity to itself; B: a single warp from its reverse to
         * the identity where the class has one (it makes both meet), else (and for a
         * stack) undone warp by warp (reverses P_n .. P_1) and taken as far as A's side */
        rc = vw__alloc(a, n, err) || vw__alloc(b, 2 * n, err);
        for (int k = 0; k < n && !rc; ++k)
            rc = vw__push(a, &scene->warps[k], k, NULL, scene->warps[k].params, t, 0, err);
        vw_error ignored = {0};
        int single = !rc && n == 1 &&
                     vw__push(b, &scene->warps[0], 0, scene->warps[0].params, NULL, t, 0,
                              &ignored) == 0;
        /* at t = 1 the undone-and-redone stack is B itself: no warps (exactly B) */
        if (!single && t >= 1.0) single = 1;
        for (int k = n - 1; k >= 0 && !single && !rc; --k)
            rc = vw__push_reverse(b, &scene->warps[k], k, err);
        for (int k = 0; k < n && !single && !rc; ++k)
            rc = vw__push(b, &scene->warps[k], k, NULL, scene->warps[k].params, t, 0, err);
    }
    if (rc) {
        vw_morph_side_free(a);
        vw_morph_side_free(b);
    }
    return rc;
}
