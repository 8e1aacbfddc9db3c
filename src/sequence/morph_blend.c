/* One grid of a morph frame: A's and B's warped grids blended voxel by voxel into a new
 * output grid (morph.h, docs/morph.md "Blend schedules"). Threads take 64³ blocks of the
 * output from the shared work queue (core/parallel.h); a block no counting side occupies is
 * skipped. */
#include "sequence/morph.h"

#include "core/affine.h"
#include "core/nano_reader.h"
#include "core/parallel.h"
#include "engine/occupancy.h"
#include "core/sampler.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum { VW_BLOCK_LOG2 = 6, VW_BLOCK_EDGE = 1 << VW_BLOCK_LOG2 };

/* One input's side of the blend. */
typedef struct vw__side {
    const vw_grid_info *info; /* NULL: not in this input (its values are A's background) */
    vw_nano_grid nano;
    vw_occupancy occ;
    int same;              /* its index space is the output's */
    double from_out[3][4]; /* output index -> its index */
    int pad;               /* stencil reach when sampled */
    int counts;            /* weight > 0: its active voxels are active in the output */
} vw__side;

typedef struct vw__blend {
    vw__side s[2]; /* A, B */
    vw_sampler_kind sampler;
    double wb; /* B's weight (linear / smoothstep), or t (opacity) */
    vw_blend blend;
    double t;
    int nc;
    float background[3];
    vw_out_grid *out;
    vw_block_grid blocks;
    vw_work_queue queue; /* the blocks */
    volatile sig_atomic_t *cancel;
} vw__blend;

typedef struct vw__worker {
    vw__blend *g;
    vw_nano_reader r[2];
    vw_leaf **leaves;
    size_t count, cap;
} vw__worker;

/* Could side s hold anything active in the output index box [lo, hi]? */
static int vw__side_matters(const vw__side *s, const int64_t lo[3], const int64_t hi[3]) {
    if (!s->info || !s->counts) return 0;
    if (s->same) return vw_occupancy_any(&s->occ, lo, hi);
    double qlo[3] = {INFINITY, INFINITY, INFINITY}, qhi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int c = 0; c < 8; ++c) {
        double x[3] = {(double)((c & 1) ? hi[0] : lo[0]), (double)((c & 2) ? hi[1] : lo[1]),
                       (double)((c & 4) ? hi[2] : lo[2])},
               y[3];
        vw_mat34_apply(s->from_out, x, y);
        for (int a = 0; a < 3; ++a)
            qlo[a] = fmin(qlo[a], y[a]), qhi[a] = fmax(qhi[a], y[a]);
    }
    int64_t l[3], h[3];
    for (int a = 0; a < 3; ++a) {
        if (!(qlo[a] > -1e9 && qhi[a] < 1e9)) return 0;
        l[a] = (int64_t)floor(qlo[a]) - s->pad;
        h[a] = (int64_t)ceil(qhi[a]) + s->pad;
    }
    return vw_occupancy_any(&s->occ, l, h);
}

static int vw__box_matters(const vw__blend *g, const int64_t lo[3], const int64_t hi[3]) {
    return vw__side_matters(&g->s[0], lo, hi) || vw__side_matters(&g->s[1], lo, hi);
}

static int vw__push(vw__worker *w, vw_leaf *leaf) {
    if (w->count == w->cap) {
        size_t cap = w->cap ? 2 * w->cap : 64;
        vw_leaf **p = realloc(w->leaves, cap * sizeof *p);
        if (!p) return -1;
        w->leaves = p, w->cap = cap;
    }
    w->leaves[w->count++] = leaf;
    return 0;
}

/* Side k's value at output voxel (i, j, k); returns its activity. */
static int vw__read(vw__worker *w, int k, const int32_t ijk[3], float v[3]) {
    const vw__side *s = &w->g->s[k];
    if (!s->info) {
        memcpy(v, w->g->background, sizeof w->g->background);
        return 0;
    }
    if (s->same) return vw_nano_get(&w->r[k], ijk[0], ijk[1], ijk[2], v);
    double x[3] = {ijk[0], ijk[1], ijk[2]}, y[3];
    vw_mat34_apply(s->from_out, x, y);
    return vw_sample(&w->r[k], w->g->sampler, y, v);
}

static void vw__blend_leaf(vw__worker *w, const int32_t origin[3]) {
    vw__blend *g = w->g;
    int nc = g->nc;
    float values[512 * 3];
    uint64_t mask[8] = {0};
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y)
            for (int z = 0; z < 8; ++z) {
                int32_t ijk[3] = {origin[0] + x, origin[1] + y, origin[2] + z};
                int n = (x << 6) | (y << 3) | z;
                float va[3] = {0, 0, 0}, vb[3] = {0, 0, 0};
                int aa = vw__read(w, 0, ijk, va), ab = vw__read(w, 1, ijk, vb);
                if ((aa && g->s[0].counts) || (ab && g->s[1].counts))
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
        vw_work_queue_fail(&g->queue);
        return;
    }
    memcpy(dst, values, (size_t)512 * nc * sizeof(float));
    vw_leaf_set_mask(leaf, mask);
}

static void *vw__blend_work(void *arg) {
    vw__worker *w = arg;
    vw__blend *g = w->g;
    for (uint64_t b; vw_work_queue_take(&g->queue, &b);) {
        int64_t lo[3];
        vw_block_grid_block(&g->blocks, b, NULL, lo);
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

/* Side k's setup: readers, occupancy, its map from the output; grows the output domain
 * [lo, hi] by its active box when it counts. */
static int vw__side_init(vw__side *s, const vw_morph_grid *m, const double out_to_world[3][4],
                         double out_from_world[3][4], vw_sampler_kind sampler, int64_t lo[3],
                         int64_t hi[3], vw_error *err) {
    const vw_grid_info *q = s->info;
    if (!q) return 0;
    s->same = memcmp(q->index_to_world, out_to_world, sizeof q->index_to_world) == 0;
    vw_mat34_compose(q->world_to_index, out_to_world, s->from_out);
    s->pad = vw_sampler_radius(sampler) + 1;
    char msg[VW_ERROR_MAX];
    if (vw_grid_load(q, msg, sizeof msg)) return vw_fail(err, 1, "%s", msg);
    if (vw_nano_grid_init(&s->nano, q->nano_data, q->nano_bytes))
        return vw_fail(err, 1, "grid \"%s\": unreadable volume data", m->name);
    if (vw_occupancy_build(&s->occ, &s->nano, q->active_bbox.min, q->active_bbox.max, q->empty))
        return vw_fail(err, 1, "out of memory building the occupancy of grid \"%s\"", m->name);
    if (q->empty || !s->counts) return 0;
    /* its active box (one voxel of stencil around it) in output index space */
    double to_out[3][4];
    vw_mat34_compose(out_from_world, q->index_to_world, to_out);
    for (int c = 0; c < 8; ++c) {
        const vw_ibox *bb = &q->active_bbox;
        double pad = s->same ? 0.0 : 1.0;
        double x[3] = {(c & 1) ? bb->max[0] + pad : bb->min[0] - pad,
                       (c & 2) ? bb->max[1] + pad : bb->min[1] - pad,
                       (c & 4) ? bb->max[2] + pad : bb->min[2] - pad},
               y[3];
        vw_mat34_apply(to_out, x, y);
        for (int a = 0; a < 3; ++a) {
            if (!(fabs(y[a]) < 1e9))
                return vw_fail(err, 1,
                               "grid \"%s\": the inputs' transforms and the output's are too far "
                               "apart",
                               m->name);
            lo[a] = y[a] < (double)lo[a] ? (int64_t)floor(y[a]) : lo[a];
            hi[a] = y[a] > (double)hi[a] ? (int64_t)ceil(y[a]) : hi[a];
        }
    }
    return 0;
}

static int vw__run(vw__blend *g, const vw_morph_opts *o, const char *name, vw_error *err) {
    int threads = vw_thread_count(o->warp.threads, 256);
    vw__worker *ws = calloc((size_t)threads, sizeof *ws);
    int rc = 0;
    if (!ws) rc = vw_fail(err, 1, "out of memory");
    if (!rc) {
        for (int k = 0; k < threads; ++k) {
            ws[k].g = g;
            for (int s = 0; s < 2; ++s)
                if (g->s[s].info) vw_nano_reader_init(&ws[k].r[s], &g->s[s].nano);
        }
        vw_parallel_run(threads, vw__blend_work, ws, sizeof *ws, NULL);
        if (vw_work_queue_failed(&g->queue))
            rc = vw_fail(err, 1, "out of memory while blending grid \"%s\"", name);
        else if (vw_work_queue_cancelled(&g->queue))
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
    free(ws);
    return rc;
}

int vw_morph_blend_grid(const vw_morph_grid *m, const vw_file *base, int base_index,
                        const double out_to_world[3][4], const vw_morph_source *a,
                        const vw_morph_source *b, double t, const vw_morph_opts *o,
                        vw_out_grid **out, vw_error *err) {
    *out = NULL;
    vw__blend *g = calloc(1, sizeof *g);
    if (!g) return vw_fail(err, 1, "out of memory");
    int rc = 0;
    const vw_grid_info *bi = vw_file_grid(base, base_index);
    g->nc = m->components;
    g->blend = m->blend;
    g->t = t;
    g->sampler = o->warp.sampler;
    g->cancel = o->warp.cancel;
    memcpy(g->background, bi->background, sizeof g->background);
    g->wb = b->weight;
    /* a grid kept from one input (--missing a|b) is that input's values as they are */
    if (a->weight <= 0.0 || b->weight <= 0.0) g->blend.kind = VW_BLEND_LINEAR;
    g->s[0].info = a->info, g->s[0].counts = a->weight > 0.0;
    g->s[1].info = b->info, g->s[1].counts = b->weight > 0.0;
    double out_from_world[3][4];
    if (vw_mat34_invert(out_to_world, out_from_world))
        rc = vw_fail(err, 1, "grid \"%s\": singular output transform", m->name);
    int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    for (int s = 0; s < 2 && !rc; ++s)
        rc = vw__side_init(&g->s[s], m, out_to_world, out_from_world, g->sampler, lo, hi, err);
    char msg[VW_ERROR_MAX];
    if (!rc && !(g->out = vw_out_grid_create(base, base_index)))
        rc = vw_fail(err, 1, "out of memory");
    if (!rc && memcmp(bi->index_to_world, out_to_world, sizeof bi->index_to_world) != 0 &&
        vw_out_grid_set_transform(g->out, out_to_world, msg, sizeof msg))
        rc = vw_fail(err, 1, "grid \"%s\": %s", m->name, msg);
    if (!rc && lo[0] <= hi[0]) {
        for (int k = 0; k < 3; ++k) {
            g->blocks.lo[k] = lo[k] & ~(int64_t)(VW_BLOCK_EDGE - 1);
            g->blocks.count[k] =
                ((hi[k] | (VW_BLOCK_EDGE - 1)) - g->blocks.lo[k] + 1) / VW_BLOCK_EDGE;
        }
        g->blocks.edge = VW_BLOCK_EDGE;
        vw_work_queue_init(&g->queue, vw_block_grid_total(&g->blocks), g->cancel);
        rc = vw__run(g, o, m->name, err);
    }
    if (!rc) {
        /* level sets: a blend of two distance fields, or one side's field in a tree that
         * lacks its interior tiles, is made a narrow band again (--levelset-finish) */
        vw_finish_opts fo = {!m->level_set, m->level_set, 0, o->warp.levelset_finish};
        if (vw_out_grid_finish(g->out, &fo, msg, sizeof msg))
            rc = vw_fail(err, 1, "grid \"%s\": %s", m->name, msg);
    }
    for (int s = 0; s < 2; ++s)
        if (g->s[s].info) vw_occupancy_free(&g->s[s].occ);
    if (rc) {
        if (g->out) vw_out_grid_free(g->out);
    } else {
        *out = g->out;
    }
    free(g);
    return rc;
}
