/* preview.h - quick look at a grid: an orthographic render (or one slice of raw values)
 * written as an RGBA float EXR and / or an 8-bit sRGB PNG.
 *
 * View and framing
 *   The view looks along `axis` (0 x, 1 y, 2 z) of the grid's INDEX space, orthographic,
 *   one pixel per voxel. The viewer sits on the + side of the axis and looks towards -axis;
 *   the image's right is index axis u = (axis + 1) % 3 and its up is v = (axis + 2) % 3
 *   (z view: x right, y up; x view: y right, z up; y view: z right, x up), so the picture
 *   is never mirrored. Rows are stored top to bottom: pixel (col, row) shows the column of
 *   voxels u = u0 + col, v = v0 - row (see vw_preview_frame). The framed region is the
 *   grid's active index bbox plus VW_PREVIEW_BORDER voxels on every side of the image.
 *
 * Renders (no slice)
 *   fog / unknown-class float grids, vec3 grids (their magnitude): emission-absorption,
 *     marched voxel by voxel along the axis, step ds = world length of one voxel along the
 *     axis (|column `axis` of index_to_world|), sigma = density_scale, density clamped >= 0:
 *         L = 0, T = 1; per voxel:  L += T * (1 - exp(-sigma*rho*ds));  T *= exp(-sigma*rho*ds)
 *     i.e. unit emission per unit density, L += T*sigma*rho*ds integrated exactly over the
 *     step, so a uniform slab of density rho and thickness D gives exactly
 *         L = 1 - exp(-sigma * rho * D)          (Beer-Lambert)
 *     R = G = B = L, A = 1 - T_final (equal to L for this emission model).
 *   level sets: the first sign change between consecutive voxels along the ray (from the
 *     viewer), linearly interpolated; shaded 0.1 + 0.9 * max(0, n.l) with n the normalised
 *     central-difference gradient at the voxel nearest the hit and l a fixed light from the
 *     upper left of the viewer (view frame (right, up, towards viewer) = (-1, 1, 2)/sqrt 6).
 *     R = G = B = shade, A = 1 where hit; 0, 0 where the ray misses.
 * Slice (has_slice)
 *   the voxels of index `slice` along the axis, raw values: float -> R = G = B = value,
 *   vec3 -> R, G, B = x, y, z; A = 1 for active voxels, 0 for inactive ones.
 *
 * Files
 *   EXR: scanline, ZIP, 32-bit float channels R, G, B, A (linear, unchanged values).
 *   PNG: 8-bit RGB. Renders are clamped to [0, 1] and sRGB encoded (they are already
 *   composited over black). Slices are normalised instead, linearly (no sRGB curve):
 *   x / max|x| when every value is >= 0, 0.5 + 0.5 * x / max|x| otherwise (max over the
 *   active pixels' R, G, B), inactive pixels black.
 *   Both are written to a temporary name in the target folder and renamed over the target
 *   only when complete; a failure removes the temporary and leaves the target untouched.
 *
 * Errors: one line, e.g. "in.vdb: no grid named foo", "in.vdb: grid 'density' is empty",
 * "in.vdb: grid 'density': 20000 x 300 pixels, too large to preview (max 16384 a side)".
 * Code 2 for a bad request (grid name, axis, slice, options), 1 for run-time failures.
 */
#ifndef VW_PREVIEW_H
#define VW_PREVIEW_H

#include <stddef.h>
#include <stdint.h>

#include "core/error.h"
#include "vw_volume.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { VW_PREVIEW_BORDER = 2, VW_PREVIEW_MAX_SIDE = 16384, VW_PREVIEW_PAIR_GAP = 2 };

/* A line in world space drawn over a picture (a feature's geometry). */
typedef struct vw_preview_line {
    double from[3], to[3];
    float rgb[3];
} vw_preview_line;

typedef struct vw_preview_opts {
    size_t struct_size;   /* sizeof(vw_preview_opts); fields past it take their defaults */
    const char *grid;     /* NULL: the first float grid (else the first vec3 grid) */
    int axis;             /* 0 x, 1 y, 2 z: the view direction (default 2) */
    int slice;            /* index along axis, used when has_slice */
    int has_slice;        /* one slice of values instead of a render */
    double density_scale; /* extinction per unit density per world unit, default 1 */
    /* Written pictures (vw_preview_file, vw_preview_pair; not vw_preview_render):
     * size > 0: scaled (bilinear) so that the longer side is `size` pixels; size < 0: scaled
     * up so that it is at least -size (never down); 0 (default): one pixel per voxel. */
    int size;
    /* the index axis shown upwards (not `axis`); -1 (default): (axis + 2) % 3 as above.
     * The other one of u, v is then the image's right, chosen so the picture is not
     * mirrored (up x right = towards the viewer). */
    int up;
    /* lines drawn over the left ([0]) and right ([1], pairs only) picture, 1 px wide after
     * scaling, projected along the view axis through the first grid's transform */
    const vw_preview_line *lines[2];
    int line_count[2];
} vw_preview_opts;

vw_preview_opts vw_preview_opts_default(void);

/* Renders the chosen grid of f and writes exr_path and / or png_path (either may be NULL,
 * not both). Returns 0 or the error code, message in err. */
int vw_preview_file(const vw_file *f, const vw_preview_opts *o, const char *exr_path,
                    const char *png_path, vw_error *err);

/* Side by side: the image of a on the left, b on the right, same scale and framing (the
 * union of both active bboxes; b is mapped into a's index space through world space when
 * the transforms differ, nearest voxel), VW_PREVIEW_PAIR_GAP transparent black columns
 * between them. The grid of b: o->grid, or (NULL) the grid of a's name, else b's first
 * float grid. One empty grid renders as a blank half; both empty is an error. */
int vw_preview_pair(const vw_file *a, const vw_file *b, const vw_preview_opts *o,
                    const char *exr_path, const char *png_path, vw_error *err);

/* ---- lower level: images in memory ------------------------------------------------ */

typedef struct vw_image {
    int width, height;
    float *rgba; /* width * height * 4 floats, row 0 at the top, RGBA interleaved */
} vw_image;

/* Allocates a cleared (0, 0, 0, 0) image. */
int vw_image_alloc(vw_image *img, int width, int height, vw_error *err);
void vw_image_free(vw_image *img);

/* Where the pixels are: column c shows index u0 + c along u_axis, row r shows v0 - r along
 * v_axis; renders integrate index w_lo..w_hi along axis (slices: w_lo = w_hi = slice). */
typedef struct vw_preview_frame {
    int axis, u_axis, v_axis;
    int32_t u0, v0;
    int32_t w_lo, w_hi;
    int width, height;
} vw_preview_frame;

/* Renders into *img (allocated here; vw_image_free it) the grid vw_preview_file would;
 * frame (may be NULL) receives the pixel mapping. */
int vw_preview_render(const vw_file *f, const vw_preview_opts *o, vw_image *img,
                      vw_preview_frame *frame, vw_error *err);

/* Writers (atomic: temporary in the same folder + rename). */
int vw_preview_write_exr(const char *path, const vw_image *img, vw_error *err);
typedef enum vw_tone_mode {
    VW_TONE_CLAMP_SRGB = 0, /* renders: clamp to [0, 1], sRGB encode */
    VW_TONE_NORMALIZE = 1   /* raw values: normalise by the largest |value| (see above) */
} vw_tone_mode;
int vw_preview_write_png(const char *path, const vw_image *img, vw_tone_mode mode, vw_error *err);

#ifdef __cplusplus
}
#endif
#endif
