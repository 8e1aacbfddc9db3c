#include "warps/json_read.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static _Thread_local const vw_json_ctx *vw__current;

const vw_json_ctx *vw_json_current(void) {
    return vw__current;
}
void vw_json_set_current(const vw_json_ctx *ctx) {
    vw__current = ctx;
}

void vw_json_scene_relative(char *out, size_t n, const char *file) {
    const char *scene = vw__current && vw__current->file ? vw__current->file : "";
    const char *slash = strrchr(scene, '/');
    if (file[0] == '/' || !slash)
        snprintf(out, n, "%s", file);
    else
        snprintf(out, n, "%.*s/%s", (int)(slash - scene), scene, file);
}

int vw_json_fail(vw_error *err, const char *path, const char *fmt, ...) {
    char msg[VW_ERROR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    const char *file = vw__current && vw__current->file ? vw__current->file : "scene";
    return vw_fail(err, 2, "%s: %s: %s", file, path && *path ? path : "(top level)", msg);
}

const char *vw_json_path_key(char *buf, size_t n, const char *path, const char *key) {
    if (path && *path)
        snprintf(buf, n, "%s.%s", path, key);
    else
        snprintf(buf, n, "%s", key);
    return buf;
}

const char *vw_json_path_index(char *buf, size_t n, const char *path, size_t index) {
    snprintf(buf, n, "%s[%zu]", path ? path : "", index);
    return buf;
}

static const char *vw__type_name(const json_t *j) {
    switch (json_typeof(j)) {
    case JSON_OBJECT:
        return "an object";
    case JSON_ARRAY:
        return "an array";
    case JSON_STRING:
        return "a string";
    case JSON_INTEGER:
    case JSON_REAL:
        return "a number";
    case JSON_TRUE:
    case JSON_FALSE:
        return "a boolean";
    default:
        return "null";
    }
}

int vw_json_expect_object(const json_t *j, const char *path, vw_error *err) {
    if (!json_is_object(j))
        return vw_json_fail(err, path, "expected an object, got %s", vw__type_name(j));
    return 0;
}

int vw_json_check_keys(const json_t *obj, const char *path, const char *const *allowed,
                       vw_error *err) {
    const char *key;
    json_t *value;
    json_object_foreach((json_t *)obj, key, value) {
        int known = 0;
        for (const char *const *a = allowed; *a && !known; ++a)
            known = strcmp(*a, key) == 0;
        if (!known) {
            char list[256] = "", sub[256];
            for (const char *const *a = allowed; *a; ++a) {
                if (a != allowed) strncat(list, ", ", sizeof list - strlen(list) - 1);
                strncat(list, *a, sizeof list - strlen(list) - 1);
            }
            return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, key),
                                "unknown key (expected one of: %s)", list);
        }
    }
    return 0;
}

/* Keyframes: {"keys": [[f0, v0], [f1, v1], ...], "interp": ...}, frames increasing. */
static int vw__keyframed(const json_t *j, const char *path, double *out, vw_error *err) {
    static const char *const keys[] = {"keys", "interp", NULL};
    static const char *const interps[] = {"linear", "smooth", "step", NULL};
    char sub[256], sub2[256];
    if (vw_json_check_keys(j, path, keys, err)) return 2;
    const json_t *list;
    if (vw_json_array_key(j, "keys", path, 100000, &list, err)) return 2;
    int interp;
    if (vw_json_choice_key(j, "interp", path, interps, 0, &interp, err)) return 2;
    size_t n = json_array_size(list);
    if (n == 0)
        return vw_json_fail(err, vw_json_path_key(sub, sizeof sub, path, "keys"),
                            "needs at least one [frame, value] pair");
    double frame = vw__current ? vw__current->frame : 0.0;
    double pf = 0.0, pv = 0.0, result = 0.0;
    int found = 0;
    for (size_t i = 0; i < n; ++i) { /* every pair is checked, even past the frame */
        const json_t *pair = json_array_get(list, i);
        vw_json_path_index(sub, sizeof sub, vw_json_path_key(sub2, sizeof sub2, path, "keys"), i);
        if (!json_is_array(pair) || json_array_size(pair) != 2)
            return vw_json_fail(err, sub, "expected a [frame, value] pair");
        double f, v;
        char p0[280], p1[280];
        snprintf(p0, sizeof p0, "%s[0]", sub);
        snprintf(p1, sizeof p1, "%s[1]", sub);
        if (!json_is_number(json_array_get(pair, 0)) || !json_is_number(json_array_get(pair, 1)))
            return vw_json_fail(err, sub, "expected a [frame, value] pair of numbers");
        if (vw_json_number(json_array_get(pair, 0), p0, &f, err) ||
            vw_json_number(json_array_get(pair, 1), p1, &v, err))
            return 2;
        if (i > 0 && !(f > pf)) return vw_json_fail(err, p0, "key frames must increase");
        if (!found && frame <= f) {
            double t = 1.0;
            if (i > 0) {
                t = (frame - pf) / (f - pf);
                if (interp == 1)
                    t = t * t * (3.0 - 2.0 * t);
                else if (interp == 2)
                    t = frame < f ? 0.0 : 1.0;
            }
            result = i > 0 ? pv + t * (v - pv) : v;
            found = 1;
        }
        pf = f, pv = v;
    }
    *out = found ? result : pv; /* past the last key: hold its value */
    return 0;
}

int vw_json_number(const json_t *j, const char *path, double *out, vw_error *err) {
    if (json_is_object(j)) return vw__keyframed(j, path, out, err);
    if (!json_is_number(j))
        return vw_json_fail(err, path, "expected a number, got %s", vw__type_name(j));
    double v = json_number_value(j);
    if (!isfinite(v)) return vw_json_fail(err, path, "expected a finite number");
    *out = v;
    return 0;
}

int vw_json_number_key(const json_t *obj, const char *key, const char *path, const double *fallback,
                       double *out, vw_error *err) {
    char sub[256];
    const json_t *j = json_object_get(obj, key);
    vw_json_path_key(sub, sizeof sub, path, key);
    if (!j) {
        if (fallback) {
            *out = *fallback;
            return 0;
        }
        return vw_json_fail(err, sub, "missing (a number is required)");
    }
    return vw_json_number(j, sub, out, err);
}

int vw_json_vec3(const json_t *j, const char *path, double out[3], vw_error *err) {
    char el[280];
    if (!json_is_array(j) || json_array_size(j) != 3)
        return vw_json_fail(err, path, "expected an array of 3 numbers");
    for (size_t i = 0; i < 3; ++i)
        if (vw_json_number(json_array_get(j, i), vw_json_path_index(el, sizeof el, path, i),
                           &out[i], err))
            return 2;
    return 0;
}

int vw_json_vec3_key(const json_t *obj, const char *key, const char *path, double out[3],
                     vw_error *err) {
    char sub[256];
    const json_t *j = json_object_get(obj, key);
    vw_json_path_key(sub, sizeof sub, path, key);
    if (!j) return vw_json_fail(err, sub, "missing (an array of 3 numbers is required)");
    return vw_json_vec3(j, sub, out, err);
}

int vw_json_choice_key(const json_t *obj, const char *key, const char *path,
                       const char *const *choices, int fallback, int *out, vw_error *err) {
    char sub[256];
    const json_t *j = json_object_get(obj, key);
    vw_json_path_key(sub, sizeof sub, path, key);
    if (!j) {
        if (fallback < 0) return vw_json_fail(err, sub, "missing");
        *out = fallback;
        return 0;
    }
    if (json_is_string(j))
        for (int i = 0; choices[i]; ++i)
            if (strcmp(choices[i], json_string_value(j)) == 0) {
                *out = i;
                return 0;
            }
    char list[256] = "";
    for (int i = 0; choices[i]; ++i) {
        if (i) strncat(list, " | ", sizeof list - strlen(list) - 1);
        strncat(list, choices[i], sizeof list - strlen(list) - 1);
    }
    return vw_json_fail(err, sub, "expected one of %s", list);
}

int vw_json_array_key(const json_t *obj, const char *key, const char *path, size_t max_len,
                      const json_t **out, vw_error *err) {
    char sub[256];
    const json_t *j = json_object_get(obj, key);
    vw_json_path_key(sub, sizeof sub, path, key);
    if (!j) return vw_json_fail(err, sub, "missing (an array is required)");
    if (!json_is_array(j))
        return vw_json_fail(err, sub, "expected an array, got %s", vw__type_name(j));
    if (json_array_size(j) > max_len)
        return vw_json_fail(err, sub, "too many elements (%zu; at most %zu)", json_array_size(j),
                            max_len);
    *out = j;
    return 0;
}
