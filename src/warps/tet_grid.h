/* tet_grid.h - a uniform grid of buckets over boxes (the tetrahedra of a cage), for point
 * location: the bucket holding p lists the boxes that meet it. The tets warp locates most
 * points by walking from the previous one; the points the walk cannot place are mostly
 * outside the mesh, near its boundary, where a BVH query visits many overlapping boxes.
 *
 *     vw_tet_grid g;
 *     vw_tet_grid_build(&g, lo, hi, n);           // boxes [lo[i], hi[i]]
 *     const int *list; int count = vw_tet_grid_bucket(&g, p, &list);
 *     vw_tet_grid_free(&g);
 */
#ifndef VW_TET_GRID_H
#define VW_TET_GRID_H

typedef struct vw_tet_grid {
    double lo[3], hi[3]; /* the boxes' bbox */
    double inv_cell[3];  /* buckets per world unit */
    int n[3];            /* buckets along each axis */
    int *start;          /* bucket b lists items[start[b] .. start[b + 1] − 1] */
    int *items;
} vw_tet_grid;

/* About one bucket per box. Returns 0, or -1 when out of memory (g is then empty). When
 * the boxes are so uneven that the buckets would list each more than 64 times on average,
 * the grid stays empty (and answers -1). */
int vw_tet_grid_build(vw_tet_grid *g, const double (*lo)[3], const double (*hi)[3], int n);
void vw_tet_grid_free(vw_tet_grid *g);
/* The boxes that may hold p (every one that does, in increasing order): their count and
 * *list; 0 outside the grid; -1 for an empty grid (ask another index). */
int vw_tet_grid_bucket(const vw_tet_grid *g, const double p[3], const int **list);

#endif
