/* voxwarp demo [DIR]: a built-in fog sphere with a lattice in it, bent and pulled by a
 * built-in feature scene; the picture shows both with the features drawn over them. */
#include "cli/cli.h"
#include "cli/run.h"
#include "cli/scene_lines.h"

#include "preview/preview.h"
#include "vw_volume.h"

#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

/* Two segments along the sphere's vertical axis: the lower one stays, the upper one tilts,
 * so the top half bends over; a point on the equator is pulled outward. */
static const char vw__demo_scene[] =
    "{\"voxwarp\": 1, \"warps\": [{\"type\": \"features\", \"weight\": {\"b\": 2},\n"
    "  \"features\": [\n"
    "   {\"kind\": \"segment\", \"source\": {\"from\": [0,-1,0], \"to\": [0,0,0]},\n"
    "                         \"target\": {\"from\": [0,-1,0], \"to\": [0,0,0]}},\n"
    "   {\"kind\": \"segment\", \"source\": {\"from\": [0,0,0], \"to\": [0,1,0]},\n"
    "                         \"target\": {\"from\": [0,0,0], \"to\": [0.8,0.6,0]}},\n"
    "   {\"kind\": \"point\", \"source\": {\"origin\": [0,0,1]}, \"target\": {\"origin\": "
    "[0,0,1.35]}},\n"
    "   {\"kind\": \"point\", \"source\": {\"origin\": [-1,0,0]}, \"target\": {\"origin\": "
    "[-1.3,0.2,0]}}\n"
    "  ]}]}\n";

int vw_cmd_demo(int argc, char **argv) {
    const char *dir = ".";
    vw_common_opts o;
    vw_common_opts_init(&o);
    vw_error err = {0};
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            printf("usage: voxwarp demo [DIR] [options]\n\n"
                   "Makes a fog sphere with a lattice of dense sheets in it (DIR/demo_in.vdb),\n"
                   "warps it with a built-in feature scene (DIR/demo_scene.json) into\n"
                   "DIR/demo_out.vdb, and writes DIR/demo.png and DIR/demo.exr: both side by\n"
                   "side, looking along z, the features' sources drawn over the input and\n"
                   "their targets over the output. DIR defaults to the current folder.\n\n"
                   "options:\n%s",
                   vw_common_opts_help);
            return VW_EXIT_OK;
        }
        int r = vw_common_opts_parse(&o, argc, argv, &i, &err);
        if (r < 0) return vw_cli_report(&err);
        if (r == 0 && argv[i][0] == '-')
            return vw_cli_fail(VW_EXIT_USAGE, "demo: unknown option %s", argv[i]);
        if (r == 0) dir = argv[i];
    }
    struct stat st;
    if (stat(dir, &st) != 0 && mkdir(dir, 0777) != 0)
        return vw_cli_fail(VW_EXIT_FAILURE, "%s: cannot create the demo folder", dir);
    char in_path[4096], out_path[4096], scene_path[4096], msg[VW_ERROR_MAX];
    snprintf(in_path, sizeof in_path, "%s/demo_in.vdb", dir);
    snprintf(out_path, sizeof out_path, "%s/demo_out.vdb", dir);
    snprintf(scene_path, sizeof scene_path, "%s/demo_scene.json", dir);
    const double centre[3] = {0.0, 0.0, 0.0};
    if (vw_make_demo_lattice_volume(in_path, centre, 1.0, 0.02, 0.25, msg, sizeof msg))
        return vw_cli_fail(VW_EXIT_FAILURE, "%s", msg);
    FILE *f = fopen(scene_path, "w");
    if (!f || fputs(vw__demo_scene, f) < 0 || fclose(f) != 0)
        return vw_cli_fail(VW_EXIT_FAILURE, "%s: cannot write the demo scene", scene_path);
    vw_scene scene;
    if (vw_scene_parse(vw__demo_scene, "built-in demo scene", 0.0, &scene, &err))
        return vw_cli_report(&err);
    int rc = vw_cli_warp_scene(&scene, in_path, out_path, &o, &err);
    if (rc) {
        vw_scene_free(&scene);
        return vw_cli_report(&err);
    }
    /* the picture: input and output side by side, looking along z */
    char exr_path[4096], png_path[4096];
    snprintf(exr_path, sizeof exr_path, "%s/demo.exr", dir);
    snprintf(png_path, sizeof png_path, "%s/demo.png", dir);
    vw_file *a = NULL, *b = NULL;
    if (vw_file_open(in_path, &a, msg, sizeof msg) || vw_file_open(out_path, &b, msg, sizeof msg)) {
        vw_file_close(a);
        vw_scene_free(&scene);
        return vw_cli_fail(VW_EXIT_FAILURE, "%s", msg);
    }
    vw_preview_opts po = vw_preview_opts_default();
    po.density_scale = 0.6;
    po.size = 2 * VW_CLI_PICTURE_MIN;
    vw_scene_lines lines;
    vw_scene_box box;
    vw_warp_box(a, &o.warp, &box);
    if (vw_scene_lines_build(&scene, &box, 0.06, &lines) == 0) vw_scene_lines_attach(&lines, &po);
    rc = vw_preview_pair(a, b, &po, exr_path, png_path, &err);
    vw_scene_lines_free(&lines);
    vw_scene_free(&scene);
    vw_file_close(a);
    vw_file_close(b);
    if (rc) return vw_cli_report(&err);
    printf("voxwarp demo: wrote %s, %s, %s and the picture %s (%s)\n", in_path, scene_path,
           out_path, png_path, exr_path);
    return VW_EXIT_OK;
}
