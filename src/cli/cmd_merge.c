/* voxwarp merge OUT PART...: joins the parts of a warp split by --brick K/N. */
#include "cli/cli.h"

#include "vw_volume.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void vw__merge_help(FILE *f) {
    fprintf(f,
            "usage: voxwarp merge OUT.vdb PART.vdb...\n\n"
            "Joins the N parts that `voxwarp warp ... --brick K/N` wrote (every K of 1..N once,\n"
            "in any order) into OUT.vdb, the file the unsplit warp writes. OUT is written\n"
            "atomically; the parts are not touched. docs/bricks.md.\n");
}

int vw_cmd_merge(int argc, char **argv) {
    const char **paths = calloc((size_t)(argc > 1 ? argc : 1), sizeof *paths);
    if (!paths) return vw_cli_fail(VW_EXIT_FAILURE, "out of memory");
    int n = 0;
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            free(paths);
            vw__merge_help(stdout);
            return VW_EXIT_OK;
        }
        if (argv[i][0] == '-' && argv[i][1] && strcmp(argv[i], "--quiet") != 0 &&
            strcmp(argv[i], "-q") != 0) {
            free(paths);
            return vw_cli_fail(VW_EXIT_USAGE, "merge: unknown option %s (see voxwarp merge --help)",
                               argv[i]);
        }
        if (argv[i][0] != '-') paths[n++] = argv[i];
    }
    if (n < 2) {
        free(paths);
        return vw_cli_fail(VW_EXIT_USAGE, "merge: expected OUT.vdb PART.vdb...");
    }
    vw_error err = {0};
    char msg[VW_ERROR_MAX];
    int rc = vw_cli_check_output(paths[0], &err);
    if (!rc) {
        rc = vw_bricks_merge(paths[0], paths + 1, n - 1, msg, sizeof msg);
        if (rc) vw_fail(&err, rc, "%s", msg);
    }
    free(paths);
    if (rc && vw_cli_interrupted)
        return vw_cli_fail(VW_EXIT_FAILURE, "interrupted; %s not written", argv[1]);
    return rc ? vw_cli_report(&err) : VW_EXIT_OK;
}
