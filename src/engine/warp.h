/* warp.h - warp every selected grid of a file: the tiled, multithreaded inverse-mapping
 * sampler. One mapping evaluation per output voxel serves every grid that shares a
 * transform; each grid's output topology follows its own input (contract, "Sampling and
 * the output grid").
 *
 *   vw_warp_opts o = vw_warp_opts_default();
 *   vw_warp_result r;
 *   if (vw_warp_file(in, &scene, &o, &r, &err)) ...
 *   vw_file_write(out_path, in, r.outs, r.count, ...);
 *   vw_warp_result_free(&r);
 */
#ifndef VW_WARP_H
#define VW_WARP_H

#include "core/sampler.h"
#include "scene/scene.h"
#include "vw_volume.h"

#include <signal.h>
#include <stdint.h>

typedef enum vw_vector_mode {
    VW_VECTORS_TRANSFORM = 0, /* by the warp's local Jacobian, per the grid's vector_type */
    VW_VECTORS_SAMPLE = 1     /* plain sampling */
} vw_vector_mode;

typedef struct vw_warp_opts {
    size_t struct_size;
    vw_sampler_kind sampler;
    double tolerance; /* output voxels */
    int exact;
    int threads; /* 0: all cores */
    vw_vector_mode vectors;
    int conserve_mass;        /* fog density × det(J) of the inverse mapping */
    const char *const *grids; /* names to warp (NULL: every float and vec3 grid) */
    int grid_count;
    double frame;        /* animation time handed to construction functions */
    uint64_t max_voxels; /* 0: no limit */
    uint64_t max_memory; /* bytes; 0: the machine's memory (vw_memory_limit) */
    /* Bricks: only slab brick_index (1..brick_count) of brick_count of the output, cut
     * along the longest axis of each group's output block range (docs/bricks.md); the
     * grids are left unfinished (no pruning, no level-set rebuild) for vw_bricks_merge.
     * 0, 0: the whole output. */
    int brick_index, brick_count;
    volatile sig_atomic_t *cancel;
    void (*progress)(void *user, uint64_t done, uint64_t total);
    void *progress_user;
    /* grid selection: `grids` and `exclude` hold names or shell patterns (fnmatch: * ? [..]) */
    const char *const *exclude; /* grids never warped (copied through unchanged) */
    int exclude_count;
    /* vector types declared for grids by name, overriding the file's metadata */
    const char *const *vector_names;
    const vw_vector_type *vector_types;
    int vector_count;
    /* the output keeps the input's index domain: nothing active outside the union of the
     * active bounding boxes of the file's grids (for caches with a fixed domain) */
    int clip_to_input;
    /* one line about what the engine decided for a grid (no "voxwarp:" prefix); NULL: none */
    void (*note)(void *user, const char *text);
    void *note_user;
    /* The output's transform (--voxel-size, --like; engine/out_transform.h): asked once per
     * group of grids sharing a transform, for its first grid; returns 1 with out
     * (index -> world) set, 0 to keep the input's. NULL: every grid keeps its own. */
    int (*out_transform)(void *user, const vw_file *in, int grid, double out[3][4]);
    void *out_transform_user;
    /* voxwarp map: every group of grids also yields its displacement map (result.maps,
     * engine/displacement_map.h) over the union of its output grids' active voxels */
    int map;
    /* how a level set is made an SDF again after a warp that stretches distances unevenly
     * (--levelset-finish): renormalised over its band (default) or rebuilt through a mesh */
    vw_levelset_finish levelset_finish;
} vw_warp_opts;

typedef struct vw_warp_stats {
    uint64_t voxels_evaluated;    /* output voxels visited (not culled) */
    uint64_t voxels_active_out;   /* active voxels of all output grids */
    uint64_t mapping_evaluations; /* exact evaluations of D */
    uint64_t blocks, blocks_culled;
    int threads;
    int region_growths;
    /* warps defined forward, inverted by the engine (contract's "inverse" stats) */
    int has_forward;
    uint64_t inverse_solves, unresolved_voxels, folded_voxels;
    double max_residual_voxels;
    /* output leaves written as one value without sampling: their positions map into
     * input tiles of one value (vw_lattice.uniform) */
    uint64_t leaves_uniform;
    /* output voxels of cubes filled where their values, not their positions, were proved
     * (vw_lattice.by_value) */
    uint64_t voxels_by_value;
} vw_warp_stats;

typedef struct vw_warp_result {
    vw_out_grid **outs;
    vw_finish_opts *finish; /* how each output grid is (bricks: is to be) finished */
    int count;
    /* A digest of what decides the output (options, each group's block range and mapping,
     * the input grids): equal for the bricks of one warp, different for other warps. */
    uint64_t fingerprint;
    vw_warp_stats stats;
    vw_out_grid **maps; /* opts.map: one displacement map per group, finished */
    int map_count;
} vw_warp_result;

vw_warp_opts vw_warp_opts_default(void);
/* The world box of the active voxels of the grids these options warp: what "space":
 * "bbox" scenes are relative to. */
void vw_warp_box(const vw_file *in, const vw_warp_opts *opts, vw_scene_box *box);
/* 0, or 2 with "IN: no grid named X; the file has ..." if a --grid name or pattern matches
 * no grid of the file (vw_warp_file checks this first too). */
int vw_warp_check_grids(const vw_file *in, const vw_warp_opts *opts, vw_error *err);
/* Is grid `name` warped under these options (--grid and --exclude-grid)? */
int vw_warp_selects(const vw_warp_opts *o, const char *name);
/* How a vec3 grid's values are treated: its declared (--vector-type) or stored vector_type,
 * else the convention that velocity grids named vel, velocity or v are contravariant-
 * relative (Houdini, Blender); `why` gets a short reason (static text). */
vw_vector_type vw_warp_vector_type(const vw_warp_opts *o, const vw_grid_info *g, const char **why);
/* "invariant", "covariant", "covariant-normalize", "contravariant-relative",
 * "contravariant-absolute" -> the type; -1 if unknown. */
int vw_vector_type_parse(const char *name);
const char *vw_vector_type_name(vw_vector_type t);
int vw_warp_file(const vw_file *in, const vw_scene *scene, const vw_warp_opts *opts,
                 vw_warp_result *result, vw_error *err);
/* vw_warp_file for a caller that owns `in` and writes only the result's outputs (not the
 * warped grids' inputs): each warped grid's input data is freed as soon as its group is
 * warped, before the outputs are finished (vw_release.h), which lowers the peak memory of
 * a level-set warp by the input's NanoVDB copy. `in` stays open for writing the result. */
int vw_warp_file_releasing_input(vw_file *in, const vw_scene *scene, const vw_warp_opts *opts,
                                 vw_warp_result *result, vw_error *err);
void vw_warp_result_free(vw_warp_result *r);

#endif
