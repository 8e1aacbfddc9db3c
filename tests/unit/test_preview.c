/* The preview renderer (src/preview): Beer-Lambert through the demo fog sphere and through
 * an exact slab, the EXR read back with OpenEXRCore, the PNG decoded by hand (signature,
 * IHDR, chunk CRCs, stored deflate blocks, Adler-32, a pixel), slices, side-by-side pairs,
 * and the one-line errors (missing grid, empty grid, too large, unwritable target). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <math.h>
#include <openexr.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/nano_reader.h"
#include "preview/preview.h"
#include "preview/preview_post.h"
#include "vw_volume.h"

#define assert_close(a, b, tol)                                                                    \
    do {                                                                                           \
        double a_ = (a), b_ = (b);                                                                 \
        if (!(fabs(a_ - b_) <= (tol)))                                                             \
            fail_msg("%s = %.9g, expected %.9g (tolerance %.3g)", #a, a_, b_, (double)(tol));      \
    } while (0)

/* The demo sphere: centre at the origin (a voxel centre), radius R = 20 voxels. */
static const double R = 1.0, H = 0.05;
/* createLevelSetSphere's narrow band is 3 voxels; sdfToFogVolume ramps the density from
 * 0 at the surface to 1 at 3 voxels inside (linearly), so the sphere is uniform density 1
 * except for that ramp, which removes 3 voxels * 1/2 of thickness on each side. */
static const double RAMP = 3.0;

static char dir[256], sphere_path[300], slab_path[300], far_path[300], empty_path[300];
static vw_file *sphere, *slab, *far_apart, *empty;

static void must(int rc, const char *what, const char *err) {
    if (rc) fail_msg("%s: %s", what, err);
}

/* Replaces the demo grid by leaves of constant density 1 at the given origins. */
static void write_leaves(const char *path, const int32_t (*origins)[3], int n) {
    char err[512] = "";
    vw_out_grid *out = vw_out_grid_create(sphere, 0);
    assert_non_null(out);
    uint64_t mask[8];
    memset(mask, 0xFF, sizeof mask);
    for (int l = 0; l < n; ++l) {
        float *v = NULL;
        vw_leaf *leaf = vw_leaf_new(out, origins[l], &v);
        assert_non_null(leaf);
        for (int q = 0; q < 512; ++q)
            v[q] = 1.0f;
        vw_leaf_set_mask(leaf, mask);
        vw_out_grid_add_leaf(out, leaf);
    }
    vw_finish_opts fo = {0, 0, 0, VW_LEVELSET_RENORMALIZE};
    must(vw_out_grid_finish(out, &fo, err, sizeof err), "finish", err);
    must(vw_file_write(path, sphere, &out, 1, err, sizeof err), "write", err);
    vw_out_grid_free(out);
}

static int setup(void **state) {
    (void)state;
    char err[512] = "";
    snprintf(dir, sizeof dir, "/tmp/vw_test_preview_XXXXXX");
    if (!mkdtemp(dir)) return -1;
    snprintf(sphere_path, sizeof sphere_path, "%s/sphere.vdb", dir);
    snprintf(slab_path, sizeof slab_path, "%s/slab.vdb", dir);
    snprintf(far_path, sizeof far_path, "%s/far.vdb", dir);
    snprintf(empty_path, sizeof empty_path, "%s/empty.vdb", dir);
    const double c[3] = {0, 0, 0};
    if (vw_make_demo_volume(sphere_path, c, R, H, err, sizeof err) ||
        vw_file_open(sphere_path, &sphere, err, sizeof err)) {
        fprintf(stderr, "demo volume: %s\n", err);
        return -1;
    }
    /* slab: x 0..15, y 0..15, z 0..23 of density 1 */
    int32_t slab_leaves[12][3];
    int n = 0;
    for (int x = 0; x < 16; x += 8)
        for (int y = 0; y < 16; y += 8)
            for (int z = 0; z < 24; z += 8) {
                slab_leaves[n][0] = x, slab_leaves[n][1] = y, slab_leaves[n][2] = z;
                ++n;
            }
    write_leaves(slab_path, (const int32_t(*)[3])slab_leaves, n);
    const int32_t far_leaves[2][3] = {{0, 0, 0}, {20000, 0, 0}};
    write_leaves(far_path, far_leaves, 2);
    write_leaves(empty_path, NULL, 0);
    if (vw_file_open(slab_path, &slab, err, sizeof err) ||
        vw_file_open(far_path, &far_apart, err, sizeof err) ||
        vw_file_open(empty_path, &empty, err, sizeof err)) {
        fprintf(stderr, "open: %s\n", err);
        return -1;
    }
    return 0;
}

static int teardown(void **state) {
    (void)state;
    vw_file_close(sphere);
    vw_file_close(slab);
    vw_file_close(far_apart);
    vw_file_close(empty);
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *e;
        char p[600];
        while ((e = readdir(d))) {
            if (e->d_name[0] == '.') continue;
            snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
            unlink(p);
        }
        closedir(d);
    }
    rmdir(dir);
    return 0;
}

static const float *pixel(const vw_image *img, int col, int row) {
    assert_true(col >= 0 && col < img->width && row >= 0 && row < img->height);
    return img->rgba + ((size_t)row * (size_t)img->width + (size_t)col) * 4u;
}

/* Pixel of index (u, v) in the frame. */
static const float *pixel_at(const vw_image *img, const vw_preview_frame *fr, int u, int v) {
    return pixel(img, u - fr->u0, fr->v0 - v);
}

static int tmp_files_left(void) {
    int n = 0;
    DIR *d = opendir(dir);
    struct dirent *e;
    while (d && (e = readdir(d)))
        n += strstr(e->d_name, ".tmp-") != NULL;
    if (d) closedir(d);
    return n;
}

/* ---- Beer-Lambert ------------------------------------------------------------------ */

static void test_sphere_centre_beer_lambert(void **state) {
    (void)state;
    const double sigmas[2] = {1.0, 0.7};
    for (int s = 0; s < 2; ++s) {
        vw_preview_opts o = vw_preview_opts_default();
        o.density_scale = sigmas[s];
        vw_image img;
        vw_preview_frame fr;
        vw_error err = {0};
        must(vw_preview_render(sphere, &o, &img, &fr, &err), "render", err.message);
        assert_int_equal(fr.axis, 2);
        assert_int_equal(fr.u_axis, 0);
        assert_int_equal(fr.v_axis, 1);
        const vw_grid_info *g = vw_file_grid(sphere, 0);
        assert_int_equal(img.width, g->active_bbox.max[0] - g->active_bbox.min[0] + 1 + 4);
        assert_int_equal(img.height, g->active_bbox.max[1] - g->active_bbox.min[1] + 1 + 4);

        /* The centre pixel looks through the diameter 2R: a uniform sphere of density 1
         * gives 1 - exp(-sigma 2R); the demo's surface ramp takes RAMP/2 voxels off each
         * side. Discretisation: within one voxel of thickness. */
        const double sigma = sigmas[s];
        const double D = 2.0 * R - RAMP * H;
        const double expect = 1.0 - exp(-sigma * D);
        const double tol = sigma * H * exp(-sigma * (D - H)); /* d/dD of 1-exp(-sigma D) * H */
        const float *c = pixel_at(&img, &fr, 0, 0);
        assert_close(c[0], expect, tol);
        assert_close(c[1], c[0], 0.0);
        assert_close(c[2], c[0], 0.0);
        assert_close(c[3], expect, tol);
        /* ... and is exactly Beer-Lambert of the voxels it crosses */
        vw_nano_grid ng;
        assert_int_equal(vw_grid_load(g, NULL, 0), 0);
        assert_int_equal(vw_nano_grid_init(&ng, g->nano_data, g->nano_bytes), 0);
        vw_nano_reader r;
        vw_nano_reader_init(&r, &ng);
        double tau = 0.0;
        for (int k = fr.w_lo; k <= fr.w_hi; ++k) {
            float v;
            vw_nano_get(&r, 0, 0, k, &v);
            tau += sigma * (v > 0.0f ? v : 0.0) * H;
        }
        assert_close(c[0], 1.0 - exp(-tau), 2e-6);
        assert_close(c[3], 1.0 - exp(-tau), 2e-6);
        /* a pixel outside the sphere (the corner of the frame) is 0 */
        const float *o0 = pixel(&img, 0, 0);
        for (int q = 0; q < 4; ++q)
            assert_close(o0[q], 0.0, 0.0);
        /* just outside the sphere on the x axis: 0; just inside: > 0 */
        assert_close(pixel_at(&img, &fr, 21, 0)[0], 0.0, 0.0);
        assert_true(pixel_at(&img, &fr, 15, 0)[0] > 0.1f);
        vw_image_free(&img);
    }
}

static void test_slab_exact(void **state) {
    (void)state;
    /* A uniform slab, density 1, 24 voxels deep along z and 16 along x. */
    for (int axis = 0; axis < 3; axis += 2) {
        vw_preview_opts o = vw_preview_opts_default();
        o.axis = axis;
        o.density_scale = 0.9;
        vw_image img;
        vw_preview_frame fr;
        vw_error err = {0};
        must(vw_preview_render(slab, &o, &img, &fr, &err), "render", err.message);
        const double D = (axis == 2 ? 24 : 16) * H;
        const double expect = 1.0 - exp(-0.9 * D);
        /* x view: y right, z up; z view: x right, y up */
        const int u = 5, v = 5;
        assert_close(pixel_at(&img, &fr, u, v)[0], expect, 1e-6);
        assert_close(pixel_at(&img, &fr, u, v)[3], expect, 1e-6);
        assert_close(pixel_at(&img, &fr, -1, v)[0], 0.0, 0.0);
        assert_close(pixel(&img, img.width - 1, img.height - 1)[3], 0.0, 0.0);
        if (axis == 0) {
            assert_int_equal(img.width, 16 + 4);  /* y */
            assert_int_equal(img.height, 24 + 4); /* z */
        }
        vw_image_free(&img);
    }
}

/* ---- files ------------------------------------------------------------------------- */

static void read_exr_pixel(const char *path, int width, int height, int col, int row,
                           float rgba[4]) {
    exr_context_t ctx = NULL;
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    assert_int_equal(exr_start_read(&ctx, path, &init), EXR_ERR_SUCCESS);
    const exr_attr_chlist_t *ch = NULL;
    assert_int_equal(exr_get_channels(ctx, 0, &ch), EXR_ERR_SUCCESS);
    assert_int_equal(ch->num_channels, 4);
    const char *sorted[4] = {"A", "B", "G", "R"};
    for (int c = 0; c < 4; ++c) {
        assert_string_equal(ch->entries[c].name.str, sorted[c]);
        assert_int_equal(ch->entries[c].pixel_type, EXR_PIXEL_FLOAT);
    }
    exr_attr_box2i_t dw;
    assert_int_equal(exr_get_data_window(ctx, 0, &dw), EXR_ERR_SUCCESS);
    assert_int_equal(dw.max.x - dw.min.x + 1, width);
    assert_int_equal(dw.max.y - dw.min.y + 1, height);

    exr_chunk_info_t ci;
    assert_int_equal(exr_read_scanline_chunk_info(ctx, 0, dw.min.y + row, &ci), EXR_ERR_SUCCESS);
    float *buf = calloc((size_t)ci.width * (size_t)ci.height * 4u, sizeof(float));
    assert_non_null(buf);
    exr_decode_pipeline_t dec = EXR_DECODE_PIPELINE_INITIALIZER;
    assert_int_equal(exr_decoding_initialize(ctx, 0, &ci, &dec), EXR_ERR_SUCCESS);
    for (int c = 0; c < dec.channel_count; ++c) {
        exr_coding_channel_info_t *cc = &dec.channels[c];
        int k = strcmp(cc->channel_name, "R") == 0   ? 0
                : strcmp(cc->channel_name, "G") == 0 ? 1
                : strcmp(cc->channel_name, "B") == 0 ? 2
                                                     : 3;
        cc->decode_to_ptr = (uint8_t *)(buf + k);
        cc->user_pixel_stride = 16;
        cc->user_line_stride = 16 * ci.width;
        cc->user_bytes_per_element = 4;
        cc->user_data_type = EXR_PIXEL_FLOAT;
    }
    assert_int_equal(exr_decoding_choose_default_routines(ctx, 0, &dec), EXR_ERR_SUCCESS);
    assert_int_equal(exr_decoding_run(ctx, 0, &dec), EXR_ERR_SUCCESS);
    exr_decoding_destroy(ctx, &dec);
    int line = dw.min.y + row - ci.start_y;
    memcpy(rgba, buf + ((size_t)line * (size_t)ci.width + (size_t)col) * 4u, 4 * sizeof(float));
    free(buf);
    exr_finish(&ctx);
}

static unsigned char *slurp(const char *path, size_t *n) {
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    fseek(fp, 0, SEEK_END);
    long len = ftell(fp);
    fseek(fp, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)len + 1);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)len, fp), (size_t)len);
    fclose(fp);
    *n = (size_t)len;
    return b;
}

static uint32_t be32(const unsigned char *p) {
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static uint32_t crc32_of(const unsigned char *p, size_t n) {
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
        c ^= p[i];
        for (int k = 0; k < 8; ++k)
            c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    }
    return ~c;
}

/* Decodes our PNG (8-bit RGB, stored deflate blocks only) into *rgb; checks every CRC and
 * the Adler-32. Returns the IHDR size. */
static void decode_png(const char *path, uint32_t *w, uint32_t *h, unsigned char **rgb) {
    size_t n;
    unsigned char *b = slurp(path, &n);
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    assert_true(n > 8 + 25);
    assert_memory_equal(b, sig, 8);
    assert_int_equal(be32(b + 8), 13);
    assert_memory_equal(b + 12, "IHDR", 4);
    *w = be32(b + 16);
    *h = be32(b + 20);
    assert_int_equal(b[24], 8); /* depth */
    assert_int_equal(b[25], 2); /* RGB */
    unsigned char *z = malloc(n);
    size_t zn = 0;
    size_t at = 8;
    int seen_end = 0;
    while (at + 12 <= n) {
        uint32_t len = be32(b + at);
        assert_true(at + 12 + len <= n);
        assert_int_equal(crc32_of(b + at + 4, len + 4), be32(b + at + 8 + len));
        if (memcmp(b + at + 4, "IDAT", 4) == 0) {
            memcpy(z + zn, b + at + 8, len);
            zn += len;
        }
        if (memcmp(b + at + 4, "IEND", 4) == 0) seen_end = 1;
        at += 12 + len;
    }
    assert_true(seen_end);
    assert_int_equal(at, n);
    /* zlib: header, stored blocks, Adler-32 */
    assert_true(zn >= 2 + 5 + 4);
    assert_int_equal((z[0] * 256 + z[1]) % 31, 0);
    assert_int_equal(z[0] & 0x0F, 8);
    size_t raw_n = (size_t)*h * (1 + 3 * (size_t)*w);
    unsigned char *raw = malloc(raw_n + 1);
    size_t rn = 0, p = 2;
    for (;;) {
        assert_true(p + 5 <= zn);
        int final = z[p] & 1;
        assert_int_equal((z[p] >> 1) & 3, 0); /* stored */
        unsigned len = z[p + 1] | (unsigned)z[p + 2] << 8;
        unsigned nlen = z[p + 3] | (unsigned)z[p + 4] << 8;
        assert_int_equal(len, (~nlen) & 0xFFFFu);
        p += 5;
        assert_true(p + len <= zn && rn + len <= raw_n);
        memcpy(raw + rn, z + p, len);
        rn += len;
        p += len;
        if (final) break;
    }
    assert_int_equal(rn, raw_n);
    uint32_t a = 1, s2 = 0;
    for (size_t i = 0; i < rn; ++i) {
        a = (a + raw[i]) % 65521u;
        s2 = (s2 + a) % 65521u;
    }
    assert_true(p + 4 == zn);
    assert_int_equal(be32(z + p), (s2 << 16) | a);
    *rgb = malloc((size_t)*w * *h * 3u + 1);
    for (uint32_t y = 0; y < *h; ++y) {
        const unsigned char *line = raw + (size_t)y * (1 + 3 * (size_t)*w);
        assert_int_equal(line[0], 0); /* filter none */
        memcpy(*rgb + (size_t)y * *w * 3u, line + 1, (size_t)*w * 3u);
    }
    free(raw);
    free(z);
    free(b);
}

static int srgb8(double c) {
    c = c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
    return (int)(c * 255.0 + 0.5);
}

static void test_exr_and_png_files(void **state) {
    (void)state;
    char exr[400], png[400];
    snprintf(exr, sizeof exr, "%s/sphere.exr", dir);
    snprintf(png, sizeof png, "%s/sphere.png", dir);
    vw_preview_opts o = vw_preview_opts_default();
    vw_error err = {0};
    must(vw_preview_file(sphere, &o, exr, png, &err), "preview", err.message);
    assert_int_equal(tmp_files_left(), 0);
    vw_image img;
    vw_preview_frame fr;
    must(vw_preview_render(sphere, &o, &img, &fr, &err), "render", err.message);
    int col = 0 - fr.u0, row = fr.v0 - 0;

    float px[4];
    read_exr_pixel(exr, img.width, img.height, col, row, px);
    const float *want = pixel(&img, col, row);
    for (int q = 0; q < 4; ++q)
        assert_close(px[q], want[q], 0.0);
    assert_close(px[0], 1.0 - exp(-(2.0 * R - RAMP * H)), H * exp(-(2.0 * R - (RAMP + 1) * H)));
    read_exr_pixel(exr, img.width, img.height, 0, img.height - 1, px);
    for (int q = 0; q < 4; ++q)
        assert_close(px[q], 0.0, 0.0);
    /* the last rows (a partial ZIP chunk of 16 lines) came through too */
    read_exr_pixel(exr, img.width, img.height, col, img.height - 3, px);
    assert_close(px[3], pixel(&img, col, img.height - 3)[3], 0.0);

    uint32_t w, h;
    unsigned char *rgb;
    decode_png(png, &w, &h, &rgb);
    assert_int_equal(w, (uint32_t)img.width);
    assert_int_equal(h, (uint32_t)img.height);
    const unsigned char *p8 = rgb + ((size_t)row * w + (size_t)col) * 3u;
    assert_int_equal(p8[0], srgb8(want[0]));
    assert_int_equal(p8[1], p8[0]);
    assert_int_equal(rgb[0], 0);
    free(rgb);
    vw_image_free(&img);
}

static void test_slice(void **state) {
    (void)state;
    vw_preview_opts o = vw_preview_opts_default();
    o.has_slice = 1;
    o.slice = 0;
    vw_image img;
    vw_preview_frame fr;
    vw_error err = {0};
    must(vw_preview_render(sphere, &o, &img, &fr, &err), "render", err.message);
    assert_int_equal(fr.w_lo, 0);
    const float *c = pixel_at(&img, &fr, 0, 0); /* interior: active tile of 1 */
    assert_close(c[0], 1.0, 0.0);
    assert_close(c[3], 1.0, 0.0);
    const float *ramp = pixel_at(&img, &fr, 19, 0); /* 1 voxel inside: 1/3 */
    assert_close(ramp[0], 1.0 / 3.0, 1e-5);
    assert_close(ramp[3], 1.0, 0.0);
    assert_close(pixel_at(&img, &fr, 20, 0)[3], 0.0, 0.0); /* outside: inactive */
    assert_close(pixel(&img, 0, 0)[3], 0.0, 0.0);
    vw_image_free(&img);

    char png[400];
    snprintf(png, sizeof png, "%s/slice.png", dir);
    must(vw_preview_file(sphere, &o, NULL, png, &err), "slice png", err.message);
    uint32_t w, h;
    unsigned char *rgb;
    decode_png(png, &w, &h, &rgb);
    int col = 0 - fr.u0, row = fr.v0;
    assert_int_equal(rgb[((size_t)row * w + (size_t)col) * 3u], 255); /* max value */
    free(rgb);

    o.slice = 25; /* past the active bbox (|k| <= 19) */
    assert_int_equal(vw_preview_render(sphere, &o, &img, &fr, &err), 2);
    assert_non_null(strstr(err.message, "slice 25"));
}

static void test_pair(void **state) {
    (void)state;
    char png[400], exr[400];
    snprintf(png, sizeof png, "%s/pair.png", dir);
    snprintf(exr, sizeof exr, "%s/pair.exr", dir);
    vw_preview_opts o = vw_preview_opts_default();
    vw_error err = {0};
    must(vw_preview_pair(sphere, slab, &o, exr, png, &err), "pair", err.message);
    const vw_ibox *a = &vw_file_grid(sphere, 0)->active_bbox,
                  *b = &vw_file_grid(slab, 0)->active_bbox;
    int umin = a->min[0] < b->min[0] ? a->min[0] : b->min[0];
    int umax = a->max[0] > b->max[0] ? a->max[0] : b->max[0];
    int vmin = a->min[1] < b->min[1] ? a->min[1] : b->min[1];
    int vmax = a->max[1] > b->max[1] ? a->max[1] : b->max[1];
    int fw = umax - umin + 1 + 4, fh = vmax - vmin + 1 + 4;
    uint32_t w, h;
    unsigned char *rgb;
    decode_png(png, &w, &h, &rgb);
    assert_int_equal(w, (uint32_t)(2 * fw + 2));
    assert_int_equal(h, (uint32_t)fh);
    free(rgb);
    /* left: sphere centre; right: the slab at (5, 5), same framing */
    int col = 0 - (umin - 2), row = (vmax + 2) - 0;
    float px[4];
    vw_image img;
    vw_preview_frame fr;
    must(vw_preview_render(sphere, &o, &img, &fr, &err), "render", err.message);
    read_exr_pixel(exr, 2 * fw + 2, fh, col, row, px);
    assert_close(px[0], pixel_at(&img, &fr, 0, 0)[0], 0.0);
    vw_image_free(&img);
    read_exr_pixel(exr, 2 * fw + 2, fh, fw + 2 + (5 - (umin - 2)), (vmax + 2) - 5, px);
    assert_close(px[0], 1.0 - exp(-24 * H), 1e-6);
    read_exr_pixel(exr, 2 * fw + 2, fh, fw, row, px); /* the gap */
    assert_close(px[3], 0.0, 0.0);
    /* one side empty: a blank half */
    must(vw_preview_pair(slab, empty, &o, NULL, png, &err), "pair with empty", err.message);
    assert_int_equal(vw_preview_pair(empty, empty, &o, NULL, png, &err), 2);
    assert_non_null(strstr(err.message, "both empty"));
}

/* ---- errors ------------------------------------------------------------------------ */

static void test_missing_grid(void **state) {
    (void)state;
    char exr[400], want[700];
    snprintf(exr, sizeof exr, "%s/missing.exr", dir);
    vw_preview_opts o = vw_preview_opts_default();
    o.grid = "temperature";
    vw_error err = {0};
    assert_int_equal(vw_preview_file(sphere, &o, exr, NULL, &err), 2);
    snprintf(want, sizeof want, "%s: no grid named temperature", sphere_path);
    assert_string_equal(err.message, want);
    assert_int_equal(access(exr, F_OK), -1);
    o.grid = "density"; /* by name works */
    must(vw_preview_file(sphere, &o, exr, NULL, &err), "by name", err.message);
    assert_int_equal(access(exr, F_OK), 0);
}

static void test_other_errors(void **state) {
    (void)state;
    char exr[400];
    snprintf(exr, sizeof exr, "%s/err.exr", dir);
    vw_preview_opts o = vw_preview_opts_default();
    vw_error err = {0};
    assert_int_equal(vw_preview_file(empty, &o, exr, NULL, &err), 2);
    assert_non_null(strstr(err.message, "is empty"));
    assert_int_equal(vw_preview_file(far_apart, &o, exr, NULL, &err), 2);
    assert_non_null(strstr(err.message, "too large to preview"));
    o.axis = 3;
    assert_int_equal(vw_preview_file(sphere, &o, exr, NULL, &err), 2);
    o = vw_preview_opts_default();
    o.density_scale = -1.0;
    assert_int_equal(vw_preview_file(sphere, &o, exr, NULL, &err), 2);
    o = vw_preview_opts_default();
    assert_int_equal(vw_preview_file(sphere, &o, NULL, NULL, &err), 2);
    assert_int_equal(access(exr, F_OK), -1);
    /* unwritable targets: an error, nothing left behind */
    char bad[400];
    snprintf(bad, sizeof bad, "%s/no/such/dir/x.exr", dir);
    assert_int_equal(vw_preview_file(sphere, &o, bad, NULL, &err), 1);
    assert_non_null(strstr(err.message, bad));
    snprintf(bad, sizeof bad, "%s/no/such/dir/x.png", dir);
    assert_int_equal(vw_preview_file(sphere, &o, NULL, bad, &err), 1);
    /* a directory in the way of the rename: the temporary is removed */
    char d[400];
    snprintf(d, sizeof d, "%s/adir.exr", dir);
    assert_int_equal(mkdir(d, 0755), 0);
    assert_int_equal(vw_preview_file(sphere, &o, d, NULL, &err), 1);
    snprintf(d, sizeof d, "%s/adir.png", dir);
    assert_int_equal(mkdir(d, 0755), 0);
    assert_int_equal(vw_preview_file(sphere, &o, NULL, d, &err), 1);
    assert_int_equal(tmp_files_left(), 0);
    snprintf(d, sizeof d, "%s/adir.exr", dir);
    rmdir(d);
    snprintf(d, sizeof d, "%s/adir.png", dir);
    rmdir(d);
}

/* ---- after the render: turn, scale, lines (preview_post.c) ------------------------- */

static vw_preview_frame post_frame(int w, int h) {
    vw_preview_frame fr;
    memset(&fr, 0, sizeof fr);
    fr.axis = 2, fr.u_axis = 0, fr.v_axis = 1; /* looking along z: x right, y up */
    fr.u0 = 0, fr.v0 = h - 1, fr.width = w, fr.height = h;
    return fr;
}

static const double identity_w2i[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};

static void test_post_turn(void **state) {
    (void)state;
    vw_error err = {0};
    vw_image img;
    must(vw_image_alloc(&img, 4, 2, &err), "alloc", err.message);
    for (int p = 0; p < 8; ++p)
        img.rgba[p * 4] = (float)p; /* pixel (c, r) holds r * 4 + c */
    vw_preview_frame fr = post_frame(4, 2);
    vw_preview_opts o = vw_preview_opts_default();
    o.up = 0; /* x up: a quarter turn counter-clockwise, so what was right is up */
    must(vw_preview_post(&img, &fr, 1, identity_w2i, &o, &err), "post", err.message);
    assert_int_equal(img.width, 2);
    assert_int_equal(img.height, 4);
    /* the top row shows the old right column (c = 3), old top (r = 0) on the left */
    assert_close(img.rgba[0], 3.0, 0);
    assert_close(img.rgba[4], 7.0, 0);
    /* the bottom row: the old left column */
    assert_close(img.rgba[(3 * 2 + 0) * 4], 0.0, 0);
    assert_close(img.rgba[(3 * 2 + 1) * 4], 4.0, 0);
    o.up = 2; /* the view axis itself */
    assert_int_equal(vw_preview_post(&img, &fr, 1, identity_w2i, &o, &err), 2);
    assert_non_null(strstr(err.message, "must differ from the view axis"));
    vw_image_free(&img);
}

static void test_post_scale_and_lines(void **state) {
    (void)state;
    vw_error err = {0};
    vw_image img;
    must(vw_image_alloc(&img, 10, 10, &err), "alloc", err.message);
    vw_preview_frame fr = post_frame(10, 10);
    vw_preview_line line = {{2, 5, 0}, {7, 5, 0}, {1, 0, 0}};
    vw_preview_opts o = vw_preview_opts_default();
    o.size = 40;
    o.lines[0] = &line, o.line_count[0] = 1;
    must(vw_preview_post(&img, &fr, 1, identity_w2i, &o, &err), "post", err.message);
    assert_int_equal(img.width, 40);
    assert_int_equal(img.height, 40);
    /* y = 5 is row 9 - 5 = 4, centre 4.5 pixels down: 18 at scale 4; x 2..7 -> 10..30 */
    const float *on = img.rgba + ((size_t)18 * 40 + 20) * 4,
                *off = img.rgba + ((size_t)30 * 40 + 20) * 4,
                *beyond = img.rgba + ((size_t)18 * 40 + 36) * 4;
    assert_close(on[0], 1.0, 0);
    assert_close(on[3], 1.0, 0);
    assert_close(off[0], 0.0, 0);
    assert_close(beyond[0], 0.0, 0);
    vw_image_free(&img);
    /* size < 0: at least that many pixels, never smaller */
    must(vw_image_alloc(&img, 10, 5, &err), "alloc", err.message);
    fr = post_frame(10, 5);
    o = vw_preview_opts_default();
    o.size = -512;
    must(vw_preview_post(&img, &fr, 1, identity_w2i, &o, &err), "post", err.message);
    assert_int_equal(img.width, 512);
    assert_int_equal(img.height, 256);
    vw_image_free(&img);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_centre_beer_lambert),
        cmocka_unit_test(test_slab_exact),
        cmocka_unit_test(test_exr_and_png_files),
        cmocka_unit_test(test_slice),
        cmocka_unit_test(test_pair),
        cmocka_unit_test(test_missing_grid),
        cmocka_unit_test(test_other_errors),
        cmocka_unit_test(test_post_turn),
        cmocka_unit_test(test_post_scale_and_lines),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
