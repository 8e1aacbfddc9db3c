/* vw_bricks.cpp - a warp split into bricks: writing one part, merging the parts.
 *
 * A part is an ordinary .vdb file holding every grid of the output, in order:
 *   - a warped grid holds the leaves and tiles of its brick exactly as the engine made
 *     them, unfinished (no pruning, no level-set rebuild: those look at the whole grid),
 *     with grid metadata "voxwarp_brick_finish" (bit 0 prune, bit 1 make the level set's band
 *     again, bit 2 a level set kept as a plain grid, bit 3 that through a mesh rather than
 *     by renormalisation);
 *   - a grid copied through is whole in part 1 and an empty shell in the other parts.
 * Every grid is written losslessly (no half floats, no active-mask compression), its own
 * half-float flag kept in "voxwarp_brick_half"; the file metadata gains "voxwarp_brick"
 * ("K/N"), "voxwarp_brick_compression" (the input's compression flags) and
 * "voxwarp_brick_run" (the warp's fingerprint: the bricks of one warp share it).
 * The merge moves the leaves and tiles of parts 2..N into part 1's trees (the bricks do not
 * overlap: they are whole blocks of the engine), finishes each warped grid as the unsplit
 * warp would, restores the metadata and writes with the input's compression: the file the
 * unsplit warp writes. */
#include "vw_internal.h"

#include <openvdb/io/Stream.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>

namespace {

const char *const kBrick = "voxwarp_brick";
const char *const kCompression = "voxwarp_brick_compression";
const char *const kFinish = "voxwarp_brick_finish";
const char *const kHalf = "voxwarp_brick_half";
const char *const kRun = "voxwarp_brick_run";

uint32_t lossless_compression() {
    return openvdb::io::Archive::hasBloscCompression() ? openvdb::io::COMPRESS_BLOSC
                                                       : openvdb::io::COMPRESS_ZIP;
}

/* A copy of g sharing its tree, marked for the part file. */
openvdb::GridBase::Ptr part_grid(const openvdb::GridBase::ConstPtr &g, int finish) {
    openvdb::GridBase::Ptr c = std::const_pointer_cast<openvdb::GridBase>(g)->copyGrid();
    /* -1: the grid had no half-float metadata at all (the merge leaves none) */
    const bool has_half = bool((*g)[openvdb::GridBase::META_SAVE_HALF_FLOAT]);
    c->insertMeta(kHalf, openvdb::Int32Metadata(has_half ? int(g->saveFloatAsHalf()) : -1));
    c->setSaveFloatAsHalf(false);
    if (finish >= 0) c->insertMeta(kFinish, openvdb::Int32Metadata(finish));
    return c;
}

struct Part {
    std::string path, run;
    int index = 0, count = 0;
    openvdb::GridPtrVecPtr grids;
    openvdb::MetaMap::Ptr meta;
};

/* "" or why the part cannot be read; code 2 for a file that is not a part. */
std::string read_part(const std::string &path, Part &part, int &code) {
    code = 1;
    std::ifstream is(path, std::ios_base::binary);
    if (!is) return "cannot open (" + std::string(std::strerror(errno)) + ")";
    std::vector<char> image((std::istreambuf_iterator<char>(is)), std::istreambuf_iterator<char>());
    if (is.bad()) return "read failed";
    static const unsigned char magic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0};
    if (image.size() < 8 || std::memcmp(image.data(), magic, 8) != 0) return "not a VDB file";
    try {
        vw::ReadResult r = vw::read_vdb_image(image.data(), image.size());
        part.grids = r.grids;
        part.meta = r.meta;
    } catch (...) {
        return vw::describe_read_failure();
    }
    code = 2;
    auto tag = part.meta->getMetadata<openvdb::StringMetadata>(kBrick);
    char extra = 0;
    if (!tag) return "not a brick of a split warp (voxwarp warp --brick K/N writes them)";
    if (std::sscanf(tag->value().c_str(), "%d/%d%c", &part.index, &part.count, &extra) != 2 ||
        part.count < 1 || part.index < 1 || part.index > part.count)
        return "bad voxwarp_brick metadata \"" + tag->value() + "\"";
    part.path = path;
    auto run = part.meta->getMetadata<openvdb::StringMetadata>(kRun);
    part.run = run ? run->value() : "";
    return "";
}

/* Moves every leaf and active tile of src into dst (src is left without them). */
template <typename TreeT> void move_into(TreeT &dst, TreeT &src) {
    std::vector<typename TreeT::LeafNodeType *> leaves;
    src.stealNodes(leaves);
    for (auto *leaf : leaves)
        dst.addLeaf(leaf);
    for (auto it = src.cbeginValueOn(); it; ++it)
        dst.addTile(it.getLevel(), it.getCoord(), it.getValue(), true);
}

std::string join_grid(const openvdb::GridBase::Ptr &dst, const openvdb::GridBase::Ptr &src) {
    if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(dst)) {
        auto s = openvdb::GridBase::grid<openvdb::FloatGrid>(src);
        if (!s) return "grid types differ";
        move_into(f->tree(), s->tree());
    } else if (auto v = openvdb::GridBase::grid<openvdb::Vec3SGrid>(dst)) {
        auto s = openvdb::GridBase::grid<openvdb::Vec3SGrid>(src);
        if (!s) return "grid types differ";
        move_into(v->tree(), s->tree());
    } else {
        return "a warped grid that is neither float nor vec3";
    }
    return "";
}

/* Prunes or renormalises/rebuilds the joined grid as vw_warp_file finishes an unsplit one. */
std::string finish_grid(const openvdb::GridBase::Ptr &g, int finish) {
    vw_out_grid out;
    out.fgrid = openvdb::GridBase::grid<openvdb::FloatGrid>(g);
    if (!out.fgrid) out.vgrid = openvdb::GridBase::grid<openvdb::Vec3SGrid>(g);
    if (out.fgrid) out.half_width = double(out.fgrid->background()) / g->voxelSize()[0];
    vw_finish_opts fo = {finish & 1, (finish >> 1) & 1, (finish >> 2) & 1,
                         (finish >> 3) & 1 ? VW_LEVELSET_REBUILD : VW_LEVELSET_RENORMALIZE};
    char msg[512];
    if (vw_out_grid_finish(&out, &fo, msg, sizeof msg)) return msg;
    return "";
}

int fail(char *err, size_t errlen, int code, const std::string &msg) {
    vw::set_error(err, errlen, msg);
    return code;
}

} // namespace

extern "C" int vw_file_write_brick(const char *path, const vw_file *in, vw_out_grid *const *outs,
                                   const vw_finish_opts *finish, int n_outs, int brick_index,
                                   int brick_count, uint64_t fingerprint, char *err,
                                   size_t errlen) {
    const std::string target = path ? path : "(null)";
    if (!path || !in || n_outs < 0 || (n_outs > 0 && (!outs || !finish)) || brick_count < 1 ||
        brick_index < 1 || brick_index > brick_count)
        return fail(err, errlen, 1, target + ": invalid arguments");
    try {
        std::vector<int> out_of(in->grids.size(), -1);
        for (int k = 0; k < n_outs; ++k) {
            if (!outs[k] || outs[k]->owner != in || outs[k]->index < 0 ||
                size_t(outs[k]->index) >= out_of.size())
                return fail(err, errlen, 1,
                            target + ": output grid " + std::to_string(k) + " does not belong to " +
                                in->path);
            out_of[size_t(outs[k]->index)] = k;
        }
        openvdb::GridCPtrVec grids;
        for (size_t i = 0; i < in->grids.size(); ++i) {
            const int k = out_of[i];
            if (k >= 0) {
                const int bits = (finish[k].prune ? 1 : 0) | (finish[k].rebuild_levelset ? 2 : 0) |
                                 (finish[k].plain ? 4 : 0) |
                                 (finish[k].levelset_method == VW_LEVELSET_REBUILD ? 8 : 0);
                grids.push_back(part_grid(outs[k]->base(), bits));
            } else if (brick_index == 1) {
                grids.push_back(part_grid(vw::unchanged_grid(*in->grids[i]), -1));
            } else {
                grids.push_back(part_grid(in->grids[i]->grid->copyGridWithNewTree(), -1));
            }
        }
        openvdb::MetaMap meta = in->file_meta ? *in->file_meta->deepCopyMeta() : openvdb::MetaMap();
        meta.insertMeta(kBrick, openvdb::StringMetadata(std::to_string(brick_index) + "/" +
                                                        std::to_string(brick_count)));
        meta.insertMeta(kCompression, openvdb::Int32Metadata(int32_t(in->compression)));
        char run[32];
        std::snprintf(run, sizeof run, "%016llx", (unsigned long long)fingerprint);
        meta.insertMeta(kRun, openvdb::StringMetadata(run));
        return vw::write_grids_atomic(path, grids, meta, lossless_compression(), err, errlen);
    } catch (...) {
        return fail(err, errlen, 1, target + ": " + vw::describe_current_exception());
    }
}

extern "C" int vw_bricks_merge(const char *out_path, const char *const *part_paths, int n_parts,
                               char *err, size_t errlen) {
    const std::string target = out_path ? out_path : "(null)";
    if (!out_path || !part_paths || n_parts < 1)
        return fail(err, errlen, 2, "merge: no parts given");
    try {
        vw::ensure_initialized();
        std::vector<Part> parts(static_cast<size_t>(n_parts));
        std::map<int, size_t> by_index;
        for (size_t p = 0; p < parts.size(); ++p) {
            const std::string path = part_paths[p] ? part_paths[p] : "(null)";
            int code = 1;
            const std::string why = read_part(path, parts[p], code);
            if (!why.empty()) return fail(err, errlen, code == 2 ? 2 : 3, path + ": " + why);
            const Part &q = parts[p];
            if (q.count != parts[0].count)
                return fail(err, errlen, 2,
                            path + ": brick " + std::to_string(q.index) + "/" +
                                std::to_string(q.count) + ", but " + parts[0].path +
                                " is a brick of " + std::to_string(parts[0].count));
            if (q.run != parts[0].run)
                return fail(err, errlen, 2,
                            path + ": a brick of another warp than " + parts[0].path +
                                " (parts of different warps: scene, options or input differ)");
            auto seen = by_index.find(q.index);
            if (seen != by_index.end())
                return fail(err, errlen, 2,
                            path + " and " + parts[seen->second].path + " are both brick " +
                                std::to_string(q.index) + "/" + std::to_string(q.count));
            by_index[q.index] = p;
        }
        const int count = parts[0].count;
        for (int k = 1; k <= count; ++k)
            if (!by_index.count(k))
                return fail(err, errlen, 2,
                            "merge: brick " + std::to_string(k) + "/" + std::to_string(count) +
                                " is missing (" + std::to_string(n_parts) + " of " +
                                std::to_string(count) + " parts given)");
        Part &base = parts[by_index[1]];
        const size_t n_grids = base.grids->size();
        for (const Part &q : parts) {
            if (q.grids->size() != n_grids)
                return fail(err, errlen, 2,
                            q.path + ": " + std::to_string(q.grids->size()) + " grids, " +
                                base.path + " has " + std::to_string(n_grids) +
                                " (parts of different warps?)");
            for (size_t i = 0; i < n_grids; ++i) {
                const auto &a = (*base.grids)[i], &b = (*q.grids)[i];
                if (a->getName() != b->getName() || a->type() != b->type() ||
                    a->constTransform() != b->constTransform() ||
                    bool(a->getMetadata<openvdb::Int32Metadata>(kFinish)) !=
                        bool(b->getMetadata<openvdb::Int32Metadata>(kFinish)))
                    return fail(err, errlen, 2,
                                q.path + ": grid " + std::to_string(i) + " (\"" + b->getName() +
                                    "\") does not match grid \"" + a->getName() + "\" of " +
                                    base.path + " (parts of different warps?)");
            }
        }
        openvdb::GridCPtrVec grids;
        for (size_t i = 0; i < n_grids; ++i) {
            const openvdb::GridBase::Ptr g = (*base.grids)[i];
            auto finish = g->getMetadata<openvdb::Int32Metadata>(kFinish);
            if (finish) {
                for (Part &q : parts) {
                    if (&q == &base) continue;
                    const std::string why = join_grid(g, (*q.grids)[i]);
                    if (!why.empty())
                        return fail(err, errlen, 2,
                                    q.path + ": grid \"" + g->getName() + "\": " + why);
                }
                const int bits = finish->value();
                g->removeMeta(kFinish);
                const std::string why = finish_grid(g, bits);
                if (!why.empty())
                    return fail(err, errlen, 1, target + ": grid \"" + g->getName() + "\": " + why);
            }
            auto half = g->getMetadata<openvdb::Int32Metadata>(kHalf);
            if (half && half->value() >= 0)
                g->setSaveFloatAsHalf(half->value() != 0);
            else
                g->removeMeta(openvdb::GridBase::META_SAVE_HALF_FLOAT);
            g->removeMeta(kHalf);
            grids.push_back(g);
        }
        auto compression = base.meta->getMetadata<openvdb::Int32Metadata>(kCompression);
        const uint32_t flags =
            compression ? uint32_t(compression->value()) : vw::default_compression();
        base.meta->removeMeta(kBrick);
        base.meta->removeMeta(kCompression);
        base.meta->removeMeta(kRun);
        return vw::write_grids_atomic(out_path, grids, *base.meta, flags, err, errlen);
    } catch (...) {
        return fail(err, errlen, 1, target + ": " + vw::describe_current_exception());
    }
}
