/* morph.h - volume metamorphosis (Lerios, Garfinkle, Levoy 1995): warp A and B onto
 * in-between positions, then blend the two warped volumes voxel by voxel. docs/morph.md
 * describes the user's side; the pieces here, one file each:
 *
 *   morph_sides.c     the warps that take A and B to frame t: every warp of the scene
 *                     interpolated by its class (vw_warp_class.interpolate), or the
 *                     features-only time controls of the paper's §8.1
 *   morph_schedule.c  the blend schedules (linear, smoothstep, opacity), --missing words
 *   morph_plan.c      which grids are blended (by name, --pair, or the only one of a kind),
 *                     kept or left out (once per run)
 *   morph_blend.c     one grid of a frame: two warped grids blended into a new one
 *   morph_frame.c     one frame: warp both in memory, blend, write atomically
 */
#ifndef VW_MORPH_H
#define VW_MORPH_H

#include "core/error.h"
#include "engine/warp.h"
#include "warps/features.h"
#include "vw_volume.h"

/* ---- the warps of frame t ---------------------------------------------------------- */

/* The paper's (Milliron et al. 2002) §8.1 ways to animate a warp, applied to a morph. */
typedef enum vw_time_control {
    VW_TIME_ANIMATE_TARGETS = 0, /* both volumes warp onto the warps interpolated at t */
    VW_TIME_INTERPOLATE_D = 1,   /* A by (1-t) I + t D_AB, B by t I + (1-t) D_BA */
    VW_TIME_STRENGTH = 2,        /* strengths s_i t and s_i (1-t), composition method */
    VW_TIME_PER_FEATURE = 3      /* animate-targets, feature i on its own clock (its
                                    "strength" read as a start delay in [0, 1)) */
} vw_time_control;

/* "animate-targets" | "interpolate-d" | "strength" | "per-feature"; -1 if unknown. */
int vw_time_control_parse(const char *name);
const char *vw_time_control_name(vw_time_control tc);

/* The warp of one side under a features-only time control: feature params (owning their
 * array) and the scale method. */
typedef struct vw_morph_feature_side {
    vw_features_params params;
    vw_scale_method method;
} vw_morph_feature_side;

/* The warps of one side of a frame (a scene the engine runs), owning their params. */
typedef struct vw_morph_side {
    vw_scene scene;
    vw_morph_feature_side *features; /* the features-only time controls' one warp, or NULL */
} vw_morph_side;

/* Builds the warps that take A (side a) and B (side b) to frame t from a scene whose warps
 * take A onto B. animate-targets: warp k of side a is the class's interpolate(NULL, P_k, t);
 * side b is interpolate(P_k, NULL, t) for a one-warp scene whose class has a reverse, else
 * (and for a stack) the reverses P_n..P_1 (interpolate(P_k, NULL, 0), or P_k with "invert"
 * for a class without one) followed by side a's warps. The other controls take exactly one
 * features warp. Errors name the warp ("warps[1] (twist): ...", code 2). */
int vw_morph_sides(const vw_scene *scene, vw_time_control tc, double t, vw_morph_side *a,
                   vw_morph_side *b, vw_error *err);
void vw_morph_side_free(vw_morph_side *s);
/* Can the scene be morphed with this time control? (The check of vw_morph_sides, without
 * building anything: for a usage error before the first frame.) */
int vw_morph_scene_check(const vw_scene *scene, vw_time_control tc, vw_error *err);

/* ---- blend schedules --------------------------------------------------------------- */

typedef enum vw_blend_kind {
    VW_BLEND_LINEAR = 0,     /* w = t */
    VW_BLEND_SMOOTHSTEP = 1, /* w = 3t^2 - 2t^3 */
    VW_BLEND_OPACITY = 2     /* per voxel, transmittance interpolated linearly (below) */
} vw_blend_kind;

typedef struct vw_blend {
    vw_blend_kind kind;
    double depth; /* opacity: K = sigma L, the optical depth of a unit density; <= 0: auto */
} vw_blend;

/* "linear" | "smoothstep" | "opacity" | "opacity:K"; -1 (err set) if unknown. */
int vw_blend_parse(const char *text, vw_blend *b, vw_error *err);
/* B's weight w(t) of linear and smoothstep (opacity: t). */
double vw_blend_weight(vw_blend_kind kind, double t);
/* The opacity schedule for densities a, b (clamped at 0) and optical depth K > 0:
 *     exp(-K rho) = (1 - t) exp(-K a) + t exp(-K b)
 *     rho = -ln((1 - t) e^{-K a} + t e^{-K b}) / K
 * so a slab of thickness L (K = sigma L) fades with a transmittance linear in t. Equal to
 * a when a == b, to a at t = 0 and b at t = 1; tends to the linear blend as K -> 0. */
double vw_blend_opacity(double a, double b, double t, double depth);

/* ---- grids ------------------------------------------------------------------------- */

typedef enum vw_missing_policy {
    VW_MISSING_ERROR = 0, /* a grid in only one input is an error (default) */
    VW_MISSING_A = 1,     /* keep A's grid, warped, unblended */
    VW_MISSING_B = 2,     /* keep B's grid, warped, unblended */
    VW_MISSING_SKIP = 3,  /* leave the grid out */
    VW_MISSING_FADE = 4   /* blend it with an empty grid: it fades out (A) or in (B) */
} vw_missing_policy;

int vw_missing_parse(const char *name); /* "a" | "b" | "skip" | "fade"; -1 if unknown */

/* A per-grid setting from the command line (GRID: a grid of A or of B). */
typedef struct vw_morph_rule {
    const char *grid; /* NULL: every grid */
    int has_blend, has_missing;
    vw_blend blend;
    vw_missing_policy missing;
} vw_morph_rule;

/* --pair A_GRID=B_GRID */
typedef struct vw_morph_pair {
    const char *a, *b;
} vw_morph_pair;

typedef struct vw_morph_grid {
    const char *name; /* A's name if in A, else B's (messages; rules match both) */
    const char *name_a, *name_b;
    int ia, ib;                /* index in A and B, -1 if absent */
    vw_missing_policy missing; /* for grids in one input only */
    vw_blend blend;            /* opacity depth resolved (> 0) */
    int components;
    int level_set;
} vw_morph_grid;

typedef struct vw_morph_plan {
    vw_morph_grid *grids;
    int count;
    int base_b; /* the output holds B's grids (and their names) rather than A's */
    /* Could the output hold A's (B's) grids? At t = 0 (t = 1) a frame is written from that
     * input when it can, so that frame 1 is A and frame N is B, file and all. */
    int a_ok, b_ok;
    const char **warp_a, **warp_b; /* names of the grids each side warps */
    int warp_a_count, warp_b_count;
    /* Grids paired without --pair (the only grid of a kind in each file): for a note. */
    char notes[4][320];
    int note_count;
} vw_morph_plan;

/* Matches the selected float / vec3 grids of a and b: --pair first, then by name, then
 * the only unmatched grid of a kind (fog, level set, vec3) in each file when each file
 * has exactly one grid of that kind (a note says so). Checks kinds, classes, schedules
 * and missing-grid rules. The output keeps the grids of one input (A unless the rules
 * need B's); every error names the grid. */
int vw_morph_plan_build(const vw_file *a, const vw_file *b, const char *const *grids,
                        int grid_count, const vw_morph_pair *pairs, int pair_count,
                        const vw_morph_rule *rules, int rule_count, vw_morph_plan *plan,
                        vw_error *err);
void vw_morph_plan_free(vw_morph_plan *plan);

/* ---- the output's transform -------------------------------------------------------- */

typedef enum vw_morph_space {
    VW_MORPH_SPACE_DEFAULT = 0, /* the inputs' voxel sizes interpolated (docs/morph.md) */
    VW_MORPH_SPACE_VOXEL = 1,   /* --voxel-size S */
    VW_MORPH_SPACE_LIKE = 2     /* --like REF.vdb */
} vw_morph_space;

typedef struct vw_morph_transform {
    vw_morph_space space;
    double voxel_size;
    double like[3][4];
} vw_morph_transform;

/* The output transform of plan grid m at t. Default: one input's transform where the grid
 * is in one input only or both have the same one; else the base input's transform with
 * voxel size (1 - t) dx_A + t dx_B (exactly A's at t = 0 and B's at t = 1). */
void vw_morph_grid_transform(const vw_morph_grid *m, const vw_file *a, const vw_file *b, int base_b,
                             double t, const vw_morph_transform *mt, double out[3][4]);

/* ---- one frame --------------------------------------------------------------------- */

typedef struct vw_morph_opts {
    vw_warp_opts warp; /* sampler, tolerance, threads, cancel, progress ... (grids unused) */
    vw_time_control time_control;
    vw_morph_transform transform;
    /* Called before each stage ("warping A", "warping B", "blending"); may be NULL. */
    void (*stage)(void *user, const char *what);
    void *stage_user;
} vw_morph_opts;

typedef struct vw_morph_stats {
    int warped_a, warped_b; /* 1 if that side needed a warp (not identity, not weight 0) */
    vw_warp_stats warp;     /* both warps together; voxels_active_out: the frame's */
    double warp_seconds, blend_seconds, write_seconds;
} vw_morph_stats;

/* Writes the morph at time t of a and b (files opened once for the whole run) to out_path
 * atomically. The warped grids stay in memory (read back through NanoVDB views). */
int vw_morph_frame(const vw_scene *scene, const vw_morph_plan *plan, const vw_file *a,
                   const vw_file *b, double t, const char *out_path, const vw_morph_opts *opts,
                   vw_morph_stats *stats, vw_error *err);

/* ---- inside the frame (morph_blend.c) ----------------------------------------------- */

/* One side's grid as the blend reads it, already warped onto the frame (or not). */
typedef struct vw_morph_source {
    const vw_grid_info *info; /* NULL: the grid is not in this input */
    double weight;            /* its share of the blend (0 or 1 for kept grids) */
} vw_morph_source;

/* Blends one grid into a new output grid of `base` (grid index base_index) on the
 * transform out_to_world: each side read in its own index space (directly where it is
 * the output's, else through the sampler). */
int vw_morph_blend_grid(const vw_morph_grid *m, const vw_file *base, int base_index,
                        const double out_to_world[3][4], const vw_morph_source *a,
                        const vw_morph_source *b, double t, const vw_morph_opts *o,
                        vw_out_grid **out, vw_error *err);

#endif
