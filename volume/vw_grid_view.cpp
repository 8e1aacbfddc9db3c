/* vw_grid_view.cpp - output grids seen from the input side (morph blends warped grids in
 * memory), and output grids on a transform of the caller's choice (--voxel-size, --like). */
#include "vw_internal.h"

#include <cmath>

struct vw_grid_view {
    std::unique_ptr<vw::InputGrid> grid;
};

extern "C" vw_grid_view *vw_grid_view_new(const vw_out_grid *g, char *err, size_t errlen) {
    if (!g || !g->base()) {
        vw::set_error(err, errlen, "vw_grid_view_new: no grid");
        return nullptr;
    }
    try {
        auto v = std::make_unique<vw_grid_view>();
        v->grid = vw::make_input_grid(g->base());
        vw::load_nanovdb(*v->grid); /* a view exists to be sampled */
        /* the view reads only the NanoVDB copy: keep no second owner of the tree */
        v->grid->grid = v->grid->grid->copyGridWithNewTree();
        v->grid->tree_dropped = true;
        return v.release();
    } catch (...) {
        vw::set_error(err, errlen, vw::describe_current_exception());
        return nullptr;
    }
}

extern "C" const vw_grid_info *vw_grid_view_info(const vw_grid_view *v) {
    return v ? &v->grid->info : nullptr;
}

extern "C" void vw_grid_view_free(vw_grid_view *v) {
    delete v;
}

extern "C" int vw_out_grid_set_transform(vw_out_grid *g, const double index_to_world[3][4],
                                         char *err, size_t errlen) {
    if (!g || !g->base() || !index_to_world) {
        vw::set_error(err, errlen, "vw_out_grid_set_transform: invalid arguments");
        return 1;
    }
    try {
        /* OpenVDB's matrices act on row vectors: the transpose of world = M [i j k 1] */
        openvdb::math::Mat4d m = openvdb::math::Mat4d::identity();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
                m(c, r) = index_to_world[r][c];
        auto xf = openvdb::math::Transform::createLinearTransform(m);
        const double det = m.getMat3().det();
        if (!(std::fabs(det) > 0.0) || !std::isfinite(det)) {
            vw::set_error(err, errlen, "the output transform is singular");
            return 1;
        }
        g->base()->setTransform(xf);
        /* a level set's background is its band's half width in world units */
        if (g->fgrid && g->fgrid->getGridClass() == openvdb::GRID_LEVEL_SET && g->half_width > 0) {
            const float bg = float(g->half_width * std::cbrt(std::fabs(det)));
            g->fgrid->tree().root().setBackground(bg, false);
            g->background[0] = bg;
        }
        return 0;
    } catch (...) {
        vw::set_error(err, errlen, vw::describe_current_exception());
        return 1;
    }
}
