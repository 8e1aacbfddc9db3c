/* tetgen_bridge.h - TetGen 1.5 behind a C interface (tetgen_bridge.cpp; tetgen_none.c in a
 * build with VOXWARP_TETGEN=OFF). TetGen's integer exceptions are caught there. */
#ifndef VW_TETGEN_BRIDGE_H
#define VW_TETGEN_BRIDGE_H

#include "cage/tetmesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* 1 if voxwarp was built with TetGen. */
int vw_tetgen_available(void);

/* Tetrahedralizes the closed surface with TetGen's `switches` (which must keep the input
 * points first and in order: no -j; "Y" keeps the surface unsplit). The output points
 * start with the surface's. Returns 0; 2 with a message on a cage TetGen refuses
 * (self-intersecting, too small features, ...), naming `path`; 1 on no memory or an
 * internal TetGen error; -2 when built without TetGen. */
int vw_tetgen_run(const vw_surface *s, const char *switches, const char *path, vw_tetmesh *out,
                  char *msg, size_t n);

#ifdef __cplusplus
}
#endif

#endif
