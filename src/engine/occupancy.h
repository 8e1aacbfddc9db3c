/* occupancy.h - where an input grid is active, coarsely: a bitmap of cells (8^3 voxels or
 * larger) that hold an active voxel or lie in an active tile, with a summed-area table so
 * that "is anything active in this index box?" costs O(1). Used to cull output blocks
 * (hierarchical culling, issue #4) and to bound the output domain. */
#ifndef VW_OCCUPANCY_H
#define VW_OCCUPANCY_H

#include "core/nano_reader.h"

#include <stdint.h>

typedef struct vw_occupancy {
    int32_t origin[3]; /* index of cell (0,0,0)'s first voxel */
    int32_t dims[3];   /* cells per axis */
    int log2cell;      /* cell edge 2^log2cell voxels */
    uint32_t *sat;     /* (dims+1)^3 prefix sums of occupied cells */
    int empty;
} vw_occupancy;

/* bbox: the grid's active bbox (inclusive), or empty. Returns -1 when out of memory. */
int vw_occupancy_build(vw_occupancy *o, const vw_nano_grid *g, const int32_t bbox_min[3],
                       const int32_t bbox_max[3], int empty);
void vw_occupancy_free(vw_occupancy *o);
/* Is any voxel in the inclusive index box [lo, hi] possibly active? (Exact per cell.) */
int vw_occupancy_any(const vw_occupancy *o, const int64_t lo[3], const int64_t hi[3]);

#endif
