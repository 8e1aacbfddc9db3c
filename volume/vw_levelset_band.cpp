/* vw_levelset_band.cpp - narrow bands of two level sets made wide enough for a blend of
 * their distances (morph, Cohen-Or et al. 1998): how far apart the surfaces lie, and a
 * band widened by fast sweeping (in place, vw_band_sweep.h). */
#include "vw_internal.h"

#include "vw_band_sweep.h"

#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace {

using openvdb::FloatGrid;
using openvdb::FloatTree;

bool is_level_set(const vw_out_grid *g) {
    return g && g->fgrid && g->fgrid->getGridClass() == openvdb::GRID_LEVEL_SET &&
           g->fgrid->background() > 0.0f;
}

/* The largest |phi_b| (voxels of a) at a's surface voxels (|phi_a| < 1 voxel); infinity
 * where b's value there is within a voxel of its background (b's band does not reach a's
 * surface with a voxel to spare). */
double surface_gap(const FloatGrid &a, const FloatGrid &b) {
    tbb::enumerable_thread_specific<double> worst(0.0);
    openvdb::tree::LeafManager<const FloatTree> leaves(a.tree());
    const double dx = a.voxelSize()[0];
    const double far = double(b.background()) - b.voxelSize()[0];
    leaves.foreach ([&](const FloatTree::LeafNodeType &leaf, size_t) {
        auto acc = b.getConstAccessor();
        double &w = worst.local();
        for (auto it = leaf.cbeginValueOn(); it; ++it) {
            if (std::fabs(*it) >= dx) continue;
            const float v = acc.getValue(it.getCoord());
            w = std::max(w, std::fabs(double(v)) >= far ? std::numeric_limits<double>::infinity()
                                                        : std::fabs(double(v)) / dx);
        }
    });
    double g = 0.0;
    for (double w : worst)
        g = std::max(g, w);
    return g;
}

} // namespace

extern "C" double vw_out_grids_surface_gap(const vw_out_grid *a, const vw_out_grid *b) {
    if (!is_level_set(a) || !is_level_set(b)) return -1.0;
    try {
        return std::max(surface_gap(*a->fgrid, *b->fgrid), surface_gap(*b->fgrid, *a->fgrid));
    } catch (...) {
        return -1.0;
    }
}

extern "C" int vw_out_grid_widen_band(vw_out_grid *g, int layers, char *err, size_t errlen) {
    if (!is_level_set(g) || layers < 1) {
        vw::set_error(err, errlen, "vw_out_grid_widen_band: not a level set");
        return 1;
    }
    try {
        FloatGrid &grid = *g->fgrid;
        const float bg = grid.background() + float(layers * grid.voxelSize()[0]);
        /* the band's values stay; the new layers are swept from them, in place */
        openvdb::tools::changeLevelSetBackground(grid.tree(), bg);
        vw::sweep_band_in_place(grid, layers, std::numeric_limits<float>::infinity());
        g->background[0] = bg;
        return 0;
    } catch (...) {
        vw::set_error(err, errlen, vw::describe_current_exception());
        return 1;
    }
}
