/* lattice.h - the control lattice of the free-form deformations (src/warps/ffd*.c):
 * rest points P_ijk = C + U i/(L−1) + V j/(M−1) + W k/(N−1), their deformed positions
 * P'_ijk (index (i·M + j)·N + k, the contract's order) and, for the §5.1 variant, a
 * linear frame A_ijk at each point. */
#ifndef VW_LATTICE_H
#define VW_LATTICE_H

#include "core/error.h"

#include <jansson.h>

enum { VW_LATTICE_MAX_POINTS = 1 << 18 };

typedef struct vw_ffd_lattice {
    double origin[3];
    double B[3][3];         /* columns U, V, W */
    double Binv[3][3];      /* (s, t, r) = Binv (x − C) */
    int count[3];           /* L, M, N */
    double (*points)[3];    /* P'_ijk */
    double (*frames)[3][3]; /* A_ijk, or NULL (every A = I) */
} vw_ffd_lattice;

static inline int vw_ffd_index(const vw_ffd_lattice *l, int i, int j, int k) {
    return (i * l->count[1] + j) * l->count[2] + k;
}

/* Reads "lattice", "points" and the optional "frames" of the FFD object at `path`;
 * max_per_axis bounds L, M and N. Errors name the JSON path. */
int vw_ffd_lattice_parse(const json_t *json, const char *path, int max_per_axis,
                         vw_ffd_lattice *out, vw_error *err);
void vw_ffd_lattice_free(vw_ffd_lattice *l);
/* The rest point P_ijk. */
void vw_ffd_rest_point(const vw_ffd_lattice *l, int i, int j, int k, double p[3]);
/* Lattice coordinates (s, t, r) of world point x: x = C + sU + tV + rW. */
void vw_ffd_local(const vw_ffd_lattice *l, const double x[3], double str[3]);
/* Copies a lattice (points and frames included). Returns -1 when out of memory. */
int vw_ffd_lattice_copy(const vw_ffd_lattice *from, vw_ffd_lattice *to);
/* 1 if a and b have the same rest lattice (origin, axes, counts) and both or neither have
 * frames: then their control points can be interpolated. */
int vw_ffd_lattice_compatible(const vw_ffd_lattice *a, const vw_ffd_lattice *b);

#endif
