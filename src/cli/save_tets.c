/* --save-tets PREFIX: the rest and deformed tetrahedral meshes the scene's cage warps used,
 * in TetGen's formats: PREFIX-rest.node, PREFIX-rest.ele, PREFIX-deformed.node and
 * PREFIX-deformed.ele (the same tetrahedra), with "-K" after PREFIX (K the warp's index in
 * "warps") when the scene has more than one cage warp. Each file is written atomically. */
#include "cli/save_tets.h"

#include "core/temp_file.h"
#include "warps/cage_source.h"

#include <stdio.h>
#include <stdlib.h>

static int vw__write(const char *path, char *text, size_t len, vw_error *err) {
    if (!text) return vw_fail(err, 1, "%s: out of memory", path);
    int rc = vw_temp_write_file(path, text, len, err);
    free(text);
    return rc;
}

int vw_cage_save_paths(const vw_scene *scene, const char *prefix, int k, char names[4][4096]) {
    int cages = 0, at = -1;
    for (int i = 0; i < scene->count; ++i)
        if (vw_cage_mesh_of(scene->warps[i].cls, scene->warps[i].params)) {
            if (cages == k) at = i;
            cages++;
        }
    if (at < 0) return -1;
    static const char *const tail[] = {"rest.node", "rest.ele", "deformed.node", "deformed.ele"};
    for (int f = 0; f < 4; ++f) {
        if (cages > 1)
            snprintf(names[f], 4096, "%s-%d-%s", prefix, at, tail[f]);
        else
            snprintf(names[f], 4096, "%s-%s", prefix, tail[f]);
    }
    return at;
}

int vw_cage_save(const vw_scene *scene, const char *prefix, vw_error *err) {
    char names[4][4096];
    int saved = 0;
    for (int k = 0;; ++k) {
        int at = vw_cage_save_paths(scene, prefix, k, names);
        if (at < 0) break;
        const vw_tetmesh *m = vw_cage_mesh_of(scene->warps[at].cls, scene->warps[at].params);
        size_t len;
        char *t;
        t = vw_node_text((const double(*)[3])m->rest, m->point_count, &len);
        if (vw__write(names[0], t, len, err)) return err->code;
        t = vw_ele_text((const int(*)[4])m->tets, m->tet_count, &len);
        if (vw__write(names[1], t, len, err)) return err->code;
        t = vw_node_text((const double(*)[3])m->deformed, m->point_count, &len);
        if (vw__write(names[2], t, len, err)) return err->code;
        t = vw_ele_text((const int(*)[4])m->tets, m->tet_count, &len);
        if (vw__write(names[3], t, len, err)) return err->code;
        saved++;
    }
    if (!saved) return vw_fail(err, 2, "--save-tets: the scene has no \"tets\" or \"mesh\" warp");
    return 0;
}
