/* box3.h - closed world boxes [lo, hi] and the bounds of their affine images. */
#ifndef VW_BOX3_H
#define VW_BOX3_H

#include "core/affine.h"

typedef struct vw_box3 {
    double lo[3], hi[3];
} vw_box3;

/* The empty box (lo = +inf, hi = −inf): growing it by a point gives that point. */
vw_box3 vw_box3_empty(void);
/* Grows b to hold p, inline (the fills and the sampler's culling call it per point), with
 * fmin/fmax by comparisons (libm calls are not inlined, and the sampler's culling grows
 * boxes by every exact point): a NaN p is ignored and a NaN bound replaced, as fmin/fmax
 * do; only the sign of a zero bound may differ. */
static inline void vw_box3_grow(vw_box3 *b, const double p[3]) {
    for (int q = 0; q < 3; ++q) {
        if (p[q] < b->lo[q] || b->lo[q] != b->lo[q]) b->lo[q] = p[q];
        if (p[q] > b->hi[q] || b->hi[q] != b->hi[q]) b->hi[q] = p[q];
    }
}

/* Grows `out` by the bbox of the 8 corners of `in` mapped by `a`: it holds a's image of in.
 * Each coordinate of a(p) is linear in p, so its least and greatest values over the box
 * are sums of each term's least and greatest: the bbox of the 8 mapped corners without
 * mapping them (the piecewise fill bounds every leaf's image by its pieces' maps). */
static inline void vw_box3_grow_affine(vw_box3 *out, const vw_box3 *in, const vw_affine *a) {
    double lo[3], hi[3];
    for (int q = 0; q < 3; ++q) {
        lo[q] = hi[q] = a->m[q][3];
        for (int r = 0; r < 3; ++r) {
            double u = a->m[q][r] * in->lo[r], v = a->m[q][r] * in->hi[r];
            lo[q] += u < v ? u : v;
            hi[q] += u < v ? v : u;
        }
    }
    vw_box3_grow(out, lo);
    vw_box3_grow(out, hi);
}

/* The bbox of the 8 corners of `in` mapped by `a` (vw_box3_grow_affine from the empty box):
 * a box moved between spaces by a grid's or a level's transform. */
static inline vw_box3 vw_box3_affine_image(const vw_box3 *in, const vw_affine *a) {
    vw_box3 out = vw_box3_empty();
    vw_box3_grow_affine(&out, in, a);
    return out;
}

#endif
