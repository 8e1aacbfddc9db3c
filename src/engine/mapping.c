#include "engine/mapping.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A lower bound of |L⁻¹ v| / |v| for the index-to-world linear part L: 1 / ‖L‖₂, with
 * ‖L‖₂ the column norm for a scaled rotation (the usual uniform voxels) and the Frobenius
 * norm (≥ ‖L‖₂) otherwise. World distances times this never exceed index distances. */
static double vw__voxels_per_world_lower(const vw_affine *index_to_world) {
    double n[3] = {0, 0, 0}, dots = 0.0;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            n[c] += index_to_world->m[r][c] * index_to_world->m[r][c];
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            dots += fabs(index_to_world->m[r][c] * index_to_world->m[r][(c + 1) % 3]);
    double big = fmax(n[0], fmax(n[1], n[2])), small = fmin(n[0], fmin(n[1], n[2]));
    int scaled_rotation = big - small <= 1e-9 * big && dots <= 1e-9 * big;
    double norm2 = scaled_rotation ? big : n[0] + n[1] + n[2];
    return norm2 > 0.0 ? 1.0 / sqrt(norm2) : 0.0;
}

int vw_mapping_init(vw_mapping *m, const vw_stack *stack, const vw_affine *index_to_world,
                    const vw_affine *world_to_index) {
    memset(m, 0, sizeof *m);
    m->stack = stack;
    m->out_index_to_world = *index_to_world;
    m->world_to_in_index = *world_to_index;
    vw_affine world;
    if (vw_stack_as_affine(stack, &world)) {
        vw_affine t = vw_affine_compose(&world, index_to_world);
        m->composite = vw_affine_compose(world_to_index, &t);
        m->affine = 1;
        return 0;
    }
    int n = 0;
    for (int w = 0; w < stack->count; ++w)
        n += stack->fields[w].count;
    m->focus = calloc(n ? (size_t)n : 1, sizeof *m->focus);
    if (!m->focus) return -1;
    /* Focus boxes: the world bbox of each sharp field mapped to index space (bbox of the
     * 8 mapped corners), its smoothing length in voxels. Only the outermost warp's fields
     * live in output space exactly; inner ones are approximations, which only changes
     * where refinement is forced, never the error check. */
    double per_world = cbrt(fabs(vw_affine_det(world_to_index))); /* voxels per world unit */
    m->voxels_per_world = vw__voxels_per_world_lower(index_to_world);
    for (int w = 0; w < stack->count; ++w) {
        for (int i = 0; i < stack->fields[w].count; ++i) {
            const vw_term *t = &stack->fields[w].terms[i];
            if (!t->has_focus) continue;
            vw_focus *focus = &m->focus[m->focus_count++];
            focus->term = w == stack->count - 1 && t->focus_distance_fn ? t : NULL;
            double *f = focus->lo, *g = focus->hi;
            for (int k = 0; k < 3; ++k)
                f[k] = INFINITY, g[k] = -INFINITY;
            for (int c = 0; c < 8; ++c) {
                double p[3] = {(c & 1) ? t->focus_max[0] : t->focus_min[0],
                               (c & 2) ? t->focus_max[1] : t->focus_min[1],
                               (c & 4) ? t->focus_max[2] : t->focus_min[2]},
                       q[3];
                vw_affine_apply(world_to_index, p, q);
                for (int k = 0; k < 3; ++k)
                    f[k] = fmin(f[k], q[k]), g[k] = fmax(g[k], q[k]);
            }
            focus->scale = t->focus_scale * per_world;
        }
    }
    return 0;
}

double vw_focus_box_distance(const vw_focus *f, const double y[3]) {
    double d2 = 0.0;
    for (int q = 0; q < 3; ++q) {
        double gap = fmax(0.0, fmax(f->lo[q] - y[q], y[q] - f->hi[q]));
        d2 += gap * gap;
    }
    return sqrt(d2);
}

double vw_focus_distance(const vw_mapping *m, const vw_focus *f, const double y[3]) {
    double w[3];
    vw_affine_apply(&m->out_index_to_world, y, w);
    return f->term->focus_distance_fn(f->term->ctx, w) * m->voxels_per_world;
}

void vw_mapping_free(vw_mapping *m) {
    free(m->focus);
    memset(m, 0, sizeof *m);
}

void vw_mapping_eval(const vw_mapping *m, const double y[3], double x[3]) {
    if (m->affine) {
        vw_affine_apply(&m->composite, y, x);
        return;
    }
    double w[3];
    vw_affine_apply(&m->out_index_to_world, y, w);
    vw_stack_evaluate(m->stack, w, w);
    vw_affine_apply(&m->world_to_in_index, w, x);
}
