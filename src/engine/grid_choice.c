/* grid_choice.c - which grids a warp takes (--grid, --exclude-grid: names or shell
 * patterns) and how a vec3 grid's values are treated (its vector type). */
#include "engine/warp.h"

#include <ctype.h>
#include <fnmatch.h>
#include <string.h>

static int vw__matches_any(const char *const *patterns, int n, const char *name) {
    for (int i = 0; i < n; ++i)
        if (fnmatch(patterns[i], name, 0) == 0) return 1;
    return 0;
}

int vw_warp_selects(const vw_warp_opts *o, const char *name) {
    if (o->exclude && vw__matches_any(o->exclude, o->exclude_count, name)) return 0;
    if (!o->grids || o->grid_count == 0) return 1;
    return vw__matches_any(o->grids, o->grid_count, name);
}

static const char *const vw__type_names[] = {"invariant", "covariant", "covariant-normalize",
                                             "contravariant-relative", "contravariant-absolute"};

int vw_vector_type_parse(const char *name) {
    for (int t = 0; t < 5; ++t)
        if (strcmp(name, vw__type_names[t]) == 0) return t;
    return -1;
}

const char *vw_vector_type_name(vw_vector_type t) {
    return (unsigned)t < 5 ? vw__type_names[t] : "unknown";
}

/* Houdini's pyro and FLIP solvers write "vel", Blender's Mantaflow "velocity" (and its
 * guiding and noise passes "velocity_guide", "velocity_noise"...), both without
 * vector_type; "v" is the short form some exporters use. */
static int vw__velocity_name(const char *name) {
    char low[16];
    size_t n = strlen(name);
    if (n >= sizeof low) n = sizeof low - 1;
    for (size_t i = 0; i < n; ++i)
        low[i] = (char)tolower((unsigned char)name[i]);
    low[n] = '\0';
    return strcmp(low, "v") == 0 || strcmp(low, "vel") == 0 || strcmp(low, "velocity") == 0 ||
           strncmp(low, "velocity_", 9) == 0 || strncmp(low, "vel_", 4) == 0 ||
           strcmp(low, "velocities") == 0;
}

vw_vector_type vw_warp_vector_type(const vw_warp_opts *o, const vw_grid_info *g, const char **why) {
    const char *reason = NULL;
    vw_vector_type t = VW_VEC_INVARIANT;
    for (int i = o->vector_count - 1; i >= 0 && !reason; --i) /* the last declaration wins */
        if (fnmatch(o->vector_names[i], g->name, 0) == 0)
            t = o->vector_types[i], reason = "declared by --vector-type";
    if (!reason && g->vector_type_declared) t = g->vector_type, reason = "its vector_type metadata";
    if (!reason && vw__velocity_name(g->name))
        t = VW_VEC_CONTRAVARIANT_RELATIVE,
        reason = "no vector_type metadata; named as Houdini and Blender name velocities";
    if (!reason) reason = "no vector_type metadata (OpenVDB's default, invariant)";
    if (why) *why = reason;
    return t;
}
