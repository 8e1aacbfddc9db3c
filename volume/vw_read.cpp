/* vw_read.cpp - reading a .vdb file: grids, their description and NanoVDB copies. */
#include "vw_internal.h"
#include "vw_parallel_read.h"

#include <openvdb/io/Stream.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <istream>

namespace {

using vw::InputGrid;

/* The whole file, mapped read-only for the duration of vw_file_open. */
class FileImage {
  public:
    ~FileImage() {
        if (data_) munmap(data_, size_);
    }
    /* Returns "" or why the file cannot be used. */
    std::string map(const std::string &path) {
        const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) return std::strerror(errno);
        std::string why;
        struct stat st;
        if (fstat(fd, &st) != 0) {
            why = std::strerror(errno);
        } else if (S_ISDIR(st.st_mode)) {
            why = "is a directory";
        } else if (!S_ISREG(st.st_mode)) {
            why = "not a regular file";
        } else if (size_t(st.st_size) < 8) {
            why = "not a VDB file";
        } else {
            void *p = mmap(nullptr, size_t(st.st_size), PROT_READ, MAP_PRIVATE, fd, 0);
            if (p == MAP_FAILED) {
                why = std::strerror(errno);
            } else {
                data_ = p;
                size_ = size_t(st.st_size);
            }
        }
        close(fd);
        return why;
    }
    const char *data() const { return static_cast<const char *>(data_); }
    size_t size() const { return size_; }

  private:
    void *data_ = nullptr;
    size_t size_ = 0;
};

/* OpenVDB files start with the 64-bit little-endian magic number "VDB ". */
bool has_vdb_magic(const char *data) {
    static const unsigned char magic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0};
    return std::memcmp(data, magic, sizeof magic) == 0;
}

/* The writer records each grid's compression as "file_compression" metadata; the
 * archive-wide flags are the union of those (options that do not apply to a grid class
 * are dropped per grid again when writing). Falls back to OpenVDB's default. */
uint32_t file_compression(const openvdb::GridPtrVec &grids) {
    uint32_t flags = 0;
    bool found = false;
    for (const auto &g : grids) {
        auto meta =
            g->getMetadata<openvdb::StringMetadata>(openvdb::GridBase::META_FILE_COMPRESSION);
        if (!meta) continue;
        found = true;
        const std::string &s = meta->value();
        if (s.find("zip") != std::string::npos) flags |= openvdb::io::COMPRESS_ZIP;
        if (s.find("blosc") != std::string::npos) flags |= openvdb::io::COMPRESS_BLOSC;
        if (s.find("active values") != std::string::npos) {
            flags |= openvdb::io::COMPRESS_ACTIVE_MASK;
        }
    }
    return found ? flags : vw::default_compression();
}

vw_grid_kind kind_of(const openvdb::GridBase &g) {
    if (g.isType<openvdb::FloatGrid>()) return VW_GRID_FLOAT;
    if (g.isType<openvdb::Vec3SGrid>()) return VW_GRID_VEC3F;
    return VW_GRID_OTHER;
}

vw_grid_class class_of(const openvdb::GridBase &g) {
    switch (g.getGridClass()) {
    case openvdb::GRID_LEVEL_SET:
        return VW_CLASS_LEVEL_SET;
    case openvdb::GRID_FOG_VOLUME:
        return VW_CLASS_FOG;
    case openvdb::GRID_STAGGERED:
        return VW_CLASS_STAGGERED;
    default:
        return VW_CLASS_UNKNOWN;
    }
}

vw_vector_type vector_type_of(const openvdb::GridBase &g) {
    switch (g.getVectorType()) {
    case openvdb::VEC_COVARIANT:
        return VW_VEC_COVARIANT;
    case openvdb::VEC_COVARIANT_NORMALIZE:
        return VW_VEC_COVARIANT_NORMALIZE;
    case openvdb::VEC_CONTRAVARIANT_RELATIVE:
        return VW_VEC_CONTRAVARIANT_RELATIVE;
    case openvdb::VEC_CONTRAVARIANT_ABSOLUTE:
        return VW_VEC_CONTRAVARIANT_ABSOLUTE;
    default:
        return VW_VEC_INVARIANT;
    }
}

/* OpenVDB matrices act on row vectors (world = [i j k 1] * M, translation in row 3);
 * the C side wants world = A * [i j k 1]^T, i.e. the transpose. */
void store_affine(const openvdb::math::Mat4d &m, double out[3][4]) {
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c)
            out[r][c] = m(c, r);
    }
}

void describe_transform(const openvdb::GridBase &g, vw_grid_info &info) {
    const openvdb::math::Transform &xf = g.constTransform();
    const openvdb::Vec3d vs = xf.voxelSize();
    for (int i = 0; i < 3; ++i)
        info.voxel_size[i] = vs[i];
    info.linear_transform = xf.isLinear() ? 1 : 0;
    if (!info.linear_transform) return;
    const openvdb::math::Mat4d m = xf.baseMap()->getAffineMap()->getConstMat4();
    store_affine(m, info.index_to_world);
    store_affine(m.inverse(), info.world_to_index);
}

void describe_background(const openvdb::GridBase::Ptr &g, vw_grid_info &info) {
    if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(g)) {
        info.background[0] = f->background();
        info.components = 1;
    } else if (auto v = openvdb::GridBase::grid<openvdb::Vec3SGrid>(g)) {
        for (int i = 0; i < 3; ++i)
            info.background[i] = v->background()[i];
        info.components = 3;
    }
    if (info.kind == VW_GRID_FLOAT && info.grid_class == VW_CLASS_LEVEL_SET &&
        info.voxel_size[0] > 0.0) {
        info.half_width = double(info.background[0]) / info.voxel_size[0];
    }
}

void describe_activity(const openvdb::GridBase &g, vw_grid_info &info) {
    info.active_voxels = g.activeVoxelCount();
    info.memory_bytes = g.baseTree().memUsage();
    info.empty = info.active_voxels == 0 ? 1 : 0;
    if (info.empty) return;
    const openvdb::CoordBBox bbox = g.evalActiveVoxelBoundingBox();
    for (int i = 0; i < 3; ++i) {
        info.active_bbox.min[i] = bbox.min()[i];
        info.active_bbox.max[i] = bbox.max()[i];
    }
}

} // namespace

/* io::Stream reads every grid fully and in file order (io::File::getGrids() returns them
 * sorted by name); the bounded stream with exceptions stops it at the first short read. */
vw::ReadResult vw::read_vdb_image(const char *data, size_t size) {
    vw::LeafLayout layout;
    vw::validate_vdb_image(data, size, &layout);
    vw::LaidOutImage buf(data, size, layout); /* leaves read on all threads: vw_parallel_read.h */
    std::istream is(&buf);
    is.exceptions(std::ios_base::failbit | std::ios_base::badbit);
    ReadResult r;
    try {
        openvdb::io::Stream stream(is, /*delayLoad=*/false);
        r.grids = stream.getGrids();
        r.meta = stream.getMetadata();
    } catch (const std::ios_base::failure &) {
        OPENVDB_THROW(openvdb::IoError, "unexpected end of file");
    }
    if (!r.grids || !r.meta) OPENVDB_THROW(openvdb::IoError, "no grids could be read");
    for (const auto &g : *r.grids) {
        if (!g) OPENVDB_THROW(openvdb::IoError, "empty grid entry");
    }
    return r;
}

std::string vw::describe_read_failure() {
    try {
        throw;
    } catch (const vw::CorruptVdb &e) {
        return "corrupt VDB file: " + vw::describe_current_exception();
    } catch (const std::bad_alloc &) {
        /* the validator bounds what a file can make OpenVDB allocate; this is a file
         * larger than the memory the process may use */
        return "out of memory while reading the VDB file";
    } catch (...) {
        return "truncated or corrupt VDB file (" + vw::describe_current_exception() + ")";
    }
}

std::unique_ptr<vw::InputGrid> vw::make_input_grid(const openvdb::GridBase::Ptr &grid) {
    auto in = std::make_unique<vw::InputGrid>();
    in->grid = grid;
    in->name = grid->getName();
    in->type_name = grid->type();
    vw_grid_info &info = in->info;
    info.name = in->name.c_str();
    info.type_name = in->type_name.c_str();
    info.kind = kind_of(*grid);
    info.grid_class = class_of(*grid);
    info.vector_type = vector_type_of(*grid);
    info.vector_type_declared =
        grid->getMetadata<openvdb::StringMetadata>(openvdb::GridBase::META_VECTOR_TYPE) ? 1 : 0;
    describe_transform(*grid, info);
    describe_background(grid, info);
    describe_activity(*grid, info);
    info.record_ = in.get();
    return in;
}

void vw::load_nanovdb(InputGrid &in) {
    if (in.nano.data()) return;
    if (in.released) OPENVDB_THROW(openvdb::RuntimeError, "its data was released after the warp");
    if (in.info.kind == VW_GRID_OTHER)
        OPENVDB_THROW(openvdb::TypeError, "only float and vec3f grids are sampled");
    if (!in.info.linear_transform)
        OPENVDB_THROW(openvdb::ValueError, "a frustum (non-linear) transform");
    NanoHandle nano = vw::to_nanovdb(in.grid);
    /* A tree shared by several grids (instancing) is kept so it is written once. The
     * pointer returned by value is one owner, the grid the other. */
    const long owners = in.grid->baseTreePtr().use_count();
    if (owners == 2) {
        /* its leaves kept for the output's (vw::LeafPool) */
        if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(in.grid))
            in.dropped_leaves.take_from(f->tree());
        else if (auto v = openvdb::GridBase::grid<openvdb::Vec3SGrid>(in.grid))
            in.dropped_leaves.take_from(v->tree());
        in.grid = in.grid->copyGridWithNewTree();
        in.tree_dropped = true;
    }
    in.nano = std::move(nano);
    in.info.nano_data = in.nano.data();
    in.info.nano_bytes = in.nano.size();
}

extern "C" int vw_grid_load(const vw_grid_info *info, char *err, size_t errlen) {
    if (!info || !info->record_) {
        vw::set_error(err, errlen, "vw_grid_load: no grid");
        return 1;
    }
    auto &in = *static_cast<vw::InputGrid *>(info->record_);
    try {
        std::lock_guard<std::mutex> lock(in.load_mutex);
        vw::load_nanovdb(in);
        return 0;
    } catch (...) {
        vw::set_error(err, errlen, "grid \"" + in.name + "\": " + vw::describe_current_exception());
        return 1;
    }
}

namespace {

int fail(char *err, size_t errlen, const std::string &path, const std::string &why) {
    vw::set_error(err, errlen, path + ": " + why);
    return 1;
}

/* Reads every grid of a file image (a mapped file or a caller's buffer): fully, so the
 * image may go once this returns. */
int open_image(const char *data, size_t size, const std::string &p, vw_file **out, char *err,
               size_t errlen) {
    if (size < 8 || !has_vdb_magic(data)) return fail(err, errlen, p, "not a VDB file");
    vw::ReadResult r;
    try {
        r = vw::read_vdb_image(data, size);
    } catch (...) {
        return fail(err, errlen, p, vw::describe_read_failure());
    }
    auto f = std::make_unique<vw_file>();
    f->path = p;
    f->file_meta = r.meta;
    f->compression = file_compression(*r.grids);
    for (const auto &g : *r.grids) {
        const std::string name = g->getName();
        try {
            f->grids.push_back(vw::make_input_grid(g));
        } catch (...) {
            return fail(err, errlen, p,
                        "grid \"" + name + "\": " + vw::describe_current_exception());
        }
    }
    *out = f.release();
    return 0;
}

} // namespace

extern "C" int vw_file_open(const char *path, vw_file **out, char *err, size_t errlen) {
    if (out) *out = nullptr;
    if (!path || !out) return fail(err, errlen, path ? path : "(null)", "invalid arguments");
    const std::string p(path);
    try {
        vw::ensure_initialized();
        FileImage image;
        const std::string why = image.map(p);
        if (!why.empty()) return fail(err, errlen, p, why);
        return open_image(image.data(), image.size(), p, out, err, errlen);
    } catch (...) {
        return fail(err, errlen, p, vw::describe_current_exception());
    }
}

extern "C" int vw_file_open_memory(const void *data, size_t size, const char *name, vw_file **out,
                                   char *err, size_t errlen) {
    if (out) *out = nullptr;
    const std::string p(name ? name : "memory");
    if ((!data && size) || !out) return fail(err, errlen, p, "invalid arguments");
    try {
        vw::ensure_initialized();
        return open_image(static_cast<const char *>(data), size, p, out, err, errlen);
    } catch (...) {
        return fail(err, errlen, p, vw::describe_current_exception());
    }
}

extern "C" int vw_file_grid_count(const vw_file *f) {
    return f ? int(f->grids.size()) : 0;
}

extern "C" const vw_grid_info *vw_file_grid(const vw_file *f, int index) {
    if (!f || index < 0 || size_t(index) >= f->grids.size()) return nullptr;
    return &f->grids[size_t(index)]->info;
}

extern "C" const char *vw_file_path(const vw_file *f) {
    return f ? f->path.c_str() : nullptr;
}

extern "C" void vw_file_close(vw_file *f) {
    delete f;
}
