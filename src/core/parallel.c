/* The shared scheduler (parallel.h): one work queue, one way to start and join workers. */
#include "core/parallel.h"

#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

void vw_work_queue_init(vw_work_queue *q, uint64_t total, volatile sig_atomic_t *cancel) {
    q->total = total;
    atomic_init(&q->next, 0);
    atomic_init(&q->done, 0);
    atomic_init(&q->failed, 0);
    q->cancel = cancel;
}

int vw_work_queue_failed(const vw_work_queue *q) {
    return atomic_load(&((vw_work_queue *)q)->failed) != 0;
}

int vw_work_queue_cancelled(const vw_work_queue *q) {
    return q->cancel && *q->cancel;
}

int vw_work_queue_take(vw_work_queue *q, uint64_t *item) {
    if (vw_work_queue_failed(q) || vw_work_queue_cancelled(q)) return 0;
    uint64_t i = atomic_fetch_add(&q->next, 1);
    if (i >= q->total) return 0;
    *item = i;
    return 1;
}

uint64_t vw_work_queue_done(vw_work_queue *q) {
    return atomic_fetch_add(&q->done, 1) + 1;
}

void vw_work_queue_fail(vw_work_queue *q) {
    atomic_store(&q->failed, 1);
}

uint64_t vw_block_grid_total(const vw_block_grid *g) {
    return (uint64_t)g->count[0] * (uint64_t)g->count[1] * (uint64_t)g->count[2];
}

void vw_block_grid_block(const vw_block_grid *g, uint64_t b, int64_t ijk[3], int64_t origin[3]) {
    const uint64_t nz = (uint64_t)g->count[2], ny = (uint64_t)g->count[1];
    const int64_t at[3] = {(int64_t)(b / (nz * ny)), (int64_t)((b / nz) % ny), (int64_t)(b % nz)};
    for (int a = 0; a < 3; ++a) {
        if (ijk) ijk[a] = at[a];
        if (origin) origin[a] = g->lo[a] + at[a] * g->edge;
    }
}

int vw_thread_count(int requested, int cap) {
    long n = requested > 0 ? requested : sysconf(_SC_NPROCESSORS_ONLN);
    if (n > cap) n = cap;
    return n < 1 ? 1 : (int)n;
}

void vw_parallel_run(int n, void *(*fn)(void *), void *states, size_t stride, int *missing) {
    char *base = states;
    pthread_t *tids = n > 1 ? calloc((size_t)n, sizeof *tids) : NULL;
    char *started = n > 1 ? calloc((size_t)n, 1) : NULL;
    int lost = 0;
    for (int k = 1; k < n; ++k) {
        if (tids && started)
            started[k] = pthread_create(&tids[k], NULL, fn, base + k * stride) == 0;
        lost += !(started && started[k]);
    }
    fn(base);
    for (int k = 1; k < n; ++k)
        if (started && started[k]) pthread_join(tids[k], NULL);
    free(tids), free(started);
    if (missing) *missing = lost;
}
