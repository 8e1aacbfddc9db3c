/* "type": "tets": piecewise affine over a tetrahedral cage (contract, "Warps defined
 * forward"). Forward: x in rest tetrahedron τ with barycentric λ goes to Σ λ_v P'_v;
 * outside every tetrahedron F(x) = x. Its inverse is exact, so the set is inverse-defined:
 * D(y) locates y in the *deformed* mesh (the core BVH over the deformed tetrahedra's
 * boxes) and carries its barycentric coordinates back to the rest one. Where y lies in no
 * deformed tetrahedron, D(y) = y when y is also outside the rest mesh (F(y) = y there) and
 * no point maps to y otherwise (NaN: background). */
#include "warps/warps.h"

#include "core/bvh.h"
#include "core/vec3.h"
#include "warps/cage_source.h"
#include "warps/tet_grid.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* barycentric slack: a point on a shared face belongs to both of its tetrahedra */
#define VW_TET_EPS 1e-10

typedef struct vw__tets {
    vw_tetmesh mesh; /* first: vw_cage_mesh_of */
    vw_tet_maps maps;
    vw_bvh deformed, rest;
    vw_tet_grid deformed_grid, rest_grid; /* the same boxes in buckets (point location) */
    vw_bvh sharp_deformed, sharp_rest;    /* the flat and inverted tetrahedra alone */
    unsigned char *inverted; /* deformed tetrahedron of negative volume: the mesh folds */
    int inverted_count;
    vw_bvh folds;          /* the inverted tetrahedra alone (deformed), */
    int *fold_tet;         /* their numbers in the mesh */
    int (*moved_faces)[3]; /* the boundary faces (no other tetrahedron shares them) whose */
    int moved_face_count;  /* corners move, */
    vw_bvh faces_deformed, faces_rest; /* over their deformed and rest boxes */
    unsigned long id;                  /* unique per parsed mesh (the walk's cache key) */
    int (*neighbour)[4];               /* across the face opposite corner k; -1 on the boundary */
    double (*face_gradient)[4];        /* |∇λ_k| in the deformed mesh (distance = λ_k / it) */
    double def_lo[3], def_hi[3];       /* bboxes of the meshes */
    double rest_lo[3], rest_hi[3];
    double kink; /* K: any two linear parts of D (the tetrahedra's, the identity) differ by <= K */
} vw__tets;

typedef struct vw__fields {
    const vw__tets *t;
    /* A ball of radius at most this (world) may be interpolated across the faces between
     * tetrahedra (near_sharp); larger ones that cross a face are sharp. */
    double kink_radius;
} vw__fields;

static int vw__inside(const double B[3][4], const double p[3]) {
    double s = 0.0;
    for (int r = 0; r < 3; ++r) {
        double l = B[r][0] * p[0] + B[r][1] * p[1] + B[r][2] * p[2] + B[r][3];
        if (l < -VW_TET_EPS) return 0;
        s += l;
    }
    return s <= 1.0 + VW_TET_EPS;
}

typedef struct vw__locate {
    const vw__tets *t;
    const double *p;
    int use_rest;
} vw__locate;

static int vw__visit_fold(void *user, int prim);

static int vw__visit_locate(void *user, int prim) {
    const vw__locate *l = user;
    if (l->use_rest) return vw__inside(l->t->maps.rest_bary[prim], l->p) ? prim + 1 : 0;
    if (l->t->maps.flat[prim]) return 0;
    return vw__inside(l->t->maps.def_bary[prim], l->p) ? prim + 1 : 0;
}

/* an inverted tetrahedron (the folds BVH numbers them in order) holding p */
static int vw__visit_fold(void *user, int prim) {
    const vw__locate *l = user;
    return vw__inside(l->t->maps.def_bary[l->t->fold_tet[prim]], l->p);
}

/* A bucket longer than this is searched through the BVH instead. */
#define VW_TET_BUCKET_MAX 64

/* the deformed (use_rest 0) or rest tetrahedron holding p, or -1 */
static int vw__locate_in(const vw__tets *t, const double p[3], int use_rest) {
    vw__locate l = {t, p, use_rest};
    const int *list;
    int n = vw_tet_grid_bucket(use_rest ? &t->rest_grid : &t->deformed_grid, p, &list);
    if (n >= 0 && n <= VW_TET_BUCKET_MAX) {
        for (int i = 0; i < n; ++i)
            if (vw__visit_locate(&l, list[i])) return list[i];
        return -1;
    }
    return vw_bvh_query_point(use_rest ? &t->rest : &t->deformed, p, vw__visit_locate, &l) - 1;
}

/* The four barycentric coordinates of p in deformed tetrahedron k. */
static void vw__bary4(const vw__tets *t, int k, const double p[3], double l[4]) {
    const double(*B)[4] = t->maps.def_bary[k];
    l[0] = 1.0;
    for (int r = 0; r < 3; ++r) {
        l[r + 1] = B[r][0] * p[0] + B[r][1] * p[1] + B[r][2] * p[2] + B[r][3];
        l[0] -= l[r + 1];
    }
}

/* The last tetrahedron found by this thread: successive evaluations are lattice
 * neighbours, so walking from it across the face of the most negative barycentric
 * coordinate finds the next one in a step or two; the BVH answers when the walk leaves
 * the mesh or takes too long. */
static _Thread_local struct {
    unsigned long owner; /* the mesh's id: a freed mesh's address may be reused */
    int tet;
} vw__last;
static _Atomic unsigned long vw__next_id = 1;

static int vw__locate_deformed(const vw__tets *t, const double p[3]) {
    int k = vw__last.owner == t->id && vw__last.tet < t->mesh.tet_count ? vw__last.tet : -1;
    for (int step = 0; k >= 0 && step < 8 && !t->maps.flat[k]; ++step) {
        double l[4];
        vw__bary4(t, k, p, l);
        int worst = 0;
        for (int c = 1; c < 4; ++c)
            if (l[c] < l[worst]) worst = c;
        if (l[worst] >= -VW_TET_EPS) {
            vw__last.tet = k;
            return k;
        }
        k = t->neighbour[k][worst];
    }
    k = vw__locate_in(t, p, 0);
    if (k >= 0) vw__last.owner = t->id, vw__last.tet = k;
    return k;
}

static void vw__evaluate(const vw_fieldset *f, const double y[3], double x[3]) {
    const vw__tets *t = ((const vw__fields *)f->self)->t;
    int k = vw__locate_deformed(t, y);
    if (k >= 0) {
        vw_affine a;
        memcpy(a.m, t->maps.to_rest[k], sizeof a.m);
        vw_affine_apply(&a, y, x);
        return;
    }
    if (vw__locate_in(t, y, 1) >= 0) {
        x[0] = x[1] = x[2] = NAN;
        return;
    }
    memmove(x, y, 3 * sizeof(double));
}

static void vw__jacobian(const vw_fieldset *f, const double y[3], double J[3][3]) {
    const vw__tets *t = ((const vw__fields *)f->self)->t;
    int k = vw__locate_deformed(t, y);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            J[r][c] = k >= 0 ? t->maps.to_rest[k][r][c] : (r == c);
}

/* Sharp where the ball may hold the boundary of a cage that moves there: the map jumps to
 * the identity, or to "nothing maps here", a discontinuity the sampler's check points can
 * miss; where it may meet a flat or inverted tetrahedron (a fold: the preimage found
 * jumps between the tetrahedra that overlap there); and where it crosses the faces between
 * tetrahedra (kinks: the map stays continuous) unless they are too weak to matter: the
 * 27-point checks do not bound a kink's error (a kink plane can pass between the check
 * points: 0.16 voxels against a 0.1 tolerance on the benchmark's twisted cage), but every
 * linear part of D lies within K/2 of one matrix, so D minus that linear map is
 * (K/2)-Lipschitz and the trilinear interpolant of a cube of diagonal d is off by at most
 * K d / 2: a ball of radius r, whose half-size cubes are interpolated, is safe when
 * K r / 2 <= the tolerance (kink_radius). The boundary is tested face by face (the ball
 * against the face's plane within its box), not by the boxes of the tetrahedra behind it,
 * which reach a tetrahedron's depth into the cage. */
typedef struct vw__ball {
    const vw__tets *t;
    const double (*p)[3]; /* the faces' points: deformed or rest */
    const double *c;
    double r;
} vw__ball;

static int vw__visit_face(void *user, int prim) {
    const vw__ball *b = user;
    const int *v = b->t->moved_faces[prim];
    const double *a = b->p[v[0]];
    double e1[3], e2[3], d[3], n[3];
    for (int q = 0; q < 3; ++q)
        e1[q] = b->p[v[1]][q] - a[q], e2[q] = b->p[v[2]][q] - a[q], d[q] = b->c[q] - a[q];
    vw_cross(e1, e2, n);
    double dist = vw_dot(n, d); /* the ball meets the face's box (the BVH said so) */
    return dist * dist <= b->r * b->r * vw_dot(n, n);
}

static int vw__visit_sharp(void *user, int prim) {
    (void)user, (void)prim;
    return 1;
}

static int vw__near_sharp(const vw_fieldset *f, const double c[3], double r) {
    const vw__fields *fs = f->self;
    const vw__tets *t = fs->t;
    int k = vw__locate_deformed(t, c);
    if (k >= 0 && !t->inverted_count) { /* a ball inside one tetrahedron: affine */
        double l[4];
        vw__bary4(t, k, c, l);
        int inside = 1;
        for (int q = 0; q < 4; ++q)
            inside &= l[q] >= r * t->face_gradient[k][q];
        if (inside) return 0;
    }
    if (k < 0 && !vw_bvh_query_ball(&t->deformed, c, r, vw__visit_sharp, NULL) &&
        !vw_bvh_query_ball(&t->rest, c, r, vw__visit_sharp, NULL))
        return 0;                      /* off both meshes: the identity */
    if (r > fs->kink_radius) return 1; /* faces between tetrahedra: kinks too strong here */
    vw__ball bd = {t, (const double(*)[3])t->mesh.deformed, c, r};
    vw__ball br = {t, (const double(*)[3])t->mesh.rest, c, r};
    return vw_bvh_query_ball(&t->faces_deformed, c, r, vw__visit_face, &bd) ||
           vw_bvh_query_ball(&t->faces_rest, c, r, vw__visit_face, &br) ||
           vw_bvh_query_ball(&t->sharp_deformed, c, r, vw__visit_sharp, NULL) ||
           vw_bvh_query_ball(&t->sharp_rest, c, r, vw__visit_sharp, NULL);
}

/* F of a box: the box itself (outside the rest mesh F is the identity) and the deformed
 * boxes of the tetrahedra whose rest boxes meet it */
typedef struct vw__image {
    const vw__tets *t;
    const double *box_lo, *box_hi;
    double *lo, *hi;
} vw__image;

static int vw__visit_image(void *user, int prim) {
    vw__image *im = user;
    const vw_bvh *d = &im->t->deformed, *r = &im->t->rest;
    for (int q = 0; q < 3; ++q) /* the ball's candidates that meet the box itself */
        if (r->prim_lo[prim][q] > im->box_hi[q] || r->prim_hi[prim][q] < im->box_lo[q]) return 0;
    for (int q = 0; q < 3; ++q) {
        im->lo[q] = fmin(im->lo[q], d->prim_lo[prim][q]);
        im->hi[q] = fmax(im->hi[q], d->prim_hi[prim][q]);
    }
    return 0;
}

static int vw__image_bounds(const vw_fieldset *f, const double lo[3], const double hi[3],
                            double out_lo[3], double out_hi[3]) {
    const vw__tets *t = ((const vw__fields *)f->self)->t;
    double c[3], r2 = 0.0;
    for (int q = 0; q < 3; ++q) {
        c[q] = 0.5 * (lo[q] + hi[q]);
        r2 += 0.25 * (hi[q] - lo[q]) * (hi[q] - lo[q]);
        out_lo[q] = lo[q], out_hi[q] = hi[q];
    }
    vw__image im = {t, lo, hi, out_lo, out_hi};
    vw_bvh_query_ball(&t->rest, c, sqrt(r2), vw__visit_image, &im);
    return 0;
}

/* Exactly affine over a box whose 8 corners lie in one deformed tetrahedron (it is
 * convex, so it holds the whole box; its map there is to_rest), or over a box that meets
 * neither mesh's bbox (the identity). */
static int vw__affine_over(const vw_fieldset *f, const double lo[3], const double hi[3],
                           vw_affine *A) {
    const vw__tets *t = ((const vw__fields *)f->self)->t;
    int off_deformed = 0, off_rest = 0;
    for (int q = 0; q < 3; ++q) {
        off_deformed |= lo[q] > t->def_hi[q] || hi[q] < t->def_lo[q];
        off_rest |= lo[q] > t->rest_hi[q] || hi[q] < t->rest_lo[q];
    }
    if (off_deformed && off_rest) {
        *A = vw_affine_identity();
        return 1;
    }
    double c[3] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
    if (t->inverted_count) { /* a fold: the voxels are evaluated one by one, and counted */
        double r2 = 0.0;
        for (int q = 0; q < 3; ++q)
            r2 += 0.25 * (hi[q] - lo[q]) * (hi[q] - lo[q]);
        if (vw_bvh_query_ball(&t->folds, c, sqrt(r2), vw__visit_sharp, NULL)) return 0;
    }
    int k = vw__locate_deformed(t, c);
    if (k < 0) return 0;
    for (int n = 0; n < 8; ++n) {
        double p[3] = {(n & 1) ? hi[0] : lo[0], (n & 2) ? hi[1] : lo[1], (n & 4) ? hi[2] : lo[2]};
        if (!vw__inside(t->maps.def_bary[k], p)) return 0;
    }
    memcpy(A->m, t->maps.to_rest[k], sizeof A->m);
    return 1;
}

/* The pieces over a box: the deformed tetrahedra whose boxes meet it (not the flat ones,
 * which no evaluation picks either), each with its barycentric coordinates as planes and
 * to_rest as map. The list holds every tetrahedron that reaches the box, so a point of
 * the box in none lies outside the deformed mesh: D is the identity there or, inside the
 * rest mesh, nothing (vw__evaluate), which is the outside the sampler may cull. */
typedef struct vw__pieces {
    const vw__tets *t;
    int max, n;
    vw_affine_piece *out;
} vw__pieces;

static int vw__visit_piece(void *user, int prim) {
    vw__pieces *pc = user;
    const vw__tets *t = pc->t;
    if (t->maps.flat[prim]) return 0;
    if (pc->n == pc->max) return 1; /* too many: stop */
    vw_affine_piece *p = &pc->out[pc->n++];
    memcpy(p->map.m, t->maps.to_rest[prim], sizeof p->map.m);
    const double(*B)[4] = t->maps.def_bary[prim];
    for (int c = 0; c < 4; ++c) /* λ_0 = 1 − λ_1 − λ_2 − λ_3 */
        p->plane[0][c] = (c == 3) - B[0][c] - B[1][c] - B[2][c];
    memcpy(p->plane[1], B, 3 * sizeof B[0]);
    p->next[0] = prim; /* the mesh's number, until the neighbours are known */
    return 0;
}

/* A hash table from the mesh's tetrahedron numbers to the pieces' (open addressing). */
enum { VW_TET_HASH = 1024 };

static int vw__hash_slot(const int *keys, int tet) {
    unsigned h = ((unsigned)tet * 2654435761u) & (VW_TET_HASH - 1);
    while (keys[h] >= 0 && keys[h] != tet)
        h = (h + 1) & (VW_TET_HASH - 1);
    return (int)h;
}

static int vw__affine_pieces(const vw_fieldset *f, const double lo[3], const double hi[3], int max,
                             vw_affine_piece *pieces, vw_pieces_outside *outside) {
    const vw__tets *t = ((const vw__fields *)f->self)->t;
    if (t->inverted_count) { /* a fold: the voxels are evaluated one by one, and counted */
        double c[3], r2 = 0.0;
        for (int q = 0; q < 3; ++q) {
            c[q] = 0.5 * (lo[q] + hi[q]);
            r2 += 0.25 * (hi[q] - lo[q]) * (hi[q] - lo[q]);
        }
        if (vw_bvh_query_ball(&t->folds, c, sqrt(r2), vw__visit_sharp, NULL)) return -1;
    }
    vw__pieces pc = {t, max < VW_TET_HASH / 2 ? max : VW_TET_HASH / 2, 0, pieces};
    if (vw_bvh_query_box(&t->deformed, lo, hi, vw__visit_piece, &pc)) return -1;
    int keys[VW_TET_HASH], index[VW_TET_HASH];
    for (int h = 0; h < VW_TET_HASH; ++h)
        keys[h] = -1;
    for (int i = 0; i < pc.n; ++i) {
        int h = vw__hash_slot(keys, pieces[i].next[0]);
        keys[h] = pieces[i].next[0], index[h] = i;
    }
    for (int i = 0; i < pc.n; ++i) { /* plane r is λ_r: across it lies neighbour[tet][r] */
        const int *across = t->neighbour[pieces[i].next[0]];
        for (int r = 0; r < 4; ++r) {
            int h = across[r] >= 0 ? vw__hash_slot(keys, across[r]) : -1;
            pieces[i].next[r] = across[r] < 0            ? VW_PIECE_BOUNDARY
                                : h >= 0 && keys[h] >= 0 ? index[h]
                                                         : -1;
        }
    }
    outside->described = 1;
    outside->map = vw_affine_identity();
    return pc.n;
}

/* Where an inverted deformed tetrahedron covers p, so do at least two others (its
 * neighbours fold over it): p has several preimages. */
static int vw__folds_at(const vw_fieldset *f, const double p[3]) {
    const vw__tets *t = ((const vw__fields *)f->self)->t;
    if (!t->inverted_count) return 0;
    vw__locate l = {t, p, 0};
    return vw_bvh_query_point(&t->folds, p, vw__visit_fold, &l) != 0;
}

static const vw_fieldset_methods vw__methods = {
    .affine_over = vw__affine_over,
    .affine_pieces = vw__affine_pieces,
    .folds_at = vw__folds_at,
    .evaluate = vw__evaluate,
    .jacobian = vw__jacobian,
    .near_sharp = vw__near_sharp,
    .image_bounds = vw__image_bounds,
};

static void vw__destroy_params(void *params) {
    vw__tets *t = params;
    if (!t) return;
    vw_tetmesh_free(&t->mesh);
    vw_tet_maps_free(&t->maps);
    vw_bvh_free(&t->deformed);
    vw_bvh_free(&t->rest);
    vw_tet_grid_free(&t->deformed_grid);
    vw_tet_grid_free(&t->rest_grid);
    vw_bvh_free(&t->sharp_deformed);
    vw_bvh_free(&t->sharp_rest);
    vw_bvh_free(&t->folds);
    free(t->inverted);
    free(t->fold_tet);
    free(t->moved_faces);
    vw_bvh_free(&t->faces_deformed);
    vw_bvh_free(&t->faces_rest);
    free(t->neighbour);
    free(t->face_gradient);
    free(t);
}

typedef struct vw__face {
    int v[3], tet, corner; /* the face opposite `corner` of `tet` */
} vw__face;

static int vw__by_face(const void *pa, const void *pb) {
    const vw__face *a = pa, *b = pb;
    for (int k = 0; k < 3; ++k)
        if (a->v[k] != b->v[k]) return (a->v[k] > b->v[k]) - (a->v[k] < b->v[k]);
    return 0;
}

static void vw__sort3(int v[3]) {
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2 - i; ++j)
            if (v[j] > v[j + 1]) {
                int s = v[j];
                v[j] = v[j + 1], v[j + 1] = s;
            }
}

/* The BVH over the boxes of `count` polygons or tetrahedra of `per` corners each
 * (corners[i * per + c], indices into the points p), those whose `only` flag is set (all
 * when only is NULL), and the bbox of those (lo_all/hi_all, which may be NULL). */
static int vw__corner_boxes(const int *corners, int per, int count, const unsigned char *only,
                            const double (*p)[3], vw_bvh *b, double lo_all[3], double hi_all[3]) {
    size_t n = (size_t)(count ? count : 1);
    double(*lo)[3] = malloc(n * sizeof *lo), (*hi)[3] = malloc(n * sizeof *hi);
    double all_lo[3] = {INFINITY, INFINITY, INFINITY},
           all_hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    int rc = -1, kept = 0;
    if (lo && hi) {
        for (int i = 0; i < count; ++i) {
            if (only && !only[i]) continue;
            for (int q = 0; q < 3; ++q) {
                lo[kept][q] = INFINITY, hi[kept][q] = -INFINITY;
                for (int c = 0; c < per; ++c) {
                    double v = p[corners[(size_t)i * (size_t)per + (size_t)c]][q];
                    lo[kept][q] = fmin(lo[kept][q], v), hi[kept][q] = fmax(hi[kept][q], v);
                }
                all_lo[q] = fmin(all_lo[q], lo[kept][q]), all_hi[q] = fmax(all_hi[q], hi[kept][q]);
            }
            ++kept;
        }
        rc = vw_bvh_build(b, (const double(*)[3])lo, (const double(*)[3])hi, kept);
    }
    if (lo_all) memcpy(lo_all, all_lo, sizeof all_lo);
    if (hi_all) memcpy(hi_all, all_hi, sizeof all_hi);
    free(lo), free(hi);
    return rc;
}

/* The BVH over the boxes of the tetrahedra (points p) whose `only` flag is set (all of
 * them when only is NULL), and the bbox of those. */
static int vw__build_boxes(const vw_tetmesh *m, const double (*p)[3], const unsigned char *only,
                           vw_bvh *b, double lo_all[3], double hi_all[3]) {
    return vw__corner_boxes((const int *)m->tets, 4, m->tet_count, only, p, b, lo_all, hi_all);
}

/* The boxes of the moved faces over points p, and their BVH. */
static int vw__face_bvh(vw__tets *t, const double (*p)[3], vw_bvh *b) {
    return vw__corner_boxes((const int *)t->moved_faces, 3, t->moved_face_count, NULL, p, b, NULL,
                            NULL);
}

/* The neighbours across every face, and the boundary faces (a face no other tetrahedron
 * shares) whose corners move by more than `tol`, with their BVHs. */
static int vw__mark_boundary(vw__tets *t, double tol) {
    const vw_tetmesh *m = &t->mesh;
    size_t nf = 4 * (size_t)m->tet_count;
    vw__face *f = malloc((nf ? nf : 1) * sizeof *f);
    size_t nt = (size_t)(m->tet_count ? m->tet_count : 1);
    t->moved_faces = malloc((nf ? nf : 1) * sizeof *t->moved_faces);
    t->neighbour = malloc(nt * sizeof *t->neighbour);
    if (!f || !t->moved_faces || !t->neighbour) {
        free(f);
        return -1;
    }
    for (int i = 0; i < m->tet_count; ++i)
        for (int k = 0; k < 4; ++k) {
            vw__face *x = &f[4 * (size_t)i + k];
            for (int j = 0, o = 0; j < 4; ++j)
                if (j != k) x->v[o++] = m->tets[i][j];
            vw__sort3(x->v);
            x->tet = i, x->corner = k;
            t->neighbour[i][k] = -1;
        }
    qsort(f, nf, sizeof *f, vw__by_face);
    for (size_t i = 0; i < nf;) {
        size_t j = i + 1;
        while (j < nf && vw__by_face(&f[i], &f[j]) == 0)
            ++j;
        if (j - i == 2) {
            t->neighbour[f[i].tet][f[i].corner] = f[i + 1].tet;
            t->neighbour[f[i + 1].tet][f[i + 1].corner] = f[i].tet;
        }
        if (j - i == 1) {
            int moved = 0;
            for (int k = 0; k < 3; ++k) {
                const double *a = m->rest[f[i].v[k]], *b = m->deformed[f[i].v[k]];
                moved |= fabs(a[0] - b[0]) + fabs(a[1] - b[1]) + fabs(a[2] - b[2]) > tol;
            }
            if (moved) memcpy(t->moved_faces[t->moved_face_count++], f[i].v, sizeof f[i].v);
        }
        i = j;
    }
    free(f);
    return vw__face_bvh(t, (const double(*)[3])m->deformed, &t->faces_deformed) ||
                   vw__face_bvh(t, (const double(*)[3])m->rest, &t->faces_rest)
               ? -1
               : 0;
}

/* |∇λ_k| per deformed tetrahedron: the rows of its barycentric map (k = 1..3) and minus
 * their sum (k = 0); a flat one gets infinity (no ball fits inside it) */
static int vw__face_gradients(vw__tets *t) {
    t->face_gradient =
        malloc((size_t)(t->mesh.tet_count ? t->mesh.tet_count : 1) * sizeof *t->face_gradient);
    if (!t->face_gradient) return -1;
    for (int i = 0; i < t->mesh.tet_count; ++i) {
        const double(*B)[4] = t->maps.def_bary[i];
        double g0[3] = {0, 0, 0};
        for (int r = 0; r < 3; ++r) {
            double n2 = 0.0;
            for (int q = 0; q < 3; ++q)
                n2 += B[r][q] * B[r][q], g0[q] -= B[r][q];
            t->face_gradient[i][r + 1] = t->maps.flat[i] ? INFINITY : sqrt(n2);
        }
        t->face_gradient[i][0] = t->maps.flat[i] ? INFINITY : sqrt(vw_dot(g0, g0));
    }
    return 0;
}

/* K = 2 max ‖L − Ā‖ (Frobenius, ≥ the spectral norm) over the linear parts L of D: the
 * tetrahedra's and, outside the mesh, the identity; Ā their mean. Any two differ by <= K. */
static double vw__kink_bound(const vw__tets *t) {
    double mean[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, far = 0.0;
    int n = 1;
    for (int i = 0; i < t->mesh.tet_count; ++i)
        if (!t->maps.flat[i]) {
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c)
                    mean[r][c] += t->maps.to_rest[i][r][c];
            ++n;
        }
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            mean[r][c] /= n;
    for (int i = -1; i < t->mesh.tet_count; ++i) {
        if (i >= 0 && t->maps.flat[i]) continue;
        double d2 = 0.0;
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) {
                double v = (i < 0 ? (double)(r == c) : t->maps.to_rest[i][r][c]) - mean[r][c];
                d2 += v * v;
            }
        far = fmax(far, sqrt(d2));
    }
    return 2.0 * far;
}

/* The tetrahedra near_sharp looks for, flat or inverted when deformed, and the inverted
 * ones on their own (folds_at). */
static int vw__build_sharp(vw__tets *t) {
    size_t n = (size_t)(t->mesh.tet_count ? t->mesh.tet_count : 1);
    unsigned char *sharp = malloc(n);
    t->inverted = calloc(n, 1);
    t->fold_tet = malloc(n * sizeof *t->fold_tet);
    if (!sharp || !t->inverted || !t->fold_tet) {
        free(sharp);
        return -1;
    }
    for (int i = 0; i < t->mesh.tet_count; ++i) {
        double L[3][3];
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                L[r][c] = t->maps.to_rest[i][r][c];
        /* the rest tetrahedra are positively oriented: to_rest reverses orientation iff the
         * deformed one is */
        if (!t->maps.flat[i] && vw_mat3_det(L) < 0)
            t->inverted[i] = 1, t->fold_tet[t->inverted_count++] = i;
        sharp[i] = t->maps.flat[i] || t->inverted[i];
    }
    t->kink = vw__kink_bound(t);
    double lo[3], hi[3];
    int rc = vw__build_boxes(&t->mesh, (const double(*)[3])t->mesh.deformed, sharp,
                             &t->sharp_deformed, lo, hi) ||
             vw__build_boxes(&t->mesh, (const double(*)[3])t->mesh.rest, sharp, &t->sharp_rest, lo,
                             hi) ||
             vw__build_boxes(&t->mesh, (const double(*)[3])t->mesh.deformed, t->inverted, &t->folds,
                             lo, hi);
    free(sharp);
    return rc ? -1 : 0;
}

static int vw__parse(const json_t *json, const char *path, void **params, vw_error *err) {
    vw__tets *t = calloc(1, sizeof *t);
    if (!t) return vw_fail(err, 1, "out of memory");
    int rc = vw_cage_source_read(json, path, NULL, &t->mesh, err);
    if (rc) {
        free(t);
        return rc;
    }
    double size = 0.0;
    for (int i = 0; i < t->mesh.point_count; ++i)
        for (int q = 0; q < 3; ++q)
            size = fmax(size, fabs(t->mesh.rest[i][q]));
    if (vw_tet_maps_build(&t->mesh, &t->maps) ||
        vw__build_boxes(&t->mesh, (const double(*)[3])t->mesh.deformed, NULL, &t->deformed,
                        t->def_lo, t->def_hi) ||
        vw__build_boxes(&t->mesh, (const double(*)[3])t->mesh.rest, NULL, &t->rest, t->rest_lo,
                        t->rest_hi) ||
        vw_tet_grid_build(&t->deformed_grid, (const double(*)[3])t->deformed.prim_lo,
                          (const double(*)[3])t->deformed.prim_hi, t->deformed.prim_count) ||
        vw_tet_grid_build(&t->rest_grid, (const double(*)[3])t->rest.prim_lo,
                          (const double(*)[3])t->rest.prim_hi, t->rest.prim_count) ||
        vw__mark_boundary(t, 1e-12 * fmax(size, 1.0)) || vw__face_gradients(t) ||
        vw__build_sharp(t)) {
        vw__destroy_params(t);
        return vw_fail(err, 1, "out of memory building the tetrahedral mesh's index");
    }
    t->id = vw__next_id++;
    *params = t;
    return 0;
}

static int vw__construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                         vw_error *err) {
    vw__fields *f = calloc(1, sizeof *f);
    if (!f) return vw_fail(err, 1, "out of memory");
    f->t = params;
    /* the sampler's tolerance (world): four times what the fields may cost themselves */
    double tol = VW_CTX_HAS(ctx, tolerance) && ctx->tolerance > 0 ? 4.0 * ctx->tolerance : 0.0;
    f->kink_radius = f->t->kink > 0 ? 2.0 * tol / f->t->kink : INFINITY;
    *out = (vw_fieldset){.count = 0,
                         .method = VW_SCALE_DISPLACEMENT,
                         .storage = f,
                         .direction = VW_DEFINES_INVERSE,
                         .methods = &vw__methods,
                         .self = f};
    return 0;
}

static void vw__destroy_fields(vw_fieldset *fields) {
    free(fields->storage);
    memset(fields, 0, sizeof *fields);
}

static int vw__is_identity(const void *params) {
    return vw_tetmesh_is_identity(params); /* the params start with their mesh */
}

const vw_warp_class vw_warp_tets = {
    .name = "tets",
    .version = VW_WARP_CLASS_VERSION,
    .parse = vw__parse,
    .construct = vw__construct,
    .destroy_fields = vw__destroy_fields,
    .destroy_params = vw__destroy_params,
    .is_identity = vw__is_identity,
};
