#include "core/box3.h"

#include <math.h>

vw_box3 vw_box3_empty(void) {
    return (vw_box3){{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
}

void vw_box3_grow(vw_box3 *b, const double p[3]) {
    for (int q = 0; q < 3; ++q)
        b->lo[q] = fmin(b->lo[q], p[q]), b->hi[q] = fmax(b->hi[q], p[q]);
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
