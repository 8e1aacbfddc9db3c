/* "type": "field" - a precomputed deformation (§7.1): D(y) = y + scale · v(y), with v a vec3
 * grid of world displacements sampled trilinearly (OpenVDB's BoxSampler), the grid that
 * `voxwarp map` writes (src/engine/displacement_map.h). Where the grid does not know v
 * (a stencil reaching beyond its leaves and active tiles) there is no preimage: those output
 * voxels stay background, as the warp the map was made from leaves them; "outside":
 * "identity" makes D the identity there instead (a map applied to content beyond it). Maps compose:
 * a map of a stack applied as a field equals the stack at the map's voxels, so it can be made once
 * and applied to many grids and frames; a velocity grid with "scale": dt advects by it.
 *
 * Defined inverse, one whole-set evaluate, no terms. near_sharp says yes everywhere: a
 * lookup costs about what the interpolant it would replace does, and a trilinear field's
 * kinks (its voxel faces, the edge of its active region) are exactly what the hierarchical
 * interpolation must not smooth over. */
#include "warps/warps.h"

#include "core/sampler.h"
#include "warps/json_read.h"
#include "vw_volume.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct vw__field {
    vw_file *file;
    const vw_grid_info *info;
    vw_nano_grid nano;
    double scale;
    int outside_identity; /* "outside": "identity" (else no preimage there) */
    double lo[3], hi[3];  /* world bbox of the active voxels, padded by a voxel */
    unsigned long id;     /* tells the threads' reader caches apart */
} vw__field;

static atomic_ulong vw__next_id = 1;

/* Each thread keeps one reader (its leaf cache) for the field it last sampled. */
static _Thread_local struct {
    unsigned long id;
    vw_nano_reader reader;
} vw__tl;

/* Is the map known over the trilinear stencil of x: are its 8 voxels in the map's leaves
 * or active tiles? `voxwarp map` stores the displacement at every voxel of its leaves,
 * active or not, so a stencil inside them interpolates the map's own D; beyond them the
 * grid holds only its background. */
static int vw__known(vw_nano_reader *r, const double x[3]) {
    int32_t b[3];
    int reach[3]; /* 1 where the upper layer weighs (x is not on the lattice plane) */
    for (int a = 0; a < 3; ++a) {
        double f = floor(x[a]);
        if (!(fabs(f) < 2e9)) return 0;
        b[a] = (int32_t)f;
        reach[a] = x[a] != f;
    }
    for (int c = 0; c < 8; ++c) {
        if (((c & 1) && !reach[0]) || ((c & 2) && !reach[1]) || ((c & 4) && !reach[2])) continue;
        int32_t i = b[0] + (c & 1), j = b[1] + ((c >> 1) & 1), k = b[2] + ((c >> 2) & 1);
        vw_nano_region *reg = vw_nano_slot(r, i, j, k);
        if (!vw_nano_region_contains(reg, i, j, k)) vw_nano_reader_lookup(r, reg, i, j, k);
        if (!reg->values && !reg->tile_active) return 0;
    }
    return 1;
}

/* Coordinates this close to the map's voxel lattice are put on it: at the voxels of the
 * grid a map was made on, y is a lattice point up to rounding, and so is D(y) wherever the
 * warp took it to one (a translation by whole voxels, a scale about a voxel): the float
 * rounding of v (about 6e-8 of |v|) must not make the sampler see a layer of zero weight
 * (contract: at an integer coordinate only floor(x) weighs). */
#define VW_FIELD_SNAP 1e-5

static int vw__snap(double x[3]) {
    int moved = 0;
    for (int a = 0; a < 3; ++a) {
        double r = nearbyint(x[a]);
        if (r != x[a] && fabs(x[a] - r) < VW_FIELD_SNAP) x[a] = r, moved = 1;
    }
    return moved;
}

static void vw__evaluate(const vw_fieldset *f, const double y[3], double out[3]) {
    const vw__field *d = f->self;
    if (vw__tl.id != d->id) {
        vw_nano_reader_init(&vw__tl.reader, &d->nano);
        vw__tl.id = d->id;
    }
    double x[3];
    float v[3];
    vw_mat34_apply(d->info->world_to_index, y, x);
    vw__snap(x);
    if (!vw__known(&vw__tl.reader, x)) { /* no preimage here (or "outside": "identity") */
        for (int a = 0; a < 3; ++a)
            out[a] = d->outside_identity ? y[a] : NAN;
        return;
    }
    vw_sample(&vw__tl.reader, VW_SAMPLER_LINEAR, x, v);
    for (int a = 0; a < 3; ++a)
        out[a] = y[a] + d->scale * (double)v[a];
    vw_mat34_apply(d->info->world_to_index, out, x);
    if (vw__snap(x)) vw_mat34_apply(d->info->index_to_world, x, out);
}

static int vw__near_sharp(const vw_fieldset *f, const double c[3], double r) {
    (void)f, (void)c, (void)r;
    return 1;
}

/* D is defined only inside the map's padded active box (and is the identity beyond it
 * with "outside": "identity"), so the points that reach [lo, hi] lie in that box, and in
 * [lo, hi] itself with the identity. */
static int vw__image_bounds(const vw_fieldset *f, const double lo[3], const double hi[3],
                            double out_lo[3], double out_hi[3]) {
    const vw__field *d = f->self;
    for (int a = 0; a < 3; ++a) {
        out_lo[a] = d->outside_identity ? fmin(lo[a], d->lo[a]) : d->lo[a];
        out_hi[a] = d->outside_identity ? fmax(hi[a], d->hi[a]) : d->hi[a];
    }
    return 0;
}

static const vw_fieldset_methods vw__methods = {
    .evaluate = vw__evaluate, .near_sharp = vw__near_sharp, .image_bounds = vw__image_bounds};

/* The grid "grid" names; else "displacement"; else the file's only vec3 grid. */
static int vw__choose_grid(const vw__field *d, const char *name, const char *path, const char *file,
                           vw_error *err) {
    int n = vw_file_grid_count(d->file), found = -1, vec3 = 0, named = -1;
    for (int k = 0; k < n; ++k) {
        const vw_grid_info *g = vw_file_grid(d->file, k);
        if (name && strcmp(g->name, name) == 0) found = k;
        if (g->kind != VW_GRID_VEC3F) continue;
        vec3++;
        if (strcmp(g->name, "displacement") == 0) named = k;
        if (!name && named < 0) found = k;
    }
    if (!name && named >= 0) found = named;
    char sub[300];
    if (name && found < 0)
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "grid"),
                            "%s has no grid named \"%s\"", file, name),
               -1;
    if (name && vw_file_grid(d->file, found)->kind != VW_GRID_VEC3F)
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "grid"),
                            "grid \"%s\" of %s is not a vec3 grid", name, file),
               -1;
    if (!name && vec3 == 0)
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "file"),
                            "%s has no vec3 grid (voxwarp map writes one)", file),
               -1;
    if (!name && vec3 > 1 && named < 0)
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "file"),
                            "%s has %d vec3 grids and none named \"displacement\"; say which "
                            "with \"grid\"",
                            file, vec3),
               -1;
    return found;
}

static void vw__free(void *params) {
    vw__field *d = params;
    if (!d) return;
    vw_file_close(d->file);
    free(d);
}

static int vw__parse(const json_t *json, const char *path, void **params, vw_error *err) {
    static const char *const keys[] = {"type", "file", "grid", "scale", "outside", "comment", NULL};
    static const char *const outside[] = {"empty", "identity", NULL};
    char sub[300], resolved[4096], msg[VW_ERROR_MAX];
    if (vw_json_check_keys(json, path, keys, err)) return 2;
    const json_t *file = json_object_get(json, "file"), *grid = json_object_get(json, "grid");
    if (!json_is_string(file) || !*json_string_value(file))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "file"),
                            file ? "expected a .vdb file name" : "missing (the map's .vdb file)");
    if (grid && (!json_is_string(grid) || !*json_string_value(grid)))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "grid"),
                            "expected a grid name");
    vw__field *d = calloc(1, sizeof *d);
    if (!d) return vw_fail(err, 1, "out of memory");
    double one = 1.0;
    if (vw_json_number_key(json, "scale", path, &one, &d->scale, err) ||
        vw_json_choice_key(json, "outside", path, outside, 0, &d->outside_identity, err)) {
        free(d);
        return 2;
    }
    vw_json_scene_relative(resolved, sizeof resolved, json_string_value(file));
    if (vw_file_open(resolved, &d->file, msg, sizeof msg)) {
        free(d);
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "file"), "%s", msg);
    }
    int k = vw__choose_grid(d, grid ? json_string_value(grid) : NULL, path, resolved, err);
    if (k < 0) {
        vw__free(d);
        return 2;
    }
    d->info = vw_file_grid(d->file, k);
    if (vw_grid_load(d->info, msg, sizeof msg) || /* refuses a frustum transform too */
        vw_nano_grid_init(&d->nano, d->info->nano_data, d->info->nano_bytes)) {
        vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "file"),
                     "grid \"%s\" of %s cannot be sampled (a frustum transform or "
                     "unreadable data)",
                     d->info->name, resolved);
        vw__free(d);
        return 2;
    }
    for (int a = 0; a < 3; ++a)
        d->lo[a] = INFINITY, d->hi[a] = -INFINITY;
    for (int c = 0; c < 8 && !d->info->empty; ++c) {
        double p[3], w[3];
        for (int a = 0; a < 3; ++a)
            p[a] = (c >> a) & 1 ? d->info->active_bbox.max[a] + 1.0
                                : d->info->active_bbox.min[a] - 1.0;
        vw_mat34_apply(d->info->index_to_world, p, w);
        for (int a = 0; a < 3; ++a)
            d->lo[a] = fmin(d->lo[a], w[a]), d->hi[a] = fmax(d->hi[a], w[a]);
    }
    d->id = atomic_fetch_add(&vw__next_id, 1);
    *params = d;
    return 0;
}

static int vw__construct(const void *params, const vw_construct_ctx *ctx, vw_fieldset *out,
                         vw_error *err) {
    (void)ctx, (void)err;
    *out = (vw_fieldset){.method = VW_SCALE_DISPLACEMENT,
                         .direction = VW_DEFINES_INVERSE,
                         .methods = &vw__methods,
                         .self = params};
    return 0;
}

static void vw__destroy_fields(vw_fieldset *f) {
    (void)f; /* the fieldset only points into the params */
}

static int vw__is_identity(const void *params) {
    const vw__field *d = params;
    return d->scale == 0.0 || d->info->empty;
}

const vw_warp_class vw_warp_field = {
    .version = VW_WARP_CLASS_VERSION,
    .name = "field",
    .parse = vw__parse,
    .construct = vw__construct,
    .destroy_fields = vw__destroy_fields,
    .destroy_params = vw__free,
    .is_identity = vw__is_identity,
};
