// vw_ref: the independent reference ("oracle") for voxwarp's tests, built on OpenVDB's own
// tools and written from CONTRACT.md alone. See tests/reference/README.md for usage.
#include "ref_mapping.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cstring>

namespace vwref {

// jacobian-folds: evaluate the contract's (inverse) mapping x(y) on a world-space lattice
// y = box.min + h (i, j, k); per lattice cell, J = ∂x/∂y from the cell's corner values
// (each column the mean of the 4 edge differences along that axis, / h); count det J <= 0.
int cmdJacobianFolds(int argc, char** argv)
{
    Args A(argc, argv, 2, {});
    A.allow({"box", "step", "voxel"});
    if (A.pos.size() != 1 || !A.has("box") || !A.has("step"))
        usage("usage: vw_ref jacobian-folds SCENE.json --box x0,y0,z0,x1,y1,z1 --step h [--voxel V]");
    const auto b = parseList(A.get("box", ""), 6, "--box");
    const double h = A.getDouble("step", 0), voxel = A.getDouble("voxel", 0.1);
    if (!(h > 0) || !(voxel > 0)) usage("--step and --voxel must be > 0");
    const Scene scene = loadScene(A.pos[0]);
    const Vec3d lo(b[0], b[1], b[2]);
    int n[3];
    for (int a = 0; a < 3; ++a) {
        n[a] = int(std::floor((b[a + 3] - b[a]) / h + 1e-9)) + 1;
        if (n[a] < 2) usage("--box must span at least one --step along every axis");
    }
    if (double(n[0]) * n[1] * n[2] > 1e8) usage("lattice too large (> 1e8 nodes)");
    auto at = [&](int i, int j, int k) { return (size_t(i) * n[1] + j) * n[2] + k; };
    std::vector<Vec3d> X(size_t(n[0]) * n[1] * n[2]);
    tbb::parallel_for(0, n[0], [&](int i) {
        for (int j = 0; j < n[1]; ++j)
            for (int k = 0; k < n[2]; ++k)
                X[at(i, j, k)] = scene.inverseMap(lo + h * Vec3d(i, j, k), voxel);
    });
    struct Acc { uint64_t folds = 0; double minDet = 1e300; };
    std::vector<Acc> acc(size_t(n[0] - 1));
    tbb::parallel_for(0, n[0] - 1, [&](int i) {
        Acc& R = acc[size_t(i)];
        for (int j = 0; j + 1 < n[1]; ++j)
            for (int k = 0; k + 1 < n[2]; ++k) {
                Vec3d c[3] = {Vec3d(0.0), Vec3d(0.0), Vec3d(0.0)};
                for (int p = 0; p < 2; ++p)
                    for (int q = 0; q < 2; ++q) {
                        c[0] += X[at(i + 1, j + p, k + q)] - X[at(i, j + p, k + q)];
                        c[1] += X[at(i + p, j + 1, k + q)] - X[at(i + p, j, k + q)];
                        c[2] += X[at(i + p, j + q, k + 1)] - X[at(i + p, j + q, k)];
                    }
                const double d = M3::fromCols(c[0], c[1], c[2]).det() / (64.0 * h * h * h);
                if (!(d > 0)) ++R.folds;
                R.minDet = std::min(R.minDet, d);
            }
    });
    Acc T;
    for (const Acc& R : acc) { T.folds += R.folds; T.minDet = std::min(T.minDet, R.minDet); }
    const uint64_t cells = uint64_t(n[0] - 1) * (n[1] - 1) * (n[2] - 1);
    std::printf("cells=%llu folds=%llu min_det=%.9g\n", (unsigned long long)cells,
                (unsigned long long)T.folds, T.minDet);
    return 0;
}

// map: the contract's inverse mapping x(y) at world points read from stdin ("x y z" lines),
// printed one per line with 17 significant digits.
int cmdMap(int argc, char** argv)
{
    Args A(argc, argv, 2, {});
    A.allow({"voxel"});
    if (A.pos.size() != 1) usage("usage: vw_ref map SCENE.json [--voxel V] < points");
    const double voxel = A.getDouble("voxel", 0.1);
    if (!(voxel > 0)) usage("--voxel must be > 0");
    const Scene scene = loadScene(A.pos[0]);
    double x, y, z;
    while (std::scanf("%lf %lf %lf", &x, &y, &z) == 3) {
        const Vec3d r = scene.inverseMap(Vec3d(x, y, z), voxel);
        std::printf("%.17g %.17g %.17g\n", r[0], r[1], r[2]);
    }
    return 0;
}

} // namespace vwref

static const char* kUsage =
    "usage: vw_ref COMMAND ...\n"
    "  make KIND OUT.vdb [--voxel V] [--radius R] [--center x,y,z]\n"
    "       KIND: fog-sphere levelset-sphere vec3 multi smooth-fog uniform-vel frustum\n"
    "  voxelize IN.vdb OUT.vdb\n"
    "  transform SCENE.json IN.vdb OUT.vdb [--sampler S] [--grid NAME]...\n"
    "  resample SCENE.json IN.vdb OUT.vdb [--sampler point|linear|quadratic] [--grid NAME]...\n"
    "           [--literal] [--method box|resampler] [--pad N] [--bbox i0,j0,k0,i1,j1,k1]\n"
    "           [--levelset-rebuild] [--no-snap]\n"
    "  compare A.vdb B.vdb [--grid NAME] [--tol T] [--max-mismatch N]\n"
    "  info A.vdb\n"
    "  make-mantaflow OUT.vdb [--res N] [--compression blosc|zip|none] [--full-float] [--expect rotz90]\n"
    "  sphere-error A.vdb --center x,y,z --radius R   (level set vs the exact sphere distance)\n"
    "  levelset-quality A.vdb [--against B.vdb] [--grid NAME] [--eikonal-tol E] [--min-eikonal F]\n"
    "           [--max-zero-diff Z]   (checkLevelSet, |grad phi| over the band, zero crossing vs B)\n"
    "  jacobian-folds SCENE.json --box x0,y0,z0,x1,y1,z1 --step h [--voxel V]\n"
    "  map SCENE.json [--voxel V] < points   (x y z per line -> the inverse-mapped point)\n"
    "  resample-to IN.vdb OUT.vdb (--voxel-size S | --like REF.vdb)   (tools::resampleToMatch)\n"
    "  make-coords OUT.vdb [--voxel V] [--half H]\n"
    "  forward-check SCENE.json WARPED.vdb --voxel V [--max-error E] [--margin M] [--half H]\n"
    "                [--tets PREFIX]\n"
    "  map-check SCENE.json MAP.vdb --voxel V [--grid NAME] [--max-error E] [--forward]\n";

int main(int argc, char** argv)
{
    using namespace vwref;
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        std::fputs(kUsage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    openvdb::initialize();
    const std::string cmd = argv[1];
    try {
        if (cmd == "make") return cmdMake(argc, argv);
        if (cmd == "make-mantaflow") return cmdMakeMantaflow(argc, argv);
        if (cmd == "voxelize") return cmdVoxelize(argc, argv);
        if (cmd == "transform") return cmdTransform(argc, argv);
        if (cmd == "resample") return cmdResample(argc, argv);
        if (cmd == "compare") return cmdCompare(argc, argv);
        if (cmd == "info") return cmdInfo(argc, argv);
        if (cmd == "sphere-error") return cmdSphereError(argc, argv);
        if (cmd == "levelset-quality") return cmdLevelSetQuality(argc, argv);
        if (cmd == "jacobian-folds") return cmdJacobianFolds(argc, argv);
        if (cmd == "map") return cmdMap(argc, argv);
        if (cmd == "resample-to") return cmdResampleTo(argc, argv);
        if (cmd == "make-coords") return cmdMakeCoords(argc, argv);
        if (cmd == "forward-check") return cmdForwardCheck(argc, argv);
        if (cmd == "map-check") return cmdMapCheck(argc, argv);
        usage("unknown command '" + cmd + "' (try --help)");
    } catch (const RefError& e) {
        std::fprintf(stderr, "vw_ref: %s\n", e.what());
        return e.code;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vw_ref: %s\n", e.what());
        return 1;
    }
}
