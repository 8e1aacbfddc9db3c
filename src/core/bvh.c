/* A BVH built by median splits along the longest axis of the boxes' centres: depth
 * O(log n), build O(n log n), no allocation during queries. */
#include "core/bvh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double vw_box_distance2(const double lo[3], const double hi[3], const double p[3]) {
    double d2 = 0.0;
    for (int q = 0; q < 3; ++q) { /* fmax(0, fmax(lo − p, p − hi)), without libm calls */
        double below = lo[q] - p[q], above = p[q] - hi[q];
        double gap = above > below || below != below ? above : below;
        if (!(gap > 0.0)) gap = 0.0;
        d2 += gap * gap;
    }
    return d2;
}

typedef struct vw__build {
    vw_bvh *b;
    const double (*lo)[3], (*hi)[3];
    double (*centre)[3];
    int axis; /* for the comparator */
} vw__build;

static _Thread_local const vw__build *vw__sorting;

static void vw__bounds(const vw__build *s, int first, int count, vw_bvh_node *n) {
    for (int q = 0; q < 3; ++q)
        n->lo[q] = INFINITY, n->hi[q] = -INFINITY;
    for (int i = first; i < first + count; ++i) {
        int p = s->b->order[i];
        for (int q = 0; q < 3; ++q)
            n->lo[q] = fmin(n->lo[q], s->lo[p][q]), n->hi[q] = fmax(n->hi[q], s->hi[p][q]);
    }
}

/* The build's order: the centre along the split axis, then the index (a total order
 * wherever the centres are numbers; a NaN centre falls back on the index). */
static int vw__before(const vw__build *s, int a, int b) {
    double ca = s->centre[a][s->axis], cb = s->centre[b][s->axis];
    return ca < cb || (!(ca > cb) && a < b);
}

/* vw__before as qsort's comparator, for the build in vw__sorting. */
static int vw__by_centre(const void *pa, const void *pb) {
    int a = *(const int *)pa, b = *(const int *)pb;
    return vw__before(vw__sorting, a, b) ? -1 : vw__before(vw__sorting, b, a) ? 1 : 0;
}

/* Reorders o[0 .. n) so that its first k are the k least by vw__before (quickselect,
 * Hoare's partition about a median of three): O(n) on average where a sort is
 * O(n log n). */
static void vw__select(const vw__build *s, int *o, int n, int k) {
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        int a = o[lo], b = o[lo + (hi - lo) / 2], c = o[hi], pivot;
        if (vw__before(s, a, b))
            pivot = vw__before(s, b, c) ? b : vw__before(s, a, c) ? c : a;
        else
            pivot = vw__before(s, a, c) ? a : vw__before(s, b, c) ? c : b;
        int i = lo, j = hi;
        while (i <= j) {
            while (vw__before(s, o[i], pivot))
                ++i;
            while (vw__before(s, pivot, o[j]))
                --j;
            if (i <= j) {
                int t = o[i];
                o[i++] = o[j], o[j--] = t;
            }
        }
        if (k <= j)
            hi = j;
        else if (k >= i)
            lo = i;
        else
            return;
    }
}

static int vw__is_leaf(int count, int depth) {
    return count <= VW_BVH_LEAF_SIZE || depth >= VW_BVH_MAX_DEPTH - 1;
}

/* Builds node k over order[first .. first+count−1]; children are allocated in pairs. The
 * split puts the lesser half by the longest axis first; a child that is a leaf keeps its
 * primitives sorted along it (the order a sort of the whole node would leave). */
static void vw__split(vw__build *s, int k, int first, int count, int depth) {
    vw_bvh_node *n = &s->b->nodes[k];
    n->first = first, n->count = count, n->left = -1;
    vw__bounds(s, first, count, n);
    if (vw__is_leaf(count, depth)) return;
    double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = first; i < first + count; ++i)
        for (int q = 0; q < 3; ++q) {
            double c = s->centre[s->b->order[i]][q];
            clo[q] = fmin(clo[q], c), chi[q] = fmax(chi[q], c);
        }
    int axis = 0;
    for (int q = 1; q < 3; ++q)
        if (chi[q] - clo[q] > chi[axis] - clo[axis]) axis = q;
    s->axis = axis;
    vw__sorting = s;
    int half = count / 2, left = s->b->node_count, *o = s->b->order + first;
    vw__select(s, o, count, half);
    if (vw__is_leaf(half, depth + 1)) qsort(o, (size_t)half, sizeof(int), vw__by_centre);
    if (vw__is_leaf(count - half, depth + 1))
        qsort(o + half, (size_t)(count - half), sizeof(int), vw__by_centre);
    s->b->node_count += 2;
    n->left = left;
    vw__split(s, left, first, half, depth + 1);
    vw__split(s, left + 1, first + half, count - half, depth + 1);
}

int vw_bvh_build(vw_bvh *b, const double (*lo)[3], const double (*hi)[3], int n) {
    memset(b, 0, sizeof *b);
    if (n <= 0) return 0;
    b->nodes = malloc((size_t)(2 * n) * sizeof *b->nodes); /* a binary tree: < 2n nodes */
    b->order = malloc((size_t)n * sizeof *b->order);
    b->prim_lo = malloc((size_t)n * sizeof *b->prim_lo);
    b->prim_hi = malloc((size_t)n * sizeof *b->prim_hi);
    double(*centre)[3] = malloc((size_t)n * sizeof *centre);
    if (!b->nodes || !b->order || !centre || !b->prim_lo || !b->prim_hi) {
        free(centre);
        vw_bvh_free(b);
        return -1;
    }
    for (int i = 0; i < n; ++i) {
        b->order[i] = i;
        for (int q = 0; q < 3; ++q) {
            centre[i][q] = 0.5 * (lo[i][q] + hi[i][q]);
            b->prim_lo[i][q] = lo[i][q], b->prim_hi[i][q] = hi[i][q];
        }
    }
    b->prim_count = n;
    b->node_count = 1;
    vw__build s = {b, lo, hi, centre, 0};
    vw__split(&s, 0, 0, n, 0);
    free(centre);
    return 0;
}

void vw_bvh_free(vw_bvh *b) {
    free(b->nodes);
    free(b->order);
    free(b->prim_lo);
    free(b->prim_hi);
    memset(b, 0, sizeof *b);
}

static int vw__query(const vw_bvh *b, const double c[3], double r2, vw_bvh_visit_fn visit,
                     void *user) {
    if (b->node_count == 0) return 0;
    int stack[VW_BVH_MAX_DEPTH + 1], top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const vw_bvh_node *n = &b->nodes[stack[--top]];
        if (!(vw_box_distance2(n->lo, n->hi, c) <= r2)) continue;
        if (n->left < 0) {
            for (int i = n->first; i < n->first + n->count; ++i) {
                int p = b->order[i];
                if (!(vw_box_distance2(b->prim_lo[p], b->prim_hi[p], c) <= r2)) continue;
                int rc = visit(user, p);
                if (rc) return rc;
            }
            continue;
        }
        stack[top++] = n->left + 1;
        stack[top++] = n->left;
    }
    return 0;
}

static int vw__boxes_meet(const double alo[3], const double ahi[3], const double blo[3],
                          const double bhi[3]) {
    return alo[0] <= bhi[0] && blo[0] <= ahi[0] && alo[1] <= bhi[1] && blo[1] <= ahi[1] &&
           alo[2] <= bhi[2] && blo[2] <= ahi[2];
}

int vw_bvh_query_box(const vw_bvh *b, const double lo[3], const double hi[3], vw_bvh_visit_fn visit,
                     void *user) {
    if (b->node_count == 0) return 0;
    int stack[VW_BVH_MAX_DEPTH + 1], top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const vw_bvh_node *n = &b->nodes[stack[--top]];
        if (!vw__boxes_meet(n->lo, n->hi, lo, hi)) continue;
        if (n->left < 0) {
            for (int i = n->first; i < n->first + n->count; ++i) {
                int p = b->order[i];
                if (!vw__boxes_meet(b->prim_lo[p], b->prim_hi[p], lo, hi)) continue;
                int rc = visit(user, p);
                if (rc) return rc;
            }
            continue;
        }
        stack[top++] = n->left + 1;
        stack[top++] = n->left;
    }
    return 0;
}

int vw_bvh_query_point(const vw_bvh *b, const double p[3], vw_bvh_visit_fn visit, void *user) {
    return vw__query(b, p, 0.0, visit, user);
}

int vw_bvh_query_ball(const vw_bvh *b, const double c[3], double r, vw_bvh_visit_fn visit,
                      void *user) {
    return vw__query(b, c, r * r, visit, user);
}
