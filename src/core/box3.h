/* box3.h - closed world boxes [lo, hi] and the bounds of their affine images. */
#ifndef VW_BOX3_H
#define VW_BOX3_H

#include "core/affine.h"

typedef struct vw_box3 {
    double lo[3], hi[3];
} vw_box3;

/* The empty box (lo = +inf, hi = −inf): growing it by a point gives that point. */
vw_box3 vw_box3_empty(void);
void vw_box3_grow(vw_box3 *b, const double p[3]);
/* Grows `out` by the bbox of the 8 corners of `in` mapped by `a`: it holds a's image of in. */
void vw_box3_grow_affine(vw_box3 *out, const vw_box3 *in, const vw_affine *a);

#endif
