/* vw_release.cpp - see vw_release.h. */
#include "vw_release.h"

#include "vw_internal.h"

/* Released means: the tree dropped and no NanoVDB copy left (vw::unchanged_grid refuses
 * to write such a grid). */

uint64_t vw_file_release_grid_data(vw_file *f, int index) {
    if (!f || index < 0 || size_t(index) >= f->grids.size()) return 0;
    vw::InputGrid &in = *f->grids[size_t(index)];
    if (in.info.kind == VW_GRID_OTHER) return 0; /* copied through: its tree is the data */
    std::lock_guard<std::mutex> lock(in.load_mutex);
    const uint64_t freed = in.info.nano_bytes + (in.tree_dropped ? 0 : in.info.memory_bytes);
    in.nano = vw::NanoHandle();
    in.dropped_leaves.clear(); /* (the warp that could take them is done) */
    if (!in.tree_dropped) {
        in.grid = in.grid->copyGridWithNewTree();
        in.tree_dropped = true;
    }
    in.released = true;
    in.info.nano_data = nullptr;
    in.info.nano_bytes = 0;
    in.info.memory_bytes = 0;
    return freed;
}
