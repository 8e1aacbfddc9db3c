/* preview_render.c - choosing the grid, framing, and the fog / level-set / slice renderers
 * (see preview.h for the conventions). */
#include "preview/preview.h"
#include "preview/preview_post.h"

#include "core/affine.h"
#include "core/nano_reader.h"
#include "core/parallel.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum { VW__FOG = 0, VW__LEVELSET = 1, VW__SLICE = 2 };

/* View index space (the index space of the framing grid) -> index space of the grid read. */
typedef struct vw__map {
    int integer; /* a pure integer translation: grid = view + off */
    int32_t off[3];
    double m[3][4];  /* general affine map, sampled at the nearest voxel */
    int32_t grad[3]; /* level-set gradient offsets (view voxels) that reach the next voxel */
} vw__map;

typedef struct vw__src {
    const vw_grid_info *info;
    vw_nano_grid nano;
    vw__map map;
    int mode;
    int empty; /* renders blank (pair with one empty side) */
} vw__src;

typedef struct vw__job {
    const vw__src *src;
    const vw_preview_frame *fr;
    double sigma;
    double step[3]; /* world length of one view voxel along each index axis */
    vw_image *img;
    int x_off;
    vw_work_queue *rows; /* shared by the jobs: the image rows */
} vw__job;

vw_preview_opts vw_preview_opts_default(void) {
    vw_preview_opts o;
    memset(&o, 0, sizeof o);
    o.struct_size = sizeof o;
    o.grid = NULL;
    o.axis = 2;
    o.slice = 0;
    o.has_slice = 0;
    o.density_scale = 1.0;
    o.up = -1;
    return o;
}

int vw_image_alloc(vw_image *img, int width, int height, vw_error *err) {
    img->width = img->height = 0;
    img->rgba = NULL;
    if (width <= 0 || height <= 0)
        return vw_fail(err, 1, "invalid preview image size %d x %d", width, height);
    size_t n = (size_t)width * (size_t)height * 4u;
    img->rgba = calloc(n, sizeof(float));
    if (!img->rgba)
        return vw_fail(err, 1, "out of memory for a %d x %d preview image", width, height);
    img->width = width;
    img->height = height;
    return 0;
}

void vw_image_free(vw_image *img) {
    if (!img) return;
    free(img->rgba);
    img->rgba = NULL;
    img->width = img->height = 0;
}

/* ---- options and grid choice ------------------------------------------------------ */

static int vw__opts(const vw_preview_opts *in, vw_preview_opts *o, vw_error *err) {
    *o = vw_preview_opts_default();
    if (in) {
        size_t n = in->struct_size;
        if (n < sizeof(size_t)) return vw_fail(err, 2, "preview options: struct_size not set");
        if (n > sizeof *o) n = sizeof *o;
        memcpy(o, in, n);
        o->struct_size = sizeof *o;
    }
    if (o->axis < 0 || o->axis > 2)
        return vw_fail(err, 2, "preview: axis must be 0 (x), 1 (y) or 2 (z), not %d", o->axis);
    if (!isfinite(o->density_scale) || o->density_scale < 0.0)
        return vw_fail(err, 2, "preview: density scale must be finite and >= 0, not %g",
                       o->density_scale);
    return 0;
}

static const char *vw__path(const vw_file *f) {
    const char *p = vw_file_path(f);
    return p ? p : "(input)";
}

static int vw__usable(const vw_grid_info *g) {
    return g && (g->kind == VW_GRID_FLOAT || g->kind == VW_GRID_VEC3F);
}

/* Picks the grid to preview: `name`, or (NULL) `prefer` if it names a usable grid, else the
 * first float grid, else the first vec3 grid. */
static int vw__pick(const vw_file *f, const char *name, const char *prefer, int *index,
                    vw_error *err) {
    int n = vw_file_grid_count(f);
    if (name) {
        for (int g = 0; g < n; ++g) {
            const vw_grid_info *info = vw_file_grid(f, g);
            if (info && info->name && strcmp(info->name, name) == 0) {
                if (!vw__usable(info))
                    return vw_fail(err, 2,
                                   "%s: grid '%s' is of type %s, only float and vec3 grids "
                                   "can be previewed",
                                   vw__path(f), name, info->type_name ? info->type_name : "?");
                *index = g;
                return 0;
            }
        }
        return vw_fail(err, 2, "%s: no grid named %s", vw__path(f), name);
    }
    if (prefer) {
        for (int g = 0; g < n; ++g) {
            const vw_grid_info *info = vw_file_grid(f, g);
            if (vw__usable(info) && info->name && strcmp(info->name, prefer) == 0) {
                *index = g;
                return 0;
            }
        }
    }
    for (int want = VW_GRID_FLOAT; want <= VW_GRID_VEC3F; ++want) {
        for (int g = 0; g < n; ++g) {
            const vw_grid_info *info = vw_file_grid(f, g);
            if (info && (int)info->kind == want) {
                *index = g;
                return 0;
            }
        }
    }
    return vw_fail(err, 2, "%s: no float or vec3 grid to preview", vw__path(f));
}

static const char *vw__gname(const vw_grid_info *g) {
    return g->name && g->name[0] ? g->name : "(unnamed)";
}

static int vw__source(const vw_file *f, const vw_grid_info *g, const vw_preview_opts *o, vw__src *s,
                      vw_error *err) {
    memset(s, 0, sizeof *s);
    s->info = g;
    s->empty = g->empty != 0;
    if (o->has_slice)
        s->mode = VW__SLICE;
    else if (g->kind == VW_GRID_FLOAT && g->grid_class == VW_CLASS_LEVEL_SET)
        s->mode = VW__LEVELSET;
    else
        s->mode = VW__FOG;
    if (s->empty) return 0;
    char msg[VW_ERROR_MAX];
    if (vw_grid_load(g, msg, sizeof msg)) return vw_fail(err, 1, "%s: %s", vw__path(f), msg);
    if (vw_nano_grid_init(&s->nano, g->nano_data, g->nano_bytes) != 0)
        return vw_fail(err, 1, "%s: grid '%s': no readable NanoVDB copy", vw__path(f),
                       vw__gname(g));
    return 0;
}

/* ---- framing ---------------------------------------------------------------------- */

static void vw__compose(const double w2i[3][4], const double i2w[3][4], double out[3][4]) {
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) {
            double s = c == 3 ? w2i[r][3] : 0.0;
            for (int q = 0; q < 3; ++q)
                s += w2i[r][q] * i2w[q][c];
            out[r][c] = s;
        }
    }
}

/* The map from the index space of `view` to that of `g`. */
static void vw__make_map(const vw_grid_info *view, const vw_grid_info *g, vw__map *map) {
    memset(map, 0, sizeof *map);
    vw__compose(g->world_to_index, view->index_to_world, map->m);
    int integer = 1;
    for (int r = 0; r < 3 && integer; ++r) {
        for (int c = 0; c < 3; ++c) {
            if (fabs(map->m[r][c] - (r == c ? 1.0 : 0.0)) > 1e-9) integer = 0;
        }
        double t = map->m[r][3];
        if (!(fabs(t) < 1e9) || fabs(t - nearbyint(t)) > 1e-6)
            integer = 0;
        else
            map->off[r] = (int32_t)nearbyint(t);
    }
    map->integer = integer;
    for (int c = 0; c < 3; ++c) {
        double len = sqrt(map->m[0][c] * map->m[0][c] + map->m[1][c] * map->m[1][c] +
                          map->m[2][c] * map->m[2][c]);
        double d = integer || !(len > 0.0) ? 1.0 : ceil(1.0 / len - 1e-9);
        map->grad[c] = (int32_t)(d < 1.0 ? 1.0 : d > 64.0 ? 64.0 : d);
    }
}

/* The active bbox of g in the index space of `view` (identical when they share it). */
static vw_ibox vw__bbox_in(const vw_grid_info *view, const vw_grid_info *g) {
    vw__map to_g, to_view;
    vw__make_map(view, g, &to_g);
    if (to_g.integer) {
        vw_ibox b = g->active_bbox;
        for (int a = 0; a < 3; ++a) {
            b.min[a] -= to_g.off[a];
            b.max[a] -= to_g.off[a];
        }
        return b;
    }
    vw__make_map(g, view, &to_view);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int corner = 0; corner < 8; ++corner) {
        double p[3], q[3];
        for (int a = 0; a < 3; ++a)
            p[a] = (corner >> a & 1) ? g->active_bbox.max[a] + 0.5 : g->active_bbox.min[a] - 0.5;
        vw_mat34_apply((const double(*)[4])to_view.m, p, q);
        for (int a = 0; a < 3; ++a) {
            lo[a] = fmin(lo[a], q[a]);
            hi[a] = fmax(hi[a], q[a]);
        }
    }
    vw_ibox b;
    for (int a = 0; a < 3; ++a) {
        double l = fmax(fmin(ceil(lo[a] - 0.5), 2e9), -2e9);
        double h = fmax(fmin(floor(hi[a] + 0.5), 2e9), -2e9);
        b.min[a] = (int32_t)l;
        b.max[a] = (int32_t)(h < l ? l : h);
    }
    return b;
}

static int vw__frame(const char *what, const vw_ibox *box, const vw_preview_opts *o,
                     int64_t extra_width, vw_preview_frame *fr, vw_error *err) {
    memset(fr, 0, sizeof *fr);
    fr->axis = o->axis;
    fr->u_axis = (o->axis + 1) % 3;
    fr->v_axis = (o->axis + 2) % 3;
    int64_t w = (int64_t)box->max[fr->u_axis] - box->min[fr->u_axis] + 1 + 2 * VW_PREVIEW_BORDER;
    int64_t h = (int64_t)box->max[fr->v_axis] - box->min[fr->v_axis] + 1 + 2 * VW_PREVIEW_BORDER;
    int64_t total_w = w * (1 + extra_width) + (extra_width ? VW_PREVIEW_PAIR_GAP : 0);
    if (total_w > VW_PREVIEW_MAX_SIDE || h > VW_PREVIEW_MAX_SIDE)
        return vw_fail(err, 2, "%s: %lld x %lld pixels, too large to preview (max %d a side)", what,
                       (long long)total_w, (long long)h, VW_PREVIEW_MAX_SIDE);
    fr->width = (int)w;
    fr->height = (int)h;
    fr->u0 = box->min[fr->u_axis] - VW_PREVIEW_BORDER;
    fr->v0 = box->max[fr->v_axis] + VW_PREVIEW_BORDER;
    if (o->has_slice) {
        int a = o->axis;
        if (o->slice < box->min[a] || o->slice > box->max[a])
            return vw_fail(err, 2, "%s: slice %d is outside the active index range %d..%d along %c",
                           what, o->slice, box->min[a], box->max[a], "xyz"[a]);
        fr->w_lo = fr->w_hi = o->slice;
    } else {
        fr->w_lo = box->min[o->axis];
        fr->w_hi = box->max[o->axis];
    }
    return 0;
}

/* ---- the renderers ---------------------------------------------------------------- */

/* Value (components floats) and active state at view index p. */
static int vw__sample(const vw__src *s, vw_nano_reader *r, const int32_t p[3], float *out) {
    if (s->map.integer)
        return vw_nano_get(r, p[0] + s->map.off[0], p[1] + s->map.off[1], p[2] + s->map.off[2],
                           out);
    double pd[3] = {p[0], p[1], p[2]}, q[3];
    vw_mat34_apply(s->map.m, pd, q);
    int32_t g[3];
    for (int a = 0; a < 3; ++a) {
        double v = floor(q[a] + 0.5);
        if (!(v > -2e9 && v < 2e9)) {
            for (int c = 0; c < s->nano.components; ++c)
                out[c] = s->nano.background[c];
            return 0;
        }
        g[a] = (int32_t)v;
    }
    return vw_nano_get(r, g[0], g[1], g[2], out);
}

static double vw__scalar(const vw__src *s, const float *v) {
    if (s->nano.components == 3)
        return sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
    return v[0];
}

/* Emission-absorption along -axis. Per voxel of density rho (clamped >= 0), with
 * sigma = density_scale and ds = world length of one voxel along the axis:
 *     a = exp(-sigma * rho * ds);  L += T * (1 - a);  T *= a;
 * which is "L += T * sigma * rho * ds" (unit emission per unit density) integrated exactly
 * over the step, so that a uniform slab of density rho and thickness D yields exactly
 *     L = 1 - exp(-sigma * rho * D)      (Beer-Lambert), and alpha = 1 - T_final.
 * Runs of voxels inside one tile (constant value) are taken in one step of n * ds, which
 * is the same product. */
static void vw__fog(const vw__job *j, vw_nano_reader *r, int32_t p[3], float *px) {
    const vw__src *s = j->src;
    const int ax = j->fr->axis;
    const double ds = j->step[ax];
    double L = 0.0, T = 1.0;
    float v[3];
    int32_t w = j->fr->w_hi;
    while (w >= j->fr->w_lo && T > 1e-12) {
        p[ax] = w;
        vw__sample(s, r, p, v);
        double rho = vw__scalar(s, v);
        if (!(rho > 0.0)) rho = 0.0; /* negative or NaN density absorbs nothing */
        int32_t n = 1;
        const vw_nano_region *c =
            s->map.integer
                ? vw_nano_slot(r, p[0] + s->map.off[0], p[1] + s->map.off[1], p[2] + s->map.off[2])
                : NULL;
        if (c && !c->values) {
            /* a tile: constant down to its low face along the axis */
            int64_t left = (int64_t)(w + s->map.off[ax]) - c->lo[ax] + 1;
            int64_t cap = (int64_t)w - j->fr->w_lo + 1;
            n = (int32_t)(left < cap ? left : cap);
            if (n < 1) n = 1;
        }
        double a = exp(-j->sigma * rho * ds * (double)n);
        L += T * (1.0 - a);
        T *= a;
        w -= n;
    }
    px[0] = px[1] = px[2] = (float)L;
    px[3] = (float)(1.0 - T);
}

static double vw__at(const vw__src *s, vw_nano_reader *r, const int32_t p[3]) {
    float v[3];
    vw__sample(s, r, p, v);
    return vw__scalar(s, v);
}

/* First sign change of the level set along -axis, starting one voxel outside the frame. */
static void vw__levelset(const vw__job *j, vw_nano_reader *r, int32_t p[3], float *px) {
    const vw__src *s = j->src;
    const vw_preview_frame *fr = j->fr;
    const int ax = fr->axis, au = fr->u_axis, av = fr->v_axis;
    p[ax] = fr->w_hi + 1;
    double prev = vw__at(s, r, p);
    px[0] = px[1] = px[2] = px[3] = 0.0f;
    for (int32_t w = fr->w_hi; w >= fr->w_lo - 1; --w) {
        p[ax] = w;
        double cur = vw__at(s, r, p);
        if ((prev > 0.0) != (cur > 0.0) && !isnan(prev) && !isnan(cur)) {
            double t = prev / (prev - cur); /* hit at w + 1 - t, t in [0, 1] */
            int32_t q[3] = {p[0], p[1], p[2]};
            q[ax] = t < 0.5 ? w + 1 : w;
            double g[3];
            const int axes[3] = {au, av, ax};
            for (int c = 0; c < 3; ++c) {
                int32_t hi[3] = {q[0], q[1], q[2]}, lo[3] = {q[0], q[1], q[2]};
                const int32_t d = s->map.grad[axes[c]];
                hi[axes[c]] += d;
                lo[axes[c]] -= d;
                g[c] = (vw__at(s, r, hi) - vw__at(s, r, lo)) / (2.0 * d * j->step[axes[c]]);
            }
            /* entering from the inside: the surface faces the viewer the other way */
            double sign = prev > 0.0 ? 1.0 : -1.0;
            double len = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
            double shade = 0.1;
            if (len > 0.0 && isfinite(len)) {
                static const double l[3] = {-0.40824829046386302, 0.40824829046386302,
                                            0.81649658092772603}; /* (-1, 1, 2) / sqrt 6 */
                double nl = sign * (g[0] * l[0] + g[1] * l[1] + g[2] * l[2]) / len;
                shade += 0.9 * (nl > 0.0 ? nl : 0.0);
            }
            px[0] = px[1] = px[2] = (float)shade;
            px[3] = 1.0f;
            return;
        }
        prev = cur;
    }
}

static void vw__slice(const vw__job *j, vw_nano_reader *r, int32_t p[3], float *px) {
    float v[3];
    p[j->fr->axis] = j->fr->w_lo;
    int active = vw__sample(j->src, r, p, v);
    if (j->src->nano.components == 3) {
        px[0] = v[0];
        px[1] = v[1];
        px[2] = v[2];
    } else {
        px[0] = px[1] = px[2] = v[0];
    }
    px[3] = active ? 1.0f : 0.0f;
}

static void *vw__work(void *arg) {
    const vw__job *j = arg;
    const vw_preview_frame *fr = j->fr;
    vw_nano_reader reader;
    vw_nano_reader_init(&reader, &j->src->nano);
    for (uint64_t r; vw_work_queue_take(j->rows, &r);) {
        const int row = (int)r;
        float *line = j->img->rgba + ((size_t)row * (size_t)j->img->width + (size_t)j->x_off) * 4u;
        for (int col = 0; col < fr->width; ++col) {
            int32_t p[3];
            p[fr->u_axis] = fr->u0 + col;
            p[fr->v_axis] = fr->v0 - row;
            p[fr->axis] = fr->w_hi;
            float *px = line + (size_t)col * 4u;
            switch (j->src->mode) {
            case VW__LEVELSET:
                vw__levelset(j, &reader, p, px);
                break;
            case VW__SLICE:
                vw__slice(j, &reader, p, px);
                break;
            default:
                vw__fog(j, &reader, p, px);
                break;
            }
        }
    }
    return NULL;
}

/* Renders s into img at columns x_off .. x_off + fr->width - 1. view: the grid whose index
 * space the frame is in (its transform gives the step lengths). */
static void vw__render(const vw__src *s, const vw_grid_info *view, const vw_preview_frame *fr,
                       const vw_preview_opts *o, vw_image *img, int x_off) {
    if (s->empty) return;
    vw__job base;
    memset(&base, 0, sizeof base);
    base.src = s;
    base.fr = fr;
    base.sigma = o->density_scale;
    for (int a = 0; a < 3; ++a) {
        double l = 0.0;
        for (int r = 0; r < 3; ++r)
            l += view->index_to_world[r][a] * view->index_to_world[r][a];
        base.step[a] = sqrt(l) > 0.0 ? sqrt(l) : 1.0;
    }
    base.img = img;
    base.x_off = x_off;
    vw_work_queue rows;
    vw_work_queue_init(&rows, (uint64_t)fr->height, NULL);
    base.rows = &rows;
    int nt = vw_thread_count(0, fr->height < 16 ? fr->height : 16);
    vw__job jobs[16];
    for (int t = 0; t < nt; ++t)
        jobs[t] = base;
    vw_parallel_run(nt, vw__work, jobs, sizeof *jobs, NULL);
}

/* ---- entry points ----------------------------------------------------------------- */

int vw_preview_render(const vw_file *f, const vw_preview_opts *in, vw_image *img,
                      vw_preview_frame *frame, vw_error *err) {
    vw_preview_opts o;
    img->width = img->height = 0;
    img->rgba = NULL;
    int rc = vw__opts(in, &o, err);
    if (rc) return rc;
    if (!f) return vw_fail(err, 2, "preview: no input file");
    int gi = 0;
    if ((rc = vw__pick(f, o.grid, NULL, &gi, err))) return rc;
    const vw_grid_info *g = vw_file_grid(f, gi);
    if (g->empty) return vw_fail(err, 2, "%s: grid '%s' is empty", vw__path(f), vw__gname(g));
    vw__src s;
    if ((rc = vw__source(f, g, &o, &s, err))) return rc;
    vw__make_map(g, g, &s.map);
    char what[VW_ERROR_MAX];
    snprintf(what, sizeof what, "%s: grid '%s'", vw__path(f), vw__gname(g));
    vw_preview_frame fr;
    if ((rc = vw__frame(what, &g->active_bbox, &o, 0, &fr, err))) return rc;
    if ((rc = vw_image_alloc(img, fr.width, fr.height, err))) return rc;
    vw__render(&s, g, &fr, &o, img, 0);
    if (frame) *frame = fr;
    return 0;
}

static int vw__write(const vw_image *img, int slice, const char *exr_path, const char *png_path,
                     vw_error *err) {
    int rc = 0;
    if (exr_path && (rc = vw_preview_write_exr(exr_path, img, err))) return rc;
    if (png_path && (rc = vw_preview_write_png(
                         png_path, img, slice ? VW_TONE_NORMALIZE : VW_TONE_CLAMP_SRGB, err)))
        return rc;
    return 0;
}

int vw_preview_file(const vw_file *f, const vw_preview_opts *o, const char *exr_path,
                    const char *png_path, vw_error *err) {
    if (!exr_path && !png_path)
        return vw_fail(err, 2, "preview: no output (need an EXR or a PNG path)");
    vw_preview_opts opts;
    int rc = vw__opts(o, &opts, err);
    if (rc) return rc;
    if ((rc = vw_preview_post_check(&opts, err))) return rc;
    vw_image img;
    vw_preview_frame fr;
    if ((rc = vw_preview_render(f, &opts, &img, &fr, err))) return rc;
    int gi = 0;
    vw__pick(f, opts.grid, NULL, &gi, err);
    rc = vw_preview_post(&img, &fr, 1, vw_file_grid(f, gi)->world_to_index, &opts, err);
    if (!rc) rc = vw__write(&img, opts.has_slice, exr_path, png_path, err);
    vw_image_free(&img);
    return rc;
}

int vw_preview_pair(const vw_file *a, const vw_file *b, const vw_preview_opts *in,
                    const char *exr_path, const char *png_path, vw_error *err) {
    vw_preview_opts o;
    int rc = vw__opts(in, &o, err);
    if (rc) return rc;
    if (!a || !b) return vw_fail(err, 2, "preview: need two input files");
    if (!exr_path && !png_path)
        return vw_fail(err, 2, "preview: no output (need an EXR or a PNG path)");
    if ((rc = vw_preview_post_check(&o, err))) return rc;
    int ia = 0, ib = 0;
    if ((rc = vw__pick(a, o.grid, NULL, &ia, err))) return rc;
    const vw_grid_info *ga = vw_file_grid(a, ia);
    if ((rc = vw__pick(b, o.grid, ga->name, &ib, err))) return rc;
    const vw_grid_info *gb = vw_file_grid(b, ib);
    if (ga->empty && gb->empty)
        return vw_fail(err, 2, "%s, %s: grids '%s' and '%s' are both empty", vw__path(a),
                       vw__path(b), vw__gname(ga), vw__gname(gb));
    vw__src sa, sb;
    if ((rc = vw__source(a, ga, &o, &sa, err)) || (rc = vw__source(b, gb, &o, &sb, err))) return rc;
    vw__make_map(ga, ga, &sa.map);
    vw__make_map(ga, gb, &sb.map);
    /* The framing: the union of both bboxes in a's index space. */
    vw_ibox box;
    if (ga->empty) {
        box = vw__bbox_in(ga, gb);
    } else {
        box = ga->active_bbox;
        if (!gb->empty) {
            vw_ibox bb = vw__bbox_in(ga, gb);
            for (int q = 0; q < 3; ++q) {
                if (bb.min[q] < box.min[q]) box.min[q] = bb.min[q];
                if (bb.max[q] > box.max[q]) box.max[q] = bb.max[q];
            }
        }
    }
    char what[VW_ERROR_MAX];
    snprintf(what, sizeof what, "%s, %s: grids '%s', '%s'", vw__path(a), vw__path(b), vw__gname(ga),
             vw__gname(gb));
    vw_preview_frame fr;
    if ((rc = vw__frame(what, &box, &o, 1, &fr, err))) return rc;
    vw_image img;
    if ((rc = vw_image_alloc(&img, 2 * fr.width + VW_PREVIEW_PAIR_GAP, fr.height, err))) return rc;
    vw__render(&sa, ga, &fr, &o, &img, 0);
    vw__render(&sb, ga, &fr, &o, &img, fr.width + VW_PREVIEW_PAIR_GAP);
    rc = vw_preview_post(&img, &fr, 2, ga->world_to_index, &o, err);
    if (!rc) rc = vw__write(&img, o.has_slice, exr_path, png_path, err);
    vw_image_free(&img);
    return rc;
}
