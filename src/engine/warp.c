#include "engine/warp.h"

#include "engine/adaptive.h"
#include "engine/displacement_map.h"
#include "engine/occupancy.h"
#include "engine/output_list.h"
#include "engine/voxel_values.h"
#include "engine/memory_limit.h"
#include "engine/out_transform.h"
#include "engine/region.h"

#include "core/parallel.h"
#include "vw_release.h"

#include <fnmatch.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

enum { VW_MAX_GROUP = 64, VW_REGION_ROUNDS = 6, VW_MAX_THREADS = 1024 };
/* The most output blocks one warp searches (8192³ voxels). Every block costs at least its
 * lattice corners, culled or not; a bound looser than this (a feature that moves part of
 * the volume extremely far) is refused in a second rather than searched for hours. */
#define VW_MAX_SEARCH_BLOCKS ((double)(1u << 24))

vw_warp_opts vw_warp_opts_default(void) {
    vw_warp_opts o;
    memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    o.sampler = VW_SAMPLER_LINEAR;
    o.tolerance = 0.1;
    return o;
}

/* One group: grids that share a transform, warped by one pass of the mapping. */
typedef struct vw__group {
    int count;
    int index[VW_MAX_GROUP]; /* input grid indices */
    const vw_grid_info *info[VW_MAX_GROUP];
    vw_nano_grid nano[VW_MAX_GROUP];
    vw_occupancy occ[VW_MAX_GROUP];
    const vw_occupancy *occ_ptr[VW_MAX_GROUP];
    vw_out_grid *out[VW_MAX_GROUP];
    int transform_vectors[VW_MAX_GROUP]; /* 1 contravariant, 2 covariant, 3 cov. normalize */
    int scale_density[VW_MAX_GROUP];
    int sample_flags[VW_MAX_GROUP]; /* VW_SAMPLE_CLAMP for fog */
    int staggered[VW_MAX_GROUP];    /* a staggered vec3 grid: components on the faces */
    int plain[VW_MAX_GROUP];        /* a level set that cannot be one: warped as a plain grid */
    double level_set_scale[VW_MAX_GROUP]; /* band_scale for level sets, else 1 */
    vw_mapping mapping;
    /* The mapping is a similarity x = c R y + t with c <= 1 (the forward warp is a rotation
     * and a uniform growth by 1/c >= 1, or rigid): a level set's resampled values times
     * 1/c are exact distances again over a band at least as wide as before, so it needs
     * no rebuild. 0 otherwise. */
    double band_scale;
    int clip; /* --clip-to-input: output voxels only inside clip_lo..hi */
    int64_t clip_lo[3], clip_hi[3];
    int new_transform;         /* the output has a transform of its own (out_transform) */
    double out_to_world[3][4]; /* the output's index -> world */
    vw_block_grid blocks;      /* the output blocks this round processes */
    /* A brick: the blocks brick_lo <= b < brick_hi along brick_axis are kept (-1: all). */
    int brick_axis;
    int64_t brick_lo, brick_hi;
    /* voxwarp map: the group's displacement map, named map_name (NULL: none) */
    int want_map;
    char map_name[320];
    vw_out_grid *map;
} vw__group;

typedef struct vw__shared {
    vw__group *g;
    const vw_warp_opts *opts;
    vw_adaptive_opts aopts;
    int need_jacobian;
    vw_work_queue queue; /* the blocks of g->blocks */
} vw__shared;

typedef struct vw__worker {
    vw__shared *s;
    int id;
    vw_leaf_list leaves[VW_MAX_GROUP];
    vw_tile_list tiles[VW_MAX_GROUP];
    vw_leaf_list map_leaves;
    vw_nano_reader readers[VW_MAX_GROUP];
    vw_lattice lattice;
    /* what vw__uniform_over read for each leaf it accepted: each grid's value and state */
    float uniform_value[VW_LEAVES + 1][VW_MAX_GROUP]; /* the last: for leaf -1, kept for none */
    uint8_t uniform_active[VW_LEAVES + 1][VW_MAX_GROUP];
    uint64_t evaluated, active, culled_blocks;
    uint64_t unresolved, folded;  /* voxels without a preimage, voxels where F folds */
    int64_t act_lo[3], act_hi[3]; /* active output voxel bbox */
} vw__worker;

static double vw__now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* ---- the hot loop ------------------------------------------------------------------ */

/* A staggered vec3 grid's output voxel y holds component c on its face y - 1/2 e_c. Each
 * face maps to the input point x(y) - 1/2 J e_c (J = dx/dy, index space), where the
 * vector is read as OpenVDB's StaggeredBoxSampler reads it and turned by the warp; the
 * face keeps its own component. (Sampling every component at x(y), as a resampler with
 * StaggeredBoxSampler does, would shift the field by half a voxel.) */
static int vw__sample_faces(vw_nano_reader *r, vw_sampler_kind kind, int transform,
                            const double pos[3], const double J[3][3], const double L[3][3],
                            const double Linv[3][3], float out[3]) {
    int active = 0;
    for (int c = 0; c < 3; ++c) {
        double p[3];
        float v[3];
        for (int a = 0; a < 3; ++a)
            p[a] = pos[a] - 0.5 * J[a][c];
        active |= vw_sample_staggered(r, kind, p, v);
        if (transform) vw_transform_vector(transform, J, L, Linv, v);
        out[c] = v[c];
    }
    return active;
}

static int vw__inside_clip(const vw__group *g, const int32_t block[3], int i, int j, int k) {
    int64_t p[3] = {(int64_t)block[0] + i, (int64_t)block[1] + j, (int64_t)block[2] + k};
    for (int a = 0; a < 3; ++a)
        if (p[a] < g->clip_lo[a] || p[a] > g->clip_hi[a]) return 0;
    return 1;
}

/* voxwarp map: the leaf of the group's displacement map, active where any of its output
 * grids is. */
static void vw__map_leaf(vw__worker *w, const int32_t block[3], int lx, int ly, int lz,
                         uint64_t (*masks)[8]) {
    vw__group *g = w->s->g;
    uint64_t any[8] = {0}, some = 0;
    for (int q = 0; q < g->count; ++q)
        for (int word = 0; word < 8; ++word)
            any[word] |= masks[q][word];
    for (int word = 0; word < 8; ++word)
        some |= any[word];
    if (!some) return;
    int32_t origin[3] = {block[0] + lx * 8, block[1] + ly * 8, block[2] + lz * 8};
    float *values;
    vw_leaf *leaf = vw_leaf_new(g->map, origin, &values);
    if (!leaf || vw_leaf_list_push(&w->map_leaves, leaf)) {
        if (leaf) vw_leaf_free(leaf);
        vw_work_queue_fail(&w->s->queue);
        return;
    }
    vw_displacement_leaf(&w->lattice, &g->mapping, lx, ly, lz, block, g->info[0]->index_to_world,
                         g->new_transform ? g->out_to_world : g->info[0]->index_to_world, values);
    vw_leaf_set_mask(leaf, any);
}

/* Which voxels of leaf (lx, ly, lz) of the block are sampled: bit n of want[n >> 6] for
 * voxel n = (x<<6)|(y<<3)|z not culled and with a preimage. Counts them (evaluated,
 * folded) and those without one (unresolved: background, contract). */
static void vw__leaf_wanted(vw__worker *w, int lx, int ly, int lz, uint64_t want[8]) {
    const vw_lattice *l = &w->lattice;
    for (int x = 0; x < 8; ++x) {
        want[x] = 0;
        for (int y = 0; y < 8; ++y) {
            int i = lx * 8 + x, j = ly * 8 + y, at = vw_lattice_index(i, j, lz * 8);
            const uint8_t *culled = &l->culled[(i * VW_BLOCK + j) * VW_BLOCK + lz * 8];
            for (int z = 0; z < 8; ++z) {
                if (culled[z]) continue;
                const double *pos = l->pos[at + z];
                /* finite: x - x is 0; inf and NaN make it NaN */
                if (!((pos[0] - pos[0]) + (pos[1] - pos[1]) + (pos[2] - pos[2]) == 0.0)) {
                    w->unresolved++;
                    continue;
                }
                w->evaluated++, w->folded += l->folded[at + z];
                want[x] |= (uint64_t)1 << (y * 8 + z);
            }
        }
    }
}

/* A grid whose voxels are the linear sampler's value and active state and nothing else
 * (a scalar grid, no density scaling, no clip; a level set's band scale comes after):
 * sampled a leaf at a time (vw_sample_linear_leaf). */
static int vw__leaf_sampled(const vw__group *g, vw_sampler_kind kind, int q) {
    return kind == VW_SAMPLER_LINEAR && g->info[q]->components == 1 && !g->staggered[q] &&
           !g->transform_vectors[q] && !g->scale_density[q] && !g->clip;
}

/* A level set's sampled distances times its band scale (those that leave the band are
 * inactive). */
static void vw__scale_band(const vw__group *g, int q, float *v, uint64_t mask[8]) {
    double scale = g->level_set_scale[q];
    if (scale == 1.0) return;
    float background = g->info[q]->background[0];
    for (int n = 0; n < 512; ++n)
        if (mask[n >> 6] >> (n & 63) & 1u && !vw_scale_distance(&v[n], scale, background))
            mask[n >> 6] &= ~((uint64_t)1 << (n & 63));
}

static void vw__sample_leaf(vw__worker *w, int q, int lx, int ly, int lz, const uint64_t want[8],
                            float *v, uint64_t mask[8]) {
    const double(*p)[3] =
        (const double(*)[3]) & w->lattice.pos[vw_lattice_index(lx * 8, ly * 8, lz * 8)];
    vw_sample_linear_leaf(&w->readers[q], p, VW_LATTICE * VW_LATTICE, VW_LATTICE, want, v, mask);
    vw__scale_band(w->s->g, q, v, mask);
}

/* Every grid of the group sampled a leaf at a time, and no displacement map: a leaf's
 * values are the sampler's alone, so a leaf that maps into a uniform box needs no
 * positions (vw_lattice.uniform_fn). */
static int vw__group_leaf_sampled(const vw__group *g, vw_sampler_kind kind) {
    if (g->want_map) return 0;
    for (int q = 0; q < g->count; ++q)
        if (!vw__leaf_sampled(g, kind, q)) return 0;
    return 1;
}

/* vw_lattice.uniform_fn: 1 if every grid of the group is uniform over the box, or shows
 * nothing active there; what each reads is kept for the leaf. A grid none of whose
 * stencils over the box weighs an active voxel gives the leaf no active voxel: its values
 * are then the background, as vw_sample_linear_leaf gives them, since the voxel loop drops
 * such a leaf whatever its values (sampler.h). So a piecewise fill need not fill a leaf
 * that maps beside the input's active voxels. */
static int vw__uniform_over(void *user, int leaf, const double lo[3], const double hi[3]) {
    vw__worker *w = user;
    if (leaf < 0) leaf = VW_LEAVES;
    for (int q = 0; q < w->s->g->count; ++q) {
        int active;
        if (!vw_sample_linear_one_value(&w->readers[q], lo, hi, &w->uniform_value[leaf][q],
                                        &active))
            return 0;
        w->uniform_active[leaf][q] = (uint8_t)active;
    }
    return 1;
}

/* A leaf the lattice proved uniform: every voxel has a preimage in the leaf's box, where
 * each grid reads one value and state (what vw_sample_linear_leaf gives them), kept by
 * vw__uniform_over. */
static void vw__uniform_leaf_values(vw__worker *w, int leaf, float *scratch, uint64_t (*masks)[8]) {
    const vw__group *g = w->s->g;
    w->evaluated += 512;
    for (int q = 0; q < g->count; ++q) {
        float value = w->uniform_value[leaf][q], *v = scratch + (size_t)q * 512 * 3;
        int active = w->uniform_active[leaf][q];
        for (int n = 0; n < 512; ++n)
            v[n] = value;
        for (int word = 0; word < 8; ++word)
            masks[q][word] = active ? ~(uint64_t)0 : 0;
        vw__scale_band(g, q, v, masks[q]);
    }
}

/* The other grids' voxels, one at a time (vectors turned by the Jacobian, staggered faces,
 * densities scaled, clipped, other samplers). */
static void vw__sample_voxels(vw__worker *w, const int32_t block[3], int lx, int ly, int lz,
                              const uint64_t want[8], const uint8_t *leaf_sampled, float *scratch,
                              uint64_t (*masks)[8]) {
    vw__shared *s = w->s;
    vw__group *g = s->g;
    const vw_lattice *l = &w->lattice;
    /* world Jacobian L_in J L_out⁻¹ (voxel_values.h); Lout = L_in unless out_transform */
    double L[3][3], Lout[3][3], Linv[3][3];
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            L[a][b] = g->info[0]->index_to_world[a][b];
            Lout[a][b] = g->new_transform ? g->out_to_world[a][b] : L[a][b];
        }
    vw_mat3_invert(Lout, Linv);
    double volume_ratio = g->new_transform ? fabs(vw_mat3_det(L) / vw_mat3_det(Lout)) : 1.0;
    for (int n = 0; n < 512; ++n) {
        int x = n >> 6, y = (n >> 3) & 7, z = n & 7;
        int i = lx * 8 + x, j = ly * 8 + y, k = lz * 8 + z;
        int sampled = (int)(want[n >> 6] >> (n & 63) & 1u);
        const double *pos = l->pos[vw_lattice_index(i, j, k)];
        double J[3][3];
        int have_j = 0;
        for (int q = 0; q < g->count; ++q) {
            if (leaf_sampled[q]) continue;
            int nc = g->info[q]->components;
            float *v = scratch + (size_t)q * 512 * 3 + (size_t)n * (size_t)nc;
            if (!sampled) {
                memcpy(v, g->info[q]->background, (size_t)nc * sizeof(float));
                continue;
            }
            int active;
            if (g->staggered[q]) {
                if (!have_j) vw_lattice_jacobian(l, i, j, k, J), have_j = 1;
                active = vw__sample_faces(&w->readers[q], s->opts->sampler, g->transform_vectors[q],
                                          pos, J, L, Linv, v);
            } else {
                active =
                    vw_sample_flags(&w->readers[q], s->opts->sampler, g->sample_flags[q], pos, v);
            }
            if (active && g->clip && !vw__inside_clip(g, block, i, j, k)) active = 0;
            if (active && !g->staggered[q] && (g->transform_vectors[q] || g->scale_density[q])) {
                if (!have_j) vw_lattice_jacobian(l, i, j, k, J), have_j = 1;
                if (g->transform_vectors[q])
                    vw_transform_vector(g->transform_vectors[q], J, L, Linv, v);
                else
                    v[0] = (float)(v[0] * fabs(vw_mat3_det(J)) * volume_ratio);
            }
            if (active && g->level_set_scale[q] != 1.0)
                active = vw_scale_distance(v, g->level_set_scale[q], g->info[q]->background[0]);
            if (active) masks[q][n >> 6] |= (uint64_t)1 << (n & 63);
        }
    }
}

/* keep = 0: a block outside this brick, processed only for its active bbox (which decides
 * whether the region grows, as it would in the whole warp); nothing of it is kept.
 * scratch holds 512 voxels of up to 3 floats per grid; grid q's values are packed
 * (components floats per voxel) from scratch + q * 512 * 3. */
static void vw__process_leaf(vw__worker *w, const int32_t block[3], int lx, int ly, int lz,
                             float *scratch, uint64_t (*masks)[8], int keep) {
    vw__shared *s = w->s;
    vw__group *g = s->g;
    int leaf = vw_lattice_leaf(lx * 8, ly * 8, lz * 8);
    if (w->lattice.uniform[leaf]) {
        vw__uniform_leaf_values(w, leaf, scratch, masks);
    } else {
        uint64_t want[8], some = 0;
        vw__leaf_wanted(w, lx, ly, lz, want);
        for (int x = 0; x < 8; ++x)
            some |= want[x];
        if (!some) return; /* culled or without preimages: nothing is written */
        uint8_t leaf_sampled[VW_MAX_GROUP];
        int voxels = 0;
        for (int q = 0; q < g->count; ++q) {
            memset(masks[q], 0, sizeof masks[q]);
            leaf_sampled[q] = (uint8_t)vw__leaf_sampled(g, s->opts->sampler, q);
            if (leaf_sampled[q])
                vw__sample_leaf(w, q, lx, ly, lz, want, scratch + (size_t)q * 512 * 3, masks[q]);
            else
                voxels = 1;
        }
        if (voxels) vw__sample_voxels(w, block, lx, ly, lz, want, leaf_sampled, scratch, masks);
        if (g->map && keep) vw__map_leaf(w, block, lx, ly, lz, masks);
    }
    for (int q = 0; q < g->count; ++q) {
        uint64_t any = 0, count = 0;
        for (int word = 0; word < 8; ++word)
            any |= masks[q][word], count += (uint64_t)__builtin_popcountll(masks[q][word]);
        if (!any) continue;
        int32_t origin[3] = {block[0] + lx * 8, block[1] + ly * 8, block[2] + lz * 8};
        int nc = g->info[q]->components;
        const float *sampled = scratch + (size_t)q * 512 * 3;
        for (int a = 0; a < 3; ++a) {
            if (origin[a] < w->act_lo[a]) w->act_lo[a] = origin[a];
            if (origin[a] + 7 > w->act_hi[a]) w->act_hi[a] = origin[a] + 7;
        }
        if (!keep) continue;
        w->active += count;
        if (count == 512 && vw_leaf_values_uniform(sampled, nc)) {
            if (vw_tile_list_push(&w->tiles[q], origin, sampled, nc)) vw_work_queue_fail(&s->queue);
            continue;
        }
        float *values;
        vw_leaf *leaf = vw_leaf_new(g->out[q], origin, &values);
        if (!leaf || vw_leaf_list_push(&w->leaves[q], leaf)) {
            if (leaf) vw_leaf_free(leaf);
            vw_work_queue_fail(&s->queue);
            return;
        }
        memcpy(values, sampled, (size_t)512 * (size_t)nc * sizeof(float));
        vw_leaf_set_mask(leaf, masks[q]);
    }
}

/* Blocks outside the brick that still have to be processed: those on the border of the
 * block range, whose activity decides the region's growth. */
static int vw__brick_block(const vw__group *g, const int64_t b[3], int *keep) {
    *keep =
        g->brick_axis < 0 || (b[g->brick_axis] >= g->brick_lo && b[g->brick_axis] < g->brick_hi);
    if (*keep) return 1;
    for (int a = 0; a < 3; ++a)
        if (b[a] == 0 || b[a] == g->blocks.count[a] - 1) return 1;
    return 0;
}

static void *vw__work(void *arg) {
    vw__worker *w = arg;
    vw__shared *s = w->s;
    vw__group *g = s->g;
    float *scratch = malloc((size_t)g->count * 512 * 3 * sizeof(float));
    uint64_t(*masks)[8] = malloc((size_t)g->count * sizeof *masks);
    if (!scratch || !masks) {
        vw_work_queue_fail(&s->queue);
        free(scratch), free(masks);
        return NULL;
    }
    double last = vw__now();
    for (uint64_t b; vw_work_queue_take(&s->queue, &b);) {
        int64_t bxyz[3], origin[3];
        vw_block_grid_block(&g->blocks, b, bxyz, origin);
        int32_t block[3] = {(int32_t)origin[0], (int32_t)origin[1], (int32_t)origin[2]};
        int keep = 1;
        if (!vw__brick_block(g, bxyz, &keep)) {
            /* another brick's block */
        } else if (vw_lattice_fill(&w->lattice, &g->mapping, block, &s->aopts)) {
            w->culled_blocks++;
        } else {
            for (int lx = 0; lx < VW_BLOCK / 8; ++lx)
                for (int ly = 0; ly < VW_BLOCK / 8; ++ly)
                    for (int lz = 0; lz < VW_BLOCK / 8; ++lz)
                        vw__process_leaf(w, block, lx, ly, lz, scratch, masks, keep);
        }
        uint64_t done = vw_work_queue_done(&s->queue);
        if (w->id == 0 && s->opts->progress && vw__now() - last > 0.1) {
            s->opts->progress(s->opts->progress_user, done, s->queue.total);
            last = vw__now();
        }
    }
    free(scratch), free(masks);
    return NULL;
}

/* ---- the fingerprint of a warp (bricks) ------------------------------------------- */

static void vw__digest(uint64_t *h, const void *data, size_t n) { /* FNV-1a */
    const unsigned char *p = data;
    for (size_t i = 0; i < n; ++i)
        *h = (*h ^ p[i]) * 0x100000001b3ull;
}

static void vw__digest_group(uint64_t *h, const vw__group *g) {
    vw__digest(h, g->blocks.lo, sizeof g->blocks.lo);
    vw__digest(h, g->blocks.count, sizeof g->blocks.count);
    for (int q = 0; q < g->count; ++q) {
        vw__digest(h, g->info[q]->name, strlen(g->info[q]->name));
        vw__digest(h, &g->info[q]->active_voxels, sizeof g->info[q]->active_voxels);
        vw__digest(h, &g->info[q]->active_bbox, sizeof g->info[q]->active_bbox);
    }
    for (int c = 0; c < 8; ++c) { /* the mapping at the corners of the block range */
        double y[3], x[3];
        for (int a = 0; a < 3; ++a)
            y[a] = (double)g->blocks.lo[a] +
                   ((c >> a) & 1 ? (double)(g->blocks.count[a] * VW_BLOCK) : 0.0) + 0.37 * (a + 1);
        vw_mapping_eval(&g->mapping, y, x);
        vw__digest(h, x, sizeof x);
    }
}

static uint64_t vw__digest_opts(const vw_warp_opts *o) {
    uint64_t h = 0xcbf29ce484222325ull;
    vw__digest(&h, &o->sampler, sizeof o->sampler);
    vw__digest(&h, &o->tolerance, sizeof o->tolerance);
    vw__digest(&h, &o->exact, sizeof o->exact);
    vw__digest(&h, &o->vectors, sizeof o->vectors);
    vw__digest(&h, &o->conserve_mass, sizeof o->conserve_mass);
    vw__digest(&h, &o->frame, sizeof o->frame);
    vw__digest(&h, &o->brick_count, sizeof o->brick_count);
    vw__digest(&h, &o->levelset_finish, sizeof o->levelset_finish);
    return h;
}

/* ---- groups ------------------------------------------------------------------------ */

static int vw__same_transform(const vw_grid_info *a, const vw_grid_info *b) {
    return memcmp(a->index_to_world, b->index_to_world, sizeof a->index_to_world) == 0;
}

static int vw__selected(const vw_warp_opts *o, const char *name) {
    return vw_warp_selects(o, name);
}

static vw_affine vw__affine_of(const double m[3][4]) {
    vw_affine a;
    memcpy(a.m, m, sizeof a.m);
    return a;
}

static void vw__group_free(vw__group *g) {
    for (int q = 0; q < g->count; ++q)
        vw_occupancy_free(&g->occ[q]);
    vw_mapping_free(&g->mapping);
}

/* Runs the workers over the group's blocks; leaves end up in the out grids. Returns the
 * active bbox (output index) through act_lo/act_hi. */
static int vw__run_group(vw__group *g, const vw_warp_opts *opts, vw_warp_stats *stats,
                         int64_t act_lo[3], int64_t act_hi[3], vw_error *err) {
    int threads = vw_thread_count(opts->threads, VW_MAX_THREADS);
    stats->threads = threads;
    vw__shared s;
    memset(&s, 0, sizeof s);
    s.g = g;
    s.opts = opts;
    int reach = vw_sampler_radius(opts->sampler);
    for (int q = 0; q < g->count; ++q)
        if (g->staggered[q])
            reach = vw_sampler_radius(opts->sampler) + 1; /* the faces' half voxel */
    s.aopts = (vw_adaptive_opts){opts->tolerance, opts->exact, reach, g->occ_ptr, g->count};
    vw_work_queue_init(&s.queue, vw_block_grid_total(&g->blocks), opts->cancel);
    vw__worker *ws = calloc((size_t)threads, sizeof *ws);
    int rc = 0;
    if (!ws) return vw_fail(err, 1, "out of memory starting %d worker threads", threads);
    for (int t = 0; t < threads && !rc; ++t) {
        ws[t].s = &s;
        ws[t].id = t;
        for (int a = 0; a < 3; ++a)
            ws[t].act_lo[a] = INT64_MAX, ws[t].act_hi[a] = INT64_MIN;
        for (int q = 0; q < g->count; ++q)
            vw_nano_reader_init(&ws[t].readers[q], &g->nano[q]);
        if (vw_lattice_alloc(&ws[t].lattice))
            rc = vw_fail(err, 1, "out of memory for the sampling lattice");
        if (vw__group_leaf_sampled(g, opts->sampler)) { /* (no Jacobian either) */
            ws[t].lattice.uniform_fn = vw__uniform_over, ws[t].lattice.uniform_user = &ws[t];
            ws[t].lattice.forward_neighbours = 0;
        }
    }
    if (!rc) vw_parallel_run(threads, vw__work, ws, sizeof *ws, NULL);
    if (!rc && vw_work_queue_failed(&s.queue)) rc = vw_fail(err, 1, "out of memory while warping");
    if (!rc && vw_work_queue_cancelled(&s.queue)) rc = vw_fail(err, 1, "interrupted");
    for (int a = 0; a < 3; ++a)
        act_lo[a] = INT64_MAX, act_hi[a] = INT64_MIN;
    for (int t = 0; t < threads; ++t) {
        vw__worker *w = &ws[t];
        for (int q = 0; q < g->count; ++q) {
            for (size_t i = 0; i < w->leaves[q].count; ++i) {
                if (rc)
                    vw_leaf_free(w->leaves[q].items[i]);
                else
                    vw_out_grid_add_leaf(g->out[q], w->leaves[q].items[i]);
            }
            free(w->leaves[q].items);
            for (size_t i = 0; i < w->tiles[q].count && !rc; ++i)
                vw_out_grid_add_tile(g->out[q], w->tiles[q].items[i].origin,
                                     w->tiles[q].items[i].value);
            free(w->tiles[q].items);
        }
        for (size_t i = 0; i < w->map_leaves.count; ++i) {
            if (rc)
                vw_leaf_free(w->map_leaves.items[i]);
            else
                vw_out_grid_add_leaf(g->map, w->map_leaves.items[i]);
        }
        free(w->map_leaves.items);
        for (int a = 0; a < 3; ++a) {
            if (w->act_lo[a] < act_lo[a]) act_lo[a] = w->act_lo[a];
            if (w->act_hi[a] > act_hi[a]) act_hi[a] = w->act_hi[a];
        }
        stats->voxels_evaluated += w->evaluated;
        stats->voxels_active_out += w->active;
        stats->mapping_evaluations += w->lattice.evaluations;
        stats->unresolved_voxels += w->unresolved;
        stats->folded_voxels += w->folded;
        stats->leaves_uniform += w->lattice.uniform_leaves;
        stats->voxels_by_value += w->lattice.by_value_voxels;
        if (w->lattice.eval) {
            stats->inverse_solves += w->lattice.eval->solves;
            double r = w->lattice.eval->max_residual / g->info[0]->voxel_size[0];
            if (r > stats->max_residual_voxels) stats->max_residual_voxels = r;
        }
        stats->blocks_culled += w->culled_blocks;
        vw_lattice_free(&w->lattice);
    }
    stats->blocks += s.queue.total;
    free(ws);
    return rc;
}

static void vw__set_blocks(vw__group *g, const vw_ibox64 *r, const vw_warp_opts *o) {
    for (int a = 0; a < 3; ++a) {
        int64_t lo = r->lo[a] & ~(int64_t)(VW_BLOCK - 1);
        int64_t hi = (r->hi[a] | (VW_BLOCK - 1));
        g->blocks.lo[a] = lo;
        g->blocks.count[a] = (hi - lo + 1) / VW_BLOCK;
    }
    g->blocks.edge = VW_BLOCK;
    /* Brick K of N: blocks floor((K-1) n / N) .. floor(K n / N) - 1 of the n along the
     * longest axis (the first of equals). Every task of a split warp sees the same block
     * range in every round, so the bricks tile it exactly. */
    g->brick_axis = -1;
    if (o->brick_count > 0) {
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (g->blocks.count[a] > g->blocks.count[axis]) axis = a;
        int64_t n = g->blocks.count[axis], k = o->brick_index, count = o->brick_count;
        g->brick_axis = axis;
        g->brick_lo = (k - 1) * n / count;
        g->brick_hi = k * n / count;
    }
}

static int vw__estimate(const vw__group *g, const vw_warp_opts *o, vw_error *err) {
    /* output voxels per input voxel: the mapping's volume change (affine), else at least
     * the ratio of the voxel volumes */
    vw_affine voxels_in =
        vw_affine_compose(&g->mapping.world_to_in_index, &g->mapping.out_index_to_world);
    double det = fabs(vw_affine_det(g->mapping.affine ? &g->mapping.composite : &voxels_in));
    double voxels = 0.0, bytes = 0.0;
    for (int q = 0; q < g->count; ++q) {
        double v = (double)g->info[q]->active_voxels / (det > 1e-12 ? det : 1e-12);
        voxels += v;
        bytes += v * 4.0 * g->info[q]->components * 1.2 + (double)g->info[q]->nano_bytes;
    }
    if (o->max_voxels && voxels > (double)o->max_voxels)
        return vw_fail(err, 1,
                       "output would hold about %.0f active voxels, more than --max-voxels %llu",
                       voxels, (unsigned long long)o->max_voxels);
    if (o->max_memory && bytes > (double)o->max_memory)
        return vw_fail(err, 1,
                       "warp would need about %.0f MiB, more than --max-memory %.0f MiB (a larger "
                       "--voxel-size makes a smaller output)",
                       bytes / 1048576.0, (double)o->max_memory / 1048576.0);
    uint64_t machine = o->max_memory ? 0 : vw_memory_limit();
    if (machine && bytes > (double)machine)
        return vw_fail(err, 1,
                       "warp would need about %.0f MiB, more than this machine's memory %.0f MiB "
                       "(a larger --voxel-size makes a smaller output; --max-memory sets another "
                       "limit)",
                       bytes / 1048576.0, (double)machine / 1048576.0);
    return 0;
}

/* --clip-to-input: the union of the active boxes of every grid of the file that shares
 * the group's transform (a resumable cache's flags grid spans its whole domain). */
static void vw__clip_box(vw__group *g, const vw_file *in) {
    for (int a = 0; a < 3; ++a)
        g->clip_lo[a] = INT64_MAX, g->clip_hi[a] = INT64_MIN;
    for (int k = 0; k < vw_file_grid_count(in); ++k) {
        const vw_grid_info *o = vw_file_grid(in, k);
        if (o->empty || !vw__same_transform(o, g->info[0])) continue;
        for (int a = 0; a < 3; ++a) {
            if (o->active_bbox.min[a] < g->clip_lo[a]) g->clip_lo[a] = o->active_bbox.min[a];
            if (o->active_bbox.max[a] > g->clip_hi[a]) g->clip_hi[a] = o->active_bbox.max[a];
        }
    }
}

/* The group's output grids, on the output's transform. */
static int vw__create_outs(vw__group *g, const vw_file *in, vw_error *err) {
    for (int q = 0; q < g->count; ++q) {
        char msg[VW_ERROR_MAX];
        if (!(g->out[q] = vw_out_grid_create(in, g->index[q])))
            return vw_fail(err, 1, "out of memory");
        if (g->new_transform &&
            vw_out_grid_set_transform(g->out[q], g->out_to_world, msg, sizeof msg))
            return vw_fail(err, 1, "grid \"%s\": %s", g->info[q]->name, msg);
    }
    if (g->want_map) {
        const char *key = VW_MAP_META_KEY, *text = VW_MAP_META_TEXT;
        char msg[VW_ERROR_MAX];
        if (!(g->map = vw_out_grid_create_vec3(in, g->index[0], g->map_name,
                                               VW_VEC_CONTRAVARIANT_RELATIVE, &key, &text, 1)))
            return vw_fail(err, 1, "out of memory");
        if (g->new_transform && vw_out_grid_set_transform(g->map, g->out_to_world, msg, sizeof msg))
            return vw_fail(err, 1, "map \"%s\": %s", g->map_name, msg);
    }
    return 0;
}

static int vw__warp_group(vw__group *g, const vw_file *in, const vw_scene *scene,
                          const vw_scene_box *box, const vw_warp_opts *opts, vw_warp_stats *stats,
                          uint64_t *digest, vw_error *err) {
    const vw_grid_info *first = g->info[0];
    vw_affine i2w = vw__affine_of(g->new_transform ? g->out_to_world : first->index_to_world),
              w2i = vw__affine_of(first->world_to_index);
    /* the fields' own approximations (aggregated far features) get a quarter of the
     * tolerance; the hierarchical interpolation the rest (all in output voxels) */
    double voxel =
        g->new_transform ? vw_transform_voxel_size(g->out_to_world) : first->voxel_size[0];
    vw_construct_ctx cctx = {.struct_size = sizeof cctx,
                             .voxel_size = voxel,
                             .time = opts->frame,
                             .exact = opts->exact,
                             .tolerance = 0.25 * opts->tolerance * voxel};
    int any = 0;
    for (int q = 0; q < g->count; ++q)
        any |= !g->info[q]->empty;
    if (!any) { /* nothing to warp: empty grids out (a "bbox" scene has no box to fit) */
        return vw__create_outs(g, in, err);
    }
    vw_stack stack;
    int rc = vw_stack_build_for(scene, &cctx, box, &stack, err);
    if (rc) return rc;
    if (vw_mapping_init(&g->mapping, &stack, &i2w, &w2i)) {
        vw_stack_free(&stack);
        return vw_fail(err, 1, "out of memory");
    }
    for (int i = 0; i < stack.count; ++i)
        stats->has_forward |= vw_stack_level_defined_forward(&stack.levels[i]);
    /* a new voxel size changes the band's width in voxels: rebuild it */
    g->band_scale = g->new_transform ? 0.0 : vw_band_scale(&g->mapping);
    for (int q = 0; q < g->count; ++q)
        g->level_set_scale[q] = g->band_scale > 0.0 &&
                                        g->info[q]->grid_class == VW_CLASS_LEVEL_SET &&
                                        g->info[q]->kind == VW_GRID_FLOAT && !g->plain[q]
                                    ? g->band_scale
                                    : 1.0;
    /* refuse first: the occupancy of a huge active tile alone can take seconds to build */
    rc = vw__estimate(g, opts, err);
    vw_ibox64 in_box = {{INT64_MAX, INT64_MAX, INT64_MAX}, {INT64_MIN, INT64_MIN, INT64_MIN}};
    for (int q = 0; q < g->count && !rc; ++q) {
        const vw_grid_info *info = g->info[q];
        if (vw_occupancy_build(&g->occ[q], &g->nano[q], info->active_bbox.min,
                               info->active_bbox.max, info->empty))
            rc = vw_fail(err, 1, "out of memory building the occupancy of grid \"%s\"", info->name);
        g->occ_ptr[q] = &g->occ[q];
        for (int a = 0; a < 3 && !info->empty; ++a) {
            if (info->active_bbox.min[a] < in_box.lo[a]) in_box.lo[a] = info->active_bbox.min[a];
            if (info->active_bbox.max[a] > in_box.hi[a]) in_box.hi[a] = info->active_bbox.max[a];
        }
    }
    g->clip = opts->clip_to_input;
    if (g->clip) vw__clip_box(g, in);
    int all_empty = in_box.lo[0] > in_box.hi[0];
    /* a leaf of slack beyond the stencil, so that real output never touches the border leaf */
    int margin = vw_sampler_radius(opts->sampler) + 3 + 8; /* + a staggered face's voxel */
    vw_ibox64 region = in_box;
    if (!rc && !all_empty && vw_output_region(&g->mapping, &in_box, margin, &region))
        rc = vw_fail(err, 1,
                     "grid \"%s\": the warped grid would lie entirely beyond output index "
                     "+-%.0e (OpenVDB's coordinates are 32-bit); check the scene's "
                     "translations against the voxel size",
                     first->name, VW_INDEX_LIMIT);
    for (int round = 0; !rc && !all_empty; ++round) {
        vw__set_blocks(g, &region, opts);
        /* in double: the product of three counts may not fit 64 bits before the check */
        double blocks =
            (double)g->blocks.count[0] * (double)g->blocks.count[1] * (double)g->blocks.count[2];
        if (blocks > VW_MAX_SEARCH_BLOCKS) {
            rc = vw_fail(err, 1,
                         "grid \"%s\": the output could reach index box (%lld, %lld, %lld) to "
                         "(%lld, %lld, %lld), %.2g voxels, more than voxwarp searches (%.2g): "
                         "the scene moves part of the volume very far",
                         first->name, (long long)region.lo[0], (long long)region.lo[1],
                         (long long)region.lo[2], (long long)region.hi[0], (long long)region.hi[1],
                         (long long)region.hi[2], blocks * VW_BLOCK * VW_BLOCK * VW_BLOCK,
                         VW_MAX_SEARCH_BLOCKS * VW_BLOCK * VW_BLOCK * VW_BLOCK);
            break;
        }
        if ((rc = vw__create_outs(g, in, err))) break;
        int64_t lo[3], hi[3];
        vw_warp_stats round_stats = {0};
        rc = vw__run_group(g, opts, &round_stats, lo, hi, err);
        stats->voxels_evaluated += round_stats.voxels_evaluated;
        stats->mapping_evaluations += round_stats.mapping_evaluations;
        stats->blocks += round_stats.blocks;
        stats->blocks_culled += round_stats.blocks_culled;
        stats->threads = round_stats.threads;
        stats->inverse_solves += round_stats.inverse_solves;
        stats->unresolved_voxels += round_stats.unresolved_voxels;
        stats->folded_voxels += round_stats.folded_voxels;
        stats->leaves_uniform += round_stats.leaves_uniform;
        stats->voxels_by_value += round_stats.voxels_by_value;
        if (round_stats.max_residual_voxels > stats->max_residual_voxels)
            stats->max_residual_voxels = round_stats.max_residual_voxels;
        /* Nothing active may touch the border layer of the processed blocks: if it does,
         * the region was too small (a strongly non-linear warp); grow it and redo. */
        int grow = 0;
        for (int a = 0; a < 3 && !rc && lo[a] <= hi[a]; ++a) {
            int64_t plo = g->blocks.lo[a], phi = plo + g->blocks.count[a] * VW_BLOCK - 1;
            int64_t ext = (phi - plo + 1) / 2 + VW_BLOCK, edge = (int64_t)VW_INDEX_LIMIT + margin;
            if (lo[a] <= plo && plo > -edge)
                region.lo[a] = plo - ext < -edge ? -edge : plo - ext, grow = 1;
            if (hi[a] >= phi && phi < edge)
                region.hi[a] = phi + ext > edge ? edge : phi + ext, grow = 1;
        }
        if (rc || !grow || round + 1 >= VW_REGION_ROUNDS) {
            stats->voxels_active_out += round_stats.voxels_active_out;
            break;
        }
        stats->region_growths++;
        for (int q = 0; q < g->count; ++q)
            vw_out_grid_free(g->out[q]), g->out[q] = NULL;
        vw_out_grid_free(g->map), g->map = NULL;
    }
    if (all_empty && !rc) rc = vw__create_outs(g, in, err);
    if (!rc) vw__digest_group(digest, g);
    vw_mapping_free(&g->mapping);
    vw_stack_free(&stack);
    return rc;
}

/* A grid whose class says level set but whose background is not a positive distance
 * (Mantaflow's phi_inflow, phi_outflow: background 0) cannot be finished as one. */
static int vw__level_set_impossible(const vw_grid_info *info) {
    return info->kind == VW_GRID_FLOAT && info->grid_class == VW_CLASS_LEVEL_SET &&
           !(info->background[0] > 0.0f && isfinite(info->background[0]));
}

/* Level sets get a band of the input's half width again (renormalised, or rebuilt through
 * a mesh: opts->levelset_finish) unless the warp is a rigid motion or a uniform growth
 * (band_scale, applied in the voxel loop): then the resampled band, its values scaled and
 * trimmed to the background, only needs its signs flood-filled (what OpenVDB's resamplers
 * do); any other warp scales distances unevenly. A level set that cannot be finished as
 * one is kept as the plain resampled grid, with a note: one odd grid must not sink a
 * whole cache. */
static int vw__finish(const vw_file *in, vw_out_grid *out, const vw_grid_info *info, int keeps_band,
                      int plain, int brick, const vw_warp_opts *opts, vw_finish_opts *fo,
                      vw_error *err) {
    *fo = (vw_finish_opts){1, info->grid_class == VW_CLASS_LEVEL_SET && !keeps_band, plain,
                           opts->levelset_finish};
    if (brick) return 0; /* vw_bricks_merge finishes the joined grid */
    char msg[VW_ERROR_MAX];
    if (!vw_out_grid_finish(out, fo, msg, sizeof msg)) return 0;
    if (info->grid_class != VW_CLASS_LEVEL_SET || plain)
        return vw_fail(err, 1, "%s: grid \"%s\": %s", vw_file_path(in), info->name, msg);
    vw_finish_opts as_plain = {1, 0, 1, VW_LEVELSET_RENORMALIZE};
    char again[VW_ERROR_MAX];
    if (vw_out_grid_finish(out, &as_plain, again, sizeof again))
        return vw_fail(err, 1, "%s: grid \"%s\": %s", vw_file_path(in), info->name, again);
    vw_notef(opts->note, opts->note_user,
             "%s: grid \"%s\" could not be finished as a level set (%s); warped as a plain grid",
             vw_file_path(in), info->name, msg);
    return 0;
}

/* "no grid named X; the file has a, b, c" */
static int vw__no_grid(const vw_file *in, const char *pattern, vw_error *err) {
    char names[VW_ERROR_MAX / 2];
    size_t len = 0;
    names[0] = '\0';
    int n = vw_file_grid_count(in);
    for (int k = 0; k < n && len + 1 < sizeof names; ++k) {
        int w = snprintf(names + len, sizeof names - len, "%s\"%s\"", k ? ", " : "",
                         vw_file_grid(in, k)->name);
        if (w < 0) break;
        len += (size_t)w;
    }
    if (len >= sizeof names) memcpy(names + sizeof names - 4, "...", 4);
    int wild = strpbrk(pattern, "*?[") != NULL;
    return vw_fail(err, 2, "%s: no grid %s \"%s\"; the file has %s", vw_file_path(in),
                   wild ? "matches" : "named", pattern, n ? names : "no grids");
}

/* Does opts give grid i an output transform of its own? */
static int vw__new_transform(const vw_file *in, int i, const vw_warp_opts *opts, double m[3][4]) {
    return opts->out_transform && opts->out_transform(opts->out_transform_user, in, i, m) &&
           memcmp(m, vw_file_grid(in, i)->index_to_world, sizeof(double[3][4])) != 0;
}

/* How many groups (distinct transforms among the grids warped) the file makes. */
static int vw__count_groups(const vw_file *in, const vw_warp_opts *opts) {
    int n = vw_file_grid_count(in), groups = 0;
    for (int i = 0; i < n; ++i) {
        const vw_grid_info *a = vw_file_grid(in, i);
        if (a->kind == VW_GRID_OTHER || !vw__selected(opts, a->name)) continue;
        int first = 1;
        for (int k = 0; k < i && first; ++k) {
            const vw_grid_info *b = vw_file_grid(in, k);
            first = !(b->kind != VW_GRID_OTHER && vw__selected(opts, b->name) &&
                      vw__same_transform(a, b));
        }
        groups += first;
    }
    return groups;
}

static int vw__any_new_transform(const vw_file *in, const vw_warp_opts *opts) {
    double m[3][4];
    for (int i = 0; i < vw_file_grid_count(in); ++i)
        if (vw_file_grid(in, i)->kind != VW_GRID_OTHER &&
            vw__selected(opts, vw_file_grid(in, i)->name) && vw__new_transform(in, i, opts, m))
            return 1;
    return 0;
}

/* The world bbox of the active voxels of every grid to be warped ("space": "bbox"):
 * the voxels' cells, [min − ½, max + ½] in index space, mapped to world. */
static void vw__selected_box(const vw_file *in, const vw_warp_opts *opts, vw_scene_box *box) {
    for (int q = 0; q < 3; ++q)
        box->lo[q] = INFINITY, box->hi[q] = -INFINITY;
    for (int i = 0; i < vw_file_grid_count(in); ++i) {
        const vw_grid_info *info = vw_file_grid(in, i);
        if (info->empty || info->kind == VW_GRID_OTHER || !vw__selected(opts, info->name)) continue;
        vw_affine i2w = vw__affine_of(info->index_to_world);
        for (int c = 0; c < 8; ++c) {
            double p[3], w[3];
            for (int q = 0; q < 3; ++q)
                p[q] = ((c >> q) & 1) ? info->active_bbox.max[q] + 0.5
                                      : info->active_bbox.min[q] - 0.5;
            vw_affine_apply(&i2w, p, w);
            for (int q = 0; q < 3; ++q)
                box->lo[q] = fmin(box->lo[q], w[q]), box->hi[q] = fmax(box->hi[q], w[q]);
        }
    }
}

int vw_warp_check_grids(const vw_file *in, const vw_warp_opts *opts, vw_error *err) {
    int n = vw_file_grid_count(in);
    if (opts->brick_count < 0 ||
        (opts->brick_count > 0 && (opts->brick_index < 1 || opts->brick_index > opts->brick_count)))
        return vw_fail(err, 2, "brick %d/%d: expected K/N with 1 <= K <= N", opts->brick_index,
                       opts->brick_count);
    for (int i = 0; i < opts->grid_count; ++i) {
        int found = 0;
        for (int k = 0; k < n && !found; ++k)
            found = strcmp(vw_file_grid(in, k)->name, opts->grids[i]) == 0 ||
                    fnmatch(opts->grids[i], vw_file_grid(in, k)->name, 0) == 0;
        if (!found) return vw__no_grid(in, opts->grids[i], err);
    }
    return 0;
}

void vw_warp_box(const vw_file *in, const vw_warp_opts *opts, vw_scene_box *box) {
    vw__selected_box(in, opts, box);
}

/* `release` is `in` or NULL (vw_warp_file_releasing_input). */
static int vw__warp_file(const vw_file *in, vw_file *release, const vw_scene *scene,
                         const vw_warp_opts *opts, vw_warp_result *result, vw_error *err) {
    memset(result, 0, sizeof *result);
    int n = vw_file_grid_count(in);
    if (vw_warp_check_grids(in, opts, err)) return err->code;
    result->fingerprint = vw__digest_opts(opts);
    if (vw_scene_is_identity(scene) && !vw__any_new_transform(in, opts) && !opts->map)
        return 0; /* moves nothing: every grid is written unchanged (contract) */
    int groups = opts->map ? vw__count_groups(in, opts) : 0;
    vw_scene_box box;
    vw__selected_box(in, opts, &box);
    result->outs = calloc((size_t)(n ? n : 1), sizeof *result->outs);
    result->finish = calloc((size_t)(n ? n : 1), sizeof *result->finish);
    result->maps = calloc((size_t)(n ? n : 1), sizeof *result->maps);
    uint8_t *done = calloc((size_t)(n ? n : 1), 1);
    vw__group *g = calloc(1, sizeof *g);
    int rc = (!result->outs || !result->finish || !result->maps || !done || !g)
                 ? vw_fail(err, 1, "out of memory")
                 : 0;
    for (int i = 0; i < n && !rc; ++i) {
        const vw_grid_info *info = vw_file_grid(in, i);
        if (done[i] || info->kind == VW_GRID_OTHER || !vw__selected(opts, info->name)) continue;
        memset(g, 0, sizeof *g);
        for (int k = i; k < n && g->count < VW_MAX_GROUP && !rc; ++k) {
            const vw_grid_info *o = vw_file_grid(in, k);
            char msg[VW_ERROR_MAX];
            if (done[k] || o->kind == VW_GRID_OTHER || !vw__selected(opts, o->name) ||
                !vw__same_transform(info, o))
                continue;
            if (!o->linear_transform)
                rc = vw_fail(err, 1,
                             "%s: grid \"%s\" has a frustum (non-linear) transform, which voxwarp "
                             "does not warp",
                             vw_file_path(in), o->name);
            else if (vw_grid_load(o, msg, sizeof msg))
                rc = vw_fail(err, 1, "%s: %s", vw_file_path(in), msg);
            else if (vw_nano_grid_init(&g->nano[g->count], o->nano_data, o->nano_bytes))
                rc = vw_fail(err, 1, "%s: grid \"%s\": unreadable volume data", vw_file_path(in),
                             o->name);
            int q = g->count++;
            g->index[q] = k;
            g->info[q] = o;
            if (o->kind == VW_GRID_VEC3F && opts->vectors == VW_VECTORS_TRANSFORM) {
                switch (vw_warp_vector_type(opts, o, NULL)) {
                case VW_VEC_COVARIANT:
                    g->transform_vectors[q] = 2;
                    break;
                case VW_VEC_COVARIANT_NORMALIZE:
                    g->transform_vectors[q] = 3;
                    break;
                case VW_VEC_CONTRAVARIANT_RELATIVE:
                case VW_VEC_CONTRAVARIANT_ABSOLUTE:
                    g->transform_vectors[q] = 1;
                    break;
                default:
                    break;
                }
            }
            g->plain[q] = vw__level_set_impossible(o);
            g->scale_density[q] = opts->conserve_mass && o->kind == VW_GRID_FLOAT &&
                                  o->grid_class != VW_CLASS_LEVEL_SET;
            g->sample_flags[q] =
                o->kind == VW_GRID_FLOAT && o->grid_class != VW_CLASS_LEVEL_SET && !g->plain[q]
                    ? VW_SAMPLE_CLAMP
                    : 0;
            g->staggered[q] = o->kind == VW_GRID_VEC3F && o->grid_class == VW_CLASS_STAGGERED;
            if (g->plain[q])
                vw_notef(opts->note, opts->note_user,
                         "%s: grid \"%s\" is a level set with background %g, not a positive "
                         "distance; warped as a plain grid",
                         vw_file_path(in), o->name, (double)o->background[0]);
            done[k] = 1;
        }
        g->new_transform = vw__new_transform(in, g->index[0], opts, g->out_to_world);
        if ((g->want_map = opts->map))
            snprintf(g->map_name, sizeof g->map_name, groups > 1 ? "%s_%s" : "%s", VW_MAP_GRID_NAME,
                     g->info[0]->name);
        if (!rc)
            rc =
                vw__warp_group(g, in, scene, &box, opts, &result->stats, &result->fingerprint, err);
        vw__group_free(g); /* the group's occupancy and mapping: the finish needs neither */
        for (int q = 0; q < g->count && release && !rc; ++q)
            if (g->out[q]) vw_file_release_grid_data(release, g->index[q]);
        for (int q = 0; q < g->count; ++q) {
            if (!g->out[q]) continue;
            if (!rc)
                rc = vw__finish(in, g->out[q], g->info[q], g->band_scale > 0.0, g->plain[q],
                                opts->brick_count > 0, opts, &result->finish[result->count], err);
            result->outs[result->count++] = g->out[q];
        }
        if (g->map) {
            vw_finish_opts lossless = {.prune = 1};
            char msg[VW_ERROR_MAX];
            if (!rc && vw_out_grid_finish(g->map, &lossless, msg, sizeof msg))
                rc = vw_fail(err, 1, "map \"%s\": %s", g->map_name, msg);
            result->maps[result->map_count++] = g->map;
        }
    }
    free(done);
    free(g);
    if (rc) {
        vw_warp_result_free(result);
        return rc;
    }
    result->stats.voxels_active_out = 0;
    for (int i = 0; i < result->count; ++i)
        result->stats.voxels_active_out += vw_out_grid_active_voxels(result->outs[i]);
    return 0;
}

int vw_warp_file(const vw_file *in, const vw_scene *scene, const vw_warp_opts *opts,
                 vw_warp_result *result, vw_error *err) {
    return vw__warp_file(in, NULL, scene, opts, result, err);
}

int vw_warp_file_releasing_input(vw_file *in, const vw_scene *scene, const vw_warp_opts *opts,
                                 vw_warp_result *result, vw_error *err) {
    return vw__warp_file(in, in, scene, opts, result, err);
}

void vw_warp_result_free(vw_warp_result *r) {
    for (int i = 0; i < r->count; ++i)
        vw_out_grid_free(r->outs[i]);
    for (int i = 0; i < r->map_count; ++i)
        vw_out_grid_free(r->maps[i]);
    free(r->maps);
    free(r->outs);
    free(r->finish);
    memset(r, 0, sizeof *r);
}
