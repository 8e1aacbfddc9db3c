/* TetGen's .node and .ele files (TetGen 1.5 manual, "File formats"): read and written
 * without TetGen, so that the .node/.ele path works in a build without it. */
#include "cage/cage_msg.h"
#include "cage/tetmesh.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { VW_MAX_MESH_ITEMS = 50000000 };

int vw_cage_say(char *msg, size_t n, int code, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, n, fmt, ap);
    va_end(ap);
    return code;
}

void vw_tetmesh_free(vw_tetmesh *m) {
    free(m->rest);
    free(m->deformed);
    free(m->tets);
    memset(m, 0, sizeof *m);
}

int vw_tetmesh_is_identity(const vw_tetmesh *m) {
    return memcmp(m->rest, m->deformed, (size_t)m->point_count * sizeof *m->rest) == 0;
}

/* The file's next line with content (comments and blank lines skipped), split into at
 * most `max` numbers; returns how many, or -1 at the end of the file. */
typedef struct vw__lines {
    FILE *f;
    char buf[4096];
    long line;
} vw__lines;

static int vw__next(vw__lines *l, double *v, int max) {
    while (fgets(l->buf, sizeof l->buf, l->f)) {
        l->line++;
        char *hash = strchr(l->buf, '#');
        if (hash) *hash = '\0';
        int k = 0;
        char *p = l->buf, *end;
        for (;;) {
            while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n' || *p == ',')
                ++p;
            if (!*p) break;
            double x = strtod(p, &end);
            if (end == p) return -2; /* not a number */
            if (k < max) v[k] = x;
            ++k;
            p = end;
        }
        if (k > 0) return k;
    }
    return -1;
}

static int vw__whole(double v, long lo, long hi) {
    return isfinite(v) && v == floor(v) && v >= (double)lo && v <= (double)hi;
}

int vw_node_read(const char *path, int *count, double (**points)[3], int *first_index, char *msg,
                 size_t n) {
    *points = NULL, *count = 0;
    vw__lines l = {.f = fopen(path, "r")};
    if (!l.f) return vw_cage_say(msg, n, 2, "%s: cannot open (%s)", path, strerror(errno));
    double h[4];
    int k = vw__next(&l, h, 4), rc = 0;
    if (k < 1 || !vw__whole(h[0], 1, VW_MAX_MESH_ITEMS) || (k >= 2 && h[1] != 3.0) ||
        (k >= 3 && !vw__whole(h[2], 0, 64)) || (k >= 4 && !vw__whole(h[3], 0, 1))) {
        fclose(l.f);
        return vw_cage_say(msg, n, 2,
                           "%s: line %ld: expected the .node header \"<points> 3 <attributes> "
                           "<markers 0|1>\"",
                           path, l.line);
    }
    int np = (int)h[0], attrs = k >= 3 ? (int)h[2] : 0, marks = k >= 4 ? (int)h[3] : 0;
    double(*p)[3] = malloc((size_t)np * sizeof *p);
    if (!p) {
        fclose(l.f);
        return vw_cage_say(msg, n, 1, "%s: out of memory for %d points", path, np);
    }
    double v[80];
    int base = 0;
    for (int i = 0; i < np && !rc; ++i) {
        k = vw__next(&l, v, 80);
        if (k < 0) {
            rc = vw_cage_say(msg, n, 2, "%s: %s at point %d of %d", path,
                             k == -1 ? "ends early" : "a word that is not a number", i + 1, np);
            break;
        }
        if (k != 4 + attrs + marks) {
            rc = vw_cage_say(
                msg, n, 2, "%s: line %ld: expected %d numbers (index x y z%s%s), got %d", path,
                l.line, 4 + attrs + marks, attrs ? " attributes" : "", marks ? " marker" : "", k);
            break;
        }
        if (i == 0) {
            if (v[0] != 0.0 && v[0] != 1.0) {
                rc = vw_cage_say(msg, n, 2, "%s: line %ld: the first point's index must be 0 or 1",
                                 path, l.line);
                break;
            }
            base = (int)v[0];
        }
        if (v[0] != (double)(i + base)) {
            rc = vw_cage_say(msg, n, 2, "%s: line %ld: point index %g out of order (expected %d)",
                             path, l.line, v[0], i + base);
            break;
        }
        for (int q = 0; q < 3; ++q) {
            if (!isfinite(v[1 + q])) {
                rc = vw_cage_say(msg, n, 2, "%s: line %ld: non-finite coordinate", path, l.line);
                break;
            }
            p[i][q] = v[1 + q];
        }
    }
    fclose(l.f);
    if (rc) {
        free(p);
        return rc;
    }
    *points = p, *count = np;
    if (first_index) *first_index = base;
    return 0;
}

int vw_ele_read(const char *path, int point_count, int first_index, int *count, int (**tets)[4],
                char *msg, size_t n) {
    *tets = NULL, *count = 0;
    vw__lines l = {.f = fopen(path, "r")};
    if (!l.f) return vw_cage_say(msg, n, 2, "%s: cannot open (%s)", path, strerror(errno));
    double h[3];
    int k = vw__next(&l, h, 3), rc = 0;
    if (k < 1 || !vw__whole(h[0], 1, VW_MAX_MESH_ITEMS) ||
        (k >= 2 && h[1] != 4.0 && h[1] != 10.0) || (k >= 3 && !vw__whole(h[2], 0, 64))) {
        fclose(l.f);
        return vw_cage_say(msg, n, 2,
                           "%s: line %ld: expected the .ele header \"<tetrahedra> <4|10> "
                           "<attributes>\"",
                           path, l.line);
    }
    int nt = (int)h[0], corners = k >= 2 ? (int)h[1] : 4, attrs = k >= 3 ? (int)h[2] : 0;
    int(*t)[4] = malloc((size_t)nt * sizeof *t);
    if (!t) {
        fclose(l.f);
        return vw_cage_say(msg, n, 1, "%s: out of memory for %d tetrahedra", path, nt);
    }
    double v[80];
    for (int i = 0; i < nt && !rc; ++i) {
        k = vw__next(&l, v, 80);
        if (k < 0) {
            rc = vw_cage_say(msg, n, 2, "%s: %s at tetrahedron %d of %d", path,
                             k == -1 ? "ends early" : "a word that is not a number", i + 1, nt);
            break;
        }
        if (k != 1 + corners + attrs) {
            rc = vw_cage_say(msg, n, 2, "%s: line %ld: expected %d numbers, got %d", path, l.line,
                             1 + corners + attrs, k);
            break;
        }
        for (int c = 0; c < 4 && !rc; ++c) {
            if (!vw__whole(v[1 + c], first_index, (long)point_count - 1 + first_index))
                rc =
                    vw_cage_say(msg, n, 2,
                                "%s: line %ld: corner %g is not a point of the .node file "
                                "(%d..%d)",
                                path, l.line, v[1 + c], first_index, point_count - 1 + first_index);
            else
                t[i][c] = (int)v[1 + c] - first_index;
        }
        for (int a = 0; a < 4 && !rc; ++a)
            for (int b = a + 1; b < 4 && !rc; ++b)
                if (t[i][a] == t[i][b])
                    rc = vw_cage_say(msg, n, 2, "%s: line %ld: tetrahedron with a repeated corner",
                                     path, l.line);
    }
    fclose(l.f);
    if (rc) {
        free(t);
        return rc;
    }
    *tets = t, *count = nt;
    return 0;
}

static double vw__orient(const double a[3], const double b[3], const double c[3],
                         const double d[3]) {
    double u[3], v[3], w[3];
    for (int q = 0; q < 3; ++q)
        u[q] = b[q] - a[q], v[q] = c[q] - a[q], w[q] = d[q] - a[q];
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
           u[2] * (v[0] * w[1] - v[1] * w[0]);
}

int vw_tetmesh_orient(vw_tetmesh *m, const char *what, char *msg, size_t n) {
    for (int i = 0; i < m->tet_count; ++i) {
        int *t = m->tets[i];
        const double *a = m->rest[t[0]], *b = m->rest[t[1]], *c = m->rest[t[2]], *d = m->rest[t[3]];
        double len = 0.0;
        for (int q = 0; q < 3; ++q)
            len = fmax(len, fmax(fabs(b[q] - a[q]), fmax(fabs(c[q] - a[q]), fabs(d[q] - a[q]))));
        double vol = vw__orient(a, b, c, d);
        if (!(fabs(vol) > 1e-12 * len * len * len))
            return vw_cage_say(msg, n, 2, "%s: tetrahedron %d is flat (zero volume)", what, i);
        if (vol < 0.0) {
            int s = t[2];
            t[2] = t[3], t[3] = s;
        }
    }
    return 0;
}

int vw_tetmesh_read(vw_tetmesh *m, const char *node, const char *ele, const char *deformed,
                    char *msg, size_t n) {
    memset(m, 0, sizeof *m);
    int base = 0, nd = 0, rc;
    if ((rc = vw_node_read(node, &m->point_count, &m->rest, &base, msg, n)) ||
        (rc = vw_ele_read(ele, m->point_count, base, &m->tet_count, &m->tets, msg, n)) ||
        (rc = vw_node_read(deformed, &nd, &m->deformed, NULL, msg, n))) {
        vw_tetmesh_free(m);
        return rc;
    }
    if (nd != m->point_count) {
        vw_cage_say(msg, n, 2,
                    "%s: %d points, but the rest mesh %s has %d (the same points in the "
                    "same order)",
                    deformed, nd, node, m->point_count);
        vw_tetmesh_free(m);
        return 2;
    }
    m->given_count = m->point_count;
    if ((rc = vw_tetmesh_orient(m, ele, msg, n))) vw_tetmesh_free(m);
    return rc;
}

/* ---- writing ---------------------------------------------------------------------- */

typedef struct vw__text {
    char *s;
    size_t len, cap;
    int bad;
} vw__text;

static void vw__put(vw__text *t, const char *fmt, ...) {
    if (t->bad) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(t->s ? t->s + t->len : NULL, t->s ? t->cap - t->len : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            t->bad = 1;
            return;
        }
        if (t->s && t->len + (size_t)k < t->cap) {
            t->len += (size_t)k;
            return;
        }
        size_t cap = t->cap ? 2 * t->cap : 4096;
        while (cap < t->len + (size_t)k + 1)
            cap *= 2;
        char *s = realloc(t->s, cap);
        if (!s) {
            t->bad = 1;
            return;
        }
        t->s = s, t->cap = cap;
    }
}

static char *vw__done(vw__text *t, size_t *len) {
    if (t->bad) {
        free(t->s);
        return NULL;
    }
    *len = t->len;
    return t->s;
}

char *vw_node_text(const double (*points)[3], int count, size_t *len) {
    vw__text t = {0};
    vw__put(&t, "# written by voxwarp\n%d 3 0 0\n", count);
    for (int i = 0; i < count; ++i)
        vw__put(&t, "%d %.17g %.17g %.17g\n", i, points[i][0], points[i][1], points[i][2]);
    return vw__done(&t, len);
}

char *vw_ele_text(const int (*tets)[4], int count, size_t *len) {
    vw__text t = {0};
    vw__put(&t, "# written by voxwarp\n%d 4 0\n", count);
    for (int i = 0; i < count; ++i)
        vw__put(&t, "%d %d %d %d %d\n", i, tets[i][0], tets[i][1], tets[i][2], tets[i][3]);
    return vw__done(&t, len);
}
