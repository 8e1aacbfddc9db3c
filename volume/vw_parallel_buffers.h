/* vw_parallel_buffers.h - writing a grid's leaf buffers on all threads.
 *
 * OpenVDB's archive writer compresses every leaf buffer twice: once on all threads, to
 * record its size in the grid's delayed-load metadata, and once more on one thread, as it
 * streams the buffers out (Grid::writeBuffers: each leaf's value mask, then its values
 * through io::writeCompressedValues). The second pass is most of a write's time.
 *
 * with_parallel_buffers returns a shallow copy of a grid (the same tree, metadata and
 * transform) whose writeBuffers compresses the leaves on all threads, a window of leaves
 * at a time, into memory, and then writes them in the tree's order: the bytes are exactly
 * those Grid::writeBuffers writes (tests/volume/test_parallel_buffers.cpp compares whole
 * files). Float and vec3f grids only (the types voxwarp warps); grids of other types, and
 * grids written in several passes (points), come back unchanged. */
#pragma once

#include <openvdb/openvdb.h>

namespace vw {

openvdb::GridBase::ConstPtr with_parallel_buffers(const openvdb::GridBase::ConstPtr &grid);

/* The same for every grid of a list, in order; trees shared by several grids stay shared
 * (the archive writes an instanced tree once). */
openvdb::GridCPtrVec with_parallel_buffers(const openvdb::GridCPtrVec &grids);

} // namespace vw
