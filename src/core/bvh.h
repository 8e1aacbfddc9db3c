/* bvh.h - a bounding-volume hierarchy over axis-aligned boxes (the core owns it; the
 * primitives only give their bounds, as in embree's user geometry).
 *
 *     vw_bvh b;
 *     vw_bvh_build(&b, lo, hi, n);             // boxes [lo[i], hi[i]]
 *     vw_bvh_query_ball(&b, c, r, visit, u);   // visit(u, i) for each box within r of c
 *     vw_bvh_free(&b);
 *
 * Nodes are public so that users can keep per-node summaries (src/warps/feature_tree.c):
 * node k covers primitives order[first .. first + count − 1], its children are
 * left and left + 1 (count > 0 marks a leaf). Node 0 is the root. */
#ifndef VW_BVH_H
#define VW_BVH_H

typedef struct vw_bvh_node {
    double lo[3], hi[3];
    int first, count; /* range in `order` (all its primitives, leaf or not) */
    int left;         /* first child; -1 for a leaf */
} vw_bvh_node;

typedef struct vw_bvh {
    vw_bvh_node *nodes;
    int node_count;
    int *order; /* primitive indices, grouped by node */
    int prim_count;
    double (*prim_lo)[3], (*prim_hi)[3]; /* copies of the primitives' boxes */
} vw_bvh;

enum { VW_BVH_LEAF_SIZE = 4, VW_BVH_MAX_DEPTH = 64 };

/* Returns 0, or -1 when out of memory (b is then empty). n may be 0. */
int vw_bvh_build(vw_bvh *b, const double (*lo)[3], const double (*hi)[3], int n);
void vw_bvh_free(vw_bvh *b);

/* A visitor: return nonzero to stop the query (which then returns that value). */
typedef int (*vw_bvh_visit_fn)(void *user, int prim);
/* Every primitive whose box holds p. */
int vw_bvh_query_point(const vw_bvh *b, const double p[3], vw_bvh_visit_fn visit, void *user);
/* Every primitive whose box lies within distance r of c. */
int vw_bvh_query_ball(const vw_bvh *b, const double c[3], double r, vw_bvh_visit_fn visit,
                      void *user);

/* Every primitive whose box meets the box [lo, hi]. */
int vw_bvh_query_box(const vw_bvh *b, const double lo[3], const double hi[3], vw_bvh_visit_fn visit,
                     void *user);

/* Squared distance from p to the box [lo, hi] (0 inside). */
double vw_box_distance2(const double lo[3], const double hi[3], const double p[3]);

#endif
