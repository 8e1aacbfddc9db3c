// vw_ref voxelize | transform | resample: warping grids with OpenVDB's own samplers.
#include "ref_mapping.h"

#include <openvdb/tools/GridTransformer.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetRebuild.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace vwref {

namespace {

using openvdb::Coord;
using openvdb::CoordBBox;

// Grids to warp: every float/vec3 grid, or only the --grid names (others copied unchanged).
struct Selection {
    std::set<std::string> names;
    bool pick(const openvdb::GridBase& g) const
    {
        return isWarpable(g) && (names.empty() || names.count(g.getName()));
    }
    void check(const VdbFile& f, const std::string& path) const
    {
        for (const auto& n : names) {
            bool found = false;
            for (auto& g : f.grids)
                if (g->getName() == n) {
                    found = true;
                    if (!isWarpable(*g)) fail(path + ": grid '" + n + "' is not a float or vec3 grid");
                }
            if (!found) fail(path + ": no grid named '" + n + "'");
        }
    }
};

// Index-space mapping of one grid for the resampler (GridResampler's functor interface).
// invTransform(outIndex) = W2I( x( I2W(outIndex) ) ), x = the scene's inverse mapping.
// transform(inIndex) = the forward map, found by Newton iteration on invTransform.
struct IndexMap {
    const Scene* scene;
    openvdb::math::Transform::ConstPtr xf;
    double voxelSize; // default weight a = output voxel size
    bool snap;        // snap results within 1e-9 voxels of an integer to it (exact-math intent)

    bool isAffine() const { return false; }

    Vec3d invTransform(const Vec3d& outIdx) const
    {
        Vec3d xi = xf->worldToIndex(scene->inverseMap(xf->indexToWorld(outIdx), voxelSize));
        if (snap)
            for (int i = 0; i < 3; ++i) {
                const double r = std::round(xi[i]);
                if (std::fabs(xi[i] - r) < 1e-9) xi[i] = r;
            }
        return xi;
    }

    // Jacobian of invTransform by central differences (index units).
    M3 jacobian(const Vec3d& y) const
    {
        const double h = 1e-4;
        Vec3d c[3];
        for (int j = 0; j < 3; ++j) {
            Vec3d e(0, 0, 0);
            e[j] = h;
            c[j] = (rawInv(y + e) - rawInv(y - e)) / (2 * h);
        }
        return M3::fromCols(c[0], c[1], c[2]);
    }
    Vec3d rawInv(const Vec3d& outIdx) const
    {
        return xf->worldToIndex(scene->inverseMap(xf->indexToWorld(outIdx), voxelSize));
    }

    // Solve rawInv(y) = x for y by damped Newton from y0. Returns false if not converged.
    // On return jinvNorm = Frobenius norm of the forward map's Jacobian at y.
    bool solve(const Vec3d& x, Vec3d& y, double& jinvNorm, int maxIter = 60) const
    {
        Vec3d r = rawInv(y) - x;
        for (int it = 0; it < maxIter; ++it) {
            M3 Ji;
            try { Ji = jacobian(y).inverse(); } catch (const RefError&) { return false; }
            jinvNorm = 0;
            for (auto& row : Ji.m) for (double v : row) jinvNorm += v * v;
            jinvNorm = std::sqrt(jinvNorm);
            if (r.length() < 1e-9) return true;
            const Vec3d dy = Ji * r;
            double lam = 1;
            for (;;) {
                const Vec3d yn = y - lam * dy, rn = rawInv(yn) - x;
                if (rn.length() < r.length()) { y = yn; r = rn; break; }
                lam *= 0.5;
                if (lam < 1e-8) return false;
            }
        }
        return r.length() < 1e-6;
    }

    Vec3d transform(const Vec3d& inIdx) const
    {
        Vec3d y = inIdx;
        double n;
        solve(inIdx, y, n);
        return y;
    }
};

// Output index bbox for the "box" method: the input's active bbox grown by 2 voxels (covers
// every sampler's stencil) has its boundary lattice forward-mapped (Newton, warm-started
// along rows); the image's bbox, padded by the forward map's local stretch + pad, bounds the
// output region for a one-to-one mapping (the image of a box is bounded by the image of its
// boundary).
CoordBBox outputBox(const CoordBBox& activeBox, const IndexMap& map, int pad, const std::string& grid)
{
    const Coord lo = activeBox.min() - Coord(2), hi = activeBox.max() + Coord(2);
    // Boundary lattice spacing: 1 voxel for small grids, coarser for large ones (the padding
    // below grows with it).
    const int extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    const int step = std::max(1, (extent + 47) / 48);
    auto axisPoints = [&](int a) {
        std::vector<int> v;
        for (int i = lo[a]; i < hi[a]; i += step) v.push_back(i);
        v.push_back(hi[a]);
        return v;
    };
    const std::vector<int> P[3] = {axisPoints(0), axisPoints(1), axisPoints(2)};
    struct Row { Coord start; int a, b, c; size_t j; int side; };
    std::vector<Row> rows;
    for (int a = 0; a < 3; ++a) {                   // face normal axis
        const int b = (a + 1) % 3, c = (a + 2) % 3; // rows run along c
        for (int side = 0; side < 2; ++side)
            for (size_t j = 0; j < P[b].size(); ++j) rows.push_back({Coord(), a, b, c, j, side});
    }
    struct Res { Vec3d mn{1e300}, mx{-1e300}; double stretch = 0; bool ok = true; Coord bad; };
    std::vector<Res> res(rows.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rows.size()), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
            const Row& row = rows[i];
            Res& R = res[i];
            Coord p;
            p[row.a] = row.side ? hi[row.a] : lo[row.a];
            p[row.b] = P[row.b][row.j];
            p[row.c] = P[row.c][0];
            Vec3d y = p.asVec3d();
            for (int k : P[row.c]) {
                p[row.c] = k;
                const Vec3d x = p.asVec3d();
                double n = 0;
                const Vec3d warm = y;
                if (!map.solve(x, y, n)) {      // warm start (previous point) failed: cold start
                    y = x;
                    if (!map.solve(x, y, n, 200)) { R.ok = false; R.bad = p; y = warm; continue; }
                }
                R.mn = openvdb::math::minComponent(R.mn, y);
                R.mx = openvdb::math::maxComponent(R.mx, y);
                R.stretch = std::max(R.stretch, n);
            }
        }
    });
    Vec3d mn(1e300), mx(-1e300);
    double stretch = 0;
    for (const Res& R : res) {
        if (!R.ok)
            fail("grid '" + grid + "': forward map (Newton) did not converge at input index " +
                 std::to_string(R.bad.x()) + "," + std::to_string(R.bad.y()) + "," +
                 std::to_string(R.bad.z()) + "; pass --bbox");
        mn = openvdb::math::minComponent(mn, R.mn);
        mx = openvdb::math::maxComponent(mx, R.mx);
        stretch = std::max(stretch, R.stretch);
    }
    // Any point of a boundary cell (side = step) lies within stretch * step * sqrt(2) of a
    // sample's image (first order).
    const int p = pad + int(std::ceil(stretch * step * std::sqrt(2.0)));
    return CoordBBox(Coord::floor(mn) - Coord(p), Coord::floor(mx) + Coord(p + 1));
}

// The contract's activity: some voxel of the sampler's stencil that carries a non-zero
// interpolation weight is active (tiles included). Per axis, with f = x - floor(x): the box
// stencil floor(x) + {0, 1} weighs (1 - f, f); the quadratic one floor(x) + {-1, 0, 1}
// weighs (f(f-1)/2, 1 - f^2, f(f+1)/2); so at f = 0 only floor(x) weighs.
template<typename Sampler, typename AccT>
bool weighedActive(const AccT& acc, const Vec3d& x)
{
    if constexpr (std::is_same<Sampler, openvdb::tools::PointSampler>::value) {
        return acc.isValueOn(Coord::round(x));
    } else {
        const bool quad = std::is_same<Sampler, openvdb::tools::QuadraticSampler>::value;
        const Coord i0 = Coord::floor(x);
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            const bool frac = x[a] - double(i0[a]) > 0.0;
            lo[a] = quad && frac ? -1 : 0;
            hi[a] = frac ? 1 : 0;
        }
        for (int i = lo[0]; i <= hi[0]; ++i)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int k = lo[2]; k <= hi[2]; ++k)
                    if (acc.isValueOn(i0.offsetBy(i, j, k))) return true;
        return false;
    }
}

// Issue 13: a quadratic sample of a fog (a float grid that is not a level set) is clamped to
// the range of the stencil voxels that carry a weight, so it never overshoots (negative
// densities). OpenVDB's QuadraticSampler does not clamp.
template<typename Sampler, typename AccT, typename ValueT>
void clampFog(const AccT& acc, const Vec3d& x, ValueT& v)
{
    if constexpr (std::is_same<Sampler, openvdb::tools::QuadraticSampler>::value &&
                  std::is_floating_point<ValueT>::value) {
        const Coord i0 = Coord::floor(x);
        double lo = 1e300, hi = -1e300;
        int a0[3];
        for (int a = 0; a < 3; ++a) a0[a] = x[a] - double(i0[a]) > 0.0 ? -1 : 0;
        for (int i = a0[0]; i <= -a0[0]; ++i)
            for (int j = a0[1]; j <= -a0[1]; ++j)
                for (int k = a0[2]; k <= -a0[2]; ++k) {
                    const double w = double(acc.getValue(i0.offsetBy(i, j, k)));
                    lo = std::min(lo, w), hi = std::max(hi, w);
                }
        v = ValueT(std::min(std::max(double(v), lo), hi));
    } else {
        (void)acc, (void)x, (void)v;
    }
}

// Evaluates every voxel of `box`: invTransform, then Sampler::sample for the value; active
// as weighedActive says.
template<typename Sampler, typename GridT>
void evaluateBox(const GridT& in, GridT& out, const IndexMap& map, const CoordBBox& box, bool clamp)
{
    using TreeT = typename GridT::TreeType;
    using LeafT = typename TreeT::LeafNodeType;
    using ValueT = typename GridT::ValueType;
    const ValueT bg = in.background();
    std::vector<Coord> origins;
    const Coord o0 = box.min() & ~(LeafT::DIM - 1), o1 = box.max() & ~(LeafT::DIM - 1);
    for (int x = o0.x(); x <= o1.x(); x += LeafT::DIM)
        for (int y = o0.y(); y <= o1.y(); y += LeafT::DIM)
            for (int z = o0.z(); z <= o1.z(); z += LeafT::DIM) origins.emplace_back(x, y, z);
    std::vector<LeafT*> leaves(origins.size(), nullptr);
    const bool fog = clamp && in.getGridClass() != openvdb::GRID_LEVEL_SET;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, origins.size()), [&](const tbb::blocked_range<size_t>& r) {
        typename GridT::ConstAccessor acc = in.getConstAccessor();
        for (size_t i = r.begin(); i != r.end(); ++i) {
            auto* leaf = new LeafT(origins[i], bg, false);
            bool keep = false;
            for (openvdb::Index n = 0; n < LeafT::SIZE; ++n) {
                const Coord ijk = leaf->offsetToGlobalCoord(n);
                if (!box.isInside(ijk)) continue;
                ValueT v;
                const Vec3d x = map.invTransform(ijk.asVec3d());
                Sampler::sample(acc, x, v);
                if (fog) clampFog<Sampler>(acc, x, v);
                if (weighedActive<Sampler>(acc, x)) {
                    leaf->setValueOn(n, v);
                    keep = true;
                } else if (!openvdb::math::isExactlyEqual(v, bg)) {
                    leaf->setValueOff(n, v);
                    keep = true;
                }
            }
            if (keep) leaves[i] = leaf; else delete leaf;
        }
    });
    for (LeafT* l : leaves) if (l) out.tree().addLeaf(l);
}

// Cross-check method: OpenVDB's GridResampler with the same functor, on a copy of the input
// whose topology is padded with inactive leaves (so each input leaf's corner-based output
// bound is covered by its neighbours').
template<typename Sampler, typename GridT>
void viaResampler(const GridT& in, GridT& out, const IndexMap& map, int pad)
{
    auto padded = in.deepCopy();
    openvdb::MaskTree mask(in.tree(), false, openvdb::TopologyCopy());
    openvdb::tools::dilateActiveValues(mask, std::max(1, pad), openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::PRESERVE_TILES);
    for (auto it = mask.cbeginLeaf(); it; ++it) padded->tree().touchLeaf(it->origin());
    openvdb::tools::GridResampler R;
    R.setThreaded(false); // see cmdTransform: threaded tile processing is wrong in OpenVDB 10
    R.transformGrid<Sampler>(map, *padded, out);
}

struct ResampleOpts {
    std::string sampler = "linear", method = "box";
    bool literal = false, rebuild = false, snap = true, clamp = true;
    int pad = 2;
    bool haveBox = false;
    CoordBBox box;
};

template<typename Sampler, typename GridT>
typename GridT::Ptr resampleGrid(const GridT& in, const Scene& scene, const ResampleOpts& o)
{
    auto out = in.copyWithNewTree(); // name, class, transform, metadata, background
    const CoordBBox active = in.evalActiveVoxelBoundingBox();
    if (active.empty()) return out;
    IndexMap map{&scene, in.transformPtr(), in.voxelSize()[0], o.snap};
    if (o.method == "resampler") {
        viaResampler<Sampler>(in, *out, map, o.pad);
    } else {
        evaluateBox<Sampler>(in, *out, map, o.haveBox ? o.box : outputBox(active, map, o.pad, in.getName()),
                             o.clamp);
        if (in.getGridClass() == openvdb::GRID_LEVEL_SET) { // as GridResampler does
            openvdb::tools::pruneLevelSet(out->tree());
            openvdb::tools::signedFloodFill(out->tree());
        }
    }
    if constexpr (std::is_floating_point<typename GridT::ValueType>::value) {
        if (o.rebuild && in.getGridClass() == openvdb::GRID_LEVEL_SET) {
            const float hw = float(in.background() / in.voxelSize()[0]);
            auto rb = openvdb::tools::levelSetRebuild(*out, 0.0f, hw, hw);
            auto keep = in.copyWithNewTree();
            keep->setTree(rb->treePtr());
            return keep;
        }
    }
    return out;
}

} // namespace

int cmdVoxelize(int argc, char** argv)
{
    Args A(argc, argv, 2, {});
    A.allow({});
    if (A.pos.size() != 2) usage("usage: vw_ref voxelize IN.vdb OUT.vdb");
    VdbFile f = readVdb(A.pos[0]);
    for (auto& g : f.grids) dispatch(*g, [](auto& grid) { grid.tree().voxelizeActiveTiles(); });
    writeVdb(A.pos[1], f.grids, *f.meta);
    return 0;
}

// Composite world-space forward matrix M (column vectors: x' = A x + t) turned into the
// index-space forward matrix for GridTransformer. OpenVDB's Mat4 multiplies row vectors
// (p' = p * Mat), so M_row = Mᵀ and the index-space forward is I2W_row * M_row * W2I_row
// (index -> world, then M, then world -> index).
int cmdTransform(int argc, char** argv)
{
    Args A(argc, argv, 2, {});
    A.allow({"grid", "sampler"});
    if (A.pos.size() != 3)
        usage("usage: vw_ref transform SCENE.json IN.vdb OUT.vdb [--sampler point|linear|quadratic] [--grid NAME]...");
    const Scene scene = loadScene(A.pos[0]);
    if (!scene.allAffine()) usage(A.pos[0] + ": transform takes affine warps only (use resample)");
    const Affine M = scene.compositeForward();
    openvdb::Mat4d Mrow = openvdb::Mat4d::identity();
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) Mrow(j, i) = M.A.m[i][j];
        Mrow(3, i) = M.t[i];
    }
    const std::string sampler = A.get("sampler", "linear");
    if (sampler != "point" && sampler != "linear" && sampler != "quadratic")
        usage("--sampler expects point, linear or quadratic");
    Selection sel;
    for (auto& n : A.all("grid")) sel.names.insert(n);
    VdbFile f = readVdb(A.pos[1]);
    sel.check(f, A.pos[1]);
    openvdb::GridPtrVec outGrids;
    for (auto& g : f.grids) {
        if (!sel.pick(*g)) { outGrids.push_back(g); continue; }
        if (!g->transform().isLinear()) fail(A.pos[1] + ": grid '" + g->getName() + "': non-linear transform");
        const openvdb::Mat4d I2W = g->transform().baseMap()->getAffineMap()->getMat4();
        const openvdb::Mat4d F = I2W * Mrow * I2W.inverse();
        openvdb::tools::GridTransformer T(F);
        // Single-threaded on purpose: in OpenVDB 10.0.1 the threaded tile pass (parallel_reduce
        // over split tile-iterator ranges) samples active-tile values outside their tiles
        // (seen: a whole-voxel translation of a fog sphere gets 1.0 where the truth is 0.85).
        T.setThreaded(false);
        dispatch(*g, [&](auto& in) {
            auto out = in.copyWithNewTree();
            if (sampler == "point") T.transformGrid<openvdb::tools::PointSampler>(in, *out);
            else if (sampler == "quadratic") T.transformGrid<openvdb::tools::QuadraticSampler>(in, *out);
            else T.transformGrid<openvdb::tools::BoxSampler>(in, *out);
            outGrids.push_back(out);
        });
    }
    writeVdb(A.pos[2], outGrids, *f.meta);
    return 0;
}

int cmdResample(int argc, char** argv)
{
    Args A(argc, argv, 2, {"literal", "levelset-rebuild", "no-snap", "no-clamp"});
    A.allow({"sampler", "grid", "method", "pad", "bbox", "literal", "levelset-rebuild", "no-snap", "no-clamp"});
    if (A.pos.size() != 3)
        usage("usage: vw_ref resample SCENE.json IN.vdb OUT.vdb [--sampler point|linear|quadratic] "
              "[--grid NAME]... [--literal] [--method box|resampler] [--pad N] "
              "[--bbox i0,j0,k0,i1,j1,k1] [--levelset-rebuild] [--no-snap] [--no-clamp]");
    ResampleOpts o;
    o.sampler = A.get("sampler", "linear");
    if (o.sampler != "point" && o.sampler != "linear" && o.sampler != "quadratic")
        usage("--sampler expects point, linear or quadratic");
    o.method = A.get("method", "box");
    if (o.method != "box" && o.method != "resampler") usage("--method expects box or resampler");
    o.literal = A.has("literal");
    o.rebuild = A.has("levelset-rebuild");
    o.snap = !A.has("no-snap");
    o.clamp = !A.has("no-clamp");
    o.pad = int(A.getInt("pad", 2));
    if (o.pad < 0) usage("--pad must be >= 0");
    if (A.has("bbox")) {
        auto b = parseList(A.get("bbox", ""), 6, "--bbox");
        o.haveBox = true;
        o.box = CoordBBox(Coord(int(b[0]), int(b[1]), int(b[2])), Coord(int(b[3]), int(b[4]), int(b[5])));
    }
    const Scene scene = loadScene(A.pos[0]);
    Selection sel;
    for (auto& n : A.all("grid")) sel.names.insert(n);
    VdbFile f = readVdb(A.pos[1]);
    sel.check(f, A.pos[1]);
    // Contract: a warp that moves nothing returns its input unchanged (unless --literal).
    const bool passThrough = !o.literal && scene.movesNothing();
    openvdb::GridPtrVec outGrids;
    for (auto& g : f.grids) {
        if (!sel.pick(*g) || passThrough) { outGrids.push_back(g); continue; }
        if (!g->transform().isLinear()) fail(A.pos[1] + ": grid '" + g->getName() + "': non-linear transform");
        dispatch(*g, [&](auto& in) {
            using G = std::decay_t<decltype(in)>;
            typename G::Ptr out;
            if (o.sampler == "point") out = resampleGrid<openvdb::tools::PointSampler>(in, scene, o);
            else if (o.sampler == "quadratic") out = resampleGrid<openvdb::tools::QuadraticSampler>(in, scene, o);
            else out = resampleGrid<openvdb::tools::BoxSampler>(in, scene, o);
            outGrids.push_back(out);
        });
    }
    writeVdb(A.pos[2], outGrids, *f.meta);
    return 0;
}

} // namespace vwref
