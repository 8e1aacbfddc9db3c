/* vw_levelset_finish.cpp - a resampled level set made a narrow-band SDF again: by a
 * band renormalisation (the default) or by a rebuild through a mesh. */
#include "vw_internal.h"

#include "vw_band_sweep.h"
#include "vw_leaf_faces.h"

#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tree/LeafManager.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace {

using openvdb::FloatGrid;
using openvdb::FloatTree;

/* Replaces the narrow band by a freshly computed one of the input's half width: a mesh of
 * the zero crossing and its exact distances (tools::levelSetRebuild). */
void rebuild_through_mesh(FloatGrid &grid, float half_width) {
    FloatGrid::Ptr rebuilt = openvdb::tools::levelSetRebuild(grid, 0.0f, half_width, half_width);
    grid.setTree(rebuilt->treePtr());
}

/* d phi / dx along one axis (index units) at a voxel with neighbours lo, hi: central
 * differences, except at a kink (the one-sided slopes disagree in sign: a medial axis
 * between two nearby zero crossings, a thin part) the slope on the side of the nearer
 * surface, where the zero crossing is. */
inline double axis_slope(double lo, double v, double hi) {
    const double down = v - lo, up = hi - v;
    if ((down > 0.0) == (up > 0.0)) return 0.5 * (down + up);
    return std::fabs(hi) < std::fabs(lo) ? up : down;
}

/* phi / |grad phi|: the distance to the zero crossing to first order, the zero crossing
 * itself unmoved. Kept for the voxels within one voxel of the surface, the rest
 * deactivated (+-bg by sign): the frozen seeds of the sweep. The corrected values are
 * gathered first (only the kept ones, a few bytes each) and written after, since each
 * reads its neighbours' uncorrected values. A voxel's six neighbours (active or not: the
 * values the flood fill left) are read from its leaf's buffer, or across its faces
 * (vw::LeafFaces). */
void keep_corrected_core(FloatGrid &grid) {
    FloatTree &tree = grid.tree();
    const float bg = grid.background();
    const double dx = grid.voxelSize()[0];
    openvdb::tree::LeafManager<FloatTree> leaves(tree);
    struct Kept {
        openvdb::Index offset;
        float value;
    };
    std::vector<std::vector<Kept>> kept(leaves.leafCount());
    leaves.foreach ([&](FloatTree::LeafNodeType &leaf, size_t n) {
        const vw::LeafFaces faces(tree, leaf.origin());
        const float *value = leaf.buffer().data();
        /* the neighbour of voxel m one step down (side 0) or up (side 1) along axis q,
         * whose coordinate along q is c */
        static const openvdb::Index kStep[3] = {64, 8, 1};
        auto neighbour = [&](openvdb::Index m, int q, int c, int side) {
            if (side ? c < 7 : c > 0) return double(value[side ? m + kStep[q] : m - kStep[q]]);
            return double(faces.value_across(2 * q + side, m));
        };
        for (auto it = leaf.cbeginValueOn(); it; ++it) {
            const openvdb::Index m = it.pos();
            const int c[3] = {int(m >> 6), int(m >> 3 & 7), int(m & 7)};
            const double v = value[m];
            double g2 = 0.0;
            for (int q = 0; q < 3; ++q) {
                const double slope =
                    axis_slope(neighbour(m, q, c[q], 0), v, neighbour(m, q, c[q], 1));
                g2 += slope * slope;
            }
            /* a stretch beyond 5x either way (a fold, a flat blend) is left to the sweep */
            const double g = std::min(5.0, std::max(0.2, std::sqrt(g2) / dx));
            const double corrected = v / g;
            if (std::fabs(corrected) < dx) kept[n].push_back({m, float(corrected)});
        }
    });
    leaves.foreach ([&](FloatTree::LeafNodeType &leaf, size_t n) {
        for (auto it = leaf.beginValueOn(); it; ++it)
            it.setValueOff(), it.setValue(*it > 0 ? bg : -bg);
        for (const Kept &k : kept[n])
            leaf.setValueOn(k.offset, k.value);
        std::vector<Kept>().swap(kept[n]);
    });
}

/* Voxels farther than the band's half width become inactive +-bg; the rest stays. */
void trim_to_band(FloatTree &tree, float bg) {
    openvdb::tree::LeafManager<FloatTree> leaves(tree);
    leaves.foreach ([bg](FloatTree::LeafNodeType &leaf, size_t) {
        for (auto it = leaf.beginValueOn(); it; ++it) {
            if (*it >= bg)
                it.setValueOff(), it.setValue(bg);
            else if (*it <= -bg)
                it.setValueOff(), it.setValue(-bg);
        }
    });
    openvdb::tools::changeLevelSetBackground(tree, bg); /* inactive values: +-bg by sign */
    openvdb::tools::pruneLevelSet(tree);
}

/* The resampled band renormalised: a first-order distance correction (phi / |grad phi|)
 * within a voxel of the zero crossing, then the band rebuilt outwards from those frozen
 * values by fast sweeping (|grad phi| = 1, in place: vw_band_sweep.cpp) to the input's
 * half width, and trimmed to it. The band's width in the output does not depend on how the warp
 * stretched the resampled one. */
void renormalize_band(FloatGrid &grid, float half_width) {
    FloatTree &tree = grid.tree();
    const float bg = grid.background();
    tree.voxelizeActiveTiles(); /* fast sweeping refuses active tiles */
    openvdb::tools::signedFloodFill(tree);
    keep_corrected_core(grid);
    if (tree.activeVoxelCount() == 0) { /* no surface: nothing to sweep from */
        openvdb::tools::pruneLevelSet(tree);
        return;
    }
    vw::sweep_band_in_place(grid, int(std::ceil(half_width)) + 1, bg); /* trimmed at bg */
    trim_to_band(tree, bg);
}

/* The band's half width in voxels, no wider than the grid's active box spans: a level set
 * whose background is a "far" value (1e38, or a fixed domain's largest distance) over small
 * voxels has a half width of 1e40 voxels or inf, which no band needs (and whose ceil does
 * not fit an int: the fuzzer's regressions/vdb/levelset-background-1e38.vdb). */
float band_half_width(const FloatTree &tree, double half_width) {
    openvdb::CoordBBox box;
    const double span =
        tree.evalActiveVoxelBoundingBox(box) ? double(box.dim().asVec3d().length()) + 1.0 : 1.0;
    return float(half_width > 0.0 && half_width < span ? half_width : span);
}

} // namespace

namespace vw {

void finish_level_set(FloatGrid &grid, double half_width, vw_levelset_finish method) {
    const float background = grid.background();
    const float width = band_half_width(grid.tree(), half_width);
    if (method == VW_LEVELSET_REBUILD)
        rebuild_through_mesh(grid, width);
    else
        renormalize_band(grid, width);
    if (grid.background() != background)
        openvdb::tools::changeLevelSetBackground(grid.tree(), background);
}

} // namespace vw
