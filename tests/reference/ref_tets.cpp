// The "tets" warp's forward map F as CONTRACT.md defines it ("Warps defined forward"): for x
// in rest tetrahedron τ with barycentric coordinates λ, F(x) = Σ λ_v P'_v (the same weights
// on the deformed corners); outside every rest tetrahedron F(x) = x. Read from TetGen's own
// .node/.ele files (numbered from 0 or 1 as the node file's first index says; attributes and
// boundary markers ignored). Written from the contract and TetGen's file format alone:
// the rest tetrahedron is found by a uniform grid of buckets over the tetrahedra's boxes, and
// λ by Cramer's rule, independently of voxwarp's BVH and its barycentric maps.
#include "ref_tets.h"

#include "ref_common.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace vwref {

namespace {

// The next line of a TetGen file with its comment removed, or false at the end.
bool dataLine(std::ifstream& in, std::istringstream& line)
{
    std::string s;
    while (std::getline(in, s))
    {
        const size_t hash = s.find('#');
        if (hash != std::string::npos) s.resize(hash);
        if (s.find_first_not_of(" \t\r") == std::string::npos) continue;
        line.clear();
        line.str(s);
        return true;
    }
    return false;
}

struct Nodes
{
    std::vector<Vec3d> p;
    int first = 0;
};

Nodes readNode(const std::string& path)
{
    std::ifstream in(path);
    if (!in) usage(path + ": cannot open");
    std::istringstream line;
    long n = 0, dim = 0;
    if (!dataLine(in, line) || !(line >> n >> dim) || n < 4 || dim != 3)
        usage(path + ": bad .node header");
    Nodes r;
    for (long i = 0; i < n; ++i)
    {
        long index;
        Vec3d q;
        if (!dataLine(in, line) || !(line >> index >> q[0] >> q[1] >> q[2]))
            usage(path + ": bad point line " + std::to_string(i));
        if (i == 0) r.first = int(index);
        if (index != r.first + i) usage(path + ": points out of order at " + std::to_string(i));
        r.p.push_back(q);
    }
    if (r.first != 0 && r.first != 1) usage(path + ": the first index must be 0 or 1");
    return r;
}

std::vector<std::array<int, 4>> readEle(const std::string& path, const Nodes& nodes)
{
    std::ifstream in(path);
    if (!in) usage(path + ": cannot open");
    std::istringstream line;
    long n = 0, per = 0;
    if (!dataLine(in, line) || !(line >> n >> per) || n < 1 || (per != 4 && per != 10))
        usage(path + ": bad .ele header");
    std::vector<std::array<int, 4>> tets;
    for (long i = 0; i < n; ++i)
    {
        long index;
        std::array<int, 4> t;
        if (!dataLine(in, line) || !(line >> index >> t[0] >> t[1] >> t[2] >> t[3]))
            usage(path + ": bad tetrahedron line " + std::to_string(i));
        for (int& v : t)
        {
            v -= nodes.first;
            if (v < 0 || v >= int(nodes.p.size())) usage(path + ": corner out of range");
        }
        tets.push_back(t);
    }
    return tets;
}

double det3(const Vec3d& a, const Vec3d& b, const Vec3d& c)
{
    return a.dot(b.cross(c));
}

struct TetsMap
{
    std::vector<Vec3d> rest, deformed;
    std::vector<std::array<int, 4>> tets;
    // buckets: a uniform grid over the rest mesh's bbox, each cell listing the tetrahedra
    // whose boxes meet it
    Vec3d lo, cell;
    int n[3] = {1, 1, 1};
    std::vector<std::vector<int>> bucket;

    int cellOf(const Vec3d& x, int a) const
    {
        const int c = int(std::floor((x[a] - lo[a]) / cell[a]));
        return std::min(std::max(c, 0), n[a] - 1);
    }

    void index()
    {
        Vec3d hi = rest[0];
        lo = rest[0];
        for (const Vec3d& p : rest)
            for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
        const double per = std::cbrt(double(tets.size()) / 4.0) + 1.0; // ~4 per cell
        for (int a = 0; a < 3; ++a)
        {
            n[a] = std::max(1, int(per));
            cell[a] = std::max(hi[a] - lo[a], 1e-300) / n[a];
        }
        bucket.assign(size_t(n[0]) * n[1] * n[2], {});
        for (size_t t = 0; t < tets.size(); ++t)
        {
            int c0[3], c1[3];
            for (int a = 0; a < 3; ++a)
            {
                double mn = 1e300, mx = -1e300;
                for (int v : tets[t]) mn = std::min(mn, rest[size_t(v)][a]), mx = std::max(mx, rest[size_t(v)][a]);
                c0[a] = cellOf(Vec3d(mn), a);
                c1[a] = cellOf(Vec3d(mx), a);
            }
            for (int i = c0[0]; i <= c1[0]; ++i)
                for (int j = c0[1]; j <= c1[1]; ++j)
                    for (int k = c0[2]; k <= c1[2]; ++k)
                        bucket[(size_t(i) * n[1] + j) * n[2] + k].push_back(int(t));
        }
    }

    // λ of x in rest tetrahedron t (Cramer's rule on x − r0 = Σ_{k≥1} λ_k (r_k − r0))
    bool weights(size_t t, const Vec3d& x, double l[4]) const
    {
        const Vec3d& r0 = rest[size_t(tets[t][0])];
        const Vec3d e1 = rest[size_t(tets[t][1])] - r0, e2 = rest[size_t(tets[t][2])] - r0,
                    e3 = rest[size_t(tets[t][3])] - r0, d = x - r0;
        const double D = det3(e1, e2, e3);
        if (!(std::fabs(D) > 0)) return false;
        l[1] = det3(d, e2, e3) / D;
        l[2] = det3(e1, d, e3) / D;
        l[3] = det3(e1, e2, d) / D;
        l[0] = 1.0 - l[1] - l[2] - l[3];
        const double eps = 1e-10;
        return l[0] >= -eps && l[1] >= -eps && l[2] >= -eps && l[3] >= -eps;
    }

    Vec3d operator()(const Vec3d& x) const
    {
        for (int a = 0; a < 3; ++a)
            if (x[a] < lo[a] || x[a] > lo[a] + cell[a] * n[a]) return x;
        const std::vector<int>& b =
            bucket[(size_t(cellOf(x, 0)) * n[1] + cellOf(x, 1)) * n[2] + cellOf(x, 2)];
        for (int t : b)
        {
            double l[4];
            if (!weights(size_t(t), x, l)) continue;
            Vec3d y(0.0);
            for (int k = 0; k < 4; ++k) y += l[k] * deformed[size_t(tets[size_t(t)][k])];
            return y;
        }
        return x;
    }
};

} // namespace

std::function<Vec3d(const Vec3d&)> tetsForwardMap(const std::string& restNode,
                                                  const std::string& restEle,
                                                  const std::string& deformedNode)
{
    const Nodes rest = readNode(restNode), def = readNode(deformedNode);
    if (def.p.size() != rest.p.size())
        usage(deformedNode + ": " + std::to_string(def.p.size()) + " points, the rest mesh has " +
              std::to_string(rest.p.size()));
    auto m = std::make_shared<TetsMap>();
    m->rest = rest.p;
    m->deformed = def.p;
    m->tets = readEle(restEle, rest);
    m->index();
    return [m](const Vec3d& x) { return (*m)(x); };
}

} // namespace vwref
