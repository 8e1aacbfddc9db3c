/* One warp from file to file for warp, demo and batch: the library's pipeline
 * (src/lib/pipeline.c) with the command's progress bar, notes, --stats and --preview. */
#include "cli/cli.h"

#include "cli/run.h"
#include "preview/preview.h"
#include "cli/save_tets.h"
#include "vw_volume.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>

static void vw__note(void *user, const char *line) {
    vw_cli_note(*(const int *)user, "%s", line);
}

/* Input and output side by side, looking along z (the output is read back). */
static int vw__preview(const char *in_path, const char *out_path, const char *picture,
                       vw_error *err) {
    vw_file *in = NULL, *out = NULL;
    char msg[VW_ERROR_MAX];
    if (vw_file_open(in_path, &in, msg, sizeof msg) ||
        vw_file_open(out_path, &out, msg, sizeof msg)) {
        vw_file_close(in);
        return vw_fail(err, 1, "%s", msg);
    }
    size_t n = strlen(picture);
    int png = n > 4 && strcmp(picture + n - 4, ".png") == 0;
    vw_preview_opts po = vw_preview_opts_default();
    int rc = vw_preview_pair(in, out, &po, png ? NULL : picture, png ? picture : NULL, err);
    vw_file_close(out);
    vw_file_close(in);
    return rc;
}

int vw_cli_warp_scene(const vw_scene *scene, const char *in_path, const char *out_path,
                      const vw_common_opts *o, vw_error *err) {
    if (o->save_tets) { /* a prefix that names no folder we can write to fails here */
        char names[4][4096];
        if (vw_cage_save_paths(scene, o->save_tets, 0, names) < 0)
            return vw_fail(err, 2, "--save-tets: the scene has no \"tets\" or \"mesh\" warp");
        if (vw_cli_check_output(names[0], err)) return err->code;
    }
    vw_progress bar;
    vw_progress_init(&bar, "warping", o->quiet);
    vw_warp_opts wo = o->warp;
    wo.cancel = &vw_cli_interrupted;
    wo.progress = vw_progress_update;
    wo.progress_user = &bar;
    const char *extra[2];
    int n_extra = 0;
    if (o->stats_path) extra[n_extra++] = o->stats_path;
    if (o->preview_path) extra[n_extra++] = o->preview_path;
    vw_pipeline_hooks hooks = {vw__note, (void *)&o->quiet, extra, n_extra};
    vw_warp_stats stats;
    vw_run_times t;
    voxwarp_result_t res = vw_pipeline_warp(scene, in_path, out_path, &wo, &hooks, &stats, &t, err);
    vw_progress_end(&bar);
    if (res == VOXWARP_ERR_INTERRUPTED)
        return vw_fail(err, 1, "interrupted by %s; %s not written",
                       vw_cli_interrupted == SIGTERM ? "SIGTERM" : "SIGINT", out_path);
    if (res) return err->code;
    int rc = 0;
    if (o->stats_path) rc = vw_cli_write_stats(o->stats_path, &stats, &t, err);
    if (!rc && o->preview_path) rc = vw__preview(in_path, out_path, o->preview_path, err);
    if (!rc && o->save_tets) rc = vw_cage_save(scene, o->save_tets, err);
    return rc;
}
