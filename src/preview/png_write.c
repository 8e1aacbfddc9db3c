/* png_write.c - 8-bit RGB PNG without any library: the zlib stream is made of stored
 * (uncompressed) deflate blocks, with our own CRC-32 (chunks) and Adler-32 (zlib). One
 * stored block per IDAT chunk, streamed row by row, so memory stays at one row + 64 KiB. */
#include "core/temp_file.h"
#include "preview/preview.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

enum { VW__STORED_MAX = 65535 };

static uint32_t vw__crc_table[256];
static pthread_once_t vw__crc_once = PTHREAD_ONCE_INIT;

static void vw__crc_make(void) {
    for (uint32_t n = 0; n < 256; ++n) {
        uint32_t c = n;
        for (int k = 0; k < 8; ++k)
            c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        vw__crc_table[n] = c;
    }
}

static uint32_t vw__crc(uint32_t crc, const uint8_t *p, size_t n) {
    crc = ~crc;
    for (size_t i = 0; i < n; ++i)
        crc = vw__crc_table[(crc ^ p[i]) & 0xFFu] ^ (crc >> 8);
    return ~crc;
}

static void vw__be32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)(v >> 24);
    p[1] = (uint8_t)(v >> 16);
    p[2] = (uint8_t)(v >> 8);
    p[3] = (uint8_t)v;
}

typedef struct vw__png {
    FILE *fp;
    int failed;
    int header_done; /* zlib header emitted */
    uint32_t adler_a, adler_b;
    size_t fill;
    uint8_t block[2 + 5 + VW__STORED_MAX + 4]; /* zlib hdr, block hdr, data, adler */
} vw__png;

/* A chunk whose data is split in two pieces (so IDAT data needs no copy). */
static void vw__chunk(vw__png *w, const char type[4], const uint8_t *data, size_t n) {
    uint8_t head[8];
    vw__be32(head, (uint32_t)n);
    memcpy(head + 4, type, 4);
    uint32_t crc = vw__crc(0, head + 4, 4);
    crc = vw__crc(crc, data, n);
    uint8_t tail[4];
    vw__be32(tail, crc);
    if (fwrite(head, 1, 8, w->fp) != 8 || (n && fwrite(data, 1, n, w->fp) != n) ||
        fwrite(tail, 1, 4, w->fp) != 4)
        w->failed = 1;
}

/* Emits the buffered data as one stored block in one IDAT chunk. */
static void vw__flush(vw__png *w, int final) {
    /* Data sits at block + 7; headers are laid out just before it. */
    uint8_t *data = w->block + 7;
    uint8_t *start = data - 5;
    start[0] = final ? 1u : 0u; /* BFINAL, BTYPE 00 = stored */
    start[1] = (uint8_t)(w->fill & 0xFFu);
    start[2] = (uint8_t)(w->fill >> 8);
    start[3] = (uint8_t)(~w->fill & 0xFFu);
    start[4] = (uint8_t)((~w->fill >> 8) & 0xFFu);
    if (!w->header_done) {
        start -= 2;
        start[0] = 0x78; /* CM 8, 32K window */
        start[1] = 0x01; /* no dictionary, fastest; (0x78 * 256 + 0x01) % 31 == 0 */
        w->header_done = 1;
    }
    size_t n = (size_t)(data + w->fill - start);
    if (final) {
        vw__be32(data + w->fill, (w->adler_b << 16) | w->adler_a);
        n += 4;
    }
    vw__chunk(w, "IDAT", start, n);
    w->fill = 0;
}

static void vw__put(vw__png *w, const uint8_t *p, size_t n) {
    while (n) {
        size_t room = VW__STORED_MAX - w->fill;
        size_t take = n < room ? n : room;
        uint8_t *dst = w->block + 7 + w->fill;
        memcpy(dst, p, take);
        /* Adler-32, reduced often enough that the sums cannot overflow */
        for (size_t i = 0; i < take;) {
            size_t run = take - i < 5552 ? take - i : 5552;
            for (size_t k = 0; k < run; ++k) {
                w->adler_a += dst[i + k];
                w->adler_b += w->adler_a;
            }
            w->adler_a %= 65521u;
            w->adler_b %= 65521u;
            i += run;
        }
        w->fill += take;
        p += take;
        n -= take;
        if (w->fill == VW__STORED_MAX) vw__flush(w, 0);
    }
}

static uint8_t vw__byte(double x) {
    if (!(x > 0.0)) return 0;
    if (x >= 1.0) return 255;
    return (uint8_t)(x * 255.0 + 0.5);
}

static double vw__srgb(double c) {
    if (!(c > 0.0)) return 0.0;
    if (c >= 1.0) return 1.0;
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

static int vw__png_body(vw__png *w, const vw_image *img, vw_tone_mode mode, uint8_t *row) {
    static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    if (fwrite(sig, 1, 8, w->fp) != 8) return -1;
    uint8_t ihdr[13];
    vw__be32(ihdr, (uint32_t)img->width);
    vw__be32(ihdr + 4, (uint32_t)img->height);
    ihdr[8] = 8;  /* bit depth */
    ihdr[9] = 2;  /* colour type RGB */
    ihdr[10] = 0; /* deflate */
    ihdr[11] = 0; /* adaptive filtering (we use filter 0 everywhere) */
    ihdr[12] = 0; /* no interlace */
    vw__chunk(w, "IHDR", ihdr, sizeof ihdr);

    double scale = 1.0, bias = 0.0;
    if (mode == VW_TONE_NORMALIZE) {
        double maxabs = 0.0;
        int negative = 0;
        size_t n = (size_t)img->width * (size_t)img->height;
        for (size_t i = 0; i < n; ++i) {
            const float *px = img->rgba + i * 4u;
            if (!(px[3] > 0.0f)) continue;
            for (int c = 0; c < 3; ++c) {
                double v = px[c];
                if (!isfinite(v)) continue;
                if (v < 0.0) negative = 1;
                if (fabs(v) > maxabs) maxabs = fabs(v);
            }
        }
        if (!(maxabs > 0.0)) maxabs = 1.0;
        scale = negative ? 0.5 / maxabs : 1.0 / maxabs;
        bias = negative ? 0.5 : 0.0;
    }
    for (int y = 0; y < img->height && !w->failed; ++y) {
        const float *src = img->rgba + (size_t)y * (size_t)img->width * 4u;
        row[0] = 0; /* filter: none */
        for (int x = 0; x < img->width; ++x) {
            const float *px = src + (size_t)x * 4u;
            uint8_t *dst = row + 1 + (size_t)x * 3u;
            for (int c = 0; c < 3; ++c) {
                if (mode == VW_TONE_NORMALIZE) {
                    double v = px[c];
                    if (isnan(v)) v = 0.0;
                    dst[c] = px[3] > 0.0f ? vw__byte(bias + scale * v) : 0;
                } else {
                    dst[c] = vw__byte(vw__srgb(px[c]));
                }
            }
        }
        vw__put(w, row, 1 + (size_t)img->width * 3u);
    }
    vw__flush(w, 1);
    vw__chunk(w, "IEND", NULL, 0);
    return w->failed ? -1 : 0;
}

int vw_preview_write_png(const char *path, const vw_image *img, vw_tone_mode mode, vw_error *err) {
    if (!img || !img->rgba || img->width <= 0 || img->height <= 0)
        return vw_fail(err, 1, "%s: no image to write", path ? path : "(null)");
    pthread_once(&vw__crc_once, vw__crc_make);
    size_t tmplen = strlen(path) + 64;
    char *tmp = malloc(tmplen);
    vw__png *w = calloc(1, sizeof *w);
    uint8_t *row = malloc(1 + (size_t)img->width * 3u);
    if (!tmp || !w || !row) {
        free(tmp);
        free(w);
        free(row);
        return vw_fail(err, 1, "%s: out of memory", path);
    }
    int rc = 0;
    int fd = vw_temp_open(path, tmp, tmplen, err);
    if (fd < 0) {
        rc = err && err->code ? err->code : 1;
        goto done;
    }
    w->fp = fdopen(fd, "wb");
    if (!w->fp) {
        rc = vw_fail(err, 1, "%s: cannot open the temporary PNG: %s", path, strerror(errno));
        close(fd);
        vw_temp_discard(tmp);
        goto done;
    }
    w->adler_a = 1;
    w->adler_b = 0;
    int body = vw__png_body(w, img, mode, row);
    int saved = errno;
    int closed = fclose(w->fp);
    if (body != 0 || closed != 0) {
        rc = vw_fail(err, 1, "%s: cannot write PNG: %s", path, strerror(body != 0 ? saved : errno));
        vw_temp_discard(tmp);
    } else {
        rc = vw_temp_commit(tmp, path, err);
    }
done:
    free(tmp);
    free(w);
    free(row);
    return rc;
}
