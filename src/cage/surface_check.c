/* Is a surface a cage TetGen can mesh? Closed (every edge shared by exactly two triangles)
 * and without degenerate triangles. Self-intersections are TetGen's to find. */
#include "cage/cage_msg.h"
#include "cage/tetmesh.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct vw__edge {
    int a, b; /* a < b */
} vw__edge;

static int vw__by_edge(const void *pa, const void *pb) {
    const vw__edge *x = pa, *y = pb;
    if (x->a != y->a) return (x->a > y->a) - (x->a < y->a);
    return (x->b > y->b) - (x->b < y->b);
}

int vw_surface_check(const vw_surface *s, const char *path, char *msg, size_t n) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < s->point_count; ++i)
        for (int q = 0; q < 3; ++q)
            lo[q] = fmin(lo[q], s->points[i][q]), hi[q] = fmax(hi[q], s->points[i][q]);
    double size = fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2]));
    for (int t = 0; t < s->tri_count; ++t) {
        const int *c = s->tris[t];
        if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2])
            return vw_cage_say(msg, n, 2, "%s: degenerate cage: triangle %d repeats a vertex", path,
                               t);
        const double *a = s->points[c[0]], *b = s->points[c[1]], *d = s->points[c[2]];
        double u[3], v[3];
        for (int q = 0; q < 3; ++q)
            u[q] = b[q] - a[q], v[q] = d[q] - a[q];
        double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2],
               z = u[0] * v[1] - u[1] * v[0];
        if (!(sqrt(x * x + y * y + z * z) > 1e-12 * size * size))
            return vw_cage_say(msg, n, 2, "%s: degenerate cage: triangle %d has zero area", path,
                               t);
    }
    size_t ne = 3 * (size_t)s->tri_count;
    vw__edge *e = malloc(ne * sizeof *e);
    if (!e) return vw_cage_say(msg, n, 1, "%s: out of memory checking the cage", path);
    for (int t = 0; t < s->tri_count; ++t)
        for (int k = 0; k < 3; ++k) {
            int a = s->tris[t][k], b = s->tris[t][(k + 1) % 3];
            e[3 * (size_t)t + k] = (vw__edge){a < b ? a : b, a < b ? b : a};
        }
    qsort(e, ne, sizeof *e, vw__by_edge);
    int rc = 0;
    for (size_t i = 0; i < ne && !rc;) {
        size_t j = i;
        while (j < ne && e[j].a == e[i].a && e[j].b == e[i].b)
            ++j;
        if (j - i == 1)
            rc = vw_cage_say(msg, n, 2,
                             "%s: open cage: edge %d-%d belongs to one triangle only (the surface "
                             "must be closed)",
                             path, e[i].a, e[i].b);
        else if (j - i > 2)
            rc =
                vw_cage_say(msg, n, 2, "%s: non-manifold cage: edge %d-%d belongs to %zu triangles",
                            path, e[i].a, e[i].b, j - i);
        i = j;
    }
    free(e);
    return rc;
}
