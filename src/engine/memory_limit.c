#include "engine/memory_limit.h"

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

/* A cgroup limit file holds a byte count or "max" (v2) or a huge number (v1, no limit). */
static uint64_t vw__read_limit(const char *path) {
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    char text[64] = {0};
    size_t n = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[n] = '\0';
    char *end;
    unsigned long long v = strtoull(text, &end, 10);
    if (end == text) return 0; /* "max" */
    return (uint64_t)v;
}

uint64_t vw_memory_limit(void) {
    long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
    uint64_t limit = pages > 0 && size > 0 ? (uint64_t)pages * (uint64_t)size : 0;
    const char *const cgroup[] = {"/sys/fs/cgroup/memory.max",
                                  "/sys/fs/cgroup/memory/memory.limit_in_bytes"};
    for (int i = 0; i < 2; ++i) {
        uint64_t c = vw__read_limit(cgroup[i]);
        if (c > 0 && (limit == 0 || c < limit)) limit = c;
    }
    return limit;
}
