#include "warps/lattice.h"

#include "core/affine.h"
#include "warps/json_read.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double vw__norm(const double v[3]) {
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static int vw__parse_count(const json_t *lat, const char *lpath, int max_per_axis, int count[3],
                           vw_error *err) {
    char cpath[288], epath[320];
    const json_t *c = json_object_get(lat, "count");
    vw_json_path_key(cpath, sizeof cpath, lpath, "count");
    if (!c) return vw_json_fail(err, cpath, "missing ([L, M, N] control points per axis)");
    if (!json_is_array(c) || json_array_size(c) != 3)
        return vw_json_fail(err, cpath, "expected [L, M, N], three integers");
    for (size_t a = 0; a < 3; ++a) {
        const json_t *n = json_array_get(c, a);
        vw_json_path_index(epath, sizeof epath, cpath, a);
        if (!json_is_integer(n) || json_integer_value(n) < 2 ||
            json_integer_value(n) > max_per_axis)
            return vw_json_fail(err, epath, "expected an integer from 2 to %d", max_per_axis);
        count[a] = (int)json_integer_value(n);
    }
    if ((long long)count[0] * count[1] * count[2] > VW_LATTICE_MAX_POINTS)
        return vw_json_fail(err, cpath, "too many control points (at most %d)",
                            VW_LATTICE_MAX_POINTS);
    return 0;
}

static int vw__parse_geometry(const json_t *json, const char *path, int max_per_axis,
                              vw_ffd_lattice *l, vw_error *err) {
    static const char *const keys[] = {"origin", "u", "v", "w", "count", NULL};
    char lpath[256];
    const json_t *lat = json_object_get(json, "lattice");
    vw_json_path_key(lpath, sizeof lpath, path, "lattice");
    if (!lat) return vw_json_fail(err, lpath, "missing (origin, u, v, w and count)");
    double u[3], v[3], w[3];
    if (vw_json_expect_object(lat, lpath, err) || vw_json_check_keys(lat, lpath, keys, err) ||
        vw_json_vec3_key(lat, "origin", lpath, l->origin, err) ||
        vw_json_vec3_key(lat, "u", lpath, u, err) || vw_json_vec3_key(lat, "v", lpath, v, err) ||
        vw_json_vec3_key(lat, "w", lpath, w, err) ||
        vw__parse_count(lat, lpath, max_per_axis, l->count, err))
        return 2;
    /* Built in locals and copied: GCC 12 with the sanitizers misreads l->B as a row of 3
     * doubles when it is passed on (-Wstringop-overflow, a false positive). */
    double B[3][3], Binv[3][3];
    for (int r = 0; r < 3; ++r)
        B[r][0] = u[r], B[r][1] = v[r], B[r][2] = w[r];
    double det = vw_mat3_det(B), scale = vw__norm(u) * vw__norm(v) * vw__norm(w);
    if (!(fabs(det) > 1e-9 * scale) || vw_mat3_invert(B, Binv))
        return vw_json_fail(err, lpath,
                            "u, v and w do not span a volume (a flat or singular lattice)");
    memcpy(l->B, B, sizeof B);
    memcpy(l->Binv, Binv, sizeof Binv);
    return 0;
}

static int vw__parse_points(const json_t *json, const char *path, vw_ffd_lattice *l,
                            vw_error *err) {
    char ppath[256], epath[288];
    const json_t *pts;
    int n = l->count[0] * l->count[1] * l->count[2];
    if (vw_json_array_key(json, "points", path, VW_LATTICE_MAX_POINTS, &pts, err)) return 2;
    vw_json_path_key(ppath, sizeof ppath, path, "points");
    if ((int)json_array_size(pts) != n)
        return vw_json_fail(err, ppath, "expected %d points (%d x %d x %d), got %zu", n,
                            l->count[0], l->count[1], l->count[2], json_array_size(pts));
    l->points = malloc((size_t)n * sizeof *l->points);
    if (!l->points) return vw_fail(err, 1, "out of memory for %d control points", n);
    for (int i = 0; i < n; ++i)
        if (vw_json_vec3(json_array_get(pts, (size_t)i),
                         vw_json_path_index(epath, sizeof epath, ppath, (size_t)i), l->points[i],
                         err))
            return 2;
    return 0;
}

/* "frames": one 3x3 matrix (rows) per control point: the §5.1 oriented lattice. */
static int vw__parse_frames(const json_t *json, const char *path, vw_ffd_lattice *l,
                            vw_error *err) {
    if (!json_object_get(json, "frames")) return 0;
    char fpath[256], epath[288], rpath[320];
    const json_t *frames;
    int n = l->count[0] * l->count[1] * l->count[2];
    if (vw_json_array_key(json, "frames", path, VW_LATTICE_MAX_POINTS, &frames, err)) return 2;
    vw_json_path_key(fpath, sizeof fpath, path, "frames");
    if ((int)json_array_size(frames) != n)
        return vw_json_fail(err, fpath, "expected %d frames (one per control point), got %zu", n,
                            json_array_size(frames));
    l->frames = malloc((size_t)n * sizeof *l->frames);
    if (!l->frames) return vw_fail(err, 1, "out of memory for %d frames", n);
    for (int i = 0; i < n; ++i) {
        const json_t *m = json_array_get(frames, (size_t)i);
        vw_json_path_index(epath, sizeof epath, fpath, (size_t)i);
        if (!json_is_array(m) || json_array_size(m) != 3)
            return vw_json_fail(err, epath, "expected a 3x3 matrix (three rows of 3 numbers)");
        for (size_t r = 0; r < 3; ++r)
            if (vw_json_vec3(json_array_get(m, r),
                             vw_json_path_index(rpath, sizeof rpath, epath, r), l->frames[i][r],
                             err))
                return 2;
    }
    return 0;
}

int vw_ffd_lattice_parse(const json_t *json, const char *path, int max_per_axis,
                         vw_ffd_lattice *out, vw_error *err) {
    memset(out, 0, sizeof *out);
    int rc = vw__parse_geometry(json, path, max_per_axis, out, err);
    if (!rc) rc = vw__parse_points(json, path, out, err);
    if (!rc) rc = vw__parse_frames(json, path, out, err);
    if (rc) vw_ffd_lattice_free(out);
    return rc;
}

void vw_ffd_lattice_free(vw_ffd_lattice *l) {
    free(l->points);
    free(l->frames);
    l->points = NULL, l->frames = NULL;
}

void vw_ffd_rest_point(const vw_ffd_lattice *l, int i, int j, int k, double p[3]) {
    double f[3] = {(double)i / (l->count[0] - 1), (double)j / (l->count[1] - 1),
                   (double)k / (l->count[2] - 1)};
    for (int r = 0; r < 3; ++r)
        p[r] = l->origin[r] + l->B[r][0] * f[0] + l->B[r][1] * f[1] + l->B[r][2] * f[2];
}

void vw_ffd_local(const vw_ffd_lattice *l, const double x[3], double str[3]) {
    double d[3] = {x[0] - l->origin[0], x[1] - l->origin[1], x[2] - l->origin[2]};
    vw_mat3_apply(l->Binv, d, str);
}

int vw_ffd_lattice_copy(const vw_ffd_lattice *from, vw_ffd_lattice *to) {
    size_t n = (size_t)from->count[0] * from->count[1] * from->count[2];
    *to = *from;
    to->points = malloc(n * sizeof *to->points);
    to->frames = from->frames ? malloc(n * sizeof *to->frames) : NULL;
    if (!to->points || (from->frames && !to->frames)) {
        vw_ffd_lattice_free(to);
        return -1;
    }
    memcpy(to->points, from->points, n * sizeof *to->points);
    if (from->frames) memcpy(to->frames, from->frames, n * sizeof *to->frames);
    return 0;
}

int vw_ffd_lattice_compatible(const vw_ffd_lattice *a, const vw_ffd_lattice *b) {
    return memcmp(a->origin, b->origin, sizeof a->origin) == 0 &&
           memcmp(a->B, b->B, sizeof a->B) == 0 &&
           memcmp(a->count, b->count, sizeof a->count) == 0 &&
           (a->frames == NULL) == (b->frames == NULL);
}
