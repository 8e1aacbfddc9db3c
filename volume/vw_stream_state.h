/* vw_stream_state.h - what OpenVDB's node I/O reads from the stream it reads or writes,
 * copied from one stream to others (the per-thread streams of vw_parallel_buffers.cpp and
 * vw_parallel_read.cpp). */
#pragma once

#include <openvdb/io/io.h>

#include <ios>

namespace vw {

/* The archive's settings as io.h keeps them in a stream's word array: file and library
 * versions, compression, grid class, background, half floats, stats, stream metadata.
 * Read once from the archive's stream before any thread starts: even io's getters may
 * grow a stream's word array (ios_base::iword). */
struct StreamState {
    openvdb::VersionId library;
    uint32_t format, compression, grid_class;
    const void *background;
    openvdb::io::StreamMetadata::Ptr meta;
    bool half, stats;

    explicit StreamState(std::ios_base &from)
        : library(openvdb::io::getLibraryVersion(from)),
          format(openvdb::io::getFormatVersion(from)),
          compression(openvdb::io::getDataCompression(from)),
          grid_class(openvdb::io::getGridClass(from)),
          background(openvdb::io::getGridBackgroundValuePtr(from)),
          meta(openvdb::io::getStreamMetadataPtr(from)), half(openvdb::io::getHalfFloat(from)),
          stats(openvdb::io::getWriteGridStatsMetadata(from)) {}

    /* The same settings on `to`, with `to_meta` as its stream metadata: `meta` itself, or
     * a copy for a reader (a leaf read counts itself there: StreamMetadata::leaf). io.h
     * keeps only the address of the pointer it is given, so the caller keeps `to_meta`
     * alive for as long as it uses `to`. */
    void apply_to(std::ios_base &to, openvdb::io::StreamMetadata::Ptr &to_meta) const {
        openvdb::io::setVersion(to, library, format);
        openvdb::io::setDataCompression(to, compression);
        openvdb::io::setGridBackgroundValuePtr(to, background);
        openvdb::io::setStreamMetadataPtr(to, to_meta, /*transfer=*/false);
        openvdb::io::setGridClass(to, grid_class);
        openvdb::io::setHalfFloat(to, half);
        openvdb::io::setWriteGridStatsMetadata(to, stats);
    }
};

} // namespace vw
