/* displacement_map.h - `voxwarp map`: the deforming function D stored as a vec3 grid over
 * the output's active voxels (the paper's §7.1 precomputed deformation, §7.4 composition).
 * The value at output voxel y is the displacement D(y) − y in world units: the input point
 * an output voxel at world y comes from is y + v. A "field" warp (src/warps/field.c)
 * applies such a grid, so a map made once serves many grids and frames. */
#ifndef VW_DISPLACEMENT_MAP_H
#define VW_DISPLACEMENT_MAP_H

#include "engine/adaptive.h"

#include <stdint.h>

/* The grid name `voxwarp map` gives the map of a file whose warped grids share one
 * transform; with several transforms, each map is named VW_MAP_GRID_NAME "_" + the name of
 * the first grid of its group. */
#define VW_MAP_GRID_NAME "displacement"
/* Metadata key (string) saying what the values are. */
#define VW_MAP_META_KEY "voxwarp_map"
#define VW_MAP_META_TEXT                                                                           \
    "displacement D(y) - y, world units: an output voxel at world y comes from the input "         \
    "point y + v"

/* Fills the 512 interleaved vec3 values of the leaf (lx, ly, lz) of the block whose voxel
 * (0,0,0) is `block`, from the lattice's input index positions: v = in_i2w·pos − out_i2w·y,
 * at every voxel of the leaf, active or not (voxels the lattice culled are evaluated
 * exactly by m), so that a field warp interpolates the map's own D up to the edge of its
 * active voxels. Voxels without a preimage get (0, 0, 0). */
void vw_displacement_leaf(const vw_lattice *l, const vw_mapping *m, int lx, int ly, int lz,
                          const int32_t block[3], const double in_i2w[3][4],
                          const double out_i2w[3][4], float *values);

#endif
