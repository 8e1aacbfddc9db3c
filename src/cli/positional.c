/* The positional arguments of a subcommand, and the usage errors about them. */
#include "cli/cli.h"

int vw_cli_take_positional(const char *command, const char *usage, const char *arg,
                           const char **pos, int *npos, int max) {
    if (arg[0] == '-' && arg[1])
        return vw_cli_fail(VW_EXIT_USAGE, "%s: unknown option %s (see voxwarp %s --help)", command,
                           arg, command);
    if (*npos == max) {
        if (!usage) return vw_cli_fail(VW_EXIT_USAGE, "%s: too many arguments", command);
        return vw_cli_fail(VW_EXIT_USAGE, "%s: too many arguments (usage: voxwarp %s %s)", command,
                           command, usage);
    }
    pos[(*npos)++] = arg;
    return 0;
}

int vw_cli_check_positional(const char *command, const char *synopsis, int npos, int max) {
    if (npos == max) return 0;
    return vw_cli_fail(VW_EXIT_USAGE, "%s: expected %s (see voxwarp %s --help)", command, synopsis,
                       command);
}
