/* memory_limit.h - how much memory a warp may plan for when the user sets no
 * --max-memory: the machine's physical memory, or the cgroup's limit when the process runs
 * under one (farm schedulers and containers set memory.max), whichever is smaller. */
#ifndef VW_MEMORY_LIMIT_H
#define VW_MEMORY_LIMIT_H

#include <stdint.h>

/* Bytes; 0 if nothing could be read. */
uint64_t vw_memory_limit(void);

#endif
