/* Frames, distances and bounds of the four feature kinds (contract's table). */
#include "warps/features.h"

#include "core/affine.h"
#include "core/vec3.h"

#include <math.h>
#include <string.h>

static void vw__set_columns(double B[3][3], const double c0[3], const double c1[3],
                            const double c2[3]) {
    for (int r = 0; r < 3; ++r)
        B[r][0] = c0[r], B[r][1] = c1[r], B[r][2] = c2[r];
}

void vw_feature_frame_of(vw_feature_kind kind, const vw_feature_geom *g, vw_feature_frame *f) {
    memcpy(f->o, g->origin, sizeof f->o);
    double n[3], m[3];
    switch (kind) {
    case VW_FEATURE_POINT: {
        static const double I[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        memcpy(f->B, I, sizeof I);
        f->size = 1.0;
        break;
    }
    case VW_FEATURE_SEGMENT: {
        /* b1 = Q - P; b2, b3: unit, perpendicular to b1 and to each other (they matter
         * only for "global" axes, where they are replaced by a blended rotation). */
        vw_any_perpendicular(g->u, n);
        double l = vw_norm(g->u), b1[3] = {g->u[0] / l, g->u[1] / l, g->u[2] / l};
        vw_cross(b1, n, m);
        vw__set_columns(f->B, g->u, n, m);
        f->size = l;
        break;
    }
    case VW_FEATURE_RECTANGLE: {
        vw_cross(g->u, g->v, n);
        double area = vw_norm(n);
        for (int k = 0; k < 3; ++k)
            n[k] /= area;
        vw__set_columns(f->B, g->u, g->v, n);
        f->size = sqrt(area);
        break;
    }
    case VW_FEATURE_BOX:
        vw__set_columns(f->B, g->u, g->v, g->w);
        f->size = cbrt(fabs(vw_mat3_det(f->B)));
        break;
    }
}

static double vw__segment_distance(const double p[3], const double u[3], const double y[3]) {
    double d[3] = {y[0] - p[0], y[1] - p[1], y[2] - p[2]};
    double uu = vw_dot(u, u);
    double t = uu > 0.0 ? vw_dot(d, u) / uu : 0.0;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    double r[3] = {d[0] - t * u[0], d[1] - t * u[1], d[2] - t * u[2]};
    return vw_norm(r);
}

/* Closed parallelogram {c + s u + t v : s, t in [0, 1]}: the unconstrained nearest point
 * of the plane if it lies inside, else the nearest of the four edges (convexity). */
static double vw__parallelogram_distance(const double c[3], const double u[3], const double v[3],
                                         const double y[3]) {
    double d[3] = {y[0] - c[0], y[1] - c[1], y[2] - c[2]};
    double uu = vw_dot(u, u), uv = vw_dot(u, v), vv = vw_dot(v, v);
    double du = vw_dot(d, u), dv = vw_dot(d, v), det = uu * vv - uv * uv;
    double s = (du * vv - dv * uv) / det, t = (dv * uu - du * uv) / det;
    if (s >= 0.0 && s <= 1.0 && t >= 0.0 && t <= 1.0) {
        double r[3];
        for (int k = 0; k < 3; ++k)
            r[k] = d[k] - s * u[k] - t * v[k];
        return vw_norm(r);
    }
    double cu[3], cv[3];
    for (int k = 0; k < 3; ++k)
        cu[k] = c[k] + u[k], cv[k] = c[k] + v[k];
    double best = vw__segment_distance(c, u, y);
    best = fmin(best, vw__segment_distance(c, v, y));
    best = fmin(best, vw__segment_distance(cu, v, y));
    best = fmin(best, vw__segment_distance(cv, u, y));
    return best;
}

/* Closed parallelepiped {c + s u + t v + r w}: 0 inside, else the nearest of 6 faces. */
/* distance to the nearest of the box's six faces */
static double vw__box_surface_distance(const vw_feature_geom *g, const double y[3]) {
    const double *e[3] = {g->u, g->v, g->w};
    double best = INFINITY;
    for (int axis = 0; axis < 3; ++axis) {
        const double *a = e[(axis + 1) % 3], *b = e[(axis + 2) % 3];
        double far[3];
        for (int k = 0; k < 3; ++k)
            far[k] = g->origin[k] + e[axis][k];
        best = fmin(best, vw__parallelogram_distance(g->origin, a, b, y));
        best = fmin(best, vw__parallelogram_distance(far, a, b, y));
    }
    return best;
}

/* Binv: the inverse of the box's frame [u v w], constant per feature (vw_feature_shape). */
static double vw__box_distance(const vw_feature_geom *g, const double Binv[3][3],
                               const double y[3]) {
    double d[3], st[3];
    for (int k = 0; k < 3; ++k)
        d[k] = y[k] - g->origin[k];
    vw_mat3_apply(Binv, d, st);
    if (st[0] >= 0 && st[0] <= 1 && st[1] >= 0 && st[1] <= 1 && st[2] >= 0 && st[2] <= 1)
        return 0.0;
    return vw__box_surface_distance(g, y);
}

double vw_feature_kink_distance(vw_feature_kind kind, const vw_feature_geom *g, const double y[3]) {
    return kind == VW_FEATURE_BOX ? vw__box_surface_distance(g, y)
                                  : vw_feature_distance(kind, g, y);
}

void vw_feature_shape_init(vw_feature_shape *s, vw_feature_kind kind, const vw_feature_geom *g) {
    s->kind = kind;
    s->g = *g;
    memset(s->Binv, 0, sizeof s->Binv);
    if (kind == VW_FEATURE_BOX) {
        double B[3][3];
        vw__set_columns(B, g->u, g->v, g->w);
        vw_mat3_invert(B, s->Binv);
    }
}

double vw_feature_distance(vw_feature_kind kind, const vw_feature_geom *g, const double y[3]) {
    vw_feature_shape s;
    vw_feature_shape_init(&s, kind, g);
    return vw_feature_shape_distance(&s, y);
}

double vw_feature_shape_distance(const vw_feature_shape *s, const double y[3]) {
    const vw_feature_geom *g = &s->g;
    switch (s->kind) {
    case VW_FEATURE_POINT: {
        double d[3] = {y[0] - g->origin[0], y[1] - g->origin[1], y[2] - g->origin[2]};
        return vw_norm(d);
    }
    case VW_FEATURE_SEGMENT:
        return vw__segment_distance(g->origin, g->u, y);
    case VW_FEATURE_RECTANGLE:
        return vw__parallelogram_distance(g->origin, g->u, g->v, y);
    case VW_FEATURE_BOX:
        return vw__box_distance(g, s->Binv, y);
    }
    return INFINITY;
}

void vw_feature_bounds(vw_feature_kind kind, const vw_feature_geom *g, double lo[3], double hi[3]) {
    int nu = kind >= VW_FEATURE_SEGMENT, nv = kind >= VW_FEATURE_RECTANGLE,
        nw = kind == VW_FEATURE_BOX;
    for (int k = 0; k < 3; ++k)
        lo[k] = hi[k] = g->origin[k];
    for (int corner = 0; corner < 8; ++corner) {
        if (((corner & 1) && !nu) || ((corner & 2) && !nv) || ((corner & 4) && !nw)) continue;
        for (int k = 0; k < 3; ++k) {
            double p = g->origin[k] + ((corner & 1) ? g->u[k] : 0) + ((corner & 2) ? g->v[k] : 0) +
                       ((corner & 4) ? g->w[k] : 0);
            lo[k] = fmin(lo[k], p);
            hi[k] = fmax(hi[k], p);
        }
    }
}
