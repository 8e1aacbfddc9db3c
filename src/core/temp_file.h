/* temp_file.h - small output files (statistics, preview pictures) written atomically: a
 * temporary next to the target, renamed over it when complete. Every open temporary is
 * recorded so that the signal handler can remove it (vw_temp_remove_all); the .vdb writer
 * of volume/ keeps its own record (vw_volume_remove_temporaries). */
#ifndef VW_TEMP_FILE_H
#define VW_TEMP_FILE_H

#include "core/error.h"

#include <stddef.h>

/* Creates (O_EXCL) "<path>.vwtmp-<pid>-<n>", returns an open descriptor and its name in tmp
 * (tmplen >= strlen(path) + 40), or -1 with err set. */
int vw_temp_open(const char *path, char *tmp, size_t tmplen, vw_error *err);
/* Renames tmp over path (0), or removes tmp and fails naming path. */
int vw_temp_commit(const char *tmp, const char *path, vw_error *err);
/* Removes tmp (after a failed write). */
void vw_temp_discard(const char *tmp);
/* Writes len bytes to path atomically. */
int vw_temp_write_file(const char *path, const void *data, size_t len, vw_error *err);
/* Async-signal-safe: unlinks every temporary still open. */
void vw_temp_remove_all(void);

#endif
