/* affine.h - affine transformations of 3-space as 3x4 matrices (column vectors):
 * T(x) = A x + t, stored as m[r][c] with A = m[.][0..2], t = m[.][3].
 * These are the transformations T_i of the framework (Milliron et al. 2002, §3.1). */
#ifndef VW_AFFINE_H
#define VW_AFFINE_H

typedef struct vw_affine {
    double m[3][4];
} vw_affine;

vw_affine vw_affine_identity(void);
vw_affine vw_affine_translation(const double t[3]);
/* a ∘ b: first b, then a. */
vw_affine vw_affine_compose(const vw_affine *a, const vw_affine *b);
/* Returns 0 and writes the inverse, or -1 when the linear part is singular. */
int vw_affine_invert(const vw_affine *a, vw_affine *inverse);
/* out = a(p); out may alias p. Inline: the fills call it per point. */
static inline void vw_affine_apply(const vw_affine *a, const double p[3], double out[3]) {
    double t[3];
    for (int r = 0; r < 3; ++r)
        t[r] = a->m[r][0] * p[0] + a->m[r][1] * p[1] + a->m[r][2] * p[2] + a->m[r][3];
    out[0] = t[0], out[1] = t[1], out[2] = t[2];
}
/* Applies the linear part only (a direction). */
void vw_affine_apply_linear(const vw_affine *a, const double v[3], double out[3]);
double vw_affine_det(const vw_affine *a);
int vw_affine_is_identity(const vw_affine *a, double eps);
/* Weighted sum of transformations as matrix addition (§3.2): out += w * a. */
void vw_affine_accumulate(vw_affine *out, const vw_affine *a, double w);
vw_affine vw_affine_zero(void);

/* 3x3 helpers shared by the construction functions. */
double vw_mat3_det(const double m[3][3]);
int vw_mat3_invert(const double m[3][3], double out[3][3]);
void vw_mat3_mul(const double a[3][3], const double b[3][3], double out[3][3]);
void vw_mat3_apply(const double m[3][3], const double v[3], double out[3]);
/* out = m [p, 1] for a bare 3x4 matrix (a grid's index_to_world); out may not alias p. */
void vw_mat34_apply(const double m[3][4], const double p[3], double out[3]);
/* The same for composing (a ∘ b: first b, then a) and inverting bare 3x4 matrices
 * (vw_affine_compose / vw_affine_invert on them; inverting returns -1 when singular). */
void vw_mat34_compose(const double a[3][4], const double b[3][4], double out[3][4]);
int vw_mat34_invert(const double m[3][4], double out[3][4]);

#endif
