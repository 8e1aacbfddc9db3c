#include "engine/region.h"

#include "core/box3.h"

#include <math.h>

int vw_output_region(const vw_mapping *m, const vw_ibox64 *in, int margin, vw_ibox64 *region) {
    /* the input's voxels as the closed box [lo - 1, hi + 1] (the stencil's reach) */
    vw_box3 box;
    for (int q = 0; q < 3; ++q)
        box.lo[q] = (double)in->lo[q] - 1.0, box.hi[q] = (double)in->hi[q] + 1.0;
    vw_box3 out = vw_box3_empty();
    vw_affine inv;
    if (m->affine && vw_affine_invert(&m->composite, &inv) == 0) {
        vw_box3_grow_affine(&out, &box, &inv);
    } else {
        /* to world, through the warps in forward order (warps[0] first), back to index */
        vw_affine to_world, to_index;
        vw_affine_invert(&m->world_to_in_index, &to_world);
        vw_affine_invert(&m->out_index_to_world, &to_index);
        vw_box3 w = vw_box3_affine_image(&box, &to_world);
        for (int i = 0; i < m->stack->count; ++i) {
            vw_box3 next;
            vw_stack_level_image(m->stack, i, w.lo, w.hi, next.lo, next.hi);
            w = next;
        }
        vw_box3_grow_affine(&out, &w, &to_index);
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
