/* scene_lines.c - a scene's features as lines for the pictures: sources over the input,
 * targets over the output, one colour per feature so that pairs can be told apart. */
#include "cli/scene_lines.h"

#include "warps/features.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const float vw__palette[6][3] = {{1.0f, 0.35f, 0.1f}, {0.1f, 0.8f, 1.0f},
                                        {1.0f, 0.9f, 0.1f},  {0.4f, 1.0f, 0.3f},
                                        {1.0f, 0.3f, 0.9f},  {0.6f, 0.5f, 1.0f}};

static int vw__push(vw_scene_lines *l, int side, const double a[3], const double b[3],
                    const float rgb[3]) {
    if (l->count[side] == l->cap[side]) {
        int cap = l->cap[side] ? 2 * l->cap[side] : 32;
        vw_preview_line *p = realloc(l->lines[side], (size_t)cap * sizeof *p);
        if (!p) return -1;
        l->lines[side] = p, l->cap[side] = cap;
    }
    vw_preview_line *x = &l->lines[side][l->count[side]++];
    memcpy(x->from, a, sizeof x->from);
    memcpy(x->to, b, sizeof x->to);
    memcpy(x->rgb, rgb, sizeof x->rgb);
    return 0;
}

static void vw__add(double *out, const double *p, double s, const double *v) {
    for (int k = 0; k < 3; ++k)
        out[k] = p[k] + s * v[k];
}

/* A point as a small cross of half size `mark`; a segment; a parallelogram's 4 edges; a
 * parallelepiped's 12. */
static int vw__geometry(vw_scene_lines *l, int side, vw_feature_kind kind, const vw_feature_geom *g,
                        double mark, const float rgb[3]) {
    double a[3], b[3];
    int rc = 0;
    if (kind == VW_FEATURE_POINT) {
        for (int k = 0; k < 3 && !rc; ++k) {
            double e[3] = {0, 0, 0};
            e[k] = mark;
            vw__add(a, g->origin, -1.0, e), vw__add(b, g->origin, 1.0, e);
            rc = vw__push(l, side, a, b, rgb);
        }
        return rc;
    }
    if (kind == VW_FEATURE_SEGMENT) {
        vw__add(b, g->origin, 1.0, g->u);
        return vw__push(l, side, g->origin, b, rgb);
    }
    const double zero[3] = {0, 0, 0};
    const double *w = kind == VW_FEATURE_BOX ? g->w : zero;
    int layers = kind == VW_FEATURE_BOX ? 2 : 1;
    for (int c = 0; c < 4 * layers && !rc; ++c) {
        /* corner c: bits (u, v, w); an edge to each neighbour with a higher bit */
        double p[3];
        for (int k = 0; k < 3; ++k)
            p[k] =
                g->origin[k] + (c & 1) * g->u[k] + ((c >> 1) & 1) * g->v[k] + ((c >> 2) & 1) * w[k];
        for (int bit = 0; bit < (layers == 2 ? 3 : 2) && !rc; ++bit) {
            if (c & (1 << bit)) continue;
            const double *d = bit == 0 ? g->u : bit == 1 ? g->v : w;
            vw__add(b, p, 1.0, d);
            rc = vw__push(l, side, p, b, rgb);
        }
    }
    return rc;
}

/* bbox units to world: c + L (u - 1/2) for points, L v for vectors (contract) */
static void vw__to_world(const vw_scene_box *box, vw_feature_geom *g) {
    double L = 0.0, c[3];
    for (int q = 0; q < 3; ++q)
        L = fmax(L, box->hi[q] - box->lo[q]), c[q] = 0.5 * (box->lo[q] + box->hi[q]);
    for (int q = 0; q < 3; ++q) {
        g->origin[q] = c[q] + L * (g->origin[q] - 0.5);
        g->u[q] *= L, g->v[q] *= L, g->w[q] *= L;
    }
}

int vw_scene_lines_build(const vw_scene *s, const vw_scene_box *box, double mark,
                         vw_scene_lines *l) {
    memset(l, 0, sizeof *l);
    int n = 0, rc = 0;
    for (int i = 0; i < s->count && !rc; ++i) {
        if (strcmp(s->warps[i].cls->name, "features") != 0) continue;
        int bbox = s->warps[i].space == VW_SPACE_BBOX;
        if (bbox && (!box || !(box->hi[0] >= box->lo[0]))) continue;
        const vw_features_params *p = s->warps[i].params;
        for (int f = 0; f < p->count && !rc; ++f, ++n) {
            const float *rgb = vw__palette[n % 6];
            vw_feature ft = p->features[f];
            if (bbox) vw__to_world(box, &ft.source), vw__to_world(box, &ft.target);
            rc = vw__geometry(l, 0, ft.kind, &ft.source, mark, rgb) ||
                 vw__geometry(l, 1, ft.kind, &ft.target, mark, rgb);
        }
    }
    if (rc) vw_scene_lines_free(l);
    return rc;
}

void vw_scene_lines_attach(const vw_scene_lines *l, vw_preview_opts *o) {
    for (int side = 0; side < 2; ++side)
        o->lines[side] = l->lines[side], o->line_count[side] = l->count[side];
}

void vw_scene_lines_free(vw_scene_lines *l) {
    free(l->lines[0]), free(l->lines[1]);
    memset(l, 0, sizeof *l);
}
