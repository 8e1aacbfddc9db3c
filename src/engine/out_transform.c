#include "engine/out_transform.h"

#include "core/affine.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

double vw_transform_voxel_size(const double m[3][4]) {
    double L[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            L[r][c] = m[r][c];
    return cbrt(fabs(vw_mat3_det(L)));
}

void vw_transform_with_voxel_size(const double m[3][4], double voxel, double out[3][4]) {
    double now = vw_transform_voxel_size(m), k = now > 0.0 ? voxel / now : 1.0;
    if (fabs(k - 1.0) <= 1e-12) k = 1.0; /* the same size: the same transform, bit for bit */
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c)
            out[r][c] = m[r][c] * k;
        out[r][3] = m[r][3];
    }
}

int vw_out_transform_apply(void *user, const vw_file *in, int grid, double out[3][4]) {
    const vw_out_transform_spec *s = user;
    const vw_grid_info *g = vw_file_grid(in, grid);
    if (!s || !g) return 0;
    if (s->has_like)
        memcpy(out, s->like, sizeof s->like);
    else if (s->voxel_size > 0.0)
        vw_transform_with_voxel_size(g->index_to_world, s->voxel_size, out);
    else
        return 0;
    return memcmp(out, g->index_to_world, sizeof g->index_to_world) != 0;
}

int vw_out_transform_read_like(const char *path, double out[3][4], char *err, size_t errlen) {
    vw_file *f = NULL;
    if (vw_file_open(path, &f, err, errlen)) return 1;
    const vw_grid_info *pick = NULL;
    for (int i = 0; i < vw_file_grid_count(f) && !pick; ++i)
        if (vw_file_grid(f, i)->kind != VW_GRID_OTHER) pick = vw_file_grid(f, i);
    if (!pick && vw_file_grid_count(f) > 0) pick = vw_file_grid(f, 0);
    int rc = 0;
    if (!pick)
        snprintf(err, errlen, "--like %s: the file holds no grid to take a transform from", path),
            rc = 2;
    else if (!pick->linear_transform)
        snprintf(err, errlen, "--like %s: grid \"%s\" has a frustum (non-linear) transform", path,
                 pick->name),
            rc = 2;
    else
        memcpy(out, pick->index_to_world, sizeof pick->index_to_world);
    vw_file_close(f);
    return rc;
}
