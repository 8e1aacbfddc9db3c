/* pipeline.h - one warp from file to file: what `voxwarp warp` (and batch and demo, frame
 * by frame) runs, and what the public voxwarp_warp_files wraps. */
#ifndef VW_LIB_PIPELINE_H
#define VW_LIB_PIPELINE_H

#include "engine/warp.h"
#include "scene/scene.h"
#include "voxwarp.h"

/* Timings of one run, for --stats. */
typedef struct vw_run_times {
    double read, warp, write, total;
} vw_run_times;

typedef struct vw_pipeline_hooks {
    void (*note)(void *user, const char *line); /* notes that are not failures; may be NULL */
    void *user;
    const char *const *extra_outputs; /* checked like out_path before anything is read */
    int extra_output_count;
} vw_pipeline_hooks;

/* Checks that out_path (and the extra outputs) can be created, reads in_path, warps it by
 * `scene` and writes out_path atomically (a brick's part when o->brick_count > 0). Returns
 * VOXWARP_OK or what failed, err holding the one-line message and exit code. A cancelled
 * warp says "interrupted; OUT not written". */
voxwarp_result_t vw_pipeline_warp(const vw_scene *scene, const char *in_path, const char *out_path,
                                  const vw_warp_opts *o, const vw_pipeline_hooks *hooks,
                                  vw_warp_stats *stats, vw_run_times *times, vw_error *err);

/* Writes the output of a warp (or a brick's part) atomically. */
voxwarp_result_t vw_pipeline_write(const char *out_path, const vw_file *in, const vw_warp_result *r,
                                   const vw_warp_opts *o, vw_error *err);

/* Hands the notes about the grids of `in` to hooks->note. */
/* Notes on stderr-worthy choices: grids copied through, vec3 grids turned or not and why. */
void vw_pipeline_notes(const vw_file *in, const vw_warp_opts *o, const vw_pipeline_hooks *hooks);
/* Monotonic seconds. */
double vw_pipeline_now(void);

/* Checks that `path` can be created: its folder exists and is writable, it is no folder. */
int vw_check_output_path(const char *path, vw_error *err);

/* The statistics object of --stats as JSON text (malloc'd; NULL when out of memory). */
char *vw_stats_json(const vw_warp_stats *s, const vw_run_times *t);

/* The result code for an error of the engine (code 2: the request, 1: the warp). */
voxwarp_result_t vw_result_of_warp(const vw_error *err);

#endif
