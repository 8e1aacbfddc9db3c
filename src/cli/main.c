/* voxwarp: warp, morph and convert sparse volumes (Milliron et al. 2002 for OpenVDB). */
#include "cli/cli.h"

#include <stdio.h>
#include <string.h>

static void vw__help(FILE *f) {
    fprintf(f,
            "voxwarp %s - volumetric warps of OpenVDB files\n\n"
            "usage:\n"
            "  voxwarp warp SCENE.json IN.vdb OUT.vdb [options]   warp every float/vec3 grid\n"
            "  voxwarp merge OUT.vdb PART.vdb...                  join the parts of warp --brick K/N\n"
            "  voxwarp demo [DIR]                                 built-in volume + scene -> DIR\n"
            "  voxwarp morph SCENE.json A.vdb B.vdb OUT_PATTERN --frames N\n"
            "  voxwarp batch SCENE.json IN_PATTERN OUT_PATTERN --frames A-B[:STEP] [--shard K/N] [--resume]\n"
            "  voxwarp preview IN.vdb OUT.exr [--grid NAME] [--axis x|y|z] [--slice INDEX] [--png]\n"
            "  voxwarp COMMAND --help, voxwarp --version\n\n"
            "exit status: 0 success, 1 failure at run time, 2 bad usage or bad scene\n"
            "docs: docs/command-line.md, docs/scene-format.md\n",
            VOXWARP_VERSION);
}

typedef struct vw__command {
    const char *name;
    int (*run)(int argc, char **argv);
} vw__command;

int main(int argc, char **argv) {
    vw_cli_install_signals();
    if (argc < 2) {
        vw__help(stderr);
        return VW_EXIT_USAGE;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        vw__help(stdout);
        return VW_EXIT_OK;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("voxwarp %s\n", VOXWARP_VERSION);
        return VW_EXIT_OK;
    }
    const vw__command commands[] = {
        {"warp", vw_cmd_warp},
        {"demo", vw_cmd_demo},
        {"preview", vw_cmd_preview},
        {"batch", vw_cmd_batch},
        {"morph", vw_cmd_morph},
        {"merge", vw_cmd_merge},
    };
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; ++i) {
        if (strcmp(argv[1], commands[i].name) != 0)
            continue;
        return commands[i].run(argc - 1, argv + 1);
    }
    return vw_cli_fail(VW_EXIT_USAGE, "unknown command \"%s\" (see voxwarp --help)", argv[1]);
}
