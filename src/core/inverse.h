/* inverse.h - inverting a fieldset's map: the engine's side of warps defined forward.
 *
 * For output point y, find x with F(x) = y by damped Newton: x ← x − λ J(x)⁻¹ (F(x) − y),
 * λ halved until the residual falls (a backtracking line search), started from each seed
 * in turn (the neighbouring solution, the caller's guess, y itself). A singular J takes a
 * gradient step instead. A solve that no seed brings below the tolerance is unresolved:
 * where no input point maps to y (a taper's far side), or Newton cannot find it. Where
 * det J ≤ 0 at the solution, F folds there (several x map to y; one is returned). */
#ifndef VW_INVERSE_H
#define VW_INVERSE_H

#include "core/framework.h"

typedef struct vw_solve_opts {
    double tolerance; /* |F(x) − y| accepted, world units */
    double step;      /* finite-difference step for a set without a Jacobian, world */
    int max_iterations;
} vw_solve_opts;

typedef struct vw_solve_result {
    double residual; /* |F(x) − y| at the returned x */
    int folded;      /* det J(x) <= 0 */
    int iterations;
} vw_solve_result;

/* Returns 0 with x (F(x) ≈ y), or -1 with x = NaN (unresolved). seeds: n points. */
int vw_fieldset_solve(const vw_fieldset *f, const double y[3], const double (*seeds)[3], int n,
                      const vw_solve_opts *o, double x[3], vw_solve_result *r);

#endif
