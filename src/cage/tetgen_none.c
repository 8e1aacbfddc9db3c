/* The TetGen bridge in a build without TetGen (VOXWARP_TETGEN=OFF): surface cages are
 * refused; the .node/.ele path needs no TetGen. */
#include "cage/tetgen_bridge.h"

#include <stdio.h>
#include <string.h>

int vw_tetgen_available(void) {
    return 0;
}

int vw_tetgen_run(const vw_surface *s, const char *switches, const char *path, vw_tetmesh *out,
                  char *msg, size_t n) {
    (void)s, (void)switches;
    memset(out, 0, sizeof *out);
    snprintf(msg, n,
             "%s: this voxwarp was built without TetGen (VOXWARP_TETGEN=OFF); give a "
             "tetrahedral mesh (\"mesh\": {\"node\", \"ele\"}) instead of a surface cage",
             path);
    return -2;
}
