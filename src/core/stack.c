#include "core/stack.h"

#include "core/box3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int vw_stack_level_solves(const vw_stack_level *l) {
    return (l->fields.direction == VW_DEFINES_FORWARD) != (l->inverted != 0);
}

/* The level's set inverts a forward warp exactly and says where it folds (folds_at); not
 * when the scene inverts the level again ("invert": then it is the forward map itself). */
static int vw__reports_folds(const vw_stack_level *l) {
    return l->fields.methods && l->fields.methods->folds_at && !l->inverted;
}

int vw_stack_level_defined_forward(const vw_stack_level *l) {
    return vw_stack_level_solves(l) || vw__reports_folds(l);
}

void vw_stack_set_resolution(vw_stack *s, double voxel_size) {
    /* well inside the contract's 1e-3 voxels for --exact */
    s->solve.tolerance = 1e-5 * voxel_size;
    s->solve.step = 1e-3 * voxel_size;
    s->solve.max_iterations = 30;
}

void vw_stack_eval_init(vw_stack_eval *e) {
    memset(e, 0, sizeof *e);
}

static void vw__maybe(const vw_affine *a, int use, const double p[3], double out[3]) {
    if (use)
        vw_affine_apply(a, p, out);
    else
        memmove(out, p, 3 * sizeof(double));
}

int vw_stack_level_apply(const vw_stack *s, int level, const double p[3], const double *hint,
                         double out[3], vw_stack_eval *e) {
    const vw_stack_level *l = &s->levels[level];
    double q[3], r[3];
    vw__maybe(&l->to_local, l->local, p, q);
    if (!vw_stack_level_solves(l)) {
        vw_fieldset_evaluate(&l->fields, q, r);
        if (e && vw__reports_folds(l) && l->fields.methods->folds_at(&l->fields, q))
            e->folded++, e->folded_now = 1;
        vw__maybe(&l->to_world, l->local, r, out);
        return 0;
    }
    double seeds[3][3];
    int n = 0;
    if (hint) vw__maybe(&l->to_local, l->local, hint, seeds[n++]);
    if (e && e->have_last[level]) memcpy(seeds[n++], e->last[level], sizeof seeds[0]);
    memcpy(seeds[n++], q, sizeof seeds[0]);
    vw_solve_opts o = s->solve;
    double scale = l->local ? l->local_scale : 1.0;
    o.tolerance /= scale, o.step /= scale;
    vw_solve_result res;
    int rc = vw_fieldset_solve(&l->fields, q, (const double(*)[3])seeds, n, &o, r, &res);
    if (e) {
        e->solves++;
        if (rc) {
            e->unresolved++;
        } else {
            memcpy(e->last[level], r, sizeof r);
            e->have_last[level] = 1;
            if (res.folded) e->folded++, e->folded_now = 1;
            if (res.residual * scale > e->max_residual) e->max_residual = res.residual * scale;
        }
    }
    if (rc) {
        out[0] = out[1] = out[2] = NAN;
        return -1;
    }
    vw__maybe(&l->to_world, l->local, r, out);
    return 0;
}

int vw_stack_evaluate_ex(const vw_stack *s, const double y[3], const double *hint, double x[3],
                         vw_stack_eval *e) {
    double p[3] = {y[0], y[1], y[2]};
    if (e) e->folded_now = 0;
    for (int i = s->count - 1; i >= 0; --i)
        if (vw_stack_level_apply(s, i, p, i == 0 ? hint : NULL, p, e)) {
            x[0] = x[1] = x[2] = NAN;
            return -1;
        }
    memcpy(x, p, sizeof p);
    return 0;
}

void vw_stack_evaluate(const vw_stack *s, const double y[3], double x[3]) {
    vw_stack_evaluate_ex(s, y, NULL, x, NULL);
}

int vw_stack_as_affine(const vw_stack *s, vw_affine *out) {
    vw_affine total = vw_affine_identity();
    for (int i = 0; i < s->count; ++i) {
        const vw_stack_level *l = &s->levels[i];
        vw_affine a, t;
        if (!vw_fieldset_as_affine(&l->fields, &a)) return 0;
        if (l->local) {
            t = vw_affine_compose(&a, &l->to_local);
            a = vw_affine_compose(&l->to_world, &t);
        }
        if (vw_stack_level_solves(l)) {
            if (vw_affine_invert(&a, &t)) return 0;
            a = t;
        }
        total = vw_affine_compose(&total, &a); /* D_0 ∘ D_1 ∘ ... */
    }
    *out = total;
    return 1;
}

int vw_stack_level_near_sharp(const vw_stack *s, int level, const double centre[3], double radius) {
    const vw_stack_level *l = &s->levels[level];
    double c[3];
    vw__maybe(&l->to_local, l->local, centre, c);
    return vw_fieldset_near_sharp(&l->fields, c, l->local ? radius / l->local_scale : radius);
}

int vw_stack_level_range_box(const vw_stack *s, int level, const double lo[3], const double hi[3],
                             double out_lo[3], double out_hi[3]) {
    const vw_stack_level *l = &s->levels[level];
    if (vw_stack_level_solves(l)) return 0;
    vw_box3 in = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}}, range;
    if (l->local) in = vw_box3_affine_image(&in, &l->to_local);
    if (!vw_fieldset_range_box(&l->fields, in.lo, in.hi, range.lo, range.hi)) return 0;
    if (l->local) range = vw_box3_affine_image(&range, &l->to_world);
    memcpy(out_lo, range.lo, sizeof range.lo);
    memcpy(out_hi, range.hi, sizeof range.hi);
    return 1;
}

int vw_stack_level_affine_over(const vw_stack *s, int level, const double lo[3], const double hi[3],
                               vw_affine *A) {
    const vw_stack_level *l = &s->levels[level];
    vw_box3 in = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    if (l->local) in = vw_box3_affine_image(&in, &l->to_local);
    vw_affine a, t;
    if (vw_fieldset_as_affine(&l->fields, &a)) {
        if (vw_stack_level_solves(l)) {
            if (vw_affine_invert(&a, &t)) return 0;
            a = t;
        }
    } else if (vw_stack_level_solves(l) || !vw_fieldset_affine_over(&l->fields, in.lo, in.hi, &a)) {
        return 0;
    }
    if (l->local) {
        t = vw_affine_compose(&a, &l->to_local);
        a = vw_affine_compose(&l->to_world, &t);
    }
    *A = a;
    return 1;
}

int vw_stack_level_affine_pieces(const vw_stack *s, int level, const double lo[3],
                                 const double hi[3], int max, vw_affine_piece *pieces,
                                 vw_pieces_outside *outside) {
    const vw_stack_level *l = &s->levels[level];
    memset(outside, 0, sizeof *outside);
    if (vw_stack_level_solves(l)) return -1;
    vw_box3 in = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    if (l->local) in = vw_box3_affine_image(&in, &l->to_local);
    int n = vw_fieldset_affine_pieces(&l->fields, in.lo, in.hi, max, pieces, outside);
    if (l->local) {
        for (int i = 0; i < n; ++i)
            vw_affine_piece_conjugate(&pieces[i], &l->to_local, &l->to_world);
        vw_pieces_outside_conjugate(outside, &l->to_local, &l->to_world);
    }
    return n;
}

/* ---- forward images of boxes (the output region) ----------------------------------- */

static int vw__plain_terms(const vw_fieldset *f) {
    if (f->methods && f->methods->evaluate) return 0;
    for (int i = 0; i < f->count; ++i)
        if (f->terms[i].transform_fn) return 0;
    return 1;
}

enum { VW_IMAGE_SAMPLES = 9 };

/* Bbox of the forward map sampled on a lattice over the box: the map itself (use_inverse
 * 0) or the solution of map(x) = p (use_inverse 1), padded by a tenth of the box. */
static void vw__sampled_image(const vw_stack *s, const vw_fieldset *f, int use_inverse,
                              double scale, const vw_box3 *in, vw_box3 *out) {
    vw_solve_opts o = s->solve;
    o.tolerance /= scale, o.step /= scale;
    double pad = 0.0;
    for (int q = 0; q < 3; ++q)
        pad = fmax(pad, 0.1 * (in->hi[q] - in->lo[q]));
    for (int a = 0; a < VW_IMAGE_SAMPLES; ++a)
        for (int b = 0; b < VW_IMAGE_SAMPLES; ++b)
            for (int c = 0; c < VW_IMAGE_SAMPLES; ++c) {
                int ijk[3] = {a, b, c};
                double p[3], r[3];
                for (int q = 0; q < 3; ++q)
                    p[q] = in->lo[q] + (in->hi[q] - in->lo[q]) * ijk[q] / (VW_IMAGE_SAMPLES - 1);
                if (use_inverse) {
                    vw_solve_result res;
                    double seed[1][3] = {{p[0], p[1], p[2]}};
                    if (vw_fieldset_solve(f, p, (const double(*)[3])seed, 1, &o, r, &res)) continue;
                } else {
                    vw_fieldset_evaluate(f, p, r);
                }
                if (isfinite(r[0]) && isfinite(r[1]) && isfinite(r[2])) vw_box3_grow(out, r);
            }
    for (int q = 0; q < 3; ++q)
        out->lo[q] -= pad, out->hi[q] += pad;
}

void vw_stack_level_image(const vw_stack *s, int level, const double lo[3], const double hi[3],
                          double out_lo[3], double out_hi[3]) {
    const vw_stack_level *l = &s->levels[level];
    const vw_fieldset *f = &l->fields;
    vw_box3 in = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    if (l->local) in = vw_box3_affine_image(&in, &l->to_local);
    /* the forward map is the fields' own map when inverse-mapping solves it */
    int forward_is_map = vw_stack_level_solves(l);
    vw_box3 out = in; /* zero total weight is the identity */
    double scale = l->local ? l->local_scale : 1.0;
    if (f->methods && f->methods->image_bounds &&
        forward_is_map == (f->direction == VW_DEFINES_FORWARD) &&
        f->methods->image_bounds(f, in.lo, in.hi, out.lo, out.hi) == 0) {
        /* the set's own bound */
    } else if (vw__plain_terms(f)) {
        /* the map is a convex combination of the T_i(p): the hull of the T_i images holds
         * it; for the inverse, the T_i⁻¹ images (exact for one term, and the engine grows
         * the region where a blend reaches further) */
        for (int t = 0; t < f->count; ++t) {
            vw_affine a = f->terms[t].transform, inv;
            if (!forward_is_map) {
                if (vw_affine_invert(&a, &inv)) continue;
                a = inv;
            }
            vw_box3_grow_affine(&out, &in, &a);
        }
    } else {
        vw__sampled_image(s, f, !forward_is_map, scale, &in, &out);
    }
    if (l->local) out = vw_box3_affine_image(&out, &l->to_world);
    memcpy(out_lo, out.lo, sizeof out.lo);
    memcpy(out_hi, out.hi, sizeof out.hi);
}

void vw_stack_free(vw_stack *s) {
    for (int i = 0; i < s->count; ++i) {
        vw_fieldset_release(&s->levels[i].fields);
        if (s->levels[i].destroy) s->levels[i].destroy(&s->levels[i].fields);
    }
    free(s->levels);
    memset(s, 0, sizeof *s);
}
