/* One warp from file to file for warp, demo and batch: the library's pipeline
 * (src/lib/pipeline.c) with the command's progress bar, notes, --stats and --preview (the
 * scene's features drawn over the pictures). */
#include "cli/cli.h"

#include "cli/run.h"
#include "cli/scene_lines.h"
#include "preview/preview.h"
#include "cli/save_tets.h"
#include "vw_volume.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>

static void vw__note(void *user, const char *line) {
    vw_cli_note(*(const int *)user, "%s", line);
}

/* Input and output side by side, looking along z (the output is read back), the scene's
 * features drawn over them, at least VW_CLI_PICTURE_MIN pixels wide. */
static int vw__preview(const vw_scene *scene, const char *in_path, const vw_warp_opts *warp_opts,
                       int preview_up, const char *out_path, const char *picture, vw_error *err) {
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
    po.size = -VW_CLI_PICTURE_MIN;
    if (preview_up >= 0) po.up = preview_up, po.axis = preview_up == 2 ? 1 : 2;
    vw_scene_lines lines;
    const vw_grid_info *g = vw_file_grid_count(in) ? vw_file_grid(in, 0) : NULL;
    vw_scene_box box;
    vw_warp_box(in, warp_opts, &box);
    int have_lines =
        vw_scene_lines_build(scene, &box, g ? 3.0 * g->voxel_size[0] : 0.05, &lines) == 0;
    if (have_lines) vw_scene_lines_attach(&lines, &po);
    int rc = vw_preview_pair(in, out, &po, png ? NULL : picture, png ? picture : NULL, err);
    if (have_lines) vw_scene_lines_free(&lines);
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
    wo.note_user = (void *)&o->quiet;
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
    if (!rc && o->preview_path)
        rc = vw__preview(scene, in_path, &o->warp, o->preview_up, out_path, o->preview_path, err);
    if (!rc && o->save_tets) rc = vw_cage_save(scene, o->save_tets, err);
    return rc;
}

int vw_cli_parse_scene_in_out(const char *cmd, const char *usage, int argc, char **argv,
                              void (*help)(FILE *),
                              int (*own)(vw_common_opts *o, int argc, char **argv, int *i),
                              vw_common_opts *o, const char *pos[3]) {
    int npos = 0;
    vw_error err = {0};
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            help(stdout);
            return VW_EXIT_OK;
        }
        int r = own ? own(o, argc, argv, &i) : -1;
        if (r >= 0) {
            if (r) return r;
            continue;
        }
        r = vw_common_opts_parse(o, argc, argv, &i, &err);
        if (r < 0) return vw_cli_report(&err);
        if (r == 1) continue;
        if ((r = vw_cli_take_positional(cmd, usage, argv[i], pos, &npos, 3))) return r;
    }
    if (vw_cli_check_positional(cmd, usage, npos, 3)) return VW_EXIT_USAGE;
    return -1;
}

int vw_cli_run_scene_file(const char *scene_path, const char *in_path, const char *out_path,
                          const vw_common_opts *o) {
    vw_error err = {0};
    vw_scene scene;
    if (vw_scene_read(scene_path, o->warp.frame, &scene, &err)) return vw_cli_report(&err);
    int rc = vw_cli_warp_scene(&scene, in_path, out_path, o, &err);
    vw_scene_free(&scene);
    return rc ? vw_cli_report(&err) : VW_EXIT_OK;
}
