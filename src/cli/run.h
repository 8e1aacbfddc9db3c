/* run.h - the warp pipeline shared by the subcommands (run_warp.c). */
#ifndef VW_CLI_RUN_H
#define VW_CLI_RUN_H

#include "cli/cli.h"
#include "scene/scene.h"

#include <stdio.h>

/* Reads in_path, warps it by `scene`, writes out_path atomically (and --stats). */
int vw_cli_warp_scene(const vw_scene *scene, const char *in_path, const char *out_path,
                      const vw_common_opts *o, vw_error *err);

/* The command line of warp and map: --help (help(stdout)), the command's own options (own:
 * returns -1 if argv[*i] is not one of them, 0 when it took it (advancing *i past any
 * value), or an exit status after it reported), the common options, and the three
 * positionals `usage` names. Returns -1 when all was read, else the exit status. own may be
 * NULL. */
int vw_cli_parse_scene_in_out(const char *cmd, const char *usage, int argc, char **argv,
                              void (*help)(FILE *),
                              int (*own)(vw_common_opts *o, int argc, char **argv, int *i),
                              vw_common_opts *o, const char *pos[3]);
/* Reads the scene file (at o->warp.frame) and runs vw_cli_warp_scene; the exit status. */
int vw_cli_run_scene_file(const char *scene_path, const char *in_path, const char *out_path,
                          const vw_common_opts *o);

#endif
