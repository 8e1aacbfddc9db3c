/* save_tets.h - --save-tets: the tetrahedral meshes of a scene's cage warps, written out. */
#ifndef VW_SAVE_TETS_H
#define VW_SAVE_TETS_H

#include "core/error.h"
#include "scene/scene.h"

/* The four file names of the k-th cage warp of the scene (rest .node/.ele, deformed
 * .node/.ele); returns its index in scene->warps, or -1 when there is no k-th. */
int vw_cage_save_paths(const vw_scene *scene, const char *prefix, int k, char names[4][4096]);
/* Writes every cage warp's meshes; fails (2) when the scene has none. */
int vw_cage_save(const vw_scene *scene, const char *prefix, vw_error *err);

#endif
