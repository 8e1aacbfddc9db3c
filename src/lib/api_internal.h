/* api_internal.h - what the public API's handles hold (src/lib/api_*.c). */
#ifndef VW_LIB_API_INTERNAL_H
#define VW_LIB_API_INTERNAL_H

#include "lib/pipeline.h"
#include "voxwarp.h"
#include "vw_volume.h"

#include <stdatomic.h>

struct voxwarp_scene_s {
    char *path;     /* read from this file, or */
    char *text;     /* parsed from this JSON text */
    char *name;     /* the name messages use for text */
    vw_scene scene; /* parsed at frame 0 */
};

struct voxwarp_volume_s {
    atomic_int refs;
    vw_file *file;                   /* an opened file, or */
    struct voxwarp_volume_s *source; /* the input of a warp (a reference held) ... */
    vw_warp_result result;           /* ... and its warped grids */
    int brick_index, brick_count;    /* a brick of the output */
};

/* Records err as this thread's last message; returns res. */
voxwarp_result_t vw_api_fail(voxwarp_result_t res, const vw_error *err);
/* The same with a printf-style message. */
voxwarp_result_t vw_api_failf(voxwarp_result_t res, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* The scene at `frame`: the parsed one at frame 0, else parsed again into *tmp (then
 * *owned = 1: vw_scene_free it). */
voxwarp_result_t vw_api_scene_at(voxwarp_scene_t s, double frame, vw_scene *tmp,
                                 const vw_scene **out, int *owned);
/* Checks the caller's options and fills the engine's; 0 or VOXWARP_ERR_INVALID_ARGUMENT. */
voxwarp_result_t vw_api_warp_opts(const voxwarp_warp_options_t *opts, vw_warp_opts *wo,
                                  voxwarp_warp_options_t *copy);
/* Fills the caller's statistics (as far as its struct_size reaches). */
void vw_api_stats(const vw_warp_stats *s, const vw_run_times *t, voxwarp_stats_t *out);

#endif
