/* vw_band_sweep.cpp - fast sweeping over a level set's narrow band, in place
 * (vw_band_sweep.h). */
#include "vw_band_sweep.h"

#include <openvdb/tools/Morphology.h>
#include <openvdb/tree/LeafManager.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace {

using openvdb::FloatGrid;
using openvdb::FloatTree;
using Leaf = FloatTree::LeafNodeType;

/* The Godunov upwind solution u of |grad u| = 1 at a voxel whose smallest neighbour
 * distances along the three axes are a, b, c (index voxels, h = 1): the largest u that
 * the one-, two- or three-axis quadratic (u - a)^2 + (u - b)^2 + (u - c)^2 = 1 allows with
 * only the neighbours below u taking part (Zhao 2005, eq. 2.3). */
inline double godunov(double a, double b, double c) {
    if (a > b) std::swap(a, b);
    if (b > c) std::swap(b, c);
    if (a > b) std::swap(a, b);
    double u = a + 1.0;
    if (u <= b) return u;
    u = 0.5 * (a + b + std::sqrt(2.0 - (a - b) * (a - b)));
    if (u <= c) return u;
    const double s = a + b + c, q = a * a + b * b + c * c;
    return (s + std::sqrt(std::max(0.0, s * s - 3.0 * (q - 1.0)))) / 3.0;
}

/* One leaf's voxels in sweep order (sx, sy, sz: +1 ascending, -1 descending), each
 * non-frozen active voxel lowered to its upwind update. Distances in voxels. Returns the
 * largest change. */
double sweep_leaf(Leaf &leaf, const Leaf::NodeMaskType &frozen, const FloatTree &tree,
                  double inv_dx, const int s[3]) {
    openvdb::tree::ValueAccessor<const FloatTree> acc(tree);
    const openvdb::Coord o = leaf.origin();
    const double inf = std::numeric_limits<double>::infinity();
    double change = 0.0;
    for (int i = 0; i < 8; ++i) {
        const int x = s[0] > 0 ? i : 7 - i;
        for (int j = 0; j < 8; ++j) {
            const int y = s[1] > 0 ? j : 7 - j;
            for (int k = 0; k < 8; ++k) {
                const int z = s[2] > 0 ? k : 7 - k;
                const openvdb::Index n = Leaf::coordToOffset(openvdb::Coord(x, y, z));
                if (!leaf.isValueOn(n) || frozen.isOn(n)) continue;
                const float v = leaf.getValue(n);
                const openvdb::Coord p = o + openvdb::Coord(x, y, z);
                /* a neighbour inside this leaf is read from it directly (it may have been
                 * lowered a moment ago), one outside through the tree (another colour);
                 * one outside the band is no source (its value is only the background) */
                auto at = [&](int dx, int dy, int dz) {
                    const int nx = x + dx, ny = y + dy, nz = z + dz;
                    float w;
                    if ((nx | ny | nz) >= 0 && nx < 8 && ny < 8 && nz < 8) {
                        const openvdb::Index m = Leaf::coordToOffset(openvdb::Coord(nx, ny, nz));
                        if (!leaf.isValueOn(m)) return inf;
                        w = leaf.getValue(m);
                    } else if (!acc.probeValue(p.offsetBy(dx, dy, dz), w)) {
                        return inf;
                    }
                    return std::fabs(double(w)) * inv_dx;
                };
                const double a = std::min(at(-1, 0, 0), at(1, 0, 0));
                const double b = std::min(at(0, -1, 0), at(0, 1, 0));
                const double c = std::min(at(0, 0, -1), at(0, 0, 1));
                const double u = godunov(a, b, c) / inv_dx, old = std::fabs(double(v));
                if (u < old) {
                    leaf.setValueOnly(n, float(v < 0.0f ? -u : u));
                    change = std::max(change, old - u);
                }
            }
        }
    }
    return change * inv_dx;
}

} // namespace

namespace vw {

void sweep_band_in_place(FloatGrid &grid, int layers) {
    FloatTree &tree = grid.tree();
    const float bg = grid.background();
    const double inv_dx = 1.0 / grid.voxelSize()[0];
    /* the seeds, as a bit mask of the same topology (64 bytes a leaf) */
    openvdb::MaskTree frozen(tree, false, openvdb::TopologyCopy());
    openvdb::tools::dilateActiveValues(tree, layers, openvdb::tools::NN_FACE_EDGE,
                                       openvdb::tools::IGNORE_TILES);
    openvdb::tree::LeafManager<FloatTree> leaves(tree);
    /* the new voxels start unreached (the largest float, not the background: a sweep
     * several layers out finds distances beyond it), with the sign their inactive value
     * had */
    const float far = std::numeric_limits<float>::max();
    std::vector<const openvdb::MaskTree::LeafNodeType *> seeds(leaves.leafCount());
    leaves.foreach ([&](Leaf &leaf, size_t n) {
        seeds[n] = frozen.probeConstLeaf(leaf.origin());
        for (auto it = leaf.beginValueOn(); it; ++it)
            if (!seeds[n] || !seeds[n]->isValueOn(it.pos())) it.setValue(*it < 0.0f ? -far : far);
    });
    static const openvdb::MaskTree::LeafNodeType::NodeMaskType none;
    /* leaves of one colour (the parities of their origin / 8) share no face, edge or corner */
    std::vector<size_t> colour[8];
    for (size_t n = 0; n < leaves.leafCount(); ++n) {
        const openvdb::Coord o = leaves.leaf(n).origin() >> 3;
        colour[(o.x() & 1) | ((o.y() & 1) << 1) | ((o.z() & 1) << 2)].push_back(n);
    }
    /* 8 orders a round; rounds until nothing moves by 1e-4 voxels (a band a few voxels
     * wide settles in one or two) */
    for (int round = 0; round < 2 * layers + 2; ++round) {
        double moved = 0.0;
        for (int order = 0; order < 8; ++order) {
            const int s[3] = {order & 1 ? -1 : 1, order & 2 ? -1 : 1, order & 4 ? -1 : 1};
            for (const std::vector<size_t> &list : colour) {
                std::vector<double> change(list.size(), 0.0);
                tbb::parallel_for(size_t(0), list.size(), [&](size_t i) {
                    const size_t n = list[i];
                    change[i] =
                        sweep_leaf(leaves.leaf(n), seeds[n] ? seeds[n]->getValueMask() : none, tree,
                                   inv_dx, s);
                });
                for (double c : change)
                    moved = std::max(moved, c);
            }
        }
        if (moved < 1e-4) break;
    }
    /* a voxel no seed reached (none within `layers`) leaves the band */
    leaves.foreach ([&](Leaf &leaf, size_t) {
        for (auto it = leaf.beginValueOn(); it; ++it)
            if (std::fabs(*it) == far) it.setValueOff(), it.setValue(*it < 0.0f ? -bg : bg);
    });
}

} // namespace vw
