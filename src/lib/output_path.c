#include "lib/pipeline.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

int vw_check_output_path(const char *path, vw_error *err) {
    char *dir = strdup(path);
    if (!dir) return vw_fail(err, 1, "out of memory");
    char *slash = strrchr(dir, '/');
    const char *folder = slash ? (slash == dir ? "/" : (*slash = '\0', dir)) : ".";
    struct stat st;
    int rc = 0;
    if (stat(folder, &st) != 0 || !S_ISDIR(st.st_mode))
        rc = vw_fail(err, 1, "%s: output folder %s does not exist", path, folder);
    else if (access(folder, W_OK | X_OK) != 0)
        rc = vw_fail(err, 1, "%s: output folder %s is not writable", path, folder);
    else if (stat(path, &st) == 0 && S_ISDIR(st.st_mode))
        rc = vw_fail(err, 1, "%s: is a folder, not a file", path);
    free(dir);
    return rc;
}

int vw_cli_make_folder_of(const char *path, vw_error *err) {
    char *dir = strdup(path);
    if (!dir) return vw_fail(err, 1, "out of memory");
    char *slash = strrchr(dir, '/');
    int rc = 0;
    if (slash && slash != dir) {
        *slash = '\0';
        /* mkdir -p: every prefix ending before a '/', then the folder itself */
        for (char *p = dir + 1; !rc; ++p) {
            if (*p != '/' && *p != '\0') continue;
            char c = *p;
            *p = '\0';
            struct stat st;
            if (stat(dir, &st) != 0 && mkdir(dir, 0777) != 0 && errno != EEXIST)
                rc = vw_fail(err, 1, "%s: cannot create the output folder %s (%s)", path, dir,
                             strerror(errno));
            else if (stat(dir, &st) == 0 && !S_ISDIR(st.st_mode))
                rc = vw_fail(err, 1, "%s: %s is a file, not a folder", path, dir);
            *p = c;
            if (c == '\0') break;
        }
    }
    free(dir);
    return rc;
}
