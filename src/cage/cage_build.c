/* A surface cage to a tetrahedral cage: read the rest and deformed surfaces, check the rest
 * one, mesh it with TetGen, give the added interior points harmonic deformed positions. */
#include "cage/tetgen_bridge.h"
#include "cage/tetmesh.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int vw_cage_build(vw_tetmesh *m, const char *rest_path, const char *deformed_path,
                  const char *switches, char *msg, size_t n) {
    memset(m, 0, sizeof *m);
    vw_surface rest, def;
    int rc = vw_surface_read(rest_path, &rest, msg, n);
    if (rc) return rc;
    if ((rc = vw_surface_read(deformed_path, &def, msg, n))) {
        vw_surface_free(&rest);
        return rc;
    }
    if (def.point_count != rest.point_count) {
        snprintf(msg, n,
                 "%s: %d vertices, but the rest cage %s has %d (the same vertices in the "
                 "same order)",
                 deformed_path, def.point_count, rest_path, rest.point_count);
        rc = 2;
    }
    if (!rc) rc = vw_surface_check(&rest, rest_path, msg, n);
    if (!rc) rc = vw_tetgen_run(&rest, switches ? switches : "pq1.414YQz", rest_path, m, msg, n);
    if (rc == -2) rc = 2;
    if (!rc) {
        m->given_count = rest.point_count;
        m->deformed = malloc((size_t)m->point_count * sizeof *m->deformed);
        if (!m->deformed) {
            rc = 1;
            snprintf(msg, n, "%s: out of memory", rest_path);
        } else {
            memcpy(m->deformed, def.points, (size_t)rest.point_count * sizeof *def.points);
            memcpy(m->deformed + rest.point_count, m->rest + rest.point_count,
                   (size_t)(m->point_count - rest.point_count) * sizeof *m->rest);
            char sub[256];
            rc = vw_tetmesh_orient(m, rest_path, msg, n);
            if (!rc && (rc = vw_cage_harmonic(m, sub, sizeof sub)))
                snprintf(msg, n, "%s: %s", rest_path, sub);
        }
    }
    if (rc) vw_tetmesh_free(m);
    vw_surface_free(&rest);
    vw_surface_free(&def);
    return rc;
}
