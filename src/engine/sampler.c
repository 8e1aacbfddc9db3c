#include "engine/sampler.h"

#include <math.h>
#include <string.h>

/* Positions beyond this are treated as far outside every grid (avoids int overflow). */
#define VW_COORD_LIMIT 1.0e9

int vw_sampler_radius(vw_sampler_kind kind) {
    return kind == VW_SAMPLER_POINT ? 0 : 1;
}

int vw_sampler_parse(const char *name) {
    if (strcmp(name, "point") == 0) return VW_SAMPLER_POINT;
    if (strcmp(name, "linear") == 0) return VW_SAMPLER_LINEAR;
    if (strcmp(name, "quadratic") == 0) return VW_SAMPLER_QUADRATIC;
    return -1;
}

static int vw__outside(const double x[3]) {
    return !(fabs(x[0]) < VW_COORD_LIMIT && fabs(x[1]) < VW_COORD_LIMIT &&
             fabs(x[2]) < VW_COORD_LIMIT);
}

static int vw__point(vw_nano_reader *r, const double x[3], float *out) {
    return vw_nano_get(r, (int32_t)round(x[0]), (int32_t)round(x[1]), (int32_t)round(x[2]), out);
}

/* OpenVDB's BoxSampler::trilinearInterpolation: lerp in z, then y, then x. */
static void vw__trilinear(const float d[2][2][2][3], int nc, double u, double v, double w,
                          float *out) {
    for (int q = 0; q < nc; ++q) {
        float e[2][2];
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b)
                e[a][b] = d[a][b][0][q] + (float)((d[a][b][1][q] - d[a][b][0][q]) * w);
        float f0 = e[0][0] + (float)((e[0][1] - e[0][0]) * v);
        float f1 = e[1][0] + (float)((e[1][1] - e[1][0]) * v);
        out[q] = f0 + (float)((f1 - f0) * u);
    }
}

static inline int vw__bit(const uint64_t *mask, uint32_t n) {
    return (int)((mask[n >> 6] >> (n & 63)) & 1u);
}

/* The corners of the 2x2x2 stencil that carry a non-zero weight, bit (a<<2)|(b<<1)|e for
 * corner floor(x) + (a, b, e): layer 0 of an axis always weighs 1 - f > 0, layer 1 only
 * if the fractional part f is not 0. */
static unsigned vw__linear_weighing(double u, double v, double w) {
    /* corners with a = 0 are bits 0-3 (0x0F), b = 0 bits 0,1,4,5 (0x33), e = 0 the even ones */
    return (u > 0.0 ? 0xFFu : 0x0Fu) & (v > 0.0 ? 0xFFu : 0x33u) & (w > 0.0 ? 0xFFu : 0x55u);
}

static inline void vw__lerp_leaf1(const float *p, double u, double v, double w, float *out) {
    float e00 = p[0] + (float)((p[1] - p[0]) * w), e01 = p[8] + (float)((p[9] - p[8]) * w);
    float e10 = p[64] + (float)((p[65] - p[64]) * w), e11 = p[72] + (float)((p[73] - p[72]) * w);
    float f0 = e00 + (float)((e01 - e00) * v), f1 = e10 + (float)((e11 - e10) * v);
    out[0] = f0 + (float)((f1 - f0) * u);
}

/* The one-leaf stencil of a scalar grid, unrolled: the same operations in the same order
 * as vw__trilinear (so the same bits), without the component loops. n = the stencil's
 * first voxel in the leaf; its neighbours are n+1 (z), n+8 (y), n+64 (x). */
static int vw__linear_leaf1(const vw_nano_region *c, uint32_t n, unsigned weighing, double u,
                            double v, double w, float *out) {
    const float *p = c->values + n;
    const uint64_t *mask = c->mask;
    if (weighing == 0xFFu) { /* the common case: every corner weighs */
        int any = vw__bit(mask, n) | vw__bit(mask, n + 1) | vw__bit(mask, n + 8) |
                  vw__bit(mask, n + 9) | vw__bit(mask, n + 64) | vw__bit(mask, n + 65) |
                  vw__bit(mask, n + 72) | vw__bit(mask, n + 73);
        vw__lerp_leaf1(p, u, v, w, out);
        return any;
    }
    int active = 0;
    for (unsigned q = 0; q < 8 && !active; ++q)
        if (weighing >> q & 1u)
            active = vw__bit(mask, n + ((q >> 2) << 6) + (((q >> 1) & 1u) << 3) + (q & 1u));
    vw__lerp_leaf1(p, u, v, w, out);
    return active;
}

static int vw__linear(vw_nano_reader *r, const double x[3], float *out) {
    int32_t i = (int32_t)floor(x[0]), j = (int32_t)floor(x[1]), k = (int32_t)floor(x[2]);
    double u = x[0] - i, v = x[1] - j, w = x[2] - k;
    int nc = r->grid->components, active = 0;
    unsigned weighing = vw__linear_weighing(u, v, w);
    float d[2][2][2][3];
    if ((i & 7) != 7 && (j & 7) != 7 && (k & 7) != 7) {
        /* the common case: the whole stencil lies in one leaf or tile */
        vw_nano_region *c = vw_nano_slot(r, i, j, k);
        if (!vw_nano_region_contains(c, i, j, k)) vw_nano_reader_lookup(r, c, i, j, k);
        if (!c->values) {
            for (int q = 0; q < nc; ++q)
                out[q] = c->tile[q]; /* a + (a − a) w = a: constant through the lerps */
            return c->tile_active;
        }
        uint32_t n = ((uint32_t)(i & 7) << 6) | ((uint32_t)(j & 7) << 3) | (uint32_t)(k & 7);
        if (nc == 1) return vw__linear_leaf1(c, n, weighing, u, v, w, out);
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b)
                for (int e = 0; e < 2; ++e) {
                    uint32_t m = n + ((uint32_t)a << 6) + ((uint32_t)b << 3) + (uint32_t)e;
                    for (int q = 0; q < nc; ++q)
                        d[a][b][e][q] = c->values[m * (uint32_t)nc + (uint32_t)q];
                    if (weighing >> (a << 2 | b << 1 | e) & 1u) active |= vw__bit(c->mask, m);
                }
    } else {
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b)
                for (int e = 0; e < 2; ++e) {
                    int on = vw_nano_get(r, i + a, j + b, k + e, d[a][b][e]);
                    if (weighing >> (a << 2 | b << 1 | e) & 1u) active |= on;
                }
    }
    vw__trilinear((const float(*)[2][2][3])d, nc, u, v, w, out);
    return active;
}

/* OpenVDB's QuadraticSampler: parabola a t^2 + b t + c through v(-1), v(0), v(1). */
static float vw__parabola(const float *v, double t) {
    float a = (float)(0.5 * (v[0] + v[2]) - v[1]), b = (float)(0.5 * (v[2] - v[0])), c = v[1];
    return (float)(t * (t * a + b) + c);
}

static int vw__quadratic(vw_nano_reader *r, int flags, const double x[3], float *out) {
    int32_t i = (int32_t)floor(x[0]), j = (int32_t)floor(x[1]), k = (int32_t)floor(x[2]);
    double u = x[0] - i, v = x[1] - j, w = x[2] - k;
    int nc = r->grid->components, active = 0;
    /* the parabola's weights are t(t-1)/2, 1 - t^2, t(t+1)/2: at t = 0 only the centre */
    int lo[3] = {u > 0.0 ? 0 : 1, v > 0.0 ? 0 : 1, w > 0.0 ? 0 : 1};
    float d[3][3][3][3], mn[3] = {INFINITY, INFINITY, INFINITY},
                         mx[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            for (int c = 0; c < 3; ++c) {
                int on = vw_nano_get(r, i - 1 + a, j - 1 + b, k - 1 + c, d[a][b][c]);
                int weighs = a >= lo[0] && (a < 2 || lo[0] == 0) && b >= lo[1] &&
                             (b < 2 || lo[1] == 0) && c >= lo[2] && (c < 2 || lo[2] == 0);
                if (!weighs) continue;
                active |= on;
                for (int q = 0; q < nc; ++q)
                    mn[q] = fminf(mn[q], d[a][b][c][q]), mx[q] = fmaxf(mx[q], d[a][b][c][q]);
            }
    for (int q = 0; q < nc; ++q) {
        float vx[3];
        for (int a = 0; a < 3; ++a) {
            float vy[3];
            for (int b = 0; b < 3; ++b) {
                float vz[3] = {d[a][b][0][q], d[a][b][1][q], d[a][b][2][q]};
                vy[b] = vw__parabola(vz, w);
            }
            vx[a] = vw__parabola(vy, v);
        }
        out[q] = vw__parabola(vx, u);
        if (flags & VW_SAMPLE_CLAMP) out[q] = fminf(fmaxf(out[q], mn[q]), mx[q]);
    }
    return active;
}

/* A position this close to an integer is taken as that integer, so that floor() follows
 * the exact math rather than the last bit of rounding (an integer translation must pick
 * the stencil i..i+1 that the contract names, not i-1..i). */
#define VW_SNAP 1e-9

int vw_sample_flags(vw_nano_reader *r, vw_sampler_kind kind, int flags, const double x_in[3],
                    float *out) {
    double x[3];
    for (int a = 0; a < 3; ++a) {
        double n = nearbyint(x_in[a]);
        x[a] = fabs(x_in[a] - n) < VW_SNAP ? n : x_in[a];
    }
    int nc = r->grid->components;
    if (vw__outside(x)) {
        memcpy(out, r->grid->background, (size_t)nc * sizeof(float));
        return 0;
    }
    int active;
    switch (kind) {
    case VW_SAMPLER_POINT:
        return vw__point(r, x, out);
    case VW_SAMPLER_QUADRATIC:
        active = vw__quadratic(r, flags, x, out);
        break;
    default:
        active = vw__linear(r, x, out);
        break;
    }
    /* inf - inf in a lerp (even at weight 0) is NaN: keep the nearest voxel's value */
    for (int q = 0; q < nc; ++q)
        if (!isfinite(out[q])) {
            float near[3];
            vw__point(r, x, near);
            memcpy(out, near, (size_t)nc * sizeof(float));
            break;
        }
    return active;
}

int vw_sample(vw_nano_reader *r, vw_sampler_kind kind, const double x[3], float *out) {
    return vw_sample_flags(r, kind, 0, x, out);
}

int vw_sample_staggered(vw_nano_reader *r, vw_sampler_kind kind, const double x[3], float out[3]) {
    int active = 0;
    for (int c = 0; c < 3; ++c) {
        double p[3] = {x[0], x[1], x[2]};
        float v[3];
        p[c] += 0.5;
        active |= vw_sample_flags(r, kind, 0, p, v);
        out[c] = v[c];
    }
    return active;
}
