#include "cli/cli.h"
#include "cli/run.h"
#include "sequence/frame_range.h"

#include <stdio.h>
#include <string.h>

static void vw__warp_help(FILE *f) {
    fprintf(f,
            "usage: voxwarp warp SCENE.json IN.vdb OUT.vdb [options]\n\n"
            "Warps every float and vec3 grid of IN.vdb by the scene's warps and writes OUT.vdb\n"
            "(other grids are copied through). OUT is written atomically; IN is never touched.\n\n"
            "options:\n%s"
            "  --brick K/N        write only brick K of N of the output (slabs along its longest\n"
            "                     axis); `voxwarp merge OUT PART...` joins the N parts\n",
            vw_common_opts_help);
}

int vw_cmd_warp(int argc, char **argv) {
    vw_common_opts o;
    vw_common_opts_init(&o);
    const char *pos[3];
    int npos = 0;
    vw_error err = {0};
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            vw__warp_help(stdout);
            return VW_EXIT_OK;
        }
        if (strcmp(argv[i], "--brick") == 0) {
            if (i + 1 >= argc) return vw_cli_fail(VW_EXIT_USAGE, "--brick needs a value");
            vw_shard brick;
            if (vw_shard_parse(argv[++i], &brick, &err) || brick.count > 65536)
                return vw_cli_fail(
                    VW_EXIT_USAGE,
                    "--brick \"%s\": expected K/N with 1 <= K <= N <= 65536, e.g. 2/3", argv[i]);
            o.warp.brick_index = (int)brick.index;
            o.warp.brick_count = (int)brick.count;
            continue;
        }
        int r = vw_common_opts_parse(&o, argc, argv, &i, &err);
        if (r < 0) return vw_cli_report(&err);
        if (r == 1) continue;
        if ((r = vw_cli_take_positional("warp", "SCENE.json IN.vdb OUT.vdb", argv[i], pos, &npos,
                                        3)))
            return r;
    }
    if (vw_cli_check_positional("warp", "SCENE.json IN.vdb OUT.vdb", npos, 3)) return VW_EXIT_USAGE;
    vw_scene scene;
    if (vw_scene_read(pos[0], o.warp.frame, &scene, &err)) return vw_cli_report(&err);
    int rc = vw_cli_warp_scene(&scene, pos[1], pos[2], &o, &err);
    vw_scene_free(&scene);
    return rc ? vw_cli_report(&err) : VW_EXIT_OK;
}
