/* features.h - Lerios-style 3-D features (Lerios, Garfinkle, Levoy 1995; Beier–Neely 1992)
 * as a construction function of the framework. The math is the contract's
 * (../shared/CONTRACT.md, "What the feature warp computes"); docs/math.md maps it to code. */
#ifndef VW_FEATURES_H
#define VW_FEATURES_H

#include "core/framework.h"

typedef enum vw_feature_kind {
    VW_FEATURE_POINT = 0,
    VW_FEATURE_SEGMENT = 1,
    VW_FEATURE_RECTANGLE = 2,
    VW_FEATURE_BOX = 3
} vw_feature_kind;

typedef enum vw_axes_mode { VW_AXES_PERPENDICULAR = 0, VW_AXES_GLOBAL = 1 } vw_axes_mode;

/* Geometry: point {origin}, segment {origin = from, u = to - from},
 * rectangle {origin, u, v}, box {origin, u, v, w}. Unused vectors are zero. */
typedef struct vw_feature_geom {
    double origin[3], u[3], v[3], w[3];
} vw_feature_geom;

typedef struct vw_feature_weight {
    double a, b, p; /* w = (l^p / (a + d))^b; a <= 0 means "the output voxel size" */
} vw_feature_weight;

typedef struct vw_feature {
    vw_feature_kind kind;
    vw_feature_geom source, target;
    vw_feature_weight weight;
    double strength; /* s_i, 1 unless animated (§8.1) */
} vw_feature;

typedef struct vw_features_params {
    vw_axes_mode axes;
    vw_feature *features;
    int count;
} vw_features_params;

/* Frame of a geometry: origin o, axes B (columns b1 b2 b3), size l (contract's table). */
typedef struct vw_feature_frame {
    double o[3];
    double B[3][3];
    double size;
} vw_feature_frame;

void vw_feature_frame_of(vw_feature_kind kind, const vw_feature_geom *g, vw_feature_frame *f);
/* d(y): distance from y to the closed geometry (0 inside a box). */
double vw_feature_distance(vw_feature_kind kind, const vw_feature_geom *g, const double y[3]);
/* A target geometry with what its distance needs precomputed once per feature (a box's
 * inverse frame): the weighting fields evaluate this in the hot loop. */
typedef struct vw_feature_shape {
    vw_feature_kind kind;
    vw_feature_geom g;
    double Binv[3][3];
} vw_feature_shape;
void vw_feature_shape_init(vw_feature_shape *s, vw_feature_kind kind, const vw_feature_geom *g);
double vw_feature_shape_distance(const vw_feature_shape *s, const double y[3]);
/* Distance from y to where vw_feature_distance is not smooth: the geometry itself, and for a
 * box its surface (inside, the distance is 0 and the weight constant). */
double vw_feature_kink_distance(vw_feature_kind kind, const vw_feature_geom *g, const double y[3]);
/* World bbox of the geometry. */
void vw_feature_bounds(vw_feature_kind kind, const vw_feature_geom *g, double lo[3], double hi[3]);
/* Builds the fields of a parsed features warp (also used by morph with its own params). */
int vw_features_construct(const vw_features_params *params, const vw_construct_ctx *ctx,
                          vw_fieldset *out, vw_error *err);
void vw_features_destroy_fields(vw_fieldset *fields);

/* g(t) between a (t = 0) and b (t = 1); exactly a at t <= 0, exactly b at t >= 1, exactly a
 * when a and b are equal. Position: the geometry's centre, linearly. Orientation: the
 * frame B (contract's table) is split as B = R U (R a rotation, U upper triangular:
 * lengths and shears); R is slerped, U interpolated linearly, so axes turn instead of
 * shrinking through zero. Segments turn b1 by the slerped minimal rotation, length linear.
 * Returns -1 for boxes of opposite handedness (the in-between would pass through a flat
 * box), 0 otherwise. (warps/feature_interpolate.c) */
int vw_feature_lerp_geom(vw_feature_kind kind, const vw_feature_geom *a, const vw_feature_geom *b,
                         double t, vw_feature_geom *out);
/* The class's interpolate (framework.h): features' geometry by vw_feature_lerp_geom, weights
 * and strengths linearly; both ends need the same features (count, kinds, axes). */
int vw_features_interpolate(const void *params_a, const void *params_b, double t,
                            void **params_out, vw_error *err);

#endif
