/* test_parallel_io.cpp - reading and writing leaf buffers on all threads.
 *
 * Writing: vw::write_grids_atomic, whose leaf buffers are compressed on all threads
 * (volume/vw_parallel_buffers.h), writes the same bytes as OpenVDB's own io::File::write:
 * whole files compared byte for byte, except the 36 characters of the archive's UUID,
 * which every write draws anew.
 *
 * Reading: vw::read_vdb_image, whose float and vec3 grids read their leaf buffers on all
 * threads (volume/vw_parallel_read.h), reads OpenVDB's file into the same trees as
 * OpenVDB's own io::Stream does over a plain file stream: every leaf's origin, value mask
 * and values bit for bit, every active tile; and the parallel path is the one that read
 * them (its leaf count).
 *
 * Grids: more leaves than one window of the parallel writer, leaves with one, two and many
 * inactive values, a level set, a vec3 grid, a grid saved as half floats, an instanced
 * tree, an empty grid and a grid type both leave to OpenVDB; blosc, zip and no
 * compression, at 1 and 2 threads. */
#include "expect.h"
#include "vw_internal.h"
#include "vw_parallel_buffers.h"
#include "vw_parallel_read.h"

#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <unistd.h>

namespace {

using openvdb::Coord;

using vw_test::expect;

/* 20 x 20 x 12 leaves (4 800: more than one window of 4 096) of random active voxels, and
 * an active tile; inactive values of one kind in the first third of the leaves, two in the
 * second, many in the rest (each a different path of io::writeCompressedValues). */
openvdb::FloatGrid::Ptr make_scattered() {
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("scattered");
    auto acc = grid->getAccessor();
    std::mt19937 random(11);
    std::uniform_real_distribution<float> value(-2.0f, 2.0f);
    std::uniform_int_distribution<int> voxel(0, 7);
    int leaf = 0;
    for (int x = 0; x < 20; ++x)
        for (int y = 0; y < 20; ++y)
            for (int z = 0; z < 12; ++z, ++leaf) {
                const Coord origin(8 * x - 80, 8 * y, 8 * z - 40);
                for (int n = 0; n < 40; ++n)
                    acc.setValueOn(origin + Coord(voxel(random), voxel(random), voxel(random)),
                                   value(random));
                const int kind = leaf % 3;
                for (int n = 0; n < 20 && kind > 0; ++n) {
                    const Coord c = origin + Coord(voxel(random), voxel(random), voxel(random));
                    if (!acc.isValueOn(c)) acc.setValueOff(c, kind == 1 ? 0.5f : value(random));
                }
            }
    grid->tree().addTile(2, Coord(1024, 0, 0), 1.0f, true); /* an active tile */
    return grid;
}

std::string read_all(const std::string &path) {
    std::ifstream is(path, std::ios_base::binary);
    std::ostringstream all;
    all << is.rdbuf();
    return std::move(all).str();
}

/* The archive header: magic (8), file version (4), library version (8), grid offsets
 * flag (1), then the UUID's 36 characters. */
constexpr size_t kUuidAt = 21, kUuidSize = 36;

std::string coord_text(const Coord &c) {
    return "(" + std::to_string(c.x()) + ", " + std::to_string(c.y()) + ", " +
           std::to_string(c.z()) + ")";
}

/* Two trees of one type the same: leaf by leaf (origin, value mask, the values' bits) and
 * active value by active value (tiles included). */
template <typename TreeT>
void expect_same_tree(const TreeT &a, const TreeT &b, const std::string &what) {
    expect(a.leafCount() == b.leafCount(), what + ": leaf counts " + std::to_string(a.leafCount()) +
                                               " and " + std::to_string(b.leafCount()));
    auto la = a.cbeginLeaf();
    auto lb = b.cbeginLeaf();
    for (; la && lb; ++la, ++lb) {
        const bool same = la->origin() == lb->origin() &&
                          la->getValueMask() == lb->getValueMask() &&
                          std::memcmp(la->buffer().data(), lb->buffer().data(),
                                      sizeof(typename TreeT::ValueType) * la->size()) == 0;
        if (!same) {
            expect(false, what + ": leaf at " + coord_text(la->origin()) + " differs");
            return;
        }
    }
    auto va = a.cbeginValueOn();
    auto vb = b.cbeginValueOn();
    for (; va && vb; ++va, ++vb) {
        if (va.getCoord() != vb.getCoord() || va.getDepth() != vb.getDepth() ||
            std::memcmp(&*va, &*vb, sizeof(*va)) != 0) {
            expect(false, what + ": active value at " + coord_text(va.getCoord()) + " differs");
            return;
        }
    }
    expect(!va && !vb, what + ": active value counts differ");
}

template <typename GridT>
bool expect_same_if(const openvdb::GridBase &a, const openvdb::GridBase &b,
                    const std::string &what) {
    if (!a.isType<GridT>()) return false;
    expect(b.isType<GridT>(), what + ": types differ");
    if (b.isType<GridT>())
        expect_same_tree(static_cast<const GridT &>(a).tree(), static_cast<const GridT &>(b).tree(),
                         what);
    return true;
}

/* The leaves of the float and vec3 trees of a file's grids (instances share a tree: read
 * once) */
size_t parallel_leaves(const openvdb::GridCPtrVec &grids) {
    size_t leaves = 0;
    std::vector<const openvdb::TreeBase *> seen;
    for (const auto &g : grids) {
        if (!g->isType<openvdb::FloatGrid>() && !g->isType<openvdb::Vec3SGrid>()) continue;
        if (std::find(seen.begin(), seen.end(), &g->baseTree()) != seen.end()) continue;
        seen.push_back(&g->baseTree());
        leaves += g->baseTree().leafCount();
    }
    return leaves;
}

/* OpenVDB's file read by vw::read_vdb_image and by io::Stream over a file stream (where
 * the grids read serially, as OpenVDB's own do) */
void compare_reads(const std::string &path, const openvdb::GridCPtrVec &grids,
                   const std::string &what) {
    const std::string image = read_all(path);
    const size_t before = vw::leaves_read_in_parallel();
    vw::ReadResult ours;
    try {
        ours = vw::read_vdb_image(image.data(), image.size());
    } catch (...) {
        expect(false, what + ": read_vdb_image threw: " + vw::describe_current_exception());
        return;
    }
    expect(vw::leaves_read_in_parallel() - before == parallel_leaves(grids),
           what + ": leaves read in parallel " +
               std::to_string(vw::leaves_read_in_parallel() - before) + ", expected " +
               std::to_string(parallel_leaves(grids)));
    std::ifstream file(path, std::ios_base::binary);
    openvdb::io::Stream stream(file, /*delayLoad=*/false); /* (else a copy, read by io::File) */
    const openvdb::GridPtrVecPtr all = stream.getGrids();
    std::map<std::string, openvdb::GridBase::Ptr> theirs; /* (matched by name) */
    for (const auto &g : *all)
        theirs[g->getName()] = g;
    expect(ours.grids->size() == theirs.size(), what + ": grid counts differ");
    for (const auto &g : *ours.grids) {
        const std::string grid = what + ", grid " + g->getName();
        const auto found = theirs.find(g->getName());
        expect(found != theirs.end(), grid + ": not in OpenVDB's read");
        if (found == theirs.end()) continue;
        if (!expect_same_if<openvdb::FloatGrid>(*g, *found->second, grid))
            expect_same_if<openvdb::Vec3SGrid>(*g, *found->second, grid);
    }
}

void compare(const openvdb::GridCPtrVec &grids, uint32_t compression, const std::string &what) {
    const std::string dir = "/tmp/vw_test_parallel_io." + std::to_string(getpid());
    const std::string ours = dir + ".ours.vdb", theirs = dir + ".openvdb.vdb";
    openvdb::MetaMap meta;
    meta.insertMeta("creator", openvdb::StringMetadata("test_parallel_buffers"));
    char err[512] = "";
    expect(vw::write_grids_atomic(ours.c_str(), grids, meta, compression, err, sizeof err) == 0,
           what + ": write_grids_atomic: " + err);
    openvdb::io::File file(theirs);
    file.setCompression(compression);
    file.write(grids, meta);
    file.close();
    std::string a = read_all(ours), b = read_all(theirs);
    expect(a.size() == b.size() && a.size() > kUuidAt + kUuidSize,
           what + ": sizes " + std::to_string(a.size()) + " and " + std::to_string(b.size()));
    if (a.size() == b.size() && a.size() > kUuidAt + kUuidSize) {
        a.replace(kUuidAt, kUuidSize, kUuidSize, '-');
        b.replace(kUuidAt, kUuidSize, kUuidSize, '-');
        size_t at = 0;
        while (at < a.size() && a[at] == b[at])
            ++at;
        expect(at == a.size(), what + ": first difference at byte " + std::to_string(at) + " of " +
                                   std::to_string(a.size()));
    }
    compare_reads(theirs, grids, what);
    std::remove(ours.c_str());
    std::remove(theirs.c_str());
}

} // namespace

int main() {
    vw::ensure_initialized(); /* OpenVDB, and the parallel leaf reading */
    auto scattered = make_scattered();
    auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(
        15.0f, openvdb::Vec3f(1.5f, -2.0f, 0.25f), 0.5f, 3.0f);
    sphere->setName("surface");
    auto half = sphere->deepCopy();
    half->setName("surface_half");
    half->setSaveFloatAsHalf(true);
    auto velocity = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    velocity->setName("vel");
    for (auto it = sphere->tree().cbeginValueOn(); it; ++it)
        velocity->tree().setValueOn(it.getCoord(), openvdb::Vec3s(*it, 2.0f * *it, -*it));
    auto instance = openvdb::FloatGrid::create(sphere->treePtr()); /* shares the tree */
    instance->setName("surface_instance");
    auto empty = openvdb::FloatGrid::create(3.0f);
    empty->setName("empty");
    auto ints = openvdb::Int32Grid::create(0);
    ints->setName("ints");
    ints->tree().setValueOn(Coord(1, 2, 3), 7);

    /* the wrapper for the types voxwarp warps only */
    expect(vw::with_parallel_buffers(openvdb::GridBase::ConstPtr(scattered)) != scattered,
           "a float grid is wrapped");
    expect(vw::with_parallel_buffers(openvdb::GridBase::ConstPtr(ints)) == ints,
           "an int grid is left to OpenVDB");

    const openvdb::GridCPtrVec grids{scattered, sphere, half, velocity, instance, empty, ints};
    const uint32_t blosc = openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK,
                   zip = openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK;
    for (int threads : {2, 1}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
        const std::string t = std::to_string(threads) + " thread(s), ";
        compare(grids, vw::default_compression(), t + "default compression");
        if (openvdb::io::Archive::hasBloscCompression()) compare(grids, blosc, t + "blosc");
        compare(grids, zip, t + "zip");
        compare(grids, openvdb::io::COMPRESS_NONE, t + "none");
        compare(grids, openvdb::io::COMPRESS_ACTIVE_MASK, t + "active mask only");
    }
    return vw_test::report("test_parallel_io", "all files written and read the same as OpenVDB's");
}
