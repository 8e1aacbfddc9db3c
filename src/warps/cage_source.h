/* cage_source.h - the keys the cage warps ("tets", "mesh") share: where their tetrahedral
 * mesh comes from (contract, "Warps defined forward"):
 *   "mesh": {"node": "rest.node", "ele": "rest.ele"}, "deformed": "def.node"
 *   "cage": "rest.off", "deformed_cage": "def.off" [, "tetgen": "pq1.414YQz"]
 * paths relative to the scene file. */
#ifndef VW_CAGE_SOURCE_H
#define VW_CAGE_SOURCE_H

#include "cage/tetmesh.h"
#include "core/error.h"

#include <jansson.h>

/* Reads the mesh the warp's JSON names. `extra` lists the class's own keys (NULL-ended). */
int vw_cage_source_read(const json_t *json, const char *path, const char *const *extra,
                        vw_tetmesh *mesh, vw_error *err);

/* Each tetrahedron's affine map between the rest and deformed meshes, and its bounds. */
typedef struct vw_tet_maps {
    double (*to_rest)[3][4];   /* deformed -> rest (barycentric transfer) */
    double (*rest_bary)[3][4]; /* rest point -> its first three barycentric coordinates */
    double (*def_bary)[3][4];  /* deformed point -> the same */
    unsigned char *flat;       /* deformed tetrahedron of (near) zero volume */
} vw_tet_maps;

int vw_tet_maps_build(const vw_tetmesh *m, vw_tet_maps *t);
void vw_tet_maps_free(vw_tet_maps *t);

/* The warp classes whose params start with their vw_tetmesh (for --save-tets). */
struct vw_warp_class;
const vw_tetmesh *vw_cage_mesh_of(const struct vw_warp_class *cls, const void *params);

#endif
