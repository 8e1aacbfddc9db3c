// The warps defined forward, as CONTRACT.md defines F (input -> output), for checking
// voxwarp's inversion against its own definition:
//   make-coords OUT.vdb [--voxel V] [--half H]   three float grids x, y, z holding each
//       voxel's world coordinates over the cube [-H, H]^3 (dense, active; trilinear
//       sampling reproduces them exactly), and `inside`, 1 on the same voxels: its sampled
//       value is 1 only where no stencil weight fell outside the cube (background 0);
//   forward-check SCENE.json WARPED.vdb --voxel V [--max-error E] [--margin M] [--half H]
//       for every active voxel y of the warped x/y/z grids whose stencil lay inside the
//       cube (`inside` = 1) and whose sampled input point x lies at least M voxels inside: |F(x) − y| in voxels, where F is the
//       scene's forward map (warps[0] first); prints max and count, fails above E.
//       --tets PREFIX: the meshes of a tets warp given as a surface cage (--save-tets).
// Written from the contract alone: ffd (bernstein), twist, taper, affine, tets (ref_tets.cpp);
// bend from its definition in docs/math.md.
#include "ref_common.h"
#include "ref_mapping.h"
#include "ref_tets.h"

#include <jansson.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

namespace vwref {

using openvdb::Vec3d;

namespace {

Vec3d vec3(const json_t* j)
{
    if (!json_is_array(j) || json_array_size(j) != 3) usage("scene: expected a vec3");
    return Vec3d(json_number_value(json_array_get(j, 0)), json_number_value(json_array_get(j, 1)),
                 json_number_value(json_array_get(j, 2)));
}

double binom(int n, int k)
{
    double r = 1;
    for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
    return r;
}

double bernstein(int n, int i, double s) { return binom(n, i) * std::pow(s, i) * std::pow(1 - s, n - i); }

using Map = std::function<Vec3d(const Vec3d&)>;

Map ffdMap(const json_t* w)
{
    const json_t* lat = json_object_get(w, "lattice");
    const Vec3d C = vec3(json_object_get(lat, "origin")), U = vec3(json_object_get(lat, "u")),
                V = vec3(json_object_get(lat, "v")), W = vec3(json_object_get(lat, "w"));
    const json_t* cnt = json_object_get(lat, "count");
    const int L = int(json_integer_value(json_array_get(cnt, 0))),
              M = int(json_integer_value(json_array_get(cnt, 1))),
              N = int(json_integer_value(json_array_get(cnt, 2)));
    std::vector<Vec3d> P;
    const json_t* pts = json_object_get(w, "points");
    for (size_t i = 0; i < json_array_size(pts); ++i) P.push_back(vec3(json_array_get(pts, i)));
    if (int(P.size()) != L * M * N) usage("scene: wrong point count");
    openvdb::math::Mat3d B(U[0], V[0], W[0], U[1], V[1], W[1], U[2], V[2], W[2]);
    const openvdb::math::Mat3d Binv = B.inverse();
    return [=](const Vec3d& x) {
        const Vec3d str = Binv * (x - C);
        for (int a = 0; a < 3; ++a)
            if (str[a] < 0 || str[a] > 1) return x;
        Vec3d F(0.0);
        for (int i = 0; i < L; ++i)
            for (int j = 0; j < M; ++j)
                for (int k = 0; k < N; ++k)
                    F += bernstein(L - 1, i, str[0]) * bernstein(M - 1, j, str[1]) *
                         bernstein(N - 1, k, str[2]) * P[size_t((i * M + j) * N + k)];
        return F;
    };
}

Map axisMap(const json_t* w, bool twist)
{
    const Vec3d C = vec3(json_object_get(w, "origin"));
    Vec3d A = vec3(json_object_get(w, "axis"));
    A.normalize();
    const double R = json_number_value(json_object_get(w, "rate"));
    return [=](const Vec3d& x) {
        const Vec3d r = x - C;
        const double h = r.dot(A);
        if (!twist) return Vec3d(C + h * A + (1 + R * h) * (r - h * A));
        // Rodrigues: rotate r by R h about A, right-handed
        const double t = R * h;
        return Vec3d(C + r * std::cos(t) + A.cross(r) * std::sin(t) + A * A.dot(r) * (1 - std::cos(t)));
    };
}

// bend (docs/math.md, Barr 1984): the axis inside [h0, h1] becomes an arc of radius 1/k
// around C + N/k; written here from the geometry (the arc point, then the offsets along
// the arc's normal and tangent), not from voxwarp's closed form.
Map bendMap(const json_t* w)
{
    const Vec3d C = vec3(json_object_get(w, "origin"));
    Vec3d A = vec3(json_object_get(w, "axis"));
    A.normalize();
    Vec3d N = vec3(json_object_get(w, "toward"));
    N = N - N.dot(A) * A;
    N.normalize();
    const double k = json_number_value(json_object_get(w, "rate"));
    double h0 = -1e300, h1 = 1e300;
    if (const json_t* r = json_object_get(w, "range"))
        h0 = json_number_value(json_array_get(r, 0)), h1 = json_number_value(json_array_get(r, 1));
    return [=](const Vec3d& x) {
        const Vec3d r = x - C;
        const double h = r.dot(A), z = r.dot(N), hc = std::min(std::max(h, h0), h1);
        const Vec3d b = r - h * A - z * N;
        if (k == 0) return Vec3d(x);
        const double th = k * hc;
        const Vec3d centre = C + N / k;
        const Vec3d arc = centre + (1 / k) * (std::sin(th) * A - std::cos(th) * N); // z = 0 point
        const Vec3d inward = centre - arc, tangent = std::cos(th) * A + std::sin(th) * N;
        return Vec3d(arc + z * k * inward + (h - hc) * tangent + b);
    };
}

Map affineMap(const json_t* w)
{
    const json_t* m = json_object_get(w, "matrix");
    double a[3][4];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) a[r][c] = json_number_value(json_array_get(json_array_get(m, r), c));
    return [=](const Vec3d& x) {
        Vec3d y;
        for (int r = 0; r < 3; ++r) y[r] = a[r][0] * x[0] + a[r][1] * x[1] + a[r][2] * x[2] + a[r][3];
        return y;
    };
}

// A path of the scene file, relative to its folder.
std::string besideScene(const std::string& scene, const json_t* j)
{
    if (!json_is_string(j)) usage(scene + ": expected a file name");
    const std::string f = json_string_value(j);
    const size_t slash = scene.rfind('/');
    return f.empty() || f[0] == '/' || slash == std::string::npos ? f : scene.substr(0, slash + 1) + f;
}

// tets: its "mesh"/"deformed" files, or for a surface cage (which TetGen meshes) the meshes
// voxwarp's --save-tets wrote: PREFIX-rest.node, PREFIX-rest.ele, PREFIX-deformed.node.
Map tetsMap(const std::string& path, const json_t* w, const std::string& tetsPrefix)
{
    if (const json_t* mesh = json_object_get(w, "mesh"))
        return tetsForwardMap(besideScene(path, json_object_get(mesh, "node")),
                              besideScene(path, json_object_get(mesh, "ele")),
                              besideScene(path, json_object_get(w, "deformed")));
    if (tetsPrefix.empty()) usage(path + ": a tets cage needs --tets PREFIX (voxwarp --save-tets)");
    return tetsForwardMap(tetsPrefix + "-rest.node", tetsPrefix + "-rest.ele",
                          tetsPrefix + "-deformed.node");
}

Map loadForward(const std::string& path, const std::string& tetsPrefix = "")
{
    json_error_t e;
    json_t* root = json_load_file(path.c_str(), 0, &e);
    if (!root) usage(path + ": " + e.text);
    std::vector<Map> maps;
    const json_t* warps = json_object_get(root, "warps");
    for (size_t i = 0; i < json_array_size(warps); ++i) {
        const json_t* w = json_array_get(warps, i);
        const std::string type = json_string_value(json_object_get(w, "type"));
        if (json_object_get(w, "invert") || json_object_get(w, "space"))
            usage(path + ": forward-check reads world-space, non-inverted warps only");
        if (type == "ffd") {
            const json_t* basis = json_object_get(w, "basis");
            if (basis && std::string(json_string_value(basis)) != "bernstein")
                usage(path + ": forward-check knows the bernstein ffd only");
            maps.push_back(ffdMap(w));
        } else if (type == "twist" || type == "taper") {
            maps.push_back(axisMap(w, type == "twist"));
        } else if (type == "bend") {
            maps.push_back(bendMap(w));
        } else if (type == "affine") {
            maps.push_back(affineMap(w));
        } else if (type == "tets") {
            maps.push_back(tetsMap(path, w, tetsPrefix));
        } else {
            usage(path + ": forward-check does not know warp type " + type);
        }
    }
    json_decref(root);
    return [maps](const Vec3d& x) {
        Vec3d p = x;
        for (const Map& m : maps) p = m(p);
        return p;
    };
}

} // namespace

int cmdMakeCoords(int argc, char** argv)
{
    Args A(argc, argv, 2, {});
    A.allow({"voxel", "half"});
    if (A.pos.size() != 1) usage("usage: vw_ref make-coords OUT.vdb [--voxel V] [--half H]");
    const double v = A.getDouble("voxel", 0.1), H = A.getDouble("half", 2.4);
    const int n = int(std::lround(H / v));
    openvdb::GridPtrVec grids;
    for (int a = 0; a < 4; ++a) {
        auto g = openvdb::FloatGrid::create(0.0f);
        g->setTransform(openvdb::math::Transform::createLinearTransform(v));
        g->setName(a < 3 ? std::string(1, "xyz"[a]) : std::string("inside"));
        auto acc = g->getAccessor();
        for (int i = -n; i <= n; ++i)
            for (int j = -n; j <= n; ++j)
                for (int k = -n; k <= n; ++k) {
                    const int ijk[3] = {i, j, k};
                    acc.setValue(openvdb::Coord(i, j, k), a < 3 ? float(ijk[a] * v) : 1.0f);
                }
        grids.push_back(g);
    }
    writeVdb(A.pos[0], grids, openvdb::MetaMap());
    return 0;
}

int cmdForwardCheck(int argc, char** argv)
{
    Args A(argc, argv, 2, {});
    A.allow({"voxel", "max-error", "margin", "half", "tets"});
    if (A.pos.size() != 2)
        usage("usage: vw_ref forward-check SCENE.json WARPED.vdb --voxel V [--max-error E] "
              "[--margin M] [--half H] [--tets PREFIX]");
    const double v = A.getDouble("voxel", 0.1), maxErr = A.getDouble("max-error", 1e-3),
                 margin = A.getDouble("margin", 2.0), H = A.getDouble("half", 2.4);
    const Map F = loadForward(A.pos[0], A.get("tets", ""));
    VdbFile f = readVdb(A.pos[1]);
    openvdb::FloatGrid::Ptr g[4];
    for (auto& base : f.grids)
        for (int a = 0; a < 4; ++a)
            if (base->getName() == (a < 3 ? std::string(1, "xyz"[a]) : std::string("inside")))
                g[a] = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    for (int a = 0; a < 4; ++a)
        if (!g[a]) usage(A.pos[1] + ": needs float grids x, y, z and inside (make-coords)");
    auto ay = g[1]->getConstAccessor();
    auto az = g[2]->getConstAccessor();
    auto ain = g[3]->getConstAccessor();
    double worst = 0;
    uint64_t checked = 0;
    const double inner = H - margin * v;
    for (auto it = g[0]->cbeginValueOn(); it; ++it) {
        const openvdb::Coord c = it.getCoord();
        if (!ay.isValueOn(c) || !az.isValueOn(c)) continue;
        if (!(std::fabs(ain.getValue(c) - 1.0f) <= 1e-6f)) continue; /* stencil left the cube */
        const Vec3d x(*it, ay.getValue(c), az.getValue(c));
        if (std::fabs(x[0]) > inner || std::fabs(x[1]) > inner || std::fabs(x[2]) > inner) continue;
        const Vec3d y = g[0]->transform().indexToWorld(c);
        const double e = (F(x) - y).length() / v;
        worst = std::max(worst, e);
        ++checked;
    }
    std::printf("checked=%llu max_error_voxels=%.3g\n", (unsigned long long)checked, worst);
    if (checked == 0) throw RefError(1, "no voxel inside the coordinate cube to check");
    if (!(worst <= maxErr))
        throw RefError(1, "max |F(x) - y| " + std::to_string(worst) + " voxels exceeds " +
                              std::to_string(maxErr));
    return 0;
}

// map-check SCENE.json MAP.vdb --voxel V [--grid NAME] [--max-error E] [--forward]
//   MAP is what `voxwarp map` writes: a vec3 grid of displacements v (world) at output
//   voxels y, claiming that y comes from the input point y + v. For every active voxel
//   (tiles voxelized): the error in voxels of that claim against the scene, |x(y) − (y + v)|
//   with the contract's inverse mapping x (affine and feature warps), or with --forward
//   |F(y + v) − y| with the forward map (ffd, twist, taper, bend, affine). Prints max and
//   count, fails above E (default 1e-3).
int cmdMapCheck(int argc, char **argv) {
    Args A(argc, argv, 2, {"forward"});
    A.allow({"voxel", "max-error", "grid", "forward"});
    if (A.pos.size() != 2)
        usage("usage: vw_ref map-check SCENE.json MAP.vdb --voxel V [--grid NAME] "
              "[--max-error E] [--forward]");
    const double v = A.getDouble("voxel", 0.1), maxErr = A.getDouble("max-error", 1e-3);
    const std::string name = A.get("grid", "displacement");
    const bool forward = A.has("forward");
    Map F;
    Scene scene;
    if (forward)
        F = loadForward(A.pos[0]);
    else
        scene = loadScene(A.pos[0]);
    VdbFile f = readVdb(A.pos[1]);
    openvdb::Vec3SGrid::Ptr g;
    for (auto &base : f.grids)
        if (base->getName() == name) g = openvdb::gridPtrCast<openvdb::Vec3SGrid>(base);
    if (!g) usage(A.pos[1] + ": no vec3 grid named " + name);
    g->tree().voxelizeActiveTiles();
    double worst = 0;
    uint64_t checked = 0;
    for (auto it = g->cbeginValueOn(); it; ++it) {
        const Vec3d y = g->transform().indexToWorld(it.getCoord());
        const openvdb::Vec3s s = *it;
        const Vec3d d(static_cast<double>(s[0]), static_cast<double>(s[1]),
                      static_cast<double>(s[2]));
        const double e =
            forward ? (F(y + d) - y).length() / v : (scene.inverseMap(y, v) - (y + d)).length() / v;
        worst = std::max(worst, e);
        ++checked;
    }
    std::printf("checked=%llu max_error_voxels=%.3g\n", (unsigned long long)checked, worst);
    if (checked == 0) throw RefError(1, A.pos[1] + ": the map has no active voxel");
    if (!(worst <= maxErr))
        throw RefError(1, "max map error " + std::to_string(worst) + " voxels exceeds " +
                              std::to_string(maxErr));
    return 0;
}

} // namespace vwref
