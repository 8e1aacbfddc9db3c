#include "core/affine.h"

#include <math.h>
#include <string.h>

vw_affine vw_affine_identity(void) {
    vw_affine a;
    memset(&a, 0, sizeof a);
    a.m[0][0] = a.m[1][1] = a.m[2][2] = 1.0;
    return a;
}

vw_affine vw_affine_zero(void) {
    vw_affine a;
    memset(&a, 0, sizeof a);
    return a;
}

vw_affine vw_affine_translation(const double t[3]) {
    vw_affine a = vw_affine_identity();
    for (int r = 0; r < 3; ++r)
        a.m[r][3] = t[r];
    return a;
}

vw_affine vw_affine_compose(const vw_affine *a, const vw_affine *b) {
    vw_affine out;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) {
            double s = (c == 3) ? a->m[r][3] : 0.0;
            for (int k = 0; k < 3; ++k)
                s += a->m[r][k] * b->m[k][c];
            out.m[r][c] = s;
        }
    }
    return out;
}

double vw_mat3_det(const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

int vw_mat3_invert(const double m[3][3], double out[3][3]) {
    double det = vw_mat3_det(m);
    double scale = 0.0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            scale = fmax(scale, fabs(m[r][c]));
    if (!(fabs(det) > 1e-14 * scale * scale * scale) || !isfinite(det)) return -1;
    double inv = 1.0 / det;
    out[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * inv;
    out[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv;
    out[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv;
    out[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * inv;
    out[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv;
    out[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv;
    out[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * inv;
    out[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv;
    out[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv;
    return 0;
}

void vw_mat3_mul(const double a[3][3], const double b[3][3], double out[3][3]) {
    double t[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            t[r][c] = a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c];
    memcpy(out, t, sizeof t);
}

void vw_mat3_apply(const double m[3][3], const double v[3], double out[3]) {
    double t[3];
    for (int r = 0; r < 3; ++r)
        t[r] = m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2];
    memcpy(out, t, sizeof t);
}

int vw_affine_invert(const vw_affine *a, vw_affine *inverse) {
    double lin[3][3], inv[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            lin[r][c] = a->m[r][c];
    if (vw_mat3_invert(lin, inv)) return -1;
    for (int r = 0; r < 3; ++r) {
        double t = 0.0;
        for (int c = 0; c < 3; ++c) {
            inverse->m[r][c] = inv[r][c];
            t -= inv[r][c] * a->m[c][3];
        }
        inverse->m[r][3] = t;
    }
    return 0;
}

void vw_mat34_apply(const double m[3][4], const double p[3], double out[3]) {
    for (int r = 0; r < 3; ++r)
        out[r] = m[r][0] * p[0] + m[r][1] * p[1] + m[r][2] * p[2] + m[r][3];
}

void vw_mat34_compose(const double a[3][4], const double b[3][4], double out[3][4]) {
    vw_affine x, y;
    memcpy(x.m, a, sizeof x.m);
    memcpy(y.m, b, sizeof y.m);
    vw_affine r = vw_affine_compose(&x, &y);
    memcpy(out, r.m, sizeof r.m);
}

int vw_mat34_invert(const double m[3][4], double out[3][4]) {
    vw_affine x, r;
    memcpy(x.m, m, sizeof x.m);
    if (vw_affine_invert(&x, &r)) return -1;
    memcpy(out, r.m, sizeof r.m);
    return 0;
}

void vw_affine_apply_linear(const vw_affine *a, const double v[3], double out[3]) {
    double t[3];
    for (int r = 0; r < 3; ++r)
        t[r] = a->m[r][0] * v[0] + a->m[r][1] * v[1] + a->m[r][2] * v[2];
    memcpy(out, t, sizeof t);
}

double vw_affine_det(const vw_affine *a) {
    double lin[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            lin[r][c] = a->m[r][c];
    return vw_mat3_det(lin);
}

int vw_affine_is_identity(const vw_affine *a, double eps) {
    vw_affine id = vw_affine_identity();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            if (fabs(a->m[r][c] - id.m[r][c]) > eps) return 0;
    return 1;
}

void vw_affine_accumulate(vw_affine *out, const vw_affine *a, double w) {
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            out->m[r][c] += w * a->m[r][c];
}
