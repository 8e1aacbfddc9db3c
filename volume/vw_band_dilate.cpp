/* vw_band_dilate.cpp - face-and-edge dilation of a float tree's active voxels, leaf by leaf
 * (vw_band_dilate.h). */
#include "vw_band_dilate.h"

#include "vw_plain_threads.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace {

using openvdb::Coord;
using openvdb::FloatTree;
using Leaf = FloatTree::LeafNodeType;

/* The layers one pass grows: the halo around a leaf that a 16-voxel region leaves. */
constexpr int kHalo = 4;
constexpr int kSide = 8 + 2 * kHalo;

/* A leaf and the kHalo voxels around it: row[x][y] holds bit z + kHalo for the voxel
 * (x - kHalo, y - kHalo, z) of the leaf's own index frame. */
struct Region {
    uint16_t row[kSide][kSide];
};

/* The active voxels around the leaf at `origin` (whether or not the tree has a leaf there),
 * read from the leaves of its 3 x 3 x 3 neighbourhood (tiles count as inactive). */
void gather(const FloatTree &tree, const Coord &origin, Region &r) {
    const Leaf *near[3][3][3];
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            for (int c = 0; c < 3; ++c)
                near[a][b][c] =
                    tree.probeConstLeaf(origin.offsetBy(8 * (a - 1), 8 * (b - 1), 8 * (c - 1)));
    for (int x = 0; x < kSide; ++x)
        for (int y = 0; y < kSide; ++y) {
            const int gx = x - kHalo + 8, gy = y - kHalo + 8; /* 0 .. 23 over the 3 leaves */
            uint32_t bits = 0;                                /* bit z + 8 for z = -8 .. 15 */
            for (int c = 0; c < 3; ++c) {
                const Leaf *l = near[gx >> 3][gy >> 3][c];
                if (!l) continue;
                const uint64_t word = l->getValueMask().getWord<uint64_t>(openvdb::Index(gx & 7));
                bits |= uint32_t(word >> (8 * (gy & 7)) & 0xFFu) << (8 * c);
            }
            r.row[x][y] = uint16_t(bits >> (8 - kHalo));
        }
}

inline uint16_t with_z_neighbours(uint16_t r) {
    return uint16_t(r | r << 1 | r >> 1);
}

/* One step of the 18-neighbour dilation over the region (the outermost ring reads past the
 * region as inactive; after `steps` steps only the voxels within kHalo - steps of the
 * region's edge may be short, and the leaf lies kHalo inside). */
void grow(Region &r) {
    Region next;
    for (int x = 0; x < kSide; ++x)
        for (int y = 0; y < kSide; ++y) {
            uint16_t v = with_z_neighbours(r.row[x][y]);
            for (int d = -1; d <= 1; d += 2) {
                const bool xin = x + d >= 0 && x + d < kSide, yin = y + d >= 0 && y + d < kSide;
                if (xin) v |= with_z_neighbours(r.row[x + d][y]); /* faces and x-z edges */
                if (yin) v |= with_z_neighbours(r.row[x][y + d]); /* faces and y-z edges */
                for (int e = -1; e <= 1 && xin; e += 2)           /* x-y edges */
                    if (y + e >= 0 && y + e < kSide) v |= r.row[x + d][y + e];
            }
            next.row[x][y] = v;
        }
    r = next;
}

/* The leaf's own 8^3 of the region, as a leaf's value mask words. */
void leaf_words(const Region &r, uint64_t words[8]) {
    for (int x = 0; x < 8; ++x) {
        words[x] = 0;
        for (int y = 0; y < 8; ++y)
            words[x] |= uint64_t(r.row[x + kHalo][y + kHalo] >> kHalo & 0xFFu) << (8 * y);
    }
}

/* One pass of at most kHalo layers. */
void dilate_pass(FloatTree &tree, int layers) {
    /* the leaves that may gain voxels: those with an active voxel and their 26 neighbours */
    std::vector<Coord> origins;
    for (auto it = tree.cbeginLeaf(); it; ++it) {
        if (it->isEmpty()) continue;
        for (int a = -8; a <= 8; a += 8)
            for (int b = -8; b <= 8; b += 8)
                for (int c = -8; c <= 8; c += 8)
                    origins.push_back(it->origin().offsetBy(a, b, c));
    }
    std::sort(origins.begin(), origins.end());
    origins.erase(std::unique(origins.begin(), origins.end()), origins.end());
    struct Grown {
        uint64_t words[8];
        bool any;
    };
    std::vector<Grown> grown(origins.size());
    vw::for_each_index(origins.size(), [&](size_t n) { /* reads the tree only */
                                                       Region r;
                                                       gather(tree, origins[n], r);
                                                       for (int s = 0; s < layers; ++s)
                                                           grow(r);
                                                       leaf_words(r, grown[n].words);
                                                       uint64_t any = 0;
                                                       for (uint64_t w : grown[n].words)
                                                           any |= w;
                                                       grown[n].any = any != 0;
    });
    /* new leaves one by one (the tree's structure is not shared), then the masks */
    std::vector<Leaf *> leaf(origins.size(), nullptr);
    for (size_t n = 0; n < origins.size(); ++n) {
        if (!grown[n].any) continue;
        float tile_value; /* an active tile stays one (its voxels are all on already) */
        const bool active_tile =
            !tree.probeConstLeaf(origins[n]) && tree.probeValue(origins[n], tile_value);
        if (!active_tile) leaf[n] = tree.touchLeaf(origins[n]);
    }
    vw::for_each_index(origins.size(), [&](size_t n) {
        if (!leaf[n]) return;
        Leaf::NodeMaskType &mask = leaf[n]->getValueMask();
        for (int w = 0; w < 8; ++w)
            mask.getWord<uint64_t>(openvdb::Index(w)) |= grown[n].words[w];
    });
}

} // namespace

namespace vw {

void dilate_face_edge(FloatTree &tree, int layers) {
    for (; layers > 0; layers -= kHalo)
        dilate_pass(tree, std::min(layers, kHalo));
}

} // namespace vw
