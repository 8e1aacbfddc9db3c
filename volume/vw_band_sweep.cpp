/* vw_band_sweep.cpp - fast sweeping over a level set's narrow band, in place
 * (vw_band_sweep.h). */
#include "vw_band_sweep.h"

#include "vw_band_dilate.h"
#include "vw_leaf_faces.h"
#include "vw_plain_threads.h"

#include <openvdb/tree/LeafManager.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <unordered_map>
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

/* The voxels (bit 8y + z of a plane's word) on each anti-diagonal j + k = d of a sweep in
 * the y and z orders given by the index (bit 1: y descending, bit 0: z descending), where
 * j and k count the voxels along y and z in those orders. */
struct Diagonals {
    uint64_t mask[4][15];
    Diagonals() : mask{} {
        for (int o = 0; o < 4; ++o)
            for (int y = 0; y < 8; ++y)
                for (int z = 0; z < 8; ++z) {
                    const int j = o & 2 ? 7 - y : y, k = o & 1 ? 7 - z : z;
                    mask[o][j + k] |= uint64_t(1) << (8 * y + z);
                }
    }
};
const Diagonals kDiagonals;

/* What lies across a leaf's six faces (face f: axis f / 2, side f % 2, - then +): the leaf
 * there, or NULL where the tree has none, and then one tile covers that whole 8^3 region:
 * its value as a source (|w| / dx if active, else none: inf). Found once per sweep, since
 * the sweep writes leaf values only. */
struct Across {
    std::array<const Leaf *, 6> leaf;
    std::array<double, 6> tile;
};

/* Which of a leaf's voxels an update could still lower (the locking of Bak, McLaughlin and
 * Renzi 2010): a voxel's update reads only its six face neighbours, so once updated it
 * gives the same value again until one of them changes, and is skipped until then. The
 * output is the same as sweeping every voxel every time.
 *   dirty[x]: bit (y << 3 | z) of plane x, a voxel to update;
 *   sent[f]: this leaf's voxels on face f changed since the leaf across f last looked, in
 *   face bits (x faces: y << 3 | z; y faces: x << 3 | z; z faces: x << 3 | y). Only this
 *   leaf sets them and only the leaf across f clears them, and the two are never swept at
 *   once (they differ in colour). */
struct Locks {
    uint64_t dirty[8];
    uint64_t sent[6];
};

/* Byte b's bits spread to bits 0, 8, ..., 56 (a z face's y bits to its plane word). */
struct SpreadBytes {
    uint64_t bits[256];
    SpreadBytes() : bits{} {
        for (int b = 0; b < 256; ++b)
            for (int i = 0; i < 8; ++i)
                if (b >> i & 1) bits[b] |= uint64_t(1) << (8 * i);
    }
};
const SpreadBytes kSpread;

/* Marks dirty the voxels of this leaf next to those the leaves across its faces changed
 * since it last looked, and clears what they sent: the leaf across face f sent its face
 * f ^ 1, whose voxels lie next to this leaf's face f. */
void take_sent(uint64_t dirty[8], const std::array<Locks *, 6> &across) {
    for (int f = 0; f < 6; ++f) {
        if (!across[size_t(f)]) continue;
        uint64_t &sent = across[size_t(f)]->sent[f ^ 1];
        const uint64_t bits = sent;
        if (!bits) continue;
        sent = 0;
        const int side = f % 2 ? 7 : 0; /* this leaf's layer along face f's axis */
        switch (f / 2) {
        case 0:
            dirty[side] |= bits;
            break;
        case 1:
            for (int x = 0; x < 8; ++x)
                dirty[x] |= (bits >> (8 * x) & 0xFFu) << (8 * side);
            break;
        default:
            for (int x = 0; x < 8; ++x)
                dirty[x] |= kSpread.bits[bits >> (8 * x) & 0xFFu] << side;
        }
    }
}

/* After voxel (x, y, z) (bit = y << 3 | z) changed: its in-leaf neighbours dirty, and
 * those across a face told through sent. */
inline void mark_neighbours(Locks &locks, int x, int y, int z, int bit) {
    const uint64_t one = 1;
    if (x > 0)
        locks.dirty[x - 1] |= one << bit;
    else
        locks.sent[0] |= one << bit;
    if (x < 7)
        locks.dirty[x + 1] |= one << bit;
    else
        locks.sent[1] |= one << bit;
    if (y > 0)
        locks.dirty[x] |= one << (bit - 8);
    else
        locks.sent[2] |= one << (8 * x + z);
    if (y < 7)
        locks.dirty[x] |= one << (bit + 8);
    else
        locks.sent[3] |= one << (8 * x + z);
    if (z > 0)
        locks.dirty[x] |= one << (bit - 1);
    else
        locks.sent[4] |= one << (8 * x + y);
    if (z < 7)
        locks.dirty[x] |= one << (bit + 1);
    else
        locks.sent[5] |= one << (8 * x + y);
}

/* One leaf's voxels in sweep order (sx, sy, sz: +1 ascending, -1 descending), each
 * non-frozen active voxel that locks marks dirty lowered to its upwind update. A voxel
 * lowered to a value of magnitude `kept` or more marks no neighbours: an upwind update
 * reads only the neighbours below its result, so the values below `kept` never depend on
 * it (they converge to what they would with it marked), and the caller drops the rest.
 * Returns the largest change, in voxels. The leaf's masks are read as eight 64-bit words,
 * word x holding bit (y << 3 | z): an in-leaf neighbour's activity is one bit of a word. */
double sweep_leaf(Leaf &leaf, const Across &across, const Leaf::NodeMaskType &frozen, double inv_dx,
                  float kept, const int s[3], Locks &locks) {
    /* values and active bits read straight from the buffers (a buffer's every access
     * otherwise checks whether it is loaded), this leaf's and those of the six across its
     * faces (another colour each: not written while this colour sweeps) */
    float *value = leaf.buffer().data();
    uint64_t on[8], work[8];
    for (int x = 0; x < 8; ++x) {
        on[x] = leaf.getValueMask().getWord<uint64_t>(openvdb::Index(x));
        work[x] = on[x] & ~frozen.getWord<uint64_t>(openvdb::Index(x));
    }
    const double inf = std::numeric_limits<double>::infinity();
    const float *across_value[3][2];
    const Leaf::NodeMaskType *across_on[3][2];
    for (int f = 0; f < 6; ++f) {
        const Leaf *l = across.leaf[size_t(f)];
        across_value[f / 2][f % 2] = l ? l->buffer().data() : nullptr;
        across_on[f / 2][f % 2] = l ? &l->getValueMask() : nullptr;
    }
    /* a neighbour inside this leaf is read from it directly (it may have been lowered a
     * moment ago), one outside from the leaf across that face (or, with none, through the
     * tree: a tile, Across); one outside the band is no source (its value is only the
     * background) */
    auto inside = [&](openvdb::Index m, uint64_t word, int bit) {
        return word >> bit & 1u ? std::fabs(double(value[m])) * inv_dx : inf;
    };
    auto outside = [&](int q, int side, int nx, int ny, int nz) {
        const float *other = across_value[q][side];
        if (!other) return across.tile[size_t(2 * q + side)];
        const openvdb::Index m = Leaf::coordToOffset(openvdb::Coord(nx & 7, ny & 7, nz & 7));
        return across_on[q][side]->isOn(m) ? std::fabs(double(other[m])) * inv_dx : inf;
    };
    double change = 0.0;
    for (int i = 0; i < 8; ++i) {
        const int x = s[0] > 0 ? i : 7 - i;
        if (!(work[x] & locks.dirty[x])) continue;
        /* the plane's voxels by anti-diagonals of the sweep's (j, k): a voxel reads its
         * y and z neighbours on the diagonals before (updated) and after (not yet), as it
         * does in row order, so the values are the same; the voxels of one diagonal do not
         * read each other, and their updates (a dependent chain of a square root and a
         * division each) overlap */
        const uint64_t(&diagonal)[15] = kDiagonals.mask[(s[1] < 0) << 1 | (s[2] < 0)];
        for (int d = 0; d < 15; ++d) {
            /* (a diagonal's voxels are not each other's neighbours: none of them is
             * marked dirty again while it is swept) */
            uint64_t todo = work[x] & locks.dirty[x] & diagonal[d];
            locks.dirty[x] &= ~todo;
            for (; todo; todo &= todo - 1) {
                const int bit = __builtin_ctzll(todo), y = bit >> 3, z = bit & 7;
                const openvdb::Index n = openvdb::Index(64 * x + bit);
                const float v = value[n];
                const double a =
                    std::min(x > 0 ? inside(n - 64, on[x - 1], bit) : outside(0, 0, -1, y, z),
                             x < 7 ? inside(n + 64, on[x + 1], bit) : outside(0, 1, 8, y, z));
                const double b =
                    std::min(y > 0 ? inside(n - 8, on[x], bit - 8) : outside(1, 0, x, -1, z),
                             y < 7 ? inside(n + 8, on[x], bit + 8) : outside(1, 1, x, 8, z));
                const double c =
                    std::min(z > 0 ? inside(n - 1, on[x], bit - 1) : outside(2, 0, x, y, -1),
                             z < 7 ? inside(n + 1, on[x], bit + 1) : outside(2, 1, x, y, 8));
                const double old = std::fabs(double(v));
                const double u = godunov(a, b, c) / inv_dx;
                /* (a u below the value by less than its float's rounding stores the same
                 * float: no change, or a settled leaf would never look settled) */
                const float lowered = float(v < 0.0f ? -u : u);
                if (u < old && lowered != v) {
                    value[n] = lowered;
                    change = std::max(change, old - u);
                    if (lowered < kept && lowered > -kept) mark_neighbours(locks, x, y, z, bit);
                }
            }
        }
    }
    for (int x = 0; x < 8; ++x) /* (a frozen or inactive voxel is never swept) */
        locks.dirty[x] &= work[x];
    return change * inv_dx;
}

} // namespace

namespace vw {

void sweep_band_in_place(FloatGrid &grid, int layers, float kept) {
    FloatTree &tree = grid.tree();
    const float bg = grid.background();
    const double inv_dx = 1.0 / grid.voxelSize()[0];
    /* the seeds, as a bit mask of the same topology (64 bytes a leaf) */
    openvdb::MaskTree frozen(tree, false, openvdb::TopologyCopy());
    vw::dilate_face_edge(tree, layers);
    openvdb::tree::LeafManager<FloatTree> leaves(tree);
    /* the new voxels start unreached (the largest float, not the background: a sweep
     * several layers out finds distances beyond it), with the sign their inactive value
     * had */
    const float far = std::numeric_limits<float>::max();
    std::vector<const openvdb::MaskTree::LeafNodeType *> seeds(leaves.leafCount());
    /* every pass over the leaves on the same plain threads, started once (TSan sees them
     * all) */
    vw::PlainTeam team;
    team.for_each_index(leaves.leafCount(), [&](size_t n) {
        Leaf &leaf = leaves.leaf(n);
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
    /* A voxel is swept only while something it reads has changed since it was last swept
     * (Locks): most of a band settles in the first orders, so the sweeps after them visit
     * only the voxels next to what still moves, and a leaf with none is skipped. */
    const size_t count = leaves.leafCount();
    std::unordered_map<const Leaf *, size_t> index_of;
    for (size_t n = 0; n < count; ++n)
        index_of.emplace(&leaves.leaf(n), n);
    /* across[n]: what lies across leaf n's faces (Across); locks[n]: leaf n's voxels to
     * sweep, all at first (Locks), and across_locks[n][f] those of the leaf across face f,
     * or NULL */
    std::vector<Across> across(count);
    std::vector<Locks> locks(count);
    std::vector<std::array<Locks *, 6>> across_locks(count);
    const double inf = std::numeric_limits<double>::infinity();
    team.for_each_index(count, [&](size_t n) {
        const vw::LeafFaces faces(tree, leaves.leaf(n).origin());
        for (size_t f = 0; f < 6; ++f) {
            const Leaf *l = faces.leaf[f];
            across[n].leaf[f] = l;
            across[n].tile[f] = faces.tile_on[f] ? std::fabs(double(faces.tile[f])) * inv_dx : inf;
            across_locks[n][f] = l ? &locks[index_of.at(l)] : nullptr;
        }
        std::fill(std::begin(locks[n].dirty), std::end(locks[n].dirty), ~uint64_t(0));
        std::fill(std::begin(locks[n].sent), std::end(locks[n].sent), uint64_t(0));
    });
    /* 8 orders a round; rounds until nothing moves by 1e-4 voxels (a band a few voxels
     * wide settles in one or two) */
    for (int round = 0; round < 2 * layers + 2; ++round) {
        double moved = 0.0;
        for (int order = 0; order < 8; ++order) {
            const int s[3] = {order & 1 ? -1 : 1, order & 2 ? -1 : 1, order & 4 ? -1 : 1};
            for (const std::vector<size_t> &list : colour) {
                std::vector<double> change(list.size(), 0.0);
                team.for_each_index(list.size(), [&](size_t i) {
                    const size_t n = list[i];
                    take_sent(locks[n].dirty, across_locks[n]);
                    uint64_t dirty = 0;
                    for (uint64_t word : locks[n].dirty)
                        dirty |= word;
                    if (!dirty) return; /* nothing it reads has changed */
                    change[i] = sweep_leaf(leaves.leaf(n), across[n],
                                           seeds[n] ? seeds[n]->getValueMask() : none, inv_dx, kept,
                                           s, locks[n]);
                });
                for (double c : change)
                    moved = std::max(moved, c);
            }
        }
        if (moved < 1e-4) break;
    }
    /* a voxel no seed reached (none within `layers`) leaves the band */
    team.for_each_index(leaves.leafCount(), [&](size_t n) {
        for (auto it = leaves.leaf(n).beginValueOn(); it; ++it)
            if (std::fabs(*it) == far) it.setValueOff(), it.setValue(*it < 0.0f ? -bg : bg);
    });
}

} // namespace vw
