/* warp_example.c - the complete example of docs/library.md: warp IN.vdb by a scene given
 * as JSON text, print what the output holds and the statistics, write OUT.vdb.
 *
 *   cc warp_example.c $(pkg-config --cflags --libs voxwarp) -o warp_example
 *   ./warp_example in.vdb out.vdb
 */
#include <voxwarp.h>

#include <stdio.h>

/* a shear of x by y and a shift of half a unit */
static const char scene_json[] = "{\"voxwarp\": 1, \"warps\": [{\"type\": \"affine\","
                                 " \"matrix\": [[1, 0.25, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0]]}]}";

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s IN.vdb OUT.vdb\n", argv[0]);
        return 2;
    }
    printf("voxwarp %s\n", voxwarp_version());

    voxwarp_scene_t scene = NULL;
    voxwarp_volume_t in = NULL, out = NULL;
    voxwarp_warp_options_t opts;
    voxwarp_stats_t stats = {.struct_size = sizeof stats};
    char *json = NULL;
    voxwarp_warp_options_init(&opts);
    opts.threads = 2;

    voxwarp_result_t r;
    if ((r = voxwarp_scene_parse(scene_json, "example scene", &scene)) != VOXWARP_OK ||
        (r = voxwarp_volume_open(argv[1], &in)) != VOXWARP_OK ||
        (r = voxwarp_warp(scene, in, &opts, &out, &stats)) != VOXWARP_OK ||
        (r = voxwarp_volume_write(out, argv[2])) != VOXWARP_OK ||
        (r = voxwarp_stats_json(&stats, &json)) != VOXWARP_OK) {
        fprintf(stderr, "voxwarp: %s (%s)\n", voxwarp_last_message(), voxwarp_result_message(r));
    } else {
        for (int i = 0; i < voxwarp_volume_grid_count(out); ++i) {
            voxwarp_grid_info_t g = {.struct_size = sizeof g};
            if (voxwarp_volume_grid_info(out, i, &g) == VOXWARP_OK)
                printf("grid %s: %llu active voxels\n", g.name,
                       (unsigned long long)g.active_voxels);
        }
        printf("%s\n", json);
    }
    voxwarp_free(json);
    voxwarp_volume_close(out);
    voxwarp_volume_close(in);
    voxwarp_scene_free(scene);
    return voxwarp_result_exit_status(r);
}
