/* json_read.h - typed reads from a JSON scene, with errors that name the JSON path.
 *
 * Every number may be a plain number or an animated one:
 *     {"keys": [[FRAME, VALUE], ...], "interp": "linear" | "smooth" | "step"}
 * which is resolved at the frame the scene is read for (batch and morph read a scene
 * once per frame). Paths look like "warps[0].features[3].target.u[1]".
 */
#ifndef VW_JSON_READ_H
#define VW_JSON_READ_H

#include "core/error.h"

#include <jansson.h>

typedef struct vw_json_ctx {
    const char *file; /* scene file name, first in every message */
    double frame;     /* frame at which keyframed numbers are read */
} vw_json_ctx;

/* The parse context of the current thread's scene read (set by vw_scene_read). */
const vw_json_ctx *vw_json_current(void);
void vw_json_set_current(const vw_json_ctx *ctx);
/* A file name from the scene, relative to the scene file's folder (absolute names and
 * scenes read from strings as they are), into out. */
void vw_json_scene_relative(char *out, size_t n, const char *file);

/* Fails with "FILE: PATH: MESSAGE" (code 2). */
int vw_json_fail(vw_error *err, const char *path, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Every key of obj must be in the NULL-terminated list `allowed`. */
int vw_json_check_keys(const json_t *obj, const char *path, const char *const *allowed,
                       vw_error *err);
int vw_json_expect_object(const json_t *j, const char *path, vw_error *err);

/* Child path helpers: writes "path.key" / "path[i]" into buf. */
const char *vw_json_path_key(char *buf, size_t n, const char *path, const char *key);
const char *vw_json_path_index(char *buf, size_t n, const char *path, size_t index);

/* A finite number (plain or keyframed). */
int vw_json_number(const json_t *j, const char *path, double *out, vw_error *err);
/* obj[key]: if missing and `fallback` is non-NULL, *out = *fallback; else an error. */
int vw_json_number_key(const json_t *obj, const char *key, const char *path, const double *fallback,
                       double *out, vw_error *err);
/* An array of 3 finite numbers. */
int vw_json_vec3(const json_t *j, const char *path, double out[3], vw_error *err);
int vw_json_vec3_key(const json_t *obj, const char *key, const char *path, double out[3],
                     vw_error *err);
/* A string among `choices` (NULL-terminated); returns its index in *out. */
int vw_json_choice_key(const json_t *obj, const char *key, const char *path,
                       const char *const *choices, int fallback, int *out, vw_error *err);
/* An array of at most max_len elements. */
int vw_json_array_key(const json_t *obj, const char *key, const char *path, size_t max_len,
                      const json_t **out, vw_error *err);

#endif
