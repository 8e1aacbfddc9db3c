/* parallel.h - the one scheduler of voxwarp's parallel loops (the warp's blocks, the
 * morph's blends, the preview's rows): worker threads pull items from one shared counter,
 * so a thread that finishes early takes the next item instead of idling, and any worker
 * may stop them all (out of memory, or the user's interrupt).
 *
 *     vw_work_queue q;
 *     vw_work_queue_init(&q, total_items, cancel_flag);
 *     ... each worker:  for (uint64_t i; vw_work_queue_take(&q, &i);) { work on i;
 *                                                                       vw_work_queue_done(&q); }
 *     vw_parallel_run(threads, worker_fn, workers, sizeof *workers);
 */
#ifndef VW_PARALLEL_H
#define VW_PARALLEL_H

#include <signal.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdint.h>

typedef struct vw_work_queue {
    uint64_t total; /* items 0 .. total - 1 */
    atomic_uint_fast64_t next, done;
    atomic_int failed;
    volatile sig_atomic_t *cancel; /* NULL, or set asynchronously (a signal): stop taking */
} vw_work_queue;

void vw_work_queue_init(vw_work_queue *q, uint64_t total, volatile sig_atomic_t *cancel);
/* The next item into *item, 1; or 0 once every item is taken, a worker failed, or the
 * cancel flag is set. Each item is handed out exactly once. */
int vw_work_queue_take(vw_work_queue *q, uint64_t *item);
/* One taken item is finished; returns how many are (for progress reports). */
uint64_t vw_work_queue_done(vw_work_queue *q);
/* Stops every worker at its next take (the caller reports why). */
void vw_work_queue_fail(vw_work_queue *q);
int vw_work_queue_failed(const vw_work_queue *q);
int vw_work_queue_cancelled(const vw_work_queue *q);

/* The blocks of a box of index space, `edge` voxels on a side, numbered z fastest. */
typedef struct vw_block_grid {
    int64_t lo[3];    /* origin of block (0, 0, 0) */
    int64_t count[3]; /* blocks per axis */
    int edge;
} vw_block_grid;

uint64_t vw_block_grid_total(const vw_block_grid *g);
/* Block b's position in the grid (ijk) and its first voxel (origin); either may be NULL. */
void vw_block_grid_block(const vw_block_grid *g, uint64_t b, int64_t ijk[3], int64_t origin[3]);

/* `requested` threads if > 0, else the online CPUs; clamped to [1, cap]. */
int vw_thread_count(int requested, int cap);
/* Runs fn(states + k * stride) for k = 0 .. n - 1, k = 0 on the calling thread, and joins
 * them. A thread that cannot be started is not an error when the workers share a queue:
 * the ones that run take its items; `missing` (may be NULL) counts them. */
void vw_parallel_run(int n, void *(*fn)(void *), void *states, size_t stride, int *missing);

#endif
