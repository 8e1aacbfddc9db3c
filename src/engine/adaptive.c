#include "engine/adaptive.h"
#include "engine/lattice_fill.h"

#include "core/box3.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A cube of edge s voxels (diagonal s√3) is refined without looking at its samples when
 * the mapping says the ball around it may be sharp (vw_mapping_near_sharp: a weighting
 * field's kink, or one that changes too fast, src/core/sharpness.c). */
/* A cube that passes is interpolated from its 27 exact points (8 half-size cubes), whose
 * error for a smooth map is a quarter of the coarse interpolant's (trilinear error is
 * O(h^2)). The coarse error measured at the 19 points is compared against
 * VW_CHECK_FRACTION × tolerance, so the fine interpolant's estimated error is at most
 * VW_CHECK_FRACTION / 4 of the tolerance: a safety factor of 2 and more. */
#define VW_CHECK_FRACTION 1.0

int vw_lattice_alloc(vw_lattice *l) {
    memset(l, 0, sizeof *l);
    size_t n = (size_t)VW_LATTICE * VW_LATTICE * VW_LATTICE;
    l->pos = malloc(n * sizeof *l->pos);
    l->state = malloc(n);
    l->culled = malloc((size_t)VW_BLOCK * VW_BLOCK * VW_BLOCK);
    l->by_value = calloc((size_t)VW_BLOCK * VW_BLOCK * VW_BLOCK, 1);
    l->folded = malloc(n);
    l->eval = malloc(sizeof *l->eval);
    l->pieces = malloc(VW_PIECES_MAX * sizeof *l->pieces);
    l->no_piece = malloc(n);
    size_t rows = (size_t)VW_LATTICE * VW_LATTICE + 1;
    l->row_start = malloc(rows * sizeof *l->row_start);
    l->row_fill = malloc(rows * sizeof *l->row_fill);
    l->row_items = malloc(VW_ROW_ITEMS * sizeof *l->row_items);
    l->all_pieces = malloc(VW_PIECES_MAX * sizeof *l->all_pieces);
    if (!l->pos || !l->state || !l->culled || !l->by_value || !l->folded || !l->eval ||
        !l->pieces || !l->no_piece || !l->row_start || !l->row_fill || !l->row_items ||
        !l->all_pieces) {
        vw_lattice_free(l);
        return -1;
    }
    for (int p = 0; p < VW_PIECES_MAX; ++p)
        l->all_pieces[p] = p;
    l->forward_neighbours = 1;
    vw_stack_eval_init(l->eval);
    return 0;
}

void vw_lattice_free(vw_lattice *l) {
    free(l->pos);
    free(l->state);
    free(l->culled);
    free(l->by_value);
    free(l->folded);
    free(l->eval);
    free(l->pieces);
    free(l->no_piece);
    free(l->row_start);
    free(l->row_fill);
    free(l->row_items);
    free(l->all_pieces);
    memset(l, 0, sizeof *l);
}

/* An exact evaluation at lattice point (i, j, k); `hint` guesses it (NULL: none). */
static void vw__exact_hinted(vw_fill_ctx *c, int i, int j, int k, const double *hint) {
    int n = vw_lattice_index(i, j, k);
    if (c->l->state[n] == 2) return;
    double y[3] = {(double)c->origin[0] + i, (double)c->origin[1] + j, (double)c->origin[2] + k};
    vw_mapping_eval_ex(c->m, y, hint, c->l->pos[n], c->l->eval);
    c->l->folded[n] = c->l->eval->folded_now;
    c->l->state[n] = 2;
    c->l->evaluations++;
}

void vw_fill_exact(vw_fill_ctx *c, int i, int j, int k) {
    vw__exact_hinted(c, i, j, k, NULL);
}

/* Trilinear interpolation of the cube's 8 corners at fractional (u, v, w). */
static void vw__trilerp(const vw_fill_ctx *c, int i, int j, int k, int s, double u, double v,
                        double w, double out[3]) {
    const double(*p)[3] = (const double(*)[3])c->l->pos;
    for (int q = 0; q < 3; ++q) {
        double c00 =
            p[vw_lattice_index(i, j, k)][q] * (1 - w) + p[vw_lattice_index(i, j, k + s)][q] * w;
        double c01 = p[vw_lattice_index(i, j + s, k)][q] * (1 - w) +
                     p[vw_lattice_index(i, j + s, k + s)][q] * w;
        double c10 = p[vw_lattice_index(i + s, j, k)][q] * (1 - w) +
                     p[vw_lattice_index(i + s, j, k + s)][q] * w;
        double c11 = p[vw_lattice_index(i + s, j + s, k)][q] * (1 - w) +
                     p[vw_lattice_index(i + s, j + s, k + s)][q] * w;
        double c0 = c00 * (1 - v) + c01 * v, c1 = c10 * (1 - v) + c11 * v;
        out[q] = c0 * (1 - u) + c1 * u;
    }
}

static int vw__near_sharp(const vw_fill_ctx *c, int i, int j, int k, int s) {
    double centre[3] = {c->origin[0] + i + 0.5 * s, c->origin[1] + j + 0.5 * s,
                        c->origin[2] + k + 0.5 * s};
    return vw_mapping_near_sharp(c->m, centre, 0.5 * s * sqrt(3.0)); /* the cube's ball */
}

/* 1 if the box of mapped positions, padded by `extra`, the tolerance and the sampler's
 * reach, misses every input grid's active region. */
int vw_fill_misses_input(const vw_fill_ctx *c, const vw_box3 *box, double extra) {
    const vw_adaptive_opts *o = c->o;
    if (!o->occupancy) return 0;
    int64_t a[3], b[3];
    double pad = extra + o->tolerance + o->margin + 1.0;
    /* an empty box: every point had no preimage (NaN), so nothing of the input shows here
     * (and floor(±inf) does not fit an integer) */
    if (!(box->lo[0] <= box->hi[0] && box->lo[1] <= box->hi[1] && box->lo[2] <= box->hi[2]))
        return 1;
    for (int q = 0; q < 3; ++q) {
        if (!(box->lo[q] > -1e9 && box->hi[q] < 1e9))
            return 0; /* non-finite or absurd: let the voxel loop handle it */
        a[q] = (int64_t)floor(box->lo[q] - pad);
        b[q] = (int64_t)ceil(box->hi[q] + pad);
    }
    for (int g = 0; g < o->occupancy_count; ++g)
        if (vw_occupancy_any(o->occupancy[g], a, b)) return 0;
    return 1;
}

static int vw__cull(const vw_fill_ctx *c, int i, int j, int k, int s) {
    vw_box3 box = vw_box3_empty();
    for (int n = 0; n < 8; ++n)
        vw_box3_grow(&box, c->l->pos[vw_lattice_index(i + ((n & 1) ? s : 0), j + ((n & 2) ? s : 0),
                                                      k + ((n & 4) ? s : 0))]);
    return vw_fill_misses_input(c, &box, 0.0);
}

/* Sets the per-voxel flags (VW_BLOCK^3) of the cube's voxels in the block. */
static void vw__flag_cube(uint8_t *flags, int i, int j, int k, int s) {
    const uint64_t ones = 0x0101010101010101u; /* a leaf's row of 8 flags, one store */
    int n = (k + s > VW_BLOCK ? VW_BLOCK : k + s) - k;
    for (int a = i; a < i + s && a < VW_BLOCK; ++a)
        for (int b = j; b < j + s && b < VW_BLOCK; ++b) {
            uint8_t *row = &flags[(a * VW_BLOCK + b) * VW_BLOCK + k];
            if (n == 8)
                memcpy(row, &ones, sizeof ones);
            else
                memset(row, 1, (size_t)n);
        }
}

void vw_fill_mark_culled(vw_fill_ctx *c, int i, int j, int k, int s) {
    vw__flag_cube(c->l->culled, i, j, k, s);
    c->l->culled_voxels += (uint64_t)s * s * s;
}

/* The cube's trilinear interpolant at its lattice points (a, b, d) in 0 .. n - 1 whose state
 * is below `keep`, row by row: along each row (a, b) it is linear in d, so its two ends
 * (bilinear in the end faces) and a step give every point with three multiply-adds. */
static void vw__interpolate_points(vw_fill_ctx *c, int i, int j, int k, int s, int n, int keep) {
    double inv = 1.0 / s;
    const double(*p)[3] = (const double(*)[3])c->l->pos;
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
            int n0 = vw_lattice_index(i + a, j + b, k);
            double u = a * inv, v = b * inv, end[2][3], step[3];
            for (int e = 0; e < 2; ++e) { /* the row's ends, at d = 0 and d = s */
                int kk = k + e * s;
                for (int q = 0; q < 3; ++q) {
                    double c0 = p[vw_lattice_index(i, j, kk)][q] * (1 - v) +
                                p[vw_lattice_index(i, j + s, kk)][q] * v;
                    double c1 = p[vw_lattice_index(i + s, j, kk)][q] * (1 - v) +
                                p[vw_lattice_index(i + s, j + s, kk)][q] * v;
                    end[e][q] = c0 * (1 - u) + c1 * u;
                }
            }
            for (int q = 0; q < 3; ++q)
                step[q] = (end[1][q] - end[0][q]) * inv;
            for (int d = 0; d < n; ++d) {
                if (c->l->state[n0 + d] >= keep) continue;
                for (int q = 0; q < 3; ++q)
                    c->l->pos[n0 + d][q] = end[0][q] + d * step[q];
                c->l->state[n0 + d] = 1;
            }
        }
}

/* The cube's trilinear interpolant at every lattice point of it not yet set. */
static void vw__interpolate(vw_fill_ctx *c, int i, int j, int k, int s) {
    vw__interpolate_points(c, i, j, k, s, s + 1, 1);
}

/* A cube about to be split (sharp, or its interpolant off): it is culled at once if the
 * bbox of its 27 exact points, padded by the bbox's own largest side (a map that strays
 * farther than its samples' spread inside one cube is one the error check cannot follow
 * either), the tolerance and the sampler's reach, misses every input's active region.
 * Splitting it would only find the same emptiness voxel by voxel: a forward warp's
 * lattice border or a feature far from the volume otherwise forces exact evaluations all
 * through empty space. */
static int vw__cull_before_split(const vw_fill_ctx *c, int i, int j, int k, int s) {
    int h = s / 2;
    vw_box3 box = vw_box3_empty();
    for (int a = 0; a <= 2; ++a)
        for (int b = 0; b <= 2; ++b)
            for (int d = 0; d <= 2; ++d)
                vw_box3_grow(&box, c->l->pos[vw_lattice_index(i + a * h, j + b * h, k + d * h)]);
    double spread = 0.0;
    for (int q = 0; q < 3; ++q)
        spread = fmax(spread, box.hi[q] - box.lo[q]);
    return vw_fill_misses_input(c, &box, spread);
}

/* 1 if position p is not a number: the point has no preimage (background). */
static int vw__unplaced(const double p[3]) {
    return (p[0] != p[0]) | (p[1] != p[1]) | (p[2] != p[2]);
}

/* The leaf at (i, j, k), when the owner's uniform_fn says every grid shows one value over
 * a box holding the leaf's 512 filled positions: the voxel loop writes that value and
 * samples nothing (vw_lattice.uniform), which is what sampling at each position would
 * read. The box of the leaf's corners holds them where `corners_bound` (every position
 * follows from one affine formula, and each of its coordinates, rounded, is monotone in
 * each lattice index). Elsewhere points on a cube's faces may hold a neighbouring cube's
 * exact evaluations, so a leaf whose corners' box is uniform is scanned for the box of
 * all its positions, which is asked again. `holds` (may be NULL) is a box known to hold
 * them all (a cube filled by value: its range box), asked alone. Not where one of the
 * points folds (the voxel loop counts folded voxels; a cube filled by value has none), nor
 * where one has no preimage (NaN: that voxel is background, whatever the others read). */
void vw_fill_mark_uniform(vw_fill_ctx *c, int i, int j, int k, int corners_bound,
                          const vw_box3 *holds) {
    vw_lattice *l = c->l;
    if (!l->uniform_fn) return;
    int leaf = vw_lattice_leaf(i, j, k);
    vw_box3 box = vw_box3_empty();
    int unplaced = 0; /* a position without a preimage (vw_box3_grow would skip it) */
    if (holds)
        box = *holds;
    else
        for (int n = 0; n < 8; ++n) {
            const double *p = l->pos[vw_lattice_index(i + ((n & 1) ? 7 : 0), j + ((n & 2) ? 7 : 0),
                                                      k + ((n & 4) ? 7 : 0))];
            vw_box3_grow(&box, p);
            unplaced |= vw__unplaced(p);
        }
    if (unplaced || !l->uniform_fn(l->uniform_user, leaf, box.lo, box.hi)) return;
    if (!corners_bound && !holds) {
        int folded = 0;
        box = vw_box3_empty();
        for (int a = i; a < i + 8; ++a)
            for (int b = j; b < j + 8; ++b) {
                int at = vw_lattice_index(a, b, k);
                for (int d = 0; d < 8; ++d) {
                    const double *p = l->pos[at + d];
                    vw_box3_grow(&box, p);
                    folded |= l->folded[at + d];
                    unplaced |= vw__unplaced(p);
                }
            }
        if (folded || unplaced || !l->uniform_fn(l->uniform_user, leaf, box.lo, box.hi)) return;
    }
    l->uniform[leaf] = 1;
    memcpy(l->uniform_box[leaf][0], box.lo, sizeof box.lo);
    memcpy(l->uniform_box[leaf][1], box.hi, sizeof box.hi);
    l->uniform_leaves++;
}

/* The cube's leaves (8³ sub-cubes), filled affine or trilinear over each: a leaf's
 * positions are convex combinations of its corners', so its image lies in the hull of
 * theirs. Leaves whose corners' box misses the input are culled; the others may be
 * uniform (vw_fill_mark_uniform). A cube filled by value (`holds`, its range box) sets its own
 * points alone, not its far faces, so there the corners are the leaf's own last voxels
 * (7 on, not 8: the same hull, its trilinear fill restricted to the leaf); its exact
 * points lie in `holds`, which reads one value, so they cull as the others. Returns the
 * number culled. */
static int vw__cull_leaves(vw_fill_ctx *c, int i, int j, int k, int s, int corners_bound,
                           const vw_box3 *holds) {
    int culled = 0, reach = holds ? 7 : 8;
    for (int a = i; a < i + s; a += 8)
        for (int b = j; b < j + s; b += 8)
            for (int d = k; d < k + s; d += 8) {
                if (vw__cull(c, a, b, d, reach))
                    vw_fill_mark_culled(c, a, b, d, 8), ++culled;
                else
                    vw_fill_mark_uniform(c, a, b, d, corners_bound, holds);
            }
    return culled;
}

/* A cube over which the mapping is exactly affine (vw_mapping_affine_over: a piecewise
 * affine warp whose piece holds the whole cube) is filled from that map, with no checks
 * and no exact evaluations: where the affine fill of a whole block applies to the whole
 * block, this applies to the cubes of one piece. Returns 0 if the mapping cannot tell. */
static int vw__fill_exactly_affine(vw_fill_ctx *c, int i, int j, int k, int s) {
    if (!c->m->piecewise_affine) return 0;
    double lo[3] = {(double)c->origin[0] + i, (double)c->origin[1] + j, (double)c->origin[2] + k};
    double hi[3] = {lo[0] + s, lo[1] + s, lo[2] + s};
    vw_affine A;
    if (!vw_mapping_affine_over(c->m, lo, hi, &A)) return 0;
    vw_lattice *l = c->l;
    for (int pass = 0; pass < 2; ++pass) { /* the corners (to cull the cube), then the rest */
        int step = pass ? 1 : s;
        for (int a = 0; a <= s; a += step)
            for (int b = 0; b <= s; b += step)
                for (int d = 0; d <= s; d += step) {
                    int n = vw_lattice_index(i + a, j + b, k + d);
                    if (l->state[n]) continue;
                    double y[3] = {lo[0] + a, lo[1] + b, lo[2] + d};
                    vw_affine_apply(&A, y, l->pos[n]);
                    l->state[n] = 1;
                }
        if (pass == 0 && vw__cull(c, i, j, k, s)) {
            vw_fill_mark_culled(c, i, j, k, s);
            return 1;
        }
    }
    if (s >= 8) vw__cull_leaves(c, i, j, k, s, 0, NULL);
    return 1;
}

/* Is point n = 9a + 3b + d (a, b, d in 0 .. 2) of a cube's 27 one of its 8 corners? */
static int vw__cube_corner(int n) {
    return n / 9 % 2 == 0 && n / 3 % 3 % 2 == 0 && n % 3 % 2 == 0;
}

/* The lattice position of point n of the 27 of the cube at (i, j, k) with half edge h. */
static const double *vw__cube_pos(const vw_fill_ctx *c, int i, int j, int k, int h, int n) {
    return c->l->pos[vw_lattice_index(i + n / 9 * h, j + n / 3 % 3 * h, k + n % 3 * h)];
}

/* A cube whose voxels' values do not depend on where in its image each lands: the
 * mapping proves a box that holds the image of the whole cube (vw_mapping_range_box), and
 * there every grid reads one value, or shows nothing active (the owner's uniform_fn). The
 * exact position of each voxel and its trilinear interpolant from the corners (a convex
 * combination of exact positions) lie in that box, so both read the same values: the
 * cube is filled so, with no check and no more evaluations. The error that shows, in the
 * values, is zero whatever the positions'; the voxels are marked `by_value`. A box that
 * misses every input's active region culls the cube instead. Only where a voxel reads its
 * own point alone (no forward neighbours: no Jacobian), and not where a corner folds (the
 * voxel loop counts folded voxels) or has no preimage (NaN). */
static int vw__fill_by_value(vw_fill_ctx *c, int i, int j, int k, int s) {
    vw_lattice *l = c->l;
    if (!l->uniform_fn || l->forward_neighbours || !c->m->bounds_range) return 0;
    /* first the corners' box, which R holds (their exact positions): cheaper to ask, and
     * where it is not of one value neither is R */
    vw_box3 corners = vw_box3_empty();
    for (int n = 0; n < 8; ++n) {
        int at =
            vw_lattice_index(i + ((n & 1) ? s : 0), j + ((n & 2) ? s : 0), k + ((n & 4) ? s : 0));
        const double *p = l->pos[at];
        if (l->folded[at] || vw__unplaced(p)) return 0;
        vw_box3_grow(&corners, p);
    }
    if (!l->uniform_fn(l->uniform_user, -1, corners.lo, corners.hi)) return 0;
    double lo[3] = {(double)c->origin[0] + i, (double)c->origin[1] + j, (double)c->origin[2] + k};
    double hi[3] = {lo[0] + s, lo[1] + s, lo[2] + s};
    vw_box3 range;
    if (!vw_mapping_range_box(c->m, lo, hi, range.lo, range.hi)) return 0;
    for (int q = 0; q < 3; ++q) { /* a margin for the rounding of the bound and of D */
        range.lo[q] -= 1e-6;
        range.hi[q] += 1e-6;
    }
    if (vw_fill_misses_input(c, &range, 0.0)) {
        vw_fill_mark_culled(c, i, j, k, s);
        return 1;
    }
    if (!l->uniform_fn(l->uniform_user, -1, range.lo, range.hi)) return 0;
    if (vw__cull(c, i, j, k, s)) { /* as an accepted cube: its corners' box is the fill's */
        vw_fill_mark_culled(c, i, j, k, s);
        return 1;
    }
    /* the cube's own voxels, over what a neighbour may have interpolated there (its far
     * face, forward neighbours it does not read); the far faces stay the neighbours' */
    vw__interpolate_points(c, i, j, k, s, s, 2);
    vw__flag_cube(l->by_value, i, j, k, s);
    l->by_value_voxels += (uint64_t)s * s * s;
    if (s >= 8) vw__cull_leaves(c, i, j, k, s, 0, &range);
    return 1;
}

static void vw__refine(vw_fill_ctx *c, int i, int j, int k, int s) {
    if (s > 1 && vw__fill_exactly_affine(c, i, j, k, s)) return;
    if (s > 1 && vw__fill_by_value(c, i, j, k, s)) return;
    if (s == 1) {
        if (vw__cull(c, i, j, k, 1)) vw_fill_mark_culled(c, i, j, k, 1);
        return;
    }
    /* A cube of a piecewise-affine mapping that is sharp (a kink between its pieces: no
     * interpolant is tried) is filled from its pieces before its 27 points are evaluated,
     * which the fill would only find again; the pieces' fill culls leaf by leaf. */
    int sharp = vw__near_sharp(c, i, j, k, s), pieces_tried = 0;
    if (sharp && c->m->has_pieces) {
        if (vw_fill_pieces(c, i, j, k, s)) return;
        pieces_tried = 1;
    }
    int h = s / 2;
    /* the corners' interpolant at the 27 points (n = 9a + 3b + d), once: a forward warp's
     * Newton solve starts from it, and the error check compares the exact points with it.
     * Not at the corners themselves: they are exact already (neither reads it there). */
    double ip[27][3];
    int want_ip = c->m->solves || !sharp;
    for (int n = 0; n < 27 && want_ip; ++n)
        if (!vw__cube_corner(n))
            vw__trilerp(c, i, j, k, s, 0.5 * (n / 9), 0.5 * (n / 3 % 3), 0.5 * (n % 3), ip[n]);
        else
            memcpy(ip[n], vw__cube_pos(c, i, j, k, h, n), sizeof ip[n]);
    for (int n = 0; n < 27; ++n)
        vw__exact_hinted(c, i + n / 9 * h, j + n / 3 % 3 * h, k + n % 3 * h,
                         c->m->solves ? ip[n] : NULL);
    if (!sharp) {
        /* a point with no preimage (NaN, exact or interpolated) fails the check: an
         * interpolant across it would give its neighbours NaN, or it a position (a cube
         * wholly without preimages is culled before the split instead) */
        double err = 0.0;
        int unplaced = 0;
        for (int n = 0; n < 27; ++n) {
            if (vw__cube_corner(n)) continue;
            const double *ex = vw__cube_pos(c, i, j, k, h, n);
            double e2 = 0.0;
            for (int q = 0; q < 3; ++q)
                e2 += (ip[n][q] - ex[q]) * (ip[n][q] - ex[q]);
            err = fmax(err, e2);
            unplaced |= e2 != e2;
        }
        double tol = VW_CHECK_FRACTION * c->o->tolerance;
        if (!unplaced && sqrt(err) <= tol) {
            if (vw__cull(c, i, j, k, s)) {
                vw_fill_mark_culled(c, i, j, k, s);
                return;
            }
            for (int n = 0; n < 8; ++n)
                vw__interpolate(c, i + ((n & 1) ? h : 0), j + ((n & 2) ? h : 0),
                                k + ((n & 4) ? h : 0), h);
            /* each leaf lies in one half-size cube, over which the fill is trilinear: its
             * positions are convex combinations of its corners', so it culls exactly */
            if (h >= 8) vw__cull_leaves(c, i, j, k, s, 0, NULL);
            return;
        }
    }
    if (vw__cull_before_split(c, i, j, k, s)) {
        vw_fill_mark_culled(c, i, j, k, s);
        return;
    }
    if (!pieces_tried && vw_fill_pieces(c, i, j, k, s)) return;
    for (int n = 0; n < 8; ++n)
        vw__refine(c, i + ((n & 1) ? h : 0), j + ((n & 2) ? h : 0), k + ((n & 4) ? h : 0), h);
}

/* An affine mapping is its own trilinear interpolant: the block's lattice follows from the
 * exact positions at four corners, x(i, j, k) = x0 + i di + j dj + k dk, each step the
 * corner difference over the block. The image of any sub-cube is then the hull of its
 * corners' images, so culling goes down to single leaves (8³): a thin level-set band or a
 * sphere's edge leaves most of its blocks' leaves unsampled. */
static int vw__fill_affine(vw_fill_ctx *c) {
    vw_fill_exact(c, 0, 0, 0);
    vw_fill_exact(c, VW_BLOCK, 0, 0);
    vw_fill_exact(c, 0, VW_BLOCK, 0);
    vw_fill_exact(c, 0, 0, VW_BLOCK);
    vw_lattice *l = c->l;
    const double *x0 = l->pos[vw_lattice_index(0, 0, 0)];
    double step[3][3];
    for (int q = 0; q < 3; ++q) {
        step[0][q] = (l->pos[vw_lattice_index(VW_BLOCK, 0, 0)][q] - x0[q]) / VW_BLOCK;
        step[1][q] = (l->pos[vw_lattice_index(0, VW_BLOCK, 0)][q] - x0[q]) / VW_BLOCK;
        step[2][q] = (l->pos[vw_lattice_index(0, 0, VW_BLOCK)][q] - x0[q]) / VW_BLOCK;
    }
    for (int corner = 0; corner < 8; ++corner) {
        int i = (corner & 1) ? VW_BLOCK : 0, j = (corner & 2) ? VW_BLOCK : 0,
            k = (corner & 4) ? VW_BLOCK : 0;
        for (int q = 0; q < 3; ++q)
            l->pos[vw_lattice_index(i, j, k)][q] =
                x0[q] + i * step[0][q] + j * step[1][q] + k * step[2][q];
    }
    if (vw__cull(c, 0, 0, 0, VW_BLOCK)) {
        vw_fill_mark_culled(c, 0, 0, 0, VW_BLOCK);
        return 1;
    }
    for (int i = 0; i <= VW_BLOCK; ++i)
        for (int j = 0; j <= VW_BLOCK; ++j) {
            double row[3];
            for (int q = 0; q < 3; ++q)
                row[q] = x0[q] + i * step[0][q] + j * step[1][q];
            double(*p)[3] = &l->pos[vw_lattice_index(i, j, 0)];
            for (int k = 0; k <= VW_BLOCK; ++k)
                for (int q = 0; q < 3; ++q)
                    p[k][q] = row[q] + k * step[2][q];
        }
    return vw__cull_leaves(c, 0, 0, 0, VW_BLOCK, 1, NULL) ==
           (VW_BLOCK / 8) * (VW_BLOCK / 8) * (VW_BLOCK / 8);
}

int vw_lattice_fill(vw_lattice *l, const vw_mapping *m, const int32_t origin[3],
                    const vw_adaptive_opts *opts) {
    size_t n = (size_t)VW_LATTICE * VW_LATTICE * VW_LATTICE;
    memset(l->state, 0, n);
    memset(l->culled, 0, (size_t)VW_BLOCK * VW_BLOCK * VW_BLOCK);
    if (l->by_value_voxels != l->by_value_cleared) { /* only after a block that set some */
        memset(l->by_value, 0, (size_t)VW_BLOCK * VW_BLOCK * VW_BLOCK);
        l->by_value_cleared = l->by_value_voxels;
    }
    memset(l->folded, 0, n);
    memset(l->no_piece, 0, n);
    memset(l->uniform, 0, sizeof l->uniform);
    uint64_t culled_before = l->culled_voxels;
    vw_stack_eval_new_block(l->eval); /* the block's solutions follow from the block alone */
    vw_fill_ctx c = {l, m, origin, opts};
    if (opts->exact) {
        for (int i = 0; i <= VW_BLOCK; ++i)
            for (int j = 0; j <= VW_BLOCK; ++j)
                for (int k = 0; k <= VW_BLOCK; ++k)
                    vw_fill_exact(&c, i, j, k);
        return 0;
    }
    if (m->affine) return vw__fill_affine(&c);
    if (vw__fill_exactly_affine(&c, 0, 0, 0, VW_BLOCK))
        return l->culled_voxels - culled_before == (uint64_t)VW_BLOCK * VW_BLOCK * VW_BLOCK;
    for (int a = 0; a < 8; ++a)
        vw_fill_exact(&c, (a & 1) ? VW_BLOCK : 0, (a & 2) ? VW_BLOCK : 0, (a & 4) ? VW_BLOCK : 0);
    vw__refine(&c, 0, 0, 0, VW_BLOCK);
    return l->culled_voxels - culled_before == (uint64_t)VW_BLOCK * VW_BLOCK * VW_BLOCK;
}
