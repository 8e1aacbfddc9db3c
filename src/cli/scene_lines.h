/* scene_lines.h - the features of a scene as lines over its before/after pictures. */
#ifndef VW_SCENE_LINES_H
#define VW_SCENE_LINES_H

#include "preview/preview.h"
#include "scene/scene.h"

typedef struct vw_scene_lines {
    vw_preview_line *lines[2]; /* [0] sources (over the input), [1] targets (the output) */
    int count[2], cap[2];
} vw_scene_lines;

/* Every features warp's geometry in world space (warps in "space": "bbox" through `box`,
 * the box of the grids warped; NULL: such warps are not drawn); points as crosses of half
 * size `mark` (world). Returns 0, or -1 out of memory (then l is empty). */
int vw_scene_lines_build(const vw_scene *s, const vw_scene_box *box, double mark,
                         vw_scene_lines *l);
void vw_scene_lines_attach(const vw_scene_lines *l, vw_preview_opts *o);
void vw_scene_lines_free(vw_scene_lines *l);

#endif
