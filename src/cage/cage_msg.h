/* cage_msg.h - the cage library's one-line messages (private to src/cage). */
#ifndef VW_CAGE_MSG_H
#define VW_CAGE_MSG_H

#include <stddef.h>

/* Formats the message into msg (size n) and returns code, for `return vw_cage_say(...)`. */
int vw_cage_say(char *msg, size_t n, int code, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

#endif
