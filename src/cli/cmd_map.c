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
    int r = vw_cli_parse_scene_in_out("map", "SCENE.json IN.vdb MAP.vdb", argc, argv, vw__map_help,
                                      NULL, &o, pos);
    if (r >= 0) return r;
    if (o.preview_path)
        return vw_cli_fail(VW_EXIT_USAGE, "map: --preview does not apply (the map is no volume "
                                          "to look at; preview the warp instead)");
    o.warp.map = 1;
    return vw_cli_run_scene_file(pos[0], pos[1], pos[2], &o);
}
