/* The tree traversal of nano_reader.h: root tiles -> upper (32^3) -> lower (16^3) -> leaf. */
#define PNANOVDB_C
#include <nanovdb/PNanoVDB.h>

#include "core/nano_reader.h"

#include <string.h>

static pnanovdb_buf_t vw__buf(const vw_nano_grid *g) {
    return pnanovdb_make_buf((uint32_t *)g->data, g->words);
}

static pnanovdb_grid_type_t vw__type(const vw_nano_grid *g) {
    return g->components == 3 ? PNANOVDB_GRID_TYPE_VEC3F : PNANOVDB_GRID_TYPE_FLOAT;
}

static void vw__read_value(const vw_nano_grid *g, pnanovdb_address_t a, float *out) {
    const float *p = (const float *)((const char *)g->data + a.byte_offset);
    for (int q = 0; q < g->components; ++q)
        out[q] = p[q];
}

int vw_nano_grid_init(vw_nano_grid *g, const void *data, uint64_t bytes) {
    memset(g, 0, sizeof *g);
    if (!data || bytes < PNANOVDB_GRID_SIZE + PNANOVDB_TREE_SIZE) return -1;
    g->data = data;
    g->words = bytes / 4;
    pnanovdb_buf_t buf = vw__buf(g);
    pnanovdb_grid_handle_t grid = {pnanovdb_address_null()};
    if (pnanovdb_grid_get_magic(buf, grid) != PNANOVDB_MAGIC_NUMBER) return -1;
    pnanovdb_uint32_t stored = pnanovdb_grid_get_grid_type(buf, grid);
    if (stored == PNANOVDB_GRID_TYPE_FLOAT)
        g->components = 1;
    else if (stored == PNANOVDB_GRID_TYPE_VEC3F)
        g->components = 3;
    else
        return -1;
    pnanovdb_root_handle_t root = pnanovdb_tree_get_root(buf, pnanovdb_grid_get_tree(buf, grid));
    pnanovdb_grid_type_t type = vw__type(g);
    vw__read_value(
        g, pnanovdb_address_offset(root.address, PNANOVDB_GRID_TYPE_GET(type, root_off_background)),
        g->background);
    return 0;
}

void vw_nano_reader_init(vw_nano_reader *r, const vw_nano_grid *g) {
    memset(r, 0, sizeof *r);
    r->grid = g;
    /* Empty regions that contain nothing: log2dim 0 and lo far away. */
    for (int s = 0; s < VW_NANO_SLOTS; ++s) {
        r->cache[s].lo[0] = r->cache[s].lo[1] = r->cache[s].lo[2] = INT32_MIN;
        r->cache[s].log2dim = 0;
        r->cache[s].values = NULL;
    }
}

static void vw__tile(vw_nano_region *c, const int32_t ijk[3], int log2dim, int active) {
    int32_t m = ~((int32_t)((1u << log2dim) - 1u));
    for (int a = 0; a < 3; ++a)
        c->lo[a] = ijk[a] & m;
    c->log2dim = log2dim;
    c->values = NULL;
    c->mask = NULL;
    c->tile_active = active;
}

void vw_nano_reader_lookup(vw_nano_reader *r, vw_nano_region *c, int32_t i, int32_t j, int32_t k) {
    const vw_nano_grid *g = r->grid;
    pnanovdb_buf_t buf = vw__buf(g);
    pnanovdb_grid_type_t type = vw__type(g);
    pnanovdb_grid_handle_t grid = {pnanovdb_address_null()};
    pnanovdb_root_handle_t root = pnanovdb_tree_get_root(buf, pnanovdb_grid_get_tree(buf, grid));
    pnanovdb_coord_t ijk = {i, j, k};
    int32_t v[3] = {i, j, k};

    pnanovdb_root_tile_handle_t tile = pnanovdb_root_find_tile(type, buf, root, &ijk);
    if (pnanovdb_address_is_null(tile.address)) { /* background */
        vw__tile(c, v, 12, 0);
        memcpy(c->tile, g->background, sizeof c->tile);
        return;
    }
    if (pnanovdb_int64_is_zero(pnanovdb_root_tile_get_child(buf, tile))) {
        vw__tile(c, v, 12, pnanovdb_root_tile_get_state(buf, tile) != 0);
        vw__read_value(g, pnanovdb_root_tile_get_value_address(type, buf, tile), c->tile);
        return;
    }
    pnanovdb_upper_handle_t upper = pnanovdb_root_get_child(type, buf, root, tile);
    pnanovdb_uint32_t n = pnanovdb_upper_coord_to_offset(&ijk);
    if (!pnanovdb_upper_get_child_mask(buf, upper, n)) {
        vw__tile(c, v, 7, pnanovdb_upper_get_value_mask(buf, upper, n));
        vw__read_value(g, pnanovdb_upper_get_table_address(type, buf, upper, n), c->tile);
        return;
    }
    pnanovdb_lower_handle_t lower = pnanovdb_upper_get_child(type, buf, upper, n);
    n = pnanovdb_lower_coord_to_offset(&ijk);
    if (!pnanovdb_lower_get_child_mask(buf, lower, n)) {
        vw__tile(c, v, 3, pnanovdb_lower_get_value_mask(buf, lower, n));
        vw__read_value(g, pnanovdb_lower_get_table_address(type, buf, lower, n), c->tile);
        return;
    }
    pnanovdb_leaf_handle_t leaf = pnanovdb_lower_get_child(type, buf, lower, n);
    vw__tile(c, v, 3, 0);
    pnanovdb_address_t values = pnanovdb_leaf_get_table_address(type, buf, leaf, 0);
    c->values = (const float *)((const char *)g->data + values.byte_offset);
    c->mask = (const uint64_t *)((const char *)g->data + leaf.address.byte_offset +
                                 PNANOVDB_LEAF_OFF_VALUE_MASK);
}
