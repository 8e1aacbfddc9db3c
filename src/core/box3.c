#include "core/box3.h"

#include <math.h>

vw_box3 vw_box3_empty(void) {
    return (vw_box3){{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
}

/* fmin/fmax by comparisons (libm calls are not inlined, and the sampler's culling grows
 * boxes by every exact point): a NaN p is ignored and a NaN bound replaced, as fmin/fmax
 * do; only the sign of a zero bound may differ. */
void vw_box3_grow(vw_box3 *b, const double p[3]) {
    for (int q = 0; q < 3; ++q) {
        if (p[q] < b->lo[q] || b->lo[q] != b->lo[q]) b->lo[q] = p[q];
        if (p[q] > b->hi[q] || b->hi[q] != b->hi[q]) b->hi[q] = p[q];
    }
}

void vw_box3_grow_affine(vw_box3 *out, const vw_box3 *in, const vw_affine *a) {
    for (int c = 0; c < 8; ++c) {
        double p[3] = {(c & 1) ? in->hi[0] : in->lo[0], (c & 2) ? in->hi[1] : in->lo[1],
                       (c & 4) ? in->hi[2] : in->lo[2]},
               q[3];
        vw_affine_apply(a, p, q);
        vw_box3_grow(out, q);
    }
}
