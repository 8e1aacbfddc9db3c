/* vw_nano.cpp - conversions between OpenVDB and NanoVDB grids. */
#include "vw_internal.h"

#include <nanovdb/util/NanoToOpenVDB.h>
#include <nanovdb/util/OpenToNanoVDB.h>

namespace vw {

NanoHandle to_nanovdb(const openvdb::GridBase::Ptr &grid) {
    /* OpenToNanoVDB temporarily overwrites node origins of the source tree and throws
     * half-way for non-affine transforms and for non-float level sets, which would leave
     * the tree damaged: rule both out before starting. */
    if (!grid->transform().baseMap()->isLinear()) {
        OPENVDB_THROW(openvdb::ValueError, "NanoVDB needs a linear transform");
    }
    /* A shallow copy (shared tree) lets us relabel a vec3 "level set" without touching
     * the caller's grid. */
    openvdb::GridBase::Ptr copy = grid->copyGrid();
    if (copy->getGridClass() == openvdb::GRID_LEVEL_SET && !copy->isType<openvdb::FloatGrid>()) {
        copy->setGridClass(openvdb::GRID_UNKNOWN);
    }
    /* The copy is only read, by masks, values and node origins (the engine's sampler and
     * occupancy, NanoToOpenVDB): no node statistics (bounding boxes, extrema, averages) and
     * no checksum. Those were three quarters of the conversion's work (fog of 5.6 M voxels:
     * 62 M instructions, now 16 M). */
    const auto stats = nanovdb::StatsMode::Disable;
    const auto checksum = nanovdb::ChecksumMode::Disable;
    if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(copy)) {
        return nanovdb::openToNanoVDB<nanovdb::HostBuffer, openvdb::FloatTree>(*f, stats, checksum);
    }
    if (auto v = openvdb::GridBase::grid<openvdb::Vec3SGrid>(copy)) {
        return nanovdb::openToNanoVDB<nanovdb::HostBuffer, openvdb::Vec3STree>(*v, stats, checksum);
    }
    OPENVDB_THROW(openvdb::TypeError, "only float and vec3s grids are converted to NanoVDB");
}

openvdb::TreeBase::Ptr tree_from_nanovdb(const NanoHandle &nano) {
    if (const auto *f = nano.grid<float>()) {
        return nanovdb::nanoToOpenVDB(*f)->baseTreePtr();
    }
    if (const auto *v = nano.grid<nanovdb::Vec3f>()) {
        return nanovdb::nanoToOpenVDB(*v)->baseTreePtr();
    }
    OPENVDB_THROW(openvdb::TypeError, "unexpected NanoVDB grid type");
}

} // namespace vw
