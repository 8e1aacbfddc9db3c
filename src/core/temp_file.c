#include "core/temp_file.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

enum { VW_TEMP_SLOTS = 16, VW_TEMP_PATH = 4096 };

/* A slot is claimed (0 -> 1) by the writer, its name then published (1 -> 2); the signal
 * handler only reads names of published slots. */
static atomic_int vw__slot_state[VW_TEMP_SLOTS];
static char vw__slot_path[VW_TEMP_SLOTS][VW_TEMP_PATH];
static atomic_uint vw__counter;

static void vw__record(const char *tmp) {
    if (strlen(tmp) >= VW_TEMP_PATH) return;
    for (int i = 0; i < VW_TEMP_SLOTS; ++i) {
        int expected = 0;
        if (atomic_compare_exchange_strong(&vw__slot_state[i], &expected, 1)) {
            memcpy(vw__slot_path[i], tmp, strlen(tmp) + 1);
            atomic_store(&vw__slot_state[i], 2);
            return;
        }
    }
}

static void vw__forget(const char *tmp) {
    for (int i = 0; i < VW_TEMP_SLOTS; ++i) {
        if (atomic_load(&vw__slot_state[i]) == 2 && strcmp(vw__slot_path[i], tmp) == 0) {
            atomic_store(&vw__slot_state[i], 0);
            return;
        }
    }
}

int vw_temp_open(const char *path, char *tmp, size_t tmplen, vw_error *err) {
    if (!path || !path[0]) {
        vw_fail(err, 2, "empty output path");
        return -1;
    }
    for (int attempt = 0; attempt < 100; ++attempt) {
        unsigned n = atomic_fetch_add(&vw__counter, 1u);
        int len = snprintf(tmp, tmplen, "%s.vwtmp-%ld-%u", path, (long)getpid(), n);
        if (len < 0 || (size_t)len >= tmplen) {
            vw_fail(err, 1, "%s: path too long", path);
            return -1;
        }
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd >= 0) {
            vw__record(tmp);
            return fd;
        }
        if (errno != EEXIST) {
            vw_fail(err, 1, "%s: cannot create a temporary file: %s", path, strerror(errno));
            return -1;
        }
    }
    vw_fail(err, 1, "%s: cannot create a temporary file: too many exist", path);
    return -1;
}

int vw_temp_commit(const char *tmp, const char *path, vw_error *err) {
    if (rename(tmp, path) != 0) {
        int saved = errno;
        vw_temp_discard(tmp);
        return vw_fail(err, 1, "%s: cannot rename the temporary file into place: %s", path,
                       strerror(saved));
    }
    vw__forget(tmp);
    return 0;
}

void vw_temp_discard(const char *tmp) {
    unlink(tmp);
    vw__forget(tmp);
}

int vw_temp_write_file(const char *path, const void *data, size_t len, vw_error *err) {
    char tmp[VW_TEMP_PATH];
    int fd = vw_temp_open(path, tmp, sizeof tmp, err);
    if (fd < 0) return err && err->code ? err->code : 1;
    const char *p = data;
    size_t done = 0;
    int saved = 0;
    while (done < len) {
        ssize_t w = write(fd, p + done, len - done);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            saved = w < 0 ? errno : ENOSPC;
            break;
        }
        done += (size_t)w;
    }
    if (!saved && fsync(fd) != 0) saved = errno;
    if (close(fd) != 0 && !saved) saved = errno;
    if (saved) {
        vw_temp_discard(tmp);
        return vw_fail(err, 1, "%s: cannot write: %s", path, strerror(saved));
    }
    return vw_temp_commit(tmp, path, err);
}

void vw_temp_remove_all(void) {
    for (int i = 0; i < VW_TEMP_SLOTS; ++i)
        if (atomic_load(&vw__slot_state[i]) == 2) unlink(vw__slot_path[i]);
}
