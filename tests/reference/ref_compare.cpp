// vw_ref compare | info
#include "ref_common.h"

#include <openvdb/tools/Diagnostics.h>

#include <jansson.h>

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <map>
#include <memory>

namespace vwref {

namespace {

struct CmpResult {
    uint64_t activeA = 0, activeB = 0, onlyA = 0, onlyB = 0;
    double maxDiff = 0;
    bool nan = false; // a NaN difference (fails)
    std::string problem; // type/transform/class/background mismatch
    std::vector<std::string> details; // --verbose: worst voxel, first topology mismatches
};

template<typename V> std::string valStr(const V& v) { return openvdb::TypedMetadata<V>(v).str(); }
inline std::string coordStr(const openvdb::Coord& c)
{
    return "(" + std::to_string(c.x()) + "," + std::to_string(c.y()) + "," + std::to_string(c.z()) + ")";
}

// Active sets (tiles as voxels: voxelized copies) must match; max |a-b| on common voxels.
template<typename GridT>
void compareTyped(const GridT& a0, const openvdb::GridBase& b0base, CmpResult& R)
{
    auto bp = openvdb::gridConstPtrCast<GridT>(b0base.copyGrid());
    if (!bp) { R.problem = "type differs (" + a0.type() + " vs " + b0base.type() + ")"; return; }
    if (a0.transform() != bp->transform()) R.problem += " transform differs;";
    if (a0.getGridClass() != bp->getGridClass()) R.problem += " class differs;";
    if (absDiff(a0.background(), bp->background()) != 0) R.problem += " background differs;";
    using TreeT = typename GridT::TreeType;
    auto ta = std::make_unique<TreeT>(a0.tree()), tb = std::make_unique<TreeT>(bp->tree());
    ta->voxelizeActiveTiles();
    tb->voxelizeActiveTiles();
    openvdb::tree::ValueAccessor<const typename GridT::TreeType> accA(*ta), accB(*tb);
    std::string worst;
    for (auto it = ta->cbeginValueOn(); it; ++it) {
        ++R.activeA;
        typename GridT::ValueType vb;
        if (!accB.probeValue(it.getCoord(), vb)) {
            if (++R.onlyA <= 10) R.details.push_back("only in A " + coordStr(it.getCoord()) + " a=" + valStr(*it));
            continue;
        }
        const double d = absDiff(*it, vb);
        if (std::isnan(d)) R.nan = true;
        else if (d > R.maxDiff) {
            R.maxDiff = d;
            worst = "worst " + coordStr(it.getCoord()) + " a=" + valStr(*it) + " b=" + valStr(vb);
        }
    }
    for (auto it = tb->cbeginValueOn(); it; ++it) {
        ++R.activeB;
        if (!accA.isValueOn(it.getCoord()) && ++R.onlyB <= 10)
            R.details.push_back("only in B " + coordStr(it.getCoord()) + " b=" + valStr(*it));
    }
    if (!worst.empty()) R.details.push_back(worst);
}

} // namespace

int cmdCompare(int argc, char** argv)
{
    Args A(argc, argv, 2, {"verbose"});
    A.allow({"grid", "tol", "max-mismatch", "verbose"});
    if (A.pos.size() != 2)
        usage("usage: vw_ref compare A.vdb B.vdb [--grid NAME] [--tol T] [--max-mismatch N] [--verbose]");
    const bool verbose = A.has("verbose");
    const double tol = A.getDouble("tol", 1e-5);
    const long maxMismatch = A.getInt("max-mismatch", 0);
    const std::string only = A.get("grid", "");
    VdbFile fa = readVdb(A.pos[0]), fb = readVdb(A.pos[1]);
    std::map<std::string, openvdb::GridBase::Ptr> inB;
    for (auto& g : fb.grids) if (isWarpable(*g)) inB[g->getName()] = g;
    bool allOk = true, any = false;
    for (auto& ga : fa.grids) {
        const std::string name = ga->getName();
        if (!isWarpable(*ga) || (!only.empty() && name != only)) continue;
        any = true;
        auto itB = inB.find(name);
        if (itB == inB.end()) {
            std::printf("grid %s: only in A FAIL\n", name.c_str());
            allOk = false;
            continue;
        }
        CmpResult R;
        dispatch(*ga, [&](auto& a) { compareTyped(a, *itB->second, R); });
        inB.erase(itB);
        const bool ok = R.problem.empty() && R.onlyA + R.onlyB <= uint64_t(std::max(0L, maxMismatch)) &&
                        !R.nan && R.maxDiff <= tol;
        allOk = allOk && ok;
        std::printf("grid %s: active A=%" PRIu64 " B=%" PRIu64 " only_a=%" PRIu64 " only_b=%" PRIu64
                    " max_diff=%.9g %s%s\n", name.c_str(), R.activeA, R.activeB, R.onlyA, R.onlyB,
                    R.nan ? NAN : R.maxDiff, ok ? "ok" : "FAIL", R.problem.c_str());
        if (verbose) for (auto& d : R.details) std::printf("  %s\n", d.c_str());
    }
    for (auto& kv : inB) {
        if (!only.empty() && kv.first != only) continue;
        any = true;
        std::printf("grid %s: only in B FAIL\n", kv.first.c_str());
        allOk = false;
    }
    if (!any) fail("no float/vec3 grid to compare" + (only.empty() ? std::string() : " named '" + only + "'"));
    return allOk ? 0 : 1;
}

// ------------------------------------------------------------------------- info

namespace {

json_t* jsonVec(const Vec3d& v) { return json_pack("[fff]", v[0], v[1], v[2]); }
json_t* jsonCoord(const openvdb::Coord& c) { return json_pack("[iii]", c[0], c[1], c[2]); }

json_t* jsonMeta(const openvdb::MetaMap& m)
{
    json_t* o = json_object();
    for (auto it = m.beginMeta(); it != m.endMeta(); ++it)
        json_object_set_new(o, it->first.c_str(), json_string(it->second->str().c_str()));
    return o;
}

template<typename GridT>
void infoTyped(const GridT& g, json_t* o)
{
    using ValueT = typename GridT::ValueType;
    json_object_set_new(o, "background", json_string(openvdb::TypedMetadata<ValueT>(g.background()).str().c_str()));
    if constexpr (openvdb::VecTraits<ValueT>::IsVec) {
        double sum[3] = {0, 0, 0}; // Σ active vectors, a tile counting once per voxel
        for (auto it = g.tree().cbeginValueOn(); it; ++it)
            for (int k = 0; k < 3; ++k) sum[k] += double((*it)[k]) * double(it.getVoxelCount());
        json_t* a = json_array();
        for (int k = 0; k < 3; ++k) json_array_append_new(a, json_real(sum[k]));
        json_object_set_new(o, "vector_sum", a);
    }
    if constexpr (std::is_floating_point<ValueT>::value) {
        double mass = 0; // Σ active values, a tile counting once per voxel
        for (auto it = g.tree().cbeginValueOn(); it; ++it)
            mass += double(*it) * double(it.getVoxelCount());
        json_object_set_new(o, "mass", json_real(mass));
        // finite range of the active values, and how many are NaN / infinite
        double lo = 1e300, hi = -1e300;
        uint64_t nans = 0, infs = 0;
        for (auto it = g.tree().cbeginValueOn(); it; ++it) {
            const double v = double(*it);
            if (std::isnan(v)) ++nans;
            else if (std::isinf(v)) ++infs;
            else lo = std::min(lo, v), hi = std::max(hi, v);
        }
        if (lo <= hi) {
            json_object_set_new(o, "min_value", json_real(lo));
            json_object_set_new(o, "max_value", json_real(hi));
        }
        json_object_set_new(o, "nan_count", json_integer(json_int_t(nans)));
        json_object_set_new(o, "inf_count", json_integer(json_int_t(infs)));
        if (g.getGridClass() == openvdb::GRID_LEVEL_SET) {
            std::string msg = openvdb::tools::checkLevelSet(g);
            while (!msg.empty() && msg.back() == '\n') msg.pop_back();
            json_object_set_new(o, "half_width", json_real(double(g.background()) / g.voxelSize()[0]));
            json_object_set_new(o, "valid_levelset", json_boolean(msg.empty()));
            json_object_set_new(o, "levelset_check", json_string(msg.c_str()));
            // the value at the centre of the active bbox: negative for a closed surface
            // around it only if the inside got its sign (signed flood fill)
            const openvdb::CoordBBox box = g.evalActiveVoxelBoundingBox();
            const openvdb::Coord c = (box.min() + box.max()) >> 1;
            json_object_set_new(o, "value_at_centre", json_real(double(g.tree().getValue(c))));
        } else if (g.getGridClass() == openvdb::GRID_FOG_VOLUME) {
            std::string msg = openvdb::tools::checkFogVolume(g);
            while (!msg.empty() && msg.back() == '\n') msg.pop_back();
            json_object_set_new(o, "valid_fog", json_boolean(msg.empty()));
            json_object_set_new(o, "fog_check", json_string(msg.c_str()));
        }
    }
}

} // namespace

int cmdInfo(int argc, char** argv)
{
    Args A(argc, argv, 2, {"verbose"});
    A.allow({});
    if (A.pos.size() != 1) usage("usage: vw_ref info A.vdb");
    VdbFile f = readVdb(A.pos[0]);
    json_t* root = json_object();
    json_object_set_new(root, "file", json_string(A.pos[0].c_str()));
    json_object_set_new(root, "file_metadata", jsonMeta(*f.meta));
    json_t* arr = json_array();
    for (auto& g : f.grids) {
        json_t* o = json_object();
        json_object_set_new(o, "name", json_string(g->getName().c_str()));
        json_object_set_new(o, "type", json_string(g->valueType().c_str()));
        json_object_set_new(o, "tree_type", json_string(g->type().c_str()));
        json_object_set_new(o, "class", json_string(openvdb::GridBase::gridClassToString(g->getGridClass()).c_str()));
        json_object_set_new(o, "active_voxels", json_integer(json_int_t(g->activeVoxelCount())));
        json_object_set_new(o, "active_tiles", json_integer(json_int_t(g->baseTree().activeTileCount())));
        json_object_set_new(o, "leaf_count", json_integer(json_int_t(g->baseTree().leafCount())));
        const openvdb::CoordBBox bb = g->evalActiveVoxelBoundingBox();
        json_object_set_new(o, "index_bbox", bb.empty() ? json_null()
                                                        : json_pack("[oo]", jsonCoord(bb.min()), jsonCoord(bb.max())));
        json_object_set_new(o, "voxel_size", jsonVec(g->voxelSize()));
        json_object_set_new(o, "half_width", json_null());
        if (g->isType<openvdb::Vec3SGrid>() || g->isType<openvdb::Vec3DGrid>())
            json_object_set_new(o, "vector_type", json_string(openvdb::GridBase::vecTypeToString(g->getVectorType()).c_str()));
        dispatch(*g, [&](auto& typed) { infoTyped(typed, o); });
        json_object_set_new(o, "metadata", jsonMeta(*g));
        json_t* keys = json_array();
        for (auto it = g->beginMeta(); it != g->endMeta(); ++it) json_array_append_new(keys, json_string(it->first.c_str()));
        json_object_set_new(o, "metadata_keys", keys);
        json_array_append_new(arr, o);
    }
    json_object_set_new(root, "grids", arr);
    char* s = json_dumps(root, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17));
    std::printf("%s\n", s);
    free(s);
    json_decref(root);
    return 0;
}


// vw_ref sphere-error A.vdb --center x,y,z --radius R: how far a level set's active values
// near the surface (within 1.5 voxels) are from the exact signed distance to that sphere,
// in voxels; also its half width. Exit 0.
int cmdSphereError(int argc, char** argv)
{
    Args A(argc, argv, 2, {"verbose"});
    A.allow({"center", "radius"});
    if (A.pos.size() != 1 || !A.has("center") || !A.has("radius"))
        usage("usage: vw_ref sphere-error A.vdb --center x,y,z --radius R");
    const auto c3 = parseList(A.get("center", ""), 3, "--center");
    const openvdb::Vec3d c(c3[0], c3[1], c3[2]);
    const double R = A.getDouble("radius", 1.0);
    VdbFile f = readVdb(A.pos[0]);
    for (auto& base : f.grids) {
        auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
        if (!g || g->getGridClass() != openvdb::GRID_LEVEL_SET) continue;
        const double vx = g->voxelSize()[0];
        double worst = 0, sum = 0;
        size_t n = 0;
        for (auto it = g->tree().cbeginValueOn(); it; ++it) {
            const double d = (g->indexToWorld(it.getCoord()) - c).length() - R;
            if (std::abs(d) > 1.5 * vx) continue;
            const double e = std::abs(double(*it) - d) / vx;
            worst = std::max(worst, e), sum += e, ++n;
        }
        std::printf("grid %s: near-surface voxels %zu max_error %.5f mean_error %.5f voxels half_width %.3f\n",
                    g->getName().c_str(), n, worst, n ? sum / double(n) : 0.0,
                    double(g->background()) / vx);
    }
    return 0;
}

} // namespace vwref
