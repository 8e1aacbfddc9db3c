/* Surface cages from .off, .ply (ascii), .stl (ascii and binary) and .obj files: points and
 * triangles (polygons split into fans), by the file name's extension. */
#include "cage/cage_msg.h"
#include "cage/tetmesh.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

enum { VW_MAX_SURFACE_ITEMS = 20000000, VW_MAX_POLYGON = 256 };

void vw_surface_free(vw_surface *s) {
    free(s->points);
    free(s->tris);
    memset(s, 0, sizeof *s);
}

/* Growing arrays of points and triangles. */
typedef struct vw__build {
    vw_surface *s;
    int point_cap, tri_cap, bad;
} vw__build;

static void vw__add_point(vw__build *b, const double p[3]) {
    vw_surface *s = b->s;
    if (b->bad) return;
    if (s->point_count == b->point_cap) {
        int cap = b->point_cap ? 2 * b->point_cap : 256;
        void *q = cap <= VW_MAX_SURFACE_ITEMS ? realloc(s->points, (size_t)cap * sizeof *s->points)
                                              : NULL;
        if (!q) {
            b->bad = 1;
            return;
        }
        s->points = q, b->point_cap = cap;
    }
    memcpy(s->points[s->point_count++], p, 3 * sizeof(double));
}

static void vw__add_tri(vw__build *b, int i, int j, int k) {
    vw_surface *s = b->s;
    if (b->bad) return;
    if (s->tri_count == b->tri_cap) {
        int cap = b->tri_cap ? 2 * b->tri_cap : 256;
        void *q =
            cap <= VW_MAX_SURFACE_ITEMS ? realloc(s->tris, (size_t)cap * sizeof *s->tris) : NULL;
        if (!q) {
            b->bad = 1;
            return;
        }
        s->tris = q, b->tri_cap = cap;
    }
    int *t = s->tris[s->tri_count++];
    t[0] = i, t[1] = j, t[2] = k;
}

/* A polygon as a fan of triangles; indices checked against the points so far (`count`
 * points, when count >= 0). */
static int vw__add_polygon(vw__build *b, const long *v, int nv, long count, const char *path,
                           long line, char *msg, size_t n) {
    if (nv < 3)
        return vw_cage_say(msg, n, 2, "%s: line %ld: a face needs 3 or more corners", path, line);
    for (int c = 0; c < nv; ++c)
        if (v[c] < 0 || (count >= 0 && v[c] >= count))
            return vw_cage_say(msg, n, 2, "%s: line %ld: face corner %ld is not a vertex (0..%ld)",
                               path, line, v[c], count - 1);
    for (int c = 1; c + 1 < nv; ++c)
        vw__add_tri(b, (int)v[0], (int)v[c], (int)v[c + 1]);
    return 0;
}

/* ---- line-based formats ------------------------------------------------------------ */

typedef struct vw__reader {
    FILE *f;
    char buf[8192];
    long line;
} vw__reader;

/* Next line that is not blank (or a comment starting with `comment`), or NULL. */
static char *vw__line(vw__reader *r, char comment) {
    while (fgets(r->buf, sizeof r->buf, r->f)) {
        r->line++;
        char *p = r->buf;
        if (comment) {
            char *c = strchr(p, comment);
            if (c) *c = '\0';
        }
        while (isspace((unsigned char)*p))
            ++p;
        if (*p) return p;
    }
    return NULL;
}

static int vw__numbers(char *p, double *v, int max) {
    int k = 0;
    char *end;
    while (k < max) {
        double x = strtod(p, &end);
        if (end == p) break;
        v[k++] = x;
        p = end;
    }
    return k;
}

static int vw__finite3(const double v[3]) {
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

/* nf faces "<n> <v1> ... <vn>" (OFF and PLY), corners checked against nv vertices */
static int vw__read_faces(vw__reader *r, vw__build *b, char comment, long nf, long nv,
                          const char *path, char *msg, size_t n) {
    for (long i = 0; i < nf; ++i) {
        double v[VW_MAX_POLYGON + 1];
        long c[VW_MAX_POLYGON];
        char *p = vw__line(r, comment);
        if (!p) return vw_cage_say(msg, n, 2, "%s: ends at face %ld of %ld", path, i + 1, nf);
        int k = vw__numbers(p, v, VW_MAX_POLYGON + 1);
        if (k < 1 || !(v[0] >= 3 && v[0] <= VW_MAX_POLYGON && v[0] == floor(v[0])) ||
            k < 1 + (int)v[0])
            return vw_cage_say(msg, n, 2, "%s: line %ld: expected a face \"<n> <v1> ... <vn>\"",
                               path, r->line);
        for (int q = 0; q < (int)v[0]; ++q)
            c[q] = v[1 + q] == floor(v[1 + q]) ? (long)v[1 + q] : -1;
        if (vw__add_polygon(b, c, (int)v[0], nv, path, r->line, msg, n)) return 2;
    }
    return 0;
}

static int vw__read_off(vw__reader *r, vw__build *b, const char *path, char *msg, size_t n) {
    char *p = vw__line(r, '#');
    if (!p || strncmp(p, "OFF", 3) != 0)
        return vw_cage_say(msg, n, 2, "%s: not an OFF file (no \"OFF\" header)", path);
    p += 3;
    double h[3];
    int k = vw__numbers(p, h, 3);
    if (k == 0) {
        p = vw__line(r, '#');
        k = p ? vw__numbers(p, h, 3) : 0;
    }
    if (k < 2 || !(h[0] >= 0 && h[0] <= VW_MAX_SURFACE_ITEMS && h[0] == floor(h[0])) ||
        !(h[1] >= 0 && h[1] <= VW_MAX_SURFACE_ITEMS && h[1] == floor(h[1])))
        return vw_cage_say(msg, n, 2, "%s: line %ld: expected \"<vertices> <faces> <edges>\"", path,
                           r->line);
    long nv = (long)h[0], nf = (long)h[1];
    for (long i = 0; i < nv; ++i) {
        double v[3];
        if (!(p = vw__line(r, '#')) || vw__numbers(p, v, 3) != 3 || !vw__finite3(v))
            return vw_cage_say(msg, n, 2, "%s: line %ld: expected vertex %ld of %ld (x y z)", path,
                               r->line, i + 1, nv);
        vw__add_point(b, v);
    }
    return vw__read_faces(r, b, '#', nf, nv, path, msg, n);
}

static int vw__read_obj(vw__reader *r, vw__build *b, const char *path, char *msg, size_t n) {
    char *p;
    while ((p = vw__line(r, '#'))) {
        if (p[0] == 'v' && isspace((unsigned char)p[1])) {
            double v[3];
            if (vw__numbers(p + 1, v, 3) != 3 || !vw__finite3(v))
                return vw_cage_say(msg, n, 2, "%s: line %ld: expected \"v x y z\"", path, r->line);
            vw__add_point(b, v);
        } else if (p[0] == 'f' && isspace((unsigned char)p[1])) {
            long c[VW_MAX_POLYGON];
            int k = 0;
            char *q = p + 1, *end;
            for (;;) {
                while (isspace((unsigned char)*q))
                    ++q;
                if (!*q) break;
                if (k == VW_MAX_POLYGON)
                    return vw_cage_say(msg, n, 2, "%s: line %ld: more than %d corners", path,
                                       r->line, VW_MAX_POLYGON);
                long v = strtol(q, &end, 10);
                if (end == q || v == 0)
                    return vw_cage_say(msg, n, 2, "%s: line %ld: expected vertex numbers", path,
                                       r->line);
                /* 1-based; negative counts back from the last vertex */
                c[k++] = v > 0 ? v - 1 : b->s->point_count + v;
                while (*end && !isspace((unsigned char)*end)) /* skip /vt/vn */
                    ++end;
                q = end;
            }
            if (vw__add_polygon(b, c, k, b->s->point_count, path, r->line, msg, n)) return 2;
        }
    }
    return 0;
}

/* ASCII PLY: the vertex element's first three properties are x y z (checked by name); the
 * face element has one list property. */
static int vw__read_ply(vw__reader *r, vw__build *b, const char *path, char *msg, size_t n) {
    char *p = vw__line(r, 0);
    if (!p || strncmp(p, "ply", 3) != 0)
        return vw_cage_say(msg, n, 2, "%s: not a PLY file (no \"ply\" header)", path);
    long nv = -1, nf = -1;
    int element = 0, vprops = 0, xyz_ok = 1; /* element: 1 vertex, 2 face, 3 other */
    while ((p = vw__line(r, 0))) {
        char word[64] = "", type[64] = "", name[64] = "";
        long count = 0;
        if (strncmp(p, "format", 6) == 0) {
            if (!strstr(p, "ascii"))
                return vw_cage_say(msg, n, 2, "%s: binary PLY is not read (write it as ascii)",
                                   path);
        } else if (sscanf(p, "element %63s %ld", word, &count) == 2) {
            element = strcmp(word, "vertex") == 0 ? 1 : strcmp(word, "face") == 0 ? 2 : 3;
            if (element == 1) nv = count;
            if (element == 2) nf = count;
        } else if (sscanf(p, "property %63s %63s", type, name) == 2) {
            if (element == 1) {
                static const char *const xyz[] = {"x", "y", "z"};
                if (vprops < 3 && strcmp(name, xyz[vprops]) != 0) xyz_ok = 0;
                vprops++;
            }
        } else if (strncmp(p, "end_header", 10) == 0) {
            break;
        }
    }
    if (!p || nv < 0 || nf < 0 || nv > VW_MAX_SURFACE_ITEMS || nf > VW_MAX_SURFACE_ITEMS ||
        !xyz_ok || vprops < 3)
        return vw_cage_say(msg, n, 2,
                           "%s: PLY header needs \"element vertex\" with properties x y z first, "
                           "\"element face\" and \"end_header\"",
                           path);
    for (long i = 0; i < nv; ++i) {
        double v[3];
        if (!(p = vw__line(r, 0)) || vw__numbers(p, v, 3) != 3 || !vw__finite3(v))
            return vw_cage_say(msg, n, 2, "%s: line %ld: expected vertex %ld of %ld", path, r->line,
                               i + 1, nv);
        vw__add_point(b, v);
    }
    return vw__read_faces(r, b, 0, nf, nv, path, msg, n);
}

/* ---- STL: triangle soup, corners merged ------------------------------------------ */

static _Thread_local const double (*vw__sort_pts)[3];

static int vw__by_coords(const void *a, const void *b) {
    int i = *(const int *)a, j = *(const int *)b;
    int c = memcmp(vw__sort_pts[i], vw__sort_pts[j], 3 * sizeof(double));
    return c ? c : (i > j) - (i < j);
}

/* Corners with equal coordinates become one vertex, numbered by first appearance. */
static int vw__merge_corners(vw_surface *s) {
    int nc = s->point_count;
    int *order = malloc((size_t)(nc ? nc : 1) * sizeof *order);
    int *rep = malloc((size_t)(nc ? nc : 1) * sizeof *rep);
    double(*pts)[3] = malloc((size_t)(nc ? nc : 1) * sizeof *pts);
    if (!order || !rep || !pts) {
        free(order), free(rep), free(pts);
        return -1;
    }
    for (int i = 0; i < nc; ++i) {
        order[i] = i;
        for (int q = 0; q < 3; ++q) /* -0.0 and 0.0 are one coordinate */
            if (s->points[i][q] == 0.0) s->points[i][q] = 0.0;
    }
    vw__sort_pts = (const double(*)[3])s->points;
    qsort(order, (size_t)nc, sizeof *order, vw__by_coords); /* single-threaded reader */
    for (int a = 0; a < nc;) { /* the first corner of each equal run is its representative */
        int b = a;
        while (b < nc && memcmp(s->points[order[b]], s->points[order[a]], 3 * sizeof(double)) == 0)
            rep[order[b++]] = order[a];
        a = b;
    }
    int *number = order, count = 0; /* reuse: corner -> vertex number */
    for (int i = 0; i < nc; ++i) {
        if (rep[i] == i) {
            number[i] = count;
            memcpy(pts[count++], s->points[i], sizeof pts[0]);
        }
    }
    for (int t = 0; t < s->tri_count; ++t)
        for (int c = 0; c < 3; ++c)
            s->tris[t][c] = number[rep[s->tris[t][c]]];
    free(s->points);
    s->points = pts, s->point_count = count;
    free(order), free(rep);
    return 0;
}

static int vw__read_stl_binary(FILE *f, vw__build *b, const char *path, char *msg, size_t n) {
    unsigned char head[84];
    if (fseek(f, 0, SEEK_SET) || fread(head, 1, 84, f) != 84)
        return vw_cage_say(msg, n, 2, "%s: too short for an STL file", path);
    uint32_t nt = (uint32_t)head[80] | (uint32_t)head[81] << 8 | (uint32_t)head[82] << 16 |
                  (uint32_t)head[83] << 24;
    if (nt > VW_MAX_SURFACE_ITEMS)
        return vw_cage_say(msg, n, 2, "%s: %u triangles is too many", path, nt);
    for (uint32_t t = 0; t < nt; ++t) {
        unsigned char rec[50];
        if (fread(rec, 1, 50, f) != 50)
            return vw_cage_say(msg, n, 2, "%s: binary STL ends at triangle %u of %u", path, t + 1,
                               nt);
        for (int c = 0; c < 3; ++c) {
            double p[3];
            for (int q = 0; q < 3; ++q) {
                float x;
                uint32_t u = 0;
                for (int k = 3; k >= 0; --k) /* little-endian */
                    u = u << 8 | rec[12 + 12 * c + 4 * q + k];
                memcpy(&x, &u, sizeof x);
                p[q] = x;
            }
            if (!vw__finite3(p))
                return vw_cage_say(msg, n, 2, "%s: triangle %u has a non-finite corner", path,
                                   t + 1);
            vw__add_point(b, p);
        }
        int k = b->s->point_count;
        vw__add_tri(b, k - 3, k - 2, k - 1);
    }
    return 0;
}

static int vw__read_stl(vw__reader *r, vw__build *b, const char *path, char *msg, size_t n) {
    char start[6] = "";
    size_t got = fread(start, 1, 5, r->f);
    /* "solid" starts ascii files; binary ones whose header also says "solid" are told apart
     * by the size their triangle count implies */
    int ascii = got == 5 && strncasecmp(start, "solid", 5) == 0;
    if (ascii && fseek(r->f, 0, SEEK_END) == 0) {
        long size = ftell(r->f);
        unsigned char cnt[4];
        if (size >= 84 && fseek(r->f, 80, SEEK_SET) == 0 && fread(cnt, 1, 4, r->f) == 4) {
            uint32_t nt = (uint32_t)cnt[0] | (uint32_t)cnt[1] << 8 | (uint32_t)cnt[2] << 16 |
                          (uint32_t)cnt[3] << 24;
            if ((long)(84 + 50 * (uint64_t)nt) == size) ascii = 0;
        }
    }
    int rc;
    if (!ascii) {
        rc = vw__read_stl_binary(r->f, b, path, msg, n);
    } else {
        fseek(r->f, 0, SEEK_SET);
        char *p;
        int corners = 0;
        rc = 0;
        while (!rc && (p = vw__line(r, 0))) {
            if (strncmp(p, "vertex", 6) == 0) {
                double v[3];
                if (vw__numbers(p + 6, v, 3) != 3 || !vw__finite3(v))
                    rc = vw_cage_say(msg, n, 2, "%s: line %ld: expected \"vertex x y z\"", path,
                                     r->line);
                vw__add_point(b, v);
                corners++;
            } else if (strncmp(p, "endloop", 7) == 0) {
                if (corners != 3)
                    rc = vw_cage_say(msg, n, 2, "%s: line %ld: a facet needs 3 vertices, got %d",
                                     path, r->line, corners);
                int k = b->s->point_count;
                vw__add_tri(b, k - 3, k - 2, k - 1);
                corners = 0;
            }
        }
    }
    if (!rc && !b->bad && vw__merge_corners(b->s)) b->bad = 1;
    return rc;
}

int vw_surface_read(const char *path, vw_surface *s, char *msg, size_t n) {
    memset(s, 0, sizeof *s);
    const char *dot = strrchr(path, '.');
    const char *ext = dot ? dot + 1 : "";
    int (*reader)(vw__reader *, vw__build *, const char *, char *, size_t) =
        strcasecmp(ext, "off") == 0   ? vw__read_off
        : strcasecmp(ext, "obj") == 0 ? vw__read_obj
        : strcasecmp(ext, "ply") == 0 ? vw__read_ply
        : strcasecmp(ext, "stl") == 0 ? vw__read_stl
                                      : NULL;
    if (!reader)
        return vw_cage_say(msg, n, 2, "%s: unknown cage format (expected .off, .ply, .stl or .obj)",
                           path);
    vw__reader r = {.f = fopen(path, "rb")};
    if (!r.f) return vw_cage_say(msg, n, 2, "%s: cannot open (%s)", path, strerror(errno));
    vw__build b = {.s = s};
    int rc = reader(&r, &b, path, msg, n);
    fclose(r.f);
    if (!rc && b.bad) rc = vw_cage_say(msg, n, 1, "%s: out of memory", path);
    if (!rc && s->tri_count == 0)
        rc = vw_cage_say(msg, n, 2, "%s: no faces (not a closed cage)", path);
    if (rc) vw_surface_free(s);
    return rc;
}
