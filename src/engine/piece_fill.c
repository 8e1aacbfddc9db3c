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

/* Four doubles side by side: one per plane of a piece (GCC's and Clang's vector
 * extension; two SSE2 or one AVX operation each). */
typedef double vw__4d __attribute__((vector_size(32)));

/* vw_lattice.no_piece per lattice point */
enum { VW_NO_PIECE_FOUND = 1, VW_PIECES_OUTSIDE = 2 };

/* Culls the cube's voxels that lie in the pieces' outside (vw__fill_pieces checked that
 * they show background whichever the outside's two readings holds); returns the number
 * culled. */
static int vw__cull_outside(vw_fill_ctx *c, int i, int j, int k, int s) {
    vw_lattice *l = c->l;
    int count = 0;
    for (int a = i; a < i + s && a < VW_BLOCK; ++a)
        for (int b = j; b < j + s && b < VW_BLOCK; ++b)
            for (int d = k; d < k + s && d < VW_BLOCK; ++d) {
                uint8_t *culled = &l->culled[(a * VW_BLOCK + b) * VW_BLOCK + d];
                if (l->no_piece[vw_lattice_index(a, b, d)] != VW_PIECES_OUTSIDE || *culled)
                    continue;
                *culled = 1;
                l->culled_voxels++;
                count++;
            }
    return count;
}

/* 1 if the outside's image of the box [lo, hi] misses the input: its points that lie in no
 * piece show background whichever of the outside's two readings holds, and may be culled.
 * Asked of the whole cube first, then of a leaf, a row's run or a point where the cube's
 * answer is no (a cage's outside near the content, its far side not). */
static int vw__outside_misses(const vw_fill_ctx *c, const vw_pieces_outside *outside,
                              const double lo[3], const double hi[3]) {
    if (!outside->described) return 0;
    vw_box3 box = {{lo[0], lo[1], lo[2]}, {hi[0], hi[1], hi[2]}};
    vw_box3 image = vw_box3_affine_image(&box, &outside->map);
    return vw_fill_misses_input(c, &image, 0.0);
}

/* The values of piece p's planes at y. */
static void vw__planes_at(const vw_affine_piece *p, const double y[3], double v[4]) {
    for (int r = 0; r < 4; ++r)
        v[r] =
            p->plane[r][0] * y[0] + p->plane[r][1] * y[1] + p->plane[r][2] * y[2] + p->plane[r][3];
}

/* (&, not &&: one test instead of four branches a search mispredicts) */
static int vw__inside_planes(const double v[4]) {
    return (v[0] >= 0.0) & (v[1] >= 0.0) & (v[2] >= 0.0) & (v[3] >= 0.0);
}

/* The first r of the least v[r], by selects rather than branches (which way a walk turns
 * follows no pattern): the least of each pair, then of the two. */
static int vw__most_negative(const double v[4]) {
    int a = v[1] < v[0], b = 2 + (v[3] < v[2]);
    return v[b] < v[a] ? b : a;
}

/* The piece holding y and its plane values there, or -1: a walk from `first` across the
 * plane of the most negative value (next[]: a step or two between neighbouring points;
 * up to VW_WALK_STEPS, which a walk from a far row's piece may need), then the listed
 * pieces. On -1, *near says whether y lies within VW_PIECE_SLACK of a piece. */
enum { VW_WALK_STEPS = 12 };
static int vw__piece_of(const vw_affine_piece *pc, const int *list, int n, int first,
                        const double y[3], double v[4], int *near) {
    for (int p = first, step = 0; p >= 0 && step < VW_WALK_STEPS; ++step) {
        vw__planes_at(&pc[p], y, v);
        if (vw__inside_planes(v)) return p;
        p = pc[p].next[vw__most_negative(v)];
    }
    *near = 0;
    for (int e = 0; e < n; ++e) {
        int p = list[e];
        vw__planes_at(&pc[p], y, v);
        if (vw__inside_planes(v)) return p;
        *near |= (v[0] >= -VW_PIECE_SLACK) & (v[1] >= -VW_PIECE_SLACK) & (v[2] >= -VW_PIECE_SLACK) &
                 (v[3] >= -VW_PIECE_SLACK);
    }
    return -1;
}

/* The pieces each lattice row of the cube (a, b: points (a, b, 0..s)) may meet: those
 * whose box reaches the row, so that a search visits a handful of a cube's pieces, not
 * all. Rows are listed by tiles of VW_ROW_TILE x VW_ROW_TILE (a piece's box spans many
 * rows: listing it once per tile keeps the lists short to build, at a few more pieces a
 * search may visit). */
enum { VW_ROW_TILE_LOG2 = 2 };
typedef struct vw__rows {
    int stride;       /* tiles along a side: (s >> VW_ROW_TILE_LOG2) + 1 */
    const int *start; /* tile t's pieces: items[start[t] .. start[t + 1]) */
    const int *items; /* NULL: every row may meet every piece (all[0 .. n)) */
    const int *all;
    int n;
} vw__rows;

static int vw__row_pieces(const vw__rows *rows, int a, int b, const int **list) {
    if (!rows->items) {
        *list = rows->all;
        return rows->n;
    }
    int r = (a >> VW_ROW_TILE_LOG2) * rows->stride + (b >> VW_ROW_TILE_LOG2);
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
static int vw__piece_box(const vw_affine_piece *p, vw_box3 *box) {
    double vert[4][3], centre[3], v[4];
    if (!vw__piece_vertices(p, vert)) return 0;
    for (int q = 0; q < 3; ++q)
        centre[q] = 0.25 * (vert[0][q] + vert[1][q] + vert[2][q] + vert[3][q]);
    vw__planes_at(p, centre, v);
    if (!(v[0] > 0.0 && v[1] > 0.0 && v[2] > 0.0 && v[3] > 0.0)) return 0;
    *box = vw_box3_empty();
    for (int r = 0; r < 4; ++r)
        vw_box3_grow(box, vert[r]);
    return 1;
}

/* 1 if every entry of the piece's map is finite. */
static int vw__map_finite(const vw_affine_piece *p) {
    double sum = 0.0; /* an inf or a NaN times 0 is NaN, and so is the sum */
    for (int q = 0; q < 3; ++q)
        for (int r = 0; r < 4; ++r)
            sum += p->map.m[q][r] * 0.0;
    return sum == 0.0;
}

/* Every piece's box, widened by far more than the slack of vw__piece_of moves a face;
 * 0 if some piece is not a tetrahedron or its map is not finite (vw__precull_leaves bounds
 * the leaves' images by comparisons that assume it). */
static int vw__piece_boxes(const vw_affine_piece *pc, int n, vw_box3 *box) {
    for (int p = 0; p < n; ++p) {
        if (!vw__piece_box(&pc[p], &box[p]) || !vw__map_finite(&pc[p])) return 0;
        for (int q = 0; q < 3; ++q) {
            double pad = 1e-6 * (1.0 + box[p].hi[q] - box[p].lo[q]);
            box[p].lo[q] -= pad, box[p].hi[q] += pad;
        }
    }
    return 1;
}

/* 1 if the pieces' images of the cube [lo, hi] miss the input: the box of each piece's map
 * of its box's overlap with the cube (vw_box3_grow_affine) holds every position the fill
 * would give a point of the cube in that piece. With the outside culled over the whole
 * cube too, no point of it shows anything: it is culled before any search or leaf. */
static int vw__pieces_miss_input(const vw_fill_ctx *c, const vw_affine_piece *pc,
                                 const vw_box3 *box, int n, const double lo[3],
                                 const double hi[3]) {
    vw_box3 image = vw_box3_empty();
    for (int p = 0; p < n; ++p) {
        vw_box3 part;
        int meets = 1;
        for (int q = 0; q < 3; ++q) {
            part.lo[q] = box[p].lo[q] > lo[q] ? box[p].lo[q] : lo[q];
            part.hi[q] = box[p].hi[q] < hi[q] ? box[p].hi[q] : hi[q];
            meets &= part.lo[q] <= part.hi[q];
        }
        if (meets) vw_box3_grow_affine(&image, &part, &pc[p].map);
    }
    return vw_fill_misses_input(c, &image, 0.0);
}

/* Lists each piece under the row tiles its box reaches, counting first, then filling (a
 * CSR layout). box: the pieces' boxes (vw__piece_boxes), or NULL. */
static void vw__rows_build(vw_lattice *l, const vw_box3 *box, int n, const double lo[3], int s,
                           vw__rows *rows) {
    int range[VW_PIECES_MAX][4]; /* tiles a0, a1, b0, b1 */
    int stride = (s >> VW_ROW_TILE_LOG2) + 1, total = 0, *start = l->row_start;
    *rows = (vw__rows){stride, start, NULL, l->all_pieces, n};
    if (!box) return; /* an unbounded piece: every piece in every row */
    for (int p = 0; p < n; ++p) {
        for (int q = 0; q < 2; ++q) {
            double first = ceil(box[p].lo[q] - lo[q]), last = floor(box[p].hi[q] - lo[q]);
            int a0 = first < 0.0 ? 0 : first > s ? s + 1 : (int)first;
            int a1 = last > s ? s : last < 0.0 ? -1 : (int)last;
            range[p][2 * q] = a0 > a1 ? 1 : a0 >> VW_ROW_TILE_LOG2; /* none: 1 .. 0 */
            range[p][2 * q + 1] = a0 > a1 ? 0 : a1 >> VW_ROW_TILE_LOG2;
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

/* 1 if a face of piece p on the set's boundary may meet box L: the plane of the face (its
 * plane value 0) passes within VW_PIECE_SLACK of L, a linear function's range over a box
 * being reached at the corners its gradient's signs pick. */
static int vw__boundary_meets(const vw_affine_piece *p, const vw_box3 *L) {
    for (int r = 0; r < 4; ++r) {
        if (p->next[r] != VW_PIECE_BOUNDARY) continue;
        double least = p->plane[r][3], most = p->plane[r][3];
        for (int q = 0; q < 3; ++q) {
            double g = p->plane[r][q];
            least += g * (g > 0.0 ? L->lo[q] : L->hi[q]);
            most += g * (g > 0.0 ? L->hi[q] : L->lo[q]);
        }
        if (least <= VW_PIECE_SLACK && most >= -VW_PIECE_SLACK) return 1;
    }
    return 0;
}

/* A leaf L (8³ voxels, one of the voxel loop's) that meets no face on the set's boundary
 * (vw__boundary_meets) lies in the pieces or outside them all (it is connected, and only boundary
 * faces part the two): in them if its first point is. Then every position the fill would give its
 * points lies in `image` (the pieces' maps of their parts of L); where the lattice's owner
 * says the input shows one value over that box (vw_lattice.uniform_fn), the leaf is marked
 * uniform and its points are not filled. `at`: the leaf's first lattice point; `first`: a
 * piece that meets L, where the search starts (-1: none). */
static int vw__uniform_leaf(vw_fill_ctx *c, const vw_affine_piece *pc, int n, int first,
                            const vw_box3 *L, const vw_box3 *image, const int at[3]) {
    vw_lattice *l = c->l;
    double v[4], lo[3], hi[3];
    int near;
    if (vw__piece_of(pc, l->all_pieces, n, first, L->lo, v, &near) < 0) return 0;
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

/* Leaf (la, lb, ld) of a cube whose first point is lo: e voxels a side from lo + leaf e. */
static vw_box3 vw__leaf_box(const double lo[3], const int leaf[3], int e) {
    vw_box3 L;
    for (int q = 0; q < 3; ++q)
        L.lo[q] = lo[q] + leaf[q] * e, L.hi[q] = L.lo[q] + e;
    return L;
}

/* The cube's leaves (e³ sub-cubes, e = min(s, 8)) that need no filling, found before
 * filling them: those whose points cannot show anything of the input (culled) and those
 * that show one value (vw__uniform_leaf). The box of a leaf's images holds, for each piece
 * whose box meets the leaf's, that piece's map of the overlap, and the outside's map of
 * the leaf unless the outside is culled anyway; this holds every position the fill would
 * give the leaf's points. skip[(la * nl + lb) * nl + ld] = 1 for those; returns their count. */
static int vw__precull_leaves(vw_fill_ctx *c, const vw_affine_piece *pc, const vw_box3 *box, int n,
                              const vw_pieces_outside *outside, int cull_outside,
                              const double lo[3], int ijk[3], int s, uint8_t *skip) {
    int e = s < 8 ? s : 8, nl = s / e, count = 0;
    vw_box3 image[64];
    int first[64];
    uint8_t boundary[64];
    for (int f = 0; f < nl * nl * nl; ++f)
        image[f] = vw_box3_empty(), first[f] = -1, boundary[f] = 0;
    /* piece by piece, over the leaves its box reaches: leaf l spans [lo + l e, lo + (l + 1) e]
     * along each axis (closed), so the box [b0, b1] reaches l from ceil((b0 - lo) / e) - 1 to
     * floor((b1 - lo) / e); the overlap test below is exact either way */
    for (int p = 0; p < n; ++p) {
        const vw_affine *map = &pc[p].map;
        int from[3], to[3], on_boundary = 0;
        /* The leaf's image holds the piece's map of the overlap of its box with the leaf's,
         * bounded as vw_box3_grow_affine does: coordinate q from m_q3 + Σ_r min(m_qr lo_r,
         * m_qr hi_r) to the same with max. The overlap's extent along axis r depends on the
         * leaf's index along r alone, and so does term r: the terms are found per axis and
         * index (least[r][l][q], most[r][l][q]) and each leaf sums three. The maps are
         * finite (vw__piece_boxes), so plain comparisons take the min and max. */
        double least[3][VW_BLOCK / 8][3], most[3][VW_BLOCK / 8][3];
        int meets[3][VW_BLOCK / 8];
        for (int r = 0; r < 3; ++r) {
            from[r] = (int)ceil((box[p].lo[r] - lo[r]) / e) - 1;
            to[r] = (int)floor((box[p].hi[r] - lo[r]) / e);
            from[r] = from[r] < 0 ? 0 : from[r];
            to[r] = to[r] > nl - 1 ? nl - 1 : to[r];
            for (int l = from[r]; l <= to[r]; ++l) { /* (no NaN: comparisons, not libm) */
                double leaf_lo = lo[r] + l * e, leaf_hi = leaf_lo + e;
                double part_lo = leaf_lo > box[p].lo[r] ? leaf_lo : box[p].lo[r];
                double part_hi = leaf_hi < box[p].hi[r] ? leaf_hi : box[p].hi[r];
                meets[r][l] = part_lo <= part_hi;
                for (int q = 0; q < 3; ++q) {
                    double u = map->m[q][r] * part_lo, v = map->m[q][r] * part_hi;
                    least[r][l][q] = u < v ? u : v;
                    most[r][l][q] = u < v ? v : u;
                }
            }
        }
        for (int r = 0; r < 4; ++r)
            on_boundary |= pc[p].next[r] == VW_PIECE_BOUNDARY;
        for (int la = from[0]; la <= to[0]; ++la)
            for (int lb = from[1]; lb <= to[1]; ++lb)
                for (int ld = from[2]; ld <= to[2]; ++ld) {
                    if (!(meets[0][la] & meets[1][lb] & meets[2][ld])) continue;
                    int f = (la * nl + lb) * nl + ld;
                    if (first[f] < 0) first[f] = p;
                    vw_box3 *im = &image[f];
                    for (int q = 0; q < 3; ++q) {
                        double a =
                            map->m[q][3] + least[0][la][q] + least[1][lb][q] + least[2][ld][q];
                        double b = map->m[q][3] + most[0][la][q] + most[1][lb][q] + most[2][ld][q];
                        im->lo[q] = a < im->lo[q] ? a : im->lo[q];
                        im->hi[q] = b > im->hi[q] ? b : im->hi[q];
                    }
                    if (on_boundary && !boundary[f]) {
                        vw_box3 L = vw__leaf_box(lo, (int[3]){la, lb, ld}, e);
                        boundary[f] = (uint8_t)vw__boundary_meets(&pc[p], &L);
                    }
                }
    }
    for (int la = 0; la < nl; ++la)
        for (int lb = 0; lb < nl; ++lb)
            for (int ld = 0; ld < nl; ++ld) {
                int leaf[3] = {la, lb, ld}, at[3], f = (la * nl + lb) * nl + ld;
                vw_box3 L = vw__leaf_box(lo, leaf, e);
                for (int q = 0; q < 3; ++q)
                    at[q] = ijk[q] + leaf[q] * e;
                vw_box3 in_pieces = image[f];
                if (!cull_outside && !vw__outside_misses(c, outside, L.lo, L.hi))
                    vw_box3_grow_affine(&image[f], &L, &outside->map);
                uint8_t *done = &skip[f];
                if (vw_fill_misses_input(c, &image[f], 0.0)) {
                    vw_fill_mark_culled(c, at[0], at[1], at[2], e);
                    *done = 1;
                } else if (e == 8 && !boundary[f] && c->l->uniform_fn) {
                    *done = (uint8_t)vw__uniform_leaf(c, pc, n, first[f], &L, &in_pieces, at);
                }
                count += *done;
            }
    return count;
}

/* The leaves a row (a, b) of the cube lies on, along one axis: those from first to last
 * (two where the row lies on the face between them and `closed` asks for both sides);
 * 0 if it lies on the cube's far face that an open row leaves to its neighbour. */
static int vw__row_leaves(int at, int log2e, int nl, int closed, int *first, int *last) {
    int e = 1 << log2e;
    if (!closed && at >> log2e >= nl) return 0; /* the cube's far face */
    *last = (at >> log2e) < nl ? at >> log2e : nl - 1;
    *first = closed && (at & (e - 1)) == 0 && at > 0 ? (at >> log2e) - 1 : *last;
    return 1;
}

/* The last answer of vw__row_needed and the leaves it was for: rows next to each other
 * lie on the same leaves, so most rows reuse it. */
typedef struct vw__needed_memo {
    int key[4]; /* first and last leaf along a, along b; key[0] = -1: none yet */
    uint64_t need;
} vw__needed_memo;

/* The points d of row (a, b) that a leaf that is not skipped reads, as bits: its own
 * points, and where `closed` its forward neighbours too (a Jacobian's differences), i.e.
 * the leaf's closed box. */
static uint64_t vw__row_needed(const uint8_t *skip, int log2e, int nl, int s, int closed, int a,
                               int b, vw__needed_memo *memo) {
    int key[4], e = 1 << log2e;
    if (!vw__row_leaves(a, log2e, nl, closed, &key[0], &key[1]) ||
        !vw__row_leaves(b, log2e, nl, closed, &key[2], &key[3]))
        return 0;
    if (((key[0] ^ memo->key[0]) | (key[1] ^ memo->key[1]) | (key[2] ^ memo->key[2]) |
         (key[3] ^ memo->key[3])) == 0) /* (not memcmp: a call per row) */
        return memo->need;
    uint64_t open = 0; /* bit ld: leaf ld along the row is kept by some (la, lb) */
    for (int la = key[0]; la <= key[1]; ++la)
        for (int lb = key[2]; lb <= key[3]; ++lb)
            for (int ld = 0; ld < nl; ++ld)
                if (!skip[(la * nl + lb) * nl + ld]) open |= (uint64_t)1 << ld;
    uint64_t need = 0, span = closed ? ((uint64_t)2 << e) - 1 : ((uint64_t)1 << e) - 1;
    for (int ld = 0; ld < nl; ++ld) /* leaf ld's points: e ld .. e (ld + 1), or .. - 1 */
        if (open >> ld & 1) need |= span << (ld * e);
    memcpy(memo->key, key, sizeof key);
    return memo->need = need & ((((uint64_t)1 << s) << 1) - 1);
}

/* What vw__row_span needs of a piece's planes along a row (+z, g_r = plane[r][2]): the
 * planes by coefficient (coef[c][r] = plane[r][c]); inv_g[r] = 1 / g_r (+inf where g_r = 0);
 * enter_bias[r] = 0 where the plane rises (g_r > 0) or is parallel to the row, else -inf,
 * and leave_bias[r] = 0 where it falls, else +inf, so that a plane's crossing t_r plus its
 * biases moves only the end of the interval it bounds. */
typedef struct vw__row_planes {
    vw__4d coef[4], inv_g, enter_bias, leave_bias;
} vw__row_planes;

static void vw__row_planes_of(const vw_affine_piece *p, vw__row_planes *rp) {
    for (int r = 0; r < 4; ++r) {
        double g = p->plane[r][2];
        for (int c = 0; c < 4; ++c)
            rp->coef[c][r] = p->plane[r][c];
        rp->inv_g[r] = g != 0.0 ? 1.0 / g : INFINITY;
        rp->enter_bias[r] = g >= 0.0 ? 0.0 : -INFINITY;
        rp->leave_bias[r] = g < 0.0 ? 0.0 : INFINITY;
    }
}

/* The points of a row, d = 0 .. s from y along +z, in the piece of rp (its planes' values
 * all >= 0), as bits. Each plane's value is linear in d, v_r + g_r d, so they are one
 * interval of d, cut from [0, s] at t_r = -v_r / g_r by the planes that rise (g_r > 0:
 * enter) and those that fall (leave). Without branches (the signs of g_r follow no pattern
 * a branch predictor learns), the four planes at once: a crossing biased by +-inf leaves
 * the other end as it is (a NaN from inf - inf compares false and does too). A plane
 * parallel to the row (g_r = 0, inv_g = inf) enters at t_r = -v_r inf: +inf where y lies
 * off it (v_r < 0: no point), else -inf or NaN (v_r = 0), which leave the interval as it
 * is; by arithmetic, not a branch on the sign of v_r. (Rounding may leave out a point on
 * a plane: the row's search finds it.) */
static uint64_t vw__row_span(const vw__row_planes *rp, const double y[3], int s) {
    vw__4d v = rp->coef[0] * y[0] + rp->coef[1] * y[1] + rp->coef[2] * y[2] + rp->coef[3];
    vw__4d t = -v * rp->inv_g, te = t + rp->enter_bias, tl = t + rp->leave_bias;
    double enter = 0.0, leave = s;
    for (int r = 0; r < 4; ++r) {
        enter = te[r] > enter ? te[r] : enter;
        leave = tl[r] < leave ? tl[r] : leave;
    }
    /* d from ceil(enter) to floor(leave), none if enter > leave (then ceil(enter) >
     * floor(leave)); without a branch, as the callers compute several spans at once:
     * enter (0 .. +inf) and leave (-inf .. s) clamped so that both fit an int */
    double e = enter < s + 1.0 ? enter : s + 1.0, f = leave > -1.0 ? leave : -1.0;
    int d0 = (int)e, d1 = (int)f;
    d0 += d0 < e; /* ceil (e >= 0) */
    d1 -= d1 > f; /* floor (f >= -1) */
    int width = d1 - d0 + 1;
    width = width > 0 ? width : 0;
    return ((((uint64_t)1 << width) - 1) << d0);
}

/* Fills the points `take` of the row at `at` (whose first is y) from piece p's map, stepped
 * by its z column, and notes p as their owner. */
static void vw__fill_points(vw_lattice *l, const vw_affine_piece *pc, int p, const double y[3],
                            int at, uint64_t take, int owner[]) {
    const vw_affine *map = &pc[p].map;
    double x0[3];
    vw_affine_apply(map, y, x0);
    /* in locals: the byte stores to state may alias anything, which would make the
     * compiler reload l's pointers and the map from memory at every point */
    const double b0 = x0[0], b1 = x0[1], b2 = x0[2];
    const double s0 = map->m[0][2], s1 = map->m[1][2], s2 = map->m[2][2];
    double(*pos)[3] = l->pos + at;
    uint8_t *state = l->state + at;
    while (take) { /* run by run of consecutive points (mostly one) */
        int d = __builtin_ctzll(take), end = d + __builtin_ctzll(~(take >> d));
        take &= end < 64 ? ~(uint64_t)0 << end : 0;
        for (double t = d; d < end; ++d, t += 1.0) { /* t = d: no int conversion per point */
            pos[d][0] = b0 + t * s0, pos[d][1] = b1 + t * s1, pos[d][2] = b2 + t * s2;
            state[d] = 1;
            owner[d] = p;
        }
    }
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

/* Bit d set where row[d] != 0, d < n: the points of a row that have a position (state 1 or
 * 2: a byte's two low bits), eight at a time. */
static uint64_t vw__known_bits(const uint8_t *row, int n) {
    uint64_t bits = 0;
    int d = 0;
    for (; d + 8 <= n; d += 8) {
        uint64_t w;
        memcpy(&w, row + d, sizeof w);
        w = (w | w >> 1) & 0x0101010101010101u;         /* bit 0 of byte i: row[d + i] != 0 */
        bits |= ((w * 0x0102040810204080u) >> 56) << d; /* byte i's bit 0 to bit i */
    }
    for (; d < n; ++d)
        bits |= (uint64_t)(row[d] != 0) << d;
    return bits;
}

/* The pieces that filled points of a row, tried first on the next row (most rows are
 * filled by the same few pieces as their neighbour). */
enum { VW_ROW_TAKERS = 8 };
typedef struct vw__takers {
    int piece[VW_ROW_TAKERS], n;
} vw__takers;

/* Every lattice point of the cube that a kept leaf reads (skip: NULL for every point, or
 * the leaves not filled; vw__row_needed) and that has no position yet, row by row: a row
 * meets each piece in one interval (vw__row_span), over which the piece's map steps by its
 * z column, so a point costs a multiply-add per coordinate. The previous row's pieces are
 * tried first; a point they leave is searched for (vw__piece_of, walking from the piece of
 * the point before it or of the same point in the previous row) and its piece's whole
 * interval filled. A point in no piece is the pieces' outside (culled, vw__cull_outside)
 * where the outside's image misses the input and the point is not within rounding of a
 * piece, else evaluated. */
static void vw__fill_rows(vw_fill_ctx *c, const vw_affine_piece *pc, int n, const vw__rows *rows,
                          const vw_pieces_outside *outside, int cull_outside, const double lo[3],
                          const int ijk[3], int s, const uint8_t *skip, int log2e, int nl,
                          int *any_outside) {
    vw_lattice *l = c->l;
    vw__row_planes rp[VW_PIECES_MAX];
    for (int p = 0; p < n; ++p)
        vw__row_planes_of(&pc[p], &rp[p]);
    uint64_t all = (((uint64_t)1 << s) << 1) - 1;
    vw__takers last = {{0}, 0}, first_of_plane = {{0}, 0}; /* row (a, b - 1); row (a - 1, 0) */
    int owner[VW_LATTICE], before[VW_LATTICE], first_before[VW_LATTICE]; /* the same, per point */
    for (int d = 0; d <= s; ++d)
        before[d] = first_before[d] = -1;
    vw__needed_memo memo = {{-1, -1, -1, -1}, 0};
    for (int a = 0; a <= s; ++a)
        for (int b = 0; b <= s; ++b) {
            if (b == 0) {
                last = first_of_plane;
                memcpy(before, first_before, (size_t)(s + 1) * sizeof *before);
            }
            uint64_t open =
                skip ? vw__row_needed(skip, log2e, nl, s, l->forward_neighbours, a, b, &memo) : all;
            if (!open) continue;
            int at = vw_lattice_index(ijk[0] + a, ijk[1] + b, ijk[2]);
            /* not the points known already: the 27 exact ones, a neighbour's shared face */
            open &= ~vw__known_bits(&l->state[at], s + 1);
            memset(owner, 0xff, (size_t)(s + 1) * sizeof *owner); /* -1: none */
            double y[3] = {lo[0] + a, lo[1] + b, lo[2]};
            vw__takers now = {{0}, 0};
            /* the spans, then what each takes, then the points: no branch (an interval
             * that misses the row, a run's end: both follow no pattern) waits between
             * the spans' arithmetic */
            uint64_t take[VW_ROW_TAKERS];
            for (int e = 0; e < last.n; ++e)
                take[e] = vw__row_span(&rp[last.piece[e]], y, s);
            for (int e = 0; e < last.n; ++e) { /* in order: a shared face's point to the first */
                take[e] &= open, open &= ~take[e];
                now.piece[now.n] = last.piece[e], now.n += take[e] != 0;
            }
            for (int e = 0; e < last.n; ++e)
                if (take[e]) vw__fill_points(l, pc, last.piece[e], y, at, take[e], owner);
            const int *list;
            int m = open ? vw__row_pieces(rows, a, b, &list) : 0;
            int from = now.n ? now.piece[now.n - 1] : last.n ? last.piece[0] : 0;
            while (open) {
                int d = __builtin_ctzll(open), near;
                double yd[3] = {y[0], y[1], lo[2] + d}, v[4];
                /* the walk starts at a neighbouring point's piece */
                int start = d > 0 && owner[d - 1] >= 0 ? owner[d - 1]
                            : before[d] >= 0           ? before[d]
                                                       : from;
                int p = vw__piece_of(pc, list, m, start, yd, v, &near);
                if (p >= 0) {
                    /* (d too: rounding may leave it off the interval) */
                    uint64_t got = (vw__row_span(&rp[p], y, s) | (uint64_t)1 << d) & open;
                    open &= ~got;
                    vw__fill_points(l, pc, p, y, at, got, owner);
                    if (now.n < VW_ROW_TAKERS) now.piece[now.n++] = p;
                    from = p;
                    continue;
                }
                if (!outside->described || near) { /* point d is in no piece */
                    open &= open - 1;
                    vw_fill_exact(c, ijk[0] + a, ijk[1] + b, ijk[2] + d);
                    continue;
                }
                /* the points from d on that stay in the outside: culled where their image
                 * misses the input (the whole run's, else each point's), else evaluated (no
                 * search finds them a piece) */
                int run = vw__outside_run(pc, list, m, yd, s - d);
                uint64_t out = open & ((((uint64_t)1 << run) - 1) << d);
                open &= ~out;
                double last_out[3] = {yd[0], yd[1], lo[2] + d + run - 1};
                int whole = cull_outside || vw__outside_misses(c, outside, yd, last_out);
                for (; out; out &= out - 1) {
                    int o = __builtin_ctzll(out);
                    yd[2] = lo[2] + o;
                    if (!whole && !vw__outside_misses(c, outside, yd, yd)) {
                        vw_fill_exact(c, ijk[0] + a, ijk[1] + b, ijk[2] + o);
                        continue;
                    }
                    *any_outside = 1;
                    vw_affine_apply(&outside->map, yd, l->pos[at + o]);
                    l->state[at + o] = 1;
                    l->no_piece[at + o] = VW_PIECES_OUTSIDE;
                }
            }
            last = now;
            memcpy(before, owner, (size_t)(s + 1) * sizeof *owner);
            if (b == 0) {
                first_of_plane = now;
                memcpy(first_before, owner, (size_t)(s + 1) * sizeof *owner);
            }
        }
}

/* A cube that crosses a few pieces of a piecewise-affine mapping (vw_mapping_affine_pieces:
 * a cage's tetrahedra) is filled point by point from the piece each lattice point lies in,
 * which is D there exactly: no checks, no tolerance spent. It is asked only for a cube the
 * refinement would split (its 27 exact points are known and it was not culled). Points in
 * no piece are the pieces' outside: where the mapping describes it (a cage's outside maps
 * by the identity or has no preimage) and its image of the cube, or else of the point's
 * leaf, row run or the point itself, misses the input, they show background either way and
 * are culled unevaluated (vw__outside_misses); otherwise they are evaluated, and a cube
 * with a check point neither in a piece nor culled is refined as before. Rows are filled by the
 * intervals they share with each piece (vw__fill_rows). Leaves are culled, or found of one
 * value, before they are filled (vw__precull_leaves); after, a kept leaf may still be found
 * of one value from its filled positions, not culled (docs/math.md, "Culling", "Leaves of
 * one value"). Returns 0 if the mapping cannot tell. */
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
    /* the outside shows background all over the cube (else it may over parts of it) */
    int cull_outside = vw__outside_misses(c, &outside, lo, hi);
    if (n == 0) { /* the cube lies in the outside */
        if (!cull_outside) return 0;
        vw_fill_mark_culled(c, i, j, k, s);
        return 1;
    }
    vw_box3 box[VW_PIECES_MAX];
    int bounded = vw__piece_boxes(pc, n, box);
    if (bounded && cull_outside && vw__pieces_miss_input(c, pc, box, n, lo, hi)) {
        vw_fill_mark_culled(c, i, j, k, s); /* every point shows background */
        return 1;
    }
    vw__rows rows;
    vw__rows_build(l, bounded ? box : NULL, n, lo, s, &rows);
    int p = 0, h = s / 2, near, any_outside = 0;
    for (int a = 0; a <= s; a += h)
        for (int b = 0; b <= s; b += h)
            for (int d = 0; d <= s; d += h) {
                double y[3] = {lo[0] + a, lo[1] + b, lo[2] + d};
                const int *list;
                int m = vw__row_pieces(&rows, a, b, &list);
                int q = vw__piece_of(pc, list, m, p, y, v, &near);
                uint8_t *flag = &l->no_piece[vw_lattice_index(i + a, j + b, k + d)];
                if (q >= 0) {
                    p = q;
                } else if (!near && (cull_outside || vw__outside_misses(c, &outside, y, y))) {
                    /* evaluated, but culled as outside */
                    *flag = VW_PIECES_OUTSIDE, any_outside = 1;
                } else {
                    *flag = VW_NO_PIECE_FOUND;
                    if (!evaluate_outside) return 0;
                }
            }
    /* leaves culled before they are filled (only where every position has a known box:
     * an outside left to evaluation has none) */
    int e = s < 8 ? s : 8, nl = s / e, ijk[3] = {i, j, k}, log2e = e == 8 ? 3 : e == 4 ? 2 : 1;
    uint8_t skip[64] = {0}; /* leaves culled or uniform: not filled */
    int any_skipped = bounded && (cull_outside || outside.described) &&
                      vw__precull_leaves(c, pc, box, n, &outside, cull_outside, lo, ijk, s, skip);
    const uint8_t *kept = any_skipped || !l->forward_neighbours ? skip : NULL; /* NULL: all */
    vw__fill_rows(c, pc, n, &rows, &outside, cull_outside, lo, ijk, s, kept, log2e, nl,
                  &any_outside);
    for (int la = 0; la < nl; ++la)
        for (int lb = 0; lb < nl; ++lb)
            for (int ld = 0; ld < nl; ++ld) {
                int a = i + la * e, b = j + lb * e, d = k + ld * e;
                if (skip[(la * nl + lb) * nl + ld]) continue;
                if (any_outside && vw__cull_outside(c, a, b, d, e)) continue;
                /* a leaf the pre-cull's bound of its image left (the union of boxes of the
                 * pieces' parts) may still map into one value: asked again of its filled
                 * positions (their corners' box first), which saves sampling it */
                if (e == 8) vw_fill_mark_uniform(c, a, b, d, 0, NULL);
            }
    return 1;
}
