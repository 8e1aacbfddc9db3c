/* The piecewise-affine fill of a lattice cube (adaptive.c asks it for a cube it would
 * split): a cage's tetrahedra, as vw_mapping_affine_pieces lists them over the cube, give
 * D exactly at every lattice point inside them; points outside every piece are culled
 * unevaluated where the mapping says what the outside is and that it shows nothing. */
#include "engine/lattice_fill.h"

#include "core/affine.h"

#include <math.h>
#include <string.h>

/* A point in no piece but within this of one (its plane values, a tetrahedron's
 * barycentric coordinates, all above -VW_PIECE_SLACK) is evaluated rather than taken for
 * the pieces' outside: the set's own location test has a slack of its own (tets: 1e-10). */
#define VW_PIECE_SLACK 1e-9

/* vw_lattice.no_piece per lattice point */
enum { VW_NO_PIECE_FOUND = 1, VW_PIECES_OUTSIDE = 2 };

/* 1 if the image of every point of the cube's lattice, in a box, misses the input: for a
 * lattice filled exactly (not interpolated), where the corners alone do not bound it. A NaN
 * point (no preimage) fails both comparisons and is left out, as vw_box3_grow does; so is
 * a point of the pieces' outside (culled on its own, vw__cull_outside). */
static int vw__cull_points(const vw_fill_ctx *c, int i, int j, int k, int s) {
    double lo0 = INFINITY, lo1 = INFINITY, lo2 = INFINITY;
    double hi0 = -INFINITY, hi1 = -INFINITY, hi2 = -INFINITY;
    for (int a = i; a <= i + s; ++a)
        for (int b = j; b <= j + s; ++b) {
            const double(*p)[3] = &c->l->pos[vw_lattice_index(a, b, k)];
            const uint8_t *outside = &c->l->no_piece[vw_lattice_index(a, b, k)];
            for (int d = 0; d <= s; ++d) { /* x < lo ? x : lo keeps lo for a NaN x */
                if (outside[d] == VW_PIECES_OUTSIDE) continue;
                double x = p[d][0], y = p[d][1], z = p[d][2];
                lo0 = x < lo0 ? x : lo0, hi0 = x > hi0 ? x : hi0;
                lo1 = y < lo1 ? y : lo1, hi1 = y > hi1 ? y : hi1;
                lo2 = z < lo2 ? z : lo2, hi2 = z > hi2 ? z : hi2;
            }
        }
    vw_box3 box = {{lo0, lo1, lo2}, {hi0, hi1, hi2}};
    return vw_fill_misses_input(c, &box, 0.0);
}

/* Culls the cube's voxels that lie in the pieces' outside (vw__fill_pieces checked that
 * they show background whichever the outside's two readings holds). */
static void vw__cull_outside(vw_fill_ctx *c, int i, int j, int k, int s) {
    vw_lattice *l = c->l;
    for (int a = i; a < i + s && a < VW_BLOCK; ++a)
        for (int b = j; b < j + s && b < VW_BLOCK; ++b)
            for (int d = k; d < k + s && d < VW_BLOCK; ++d) {
                uint8_t *culled = &l->culled[(a * VW_BLOCK + b) * VW_BLOCK + d];
                if (l->no_piece[vw_lattice_index(a, b, d)] != VW_PIECES_OUTSIDE || *culled)
                    continue;
                *culled = 1;
                l->culled_voxels++;
            }
}

/* The values of piece p's planes at y. */
static void vw__planes_at(const vw_affine_piece *p, const double y[3], double v[4]) {
    for (int r = 0; r < 4; ++r)
        v[r] =
            p->plane[r][0] * y[0] + p->plane[r][1] * y[1] + p->plane[r][2] * y[2] + p->plane[r][3];
}

static int vw__inside_planes(const double v[4]) {
    return v[0] >= 0.0 && v[1] >= 0.0 && v[2] >= 0.0 && v[3] >= 0.0;
}

/* The piece holding y and its plane values there, or -1: a walk from `first` across the
 * plane of the most negative value (next[]: a step or two between lattice neighbours),
 * then `other` (the previous row's piece, if any), then the row's pieces. On -1, *near says
 * whether y lies within VW_PIECE_SLACK of a piece. */
static int vw__piece_of(const vw_affine_piece *pc, const int *list, int n, int first, int other,
                        const double y[3], double v[4], int *near) {
    for (int p = first, step = 0; p >= 0 && step < 4; ++step) {
        vw__planes_at(&pc[p], y, v);
        if (vw__inside_planes(v)) return p;
        int worst = 0;
        for (int r = 1; r < 4; ++r)
            if (v[r] < v[worst]) worst = r;
        p = pc[p].next[worst];
    }
    if (other >= 0) {
        vw__planes_at(&pc[other], y, v);
        if (vw__inside_planes(v)) return other;
    }
    *near = 0;
    for (int e = 0; e < n; ++e) {
        int p = list[e];
        vw__planes_at(&pc[p], y, v);
        if (vw__inside_planes(v)) return p;
        *near |= v[0] >= -VW_PIECE_SLACK && v[1] >= -VW_PIECE_SLACK && v[2] >= -VW_PIECE_SLACK &&
                 v[3] >= -VW_PIECE_SLACK;
    }
    return -1;
}

/* The steps along the row (+z) from a point inside piece p (its plane values v) that
 * surely stay in it: the least v_r / -g_r over the planes that fall along z (g_r < 0),
 * less a margin far above the rounding of the stepped positions (the checks resume after
 * it), at most `left`. */
static int vw__steps_inside(const vw_affine_piece *p, const double v[4], int left) {
    double t = left;
    for (int r = 0; r < 4; ++r) {
        double g = p->plane[r][2], tr = (v[r] - VW_PIECE_SLACK) / -g;
        if (g < 0.0 && tr < t) t = tr;
    }
    return t > 0.0 ? (int)t : 0;
}

/* Entering piece p at point d of a row, at y (v: its plane values there): x = its map
 * there, step = its change per step along the row; returns the last point through which
 * it surely holds. */
static int vw__enter(const vw_affine_piece *p, const double y[3], const double v[4], int d, int s,
                     double x[3], double step[3]) {
    vw_affine_apply(&p->map, y, x);
    for (int q = 0; q < 3; ++q)
        step[q] = p->map.m[q][2];
    return d + vw__steps_inside(p, v, s - d);
}

/* How far along the row (+z) from y, a point in no piece and not near one, the row stays
 * so: the first step t >= 1 at which some piece's planes, each linear in t, could all reach
 * -VW_PIECE_SLACK (rounded down, so that no point in or near a piece is skipped), or
 * left + 1. The points before it need no search. */
static int vw__outside_run(const vw_affine_piece *pc, const int *list, int n, const double y[3],
                           int left) {
    double first = left + 1;
    for (int e = 0; e < n; ++e) {
        int p = list[e];
        double v[4], enter = 1.0, leave = INFINITY;
        vw__planes_at(&pc[p], y, v);
        for (int r = 0; r < 4 && enter <= leave; ++r) {
            double g = pc[p].plane[r][2], t = (-VW_PIECE_SLACK - v[r]) / g;
            if (g > 0.0)
                enter = fmax(enter, t);
            else if (g < 0.0)
                leave = fmin(leave, t);
            else if (v[r] < -VW_PIECE_SLACK)
                leave = -INFINITY; /* parallel to the row, and off this side of the plane */
        }
        if (enter <= leave + 1.0) first = fmin(first, fmax(1.0, floor(enter)));
    }
    return (int)first;
}

/* The pieces each lattice row of the cube (a, b: points (a, b, 0..s)) may meet: those
 * whose box reaches the row, so that a search visits a handful of a cube's pieces, not
 * all. */
typedef struct vw__rows {
    int stride;       /* s + 1 */
    const int *start; /* row r's pieces: items[start[r] .. start[r + 1]) */
    const int *items; /* NULL: every row may meet every piece (all[0 .. n)) */
    const int *all;
    int n;
} vw__rows;

static int vw__row_pieces(const vw__rows *rows, int a, int b, const int **list) {
    if (!rows->items) {
        *list = rows->all;
        return rows->n;
    }
    int r = a * rows->stride + b;
    *list = rows->items + rows->start[r];
    return rows->start[r + 1] - rows->start[r];
}

/* The vertices of the tetrahedron bounded by piece p's planes (vertex r where the other
 * three vanish): as M [v_r; 1] ∝ e_r for the planes' matrix M, [v_r; 1] is column r of
 * M⁻¹ up to a factor, so the adjugate's column r over its last entry gives v_r (one 4x4
 * adjugate from 2x2 minors, no determinant needed). 0 if a vertex lies at infinity. */
static int vw__piece_vertices(const vw_affine_piece *p, double vert[4][3]) {
    const double(*a)[4] = p->plane;
    double s0 = a[0][0] * a[1][1] - a[1][0] * a[0][1], s1 = a[0][0] * a[1][2] - a[1][0] * a[0][2];
    double s2 = a[0][0] * a[1][3] - a[1][0] * a[0][3], s3 = a[0][1] * a[1][2] - a[1][1] * a[0][2];
    double s4 = a[0][1] * a[1][3] - a[1][1] * a[0][3], s5 = a[0][2] * a[1][3] - a[1][2] * a[0][3];
    double c5 = a[2][2] * a[3][3] - a[3][2] * a[2][3], c4 = a[2][1] * a[3][3] - a[3][1] * a[2][3];
    double c3 = a[2][1] * a[3][2] - a[3][1] * a[2][2], c2 = a[2][0] * a[3][3] - a[3][0] * a[2][3];
    double c1 = a[2][0] * a[3][2] - a[3][0] * a[2][2], c0 = a[2][0] * a[3][1] - a[3][0] * a[2][1];
    double adj[4][4] = {
        /* adj[i][r]: row i, column r of the adjugate */
        {a[1][1] * c5 - a[1][2] * c4 + a[1][3] * c3, -a[0][1] * c5 + a[0][2] * c4 - a[0][3] * c3,
         a[3][1] * s5 - a[3][2] * s4 + a[3][3] * s3, -a[2][1] * s5 + a[2][2] * s4 - a[2][3] * s3},
        {-a[1][0] * c5 + a[1][2] * c2 - a[1][3] * c1, a[0][0] * c5 - a[0][2] * c2 + a[0][3] * c1,
         -a[3][0] * s5 + a[3][2] * s2 - a[3][3] * s1, a[2][0] * s5 - a[2][2] * s2 + a[2][3] * s1},
        {a[1][0] * c4 - a[1][1] * c2 + a[1][3] * c0, -a[0][0] * c4 + a[0][1] * c2 - a[0][3] * c0,
         a[3][0] * s4 - a[3][1] * s2 + a[3][3] * s0, -a[2][0] * s4 + a[2][1] * s2 - a[2][3] * s0},
        {-a[1][0] * c3 + a[1][1] * c1 - a[1][2] * c0, a[0][0] * c3 - a[0][1] * c1 + a[0][2] * c0,
         -a[3][0] * s3 + a[3][1] * s1 - a[3][2] * s0, a[2][0] * s3 - a[2][1] * s1 + a[2][2] * s0}};
    for (int r = 0; r < 4; ++r) {
        double w = adj[3][r];
        if (!(fabs(w) > 0.0)) return 0;
        for (int q = 0; q < 3; ++q)
            vert[r][q] = adj[q][r] / w;
        for (int q = 0; q < 3; ++q)
            if (!isfinite(vert[r][q])) return 0;
    }
    return 1;
}

/* The box of a piece that is a tetrahedron, from its vertices; 0 if its planes do not
 * bound one (the vertices' centroid is not inside all four: an unbounded piece, which may
 * meet every row). */
static int vw__piece_box(const vw_affine_piece *p, double lo[3], double hi[3]) {
    double vert[4][3], centre[3], v[4];
    if (!vw__piece_vertices(p, vert)) return 0;
    for (int q = 0; q < 3; ++q)
        centre[q] = 0.25 * (vert[0][q] + vert[1][q] + vert[2][q] + vert[3][q]);
    vw__planes_at(p, centre, v);
    if (!(v[0] > 0.0 && v[1] > 0.0 && v[2] > 0.0 && v[3] > 0.0)) return 0;
    for (int q = 0; q < 3; ++q) {
        lo[q] = fmin(fmin(vert[0][q], vert[1][q]), fmin(vert[2][q], vert[3][q]));
        hi[q] = fmax(fmax(vert[0][q], vert[1][q]), fmax(vert[2][q], vert[3][q]));
    }
    return 1;
}

/* Every piece's box, widened by far more than the slack of vw__piece_of moves a face;
 * 0 if some piece is not a tetrahedron. */
static int vw__piece_boxes(const vw_affine_piece *pc, int n, vw_box3 *box) {
    for (int p = 0; p < n; ++p) {
        if (!vw__piece_box(&pc[p], box[p].lo, box[p].hi)) return 0;
        for (int q = 0; q < 3; ++q) {
            double pad = 1e-6 * (1.0 + box[p].hi[q] - box[p].lo[q]);
            box[p].lo[q] -= pad, box[p].hi[q] += pad;
        }
    }
    return 1;
}

/* Lists each piece under the rows its box reaches, counting first, then filling (a CSR
 * layout). box: the pieces' boxes (vw__piece_boxes), or NULL. */
static void vw__rows_build(vw_lattice *l, const vw_box3 *box, int n, const double lo[3], int s,
                           vw__rows *rows) {
    int range[VW_PIECES_MAX][4]; /* a0, a1, b0, b1 */
    int stride = s + 1, total = 0, *start = l->row_start;
    *rows = (vw__rows){stride, start, NULL, l->all_pieces, n};
    if (!box) return; /* an unbounded piece: every piece in every row */
    for (int p = 0; p < n; ++p) {
        for (int q = 0; q < 2; ++q) {
            double first = ceil(box[p].lo[q] - lo[q]), last = floor(box[p].hi[q] - lo[q]);
            range[p][2 * q] = first < 0.0 ? 0 : first > s ? s + 1 : (int)first;
            range[p][2 * q + 1] = last > s ? s : last < 0.0 ? -1 : (int)last;
        }
        int rows_a = range[p][1] - range[p][0] + 1, rows_b = range[p][3] - range[p][2] + 1;
        if (rows_a > 0 && rows_b > 0) total += rows_a * rows_b;
        if (total > VW_ROW_ITEMS) return;
    }
    memset(start, 0, (size_t)(stride * stride + 1) * sizeof *start);
    for (int p = 0; p < n; ++p)
        for (int a = range[p][0]; a <= range[p][1]; ++a)
            for (int b = range[p][2]; b <= range[p][3]; ++b)
                start[a * stride + b + 1]++;
    for (int r = 0; r < stride * stride; ++r)
        start[r + 1] += start[r];
    int *fill = l->row_fill;
    memcpy(fill, start, (size_t)(stride * stride) * sizeof *fill);
    for (int p = 0; p < n; ++p)
        for (int a = range[p][0]; a <= range[p][1]; ++a)
            for (int b = range[p][2]; b <= range[p][3]; ++b)
                l->row_items[fill[a * stride + b]++] = p;
    rows->items = l->row_items;
}

static int vw__on_boundary(const vw_affine_piece *p) {
    return p->next[0] == VW_PIECE_BOUNDARY || p->next[1] == VW_PIECE_BOUNDARY ||
           p->next[2] == VW_PIECE_BOUNDARY || p->next[3] == VW_PIECE_BOUNDARY;
}

/* A leaf L (8³ voxels, one of the voxel loop's) that meets no piece on the set's boundary
 * lies in the pieces or outside them all (it is connected, and only boundary faces part
 * the two): in them if its first point is. Then every position the fill would give its
 * points lies in `image` (the pieces' maps of their parts of L); where the lattice's owner
 * says the input shows one value over that box (vw_lattice.uniform_fn), the leaf is marked
 * uniform and its points are not filled. `at`: the leaf's first lattice point. */
static int vw__uniform_leaf(vw_fill_ctx *c, const vw_affine_piece *pc, int n, const vw_box3 *L,
                            const vw_box3 *image, const int at[3]) {
    vw_lattice *l = c->l;
    double v[4], lo[3], hi[3];
    int near;
    if (vw__piece_of(pc, l->all_pieces, n, 0, -1, L->lo, v, &near) < 0) return 0;
    for (int q = 0; q < 3; ++q) { /* the fill's steps round: a margin far above that */
        double pad = 1e-7 * (1.0 + fabs(image->lo[q]) + fabs(image->hi[q]));
        lo[q] = image->lo[q] - pad, hi[q] = image->hi[q] + pad;
    }
    int leaf = vw_lattice_leaf(at[0], at[1], at[2]);
    if (!l->uniform_fn(l->uniform_user, leaf, lo, hi)) return 0;
    l->uniform[leaf] = 1;
    memcpy(l->uniform_box[leaf][0], lo, sizeof lo);
    memcpy(l->uniform_box[leaf][1], hi, sizeof hi);
    l->uniform_leaves++;
    return 1;
}

/* The cube's leaves (e³ sub-cubes, e = min(s, 8)) that need no filling, found before
 * filling them: those whose points cannot show anything of the input (culled) and those
 * that show one value (vw__uniform_leaf). The box of a leaf's images holds, for each piece
 * whose box meets the leaf's, that piece's map of the overlap, and the outside's map of
 * the leaf unless the outside is culled anyway; this holds every position the fill would
 * give the leaf's points, so it culls no more than vw__cull_points would after filling.
 * skip[(la * nl + lb) * nl + ld] = 1 for those; returns their count. */
static int vw__precull_leaves(vw_fill_ctx *c, const vw_affine_piece *pc, const vw_box3 *box, int n,
                              const vw_pieces_outside *outside, int cull_outside,
                              const double lo[3], int ijk[3], int s, uint8_t *skip) {
    int e = s < 8 ? s : 8, nl = s / e, count = 0;
    for (int la = 0; la < nl; ++la)
        for (int lb = 0; lb < nl; ++lb)
            for (int ld = 0; ld < nl; ++ld) {
                int leaf[3] = {la, lb, ld}, at[3], boundary = 0;
                vw_box3 L, image = vw_box3_empty();
                for (int q = 0; q < 3; ++q) {
                    L.lo[q] = lo[q] + leaf[q] * e, L.hi[q] = L.lo[q] + e;
                    at[q] = ijk[q] + leaf[q] * e;
                }
                for (int p = 0; p < n; ++p) {
                    vw_box3 part;
                    int meets = 1;
                    for (int q = 0; q < 3; ++q) { /* (no NaN: comparisons, not libm) */
                        part.lo[q] = L.lo[q] > box[p].lo[q] ? L.lo[q] : box[p].lo[q];
                        part.hi[q] = L.hi[q] < box[p].hi[q] ? L.hi[q] : box[p].hi[q];
                        meets &= part.lo[q] <= part.hi[q];
                    }
                    if (!meets) continue;
                    vw_box3_grow_affine(&image, &part, &pc[p].map);
                    boundary |= vw__on_boundary(&pc[p]);
                }
                vw_box3 in_pieces = image;
                if (!cull_outside) vw_box3_grow_affine(&image, &L, &outside->map);
                uint8_t *done = &skip[(la * nl + lb) * nl + ld];
                if (vw_fill_misses_input(c, &image, 0.0)) {
                    vw_fill_mark_culled(c, at[0], at[1], at[2], e);
                    *done = 1;
                } else if (e == 8 && !boundary && c->l->uniform_fn) {
                    *done = (uint8_t)vw__uniform_leaf(c, pc, n, &L, &in_pieces, at);
                }
                count += *done;
            }
    return count;
}

/* The points d of row (a, b) that lie in the closed box of a leaf that is not skipped (a
 * voxel reads its own point and, for a Jacobian, its forward neighbours), as bits. */
static uint64_t vw__row_needed(const uint8_t *skip, int log2e, int nl, int s, int a, int b) {
    int first[2], last[2], at[2] = {a, b}, e = 1 << log2e;
    for (int q = 0; q < 2; ++q) {
        last[q] = (at[q] >> log2e) < nl ? at[q] >> log2e : nl - 1;
        first[q] = (at[q] & (e - 1)) == 0 && at[q] > 0 ? (at[q] >> log2e) - 1 : last[q];
    }
    uint64_t open = 0; /* bit ld: leaf ld along the row is kept by some (la, lb) */
    for (int la = first[0]; la <= last[0]; ++la)
        for (int lb = first[1]; lb <= last[1]; ++lb)
            for (int ld = 0; ld < nl; ++ld)
                if (!skip[(la * nl + lb) * nl + ld]) open |= (uint64_t)1 << ld;
    uint64_t need = 0;
    for (int ld = 0; ld < nl; ++ld) /* leaf ld's closed range of points: e ld .. e (ld + 1) */
        if (open >> ld & 1) need |= (((uint64_t)2 << e) - 1) << (ld * e);
    return need & ((((uint64_t)1 << s) << 1) - 1);
}

/* A cube that crosses a few pieces of a piecewise-affine mapping (vw_mapping_affine_pieces:
 * a cage's tetrahedra) is filled point by point from the piece each lattice point lies in,
 * which is D there exactly: no checks, no tolerance spent. It is asked only for a cube the
 * refinement would split (its 27 exact points are known and it was not culled). Points in
 * no piece are the pieces' outside: where the mapping describes it (a cage's outside maps
 * by the identity or has no preimage) and the cube's image under it misses the input, they
 * show background either way and are culled unevaluated; otherwise they are evaluated, and
 * a cube whose 27 points leave the pieces is refined as before. Along each row of the
 * lattice the position steps by constant increments while the piece holds (its planes are
 * checked only where it may end).
 * The cube (or each of its 8³ leaves) is culled from the box of all its points in pieces,
 * as the lattice between its corners is not affine. Returns 0 if the mapping cannot tell. */
int vw_fill_pieces(vw_fill_ctx *c, int i, int j, int k, int s) {
    vw_lattice *l = c->l;
    if (!c->m->has_pieces || s <= 2) return 0; /* a 2-cube's points are its 27 */
    /* Points in no piece whose outside is not culled are evaluated one by one in a 4-cube
     * (refined, it would evaluate all its 125 points); a larger cube is refined, where
     * the outside may be interpolated over whole sub-cubes. */
    int evaluate_outside = s <= 4;
    for (int n = 0; n < 8 && !evaluate_outside; ++n) /* a corner a larger cube found in no piece */
        if (l->no_piece[vw_lattice_index(i + ((n & 1) ? s : 0), j + ((n & 2) ? s : 0),
                                         k + ((n & 4) ? s : 0))] == VW_NO_PIECE_FOUND)
            return 0;
    double lo[3] = {(double)c->origin[0] + i, (double)c->origin[1] + j, (double)c->origin[2] + k};
    double hi[3] = {lo[0] + s, lo[1] + s, lo[2] + s}, v[4];
    vw_affine_piece *pc = l->pieces;
    vw_pieces_outside outside;
    int n = vw_mapping_affine_pieces(c->m, lo, hi, VW_PIECES_MAX, pc, &outside);
    if (n < 0) return 0;
    int cull_outside = 0; /* the outside shows background all over the cube */
    if (outside.described) {
        vw_box3 cube = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}}, image = vw_box3_empty();
        vw_box3_grow_affine(&image, &cube, &outside.map);
        cull_outside = vw_fill_misses_input(c, &image, 0.0);
    }
    if (n == 0) { /* the cube lies in the outside */
        if (!cull_outside) return 0;
        vw_fill_mark_culled(c, i, j, k, s);
        return 1;
    }
    vw_box3 box[VW_PIECES_MAX];
    const int *list = l->all_pieces; /* the 27 checks search every piece: a cube that fails */
    int p = 0, h = s / 2, near, any_outside = 0; /* them needs no boxes and row lists */
    for (int a = 0; a <= s; a += h)
        for (int b = 0; b <= s; b += h)
            for (int d = 0; d <= s; d += h) {
                double y[3] = {lo[0] + a, lo[1] + b, lo[2] + d};
                int q = vw__piece_of(pc, list, n, p < 0 ? 0 : p, -1, y, v, &near);
                uint8_t *flag = &l->no_piece[vw_lattice_index(i + a, j + b, k + d)];
                if (q >= 0) {
                    p = q;
                } else if (cull_outside && !near) { /* evaluated, but culled as outside */
                    *flag = VW_PIECES_OUTSIDE, any_outside = 1;
                } else {
                    *flag = VW_NO_PIECE_FOUND;
                    if (!evaluate_outside) return 0;
                }
            }
    int bounded = vw__piece_boxes(pc, n, box);
    vw__rows rows;
    vw__rows_build(l, bounded ? box : NULL, n, lo, s, &rows);
    /* leaves culled before they are filled (only where every position has a known box:
     * an outside left to evaluation has none) */
    int e = s < 8 ? s : 8, nl = s / e, ijk[3] = {i, j, k}, log2e = e == 8 ? 3 : e == 4 ? 2 : 1;
    uint8_t skip[64] = {0}; /* leaves culled or uniform: not filled */
    int any_skipped = bounded && (cull_outside || outside.described) &&
                      vw__precull_leaves(c, pc, box, n, &outside, cull_outside, lo, ijk, s, skip);
    int row[VW_LATTICE];       /* the piece of each point of the previous row (-1: none), a hint */
    int first_row[VW_LATTICE]; /* the same for row (a - 1, 0): the hint where b is 0 */
    for (int d = 0; d <= s; ++d)
        row[d] = first_row[d] = -1;
    for (int a = 0; a <= s; ++a)
        for (int b = 0; b <= s; ++b) {
            if (b == 1) memcpy(first_row, row, (size_t)(s + 1) * sizeof *row);
            uint64_t need = any_skipped ? vw__row_needed(skip, log2e, nl, s, a, b) : ~(uint64_t)0;
            if (!need) continue; /* the row lies in skipped leaves (need has no bit past s) */
            int d = __builtin_ctzll(need);
            double y[3] = {lo[0] + a, lo[1] + b, lo[2] + d}, x[3];
            int m = vw__row_pieces(&rows, a, b, &list), hint = b ? row[d] : first_row[d];
            p = vw__piece_of(pc, list, m, hint >= 0 ? hint : p < 0 ? 0 : p, -1, y, v, &near);
            double step[3] = {0.0, 0.0, 0.0};
            int sure =
                p >= 0 ? vw__enter(&pc[p], y, v, d, s, x, step) : -1; /* p holds through it */
            int outside_to = p < 0 && !near ? d + vw__outside_run(pc, list, m, y, s - d) : 0;
            for (;;) {
                int at = vw_lattice_index(i + a, j + b, k + d);
                row[d] = p;
                if (!l->state[at]) {
                    if (p >= 0) {
                        l->pos[at][0] = x[0], l->pos[at][1] = x[1], l->pos[at][2] = x[2];
                        l->state[at] = 1;
                    } else if (cull_outside && !near) {
                        vw_affine_apply(&outside.map, y, l->pos[at]);
                        l->state[at] = 1;
                        l->no_piece[at] = VW_PIECES_OUTSIDE;
                        any_outside = 1;
                    } else {
                        vw_fill_exact(c, i + a, j + b, k + d);
                    }
                }
                if (++d > s) break;
                if (!(need >> d & 1)) { /* into skipped leaves: jump */
                    if (!(need >> d)) break;
                    d += __builtin_ctzll(need >> d);
                    y[2] = lo[2] + d;
                    p = vw__piece_of(pc, list, m,
                                     row[d] >= 0 ? row[d]
                                     : p >= 0    ? p
                                                 : 0,
                                     p, y, v, &near);
                    if (p >= 0)
                        sure = vw__enter(&pc[p], y, v, d, s, x, step);
                    else if (!near)
                        outside_to = d + vw__outside_run(pc, list, m, y, s - d);
                    continue;
                }
                y[2] = lo[2] + d;
                if (p >= 0) { /* one step along the row, in the same piece while it holds */
                    /* (the step is the map's z column, read once per piece: stores to the
                     * lattice could alias it) */
                    x[0] += step[0], x[1] += step[1], x[2] += step[2];
                    if (d <= sure) continue;
                    vw__planes_at(&pc[p], y, v);
                    if (vw__inside_planes(v)) {
                        sure = d + vw__steps_inside(&pc[p], v, s - d);
                        continue;
                    }
                    int worst = 0; /* the walk starts across the plane the step left by */
                    for (int r = 1; r < 4; ++r)
                        if (v[r] < v[worst]) worst = r;
                    if (pc[p].next[worst] >= 0) p = pc[p].next[worst];
                }
                if (d < outside_to) { /* still in the outside run: no search */
                    p = -1, near = 0;
                    continue;
                }
                p = vw__piece_of(pc, list, m, p >= 0 ? p : 0, row[d], y, v, &near);
                if (p >= 0)
                    sure = vw__enter(&pc[p], y, v, d, s, x, step);
                else if (!near)
                    outside_to = d + vw__outside_run(pc, list, m, y, s - d);
            }
        }
    for (int la = 0; la < nl; ++la)
        for (int lb = 0; lb < nl; ++lb)
            for (int ld = 0; ld < nl; ++ld) {
                int a = i + la * e, b = j + lb * e, d = k + ld * e;
                if (skip[(la * nl + lb) * nl + ld]) continue;
                if (vw__cull_points(c, a, b, d, e))
                    vw_fill_mark_culled(c, a, b, d, e);
                else if (any_outside)
                    vw__cull_outside(c, a, b, d, e);
            }
    return 1;
}
