/* vw_write.cpp - writing .vdb files atomically (temporary file + rename). */
#include "vw_internal.h"
#include "vw_parallel_buffers.h"

#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace {

/* Writes exactly what io::File::write writes (a seekable archive with grid offsets), but
 * to a stream we own, so that write errors such as ENOSPC are seen: io::File ignores the
 * state of its stream after writing. */
class SeekableWriter : public openvdb::io::Archive {
  public:
    void write_to(std::ostream &os, const openvdb::GridCPtrVec &grids,
                  const openvdb::MetaMap &meta) const {
        openvdb::io::Archive::write(os, grids, /*seekable=*/true, meta);
    }
};

/* ".<name>.vwtmp.<pid>.<n>" next to path, so that the final rename stays on one file
 * system. Long names are shortened to stay below NAME_MAX. */
std::string temporary_path_for(const std::string &path) {
    static std::atomic<unsigned> counter{0};
    const size_t slash = path.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
    if (base.size() > 160) base.resize(160);
    return dir + "." + base + ".vwtmp." + std::to_string(getpid()) + "." +
           std::to_string(counter.fetch_add(1));
}

std::string errno_text(int e, const char *fallback) {
    return e ? std::string(std::strerror(e)) : std::string(fallback);
}

/* Writes the archive into tmp; returns "" on success or the reason it failed. */
std::string write_file(const std::string &tmp, const openvdb::GridCPtrVec &grids,
                       const openvdb::MetaMap &meta, uint32_t compression) {
    std::ofstream os(tmp, std::ios_base::out | std::ios_base::binary | std::ios_base::trunc);
    if (!os) return "cannot create temporary file (" + errno_text(errno, "unknown error") + ")";
    SeekableWriter writer;
    writer.setCompression(compression);
    /* Once a write fails the stream stops making system calls, so errno still tells why
     * (e.g. ENOSPC) when we look afterwards. */
    errno = 0;
    try {
        writer.write_to(os, vw::with_parallel_buffers(grids), meta);
        if (os) os.flush();
    } catch (...) {
        return vw::describe_current_exception();
    }
    if (!os) return "write failed (" + errno_text(errno, "I/O error") + ")";
    errno = 0;
    os.close();
    if (!os) return "write failed (" + errno_text(errno, "I/O error") + ")";
    return "";
}

/* A file replaced by the rename keeps its permission bits. */
void copy_mode(const std::string &from, const std::string &to) {
    struct stat st;
    if (stat(from.c_str(), &st) == 0 && S_ISREG(st.st_mode)) chmod(to.c_str(), st.st_mode & 07777);
}

} // namespace

namespace vw {

uint32_t default_compression() {
    return SeekableWriter().compression();
}

int write_grids_atomic(const char *path, const openvdb::GridCPtrVec &grids,
                       const openvdb::MetaMap &file_meta, uint32_t compression, char *err,
                       size_t errlen) {
    if (!path || !*path) {
        set_error(err, errlen, "no output path given");
        return 1;
    }
    const std::string target(path);
    if (target.back() == '/') {
        set_error(err, errlen, target + ": is a directory");
        return 1;
    }
    std::string why;
    std::string tmp;
    int slot = -1;
    try {
        ensure_initialized();
        tmp = temporary_path_for(target);
        slot = register_temporary(tmp);
        why = write_file(tmp, grids, file_meta, compression);
        if (why.empty()) {
            copy_mode(target, tmp);
            if (std::rename(tmp.c_str(), target.c_str()) != 0) {
                why = "cannot replace the file (" + errno_text(errno, "rename failed") + ")";
            }
        }
    } catch (...) {
        why = describe_current_exception();
    }
    if (!why.empty() && !tmp.empty()) unlink(tmp.c_str());
    unregister_temporary(slot);
    if (why.empty()) return 0;
    set_error(err, errlen, target + ": " + why);
    return 1;
}

} // namespace vw

openvdb::GridBase::ConstPtr vw::unchanged_grid(const vw::InputGrid &in) {
    if (!in.tree_dropped) return in.grid;
    if (!in.nano.data()) { /* vw_file_release_grid_data */
        OPENVDB_THROW(openvdb::RuntimeError,
                      "grid \"" + in.name + "\": its data was released after the warp");
    }
    openvdb::GridBase::Ptr g = in.grid->copyGrid();
    g->setTree(vw::tree_from_nanovdb(in.nano));
    return g;
}

namespace {

/* Maps each input grid to the output grid replacing it (or null); "" if consistent. */
std::string match_outputs(const vw_file *in, vw_out_grid *const *outs, int n_outs,
                          std::vector<const vw_out_grid *> &by_index) {
    by_index.assign(in->grids.size(), nullptr);
    for (int k = 0; k < n_outs; ++k) {
        const vw_out_grid *o = outs[k];
        if (!o) return "output grid " + std::to_string(k) + " is missing";
        if (o->owner != in || o->index < 0 || size_t(o->index) >= by_index.size()) {
            return "output grid " + std::to_string(k) + " does not belong to " + in->path;
        }
        if (by_index[size_t(o->index)]) {
            return "two output grids replace grid " + std::to_string(o->index);
        }
        by_index[size_t(o->index)] = o;
    }
    return "";
}

} // namespace

extern "C" int vw_file_write(const char *path, const vw_file *in, vw_out_grid *const *outs,
                             int n_outs, char *err, size_t errlen) {
    const std::string target = path ? path : "(null)";
    if (!path || !in || n_outs < 0 || (n_outs > 0 && !outs)) {
        vw::set_error(err, errlen, target + ": invalid arguments");
        return 1;
    }
    try {
        std::vector<const vw_out_grid *> by_index;
        const std::string why = match_outputs(in, outs, n_outs, by_index);
        if (!why.empty()) {
            vw::set_error(err, errlen, target + ": " + why);
            return 1;
        }
        openvdb::GridCPtrVec grids;
        for (size_t i = 0; i < in->grids.size(); ++i) {
            if (by_index[i]) {
                grids.push_back(by_index[i]->base());
            } else {
                grids.push_back(vw::unchanged_grid(*in->grids[i]));
            }
        }
        const openvdb::MetaMap empty;
        return vw::write_grids_atomic(path, grids, in->file_meta ? *in->file_meta : empty,
                                      in->compression, err, errlen);
    } catch (...) {
        vw::set_error(err, errlen, target + ": " + vw::describe_current_exception());
        return 1;
    }
}
