#include "engine/mapping.h"

#include "core/box3.h"

#include <math.h>
#include <string.h>

/* An upper bound of |L v| / |v| for the index-to-world linear part L: the column norm for
 * a scaled rotation (the usual uniform voxels), the Frobenius norm (≥ ‖L‖₂) otherwise. */
static double vw__world_per_voxel_upper(const vw_affine *index_to_world) {
    double n[3] = {0, 0, 0}, dots = 0.0;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            n[c] += index_to_world->m[r][c] * index_to_world->m[r][c];
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            dots += fabs(index_to_world->m[r][c] * index_to_world->m[r][(c + 1) % 3]);
    double big = fmax(n[0], fmax(n[1], n[2])), small = fmin(n[0], fmin(n[1], n[2]));
    int scaled_rotation = big - small <= 1e-9 * big && dots <= 1e-9 * big;
    return sqrt(scaled_rotation ? big : n[0] + n[1] + n[2]);
}

int vw_mapping_init(vw_mapping *m, const vw_stack *stack, const vw_affine *index_to_world,
                    const vw_affine *world_to_index) {
    memset(m, 0, sizeof *m);
    m->stack = stack;
    m->out_index_to_world = *index_to_world;
    m->world_to_in_index = *world_to_index;
    if (vw_affine_invert(world_to_index, &m->in_index_to_world)) return -1;
    m->world_per_voxel = vw__world_per_voxel_upper(index_to_world);
    for (int i = 0; i < stack->count; ++i) {
        const vw_fieldset *f = &stack->levels[i].fields;
        m->solves |= vw_stack_level_solves(&stack->levels[i]);
        m->piecewise_affine |= f->methods && f->methods->affine_over;
        m->has_pieces |= f->methods && f->methods->affine_pieces;
    }
    vw_affine world;
    if (vw_stack_as_affine(stack, &world)) {
        vw_affine t = vw_affine_compose(&world, index_to_world);
        m->composite = vw_affine_compose(world_to_index, &t);
        m->affine = 1;
        m->solves = 0;
    }
    /* which levels can bound their maps is a matter of their kinds (solved or not, the
     * set's methods, its terms' fields), not of the box */
    double lo[3] = {0.0, 0.0, 0.0}, hi[3] = {1.0, 1.0, 1.0}, rlo[3], rhi[3];
    m->bounds_range = vw_mapping_range_box(m, lo, hi, rlo, rhi);
    return 0;
}

void vw_mapping_free(vw_mapping *m) {
    memset(m, 0, sizeof *m);
}

int vw_mapping_eval_ex(const vw_mapping *m, const double y[3], const double *hint, double x[3],
                       vw_stack_eval *e) {
    if (m->affine) {
        vw_affine_apply(&m->composite, y, x);
        return 0;
    }
    double w[3], h[3];
    vw_affine_apply(&m->out_index_to_world, y, w);
    if (hint) vw_affine_apply(&m->in_index_to_world, hint, h);
    int rc = vw_stack_evaluate_ex(m->stack, w, hint ? h : NULL, w, e);
    vw_affine_apply(&m->world_to_in_index, w, x);
    return rc;
}

void vw_mapping_eval(const vw_mapping *m, const double y[3], double x[3]) {
    vw_mapping_eval_ex(m, y, NULL, x, NULL);
}

int vw_mapping_near_sharp(const vw_mapping *m, const double centre[3], double radius) {
    const vw_stack *s = m->stack;
    double p[3], r = radius * m->world_per_voxel;
    vw_affine_apply(&m->out_index_to_world, centre, p);
    for (int i = s->count - 1; i >= 0; --i) {
        if (vw_stack_level_near_sharp(s, i, p, r)) return 1;
        if (i > 0 && vw_stack_level_apply(s, i, p, NULL, p, NULL)) return 1; /* no preimage */
    }
    return 0;
}

int vw_mapping_affine_over(const vw_mapping *m, const double lo[3], const double hi[3],
                           vw_affine *A) {
    if (!m->piecewise_affine) return 0;
    const vw_stack *s = m->stack;
    vw_box3 in = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    vw_box3 box = vw_box3_affine_image(&in, &m->out_index_to_world);
    vw_affine total = m->out_index_to_world, a;
    for (int i = s->count - 1; i >= 0; --i) {
        if (!vw_stack_level_affine_over(s, i, box.lo, box.hi, &a)) return 0;
        total = vw_affine_compose(&a, &total);
        if (i > 0) box = vw_box3_affine_image(&box, &a); /* what the next level sees */
    }
    *A = vw_affine_compose(&m->world_to_in_index, &total);
    return 1;
}

int vw_mapping_range_box(const vw_mapping *m, const double lo[3], const double hi[3],
                         double out_lo[3], double out_hi[3]) {
    const vw_stack *s = m->stack;
    vw_box3 in = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    vw_box3 box = vw_box3_affine_image(&in, &m->out_index_to_world);
    for (int i = s->count - 1; i >= 0; --i) {
        vw_box3 next;
        if (!vw_stack_level_range_box(s, i, box.lo, box.hi, next.lo, next.hi)) return 0;
        box = next;
    }
    vw_box3 out = vw_box3_affine_image(&box, &m->world_to_in_index);
    memcpy(out_lo, out.lo, sizeof out.lo);
    memcpy(out_hi, out.hi, sizeof out.hi);
    return 1;
}

int vw_mapping_affine_pieces(const vw_mapping *m, const double lo[3], const double hi[3], int max,
                             vw_affine_piece *pieces, vw_pieces_outside *outside) {
    memset(outside, 0, sizeof *outside);
    if (!m->has_pieces) return -1;
    const vw_stack *s = m->stack;
    vw_box3 in = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    vw_box3 box = vw_box3_affine_image(&in, &m->out_index_to_world);
    vw_affine pre = m->out_index_to_world, post = vw_affine_identity(), a;
    int n = -1;
    for (int i = s->count - 1; i >= 0; --i) {
        vw_box3 next = vw_box3_empty();
        if (vw_stack_level_affine_over(s, i, box.lo, box.hi, &a)) {
            if (n < 0)
                pre = vw_affine_compose(&a, &pre);
            else
                post = vw_affine_compose(&a, &post);
            if (i > 0) vw_box3_grow_affine(&next, &box, &a);
        } else if (n < 0) {
            n = vw_stack_level_affine_pieces(s, i, box.lo, box.hi, max, pieces, outside);
            if (n < 0 || (n == 0 && !outside->described)) return -1;
            for (int k = 0; k < n && i > 0; ++k)
                vw_box3_grow_affine(&next, &box, &pieces[k].map);
            if (outside->described && i > 0) vw_box3_grow_affine(&next, &box, &outside->map);
        } else {
            return -1; /* a second level that is not affine here */
        }
        box = next;
    }
    if (n < 0) return -1;
    post = vw_affine_compose(&m->world_to_in_index, &post);
    for (int k = 0; k < n; ++k)
        vw_affine_piece_conjugate(&pieces[k], &pre, &post);
    vw_pieces_outside_conjugate(outside, &pre, &post);
    return n;
}
