/* The public API's conventions: version, results and their messages, memory. */
#include "lib/api_internal.h"

#include "core/temp_file.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static _Thread_local char vw__message[VW_ERROR_MAX];

const char *voxwarp_version(void) {
    return VOXWARP_VERSION;
}

const char *voxwarp_result_message(voxwarp_result_t result) {
    switch (result) {
    case VOXWARP_OK:
        return "success";
    case VOXWARP_ERR_INVALID_ARGUMENT:
        return "invalid argument";
    case VOXWARP_ERR_BAD_SCENE:
        return "bad scene";
    case VOXWARP_ERR_BAD_REQUEST:
        return "request does not fit the input";
    case VOXWARP_ERR_READ:
        return "volume cannot be read";
    case VOXWARP_ERR_WRITE:
        return "output cannot be written";
    case VOXWARP_ERR_WARP:
        return "warp failed";
    case VOXWARP_ERR_INTERRUPTED:
        return "interrupted";
    case VOXWARP_ERR_OUT_OF_MEMORY:
        return "out of memory";
    case VOXWARP_ERR_BAD_PARTS:
        return "parts do not make one warp";
    }
    return "unknown result";
}

const char *voxwarp_last_message(void) {
    return vw__message;
}

int voxwarp_result_exit_status(voxwarp_result_t result) {
    switch (result) {
    case VOXWARP_OK:
        return 0;
    case VOXWARP_ERR_INVALID_ARGUMENT:
    case VOXWARP_ERR_BAD_SCENE:
    case VOXWARP_ERR_BAD_REQUEST:
    case VOXWARP_ERR_BAD_PARTS:
        return 2;
    default:
        return 1;
    }
}

void voxwarp_free(void *p) {
    free(p);
}

void voxwarp_remove_temporaries(void) {
    vw_volume_remove_temporaries();
    vw_temp_remove_all();
}

voxwarp_result_t vw_api_fail(voxwarp_result_t res, const vw_error *err) {
    vw_error_escape(vw__message, sizeof vw__message, err->message);
    return res;
}

voxwarp_result_t vw_api_failf(voxwarp_result_t res, const char *fmt, ...) {
    vw_error err = {0};
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err.message, sizeof err.message, fmt, ap);
    va_end(ap);
    return vw_api_fail(res, &err);
}
