/* vw_validate.cpp - structural pre-check of .vdb files before OpenVDB reads them.
 *
 * OpenVDB 10 trusts several length fields: an "uncompressed chunk" of node values is
 * read into the node buffer before its size is compared with the buffer (a heap
 * overflow on corrupt files), a Blosc chunk is decompressed trusting its own header, and
 * strings and metadata are allocated at whatever size the file claims. This file walks
 * the stream exactly as io::Stream reads it - header, metadata, grid descriptors, tree
 * topology and leaf buffers - and checks those fields against the bytes really present.
 * It models the file format of OpenVDB 2 and later (versions 222 and up; OpenVDB 10 reads
 * newer versions as its own 224, and so does this walk) and refuses older files, and it
 * models the standard Tree4 value types; other grids are skipped using the descriptor's
 * end offset, and when that is impossible the rest of the file is left to OpenVDB.
 *
 * Whether a grid's values are stored as half floats is decided as OpenVDB decides it:
 * by the grid's "is_saved_as_half_float" metadata (GridBase::saveFloatAsHalf, read after
 * readMeta has replaced all metadata), not by the "_HalfFloat" suffix of its type name.
 * When the two disagreed (a mutated metadata name), this walk and OpenVDB parted ways and
 * OpenVDB took eight bytes of node masks for a Blosc chunk size (8.66 GB, issue 14). */
#include "vw_internal.h"

#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/io.h>

#include <array>
#include <istream>
#include <map>
#include <stdexcept>
#include <vector>

namespace {

using openvdb::io::COMPRESS_ACTIVE_MASK;
using openvdb::io::COMPRESS_BLOSC;
using openvdb::io::COMPRESS_ZIP;

constexpr uint32_t kFirstModelledVersion = openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION;
constexpr size_t kLeafMaskBytes = 64; /* NodeMask<3> */
constexpr size_t kBloscHeaderBytes = 16;

using Corrupt = vw::CorruptVdb;

/* Bounds-checked little-endian reader over the file image. */
class Cursor {
  public:
    Cursor(const char *data, size_t size) : data_(data), size_(size) {}

    size_t pos() const { return pos_; }
    size_t left() const { return size_ - pos_; }
    size_t size() const { return size_; }
    const char *here() const { return data_ + pos_; }

    void need(uint64_t n, const char *what) const {
        if (n > left()) {
            throw Corrupt("unexpected end of file in " + std::string(what) + " at byte " +
                          std::to_string(pos_) + " (" + std::to_string(n) +
                          " bytes needed, the file has " + std::to_string(left()) + ")");
        }
    }
    /* A length field read at byte `at` claims n bytes that must follow it. */
    void claimed(uint64_t n, size_t at, const char *what) const {
        if (n > left()) {
            throw Corrupt(std::string(what) + " at byte " + std::to_string(at) + " claims " +
                          std::to_string(n) + " bytes, the file has " + std::to_string(left()) +
                          " after it");
        }
    }
    template <typename T> T get(const char *what) {
        need(sizeof(T), what);
        T v;
        std::memcpy(&v, here(), sizeof v);
        pos_ += sizeof v;
        return v;
    }
    void skip(uint64_t n, const char *what) {
        need(n, what);
        pos_ += size_t(n);
    }
    std::string str(const char *what) {
        const uint32_t n = get<uint32_t>(what);
        need(n, what);
        std::string s(here(), n);
        pos_ += n;
        return s;
    }
    void jump_to(int64_t target, const char *what) {
        if (target < int64_t(pos_) || uint64_t(target) > size_) {
            throw Corrupt(std::string("bad offset for ") + what);
        }
        pos_ = size_t(target);
    }

  private:
    const char *data_;
    size_t size_;
    size_t pos_ = 0;
};

uint64_t popcount(const char *bytes, size_t n) {
    uint64_t count = 0;
    for (size_t i = 0; i < n; i += 8) {
        uint64_t w;
        std::memcpy(&w, bytes + i, 8);
        count += uint64_t(__builtin_popcountll(w));
    }
    return count;
}

/* ---- trees ---- */

enum class LeafKind { Values, Bool, Mask };

struct TreeModel {
    uint32_t value_bytes; /* sizeof(ValueType) */
    uint32_t half_bytes;  /* size when saved as half float; 0 for non-real types */
    LeafKind leaf;
};

bool tree_model(const std::string &type, TreeModel &m) {
    static const std::map<std::string, TreeModel> models = {
        {"Tree_float_5_4_3", {4, 2, LeafKind::Values}},
        {"Tree_double_5_4_3", {8, 2, LeafKind::Values}},
        {"Tree_int32_5_4_3", {4, 0, LeafKind::Values}},
        {"Tree_int64_5_4_3", {8, 0, LeafKind::Values}},
        {"Tree_vec3s_5_4_3", {12, 6, LeafKind::Values}},
        {"Tree_vec3d_5_4_3", {24, 6, LeafKind::Values}},
        {"Tree_vec3i_5_4_3", {12, 0, LeafKind::Values}},
        {"Tree_bool_5_4_3", {1, 0, LeafKind::Bool}},
        {"Tree_mask_5_4_3", {1, 0, LeafKind::Mask}},
    };
    auto it = models.find(type);
    if (it == models.end()) return false;
    m = it->second;
    return true;
}

struct GridModel {
    uint32_t compression = 0;
    bool half = false;
    TreeModel tree{};
};

/* One value of the tree's type. In bool and mask trees it is read into a bool, where
 * anything but 0 or 1 is undefined behaviour once OpenVDB uses it (fuzz_vdb: a background
 * byte of 133, loaded by io::readCompressedValues). */
void check_value(Cursor &c, const GridModel &g, const char *what) {
    if (g.tree.leaf == LeafKind::Values) {
        c.skip(g.tree.value_bytes, what);
        return;
    }
    const unsigned v = uint8_t(c.get<char>(what));
    if (v > 1) throw Corrupt(std::string("a bool ") + what + " holds " + std::to_string(v));
}

/* Blosc decompression trusts the chunk's own header: it must describe this chunk.
 * openvdb::compression pads buffers below 128 bytes to 128 before compressing them. */
void check_blosc_header(const char *chunk, uint64_t chunk_bytes, uint64_t expected_bytes,
                        bool padded = false) {
    constexpr uint64_t kPadBytes = 128;
    if (chunk_bytes < kBloscHeaderBytes) throw Corrupt("Blosc chunk too short");
    uint32_t nbytes, cbytes;
    std::memcpy(&nbytes, chunk + 4, 4);
    std::memcpy(&cbytes, chunk + 12, 4);
    const bool size_ok =
        nbytes == expected_bytes || (padded && expected_bytes < kPadBytes && nbytes == kPadBytes);
    if (!size_ok || cbytes > chunk_bytes || cbytes < kBloscHeaderBytes) {
        throw Corrupt("Blosc chunk header does not match the chunk");
    }
}

/* Decompresses a chunk with OpenVDB's own routine (its size fields already checked), so
 * that a damaged payload is found before OpenVDB builds the tree: when that throws while
 * the root is reading a child's topology, OpenVDB leaks the child. */
void decode_chunk(const char *chunk, size_t available, uint32_t compression, uint64_t bytes) {
    vw::MemoryStreamBuf buf(chunk, available);
    std::istream is(&buf);
    is.exceptions(std::ios_base::failbit | std::ios_base::badbit);
    std::vector<char> values(bytes > 0 ? size_t(bytes) : 1);
    try {
        if (compression & COMPRESS_BLOSC) {
            openvdb::io::bloscFromStream(is, values.data(), size_t(bytes));
        } else {
            openvdb::io::unzipFromStream(is, values.data(), size_t(bytes));
        }
    } catch (const std::bad_alloc &) {
        throw;
    } catch (...) {
        throw Corrupt("damaged compressed node values");
    }
}

/* io::readData: raw bytes, or an int64 size then a zip/Blosc chunk (negative size: the
 * bytes are stored uncompressed and must then be exactly what the node expects). With
 * `decode`, compressed chunks are also test-decompressed. */
void check_chunk(Cursor &c, uint32_t compression, uint64_t bytes, bool decode) {
    if (!(compression & (COMPRESS_BLOSC | COMPRESS_ZIP))) {
        c.skip(bytes, "node values");
        return;
    }
    const char *chunk = c.here();
    const size_t at = c.pos();
    const int64_t n = c.get<int64_t>("node values");
    if (n <= 0) {
        const uint64_t raw = 0 - uint64_t(n);
        if (raw != bytes) throw Corrupt("stored node values have the wrong size");
        c.skip(raw, "node values");
        return;
    }
    c.claimed(uint64_t(n), at, "a compressed block of node values");
    if (compression & COMPRESS_BLOSC) check_blosc_header(c.here(), uint64_t(n), bytes);
    if (decode) decode_chunk(chunk, sizeof n + size_t(n), compression, bytes);
    c.skip(uint64_t(n), "compressed node values");
}

/* io::readCompressedValues for a node of num_values values, `active` of them active.
 * Internal nodes (read with the topology) are test-decompressed, leaves are not: a leaf
 * that fails to decompress makes OpenVDB throw with the whole tree owned, which is safe. */
void check_node_values(Cursor &c, const GridModel &g, uint32_t num_values, uint64_t active,
                       bool decode) {
    enum {
        ONE_INACTIVE = 2,
        MASK_NO_INACTIVE = 3,
        MASK_ONE_INACTIVE = 4,
        MASK_TWO_INACTIVE = 5,
        ALL_VALUES = 6
    };
    const int8_t meta = c.get<int8_t>("node value header");
    const uint32_t vs = g.tree.value_bytes;
    if (meta == ONE_INACTIVE || meta == MASK_ONE_INACTIVE || meta == MASK_TWO_INACTIVE) {
        check_value(c, g, "inactive value");
    }
    if (meta == MASK_TWO_INACTIVE) check_value(c, g, "inactive value");
    if (meta == MASK_NO_INACTIVE || meta == MASK_ONE_INACTIVE || meta == MASK_TWO_INACTIVE) {
        c.skip(num_values / 8, "selection mask");
    }
    const bool mask_compressed = g.compression & COMPRESS_ACTIVE_MASK;
    const uint64_t count = (mask_compressed && meta != ALL_VALUES) ? active : num_values;
    if (g.half && g.tree.half_bytes) {
        if (count > 0) check_chunk(c, g.compression, count * g.tree.half_bytes, decode);
    } else {
        check_chunk(c, g.compression, count * vs, decode);
    }
}

/* InternalNode::readTopology; returns the number of leaves below. level 2 = upper node
 * (32^3), level 1 = lower node (16^3). */
uint64_t check_internal_topology(Cursor &c, const GridModel &g, int level) {
    const uint32_t num_values = 1u << (3 * (level == 2 ? 5 : 4));
    const size_t mask_bytes = num_values / 8;
    c.need(2 * mask_bytes, "node masks");
    const uint64_t children = popcount(c.here(), mask_bytes);
    const uint64_t active = popcount(c.here() + mask_bytes, mask_bytes);
    c.skip(2 * mask_bytes, "node masks");
    check_node_values(c, g, num_values, active, /*decode=*/true);
    uint64_t leaves = 0;
    for (uint64_t i = 0; i < children; ++i) {
        if (level == 2) {
            leaves += check_internal_topology(c, g, 1);
        } else {
            c.skip(kLeafMaskBytes, "leaf topology");
            ++leaves;
        }
    }
    return leaves;
}

/* LeafNode::readBuffers for the three leaf layouts. */
void check_leaf_buffers(Cursor &c, const GridModel &g) {
    switch (g.tree.leaf) {
    case LeafKind::Values: {
        c.need(kLeafMaskBytes, "leaf mask");
        const uint64_t active = popcount(c.here(), kLeafMaskBytes);
        c.skip(kLeafMaskBytes, "leaf mask");
        check_node_values(c, g, 512, active, /*decode=*/false);
        break;
    }
    case LeafKind::Bool:
        c.skip(kLeafMaskBytes + 12 + kLeafMaskBytes, "leaf data");
        break;
    case LeafKind::Mask:
        c.skip(kLeafMaskBytes + 12, "leaf data");
        break;
    }
}

/* Root entries are keyed by the origin of a 4096^3 upper node; a misaligned key would
 * also let node bounding boxes overflow int32. */
std::array<int32_t, 3> check_root_origin(Cursor &c) {
    std::array<int32_t, 3> origin;
    for (auto &v : origin) {
        v = c.get<int32_t>("root node");
        if (v & 4095) throw Corrupt("misaligned root node entry");
    }
    return origin;
}

/* Tree::readTopology then Tree::readBuffers. The root reads its children into a map
 * keyed by origin (a repeated origin replaces the earlier child), and buffers are then
 * read for the children left in that map. */
void check_tree(Cursor &c, const GridModel &g, vw::LeafLayout *layout) {
    c.skip(4, "tree header");
    check_value(c, g, "background");
    const uint32_t tiles = c.get<uint32_t>("root node");
    const uint32_t children = c.get<uint32_t>("root node");
    c.need(uint64_t(tiles) * (12 + g.tree.value_bytes + 1), "root tiles");
    for (uint32_t i = 0; i < tiles; ++i) {
        check_root_origin(c);
        check_value(c, g, "root tile value");
        /* read into a bool: anything but 0 or 1 is undefined behaviour */
        if (uint8_t(c.get<char>("root tile")) > 1) throw Corrupt("bad root tile state");
    }
    std::map<std::array<int32_t, 3>, uint64_t> leaves_by_origin;
    for (uint32_t i = 0; i < children; ++i) {
        const std::array<int32_t, 3> origin = check_root_origin(c); /* comes first */
        /* OpenVDB would leak the child that a repeated origin replaces */
        if (leaves_by_origin.count(origin)) throw Corrupt("repeated root node entry");
        leaves_by_origin[origin] = check_internal_topology(c, g, 2);
    }
    std::vector<size_t> *starts = nullptr;
    if (layout && g.tree.leaf == LeafKind::Values) starts = &layout->leaves_from[c.pos()];
    for (const auto &entry : leaves_by_origin) {
        for (uint64_t i = 0; i < entry.second; ++i) {
            if (starts) starts->push_back(c.pos());
            check_leaf_buffers(c, g);
        }
    }
    if (starts) starts->push_back(c.pos());
}

/* ---- metadata ---- */

/* io::DelayedLoadMetadata::readValue: two arrays, each raw or Blosc-compressed. Returns
 * the bytes OpenVDB consumes (it skips whatever it did not parse up to num_bytes). */
uint64_t check_delayed_load(Cursor c, uint32_t num_bytes) {
    if (num_bytes == 0) return 0;
    const size_t start = c.pos();
    const uint32_t count = c.get<uint32_t>("delayed-load metadata");
    /* one entry per leaf, and every leaf takes well over 64 bytes of the file */
    if (uint64_t(count) * kLeafMaskBytes > c.size()) throw Corrupt("bad delayed-load metadata");
    const uint64_t entry_bytes[2] = {sizeof(openvdb::io::DelayedLoadMetadata::MaskType),
                                     sizeof(openvdb::io::DelayedLoadMetadata::CompressedSizeType)};
    for (int part = 0; part < 2; ++part) {
        const uint32_t bytes = c.get<uint32_t>("delayed-load metadata");
        if (part == 1 && bytes == UINT32_MAX) break; /* no compressed sizes stored */
        const uint64_t expected = count * entry_bytes[part];
        if (bytes == 0) {
            c.skip(expected, "delayed-load metadata");
        } else {
            c.need(bytes, "delayed-load metadata");
            check_blosc_header(c.here(), bytes, expected, /*padded=*/true);
            c.skip(bytes, "delayed-load metadata");
        }
    }
    const uint64_t parsed = c.pos() - start;
    return parsed > num_bytes ? parsed : num_bytes;
}

/* Metadata::asBool of a value read the way MetaMap::readMeta reads it (a registered
 * type's own reader, else UnknownMetadata) from `entry`, its size field (already
 * checked), with `left` bytes of the file from there on. */
bool metadata_as_bool(const char *entry, size_t left, const std::string &type) {
    const openvdb::Metadata::Ptr m = openvdb::Metadata::isRegisteredType(type)
                                         ? openvdb::Metadata::createMetadata(type)
                                         : std::make_shared<openvdb::UnknownMetadata>(type);
    vw::MemoryStreamBuf buf(entry, left);
    std::istream is(&buf);
    is.exceptions(std::ios_base::failbit | std::ios_base::badbit);
    try {
        m->read(is);
    } catch (const std::bad_alloc &) {
        throw;
    } catch (...) {
        throw Corrupt("bad \"" + std::string(openvdb::GridBase::META_SAVE_HALF_FLOAT) +
                      "\" metadata");
    }
    return m->asBool();
}

/* MetaMap::readMeta. Registered fixed-size types read exactly sizeof(T) whatever the
 * stored size says, so any other size would desynchronise OpenVDB from this walk.
 * If `half` is given, it is set as GridBase::saveFloatAsHalf would be after this read:
 * the last "is_saved_as_half_float" entry's truth value that readMeta keeps, false
 * without one. */
void check_metadata(Cursor &c, bool *half = nullptr) {
    if (half) *half = false;
    const uint32_t count = c.get<uint32_t>("metadata");
    c.need(uint64_t(count) * 12, "metadata"); /* name, type and size fields at least */
    for (uint32_t i = 0; i < count; ++i) {
        const std::string name = c.str("metadata name");
        const std::string type = c.str("metadata type");
        const size_t at = c.pos();
        const char *entry = c.here();
        const size_t entry_left = c.left();
        const uint32_t size = c.get<uint32_t>("metadata");
        c.claimed(size, at, "a metadata value");
        if (type == openvdb::io::DelayedLoadMetadata::staticTypeName()) {
            c.skip(check_delayed_load(c, size), "metadata value");
        } else if (type == openvdb::StringMetadata::staticTypeName() ||
                   !openvdb::Metadata::isRegisteredType(type)) {
            c.skip(size, "metadata value");
        } else {
            if (size != openvdb::Metadata::createMetadata(type)->size()) {
                throw Corrupt("metadata value of the wrong size");
            }
            /* read into a bool: anything but 0 or 1 is undefined behaviour (fuzz_vdb) */
            if (type == openvdb::BoolMetadata::staticTypeName() && uint8_t(*c.here()) > 1) {
                throw Corrupt("bool metadata \"" + name + "\" holds " +
                              std::to_string(uint8_t(*c.here())));
            }
            c.skip(size, "metadata value");
        }
        /* readMeta drops entries of unregistered types named "__..." (temporary metadata
         * such as "__delayedload"): such an entry leaves the flag as it was */
        const bool temporary =
            !openvdb::Metadata::isRegisteredType(type) && type.compare(0, 2, "__") == 0;
        if (half && name == openvdb::GridBase::META_SAVE_HALF_FLOAT && !temporary) {
            *half = metadata_as_bool(entry, entry_left, type);
        }
    }
}

/* A map type name, which OpenVDB allocates at the stored length before reading it. */
std::string check_map_type(Cursor &c) {
    constexpr size_t kLongestMapName = 64; /* registered names are ~20 characters */
    const uint32_t n = Cursor(c).get<uint32_t>("transform");
    if (n > kLongestMapName) throw Corrupt("bad transform type");
    return c.str("transform");
}

/* The transform is read by OpenVDB itself, from a bounded stream so that it cannot run
 * past the end. All maps have fixed layouts except the frustum, which names a second
 * (affine) map: check both names first. */
void check_transform(Cursor &c, const openvdb::VersionId &library, uint32_t version) {
    Cursor probe = c;
    if (check_map_type(probe) == openvdb::math::NonlinearFrustumMap::mapType()) {
        probe.skip(6 * sizeof(double) + 2 * sizeof(double), "transform"); /* bbox, taper, depth */
        if (check_map_type(probe) == openvdb::math::NonlinearFrustumMap::mapType()) {
            throw Corrupt("bad transform: nested frustum maps");
        }
    }
    vw::MemoryStreamBuf buf(c.here(), c.left());
    std::istream is(&buf);
    is.exceptions(std::ios_base::failbit | std::ios_base::badbit);
    openvdb::io::setVersion(is, library, version);
    openvdb::math::Transform xf;
    xf.read(is);
    c.skip(uint64_t(is.tellg()), "transform");
}

/* ---- file ---- */

struct FileHeader {
    uint32_t version = 0;
    openvdb::VersionId library;
    bool has_offsets = false;
};

/* Archive::readHeader. */
void check_header(Cursor &c, FileHeader &h) {
    if (c.get<int64_t>("header") != openvdb::OPENVDB_MAGIC) throw Corrupt("not a VDB file");
    h.version = c.get<uint32_t>("header");
    if (h.version < kFirstModelledVersion) {
        throw Corrupt("unsupported file format version " + std::to_string(h.version) +
                      " (before OpenVDB 2)");
    }
    h.library.first = c.get<uint32_t>("header");
    h.library.second = c.get<uint32_t>("header");
    h.has_offsets = c.get<char>("header") != 0;
    /* The UUID is parsed as text, skipping white space: insist on its plain 36-char form
     * so that OpenVDB consumes exactly these bytes. */
    c.need(36, "header");
    for (int i = 0; i < 36; ++i) {
        const char ch = c.here()[i];
        const bool hex =
            (ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'f') || (ch >= 'A' && ch <= 'F');
        if (!hex && ch != '-') throw Corrupt("bad file UUID");
    }
    c.skip(36, "header");
}

/* GridDescriptor::read then Archive::readGrid. Returns false if the walk cannot go on
 * (an unmodelled grid type in a file without grid offsets). */
bool check_grid(Cursor &c, const FileHeader &h, vw::LeafLayout *layout) {
    c.str("grid name");
    std::string type = c.str("grid type");
    GridModel g;
    /* The suffix only names the tree type here; the values' format comes from the
     * metadata (check_metadata below). */
    static const std::string kHalf = "_HalfFloat";
    if (type.size() > kHalf.size() &&
        type.compare(type.size() - kHalf.size(), kHalf.size(), kHalf) == 0) {
        type.resize(type.size() - kHalf.size());
    }
    const bool instance = !c.str("instance parent").empty();
    const int64_t grid_pos = c.get<int64_t>("grid offsets");
    const int64_t block_pos = c.get<int64_t>("grid offsets");
    const int64_t end_pos = c.get<int64_t>("grid offsets");
    if (h.has_offsets) {
        /* An instance has no tree, hence no block offset. */
        if (grid_pos != int64_t(c.pos()) || end_pos < grid_pos ||
            (!instance && (block_pos < grid_pos || block_pos > end_pos))) {
            throw Corrupt("bad grid offsets");
        }
        if (uint64_t(end_pos) > c.size()) throw Corrupt("unexpected end of file in grid data");
    }
    g.compression = c.get<uint32_t>("grid");
    check_metadata(c, &g.half);
    check_transform(c, h.library, h.version);
    if (!instance) {
        if (!tree_model(type, g.tree)) {
            if (!h.has_offsets) return false;
            c.jump_to(end_pos, "grid");
            return true;
        }
        check_tree(c, g, layout);
    }
    if (h.has_offsets && int64_t(c.pos()) != end_pos) {
        throw Corrupt("grid data does not end at its recorded offset");
    }
    return true;
}

} // namespace

namespace vw {

void validate_vdb_image(const char *data, size_t size, LeafLayout *layout) {
    Cursor c(data, size);
    try {
        FileHeader h;
        check_header(c, h);
        check_metadata(c);
        const int32_t grids = c.get<int32_t>("grid count");
        if (grids < 0) throw Corrupt("negative grid count");
        c.need(uint64_t(grids) * 40, "grid descriptors");
        for (int32_t i = 0; i < grids; ++i) {
            if (!check_grid(c, h, layout)) return;
        }
    } catch (const std::ios_base::failure &) {
        throw Corrupt("unexpected end of file");
    }
}

} // namespace vw
