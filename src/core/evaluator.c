/* The evaluator of Eq. 3/4 (Milliron et al. 2002): D(y) = Σ ŵ_i (s_i · T_i(y))(y), visiting
 * only the terms that reach y (src/core/term_index.c). */
#include "core/box3.h"
#include "core/framework.h"
#include "core/term_index.h"

#include <math.h>
#include <string.h>

static double vw__strength(const vw_term *t, const double y[3]) {
    return t->strength_fn ? t->strength_fn(t->ctx, y) : t->strength;
}

/* One term at y in the displacement form (§3.3): the affine map E that applies (T_i, a
 * transformation field's T_i(y) (Eq. 4), or s_i · T_i for composition), the strength s left
 * to multiply by (1 after composition) and d = E(y) − y, so the term adds s · d. */
static void vw__term_at(const vw_fieldset *f, const vw_term *t, const double y[3], vw_affine *E,
                        double *s, double d[3]) {
    *s = vw__strength(t, y);
    if (t->transform_fn)
        t->transform_fn(t->ctx, y, E);
    else
        *E = t->transform;
    if (f->method == VW_SCALE_COMPOSITION && *s != 1.0)
        *E = vw_affine_scaled(E, *s, VW_SCALE_COMPOSITION), *s = 1.0;
    vw_affine_apply(E, y, d);
    for (int k = 0; k < 3; ++k)
        d[k] -= y[k];
}

/* acc += w · ((s_i · T_i)(y) − y), in that order of operations (every sum the same bits). */
static void vw__accumulate(double w, double s, const double d[3], double acc[3]) {
    for (int k = 0; k < 3; ++k)
        acc[k] += w * s * d[k];
}

/* One pass of Eq. 3 over the terms that reach y: plain weights, or (log_pass) the weights
 * rescaled by exp(−top) with top = max_j ln w_j, which gives the same ŵ_i without
 * overflow. */
typedef struct vw__sum {
    const vw_fieldset *f;
    const double *y;
    double acc[3], wsum, top;
    int log_pass, all_log; /* all_log: every visited term has a log weight */
} vw__sum;

static void vw__add_term(void *user, int i) {
    vw__sum *s = user;
    const vw_term *t = &s->f->terms[i];
    double w;
    if (s->log_pass) {
        w = exp(t->log_weight_fn(t->ctx, s->y) - s->top);
    } else {
        w = t->weight_fn ? t->weight_fn(t->ctx, s->y) : 1.0;
        s->all_log &= t->log_weight_fn != NULL;
    }
    if (!(w > 0.0)) return;
    vw_affine E;
    double strength, d[3];
    vw__term_at(s->f, t, s->y, &E, &strength, d);
    vw__accumulate(w, strength, d, s->acc);
    s->wsum += w;
}

static void vw__top_log(void *user, int i) {
    vw__sum *s = user;
    const vw_term *t = &s->f->terms[i];
    s->top = fmax(s->top, t->log_weight_fn(t->ctx, s->y));
}

static void vw__visit_all(vw__sum *s, void (*fn)(void *, int)) {
    const struct vw_term_index *x = s->f->index;
    if (!x || x->supported.prim_count == 0) { /* the common case, without callbacks' cost */
        const int *order = x ? x->everywhere : NULL;
        int n = x ? x->everywhere_count : s->f->count;
        for (int k = 0; k < n; ++k)
            fn(s, order ? order[k] : k);
        return;
    }
    vw_term_index_visit(s->f, s->y, fn, s);
}

static void vw__eq3(const vw_fieldset *f, const double y[3], double x[3]) {
    vw__sum s = {.f = f, .y = y, .all_log = 1};
    vw__visit_all(&s, vw__add_term);
    if (!(s.wsum > 0.0 && s.wsum < INFINITY) && s.all_log && f->count > 0) {
        memset(s.acc, 0, sizeof s.acc);
        s.wsum = 0.0, s.top = -INFINITY;
        vw__visit_all(&s, vw__top_log);
        if (isfinite(s.top)) {
            s.log_pass = 1;
            vw__visit_all(&s, vw__add_term);
        }
    }
    if (!(s.wsum > 0.0 && s.wsum < INFINITY)) { /* zero total weight: the identity */
        memmove(x, y, 3 * sizeof(double));
        return;
    }
    for (int k = 0; k < 3; ++k)
        x[k] = y[k] + s.acc[k] / s.wsum;
}

/* Eq. 3 and its Jacobian in one pass over the terms that reach y. With g_i = s_i (T_i(y) −
 * y), W = Σ w_i, N = Σ w_i g_i, the map is y + N / W (summed as vw__eq3 sums it, so the
 * same bits) and
 *   ∂map/∂y = I + Σ w_i s_i (A_i − I) / W + (Σ g_i ∇w_iᵀ − (N / W) (Σ ∇w_i)ᵀ) / W,
 * A_i the linear part of T_i (of s_i · T_i for composition). ok = 0 if a term reaching y has
 * a strength or transformation field or a weight without a gradient, or W is not a finite
 * positive number (the caller then differences). */
typedef struct vw__grad_sum {
    vw__sum sum;
    double M[3][3], G[3][3], grad_w[3];
    int ok;
} vw__grad_sum;

static void vw__add_term_grad(void *user, int i) {
    vw__grad_sum *g = user;
    const vw_term *t = &g->sum.f->terms[i];
    if (t->strength_fn || t->transform_fn || (t->weight_fn && !t->weight_grad_fn)) {
        g->ok = 0;
        return;
    }
    double grad[3] = {0.0, 0.0, 0.0};
    double w = t->weight_fn ? t->weight_grad_fn(t->ctx, g->sum.y, grad) : 1.0;
    for (int k = 0; k < 3; ++k)
        g->grad_w[k] += grad[k];
    if (!(w > 0.0) && grad[0] == 0.0 && grad[1] == 0.0 && grad[2] == 0.0) return;
    vw_affine E;
    double s, d[3];
    vw__term_at(g->sum.f, t, g->sum.y, &E, &s, d);
    if (w > 0.0) { /* as vw__add_term: the same sums */
        vw__accumulate(w, s, d, g->sum.acc);
        g->sum.wsum += w;
    }
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
            g->M[r][c] += w * s * (E.m[r][c] - (r == c));
            g->G[r][c] += s * d[r] * grad[c];
        }
}

static int vw__eq3_jacobian(const vw_fieldset *f, const double y[3], double x[3], double J[3][3]) {
    if (f->methods && f->methods->evaluate) return 0;
    vw__grad_sum g;
    memset(&g, 0, sizeof g);
    g.sum.f = f, g.sum.y = y, g.ok = 1;
    vw__visit_all(&g.sum, vw__add_term_grad);
    double W = g.sum.wsum;
    if (!g.ok || !(W > 0.0 && W < INFINITY)) return 0;
    for (int r = 0; r < 3; ++r) {
        x[r] = y[r] + g.sum.acc[r] / W;
        for (int c = 0; c < 3; ++c)
            J[r][c] = (r == c) + g.M[r][c] / W + (g.G[r][c] - g.sum.acc[r] / W * g.grad_w[c]) / W;
    }
    return 1;
}

void vw_fieldset_evaluate(const vw_fieldset *f, const double p[3], double out[3]) {
    if (f->methods && f->methods->evaluate) {
        double q[3] = {p[0], p[1], p[2]};
        f->methods->evaluate(f, q, out);
        return;
    }
    vw__eq3(f, p, out);
}

void vw_fieldset_evaluate_terms(const vw_fieldset *f, const double p[3], double out[3]) {
    vw__eq3(f, p, out);
}

void vw_fieldset_jacobian(const vw_fieldset *f, const double p[3], double h, double J[3][3]) {
    if (f->methods && f->methods->jacobian) {
        f->methods->jacobian(f, p, J);
        return;
    }
    double x[3];
    if (vw__eq3_jacobian(f, p, x, J)) return;
    for (int c = 0; c < 3; ++c) { /* central differences, column by column */
        double a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]}, fa[3], fb[3];
        a[c] += h, b[c] -= h;
        vw_fieldset_evaluate(f, a, fa);
        vw_fieldset_evaluate(f, b, fb);
        for (int r = 0; r < 3; ++r)
            J[r][c] = (fa[r] - fb[r]) / (2.0 * h);
    }
}

void vw_fieldset_evaluate_jacobian(const vw_fieldset *f, const double p[3], double h, double out[3],
                                   double J[3][3]) {
    if (f->methods && f->methods->evaluate_jacobian) {
        f->methods->evaluate_jacobian(f, p, out, J);
        return;
    }
    if (!(f->methods && f->methods->jacobian) && vw__eq3_jacobian(f, p, out, J)) return;
    vw_fieldset_evaluate(f, p, out);
    vw_fieldset_jacobian(f, p, h, J);
}

int vw_fieldset_as_affine(const vw_fieldset *f, vw_affine *out) {
    if (f->methods && f->methods->evaluate) return 0;
    if (f->count == 0) {
        *out = vw_affine_identity();
        return 1;
    }
    for (int i = 0; i < f->count; ++i)
        if (f->terms[i].strength_fn || f->terms[i].transform_fn || f->terms[i].has_support)
            return 0;
    int same = 1;
    for (int i = 1; i < f->count && same; ++i)
        same = memcmp(&f->terms[i].transform, &f->terms[0].transform, sizeof(vw_affine)) == 0 &&
               f->terms[i].strength == f->terms[0].strength;
    if (!same && !(f->count == 1 && f->terms[0].weight_fn == NULL)) return 0;
    *out = vw_affine_scaled(&f->terms[0].transform, f->terms[0].strength, f->method);
    return 1;
}

/* The box of term t's displacement s_i (T_i − I)(y) over the box `in` (constant terms
 * only: 0 for a strength or transformation field). */
static int vw__term_moves(const vw_fieldset *f, const vw_term *t, const vw_box3 *in,
                          vw_box3 *moves) {
    if (t->strength_fn || t->transform_fn) return 0;
    double strength = t->strength;
    vw_affine E = t->transform;
    if (f->method == VW_SCALE_COMPOSITION && strength != 1.0)
        E = vw_affine_scaled(&E, strength, VW_SCALE_COMPOSITION), strength = 1.0;
    for (int r = 0; r < 3; ++r) { /* E − I, times the strength left */
        E.m[r][r] -= 1.0;
        for (int c = 0; c < 4; ++c)
            E.m[r][c] *= strength;
    }
    *moves = vw_box3_affine_image(in, &E);
    return 1;
}

/* The range of term t's weight over the world box `in`: [1, 1] for a constant one, 0 for
 * one that may vanish or is not finite there, or 0 (no range) without weight_range_fn. */
static int vw__term_weights(const vw_term *t, const vw_box3 *in, double *wmin, double *wmax) {
    if (!t->weight_fn) {
        *wmin = *wmax = 1.0;
    } else if (!t->weight_range_fn || !t->weight_range_fn(t->ctx, in->lo, in->hi, wmin, wmax)) {
        return 0;
    }
    if (t->has_support) {
        int inside = 1, meets = 1;
        for (int q = 0; q < 3; ++q) {
            inside &= in->lo[q] >= t->support_min[q] && in->hi[q] <= t->support_max[q];
            meets &= in->hi[q] >= t->support_min[q] && in->lo[q] <= t->support_max[q];
        }
        if (!inside) *wmin = 0.0;
        if (!meets) *wmax = 0.0;
    }
    return *wmin >= 0.0 && *wmin <= *wmax && *wmax < INFINITY;
}

enum { VW_RANGE_TERMS = 64 }; /* terms whose weights bound the range; more: the hull alone */

/* The largest Σ ŵ_i x_i over weights with ŵ_i in [l_i, u_i] summing to 1 (a linear program
 * over a box cut by a plane): every ŵ_i at l_i, and what is left of 1 given to the largest
 * x_i first, each up to u_i. */
static double vw__most_weighed(int n, const double *x, const double *l, const double *u) {
    int order[VW_RANGE_TERMS];
    double total = 0.0, left = 1.0;
    for (int i = 0; i < n; ++i) { /* insertion sort, largest x first */
        int k = i;
        while (k > 0 && x[order[k - 1]] < x[i]) {
            order[k] = order[k - 1];
            --k;
        }
        order[k] = i;
        total += l[i] * x[i], left -= l[i];
    }
    for (int k = 0; k < n && left > 0.0; ++k) {
        double more = fmin(u[order[k]] - l[order[k]], left);
        total += more * x[order[k]], left -= more;
    }
    return total;
}

/* Eq. 3 in the displacement form is y + Σ ŵ_i v_i(y), v_i = s_i (T_i(y) − y), with ŵ_i ≥ 0
 * summing to 1, or y itself where no term weighs. Over a box each v_i, an affine function,
 * lies in the box V_i of its image, so D(y) − y lies in the bbox of 0 and every V_i. With
 * each weight's range [m_i, M_i] over the box, and some m_i > 0 (the identity never
 * applies), ŵ_i = w_i / (w_i + Σ_{j≠i} w_j) lies in [m_i / (m_i + Σ_{j≠i} M_j),
 * M_i / (M_i + Σ_{j≠i} m_j)], and on each axis Σ ŵ_i v_i is at most the largest Σ ŵ_i hi(V_i)
 * over such weights (and at least the smallest Σ ŵ_i lo(V_i)): tighter where one term
 * dominates. */
int vw_fieldset_range_box(const vw_fieldset *f, const double lo[3], const double hi[3],
                          double out_lo[3], double out_hi[3]) {
    if (f->methods && f->methods->evaluate) return 0;
    vw_box3 in = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    vw_box3 hull = {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}}, V[VW_RANGE_TERMS];
    double m[VW_RANGE_TERMS], M[VW_RANGE_TERMS], sum_m = 0.0, sum_M = 0.0;
    int weighed = f->count <= VW_RANGE_TERMS;
    for (int i = 0; i < f->count; ++i) {
        vw_box3 moves;
        if (!vw__term_moves(f, &f->terms[i], &in, &moves)) return 0;
        for (int q = 0; q < 3; ++q) {
            hull.lo[q] = fmin(hull.lo[q], moves.lo[q]);
            hull.hi[q] = fmax(hull.hi[q], moves.hi[q]);
        }
        if (weighed && vw__term_weights(&f->terms[i], &in, &m[i], &M[i])) {
            V[i] = moves;
            sum_m += m[i], sum_M += M[i];
        } else {
            weighed = 0;
        }
    }
    if (weighed && sum_m > 0.0) {
        double l[VW_RANGE_TERMS], u[VW_RANGE_TERMS], x[VW_RANGE_TERMS];
        for (int i = 0; i < f->count; ++i) {
            l[i] = m[i] / (m[i] + (sum_M - M[i]));
            u[i] = fmin(1.0, M[i] / (M[i] + (sum_m - m[i])));
        }
        for (int q = 0; q < 3; ++q) {
            for (int i = 0; i < f->count; ++i)
                x[i] = V[i].hi[q];
            hull.hi[q] = fmin(hull.hi[q], vw__most_weighed(f->count, x, l, u));
            for (int i = 0; i < f->count; ++i)
                x[i] = -V[i].lo[q];
            hull.lo[q] = fmax(hull.lo[q], -vw__most_weighed(f->count, x, l, u));
        }
    }
    for (int q = 0; q < 3; ++q) {
        out_lo[q] = lo[q] + hull.lo[q];
        out_hi[q] = hi[q] + hull.hi[q];
    }
    return isfinite(out_lo[0] + out_lo[1] + out_lo[2] + out_hi[0] + out_hi[1] + out_hi[2]);
}

int vw_fieldset_affine_over(const vw_fieldset *f, const double lo[3], const double hi[3],
                            vw_affine *A) {
    return f->methods && f->methods->affine_over ? f->methods->affine_over(f, lo, hi, A) : 0;
}

/* map ← post ∘ map ∘ pre */
static void vw__conjugate_map(vw_affine *map, const vw_affine *pre, const vw_affine *post) {
    vw_affine t = vw_affine_compose(map, pre);
    *map = vw_affine_compose(post, &t);
}

/* 1 if a scales and shifts each axis alone (a grid's index-to-world without a rotation) */
static int vw__axis_aligned(const vw_affine *a) {
    return a->m[0][1] == 0.0 && a->m[0][2] == 0.0 && a->m[1][0] == 0.0 && a->m[1][2] == 0.0 &&
           a->m[2][0] == 0.0 && a->m[2][1] == 0.0;
}

/* vw_affine_piece_conjugate for axis-aligned pre and post, the usual case (the fill asks
 * for every cube's pieces): the same sums as the general products without their zero
 * terms, in the same order, so the same values bit for bit. */
static void vw__conjugate_axis_aligned(vw_affine_piece *piece, const vw_affine *pre,
                                       const vw_affine *post) {
    double(*m)[4] = piece->map.m;
    for (int r = 0; r < 3; ++r) {
        double t = m[r][3] + m[r][0] * pre->m[0][3];
        t += m[r][1] * pre->m[1][3];
        t += m[r][2] * pre->m[2][3];
        for (int c = 0; c < 3; ++c)
            m[r][c] = post->m[r][r] * (m[r][c] * pre->m[c][c]);
        m[r][3] = post->m[r][3] + post->m[r][r] * t;
    }
    for (int r = 0; r < 4; ++r) {
        double *n = piece->plane[r];
        double t = n[3] + n[0] * pre->m[0][3];
        t += n[1] * pre->m[1][3];
        t += n[2] * pre->m[2][3];
        for (int c = 0; c < 3; ++c)
            n[c] *= pre->m[c][c];
        n[3] = t;
    }
}

void vw_affine_piece_conjugate(vw_affine_piece *piece, const vw_affine *pre,
                               const vw_affine *post) {
    if (vw__axis_aligned(pre) && vw__axis_aligned(post)) {
        vw__conjugate_axis_aligned(piece, pre, post);
        return;
    }
    vw__conjugate_map(&piece->map, pre, post);
    for (int r = 0; r < 4; ++r) { /* plane(pre(p)) = plane · (M p + t) + plane[3] */
        double n[4] = {0.0, 0.0, 0.0, piece->plane[r][3]};
        for (int q = 0; q < 3; ++q) {
            for (int c = 0; c < 3; ++c)
                n[c] += piece->plane[r][q] * pre->m[q][c];
            n[3] += piece->plane[r][q] * pre->m[q][3];
        }
        memcpy(piece->plane[r], n, sizeof n);
    }
}

void vw_pieces_outside_conjugate(vw_pieces_outside *outside, const vw_affine *pre,
                                 const vw_affine *post) {
    vw__conjugate_map(&outside->map, pre, post);
}

int vw_fieldset_affine_pieces(const vw_fieldset *f, const double lo[3], const double hi[3], int max,
                              vw_affine_piece *pieces, vw_pieces_outside *outside) {
    memset(outside, 0, sizeof *outside);
    return f->methods && f->methods->affine_pieces
               ? f->methods->affine_pieces(f, lo, hi, max, pieces, outside)
               : -1;
}
