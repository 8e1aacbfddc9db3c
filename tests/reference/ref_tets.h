// The "tets" warp's forward map from TetGen .node/.ele files (ref_tets.cpp).
#pragma once

#include <openvdb/openvdb.h>

#include <functional>
#include <string>

namespace vwref {

// F of CONTRACT.md's "tets" warp: rest .node + .ele, deformed .node (same points, same order).
std::function<openvdb::Vec3d(const openvdb::Vec3d&)> tetsForwardMap(const std::string& restNode,
                                                                    const std::string& restEle,
                                                                    const std::string& deformedNode);

} // namespace vwref
