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

/* --brick K/N */
static int vw__brick_option(vw_common_opts *o, int argc, char **argv, int *i) {
    if (strcmp(argv[*i], "--brick") != 0) return -1;
    if (*i + 1 >= argc) return vw_cli_fail(VW_EXIT_USAGE, "--brick needs a value");
    vw_error err = {0};
    vw_shard brick;
    const char *v = argv[++*i];
    if (vw_shard_parse(v, &brick, &err) || brick.count > 65536)
        return vw_cli_fail(VW_EXIT_USAGE,
                           "--brick \"%s\": expected K/N with 1 <= K <= N <= 65536, e.g. 2/3", v);
    o->warp.brick_index = (int)brick.index;
    o->warp.brick_count = (int)brick.count;
    return 0;
}

int vw_cmd_warp(int argc, char **argv) {
    vw_common_opts o;
    vw_common_opts_init(&o);
    const char *pos[3];
    int r = vw_cli_parse_scene_in_out("warp", "SCENE.json IN.vdb OUT.vdb", argc, argv,
                                      vw__warp_help, vw__brick_option, &o, pos);
    if (r >= 0) return r;
    return vw_cli_run_scene_file(pos[0], pos[1], pos[2], &o);
}
