/* exr_write.c - RGBA float scanline EXR through OpenEXRCore, written to a temporary name
 * in the target folder and renamed over the target when complete. */
#include "core/temp_file.h"
#include "preview/preview.h"

#include <openexr.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef VOXWARP_VERSION
#define VOXWARP_VERSION "?"
#endif

typedef struct vw__exr_msg {
    char text[256]; /* the first message OpenEXR reported */
} vw__exr_msg;

static void vw__exr_handler(exr_const_context_t ctxt, exr_result_t code, const char *msg) {
    void *ud = NULL;
    if (exr_get_user_data(ctxt, &ud) != EXR_ERR_SUCCESS || !ud) return;
    vw__exr_msg *m = ud;
    if (!m->text[0])
        snprintf(m->text, sizeof m->text, "%s", msg ? msg : exr_get_default_error_message(code));
}

static int vw__exr_fail(vw_error *err, const char *path, const vw__exr_msg *m, exr_result_t rc,
                        const char *step) {
    const char *why = m->text[0] ? m->text : exr_get_default_error_message(rc);
    return vw_fail(err, 1, "%s: cannot write EXR (%s): %s", path, step, why ? why : "error");
}

/* Writes img into the already created file tmp. */
static int vw__exr_write_to(const char *tmp, const char *path, const vw_image *img, vw_error *err) {
    vw__exr_msg msg;
    memset(&msg, 0, sizeof msg);
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.error_handler_fn = vw__exr_handler;
    init.user_data = &msg;
    exr_context_t ctx = NULL;
    exr_result_t r = exr_start_write(&ctx, tmp, EXR_WRITE_FILE_DIRECTLY, &init);
    if (r != EXR_ERR_SUCCESS) return vw__exr_fail(err, path, &msg, r, "open");

    static const char *const names[4] = {"R", "G", "B", "A"};
    int part = 0;
    int rc = 0;
    const char *step = "header";
    r = exr_add_part(ctx, "rgba", EXR_STORAGE_SCANLINE, &part);
    if (r == EXR_ERR_SUCCESS)
        r = exr_initialize_required_attr_simple(ctx, part, img->width, img->height,
                                                EXR_COMPRESSION_ZIP);
    for (int c = 0; c < 4 && r == EXR_ERR_SUCCESS; ++c)
        r = exr_add_channel(ctx, part, names[c], EXR_PIXEL_FLOAT, EXR_PERCEPTUALLY_LOGARITHMIC, 1,
                            1);
    if (r == EXR_ERR_SUCCESS)
        r = exr_attr_set_string(ctx, part, "software", "voxwarp " VOXWARP_VERSION " preview");
    if (r == EXR_ERR_SUCCESS) r = exr_write_header(ctx);

    int32_t lines = 1;
    if (r == EXR_ERR_SUCCESS) r = exr_get_scanlines_per_chunk(ctx, part, &lines);
    exr_encode_pipeline_t enc = EXR_ENCODE_PIPELINE_INITIALIZER;
    int have_enc = 0;
    const size_t line_bytes = (size_t)img->width * 4u * sizeof(float);
    for (int y = 0; y < img->height && r == EXR_ERR_SUCCESS; y += lines) {
        step = "pixels";
        exr_chunk_info_t cinfo;
        r = exr_write_scanline_chunk_info(ctx, part, y, &cinfo);
        if (r != EXR_ERR_SUCCESS) break;
        r = have_enc ? exr_encoding_update(ctx, part, &cinfo, &enc)
                     : exr_encoding_initialize(ctx, part, &cinfo, &enc);
        if (r != EXR_ERR_SUCCESS) break;
        const uint8_t *row =
            (const uint8_t *)(img->rgba + (size_t)(cinfo.start_y) * (size_t)img->width * 4u);
        for (int c = 0; c < enc.channel_count; ++c) {
            exr_coding_channel_info_t *ch = &enc.channels[c];
            int k = 0;
            while (k < 4 && strcmp(ch->channel_name, names[k]) != 0)
                ++k;
            if (k == 4) {
                r = EXR_ERR_INVALID_ARGUMENT;
                break;
            }
            ch->user_bytes_per_element = 4;
            ch->user_data_type = EXR_PIXEL_FLOAT;
            ch->user_pixel_stride = 4 * (int32_t)sizeof(float);
            ch->user_line_stride = (int32_t)line_bytes;
            ch->encode_from_ptr = row + (size_t)k * sizeof(float);
        }
        if (r != EXR_ERR_SUCCESS) break;
        if (!have_enc) {
            have_enc = 1;
            r = exr_encoding_choose_default_routines(ctx, part, &enc);
            if (r != EXR_ERR_SUCCESS) break;
        }
        r = exr_encoding_run(ctx, part, &enc);
    }
    if (have_enc || enc.channels) exr_encoding_destroy(ctx, &enc);
    if (r != EXR_ERR_SUCCESS) rc = vw__exr_fail(err, path, &msg, r, step);
    exr_result_t fr = exr_finish(&ctx);
    if (!rc && fr != EXR_ERR_SUCCESS) rc = vw__exr_fail(err, path, &msg, fr, "close");
    return rc;
}

int vw_preview_write_exr(const char *path, const vw_image *img, vw_error *err) {
    if (!img || !img->rgba || img->width <= 0 || img->height <= 0)
        return vw_fail(err, 1, "%s: no image to write", path ? path : "(null)");
    size_t tmplen = strlen(path) + 64;
    char *tmp = malloc(tmplen);
    if (!tmp) return vw_fail(err, 1, "%s: out of memory", path);
    int fd = vw_temp_open(path, tmp, tmplen, err);
    if (fd < 0) {
        free(tmp);
        return err ? (err->code ? err->code : 1) : 1;
    }
    close(fd); /* OpenEXR reopens it by name */
    int rc = vw__exr_write_to(tmp, path, img, err);
    if (rc)
        vw_temp_discard(tmp);
    else
        rc = vw_temp_commit(tmp, path, err);
    free(tmp);
    return rc;
}
