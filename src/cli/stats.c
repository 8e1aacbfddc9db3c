#include "cli/cli.h"

#include "core/temp_file.h"

#include <stdlib.h>
#include <string.h>

int vw_cli_write_stats(const char *path, const vw_warp_stats *s, const vw_run_times *t,
                       vw_error *err) {
    char *text = vw_stats_json(s, t);
    if (!text) return vw_fail(err, 1, "%s: out of memory for the statistics", path);
    int rc = vw_temp_write_file(path, text, strlen(text), err);
    free(text);
    return rc;
}
