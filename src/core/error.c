#include "core/error.h"

#include <stdarg.h>
#include <stdio.h>

void vw_error_escape(char *dst, size_t n, const char *src) {
    size_t o = 0;
    if (n == 0) return;
    for (const unsigned char *p = (const unsigned char *)src; *p; ++p) {
        char esc[5] = {(char)*p, 0};
        if (*p == '\n')
            esc[0] = '\\', esc[1] = 'n';
        else if (*p == '\t')
            esc[0] = '\\', esc[1] = 't';
        else if (*p < 0x20 || *p == 0x7f)
            snprintf(esc, sizeof esc, "\\x%02x", *p);
        size_t len = 0;
        while (esc[len])
            ++len;
        if (o + len >= n) break;
        for (size_t k = 0; k < len; ++k)
            dst[o++] = esc[k];
    }
    dst[o] = '\0';
}

int vw_fail(vw_error *err, int code, const char *fmt, ...) {
    if (err) {
        char raw[VW_ERROR_MAX];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(raw, sizeof raw, fmt, ap);
        va_end(ap);
        vw_error_escape(err->message, sizeof err->message, raw);
        err->code = code;
    }
    return code;
}

void vw_notef(vw_note_fn note, void *user, const char *fmt, ...) {
    if (!note) return;
    char line[VW_ERROR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    note(user, line);
}
