/* vw_release.h - giving back the memory of an input grid that is no longer needed. A
 * warpable grid lives on after reading only as its NanoVDB copy (vw_read.cpp drops the
 * OpenVDB tree), which the warp samples. When the caller owns the input and will write
 * only the warp's outputs for that grid (the command's file-to-file warp), the copy can go
 * as soon as the grid is warped, before its output is finished: for a level set that is
 * the finish's peak (docs/performance.md, "Peak memory"). */
#ifndef VW_RELEASE_H
#define VW_RELEASE_H

#include "vw_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Frees grid `index`'s volume data (its NanoVDB copy, and its OpenVDB tree if kept).
 * Afterwards the grid's vw_grid_info keeps its description but nano_data is NULL and
 * memory_bytes/nano_bytes are 0; warping it again fails, and writing the file with that
 * grid copied through unchanged fails with a message naming it. Returns the bytes freed. */
uint64_t vw_file_release_grid_data(vw_file *f, int index);

#ifdef __cplusplus
}
#endif

#endif
