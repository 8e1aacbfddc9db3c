#include "engine/voxel_values.h"

#include "core/affine.h"

#include <math.h>

static int vw__finite3(const double *p) {
    return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
}

/* J = ∂x/∂y of the inverse mapping at a lattice point, index space: forward differences
 * (the voxel's own cube filled its forward neighbours), else backward ones where the
 * forward neighbour has no preimage (a forward warp's edge, a field warp's) and the voxel
 * behind was not culled (a culled cube leaves its inner points unset). */
void vw_lattice_jacobian(const vw_lattice *l, int i, int j, int k, double J[3][3]) {
    const double *p = l->pos[vw_lattice_index(i, j, k)];
    for (int c = 0; c < 3; ++c) {
        int d[3] = {c == 0, c == 1, c == 2};
        int bi = i - d[0], bj = j - d[1], bk = k - d[2];
        const double *f = l->pos[vw_lattice_index(i + d[0], j + d[1], k + d[2])], *b = NULL;
        if (!vw__finite3(f)) {
            f = NULL;
            if (bi >= 0 && bj >= 0 && bk >= 0 && !l->culled[(bi * VW_BLOCK + bj) * VW_BLOCK + bk] &&
                vw__finite3(l->pos[vw_lattice_index(bi, bj, bk)]))
                b = l->pos[vw_lattice_index(bi, bj, bk)];
        }
        if (!f && !b) { /* no local frame to use */
            for (int r = 0; r < 3; ++r)
                for (int q = 0; q < 3; ++q)
                    J[r][q] = r == q;
            return;
        }
        for (int r = 0; r < 3; ++r)
            J[r][c] = f ? f[r] - p[r] : p[r] - b[r];
    }
}

/* Vectors are world-space: with L the index-to-world linear part, the world Jacobian of
 * the inverse mapping is L J L⁻¹. Contravariant vectors (velocities) move with the
 * forward warp: v' = (L J L⁻¹)⁻¹ v. Covariant ones (normals, gradients): v' = (L J L⁻¹)ᵀ v. */
void vw_transform_vector(int mode, const double J[3][3], const double L[3][3],
                         const double Linv[3][3], float *v) {
    double Jw[3][3], t[3][3], M[3][3], in[3] = {v[0], v[1], v[2]}, out[3];
    vw_mat3_mul(L, J, t);
    vw_mat3_mul(t, Linv, Jw);
    if (mode == 1) {
        if (vw_mat3_invert(Jw, M)) return;
    } else {
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                M[a][b] = Jw[b][a];
    }
    vw_mat3_apply(M, in, out);
    if (mode == 3) {
        double n = sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
        if (n > 0.0) out[0] /= n, out[1] /= n, out[2] /= n;
    }
    v[0] = (float)out[0], v[1] = (float)out[1], v[2] = (float)out[2];
}

/* A level-set value after a uniform growth by `scale`: the distance grows with it; beyond
 * the narrow band (|d| >= background) the voxel becomes inactive at ±background. */
int vw_scale_distance(float *v, double scale, float background) {
    double d = v[0] * scale;
    if (fabs(d) < background) {
        v[0] = (float)d;
        return 1;
    }
    v[0] = d < 0 ? -background : background;
    return 0;
}

/* 1/c if the index-space composite is c R with R a rotation and 0 < c <= 1 (within 1e-6;
 * input and output share the grid transform, so the same holds in world space), else 0. */
double vw_band_scale(const vw_mapping *m) {
    if (!m->affine) return 0.0;
    double c2 = 0.0;
    for (int k = 0; k < 3; ++k)
        c2 += m->composite.m[k][0] * m->composite.m[k][0];
    if (!(c2 > 0.0) || c2 > 1.0 + 1e-6) return 0.0;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            double dot = 0.0;
            for (int k = 0; k < 3; ++k)
                dot += m->composite.m[k][i] * m->composite.m[k][j];
            if (fabs(dot - (i == j) * c2) > 1e-6 * c2) return 0.0;
        }
    return fabs(c2 - 1.0) <= 1e-6 ? 1.0 : 1.0 / sqrt(c2);
}
