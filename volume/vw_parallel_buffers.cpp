/* vw_parallel_buffers.cpp - see vw_parallel_buffers.h. */
#include "vw_parallel_buffers.h"
#include "vw_stream_state.h"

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
        const vw::StreamState state(os);
        std::vector<std::string> parts;
        for (size_t start = 0; start < leaves.size(); start += kWindowLeaves) {
            const size_t end = std::min(leaves.size(), start + kWindowLeaves);
            parts.assign((end - start + kGrainLeaves - 1) / kGrainLeaves, std::string());
            tbb::parallel_for(tbb::blocked_range<size_t>(0, parts.size()),
                              [&](const tbb::blocked_range<size_t> &r) {
                                  for (size_t p = r.begin(); p != r.end(); ++p) {
                                      /* (outlives the stream: apply_to) */
                                      openvdb::io::StreamMetadata::Ptr meta = state.meta;
                                      std::ostringstream part(std::ios_base::out |
                                                              std::ios_base::binary);
                                      state.apply_to(part, meta);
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
