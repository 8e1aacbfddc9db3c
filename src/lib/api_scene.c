/* Public API: scenes. A scene keeps its source so that each warp reads keyframed numbers
 * at its own frame; it is parsed once at frame 0 to be checked. */
#include "lib/api_internal.h"

#include <stdlib.h>
#include <string.h>

static voxwarp_result_t vw__parse(voxwarp_scene_t s, double frame, vw_scene *out) {
    vw_error err = {0};
    int rc = s->path ? vw_scene_read(s->path, frame, out, &err)
                     : vw_scene_parse(s->text, s->name, frame, out, &err);
    if (!rc) return VOXWARP_OK;
    return vw_api_fail(err.code == 2 ? VOXWARP_ERR_BAD_SCENE : VOXWARP_ERR_READ, &err);
}

static voxwarp_result_t vw__make(const char *path, const char *text, const char *name,
                                 voxwarp_scene_t *scene) {
    voxwarp_scene_t s = calloc(1, sizeof *s);
    if (!s) return vw_api_failf(VOXWARP_ERR_OUT_OF_MEMORY, "out of memory reading a scene");
    s->path = path ? strdup(path) : NULL;
    s->text = text ? strdup(text) : NULL;
    s->name = strdup(name);
    if ((path && !s->path) || (text && !s->text) || !s->name) {
        voxwarp_scene_free(s);
        return vw_api_failf(VOXWARP_ERR_OUT_OF_MEMORY, "out of memory reading a scene");
    }
    voxwarp_result_t res = vw__parse(s, 0.0, &s->scene);
    if (res) {
        voxwarp_scene_free(s);
        return res;
    }
    *scene = s;
    return VOXWARP_OK;
}

voxwarp_result_t voxwarp_scene_read(const char *path, voxwarp_scene_t *scene) {
    if (scene) *scene = NULL;
    if (!path || !scene)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "voxwarp_scene_read: no %s given",
                            path ? "handle" : "path");
    return vw__make(path, NULL, path, scene);
}

voxwarp_result_t voxwarp_scene_parse(const char *json, const char *name, voxwarp_scene_t *scene) {
    if (scene) *scene = NULL;
    if (!json || !scene)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "voxwarp_scene_parse: no %s given",
                            json ? "handle" : "JSON text");
    return vw__make(NULL, json, name ? name : "scene", scene);
}

int voxwarp_scene_warp_count(voxwarp_scene_t scene) {
    return scene ? scene->scene.count : 0;
}

void voxwarp_scene_free(voxwarp_scene_t scene) {
    if (!scene) return;
    vw_scene_free(&scene->scene);
    free(scene->path);
    free(scene->text);
    free(scene->name);
    free(scene);
}

voxwarp_result_t vw_api_scene_at(voxwarp_scene_t s, double frame, vw_scene *tmp,
                                 const vw_scene **out, int *owned) {
    *owned = 0;
    if (frame == 0.0) {
        *out = &s->scene;
        return VOXWARP_OK;
    }
    voxwarp_result_t res = vw__parse(s, frame, tmp);
    if (res) return res;
    *out = tmp;
    *owned = 1;
    return VOXWARP_OK;
}
