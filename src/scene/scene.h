/* scene.h - a scene file: {"voxwarp": 1, "warps": [WARP, ...]} -> a stack of warps.
 * warps[0] is applied first (forward); the engine inverse-maps them in reverse order. */
#ifndef VW_SCENE_H
#define VW_SCENE_H

#include "core/framework.h"
#include "core/stack.h"

enum { VW_SCENE_MAX_WARPS = 256 };

typedef enum vw_warp_space {
    VW_SPACE_WORLD = 0, /* "space": "world" (the default) */
    VW_SPACE_BBOX = 1   /* "space": "bbox": units of the input's bounding box (contract) */
} vw_warp_space;

typedef struct vw_scene_warp {
    const vw_warp_class *cls;
    void *params;
    int invert; /* "invert": true — use the warp's inverse (§7.4) */
    vw_warp_space space;
} vw_scene_warp;

typedef struct vw_scene {
    vw_scene_warp *warps;
    int count;
} vw_scene;

/* Reads and validates a scene file at `frame` (keyframed numbers are resolved there). */
int vw_scene_read(const char *path, double frame, vw_scene *scene, vw_error *err);
/* The same from a string; `name` stands for the file in messages. */
int vw_scene_parse(const char *text, const char *name, double frame, vw_scene *scene,
                   vw_error *err);
void vw_scene_free(vw_scene *scene);
int vw_scene_is_identity(const vw_scene *scene);

/* The world box of the grids being warped (active voxels), for "space": "bbox". */
typedef struct vw_scene_box {
    double lo[3], hi[3];
} vw_scene_box;

/* Constructs every warp's fields into a stack (core/stack.h). `box` may be NULL when no
 * volume is known: a warp in "bbox" space is then an error. */
int vw_stack_build_for(const vw_scene *scene, const vw_construct_ctx *ctx, const vw_scene_box *box,
                       vw_stack *stack, vw_error *err);
int vw_stack_build(const vw_scene *scene, const vw_construct_ctx *ctx, vw_stack *stack,
                   vw_error *err);

#endif
