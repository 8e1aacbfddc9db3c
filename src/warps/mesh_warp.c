/* "type": "mesh": the mesh warp of Milliron et al. 2002 §6 over a tetrahedral cage, defined
 * forward (input -> output; the engine inverts it). Vertex i of the rest mesh gives one
 * term:
 *   T_i = A_i ∘ X_i:  X_i(x) = x − v_i,  A_i(u) = v*_i + E*_i E_i⁺ u
 * with E_i (E*_i) the rest (deformed) edges from v_i to its mesh neighbours as columns and
 * E_i⁺ = E_iᵀ (E_i E_iᵀ)⁻¹, the least-squares fit of the edges' deformation. Its weight
 *   w_i(x) = f_αβ(|x − v_i| / |E_i|) · Π_j f_γμ((x − v_i)·e_ij / |e_ij|²)
 * where |E_i| is the mean length of the edges e_ij at v_i and f_ab(t) = 1 for t ≤ a, 0 for
 * t ≥ b, 1 − S((t − a)/(b − a)) between, S(u) = u³(10 − 15u + 6u²) (C²). The product keeps
 * v_i's influence from reaching past its neighbours along each edge; the support is the
 * ball of radius β|E_i|, so the warp reaches β edges outside the cage and is the identity
 * beyond. docs/math.md has the details. */
#include "warps/warps.h"

#include "core/vec3.h"
#include "warps/cage_source.h"
#include "warps/json_read.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct vw__vertex {
    double v[3];
    double scale;     /* |E_i| */
    int first, count; /* its edges in edge_dir */
    double alpha, beta, gamma, mu;
} vw__vertex;

typedef struct vw__mesh {
    vw_tetmesh mesh; /* first: vw_cage_mesh_of */
    double alpha, beta, gamma, mu;
    vw__vertex *vert;
    double (*edge_dir)[3]; /* e_ij / |e_ij|² */
    vw_affine *T;
} vw__mesh;

/* f_ab(t) and its derivative f'_ab(t) = −30 u²(1 − u)² / (b − a) between a and b. */
static double vw__falloff_slope(double t, double a, double b, double *slope) {
    *slope = 0.0;
    if (t <= a) return 1.0;
    if (t >= b) return 0.0;
    double u = (t - a) / (b - a);
    *slope = -30.0 * u * u * (1.0 - u) * (1.0 - u) / (b - a);
    return 1.0 - u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

static double vw__falloff(double t, double a, double b) {
    double unused; /* inlined: the compiler drops the slope */
    return vw__falloff_slope(t, a, b, &unused);
}

typedef struct vw__term_ctx {
    const vw__mesh *m;
    int i;
} vw__term_ctx;

static double vw__weight(const void *ctx, const double x[3]) {
    const vw__term_ctx *c = ctx;
    const vw__vertex *v = &c->m->vert[c->i];
    double d[3] = {x[0] - v->v[0], x[1] - v->v[1], x[2] - v->v[2]};
    double w = vw__falloff(vw_norm(d) / v->scale, v->alpha, v->beta);
    for (int k = 0; k < v->count && w > 0.0; ++k)
        w *= vw__falloff(vw_dot(d, c->m->edge_dir[v->first + k]), v->gamma, v->mu);
    return w;
}

/* w_i and ∇w_i by the product rule, factor by factor in vw__weight's order (the same w):
 * ∇(P f(t)) = f ∇P + P f'(t) ∇t, with ∇t = d / (|d| |E_i|) for the radial factor and
 * e_ij / |e_ij|² for the edges'. Once a factor is 0 (t >= b, where f' = 0 too) both stay 0. */
static double vw__weight_grad(const void *ctx, const double x[3], double grad[3]) {
    const vw__term_ctx *c = ctx;
    const vw__vertex *v = &c->m->vert[c->i];
    double d[3] = {x[0] - v->v[0], x[1] - v->v[1], x[2] - v->v[2]}, slope, len = vw_norm(d);
    double w = vw__falloff_slope(len / v->scale, v->alpha, v->beta, &slope);
    for (int q = 0; q < 3; ++q) /* slope != 0 only for t > alpha >= 0, so len > 0 */
        grad[q] = slope != 0.0 ? slope * d[q] / (len * v->scale) : 0.0;
    for (int k = 0; k < v->count && w > 0.0; ++k) {
        const double *e = c->m->edge_dir[v->first + k];
        double f = vw__falloff_slope(vw_dot(d, e), v->gamma, v->mu, &slope);
        for (int q = 0; q < 3; ++q)
            grad[q] = grad[q] * f + w * slope * e[q];
        w *= f;
    }
    if (!(w > 0.0)) grad[0] = grad[1] = grad[2] = 0.0;
    return w;
}

typedef struct vw__fields {
    vw_term *terms;
    vw__term_ctx *ctx;
} vw__fields;

static void vw__destroy_params(void *params) {
    vw__mesh *m = params;
    if (!m) return;
    vw_tetmesh_free(&m->mesh);
    free(m->vert);
    free(m->edge_dir);
    free(m->T);
    free(m);
}

typedef struct vw__pair {
    int a, b;
} vw__pair;

static int vw__by_pair(const void *pa, const void *pb) {
    const vw__pair *x = pa, *y = pb;
    if (x->a != y->a) return (x->a > y->a) - (x->a < y->a);
    return (x->b > y->b) - (x->b < y->b);
}

/* the directed edges of the mesh, grouped by their first vertex, without repeats */
static vw__pair *vw__edges(const vw_tetmesh *m, size_t *count) {
    size_t n = 12 * (size_t)m->tet_count, k = 0;
    vw__pair *e = malloc((n ? n : 1) * sizeof *e);
    if (!e) return NULL;
    for (int t = 0; t < m->tet_count; ++t)
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b)
                if (a != b) e[k++] = (vw__pair){m->tets[t][a], m->tets[t][b]};
    qsort(e, k, sizeof *e, vw__by_pair);
    size_t u = 0;
    for (size_t i = 0; i < k; ++i)
        if (u == 0 || vw__by_pair(&e[i], &e[u - 1]) != 0) e[u++] = e[i];
    *count = u;
    return e;
}

/* A_i = E* Eᵀ (E Eᵀ)⁻¹ and T_i(x) = v*_i + A_i (x − v_i); -1 if the edges are coplanar */
static int vw__fit(const vw_tetmesh *m, int i, const vw__pair *e, int count, vw_affine *T) {
    double EEt[3][3] = {{0}}, SEt[3][3] = {{0}}, inv[3][3], A[3][3];
    for (int k = 0; k < count; ++k) {
        int j = e[k].b;
        double r[3], d[3];
        for (int q = 0; q < 3; ++q)
            r[q] = m->rest[j][q] - m->rest[i][q], d[q] = m->deformed[j][q] - m->deformed[i][q];
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                EEt[a][b] += r[a] * r[b], SEt[a][b] += d[a] * r[b];
    }
    if (vw_mat3_invert(EEt, inv)) return -1;
    vw_mat3_mul(SEt, inv, A);
    for (int r = 0; r < 3; ++r) {
        double c = m->deformed[i][r];
        for (int k = 0; k < 3; ++k)
            T->m[r][k] = A[r][k], c -= A[r][k] * m->rest[i][k];
        T->m[r][3] = c;
    }
    return 0;
}

static int vw__parse(const json_t *json, const char *path, void **params, vw_error *err) {
    static const char *const extra[] = {"falloff", NULL};
    static const char *const fkeys[] = {"alpha", "beta", "gamma", "mu", NULL};
    vw__mesh *m = calloc(1, sizeof *m);
    if (!m) return vw_fail(err, 1, "out of memory");
    m->alpha = 0.0, m->beta = 1.5, m->gamma = 1.0, m->mu = 1.5;
    const json_t *f = json_object_get(json, "falloff");
    char fpath[256], sub[288];
    vw_json_path_key(fpath, sizeof fpath, path, "falloff");
    double d[4] = {m->alpha, m->beta, m->gamma, m->mu};
    if (f && (vw_json_expect_object(f, fpath, err) || vw_json_check_keys(f, fpath, fkeys, err) ||
              vw_json_number_key(f, "alpha", fpath, &d[0], &m->alpha, err) ||
              vw_json_number_key(f, "beta", fpath, &d[1], &m->beta, err) ||
              vw_json_number_key(f, "gamma", fpath, &d[2], &m->gamma, err) ||
              vw_json_number_key(f, "mu", fpath, &d[3], &m->mu, err))) {
        free(m);
        return 2;
    }
    if (!(m->alpha >= 0.0 && m->beta > m->alpha)) {
        free(m);
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, fpath, "beta"),
                            "need 0 <= alpha < beta");
    }
    if (!(m->gamma >= 0.0 && m->mu > m->gamma)) {
        free(m);
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, fpath, "mu"),
                            "need 0 <= gamma < mu");
    }
    int rc = vw_cage_source_read(json, path, extra, &m->mesh, err);
    if (rc) {
        free(m);
        return rc;
    }
    size_t ne = 0;
    vw__pair *e = vw__edges(&m->mesh, &ne);
    int np = m->mesh.point_count;
    m->vert = calloc((size_t)np, sizeof *m->vert);
    m->edge_dir = malloc((ne ? ne : 1) * sizeof *m->edge_dir);
    m->T = calloc((size_t)np, sizeof *m->T);
    if (!e || !m->vert || !m->edge_dir || !m->T) {
        free(e);
        vw__destroy_params(m);
        return vw_fail(err, 1, "out of memory building the mesh warp");
    }
    for (int i = 0; i < np; ++i)
        m->vert[i].count = 0, m->T[i] = vw_affine_identity();
    for (size_t k = 0; k < ne;) {
        size_t j = k;
        int i = e[k].a;
        double len = 0.0;
        while (j < ne && e[j].a == i) {
            double r[3];
            for (int q = 0; q < 3; ++q)
                r[q] = m->mesh.rest[e[j].b][q] - m->mesh.rest[i][q];
            double l2 = vw_dot(r, r);
            len += sqrt(l2);
            for (int q = 0; q < 3; ++q)
                m->edge_dir[j][q] = r[q] / l2;
            ++j;
        }
        vw__vertex *v = &m->vert[i];
        memcpy(v->v, m->mesh.rest[i], sizeof v->v);
        v->first = (int)k, v->count = (int)(j - k);
        v->scale = len / (double)v->count;
        v->alpha = m->alpha, v->beta = m->beta, v->gamma = m->gamma, v->mu = m->mu;
        if (vw__fit(&m->mesh, i, e + k, v->count, &m->T[i])) {
            free(e);
            vw__destroy_params(m);
            return vw_fail(err, 2, "%s: the mesh's edges at point %d are coplanar", path, i);
        }
        k = j;
    }
    free(e);
    *params = m;
    return 0;
}

static void vw__destroy_fields(vw_fieldset *fields) {
    vw__fields *s = fields->storage;
    if (s) {
        free(s->terms);
        free(s->ctx);
        free(s);
    }
    memset(fields, 0, sizeof *fields);
}

static int vw__construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                         vw_error *err) {
    (void)ctx;
    const vw__mesh *m = params;
    int np = m->mesh.point_count, n = 0;
    vw__fields *s = calloc(1, sizeof *s);
    if (s) {
        s->terms = calloc((size_t)(np ? np : 1), sizeof *s->terms);
        s->ctx = calloc((size_t)(np ? np : 1), sizeof *s->ctx);
    }
    if (!s || !s->terms || !s->ctx) {
        out->storage = s;
        vw__destroy_fields(out);
        return vw_fail(err, 1, "out of memory building the mesh warp's fields");
    }
    for (int i = 0; i < np; ++i) {
        const vw__vertex *v = &m->vert[i];
        if (v->count == 0) continue; /* a point in no tetrahedron */
        s->ctx[n] = (vw__term_ctx){m, i};
        vw_term *t = &s->terms[n++];
        t->transform = m->T[i];
        t->strength = 1.0;
        t->weight_fn = vw__weight;
        t->weight_grad_fn = vw__weight_grad;
        t->ctx = &s->ctx[n - 1];
        t->has_support = 1;
        for (int q = 0; q < 3; ++q) {
            t->support_min[q] = v->v[q] - v->beta * v->scale;
            t->support_max[q] = v->v[q] + v->beta * v->scale;
        }
    }
    *out = (vw_fieldset){.terms = s->terms,
                         .count = n,
                         .method = VW_SCALE_DISPLACEMENT,
                         .storage = s,
                         .direction = VW_DEFINES_FORWARD};
    return 0;
}

static int vw__is_identity(const void *params) {
    return vw_tetmesh_is_identity(params); /* the params start with their mesh */
}

const vw_warp_class vw_warp_mesh = {
    .name = "mesh",
    .version = VW_WARP_CLASS_VERSION,
    .parse = vw__parse,
    .construct = vw__construct,
    .destroy_fields = vw__destroy_fields,
    .destroy_params = vw__destroy_params,
    .is_identity = vw__is_identity,
};
