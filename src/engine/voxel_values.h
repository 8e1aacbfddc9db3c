/* voxel_values.h - what a sampled value becomes besides being resampled: vectors turned
 * by the local Jacobian of the inverse mapping, level-set distances scaled by a uniform
 * growth (docs/math.md, "Vectors and density"). */
#ifndef VW_VOXEL_VALUES_H
#define VW_VOXEL_VALUES_H

#include "engine/adaptive.h"
#include "engine/mapping.h"

/* J = ∂x/∂y of the inverse mapping at lattice point (i, j, k), index space. */
void vw_lattice_jacobian(const vw_lattice *l, int i, int j, int k, double J[3][3]);
/* mode 1 contravariant, 2 covariant, 3 covariant normalized; L: index-to-world linear part. */
void vw_transform_vector(int mode, const double J[3][3], const double L[3][3],
                         const double Linv[3][3], float *v);
/* Returns 1 if the voxel stays active (|v·scale| < background), else sets ±background. */
int vw_scale_distance(float *v, double scale, float background);
/* 1/c if the mapping is the similarity c R y + t with 0 < c <= 1, else 0. */
double vw_band_scale(const vw_mapping *m);

#endif
