#include "cli/cli.h"

#include "vw_threads.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int vw_cli_parse_double(const char *opt, const char *text, double *out, vw_error *err) {
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text || *end || errno || !isfinite(v))
        return vw_fail(err, 2, "%s: expected a number, got \"%s\"", opt, text);
    *out = v;
    return 0;
}

int vw_cli_parse_int(const char *opt, const char *text, long lo, long hi, long *out,
                     vw_error *err) {
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (end == text || *end || errno || v < lo || v > hi)
        return vw_fail(err, 2, "%s: expected a whole number in %ld..%ld, got \"%s\"", opt, lo, hi,
                       text);
    *out = v;
    return 0;
}

int vw_cli_parse_size(const char *opt, const char *text, uint64_t *out, vw_error *err) {
    char *end;
    errno = 0;
    double v = strtod(text, &end);
    double unit = 1.0;
    if (*end == 'K' || *end == 'k')
        unit = 1024.0, ++end;
    else if (*end == 'M' || *end == 'm')
        unit = 1048576.0, ++end;
    else if (*end == 'G' || *end == 'g')
        unit = 1073741824.0, ++end;
    if (end == text || *end || errno || !(v > 0.0) || !isfinite(v * unit) || v * unit > 1.8e19)
        return vw_fail(err, 2, "%s: expected a positive size like 512M or 8G, got \"%s\"", opt,
                       text);
    *out = (uint64_t)(v * unit);
    return 0;
}

const char vw_common_opts_help[] =
    "  --grid NAME        warp only this grid (repeatable; shell patterns such as 'phi_*'\n"
    "                     too); default: every float and vec3 grid\n"
    "  --exclude-grid PAT do not warp grids matching PAT (repeatable); they are copied through\n"
    "  --exact            evaluate the mapping at every output voxel (no approximation)\n"
    "  --tolerance T      max error of the approximated mapping, in output voxels (default 0.1)\n"
    "  --sampler S        point | linear | quadratic (default linear)\n"
    "  --threads N        worker threads (default: all cores)\n"
    "  --vectors M        transform (default: by the warp's Jacobian, per vector_type) | sample\n"
    "  --vector-type GRID=TYPE  treat vec3 grid GRID (a pattern) as TYPE: invariant, covariant,\n"
    "                     covariant-normalize, contravariant-relative, contravariant-absolute\n"
    "                     (default: the grid's vector_type; without one, grids named vel,\n"
    "                     velocity or v are contravariant-relative, others invariant)\n"
    "  --clip-to-input    keep the output inside the input's index box (the union of its\n"
    "                     grids' active boxes): a cache with a fixed domain stays in it\n"
    "  --conserve-mass    scale fog density by the volume change so total mass is kept\n"
    "  --levelset-finish M  renormalize (default: the warped band renormalised) | rebuild\n"
    "                     (through a mesh of its zero crossing: slower, more memory)\n"
    "  --max-voxels N     refuse a warp whose output would exceed N active voxels\n"
    "  --max-memory SIZE  refuse a warp that would need more memory (e.g. 8G)\n"
    "  --frame F          read keyframed scene numbers at frame F (default 0)\n"
    "  --voxel-size S     the output's voxel size (world units); default: the input's\n"
    "  --like REF.vdb     the output takes REF's transform (its first float or vec3 grid's)\n"
    "  --stats FILE.json  write run statistics\n"
    "  --preview P.exr    a picture of input and output side by side (P.png: a PNG)\n"
    "  --preview-up A     that picture seen from the side with axis A up (z: Blender)\n"
    "  --save-tets PREFIX write the cage warps' rest and deformed tetrahedral meshes\n"
    "                     (PREFIX-rest.node/.ele, PREFIX-deformed.node/.ele)\n"
    "  --quiet            no progress output or notes\n";

/* Each distinct note once per run (a morph warps the same file twice per frame). */
void vw_cli_engine_note(void *quiet, const char *text) {
    enum { SEEN = 256 };
    static uint64_t seen[SEEN];
    static int count;
    uint64_t h = 1469598103934665603ull; /* FNV-1a */
    for (const char *c = text; *c; ++c)
        h = (h ^ (unsigned char)*c) * 1099511628211ull;
    for (int i = 0; i < count; ++i)
        if (seen[i] == h) return;
    if (count < SEEN) seen[count++] = h;
    vw_cli_note(quiet && *(const int *)quiet, "%s", text);
}

void vw_common_opts_init(vw_common_opts *o) {
    memset(o, 0, sizeof *o);
    o->warp = vw_warp_opts_default();
    o->warp.grids = o->grids;
    o->warp.exclude = o->exclude;
    o->warp.vector_names = o->vector_name_ptrs;
    o->warp.vector_types = o->vector_types;
    o->warp.note = vw_cli_engine_note;
    o->preview_up = -1;
    o->warp.out_transform_user = &o->out_spec;
}

/* --vector-type GRID=TYPE */
static int vw__vector_type(vw_common_opts *o, const char *v, vw_error *err) {
    const char *eq = strchr(v, '=');
    int t = eq ? vw_vector_type_parse(eq + 1) : -1;
    if (!eq || eq == v || t < 0)
        return vw_fail(err, 2,
                       "--vector-type: expected GRID=TYPE with TYPE invariant, covariant, "
                       "covariant-normalize, contravariant-relative or contravariant-absolute, "
                       "got \"%s\"",
                       v);
    int n = o->warp.vector_count;
    if (n >= 16) return vw_fail(err, 2, "--vector-type: at most 16 declarations");
    if ((size_t)(eq - v) >= sizeof o->vector_names[n])
        return vw_fail(err, 2, "--vector-type: grid name too long in \"%s\"", v);
    memcpy(o->vector_names[n], v, (size_t)(eq - v));
    o->vector_names[n][eq - v] = '\0';
    o->vector_name_ptrs[n] = o->vector_names[n];
    o->vector_types[n] = (vw_vector_type)t;
    o->warp.vector_count = n + 1;
    return 0;
}

static const char *vw__value(int argc, char **argv, int *i, vw_error *err) {
    if (*i + 1 >= argc) {
        vw_fail(err, 2, "%s needs a value", argv[*i]);
        return NULL;
    }
    return argv[++*i];
}

int vw_common_opts_parse(vw_common_opts *o, int argc, char **argv, int *i, vw_error *err) {
    const char *a = argv[*i], *v;
    long n = 0;
    if (strcmp(a, "--exact") == 0) return o->warp.exact = 1, 1;
    if (strcmp(a, "--quiet") == 0 || strcmp(a, "-q") == 0) return o->quiet = 1, 1;
    if (strcmp(a, "--conserve-mass") == 0 || strcmp(a, "--scale-density") == 0)
        return o->warp.conserve_mass = 1, 1;
    if (strcmp(a, "--clip-to-input") == 0) return o->warp.clip_to_input = 1, 1;
    int takes = strcmp(a, "--grid") == 0 || strcmp(a, "--tolerance") == 0 ||
                strcmp(a, "--sampler") == 0 || strcmp(a, "--threads") == 0 ||
                strcmp(a, "--vectors") == 0 || strcmp(a, "--max-voxels") == 0 ||
                strcmp(a, "--max-memory") == 0 || strcmp(a, "--frame") == 0 ||
                strcmp(a, "--stats") == 0 || strcmp(a, "--preview") == 0 ||
                strcmp(a, "--exclude-grid") == 0 || strcmp(a, "--vector-type") == 0 ||
                strcmp(a, "--preview-up") == 0 || strcmp(a, "--voxel-size") == 0 ||
                strcmp(a, "--like") == 0 || strcmp(a, "--levelset-finish") == 0 ||
                strcmp(a, "--save-tets") == 0;
    if (!takes) return 0;
    if (!(v = vw__value(argc, argv, i, err))) return -1;
    if ((strcmp(a, "--like") == 0 && o->out_spec.voxel_size > 0.0) ||
        (strcmp(a, "--voxel-size") == 0 && o->out_spec.has_like))
        return vw_fail(err, 2,
                       "--voxel-size and --like both choose the output's transform; give one"),
               -1;
    if (strcmp(a, "--grid") == 0) {
        if (o->warp.grid_count >= 64) return vw_fail(err, 2, "--grid: at most 64 grids"), -1;
        o->grids[o->warp.grid_count++] = v;
    } else if (strcmp(a, "--exclude-grid") == 0) {
        if (o->warp.exclude_count >= 64)
            return vw_fail(err, 2, "--exclude-grid: at most 64 patterns"), -1;
        o->exclude[o->warp.exclude_count++] = v;
    } else if (strcmp(a, "--vector-type") == 0) {
        if (vw__vector_type(o, v, err)) return -1;
    } else if (strcmp(a, "--tolerance") == 0) {
        if (vw_cli_parse_double(a, v, &o->warp.tolerance, err)) return -1;
        if (!(o->warp.tolerance > 0.0))
            return vw_fail(err, 2, "--tolerance must be > 0 (use --exact for no approximation)"),
                   -1;
    } else if (strcmp(a, "--sampler") == 0) {
        int s = vw_sampler_parse(v);
        if (s < 0)
            return vw_fail(err, 2, "--sampler: expected point, linear or quadratic, got \"%s\"", v),
                   -1;
        o->warp.sampler = (vw_sampler_kind)s;
    } else if (strcmp(a, "--threads") == 0) {
        if (vw_cli_parse_int(a, v, 1, 1024, &n, err)) return -1;
        o->warp.threads = (int)n;
        vw_volume_limit_threads((int)n); /* OpenVDB's and NanoVDB's loops too */
    } else if (strcmp(a, "--levelset-finish") == 0) {
        if (strcmp(v, "renormalize") == 0)
            o->warp.levelset_finish = VW_LEVELSET_RENORMALIZE;
        else if (strcmp(v, "rebuild") == 0)
            o->warp.levelset_finish = VW_LEVELSET_REBUILD;
        else
            return vw_fail(err, 2, "--levelset-finish: expected renormalize or rebuild, got \"%s\"",
                           v),
                   -1;
    } else if (strcmp(a, "--vectors") == 0) {
        if (strcmp(v, "sample") == 0)
            o->warp.vectors = VW_VECTORS_SAMPLE;
        else if (strcmp(v, "transform") == 0)
            o->warp.vectors = VW_VECTORS_TRANSFORM;
        else
            return vw_fail(err, 2, "--vectors: expected transform or sample, got \"%s\"", v), -1;
    } else if (strcmp(a, "--max-voxels") == 0) {
        double d = 0.0;
        if (vw_cli_parse_double(a, v, &d, err) || !(d >= 1.0))
            return vw_fail(err, 2, "--max-voxels: expected a positive count, got \"%s\"", v), -1;
        o->warp.max_voxels = (uint64_t)d;
    } else if (strcmp(a, "--max-memory") == 0) {
        if (vw_cli_parse_size(a, v, &o->warp.max_memory, err)) return -1;
    } else if (strcmp(a, "--frame") == 0) {
        if (vw_cli_parse_double(a, v, &o->warp.frame, err)) return -1;
    } else if (strcmp(a, "--preview-up") == 0) {
        if (vw_cli_parse_axis(v, &o->preview_up, err)) return -1;
    } else if (strcmp(a, "--voxel-size") == 0) {
        double d;
        if (vw_cli_parse_double(a, v, &d, err) || !(d > 0.0))
            return vw_fail(err, 2, "--voxel-size: expected a length > 0 (world units), got \"%s\"",
                           v),
                   -1;
        o->out_spec.voxel_size = d;
        o->warp.out_transform = vw_out_transform_apply;
    } else if (strcmp(a, "--like") == 0) {
        char msg[VW_ERROR_MAX];
        int r = vw_out_transform_read_like(v, o->out_spec.like, msg, sizeof msg);
        if (r) return vw_fail(err, r, "%s", msg), -1;
        o->out_spec.has_like = 1;
        o->like_path = v;
        o->warp.out_transform = vw_out_transform_apply;
    } else if (strcmp(a, "--preview") == 0) {
        o->preview_path = v;
    } else if (strcmp(a, "--save-tets") == 0) {
        o->save_tets = v;
    } else {
        o->stats_path = v;
    }
    return 1;
}
