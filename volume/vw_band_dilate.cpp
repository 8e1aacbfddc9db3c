/* vw_band_dilate.cpp - face-and-edge dilation of a float tree's active voxels, leaf by leaf
 * (vw_band_dilate.h). */
#include "vw_band_dilate.h"

#include "vw_plain_threads.h"

#include <openvdb/tree/ValueAccessor.h>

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
 * read from the leaves of its 3 x 3 x 3 neighbourhood (tiles count as inactive) through an
 * accessor of the caller's thread. */
void gather(openvdb::tree::ValueAccessor<const FloatTree, false> &tree, const Coord &origin,
            Region &r) {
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

/* One step of the 18-neighbour dilation, from `from` into `to`, of the rows (x, y) with x
 * and y in [lo, hi). Each reads the rows next to it, which hold the previous step: the
 * steps before the last need only the rows within as many voxels of the leaf as steps
 * remain, so the range shrinks by one a step and never reads past the region. */
void grow(const Region &from, Region &to, int lo, int hi) {
    uint16_t z[kSide][kSide]; /* each row with its z neighbours, one ring wider */
    for (int x = lo - 1; x <= hi; ++x)
        for (int y = lo - 1; y <= hi; ++y)
            z[x][y] = with_z_neighbours(from.row[x][y]);
    for (int x = lo; x < hi; ++x)
        for (int y = lo; y < hi; ++y) {
            const unsigned faces = z[x][y] | z[x - 1][y] | z[x + 1][y] | z[x][y - 1] | z[x][y + 1];
            const unsigned xy_edges = from.row[x - 1][y - 1] | from.row[x - 1][y + 1] |
                                      from.row[x + 1][y - 1] | from.row[x + 1][y + 1];
            to.row[x][y] = uint16_t(faces | xy_edges); /* faces and x-z, y-z edges; x-y edges */
        }
}

/* The region after `layers` (<= kHalo) steps, in one of the two buffers. */
const Region &grown_region(Region (&buffer)[2], int layers) {
    for (int s = 1; s <= layers; ++s) {
        const int reach = layers - s; /* rows still needed beyond the leaf */
        grow(buffer[(s - 1) % 2], buffer[s % 2], kHalo - reach, kHalo + 8 + reach);
    }
    return buffer[layers % 2];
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
    /* (reads the tree only; an accessor per leaf: an unregistered one costs nothing) */
    const FloatTree &source = tree;
    vw::for_each_index(origins.size(), [&](size_t n) {
        openvdb::tree::ValueAccessor<const FloatTree, false> access(source);
        Region r[2];
        gather(access, origins[n], r[0]);
        leaf_words(grown_region(r, layers), grown[n].words);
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
