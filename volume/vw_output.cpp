/* vw_output.cpp - output grids: leaves filled by the engine, pruning; level sets finished
 * by vw_levelset_finish.cpp. */
#include "vw_internal.h"

#include <openvdb/tools/ChangeBackground.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>

#include <type_traits>

static_assert(sizeof(openvdb::Vec3s) == 3 * sizeof(float) &&
                  std::is_standard_layout<openvdb::Vec3s>::value,
              "Vec3s must be three contiguous floats");
static_assert(vw::FloatLeaf::SIZE == 512 && vw::FloatLeaf::NodeMaskType::WORD_COUNT == 8,
              "leaf layout must match vw_volume.h");

namespace {

bool is_level_set(const openvdb::GridBase &g) {
    return g.getGridClass() == openvdb::GRID_LEVEL_SET;
}

/* Level sets: inactive nodes become +-background tiles by sign. Fog volumes: inactive
 * nodes become background tiles, then constant leaves become tiles. Anything else only
 * gets the lossless merge of constant nodes, since its inactive values may matter. */
template <typename GridT> void prune_grid(GridT &grid) {
    auto &tree = grid.tree();
    if constexpr (std::is_same<GridT, openvdb::FloatGrid>::value) {
        /* a "level set" with background <= 0 (Mantaflow's phi_inflow) has no outside
         * distance to flood fill with: only the lossless merge below */
        if (is_level_set(grid) && grid.background() > 0.0f) {
            /* the engine wrote only leaves: the inside needs its negative tiles */
            openvdb::tools::signedFloodFill(tree);
            openvdb::tools::pruneLevelSet(tree);
            return;
        }
    }
    if (grid.getGridClass() == openvdb::GRID_FOG_VOLUME) openvdb::tools::pruneInactive(tree);
    openvdb::tools::prune(tree);
}

void finish_grid(vw_out_grid &g, const vw_finish_opts &opts) {
    if (opts.plain) {
        if (g.fgrid) openvdb::tools::prune(g.fgrid->tree());
        if (g.vgrid) openvdb::tools::prune(g.vgrid->tree());
    } else if (g.fgrid && opts.rebuild_levelset && is_level_set(*g.fgrid)) {
        vw::finish_level_set(*g.fgrid, g.half_width, opts.levelset_method);
    } else if (opts.prune) {
        if (g.fgrid) prune_grid(*g.fgrid);
        if (g.vgrid) prune_grid(*g.vgrid);
    }
}

/* The dropped input leaves an output grid's leaves may reuse: its input grid's, none for a
 * grid that replaces no input grid (a displacement map, index -1). */
vw::LeafPool *reusable_leaves(const vw_out_grid &g) {
    if (!g.owner || g.index < 0 || size_t(g.index) >= g.owner->grids.size()) return nullptr;
    return &g.owner->grids[size_t(g.index)]->dropped_leaves;
}

/* A leaf at xyz, all inactive, every value bg: `reused` (a dropped input leaf,
 * vw::LeafPool) made so, or a new one. */
template <typename LeafT>
LeafT *reset_leaf(LeafT *reused, const openvdb::Coord &xyz, const typename LeafT::ValueType &bg) {
    if (!reused) return new LeafT(xyz, bg, false);
    reused->setOrigin(xyz);
    reused->setValuesOff();
    reused->setTransientData(0);
    reused->buffer().allocate(); /* (it is: the leaf was read) */
    reused->buffer().fill(bg);
    return reused;
}

} // namespace

extern "C" vw_out_grid *vw_out_grid_create(const vw_file *in, int index) {
    const vw_grid_info *info = vw_file_grid(in, index);
    if (!info || info->kind == VW_GRID_OTHER) return nullptr;
    try {
        const vw::InputGrid &src = *in->grids[size_t(index)];
        auto g = std::make_unique<vw_out_grid>();
        g->owner = in;
        g->index = index;
        g->kind = info->kind;
        g->half_width = info->half_width;
        for (int i = 0; i < 3; ++i)
            g->background[i] = info->background[i];
        /* Metadata and transform copied, empty tree with the input's background. */
        openvdb::GridBase::Ptr shell = src.grid->copyGridWithNewTree();
        if (info->kind == VW_GRID_FLOAT) {
            g->fgrid = openvdb::gridPtrCast<openvdb::FloatGrid>(shell);
        } else {
            g->vgrid = openvdb::gridPtrCast<openvdb::Vec3SGrid>(shell);
        }
        if (!g->base()) return nullptr;
        return g.release();
    } catch (...) {
        return nullptr;
    }
}

extern "C" vw_out_grid *vw_out_grid_copy_input(const vw_file *in, int index) {
    vw_out_grid *g = vw_out_grid_create(in, index);
    if (!g) return nullptr;
    try {
        const openvdb::GridBase::ConstPtr src = vw::unchanged_grid(*in->grids[size_t(index)]);
        g->base()->setTree(src->constBaseTree().copy());
        return g;
    } catch (...) {
        delete g;
        return nullptr;
    }
}

extern "C" vw_leaf *vw_leaf_new(vw_out_grid *g, const int32_t origin[3], float **values) {
    if (values) *values = nullptr;
    if (!g || !origin || !values) return nullptr;
    for (int i = 0; i < 3; ++i) {
        if (origin[i] & 7) return nullptr; /* not a leaf origin */
    }
    const openvdb::Coord xyz(origin[0], origin[1], origin[2]);
    try {
        auto leaf = std::make_unique<vw_leaf>();
        vw::LeafPool *pool = reusable_leaves(*g);
        if (g->fgrid) {
            leaf->fleaf = reset_leaf(pool ? pool->pop_float() : nullptr, xyz, g->background[0]);
            *values = leaf->fleaf->buffer().data();
        } else {
            const openvdb::Vec3s bg(g->background[0], g->background[1], g->background[2]);
            leaf->vleaf = reset_leaf(pool ? pool->pop_vec3() : nullptr, xyz, bg);
            *values = reinterpret_cast<float *>(leaf->vleaf->buffer().data());
        }
        return leaf.release();
    } catch (...) {
        *values = nullptr;
        return nullptr;
    }
}

extern "C" void vw_leaf_set_mask(vw_leaf *leaf, const uint64_t mask[8]) {
    if (!leaf || !mask) return;
    vw::FloatLeaf::NodeMaskType m;
    for (openvdb::Index i = 0; i < 8; ++i)
        m.getWord<openvdb::Index64>(i) = mask[i];
    if (leaf->fleaf) leaf->fleaf->setValueMask(m);
    if (leaf->vleaf) leaf->vleaf->setValueMask(m);
}

extern "C" void vw_leaf_free(vw_leaf *leaf) {
    delete leaf;
}

extern "C" void vw_out_grid_add_leaf(vw_out_grid *g, vw_leaf *leaf) {
    if (!leaf) return;
    if (g) {
        try {
            /* addLeaf replaces any leaf or tile already at that origin. */
            if (g->fgrid && leaf->fleaf) {
                g->fgrid->tree().addLeaf(leaf->fleaf);
                leaf->fleaf = nullptr;
            } else if (g->vgrid && leaf->vleaf) {
                g->vgrid->tree().addLeaf(leaf->vleaf);
                leaf->vleaf = nullptr;
            } else {
                g->add_failed = true;
            }
        } catch (...) {
            g->add_failed = true;
        }
    }
    delete leaf; /* frees the node too if it was not moved into the tree */
}

extern "C" void vw_out_grid_add_tile(vw_out_grid *g, const int32_t origin[3], const float *value) {
    if (!g || !origin || !value) return;
    const openvdb::Coord xyz(origin[0], origin[1], origin[2]);
    try {
        /* level 1: a tile in the lowest internal node, the size of one leaf */
        if (g->fgrid)
            g->fgrid->tree().addTile(1, xyz, value[0], true);
        else if (g->vgrid)
            g->vgrid->tree().addTile(1, xyz, openvdb::Vec3s(value[0], value[1], value[2]), true);
    } catch (...) {
        g->add_failed = true;
    }
}

extern "C" int vw_out_grid_finish(vw_out_grid *g, const vw_finish_opts *opts, char *err,
                                  size_t errlen) {
    if (!g || !opts) {
        vw::set_error(err, errlen, "vw_out_grid_finish: invalid arguments");
        return 1;
    }
    /* The caller names the grid; the message says what went wrong. */
    if (g->add_failed) {
        vw::set_error(err, errlen,
                      "a leaf could not be added (out of memory, or a leaf of another grid type)");
        return 1;
    }
    const bool rebuild =
        opts->rebuild_levelset && !opts->plain && g->fgrid && is_level_set(*g->fgrid);
    try {
        finish_grid(*g, *opts);
        return 0;
    } catch (...) {
        const std::string what = vw::describe_current_exception();
        vw::set_error(err, errlen,
                      !rebuild ? what
                      : opts->levelset_method == VW_LEVELSET_REBUILD
                          ? "level-set rebuild failed: " + what
                          : "level-set renormalisation failed: " + what);
        return 1;
    }
}

extern "C" uint64_t vw_out_grid_active_voxels(const vw_out_grid *g) {
    return g ? g->base()->activeVoxelCount() : 0;
}

extern "C" int vw_out_grid_active_bbox(const vw_out_grid *g, vw_ibox *box) {
    if (!g || !box || g->base()->activeVoxelCount() == 0) return 0;
    const openvdb::CoordBBox b = g->base()->evalActiveVoxelBoundingBox();
    for (int i = 0; i < 3; ++i)
        box->min[i] = b.min()[i], box->max[i] = b.max()[i];
    return 1;
}

extern "C" uint64_t vw_out_grid_memory_bytes(const vw_out_grid *g) {
    return g ? g->base()->baseTree().memUsage() : 0;
}

extern "C" void vw_out_grid_free(vw_out_grid *g) {
    delete g;
}

extern "C" int vw_out_grid_index(const vw_out_grid *g) {
    return g ? g->index : -1;
}
