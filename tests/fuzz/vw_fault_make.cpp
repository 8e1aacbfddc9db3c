// vw_fault_make: small and odd .vdb files for the fuzz seed corpus and the fault tests,
// the ones tests/reference/vw_ref does not make (tiny grids in every compression, empty
// grids, NaN and infinite values, far-away voxels, huge tiles, frustum transforms).
//
//   vw_fault_make KIND OUT.vdb [--compression none|mask|zip|blosc] [--half]
//
// KIND: fog (a fog ball of radius 7 voxels with one active 8^3 tile inside), empty (a fog
// grid with no active voxels), nonfinite (fog with NaN, +inf and -inf voxels), nan-background,
// levelset, vec3, multi (fog with metadata and a bool grid), multi5 (vec3, fog, covariant
// vec3, bool and int32 grids), far (voxels near
// index +-2^30), huge-tile (one active 4096^3 root tile), frustum (a frustum transform).
// Voxel size 0.1, centred on index (20, 20, 20) so that one node of each level holds it
// (small files); every grid is named as voxwarp's tests expect ("density" for fog).
#include <openvdb/openvdb.h>
#include <openvdb/io/File.h>
#include <openvdb/math/Maps.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>

using openvdb::Coord;

namespace {

[[noreturn]] void usage(const std::string &why) {
    std::fprintf(stderr, "vw_fault_make: %s\nusage: vw_fault_make KIND OUT.vdb "
                         "[--compression none|mask|zip|blosc] [--half]\nKIND: fog, empty, nonfinite, "
                         "nan-background, levelset, vec3, multi, multi5, far, huge-tile, frustum\n",
                 why.c_str());
    std::exit(2);
}

openvdb::math::Transform::Ptr xform() { return openvdb::math::Transform::createLinearTransform(0.1); }

// A ball of radius r voxels around c: density 1 inside r-1.5, a ramp to 0 at r.
openvdb::FloatGrid::Ptr fog(Coord c = Coord(20, 20, 20), double r = 4.0) {
    auto g = openvdb::FloatGrid::create(0.0f);
    g->setName("density");
    g->setGridClass(openvdb::GRID_FOG_VOLUME);
    g->setTransform(xform());
    auto acc = g->getAccessor();
    const int n = int(std::ceil(r));
    for (int i = -n; i <= n; ++i)
        for (int j = -n; j <= n; ++j)
            for (int k = -n; k <= n; ++k) {
                const double d = std::sqrt(double(i * i + j * j + k * k));
                if (d < r) acc.setValue(c.offsetBy(i, j, k), float(std::min(1.0, (r - d) / 1.5)));
            }
    return g;
}

openvdb::Int32Grid::Ptr flags() {
    auto f = openvdb::Int32Grid::create(0);
    f->setName("flags");
    f->setTransform(xform());
    for (int i = 0; i < 3; ++i) f->tree().setValue(Coord(20 + i, 20, 20 - i), 7 - i);
    return f;
}

} // namespace

int main(int argc, char **argv) {
    if (argc < 3) usage("expected KIND OUT.vdb");
    const std::string kind = argv[1], out = argv[2];
    uint32_t compression = openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK;
    bool half = false;
    for (int i = 3; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--half") {
            half = true;
        } else if (a == "--compression" && i + 1 < argc) {
            const std::string c = argv[++i];
            if (c == "none") compression = openvdb::io::COMPRESS_NONE;
            else if (c == "mask") compression = openvdb::io::COMPRESS_ACTIVE_MASK;
            else if (c == "zip") compression = openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK;
            else if (c == "blosc") compression = openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK;
            else usage("unknown compression " + c);
        } else {
            usage("unknown option " + a);
        }
    }
    openvdb::initialize();
    openvdb::GridPtrVec grids;
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    if (kind == "fog") {
        auto g = fog(Coord(20, 20, 20), 7.0);
        g->tree().addTile(1, Coord(16, 16, 16), 1.0f, true); // an 8^3 active tile inside
        grids.push_back(g);
    } else if (kind == "empty") {
        auto g = fog();
        g->tree().clear();
        grids.push_back(g);
    } else if (kind == "nonfinite") {
        auto g = fog();
        auto acc = g->getAccessor();
        acc.setValue(Coord(20, 20, 20), nan);
        acc.setValue(Coord(21, 20, 20), inf);
        acc.setValue(Coord(19, 20, 20), -inf);
        acc.setValue(Coord(20, 22, 21), nan);
        acc.setValue(Coord(20, 18, 19), std::numeric_limits<float>::max());
        acc.setValue(Coord(22, 22, 22), -std::numeric_limits<float>::max());
        acc.setValue(Coord(21, 21, 21), std::numeric_limits<float>::denorm_min());
        grids.push_back(g);
    } else if (kind == "nan-background") {
        auto g = fog();
        auto h = openvdb::FloatGrid::create(nan);
        h->setName("density");
        h->setGridClass(openvdb::GRID_FOG_VOLUME);
        h->setTransform(xform());
        h->tree().topologyUnion(g->tree());
        for (auto it = g->tree().cbeginValueOn(); it; ++it) h->tree().setValue(it.getCoord(), *it);
        grids.push_back(h);
    } else if (kind == "levelset") {
        auto g = openvdb::FloatGrid::create(0.3f); // half width 3 voxels
        g->setName("surface");
        g->setGridClass(openvdb::GRID_LEVEL_SET);
        g->setTransform(xform());
        auto acc = g->getAccessor();
        for (int i = -8; i <= 8; ++i)
            for (int j = -8; j <= 8; ++j)
                for (int k = -8; k <= 8; ++k) {
                    const double d = 0.1 * (std::sqrt(double(i * i + j * j + k * k)) - 5.0);
                    if (std::fabs(d) < 0.3) acc.setValue(Coord(20 + i, 20 + j, 20 + k), float(d));
                }
        grids.push_back(g);
    } else if (kind == "vec3" || kind == "multi5") {
        auto d = fog();
        auto v = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        v->setName("vel");
        v->setTransform(xform());
        v->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
        v->tree().topologyUnion(d->tree());
        for (auto it = v->tree().beginValueOn(); it; ++it) {
            const Coord c = it.getCoord();
            it.setValue(openvdb::Vec3s(float(20 - c.y()), float(c.x() - 20), 0.5f));
        }
        grids.push_back(v);
        if (kind == "multi5") {
            d->insertMeta("vw_note", openvdb::StringMetadata("copied through"));
            grids.push_back(d);
            auto n = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
            n->setName("normal");
            n->setTransform(xform());
            n->setVectorType(openvdb::VEC_COVARIANT_NORMALIZE);
            n->tree().setValue(Coord(21, 22, 23), openvdb::Vec3s(0, 0, 1));
            grids.push_back(n);
            auto b = openvdb::BoolGrid::create(false);
            b->setName("mask");
            b->setTransform(xform());
            b->tree().setValue(Coord(21, 21, 21), true);
            grids.push_back(b);
        }
        if (kind == "multi5") grids.push_back(flags());
    } else if (kind == "multi") { // a fog grid with metadata and a bool grid (copied through)
        auto d = fog();
        d->insertMeta("vw_note", openvdb::StringMetadata("copied through"));
        d->insertMeta("vw_int", openvdb::Int32Metadata(42));
        grids.push_back(d);
        auto b = openvdb::BoolGrid::create(false);
        b->setName("mask");
        b->setTransform(xform());
        b->tree().setValue(Coord(21, 21, 21), true);
        grids.push_back(b);
    } else if (kind == "far") {
        auto g = fog(Coord((1 << 30) + 20, -(1 << 30) + 20, (1 << 29) + 20), 3.0);
        grids.push_back(g);
    } else if (kind == "huge-tile") {
        auto g = fog();
        g->tree().addTile(3, Coord(4096, 0, 0), 0.5f, true); // 4096^3 active voxels
        grids.push_back(g);
    } else if (kind == "frustum") {
        auto g = fog();
        openvdb::BBoxd box(openvdb::Vec3d(0, 0, 0), openvdb::Vec3d(40, 40, 40));
        g->setTransform(openvdb::math::Transform::createFrustumTransform(box, 0.5, 2.0, 0.1));
        grids.push_back(g);
    } else {
        usage("unknown KIND " + kind);
    }
    for (auto &g : grids) g->setSaveFloatAsHalf(half);
    try {
        openvdb::io::File file(out);
        file.setCompression(compression);
        openvdb::MetaMap meta;
        meta.insertMeta("vw_fault_make", openvdb::StringMetadata(kind));
        file.write(grids, meta);
        file.close();
    } catch (const std::exception &e) {
        std::fprintf(stderr, "vw_fault_make: %s: %s\n", out.c_str(), e.what());
        return 1;
    }
    return 0;
}
