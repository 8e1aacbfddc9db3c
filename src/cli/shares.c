/* What batch and morph share when a sequence is split over a farm or resumed: the share of
 * frames a run takes (--shard K/N or a Slurm job array) and the test for a finished frame. */
#include "cli/shares.h"

#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>

static const char *vw__getenv(const char *name) {
    return getenv(name);
}

int vw_cli_shard_setup(const char *shard_text, const vw_frame_range *range, int quiet,
                       vw_shard *shard, size_t *mine, vw_error *err) {
    *shard = (vw_shard){1, 1};
    char why[160] = "";
    int sharded = 0;
    if (shard_text) {
        if (vw_shard_parse(shard_text, shard, err)) return -1;
        snprintf(why, sizeof why, "--shard %s", shard_text);
        sharded = 1;
    } else {
        int r = vw_shard_from_slurm(vw__getenv, shard, why, sizeof why, err);
        if (r < 0) return -1;
        sharded = r;
    }
    *mine = vw_shard_size(shard, range);
    if (!sharded) return 0;
    if (*mine == 0)
        vw_cli_note(quiet, "shard %ld/%ld (%s) takes none of the %zu frames", shard->index,
                    shard->count, why, range->count);
    else
        vw_cli_note(quiet, "shard %ld/%ld (%s): %zu of %zu frames, %ld to %ld every %ld",
                    shard->index, shard->count, why, *mine, range->count,
                    vw_frame_range_at(range, (size_t)(shard->index - 1)),
                    vw_frame_range_at(range, (size_t)(shard->index - 1) +
                                                 (*mine - 1) * (size_t)shard->count),
                    range->step * shard->count);
    return 0;
}

int vw_cli_output_complete(const char *path, char *why, size_t n) {
    struct stat st;
    if (stat(path, &st) != 0) return 0;
    vw_file *f = NULL;
    if (vw_file_open(path, &f, why, n)) return -1;
    vw_file_close(f);
    return 1;
}
