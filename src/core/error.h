/* error.h - one-line error messages: every failure says what and where. */
#ifndef VW_ERROR_H
#define VW_ERROR_H

#include <stddef.h>

enum { VW_ERROR_MAX = 512 };

typedef struct vw_error {
    int code; /* 1 run-time failure, 2 bad usage or bad input description */
    char message[VW_ERROR_MAX];
} vw_error;

/* Sets the message (printf-style) and code; returns code for `return vw_fail(...)`. */
int vw_fail(vw_error *err, int code, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

/* Copies src to dst (size n, always terminated) with control characters written as
 * escapes (\n, \t, \xNN), so that a message quoting a file name or a JSON key stays one
 * line. */
void vw_error_escape(char *dst, size_t n, const char *src);

/* A one-line note (a choice the program made, not an error) for a caller's callback. */
typedef void (*vw_note_fn)(void *user, const char *text);
/* Formats the note and hands it to `note`; does nothing when `note` is NULL. */
void vw_notef(vw_note_fn note, void *user, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

#endif
