/* vw_parallel_read.h - reading a grid's leaf buffers on all threads.
 *
 * io::Stream reads a file's grids one after another and, in each, every leaf's buffer in
 * turn (Grid::readBuffers: each leaf's value mask, then its values through
 * io::readCompressedValues): allocating, faulting in and decompressing 2-6 KB a leaf on
 * one thread is most of a read's time. The validator has already walked those buffers and
 * knows where each leaf's starts (LeafLayout).
 *
 * install_parallel_leaf_reading registers, for the float and vec3f grid types (the types
 * voxwarp warps), a grid factory whose grids read their leaf buffers on all threads when
 * the stream they are read from is a LaidOutImage: each thread reads a run of leaves from
 * its own stream over the same image, starting at the byte the layout gives. Read from
 * any other stream, or where the layout does not match the tree, they read as OpenVDB's
 * own grids do. The trees are the same either way (tests/volume/test_parallel_io.cpp
 * compares them leaf for leaf and bit for bit). */
#pragma once

#include "vw_internal.h"

namespace vw {

/* A file image with the leaf layout its validation found: the stream buffer read_vdb_image
 * gives io::Stream. Positions are offsets into the image. */
class LaidOutImage : public MemoryStreamBuf {
  public:
    LaidOutImage(const char *data, size_t size, const LeafLayout &layout)
        : MemoryStreamBuf(data, size), layout_(layout) {}
    /* the whole image (the get area's bounds, wherever a read stands) */
    const char *data() const { return eback(); }
    size_t size() const { return size_t(egptr() - eback()); }
    const LeafLayout &layout() const { return layout_; }

  private:
    const LeafLayout &layout_;
};

/* Replaces the factories of openvdb::FloatGrid and Vec3SGrid in OpenVDB's grid registry
 * by ones whose grids read as above (subclasses of those grids that add nothing else).
 * Called once, right after openvdb::initialize (ensure_initialized). */
void install_parallel_leaf_reading();

/* Leaves read on all threads so far, in this process (for tests: that the parallel path,
 * not the fallback, read a file). */
size_t leaves_read_in_parallel();

} // namespace vw
