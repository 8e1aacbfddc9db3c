// vw_ref: independent reference tool for voxwarp (tests only).
// Shared helpers: errors, argument parsing, file I/O, grid-type dispatch.
#pragma once

#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vwref {

using openvdb::Vec3d;

// Every failure is thrown as RefError and printed as one line "vw_ref: MSG" by main.
// code 1 = run-time failure / mismatch, 2 = bad usage or unsupported by the reference.
struct RefError : std::runtime_error {
    int code;
    RefError(int c, const std::string& m) : std::runtime_error(m), code(c) {}
};
[[noreturn]] inline void fail(const std::string& m) { throw RefError(1, m); }
[[noreturn]] inline void usage(const std::string& m) { throw RefError(2, m); }

// Minimal option parser: positional args and "--name value" / "--flag".
struct Args {
    std::vector<std::string> pos;
    std::vector<std::pair<std::string, std::string>> opts; // in order (repeatable)
    // flags: option names that take no value.
    Args(int argc, char** argv, int first, const std::vector<std::string>& flags);
    bool has(const std::string& k) const;
    std::string get(const std::string& k, const std::string& def) const;
    std::vector<std::string> all(const std::string& k) const;
    double getDouble(const std::string& k, double def) const;
    long getInt(const std::string& k, long def) const;
    void allow(const std::vector<std::string>& known) const; // usage error on unknown opts
};
std::vector<double> parseList(const std::string& s, size_t n, const std::string& what);

// File I/O (keeps grid and file metadata).
struct VdbFile {
    openvdb::GridPtrVec grids;
    openvdb::MetaMap::Ptr meta;
};
VdbFile readVdb(const std::string& path);
void writeVdb(const std::string& path, const openvdb::GridPtrVec& grids,
              const openvdb::MetaMap& meta);

// The grid types the reference warps: float, double, vec3s, vec3d.
bool isWarpable(const openvdb::GridBase& g);
bool isScalar(const openvdb::GridBase& g);

// Call f(grid) with the concrete typed grid (FloatGrid, DoubleGrid, Vec3SGrid, Vec3DGrid).
// Returns false if the type is not one of them.
template<typename F>
bool dispatch(openvdb::GridBase& g, F&& f)
{
    if (auto* p = dynamic_cast<openvdb::FloatGrid*>(&g)) { f(*p); return true; }
    if (auto* p = dynamic_cast<openvdb::DoubleGrid*>(&g)) { f(*p); return true; }
    if (auto* p = dynamic_cast<openvdb::Vec3SGrid*>(&g)) { f(*p); return true; }
    if (auto* p = dynamic_cast<openvdb::Vec3DGrid*>(&g)) { f(*p); return true; }
    return false;
}

// |a-b| for scalars and vectors (Euclidean length for vectors).
inline double absDiff(float a, float b) { return std::fabs(double(a) - double(b)); }
inline double absDiff(double a, double b) { return std::fabs(a - b); }
template<typename T>
inline double absDiff(const openvdb::math::Vec3<T>& a, const openvdb::math::Vec3<T>& b)
{
    return (Vec3d(a) - Vec3d(b)).length();
}

// Subcommands.
int cmdMake(int argc, char** argv);
int cmdMakeMantaflow(int argc, char** argv);
int cmdVoxelize(int argc, char** argv);
int cmdTransform(int argc, char** argv);
int cmdResample(int argc, char** argv);
int cmdCompare(int argc, char** argv);
int cmdInfo(int argc, char** argv);
int cmdSphereError(int argc, char** argv);
int cmdJacobianFolds(int argc, char** argv);
int cmdMap(int argc, char** argv);
int cmdResampleTo(int argc, char** argv);
int cmdMakeCoords(int argc, char** argv);
int cmdForwardCheck(int argc, char** argv);

} // namespace vwref
