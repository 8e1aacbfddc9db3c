/* voxwarp map: the scene's deforming function as a displacement grid (§7.1), which a
 * "field" warp applies again (docs/command-line.md, "voxwarp map"). */
#include "cli/cli.h"
#include "cli/run.h"
#include "engine/displacement_map.h"

#include <stdio.h>
#include <string.h>

static void vw__map_help(FILE *f) {
    fprintf(
        f,
        "usage: voxwarp map SCENE.json IN.vdb MAP.vdb [options]\n\n"
        "Writes MAP.vdb: one vec3 grid \"" VW_MAP_GRID_NAME "\" over the active voxels the warp\n"
        "of IN.vdb would have, holding the displacement D(y) - y in world units (the input\n"
        "point an output voxel at y comes from is y + v). A scene {\"type\": \"field\", \"file\":\n"
        "\"MAP.vdb\"} applies it to any grid or frame. With grids of several transforms, one\n"
        "map per transform, named " VW_MAP_GRID_NAME "_GRID. MAP is written atomically; IN is\n"
        "never touched.\n\n"
        "options (as for warp; --preview and --brick do not apply):\n%s",
        vw_common_opts_help);
}

int vw_cmd_map(int argc, char **argv) {
    vw_common_opts o;
    vw_common_opts_init(&o);
    const char *pos[3];
    int npos = 0;
    vw_error err = {0};
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            vw__map_help(stdout);
            return VW_EXIT_OK;
        }
        int r = vw_common_opts_parse(&o, argc, argv, &i, &err);
        if (r < 0) return vw_cli_report(&err);
        if (r == 1) continue;
        if ((r = vw_cli_take_positional("map", "SCENE.json IN.vdb MAP.vdb", argv[i], pos, &npos,
                                        3)))
            return r;
    }
    if (vw_cli_check_positional("map", "SCENE.json IN.vdb MAP.vdb", npos, 3)) return VW_EXIT_USAGE;
    if (o.preview_path)
        return vw_cli_fail(VW_EXIT_USAGE, "map: --preview does not apply (the map is no volume "
                                          "to look at; preview the warp instead)");
    o.warp.map = 1;
    vw_scene scene;
    if (vw_scene_read(pos[0], o.warp.frame, &scene, &err)) return vw_cli_report(&err);
    int rc = vw_cli_warp_scene(&scene, pos[1], pos[2], &o, &err);
    vw_scene_free(&scene);
    return rc ? vw_cli_report(&err) : VW_EXIT_OK;
}
