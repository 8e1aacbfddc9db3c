/* cli.h - the voxwarp command: shared pieces of the subcommands. */
#ifndef VW_CLI_H
#define VW_CLI_H

#include "core/error.h"
#include "engine/out_transform.h"
#include "engine/warp.h"
#include "lib/pipeline.h"

#include <signal.h>
#include <stdint.h>

/* Pictures the commands write are scaled up to at least this many pixels a side. */
enum { VW_CLI_PICTURE_MIN = 512 };

/* Exit statuses (contract). */
enum { VW_EXIT_OK = 0, VW_EXIT_FAILURE = 1, VW_EXIT_USAGE = 2 };

/* Prints "voxwarp: MESSAGE" on stderr and returns the error's exit status. */
int vw_cli_report(const vw_error *err);
/* Prints "voxwarp: ..." (printf-style) and returns `status`. */
int vw_cli_fail(int status, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void vw_cli_note(int quiet, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* SIGINT/SIGTERM set this flag and remove the volume layer's temporary files. */
extern volatile sig_atomic_t vw_cli_interrupted;
void vw_cli_install_signals(void);

/* Progress bar on stderr when stderr is a terminal. */
typedef struct vw_progress {
    int enabled;
    const char *label;
    double start;
} vw_progress;
void vw_progress_init(vw_progress *p, const char *label, int quiet);
void vw_progress_update(void *progress, uint64_t done, uint64_t total);
void vw_progress_end(vw_progress *p);
double vw_cli_now(void);

/* One argument no option took: an unknown option (exit 2 with the one line), a word too
 * many (exit 2; `usage`, if not NULL, is quoted after "voxwarp COMMAND"), or the next of
 * at most `max` positional arguments, kept in pos[*npos] (returns 0). */
int vw_cli_take_positional(const char *command, const char *usage, const char *arg,
                           const char **pos, int *npos, int max);
/* 0 if all `max` positional arguments came, else exit 2: "COMMAND: expected SYNOPSIS". */
int vw_cli_check_positional(const char *command, const char *synopsis, int npos, int max);

/* Checks that `path` can be created: its folder exists and is writable. */
static inline int vw_cli_check_output(const char *path, vw_error *err) {
    return vw_check_output_path(path, err);
}
/* Creates the folder of `path` and its parents where missing (mkdir -p). */
int vw_cli_make_folder_of(const char *path, vw_error *err);

/* Option values. */
int vw_cli_parse_double(const char *opt, const char *text, double *out, vw_error *err);
int vw_cli_parse_int(const char *opt, const char *text, long lo, long hi, long *out, vw_error *err);
/* "4096", "512M", "8G" (bytes, binary units). */
int vw_cli_parse_size(const char *opt, const char *text, uint64_t *out, vw_error *err);

/* Writes the --stats file (atomically). */
int vw_cli_write_stats(const char *path, const vw_warp_stats *s, const vw_run_times *t,
                       vw_error *err);

/* Warp options shared by warp, batch and morph: consumes argv[*i] (and its value).
 * Returns 1 if the option was one of them, 0 if not, -1 on a bad value. */
typedef struct vw_common_opts {
    vw_warp_opts warp;
    const char *grids[64];
    const char *exclude[64];
    char vector_names[16][128];
    const char *vector_name_ptrs[16];
    vw_vector_type vector_types[16];
    int quiet;
    const char *stats_path;
    const char *preview_path;       /* warp --preview: input and output side by side */
    int preview_up;                 /* --preview-up: the axis up in that picture (-1: z view) */
    const char *save_tets;          /* --save-tets PREFIX: the cage warps' tetrahedral meshes */
    vw_out_transform_spec out_spec; /* --voxel-size, --like (warp.out_transform uses it) */
    const char *like_path;
} vw_common_opts;
void vw_common_opts_init(vw_common_opts *o);
/* The engine's notes (level sets kept as plain grids...) on stderr; user: an int* "quiet"
 * flag or NULL. */
void vw_cli_engine_note(void *quiet, const char *text);
int vw_common_opts_parse(vw_common_opts *o, int argc, char **argv, int *i, vw_error *err);
extern const char vw_common_opts_help[];

int vw_cmd_warp(int argc, char **argv);
int vw_cmd_demo(int argc, char **argv);
int vw_cmd_preview(int argc, char **argv);
int vw_cmd_batch(int argc, char **argv);
int vw_cmd_morph(int argc, char **argv);
int vw_cmd_merge(int argc, char **argv);
int vw_cmd_map(int argc, char **argv);

/* "x" | "y" | "z" -> 0 | 1 | 2. */
int vw_cli_parse_axis(const char *text, int *axis, vw_error *err);
/* OUT.exr -> OUT.png beside it. */
void vw_cli_png_path(const char *exr, char *png, size_t n);

#endif
