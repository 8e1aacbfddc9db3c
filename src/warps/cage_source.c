/* Reading the cage warps' mesh, and the per-tetrahedron maps both use. */
#include "warps/cage_source.h"

#include "core/affine.h"
#include "warps/json_read.h"
#include "warps/warps.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int vw__string_key(const json_t *obj, const char *key, const char *path, const char **out,
                          vw_error *err) {
    char sub[256];
    const json_t *j = json_object_get(obj, key);
    if (!json_is_string(j) || !*json_string_value(j))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, key),
                            j ? "expected a file name" : "missing (a file name)");
    *out = json_string_value(j);
    return 0;
}

static int vw__cage_error(int rc, const char *msg, vw_error *err) {
    return vw_fail(err, rc == 1 ? 1 : 2, "%s", msg);
}

int vw_cage_source_read(const json_t *json, const char *path, const char *const *extra,
                        vw_tetmesh *mesh, vw_error *err) {
    const char *keys[32];
    int nk = 0;
    static const char *const own[] = {"type",          "mesh",   "deformed", "cage",
                                      "deformed_cage", "tetgen", "comment",  NULL};
    for (int i = 0; own[i]; ++i)
        keys[nk++] = own[i];
    for (int i = 0; extra && extra[i] && nk < 31; ++i)
        keys[nk++] = extra[i];
    keys[nk] = NULL;
    if (vw_json_check_keys(json, path, keys, err)) return 2;
    const json_t *m = json_object_get(json, "mesh"), *c = json_object_get(json, "cage");
    char sub[256], a[4096], b[4096], d[4096], msg[VW_ERROR_MAX];
    if ((m != NULL) == (c != NULL))
        return vw_json_fail(err, path,
                            "give either \"mesh\": {\"node\", \"ele\"} and \"deformed\", or "
                            "\"cage\" and \"deformed_cage\"");
    const char *s1 = NULL, *s2 = NULL, *s3 = NULL;
    int rc;
    if (m) {
        static const char *const mkeys[] = {"node", "ele", NULL};
        vw_json_path_key(sub, sizeof sub, path, "mesh");
        if (vw_json_expect_object(m, sub, err) || vw_json_check_keys(m, sub, mkeys, err) ||
            vw__string_key(m, "node", sub, &s1, err) || vw__string_key(m, "ele", sub, &s2, err) ||
            vw__string_key(json, "deformed", path, &s3, err))
            return 2;
        if (json_object_get(json, "deformed_cage") || json_object_get(json, "tetgen"))
            return vw_json_fail(err, path,
                                "\"deformed_cage\" and \"tetgen\" go with \"cage\", not \"mesh\"");
        vw_json_scene_relative(a, sizeof a, s1), vw_json_scene_relative(b, sizeof b, s2),
            vw_json_scene_relative(d, sizeof d, s3);
        rc = vw_tetmesh_read(mesh, a, b, d, msg, sizeof msg);
        return rc ? vw__cage_error(rc, msg, err) : 0;
    }
    if (vw__string_key(json, "cage", path, &s1, err) ||
        vw__string_key(json, "deformed_cage", path, &s2, err))
        return 2;
    if (json_object_get(json, "deformed"))
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "deformed"),
                            "goes with \"mesh\"; a surface cage takes \"deformed_cage\"");
    const char *sw = NULL;
    if (json_object_get(json, "tetgen")) {
        if (vw__string_key(json, "tetgen", path, &sw, err)) return 2;
        if (strchr(sw, 'j') || strchr(sw, 'r') || strchr(sw, 'w'))
            return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "tetgen"),
                                "switches j, r and w are not allowed (the cage's vertices must "
                                "stay first and in order)");
    }
    vw_json_scene_relative(a, sizeof a, s1), vw_json_scene_relative(b, sizeof b, s2);
    rc = vw_cage_build(mesh, a, b, sw, msg, sizeof msg);
    return rc ? vw__cage_error(rc, msg, err) : 0;
}

/* rows of M = [p1 − p0, p2 − p0, p3 − p0] as columns; returns the 3x4 map
 * x -> (λ1, λ2, λ3) = M⁻¹ (x − p0), or -1 when flat. */
static int vw__bary_map(const double (*p)[3], const int *t, double out[3][4]) {
    double M[3][3], Mi[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            M[r][c] = p[t[c + 1]][r] - p[t[0]][r];
    double scale = 0.0;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            scale = fmax(scale, fabs(M[r][c]));
    double det = vw_mat3_det(M);
    if (!(fabs(det) > 1e-12 * scale * scale * scale) || vw_mat3_invert(M, Mi)) return -1;
    for (int r = 0; r < 3; ++r) {
        double c = 0.0;
        for (int k = 0; k < 3; ++k)
            out[r][k] = Mi[r][k], c -= Mi[r][k] * p[t[0]][k];
        out[r][3] = c;
    }
    return 0;
}

int vw_tet_maps_build(const vw_tetmesh *m, vw_tet_maps *t) {
    size_t n = (size_t)(m->tet_count ? m->tet_count : 1);
    t->to_rest = malloc(n * sizeof *t->to_rest);
    t->rest_bary = malloc(n * sizeof *t->rest_bary);
    t->def_bary = malloc(n * sizeof *t->def_bary);
    t->flat = calloc(n, 1);
    if (!t->to_rest || !t->rest_bary || !t->def_bary || !t->flat) {
        vw_tet_maps_free(t);
        return -1;
    }
    for (int i = 0; i < m->tet_count; ++i) {
        const int *c = m->tets[i];
        vw__bary_map((const double(*)[3])m->rest, c, t->rest_bary[i]); /* oriented: not flat */
        if (vw__bary_map((const double(*)[3])m->deformed, c, t->def_bary[i])) {
            t->flat[i] = 1;
            memset(t->to_rest[i], 0, sizeof t->to_rest[i]);
            continue;
        }
        /* x = r0 + Σ_k λ_k (r_k − r0), λ = B (y) */
        for (int r = 0; r < 3; ++r) {
            for (int k = 0; k < 4; ++k) {
                double v = k == 3 ? m->rest[c[0]][r] : 0.0;
                for (int j = 0; j < 3; ++j)
                    v += (m->rest[c[j + 1]][r] - m->rest[c[0]][r]) * t->def_bary[i][j][k];
                t->to_rest[i][r][k] = v;
            }
        }
    }
    return 0;
}

void vw_tet_maps_free(vw_tet_maps *t) {
    free(t->to_rest);
    free(t->rest_bary);
    free(t->def_bary);
    free(t->flat);
    memset(t, 0, sizeof *t);
}

const vw_tetmesh *vw_cage_mesh_of(const struct vw_warp_class *cls, const void *params) {
    if (cls == &vw_warp_tets || cls == &vw_warp_mesh) return (const vw_tetmesh *)params;
    return NULL;
}
