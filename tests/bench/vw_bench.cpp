// vw_bench: voxwarp's engine against OpenVDB 10, side by side in one process, on the same
// inputs (docs/performance.md says what is measured and how to read it).
//
//   vw_bench [--quick] [--threads 1,2] [--features 4,16,64] [--inputs fog,levelset,bunny]
//            [--reps N] [--all-reps] [--verify] [--no-memory] [--no-error] [--keep] [--dir DIR]
//            [--strict] [--voxwarp-only] [--no-affine] [--no-features] [--no-cages]
//            [--no-ffd] [--no-bend] [--bunny FOG.vdb] [--wait-quiet S]
//
// Inputs are made here with OpenVDB's own tools (a fog sphere with interior active tiles
// and a narrow-band level set sphere of the same extent), written to a temporary folder and
// opened through vw_file_open, so voxwarp reads them via its normal NanoVDB path; OpenVDB's
// side samples the same grids in memory. Only the warp itself is timed on both sides.
//
// Cages (issue 11): "tets 10k", a twisted box cage around the fog sphere meshed by TetGen to
// about 10 000 tetrahedra, against voxwarp's own affine throughput on the same input (there
// is no OpenVDB counterpart); and the cage build (TetGen + harmonic solve) for a
// 1 016-vertex box surface, timed through vw_cage_build. The tets case's cage is meshed
// once, before the timed runs (its build time is printed on its own), and handed to the
// warp as the .node/.ele mesh it gave: the throughput is the warp's, as the affine case's
// is, and the issue's two targets (throughput, cage build) are measured apart.
//
// FFD (issue 10): "ffd 4x4x4", a Bernstein lattice around a real fog volume (the Stanford
// bunny at dim=256 from tests/data/fetch-meshes' cache; skipped with a line if it is not
// there), against voxwarp's own affine warp of the same input and against GridResampler with
// a functor that inverts the same FFD by Newton (its own Bernstein evaluation, written here).
//
// Issue 12's own scene: "issue features 16" on the same bunny (with --inputs bunny and
// features enabled): 16 points and segments at random active voxels moved by up to 4% of
// its largest side, a = 5% of it; against GridResampler with the reference functor.
//
// Exit status: 0 done (targets are reported, PASS or MISS); 1 an error, or the default
// mode broke its error bound; with --strict also 1 when a speed or memory target is missed.

extern "C" {
#include "cage/tetmesh.h"
#include "core/sampler.h"
#include "engine/adaptive.h"
#include "engine/mapping.h"
#include "engine/occupancy.h"
#include "engine/region.h"
#include "engine/warp.h"
#include "scene/scene.h"
#include "vw_volume.h"
}

#include "ref_mapping.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/FastSweeping.h>
#include <openvdb/tools/GridTransformer.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <tbb/global_control.h>
#include <tbb/version.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

using openvdb::Coord;
using openvdb::FloatGrid;
using openvdb::Vec3d;

namespace {

// ------------------------------------------------------------------ small utilities

double now()
{
    using C = std::chrono::steady_clock;
    return std::chrono::duration<double>(C::now().time_since_epoch()).count();
}

double cpuSeconds()
{
    rusage u;
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec) +
           double(u.ru_stime.tv_sec) + 1e-6 * double(u.ru_stime.tv_usec);
}

// CPU seconds all processes of the machine have used (/proc/stat): with this process's
// own CPU time it shows how much of a measurement other processes took.
double machineBusySeconds()
{
    std::ifstream in("/proc/stat");
    std::string cpu;
    double v[8] = {0};
    in >> cpu;
    for (double& x : v) in >> x;
    if (cpu != "cpu") return 0;
    // user nice system idle iowait irq softirq steal
    return (v[0] + v[1] + v[2] + v[5] + v[6] + v[7]) / double(sysconf(_SC_CLK_TCK));
}

[[noreturn]] void die(const char* fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    std::fprintf(stderr, "vw_bench: ");
    std::vfprintf(stderr, fmt, ap);
    std::fprintf(stderr, "\n");
    va_end(ap);
    std::exit(1);
}

std::string fmt(const char* f, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, f);
    std::vsnprintf(buf, sizeof buf, f, ap);
    va_end(ap);
    return buf;
}

// kB fields of /proc/self/status (VmRSS, VmHWM), -1 if unavailable.
long statusKB(const char* key)
{
    std::ifstream in("/proc/self/status");
    std::string line;
    const size_t n = std::strlen(key);
    while (std::getline(in, line))
        if (line.compare(0, n, key) == 0 && line.size() > n && line[n] == ':')
            return std::atol(line.c_str() + n + 1);
    return -1;
}

// Resets the peak-RSS high-water mark (Linux >= 4.0); false if not possible.
bool resetPeakRss()
{
    FILE* f = std::fopen("/proc/self/clear_refs", "w");
    if (!f) return false;
    const bool ok = std::fputs("5", f) >= 0;
    return std::fclose(f) == 0 && ok;
}

std::string loadAverage()
{
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a + " " + b + " " + c;
}

double load1()
{
    std::ifstream in("/proc/loadavg");
    double a = -1;
    in >> a;
    return a;
}

std::string cpuModel()
{
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line))
        if (line.compare(0, 10, "model name") == 0) {
            const size_t p = line.find(':');
            return p == std::string::npos ? line : line.substr(p + 2);
        }
    return "unknown";
}

std::vector<int> parseInts(const std::string& s, const char* what)
{
    std::vector<int> v;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) {
        char* end = nullptr;
        const long x = std::strtol(item.c_str(), &end, 10);
        if (item.empty() || *end || x < 1 || x > 100000) die("bad %s list '%s'", what, s.c_str());
        v.push_back(int(x));
    }
    if (v.empty()) die("empty %s list", what);
    return v;
}

// Deterministic generator (splitmix64).
struct Rng {
    uint64_t s;
    explicit Rng(uint64_t seed) : s(seed) {}
    uint64_t next()
    {
        uint64_t z = (s += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); } // [0,1)
    double range(double a, double b) { return a + (b - a) * uniform(); }
    Vec3d inBall(double r)
    {
        for (;;) {
            const Vec3d p(range(-1, 1), range(-1, 1), range(-1, 1));
            if (p.lengthSqr() <= 1.0) return p * r;
        }
    }
    Vec3d unit()
    {
        for (;;) {
            const Vec3d p = inBall(1.0);
            const double l = p.length();
            if (l > 0.1) return p / l;
        }
    }
};

// Rodrigues: rotation of v about unit axis n by angle a.
Vec3d rotate(const Vec3d& v, const Vec3d& n, double a)
{
    return v * std::cos(a) + n.cross(v) * std::sin(a) + n * (n.dot(v) * (1 - std::cos(a)));
}

std::string jvec(const Vec3d& v)
{
    return fmt("[%.17g, %.17g, %.17g]", v[0], v[1], v[2]);
}

// ------------------------------------------------------------------ the finishing step

// per thread: machineCeiling runs two warps at once, each timing its own finish
thread_local double g_finishSeconds = 0.0;

} // namespace

// vw_warp_file calls vw_out_grid_finish (pruning, level-set rebuild) once per output grid,
// from the thread that called it; the linker routes those calls here (-Wl,--wrap, see CMakeLists.txt).
extern "C" int __real_vw_out_grid_finish(vw_out_grid* g, const vw_finish_opts* opts, char* err,
                                         size_t errlen);
extern "C" int __wrap_vw_out_grid_finish(vw_out_grid* g, const vw_finish_opts* opts, char* err,
                                         size_t errlen)
{
    const double t0 = now();
    const int rc = __real_vw_out_grid_finish(g, opts, err, errlen);
    g_finishSeconds += now() - t0;
    return rc;
}

namespace {

// ------------------------------------------------------------------ configuration

struct Config {
    bool quick = false;
    std::vector<int> threads{1, 2};
    std::vector<int> features{4, 16, 64};
    std::vector<int> smooth{16}; // "smooth N": the same features with a = R/4
    std::vector<std::string> inputs{"fog", "levelset", "bunny"};
    double radiusVoxels = 110;
    double voxel = 0.1;           // world units per voxel
    Vec3d centre{0.5123, -0.3217, 0.2791};
    double tolerance = 0.1;       // voxwarp's default
    int maxReps = 3;              // a run shorter than minRepSeconds is repeated (best of)
    double minRepSeconds = 2.0;
    bool verify = false, memory = true, error = true, keep = false, strict = false;
    bool openvdb = true, exact = true, affine = true; // --voxwarp-only: skip OpenVDB and --exact runs (profiling)
    bool cages = true; // --no-cages: skip the tets case and the cage build
    bool ffd = true;   // --no-ffd: skip the bunny input and its FFD case
    bool bend = true;  // --no-bend: skip the level set's bend case
    bool bunnyAsked = false; // --inputs named it: its file must exist
    std::string bunny; // --bunny: the real fog input (default: the mesh cache's)
    double waitQuiet = 0; // seconds to wait for a 1-minute load average below 0.5
    std::string dir;
};

// ------------------------------------------------------------------ inputs and scenes

struct Input {
    std::string name, path;
    FloatGrid::Ptr grid;      // OpenVDB's side, in memory
    FloatGrid::Ptr voxelized; // the same with its active tiles voxelized (fog only)
    vw_file* file = nullptr;
    bool temporary = true;    // written by the benchmark (the bunny is read from its cache)
};

FloatGrid::Ptr makeLevelSet(const Config& c)
{
    auto g = openvdb::tools::createLevelSetSphere<FloatGrid>(
        float(c.radiusVoxels * c.voxel), openvdb::Vec3f(c.centre), float(c.voxel), 3.0f);
    g->setTransform(openvdb::math::Transform::createLinearTransform(c.voxel));
    g->setName("surface");
    g->setGridClass(openvdb::GRID_LEVEL_SET);
    return g;
}

FloatGrid::Ptr makeFog(const Config& c)
{
    auto g = makeLevelSet(c);
    openvdb::tools::sdfToFogVolume(*g); // interior: active tiles of 1; band: a 0..1 ramp
    g->setName("density");
    g->setGridClass(openvdb::GRID_FOG_VOLUME);
    return g;
}

void writeGrid(const std::string& path, const FloatGrid::Ptr& g)
{
    openvdb::io::File f(path);
    f.write(openvdb::GridCPtrVec{g});
    f.close();
}

// A Bernstein FFD lattice (the contract's "ffd" warp) and its own evaluation, written here
// independently of src/warps/ffd.c: F(x) = sum B_i(s) B_j(t) B_k(r) P'_ijk for x = origin +
// s u + t v + r w with s, t, r in [0, 1], F(x) = x outside. The Bernstein polynomials come
// from the binomial formula C(n, i) s^i (1 - s)^(n - i) (ffd.c uses de Casteljau).
struct BernsteinFfd {
    int count[3] = {4, 4, 4};
    Vec3d origin, axis[3];      // the rest lattice: origin + u i/(L-1) + v j/(M-1) + w k/(N-1)
    double toLocal[3][3] = {};  // inverse of the matrix with columns u, v, w
    std::vector<Vec3d> points;  // deformed control points, index (i M + j) N + k

    Vec3d rest(int i, int j, int k) const
    {
        return origin + axis[0] * (double(i) / (count[0] - 1)) +
               axis[1] * (double(j) / (count[1] - 1)) + axis[2] * (double(k) / (count[2] - 1));
    }
    void finish() // toLocal from the axes (adjugate / determinant)
    {
        const Vec3d &a = axis[0], &b = axis[1], &c = axis[2];
        const Vec3d r0 = b.cross(c), r1 = c.cross(a), r2 = a.cross(b);
        const double det = a.dot(r0);
        for (int q = 0; q < 3; ++q)
            toLocal[0][q] = r0[q] / det, toLocal[1][q] = r1[q] / det, toLocal[2][q] = r2[q] / det;
    }
    // The same lattice seen through an affine map A (every point and axis mapped): the FFD
    // of A(x) is A(F(x)), since the Bernstein weights are affine invariant and sum to one.
    BernsteinFfd mapped(const std::function<Vec3d(const Vec3d&)>& A) const
    {
        BernsteinFfd m = *this;
        m.origin = A(origin);
        for (int a = 0; a < 3; ++a) m.axis[a] = A(origin + axis[a]) - m.origin;
        for (Vec3d& p : m.points) p = A(p);
        m.finish();
        return m;
    }
    static void basis(int n, double s, double* b, double* db)
    {
        double ps[33], qs[33], binom = 1; // s^i, (1-s)^i
        ps[0] = qs[0] = 1;
        for (int i = 1; i <= n; ++i) ps[i] = ps[i - 1] * s, qs[i] = qs[i - 1] * (1 - s);
        for (int i = 0; i <= n; ++i) {
            b[i] = binom * ps[i] * qs[n - i];
            // d/ds C(n,i) s^i (1-s)^(n-i) = C(n,i) (i s^(i-1) (1-s)^(n-i) - (n-i) s^i (1-s)^(n-i-1))
            db[i] = binom * ((i ? i * ps[i - 1] * qs[n - i] : 0.0) -
                             (i < n ? (n - i) * ps[i] * qs[n - i - 1] : 0.0));
            binom = binom * (n - i) / (i + 1);
        }
    }
    // F(x) and, if J, dF/dx (rows: components of F). false outside the lattice (F = x, J = I).
    bool eval(const Vec3d& x, Vec3d& F, double (*J)[3]) const
    {
        const Vec3d d = x - origin;
        double str[3];
        for (int a = 0; a < 3; ++a)
            str[a] = toLocal[a][0] * d[0] + toLocal[a][1] * d[1] + toLocal[a][2] * d[2];
        if (!(str[0] >= 0 && str[0] <= 1 && str[1] >= 0 && str[1] <= 1 && str[2] >= 0 &&
              str[2] <= 1)) {
            F = x;
            if (J)
                for (int a = 0; a < 3; ++a)
                    for (int c = 0; c < 3; ++c) J[a][c] = a == c;
            return false;
        }
        double b[3][33], db[3][33];
        for (int a = 0; a < 3; ++a) basis(count[a] - 1, str[a], b[a], db[a]);
        // summed axis by axis: over k for each (i, j), then over j, then over i
        double f[3] = {0, 0, 0}, G[3][3] = {}; // G columns: dF/ds, dF/dt, dF/dr
        const Vec3d* p = points.data();
        for (int i = 0; i < count[0]; ++i) {
            double fi[3] = {0, 0, 0}, ti[3] = {0, 0, 0}, ri[3] = {0, 0, 0};
            for (int j = 0; j < count[1]; ++j, p += count[2]) {
                double sk[3] = {0, 0, 0}, dk[3] = {0, 0, 0};
                for (int k = 0; k < count[2]; ++k)
                    for (int q = 0; q < 3; ++q) {
                        sk[q] += b[2][k] * p[k][q];
                        dk[q] += db[2][k] * p[k][q];
                    }
                for (int q = 0; q < 3; ++q) {
                    fi[q] += b[1][j] * sk[q];
                    ti[q] += db[1][j] * sk[q];
                    ri[q] += b[1][j] * dk[q];
                }
            }
            for (int q = 0; q < 3; ++q) {
                f[q] += b[0][i] * fi[q];
                G[q][0] += db[0][i] * fi[q];
                G[q][1] += b[0][i] * ti[q];
                G[q][2] += b[0][i] * ri[q];
            }
        }
        F = Vec3d(f[0], f[1], f[2]);
        if (J) // d(s, t, r)/dx = toLocal
            for (int q = 0; q < 3; ++q)
                for (int c = 0; c < 3; ++c)
                    J[q][c] = G[q][0] * toLocal[0][c] + G[q][1] * toLocal[1][c] + G[q][2] * toLocal[2][c];
        return true;
    }
};

// The real fog input: the first float grid of `path` (the bunny of tests/data/fetch-meshes),
// read in place (not copied to the temporary folder). false if there is none.
bool readBunny(const std::string& path, Input& in)
{
    if (access(path.c_str(), R_OK) != 0) return false;
    openvdb::io::File f(path);
    f.open();
    openvdb::GridPtrVecPtr grids = f.getGrids();
    f.close();
    for (const openvdb::GridBase::Ptr& g : *grids)
        if ((in.grid = openvdb::gridPtrCast<FloatGrid>(g))) break;
    if (!in.grid) die("%s: no float grid", path.c_str());
    in.path = path;
    in.temporary = false;
    return true;
}

// The contract's bend (Barr 1984, docs/math.md), written here from its definition, with
// its inverse in closed form (voxwarp inverts it numerically, by Newton): with h = (x - C).A,
// z = (x - C).N, hc = clamp(h, h0, h1), theta = k hc and rho = 1/k,
//     F(x) = C + rho N + (rho - z)(sin theta A - cos theta N) + (h - hc)(cos theta A + sin theta N) + b,
// b the part of x - C along A x N. Inside the range F turns the slab at h about the centre
// of curvature P = C + rho N to the angle k h, keeping its distance rho - z from P; so y's
// angle about P gives h = angle / k and its distance gives z. Past an end of the range F
// continues along that end's tangent: y's coordinates in the end's frame (radial, tangent)
// give rho - z and h - hc. For k > 0 and points with k z < 1 (the map unfolded there).
struct BarrBend {
    Vec3d C, A, N;
    double k = 0, h0 = 0, h1 = 0;

    Vec3d forward(const Vec3d& x) const
    {
        const Vec3d r = x - C;
        const double h = r.dot(A), z = r.dot(N), hc = std::min(std::max(h, h0), h1);
        const double th = k * hc, rho = 1.0 / k;
        const Vec3d b = r - h * A - z * N;
        return C + rho * N + (rho - z) * (std::sin(th) * A - std::cos(th) * N) +
               (h - hc) * (std::cos(th) * A + std::sin(th) * N) + b;
    }
    Vec3d inverse(const Vec3d& y) const
    {
        const Vec3d r = y - C;
        const double rho = 1.0 / k, u = r.dot(A), v = r.dot(N) - rho; // y - P in (A, N)
        const Vec3d b = r - r.dot(A) * A - r.dot(N) * N;
        const double angle = std::atan2(u, -v); // (u, v) = (rho - z)(sin, -cos) of the angle
        double h, z;
        if (angle >= k * h0 && angle <= k * h1) {
            h = angle / k, z = rho - std::sqrt(u * u + v * v);
        } else {
            const double end = angle > k * h1 ? h1 : h0, th = k * end;
            z = rho - (u * std::sin(th) - v * std::cos(th)); // radial: (sin, -cos)
            h = end + (u * std::cos(th) + v * std::sin(th)); // tangent: (cos, sin)
        }
        return C + h * A + z * N + b;
    }
};

struct Case {
    std::string name;     // "affine", "features 16"
    std::string scenePath;
    bool affine = false;
    int features = 0;
    bool smooth = false; // a = R/4 instead of 4 voxels
    bool cage = false;   // tets: no OpenVDB side
    bool ffd = false;    // the bunny's 4x4x4 Bernstein FFD: GridResampler + Newton
    bool onBunny = false; // issue 12's 16 features, placed on the bunny
    bool bend = false;    // a Barr bend (level set only): GridResampler + its closed-form inverse
    BarrBend bendWorld;   // bend: in world space
    openvdb::Mat4d fwdWorldRow; // affine: forward world map, OpenVDB row-vector convention
    vwref::Scene ref;           // features: the reference mapping
    BernsteinFfd ffdIndex;      // ffd: the lattice in the input's index space (OpenVDB's side)
    vw_scene scene{};
    // the inputs a case is run on (what its targets name): affine on every one, the cage case
    // on the fog, the FFD on the bunny, features on the spheres
    bool runsOn(const std::string& input) const
    {
        if (cage) return input == "fog";
        if (ffd || onBunny) return input == "bunny";
        if (bend) return input == "levelset";
        return affine || input != "bunny";
    }
};

// Rotation by 20 degrees about unit(1,2,3) and a uniform scale of 1.05 about the sphere's
// centre, then a translation by fractional voxels: x_out = M x_in (world).
std::string affineScene(const Config& c, openvdb::Mat4d& row)
{
    const Vec3d n = Vec3d(1, 2, 3) / Vec3d(1, 2, 3).length();
    const double a = 20.0 * M_PI / 180.0, s = 1.05;
    const Vec3d t(0.0137, -0.0291, 0.0423);
    double A[3][3];
    for (int j = 0; j < 3; ++j) {
        Vec3d e(0, 0, 0);
        e[j] = 1;
        const Vec3d col = rotate(e, n, a) * s;
        for (int i = 0; i < 3; ++i) A[i][j] = col[i];
    }
    double off[3];
    for (int i = 0; i < 3; ++i) {
        off[i] = c.centre[i] + t[i];
        for (int j = 0; j < 3; ++j) off[i] -= A[i][j] * c.centre[j];
    }
    row = openvdb::Mat4d::identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) row(j, i) = A[i][j];
        row(3, i) = off[i];
    }
    std::string js = "{\"voxwarp\": 1, \"warps\": [{\"type\": \"affine\", \"matrix\": [";
    for (int i = 0; i < 3; ++i)
        js += fmt("%s[%.17g, %.17g, %.17g, %.17g]", i ? ", " : "", A[i][0], A[i][1], A[i][2], off[i]);
    return js + "]}]}\n";
}

// n features, points and segments alternately, spread over the sphere (targets uniform in
// 0.85 R), each moving its geometry by at most 3 voxels (segments: also turned by up to 4
// degrees about their midpoint); weights b = 2 and a = 4 voxels (sharp: the map bends
// within a few voxels of each feature) or, smooth, a = R/4 (the same features).
std::string featureScene(const Config& c, int n, bool smooth)
{
    Rng rng(0x5eedull * 1000003ull + uint64_t(n));
    const double R = c.radiusVoxels * c.voxel, vx = c.voxel;
    std::string js = fmt("{\"voxwarp\": 1, \"warps\": [{\"type\": \"features\", "
                         "\"weight\": {\"a\": %.17g, \"b\": 2}, \"features\": [\n",
                         smooth ? 0.25 * R : 4 * vx);
    for (int i = 0; i < n; ++i) {
        const Vec3d tgt = c.centre + rng.inBall(0.85 * R);
        const Vec3d move = rng.inBall(3 * vx);
        if (i) js += ",\n";
        if (i % 2 == 0) {
            js += "  {\"kind\": \"point\", \"source\": {\"origin\": " + jvec(tgt + move) +
                  "}, \"target\": {\"origin\": " + jvec(tgt) + "}}";
        } else {
            const Vec3d dir = rng.unit() * (0.1 * R);
            const Vec3d axis = rng.unit();
            const double ang = rng.range(-4, 4) * M_PI / 180.0;
            const Vec3d sd = rotate(dir, axis, ang);
            js += "  {\"kind\": \"segment\", \"source\": {\"from\": " + jvec(tgt + move - sd) +
                  ", \"to\": " + jvec(tgt + move + sd) + "}, \"target\": {\"from\": " +
                  jvec(tgt - dir) + ", \"to\": " + jvec(tgt + dir) + "}}";
        }
    }
    return js + "\n]}]}\n";
}

void writeText(const std::string& path, const std::string& text)
{
    std::ofstream f(path);
    f << text;
    if (!f) die("%s: cannot write", path.c_str());
}

// A closed box surface (.off) of half side `half` about `centre`, each face an n x n grid of
// quads split in two (6 n^2 + 2 vertices), twisted about the z axis through the centre by
// `twist` radians per half side (0: the rest cage; the same vertices in the same order).
std::string boxCage(int n, double half, const Vec3d& centre, double twist)
{
    std::vector<Vec3d> pts;
    std::map<std::tuple<int, int, int>, int> index;
    std::string faces;
    int tris = 0;
    auto point = [&](int i, int j, int k) {
        const auto key = std::make_tuple(i, j, k);
        auto it = index.find(key);
        if (it != index.end()) return it->second;
        const Vec3d u(double(i) / n * 2 - 1, double(j) / n * 2 - 1, double(k) / n * 2 - 1);
        const double a = twist * u[2];
        const Vec3d p(u[0] * std::cos(a) - u[1] * std::sin(a), u[0] * std::sin(a) + u[1] * std::cos(a), u[2]);
        pts.push_back(centre + p * half);
        return index[key] = int(pts.size()) - 1;
    };
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side <= n; side += n)
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    int v[4];
                    const int d[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
                    for (int c = 0; c < 4; ++c) {
                        int g[3];
                        g[axis] = side, g[(axis + 1) % 3] = i + d[c][0], g[(axis + 2) % 3] = j + d[c][1];
                        v[c] = point(g[0], g[1], g[2]);
                    }
                    faces += fmt("3 %d %d %d\n3 %d %d %d\n", v[0], v[1], v[2], v[0], v[2], v[3]);
                    tris += 2;
                }
    std::string off = fmt("OFF\n%zu %d 0\n", pts.size(), tris);
    for (const Vec3d& p : pts) off += fmt("%.17g %.17g %.17g\n", p[0], p[1], p[2]);
    return off + faces;
}

// The tets case: the fog sphere in a box 1.083 R on a side's half (the margin of a 2.6 box
// around a 2.4 sphere), 6 quads per face edge (218 vertices), twisted by 0.35 rad at the top
// and bottom, meshed with a volume bound for about 10 000 tetrahedra by vw_cage_build (as
// the scene's surface form would be, once), written as TetGen .node/.ele files; the scene
// names them. Sets *buildSeconds (wall) and *tets; "" with *error set if there is no TetGen.
std::string tetsScene(const Config& c, const std::string& dir, double* buildSeconds, int* tets,
                      std::string* error)
{
    const double half = 1.083 * c.radiusVoxels * c.voxel;
    const std::string rest = dir + "/cage-rest.off", twisted = dir + "/cage-twisted.off";
    writeText(rest, boxCage(6, half, c.centre, 0.0));
    writeText(twisted, boxCage(6, half, c.centre, 0.35));
    const double vol = std::pow(2 * half, 3) / 10000.0;
    const std::string switches = fmt("pq1.414a%.9gYQz", vol);
    vw_tetmesh m{};
    char msg[512];
    const double t0 = now();
    if (vw_cage_build(&m, rest.c_str(), twisted.c_str(), switches.c_str(), msg, sizeof msg)) {
        *error = msg;
        return "";
    }
    *buildSeconds = now() - t0, *tets = m.tet_count;
    size_t n = 0;
    auto write = [&](const std::string& path, char* text) {
        if (!text) die("out of memory");
        writeText(path, std::string(text, n));
        std::free(text);
    };
    write(dir + "/tets-rest.node", vw_node_text(m.rest, m.point_count, &n));
    write(dir + "/tets-rest.ele", vw_ele_text(m.tets, m.tet_count, &n));
    write(dir + "/tets-deformed.node", vw_node_text(m.deformed, m.point_count, &n));
    vw_tetmesh_free(&m);
    return "{\"voxwarp\": 1, \"warps\": [{\"type\": \"tets\", \"mesh\": {\"node\": "
           "\"tets-rest.node\", \"ele\": \"tets-rest.ele\"}, \"deformed\": "
           "\"tets-deformed.node\"}]}\n";
}

// ------------------------------------------------------------------ the FFD case (issue 10)

// The case's lattice: the bunny's world bbox padded by a tenth of its largest side L on every
// side (its border, where F has a kink, away from the content), its outer layer of control points left in place (so that F is continuous where
// the lattice meets the identity outside it: no gaps, no overlaps), the inner 2 x 2 x 2 moved
// as an artist would shape the bunny: the upper layer turned by +0.08 rad and the lower by
// -0.08 rad about the vertical (y) axis through the centre, the upper layer leaning forward
// (+z) by 0.04 L, every inner point pulled down by 0.03 L and out from the axis by 4 %.
// Inner points move by 0.03-0.06 L, the volume by up to ~0.02 L; F does not fold.
// Issue 12's scene on the bunny: 8 points and 8 segments alternately at random active
// voxels, each moved by up to 4% of the volume's largest side L, segments L/5 long (turned
// by up to 4 degrees), weights a = 5% of L, b = 2.
std::string bunnyFeatureScene(const FloatGrid& g)
{
    const openvdb::CoordBBox ib = g.evalActiveVoxelBoundingBox();
    const Vec3d a = g.indexToWorld(ib.min().asVec3d()), b = g.indexToWorld(ib.max().asVec3d());
    const Vec3d lo = openvdb::math::minComponent(a, b), hi = openvdb::math::maxComponent(a, b);
    const Vec3d size = hi - lo;
    const double L = std::max({size[0], size[1], size[2]});
    Rng rng(0xb0bb1e5ull);
    const auto acc = g.getConstAccessor();
    auto inside = [&]() { // a random point of the bbox whose voxel is active
        for (;;) {
            const Vec3d p(rng.range(lo[0], hi[0]), rng.range(lo[1], hi[1]), rng.range(lo[2], hi[2]));
            const Vec3d ip = g.worldToIndex(p);
            if (acc.isValueOn(openvdb::Coord::round(ip))) return p;
        }
    };
    std::string js = fmt("{\"voxwarp\": 1, \"warps\": [{\"type\": \"features\", "
                         "\"weight\": {\"a\": %.17g, \"b\": 2}, \"features\": [\n",
                         0.05 * L);
    for (int i = 0; i < 16; ++i) {
        const Vec3d tgt = inside(), move = rng.inBall(0.04 * L);
        if (i) js += ",\n";
        if (i % 2 == 0) {
            js += "  {\"kind\": \"point\", \"source\": {\"origin\": " + jvec(tgt + move) +
                  "}, \"target\": {\"origin\": " + jvec(tgt) + "}}";
        } else {
            const Vec3d dir = rng.unit() * (0.1 * L), axis = rng.unit();
            const Vec3d sd = rotate(dir, axis, rng.range(-4, 4) * M_PI / 180.0);
            js += "  {\"kind\": \"segment\", \"source\": {\"from\": " + jvec(tgt + move - sd) +
                  ", \"to\": " + jvec(tgt + move + sd) + "}, \"target\": {\"from\": " +
                  jvec(tgt - dir) + ", \"to\": " + jvec(tgt + dir) + "}}";
        }
    }
    return js + "\n]}]}\n";
}

BernsteinFfd ffdLattice(const FloatGrid& g)
{
    const openvdb::CoordBBox ib = g.evalActiveVoxelBoundingBox();
    const Vec3d a = g.indexToWorld(ib.min().asVec3d() - Vec3d(0.5)),
                b = g.indexToWorld(ib.max().asVec3d() + Vec3d(0.5));
    const Vec3d lo = openvdb::math::minComponent(a, b), hi = openvdb::math::maxComponent(a, b);
    const Vec3d size = hi - lo, centre = (lo + hi) * 0.5;
    const double L = std::max({size[0], size[1], size[2]});
    BernsteinFfd f;
    f.origin = lo - Vec3d(0.1 * L);
    for (int q = 0; q < 3; ++q) {
        f.axis[q] = Vec3d(0.0);
        f.axis[q][q] = size[q] + 0.2 * L;
    }
    f.finish();
    for (int i = 0; i < f.count[0]; ++i)
        for (int j = 0; j < f.count[1]; ++j)
            for (int k = 0; k < f.count[2]; ++k) {
                const Vec3d P = f.rest(i, j, k), r = P - centre;
                const bool inner = i > 0 && i < f.count[0] - 1 && j > 0 && j < f.count[1] - 1 &&
                                   k > 0 && k < f.count[2] - 1;
                if (!inner) {
                    f.points.push_back(P);
                    continue;
                }
                const bool upper = 2 * j >= f.count[1];
                const double ang = upper ? 0.08 : -0.08;
                Vec3d q(centre[0] + 1.04 * (r[0] * std::cos(ang) - r[2] * std::sin(ang)),
                        P[1] - 0.03 * L,
                        centre[2] + 1.04 * (r[0] * std::sin(ang) + r[2] * std::cos(ang)));
                if (upper) q[2] += 0.04 * L;
                f.points.push_back(q);
            }
    return f;
}

std::string ffdScene(const BernsteinFfd& f)
{
    std::string js = "{\"voxwarp\": 1, \"warps\": [{\"type\": \"ffd\", \"basis\": \"bernstein\",\n"
                     " \"lattice\": {\"origin\": " + jvec(f.origin) + ", \"u\": " + jvec(f.axis[0]) +
                     ", \"v\": " + jvec(f.axis[1]) + ", \"w\": " + jvec(f.axis[2]) +
                     fmt(", \"count\": [%d, %d, %d]},\n \"points\": [", f.count[0], f.count[1], f.count[2]);
    for (size_t n = 0; n < f.points.size(); ++n) js += (n ? ",\n  " : "\n  ") + jvec(f.points[n]);
    return js + "]}]}\n";
}

// The level set's bend: the sphere's vertical axis (z) through its centre bent toward +x by
// 60 degrees over its height [-R, R] (radius of curvature 1.91 R, so k z < 1 everywhere in
// the band: no fold).
std::string bendScene(const Config& c, BarrBend& b)
{
    const double R = c.radiusVoxels * c.voxel;
    b.C = c.centre, b.A = Vec3d(0, 0, 1), b.N = Vec3d(1, 0, 0);
    b.k = (M_PI / 3.0) / (2.0 * R), b.h0 = -R, b.h1 = R;
    return "{\"voxwarp\": 1, \"warps\": [{\"type\": \"bend\", \"origin\": " + jvec(b.C) +
           ", \"axis\": " + jvec(b.A) + ", \"toward\": " + jvec(b.N) +
           fmt(", \"rate\": %.17g, \"range\": [%.17g, %.17g]}]}\n", b.k, b.h0, b.h1);
}

// A GridResampler transformer's call counts: GridResampler copies the transformer for each
// task; every copy counts its own calls and adds them to the run's totals when it goes.
struct CallCounter {
    std::atomic<uint64_t>* invSink;
    std::atomic<uint64_t>* fwdSink;
    mutable uint64_t inv = 0, fwd = 0;

    CallCounter(std::atomic<uint64_t>* is, std::atomic<uint64_t>* fs) : invSink(is), fwdSink(fs) {}
    CallCounter(const CallCounter& o) : invSink(o.invSink), fwdSink(o.fwdSink) {}
    CallCounter& operator=(const CallCounter&) = delete;
    ~CallCounter()
    {
        invSink->fetch_add(inv, std::memory_order_relaxed);
        fwdSink->fetch_add(fwd, std::memory_order_relaxed);
    }
    bool isAffine() const { return false; }
};

// OpenVDB's side of the FFD case, a Transformer for GridResampler in index space (the
// lattice mapped into it): transform = F (GridResampler bounds each input leaf's image with
// it), invTransform(y) = the x with F(x) = y by damped Newton with the analytic Jacobian,
// |F(x) - y| <= 1e-4 voxel. Seeded from the previous solution of this copy of the functor
// when y is a neighbour of the previous y (GridResampler walks z fastest, so this is the
// voxel just before; its F and J are kept, so that first step costs no evaluation), else
// from y itself. Counts invTransform calls and evaluations of F (with or without J).
struct FfdIndexMap : CallCounter {
    const BernsteinFfd* ffd;
    mutable bool haveLast = false;
    mutable Vec3d lastY, lastX, lastF;
    mutable double lastJ[3][3];

    FfdIndexMap(const BernsteinFfd* f, std::atomic<uint64_t>* is, std::atomic<uint64_t>* fs)
        : CallCounter(is, fs), ffd(f) {}
    FfdIndexMap(const FfdIndexMap& o) : CallCounter(o), ffd(o.ffd) {} // no warm start copied

    Vec3d transform(const Vec3d& x) const
    {
        ++fwd;
        Vec3d F;
        ffd->eval(x, F, nullptr);
        return F;
    }
    static bool solve3(const double J[3][3], const Vec3d& r, Vec3d& dx)
    {
        const double c0 = J[1][1] * J[2][2] - J[1][2] * J[2][1],
                     c1 = J[1][2] * J[2][0] - J[1][0] * J[2][2],
                     c2 = J[1][0] * J[2][1] - J[1][1] * J[2][0];
        const double det = J[0][0] * c0 + J[0][1] * c1 + J[0][2] * c2;
        if (!(std::fabs(det) > 1e-12)) return false;
        const double inv[3][3] = {
            {c0, J[0][2] * J[2][1] - J[0][1] * J[2][2], J[0][1] * J[1][2] - J[0][2] * J[1][1]},
            {c1, J[0][0] * J[2][2] - J[0][2] * J[2][0], J[0][2] * J[1][0] - J[0][0] * J[1][2]},
            {c2, J[0][1] * J[2][0] - J[0][0] * J[2][1], J[0][0] * J[1][1] - J[0][1] * J[1][0]}};
        for (int a = 0; a < 3; ++a) dx[a] = (inv[a][0] * r[0] + inv[a][1] * r[1] + inv[a][2] * r[2]) / det;
        return true;
    }
    Vec3d invTransform(const Vec3d& y) const
    {
        ++inv;
        Vec3d x, F;
        double J[3][3];
        const Vec3d dy = y - lastY;
        if (haveLast && std::fabs(dy[0]) <= 1 && std::fabs(dy[1]) <= 1 && std::fabs(dy[2]) <= 1) {
            x = lastX, F = lastF;
            std::memcpy(J, lastJ, sizeof J);
        } else {
            x = y;
            ffd->eval(x, F, J);
            ++fwd;
        }
        double rn = (F - y).length();
        for (int it = 0; it < 30 && rn > 1e-4; ++it) {
            Vec3d dx;
            if (!solve3(J, F - y, dx)) break;
            double lambda = 1;
            for (; lambda > 1.0 / 1024; lambda *= 0.5) { // damped: the residual must fall
                Vec3d xt = x - dx * lambda, Ft;
                double Jt[3][3];
                ffd->eval(xt, Ft, Jt);
                ++fwd;
                const double rt = (Ft - y).length();
                if (rt < rn) {
                    x = xt, F = Ft, rn = rt;
                    std::memcpy(J, Jt, sizeof J);
                    break;
                }
            }
            if (!(lambda > 1.0 / 1024)) break; // no descent: keep the best x
        }
        haveLast = true, lastY = y, lastX = x, lastF = F;
        std::memcpy(lastJ, J, sizeof J);
        return x;
    }
};

// OpenVDB's side of the bend case, in index space: transform = F, invTransform = F^-1 in
// closed form (BarrBend), both through the grid's transform.
struct BendIndexMap : CallCounter {
    const BarrBend* bend;
    const openvdb::math::Transform* xf;

    BendIndexMap(const BarrBend* b, const openvdb::math::Transform* x, std::atomic<uint64_t>* is,
                 std::atomic<uint64_t>* fs)
        : CallCounter(is, fs), bend(b), xf(x) {}
    BendIndexMap(const BendIndexMap& o) : CallCounter(o), bend(o.bend), xf(o.xf) {}
    Vec3d transform(const Vec3d& x) const
    {
        ++fwd;
        return xf->worldToIndex(bend->forward(xf->indexToWorld(x)));
    }
    Vec3d invTransform(const Vec3d& y) const
    {
        ++inv;
        return xf->worldToIndex(bend->inverse(xf->indexToWorld(y)));
    }
};

// The cage build alone (TetGen + harmonic solve) for a 1 016-vertex box surface (13 quads per
// face edge), twisted: best of three, CPU seconds of this process. tets = 0: no TetGen.
struct CageBuild {
    double seconds = 1e300, cpu = 0;
    int vertices = 0, points = 0, tets = 0;
    std::string error;
};

CageBuild measureCageBuild(const Config& c, const std::string& dir)
{
    const std::string a = dir + "/build-rest.off", b = dir + "/build-twisted.off";
    writeText(a, boxCage(13, 1.0, Vec3d(0.0), 0.0));
    writeText(b, boxCage(13, 1.0, Vec3d(0.0), 0.35));
    CageBuild r;
    r.vertices = 6 * 13 * 13 + 2;
    for (int k = 0; k < 3; ++k) {
        vw_tetmesh m{};
        char msg[512];
        const double t0 = now(), c0 = cpuSeconds();
        const int rc = vw_cage_build(&m, a.c_str(), b.c_str(), nullptr, msg, sizeof msg);
        const double t = now() - t0, cpu = cpuSeconds() - c0;
        if (rc) {
            r.error = msg;
            return r;
        }
        if (t < r.seconds) r.seconds = t, r.cpu = cpu;
        r.points = m.point_count, r.tets = m.tet_count;
        vw_tetmesh_free(&m);
    }
    if (!c.keep) std::remove(a.c_str()), std::remove(b.c_str());
    return r;
}

// ------------------------------------------------------------------ OpenVDB's side

// The contract's mapping in index space for GridResampler (its Transformer interface):
// invTransform(out index) = W2I(x(I2W(out index))) with x the reference implementation's
// inverse mapping (tests/reference/ref_mapping.cpp); transform (forward, used only for the
// output bounds of each input leaf and tile) by Newton iteration on it. Counts calls.
// With `engine` set, the same functor evaluates voxwarp's own vw_mapping_eval instead (the
// "evaluator caveat" table: GridResampler's cost with voxwarp's per-evaluation cost).
struct RefIndexMap : CallCounter {
    const vwref::Scene* scene;
    const openvdb::math::Transform* xf;
    double voxel;
    const vw_mapping* engine = nullptr;

    RefIndexMap(const vwref::Scene* s, const openvdb::math::Transform* x, double v,
                std::atomic<uint64_t>* is, std::atomic<uint64_t>* fs, const vw_mapping* e)
        : CallCounter(is, fs), scene(s), xf(x), voxel(v), engine(e) {}
    RefIndexMap(const RefIndexMap& o)
        : CallCounter(o), scene(o.scene), xf(o.xf), voxel(o.voxel), engine(o.engine) {}
    Vec3d raw(const Vec3d& y) const
    {
        if (engine) {
            const double in[3] = {y[0], y[1], y[2]};
            double out[3];
            vw_mapping_eval(engine, in, out);
            return Vec3d(out[0], out[1], out[2]);
        }
        return xf->worldToIndex(scene->inverseMap(xf->indexToWorld(y), voxel));
    }
    Vec3d invTransform(const Vec3d& y) const
    {
        ++inv;
        return raw(y);
    }
    Vec3d transform(const Vec3d& x) const
    {
        Vec3d y = x;
        for (int it = 0; it < 30; ++it) {
            const Vec3d fy = raw(y);
            ++fwd;
            const Vec3d r = fy - x;
            if (r.length() < 1e-6) break;
            double J[3][3];
            const double h = 1e-3;
            for (int j = 0; j < 3; ++j) {
                Vec3d e(0, 0, 0);
                e[j] = h;
                const Vec3d d = (raw(y + e) - fy) / h;
                ++fwd;
                for (int i = 0; i < 3; ++i) J[i][j] = d[i];
            }
            const double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                               J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                               J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
            if (!(std::fabs(det) > 1e-12)) break;
            Vec3d dy;
            for (int k = 0; k < 3; ++k) { // Cramer's rule, column k replaced by r
                double M[3][3];
                std::memcpy(M, J, sizeof M);
                for (int i = 0; i < 3; ++i) M[i][k] = r[i];
                dy[k] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                         M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                         M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
            }
            y -= dy;
        }
        return y;
    }
};

struct OvdbRun {
    double seconds = 0, cpu = 0, others = 0; // others: other processes' CPU, cores
    double renorm = 0; // level sets: OpenVDB's own renormalisation after the resample (sdfToSdf)
    uint64_t active = 0, inv = 0, fwd = 0;
    FloatGrid::Ptr out;
};

// run() timed into r (an OvdbRun or a VwRun): wall and CPU seconds, and other processes'
// cores meanwhile.
template <typename Run, typename F> void timedInto(Run& r, F&& run)
{
    const double t0 = now(), c0 = cpuSeconds(), b0 = machineBusySeconds();
    run();
    r.seconds = now() - t0, r.cpu = cpuSeconds() - c0;
    r.others = std::max(0.0, machineBusySeconds() - b0 - r.cpu) / r.seconds;
}

// GridResampler with `map` (BoxSampler), timed into r (r.out: the output grid).
template <typename Map>
void resampleTimed(const Map& map, const FloatGrid& inGrid, int threads, OvdbRun& r)
{
    openvdb::tools::GridResampler R;
    R.setThreaded(threads > 1);
    timedInto(r, [&] { R.transformGrid<openvdb::tools::BoxSampler>(map, inGrid, *r.out); });
}

OvdbRun runOpenVdb(const Input& in, const Case& c, int threads, const FloatGrid* src = nullptr,
                   const vw_mapping* engine = nullptr)
{
    const FloatGrid& inGrid = src ? *src : *in.grid;
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, size_t(threads));
    OvdbRun r;
    r.out = in.grid->copyWithNewTree(); // name, class, transform, metadata, background
    std::atomic<uint64_t> inv{0}, fwd{0};
    if (c.affine) {
        // index-space forward map: index -> world, M, world -> index (row vectors)
        const openvdb::Mat4d I2W = in.grid->transform().baseMap()->getAffineMap()->getMat4();
        openvdb::tools::GridTransformer T(I2W * c.fwdWorldRow * I2W.inverse());
        T.setThreaded(threads > 1);
        timedInto(r, [&] { T.transformGrid<openvdb::tools::BoxSampler>(inGrid, *r.out); });
    } else if (c.bend && !engine) {
        resampleTimed(BendIndexMap(&c.bendWorld, &in.grid->transform(), &inv, &fwd), inGrid,
                      threads, r);
    } else if (c.ffd) {
        resampleTimed(FfdIndexMap(&c.ffdIndex, &inv, &fwd), inGrid, threads, r);
    } else {
        resampleTimed(RefIndexMap(&c.ref, &in.grid->transform(), in.grid->voxelSize()[0], &inv,
                                  &fwd, engine),
                      inGrid, threads, r);
    }
    if (r.out->getGridClass() == openvdb::GRID_LEVEL_SET) {
        // OpenVDB's own finish of a resampled level set: fast sweeping over the band it
        // resampled (the band's width in distance is what the warp made of it)
        const float bg = r.out->background();
        const double t1 = now();
        FloatGrid::Ptr swept = openvdb::tools::sdfToSdf(*r.out, 0.0f, 1);
        openvdb::tools::changeLevelSetBackground(swept->tree(), bg);
        r.renorm = now() - t1;
        r.out = swept;
    }
    r.active = r.out->activeVoxelCount();
    r.inv = inv.load(), r.fwd = fwd.load();
    return r;
}

// A whole run as a user times it: read the file, warp (and finish), write the output.
struct WholeRun {
    double seconds = 0;
};

WholeRun wholeVoxwarp(const Input& in, const Case& c, int threads, const std::string& out)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, size_t(threads));
    WholeRun w;
    const double t0 = now();
    vw_file* f = nullptr;
    char msg[512];
    if (vw_file_open(in.path.c_str(), &f, msg, sizeof msg)) die("%s", msg);
    vw_warp_opts o = vw_warp_opts_default();
    o.threads = threads;
    vw_warp_result res;
    vw_error err;
    if (vw_warp_file_releasing_input(f, &c.scene, &o, &res, &err)) // as the command does
        die("%s, %s: voxwarp failed: %s", in.name.c_str(), c.name.c_str(), err.message);
    if (vw_file_write(out.c_str(), f, res.outs, res.count, msg, sizeof msg)) die("%s", msg);
    vw_warp_result_free(&res);
    vw_file_close(f);
    w.seconds = now() - t0;
    std::remove(out.c_str());
    return w;
}

WholeRun wholeOpenVdb(const Input& in, const Case& c, int threads, const std::string& out)
{
    WholeRun w;
    const double t0 = now();
    FloatGrid::Ptr src;
    {
        openvdb::io::File f(in.path);
        f.open();
        src = openvdb::gridPtrCast<FloatGrid>(f.readGrid(in.grid->getName()));
        f.close();
    }
    if (!src) die("%s: no grid %s", in.path.c_str(), in.grid->getName().c_str());
    OvdbRun r = runOpenVdb(in, c, threads, src.get());
    {
        openvdb::io::File f(out);
        f.write(openvdb::GridCPtrVec{r.out});
        f.close();
    }
    w.seconds = now() - t0;
    std::remove(out.c_str());
    return w;
}

// ------------------------------------------------------------------ the dense-loop limit

// The physical limit of an affine warp on this machine: a dense trilinear loop over the
// box of the output, one thread, no sparsity, no tiles, no culling: each output voxel is
// x = M y (stepped incrementally along z), eight reads from a dense copy of the input's
// active box and a write to a dense output array. voxwarp's affine warp does the same
// arithmetic per voxel but on sparse trees; the ratio says how far its bookkeeping is from
// the loop a memory system allows.
struct DenseRun {
    uint64_t voxels = 0; // of the output box, every one computed
    double seconds = 0;
    double checksum = 0; // keeps the loop from being optimised away
};

DenseRun runDenseLoop(const Input& in, const Case& c)
{
    const FloatGrid& g = *in.grid;
    const openvdb::CoordBBox ib = g.evalActiveVoxelBoundingBox().expandBy(1), box = ib;
    const openvdb::Coord lo = ib.min(), dim = ib.dim();
    std::vector<float> src(size_t(dim.x()) * dim.y() * dim.z());
    { // the input, dense (z fastest), tiles included
        auto acc = g.getConstAccessor();
        size_t n = 0;
        for (int x = lo.x(); x < lo.x() + dim.x(); ++x)
            for (int y = lo.y(); y < lo.y() + dim.y(); ++y)
                for (int z = lo.z(); z < lo.z() + dim.z(); ++z)
                    src[n++] = acc.getValue(openvdb::Coord(x, y, z));
    }
    const openvdb::Mat4d I2W = g.transform().baseMap()->getAffineMap()->getMat4();
    const openvdb::Mat4d fwd = I2W * c.fwdWorldRow * I2W.inverse(); // index, row vectors
    const openvdb::Mat4d inv = fwd.inverse();
    openvdb::Vec3d olo(1e300), ohi(-1e300);
    for (int k = 0; k < 8; ++k) {
        const openvdb::Vec3d p((k & 1) ? box.max().x() : box.min().x(),
                               (k & 2) ? box.max().y() : box.min().y(),
                               (k & 4) ? box.max().z() : box.min().z());
        const openvdb::Vec3d q = fwd.transform(p);
        for (int a = 0; a < 3; ++a) olo[a] = std::min(olo[a], q[a]), ohi[a] = std::max(ohi[a], q[a]);
    }
    int o0[3], on[3];
    for (int a = 0; a < 3; ++a) o0[a] = int(std::floor(olo[a])), on[a] = int(std::ceil(ohi[a])) - o0[a] + 1;
    std::vector<float> out(size_t(on[0]) * on[1] * on[2]);
    const openvdb::Vec3d dz = inv.transform3x3(openvdb::Vec3d(0, 0, 1));
    const int nx = dim.x(), ny = dim.y(), nz = dim.z();
    auto loop = [&] {
        size_t n = 0;
        for (int i = 0; i < on[0]; ++i)
            for (int j = 0; j < on[1]; ++j) {
                openvdb::Vec3d x = inv.transform(openvdb::Vec3d(o0[0] + i, o0[1] + j, o0[2])) -
                                   openvdb::Vec3d(lo.x(), lo.y(), lo.z());
                for (int k = 0; k < on[2]; ++k, x += dz) {
                    const double fx = std::floor(x[0]), fy = std::floor(x[1]), fz = std::floor(x[2]);
                    const int ix = int(fx), iy = int(fy), iz = int(fz);
                    float v = 0.0f;
                    if (ix >= 0 && iy >= 0 && iz >= 0 && ix + 1 < nx && iy + 1 < ny && iz + 1 < nz) {
                        const float u = float(x[0] - fx), w = float(x[1] - fy), t = float(x[2] - fz);
                        const float* p = &src[(size_t(ix) * ny + iy) * nz + iz];
                        const size_t sy = size_t(nz), sx = size_t(ny) * nz;
                        const float c00 = p[0] + t * (p[1] - p[0]), c01 = p[sy] + t * (p[sy + 1] - p[sy]);
                        const float c10 = p[sx] + t * (p[sx + 1] - p[sx]),
                                    c11 = p[sx + sy] + t * (p[sx + sy + 1] - p[sx + sy]);
                        const float c0 = c00 + w * (c01 - c00), c1 = c10 + w * (c11 - c10);
                        v = c0 + u * (c1 - c0);
                    }
                    out[n++] = v;
                }
            }
    };
    DenseRun r;
    r.voxels = out.size();
    r.seconds = 1e300;
    for (int rep = 0; rep < 3; ++rep) {
        const double t0 = now();
        loop();
        r.seconds = std::min(r.seconds, now() - t0);
    }
    for (size_t n = 0; n < out.size(); n += 4099) r.checksum += out[n];
    return r;
}

// ------------------------------------------------------------------ voxwarp's side

struct VwRun {
    double seconds = 0, finish = 0, cpu = 0; // seconds: the whole vw_warp_file call
    double others = 0;                         // other processes' CPU meanwhile, cores
    vw_warp_stats stats{};
    uint64_t outMemory = 0;
    double warp() const { return seconds - finish; }
};

// vw_warp_file of the case, or the benchmark stops with voxwarp's message.
void warpOrDie(const Input& in, const Case& c, const vw_warp_opts& o, vw_warp_result& res)
{
    vw_error err;
    if (vw_warp_file(in.file, &c.scene, &o, &res, &err))
        die("%s, %s: voxwarp failed: %s", in.name.c_str(), c.name.c_str(), err.message);
}

VwRun runVoxwarp(const Input& in, const Case& c, int threads, bool exact,
                 const std::string& keepPath)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, size_t(threads));
    vw_warp_opts o = vw_warp_opts_default();
    o.threads = threads;
    o.exact = exact;
    vw_warp_result res;
    VwRun r;
    g_finishSeconds = 0;
    timedInto(r, [&] { warpOrDie(in, c, o, res); });
    r.finish = g_finishSeconds;
    r.stats = res.stats;
    for (int i = 0; i < res.count; ++i) r.outMemory += vw_out_grid_memory_bytes(res.outs[i]);
    if (!keepPath.empty()) {
        char msg[512];
        if (vw_file_write(keepPath.c_str(), in.file, res.outs, res.count, msg, sizeof msg))
            die("%s", msg);
    }
    vw_warp_result_free(&res);
    return r;
}

// The machine's ceiling for 2 threads over 1 on a case: a 1-thread warp alone, then two
// 1-thread warps at once, each on its own thread; 2 x the first's wall clock / the pair's.
// Independent jobs neither wait nor share a serial part, so no program gains more from a
// second thread here: it tells a 2-over-1 shortfall that is the program's (waiting,
// serial parts) from one that is the machine's (two cores that do not run two jobs at
// full speed: a shared physical core, memory, a busy host). Each alone-and-pair is timed
// back to back, and the median of the reps taken, so that the machine's speed changing
// between runs moves both.
double machineCeiling(const Input& in, const Case& c, int reps)
{
    vw_warp_opts o = vw_warp_opts_default();
    o.threads = 1;
    auto one = [&] {
        vw_warp_result res;
        warpOrDie(in, c, o, res);
        vw_warp_result_free(&res);
    };
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
    std::vector<double> ceilings;
    for (int k = 0; k < std::max(reps, 1); ++k) {
        const double t0 = now();
        one();
        const double t1 = now();
        std::thread other(one);
        one();
        other.join();
        ceilings.push_back(2.0 * (t1 - t0) / (now() - t1));
    }
    std::sort(ceilings.begin(), ceilings.end());
    return ceilings[ceilings.size() / 2];
}

// Best (shortest) of up to maxReps runs; a run is repeated only while the runs so far
// took less than minRepSeconds in total.
template <typename R, typename F> R bestOf(const Config& cfg, F&& f)
{
    R best = f();
    double total = best.seconds;
    for (int k = 1; k < cfg.maxReps && total < cfg.minRepSeconds; ++k) {
        R r = f();
        total += r.seconds;
        if (r.seconds < best.seconds) best = std::move(r);
    }
    return best;
}

// voxwarp's mapping (output index -> input index) of a case for an input, as warp.c builds it.
struct EngineMapping {
    vw_stack stack{};
    vw_mapping m{};
    EngineMapping(const Input& in, const Case& c)
    {
        const vw_grid_info* info = vw_file_grid(in.file, 0);
        vw_construct_ctx cctx{};
        cctx.struct_size = sizeof cctx;
        cctx.voxel_size = info->voxel_size[0];
        vw_error err;
        if (vw_stack_build(&c.scene, &cctx, &stack, &err)) die("%s", err.message);
        vw_affine i2w, w2i;
        std::memcpy(i2w.m, info->index_to_world, sizeof i2w.m);
        std::memcpy(w2i.m, info->world_to_index, sizeof w2i.m);
        if (vw_mapping_init(&m, &stack, &i2w, &w2i)) die("out of memory");
    }
    ~EngineMapping()
    {
        vw_mapping_free(&m);
        vw_stack_free(&stack);
    }
    EngineMapping(const EngineMapping&) = delete;
    EngineMapping& operator=(const EngineMapping&) = delete;
};

// The bend's closed-form inverse (OpenVDB's side) checked before it is timed: against its
// own forward map, and against voxwarp's exact evaluation (vw_mapping_eval, a Newton solve),
// on a 21^3 grid of points over the input's active box. Dies if either is off.
void checkBend(const Input& in, const Case& c)
{
    const EngineMapping em(in, c);
    const openvdb::math::Transform& xf = in.grid->transform();
    const openvdb::CoordBBox box = in.grid->evalActiveVoxelBoundingBox();
    double roundTrip = 0, engine = 0;
    for (int i = 0; i <= 20; ++i)
        for (int j = 0; j <= 20; ++j)
            for (int k = 0; k <= 20; ++k) {
                const Vec3d f(i / 20.0, j / 20.0, k / 20.0);
                const Vec3d y = box.min().asVec3d() + f * (box.max() - box.min()).asVec3d();
                const Vec3d x = xf.worldToIndex(c.bendWorld.inverse(xf.indexToWorld(y)));
                const Vec3d back = xf.worldToIndex(c.bendWorld.forward(xf.indexToWorld(x)));
                roundTrip = std::max(roundTrip, (back - y).length());
                const double yi[3] = {y[0], y[1], y[2]};
                double xe[3];
                vw_mapping_eval(&em.m, yi, xe);
                engine = std::max(engine, (Vec3d(xe[0], xe[1], xe[2]) - x).length());
            }
    std::printf("- bend on %s: closed-form inverse against its forward map %.2g voxels, against "
                "voxwarp's exact evaluation %.2g voxels (9261 points over the active box)\n",
                in.name.c_str(), roundTrip, engine);
    if (!(roundTrip < 1e-6 && engine < 1e-4)) die("the bench's bend inverse disagrees");
}

// ------------------------------------------------------------------ approximation error

// The default mode's positions against exact ones, on every voxel that the engine samples:
// the blocks of the engine's output region (as warp.c lays them out), filled by the
// adaptive lattice exactly as vw_warp_file fills them (same tolerance, sampler reach and
// culling), each non-culled voxel compared with vw_mapping_eval.
struct ErrorStats {
    double maxError = 0;   // input index units (= voxels)
    double meanError = 0;
    int32_t worst[3] = {0, 0, 0}; // output index of the largest error
    uint64_t voxels = 0;   // non-culled voxels compared
    // voxels the lattice filled by value (vw_lattice.by_value): their positions are not
    // compared; the input sampled at the filled and at the exact position is, value and state
    uint64_t byValue = 0, byValueDiffer = 0;
    uint64_t evaluations = 0, blocks = 0, culledBlocks = 0;
    // ffd: against the bench's own Bernstein FFD (x_ref: its Newton inverse; F: its forward map)
    uint64_t refVoxels = 0;
    double exactVsRef = 0, defaultVsRef = 0, meanDefaultVsRef = 0; // |x - x_ref|, voxels
    double fwdExact = 0, fwdDefault = 0, meanFwdDefault = 0;     // |F(x) - y|, voxels
};

// The engine's uniform_fn for one float grid sampled linearly (warp.c, vw__uniform_over).
static int benchUniform(void* user, int, const double lo[3], const double hi[3])
{
    float value;
    int active;
    return vw_sample_linear_one_value(static_cast<vw_nano_reader*>(user), lo, hi, &value, &active);
}

ErrorStats measureError(const Input& in, const Case& c, double tolerance, int threads)
{
    const BernsteinFfd* ffd = c.ffd ? &c.ffdIndex : nullptr;
    const vw_grid_info* info = vw_file_grid(in.file, 0);
    vw_construct_ctx cctx{};
    cctx.struct_size = sizeof cctx;
    cctx.voxel_size = info->voxel_size[0];
    cctx.tolerance = 0.25 * tolerance * info->voxel_size[0]; // as warp.c: the fields' share
    // (the tets' and the FFD's near_sharp read it: the lattice measured is the one warped)
    vw_stack stack;
    vw_error err;
    if (vw_stack_build(&c.scene, &cctx, &stack, &err)) die("%s", err.message);
    vw_affine i2w, w2i;
    std::memcpy(i2w.m, info->index_to_world, sizeof i2w.m);
    std::memcpy(w2i.m, info->world_to_index, sizeof w2i.m);
    vw_mapping m;
    if (vw_mapping_init(&m, &stack, &i2w, &w2i)) die("out of memory");
    vw_nano_grid nano;
    char why[256];
    if (vw_grid_load(info, why, sizeof why)) die("%s", why);
    if (vw_nano_grid_init(&nano, info->nano_data, info->nano_bytes)) die("bad NanoVDB grid");
    vw_occupancy occ;
    if (vw_occupancy_build(&occ, &nano, info->active_bbox.min, info->active_bbox.max, info->empty))
        die("out of memory");
    const vw_occupancy* occp = &occ;
    const int radius = vw_sampler_radius(VW_SAMPLER_LINEAR);
    vw_adaptive_opts ao = {tolerance, 0, radius, &occp, 1};
    vw_ibox64 inBox;
    for (int a = 0; a < 3; ++a)
        inBox.lo[a] = info->active_bbox.min[a], inBox.hi[a] = info->active_bbox.max[a];
    vw_ibox64 region;
    if (vw_output_region(&m, &inBox, radius + 2 + 8, &region)) // as warp.c
        die("the benchmark's warp leaves the index range");
    int64_t lo[3], nb[3];
    for (int a = 0; a < 3; ++a) {
        lo[a] = region.lo[a] & ~int64_t(VW_BLOCK - 1);
        nb[a] = ((region.hi[a] | (VW_BLOCK - 1)) - lo[a] + 1) / VW_BLOCK;
    }
    const uint64_t total = uint64_t(nb[0] * nb[1] * nb[2]);
    std::atomic<uint64_t> next{0};
    std::vector<ErrorStats> part(static_cast<size_t>(threads));
    std::vector<double> sums(static_cast<size_t>(threads), 0.0);
    std::vector<double> refSums(2 * static_cast<size_t>(threads), 0.0);
    std::atomic<uint64_t> refInv{0}, refFwd{0};
    auto work = [&](int t) {
        vw_lattice l;
        if (vw_lattice_alloc(&l)) die("out of memory");
        vw_nano_reader reader; // as the voxel loop sets the lattice up for such a grid
        vw_nano_reader_init(&reader, &nano);
        l.uniform_fn = benchUniform, l.uniform_user = &reader, l.forward_neighbours = 0;
        ErrorStats& s = part[size_t(t)];
        std::unique_ptr<FfdIndexMap> ref(ffd ? new FfdIndexMap(ffd, &refInv, &refFwd) : nullptr);
        for (;;) {
            const uint64_t b = next.fetch_add(1);
            if (b >= total) break;
            const int64_t bz = int64_t(b % uint64_t(nb[2]));
            const int64_t by = int64_t((b / uint64_t(nb[2])) % uint64_t(nb[1]));
            const int64_t bx = int64_t(b / (uint64_t(nb[2]) * uint64_t(nb[1])));
            const int32_t o[3] = {int32_t(lo[0] + bx * VW_BLOCK), int32_t(lo[1] + by * VW_BLOCK),
                                  int32_t(lo[2] + bz * VW_BLOCK)};
            ++s.blocks;
            if (vw_lattice_fill(&l, &m, o, &ao)) {
                ++s.culledBlocks;
                continue;
            }
            for (int i = 0; i < VW_BLOCK; ++i)
                for (int j = 0; j < VW_BLOCK; ++j)
                    for (int k = 0; k < VW_BLOCK; ++k) {
                        if (l.culled[(i * VW_BLOCK + j) * VW_BLOCK + k]) continue;
                        const double y[3] = {double(o[0] + i), double(o[1] + j), double(o[2] + k)};
                        double x[3];
                        const double* p = l.pos[vw_lattice_index(i, j, k)];
                        if (l.by_value[(i * VW_BLOCK + j) * VW_BLOCK + k]) {
                            vw_mapping_eval(&m, y, x);
                            float vp = 0, vx = 0;
                            const int ap = vw_sample(&reader, VW_SAMPLER_LINEAR, p, &vp),
                                      ax = vw_sample(&reader, VW_SAMPLER_LINEAR, x, &vx);
                            ++s.byValue;
                            s.byValueDiffer += ap != ax || (ap && vp != vx);
                            continue;
                        }
                        // the lattice's position seeds a forward warp's Newton (the solution
                        // is unique where F does not fold); inverse-defined warps ignore it
                        vw_mapping_eval_ex(&m, y, std::isfinite(p[0] + p[1] + p[2]) ? p : nullptr, x, nullptr);
                        // no preimage (NaN, a cage's or a taper's) must be no preimage in both
                        const bool nanP = std::isnan(p[0] + p[1] + p[2]),
                                   nanX = std::isnan(x[0] + x[1] + x[2]);
                        if (nanP && nanX) continue;
                        const double e = nanP != nanX ? HUGE_VAL
                                                      : std::sqrt((p[0] - x[0]) * (p[0] - x[0]) +
                                                                  (p[1] - x[1]) * (p[1] - x[1]) +
                                                                  (p[2] - x[2]) * (p[2] - x[2]));
                        if (e > s.maxError) {
                            s.maxError = e;
                            for (int a = 0; a < 3; ++a) s.worst[a] = int32_t(y[a]);
                        }
                        sums[size_t(t)] += e;
                        ++s.voxels;
                        if (!ref || nanX || nanP) continue;
                        const Vec3d Y(y[0], y[1], y[2]), X(x[0], x[1], x[2]), P(p[0], p[1], p[2]);
                        const Vec3d xr = ref->invTransform(Y);
                        Vec3d FX, FP;
                        ffd->eval(X, FX, nullptr);
                        ffd->eval(P, FP, nullptr);
                        const double dp = (P - xr).length(), fp = (FP - Y).length();
                        s.exactVsRef = std::max(s.exactVsRef, (X - xr).length());
                        s.defaultVsRef = std::max(s.defaultVsRef, dp);
                        s.fwdExact = std::max(s.fwdExact, (FX - Y).length());
                        s.fwdDefault = std::max(s.fwdDefault, fp);
                        refSums[2 * size_t(t)] += dp, refSums[2 * size_t(t) + 1] += fp;
                        ++s.refVoxels;
                    }
        }
        s.evaluations = l.evaluations;
        vw_lattice_free(&l);
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
    ErrorStats r;
    double sum = 0;
    for (int t = 0; t < threads; ++t) {
        const ErrorStats& s = part[size_t(t)];
        if (s.maxError > r.maxError) {
            r.maxError = s.maxError;
            std::memcpy(r.worst, s.worst, sizeof r.worst);
        }
        r.voxels += s.voxels, r.evaluations += s.evaluations;
        r.byValue += s.byValue, r.byValueDiffer += s.byValueDiffer;
        r.blocks += s.blocks, r.culledBlocks += s.culledBlocks;
        sum += sums[size_t(t)];
        r.refVoxels += s.refVoxels;
        r.exactVsRef = std::max(r.exactVsRef, s.exactVsRef);
        r.defaultVsRef = std::max(r.defaultVsRef, s.defaultVsRef);
        r.fwdExact = std::max(r.fwdExact, s.fwdExact);
        r.fwdDefault = std::max(r.fwdDefault, s.fwdDefault);
        r.meanDefaultVsRef += refSums[2 * size_t(t)], r.meanFwdDefault += refSums[2 * size_t(t) + 1];
    }
    r.meanError = r.voxels ? sum / double(r.voxels) : 0.0;
    if (r.refVoxels)
        r.meanDefaultVsRef /= double(r.refVoxels), r.meanFwdDefault /= double(r.refVoxels);
    vw_occupancy_free(&occ);
    vw_mapping_free(&m);
    vw_stack_free(&stack);
    return r;
}

// ------------------------------------------------------------------ peak memory (child)

// One voxwarp run in a fresh process (this executable, exec'd): prints
//   MEM base_kb open_peak_kb after_open_kb warp_peak_kb maxrss_kb in_bytes nano_bytes out_bytes
int childMemory(const char* inPath, const char* scenePath, int threads)
{
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, size_t(threads));
    vw_scene scene;
    vw_error err;
    if (vw_scene_read(scenePath, 0.0, &scene, &err)) die("%s", err.message);
    const long base = statusKB("VmRSS");
    vw_file* f = nullptr;
    char msg[512];
    if (vw_file_open(inPath, &f, msg, sizeof msg)) die("%s", msg);
    // the NanoVDB copies the warp makes first (vw_grid_load), counted with the open
    for (int i = 0; i < vw_file_grid_count(f); ++i)
        if (vw_file_grid(f, i)->kind != VW_GRID_OTHER && vw_grid_load(vw_file_grid(f, i), msg, sizeof msg))
            die("%s", msg);
    const long openPeak = statusKB("VmHWM"), afterOpen = statusKB("VmRSS");
    uint64_t inBytes = 0, nanoBytes = 0, outBytes = 0;
    for (int i = 0; i < vw_file_grid_count(f); ++i)
        inBytes += vw_file_grid(f, i)->memory_bytes, nanoBytes += vw_file_grid(f, i)->nano_bytes;
    const bool reset = resetPeakRss();
    vw_warp_opts o = vw_warp_opts_default();
    o.threads = threads;
    vw_warp_result res;
    // as the command warps: each grid's input freed once warped (src/lib/pipeline.c)
    if (vw_warp_file_releasing_input(f, &scene, &o, &res, &err)) die("%s", err.message);
    const long warpPeak = reset ? statusKB("VmHWM") : -1;
    for (int i = 0; i < res.count; ++i) outBytes += vw_out_grid_memory_bytes(res.outs[i]);
    rusage u;
    getrusage(RUSAGE_SELF, &u);
    std::printf("MEM %ld %ld %ld %ld %ld %" PRIu64 " %" PRIu64 " %" PRIu64 "\n", base, openPeak,
                afterOpen, warpPeak, long(u.ru_maxrss), inBytes, nanoBytes, outBytes);
    vw_warp_result_free(&res);
    vw_file_close(f);
    vw_scene_free(&scene);
    return 0;
}

struct MemResult {
    bool ok = false;
    long base = 0, openPeak = 0, afterOpen = 0, warpPeak = 0, maxrss = 0; // kB
    uint64_t in = 0, nano = 0, out = 0;                                    // bytes
};

std::string g_self;

MemResult measureMemory(const Input& in, const Case& c, int threads)
{
    MemResult m;
    const std::string cmd = "'" + g_self + "' --child-memory '" + in.path + "' '" + c.scenePath +
                            "' " + std::to_string(threads);
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return m;
    char line[512];
    while (std::fgets(line, sizeof line, p)) {
        if (std::sscanf(line, "MEM %ld %ld %ld %ld %ld %" SCNu64 " %" SCNu64 " %" SCNu64, &m.base,
                        &m.openPeak, &m.afterOpen, &m.warpPeak, &m.maxrss, &m.in, &m.nano,
                        &m.out) == 8)
            m.ok = true;
    }
    if (pclose(p) != 0) m.ok = false;
    return m;
}

// ------------------------------------------------------------------ verification

FloatGrid::Ptr readBack(const std::string& path)
{
    openvdb::io::File f(path);
    f.open();
    auto grids = f.getGrids();
    f.close();
    if (!grids || grids->empty()) die("%s: no grids", path.c_str());
    auto g = openvdb::gridPtrCast<FloatGrid>((*grids)[0]);
    if (!g) die("%s: not a float grid", path.c_str());
    return g;
}

struct Diff {
    uint64_t onlyA = 0, onlyB = 0, both = 0;
    double maxDiff = 0, meanDiff = 0;
    Coord worst{0, 0, 0}; // where |a - b| is largest
    float worstA = 0, worstB = 0;
};

// Active voxels (tiles voxelized) of a and b: where both are active, max |a - b|.
Diff compareGrids(const FloatGrid& a0, const FloatGrid& b0)
{
    auto a = a0.deepCopy(), b = b0.deepCopy();
    a->tree().voxelizeActiveTiles();
    b->tree().voxelizeActiveTiles();
    Diff d;
    auto accB = b->getConstAccessor();
    for (auto it = a->cbeginValueOn(); it; ++it) {
        float vb;
        if (accB.probeValue(it.getCoord(), vb)) {
            ++d.both;
            if (std::fabs(*it - vb) > d.maxDiff)
                d.maxDiff = std::fabs(*it - vb), d.worst = it.getCoord(), d.worstA = *it, d.worstB = vb;
            d.meanDiff += double(std::fabs(*it - vb));
        } else {
            ++d.onlyA;
        }
    }
    auto accA = a->getConstAccessor();
    for (auto it = b->cbeginValueOn(); it; ++it)
        if (!accA.isValueOn(it.getCoord())) ++d.onlyB;
    if (d.both) d.meanDiff /= double(d.both);
    return d;
}

// ------------------------------------------------------------------ results and tables

struct Row {
    std::string input, kase;
    bool affine = false;
    int features = 0, threads = 0;
    VwRun def, exact;
    OvdbRun ovdb, ovdbVoxelized; // the latter: affine, on the voxelized copy (tile caveat)
    OvdbRun ovdbEngineEval;      // features, 1 thread: GridResampler with vw_mapping_eval
    WholeRun vwWhole, ovdbWhole; // read + warp + finish + write
    double ceiling = 0;          // 1 thread only: the machine's 2-over-1 (machineCeiling)
};

double mvps(uint64_t voxels, double seconds) { return seconds > 0 ? double(voxels) / seconds / 1e6 : 0; }

// A case's throughput over the same input's affine case: warp only, and per CPU-second.
void againstOwnAffine(const Row& r, const Row& affine, double& warpOnly, double& perCpu)
{
    const uint64_t n = r.def.stats.voxels_active_out, na = affine.def.stats.voxels_active_out;
    warpOnly = mvps(n, r.def.warp()) / mvps(na, affine.def.warp());
    perCpu = mvps(n, r.def.cpu) / mvps(na, affine.def.cpu);
}

struct Target {
    std::string what, measured;
    bool pass;
};

} // namespace

int main(int argc, char** argv)
{
    char exe[4096];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    g_self = n > 0 ? std::string(exe, size_t(n)) : std::string(argv[0]);
    if (argc == 5 && std::strcmp(argv[1], "--child-memory") == 0)
        return childMemory(argv[2], argv[3], std::atoi(argv[4]));

    Config cfg;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) die("%s needs a value", a.c_str());
            return argv[++i];
        };
        if (a == "--quick") cfg.quick = true;
        else if (a == "--threads") cfg.threads = parseInts(value(), "thread");
        else if (a == "--features") cfg.features = parseInts(value(), "feature");
        else if (a == "--reps") cfg.maxReps = parseInts(value(), "repetition")[0];
        else if (a == "--all-reps") cfg.minRepSeconds = 1e30; // every case best of --reps runs
        else if (a == "--inputs") {
            cfg.inputs.clear();
            std::stringstream ss(value());
            std::string s;
            while (std::getline(ss, s, ',')) {
                if (s != "fog" && s != "levelset" && s != "bunny")
                    die("--inputs: fog, levelset and/or bunny");
                cfg.inputs.push_back(s);
                cfg.bunnyAsked = cfg.bunnyAsked || s == "bunny";
            }
        } else if (a == "--verify") cfg.verify = true;
        else if (a == "--voxwarp-only") cfg.openvdb = cfg.exact = false;
        else if (a == "--no-affine") cfg.affine = false;
        else if (a == "--no-features") cfg.features.clear(), cfg.smooth.clear();
        else if (a == "--no-cages") cfg.cages = false;
        else if (a == "--no-ffd") cfg.ffd = false;
        else if (a == "--no-bend") cfg.bend = false;
        else if (a == "--bunny") cfg.bunny = value();
        else if (a == "--smooth") cfg.smooth = parseInts(value(), "smooth feature");
        else if (a == "--no-memory") cfg.memory = false;
        else if (a == "--no-error") cfg.error = false;
        else if (a == "--keep") cfg.keep = true;
        else if (a == "--strict") cfg.strict = true;
        else if (a == "--dir") cfg.dir = value();
        else if (a == "--wait-quiet") cfg.waitQuiet = std::atof(value().c_str());
        else if (a == "--help" || a == "-h") {
            std::printf("usage: vw_bench [--quick] [--threads 1,2] [--features 4,16,64] [--smooth 16] "
                        "[--inputs fog,levelset] [--reps N] [--all-reps] [--verify] [--no-memory] "
                        "[--no-error] [--keep] [--dir DIR] [--strict] [--voxwarp-only] [--no-affine] [--no-features] [--no-cages] [--no-ffd] [--no-bend] [--bunny FOG.vdb] [--wait-quiet SECONDS]\n");
            return 0;
        } else die("unknown option %s (try --help)", a.c_str());
    }
    if (cfg.quick) cfg.radiusVoxels = 40;
    if (!cfg.ffd && !cfg.bunnyAsked) // the bunny is there for the FFD case
        cfg.inputs.erase(std::remove(cfg.inputs.begin(), cfg.inputs.end(), "bunny"), cfg.inputs.end());
    if (cfg.bunny.empty()) // --quick: the same mesh at dim=96
        cfg.bunny = std::string(VW_BENCH_DATA) + (cfg.quick ? "/bunny_fog.vdb" : "/bunny_fog256.vdb");
    const int maxThreads = *std::max_element(cfg.threads.begin(), cfg.threads.end());

    openvdb::initialize();
    for (const double t0 = now(); cfg.waitQuiet > 0 && load1() > 0.5 && now() - t0 < cfg.waitQuiet;) {
        std::fprintf(stderr, "vw_bench: waiting for a quiet machine (load %s)\n", loadAverage().c_str());
        sleep(15);
    }
    const double tStart = now();
    const std::string loadStart = loadAverage();

    // ---- machine
    utsname un;
    uname(&un);
    std::printf("# vw_bench%s\n\n", cfg.quick ? " --quick" : "");
    std::printf("- machine: %ld online CPUs (nproc), %s; %s %s\n", sysconf(_SC_NPROCESSORS_ONLN),
                cpuModel().c_str(), un.sysname, un.release);
    std::printf("- software: OpenVDB %s, oneTBB %d.%d, compiler %s%s\n",
                openvdb::getLibraryVersionString(), TBB_VERSION_MAJOR, TBB_VERSION_MINOR,
                __VERSION__,
#ifdef NDEBUG
                ""
#else
                " (NOT a release build: assertions on)"
#endif
    );
    std::printf("- load average at start: %s%s\n", loadStart.c_str(),
                load1() > 0.5 ? "  (BUSY machine: numbers below are not clean)" : "");
    std::fflush(stdout);

    // ---- inputs
    std::string dir = cfg.dir;
    if (dir.empty()) {
        char tmpl[] = "/tmp/vw_bench_XXXXXX";
        if (!mkdtemp(tmpl)) die("cannot make a temporary folder");
        dir = tmpl;
    } else {
        mkdir(dir.c_str(), 0755);
    }
    std::vector<Input> inputs;
    for (const std::string& name : cfg.inputs) {
        Input in;
        in.name = name;
        in.path = dir + "/" + name + ".vdb";
        std::string what = fmt("sphere radius %.0f voxels (voxel %g)", cfg.radiusVoxels, cfg.voxel);
        if (name == "bunny") {
            if (!readBunny(cfg.bunny, in)) {
                if (cfg.bunnyAsked) die("%s: no such fog volume (tests/data/fetch-meshes makes it)", cfg.bunny.c_str());
                std::printf("- input bunny skipped (and with it the ffd case): no %s (tests/data/fetch-meshes makes it)\n",
                            cfg.bunny.c_str());
                continue;
            }
            const openvdb::CoordBBox b = in.grid->evalActiveVoxelBoundingBox();
            what = fmt("%s, grid '%s', %d x %d x %d voxels (voxel %.4g)", cfg.bunny.c_str(),
                       in.grid->getName().c_str(), b.dim()[0], b.dim()[1], b.dim()[2],
                       in.grid->voxelSize()[0]);
        } else {
            in.grid = name == "fog" ? makeFog(cfg) : makeLevelSet(cfg);
        }
        const uint64_t act = in.grid->activeVoxelCount();
        if (name == "fog" && !cfg.quick && act < 5000000)
            die("fog input has %" PRIu64 " active voxels, fewer than 5e6", act);
        if (in.temporary) writeGrid(in.path, in.grid);
        if (in.grid->tree().activeTileCount() > 0 && name != "bunny") { // the tile caveat: spheres
            in.voxelized = in.grid->deepCopy();
            in.voxelized->tree().voxelizeActiveTiles();
        }
        char msg[512];
        if (vw_file_open(in.path.c_str(), &in.file, msg, sizeof msg))
            die("%s (if volume/ is being rebuilt, wait and retry)", msg);
        const vw_grid_info* info = vw_file_grid(in.file, 0);
        std::printf("- input %s: %s, %" PRIu64
                    " active voxels (%" PRIu64 " in %" PRIu64 " active tiles), %" PRIu64
                    " leaves; OpenVDB tree %.1f MiB, NanoVDB copy %.1f MiB\n",
                    name.c_str(), what.c_str(), act,
                    act - in.grid->tree().activeLeafVoxelCount(), in.grid->tree().activeTileCount(),
                    uint64_t(in.grid->tree().leafCount()), double(info->memory_bytes) / 1048576.0,
                    double(info->nano_bytes) / 1048576.0);
        inputs.push_back(std::move(in));
    }

    // ---- scenes
    std::vector<Case> cases;
    if (cfg.affine) {
        Case c;
        c.name = "affine";
        c.affine = true;
        c.scenePath = dir + "/affine.json";
        writeText(c.scenePath, affineScene(cfg, c.fwdWorldRow));
        cases.push_back(std::move(c));
    }
    for (int smooth = 0; smooth < 2; ++smooth)
        for (int nf : smooth ? cfg.smooth : cfg.features) {
            Case c;
            c.name = fmt(smooth ? "smooth %d" : "features %d", nf);
            c.features = nf;
            c.smooth = smooth;
            c.scenePath = dir + fmt(smooth ? "/smooth%d.json" : "/features%d.json", nf);
            writeText(c.scenePath, featureScene(cfg, nf, smooth));
            c.ref = vwref::loadScene(c.scenePath);
            cases.push_back(std::move(c));
        }
    CageBuild cageBuild;
    double tetsBuildSeconds = 0; // the tets case's own cage, meshed once before its runs
    int tetsCount = 0;
    if (cfg.cages) {
        cageBuild = measureCageBuild(cfg, dir);
        if (cageBuild.error.empty()) {
            Case c;
            c.name = "tets 10k";
            c.cage = true;
            c.scenePath = dir + "/tets.json";
            writeText(c.scenePath,
                      tetsScene(cfg, dir, &tetsBuildSeconds, &tetsCount, &cageBuild.error));
            if (cageBuild.error.empty()) cases.push_back(std::move(c));
        }
    }
    for (const Input& in : inputs) {
        if (in.name != "bunny" || cfg.features.empty()) continue;
        Case c;
        c.name = "issue features 16";
        c.features = 16;
        c.onBunny = true;
        c.scenePath = dir + "/bunny_features16.json";
        writeText(c.scenePath, bunnyFeatureScene(*in.grid));
        c.ref = vwref::loadScene(c.scenePath);
        cases.push_back(std::move(c));
    }
    for (const Input& in : inputs) {
        if (in.name != "levelset" || !cfg.bend) continue;
        Case c;
        c.name = "bend";
        c.bend = true;
        c.scenePath = dir + "/bend.json";
        writeText(c.scenePath, bendScene(cfg, c.bendWorld));
        cases.push_back(std::move(c));
    }
    for (const Input& in : inputs) {
        if (in.name != "bunny" || !cfg.ffd) continue;
        Case c;
        c.name = "ffd 4x4x4";
        c.ffd = true;
        c.scenePath = dir + "/ffd.json";
        const BernsteinFfd world = ffdLattice(*in.grid);
        writeText(c.scenePath, ffdScene(world));
        const openvdb::math::Transform& xf = in.grid->transform();
        c.ffdIndex = world.mapped([&xf](const Vec3d& p) { return xf.worldToIndex(p); });
        cases.push_back(std::move(c));
    }
    for (Case& c : cases) {
        vw_error err;
        if (vw_scene_read(c.scenePath.c_str(), 0.0, &c.scene, &err)) die("%s", err.message);
    }
    for (const Input& in : inputs)
        for (const Case& c : cases)
            if (c.bend && c.runsOn(in.name)) checkBend(in, c);
    if (cfg.cages && !cageBuild.error.empty())
        std::printf("- cages skipped: %s\n", cageBuild.error.c_str());
    else if (cfg.cages)
        std::printf("- cages: tets 10k = a box of half side 1.083 R about the centre, 6 quads per "
                    "face edge (218 vertices), twisted about z by 0.35 rad at top and bottom, TetGen "
                    "pq1.414aVYQz with V = volume / 10 000 (fog input only, no OpenVDB side), "
                    "meshed once (%d tetrahedra, %.3f s: TetGen + harmonic solve, not in the "
                    "timed warp) and read as .node/.ele; cage "
                    "build = vw_cage_build on a twisted 13-quad box (%d vertices): %d points, %d "
                    "tetrahedra, best of 3\n",
                    tetsCount, tetsBuildSeconds, cageBuild.vertices, cageBuild.points,
                    cageBuild.tets);
    std::printf("- scenes: affine = 20 deg about (1,2,3) + scale 1.05 about the centre + "
                "(0.137, -0.291, 0.423) voxels; features N = N/2 points + N/2 segments, "
                "moves <= 3 voxels, segments turned <= 4 deg, a = 4 voxels, b = 2; smooth N = "
                "the same with a = R/4; ffd 4x4x4 = a Bernstein lattice of 4 x 4 x 4 points "
                "around the bunny's bbox padded by L/10 (L its largest side), the outer layer "
                "fixed, the inner 2 x 2 x 2 turned by +-0.08 rad about y (upper / lower layer), "
                "the upper leaning by 0.04 L in z, all pulled down by 0.03 L and out by 4 %% "
                "(bunny input only; OpenVDB: GridResampler + a functor "
                "inverting the bench's own Bernstein FFD by damped Newton); bend = the level "
                "set's z axis through its centre bent toward +x by 60 deg over [-R, R] (Barr; "
                "OpenVDB: GridResampler + the bend's closed-form inverse) (%s)\n",
                dir.c_str());
    const std::string reps = cfg.minRepSeconds > 1e29
                                 ? fmt("best of %d runs, every case", cfg.maxReps)
                                 : fmt("best of up to %d runs while under %.0f s", cfg.maxReps,
                                       cfg.minRepSeconds);
    std::printf("- timing: wall clock of the warp call only (%s); voxwarp 'warp' = "
                "vw_warp_file minus its finishing step "
                "(vw_out_grid_finish: prune / level-set renormalisation)\n\n",
                reps.c_str());
    std::fflush(stdout);

    // ---- runs
    std::vector<Row> rows;
    std::map<std::string, ErrorStats> errors;
    std::map<std::string, MemResult> memory;
    std::map<std::string, DenseRun> denseRuns; // input -> the dense-loop limit (affine case)
    std::vector<std::string> verifyLines;
    bool errorBoundBroken = false;
    Diff ffdValues; // ffd: voxwarp's default output against GridResampler + Newton's
    int ffdValuesThreads = 0;
    vw_warp_stats ffdStats{};
    for (const Input& in : inputs) {
        for (const Case& c : cases) {
            if (!c.runsOn(in.name)) continue;
            const std::string key = in.name + "|" + c.name;
            std::vector<Row> caseRows;
            // the bunny is there for the FFD's and issue 12's feature targets: default-mode runs
            // and OpenVDB's, without the exact, OpenVDB whole-run and voxelized-copy extras (a
            // minute more between them); voxwarp's own whole run (a second) stays, for the
            // whole run's 2-over-1
            const bool extras = in.name != "bunny";
            for (int t : cfg.threads) {
                Row r;
                r.input = in.name, r.kase = c.name, r.affine = c.affine, r.features = c.features;
                r.threads = t;
                r.def = bestOf<VwRun>(cfg, [&] { return runVoxwarp(in, c, t, false, ""); });
                if (cfg.exact && extras)
                    r.exact = bestOf<VwRun>(cfg, [&] { return runVoxwarp(in, c, t, true, ""); });
                if (cfg.openvdb && !c.cage)
                    r.ovdb = bestOf<OvdbRun>(cfg, [&] { return runOpenVdb(in, c, t); });
                r.vwWhole = bestOf<WholeRun>(
                    cfg, [&] { return wholeVoxwarp(in, c, t, dir + "/whole_vw.vdb"); });
                if (t == 1 && std::count(cfg.threads.begin(), cfg.threads.end(), 2))
                    r.ceiling = machineCeiling(in, c, cfg.maxReps);
                if (cfg.openvdb && !c.cage && extras)
                    r.ovdbWhole = bestOf<WholeRun>(
                        cfg, [&] { return wholeOpenVdb(in, c, t, dir + "/whole_ovdb.vdb"); });
                if (cfg.openvdb && !c.affine && !c.cage && !c.ffd && t == 1) {
                    const EngineMapping em(in, c);
                    r.ovdbEngineEval = bestOf<OvdbRun>(
                        cfg, [&] { return runOpenVdb(in, c, t, nullptr, &em.m); });
                    r.ovdbEngineEval.out.reset();
                }
                if (cfg.openvdb && c.affine && in.voxelized && extras) {
                    r.ovdbVoxelized =
                        bestOf<OvdbRun>(cfg, [&] { return runOpenVdb(in, c, t, in.voxelized.get()); });
                    r.ovdbVoxelized.out.reset();
                }
                std::fprintf(stderr,
                             "[%6.0fs] %-8s %-12s %dt: voxwarp %.3fs (finish %.3fs) exact %.3fs, "
                             "OpenVDB %.3fs (+ renorm %.3fs); whole runs %.3fs / %.3fs, load %s\n",
                             now() - tStart, in.name.c_str(), c.name.c_str(), t, r.def.seconds,
                             r.def.finish, r.exact.seconds, r.ovdb.seconds, r.ovdb.renorm,
                             r.vwWhole.seconds, r.ovdbWhole.seconds, loadAverage().c_str());
                if (!cfg.verify && !(c.ffd && t == cfg.threads.front())) r.ovdb.out.reset();
                caseRows.push_back(std::move(r));
            }
            if (c.ffd && cfg.openvdb) // the two sides' outputs, voxel by voxel, at the first
                for (const Row& r : caseRows) { // thread count (1: GridResampler unthreaded)
                    if (r.threads != cfg.threads.front()) continue;
                    const std::string pd = dir + "/out_ffd_default.vdb";
                    const VwRun v = runVoxwarp(in, c, r.threads, false, pd);
                    ffdValues = compareGrids(*readBack(pd), *r.ovdb.out);
                    ffdValuesThreads = r.threads;
                    ffdStats = v.stats;
                    std::remove(pd.c_str());
                }
            if (cfg.verify && cfg.openvdb && !c.cage) {
                // voxwarp's outputs through vw_file_write, read back with OpenVDB
                std::string stem = dir + "/out_" + in.name + "_" + c.name;
                std::replace(stem.begin(), stem.end(), ' ', '_');
                const std::string pd = stem + "_default.vdb", pe = stem + "_exact.vdb";
                runVoxwarp(in, c, maxThreads, false, pd);
                runVoxwarp(in, c, maxThreads, true, pe);
                const FloatGrid::Ptr gd = readBack(pd), ge = readBack(pe);
                const Diff de = compareGrids(*gd, *ge);
                std::string line = fmt("%s, %s: default vs --exact: max |dv| %.3g over %" PRIu64
                                       " common active voxels, %" PRIu64 " / %" PRIu64
                                       " active in one only",
                                       in.name.c_str(), c.name.c_str(), de.maxDiff, de.both,
                                       de.onlyA, de.onlyB);
                // level sets: voxwarp rebuilds the band, OpenVDB does not; not comparable
                for (const Row& r : caseRows) {
                    if (in.name == "levelset") break;
                    const Diff dv = compareGrids(*ge, *r.ovdb.out);
                    line += fmt("; --exact vs OpenVDB %s at %d thread%s (%s): max |dv| %.3g over %" PRIu64
                                ", %" PRIu64 " active only in voxwarp, %" PRIu64 " only in OpenVDB",
                                c.affine ? "GridTransformer" : c.ffd ? "GridResampler + Newton" : "GridResampler", r.threads,
                                r.threads > 1 ? "s" : "", r.threads > 1 ? "threaded" : "setThreaded(false)",
                                dv.maxDiff, dv.both, dv.onlyA, dv.onlyB);
                }
                verifyLines.push_back(line);
                if (!cfg.keep) std::remove(pd.c_str()), std::remove(pe.c_str());
            }
            for (Row& r : caseRows) {
                r.ovdb.out.reset();
                rows.push_back(std::move(r));
            }
            if (cfg.error) {
                const ErrorStats e = measureError(in, c, cfg.tolerance, maxThreads);
                errors[key] = e;
                if (e.maxError > cfg.tolerance || e.byValueDiffer) errorBoundBroken = true;
                std::fprintf(stderr, "[%6.0fs] %-8s %-12s error: max %.4g voxels over %" PRIu64 " voxels\n",
                             now() - tStart, in.name.c_str(), c.name.c_str(), e.maxError, e.voxels);
            }
            if (c.affine) {
                denseRuns[in.name] = runDenseLoop(in, c);
                std::fprintf(stderr, "[%6.0fs] %-8s dense loop %.3fs for %" PRIu64 " voxels\n",
                             now() - tStart, in.name.c_str(), denseRuns[in.name].seconds,
                             denseRuns[in.name].voxels);
            }
            if (cfg.memory) {
                memory[key] = measureMemory(in, c, maxThreads);
                std::fprintf(stderr, "[%6.0fs] %-8s %-12s memory measured\n", now() - tStart,
                             in.name.c_str(), c.name.c_str());
            }
        }
    }
    const std::string loadEnd = loadAverage();

    // ---- table 1: throughput
    std::printf("## Throughput (million active output voxels per second)\n\n");
    std::printf("voxwarp: default mode (tolerance %.2g) and --exact; 'warp' excludes, 'w+f' includes "
                "the finishing step (fog: prune; level set: band renormalisation). OpenVDB: "
                "GridTransformer (affine) or GridResampler + reference functor (features), "
                "BoxSampler, level sets with its own pruneLevelSet + signedFloodFill (its "
                "renormalisation is in the next-but-one table).\n\n",
                cfg.tolerance);
    std::printf("| input | case | thr | active out voxwarp | active out OpenVDB | voxwarp warp | "
                "voxwarp w+f | exact w+f | OpenVDB | voxwarp/OpenVDB (w+f) | (warp) | "
                "exact/OpenVDB | evals / out voxel | out voxels / eval |\n");
    std::printf("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
    for (const Row& r : rows) {
        const uint64_t act = r.def.stats.voxels_active_out;
        const double vw = mvps(act, r.def.seconds), vww = mvps(act, r.def.warp());
        const double ex = mvps(r.exact.stats.voxels_active_out, r.exact.seconds);
        const double ov = mvps(r.ovdb.active, r.ovdb.seconds);
        const double epv = act ? double(r.def.stats.mapping_evaluations) / double(act) : 0;
        auto x = [ov](double v) { return ov > 0 ? fmt("%.1fx", v / ov) : std::string("-"); };
        const bool hasEx = r.exact.seconds > 0;
        std::printf("| %s | %s | %d | %" PRIu64 " | %" PRIu64 " | %.2f | %.2f | %s | %.3f | "
                    "%s | %s | %s | %.5f | %.0f |\n",
                    r.input.c_str(), r.kase.c_str(), r.threads, act, r.ovdb.active, vww, vw,
                    hasEx ? fmt("%.2f", ex).c_str() : "-", ov, x(vw).c_str(), x(vww).c_str(),
                    hasEx ? x(ex).c_str() : "-", epv, epv > 0 ? 1.0 / epv : 0.0);
    }

    // ---- table 1b: the dense-loop limit
    if (!denseRuns.empty()) {
        std::printf("\n## The dense-loop limit (affine, 1 thread)\n\n");
        std::printf("A dense trilinear loop over the output's box (x = M y stepped along z, eight reads "
                    "from a dense copy of the input's active box, one write; no trees, tiles or "
                    "culling): every voxel of the box computed. voxwarp: its affine warp at 1 thread, "
                    "active output voxels per second of the warp (no finish).\n\n");
        std::printf("| input | box voxels | dense loop (M voxels/s) | voxwarp affine warp 1t (M active "
                    "voxels/s) | voxwarp / dense |\n|---|--:|--:|--:|--:|\n");
        for (const auto& [name, d] : denseRuns) {
            const Row* a = nullptr;
            for (const Row& r : rows)
                if (r.input == name && r.kase == "affine" && r.threads == 1) a = &r;
            const double dv = mvps(d.voxels, d.seconds);
            const double vw = a ? mvps(a->def.stats.voxels_active_out, a->def.warp()) : 0.0;
            std::printf("| %s | %" PRIu64 " | %.1f | %s | %s |\n", name.c_str(), d.voxels, dv,
                        a ? fmt("%.1f", vw).c_str() : "-", a ? fmt("%.2fx", vw / dv).c_str() : "-");
        }
    }
    // ---- table 2: seconds
    std::printf("\n## Seconds (wall) and CPU use (cpu seconds / wall seconds)\n\n");
    std::printf("'others' = CPU cores that other processes used during the timed run "
                "(/proc/stat minus this process); anything above ~0.05 means the run was shared.\n\n");
    std::printf("| input | case | thr | voxwarp total | of which finish | cpu/wall | others | "
                "exact total | exact finish | others | OpenVDB | cpu/wall | others | "
                "OpenVDB inverse evals / out voxel | OpenVDB forward (Newton) evals |\n");
    std::printf("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
    double worstOthers = 0;
    for (const Row& r : rows) {
        worstOthers = std::max({worstOthers, r.def.others, r.exact.others, r.ovdb.others,
                                r.ovdbVoxelized.others, r.ovdbEngineEval.others});
        std::printf("| %s | %s | %d | %.3f | %.3f | %.2f | %.2f | %.3f | %.3f | %.2f | %.3f | %.2f | %.2f | %s | %s |\n",
                    r.input.c_str(), r.kase.c_str(), r.threads, r.def.seconds, r.def.finish,
                    r.def.cpu / r.def.seconds, r.def.others, r.exact.seconds, r.exact.finish,
                    r.exact.others, r.ovdb.seconds, r.ovdb.cpu / r.ovdb.seconds, r.ovdb.others,
                    r.affine ? "-" : fmt("%.2f", double(r.ovdb.inv) / double(std::max<uint64_t>(r.ovdb.active, 1))).c_str(),
                    r.affine ? "-" : fmt("%" PRIu64, r.ovdb.fwd).c_str());
    }

    // ---- table 2b: both sides finished, and whole runs
    std::printf("\n## Finished outputs and whole runs (seconds, wall)\n\n");
    std::printf("'finished': voxwarp's vw_warp_file (w+f: level sets renormalised after a non-rigid "
                "warp, scaled and trimmed after a similarity) against OpenVDB's resampler "
                "followed, for level sets, by its own renormalisation (tools::sdfToSdf over the "
                "band it resampled; 'renorm'). 'whole run': read the .vdb, warp and finish, "
                "write the .vdb (voxwarp: vw_file_open + vw_warp_file + vw_file_write; OpenVDB: "
                "io::File read + resampler (+ renorm) + io::File write), as a user times the "
                "command.\n\n");
    std::printf("| input | case | thr | voxwarp warp | voxwarp w+f | OpenVDB resample | OpenVDB renorm "
                "| OpenVDB resample + renorm | voxwarp/OpenVDB finished | voxwarp w+f / OpenVDB "
                "resample only | voxwarp whole run | OpenVDB whole run | voxwarp/OpenVDB whole |\n");
    std::printf("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
    for (const Row& r : rows) {
        const double ovf = r.ovdb.seconds + r.ovdb.renorm;
        const bool whole = r.vwWhole.seconds > 0 && r.ovdbWhole.seconds > 0; // ffd: no OpenVDB whole run
        std::printf("| %s | %s | %d | %.3f | %.3f | %.3f | %.3f | %.3f | %.2fx | %.2fx | %.3f | %s | "
                    "%s |\n",
                    r.input.c_str(), r.kase.c_str(), r.threads, r.def.warp(), r.def.seconds,
                    r.ovdb.seconds, r.ovdb.renorm, ovf, ovf / r.def.seconds,
                    r.ovdb.seconds / r.def.seconds, r.vwWhole.seconds,
                    whole ? fmt("%.3f", r.ovdbWhole.seconds).c_str() : "-",
                    whole ? fmt("%.2fx", r.ovdbWhole.seconds / r.vwWhole.seconds).c_str() : "-");
    }

    // ---- tile caveat
    bool anyVox = false;
    for (const Row& r : rows) anyVox = anyVox || r.ovdbVoxelized.seconds > 0;
    if (anyVox) {
        std::printf("\n## Tile caveat: GridTransformer on the tiled input and on its voxelized copy\n\n");
        std::printf("The throughput table uses the same tiled input on both sides. GridTransformer "
                    "transforms each active tile voxel by voxel (internal::TileSampler); on a copy "
                    "with the tiles voxelized it samples leaves instead. Seconds (wall).\n\n");
        std::printf("| input | thr | GridTransformer, tiled input | GridTransformer, voxelized copy | "
                    "active out (voxelized) | voxwarp w+f, tiled input |\n|---|--:|--:|--:|--:|--:|\n");
        for (const Row& r : rows)
            if (r.ovdbVoxelized.seconds > 0)
                std::printf("| %s | %d | %.3f | %.3f | %" PRIu64 " | %.3f |\n", r.input.c_str(),
                            r.threads, r.ovdb.seconds, r.ovdbVoxelized.seconds,
                            r.ovdbVoxelized.active, r.def.seconds);
    }

    // ---- evaluator caveat
    bool anyEng = false;
    for (const Row& r : rows) anyEng = anyEng || r.ovdbEngineEval.seconds > 0;
    if (anyEng) {
        std::printf("\n## Evaluator caveat: GridResampler with the reference functor and with voxwarp's evaluator\n\n");
        std::printf("The reference functor (tests/reference/ref_mapping.cpp) is written for "
                    "clarity, not speed. The same GridResampler run with the functor calling "
                    "voxwarp's own vw_mapping_eval separates what voxwarp gains by evaluating "
                    "less from what it gains by evaluating faster. 1 thread, seconds (wall).\n\n");
        std::printf("| input | case | GridResampler + reference | GridResampler + vw_mapping_eval | "
                    "voxwarp default w+f | voxwarp/OpenVDB, reference | voxwarp/OpenVDB, vw_mapping_eval |\n"
                    "|---|---|--:|--:|--:|--:|--:|\n");
        for (const Row& r : rows)
            if (r.ovdbEngineEval.seconds > 0) {
                const double vw = mvps(r.def.stats.voxels_active_out, r.def.seconds);
                std::printf("| %s | %s | %.3f | %.3f | %.3f | %.1fx | %.1fx |\n", r.input.c_str(),
                            r.kase.c_str(), r.ovdb.seconds, r.ovdbEngineEval.seconds, r.def.seconds,
                            vw / mvps(r.ovdb.active, r.ovdb.seconds),
                            vw / mvps(r.ovdbEngineEval.active, r.ovdbEngineEval.seconds));
            }
    }

    // ---- table 3: evaluations and error
    if (cfg.error) {
        std::printf("\n## Default mode: exact evaluations and measured approximation error\n\n");
        std::printf("Positions from the engine's adaptive lattice (vw_lattice_fill, tolerance %.2g "
                    "voxel) against vw_mapping_eval on every voxel the engine samples (every "
                    "non-culled voxel of the output region's 32^3 blocks). Voxels filled by value "
                    "(where the input reads one value over a proved box holding their image) are "
                    "not compared by position: the input is sampled at their filled and at their "
                    "exact position, and any difference in value or state is counted.\n\n",
                    cfg.tolerance);
        std::printf("| input | case | blocks (culled) | voxels compared | exact evals | "
                    "active out voxels | out voxels / eval | max error (voxels) | at output index | "
                    "mean error | bound held | by value (values differing) |\n");
        std::printf("|---|---|--:|--:|--:|--:|--:|--:|---|--:|---|--:|\n");
        for (const Input& in : inputs)
            for (const Case& c : cases) {
                if (!c.runsOn(in.name)) continue;
                const ErrorStats& e = errors[in.name + "|" + c.name];
                uint64_t act = 0;
                for (const Row& r : rows)
                    if (r.input == in.name && r.kase == c.name) act = r.def.stats.voxels_active_out;
                std::printf("| %s | %s | %" PRIu64 " (%" PRIu64 ") | %" PRIu64 " | %" PRIu64
                            " | %" PRIu64 " | %.0f | %.4f | %d,%d,%d | %.2g | %s | %" PRIu64 " (%" PRIu64 ") |\n",
                            in.name.c_str(), c.name.c_str(), e.blocks, e.culledBlocks, e.voxels,
                            e.evaluations, act, e.evaluations ? double(act) / double(e.evaluations) : 0.0,
                            e.maxError, e.worst[0], e.worst[1], e.worst[2], e.meanError,
                            e.maxError <= cfg.tolerance && e.byValueDiffer == 0 ? "yes" : "NO",
                            e.byValue, e.byValueDiffer);
            }
    }

    // ---- table 3b: the FFD, both sides against the bench's own Bernstein FFD and each other
    for (const Input& in : inputs)
        for (const Case& c : cases) {
            if (!c.ffd || !c.runsOn(in.name)) continue;
            std::printf("\n## FFD: voxwarp and GridResampler + Newton on the same warp\n\n");
            if (cfg.error) {
                const ErrorStats& e = errors[in.name + "|" + c.name];
                std::printf("Positions, on the %" PRIu64 " voxels of the error table that have a "
                            "preimage: x_ref = the bench's own inverse of its own Bernstein FFD "
                            "(the OpenVDB functor's Newton), F = its forward map; y the output "
                            "voxel, voxels.\n\n",
                            e.refVoxels);
                std::printf("| input | case | max |x_exact - x_ref| | max |x_default - x_ref| | mean "
                            "|x_default - x_ref| | max |F(x_exact) - y| | max |F(x_default) - y| | "
                            "mean |F(x_default) - y| |\n|---|---|--:|--:|--:|--:|--:|--:|\n");
                std::printf("| %s | %s | %.2g | %.4f | %.2g | %.2g | %.4f | %.2g |\n", in.name.c_str(),
                            c.name.c_str(), e.exactVsRef, e.defaultVsRef, e.meanDefaultVsRef,
                            e.fwdExact, e.fwdDefault, e.meanFwdDefault);
            }
            if (ffdValuesThreads)
                std::printf("\nValues (%d threads): voxwarp's default output against GridResampler + "
                            "Newton's, active voxels (tiles voxelized): max |dv| %.4g (at %d,%d,%d: %.4g "
                            "against %.4g), mean %.2g over "
                            "%" PRIu64 " voxels active in both; %" PRIu64 " active only in voxwarp's, "
                            "%" PRIu64 " only in OpenVDB's. voxwarp's inverse stats: %" PRIu64
                            " Newton solves, %" PRIu64 " unresolved and %" PRIu64 " folded voxels, "
                            "largest residual %.2g voxels.\n",
                            ffdValuesThreads, ffdValues.maxDiff, ffdValues.worst[0], ffdValues.worst[1],
                            ffdValues.worst[2], ffdValues.worstA, ffdValues.worstB, ffdValues.meanDiff,
                            ffdValues.both,
                            ffdValues.onlyA, ffdValues.onlyB, ffdStats.inverse_solves,
                            ffdStats.unresolved_voxels, ffdStats.folded_voxels,
                            ffdStats.max_residual_voxels);
        }

    // ---- table 4: thread scaling
    std::map<std::string, const Row*> byKey;
    for (const Row& r : rows) byKey[r.input + "|" + r.kase + "|" + std::to_string(r.threads)] = &r;
    const bool haveScaling =
        std::find(cfg.threads.begin(), cfg.threads.end(), 1) != cfg.threads.end() &&
        std::find(cfg.threads.begin(), cfg.threads.end(), 2) != cfg.threads.end();
    if (haveScaling) {
        std::printf("\n## Speed-up, 2 threads over 1 (time(1) / time(2))\n\n");
        std::printf("'two 1-thread warps': the machine's ceiling, the median over the reps of 2 x "
                    "the wall clock of a 1-thread warp / that of two run at once right after it "
                    "(independent jobs: no waiting, no serial part); 'of it': voxwarp w+f's "
                    "speed-up over that.\n\n");
        std::printf("| input | case | voxwarp w+f | voxwarp warp | voxwarp finish | exact w+f | OpenVDB "
                    "| voxwarp whole run | OpenVDB whole run | two 1-thread warps | of it |\n");
        std::printf("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
        for (const Input& in : inputs)
            for (const Case& c : cases) {
                if (!c.runsOn(in.name)) continue;
                const Row* a = byKey[in.name + "|" + c.name + "|1"];
                const Row* b = byKey[in.name + "|" + c.name + "|2"];
                if (!a || !b) continue;
                auto ratio = [](double t1, double t2) { // "-": a side not run (no exact, no OpenVDB)
                    return t2 > 0 ? fmt("%.2fx", t1 / t2) : std::string("-");
                };
                const double ceiling = a->ceiling;
                std::printf("| %s | %s | %.2fx | %.2fx | %.2fx | %s | %s | %s | %s | %s | %s |\n",
                            in.name.c_str(), c.name.c_str(), a->def.seconds / b->def.seconds,
                            a->def.warp() / b->def.warp(),
                            b->def.finish > 0 ? a->def.finish / b->def.finish : 0.0,
                            ratio(a->exact.seconds, b->exact.seconds).c_str(),
                            ratio(a->ovdb.seconds, b->ovdb.seconds).c_str(),
                            ratio(a->vwWhole.seconds, b->vwWhole.seconds).c_str(),
                            ratio(a->ovdbWhole.seconds, b->ovdbWhole.seconds).c_str(),
                            ceiling > 0 ? fmt("%.2fx", ceiling).c_str() : "-",
                            ceiling > 0
                                ? fmt("%.0f %%", 100.0 * a->def.seconds / b->def.seconds / ceiling).c_str()
                                : "-");
            }
    }

    // ---- table 5: memory
    if (cfg.memory) {
        std::printf("\n## Peak memory of one voxwarp run (default mode, %d threads, own process)\n\n",
                    maxThreads);
        std::printf("RSS in MiB. 'base' = before vw_file_open; 'open peak' = high-water mark during "
                    "vw_file_open; 'warp peak' = high-water mark during the warp as the command "
                    "runs it (vw_warp_file_releasing_input: each grid's input freed once warped, "
                    "before the finish; reset after open via /proc/self/clear_refs). in = OpenVDB tree as read "
                    "(vw_grid_info.memory_bytes), NanoVDB = the copy voxwarp samples, out = "
                    "vw_out_grid_memory_bytes after finishing.\n\n");
        std::printf("| input | case | base | open peak | after open | warp peak | in | NanoVDB | out | "
                    "(warp peak - base) / (in + out) | (whole-run peak - base) / (in + out) |\n");
        std::printf("|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
        for (const Input& in : inputs)
            for (const Case& c : cases) {
                if (!c.runsOn(in.name)) continue;
                const MemResult& m = memory[in.name + "|" + c.name];
                if (!m.ok) {
                    std::printf("| %s | %s | (failed) |||||||||\n", in.name.c_str(), c.name.c_str());
                    continue;
                }
                const double io = double(m.in + m.out) / 1024.0; // kB
                const long peak = std::max(m.warpPeak, m.openPeak);
                std::printf("| %s | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f | %.2f |\n",
                            in.name.c_str(), c.name.c_str(), m.base / 1024.0, m.openPeak / 1024.0,
                            m.afterOpen / 1024.0, m.warpPeak / 1024.0, double(m.in) / 1048576.0,
                            double(m.nano) / 1048576.0, double(m.out) / 1048576.0,
                            double(m.warpPeak - m.base) / io, double(peak - m.base) / io);
            }
    }

    if (!verifyLines.empty()) {
        std::printf("\n## Verification (outputs written and read back, %d threads)\n\n", maxThreads);
        for (const std::string& l : verifyLines) std::printf("- %s\n", l.c_str());
    }

    // ---- targets
    std::vector<Target> targets;
    for (const Input& in : inputs)
        for (int t : cfg.threads) {
            const Row* a = byKey[in.name + "|affine|" + std::to_string(t)];
            if (!a || !cfg.openvdb) continue;
            const double aff = mvps(a->def.stats.voxels_active_out, a->def.seconds);
            const double ratio = aff / mvps(a->ovdb.active, a->ovdb.seconds);
            const double ratioW = mvps(a->def.stats.voxels_active_out, a->def.warp()) /
                                  mvps(a->ovdb.active, a->ovdb.seconds);
            // per CPU-second: the same ratio from CPU time, less sensitive to a busy machine
            auto perCpu = [](const Row* r) {
                return mvps(r->def.stats.voxels_active_out, r->def.cpu) /
                       mvps(r->ovdb.active, r->ovdb.cpu);
            };
            targets.push_back({fmt("%s %dt: affine >= 3x GridTransformer", in.name.c_str(), t),
                               fmt("%.1fx (warp only %.1fx; per CPU-second %.1fx)", ratio, ratioW,
                                   perCpu(a)),
                               ratio >= 3.0});
            for (const char* scene : {"features 16", "smooth 16"}) {
            const Row* f = byKey[in.name + "|" + scene + "|" + std::to_string(t)];
            if (!f) continue;
            const double f16 = mvps(f->def.stats.voxels_active_out, f->def.seconds);
            const double fr = f16 / mvps(f->ovdb.active, f->ovdb.seconds);
            const double frW = mvps(f->def.stats.voxels_active_out, f->def.warp()) /
                               mvps(f->ovdb.active, f->ovdb.seconds);
            targets.push_back({fmt("%s %dt: %s >= 20x GridResampler", in.name.c_str(), t, scene),
                               fmt("%.1fx (warp only %.1fx; per CPU-second %.1fx)", fr, frW,
                                   perCpu(f)),
                               fr >= 20.0});
            const double selfW = mvps(f->def.stats.voxels_active_out, f->def.warp()) /
                                 mvps(a->def.stats.voxels_active_out, a->def.warp());
            targets.push_back({fmt("%s %dt: %s >= 0.5x own affine throughput", in.name.c_str(), t, scene),
                               fmt("%.2fx (warp only %.2fx)", f16 / aff, selfW), f16 / aff >= 0.5});
            }
        }
    // issue 12: its own 16 features on the bunny fog, the warp against GridResampler's
    for (const Row& r : rows) {
        if (r.kase != "issue features 16" || !cfg.openvdb || !r.ovdb.seconds) continue;
        const double w = mvps(r.def.stats.voxels_active_out, r.def.warp()) /
                         mvps(r.ovdb.active, r.ovdb.seconds);
        targets.push_back({fmt("bunny %dt: issue features 16, warp >= 25x GridResampler", r.threads),
                           fmt("%.1fx (%.3f s against %.3f s; whole call %.1fx)", w, r.def.warp(),
                               r.ovdb.seconds,
                               mvps(r.def.stats.voxels_active_out, r.def.seconds) /
                                   mvps(r.ovdb.active, r.ovdb.seconds)),
                           w >= 25.0});
    }
    // issue 12: level sets end to end, both sides finished (1 M active voxels at full size)
    for (const Row& r : rows) {
        if (r.input != "levelset" || !cfg.openvdb || r.threads != 2) continue;
        const double ovf = r.ovdb.seconds + r.ovdb.renorm;
        targets.push_back({fmt("levelset 2t: %s, whole run >= 2x OpenVDB resample + renorm", r.kase.c_str()),
                           fmt("%.2fx (%.3f s against %.3f s; finished outputs only: %.2fx)",
                               r.ovdbWhole.seconds / r.vwWhole.seconds, r.vwWhole.seconds,
                               r.ovdbWhole.seconds, ovf / r.def.seconds),
                           r.ovdbWhole.seconds / r.vwWhole.seconds >= 2.0});
        targets.push_back({fmt("levelset 2t: %s, finished >= 1.5x OpenVDB resample alone", r.kase.c_str()),
                           fmt("%.2fx", r.ovdb.seconds / r.def.seconds),
                           r.ovdb.seconds / r.def.seconds >= 1.5});
    }
    for (int t : cfg.threads) { // issue 11: the cage warp against the engine's own affine path
        const Row* a = byKey["fog|affine|" + std::to_string(t)];
        const Row* k = byKey["fog|tets 10k|" + std::to_string(t)];
        if (!a || !k) continue;
        const double aff = mvps(a->def.stats.voxels_active_out, a->def.seconds);
        const double tets = mvps(k->def.stats.voxels_active_out, k->def.seconds);
        double selfW, perCpu;
        againstOwnAffine(*k, *a, selfW, perCpu);
        targets.push_back({fmt("fog %dt: tets 10k >= 0.5x own affine throughput", t),
                           fmt("%.2fx (warp only %.2fx; per CPU-second %.2fx; %.2f exact evaluations "
                               "per active voxel)",
                               tets / aff, selfW, perCpu,
                               double(k->def.stats.mapping_evaluations) /
                                   double(std::max<uint64_t>(k->def.stats.voxels_active_out, 1))),
                           tets / aff >= 0.5});
    }
    for (int t : cfg.threads) { // issue 10: the FFD against the same input's affine and OpenVDB
        const Row* a = byKey["bunny|affine|" + std::to_string(t)];
        const Row* f = byKey["bunny|ffd 4x4x4|" + std::to_string(t)];
        if (!f) continue;
        const double ffd = mvps(f->def.stats.voxels_active_out, f->def.seconds);
        if (a) {
            const double aff = mvps(a->def.stats.voxels_active_out, a->def.seconds);
            double selfW, perCpu;
            againstOwnAffine(*f, *a, selfW, perCpu);
            targets.push_back({fmt("bunny %dt: ffd 4x4x4 >= 0.5x own affine throughput", t),
                               fmt("%.2fx (warp only %.2fx; per CPU-second %.2fx; %.2f against %.2f M "
                                   "voxels/s)",
                                   ffd / aff, selfW, perCpu, ffd, aff),
                               ffd / aff >= 0.5});
        }
        if (cfg.openvdb) {
            const double ov = mvps(f->ovdb.active, f->ovdb.seconds);
            const double perCpu = mvps(f->def.stats.voxels_active_out, f->def.cpu) /
                                  mvps(f->ovdb.active, f->ovdb.cpu);
            targets.push_back({fmt("bunny %dt: ffd 4x4x4 >= 20x GridResampler + Newton", t),
                               fmt("%.1fx (warp only %.1fx; per CPU-second %.1fx)", ffd / ov,
                                   mvps(f->def.stats.voxels_active_out, f->def.warp()) / ov, perCpu),
                               ffd / ov >= 20.0});
        }
    }
    if (cfg.cages && cageBuild.error.empty())
        targets.push_back({fmt("cage build (TetGen + harmonic solve), %d-vertex surface < 1 s",
                               cageBuild.vertices),
                           fmt("%.3f s wall, %.3f s CPU (%d points, %d tetrahedra)", cageBuild.seconds,
                               cageBuild.cpu, cageBuild.points, cageBuild.tets),
                           cageBuild.seconds < 1.0});
    if (cfg.error)
        for (const Input& in : inputs)
            for (const Case& c : cases) {
                if (!c.runsOn(in.name)) continue;
                const ErrorStats& e = errors[in.name + "|" + c.name];
                uint64_t act = 0;
                for (const Row& r : rows)
                    if (r.input == in.name && r.kase == c.name) act = r.def.stats.voxels_active_out;
                const double vpe = e.evaluations ? double(act) / double(e.evaluations) : 0;
                // the 50x target is for smooth scenes; sharp ones only have to hold the bound
                if (c.onBunny)
                    targets.push_back({fmt("%s %s: >= 30 output voxels per exact evaluation, error <= %.2g",
                                           in.name.c_str(), c.name.c_str(), cfg.tolerance),
                                       fmt("%.0f voxels/eval, max error %.4f", vpe, e.maxError),
                                       vpe >= 30 && e.maxError <= cfg.tolerance && !e.byValueDiffer});
                const bool smoothScene = c.affine || c.smooth || c.ffd;
                targets.push_back({fmt(smoothScene ? "%s %s: >= 50 output voxels per exact evaluation, error <= %.2g"
                                                   : "%s %s (sharp): error <= %.2g",
                                       in.name.c_str(), c.name.c_str(), cfg.tolerance),
                                   fmt("%.0f voxels/eval, max error %.4f", vpe, e.maxError),
                                   (!smoothScene || vpe >= 50) && e.maxError <= cfg.tolerance && !e.byValueDiffer});
            }
    if (haveScaling)
        for (const Input& in : inputs)
            for (const Case& c : cases) {
                if (!c.runsOn(in.name)) continue;
                const Row* a = byKey[in.name + "|" + c.name + "|1"];
                const Row* b = byKey[in.name + "|" + c.name + "|2"];
                if (!a || !b) continue;
                const double s = a->def.seconds / b->def.seconds;
                targets.push_back({fmt("%s %s: 2 threads >= 1.8x 1 thread", in.name.c_str(), c.name.c_str()),
                                   fmt("%.2fx (warp only %.2fx)", s, a->def.warp() / b->def.warp()),
                                   s >= 1.8});
                // issue 12: the warp call without its finish, and the whole run in one process
                if (a->vwWhole.seconds > 0 && b->vwWhole.seconds > 0) {
                    const double warp = a->def.warp() / b->def.warp(),
                                 whole = a->vwWhole.seconds / b->vwWhole.seconds;
                    targets.push_back({fmt("%s %s: 2 threads over 1 >= 1.9x for the warp, >= 1.7x "
                                           "for the whole run",
                                           in.name.c_str(), c.name.c_str()),
                                       fmt("warp %.2fx, whole run %.2fx%s", warp, whole,
                                           a->ceiling > 0
                                               ? fmt(" (the machine's ceiling: two 1-thread warps at "
                                                     "once %.2fx)",
                                                     a->ceiling).c_str()
                                               : ""),
                                       warp >= 1.9 && whole >= 1.7});
                }
            }
    if (cfg.memory)
        for (const Input& in : inputs)
            for (const Case& c : cases) {
                if (!c.runsOn(in.name)) continue;
                const MemResult& m = memory[in.name + "|" + c.name];
                if (!m.ok) continue;
                const double io = double(m.in + m.out) / 1024.0;
                const double r = double(std::max(m.warpPeak, m.openPeak) - m.base) / io;
                targets.push_back({fmt("%s %s: peak memory <= 1.5x (in + out)", in.name.c_str(), c.name.c_str()),
                                   fmt("%.2fx (%.1f MiB above base for %.1f MiB in + out)", r,
                                       (std::max(m.warpPeak, m.openPeak) - m.base) / 1024.0, io / 1024.0),
                                   r <= 1.5});
            }
    std::printf("\n## Targets\n\n| target | measured | |\n|---|---|---|\n");
    int missed = 0;
    for (const Target& t : targets) {
        std::printf("| %s | %s | %s |\n", t.what.c_str(), t.measured.c_str(), t.pass ? "PASS" : "MISS");
        missed += !t.pass;
    }
    std::printf("\n%d of %zu targets met. Load average at start %s, at end %s; other processes "
                "used at most %.2f cores during a timed run%s; %.0f s in all.\n",
                int(targets.size()) - missed, targets.size(), loadStart.c_str(), loadEnd.c_str(),
                worstOthers, worstOthers > 0.05 ? " (NOT a quiet machine: rerun)" : "", now() - tStart);

    for (Input& in : inputs) vw_file_close(in.file);
    for (Case& c : cases) vw_scene_free(&c.scene);
    if (!cfg.keep) {
        for (const Input& in : inputs)
            if (in.temporary) std::remove(in.path.c_str());
        for (const Case& c : cases) std::remove(c.scenePath.c_str());
        if (cfg.dir.empty()) rmdir(dir.c_str());
    }
    if (errorBoundBroken) {
        std::fprintf(stderr, "vw_bench: the default mode broke its error bound\n");
        return 1;
    }
    return cfg.strict && missed ? 1 : 0;
}
