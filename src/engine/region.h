/* region.h - the output domain: which output index box can receive active voxels.
 * An affine mapping bounds it exactly (the input's active bbox mapped forward). For
 * other stacks, each warp bounds its own forward image (vw_stack_level_image: the terms'
 * images, the set's image_bounds, or samples of the map); the engine then checks that nothing
 * active reached the border and grows the box if it did (src/engine/warp.c). */
#ifndef VW_REGION_H
#define VW_REGION_H

#include "engine/mapping.h"

#include <stdint.h>

typedef struct vw_ibox64 {
    int64_t lo[3], hi[3]; /* inclusive */
} vw_ibox64;

/* The output index range voxwarp writes: |index| <= VW_INDEX_LIMIT on every axis (OpenVDB's
 * coordinates are 32-bit; the limit leaves room for blocks, stencils and margins). */
#define VW_INDEX_LIMIT 1000000000.0

/* in: the input's active index bbox (inclusive); margin: voxels added on each side.
 * Sets *out to the bound clipped to ±VW_INDEX_LIMIT (plus margin), always ordered.
 * Returns 0, or 1 if the bound lies entirely beyond the limit on some axis (nothing of the
 * warped grid could be written; *out is then the input box). */
int vw_output_region(const vw_mapping *m, const vw_ibox64 *in, int margin, vw_ibox64 *out);

#endif
