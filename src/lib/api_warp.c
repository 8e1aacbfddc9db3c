/* Public API: warps (volume to volume, file to file), statistics, bricks, pictures. */
#include "lib/api_internal.h"

#include "preview/preview.h"

#include <signal.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

/* opts->cancel is handed to the engine as its sig_atomic_t flag. */
_Static_assert(_Generic((sig_atomic_t)0, int : 1, default : 0), "sig_atomic_t must be int");

void voxwarp_warp_options_init(voxwarp_warp_options_t *opts) {
    if (!opts) return;
    memset(opts, 0, sizeof *opts);
    opts->struct_size = sizeof *opts;
    opts->sampler = VOXWARP_SAMPLER_LINEAR;
    opts->tolerance = 0.1;
}

voxwarp_result_t vw_api_warp_opts(const voxwarp_warp_options_t *opts, vw_warp_opts *wo,
                                  voxwarp_warp_options_t *o) {
    voxwarp_warp_options_init(o);
    if (opts) {
        if (opts->struct_size < offsetof(voxwarp_warp_options_t, sampler))
            return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT,
                                "warp options: struct_size is not set (voxwarp_warp_options_init)");
        memcpy(o, opts, opts->struct_size < sizeof *o ? opts->struct_size : sizeof *o);
    }
    if (o->sampler < VOXWARP_SAMPLER_POINT || o->sampler > VOXWARP_SAMPLER_QUADRATIC)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT,
                            "sampler: expected point, linear or quadratic (0, 1, 2), got %d",
                            (int)o->sampler);
    if (!o->exact && !(o->tolerance > 0.0))
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT,
                            "tolerance must be > 0 (use exact for no approximation)");
    if (o->threads < 0 || o->threads > 1024)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "threads: expected 0..1024, got %d",
                            o->threads);
    if (o->grid_count < 0 || (o->grid_count > 0 && !o->grids))
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "grids: %d names but no array",
                            o->grid_count);
    for (int i = 0; i < o->grid_count; ++i)
        if (!o->grids[i]) return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "grids[%d] is NULL", i);
    if (o->brick_count < 0 || o->brick_count > 65536 ||
        (o->brick_count > 0 && (o->brick_index < 1 || o->brick_index > o->brick_count)) ||
        (o->brick_count == 0 && o->brick_index != 0))
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT,
                            "brick %d/%d: expected K/N with 1 <= K <= N <= 65536", o->brick_index,
                            o->brick_count);
    if (o->levelset_finish != VOXWARP_LEVELSET_RENORMALIZE &&
        o->levelset_finish != VOXWARP_LEVELSET_REBUILD)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT,
                            "levelset_finish: expected VOXWARP_LEVELSET_RENORMALIZE or "
                            "VOXWARP_LEVELSET_REBUILD (0, 1), got %d",
                            o->levelset_finish);
    *wo = vw_warp_opts_default();
    wo->sampler = (vw_sampler_kind)o->sampler;
    wo->tolerance = o->tolerance;
    wo->exact = o->exact != 0;
    wo->threads = o->threads;
    wo->vectors = o->sample_vectors ? VW_VECTORS_SAMPLE : VW_VECTORS_TRANSFORM;
    wo->conserve_mass = o->conserve_mass != 0;
    wo->grids = o->grids;
    wo->grid_count = o->grid_count;
    wo->frame = o->frame;
    wo->max_voxels = o->max_voxels;
    wo->max_memory = o->max_memory;
    wo->brick_index = o->brick_index;
    wo->brick_count = o->brick_count;
    wo->cancel = (volatile sig_atomic_t *)o->cancel; /* only read */
    wo->progress = o->progress;
    wo->progress_user = o->user;
    wo->levelset_finish = o->levelset_finish == VOXWARP_LEVELSET_REBUILD ? VW_LEVELSET_REBUILD
                                                                         : VW_LEVELSET_RENORMALIZE;
    wo->clip_to_input = o->clip_to_input != 0;
    return VOXWARP_OK;
}

void vw_api_stats(const vw_warp_stats *s, const vw_run_times *t, voxwarp_stats_t *out) {
    if (!out || out->struct_size == 0) return;
    voxwarp_stats_t full;
    memset(&full, 0, sizeof full);
    full.struct_size = out->struct_size;
    full.voxels_evaluated = s->voxels_evaluated;
    full.voxels_active_out = s->voxels_active_out;
    full.mapping_evaluations = s->mapping_evaluations;
    full.blocks = s->blocks;
    full.blocks_culled = s->blocks_culled;
    full.threads = s->threads;
    full.region_growths = s->region_growths;
    full.seconds_read = t->read;
    full.seconds_warp = t->warp;
    full.seconds_write = t->write;
    full.seconds_total = t->total;
    full.has_inverse = s->has_forward;
    full.inverse_solves = s->inverse_solves;
    full.unresolved_voxels = s->unresolved_voxels;
    full.folded_voxels = s->folded_voxels;
    full.max_residual_voxels = s->max_residual_voxels;
    full.leaves_uniform = s->leaves_uniform;
    full.voxels_by_value = s->voxels_by_value;
    memcpy(out, &full, out->struct_size < sizeof full ? out->struct_size : sizeof full);
}

/* The fields of voxwarp_stats_t up to max_residual_voxels: what a caller built against
 * the first header fills; fields after it are read where the caller's size reaches. */
#define VW__STATS_FIRST_SIZE (offsetof(voxwarp_stats_t, max_residual_voxels) + sizeof(double))

voxwarp_result_t voxwarp_stats_json(const voxwarp_stats_t *stats, char **json) {
    if (json) *json = NULL;
    if (!stats || !json || stats->struct_size < VW__STATS_FIRST_SIZE)
        return vw_api_failf(
            VOXWARP_ERR_INVALID_ARGUMENT,
            "voxwarp_stats_json: no statistics (struct_size too small) or no output");
    vw_warp_stats s = {stats->voxels_evaluated,
                       stats->voxels_active_out,
                       stats->mapping_evaluations,
                       stats->blocks,
                       stats->blocks_culled,
                       stats->threads,
                       stats->region_growths,
                       stats->has_inverse,
                       stats->inverse_solves,
                       stats->unresolved_voxels,
                       stats->folded_voxels,
                       stats->max_residual_voxels,
                       0,
                       0};
    if (stats->struct_size >= offsetof(voxwarp_stats_t, leaves_uniform) + sizeof(uint64_t))
        s.leaves_uniform = stats->leaves_uniform;
    if (stats->struct_size >= offsetof(voxwarp_stats_t, voxels_by_value) + sizeof(uint64_t))
        s.voxels_by_value = stats->voxels_by_value;
    vw_run_times t = {stats->seconds_read, stats->seconds_warp, stats->seconds_write,
                      stats->seconds_total};
    *json = vw_stats_json(&s, &t);
    return *json ? VOXWARP_OK
                 : vw_api_failf(VOXWARP_ERR_OUT_OF_MEMORY, "out of memory for the statistics");
}

static void vw__note(void *user, const char *line) {
    const voxwarp_warp_options_t *o = user;
    if (o->note) o->note(o->user, line);
}

/* voxwarp_warp_files and voxwarp_map_files: the command's pipeline, file to file. */
static voxwarp_result_t vw__files(const char *fn, voxwarp_scene_t scene, const char *in_path,
                                  const char *out_path, const voxwarp_warp_options_t *opts,
                                  voxwarp_stats_t *stats, int map) {
    if (!scene || !in_path || !out_path)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "%s: no %s given", fn,
                            !scene     ? "scene"
                            : !in_path ? "input path"
                                       : "output path");
    voxwarp_warp_options_t o;
    vw_warp_opts wo;
    voxwarp_result_t res = vw_api_warp_opts(opts, &wo, &o);
    if (res) return res;
    if (map && wo.brick_count > 0)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "%s: a map has no bricks", fn);
    wo.map = map;
    vw_scene tmp;
    const vw_scene *sc;
    int owned;
    if ((res = vw_api_scene_at(scene, o.frame, &tmp, &sc, &owned))) return res;
    vw_pipeline_hooks hooks = {vw__note, &o, NULL, 0};
    vw_warp_stats s;
    vw_run_times t = {0};
    vw_error err = {0};
    res = vw_pipeline_warp(sc, in_path, out_path, &wo, &hooks, &s, &t, &err);
    if (owned) vw_scene_free(&tmp);
    if (res) return vw_api_fail(res, &err);
    vw_api_stats(&s, &t, stats);
    return VOXWARP_OK;
}

voxwarp_result_t voxwarp_warp_files(voxwarp_scene_t scene, const char *in_path,
                                    const char *out_path, const voxwarp_warp_options_t *opts,
                                    voxwarp_stats_t *stats) {
    return vw__files("voxwarp_warp_files", scene, in_path, out_path, opts, stats, 0);
}

voxwarp_result_t voxwarp_map_files(voxwarp_scene_t scene, const char *in_path, const char *map_path,
                                   const voxwarp_warp_options_t *opts, voxwarp_stats_t *stats) {
    return vw__files("voxwarp_map_files", scene, in_path, map_path, opts, stats, 1);
}

voxwarp_result_t voxwarp_warp(voxwarp_scene_t scene, voxwarp_volume_t in,
                              const voxwarp_warp_options_t *opts, voxwarp_volume_t *out,
                              voxwarp_stats_t *stats) {
    if (out) *out = NULL;
    if (!scene || !in || !out)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "voxwarp_warp: no %s given",
                            !scene ? "scene"
                            : !in  ? "input volume"
                                   : "output handle");
    if (!in->file)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT,
                            "voxwarp_warp: the input is itself a warp's result; write it and "
                            "open the file to warp it again");
    voxwarp_warp_options_t o;
    vw_warp_opts wo;
    voxwarp_result_t res = vw_api_warp_opts(opts, &wo, &o);
    if (res) return res;
    vw_scene tmp;
    const vw_scene *sc;
    int owned;
    if ((res = vw_api_scene_at(scene, o.frame, &tmp, &sc, &owned))) return res;
    voxwarp_volume_t v = calloc(1, sizeof *v);
    if (!v) {
        if (owned) vw_scene_free(&tmp);
        return vw_api_failf(VOXWARP_ERR_OUT_OF_MEMORY, "out of memory");
    }
    vw_pipeline_hooks hooks = {vw__note, &o, NULL, 0};
    vw_pipeline_notes(in->file, &wo, &hooks);
    vw_error err = {0};
    double t0 = vw_pipeline_now();
    int rc = vw_warp_file(in->file, sc, &wo, &v->result, &err);
    vw_run_times t = {0, vw_pipeline_now() - t0, 0, 0};
    t.total = t.warp;
    if (owned) vw_scene_free(&tmp);
    if (rc) {
        free(v);
        if (o.cancel && *o.cancel) {
            vw_fail(&err, 1, "interrupted");
            return vw_api_fail(VOXWARP_ERR_INTERRUPTED, &err);
        }
        return vw_api_fail(vw_result_of_warp(&err), &err);
    }
    atomic_init(&v->refs, 1);
    atomic_fetch_add(&in->refs, 1);
    v->source = in;
    v->brick_index = o.brick_index;
    v->brick_count = o.brick_count;
    vw_api_stats(&v->result.stats, &t, stats);
    *out = v;
    return VOXWARP_OK;
}

voxwarp_result_t voxwarp_merge(const char *out_path, const char *const *part_paths,
                               int part_count) {
    if (!out_path || !part_paths || part_count < 1)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "voxwarp_merge: no %s given",
                            out_path ? "parts" : "output path");
    vw_error err = {0};
    if (vw_check_output_path(out_path, &err)) return vw_api_fail(VOXWARP_ERR_WRITE, &err);
    int rc = vw_bricks_merge(out_path, part_paths, part_count, err.message, sizeof err.message);
    if (!rc) return VOXWARP_OK;
    return vw_api_fail(rc == 2   ? VOXWARP_ERR_BAD_PARTS
                       : rc == 3 ? VOXWARP_ERR_READ
                                 : VOXWARP_ERR_WRITE,
                       &err);
}

void voxwarp_preview_options_init(voxwarp_preview_options_t *opts) {
    if (!opts) return;
    vw_preview_opts d = vw_preview_opts_default();
    memset(opts, 0, sizeof *opts);
    opts->struct_size = sizeof *opts;
    opts->axis = d.axis;
    opts->density_scale = d.density_scale;
}

voxwarp_result_t voxwarp_preview_file(const char *in_path, const char *out_path,
                                      const voxwarp_preview_options_t *opts) {
    if (!in_path || !out_path)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "voxwarp_preview_file: no %s path given",
                            in_path ? "output" : "input");
    voxwarp_preview_options_t o;
    voxwarp_preview_options_init(&o);
    if (opts) {
        if (opts->struct_size < offsetof(voxwarp_preview_options_t, grid))
            return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT,
                                "preview options: struct_size is not set");
        memcpy(&o, opts, opts->struct_size < sizeof o ? opts->struct_size : sizeof o);
    }
    vw_preview_opts po = vw_preview_opts_default();
    po.grid = o.grid;
    po.axis = o.axis;
    po.has_slice = o.has_slice;
    po.slice = o.slice;
    po.density_scale = o.density_scale;
    vw_error err = {0};
    if (vw_check_output_path(out_path, &err)) return vw_api_fail(VOXWARP_ERR_WRITE, &err);
    vw_file *f = NULL;
    if (vw_file_open(in_path, &f, err.message, sizeof err.message))
        return vw_api_fail(VOXWARP_ERR_READ, &err);
    size_t n = strlen(out_path);
    int png = n > 4 && strcmp(out_path + n - 4, ".png") == 0;
    int rc = vw_preview_file(f, &po, png ? NULL : out_path, png ? out_path : NULL, &err);
    vw_file_close(f);
    if (!rc) return VOXWARP_OK;
    return vw_api_fail(err.code == 2 ? VOXWARP_ERR_BAD_REQUEST : VOXWARP_ERR_WRITE, &err);
}
