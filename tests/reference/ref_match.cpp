// vw_ref resample-to: a volume resampled onto another transform by OpenVDB itself
// (tools::resampleToMatch with BoxSampler: GridTransformer for fog and other grids, a
// rebuilt narrow band for level sets). The reference for voxwarp's --voxel-size and --like.
#include "ref_common.h"

#include <openvdb/tools/GridTransformer.h>

namespace vwref {

int cmdResampleTo(int argc, char** argv)
{
    Args A(argc, argv, 2, {});
    A.allow({"voxel-size", "like"});
    if (A.pos.size() != 2 || A.has("voxel-size") == A.has("like"))
        usage("usage: vw_ref resample-to IN.vdb OUT.vdb (--voxel-size S | --like REF.vdb)");
    VdbFile in = readVdb(A.pos[0]);
    openvdb::math::Transform::Ptr like;
    if (A.has("like")) {
        VdbFile ref = readVdb(A.get("like", ""));
        if (ref.grids.empty()) usage("--like: no grid");
        like = ref.grids[0]->transform().copy();
    }
    const double voxel = A.getDouble("voxel-size", 0);
    openvdb::GridPtrVec out;
    for (auto& g : in.grids) {
        openvdb::math::Transform::Ptr xf = like;
        if (!xf) {
            // the grid's transform scaled about the world origin to voxels of size S
            openvdb::math::Mat4d m = g->transform().baseMap()->getAffineMap()->getMat4();
            const double k = voxel / std::cbrt(std::fabs(m.getMat3().det()));
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 3; ++c) m(r, c) *= k;
            xf = openvdb::math::Transform::createLinearTransform(m);
        }
        bool done = dispatch(*g, [&](auto& grid) {
            using GridT = std::decay_t<decltype(grid)>;
            typename GridT::Ptr target = GridT::create(grid.background());
            target->setTransform(xf);
            target->insertMeta(grid);
            target->setName(grid.getName());
            target->setGridClass(grid.getGridClass());
            openvdb::tools::resampleToMatch<openvdb::tools::BoxSampler>(grid, *target);
            out.push_back(target);
        });
        if (!done) out.push_back(g);
    }
    writeVdb(A.pos[1], out, *in.meta);
    return 0;
}

} // namespace vwref
