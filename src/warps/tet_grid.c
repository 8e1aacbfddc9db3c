#include "warps/tet_grid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int vw__cell(const vw_tet_grid *g, double v, int q) {
    double c = floor((v - g->lo[q]) * g->inv_cell[q]);
    return c < 0 ? 0 : c >= g->n[q] ? g->n[q] - 1 : (int)c;
}

/* the bucket at cell (x, y, z) */
static size_t vw__bucket(const vw_tet_grid *g, int x, int y, int z) {
    return ((size_t)x * (size_t)g->n[1] + (size_t)y) * (size_t)g->n[2] + (size_t)z;
}

/* the bucket range [a, b] of a box, per axis */
static void vw__range(const vw_tet_grid *g, const double lo[3], const double hi[3], int a[3],
                      int b[3]) {
    for (int q = 0; q < 3; ++q)
        a[q] = vw__cell(g, lo[q], q), b[q] = vw__cell(g, hi[q], q);
}

int vw_tet_grid_build(vw_tet_grid *g, const double (*lo)[3], const double (*hi)[3], int n) {
    memset(g, 0, sizeof *g);
    if (n <= 0) return 0;
    for (int q = 0; q < 3; ++q) {
        g->lo[q] = INFINITY, g->hi[q] = -INFINITY;
        for (int i = 0; i < n; ++i)
            g->lo[q] = fmin(g->lo[q], lo[i][q]), g->hi[q] = fmax(g->hi[q], hi[i][q]);
    }
    /* cubic buckets, about n of them (at most 2^21) */
    double ext[3], vol = 1.0, big = 0.0;
    for (int q = 0; q < 3; ++q)
        ext[q] = g->hi[q] - g->lo[q], big = fmax(big, ext[q]);
    for (int q = 0; q < 3; ++q)
        vol *= fmax(ext[q], 1e-3 * big);
    double cells = fmin((double)n, 2097152.0), side = cbrt(vol / cells);
    size_t total = 1;
    for (int q = 0; q < 3; ++q) {
        g->n[q] = side > 0 ? (int)fmin(fmax(ceil(ext[q] / side), 1.0), 128.0) : 1;
        g->inv_cell[q] = ext[q] > 0 ? g->n[q] / ext[q] : 0.0;
        total *= (size_t)g->n[q];
    }
    g->start = calloc(total + 1, sizeof *g->start);
    size_t entries = 0;
    for (int pass = 0; pass < 2 && g->start; ++pass) {
        if (pass == 1) { /* counts -> offsets; then fill, moving each offset along */
            for (size_t b = 0; b < total; ++b)
                g->start[b + 1] += g->start[b];
            entries = (size_t)g->start[total];
            if (entries > 64 * (size_t)n) { /* boxes much larger than the buckets */
                vw_tet_grid_free(g);
                return 0;
            }
            g->items = malloc((entries ? entries : 1) * sizeof *g->items);
            if (!g->items) break;
            memmove(g->start + 1, g->start, total * sizeof *g->start);
            g->start[0] = 0;
        }
        for (int i = 0; i < n; ++i) {
            int a[3], b[3];
            vw__range(g, lo[i], hi[i], a, b);
            for (int x = a[0]; x <= b[0]; ++x)
                for (int y = a[1]; y <= b[1]; ++y)
                    for (int z = a[2]; z <= b[2]; ++z) {
                        size_t c = vw__bucket(g, x, y, z);
                        if (pass == 0)
                            g->start[c + 1]++;
                        else
                            g->items[g->start[c + 1]++] = i;
                    }
        }
    }
    if (!g->start || !g->items) {
        vw_tet_grid_free(g);
        return -1;
    }
    return 0;
}

void vw_tet_grid_free(vw_tet_grid *g) {
    free(g->start);
    free(g->items);
    memset(g, 0, sizeof *g);
}

int vw_tet_grid_bucket(const vw_tet_grid *g, const double p[3], const int **list) {
    if (!g->start) return -1;
    for (int q = 0; q < 3; ++q)
        if (!(p[q] >= g->lo[q] && p[q] <= g->hi[q])) return 0;
    size_t c = vw__bucket(g, vw__cell(g, p[0], 0), vw__cell(g, p[1], 1), vw__cell(g, p[2], 2));
    *list = g->items + g->start[c];
    return g->start[c + 1] - g->start[c];
}
