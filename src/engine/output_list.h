/* output_list.h - what a worker thread produces before the workers join: output leaves,
 * and leaves that turned out to be one value, all active, kept as 16-byte tiles instead
 * of 2 KiB leaves that pruning would fold anyway (src/engine/warp.c adds both to the
 * output grids from one thread). */
#ifndef VW_OUTPUT_LIST_H
#define VW_OUTPUT_LIST_H

#include "vw_volume.h"

#include <stddef.h>
#include <stdint.h>

typedef struct vw_leaf_list {
    vw_leaf **items;
    size_t count, capacity;
} vw_leaf_list;

typedef struct vw_out_tile {
    int32_t origin[3];
    float value[3];
} vw_out_tile;

typedef struct vw_tile_list {
    vw_out_tile *items;
    size_t count, capacity;
} vw_tile_list;

/* Appends; -1 when out of memory (the list is unchanged). */
int vw_leaf_list_push(vw_leaf_list *l, vw_leaf *leaf);
int vw_tile_list_push(vw_tile_list *l, const int32_t origin[3], const float *value, int nc);
/* 1 if the 512 voxels of a leaf's values (nc components each, packed) are bit for bit
 * the same. */
int vw_leaf_values_uniform(const float *values, int nc);

#endif
