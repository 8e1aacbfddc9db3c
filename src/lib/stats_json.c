/* The --stats object (contract, "Command line"), shared by the command and the library. */
#include "lib/pipeline.h"

#include <jansson.h>
#include <stdlib.h>

char *vw_stats_json(const vw_warp_stats *s, const vw_run_times *t) {
    json_t *j = json_pack(
        "{s:I, s:I, s:I, s:i, s:I, s:I, s:I, s:I, s:i, s:f, s:{s:f, s:f, s:f, s:f}}",
        "voxels_evaluated", (json_int_t)s->voxels_evaluated, "voxels_active_out",
        (json_int_t)s->voxels_active_out, "mapping_evaluations", (json_int_t)s->mapping_evaluations,
        "threads", s->threads, "blocks", (json_int_t)s->blocks, "blocks_culled",
        (json_int_t)s->blocks_culled, "leaves_uniform", (json_int_t)s->leaves_uniform,
        "voxels_by_value", (json_int_t)s->voxels_by_value, "region_growths", s->region_growths,
        "evaluations_per_voxel",
        s->voxels_active_out ? (double)s->mapping_evaluations / (double)s->voxels_active_out : 0.0,
        "seconds", "read", t->read, "warp", t->warp, "write", t->write, "total", t->total);
    if (j && s->has_forward)
        json_object_set_new(
            j, "inverse",
            json_pack("{s:I, s:I, s:I, s:f}", "solves", (json_int_t)s->inverse_solves,
                      "unresolved_voxels", (json_int_t)s->unresolved_voxels, "folded_voxels",
                      (json_int_t)s->folded_voxels, "max_residual_voxels", s->max_residual_voxels));
    char *text = j ? json_dumps(j, JSON_INDENT(2)) : NULL;
    json_decref(j);
    return text;
}
