/* nano_reader.h - read-only access to an input grid through its NanoVDB copy
 * (PNanoVDB.h, plain C), with a small node cache: 8 slots indexed by the parity of the
 * leaf coordinates, so that the up to 8 leaves a sampling stencil straddles never evict
 * one another.
 * A region is a cube [lo, lo + 2^log2dim) of constant meaning: either a leaf (values and
 * active mask per voxel) or a tile / background (one value, one active state). */
#ifndef VW_NANO_READER_H
#define VW_NANO_READER_H

#include <stdint.h>

typedef struct vw_nano_grid {
    const uint32_t *data;
    uint64_t words;
    int components; /* 1 float, 3 vec3f */
    float background[3];
} vw_nano_grid;

typedef struct vw_nano_region {
    int32_t lo[3];
    int32_t log2dim;      /* 3 leaf or lower tile, 7 upper tile, 12 root tile / background */
    const float *values;  /* leaf: 512 * components floats; NULL for tiles */
    const uint64_t *mask; /* leaf: 8 words of the value mask */
    float tile[3];
    int tile_active;
} vw_nano_region;

enum { VW_NANO_SLOTS = 8 };

typedef struct vw_nano_reader {
    const vw_nano_grid *grid;
    vw_nano_region cache[VW_NANO_SLOTS];
} vw_nano_reader;

/* Returns 0, or -1 if the buffer is not a float / vec3f NanoVDB grid. */
int vw_nano_grid_init(vw_nano_grid *g, const void *data, uint64_t bytes);
void vw_nano_reader_init(vw_nano_reader *r, const vw_nano_grid *g);
/* Traverses the tree for ijk and fills the cache slot c. */
void vw_nano_reader_lookup(vw_nano_reader *r, vw_nano_region *c, int32_t i, int32_t j, int32_t k);

static inline vw_nano_region *vw_nano_slot(vw_nano_reader *r, int32_t i, int32_t j, int32_t k) {
    return &r->cache[((i >> 3) & 1) | (((j >> 3) & 1) << 1) | (((k >> 3) & 1) << 2)];
}

static inline int vw_nano_region_contains(const vw_nano_region *c, int32_t i, int32_t j,
                                          int32_t k) {
    uint32_t s = (uint32_t)c->log2dim;
    return (((uint32_t)i - (uint32_t)c->lo[0]) >> s) == 0 &&
           (((uint32_t)j - (uint32_t)c->lo[1]) >> s) == 0 &&
           (((uint32_t)k - (uint32_t)c->lo[2]) >> s) == 0;
}

/* Value (components floats into out) and active state of voxel ijk. */
static inline int vw_nano_get(vw_nano_reader *r, int32_t i, int32_t j, int32_t k, float *out) {
    vw_nano_region *c = vw_nano_slot(r, i, j, k);
    if (!vw_nano_region_contains(c, i, j, k)) vw_nano_reader_lookup(r, c, i, j, k);
    int nc = r->grid->components;
    if (c->values) {
        uint32_t n = ((uint32_t)(i & 7) << 6) | ((uint32_t)(j & 7) << 3) | (uint32_t)(k & 7);
        for (int q = 0; q < nc; ++q)
            out[q] = c->values[n * nc + q];
        return (int)((c->mask[n >> 6] >> (n & 63)) & 1u);
    }
    for (int q = 0; q < nc; ++q)
        out[q] = c->tile[q];
    return c->tile_active;
}

#endif
