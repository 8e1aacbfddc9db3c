/* One morph frame (morph.h, docs/morph.md "One frame"): warp A and B onto frame t, on the
 * frame's output transform, keep the warped grids in memory, blend, write atomically. */
#include "sequence/morph.h"

#include "engine/out_transform.h"

#include <stdlib.h>
#include <string.h>
#include <time.h>

static double vw__now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void vw_morph_grid_transform(const vw_morph_grid *m, const vw_file *a, const vw_file *b, int base_b,
                             double t, const vw_morph_transform *mt, double out[3][4]) {
    const vw_grid_info *ga = m->ia >= 0 ? vw_file_grid(a, m->ia) : NULL;
    const vw_grid_info *gb = m->ib >= 0 ? vw_file_grid(b, m->ib) : NULL;
    const vw_grid_info *base = base_b ? (gb ? gb : ga) : (ga ? ga : gb);
    if (mt->space == VW_MORPH_SPACE_LIKE) {
        memcpy(out, mt->like, sizeof mt->like);
    } else if (mt->space == VW_MORPH_SPACE_VOXEL) {
        vw_transform_with_voxel_size(base->index_to_world, mt->voxel_size, out);
    } else if (!ga || !gb ||
               memcmp(ga->index_to_world, gb->index_to_world, sizeof ga->index_to_world) == 0) {
        memcpy(out, base->index_to_world, sizeof base->index_to_world);
    } else {
        /* voxels across the in-between stay between A's and B's counts when its size goes
         * linearly with t (as interpolated features' sizes do): a ratio of two linear
         * functions of t is monotone (docs/morph.md) */
        double dxa = vw_transform_voxel_size(ga->index_to_world),
               dxb = vw_transform_voxel_size(gb->index_to_world);
        double dx = t <= 0.0 ? dxa : (t >= 1.0 ? dxb : (1.0 - t) * dxa + t * dxb);
        vw_transform_with_voxel_size(base->index_to_world, dx, out);
    }
}

/* The weights of A and B for grid m at t. */
static void vw__weights(const vw_morph_grid *m, double t, double *wa, double *wb) {
    double w = m->blend.kind == VW_BLEND_OPACITY ? t : vw_blend_weight(m->blend.kind, t);
    if (m->ia < 0 || m->ib < 0)
        w = m->missing == VW_MISSING_A ? 0.0 : (m->missing == VW_MISSING_B ? 1.0 : w);
    *wb = w;
    *wa = 1.0 - w;
}

/* The engine's out_transform for one side: the plan grid's transform at t. */
typedef struct vw__space {
    const vw_morph_plan *plan;
    const vw_file *a, *b;
    int side, base_b;
    double t;
    const vw_morph_transform *mt;
} vw__space;

static int vw__side_transform(void *user, const vw_file *in, int grid, double out[3][4]) {
    const vw__space *s = user;
    for (int i = 0; i < s->plan->count; ++i) {
        const vw_morph_grid *m = &s->plan->grids[i];
        if ((s->side ? m->ib : m->ia) != grid) continue;
        vw_morph_grid_transform(m, s->a, s->b, s->base_b, s->t, s->mt, out);
        return memcmp(out, vw_file_grid(in, grid)->index_to_world, sizeof(double[3][4])) != 0;
    }
    return 0;
}

/* One side's warped grids: outs[i] for grid i of the input (NULL where not warped), and
 * views of those the blend reads. */
typedef struct vw__warped {
    vw_out_grid **outs;
    vw_grid_view **views;
} vw__warped;

static void vw__warped_free(vw__warped *w, int n) {
    for (int i = 0; i < n; ++i) {
        if (w->outs && w->outs[i]) vw_out_grid_free(w->outs[i]);
        if (w->views && w->views[i]) vw_grid_view_free(w->views[i]);
    }
    free(w->outs), free(w->views);
    memset(w, 0, sizeof *w);
}

static void vw__add_stats(vw_warp_stats *to, const vw_warp_stats *s) {
    to->voxels_evaluated += s->voxels_evaluated;
    to->mapping_evaluations += s->mapping_evaluations;
    to->blocks += s->blocks;
    to->blocks_culled += s->blocks_culled;
    to->region_growths += s->region_growths;
    if (s->threads > to->threads) to->threads = s->threads;
}

/* Warps side `side` (file f by its scene) onto the frame; every warped grid is turned into
 * a view and freed, except those the frame writes as they are (keep[i]). */
static int vw__warp_side(const vw_file *f, int side, vw_morph_side *s, const vw_morph_plan *plan,
                         const uint8_t *keep, vw__space *space, const vw_morph_opts *o,
                         vw__warped *w, vw_morph_stats *stats, vw_error *err) {
    int n = vw_file_grid_count(f);
    w->outs = calloc((size_t)(n ? n : 1), sizeof *w->outs);
    w->views = calloc((size_t)(n ? n : 1), sizeof *w->views);
    if (!w->outs || !w->views) return vw_fail(err, 1, "out of memory");
    vw_warp_opts wo = o->warp;
    wo.grids = side ? plan->warp_b : plan->warp_a;
    wo.grid_count = side ? plan->warp_b_count : plan->warp_a_count;
    if (wo.grid_count == 0) return 0;
    wo.out_transform = vw__side_transform;
    wo.out_transform_user = space;
    space->side = side;
    vw_warp_result r;
    int rc = vw_warp_file(f, &s->scene, &wo, &r, err);
    if (rc) return rc;
    vw__add_stats(&stats->warp, &r.stats);
    if (r.count) (side ? &stats->warped_b : &stats->warped_a)[0] = 1;
    for (int k = 0; k < r.count; ++k) {
        int i = vw_out_grid_index(r.outs[k]);
        w->outs[i] = r.outs[k];
        r.outs[k] = NULL;
    }
    r.count = 0;
    vw_warp_result_free(&r);
    char msg[VW_ERROR_MAX];
    for (int i = 0; i < n && !rc; ++i) {
        if (!w->outs[i] || keep[i]) continue;
        if (!(w->views[i] = vw_grid_view_new(w->outs[i], msg, sizeof msg)))
            rc = vw_fail(err, 1, "grid \"%s\": %s", vw_file_grid(f, i)->name, msg);
        vw_out_grid_free(w->outs[i]);
        w->outs[i] = NULL;
    }
    if (!rc && o->warp.cancel && *o->warp.cancel) rc = vw_fail(err, 1, "interrupted");
    return rc;
}

static const vw_grid_info *vw__source(const vw_file *f, const vw__warped *w, int i) {
    if (i < 0) return NULL;
    if (w->views && w->views[i]) return vw_grid_view_info(w->views[i]);
    return vw_file_grid(f, i);
}

int vw_morph_frame(const vw_scene *scene, const vw_morph_plan *plan, const vw_file *a,
                   const vw_file *b, double t, const char *out_path, const vw_morph_opts *o,
                   vw_morph_stats *stats, vw_error *err) {
    memset(stats, 0, sizeof *stats);
    vw_morph_side sa, sb;
    int rc = vw_morph_sides(scene, o->time_control, t, &sa, &sb, err);
    if (rc) return rc;
    /* the output's grids: A's, or B's when the plan needs them; frame t = 1 is written from
     * B whenever the plan allows (and t = 0 from A), so that the end frames are the inputs */
    int base_b = plan->base_b;
    if (t >= 1.0 && plan->b_ok)
        base_b = 1;
    else if (t <= 0.0 && plan->a_ok)
        base_b = 0;
    const vw_file *base = base_b ? b : a;
    int na = vw_file_grid_count(a), nb = vw_file_grid_count(b);
    /* which sides contribute, and which warped grids are the frame's grids as they stand */
    int need[2] = {0, 0};
    uint8_t *keep = calloc((size_t)(na + nb + 1), 1);
    vw_out_grid **outs = calloc((size_t)(plan->count ? plan->count : 1), sizeof *outs);
    vw__warped wa = {0}, wb = {0};
    if (!keep || !outs) rc = vw_fail(err, 1, "out of memory");
    for (int i = 0; i < plan->count && !rc; ++i) {
        const vw_morph_grid *m = &plan->grids[i];
        double w[2];
        vw__weights(m, t, &w[0], &w[1]);
        if (m->ia >= 0 && w[0] > 0.0) need[0] = 1;
        if (m->ib >= 0 && w[1] > 0.0) need[1] = 1;
        int bi = base_b ? m->ib : m->ia;
        if (w[base_b] >= 1.0 && bi >= 0) keep[base_b ? na + bi : bi] = 1;
    }
    vw__space space = {plan, a, b, 0, base_b, t, &o->transform};
    double t0 = vw__now();
    if (!rc && need[0]) {
        if (o->stage) o->stage(o->stage_user, "warping A");
        rc = vw__warp_side(a, 0, &sa, plan, keep, &space, o, &wa, stats, err);
    }
    if (!rc && need[1]) {
        if (o->stage) o->stage(o->stage_user, "warping B");
        rc = vw__warp_side(b, 1, &sb, plan, keep + na, &space, o, &wb, stats, err);
    }
    stats->warp_seconds = vw__now() - t0;
    double t1 = vw__now();
    int n_outs = 0;
    if (!rc && o->stage) o->stage(o->stage_user, "blending");
    for (int i = 0; i < plan->count && !rc; ++i) {
        const vw_morph_grid *m = &plan->grids[i];
        double w[2];
        vw__weights(m, t, &w[0], &w[1]);
        int bi = base_b ? m->ib : m->ia;
        vw__warped *bw = base_b ? &wb : &wa;
        if (w[base_b] >= 1.0 && bw->outs && bw->outs[bi]) {
            /* only the base side contributes: its warped grid is the frame's */
            outs[n_outs++] = bw->outs[bi];
            bw->outs[bi] = NULL;
            continue;
        }
        double T[3][4];
        vw_morph_grid_transform(m, a, b, base_b, t, &o->transform, T);
        const vw_grid_info *own = vw_file_grid(base, bi);
        if (w[base_b] >= 1.0 && memcmp(T, own->index_to_world, sizeof T) == 0)
            continue; /* the base side, unmoved: copied through */
        vw_morph_source src_a = {vw__source(a, &wa, m->ia), w[0]};
        vw_morph_source src_b = {vw__source(b, &wb, m->ib), w[1]};
        rc = vw_morph_blend_grid(m, base, bi, T, &src_a, &src_b, t, o, &outs[n_outs], err);
        if (!rc) ++n_outs;
    }
    vw__warped_free(&wa, na);
    vw__warped_free(&wb, nb);
    stats->blend_seconds = vw__now() - t1;
    double t2 = vw__now();
    char msg[VW_ERROR_MAX];
    if (!rc && o->warp.cancel && *o->warp.cancel) rc = vw_fail(err, 1, "interrupted");
    if (!rc && vw_file_write(out_path, base, outs, n_outs, msg, sizeof msg))
        rc = vw_fail(err, 1, "%s", msg);
    stats->write_seconds = vw__now() - t2;
    if (!rc) {
        for (int i = 0; i < plan->count; ++i) {
            int idx = base_b ? plan->grids[i].ib : plan->grids[i].ia;
            uint64_t v = vw_file_grid(base, idx)->active_voxels;
            for (int k = 0; k < n_outs; ++k)
                if (vw_out_grid_index(outs[k]) == idx) v = vw_out_grid_active_voxels(outs[k]);
            stats->warp.voxels_active_out += v;
        }
    }
    for (int i = 0; outs && i < n_outs; ++i)
        vw_out_grid_free(outs[i]);
    free(outs);
    free(keep);
    vw_morph_side_free(&sa);
    vw_morph_side_free(&sb);
    return rc;
}
