#include "core/inverse.h"

#include <math.h>
#include <string.h>

/* r = F(x) − y and J = dF/dx at x (one call when the set gives both); returns |r|. */
static double vw__residual(const vw_fieldset *f, const vw_solve_opts *o, const double x[3],
                           const double y[3], double r[3], double J[3][3]) {
    double fx[3];
    vw_fieldset_evaluate_jacobian(f, x, o->step, fx, J);
    for (int q = 0; q < 3; ++q)
        r[q] = fx[q] - y[q];
    double n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    return isfinite(n) ? n : INFINITY;
}

/* One Newton run from x (in place), J the Jacobian at the x returned. Every trial point is
 * evaluated with its Jacobian: an accepted one (nearly all of them) needs it for the next
 * step or for the fold test, so a set that computes both at once pays one call per step.
 * Returns 0 when the residual is within tolerance. */
static int vw__newton(const vw_fieldset *f, const double y[3], const vw_solve_opts *o, double x[3],
                      double J[3][3], vw_solve_result *res) {
    double r[3], rn = vw__residual(f, o, x, y, r, J);
    res->residual = rn;
    for (int it = 0; it < o->max_iterations; ++it) {
        res->iterations++;
        if (rn <= o->tolerance) break;
        if (!isfinite(rn)) return -1; /* no map here (or it overflowed) */
        double Ji[3][3], dx[3];
        if (vw_mat3_invert(J, Ji) == 0) {
            vw_mat3_apply(Ji, r, dx);
        } else { /* singular: steepest descent on |r|², dx = Jᵀ r scaled to |r| */
            double g[3] = {0, 0, 0};
            for (int a = 0; a < 3; ++a)
                for (int b = 0; b < 3; ++b)
                    g[a] += J[b][a] * r[b];
            double gn = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            if (!(gn > 0.0)) return -1;
            for (int q = 0; q < 3; ++q)
                dx[q] = g[q] * rn / gn;
        }
        double lambda = 1.0, trial[3], rt[3], Jt[3][3], rtn = INFINITY;
        for (; lambda > 1e-4; lambda *= 0.5) {
            for (int q = 0; q < 3; ++q)
                trial[q] = x[q] - lambda * dx[q];
            rtn = vw__residual(f, o, trial, y, rt, Jt);
            if (rtn < rn * (1.0 - 1e-4 * lambda)) break;
        }
        if (!(rtn < rn)) break; /* no descent: stuck */
        memcpy(x, trial, sizeof trial);
        memcpy(r, rt, sizeof rt);
        memcpy(J, Jt, sizeof Jt);
        rn = rtn;
    }
    res->residual = rn;
    return rn <= o->tolerance ? 0 : -1;
}

int vw_fieldset_solve(const vw_fieldset *f, const double y[3], const double (*seeds)[3], int n,
                      const vw_solve_opts *o, double x[3], vw_solve_result *r) {
    memset(r, 0, sizeof *r);
    /* a closed form, where the set has one: no fold there, the residual its rounding's */
    if (f->methods && f->methods->inverse && f->methods->inverse(f, y, x) == 0) return 0;
    double best[3] = {NAN, NAN, NAN}, best_res = INFINITY, best_J[3][3] = {{0}};
    for (int s = 0; s < n; ++s) {
        double t[3] = {seeds[s][0], seeds[s][1], seeds[s][2]}, J[3][3];
        if (!(isfinite(t[0]) && isfinite(t[1]) && isfinite(t[2]))) continue;
        vw_solve_result one = {0};
        int ok = vw__newton(f, y, o, t, J, &one) == 0;
        r->iterations += one.iterations;
        if (one.residual < best_res) {
            best_res = one.residual;
            memcpy(best, t, sizeof t);
            memcpy(best_J, J, sizeof J);
        }
        if (ok) break;
    }
    r->residual = best_res;
    if (!(best_res <= o->tolerance)) {
        x[0] = x[1] = x[2] = NAN;
        return -1;
    }
    memcpy(x, best, sizeof best);
    r->folded = !(vw_mat3_det(best_J) > 0.0);
    return 0;
}
