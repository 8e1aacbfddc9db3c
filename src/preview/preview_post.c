#include "preview/preview_post.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int vw_preview_post_check(const vw_preview_opts *o, vw_error *err) {
    if (o->up < -1 || o->up > 2)
        return vw_fail(err, 2, "preview: up axis must be 0 (x), 1 (y) or 2 (z), not %d", o->up);
    if (o->up == o->axis)
        return vw_fail(err, 2, "preview: the up axis (%c) must differ from the view axis",
                       "xyz"[o->up]);
    if (abs(o->size) > VW_PREVIEW_MAX_SIDE)
        return vw_fail(err, 2, "preview: size %d is more than %d pixels", abs(o->size),
                       VW_PREVIEW_MAX_SIDE);
    return 0;
}

/* Pixel coordinates (continuous, pixel centres at +0.5) through the three steps. */
typedef struct vw__xf {
    const vw_preview_frame *fr;
    const double (*w2i)[4];
    int turn;     /* each half rotated a quarter turn counter-clockwise */
    double scale; /* after the turn */
} vw__xf;

static void vw__to_pixel(const vw__xf *t, const double world[3], int half, double *x, double *y) {
    double idx[3];
    for (int r = 0; r < 3; ++r)
        idx[r] = t->w2i[r][0] * world[0] + t->w2i[r][1] * world[1] + t->w2i[r][2] * world[2] +
                 t->w2i[r][3];
    double c = idx[t->fr->u_axis] - t->fr->u0 + 0.5, r = t->fr->v0 - idx[t->fr->v_axis] + 0.5;
    int half_width = t->fr->width;
    if (t->turn) { /* each half turns on its own (see vw__turn) */
        double c2 = r, r2 = t->fr->width - c;
        c = c2, r = r2, half_width = t->fr->height;
    }
    c += half * (half_width + VW_PREVIEW_PAIR_GAP);
    *x = c * t->scale, *y = r * t->scale;
}

/* A quarter turn counter-clockwise of each of the `halves` pictures of width w (what was
 * their right is up), kept side by side in their order. */
static int vw__turn(vw_image *img, int halves, int w, vw_error *err) {
    vw_image out;
    int h = img->height, gap = halves > 1 ? VW_PREVIEW_PAIR_GAP : 0;
    int rc = vw_image_alloc(&out, halves * h + (halves - 1) * gap, w, err);
    if (rc) return rc;
    for (int k = 0; k < halves; ++k)
        for (int r = 0; r < w; ++r)
            for (int c = 0; c < h; ++c)
                memcpy(out.rgba + ((size_t)r * out.width + k * (h + gap) + c) * 4,
                       img->rgba + ((size_t)c * img->width + k * (w + gap) + (w - 1 - r)) * 4,
                       4 * sizeof(float));
    vw_image_free(img);
    *img = out;
    return 0;
}

/* The two source pixels (and the weight of the second) that output pixel i of a scaling by
 * s falls between, along an axis of n pixels; clamped at the edges. */
static void vw__taps(int i, double s, int n, int *i0, int *i1, double *t) {
    double f = (i + 0.5) / s - 0.5;
    if (f < 0) f = 0;
    if (f > n - 1) f = n - 1;
    *i0 = (int)f, *i1 = *i0 + 1 < n ? *i0 + 1 : *i0, *t = f - *i0;
}

static int vw__scale(vw_image *img, double s, vw_error *err) {
    int w = (int)lround(img->width * s), h = (int)lround(img->height * s);
    if (w < 1) w = 1;
    if (h < 1) h = 1;
    vw_image out;
    int rc = vw_image_alloc(&out, w, h, err);
    if (rc) return rc;
    for (int y = 0; y < h; ++y) {
        int y0, y1;
        double ty;
        vw__taps(y, s, img->height, &y0, &y1, &ty);
        for (int x = 0; x < w; ++x) {
            int x0, x1;
            double tx;
            vw__taps(x, s, img->width, &x0, &x1, &tx);
            const float *p00 = img->rgba + ((size_t)y0 * img->width + x0) * 4,
                        *p01 = img->rgba + ((size_t)y0 * img->width + x1) * 4,
                        *p10 = img->rgba + ((size_t)y1 * img->width + x0) * 4,
                        *p11 = img->rgba + ((size_t)y1 * img->width + x1) * 4;
            float *q = out.rgba + ((size_t)y * w + x) * 4;
            for (int k = 0; k < 4; ++k)
                q[k] = (float)((1 - ty) * ((1 - tx) * p00[k] + tx * p01[k]) +
                               ty * ((1 - tx) * p10[k] + tx * p11[k]));
        }
    }
    vw_image_free(img);
    *img = out;
    return 0;
}

static void vw__plot(vw_image *img, int x, int y, int width, const float rgb[3]) {
    for (int dy = 0; dy < width; ++dy)
        for (int dx = 0; dx < width; ++dx) {
            int px = x + dx - width / 2, py = y + dy - width / 2;
            if (px < 0 || py < 0 || px >= img->width || py >= img->height) continue;
            float *q = img->rgba + ((size_t)py * img->width + px) * 4;
            q[0] = rgb[0], q[1] = rgb[1], q[2] = rgb[2], q[3] = 1.0f;
        }
}

static void vw__line(vw_image *img, double x0, double y0, double x1, double y1, int width,
                     const float rgb[3]) {
    double len = fmax(fabs(x1 - x0), fabs(y1 - y0));
    if (!isfinite(len) || len > 4.0 * VW_PREVIEW_MAX_SIDE) return;
    int n = (int)ceil(len) + 1;
    for (int i = 0; i <= n; ++i) {
        double t = (double)i / n;
        vw__plot(img, (int)floor(x0 + t * (x1 - x0)), (int)floor(y0 + t * (y1 - y0)), width, rgb);
    }
}

int vw_preview_post(vw_image *img, const vw_preview_frame *fr, int halves, const double w2i[3][4],
                    const vw_preview_opts *o, vw_error *err) {
    int rc = vw_preview_post_check(o, err);
    if (rc) return rc;
    vw__xf t = {fr, w2i, o->up >= 0 && o->up == fr->u_axis, 1.0};
    if (t.turn && (rc = vw__turn(img, halves, fr->width, err))) return rc;
    int longest = img->width > img->height ? img->width : img->height;
    if (o->size > 0) t.scale = (double)o->size / longest;
    if (o->size < 0 && longest < -o->size) t.scale = (double)-o->size / longest;
    if (t.scale != 1.0 && (rc = vw__scale(img, t.scale, err))) return rc;
    int width = t.scale >= 4.0 ? 2 : 1;
    for (int h = 0; h < halves && h < 2; ++h)
        for (int i = 0; i < o->line_count[h]; ++i) {
            const vw_preview_line *l = &o->lines[h][i];
            double x0, y0, x1, y1;
            vw__to_pixel(&t, l->from, h, &x0, &y0);
            vw__to_pixel(&t, l->to, h, &x1, &y1);
            vw__line(img, x0, y0, x1, y1, width, l->rgb);
        }
    return 0;
}
