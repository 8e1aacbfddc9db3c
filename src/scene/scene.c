#include "scene/scene.h"

#include "warps/json_read.h"
#include "warps/warps.h"

#include <math.h>

#include <stdlib.h>
#include <string.h>

/* The keys every warp takes: "invert" and "space". */
static int vw__parse_common(const json_t *w, const char *path, vw_scene_warp *out, vw_error *err) {
    static const char *const spaces[] = {"world", "bbox", NULL};
    char sub[96];
    const json_t *inv = json_object_get(w, "invert");
    if (inv && !json_is_boolean(inv))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "invert"),
                            "expected true or false");
    out->invert = inv && json_is_true(inv);
    int space;
    if (vw_json_choice_key(w, "space", path, spaces, 0, &space, err)) return 2;
    out->space = (vw_warp_space)space;
    return 0;
}

static int vw__parse_root(const json_t *root, vw_scene *scene, vw_error *err) {
    static const char *const keys[] = {"voxwarp", "warps", "comment", NULL};
    if (vw_json_expect_object(root, "", err) || vw_json_check_keys(root, "", keys, err)) return 2;
    const json_t *version = json_object_get(root, "voxwarp");
    if (!version) return vw_json_fail(err, "voxwarp", "missing (the scene format version, 1)");
    if (!json_is_integer(version) || json_integer_value(version) != 1)
        return vw_json_fail(err, "voxwarp", "unsupported scene version (this voxwarp reads 1)");
    const json_t *warps;
    if (vw_json_array_key(root, "warps", "", VW_SCENE_MAX_WARPS, &warps, err)) return 2;
    size_t n = json_array_size(warps);
    scene->warps = calloc(n ? n : 1, sizeof *scene->warps);
    if (!scene->warps) return vw_fail(err, 1, "out of memory reading the scene");
    for (size_t i = 0; i < n; ++i) {
        char path[64];
        const json_t *w = json_array_get(warps, i);
        vw_json_path_index(path, sizeof path, "warps", i);
        if (vw_json_expect_object(w, path, err)) return 2;
        const json_t *type = json_object_get(w, "type");
        char tpath[80];
        vw_json_path_key(tpath, sizeof tpath, path, "type");
        if (!json_is_string(type))
            return vw_json_fail(err, tpath, "missing or not a string (one of: %s)",
                                vw_warp_class_names());
        const vw_warp_class *cls = vw_warp_class_find(json_string_value(type));
        if (!cls)
            return vw_json_fail(err, tpath, "unknown warp type \"%s\" (one of: %s)",
                                json_string_value(type), vw_warp_class_names());
        if (vw__parse_common(w, path, &scene->warps[i], err)) return 2;
        /* the class sees its own keys only */
        json_t *own = json_copy((json_t *)w);
        if (!own) return vw_fail(err, 1, "out of memory reading the scene");
        json_object_del(own, "invert");
        json_object_del(own, "space");
        int rc = cls->parse(own, path, &scene->warps[i].params, err);
        json_decref(own);
        if (rc) return 2;
        scene->warps[i].cls = cls;
        scene->count = (int)i + 1;
    }
    return 0;
}

int vw_scene_parse(const char *text, const char *name, double frame, vw_scene *scene,
                   vw_error *err) {
    memset(scene, 0, sizeof *scene);
    vw_json_ctx ctx = {name, frame};
    const vw_json_ctx *saved = vw_json_current();
    vw_json_set_current(&ctx);
    json_error_t jerr;
    json_t *root = json_loads(text, JSON_REJECT_DUPLICATES, &jerr);
    int rc;
    if (!root)
        rc = vw_fail(err, 2, "%s: line %d, column %d: invalid JSON: %s", name, jerr.line,
                     jerr.column, jerr.text);
    else
        rc = vw__parse_root(root, scene, err);
    json_decref(root);
    vw_json_set_current(saved);
    if (rc) vw_scene_free(scene);
    return rc;
}

int vw_scene_read(const char *path, double frame, vw_scene *scene, vw_error *err) {
    memset(scene, 0, sizeof *scene);
    FILE *f = fopen(path, "rb");
    if (!f) return vw_fail(err, 2, "%s: cannot open scene file", path);
    enum { MAX_SCENE_BYTES = 64 << 20 };
    char *text = malloc(MAX_SCENE_BYTES + 1);
    size_t n = text ? fread(text, 1, MAX_SCENE_BYTES + 1, f) : 0;
    int bad = ferror(f);
    fclose(f);
    if (!text) return vw_fail(err, 1, "%s: out of memory", path);
    if (bad || n > MAX_SCENE_BYTES) {
        free(text);
        return vw_fail(err, 2, "%s: %s", path,
                       bad ? "cannot read scene file" : "scene file larger than 64 MiB");
    }
    text[n] = '\0';
    if (strlen(text) != n) {
        free(text);
        return vw_fail(err, 2, "%s: not a JSON scene (contains NUL bytes)", path);
    }
    int rc = vw_scene_parse(text, path, frame, scene, err);
    free(text);
    return rc;
}

void vw_scene_free(vw_scene *scene) {
    for (int i = 0; i < scene->count; ++i)
        if (scene->warps[i].cls && scene->warps[i].cls->destroy_params)
            scene->warps[i].cls->destroy_params(scene->warps[i].params);
    free(scene->warps);
    memset(scene, 0, sizeof *scene);
}

int vw_scene_is_identity(const vw_scene *scene) {
    for (int i = 0; i < scene->count; ++i) {
        const vw_warp_class *c = scene->warps[i].cls;
        if (!c->is_identity || !c->is_identity(scene->warps[i].params)) return 0;
    }
    return 1;
}

/* S(u) = c + L (u − ½): bbox units to world (contract, "Scene coordinates relative to the
 * volume"), with c the box's centre and L its largest side. */
static int vw__bbox_space(const vw_scene_box *box, const char *path, vw_stack_level *l,
                          vw_error *err) {
    if (!box)
        return vw_fail(err, 2, "%s: \"space\": \"bbox\" needs a volume (none is known here)", path);
    double L = 0.0, c[3];
    for (int q = 0; q < 3; ++q) {
        L = fmax(L, box->hi[q] - box->lo[q]);
        c[q] = 0.5 * (box->lo[q] + box->hi[q]);
    }
    if (!(L > 0.0 && isfinite(L)))
        return vw_fail(err, 2, "%s: \"space\": \"bbox\" on an empty volume", path);
    l->local = 1;
    l->local_scale = L;
    l->to_world = l->to_local = vw_affine_identity();
    for (int q = 0; q < 3; ++q) {
        l->to_world.m[q][q] = L, l->to_world.m[q][3] = c[q] - 0.5 * L;
        l->to_local.m[q][q] = 1.0 / L, l->to_local.m[q][3] = 0.5 - c[q] / L;
    }
    return 0;
}

int vw_stack_build_for(const vw_scene *scene, const vw_construct_ctx *ctx, const vw_scene_box *box,
                       vw_stack *stack, vw_error *err) {
    memset(stack, 0, sizeof *stack);
    int n = scene->count;
    stack->levels = calloc(n ? n : 1, sizeof *stack->levels);
    if (!stack->levels) return vw_fail(err, 1, "out of memory building the warp fields");
    vw_stack_set_resolution(stack, ctx->voxel_size > 0.0 ? ctx->voxel_size : 1.0);
    for (int i = 0; i < n; ++i) {
        const vw_scene_warp *w = &scene->warps[i];
        vw_stack_level *l = &stack->levels[i];
        char path[64];
        vw_json_path_index(path, sizeof path, "warps", i);
        vw_construct_ctx local = {0};
        memcpy(&local, ctx, ctx->struct_size < sizeof local ? ctx->struct_size : sizeof local);
        local.struct_size = sizeof local;
        if (box && box->lo[0] <= box->hi[0]) {
            local.has_volume = 1;
            memcpy(local.volume_lo, box->lo, sizeof box->lo);
            memcpy(local.volume_hi, box->hi, sizeof box->hi);
        }
        if (w->space == VW_SPACE_BBOX) {
            if (vw__bbox_space(box, path, l, err)) {
                vw_stack_free(stack);
                return 2;
            }
            local.voxel_size /= l->local_scale; /* lengths in bbox units */
            local.tolerance /= l->local_scale;
            double lo[3], hi[3], c[3];
            for (int q = 0; q < 3; ++q) /* the box in bbox units: to_local of its corners */
                c[q] = box->lo[q];
            vw_affine_apply(&l->to_local, c, lo);
            for (int q = 0; q < 3; ++q)
                c[q] = box->hi[q];
            vw_affine_apply(&l->to_local, c, hi);
            memcpy(local.volume_lo, lo, sizeof lo);
            memcpy(local.volume_hi, hi, sizeof hi);
        }
        l->inverted = w->invert;
        if (w->cls->construct(w->params, &local, &l->fields, err)) {
            vw_stack_free(stack);
            return err->code ? err->code : 1;
        }
        l->destroy = w->cls->destroy_fields;
        stack->count = i + 1;
        if (vw_fieldset_prepare(&l->fields)) {
            vw_stack_free(stack);
            return vw_fail(err, 1, "out of memory indexing the warp fields");
        }
    }
    return 0;
}

int vw_stack_build(const vw_scene *scene, const vw_construct_ctx *ctx, vw_stack *stack,
                   vw_error *err) {
    return vw_stack_build_for(scene, ctx, NULL, stack, err);
}
