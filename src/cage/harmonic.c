/* The harmonic extension of the cage's deformation to the points TetGen added inside it.
 *
 * Each coordinate u of the deformed position minimises the Dirichlet energy ½∫|∇u|² over
 * the piecewise-linear functions on the rest mesh with the given points fixed: the linear
 * finite-element Laplacian, K_ab = Σ_τ vol(τ) ∇λ_a·∇λ_b (the 3-D cotangent weights), and
 * K_II u_I = −K_IB u_B for the free points I. K_II is symmetric positive definite (every
 * free point is joined to a fixed one through the mesh), so Jacobi-preconditioned
 * conjugate gradients solve it. Because K annihilates linear functions, an affine cage
 * deformation gives exactly the affine positions (to the solver's tolerance). */
#include "cage/cage_msg.h"
#include "cage/tetmesh.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Gradients of the barycentric coordinates of tetrahedron (p0..p3) and its volume. */
static double vw__gradients(const double *p[4], double g[4][3]) {
    double e[3][3], inv[3][3];
    for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q)
            e[r][q] = p[r + 1][q] - p[0][q]; /* row r: edge p_{r+1} − p0 */
    double det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                 e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                 e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
    /* λ_{r+1}(x) = row r of E⁻ᵀ... : ∇λ_{r+1} = column r of E⁻¹ where E has the edges as rows */
    inv[0][0] = (e[1][1] * e[2][2] - e[1][2] * e[2][1]) / det;
    inv[0][1] = (e[0][2] * e[2][1] - e[0][1] * e[2][2]) / det;
    inv[0][2] = (e[0][1] * e[1][2] - e[0][2] * e[1][1]) / det;
    inv[1][0] = (e[1][2] * e[2][0] - e[1][0] * e[2][2]) / det;
    inv[1][1] = (e[0][0] * e[2][2] - e[0][2] * e[2][0]) / det;
    inv[1][2] = (e[0][2] * e[1][0] - e[0][0] * e[1][2]) / det;
    inv[2][0] = (e[1][0] * e[2][1] - e[1][1] * e[2][0]) / det;
    inv[2][1] = (e[0][1] * e[2][0] - e[0][0] * e[2][1]) / det;
    inv[2][2] = (e[0][0] * e[1][1] - e[0][1] * e[1][0]) / det;
    for (int q = 0; q < 3; ++q) {
        g[0][q] = 0.0;
        for (int r = 0; r < 3; ++r) {
            g[r + 1][q] = inv[q][r];
            g[0][q] -= inv[q][r];
        }
    }
    return fabs(det) / 6.0;
}

/* CSR matrix over the free points, with the coupling to fixed points kept apart as a
 * right-hand side. */
typedef struct vw__entry {
    int row, col;
    double v;
} vw__entry;

/* Sorts the entries by row, then column, keeping the order of equal ones (so duplicates
 * are summed in the order the tetrahedra gave them): counted into rows, then each row's
 * few dozen entries by insertion. -1 if out of memory. */
static int vw__sort_entries(vw__entry *e, int ne, int rows) {
    int *next = calloc((size_t)rows + 1, sizeof *next);
    vw__entry *by_row = malloc((size_t)(ne ? ne : 1) * sizeof *by_row);
    if (!next || !by_row) {
        free(next), free(by_row);
        return -1;
    }
    for (int k = 0; k < ne; ++k)
        next[e[k].row + 1]++;
    for (int r = 0; r < rows; ++r)
        next[r + 1] += next[r];
    for (int k = 0; k < ne; ++k)
        by_row[next[e[k].row]++] = e[k]; /* next[r]: the end of row r, then */
    for (int r = 0, first = 0; r < rows; first = next[r++])
        for (int k = first + 1; k < next[r]; ++k) {
            vw__entry t = by_row[k];
            int j = k;
            for (; j > first && by_row[j - 1].col > t.col; --j)
                by_row[j] = by_row[j - 1];
            by_row[j] = t;
        }
    memcpy(e, by_row, (size_t)ne * sizeof *e);
    free(next), free(by_row);
    return 0;
}

typedef struct vw__csr {
    int n;
    int *start, *col;
    double *v, *diag;
} vw__csr;

static void vw__mul(const vw__csr *A, const double *x, double *y) {
    for (int i = 0; i < A->n; ++i) {
        double s = 0.0;
        for (int k = A->start[i]; k < A->start[i + 1]; ++k)
            s += A->v[k] * x[A->col[k]];
        y[i] = s;
    }
}

static double vw__dot(const double *a, const double *b, int n) {
    double s = 0.0;
    for (int i = 0; i < n; ++i)
        s += a[i] * b[i];
    return s;
}

/* Solves A x = b (x holds the start); returns the iterations or -1. */
static int vw__cg(const vw__csr *A, const double *b, double *x, double *work) {
    int n = A->n;
    double *r = work, *z = work + n, *p = work + 2 * n, *q = work + 3 * n;
    vw__mul(A, x, q);
    for (int i = 0; i < n; ++i)
        r[i] = b[i] - q[i], z[i] = r[i] / A->diag[i], p[i] = z[i];
    double bn = sqrt(vw__dot(b, b, n)), rz = vw__dot(r, z, n);
    double stop = 1e-13 * (bn > 0.0 ? bn : 1.0);
    int max_it = 10 * n + 100;
    for (int it = 0; it < max_it; ++it) {
        if (sqrt(vw__dot(r, r, n)) <= stop) return it;
        vw__mul(A, p, q);
        double pq = vw__dot(p, q, n);
        if (!(pq > 0.0)) return -1;
        double alpha = rz / pq;
        for (int i = 0; i < n; ++i)
            x[i] += alpha * p[i], r[i] -= alpha * q[i], z[i] = r[i] / A->diag[i];
        double rz2 = vw__dot(r, z, n);
        for (int i = 0; i < n; ++i)
            p[i] = z[i] + rz2 / rz * p[i];
        rz = rz2;
    }
    return sqrt(vw__dot(r, r, n)) <= 1e3 * stop ? max_it : -1;
}

int vw_cage_harmonic(vw_tetmesh *m, char *msg, size_t n) {
    int nfree = m->point_count - m->given_count, g0 = m->given_count;
    if (nfree <= 0) return 0;
    size_t cap = 16 * (size_t)m->tet_count;
    vw__entry *e = malloc(cap * sizeof *e);
    double *rhs = calloc(3 * (size_t)nfree, sizeof *rhs);
    int ne = 0;
    if (!e || !rhs) {
        free(e), free(rhs);
        return vw_cage_say(msg, n, 1, "out of memory for the harmonic solve");
    }
    for (int t = 0; t < m->tet_count; ++t) {
        const int *c = m->tets[t];
        const double *p[4] = {m->rest[c[0]], m->rest[c[1]], m->rest[c[2]], m->rest[c[3]]};
        double g[4][3];
        double vol = vw__gradients(p, g);
        for (int a = 0; a < 4; ++a) {
            if (c[a] < g0) continue; /* rows of fixed points are not solved */
            for (int b = 0; b < 4; ++b) {
                double k = vol * (g[a][0] * g[b][0] + g[a][1] * g[b][1] + g[a][2] * g[b][2]);
                if (c[b] < g0) { /* fixed: moves to the right-hand side */
                    for (int q = 0; q < 3; ++q)
                        rhs[3 * (size_t)(c[a] - g0) + q] -= k * m->deformed[c[b]][q];
                } else {
                    e[ne++] = (vw__entry){c[a] - g0, c[b] - g0, k};
                }
            }
        }
    }
    int sorted = vw__sort_entries(e, ne, nfree);
    vw__csr A = {.n = nfree};
    A.start = calloc((size_t)nfree + 1, sizeof *A.start);
    A.col = malloc((size_t)(ne ? ne : 1) * sizeof *A.col);
    A.v = malloc((size_t)(ne ? ne : 1) * sizeof *A.v);
    A.diag = calloc((size_t)nfree, sizeof *A.diag);
    double *x = malloc((size_t)nfree * sizeof *x), *b = malloc((size_t)nfree * sizeof *b);
    double *work = malloc(4 * (size_t)nfree * sizeof *work);
    int rc = 0;
    if (sorted || !A.start || !A.col || !A.v || !A.diag || !x || !b || !work) {
        rc = vw_cage_say(msg, n, 1, "out of memory for the harmonic solve");
        goto done;
    }
    int nz = 0;
    for (int k = 0; k < ne;) { /* merge duplicates */
        int j = k;
        double v = 0.0;
        while (j < ne && e[j].row == e[k].row && e[j].col == e[k].col)
            v += e[j++].v;
        A.col[nz] = e[k].col, A.v[nz] = v;
        A.start[e[k].row + 1]++;
        if (e[k].row == e[k].col) A.diag[e[k].row] = v;
        nz++, k = j;
    }
    for (int i = 0; i < nfree; ++i) {
        A.start[i + 1] += A.start[i];
        if (!(A.diag[i] > 0.0)) {
            rc = vw_cage_say(msg, n, 2, "point %d added inside the cage lies in no tetrahedron",
                             g0 + i);
            goto done;
        }
    }
    for (int q = 0; q < 3 && !rc; ++q) {
        for (int i = 0; i < nfree; ++i)
            b[i] = rhs[3 * (size_t)i + q], x[i] = m->rest[g0 + i][q];
        if (vw__cg(&A, b, x, work) < 0)
            rc = vw_cage_say(msg, n, 2,
                             "the harmonic solve for the interior points did not converge");
        for (int i = 0; i < nfree; ++i)
            m->deformed[g0 + i][q] = x[i];
    }
done:
    free(e), free(rhs), free(A.start), free(A.col), free(A.v), free(A.diag), free(x), free(b);
    free(work);
    return rc;
}
