#include "engine/displacement_map.h"

#include "core/affine.h"

#include <math.h>

void vw_displacement_leaf(const vw_lattice *l, const vw_mapping *m, int lx, int ly, int lz,
                          const int32_t block[3], const double in_i2w[3][4],
                          const double out_i2w[3][4], float *values) {
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y)
            for (int z = 0; z < 8; ++z) {
                int i = lx * 8 + x, j = ly * 8 + y, k = lz * 8 + z;
                float *v = values + 3 * (size_t)((x << 6) | (y << 3) | z);
                const double *pos = l->pos[vw_lattice_index(i, j, k)];
                double yi[3] = {(double)block[0] + i, (double)block[1] + j, (double)block[2] + k};
                double exact[3];
                v[0] = v[1] = v[2] = 0.0f;
                if (l->culled[(i * VW_BLOCK + j) * VW_BLOCK + k]) {
                    /* the sampler skipped it (nothing it maps to is active): the field warp
                     * still needs D here to interpolate next to the voxels that are */
                    vw_mapping_eval(m, yi, exact);
                    pos = exact;
                }
                if (!(isfinite(pos[0]) && isfinite(pos[1]) && isfinite(pos[2])))
                    continue; /* no preimage */
                double from[3], to[3];
                vw_mat34_apply(in_i2w, pos, from);
                vw_mat34_apply(out_i2w, yi, to);
                for (int a = 0; a < 3; ++a)
                    v[a] = (float)(from[a] - to[a]);
            }
}
