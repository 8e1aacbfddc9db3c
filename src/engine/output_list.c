#include "engine/output_list.h"

#include <stdlib.h>
#include <string.h>

/* Grows a list's array (doubling, from 256) so that one more item fits. */
static int vw__reserve(void **items, size_t *capacity, size_t count, size_t item_size) {
    if (count < *capacity) return 0;
    size_t cap = *capacity ? 2 * *capacity : 256;
    void *p = realloc(*items, cap * item_size);
    if (!p) return -1;
    *items = p, *capacity = cap;
    return 0;
}

int vw_leaf_list_push(vw_leaf_list *l, vw_leaf *leaf) {
    void *items = l->items;
    if (vw__reserve(&items, &l->capacity, l->count, sizeof *l->items)) return -1;
    l->items = items;
    l->items[l->count++] = leaf;
    return 0;
}

int vw_tile_list_push(vw_tile_list *l, const int32_t origin[3], const float *value, int nc) {
    void *items = l->items;
    if (vw__reserve(&items, &l->capacity, l->count, sizeof *l->items)) return -1;
    l->items = items;
    vw_out_tile *t = &l->items[l->count++];
    memcpy(t->origin, origin, sizeof t->origin);
    memcpy(t->value, value, (size_t)nc * sizeof(float));
    return 0;
}

int vw_leaf_values_uniform(const float *values, int nc) {
    uint32_t first[3], v;
    memcpy(first, values, (size_t)nc * sizeof(float));
    for (size_t n = 1; n < 512; ++n) /* bit patterns: -0.0 is not 0.0 */
        for (int c = 0; c < nc; ++c) {
            memcpy(&v, values + n * (size_t)nc + (size_t)c, sizeof v);
            if (v != first[c]) return 0;
        }
    return 1;
}
