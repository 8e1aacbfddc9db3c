#include "cli/cli.h"

#include <stdarg.h>
#include <stdio.h>
#include <unistd.h>

int vw_cli_report(const vw_error *err) {
    fprintf(stderr, "voxwarp: %s\n", err->message);
    return err->code == VW_EXIT_USAGE ? VW_EXIT_USAGE : VW_EXIT_FAILURE;
}

int vw_cli_fail(int status, const char *fmt, ...) {
    char raw[VW_ERROR_MAX], line[VW_ERROR_MAX];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(raw, sizeof raw, fmt, ap);
    va_end(ap);
    vw_error_escape(line, sizeof line, raw);
    fprintf(stderr, "voxwarp: %s\n", line);
    return status;
}

void vw_cli_note(int quiet, const char *fmt, ...) {
    if (quiet) return;
    va_list ap;
    va_start(ap, fmt);
    if (isatty(STDERR_FILENO)) fputs("\r\033[K", stderr); /* over a progress bar's line */
    fputs("voxwarp: note: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}
