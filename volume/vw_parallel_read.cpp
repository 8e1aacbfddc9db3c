/* vw_parallel_read.cpp - see vw_parallel_read.h. */
#include "vw_parallel_read.h"

#include "vw_plain_threads.h"
#include "vw_stream_state.h"

#include <atomic>
#include <istream>
#include <vector>

namespace {

/* Leaves one thread reads from one stream before it takes the next run. */
constexpr size_t kRunLeaves = 64;

std::atomic<size_t> read_in_parallel_count{0};

template <typename TreeT> class ParallelReadGrid final : public openvdb::Grid<TreeT> {
  public:
    using GridT = openvdb::Grid<TreeT>;
    using LeafT = typename TreeT::LeafNodeType;

    /* (GridBase's registry is open to its subclasses only) */
    static void install() {
        openvdb::GridBase::unregisterGrid(GridT::gridType());
        openvdb::GridBase::registerGrid(GridT::gridType(), &factory);
    }

    void readBuffers(std::istream &is) override {
        if (!read_in_parallel(is)) GridT::readBuffers(is);
    }

  private:
    static openvdb::GridBase::Ptr factory() { return std::make_shared<ParallelReadGrid>(); }

    /* The leaves' starts and end as the validator found them, if `is` reads a laid-out
     * image, single-pass, at the start of a tree it walked with this tree's leaf count. */
    const std::vector<size_t> *layout_here(std::istream &is, const vw::LaidOutImage *&image) {
        image = dynamic_cast<const vw::LaidOutImage *>(is.rdbuf());
        if (!image || this->hasMultiPassIO() ||
            openvdb::io::getFormatVersion(is) < openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION)
            return nullptr;
        const std::streamoff at = is.tellg();
        if (at < 0) return nullptr;
        const auto found = image->layout().leaves_from.find(size_t(at));
        if (found == image->layout().leaves_from.end()) return nullptr;
        if (found->second.size() != this->tree().leafCount() + 1) return nullptr;
        return &found->second;
    }

    bool read_in_parallel(std::istream &is) {
        const vw::LaidOutImage *image = nullptr;
        const std::vector<size_t> *starts = layout_here(is, image);
        if (!starts) return false;
        /* the order RootNode and InternalNode::readBuffers visit: the root's table in key
         * order, each node's children in index order (Tree::readBuffers clears the
         * accessors first: the tree is new, it has none) */
        std::vector<LeafT *> leaves;
        leaves.reserve(starts->size() - 1);
        for (auto it = this->tree().beginLeaf(); it; ++it)
            leaves.push_back(it.getLeaf());
        const bool half = this->saveFloatAsHalf();
        const vw::StreamState state(is);
        const uint64_t first_leaf = state.meta ? state.meta->leaf() : 0;
        const size_t runs = (leaves.size() + kRunLeaves - 1) / kRunLeaves;
        /* (plain threads, which ThreadSanitizer sees; a leaf that fails to decompress
         * throws out of here, the tree owning every leaf) */
        vw::for_each_index(runs, [&](size_t run) {
            const size_t lo = run * kRunLeaves, hi = std::min(leaves.size(), lo + kRunLeaves);
            /* the run's own stream over the same image, at its first leaf, with the
             * archive's settings and its own stream metadata (a leaf read counts itself
             * there; it outlives the stream: apply_to) */
            openvdb::io::StreamMetadata::Ptr meta;
            if (state.meta) {
                meta = std::make_shared<openvdb::io::StreamMetadata>(*state.meta);
                meta->setLeaf(first_leaf + lo);
            }
            vw::MemoryStreamBuf buf(image->data(), image->size());
            std::istream run_is(&buf);
            run_is.exceptions(is.exceptions());
            state.apply_to(run_is, meta);
            run_is.seekg(std::streamoff((*starts)[lo]));
            for (size_t i = lo; i < hi; ++i)
                leaves[i]->readBuffers(run_is, half);
        });
        if (state.meta) state.meta->setLeaf(first_leaf + leaves.size());
        is.seekg(std::streamoff(starts->back()));
        read_in_parallel_count += leaves.size();
        return true;
    }
};

} // namespace

void vw::install_parallel_leaf_reading() {
    ParallelReadGrid<openvdb::FloatTree>::install();
    ParallelReadGrid<openvdb::Vec3STree>::install();
}

size_t vw::leaves_read_in_parallel() {
    return read_in_parallel_count.load();
}
