/* One warp from file to file: the pipeline that the command's warp, batch and demo and the
 * library's voxwarp_warp_files share. */
#include "lib/pipeline.h"

#include "vw_volume.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

double vw_pipeline_now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

void vw_pipeline_notes(const vw_file *in, const vw_warp_opts *o, const vw_pipeline_hooks *h) {
    if (!h || !h->note) return;
    for (int i = 0; i < vw_file_grid_count(in); ++i) {
        const vw_grid_info *g = vw_file_grid(in, i);
        if (g->kind == VW_GRID_OTHER) {
            vw_notef(h->note, h->user,
                     "%s: grid \"%s\" (%s) is not float or vec3; copied through unchanged",
                     vw_file_path(in), g->name, g->type_name);
            continue;
        }
        if (!vw_warp_selects(o, g->name) || g->kind != VW_GRID_VEC3F) continue;
        /* vec3 grids: say which are turned by the warp and which only resampled, and why */
        const char *why = "";
        vw_vector_type t = vw_warp_vector_type(o, g, &why);
        if (o->vectors == VW_VECTORS_SAMPLE)
            vw_notef(h->note, h->user,
                     "%s: vec3 grid \"%s\" resampled, not turned (--vectors sample)",
                     vw_file_path(in), g->name);
        else if (t == VW_VEC_INVARIANT)
            vw_notef(h->note, h->user,
                     "%s: vec3 grid \"%s\" resampled, not turned by the warp: invariant (%s); "
                     "--vector-type %s=contravariant-relative turns it as a velocity",
                     vw_file_path(in), g->name, why, g->name);
        else if (!g->vector_type_declared || o->vector_count)
            vw_notef(h->note, h->user, "%s: vec3 grid \"%s\" turned by the warp as %s (%s)",
                     vw_file_path(in), g->name, vw_vector_type_name(t), why);
    }
}

static int vw__cancelled(const vw_warp_opts *o) {
    return o->cancel && *o->cancel;
}

static voxwarp_result_t vw__interrupted(const char *out_path, vw_error *err) {
    vw_fail(err, 1, "interrupted; %s not written", out_path);
    return VOXWARP_ERR_INTERRUPTED;
}

voxwarp_result_t vw_result_of_warp(const vw_error *err) {
    return err->code == 2 ? VOXWARP_ERR_BAD_REQUEST : VOXWARP_ERR_WARP;
}

voxwarp_result_t vw_pipeline_write(const char *out_path, const vw_file *in, const vw_warp_result *r,
                                   const vw_warp_opts *o, vw_error *err) {
    char msg[VW_ERROR_MAX];
    if (o->map && r->map_count == 0) {
        vw_fail(err, 2, "%s: no float or vec3 grid to map", vw_file_path(in));
        return VOXWARP_ERR_BAD_REQUEST;
    }
    int rc = o->map ? vw_file_write_only(out_path, in, r->maps, r->map_count, msg, sizeof msg)
             : o->brick_count > 0
                 ? vw_file_write_brick(out_path, in, r->outs, r->finish, r->count, o->brick_index,
                                       o->brick_count, r->fingerprint, msg, sizeof msg)
                 : vw_file_write(out_path, in, r->outs, r->count, msg, sizeof msg);
    if (!rc) return VOXWARP_OK;
    vw_fail(err, 1, "%s", msg);
    return VOXWARP_ERR_WRITE;
}

voxwarp_result_t vw_pipeline_warp(const vw_scene *scene, const char *in_path, const char *out_path,
                                  const vw_warp_opts *o, const vw_pipeline_hooks *hooks,
                                  vw_warp_stats *stats, vw_run_times *times, vw_error *err) {
    vw_run_times t = {0};
    double t0 = vw_pipeline_now();
    memset(stats, 0, sizeof *stats);
    if (vw_check_output_path(out_path, err)) return VOXWARP_ERR_WRITE;
    for (int i = 0; hooks && i < hooks->extra_output_count; ++i)
        if (vw_check_output_path(hooks->extra_outputs[i], err)) return VOXWARP_ERR_WRITE;
    vw_file *in = NULL;
    char msg[VW_ERROR_MAX];
    if (vw_file_open(in_path, &in, msg, sizeof msg)) {
        vw_fail(err, 1, "%s", msg);
        return vw__cancelled(o) ? vw__interrupted(out_path, err) : VOXWARP_ERR_READ;
    }
    if (vw_warp_check_grids(in, o, err)) { /* before any note: one line */
        vw_file_close(in);
        return VOXWARP_ERR_BAD_REQUEST;
    }
    vw_pipeline_notes(in, o, hooks);
    t.read = vw_pipeline_now() - t0;

    vw_warp_result r;
    double t1 = vw_pipeline_now();
    voxwarp_result_t res = VOXWARP_OK;
    if (vw_warp_file_releasing_input(in, scene, o, &r, err)) { /* only the outputs are written */
        res = vw__cancelled(o) ? vw__interrupted(out_path, err) : vw_result_of_warp(err);
        vw_file_close(in);
        return res;
    }
    t.warp = vw_pipeline_now() - t1;
    double t2 = vw_pipeline_now();
    if (vw__cancelled(o))
        res = vw__interrupted(out_path, err);
    else
        res = vw_pipeline_write(out_path, in, &r, o, err);
    /* a signal during the write: the handler removed the temporary, so the write failed */
    if (res && vw__cancelled(o)) res = vw__interrupted(out_path, err);
    t.write = vw_pipeline_now() - t2;
    t.total = vw_pipeline_now() - t0;
    *stats = r.stats;
    if (times) *times = t;
    vw_warp_result_free(&r);
    vw_file_close(in);
    return res;
}
