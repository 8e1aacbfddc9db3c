// vw_ref make-mantaflow OUT.vdb [--res N] [--compression blosc|zip|none] [--full-float]
//                      [--expect rotz90]
// A cache shaped like the one Blender 3.4's Mantaflow gas solver writes (cache type
// Modular, resumable, OpenVDB, 16 bit), checked against a real bake (docs/blender.md):
// a domain of N^3 voxels of size 4/N at index 0..N-1 with no translation (Blender places
// the cache under its domain object), fog grids with background 0, `shadow` as active
// tiles of -1 over the whole domain, `velocity` and `velocity_previous` of class staggered
// with no vector_type metadata, level sets `phi_*` with background 0 over the whole domain
// (far value 10000; `phi_obstacle` also holds +inf voxels), an int32 `flags` grid, every
// float saved as half, blosc compression.
// The velocity is an analytic, non-linear field sampled on the faces (component c of voxel
// i at i - 1/2 e_c) over the box [2, N-3]^3. `--expect rotz90` writes instead the exact
// result of a 90 degree rotation about the world z axis (x, y) -> (-y, x) of that velocity,
// turned with the flow, on the rotated box shrunk by one voxel.
#include "ref_common.h"

#include <cmath>
#include <limits>

namespace vwref {

namespace {

openvdb::Vec3s flow(const Vec3d& p)
{
    return openvdb::Vec3s(float(std::sin(3.0 * p.y()) + 0.3 * p.z()), float(std::cos(2.0 * p.x())),
                          float(0.5 + std::sin(p.x() + 2.0 * p.y())));
}

// The plume: a smooth blob around (2, 2, 1.2) world, elongated in z.
double plume(const Vec3d& p)
{
    const Vec3d q = (p - Vec3d(2.0, 2.0, 1.2)) * Vec3d(1.6, 1.6, 1.0);
    return std::max(0.0, 1.0 - q.length());
}

template<typename GridT> typename GridT::Ptr blenderGrid(const std::string& name, openvdb::GridClass cls,
                                                         const openvdb::math::Transform::Ptr& xf,
                                                         typename GridT::ValueType background)
{
    auto g = GridT::create(background);
    g->setName(name);
    g->setGridClass(cls);
    g->setTransform(xf->copy());
    g->setSaveFloatAsHalf(true);
    return g;
}

openvdb::FloatGrid::Ptr fog(const std::string& name, const openvdb::math::Transform::Ptr& xf, int n,
                            double scale)
{
    auto g = blenderGrid<openvdb::FloatGrid>(name, openvdb::GRID_FOG_VOLUME, xf, 0.0f);
    auto acc = g->getAccessor();
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const double d = plume(xf->indexToWorld(openvdb::Coord(i, j, k)));
                if (d > 1e-6) acc.setValue(openvdb::Coord(i, j, k), float(scale * d));
            }
    return g;
}

// Mantaflow's level sets: distance in voxels to a sphere, 10000 far away, background 0.
openvdb::FloatGrid::Ptr phi(const std::string& name, const openvdb::math::Transform::Ptr& xf, int n,
                            const Vec3d& centre, double radius, bool infinities)
{
    auto g = blenderGrid<openvdb::FloatGrid>(name, openvdb::GRID_LEVEL_SET, xf, 0.0f);
    auto acc = g->getAccessor();
    const double dx = xf->voxelSize()[0];
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const openvdb::Coord c(i, j, k);
                const double d = ((xf->indexToWorld(c) - centre).length() - radius) / dx;
                float v = d > 6.0 ? 10000.0f : float(d);
                if (infinities && d > 6.0 && k < n / 4) v = std::numeric_limits<float>::infinity();
                acc.setValue(c, v);
            }
    return g;
}

openvdb::Vec3SGrid::Ptr staggered(const std::string& name, const openvdb::math::Transform::Ptr& xf,
                                  int n, bool rotated, double scale)
{
    auto g = blenderGrid<openvdb::Vec3SGrid>(name, openvdb::GRID_STAGGERED, xf, openvdb::Vec3s(0.0f));
    auto acc = g->getAccessor();
    const int lo = 2, hi = n - 3;
    // (i, j) -> (-j, i) maps the box [lo, hi]^2 onto [-hi, -lo] x [lo, hi]; one voxel in
    for (int i = rotated ? -hi + 1 : lo; i <= (rotated ? -lo - 1 : hi); ++i)
        for (int j = rotated ? lo + 1 : lo; j <= (rotated ? hi - 1 : hi); ++j)
            for (int k = rotated ? lo + 1 : lo; k <= (rotated ? hi - 1 : hi); ++k) {
                openvdb::Vec3s v;
                for (int c = 0; c < 3; ++c) {
                    Vec3d face(i, j, k);
                    face[c] -= 0.5;
                    const Vec3d p = xf->indexToWorld(face);
                    if (!rotated) {
                        v[c] = float(scale * flow(p)[c]);
                    } else {
                        // v'(p) = R v(R^-1 p), R (x, y) = (-y, x)
                        const openvdb::Vec3s f = flow(Vec3d(p.y(), -p.x(), p.z()));
                        const openvdb::Vec3s r(-f.y(), f.x(), f.z());
                        v[c] = float(scale * r[c]);
                    }
                }
                acc.setValue(openvdb::Coord(i, j, k), v);
            }
    return g;
}

} // namespace

int cmdMakeMantaflow(int argc, char** argv)
{
    Args A(argc, argv, 2, {"full-float"});
    A.allow({"res", "compression", "expect", "full-float"});
    if (A.pos.size() != 1)
        usage("usage: vw_ref make-mantaflow OUT.vdb [--res N] [--compression blosc|zip|none] "
              "[--full-float] [--expect rotz90]");
    const int n = int(A.getDouble("res", 32));
    if (n < 12 || n > 256) usage("--res must be in 12..256");
    const std::string comp = A.get("compression", "blosc"), expect = A.get("expect", "");
    if (comp != "blosc" && comp != "zip" && comp != "none") usage("--compression: blosc, zip or none");
    if (!expect.empty() && expect != "rotz90") usage("--expect: rotz90");
    auto xf = openvdb::math::Transform::createLinearTransform(4.0 / n);

    openvdb::GridPtrVec grids;
    if (expect == "rotz90") {
        grids.push_back(staggered("velocity", xf, n, true, 1.0));
    } else {
        grids.push_back(fog("density", xf, n, 1.0));
        grids.push_back(fog("flame", xf, n, 0.9));
        grids.push_back(fog("fuel", xf, n, 0.8));
        grids.push_back(fog("react", xf, n, 0.7));
        grids.push_back(fog("temperature", xf, n, 2.9));
        auto shadow = blenderGrid<openvdb::FloatGrid>("shadow", openvdb::GRID_FOG_VOLUME, xf, 0.0f);
        shadow->tree().fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(n - 1)), -1.0f, true);
        grids.push_back(shadow);
        auto flags = blenderGrid<openvdb::Int32Grid>("flags", openvdb::GRID_UNKNOWN, xf, 0);
        auto fa = flags->getAccessor();
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < n; ++k) {
                    const bool wall = i == 0 || j == 0 || k == 0 || i == n - 1 || j == n - 1 || k == n - 1;
                    fa.setValue(openvdb::Coord(i, j, k), wall ? 2 : 1);
                }
        grids.push_back(flags);
        grids.push_back(phi("phi_inflow", xf, n, Vec3d(2.0, 2.0, 0.6), 0.4, false));
        grids.push_back(phi("phi_obstacle", xf, n, Vec3d(2.5, 2.0, 2.2), 0.3, true));
        grids.push_back(phi("phi_out", xf, n, Vec3d(2.0, 2.0, -100.0), 1.0, false));
        grids.push_back(staggered("velocity", xf, n, false, 1.0));
        grids.push_back(staggered("velocity_previous", xf, n, false, 0.9));
    }
    const bool full = A.has("full-float");
    for (auto& g : grids) {
        g->setSaveFloatAsHalf(!full);
        g->insertMeta("file_base_resolution", openvdb::Vec3IMetadata(openvdb::Vec3i(n, n, n)));
    }
    openvdb::io::File file(A.pos[0]);
    file.setCompression(comp == "blosc"   ? openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK
                        : comp == "zip" ? openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK
                                        : openvdb::io::COMPRESS_NONE);
    try {
        file.write(grids);
        file.close();
    } catch (const openvdb::Exception& e) {
        fail(A.pos[0] + ": cannot write: " + e.what());
    }
    return 0;
}

} // namespace vwref
