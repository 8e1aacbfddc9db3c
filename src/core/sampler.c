#include "core/sampler.h"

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

/* The corners of the 2x2x2 stencil that carry a non-zero weight, bit (a<<2)|(b<<1)|e for
 * corner floor(x) + (a, b, e): layer 0 of an axis always weighs 1 - f > 0, layer 1 only
 * if the fractional part f is not 0. */
static inline unsigned vw__linear_weighing(double u, double v, double w) {
    /* corners with a = 0 are bits 0-3 (0x0F), b = 0 bits 0,1,4,5 (0x33), e = 0 the even ones */
    return (u > 0.0 ? 0xFFu : 0x0Fu) & (v > 0.0 ? 0xFFu : 0x33u) & (w > 0.0 ? 0xFFu : 0x55u);
}

/* vw__trilinear for one component, unrolled: the same operations in the same order (so
 * the same bits); c[q] is corner q = (a<<2)|(b<<1)|e. */
static inline float vw__lerp1(float c0, float c1, float c2, float c3, float c4, float c5, float c6,
                              float c7, double u, double v, double w) {
    float e00 = c0 + (float)((c1 - c0) * w), e01 = c2 + (float)((c3 - c2) * w);
    float e10 = c4 + (float)((c5 - c4) * w), e11 = c6 + (float)((c7 - c6) * w);
    float f0 = e00 + (float)((e01 - e00) * v), f1 = e10 + (float)((e11 - e10) * v);
    return f0 + (float)((f1 - f0) * u);
}

/* The active states of the 8 corners of a stencil inside one leaf, as corner bits: its
 * first voxel n = (x<<6)|(y<<3)|z has y, z <= 6, so the corners with a = 0 lie in mask
 * word x at bits b, b+1, b+8, b+9 (b = n & 63) and those with a = 1 in word x+1. */
static inline unsigned vw__leaf_on(const uint64_t *mask, uint32_t n) {
    uint64_t m0 = mask[n >> 6] >> (n & 63), m1 = mask[(n >> 6) + 1] >> (n & 63);
    return (unsigned)((m0 & 3u) | ((m0 >> 8) & 3u) << 2 | (m1 & 3u) << 4 | ((m1 >> 8) & 3u) << 6);
}

static inline vw_nano_region *vw__region(vw_nano_reader *r, int32_t i, int32_t j, int32_t k) {
    vw_nano_region *c = vw_nano_slot(r, i, j, k);
    if (!vw_nano_region_contains(c, i, j, k)) vw_nano_reader_lookup(r, c, i, j, k);
    return c;
}

/* The stencil floor(x) = (i, j, k) .. +1 where it straddles a leaf boundary ((i & 7) == 7
 * on some axis): one region lookup per leaf or tile it touches (2, 4 or 8). Corner
 * q = (a<<2)|(b<<1)|e lies in the region of corner q & s (s: the straddled axes' bits),
 * looked up once, at that corner. Values into d[q * nc + component]; returns the corners'
 * active states as corner bits. */
static inline unsigned vw__gather_straddled(vw_nano_reader *r, int32_t i, int32_t j, int32_t k,
                                            int nc, float *d) {
    unsigned s = (unsigned)((i & 7) == 7) << 2 | (unsigned)((j & 7) == 7) << 1 |
                 (unsigned)((k & 7) == 7),
             on = 0;
    const vw_nano_region *c[8];
    for (unsigned q = 0; q < 8; ++q) {
        int32_t ci = i + (int32_t)(q >> 2), cj = j + (int32_t)((q >> 1) & 1u),
                ck = k + (int32_t)(q & 1u);
        c[q] = (q & s) == q ? vw__region(r, ci, cj, ck) : c[q & s];
        const float *src = c[q]->tile;
        unsigned active = (unsigned)c[q]->tile_active;
        if (c[q]->values) {
            uint32_t n = ((uint32_t)(ci & 7) << 6) | ((uint32_t)(cj & 7) << 3) | (uint32_t)(ck & 7);
            src = c[q]->values + n * (uint32_t)nc;
            active = (unsigned)(c[q]->mask[n >> 6] >> (n & 63)) & 1u;
        }
        for (int t = 0; t < nc; ++t)
            d[q * (unsigned)nc + (unsigned)t] = src[t];
        on |= active << q;
    }
    return on;
}

/* Linear sampling of a scalar grid at the snapped position x, floor (i, j, k). */
static inline int vw__linear1(vw_nano_reader *r, const double x[3], const int32_t f[3],
                              float *out) {
    int32_t i = f[0], j = f[1], k = f[2];
    double u = x[0] - i, v = x[1] - j, w = x[2] - k;
    unsigned weighing = vw__linear_weighing(u, v, w), on;
    if ((i & 7) != 7 && (j & 7) != 7 && (k & 7) != 7) {
        /* the common case: the whole stencil lies in one leaf or tile */
        const vw_nano_region *c = vw__region(r, i, j, k);
        if (!c->values) {
            *out = c->tile[0]; /* a + (a − a) w = a: constant through the lerps */
            return c->tile_active;
        }
        uint32_t n = ((uint32_t)(i & 7) << 6) | ((uint32_t)(j & 7) << 3) | (uint32_t)(k & 7);
        /* its neighbours are n+1 (z), n+8 (y), n+64 (x) */
        const float *p = c->values + n;
        on = vw__leaf_on(c->mask, n);
        *out = vw__lerp1(p[0], p[1], p[8], p[9], p[64], p[65], p[72], p[73], u, v, w);
    } else {
        float d[8];
        on = vw__gather_straddled(r, i, j, k, 1, d);
        *out = vw__lerp1(d[0], d[1], d[2], d[3], d[4], d[5], d[6], d[7], u, v, w);
    }
    return (on & weighing) != 0;
}

static int vw__linear(vw_nano_reader *r, const double x[3], const int32_t f[3], float *out) {
    int nc = r->grid->components;
    if (nc == 1) return vw__linear1(r, x, f, out);
    int32_t i = f[0], j = f[1], k = f[2];
    double u = x[0] - i, v = x[1] - j, w = x[2] - k;
    unsigned weighing = vw__linear_weighing(u, v, w), on = 0;
    float d[2][2][2][3];
    if ((i & 7) != 7 && (j & 7) != 7 && (k & 7) != 7) {
        const vw_nano_region *c = vw__region(r, i, j, k);
        if (!c->values) {
            for (int q = 0; q < nc; ++q)
                out[q] = c->tile[q];
            return c->tile_active;
        }
        uint32_t n = ((uint32_t)(i & 7) << 6) | ((uint32_t)(j & 7) << 3) | (uint32_t)(k & 7);
        for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b)
                for (int e = 0; e < 2; ++e) {
                    uint32_t m = n + ((uint32_t)a << 6) + ((uint32_t)b << 3) + (uint32_t)e;
                    for (int q = 0; q < nc; ++q)
                        d[a][b][e][q] = c->values[m * (uint32_t)nc + (uint32_t)q];
                }
        on = vw__leaf_on(c->mask, n);
    } else {
        on = vw__gather_straddled(r, i, j, k, 3, &d[0][0][0][0]); /* nc is 3 here */
    }
    vw__trilinear((const float(*)[2][2][3])d, nc, u, v, w, out);
    return (on & weighing) != 0;
}

/* OpenVDB's QuadraticSampler: parabola a t^2 + b t + c through v(-1), v(0), v(1). */
static float vw__parabola(const float *v, double t) {
    float a = (float)(0.5 * (v[0] + v[2]) - v[1]), b = (float)(0.5 * (v[2] - v[0])), c = v[1];
    return (float)(t * (t * a + b) + c);
}

static int vw__quadratic(vw_nano_reader *r, int flags, const double x[3], const int32_t f[3],
                         float *out) {
    int32_t i = f[0], j = f[1], k = f[2];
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

/* x snapped as fabs(x - n) < VW_SNAP ? n : x with n = nearbyint(x) (-0.0 included), and
 * its floor in *f, for |x| < VW_COORD_LIMIT: the same comparisons of the same differences,
 * without the libm call. n is floor(x) or floor(x) + 1, whichever x lies within VW_SNAP of
 * (both cannot be: VW_SNAP < 1/2). */
static inline double vw__snap(double x, int32_t *f) {
    int32_t t = (int32_t)x; /* truncation; one less below a negative non-integer */
    if (x < (double)t) --t;
    double lo = (double)t;
    if (x - lo < VW_SNAP) {
        *f = t;
        return x == lo ? x : lo; /* an integer stays itself (-0.0 too) */
    }
    if (x - (lo + 1.0) > -VW_SNAP) {
        *f = t + 1;
        return t == -1 ? -0.0 : lo + 1.0; /* nearbyint keeps the sign of a negative x */
    }
    *f = t;
    return x;
}

/* The position as the samplers see it: 1 and x snapped with its floor f, or 0 if it lies
 * far outside every grid (or is not a number). Snapping never crosses VW_COORD_LIMIT:
 * doubles there are 1e-7 apart, so only an integer lies within VW_SNAP of one. */
static inline int vw__position(const double x_in[3], double x[3], int32_t f[3]) {
    if (!(fabs(x_in[0]) < VW_COORD_LIMIT && fabs(x_in[1]) < VW_COORD_LIMIT &&
          fabs(x_in[2]) < VW_COORD_LIMIT))
        return 0;
    for (int a = 0; a < 3; ++a)
        x[a] = vw__snap(x_in[a], &f[a]);
    return 1;
}

/* The voxel at round(x) (half away from zero), of a snapped position. */
static int vw__point(vw_nano_reader *r, const double x[3], float *out) {
    return vw_nano_get(r, (int32_t)round(x[0]), (int32_t)round(x[1]), (int32_t)round(x[2]), out);
}

/* vw_sample_flags for the linear sampler on a scalar grid: the hot loop's case. */
static inline int vw__sample_linear1(vw_nano_reader *r, const double x_in[3], float *out) {
    double x[3];
    int32_t f[3];
    if (!vw__position(x_in, x, f)) {
        *out = r->grid->background[0];
        return 0;
    }
    int active = vw__linear1(r, x, f, out);
    /* inf - inf in a lerp (even at weight 0) is NaN: keep the nearest voxel's value */
    if (!isfinite(*out)) vw__point(r, x, out);
    return active;
}

int vw_sample_flags(vw_nano_reader *r, vw_sampler_kind kind, int flags, const double x_in[3],
                    float *out) {
    int nc = r->grid->components;
    if (kind == VW_SAMPLER_LINEAR && nc == 1) return vw__sample_linear1(r, x_in, out);
    double x[3];
    int32_t f[3];
    if (!vw__position(x_in, x, f)) {
        memcpy(out, r->grid->background, (size_t)nc * sizeof(float));
        return 0;
    }
    int active;
    switch (kind) {
    case VW_SAMPLER_POINT:
        return vw__point(r, x, out);
    case VW_SAMPLER_QUADRATIC:
        active = vw__quadratic(r, flags, x, f, out);
        break;
    default:
        active = vw__linear(r, x, f, out);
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

/* The dense input box of vw_sample_linear_leaf: voxels lo .. lo + n - 1, x-major. A box
 * only asked about (uniform, inactive) holds no copy and may be larger: it is walked a
 * leaf-sized cell at a time. */
enum { VW_BOX_MAX = 4096, VW_QUERY_MAX = 1 << 21 };
typedef struct vw__box {
    int32_t lo[3], n[3];
    int all_on; /* every voxel of the box is active (vw__box_fill) */
    float v[VW_BOX_MAX];
    uint8_t on[VW_BOX_MAX];
} vw__box;

/* The part s .. e (inclusive) of the box's voxels in the leaf-sized cell at c; hi is the
 * box's last voxel. */
static inline void vw__cell_part(const vw__box *b, const int32_t hi[3], const int32_t c[3],
                                 int32_t s[3], int32_t e[3]) {
    for (int a = 0; a < 3; ++a) {
        s[a] = c[a] > b->lo[a] ? c[a] : b->lo[a];
        e[a] = c[a] + 7 < hi[a] ? c[a] + 7 : hi[a];
    }
}

static inline void vw__box_last(const vw__box *b, int32_t hi[3]) {
    for (int a = 0; a < 3; ++a)
        hi[a] = b->lo[a] + b->n[a] - 1;
}

/* 1 if a voxel of the box is active: then a stencil in it may weigh one. */
static int vw__box_any_active(vw_nano_reader *r, const vw__box *b) {
    int32_t hi[3], c[3], s[3], e[3];
    vw__box_last(b, hi);
    for (c[0] = b->lo[0] & ~7; c[0] <= hi[0]; c[0] += 8)
        for (c[1] = b->lo[1] & ~7; c[1] <= hi[1]; c[1] += 8)
            for (c[2] = b->lo[2] & ~7; c[2] <= hi[2]; c[2] += 8) {
                vw__cell_part(b, hi, c, s, e);
                const vw_nano_region *region = vw__region(r, s[0], s[1], s[2]);
                if (!region->values) {
                    if (region->tile_active) return 1;
                    continue;
                }
                unsigned run = ((2u << (e[2] - s[2])) - 1u) << (s[2] & 7);
                for (int32_t i = s[0]; i <= e[0]; ++i)
                    for (int32_t j = s[1]; j <= e[1]; ++j) {
                        uint32_t n0 = ((uint32_t)(i & 7) << 6) | ((uint32_t)(j & 7) << 3);
                        if ((unsigned)(region->mask[n0 >> 6] >> (n0 & 63)) & run) return 1;
                    }
            }
    return 0;
}

/* Copies the input over the box, one region lookup per leaf-sized cell it overlaps.
 * Returns 0 if a tile holds -0.0: the one-region path returns a tile's value as it is,
 * where a lerp of eight -0.0 gives +0.0 (the box's voxels are lerped). */
static int vw__box_fill(vw_nano_reader *r, vw__box *b) {
    int32_t hi[3], cell[3], s[3], e[3], nyz = b->n[1] * b->n[2];
    vw__box_last(b, hi);
    b->all_on = 1;
    for (cell[0] = b->lo[0] & ~7; cell[0] <= hi[0]; cell[0] += 8)
        for (cell[1] = b->lo[1] & ~7; cell[1] <= hi[1]; cell[1] += 8)
            for (cell[2] = b->lo[2] & ~7; cell[2] <= hi[2]; cell[2] += 8) {
                vw__cell_part(b, hi, cell, s, e);
                const vw_nano_region *c = vw__region(r, s[0], s[1], s[2]);
                if (!c->values) {
                    uint32_t bits;
                    memcpy(&bits, c->tile, sizeof bits);
                    if (bits == 0x80000000u) return 0;
                }
                for (int32_t i = s[0]; i <= e[0]; ++i)
                    for (int32_t j = s[1]; j <= e[1]; ++j) {
                        int32_t m = (i - b->lo[0]) * nyz + (j - b->lo[1]) * b->n[2] - b->lo[2];
                        if (!c->values) {
                            float value = c->tile[0];
                            b->all_on &= c->tile_active;
                            for (int32_t k = s[2]; k <= e[2]; ++k)
                                b->v[m + k] = value;
                            memset(&b->on[m + s[2]], c->tile_active, (size_t)(e[2] - s[2] + 1));
                            continue;
                        }
                        uint32_t n0 = ((uint32_t)(i & 7) << 6) | ((uint32_t)(j & 7) << 3);
                        uint64_t word = c->mask[n0 >> 6] >> (n0 & 63);
                        unsigned run = (2u << (e[2] - s[2])) - 1u; /* the bits of k = s .. e */
                        b->all_on &= ((unsigned)(word >> (s[2] & 7)) & run) == run;
                        for (int32_t k = s[2]; k <= e[2]; ++k) {
                            b->v[m + k] = c->values[n0 + (uint32_t)(k & 7)];
                            b->on[m + k] = (uint8_t)((word >> (k & 7)) & 1u);
                        }
                    }
            }
    return 1;
}

/* 1 if every leaf-sized cell of the box lies in a tile of one value (bit for bit) and one
 * active state: then every stencil in it gives that value and state (a lerp of eight equal
 * values is the value; an infinite one falls back to the nearest voxel, the same value),
 * except -0.0, which a lerp makes +0.0 (left to vw__box_fill). Stops at the first cell
 * that differs. */
static int vw__box_uniform(vw_nano_reader *r, const vw__box *b, float *value, int *active) {
    uint32_t first = 0x80000000u;
    for (int32_t ci = b->lo[0] & ~7; ci < b->lo[0] + b->n[0]; ci += 8)
        for (int32_t cj = b->lo[1] & ~7; cj < b->lo[1] + b->n[1]; cj += 8)
            for (int32_t ck = b->lo[2] & ~7; ck < b->lo[2] + b->n[2]; ck += 8) {
                const vw_nano_region *c =
                    vw__region(r, ci > b->lo[0] ? ci : b->lo[0], cj > b->lo[1] ? cj : b->lo[1],
                               ck > b->lo[2] ? ck : b->lo[2]);
                uint32_t bits;
                if (c->values) return 0;
                memcpy(&bits, c->tile, sizeof bits);
                if (first == 0x80000000u) { /* the first cell (a -0.0 one stops here too) */
                    first = bits, *value = c->tile[0], *active = c->tile_active;
                    if (bits == 0x80000000u) return 0;
                } else if (bits != first || c->tile_active != *active) {
                    return 0;
                }
            }
    return 1;
}

/* vw__sample_linear1 from the box that holds the stencil of the snapped x (floor f). */
static inline int vw__box_sample(const vw__box *b, const double x[3], const int32_t f[3],
                                 float *out) {
    double u = x[0] - f[0], v = x[1] - f[1], w = x[2] - f[2];
    int32_t nz = b->n[2], nyz = b->n[1] * nz;
    int32_t m = ((f[0] - b->lo[0]) * b->n[1] + (f[1] - b->lo[1])) * nz + (f[2] - b->lo[2]);
    const float *p = b->v + m;
    const uint8_t *a = b->on + m;
    unsigned on = 0xFFu; /* corner 0 always weighs: all active, the voxel is */
    if (!b->all_on)
        on = (unsigned)a[0] | (unsigned)a[1] << 1 | (unsigned)a[nz] << 2 |
             (unsigned)a[nz + 1] << 3 | (unsigned)a[nyz] << 4 | (unsigned)a[nyz + 1] << 5 |
             (unsigned)a[nyz + nz] << 6 | (unsigned)a[nyz + nz + 1] << 7;
    *out = vw__lerp1(p[0], p[1], p[nz], p[nz + 1], p[nyz], p[nyz + 1], p[nyz + nz], p[nyz + nz + 1],
                     u, v, w);
    if (!isfinite(*out)) { /* the nearest voxel, round(x) (vw__point): a corner */
        int32_t di = (int32_t)round(x[0]) - f[0], dj = (int32_t)round(x[1]) - f[1],
                dk = (int32_t)round(x[2]) - f[2];
        *out = p[di * nyz + dj * nz + dk];
    }
    return (on & vw__linear_weighing(u, v, w)) != 0;
}

/* The dense box for positions whose coordinates lie in [lo, hi]: floor of lo .. floor of
 * hi + VW_SNAP (snapping raises the floor of a coordinate within VW_SNAP below an integer
 * to it, never lowers one) + 1 (the stencil's reach); twice VW_SNAP for the rounding of
 * the sum. 0 if it holds more than VW_BOX_MAX voxels, or lies outside VW_COORD_LIMIT, or
 * is empty or not a number. */
static int vw__box_of(const double lo[3], const double hi[3], size_t max, vw__box *b) {
    size_t voxels = 1;
    for (int a = 0; a < 3; ++a) {
        if (!(lo[a] <= hi[a] && lo[a] > -VW_COORD_LIMIT && hi[a] < VW_COORD_LIMIT)) return 0;
        b->lo[a] = (int32_t)floor(lo[a]);
        b->n[a] = (int32_t)floor(hi[a] + 2.0 * VW_SNAP) - b->lo[a] + 2;
        voxels *= (size_t)b->n[a];
        if (voxels > max) return 0;
    }
    return 1;
}

/* The dense box around the wanted positions p of a leaf (vw_sample_linear_leaf), or 0
 * (vw__box_of; also if none is wanted, or one is not a number). */
static int vw__leaf_box(const double (*p)[3], int sx, int sy, const uint64_t want[8], vw__box *b) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    int nan = 0;
    for (int row = 0; row < 64; ++row) { /* row (x<<3)|y: 8 bits of want, 8 positions */
        unsigned bits = (unsigned)(want[row >> 3] >> ((row & 7) * 8)) & 0xFFu;
        if (!bits) continue;
        const double(*x)[3] = &p[(row >> 3) * sx + (row & 7) * sy];
        for (int z = 0; z < 8; ++z)
            if (bits >> z & 1u)
                for (int a = 0; a < 3; ++a) {
                    lo[a] = x[z][a] < lo[a] ? x[z][a] : lo[a];
                    hi[a] = x[z][a] > hi[a] ? x[z][a] : hi[a];
                    nan |= x[z][a] != x[z][a];
                }
    }
    return !nan && vw__box_of(lo, hi, VW_BOX_MAX, b);
}

int vw_sample_linear_uniform(vw_nano_reader *r, const double lo[3], const double hi[3],
                             float *value, int *active) {
    vw__box b;
    return vw__box_of(lo, hi, VW_QUERY_MAX, &b) && vw__box_uniform(r, &b, value, active);
}

int vw_sample_linear_inactive(vw_nano_reader *r, const double lo[3], const double hi[3]) {
    vw__box b;
    return vw__box_of(lo, hi, VW_QUERY_MAX, &b) && !vw__box_any_active(r, &b);
}

int vw_sample_linear_one_value(vw_nano_reader *r, const double lo[3], const double hi[3],
                               float *value, int *active) {
    if (vw_sample_linear_uniform(r, lo, hi, value, active)) return 1;
    if (!vw_sample_linear_inactive(r, lo, hi)) return 0;
    *value = r->grid->background[0], *active = 0;
    return 1;
}

void vw_sample_linear_leaf(vw_nano_reader *r, const double (*p)[3], int sx, int sy,
                           const uint64_t want[8], float out[512], uint64_t on[8]) {
    vw__box b;
    float background = r->grid->background[0], value = 0.0f;
    int boxed = vw__leaf_box(p, sx, sy, want, &b), active = 0;
    if (boxed && vw__box_uniform(r, &b, &value, &active)) { /* inside one tile's value */
        for (int n = 0; n < 512; ++n)
            out[n] = want[n >> 6] >> (n & 63) & 1u ? value : background;
        for (int word = 0; word < 8; ++word)
            on[word] = active ? want[word] : 0;
        return;
    }
    if (boxed && !vw__box_any_active(r, &b)) { /* no stencil weighs a voxel: all inactive */
        for (int n = 0; n < 512; ++n)
            out[n] = background;
        memset(on, 0, 8 * sizeof *on);
        return;
    }
    boxed = boxed && vw__box_fill(r, &b);
    for (int word = 0; word < 8; ++word) {
        uint64_t bits = 0;
        for (int t = 0; t < 64; ++t) {
            int n = word << 6 | t;
            out[n] = background;
            if (!(want[word] >> t & 1u)) continue;
            const double *x_in = p[word * sx + (t >> 3) * sy + (t & 7)];
            if (boxed) {
                double x[3];
                int32_t f[3];
                for (int a = 0; a < 3; ++a)
                    x[a] = vw__snap(x_in[a], &f[a]);
                active = vw__box_sample(&b, x, f, &out[n]);
            } else {
                active = vw__sample_linear1(r, x_in, &out[n]);
            }
            bits |= (uint64_t)active << t;
        }
        on[word] = bits;
    }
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
