/* preview_post.h - what happens to a rendered picture before it is written: turned so the
 * chosen axis is up, scaled to the asked size, the features' lines drawn over it. */
#ifndef VW_PREVIEW_POST_H
#define VW_PREVIEW_POST_H

#include "preview/preview.h"

/* `img` holds `halves` (1 or 2) pictures of frame fr side by side (VW_PREVIEW_PAIR_GAP
 * apart); w2i: world to the frame's index space. Replaces *img. */
int vw_preview_post(vw_image *img, const vw_preview_frame *fr, int halves, const double w2i[3][4],
                    const vw_preview_opts *o, vw_error *err);
/* Checks o->up and o->size. */
int vw_preview_post_check(const vw_preview_opts *o, vw_error *err);

#endif
