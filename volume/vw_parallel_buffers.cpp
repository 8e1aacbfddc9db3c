/* vw_parallel_buffers.cpp - see vw_parallel_buffers.h. */
#include "vw_parallel_buffers.h"

#include <openvdb/io/io.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <sstream>
#include <string>
#include <vector>

namespace {

/* Leaves compressed together before they are written: bounds the memory the copies take
 * (at most a window's values uncompressed: 8 MB of floats, 25 MB of vec3, plus masks)
 * while leaving each thread many leaves. */
constexpr size_t kWindowLeaves = 4096;
constexpr size_t kGrainLeaves = 64;

/* What io::writeCompressedValues reads from the stream it writes to, read once from the
 * archive's stream and given to each stream that collects a range of leaves. Read before
 * the threads start: even io's getters may grow a stream's word array (ios_base::iword). */
struct StreamState {
    openvdb::VersionId library;
    uint32_t format, compression, grid_class;
    const void *background;
    openvdb::io::StreamMetadata::Ptr meta;
    bool half, stats;

    explicit StreamState(std::ostream &os)
        : library(openvdb::io::getLibraryVersion(os)), format(openvdb::io::getFormatVersion(os)),
          compression(openvdb::io::getDataCompression(os)),
          grid_class(openvdb::io::getGridClass(os)),
          background(openvdb::io::getGridBackgroundValuePtr(os)),
          meta(openvdb::io::getStreamMetadataPtr(os)), half(openvdb::io::getHalfFloat(os)),
          stats(openvdb::io::getWriteGridStatsMetadata(os)) {}

    void apply_to(std::ostream &to) const {
        openvdb::io::setVersion(to, library, format);
        openvdb::io::setDataCompression(to, compression);
        openvdb::io::setGridBackgroundValuePtr(to, background);
        openvdb::io::StreamMetadata::Ptr shared = meta;
        openvdb::io::setStreamMetadataPtr(to, shared, /*transfer=*/false);
        openvdb::io::setGridClass(to, grid_class);
        openvdb::io::setHalfFloat(to, half);
        openvdb::io::setWriteGridStatsMetadata(to, stats);
    }
};

template <typename TreeT> class ParallelBuffersGrid final : public openvdb::Grid<TreeT> {
  public:
    using GridT = openvdb::Grid<TreeT>;
    using LeafT = typename TreeT::LeafNodeType;

    /* Grid's shallow copy takes a non-const grid but changes nothing in it. */
    explicit ParallelBuffersGrid(const GridT &g)
        : GridT(const_cast<GridT &>(g), openvdb::ShallowCopy()) {}

    void writeBuffers(std::ostream &os) const override {
        if (this->hasMultiPassIO()) return GridT::writeBuffers(os);
        /* the order RootNode and InternalNode::writeBuffers visit: the root's table in
         * key order, each node's children in index order */
        std::vector<const LeafT *> leaves;
        leaves.reserve(this->constTree().leafCount());
        for (auto it = this->constTree().cbeginLeaf(); it; ++it)
            leaves.push_back(it.getLeaf());
        const bool half = this->saveFloatAsHalf();
        const StreamState state(os);
        std::vector<std::string> parts;
        for (size_t start = 0; start < leaves.size(); start += kWindowLeaves) {
            const size_t end = std::min(leaves.size(), start + kWindowLeaves);
            parts.assign((end - start + kGrainLeaves - 1) / kGrainLeaves, std::string());
            tbb::parallel_for(tbb::blocked_range<size_t>(0, parts.size()),
                              [&](const tbb::blocked_range<size_t> &r) {
                                  for (size_t p = r.begin(); p != r.end(); ++p) {
                                      std::ostringstream part(std::ios_base::out |
                                                              std::ios_base::binary);
                                      state.apply_to(part);
                                      const size_t lo = start + p * kGrainLeaves,
                                                   hi = std::min(end, lo + kGrainLeaves);
                                      for (size_t i = lo; i < hi; ++i)
                                          leaves[i]->writeBuffers(part, half);
                                      parts[p] = std::move(part).str();
                                  }
                              });
            for (const std::string &part : parts)
                os.write(part.data(), std::streamsize(part.size()));
        }
    }
};

template <typename TreeT>
bool wrap_if(const openvdb::GridBase::ConstPtr &grid, openvdb::GridBase::ConstPtr &out) {
    using GridT = openvdb::Grid<TreeT>;
    if (!grid->isType<GridT>()) return false;
    out =
        std::make_shared<const ParallelBuffersGrid<TreeT>>(*openvdb::gridConstPtrCast<GridT>(grid));
    return true;
}

} // namespace

openvdb::GridBase::ConstPtr vw::with_parallel_buffers(const openvdb::GridBase::ConstPtr &grid) {
    openvdb::GridBase::ConstPtr out;
    /* the types voxwarp warps: each wrapped type instantiates all of Grid's virtual methods */
    if (grid && (wrap_if<openvdb::FloatTree>(grid, out) || wrap_if<openvdb::Vec3STree>(grid, out)))
        return out;
    return grid;
}

openvdb::GridCPtrVec vw::with_parallel_buffers(const openvdb::GridCPtrVec &grids) {
    openvdb::GridCPtrVec out;
    out.reserve(grids.size());
    for (const auto &g : grids)
        out.push_back(with_parallel_buffers(g));
    return out;
}
