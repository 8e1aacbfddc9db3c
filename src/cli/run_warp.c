/* One warp from file to file: the pipeline that warp, demo and batch share. */
#include "cli/cli.h"

#include "cli/run.h"
#include "preview/preview.h"
#include "warps/cage_save.h"
#include "vw_volume.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>

static void vw__notes(const vw_file *in, const vw_common_opts *o) {
    for (int i = 0; i < vw_file_grid_count(in); ++i) {
        const vw_grid_info *g = vw_file_grid(in, i);
        if (g->kind == VW_GRID_OTHER)
            vw_cli_note(o->quiet,
                        "%s: grid \"%s\" (%s) is not float or vec3; copied through unchanged",
                        vw_file_path(in), g->name, g->type_name);
    }
}

/* Input and output side by side, looking along z (the output is read back). */
static int vw__preview(const vw_file *in, const char *out_path, const char *picture,
                       vw_error *err) {
    vw_file *out = NULL;
    char msg[VW_ERROR_MAX];
    if (vw_file_open(out_path, &out, msg, sizeof msg)) return vw_fail(err, 1, "%s", msg);
    size_t n = strlen(picture);
    int png = n > 4 && strcmp(picture + n - 4, ".png") == 0;
    vw_preview_opts po = vw_preview_opts_default();
    int rc = vw_preview_pair(in, out, &po, png ? NULL : picture, png ? picture : NULL, err);
    vw_file_close(out);
    return rc;
}

static int vw__interrupted(const char *out_path, vw_error *err) {
    return vw_fail(err, 1, "interrupted by %s; %s not written",
                   vw_cli_interrupted == SIGTERM ? "SIGTERM" : "SIGINT", out_path);
}

int vw_cli_warp_scene(const vw_scene *scene, const char *in_path, const char *out_path,
                      const vw_common_opts *o, vw_error *err) {
    vw_run_times t = {0};
    double t0 = vw_cli_now();
    if (vw_cli_check_output(out_path, err)) return err->code;
    if (o->stats_path && vw_cli_check_output(o->stats_path, err)) return err->code;
    if (o->preview_path && vw_cli_check_output(o->preview_path, err)) return err->code;
    if (o->save_tets) { /* a prefix that names no folder we can write to fails here */
        char names[4][4096];
        if (vw_cage_save_paths(scene, o->save_tets, 0, names) < 0)
            return vw_fail(err, 2, "--save-tets: the scene has no \"tets\" or \"mesh\" warp");
        if (vw_cli_check_output(names[0], err)) return err->code;
    }
    vw_file *in = NULL;
    char msg[VW_ERROR_MAX];
    if (vw_file_open(in_path, &in, msg, sizeof msg)) return vw_fail(err, 1, "%s", msg);
    vw__notes(in, o);
    t.read = vw_cli_now() - t0;

    vw_progress bar;
    vw_progress_init(&bar, "warping", o->quiet);
    vw_warp_opts wo = o->warp;
    wo.cancel = &vw_cli_interrupted;
    wo.progress = vw_progress_update;
    wo.progress_user = &bar;
    vw_warp_result r;
    double t1 = vw_cli_now();
    int rc = vw_warp_file(in, scene, &wo, &r, err);
    vw_progress_end(&bar);
    t.warp = vw_cli_now() - t1;
    if (rc) {
        vw_file_close(in);
        return vw_cli_interrupted ? vw__interrupted(out_path, err) : rc;
    }
    double t2 = vw_cli_now();
    if (vw_cli_interrupted)
        rc = vw__interrupted(out_path, err);
    else if (vw_file_write(out_path, in, r.outs, r.count, msg, sizeof msg))
        rc = vw_fail(err, 1, "%s", msg);
    t.write = vw_cli_now() - t2;
    t.total = vw_cli_now() - t0;
    if (!rc && o->stats_path) rc = vw_cli_write_stats(o->stats_path, &r.stats, &t, err);
    if (!rc && o->preview_path) rc = vw__preview(in, out_path, o->preview_path, err);
    if (!rc && o->save_tets) rc = vw_cage_save(scene, o->save_tets, err);
    vw_warp_result_free(&r);
    vw_file_close(in);
    /* a signal during the write: the handler removed the temporary, so the write failed */
    return rc && vw_cli_interrupted ? vw__interrupted(out_path, err) : rc;
}
