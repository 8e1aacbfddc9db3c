/* vw_internal.h - private structures shared by the volume/ sources (C++ only). */
#ifndef VW_INTERNAL_H
#define VW_INTERNAL_H

#include "vw_volume.h"

/* oneTBB 2021.8's concurrent_hash_map (OpenVDB's accessor registry) static_casts sentinel
 * pointer values, which clang's -fsanitize=alignment reports on every tree destruction.
 * Exempt that header, and only that check, before anything else includes it. */
#if defined(__clang__)
#pragma clang attribute push(__attribute__((no_sanitize("alignment"))), apply_to = function)
#include <tbb/concurrent_hash_map.h>
#pragma clang attribute pop
#endif

#include <nanovdb/util/GridHandle.h>
#include <nanovdb/util/HostBuffer.h>
#include <openvdb/openvdb.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <streambuf>
#include <string>
#include <vector>

namespace vw {

using FloatLeaf = openvdb::FloatTree::LeafNodeType;
using Vec3Leaf = openvdb::Vec3STree::LeafNodeType;
using NanoHandle = nanovdb::GridHandle<nanovdb::HostBuffer>;

/* The leaves of an input grid's dropped tree, kept for the warp's output leaves of that
 * grid (vw_leaf_new): their buffers are allocated and their pages faulted in already, in
 * whichever thread's malloc arena read them, where freed they would be reusable by that
 * thread alone (vw_leaf_pool.cpp). Taken by any thread, each once; those left are freed
 * with the pool. */
class LeafPool {
  public:
    LeafPool() = default;
    LeafPool(const LeafPool &) = delete;
    LeafPool &operator=(const LeafPool &) = delete;
    ~LeafPool() { clear(); }
    /* All leaves of `tree` into the pool (the tree keeps its internal nodes, empty). */
    void take_from(openvdb::FloatTree &tree);
    void take_from(openvdb::Vec3STree &tree);
    /* A pooled leaf, or NULL when none is left; the caller owns it as it is (origin, mask
     * and values those it was read with). */
    FloatLeaf *pop_float();
    Vec3Leaf *pop_vec3();
    /* Frees the leaves not taken. Not while a warp may take them. */
    void clear();

  private:
    std::vector<FloatLeaf *> float_leaves_;
    std::vector<Vec3Leaf *> vec3_leaves_;
    std::atomic<size_t> next_float_{0}, next_vec3_{0};
};

/* One grid of an input file. */
struct InputGrid {
    /* The whole grid for VW_GRID_OTHER grids and for warpable grids whose tree is kept;
     * otherwise a shell: metadata, transform and background with an empty tree
     * (tree_dropped), the tree then lives on only in `nano`. */
    openvdb::GridBase::Ptr grid;
    bool tree_dropped = false;
    bool released = false;   /* vw_file_release_grid_data: no tree, no copy, for good */
    NanoHandle nano;         /* empty until vw_grid_load */
    LeafPool dropped_leaves; /* the dropped tree's leaves, until the output takes them */
    std::mutex load_mutex;   /* vw_grid_load's: one conversion per grid */
    std::string name;
    std::string type_name;
    vw_grid_info info{};
};

/* A read-only std::streambuf over a memory image of a file. A read that would run past
 * the end copies nothing (instead of a partial read), so together with stream
 * exceptions a truncated file stops OpenVDB at the first short read. */
class MemoryStreamBuf : public std::streambuf {
  public:
    MemoryStreamBuf(const char *data, size_t size) {
        char *p = const_cast<char *>(data); /* never written through */
        setg(p, p, p + size);
    }

  protected:
    std::streamsize xsgetn(char *s, std::streamsize n) override {
        if (n <= 0 || n > egptr() - gptr()) return 0;
        std::memcpy(s, gptr(), size_t(n));
        setg(eback(), gptr() + n, egptr());
        return n;
    }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir,
                     std::ios_base::openmode which) override {
        if (which & std::ios_base::out) return pos_type(off_type(-1));
        const off_type base = dir == std::ios_base::beg   ? 0
                              : dir == std::ios_base::cur ? gptr() - eback()
                                                          : egptr() - eback();
        const off_type target = base + off;
        if (target < 0 || target > egptr() - eback()) return pos_type(off_type(-1));
        setg(eback(), eback() + target, egptr());
        return pos_type(target);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }
};

/* ---- vw_read.cpp ---- */

/* Every grid and the file metadata of a .vdb file image, read fully (the image may go). */
struct ReadResult {
    openvdb::GridPtrVecPtr grids;
    openvdb::MetaMap::Ptr meta;
};
/* validate_vdb_image, then io::Stream over the image; throws on any failure. */
ReadResult read_vdb_image(const char *data, size_t size);
/* Why read_vdb_image threw, as one line: "corrupt VDB file: <what>" for what the
 * validator found, "truncated or corrupt VDB file (<OpenVDB's message>)", or "out of
 * memory while reading the VDB file". Call from a catch block. */
std::string describe_read_failure();

/* The input-side view of a grid: its vw_grid_info; the NanoVDB copy of a float or vec3
 * grid is made by load_nanovdb (vw_grid_load), on first use. */
std::unique_ptr<InputGrid> make_input_grid(const openvdb::GridBase::Ptr &grid);
/* Converts a warpable grid to NanoVDB if not yet done and, where no other grid shares its
 * tree, drops the OpenVDB tree. Throws on failure. The caller holds in.load_mutex. */
void load_nanovdb(InputGrid &in);

/* ---- vw_validate.cpp ---- */

/* What validate_vdb_image found wrong, e.g. "a compressed block of node values at byte
 * 587 claims 8660386050 bytes, the file has 13345 after it". */
struct CorruptVdb : std::runtime_error {
    using std::runtime_error::runtime_error;
};
/* Where the leaf buffers of each tree lie in a file image, as the validator walked them:
 * for the tree whose buffers start at byte b (where Grid::readBuffers begins), the byte
 * at which each leaf's buffer starts, in the order OpenVDB reads them, and last the byte
 * after the last leaf. Trees of value leaves only (not bool or mask trees). */
struct LeafLayout {
    std::map<size_t, std::vector<size_t>> leaves_from;
};
/* Walks a .vdb file image the way OpenVDB 10 reads it and checks the length fields that
 * OpenVDB trusts (node value chunks, strings, metadata, counts), so that a corrupt file
 * cannot make it overrun a buffer or allocate absurdly. Throws CorruptVdb naming the
 * first problem. Formats or grid types it does not model are left to OpenVDB. Where
 * `layout` is given, records the leaf buffers it walked there. */
void validate_vdb_image(const char *data, size_t size, LeafLayout *layout = nullptr);

/* ---- vw_common.cpp ---- */

/* Calls openvdb::initialize() exactly once, from whichever thread comes first. */
void ensure_initialized();
/* Copies msg into err as a single line (newlines become spaces), truncating to errlen. */
void set_error(char *err, size_t errlen, const std::string &msg);
/* e.what() of an exception as a single line, or a fallback for unknown exceptions. */
std::string describe_current_exception();

/* ---- vw_nano.cpp ---- */

/* Converts a FloatGrid or Vec3SGrid (linear transform) to NanoVDB; tiles stay tiles. */
NanoHandle to_nanovdb(const openvdb::GridBase::Ptr &grid);
/* Rebuilds the OpenVDB tree of a grid from its NanoVDB copy (lossless). */
openvdb::TreeBase::Ptr tree_from_nanovdb(const NanoHandle &nano);

/* ---- vw_levelset_finish.cpp ---- */

/* A resampled level set (leaves as the engine wrote them) made a narrow-band SDF of
 * half_width voxels again, keeping its background: renormalised over its band, or
 * rebuilt through a mesh (vw_finish_opts.levelset_method). */
void finish_level_set(openvdb::FloatGrid &grid, double half_width, vw_levelset_finish method);

/* ---- vw_temporaries.cpp ---- */

/* Records a temporary file being written so that vw_volume_remove_temporaries() can
 * delete it; returns a slot number for unregister_temporary, or -1 if it could not be
 * recorded (registry full or path too long - the write still goes ahead). */
int register_temporary(const std::string &path);
void unregister_temporary(int slot);

/* ---- vw_write.cpp ---- */

/* The compression flags an io::File would use by default. */
uint32_t default_compression();
/* Writes grids atomically (temporary file in the target folder, then rename).
 * Returns 0 or fills err with a one-line message naming path. */
int write_grids_atomic(const char *path, const openvdb::GridCPtrVec &grids,
                       const openvdb::MetaMap &file_meta, uint32_t compression, char *err,
                       size_t errlen);
/* The grid to write for an input grid that no output grid replaces: the grid as read,
 * its tree rebuilt from the NanoVDB copy if it was dropped after conversion. */
openvdb::GridBase::ConstPtr unchanged_grid(const InputGrid &in);

} // namespace vw

struct vw_file {
    std::string path;
    openvdb::MetaMap::Ptr file_meta;
    uint32_t compression = 0;
    std::vector<std::unique_ptr<vw::InputGrid>> grids;
};

struct vw_out_grid {
    const vw_file *owner = nullptr;
    int index = -1;
    vw_grid_kind kind = VW_GRID_OTHER;
    double half_width = 0.0; /* of the input level set, in voxels */
    float background[3] = {0, 0, 0};
    /* A leaf that could not be added (out of memory, wrong type) is reported by vw_out_grid_finish,
     * since vw_out_grid_add_leaf has no way to fail. */
    bool add_failed = false;
    /* Exactly one of these is set, matching kind. */
    openvdb::FloatGrid::Ptr fgrid;
    openvdb::Vec3SGrid::Ptr vgrid;

    openvdb::GridBase::Ptr base() const {
        if (fgrid) return fgrid;
        return vgrid;
    }
};

struct vw_leaf {
    /* Exactly one of these is set; owned until moved into a tree. */
    vw::FloatLeaf *fleaf = nullptr;
    vw::Vec3Leaf *vleaf = nullptr;

    ~vw_leaf() {
        delete fleaf;
        delete vleaf;
    }
};

#endif
