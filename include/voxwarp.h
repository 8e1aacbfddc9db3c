/* voxwarp.h - the voxwarp library: volumetric warps of OpenVDB files, after Milliron,
 * Jensen, Barzel and Finkelstein, "A Framework for Geometric Warps and Deformations"
 * (ACM TOG 2002). The `voxwarp` command is built on the same code. docs/library.md.
 *
 * Usage first:
 *
 *   voxwarp_scene_t scene = NULL;
 *   voxwarp_warp_options_t opts;
 *   voxwarp_stats_t stats;
 *   voxwarp_warp_options_init(&opts);
 *   opts.threads = 4;
 *   stats.struct_size = sizeof stats;
 *   if (voxwarp_scene_read("bend.json", &scene) != VOXWARP_OK ||
 *       voxwarp_warp_files(scene, "in.vdb", "out.vdb", &opts, &stats) != VOXWARP_OK)
 *       fprintf(stderr, "voxwarp: %s\n", voxwarp_last_message());
 *   voxwarp_scene_free(scene);
 *
 * Conventions (the style of OpenEXRCore):
 *   - Objects are opaque handles (voxwarp_scene_t, voxwarp_volume_t), freed by their own
 *     function; freeing NULL does nothing.
 *   - Every function that can fail returns a voxwarp_result_t: VOXWARP_OK (0) or the kind
 *     of failure. The detailed one-line message (no trailing newline, naming the file,
 *     grid or JSON path at fault, the very text the command prints after "voxwarp: ") is
 *     kept per thread until the next failing call of that thread: voxwarp_last_message().
 *     voxwarp_result_message() gives the generic text of a code.
 *   - Option and statistics structs start with `size_t struct_size`, set by their _init
 *     function (or by the caller to sizeof): a library newer than the caller reads only the
 *     fields the caller knows and leaves the others at their defaults.
 *   - A failed call leaves no output file and no temporary file behind, and never touches
 *     an input. Outputs are written to a temporary name in the target folder and renamed
 *     when complete.
 *   - Handles may be used from several threads as long as no handle is freed while another
 *     thread uses it; one warp uses opts.threads worker threads of its own.
 */
#ifndef VOXWARP_H
#define VOXWARP_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32)
#define VOXWARP_API
#else
#define VOXWARP_API __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- version ------------------------------------------------------------------------ */

#define VOXWARP_VERSION_MAJOR 0
#define VOXWARP_VERSION_MINOR 1
#define VOXWARP_VERSION_PATCH 0

/* "MAJOR.MINOR.PATCH", the string `voxwarp --version` prints. */
VOXWARP_API const char *voxwarp_version(void);

/* ---- results ------------------------------------------------------------------------ */

typedef enum voxwarp_result {
    VOXWARP_OK = 0,
    VOXWARP_ERR_INVALID_ARGUMENT = 1, /* a NULL handle or path, an option out of range */
    VOXWARP_ERR_BAD_SCENE = 2,        /* the scene does not read: JSON, keys, values */
    VOXWARP_ERR_BAD_REQUEST = 3,      /* a request the input cannot meet: no such grid */
    VOXWARP_ERR_READ = 4,             /* a volume cannot be read: missing, corrupt */
    VOXWARP_ERR_WRITE = 5,            /* an output cannot be written: folder, disk full */
    VOXWARP_ERR_WARP = 6,             /* the warp failed or was refused (memory limits,
                                         an output beyond OpenVDB's index range) */
    VOXWARP_ERR_INTERRUPTED = 7,      /* opts.cancel was set */
    VOXWARP_ERR_OUT_OF_MEMORY = 8,
    VOXWARP_ERR_BAD_PARTS = 9 /* voxwarp_merge: parts that do not make one warp */
} voxwarp_result_t;

/* The generic text of a result ("bad scene"); never NULL. */
VOXWARP_API const char *voxwarp_result_message(voxwarp_result_t result);
/* The detailed one-line message of this thread's last failure ("" if none). */
VOXWARP_API const char *voxwarp_last_message(void);
/* The command's exit status for a result: 0 success, 2 bad usage or bad input (invalid
 * argument, bad scene, bad request, bad parts), 1 any other failure. */
VOXWARP_API int voxwarp_result_exit_status(voxwarp_result_t result);

/* Frees memory the library handed out (voxwarp_stats_json). */
VOXWARP_API void voxwarp_free(void *p);

/* Removes every temporary output file of this process that a write in progress has made.
 * Async-signal-safe (unlink only): for a SIGINT/SIGTERM handler that then sets the
 * warp's cancel flag. */
VOXWARP_API void voxwarp_remove_temporaries(void);

/* ---- scenes ------------------------------------------------------------------------- */

/* A scene: {"voxwarp": 1, "warps": [...]} (docs/scene-format.md). Keyframed numbers are
 * read at each warp's opts.frame. */
typedef struct voxwarp_scene_s *voxwarp_scene_t;

/* Reads and validates a scene file; relative paths inside it are relative to its folder. */
VOXWARP_API voxwarp_result_t voxwarp_scene_read(const char *path, voxwarp_scene_t *scene);
/* The same from JSON text; `name` stands for the file in messages (NULL: "scene"). */
VOXWARP_API voxwarp_result_t voxwarp_scene_parse(const char *json, const char *name,
                                                 voxwarp_scene_t *scene);
/* Number of warps in the stack (0 for NULL). */
VOXWARP_API int voxwarp_scene_warp_count(voxwarp_scene_t scene);
VOXWARP_API void voxwarp_scene_free(voxwarp_scene_t scene);

/* ---- volumes ------------------------------------------------------------------------ */

/* The grids of a .vdb file (opened from a file or from memory), or the result of a warp
 * (the input's grids with the warped ones replaced), which can be written. */
typedef struct voxwarp_volume_s *voxwarp_volume_t;

typedef enum voxwarp_grid_kind {
    VOXWARP_GRID_FLOAT = 0, /* warped */
    VOXWARP_GRID_VEC3F = 1, /* warped */
    VOXWARP_GRID_OTHER = 2  /* any other value type: copied through unchanged */
} voxwarp_grid_kind_t;

typedef enum voxwarp_grid_class {
    VOXWARP_CLASS_UNKNOWN = 0,
    VOXWARP_CLASS_LEVEL_SET = 1,
    VOXWARP_CLASS_FOG = 2,
    VOXWARP_CLASS_STAGGERED = 3
} voxwarp_grid_class_t;

typedef struct voxwarp_grid_info {
    size_t struct_size;
    const char *name;      /* valid while the volume is open */
    const char *type_name; /* OpenVDB's, e.g. "Tree_float_5_4_3" */
    voxwarp_grid_kind_t kind;
    voxwarp_grid_class_t grid_class;
    uint64_t active_voxels;               /* active tiles counted voxel by voxel */
    int empty;                            /* no active voxel */
    int32_t active_min[3], active_max[3]; /* index bbox of the active voxels (inclusive) */
    double voxel_size[3];                 /* world units */
    double index_to_world[3][4];          /* world = M [i j k 1]^T */
} voxwarp_grid_info_t;

VOXWARP_API voxwarp_result_t voxwarp_volume_open(const char *path, voxwarp_volume_t *volume);
/* Reads a .vdb file image from memory (copied: data may go after the call); `name`
 * stands for the file in messages (NULL: "memory"). */
VOXWARP_API voxwarp_result_t voxwarp_volume_open_memory(const void *data, size_t size,
                                                        const char *name, voxwarp_volume_t *volume);
VOXWARP_API int voxwarp_volume_grid_count(voxwarp_volume_t volume);
/* info->struct_size must be set (sizeof); fills the fields it covers. */
VOXWARP_API voxwarp_result_t voxwarp_volume_grid_info(voxwarp_volume_t volume, int index,
                                                      voxwarp_grid_info_t *info);
/* Writes every grid, in the input's order, compression and file metadata (atomically). */
VOXWARP_API voxwarp_result_t voxwarp_volume_write(voxwarp_volume_t volume, const char *path);
VOXWARP_API void voxwarp_volume_close(voxwarp_volume_t volume);

/* ---- warping ------------------------------------------------------------------------ */

typedef enum voxwarp_sampler {
    VOXWARP_SAMPLER_POINT = 0,
    VOXWARP_SAMPLER_LINEAR = 1, /* default */
    VOXWARP_SAMPLER_QUADRATIC = 2
} voxwarp_sampler_t;

typedef struct voxwarp_warp_options {
    size_t struct_size;        /* sizeof(voxwarp_warp_options_t) */
    voxwarp_sampler_t sampler; /* default linear */
    double tolerance;          /* max error of the approximated mapping, output voxels (0.1) */
    int exact;                 /* 1: evaluate the mapping at every output voxel */
    int threads;               /* 0: all cores */
    int sample_vectors;        /* 1: vec3 grids sampled plainly, not turned by the warp */
    int conserve_mass;         /* 1: fog density scaled by the volume change */
    const char *const *grids;  /* names of the grids to warp; NULL: every float/vec3 grid */
    int grid_count;
    double frame;        /* keyframed scene numbers are read at this frame (0) */
    uint64_t max_voxels; /* refuse a warp whose output would hold more (0: no limit) */
    uint64_t max_memory; /* bytes; 0: the machine's (or cgroup's) memory */
    /* Bricks: write only slab brick_index (1..brick_count) of brick_count of the output,
     * cut along the output's longest axis; voxwarp_merge joins the parts. 0, 0: whole. */
    int brick_index, brick_count;
    /* Non-zero stops the warp at the next block (VOXWARP_ERR_INTERRUPTED, nothing
     * written); may be set from a signal handler. NULL: never. */
    const volatile int *cancel;
    /* Called from one worker thread now and then: blocks done out of total. */
    void (*progress)(void *user, uint64_t done, uint64_t total);
    /* Notes that are not failures ("grid \"flags\" (int32) is not float or vec3; copied
     * through unchanged"), one line each. NULL: dropped. */
    void (*note)(void *user, const char *line);
    void *user;
    /* Read only when struct_size covers them (added after the members above): */
    /* How a level set becomes a narrow band again after a warp that stretches distances
     * unevenly (--levelset-finish): VOXWARP_LEVELSET_RENORMALIZE (default, the band
     * corrected in place) or VOXWARP_LEVELSET_REBUILD (through a mesh). */
    int levelset_finish;
    int clip_to_input; /* 1: output voxels only inside the input's active box */
} voxwarp_warp_options_t;

enum { VOXWARP_LEVELSET_RENORMALIZE = 0, VOXWARP_LEVELSET_REBUILD = 1 };

VOXWARP_API void voxwarp_warp_options_init(voxwarp_warp_options_t *opts);

/* Run statistics, the fields of `voxwarp warp --stats`. */
typedef struct voxwarp_stats {
    size_t struct_size; /* sizeof(voxwarp_stats_t), set by the caller */
    uint64_t voxels_evaluated;
    uint64_t voxels_active_out;
    uint64_t mapping_evaluations; /* exact evaluations of the deforming function */
    uint64_t blocks, blocks_culled;
    int threads;
    int region_growths;
    double seconds_read, seconds_warp, seconds_write, seconds_total;
    /* a stack with warps defined forward, which the engine inverts (--stats "inverse") */
    int has_inverse;
    uint64_t inverse_solves, unresolved_voxels, folded_voxels;
    double max_residual_voxels;
    /* output leaves (8^3 voxels) written as one value without sampling, their positions
     * mapping into input tiles of one value (--stats "leaves_uniform") */
    uint64_t leaves_uniform;
    /* output voxels filled where only their values were proved, not their positions: they
     * map into input regions of one value (--stats "voxels_by_value") */
    uint64_t voxels_by_value;
} voxwarp_stats_t;

/* Warps `in` by the scene: *out gets a new volume (the input's grids, the warped ones
 * replaced; it keeps what it needs of `in`, which may be closed at once). stats may be
 * NULL. A brick (opts->brick_count > 0) can only be written by voxwarp_warp_files. */
VOXWARP_API voxwarp_result_t voxwarp_warp(voxwarp_scene_t scene, voxwarp_volume_t in,
                                          const voxwarp_warp_options_t *opts, voxwarp_volume_t *out,
                                          voxwarp_stats_t *stats);
/* What `voxwarp warp SCENE IN OUT` does: read, warp, write atomically, with the same
 * checks and messages (the output folder is checked before anything is read). */
VOXWARP_API voxwarp_result_t voxwarp_warp_files(voxwarp_scene_t scene, const char *in_path,
                                                const char *out_path,
                                                const voxwarp_warp_options_t *opts,
                                                voxwarp_stats_t *stats);
/* What `voxwarp map SCENE IN MAP` does: the displacement grid(s) of the warp of in_path
 * (docs/command-line.md, "voxwarp map"), written atomically to map_path; a scene
 * {"type": "field", "file": map_path} applies it. opts->brick_count must be 0. */
VOXWARP_API voxwarp_result_t voxwarp_map_files(voxwarp_scene_t scene, const char *in_path,
                                               const char *map_path,
                                               const voxwarp_warp_options_t *opts,
                                               voxwarp_stats_t *stats);
/* The statistics as the JSON object `--stats` writes; *json is freed with voxwarp_free. */
VOXWARP_API voxwarp_result_t voxwarp_stats_json(const voxwarp_stats_t *stats, char **json);

/* Joins the parts of a warp split by bricks (every brick 1..N exactly once, in any order)
 * into out_path, equal to the unsplit warp. */
VOXWARP_API voxwarp_result_t voxwarp_merge(const char *out_path, const char *const *part_paths,
                                           int part_count);

/* ---- pictures ----------------------------------------------------------------------- */

typedef struct voxwarp_preview_options {
    size_t struct_size;
    const char *grid;     /* NULL: the first float grid (else the first vec3 grid) */
    int axis;             /* view along index axis 0 x, 1 y, 2 z (default 2) */
    int has_slice, slice; /* one slice of raw values at index `slice` instead of a render */
    double density_scale; /* extinction per unit density per world unit (1) */
} voxwarp_preview_options_t;

VOXWARP_API void voxwarp_preview_options_init(voxwarp_preview_options_t *opts);
/* What `voxwarp preview IN OUT` does: an EXR, or a PNG when the path ends in ".png". */
VOXWARP_API voxwarp_result_t voxwarp_preview_file(const char *in_path, const char *out_path,
                                                  const voxwarp_preview_options_t *opts);

#ifdef __cplusplus
}
#endif
#endif
