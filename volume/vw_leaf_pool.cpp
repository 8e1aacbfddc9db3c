/* vw_leaf_pool.cpp - vw::LeafPool (vw_internal.h): a dropped input tree's leaves, reused as
 * the warp's output leaves.
 *
 * Why: once a grid is converted to NanoVDB its OpenVDB tree is dropped, and the warp then
 * allocates about as many output leaves. Freed, the input's leaf buffers went back to the
 * malloc arenas of the threads that read them (the file's leaves are read on all threads,
 * vw_parallel_read.h), where the warp's own worker threads, each allocating from an arena of
 * its own, could not reuse them: 3 MiB more peak at 2 threads on the bench's fog unless the
 * pages were handed back to the system (malloc_trim), and then every page the warp wrote
 * was faulted in anew. Reused, they cost neither. */
#include "vw_internal.h"

namespace {

template <typename LeafT> LeafT *pop(std::vector<LeafT *> &leaves, std::atomic<size_t> &next) {
    if (next.load(std::memory_order_relaxed) >= leaves.size()) return nullptr;
    const size_t at = next.fetch_add(1);
    if (at >= leaves.size()) return nullptr;
    LeafT *leaf = leaves[at];
    leaves[at] = nullptr; /* (taken: clear() skips it) */
    return leaf;
}

template <typename LeafT> void free_all(std::vector<LeafT *> &leaves, std::atomic<size_t> &next) {
    for (LeafT *leaf : leaves)
        delete leaf;
    leaves.clear();
    next = 0;
}

} // namespace

namespace vw {

void LeafPool::take_from(openvdb::FloatTree &tree) {
    tree.stealNodes(float_leaves_);
}

void LeafPool::take_from(openvdb::Vec3STree &tree) {
    tree.stealNodes(vec3_leaves_);
}

FloatLeaf *LeafPool::pop_float() {
    return pop(float_leaves_, next_float_);
}

Vec3Leaf *LeafPool::pop_vec3() {
    return pop(vec3_leaves_, next_vec3_);
}

void LeafPool::clear() {
    free_all(float_leaves_, next_float_);
    free_all(vec3_leaves_, next_vec3_);
}

} // namespace vw
