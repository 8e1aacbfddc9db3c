/* shares.h - a sequence split over a render farm (--shard K/N, Slurm job arrays) and
 * resumed (--resume): the pieces batch and morph share. docs/batch-and-farm.md. */
#ifndef VW_CLI_SHARES_H
#define VW_CLI_SHARES_H

#include "cli/cli.h"
#include "sequence/frame_range.h"

#include <stddef.h>

/* This run's share of `range`: from --shard K/N (shard_text, may be NULL) or a Slurm job
 * array; a note says which share was taken. *mine: how many frames it holds. Returns -1
 * (err set, code 2) on a malformed share. */
int vw_cli_shard_setup(const char *shard_text, const vw_frame_range *range, int quiet,
                       vw_shard *shard, size_t *mine, vw_error *err);

/* Is `path` there and readable as a volume? 1 yes, 0 absent, -1 there but unreadable (why
 * says what is wrong). Outputs are written atomically: a file that exists is one voxwarp
 * finished, so this guards only against files made otherwise. */
int vw_cli_output_complete(const char *path, char *why, size_t n);

#endif
