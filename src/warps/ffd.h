/* ffd.h - free-form deformations (Sederberg–Parry 1986; Milliron et al. 2002 §4.2, §5.1),
 * defined forward: F maps an input point to the output.
 *   "basis": "bernstein" (contract) — F(x) = Σ B_i(s) B_j(t) B_k(r) T_ijk(x) inside the
 *            lattice, x outside (src/warps/ffd.c);
 *   "basis": "bspline" — uniform cubic B-splines, each control point's term reaching two
 *            cells around it (src/warps/ffd_bspline.c).
 * T_ijk(x) = P'_ijk + A_ijk (x − P_ijk): the translation P' − P for a plain lattice, with
 * "frames" the §5.1 variant whose control points also turn (and scale) space. */
#ifndef VW_FFD_H
#define VW_FFD_H

#include "core/framework.h"
#include "warps/lattice.h"

typedef enum vw_ffd_basis { VW_FFD_BERNSTEIN = 0, VW_FFD_BSPLINE = 1 } vw_ffd_basis;

typedef struct vw_ffd_params {
    vw_ffd_basis basis;
    vw_ffd_lattice lattice;
} vw_ffd_params;

/* T_ijk(x) for control point n = vw_ffd_index(i, j, k) with rest point P. */
void vw_ffd_term_apply(const vw_ffd_lattice *l, int n, const double P[3], const double x[3],
                       double out[3]);
/* The B-spline basis's fields (ffd_bspline.c). */
int vw_ffd_bspline_construct(const vw_ffd_params *p, vw_fieldset *out, vw_error *err);
void vw_ffd_bspline_destroy(vw_fieldset *f);

#endif
