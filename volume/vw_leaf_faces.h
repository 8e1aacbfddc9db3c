/* vw_leaf_faces.h - what lies across each of a float leaf's six faces, for the finishing
 * steps that read a voxel's six face neighbours straight from leaf buffers (the band
 * sweep, the first-order distance correction) instead of through the tree per voxel. */
#ifndef VW_LEAF_FACES_H
#define VW_LEAF_FACES_H

#include <openvdb/openvdb.h>

#include <array>

namespace vw {

/* Face f: axis f / 2, side f % 2 (- then +). Across it lies the leaf leaf[f], or, where
 * the tree has none (NULL), one tile over that whole 8^3 region: tile[f], tile_on[f]. */
struct LeafFaces {
    using Leaf = openvdb::FloatTree::LeafNodeType;
    std::array<const Leaf *, 6> leaf;
    std::array<float, 6> tile;
    std::array<bool, 6> tile_on;

    LeafFaces(const openvdb::FloatTree &tree, const openvdb::Coord &origin) {
        for (int f = 0; f < 6; ++f) {
            openvdb::Coord c = origin;
            c[f / 2] += f % 2 ? 8 : -8;
            leaf[size_t(f)] = tree.probeConstLeaf(c);
            tile[size_t(f)] = 0.0f;
            tile_on[size_t(f)] = !leaf[size_t(f)] && tree.probeValue(c, tile[size_t(f)]);
        }
    }

    /* The value at in-leaf offset n + the step along face f's axis that leaves the leaf
     * through face f (offset n is on that face): the leaf's value there, or the tile's. */
    float value_across(int f, openvdb::Index n) const {
        const Leaf *l = leaf[size_t(f)];
        if (!l) return tile[size_t(f)];
        static const openvdb::Index kWrap[3] = {7 << 6, 7 << 3, 7}; /* n's coordinate there */
        const openvdb::Index wrap = kWrap[f / 2];
        return l->getValue(f % 2 ? n & ~wrap : n | wrap);
    }
};

} // namespace vw

#endif
