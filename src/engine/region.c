#include "engine/region.h"

#include <math.h>

typedef struct vw__dbox {
    double lo[3], hi[3];
} vw__dbox;

static void vw__grow(vw__dbox *b, const double p[3]) {
    for (int q = 0; q < 3; ++q)
        b->lo[q] = fmin(b->lo[q], p[q]), b->hi[q] = fmax(b->hi[q], p[q]);
}

/* bbox of a box's 8 corners mapped by an affine map: contains the image of the box. */
static void vw__grow_image(vw__dbox *out, const vw__dbox *in, const vw_affine *a) {
    for (int c = 0; c < 8; ++c) {
        double p[3] = {(c & 1) ? in->hi[0] : in->lo[0], (c & 2) ? in->hi[1] : in->lo[1],
                       (c & 4) ? in->hi[2] : in->lo[2]},
               q[3];
        vw_affine_apply(a, p, q);
        vw__grow(out, q);
    }
}

int vw_output_region(const vw_mapping *m, const vw_ibox64 *in, int margin, vw_ibox64 *region) {
    /* the input's voxels as the closed box [lo - 1, hi + 1] (the stencil's reach) */
    vw__dbox box;
    for (int q = 0; q < 3; ++q)
        box.lo[q] = (double)in->lo[q] - 1.0, box.hi[q] = (double)in->hi[q] + 1.0;
    vw__dbox out = {{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
    vw_affine inv;
    if (m->affine && vw_affine_invert(&m->composite, &inv) == 0) {
        vw__grow_image(&out, &box, &inv);
    } else {
        /* to world, through the warps in forward order (warps[0] first), back to index */
        vw_affine to_world, to_index;
        vw_affine_invert(&m->world_to_in_index, &to_world);
        vw_affine_invert(&m->out_index_to_world, &to_index);
        vw__dbox w = {{INFINITY, INFINITY, INFINITY}, {-INFINITY, -INFINITY, -INFINITY}};
        vw__grow_image(&w, &box, &to_world);
        for (int i = 0; i < m->stack->count; ++i) {
            vw__dbox next;
            vw_stack_level_image(m->stack, i, w.lo, w.hi, next.lo, next.hi);
            w = next;
        }
        vw__grow_image(&out, &w, &to_index);
    }
    *region = *in;
    vw_ibox64 r;
    for (int q = 0; q < 3; ++q) {
        /* NaN bounds (a non-finite transform) fail both tests and count as beyond */
        if (!(out.lo[q] <= VW_INDEX_LIMIT && out.hi[q] >= -VW_INDEX_LIMIT)) return 1;
        double lo = fmax(out.lo[q], -VW_INDEX_LIMIT), hi = fmin(out.hi[q], VW_INDEX_LIMIT);
        r.lo[q] = (int64_t)floor(lo) - margin;
        r.hi[q] = (int64_t)ceil(hi) + margin;
    }
    *region = r;
    return 0;
}
