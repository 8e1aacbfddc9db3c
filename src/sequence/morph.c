/* Blend schedules, the grid plan and one morph frame (morph.h). */
#include "sequence/morph.h"

#include "engine/nano_reader.h"
#include "engine/occupancy.h"
#include "engine/sampler.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* ---- schedules --------------------------------------------------------------------- */

int vw_blend_parse(const char *text, vw_blend *b, vw_error *err) {
    b->depth = 0.0;
    if (strcmp(text, "linear") == 0) return b->kind = VW_BLEND_LINEAR, 0;
    if (strcmp(text, "smoothstep") == 0) return b->kind = VW_BLEND_SMOOTHSTEP, 0;
    if (strncmp(text, "opacity", 7) == 0 && (text[7] == '\0' || text[7] == ':')) {
        b->kind = VW_BLEND_OPACITY;
        if (text[7] == ':') {
            char *end;
            errno = 0;
            double k = strtod(text + 8, &end);
            if (end == text + 8 || *end || errno || !(k > 0.0) || !isfinite(k))
                return vw_fail(err, 2,
                               "--blend: \"%s\": the optical depth K of opacity:K must be a "
                               "number > 0",
                               text),
                       -1;
            b->depth = k;
        }
        return 0;
    }
    return vw_fail(err, 2,
                   "--blend: unknown schedule \"%s\" (linear, smoothstep, opacity, opacity:K)",
                   text),
           -1;
}

double vw_blend_weight(vw_blend_kind kind, double t) {
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    return kind == VW_BLEND_SMOOTHSTEP ? t * t * (3.0 - 2.0 * t) : t;
}

double vw_blend_opacity(double a, double b, double t, double depth) {
    a = a > 0.0 ? a : 0.0;
    b = b > 0.0 ? b : 0.0;
    if (t <= 0.0 || a == b) return a;
    if (t >= 1.0) return b;
    /* -ln((1-t) e^{-K a} + t e^{-K b}) / K, factored about m = min(a, b) for large K */
    double m = a < b ? a : b;
    double s = (1.0 - t) * exp(-depth * (a - m)) + t * exp(-depth * (b - m));
    return m - log(s) / depth;
}

int vw_missing_parse(const char *name) {
    if (strcmp(name, "a") == 0) return VW_MISSING_A;
    if (strcmp(name, "b") == 0) return VW_MISSING_B;
    if (strcmp(name, "skip") == 0) return VW_MISSING_SKIP;
    if (strcmp(name, "fade") == 0) return VW_MISSING_FADE;
    return -1;
}

/* ---- the plan ---------------------------------------------------------------------- */

static int vw__find(const vw_file *f, const char *name) {
    for (int i = 0; i < vw_file_grid_count(f); ++i) {
        const vw_grid_info *g = vw_file_grid(f, i);
        if (g->kind != VW_GRID_OTHER && strcmp(g->name, name) == 0) return i;
    }
    return -1;
}

static int vw__selected(const char *const *grids, int n, const char *name) {
    if (!grids || n == 0) return 1;
    for (int i = 0; i < n; ++i)
        if (strcmp(grids[i], name) == 0) return 1;
    return 0;
}

static const char *vw__kind_text(const vw_grid_info *g) {
    if (g->components == 3) return "a vec3 grid";
    return g->grid_class == VW_CLASS_LEVEL_SET ? "a level set" : "a float grid";
}

static double vw__active_volume(const vw_grid_info *g) {
    double L[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            L[r][c] = g->index_to_world[r][c];
    return (double)g->active_voxels * fabs(vw_mat3_det(L));
}

/* The rule for `name`: a grid's own setting beats one for every grid; the last one given
 * wins among equals. */
static void vw__resolve(const vw_morph_rule *rules, int n, const char *name, vw_morph_grid *g) {
    int blend_own = 0, missing_own = 0;
    g->blend = (vw_blend){VW_BLEND_LINEAR, 0.0};
    g->missing = VW_MISSING_ERROR;
    for (int i = 0; i < n; ++i) {
        const vw_morph_rule *r = &rules[i];
        int own = r->grid != NULL;
        if (own && strcmp(r->grid, name) != 0) continue;
        if (r->has_blend && (own || !blend_own)) g->blend = r->blend, blend_own = own;
        if (r->has_missing && (own || !missing_own)) g->missing = r->missing, missing_own = own;
    }
}

void vw_morph_plan_free(vw_morph_plan *plan) {
    free(plan->grids);
    free(plan->warp_a);
    free(plan->warp_b);
    memset(plan, 0, sizeof *plan);
}

static int vw__plan_fail(vw_morph_plan *plan) {
    vw_morph_plan_free(plan);
    return 2;
}

int vw_morph_plan_build(const vw_file *a, const vw_file *b, const char *const *grids,
                        int grid_count, const vw_morph_rule *rules, int rule_count,
                        vw_morph_plan *plan, vw_error *err) {
    memset(plan, 0, sizeof *plan);
    const char *pa = vw_file_path(a), *pb = vw_file_path(b);
    for (int i = 0; i < grid_count; ++i)
        if (vw__find(a, grids[i]) < 0 && vw__find(b, grids[i]) < 0)
            return vw_fail(err, 2, "--grid %s: no float or vec3 grid named \"%s\" in %s or %s",
                           grids[i], grids[i], pa, pb);
    for (int i = 0; i < rule_count; ++i)
        if (rules[i].grid && vw__find(a, rules[i].grid) < 0 && vw__find(b, rules[i].grid) < 0)
            return vw_fail(err, 2, "--%s %s=...: no float or vec3 grid named \"%s\" in %s or %s",
                           rules[i].has_blend ? "blend" : "missing", rules[i].grid, rules[i].grid,
                           pa, pb);
    int na = vw_file_grid_count(a), nb = vw_file_grid_count(b), cap = na + nb;
    plan->grids = calloc((size_t)(cap ? cap : 1), sizeof *plan->grids);
    plan->warp_a = calloc((size_t)(cap ? cap : 1), sizeof *plan->warp_a);
    plan->warp_b = calloc((size_t)(cap ? cap : 1), sizeof *plan->warp_b);
    if (!plan->grids || !plan->warp_a || !plan->warp_b) {
        vw_morph_plan_free(plan);
        return vw_fail(err, 1, "out of memory");
    }
    char missing[VW_ERROR_MAX / 2] = "";
    const char *missing_here = NULL, *missing_there = NULL, *missing_keep = NULL,
               *missing_first = NULL;
    int missing_n = 0, missing_mixed = 0;
    /* A's grids in A's order, then those only in B */
    for (int pass = 0; pass < 2; ++pass) {
        const vw_file *f = pass ? b : a;
        for (int i = 0; i < vw_file_grid_count(f); ++i) {
            const vw_grid_info *g = vw_file_grid(f, i);
            if (g->kind == VW_GRID_OTHER || !vw__selected(grids, grid_count, g->name)) continue;
            if (vw__find(f, g->name) != i)
                continue; /* a second grid of the same name: the first one is matched */
            int ia = pass ? vw__find(a, g->name) : i, ib = pass ? i : vw__find(b, g->name);
            if (pass && ia >= 0) continue; /* already planned in the first pass */
            vw_morph_grid *m = &plan->grids[plan->count++];
            m->name = g->name;
            m->ia = ia;
            m->ib = ib;
            vw__resolve(rules, rule_count, g->name, m);
            const vw_grid_info *ga = ia >= 0 ? vw_file_grid(a, ia) : NULL;
            const vw_grid_info *gb = ib >= 0 ? vw_file_grid(b, ib) : NULL;
            const vw_grid_info *any = ga ? ga : gb;
            m->components = any->components;
            /* a level set whose background is no distance (Mantaflow's phi_*: 0) is blended
             * as a plain grid: it cannot be rebuilt as a narrow band */
            m->level_set = any->grid_class == VW_CLASS_LEVEL_SET && any->background[0] > 0.0f;
            if (ga && gb &&
                (ga->components != gb->components || (ga->grid_class == VW_CLASS_LEVEL_SET) !=
                                                         (gb->grid_class == VW_CLASS_LEVEL_SET))) {
                vw_fail(err, 2, "grid \"%s\" is %s in %s but %s in %s; grids are blended by name",
                        g->name, vw__kind_text(ga), pa, vw__kind_text(gb), pb);
                return vw__plan_fail(plan);
            }
            if (m->blend.kind == VW_BLEND_OPACITY && (m->components != 1 || m->level_set)) {
                vw_fail(err, 2,
                        "--blend %s=opacity: grid \"%s\" is %s; the opacity schedule is for fog "
                        "(density) grids",
                        g->name, g->name, vw__kind_text(any));
                return vw__plan_fail(plan);
            }
            if (m->blend.kind == VW_BLEND_OPACITY && !(m->blend.depth > 0.0)) {
                /* sigma = 1 per unit density per world unit; L = the edge of a cube of the
                 * larger input's active volume: a typical path through the volume */
                double v = fmax(ga ? vw__active_volume(ga) : 0.0, gb ? vw__active_volume(gb) : 0.0);
                m->blend.depth = v > 0.0 ? cbrt(v) : 1.0;
            }
            if (ga && gb) continue;
            const char *here = ga ? pa : pb, *there = ga ? pb : pa;
            const char *keep = ga ? "a" : "b", *other = ga ? "b" : "a";
            if (m->missing == VW_MISSING_ERROR) {
                /* every such grid is named at once (a cache pair may differ by a dozen) */
                if (missing_n++ == 0) {
                    snprintf(missing, sizeof missing, "\"%s\"", g->name);
                    missing_here = here, missing_there = there, missing_keep = keep;
                    missing_first = g->name;
                } else if (strlen(missing) + strlen(g->name) + 8 < sizeof missing) {
                    strcat(missing, ", \""), strcat(missing, g->name), strcat(missing, "\"");
                }
                if (here != missing_here) missing_mixed = 1;
                continue;
            }
            if ((ga && m->missing == VW_MISSING_B) || (gb && m->missing == VW_MISSING_A)) {
                vw_fail(err, 2, "--missing %s=%s: grid \"%s\" is not in %s (only in %s)", g->name,
                        other, g->name, there, here);
                return vw__plan_fail(plan);
            }
        }
    }
    if (missing_n == 1) {
        vw_fail(err, 2, "grid %s is in %s but not in %s: choose --missing %s=%s|skip|fade", missing,
                missing_here, missing_there, missing_first, missing_keep);
        return vw__plan_fail(plan);
    }
    if (missing_n > 1) {
        vw_fail(err, 2,
                "%d grids are in only one input (%s): %s; choose --missing GRID=a|b|skip|fade "
                "for each, or one policy for all (e.g. --missing skip)",
                missing_n, missing_mixed ? "some in each" : missing_here, missing);
        return vw__plan_fail(plan);
    }
    /* The output holds the grids of one input (vw_file_write writes the grids of one
     * file): A's unless a grid only in A is left out or one only in B is kept. */
    const char *keep_a = NULL, *keep_b = NULL, *skip_a = NULL, *skip_b = NULL;
    for (int i = 0; i < plan->count; ++i) {
        const vw_morph_grid *m = &plan->grids[i];
        if (m->ia >= 0 && m->ib >= 0) continue;
        int skip = m->missing == VW_MISSING_SKIP;
        if (m->ia >= 0)
            *(skip ? &skip_a : &keep_a) = m->name;
        else
            *(skip ? &skip_b : &keep_b) = m->name;
    }
    if ((keep_a || skip_b) && (keep_b || skip_a)) {
        /* base A is ruled out by keep_b / skip_a, base B by keep_a / skip_b */
        const char *no_a = keep_b ? keep_b : skip_a, *no_b = keep_a ? keep_a : skip_b;
        vw_fail(err, 2,
                "a morph writes the grids of one input (all of A's or all of B's): grid \"%s\" "
                "(only in %s, %s) rules out %s's and grid \"%s\" (only in %s, %s) rules out "
                "%s's; change one of them with --missing",
                no_a, keep_b ? pb : pa, keep_b ? "kept" : "skipped", pa, no_b, keep_a ? pa : pb,
                keep_a ? "kept" : "skipped", pb);
        return vw__plan_fail(plan);
    }
    plan->base_b = keep_b || skip_a;
    plan->a_ok = !(keep_b || skip_a);
    plan->b_ok = !(keep_a || skip_b);
    /* drop the grids left out; list what each side warps */
    int n = 0;
    for (int i = 0; i < plan->count; ++i) {
        vw_morph_grid m = plan->grids[i];
        if ((m.ia < 0 || m.ib < 0) && m.missing == VW_MISSING_SKIP) continue;
        plan->grids[n++] = m;
        if (m.ia >= 0) plan->warp_a[plan->warp_a_count++] = m.name;
        if (m.ib >= 0) plan->warp_b[plan->warp_b_count++] = m.name;
    }
    plan->count = n;
    return 0;
}

/* ---- temporaries ------------------------------------------------------------------- */

enum { VW_TMP_PATH = 4200 };
static char vw__tmp_path[2][VW_TMP_PATH];
static volatile sig_atomic_t vw__tmp_live[2];

void vw_morph_remove_temporaries(void) {
    for (int i = 0; i < 2; ++i)
        if (vw__tmp_live[i]) {
            unlink(vw__tmp_path[i]);
            vw__tmp_live[i] = 0;
        }
}

static int vw__tmp_name(int side, const char *out_path, vw_error *err) {
    const char *slash = strrchr(out_path, '/');
    int dir = slash ? (int)(slash - out_path + 1) : 0;
    int n = snprintf(vw__tmp_path[side], VW_TMP_PATH, "%.*s.%.160s.vwtmp-morph-%c.%ld", dir,
                     out_path, out_path + dir, side ? 'b' : 'a', (long)getpid());
    if (n < 0 || n >= VW_TMP_PATH) return vw_fail(err, 1, "%s: path too long", out_path);
    return 0;
}

static void vw__tmp_remove(int side) {
    if (vw__tmp_live[side]) {
        vw__tmp_live[side] = 0;
        unlink(vw__tmp_path[side]);
    }
}

/* ---- blending one grid ------------------------------------------------------------- */

enum { VW_BLOCK_LOG2 = 6, VW_BLOCK_EDGE = 1 << VW_BLOCK_LOG2 };

typedef struct vw__blend_grid {
    /* p: the base side, whose index space the output uses; q: the other side (or none) */
    const vw_grid_info *p, *q;
    vw_nano_grid pn, qn;
    vw_occupancy po, qo;
    int p_is_a;
    int same_transform;
    double q_from_out[3][4]; /* output index -> q index */
    int q_pad;
    vw_sampler_kind sampler;
    double wb;              /* B's weight (linear / smoothstep), or t (opacity) */
    int p_counts, q_counts; /* does that side's activity count at this weight? */
    vw_blend blend;
    double t;
    int nc;
    vw_out_grid *out;
    int64_t lo[3], nblocks[3];
    uint64_t total;
    atomic_uint_fast64_t next;
    atomic_int failed;
    volatile sig_atomic_t *cancel;
} vw__blend_grid;

typedef struct vw__blend_worker {
    vw__blend_grid *g;
    vw_nano_reader pr, qr;
    vw_leaf **leaves;
    size_t count, cap;
} vw__blend_worker;

static void vw__map_point(const double m[3][4], const double x[3], double out[3]) {
    for (int r = 0; r < 3; ++r)
        out[r] = m[r][0] * x[0] + m[r][1] * x[1] + m[r][2] * x[2] + m[r][3];
}

/* Could anything of either side be active in the output index box [lo, hi]? */
static int vw__box_matters(const vw__blend_grid *g, const int64_t lo[3], const int64_t hi[3]) {
    if (g->p_counts && vw_occupancy_any(&g->po, lo, hi)) return 1;
    if (!g->q || !g->q_counts) return 0;
    if (g->same_transform) return vw_occupancy_any(&g->qo, lo, hi);
    double qlo[3] = {INFINITY, INFINITY, INFINITY}, qhi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int c = 0; c < 8; ++c) {
        double x[3] = {(double)((c & 1) ? hi[0] : lo[0]), (double)((c & 2) ? hi[1] : lo[1]),
                       (double)((c & 4) ? hi[2] : lo[2])},
               y[3];
        vw__map_point(g->q_from_out, x, y);
        for (int a = 0; a < 3; ++a)
            qlo[a] = fmin(qlo[a], y[a]), qhi[a] = fmax(qhi[a], y[a]);
    }
    int64_t l[3], h[3];
    for (int a = 0; a < 3; ++a) {
        if (!(qlo[a] > -1e9 && qhi[a] < 1e9)) return 0;
        l[a] = (int64_t)floor(qlo[a]) - g->q_pad;
        h[a] = (int64_t)ceil(qhi[a]) + g->q_pad;
    }
    return vw_occupancy_any(&g->qo, l, h);
}

static int vw__push(vw__blend_worker *w, vw_leaf *leaf) {
    if (w->count == w->cap) {
        size_t cap = w->cap ? 2 * w->cap : 64;
        vw_leaf **p = realloc(w->leaves, cap * sizeof *p);
        if (!p) return -1;
        w->leaves = p, w->cap = cap;
    }
    w->leaves[w->count++] = leaf;
    return 0;
}

static void vw__blend_leaf(vw__blend_worker *w, const int32_t origin[3]) {
    vw__blend_grid *g = w->g;
    int nc = g->nc;
    float values[512 * 3];
    uint64_t mask[8] = {0};
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y)
            for (int z = 0; z < 8; ++z) {
                int32_t i = origin[0] + x, j = origin[1] + y, k = origin[2] + z;
                int n = (x << 6) | (y << 3) | z;
                float vp[3] = {0, 0, 0}, vq[3] = {0, 0, 0};
                int ap = vw_nano_get(&w->pr, i, j, k, vp), aq = 0;
                if (!g->q) {
                    memcpy(vq, g->p->background, sizeof vq);
                } else if (g->same_transform) {
                    aq = vw_nano_get(&w->qr, i, j, k, vq);
                } else {
                    double xi[3] = {i, j, k}, xq[3];
                    vw__map_point(g->q_from_out, xi, xq);
                    aq = vw_sample(&w->qr, g->sampler, xq, vq);
                }
                const float *va = g->p_is_a ? vp : vq, *vb = g->p_is_a ? vq : vp;
                if ((ap && g->p_counts) || (aq && g->q_counts))
                    mask[n >> 6] |= (uint64_t)1 << (n & 63);
                float *out = values + (size_t)n * nc;
                if (g->blend.kind == VW_BLEND_OPACITY) {
                    out[0] = (float)vw_blend_opacity(va[0], vb[0], g->t, g->blend.depth);
                } else {
                    for (int c = 0; c < nc; ++c)
                        out[c] =
                            g->wb <= 0.0 || va[c] == vb[c]
                                ? va[c]
                                : (g->wb >= 1.0 ? vb[c]
                                                : (float)(va[c] + g->wb * ((double)vb[c] - va[c])));
                }
            }
    uint64_t any = 0;
    for (int q = 0; q < 8; ++q)
        any |= mask[q];
    if (!any) return;
    float *dst;
    vw_leaf *leaf = vw_leaf_new(g->out, origin, &dst);
    if (!leaf || vw__push(w, leaf)) {
        if (leaf) vw_leaf_free(leaf);
        atomic_store(&g->failed, 1);
        return;
    }
    memcpy(dst, values, (size_t)512 * nc * sizeof(float));
    vw_leaf_set_mask(leaf, mask);
}

static void *vw__blend_work(void *arg) {
    vw__blend_worker *w = arg;
    vw__blend_grid *g = w->g;
    for (;;) {
        if (atomic_load(&g->failed) || (g->cancel && *g->cancel)) break;
        uint64_t b = atomic_fetch_add(&g->next, 1);
        if (b >= g->total) break;
        int64_t bz = (int64_t)(b % (uint64_t)g->nblocks[2]);
        int64_t by = (int64_t)((b / (uint64_t)g->nblocks[2]) % (uint64_t)g->nblocks[1]);
        int64_t bx = (int64_t)(b / ((uint64_t)g->nblocks[2] * (uint64_t)g->nblocks[1]));
        int64_t lo[3] = {g->lo[0] + bx * VW_BLOCK_EDGE, g->lo[1] + by * VW_BLOCK_EDGE,
                         g->lo[2] + bz * VW_BLOCK_EDGE};
        int64_t hi[3] = {lo[0] + VW_BLOCK_EDGE - 1, lo[1] + VW_BLOCK_EDGE - 1,
                         lo[2] + VW_BLOCK_EDGE - 1};
        if (!vw__box_matters(g, lo, hi)) continue;
        for (int x = 0; x < VW_BLOCK_EDGE; x += 8)
            for (int y = 0; y < VW_BLOCK_EDGE; y += 8)
                for (int z = 0; z < VW_BLOCK_EDGE; z += 8) {
                    int64_t llo[3] = {lo[0] + x, lo[1] + y, lo[2] + z};
                    int64_t lhi[3] = {llo[0] + 7, llo[1] + 7, llo[2] + 7};
                    if (!vw__box_matters(g, llo, lhi)) continue;
                    int32_t origin[3] = {(int32_t)llo[0], (int32_t)llo[1], (int32_t)llo[2]};
                    vw__blend_leaf(w, origin);
                }
    }
    return NULL;
}

static int vw__affine_invert34(const double m[3][4], double out[3][4]) {
    double L[3][3], Li[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            L[r][c] = m[r][c];
    if (vw_mat3_invert(L, Li)) return -1;
    for (int r = 0; r < 3; ++r) {
        out[r][3] = 0.0;
        for (int c = 0; c < 3; ++c) {
            out[r][c] = Li[r][c];
            out[r][3] -= Li[r][c] * m[c][3];
        }
    }
    return 0;
}

/* Blends one grid into a new output grid of `base` (grid index base_index). */
static int vw__blend_one(const vw_morph_grid *m, const vw_file *base, int base_index,
                         const vw_grid_info *p, const vw_grid_info *q, int p_is_a, double t,
                         const vw_morph_opts *o, vw_out_grid **out, uint64_t *active,
                         vw_error *err) {
    vw__blend_grid *g = calloc(1, sizeof *g);
    if (!g) return vw_fail(err, 1, "out of memory");
    int rc = 0;
    g->p = p, g->q = q, g->p_is_a = p_is_a;
    g->nc = m->components;
    g->blend = m->blend;
    g->t = t;
    g->sampler = o->warp.sampler;
    g->cancel = o->warp.cancel;
    /* B's weight; a grid in one input only fades to / from nothing (fade) or is kept */
    double wb = m->blend.kind == VW_BLEND_OPACITY ? t : vw_blend_weight(m->blend.kind, t);
    if ((m->ia < 0 || m->ib < 0) && (m->missing == VW_MISSING_A || m->missing == VW_MISSING_B)) {
        wb = m->missing == VW_MISSING_B ? 1.0 : 0.0;
        g->blend.kind = VW_BLEND_LINEAR; /* the kept side's values as they are */
    }
    g->wb = wb;
    double wp = p_is_a ? 1.0 - wb : wb, wq = 1.0 - wp;
    g->p_counts = wp > 0.0;
    g->q_counts = wq > 0.0;
    g->same_transform =
        q && memcmp(p->index_to_world, q->index_to_world, sizeof p->index_to_world) == 0;
    if (q && !g->same_transform) {
        /* output index -> world (p's transform) -> q index */
        double w2i[3][4];
        if (vw__affine_invert34(q->index_to_world, w2i)) {
            free(g);
            return vw_fail(err, 1, "grid \"%s\": singular transform", m->name);
        }
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c) {
                double s = c == 3 ? w2i[r][3] : 0.0;
                for (int k = 0; k < 3; ++k)
                    s += w2i[r][k] * p->index_to_world[k][c];
                g->q_from_out[r][c] = s;
            }
        g->q_pad = vw_sampler_radius(g->sampler) + 1;
    }
    if (vw_nano_grid_init(&g->pn, p->nano_data, p->nano_bytes) ||
        (q && vw_nano_grid_init(&g->qn, q->nano_data, q->nano_bytes)))
        rc = vw_fail(err, 1, "grid \"%s\": unreadable volume data", m->name);
    if (!rc &&
        (vw_occupancy_build(&g->po, &g->pn, p->active_bbox.min, p->active_bbox.max, p->empty) ||
         (q &&
          vw_occupancy_build(&g->qo, &g->qn, q->active_bbox.min, q->active_bbox.max, q->empty))))
        rc = vw_fail(err, 1, "out of memory building the occupancy of grid \"%s\"", m->name);
    /* the output domain: the union of both active boxes, in output index space */
    int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    if (!p->empty && g->p_counts)
        for (int a = 0; a < 3; ++a)
            lo[a] = p->active_bbox.min[a], hi[a] = p->active_bbox.max[a];
    if (q && !q->empty && g->q_counts) {
        double qi[3][4];
        if (g->same_transform) {
            memset(qi, 0, sizeof qi);
            qi[0][0] = qi[1][1] = qi[2][2] = 1.0;
        } else if (vw__affine_invert34(g->q_from_out, qi)) {
            rc = rc ? rc : vw_fail(err, 1, "grid \"%s\": singular transform", m->name);
        }
        for (int c = 0; c < 8 && !rc; ++c) {
            const vw_ibox *bb = &q->active_bbox;
            double x[3] = {(c & 1) ? bb->max[0] + 1.0 : bb->min[0] - 1.0,
                           (c & 2) ? bb->max[1] + 1.0 : bb->min[1] - 1.0,
                           (c & 4) ? bb->max[2] + 1.0 : bb->min[2] - 1.0},
                   y[3];
            vw__map_point(qi, x, y);
            for (int a = 0; a < 3; ++a) {
                if (!(fabs(y[a]) < 1e9)) {
                    rc = vw_fail(err, 1,
                                 "grid \"%s\": the transforms of the two inputs are too far apart",
                                 m->name);
                    break;
                }
                lo[a] = y[a] < (double)lo[a] ? (int64_t)floor(y[a]) : lo[a];
                hi[a] = y[a] > (double)hi[a] ? (int64_t)ceil(y[a]) : hi[a];
            }
        }
    }
    g->out = vw_out_grid_create(base, base_index);
    if (!g->out && !rc) rc = vw_fail(err, 1, "out of memory");
    int threads = o->warp.threads > 0 ? o->warp.threads : (int)sysconf(_SC_NPROCESSORS_ONLN);
    threads = threads < 1 ? 1 : (threads > 256 ? 256 : threads);
    vw__blend_worker *ws = calloc((size_t)threads, sizeof *ws);
    pthread_t *tids = calloc((size_t)threads, sizeof *tids);
    if ((!ws || !tids) && !rc) rc = vw_fail(err, 1, "out of memory");
    if (!rc && lo[0] <= hi[0]) {
        for (int a = 0; a < 3; ++a) {
            g->lo[a] = lo[a] & ~(int64_t)(VW_BLOCK_EDGE - 1);
            g->nblocks[a] = ((hi[a] | (VW_BLOCK_EDGE - 1)) - g->lo[a] + 1) / VW_BLOCK_EDGE;
        }
        g->total = (uint64_t)(g->nblocks[0] * g->nblocks[1] * g->nblocks[2]);
        int started = 0;
        for (int k = 0; k < threads; ++k) {
            ws[k].g = g;
            vw_nano_reader_init(&ws[k].pr, &g->pn);
            if (q) vw_nano_reader_init(&ws[k].qr, &g->qn);
        }
        for (int k = 1; k < threads; ++k) {
            if (pthread_create(&tids[k], NULL, vw__blend_work, &ws[k])) break;
            started = k;
        }
        vw__blend_work(&ws[0]);
        for (int k = 1; k <= started; ++k)
            pthread_join(tids[k], NULL);
        if (atomic_load(&g->failed))
            rc = vw_fail(err, 1, "out of memory while blending grid \"%s\"", m->name);
        else if (g->cancel && *g->cancel)
            rc = vw_fail(err, 1, "interrupted");
    }
    for (int k = 0; ws && k < threads; ++k) {
        for (size_t i = 0; i < ws[k].count; ++i) {
            if (rc)
                vw_leaf_free(ws[k].leaves[i]);
            else
                vw_out_grid_add_leaf(g->out, ws[k].leaves[i]);
        }
        free(ws[k].leaves);
    }
    free(ws), free(tids);
    if (!rc) {
        /* level sets: a blend of two distance fields, or the other side's field in this
         * side's tree (whose interior tiles it lacks), is rebuilt into a narrow band */
        vw_finish_opts fo = {!m->level_set, m->level_set, 0};
        char msg[VW_ERROR_MAX];
        if (vw_out_grid_finish(g->out, &fo, msg, sizeof msg))
            rc = vw_fail(err, 1, "grid \"%s\": %s", m->name, msg);
    }
    vw_occupancy_free(&g->po);
    if (q) vw_occupancy_free(&g->qo);
    if (rc) {
        if (g->out) vw_out_grid_free(g->out);
        free(g);
        return rc;
    }
    *out = g->out;
    *active = vw_out_grid_active_voxels(g->out);
    free(g);
    return 0;
}

/* ---- one frame --------------------------------------------------------------------- */

static void vw__stage(const vw_morph_opts *o, const char *what) {
    if (o->stage) o->stage(o->stage_user, what);
}

/* Warps file f by side s into the temporary of `index`, opens it as *warped; leaves
 * *warped NULL when the side moves nothing (f is used as it is). */
static int vw__warp_side(const vw_file *f, vw_morph_side *s, const char *const *grids, int n,
                         int index, const char *out_path, const vw_morph_opts *o, vw_file **warped,
                         vw_error *err) {
    *warped = NULL;
    vw_scene_warp storage;
    vw_scene scene = vw_morph_side_scene(s, &storage);
    if (n == 0 || vw_scene_is_identity(&scene)) return 0;
    vw_warp_opts wo = o->warp;
    wo.grids = grids;
    wo.grid_count = n;
    vw_warp_result r;
    int rc = vw_warp_file(f, &scene, &wo, &r, err);
    if (rc) return rc;
    char msg[VW_ERROR_MAX];
    if (o->warp.cancel && *o->warp.cancel)
        rc = vw_fail(err, 1, "interrupted");
    else if ((rc = vw__tmp_name(index, out_path, err)) == 0) {
        vw__tmp_live[index] = 1;
        if (vw_file_write(vw__tmp_path[index], f, r.outs, r.count, msg, sizeof msg))
            rc = vw_fail(err, 1, "%s", msg);
        else if (vw_file_open(vw__tmp_path[index], warped, msg, sizeof msg))
            rc = vw_fail(err, 1, "%s", msg);
    }
    vw_warp_result_free(&r);
    return rc;
}

int vw_morph_frame(const vw_features_params *features, const vw_morph_plan *plan, const vw_file *a,
                   const vw_file *b, double t, const char *out_path, const vw_morph_opts *o,
                   vw_morph_stats *stats, vw_error *err) {
    memset(stats, 0, sizeof *stats);
    vw_morph_side sa, sb;
    int rc = vw_morph_sides(features, o->time_control, t, &sa, &sb, err);
    if (rc) return rc;
    /* which sides contribute anything at this t */
    int need_a = 0, need_b = 0;
    for (int i = 0; i < plan->count; ++i) {
        const vw_morph_grid *m = &plan->grids[i];
        double wb = m->blend.kind == VW_BLEND_OPACITY ? t : vw_blend_weight(m->blend.kind, t);
        if (m->ia >= 0 && (wb < 1.0 || m->ib < 0)) need_a = 1;
        if (m->ib >= 0 && (wb > 0.0 || m->ia < 0)) need_b = 1;
    }
    /* the output's grids: A's, or B's when the plan needs them; frame t = 1 is written from
     * B whenever the plan allows (and t = 0 from A), so that the end frames are the inputs */
    int base_b = plan->base_b;
    if (t >= 1.0 && plan->b_ok)
        base_b = 1;
    else if (t <= 0.0 && plan->a_ok)
        base_b = 0;
    vw_file *wa = NULL, *wb = NULL;
    if (need_a) {
        vw__stage(o, "warping A");
        rc = vw__warp_side(a, &sa, plan->warp_a, plan->warp_a_count, 0, out_path, o, &wa, err);
    }
    if (!rc && need_b) {
        vw__stage(o, "warping B");
        rc = vw__warp_side(b, &sb, plan->warp_b, plan->warp_b_count, 1, out_path, o, &wb, err);
    }
    stats->warped_a = wa != NULL;
    stats->warped_b = wb != NULL;
    const vw_file *src_a = wa ? wa : a, *src_b = wb ? wb : b;
    const vw_file *base = base_b ? src_b : src_a;
    vw_out_grid **outs = calloc((size_t)(plan->count ? plan->count : 1), sizeof *outs);
    int n_outs = 0;
    if (!outs && !rc) rc = vw_fail(err, 1, "out of memory");
    if (!rc) vw__stage(o, "blending");
    for (int i = 0; i < plan->count && !rc; ++i) {
        const vw_morph_grid *m = &plan->grids[i];
        int p_index = base_b ? m->ib : m->ia, q_index = base_b ? m->ia : m->ib;
        const vw_file *qf = base_b ? src_a : src_b;
        const vw_grid_info *p = vw_file_grid(base, p_index);
        const vw_grid_info *q = q_index >= 0 ? vw_file_grid(qf, q_index) : NULL;
        double w = m->blend.kind == VW_BLEND_OPACITY ? t : vw_blend_weight(m->blend.kind, t);
        if (m->ia < 0 || m->ib < 0)
            w = m->missing == VW_MISSING_A ? 0.0 : (m->missing == VW_MISSING_B ? 1.0 : w);
        /* only the base side contributes: its (warped) grid is the result as it stands */
        if ((base_b ? w : 1.0 - w) == 1.0) continue;
        uint64_t active = 0;
        rc = vw__blend_one(m, base, p_index, p, q, !base_b, t, o, &outs[n_outs], &active, err);
        if (!rc) ++n_outs;
    }
    char msg[VW_ERROR_MAX];
    if (!rc && o->warp.cancel && *o->warp.cancel) rc = vw_fail(err, 1, "interrupted");
    if (!rc && vw_file_write(out_path, base, outs, n_outs, msg, sizeof msg))
        rc = vw_fail(err, 1, "%s", msg);
    if (!rc) {
        for (int i = 0; i < plan->count; ++i) {
            int idx = base_b ? plan->grids[i].ib : plan->grids[i].ia;
            uint64_t v = vw_file_grid(base, idx)->active_voxels;
            for (int k = 0; k < n_outs; ++k)
                if (vw_out_grid_index(outs[k]) == idx) v = vw_out_grid_active_voxels(outs[k]);
            stats->voxels_active_out += v;
        }
    }
    for (int i = 0; i < n_outs; ++i)
        vw_out_grid_free(outs[i]);
    free(outs);
    if (wa) vw_file_close(wa);
    if (wb) vw_file_close(wb);
    vw__tmp_remove(0);
    vw__tmp_remove(1);
    vw_morph_side_free(&sa);
    vw_morph_side_free(&sb);
    return rc;
}
