// ls_finish_compare: which narrow-band renormalisation finishes a warped level set best
// (issue 12)? A sphere level set (radius R voxels, half width 3) scaled by (1.3, 0.8, 1)
// with GridTransformer + BoxSampler (a band whose distances are stretched unevenly, as a
// non-rigid warp leaves it), then finished by
//   rebuild:  tools::levelSetRebuild (mesh and back: voxwarp's --levelset-finish rebuild)
//   sdfToSdf: dilate + tools::sdfToSdf (fast sweeping from the band's own zero crossing) + trim
//   core+dilateSdf: phi / |grad phi| kept within a voxel of the surface, then
//             tools::dilateSdf sweeping outwards from it + trim (voxwarp's default)
//   tracker:  phi / |grad phi| (first-order correction), dilate, then
//             LevelSetTracker::normalize (N iterations, WENO5 / TVD-RK1) + prune
// Prints seconds, checkLevelSet, the eikonal fraction (inner band voxels with
// ||grad phi| - 1| <= 0.05) and the zero-crossing difference to the rebuild (max/mean
// |phi - phi_rebuild| over voxels with |phi| < 1 voxel), in voxels.
//   build/tests/bench/ls_finish_compare [R]
#include <openvdb/math/Operators.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/Diagnostics.h>
#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tools/GridTransformer.h>
#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetTracker.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

using openvdb::FloatGrid;

namespace {

double now()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

void trim(FloatGrid& g, float bg)
{
    for (auto it = g.tree().beginValueOn(); it; ++it) {
        if (std::fabs(*it) >= bg) it.setValueOff(), it.setValue(*it > 0 ? bg : -bg);
    }
    openvdb::tools::changeLevelSetBackground(g.tree(), bg);
    openvdb::tools::pruneLevelSet(g.tree());
}

FloatGrid::Ptr sweep(const FloatGrid& in, int layers)
{
    auto g = in.deepCopy();
    const float bg = g->background();
    openvdb::tools::signedFloodFill(g->tree());
    openvdb::tools::dilateActiveValues(g->tree(), layers, openvdb::tools::NN_FACE_EDGE,
                                       openvdb::tools::IGNORE_TILES);
    auto s = openvdb::tools::sdfToSdf(*g, 0.0f, 1);
    trim(*s, bg);
    return s;
}

FloatGrid::Ptr coreSweep(const FloatGrid& in, int layers)
{
    auto g = in.deepCopy();
    const float bg = g->background();
    const double dx = g->voxelSize()[0];
    openvdb::tools::signedFloodFill(g->tree());
    auto c = g->deepCopy();
    auto acc = g->getConstAccessor();
    for (auto it = c->tree().beginValueOn(); it; ++it) {
        using Grad = openvdb::math::ISGradient<openvdb::math::CD_2ND>;
        const double m = std::min(5.0, std::max(0.2, Grad::result(acc, it.getCoord()).length() / dx));
        const float d = float(*it / m);
        if (std::fabs(d) < dx) it.setValue(d);
        else it.setValueOff(), it.setValue(d > 0 ? bg : -bg);
    }
    auto s = openvdb::tools::dilateSdf(*c, layers, openvdb::tools::NN_FACE_EDGE, 1);
    trim(*s, bg);
    return s;
}

FloatGrid::Ptr tracker(const FloatGrid& in, int layers, int iterations)
{
    auto g = in.deepCopy();
    const float bg = g->background();
    const double dx = g->voxelSize()[0];
    openvdb::tools::signedFloodFill(g->tree());
    // first-order correction: phi / |grad phi| where the gradient is meaningful
    auto c = g->deepCopy();
    auto acc = g->getConstAccessor();
    for (auto it = c->tree().beginValueOn(); it; ++it) {
        using Grad = openvdb::math::ISGradient<openvdb::math::CD_2ND>;
        const double m = Grad::result(acc, it.getCoord()).length() / dx;
        if (m > 0.2 && m < 5 && std::fabs(*it) < bg) it.setValue(float(*it / m));
    }
    openvdb::tools::dilateActiveValues(c->tree(), layers, openvdb::tools::NN_FACE_EDGE,
                                       openvdb::tools::IGNORE_TILES);
    openvdb::tools::LevelSetTracker<FloatGrid> t(*c);
    t.setNormCount(iterations);
    t.setSpatialScheme(openvdb::math::FIRST_BIAS);
    t.setTemporalScheme(openvdb::math::TVD_RK1);
    t.normalize();
    trim(*c, bg);
    return c;
}

void report(const char* name, const FloatGrid& g, const FloatGrid& ref, double seconds)
{
    const double dx = g.voxelSize()[0];
    const float bg = g.background();
    auto acc = g.getConstAccessor();
    size_t inner = 0, good = 0;
    for (auto it = g.tree().cbeginValueOn(); it; ++it) {
        if (std::fabs(*it) >= bg) continue;
        bool in = true;
        for (int a = 0; a < 3 && in; ++a)
            for (int s = -1; s <= 1 && in; s += 2) {
                openvdb::Coord n = it.getCoord();
                n[a] += s;
                float v;
                in = acc.probeValue(n, v) && std::fabs(v) < bg;
            }
        if (!in) continue;
        using Grad = openvdb::math::ISGradient<openvdb::math::CD_2ND>;
        ++inner;
        good += std::fabs(Grad::result(acc, it.getCoord()).length() / dx - 1) <= 0.05;
    }
    auto racc = ref.getConstAccessor();
    double worst = 0, sum = 0;
    size_t n = 0;
    for (auto it = g.tree().cbeginValueOn(); it; ++it) {
        float r;
        if (std::fabs(*it) >= dx || !racc.probeValue(it.getCoord(), r)) continue;
        const double d = std::fabs(*it - r) / dx;
        worst = std::max(worst, d), sum += d, ++n;
    }
    const std::string check = openvdb::tools::checkLevelSet(g);
    std::printf("%-22s %7.3f s  active %9llu  check \"%s\"  eikonal %.4f  zero max %.4f mean "
                "%.4f voxels\n",
                name, seconds, (unsigned long long)g.activeVoxelCount(), check.c_str(),
                inner ? double(good) / double(inner) : 0.0, worst, n ? sum / double(n) : 0.0);
}

} // namespace

int main(int argc, char** argv)
{
    openvdb::initialize();
    const double R = argc > 1 ? std::atof(argv[1]) : 60.0;
    auto s = openvdb::tools::createLevelSetSphere<FloatGrid>(float(R), openvdb::Vec3f(0.3f, -0.2f, 0.1f),
                                                             1.0f, 3.0f);
    openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
    m.preScale(openvdb::Vec3d(1.3, 0.8, 1.0));
    openvdb::tools::GridTransformer T(m);
    auto w = s->copyWithNewTree();
    T.transformGrid<openvdb::tools::BoxSampler>(*s, *w);
    std::printf("sphere R %.0f voxels: %llu active in, %llu active warped\n", R,
                (unsigned long long)s->activeVoxelCount(),
                (unsigned long long)w->activeVoxelCount());
    double t0 = now();
    auto ref = openvdb::tools::levelSetRebuild(*w, 0.0f, 3.0f, 3.0f);
    report("rebuild", *ref, *ref, now() - t0);
    t0 = now();
    auto a = sweep(*w, 2);
    report("sdfToSdf", *a, *ref, now() - t0);
    t0 = now();
    auto cs = coreSweep(*w, 4);
    report("core + dilateSdf", *cs, *ref, now() - t0);
    for (int it : {2, 4, 8}) {
        t0 = now();
        auto b = tracker(*w, 2, it);
        char name[64];
        std::snprintf(name, sizeof name, "tracker normalize x%d", it);
        report(name, *b, *ref, now() - t0);
    }
    return 0;
}
