/* vw_demo.cpp - the built-in demo volumes: a fog sphere with an interior of active tiles, and
 * the same sphere with a lattice drawn in it (so a warp's bending shows). */
#include "vw_internal.h"

#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <cmath>

namespace {

constexpr float kHalfWidth = 3.0f; /* voxels */

bool valid_demo_args(const double centre[3], double radius, double voxel) {
    if (!centre || !std::isfinite(radius) || !std::isfinite(voxel)) return false;
    for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(centre[i])) return false;
    }
    /* Keep the sphere between a few voxels and something that fits in memory. */
    return voxel > 0.0 && radius >= 2.0 * voxel && radius / voxel <= 2048.0;
}

openvdb::FloatGrid::Ptr make_fog_sphere(const double centre[3], double radius, double voxel) {
    const openvdb::Vec3f c{float(centre[0]), float(centre[1]), float(centre[2])};
    openvdb::FloatGrid::Ptr grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        float(radius), c, float(voxel), kHalfWidth);
    /* Interior -> active tiles of 1, narrow band -> a 0..1 ramp, class fog, bg 0. */
    openvdb::tools::sdfToFogVolume(*grid);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    return grid;
}

} // namespace

extern "C" int vw_make_demo_volume(const char *path, const double centre[3], double radius,
                                   double voxel, char *err, size_t errlen) {
    const std::string target = path ? path : "(null)";
    if (!path || !valid_demo_args(centre, radius, voxel)) {
        vw::set_error(err, errlen,
                      target + ": invalid demo volume (need finite centre, voxel > 0 and "
                               "2 <= radius / voxel <= 2048)");
        return 1;
    }
    try {
        vw::ensure_initialized();
        openvdb::GridCPtrVec grids{make_fog_sphere(centre, radius, voxel)};
        return vw::write_grids_atomic(path, grids, openvdb::MetaMap(), vw::default_compression(),
                                      err, errlen);
    } catch (...) {
        vw::set_error(err, errlen, target + ": " + vw::describe_current_exception());
        return 1;
    }
}

extern "C" int vw_make_demo_lattice_volume(const char *path, const double centre[3], double radius,
                                           double voxel, double spacing, char *err, size_t errlen) {
    const std::string target = path ? path : "(null)";
    if (!path || !valid_demo_args(centre, radius, voxel) || !(spacing >= 4.0 * voxel) ||
        !std::isfinite(spacing)) {
        vw::set_error(err, errlen,
                      target + ": invalid demo volume (need finite centre, voxel > 0, "
                               "2 <= radius / voxel <= 2048 and spacing >= 4 voxels)");
        return 1;
    }
    try {
        vw::ensure_initialized();
        openvdb::FloatGrid::Ptr grid = make_fog_sphere(centre, radius, voxel);
        grid->tree().voxelizeActiveTiles();
        /* sheets x = c + k s and y = c + k s, 1.5 voxels thick, dense; a thin fog between */
        const double half = 0.75 * voxel;
        auto on_sheet = [&](double p, double c) {
            const double q = std::fmod(std::fabs(p - c) + 0.5 * spacing, spacing) - 0.5 * spacing;
            return std::fabs(q) <= half;
        };
        for (auto it = grid->tree().beginValueOn(); it; ++it) {
            const openvdb::Vec3d p = grid->transform().indexToWorld(it.getCoord());
            const bool sheet = on_sheet(p.x(), centre[0]) || on_sheet(p.y(), centre[1]);
            it.setValue(*it * (sheet ? 1.0f : 0.12f));
        }
        openvdb::GridCPtrVec grids{grid};
        return vw::write_grids_atomic(path, grids, openvdb::MetaMap(), vw::default_compression(),
                                      err, errlen);
    } catch (...) {
        vw::set_error(err, errlen, target + ": " + vw::describe_current_exception());
        return 1;
    }
}
