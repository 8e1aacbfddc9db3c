/* test_band_dilate.cpp - vw::dilate_face_edge (volume/vw_band_dilate.h) against OpenVDB's
 * own tools::dilateActiveValues (NN_FACE_EDGE, IGNORE_TILES): the same active voxels and
 * the same values, on a level set's core with inside tiles of the negative background and
 * on scattered voxels at leaf faces, edges and corners, for 1 to 9 layers (more than one
 * pass of the leaf-by-leaf dilation). */
#include "vw_band_dilate.h"

#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/Morphology.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>

namespace {

using openvdb::Coord;
using openvdb::FloatGrid;
using openvdb::FloatTree;

int failures = 0;

void expect(bool ok, const char *what, int layers, const Coord &c) {
    if (ok) return;
    if (++failures <= 10)
        std::fprintf(stderr, "FAIL %s (%d layers) at (%d, %d, %d)\n", what, layers, c.x(), c.y(),
                     c.z());
}

/* A sphere's band reduced to its core (|phi| < 1 voxel active, the rest inactive, values
 * kept: the inside's tiles hold -bg), plus voxels set on one by one where leaves meet. */
FloatTree::Ptr make_tree() {
    FloatGrid::Ptr sphere = openvdb::tools::createLevelSetSphere<FloatGrid>(
        20.0f, openvdb::Vec3f(3.3f, -2.1f, 0.7f), 1.0f, 3.0f);
    FloatTree::Ptr tree = sphere->treePtr();
    for (auto it = tree->beginValueOn(); it; ++it)
        if (std::fabs(*it) >= 1.0f) it.setValueOff();
    std::mt19937 random(7);
    std::uniform_int_distribution<int> leaf(-6, 6), corner(0, 1);
    for (int n = 0; n < 60; ++n) { /* a leaf's corner, edge or face voxel, far and near */
        const Coord c(8 * leaf(random) + 7 * corner(random), 8 * leaf(random) + 7 * corner(random),
                      8 * leaf(random) + (n % 3 ? 7 * corner(random) : 3));
        tree->setValueOn(c, tree->getValue(c));
    }
    return tree;
}

void check(const FloatTree &start, int layers) {
    FloatTree::Ptr mine = std::make_shared<FloatTree>(start),
                   theirs = std::make_shared<FloatTree>(start);
    vw::dilate_face_edge(*mine, layers);
    openvdb::tools::dilateActiveValues(*theirs, layers, openvdb::tools::NN_FACE_EDGE,
                                       openvdb::tools::IGNORE_TILES);
    expect(mine->activeVoxelCount() == theirs->activeVoxelCount(), "active voxel count", layers,
           Coord());
    expect(mine->activeVoxelCount() > start.activeVoxelCount(), "the band grew", layers, Coord());
    for (auto it = mine->cbeginValueOn(); it; ++it) {
        float value;
        const bool on = theirs->probeValue(it.getCoord(), value);
        expect(on, "active where OpenVDB's is not", layers, it.getCoord());
        expect(on && value == *it, "value", layers, it.getCoord());
    }
    for (auto it = theirs->cbeginValueOn(); it; ++it)
        expect(mine->isValueOn(it.getCoord()), "inactive where OpenVDB's is active", layers,
               it.getCoord());
}

} // namespace

int main() {
    openvdb::initialize();
    const FloatTree::Ptr start = make_tree();
    for (int layers : {1, 2, 3, 4, 5, 9})
        check(*start, layers);
    if (failures) {
        std::fprintf(stderr, "%d failures\n", failures);
        return 1;
    }
    std::printf("ok: dilate_face_edge matches dilateActiveValues (NN_FACE_EDGE) for 1-9 layers\n");
    return 0;
}
