/* voxwarp preview IN.vdb OUT.exr [--grid NAME] [--axis x|y|z] [--up x|y|z] [--size N]
 *                 [--slice INDEX] [--png] */
#include "cli/cli.h"

#include "preview/preview.h"
#include "vw_volume.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void vw__preview_help(void) {
    printf("usage: voxwarp preview IN.vdb OUT.exr [--grid NAME] [--axis x|y|z] [--up x|y|z]\n"
           "                       [--size N] [--slice INDEX] [--png] [--density-scale S] [--quiet]\n\n"
           "Renders a grid orthographically along an axis: fog as emission-absorption, level\n"
           "sets shaded, vec3 grids by magnitude; --slice writes one slice of raw values.\n"
           "--png also writes OUT.png beside the EXR (or OUT itself if it ends in .png).\n\n"
           "  --axis A     look along index axis A (default z; y with --up z)\n"
           "  --up A       the axis shown upwards (Blender and Houdini scenes: --up z or y)\n"
           "  --size N     the picture's longer side in pixels (default: one pixel per voxel,\n"
           "               scaled up to at least 512)\n"
           "  --quiet      taken as by every command (preview prints nothing but errors)\n");
}

int vw_cli_parse_axis(const char *text, int *axis, vw_error *err) {
    if (strlen(text) == 1 && text[0] >= 'x' && text[0] <= 'z') {
        *axis = text[0] - 'x';
        return 0;
    }
    return vw_fail(err, 2, "--axis: expected x, y or z, got \"%s\"", text);
}

/* OUT.exr -> OUT.png (or OUT + ".png"). */
void vw_cli_png_path(const char *exr, char *png, size_t n) {
    snprintf(png, n, "%s", exr);
    char *dot = strrchr(png, '.');
    char *slash = strrchr(png, '/');
    if (dot && (!slash || dot > slash)) *dot = '\0';
    strncat(png, ".png", n - strlen(png) - 1);
}

int vw_cmd_preview(int argc, char **argv) {
    vw_preview_opts o = vw_preview_opts_default();
    const char *pos[2];
    int npos = 0, png = 0, axis_given = 0;
    o.size = -VW_CLI_PICTURE_MIN;
    vw_error err = {0};
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            vw__preview_help();
            return VW_EXIT_OK;
        }
        int takes = strcmp(a, "--grid") == 0 || strcmp(a, "--axis") == 0 ||
                    strcmp(a, "--slice") == 0 || strcmp(a, "--density-scale") == 0 ||
                    strcmp(a, "--up") == 0 || strcmp(a, "--size") == 0;
        if (takes && i + 1 >= argc) return vw_cli_fail(VW_EXIT_USAGE, "%s needs a value", a);
        long n;
        if (strcmp(a, "--png") == 0) {
            png = 1;
        } else if (strcmp(a, "--quiet") == 0 || strcmp(a, "-q") == 0) {
            /* nothing to silence: preview writes no progress and no notes */
        } else if (strcmp(a, "--grid") == 0) {
            o.grid = argv[++i];
        } else if (strcmp(a, "--axis") == 0) {
            if (vw_cli_parse_axis(argv[++i], &o.axis, &err)) return vw_cli_report(&err);
            axis_given = 1;
        } else if (strcmp(a, "--up") == 0) {
            if (vw_cli_parse_axis(argv[++i], &o.up, &err)) return vw_cli_report(&err);
        } else if (strcmp(a, "--size") == 0) {
            if (vw_cli_parse_int(a, argv[++i], 16, VW_PREVIEW_MAX_SIDE, &n, &err))
                return vw_cli_report(&err);
            o.size = (int)n;
        } else if (strcmp(a, "--slice") == 0) {
            if (vw_cli_parse_int(a, argv[++i], -2000000000L, 2000000000L, &n, &err))
                return vw_cli_report(&err);
            o.slice = (int)n, o.has_slice = 1;
        } else if (strcmp(a, "--density-scale") == 0) {
            if (vw_cli_parse_double(a, argv[++i], &o.density_scale, &err))
                return vw_cli_report(&err);
        } else {
            int r = vw_cli_take_positional("preview", NULL, a, pos, &npos, 2);
            if (r) return r;
        }
    }
    if (vw_cli_check_positional("preview", "IN.vdb OUT.exr", npos, 2)) return VW_EXIT_USAGE;
    if (o.up >= 0 && !axis_given) o.axis = o.up == 2 ? 1 : 2; /* z up: seen from the side */
    if (o.up >= 0 && o.up == o.axis)
        return vw_cli_fail(VW_EXIT_USAGE, "--up %c: must differ from --axis %c", "xyz"[o.up],
                           "xyz"[o.axis]);
    const char *out = pos[1];
    size_t len = strlen(out);
    int out_is_png = len > 4 && strcmp(out + len - 4, ".png") == 0;
    char png_path[4096];
    vw_cli_png_path(out, png_path, sizeof png_path);
    if (vw_cli_check_output(out, &err)) return vw_cli_report(&err);
    vw_file *in = NULL;
    char msg[VW_ERROR_MAX];
    if (vw_file_open(pos[0], &in, msg, sizeof msg)) return vw_cli_fail(VW_EXIT_FAILURE, "%s", msg);
    int rc = vw_preview_file(in, &o, out_is_png ? NULL : out, (png || out_is_png) ? png_path : NULL,
                             &err);
    vw_file_close(in);
    return rc ? vw_cli_report(&err) : VW_EXIT_OK;
}
