/* The affine warp: {"type": "affine", "matrix": [[...4], [...4], [...4]]} (optionally a 4th
 * row [0,0,0,1]) is the forward map x_out = M [x_in, 1]. Inverse-mapped, it is the single
 * transformation T = M⁻¹ with weight 1 (Milliron et al. 2002, §3). */
#include "warps/warps.h"

#include "warps/json_read.h"

#include <math.h>
#include <stdlib.h>

typedef struct vw__affine_params {
    vw_affine forward;
    vw_affine inverse;
} vw__affine_params;

static int vw__affine_parse(const json_t *json, const char *path, void **params, vw_error *err) {
    static const char *const keys[] = {"type", "matrix", "comment", NULL};
    if (vw_json_check_keys(json, path, keys, err)) return 2;
    const json_t *rows;
    char mpath[128], rpath[160], epath[192];
    if (vw_json_array_key(json, "matrix", path, 4, &rows, err)) return 2;
    vw_json_path_key(mpath, sizeof mpath, path, "matrix");
    size_t nrows = json_array_size(rows);
    if (nrows != 3 && nrows != 4)
        return vw_json_fail(err, mpath, "expected 3 or 4 rows of 4 numbers");
    vw__affine_params *p = calloc(1, sizeof *p);
    if (!p) return vw_fail(err, 1, "out of memory");
    for (size_t r = 0; r < nrows; ++r) {
        const json_t *row = json_array_get(rows, r);
        vw_json_path_index(rpath, sizeof rpath, mpath, r);
        if (!json_is_array(row) || json_array_size(row) != 4) {
            free(p);
            return vw_json_fail(err, rpath, "expected a row of 4 numbers");
        }
        for (size_t c = 0; c < 4; ++c) {
            double v;
            if (vw_json_number(json_array_get(row, c),
                               vw_json_path_index(epath, sizeof epath, rpath, c), &v, err)) {
                free(p);
                return 2;
            }
            if (r < 3) {
                p->forward.m[r][c] = v;
            } else if (v != (c == 3 ? 1.0 : 0.0)) {
                free(p);
                return vw_json_fail(err, epath, "the 4th row must be [0, 0, 0, 1]");
            }
        }
    }
    if (vw_affine_invert(&p->forward, &p->inverse)) {
        free(p);
        return vw_json_fail(err, mpath, "singular matrix (it flattens space; no inverse)");
    }
    *params = p;
    return 0;
}

static int vw__affine_construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                                vw_error *err) {
    (void)ctx;
    const vw__affine_params *p = params;
    *out = (vw_fieldset){.method = VW_SCALE_DISPLACEMENT};
    vw_term term = {.transform = p->inverse, .strength = 1.0};
    return vw_fieldset_one_term(&term, out, err);
}

static int vw__affine_is_identity(const void *params) {
    const vw__affine_params *p = params;
    return vw_affine_is_identity(&p->forward, 0.0);
}

static vw__affine_params *vw__affine_new(const vw_affine *forward) {
    vw__affine_params *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->forward = *forward;
    if (vw_affine_invert(&p->forward, &p->inverse)) {
        free(p);
        return NULL;
    }
    return p;
}

/* The forward maps at time t: M(t) = (t·Δ) ∘ M_a with Δ = M_b ∘ M_a⁻¹ and t·Δ the
 * composition method of §3.3 (scaled_transform.h: Δ = translate · rotate · scale · shear,
 * each part scaled by t), so a turn turns and a stretch stretches instead of passing
 * through a flattened matrix. Ends: M_a NULL is the identity (M(t) = t·M_b, A's side of a
 * morph); M_b NULL means from M_a⁻¹ to the identity, M(t) = (t·M_a) ∘ M_a⁻¹ (B's side:
 * B is taken back onto A and then as far as A's side takes A, so both meet). */
static int vw__affine_interpolate(const void *params_a, const void *params_b, double t,
                                  void **params_out, vw_error *err) {
    const vw__affine_params *a = params_a, *b = params_b;
    *params_out = NULL;
    if (!a && !b) return vw_fail(err, 2, "affine: nothing to interpolate");
    vw_affine from = a ? (b ? a->forward : a->inverse) : vw_affine_identity();
    vw_affine to = b ? b->forward : vw_affine_identity();
    vw_affine from_inv = a ? (b ? a->inverse : a->forward) : vw_affine_identity();
    vw_affine delta = vw_affine_compose(&to, &from_inv), at;
    double det = vw_affine_det(&delta);
    if (!(det > 0.0))
        return vw_fail(err, 2,
                       "affine: the matrix between the two ends mirrors space (determinant "
                       "%g), so no turn and stretch leads from one to the other",
                       det);
    if (t <= 0.0) {
        at = from;
    } else if (t >= 1.0) {
        at = to;
    } else {
        vw_affine step = vw_affine_scaled(&delta, t, VW_SCALE_COMPOSITION);
        at = vw_affine_compose(&step, &from);
    }
    vw__affine_params *p = vw__affine_new(&at);
    if (!p) return vw_fail(err, 1, "affine: the interpolated matrix is singular at t = %g", t);
    *params_out = p;
    return 0;
}

const vw_warp_class vw_warp_affine = {
    .name = "affine",
    .version = VW_WARP_CLASS_VERSION,
    .parse = vw__affine_parse,
    .construct = vw__affine_construct,
    .destroy_fields = vw_fieldset_free_storage,
    .destroy_params = free,
    .is_identity = vw__affine_is_identity,
    .interpolate = vw__affine_interpolate,
};
