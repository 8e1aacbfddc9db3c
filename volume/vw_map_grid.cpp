/* vw_map_grid.cpp - grids that replace no input grid: the displacement maps written by
 * `voxwarp map` (a vec3 grid per group of input grids), and files holding only them. */
#include "vw_internal.h"

extern "C" vw_out_grid *vw_out_grid_create_vec3(const vw_file *in, int like_index, const char *name,
                                                vw_vector_type vector_type,
                                                const char *const *meta_keys,
                                                const char *const *meta_values, int meta_count) {
    const vw_grid_info *like = vw_file_grid(in, like_index);
    if (!like || like->kind == VW_GRID_OTHER || !name || !*name || meta_count < 0) return nullptr;
    try {
        const vw::InputGrid &src = *in->grids[size_t(like_index)];
        auto g = std::make_unique<vw_out_grid>();
        g->owner = in;
        g->index = -1; /* a new grid */
        g->kind = VW_GRID_VEC3F;
        g->vgrid = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
        g->vgrid->setTransform(src.grid->transform().copy());
        g->vgrid->setName(name);
        g->vgrid->setGridClass(openvdb::GRID_UNKNOWN);
        g->vgrid->setVectorType(static_cast<openvdb::VecType>(vector_type));
        for (int k = 0; k < meta_count; ++k)
            g->vgrid->insertMeta(meta_keys[k], openvdb::StringMetadata(meta_values[k]));
        return g.release();
    } catch (...) {
        return nullptr;
    }
}

extern "C" int vw_file_write_only(const char *path, const vw_file *in, vw_out_grid *const *outs,
                                  int n_outs, char *err, size_t errlen) {
    const std::string target = path ? path : "(null)";
    if (!path || !in || n_outs <= 0 || !outs) {
        vw::set_error(err, errlen, target + ": invalid arguments");
        return 1;
    }
    try {
        openvdb::GridCPtrVec grids;
        for (int k = 0; k < n_outs; ++k) {
            if (!outs[k] || outs[k]->owner != in) {
                vw::set_error(err, errlen,
                              target + ": output grid " + std::to_string(k) +
                                  " does not belong to " + in->path);
                return 1;
            }
            grids.push_back(outs[k]->base());
        }
        const openvdb::MetaMap empty;
        return vw::write_grids_atomic(path, grids, in->file_meta ? *in->file_meta : empty,
                                      in->compression, err, errlen);
    } catch (...) {
        vw::set_error(err, errlen, target + ": " + vw::describe_current_exception());
        return 1;
    }
}
