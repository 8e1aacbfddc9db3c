/* Public API: volumes opened from files or memory, and the volumes warps make. */
#include "lib/api_internal.h"

#include <stdlib.h>
#include <string.h>

static voxwarp_result_t vw__wrap(vw_file *f, voxwarp_volume_t *volume) {
    voxwarp_volume_t v = calloc(1, sizeof *v);
    if (!v) {
        vw_file_close(f);
        return vw_api_failf(VOXWARP_ERR_OUT_OF_MEMORY, "out of memory opening a volume");
    }
    atomic_init(&v->refs, 1);
    v->file = f;
    *volume = v;
    return VOXWARP_OK;
}

voxwarp_result_t voxwarp_volume_open(const char *path, voxwarp_volume_t *volume) {
    if (volume) *volume = NULL;
    if (!path || !volume)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "voxwarp_volume_open: no %s given",
                            path ? "handle" : "path");
    vw_file *f = NULL;
    vw_error err = {0};
    if (vw_file_open(path, &f, err.message, sizeof err.message))
        return vw_api_fail(VOXWARP_ERR_READ, &err);
    return vw__wrap(f, volume);
}

voxwarp_result_t voxwarp_volume_open_memory(const void *data, size_t size, const char *name,
                                            voxwarp_volume_t *volume) {
    if (volume) *volume = NULL;
    if ((!data && size) || !volume)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "voxwarp_volume_open_memory: no %s given",
                            volume ? "data" : "handle");
    vw_file *f = NULL;
    vw_error err = {0};
    if (vw_file_open_memory(data, size, name ? name : "memory", &f, err.message,
                            sizeof err.message))
        return vw_api_fail(VOXWARP_ERR_READ, &err);
    return vw__wrap(f, volume);
}

static const vw_file *vw__file_of(voxwarp_volume_t v) {
    return v->file ? v->file : v->source->file;
}

int voxwarp_volume_grid_count(voxwarp_volume_t volume) {
    return volume ? vw_file_grid_count(vw__file_of(volume)) : 0;
}

static const vw_out_grid *vw__warped(voxwarp_volume_t v, int index) {
    for (int k = 0; !v->file && k < v->result.count; ++k)
        if (vw_out_grid_index(v->result.outs[k]) == index) return v->result.outs[k];
    return NULL;
}

voxwarp_result_t voxwarp_volume_grid_info(voxwarp_volume_t volume, int index,
                                          voxwarp_grid_info_t *info) {
    if (!volume || !info || info->struct_size < offsetof(voxwarp_grid_info_t, name))
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "voxwarp_volume_grid_info: %s",
                            !volume || !info
                                ? "no volume or info given"
                                : "info->struct_size is not set (sizeof(voxwarp_grid_info_t))");
    const vw_grid_info *g = vw_file_grid(vw__file_of(volume), index);
    if (!g)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "%s: no grid %d (the file has %d)",
                            vw_file_path(vw__file_of(volume)), index,
                            voxwarp_volume_grid_count(volume));
    voxwarp_grid_info_t full;
    memset(&full, 0, sizeof full);
    full.struct_size = info->struct_size;
    full.name = g->name;
    full.type_name = g->type_name;
    full.kind = (voxwarp_grid_kind_t)g->kind;
    full.grid_class = (voxwarp_grid_class_t)g->grid_class;
    full.active_voxels = g->active_voxels;
    full.empty = g->empty;
    for (int a = 0; a < 3; ++a) {
        full.active_min[a] = g->active_bbox.min[a];
        full.active_max[a] = g->active_bbox.max[a];
        full.voxel_size[a] = g->voxel_size[a];
    }
    memcpy(full.index_to_world, g->index_to_world, sizeof full.index_to_world);
    const vw_out_grid *out = vw__warped(volume, index);
    if (out) {
        vw_ibox box;
        full.active_voxels = vw_out_grid_active_voxels(out);
        full.empty = !vw_out_grid_active_bbox(out, &box);
        for (int a = 0; a < 3; ++a) {
            full.active_min[a] = full.empty ? 0 : box.min[a];
            full.active_max[a] = full.empty ? 0 : box.max[a];
        }
    }
    size_t n = info->struct_size < sizeof full ? info->struct_size : sizeof full;
    memcpy(info, &full, n);
    return VOXWARP_OK;
}

voxwarp_result_t voxwarp_volume_write(voxwarp_volume_t volume, const char *path) {
    if (!volume || !path)
        return vw_api_failf(VOXWARP_ERR_INVALID_ARGUMENT, "voxwarp_volume_write: no %s given",
                            path ? "volume" : "path");
    vw_error err = {0};
    if (vw_check_output_path(path, &err)) return vw_api_fail(VOXWARP_ERR_WRITE, &err);
    vw_warp_opts o = vw_warp_opts_default();
    o.brick_index = volume->brick_index;
    o.brick_count = volume->brick_count;
    vw_warp_result none = {0};
    const vw_warp_result *r = volume->file ? &none : &volume->result;
    voxwarp_result_t res = vw_pipeline_write(path, vw__file_of(volume), r, &o, &err);
    return res ? vw_api_fail(res, &err) : VOXWARP_OK;
}

void voxwarp_volume_close(voxwarp_volume_t volume) {
    if (!volume || atomic_fetch_sub(&volume->refs, 1) != 1) return;
    if (volume->file) vw_file_close(volume->file);
    vw_warp_result_free(&volume->result);
    voxwarp_volume_close(volume->source);
    free(volume);
}
