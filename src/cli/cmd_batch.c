/* voxwarp batch: one warp per frame of a sequence, each frame's scene read at its own frame
 * number (keyframed numbers move), shared out over a render farm. docs/batch-and-farm.md. */
#include "cli/cli.h"
#include "cli/run.h"
#include "cli/shares.h"
#include "sequence/frame_pattern.h"
#include "sequence/frame_range.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { VW_NAME_MAX = PATH_MAX, VW_REASONS_SHOWN = 10 };

static void vw__batch_help(FILE *f) {
    fprintf(
        f,
        "usage: voxwarp batch SCENE.json IN_PATTERN OUT_PATTERN --frames A-B[:STEP]\n"
        "                     [--shard K/N] [--resume] [options]\n\n"
        "Warps IN(F) to OUT(F) for every frame F of the range, reading the scene at frame F\n"
        "(keyframed numbers follow the frame). Patterns: #### (zero-padded to the number\n"
        "of #), %%04d or %%d (printf-style), $F4 or $F (Houdini). IN_PATTERN may name a\n"
        "single file, warped anew at every frame. A frame that fails does not stop the\n"
        "others; the run then exits 1 with a summary of the failed frames.\n\n"
        "  --frames A-B[:STEP] the frames: A, A+STEP, ... up to B (\"7\" for one frame)\n"
        "  --shard K/N         take share K of N (interleaved: positions i with i %% N == K-1);\n"
        "                      default in a Slurm job array: from SLURM_ARRAY_TASK_ID/COUNT\n"
        "  --resume            skip frames whose output exists and reads as a volume\n"
        "  --stats PATTERN     per-frame statistics, e.g. stats_####.json\n\n"
        "warp options:\n%s",
        vw_common_opts_help);
}

typedef struct vw__failure {
    long frame, last; /* first and last frame with this reason */
    size_t count;
    char reason[VW_ERROR_MAX]; /* file names as their patterns */
} vw__failure;

static void vw__batch_progress(vw_progress *bar, size_t done, size_t total, long frame) {
    if (!bar->enabled) return;
    double el = vw_cli_now() - bar->start, rate = el > 0.0 ? (double)done / el : 0.0;
    double left = rate > 0.0 ? (double)(total - done) / rate : 0.0;
    if (done == total)
        fprintf(stderr, "\r\033[Kbatch: %zu/%zu frames, %.2f frames/s ", done, total, rate);
    else
        fprintf(stderr, "\r\033[Kbatch: %zu/%zu frames, %.2f frames/s, %.0fs left; frame %ld ",
                done, total, rate, left, frame);
    fflush(stderr);
}

/* The message with this frame's file names replaced by their patterns, so that the same
 * failure at every frame (a grid the whole sequence lacks) is recognised and said once. */
static void vw__generic(const char *msg, const char *const names[2], const char *const pats[2],
                        char *out, size_t n) {
    size_t len = 0;
    while (*msg && len + 1 < n) {
        int hit = -1;
        for (int k = 0; k < 2 && hit < 0; ++k)
            if (names[k][0] && strncmp(msg, names[k], strlen(names[k])) == 0) hit = k;
        if (hit >= 0) {
            int w = snprintf(out + len, n - len, "%s", pats[hit]);
            len += w > 0 ? (size_t)w : 0;
            msg += strlen(names[hit]);
        } else {
            out[len++] = *msg++;
        }
    }
    out[len < n ? len : n - 1] = '\0';
}

int vw_cmd_batch(int argc, char **argv) {
    vw_common_opts o;
    vw_common_opts_init(&o);
    const char *pos[3], *frames_text = NULL, *shard_text = NULL;
    int npos = 0, resume = 0;
    vw_error err = {0};
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            vw__batch_help(stdout);
            return VW_EXIT_OK;
        }
        if (strcmp(a, "--frame") == 0)
            return vw_cli_fail(VW_EXIT_USAGE, "batch: --frame does not apply: each frame's scene "
                                              "is read at its own frame number (use --frames A-B)");
        if (strcmp(a, "--frames") == 0 || strcmp(a, "--shard") == 0) {
            if (i + 1 >= argc) return vw_cli_fail(VW_EXIT_USAGE, "%s needs a value", a);
            *(strcmp(a, "--frames") == 0 ? &frames_text : &shard_text) = argv[++i];
            continue;
        }
        if (strcmp(a, "--resume") == 0) {
            resume = 1;
            continue;
        }
        int r = vw_common_opts_parse(&o, argc, argv, &i, &err);
        if (r < 0) return vw_cli_report(&err);
        if (r == 1) continue;
        if ((r = vw_cli_take_positional("batch", "SCENE.json IN_PATTERN OUT_PATTERN --frames A-B",
                                        a, pos, &npos, 3)))
            return r;
    }
    if (vw_cli_check_positional("batch", "SCENE.json IN_PATTERN OUT_PATTERN", npos, 3))
        return VW_EXIT_USAGE;
    if (!frames_text) return vw_cli_fail(VW_EXIT_USAGE, "batch: --frames A-B[:STEP] is required");

    vw_frame_range range;
    vw_frame_pattern in_pat, out_pat, stats_pat;
    if (vw_frame_range_parse(frames_text, &range, &err) ||
        vw_frame_pattern_parse(pos[1], &in_pat, &err) ||
        vw_frame_pattern_parse(pos[2], &out_pat, &err) ||
        (o.stats_path && vw_frame_pattern_parse(o.stats_path, &stats_pat, &err)))
        return vw_cli_report(&err);
    if (range.count > 1 && !out_pat.has_token)
        return vw_cli_fail(VW_EXIT_USAGE,
                           "batch: OUT_PATTERN %s has no frame token (####, %%04d or $F4): every "
                           "frame would overwrite it",
                           pos[2]);
    if (range.count > 1 && o.stats_path && !stats_pat.has_token)
        return vw_cli_fail(VW_EXIT_USAGE,
                           "batch: --stats %s has no frame token (e.g. stats_####.json)",
                           o.stats_path);

    vw_shard shard;
    size_t mine;
    if (vw_cli_shard_setup(shard_text, &range, o.quiet, &shard, &mine, &err))
        return vw_cli_report(&err);
    if (mine == 0) return VW_EXIT_OK;

    /* A scene that does not read at all is bad usage, said once, not once per frame. */
    vw_scene scene;
    if (vw_scene_read(pos[0], (double)vw_frame_range_at(&range, (size_t)(shard.index - 1)), &scene,
                      &err))
        return vw_cli_report(&err);
    vw_scene_free(&scene);

    vw__failure *fails = calloc(VW_REASONS_SHOWN, sizeof *fails);
    char *in_name = malloc(VW_NAME_MAX), *out_name = malloc(VW_NAME_MAX),
         *stats_name = malloc(VW_NAME_MAX);
    if (!fails || !in_name || !out_name || !stats_name) {
        free(fails), free(in_name), free(out_name), free(stats_name);
        return vw_cli_fail(VW_EXIT_FAILURE, "out of memory");
    }
    size_t failed = 0, done = 0, skipped = 0, attempted = 0, distinct = 0;
    char *first_message = calloc(1, VW_ERROR_MAX), *generic = malloc(VW_ERROR_MAX);
    if (!first_message || !generic) {
        free(fails), free(in_name), free(out_name), free(stats_name), free(first_message),
            free(generic);
        return vw_cli_fail(VW_EXIT_FAILURE, "out of memory");
    }
    long stopped_at = 0;
    int interrupted = 0;
    vw_progress bar;
    vw_progress_init(&bar, "batch", o.quiet);
    for (size_t i = (size_t)(shard.index - 1); i < range.count; i += (size_t)shard.count) {
        long frame = vw_frame_range_at(&range, i);
        if (vw_cli_interrupted) {
            interrupted = 1, stopped_at = frame;
            break;
        }
        vw__batch_progress(&bar, done + skipped + failed, mine, frame);
        vw_error ferr = {0};
        int rc = vw_frame_pattern_format(&in_pat, frame, in_name, VW_NAME_MAX, &ferr) ||
                 vw_frame_pattern_format(&out_pat, frame, out_name, VW_NAME_MAX, &ferr) ||
                 (o.stats_path &&
                  vw_frame_pattern_format(&stats_pat, frame, stats_name, VW_NAME_MAX, &ferr));
        if (!rc && resume) {
            char reason[VW_ERROR_MAX];
            int c = vw_cli_output_complete(out_name, reason, sizeof reason);
            if (c > 0) {
                ++skipped;
                continue;
            }
            if (c < 0)
                vw_cli_note(o.quiet, "frame %ld: %s does not read (%s); warping it again", frame,
                            out_name, reason);
        }
        if (!rc) rc = vw_cli_make_folder_of(out_name, &ferr);
        if (!rc && o.stats_path) rc = vw_cli_make_folder_of(stats_name, &ferr);
        if (!rc) rc = vw_scene_read(pos[0], (double)frame, &scene, &ferr);
        if (!rc) {
            vw_common_opts fo = o;
            fo.warp.frame = (double)frame;
            fo.stats_path = o.stats_path ? stats_name : NULL;
            /* notes (grids copied through) and the per-warp bar: for the first frame only */
            fo.quiet = o.quiet || attempted > 0;
            ++attempted;
            rc = vw_cli_warp_scene(&scene, in_name, out_name, &fo, &ferr);
            vw_scene_free(&scene);
        }
        if (rc && vw_cli_interrupted) {
            interrupted = 1, stopped_at = frame;
            break;
        }
        if (rc) {
            const char *names[2] = {in_name, out_name}, *pats[2] = {pos[1], pos[2]};
            vw__generic(ferr.message, names, pats, generic, VW_ERROR_MAX);
            ++failed;
            size_t r = 0;
            while (r < distinct && r < VW_REASONS_SHOWN && strcmp(fails[r].reason, generic) != 0)
                ++r;
            if (r < distinct && r < VW_REASONS_SHOWN) { /* said already: the summary counts it */
                fails[r].count++, fails[r].last = frame;
                continue;
            }
            /* a new reason: the frames' lines appear once there are two (one reason for
             * every frame is said once, in the summary) */
            if (bar.enabled) fputs("\r\033[K", stderr);
            if (distinct == 1)
                fprintf(stderr, "voxwarp: frame %ld: %s\n", fails[0].frame, first_message);
            if (distinct >= 1)
                fprintf(stderr, "voxwarp: frame %ld: %s\n", frame, ferr.message);
            else
                snprintf(first_message, VW_ERROR_MAX, "%s", ferr.message);
            if (distinct < VW_REASONS_SHOWN) {
                fails[distinct].frame = fails[distinct].last = frame;
                fails[distinct].count = 1;
                snprintf(fails[distinct].reason, sizeof fails[distinct].reason, "%s", generic);
            }
            ++distinct;
            continue;
        }
        ++done;
    }
    vw__batch_progress(&bar, done + skipped + failed, mine, 0);
    vw_progress_end(&bar);
    int status = VW_EXIT_OK;
    if (interrupted) {
        vw_cli_fail(VW_EXIT_FAILURE,
                    "interrupted at frame %ld: %zu of %zu frames written, the rest not started; "
                    "run again with --resume to go on",
                    stopped_at, done + skipped, mine);
        status = VW_EXIT_FAILURE;
    } else if (failed) {
        /* one line: "N of M frames failed: 12 (reason), 40 (reason)" */
        size_t cap = 256 + VW_REASONS_SHOWN * (VW_ERROR_MAX + 32), len = 0;
        char *line = malloc(cap);
        if (line) {
            len +=
                (size_t)snprintf(line + len, cap - len, "%zu of %zu frames failed:", failed, mine);
            for (size_t k = 0; k < distinct && k < VW_REASONS_SHOWN; ++k) {
                const vw__failure *f = &fails[k];
                if (f->count == 1)
                    len += (size_t)snprintf(line + len, cap - len, "%s %ld (%s)", k ? "," : "",
                                            f->frame, distinct == 1 ? first_message : f->reason);
                else
                    len += (size_t)snprintf(line + len, cap - len,
                                            "%s %zu frames from %ld to %ld (%s)", k ? "," : "",
                                            f->count, f->frame, f->last, f->reason);
                if (len >= cap) len = cap - 1;
            }
            if (distinct > VW_REASONS_SHOWN)
                snprintf(line + len, cap - len, " and other reasons (see above)");
            vw_cli_fail(VW_EXIT_FAILURE, "%s", line);
            free(line);
        }
        status = VW_EXIT_FAILURE;
    } else if (skipped) {
        vw_cli_note(o.quiet, "%zu frames written, %zu already there (--resume)", done, skipped);
    }
    free(fails), free(in_name), free(out_name), free(stats_name), free(first_message),
        free(generic);
    return status;
}
