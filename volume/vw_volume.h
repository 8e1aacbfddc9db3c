/* vw_volume.h - the only door between voxwarp's C engine and OpenVDB/NanoVDB.
 *
 * Usage:
 *   vw_file *in = NULL;
 *   char err[512];
 *   if (vw_file_open("in.vdb", &in, err, sizeof err)) { fprintf(stderr, "voxwarp: %s\n", err); }
 *   for (int g = 0; g < vw_file_grid_count(in); ++g) {
 *       const vw_grid_info *info = vw_file_grid(in, g);   // read-only, NanoVDB buffer inside
 *       vw_out_grid *out = vw_out_grid_create(in, g);
 *       float *values; vw_leaf *leaf = vw_leaf_new(out, origin, &values);   // any thread
 *       ... fill 512 * components floats, x-major (index = (x<<6)|(y<<3)|z) ...
 *       vw_leaf_set_mask(leaf, mask);   // 8 words, bit n of word n>>6 = voxel n
 *       vw_out_grid_add_leaf(out, leaf);   // ONE thread at a time
 *       vw_out_grid_finish(out, &opts, err, sizeof err);
 *   }
 *   vw_file_write("out.vdb", in, outs, n_outs, err, sizeof err);   // atomic: temp + rename
 *
 * Every function that can fail returns 0 on success and non-zero on failure, with a
 * one-line message (no trailing newline, no "voxwarp:" prefix) in err.
 * Index convention: OpenVDB index space; voxel (i,j,k) has its centre at integer (i,j,k).
 */
#ifndef VW_VOLUME_H
#define VW_VOLUME_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct vw_file vw_file;
typedef struct vw_out_grid vw_out_grid;
typedef struct vw_leaf vw_leaf;

typedef enum vw_grid_kind {
    VW_GRID_FLOAT = 0, /* openvdb::FloatGrid: warped */
    VW_GRID_VEC3F = 1, /* openvdb::Vec3SGrid: warped */
    VW_GRID_OTHER = 2  /* any other type: copied through unchanged */
} vw_grid_kind;

typedef enum vw_grid_class {
    VW_CLASS_UNKNOWN = 0,
    VW_CLASS_LEVEL_SET = 1,
    VW_CLASS_FOG = 2,
    VW_CLASS_STAGGERED = 3
} vw_grid_class;

/* openvdb::VecType */
typedef enum vw_vector_type {
    VW_VEC_INVARIANT = 0,
    VW_VEC_COVARIANT = 1,
    VW_VEC_COVARIANT_NORMALIZE = 2,
    VW_VEC_CONTRAVARIANT_RELATIVE = 3,
    VW_VEC_CONTRAVARIANT_ABSOLUTE = 4
} vw_vector_type;

typedef struct vw_ibox {
    int32_t min[3], max[3]; /* inclusive */
} vw_ibox;

typedef struct vw_grid_info {
    const char *name;
    const char *type_name; /* OpenVDB's type name, e.g. "Tree_float_5_4_3" */
    vw_grid_kind kind;
    vw_grid_class grid_class;
    vw_vector_type vector_type;
    int components;              /* 1 for float, 3 for vec3f, 0 for other */
    int linear_transform;        /* 1 if the transform is linear (affine); 0 for frustum etc. */
    double index_to_world[3][4]; /* world = M * [i j k 1] */
    double world_to_index[3][4];
    double voxel_size[3];
    float background[3];    /* background[0] for float grids */
    double half_width;      /* level sets: narrow-band half width in voxels (bg / dx) */
    int empty;              /* no active voxels or tiles */
    vw_ibox active_bbox;    /* bbox of active voxels and active tiles (if !empty) */
    uint64_t active_voxels; /* active voxel count, tiles included */
    uint64_t memory_bytes;  /* in-memory size of the OpenVDB tree as read */
    /* NanoVDB copy of the grid for float/vec3f grids, made on first use by
     * vw_grid_load (NULL until then, and for other grids), to be read from C with
     * PNanoVDB.h (PNANOVDB_C): pnanovdb_buf_t{ (uint32_t*)nano_data, nano_bytes / 4 }.
     * Grid type PNANOVDB_GRID_TYPE_FLOAT or _VEC3F. Read-only. */
    const void *nano_data;
    uint64_t nano_bytes;
    /* 1 if the grid carries OpenVDB's "vector_type" metadata; 0 if vector_type is only
     * OpenVDB's default (invariant), as in Blender's and Mantaflow's caches */
    int vector_type_declared;
    /* private to volume/: the record behind this description (vw_grid_load) */
    void *record_;
} vw_grid_info;

/* ---- input -------------------------------------------------------------------- */

/* Reads every grid of a .vdb file. Corrupt, truncated or non-VDB files, and grids with
 * non-linear (frustum) transforms among the warpable ones, are errors. */
int vw_file_open(const char *path, vw_file **out, char *err, size_t errlen);
/* The same from a file image in memory (read fully: data may go after the call); `name`
 * stands for the file in messages and is what vw_file_path returns. */
int vw_file_open_memory(const void *data, size_t size, const char *name, vw_file **out, char *err,
                        size_t errlen);
int vw_file_grid_count(const vw_file *f);
const vw_grid_info *vw_file_grid(const vw_file *f, int index);
/* Makes the grid's NanoVDB copy if it has none yet (info->nano_data, nano_bytes) and,
 * where no other grid shares its tree, drops the OpenVDB tree (vw_file_write rebuilds it
 * if the grid is written unchanged). Grids are converted on first use, not when the file
 * is read: a file opened to list its grids, or to warp some of them, converts only the
 * ones sampled. Safe to call from several threads at once. Returns 0, or 1 with err set
 * (not a float or vec3f grid, a frustum transform, data released, out of memory). */
int vw_grid_load(const vw_grid_info *info, char *err, size_t errlen);
const char *vw_file_path(const vw_file *f);
void vw_file_close(vw_file *f);

/* ---- output ------------------------------------------------------------------- */

/* An output grid that will replace input grid `index` (same name, class, value type,
 * background, transform and metadata). */
vw_out_grid *vw_out_grid_create(const vw_file *in, int index);
/* An output grid that is a copy of input grid `index`, tree and all (a side of a morph that
 * no warp moved, whose band must be widened). NULL for other grids or out of memory. */
vw_out_grid *vw_out_grid_copy_input(const vw_file *in, int index);
/* Allocates a leaf at `origin` (a multiple of 8) whose value buffer the caller fills:
 * 512 * components floats, voxel n = (x<<6)|(y<<3)|z relative to origin, vec3 components
 * interleaved. Thread-safe; the leaf belongs to the caller until added or freed. */
vw_leaf *vw_leaf_new(vw_out_grid *g, const int32_t origin[3], float **values);
void vw_leaf_set_mask(vw_leaf *leaf, const uint64_t mask[8]);
void vw_leaf_free(vw_leaf *leaf);
/* Moves the leaf into the grid's tree. Not thread-safe: one caller at a time. */
void vw_out_grid_add_leaf(vw_out_grid *g, vw_leaf *leaf);
/* An active tile of 8^3 voxels at a leaf origin with one value (components floats). ONE
 * thread at a time. */
void vw_out_grid_add_tile(vw_out_grid *g, const int32_t origin[3], const float *value);

/* How a level set whose distances a warp stretched unevenly is made an SDF again. */
typedef enum vw_levelset_finish {
    /* the resampled band dilated where the warp thinned it, renormalised by fast sweeping
     * (OpenVDB's sdfToSdf) from its own zero crossing, trimmed to the input's half width */
    VW_LEVELSET_RENORMALIZE = 0,
    /* a mesh of the zero crossing and a new band from it (tools::levelSetRebuild) */
    VW_LEVELSET_REBUILD = 1
} vw_levelset_finish;

typedef struct vw_finish_opts {
    int prune;            /* fog / other: prune inactive background leaves and tiles; level sets:
                           * flood-fill the signs and prune */
    int rebuild_levelset; /* level sets: make a narrow band of the input's half width again */
    int plain;            /* a level set that cannot be one (e.g. background 0): only the lossless
                           * merge of constant nodes, no sign flood fill, no rebuild */
    vw_levelset_finish levelset_method; /* how, when rebuild_levelset */
} vw_finish_opts;
/* Makes the tree final (pruning, level-set renormalisation or rebuild). */
int vw_out_grid_finish(vw_out_grid *g, const vw_finish_opts *opts, char *err, size_t errlen);
uint64_t vw_out_grid_active_voxels(const vw_out_grid *g);
/* The index bbox of the active voxels (tiles included); 0 if there are none. */
int vw_out_grid_active_bbox(const vw_out_grid *g, vw_ibox *box);
uint64_t vw_out_grid_memory_bytes(const vw_out_grid *g);
void vw_out_grid_free(vw_out_grid *g);

/* Writes all grids of `in` in their order: where outs[k] replaces input grid
 * vw_out_grid_index(outs[k]) that one is written, every other grid is copied unchanged.
 * Same compression and file metadata as the input. Writes a temporary file in the target
 * folder and renames it over `path` only on success; never leaves a partial file. */
int vw_file_write(const char *path, const vw_file *in, vw_out_grid *const *outs, int n_outs,
                  char *err, size_t errlen);
int vw_out_grid_index(const vw_out_grid *g);

/* A vec3 grid that replaces no input grid (vw_out_grid_index -1): background (0, 0, 0),
 * class unknown, the transform of input grid like_index, the given name, vector type and
 * string metadata. `voxwarp map` writes its displacement maps with it. */
vw_out_grid *vw_out_grid_create_vec3(const vw_file *in, int like_index, const char *name,
                                     vw_vector_type vector_type, const char *const *meta_keys,
                                     const char *const *meta_values, int meta_count);
/* Writes only outs (n_outs >= 1, in order), with the file metadata and compression of `in`,
 * atomically as vw_file_write does. */
int vw_file_write_only(const char *path, const vw_file *in, vw_out_grid *const *outs, int n_outs,
                       char *err, size_t errlen);

/* Gives an output grid another transform (world = M [i j k 1]), before any leaf or tile
 * is added: --voxel-size and --like. A level set's background becomes its half width
 * (voxels) times the new voxel size (cube root of |det|). Non-zero on a singular M. */
int vw_out_grid_set_transform(vw_out_grid *g, const double index_to_world[3][4], char *err,
                              size_t errlen);

/* A finished output grid as the input side sees grids (vw_grid_info with a NanoVDB copy),
 * so that grids just warped can be read again without a file (morph's blend). The view
 * shares nothing with g: g may be freed first. */
typedef struct vw_grid_view vw_grid_view;
vw_grid_view *vw_grid_view_new(const vw_out_grid *g, char *err, size_t errlen);
const vw_grid_info *vw_grid_view_info(const vw_grid_view *v);
void vw_grid_view_free(vw_grid_view *v);

/* ---- level-set morph: bands wide enough for a blend of distances (vw_levelset_band.cpp) */

/* How far apart the surfaces of two level sets on one transform lie, in voxels: the largest
 * |phi_b| at a's surface voxels (|phi_a| < 1 voxel) and vice versa; infinity where one's band
 * does not reach the other's surface with a voxel to spare, -1 if either is not a level set. */
double vw_out_grids_surface_gap(const vw_out_grid *a, const vw_out_grid *b);
/* Widens a finished level set's band by `layers` voxels: the new voxels' distances by fast
 * sweeping from the band (OpenVDB's dilateSdf), the background grown to match. */
int vw_out_grid_widen_band(vw_out_grid *g, int layers, char *err, size_t errlen);

/* Removes every temporary file that a vw_file_write in progress has made (for signal
 * handlers: async-signal-safe, uses only unlink). */
void vw_volume_remove_temporaries(void);

/* ---- bricks: one warp split into slabs (vw_bricks.cpp) ------------------------- */

/* Writes one part of a warp split into brick_count bricks: like vw_file_write, but the
 * output grids are written unfinished (finish[k] says how outs[k] is to be finished) and
 * losslessly, grids copied through only in part 1, with the metadata the merge needs;
 * `fingerprint` identifies the warp (the merge refuses parts of different warps). */
int vw_file_write_brick(const char *path, const vw_file *in, vw_out_grid *const *outs,
                        const vw_finish_opts *finish, int n_outs, int brick_index, int brick_count,
                        uint64_t fingerprint, char *err, size_t errlen);
/* Joins parts 1..N (each exactly once, any order) into out_path (atomically): the file the
 * unsplit warp writes. Returns 0; 2 for parts that do not make one warp; 3 for a part that
 * cannot be read; 1 for any other failure (the write). */
int vw_bricks_merge(const char *out_path, const char *const *part_paths, int n_parts, char *err,
                    size_t errlen);

/* ---- built-in volumes (demo and tests) ---------------------------------------- */

/* Writes a .vdb holding a fog sphere ("density", with interior active tiles), centred at
 * `centre` (world), of `radius` (world) and voxel size `voxel`. */
int vw_make_demo_volume(const char *path, const double centre[3], double radius, double voxel,
                        char *err, size_t errlen);
/* The same sphere, voxelized, with a lattice in it: density 1 on the sheets x = c_x + k s and
 * y = c_y + k s (1.5 voxels thick), 0.12 between them (spacing s >= 4 voxels). */
int vw_make_demo_lattice_volume(const char *path, const double centre[3], double radius,
                                double voxel, double spacing, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
