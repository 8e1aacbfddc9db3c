// vw_ref levelset-quality A.vdb [--against B.vdb] [--grid NAME] [--eikonal-tol E]
//     [--min-eikonal F] [--max-zero-diff Z] [--half-width H]
// How good a narrow-band level set is, by OpenVDB's own measures and two of ours:
//  - check: tools::checkLevelSet's 9 checks in its order, through tools::CheckLevelSet
//    ("" = valid); --half-width H sets the smallest background in voxels its background
//    check accepts (checkLevelSet's: 3; the bunny of tests/data/fetch-meshes, made by
//    vdb_tool, has 2.99999993 by float rounding and fails it as it comes);
//  - eikonal: the fraction of the band's inner voxels (active, |phi| < background, and all
//    6 face neighbours the same: the band without its outermost layer) where |grad phi|,
//    by second-order central differences (math::ISGradient<CD_2ND>) / voxel size, is
//    within E (default 0.05) of 1;
//  - with --against B: zero crossing, max and mean |phi_A - phi_B| in voxels over the
//    voxels active in both with |phi_A| < 1 voxel (A's surface against B's there), and the
//    fraction of them within 0.1 voxel ("zero_within");
//  - --checks N: only checkLevelSet's first N checks (as checkLevelSet(grid, N)), e.g. 8 for
//    shapes thinner than the band, whose zero crossings no SDF makes Eikonal by check 9's
//    upwind gradient (the bunny's ears: its own file fails it);
//  - --min-eikonal-of B.vdb: the eikonal fraction must be at least B's less 0.01.
// Prints one line per level-set grid; exit 1 if a check fails or a bound given is broken.
#include "ref_common.h"

#include <openvdb/math/Operators.h>
#include <openvdb/tools/Diagnostics.h>

#include <algorithm>

namespace vwref {

namespace {

openvdb::FloatGrid::Ptr findLevelSet(const VdbFile& f, const std::string& name)
{
    for (auto& base : f.grids) {
        auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
        if (!g || g->getGridClass() != openvdb::GRID_LEVEL_SET) continue;
        if (name.empty() || g->getName() == name) return g;
    }
    return nullptr;
}

struct Eikonal {
    size_t inner = 0, good = 0;
    double worst = 0;
};

Eikonal eikonal(const openvdb::FloatGrid& g, double tol)
{
    Eikonal e;
    const float bg = g.background();
    const double dx = g.voxelSize()[0];
    auto acc = g.getConstAccessor();
    static const openvdb::Coord kFace[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},
                                            {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (auto it = g.tree().cbeginValueOn(); it; ++it) {
        if (std::fabs(*it) >= bg) continue;
        const openvdb::Coord ijk = it.getCoord();
        bool inner = true;
        for (int n = 0; n < 6 && inner; ++n) {
            float v;
            inner = acc.probeValue(ijk + kFace[n], v) && std::fabs(v) < bg;
        }
        if (!inner) continue;
        using Grad = openvdb::math::ISGradient<openvdb::math::CD_2ND>;
        const double m = Grad::result(acc, ijk).length() / dx;
        ++e.inner;
        if (std::fabs(m - 1.0) <= tol) ++e.good;
        e.worst = std::max(e.worst, std::fabs(m - 1.0));
    }
    return e;
}

} // namespace

int cmdLevelSetQuality(int argc, char** argv)
{
    Args A(argc, argv, 2, {});
    A.allow({"against", "grid", "eikonal-tol", "min-eikonal", "max-zero-diff", "half-width",
             "checks", "min-zero-within", "min-eikonal-of"});
    if (A.pos.size() != 1)
        usage("usage: vw_ref levelset-quality A.vdb [--against B.vdb] [--grid NAME] "
              "[--eikonal-tol E] [--min-eikonal F] [--max-zero-diff Z] [--half-width H] "
              "[--checks N] [--min-zero-within F] [--min-eikonal-of B.vdb]");
    const std::string name = A.get("grid", "");
    const double tol = A.getDouble("eikonal-tol", 0.05);
    VdbFile f = readVdb(A.pos[0]);
    auto g = findLevelSet(f, name);
    if (!g) fail(A.pos[0] + ": no level-set grid" + (name.empty() ? "" : " named " + name));
    int rc = 0;
    openvdb::tools::CheckLevelSet<openvdb::FloatGrid> c(*g);
    std::string msg = c.checkValueType();
    if (msg.empty()) msg = c.checkClassType();
    if (msg.empty()) msg = c.checkTransform();
    if (msg.empty()) msg = c.checkBackground(A.getDouble("half-width", openvdb::LEVEL_SET_HALF_WIDTH));
    if (msg.empty()) msg = c.checkTiles();
    if (msg.empty()) msg = c.checkFinite();
    if (msg.empty()) msg = c.checkRange();
    if (msg.empty()) msg = c.checkInactiveValues();
    const long checks = A.getInt("checks", 9);
    if (msg.empty() && checks > 8) msg = c.checkEikonal();
    while (!msg.empty() && msg.back() == '\n') msg.pop_back();
    if (!msg.empty()) rc = 1;
    const Eikonal e = eikonal(*g, tol);
    const double frac = e.inner ? double(e.good) / double(e.inner) : 0.0;
    if (A.has("min-eikonal") && frac < A.getDouble("min-eikonal", 0)) rc = 1;
    if (A.has("min-eikonal-of")) {
        VdbFile fo = readVdb(A.get("min-eikonal-of", ""));
        auto o = findLevelSet(fo, name.empty() ? g->getName() : name);
        if (!o) fail(A.get("min-eikonal-of", "") + ": no level-set grid named " + g->getName());
        const Eikonal eo = eikonal(*o, tol);
        const double of = eo.inner ? double(eo.good) / double(eo.inner) : 0.0;
        std::printf("(eikonal of %s: %.5f) ", A.get("min-eikonal-of", "").c_str(), of);
        if (frac < of - 0.01) rc = 1;
    }
    std::printf("grid %s: check \"%s\" active %llu inner %zu eikonal %.5f (|grad|-1 within %g; "
                "worst %.3f) half_width %.3f",
                g->getName().c_str(), msg.c_str(),
                (unsigned long long)g->activeVoxelCount(), e.inner, frac, tol, e.worst,
                double(g->background()) / g->voxelSize()[0]);
    if (A.has("against")) {
        VdbFile fb = readVdb(A.get("against", ""));
        auto b = findLevelSet(fb, name.empty() ? g->getName() : name);
        if (!b) fail(A.get("against", "") + ": no level-set grid named " + g->getName());
        const double dx = g->voxelSize()[0];
        auto bacc = b->getConstAccessor();
        double worst = 0, sum = 0;
        size_t n = 0, within = 0;
        for (auto it = g->tree().cbeginValueOn(); it; ++it) {
            float vb;
            if (std::fabs(*it) >= dx || !bacc.probeValue(it.getCoord(), vb)) continue;
            const double d = std::fabs(double(*it) - double(vb)) / dx;
            worst = std::max(worst, d), sum += d, ++n, within += d <= 0.1;
        }
        const double fw = n ? double(within) / double(n) : 0.0;
        if (n == 0 || (A.has("max-zero-diff") && worst > A.getDouble("max-zero-diff", 0))) rc = 1;
        if (A.has("min-zero-within") && fw < A.getDouble("min-zero-within", 0)) rc = 1;
        std::printf(" zero_voxels %zu zero_max %.5f zero_mean %.5f zero_within %.5f", n, worst,
                    n ? sum / double(n) : 0.0, fw);
    }
    std::printf("\n");
    return rc;
}

} // namespace vwref
