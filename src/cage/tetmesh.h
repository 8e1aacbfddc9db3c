/* tetmesh.h - the tetrahedral cage the "tets" and "mesh" warps deform by: rest and
 * deformed positions of the same points, and tetrahedra over them. A leaf library (no
 * core dependency): errors come back as one line in a caller's buffer, naming the file.
 *
 *   vw_tetmesh m;
 *   vw_tetmesh_read(&m, "rest.node", "rest.ele", "def.node", msg, sizeof msg);   // TetGen files
 *   vw_cage_build(&m, "rest.off", "def.off", NULL, msg, sizeof msg);             // a surface
 *   vw_tetmesh_free(&m);
 */
#ifndef VW_TETMESH_H
#define VW_TETMESH_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {

#endif

typedef struct vw_tetmesh {
    int point_count;
    double (*rest)[3];
    double (*deformed)[3];
    int tet_count;
    int (*tets)[4]; /* positively oriented in the rest mesh */
    /* points 0 .. given_count − 1 have deformed positions from the input (cage vertices or a
     * deformed .node); the rest were added by TetGen and solved for (vw_cage_harmonic). */
    int given_count;
} vw_tetmesh;

/* A closed triangle surface (a cage). */
typedef struct vw_surface {
    int point_count;
    double (*points)[3];
    int tri_count;
    int (*tris)[3];
} vw_surface;

void vw_tetmesh_free(vw_tetmesh *m);
/* 1 if every deformed point equals its rest point. */
int vw_tetmesh_is_identity(const vw_tetmesh *m);
void vw_surface_free(vw_surface *s);

/* TetGen's .node (points) and .ele (tetrahedra, 4 or 10 nodes; the first 4 are used)
 * formats: '#' starts a comment; indices start at the node file's first index (0 or 1). */
int vw_node_read(const char *path, int *count, double (**points)[3], int *first_index, char *msg,
                 size_t n);
int vw_ele_read(const char *path, int point_count, int first_index, int *count, int (**tets)[4],
                char *msg, size_t n);
/* rest .node + .ele + deformed .node (the same points in the same order). Returns 0, or 2
 * (bad input) / 1 (no memory) with the message. */
int vw_tetmesh_read(vw_tetmesh *m, const char *node, const char *ele, const char *deformed,
                    char *msg, size_t n);
/* Orients every tetrahedron positively in the rest mesh; fails (2) on a flat one,
 * naming `what` (the .ele file). */
int vw_tetmesh_orient(vw_tetmesh *m, const char *what, char *msg, size_t n);

/* Writes PREFIX.node/.ele text (numbered from 0); returns 0 or -1 (errno). The text is
 * built in memory so that the caller can write it atomically. */
char *vw_node_text(const double (*points)[3], int count, size_t *len);
char *vw_ele_text(const int (*tets)[4], int count, size_t *len);

/* Surface cages: .off, .ply (ascii), .stl (ascii or binary), .obj, by extension. Polygons
 * are split into fans. STL's repeated corners are merged (exactly equal coordinates), in
 * order of first appearance, so a deformed STL with the same triangles gets the same
 * numbering. */
int vw_surface_read(const char *path, vw_surface *s, char *msg, size_t n);
/* Closed (every edge in exactly two triangles) and non-degenerate (no zero-area triangle,
 * no repeated corner); returns 0 or 2 with a message naming `path`. */
int vw_surface_check(const vw_surface *s, const char *path, char *msg, size_t n);

/* The rest cage meshed by TetGen (tetgen_bridge.cpp; 2 with a message on a bad cage, -2 if
 * voxwarp was built without TetGen), the deformed positions of its added interior points
 * from the harmonic solve. `switches` NULL: the default, "pq1.414YQz". */
int vw_cage_build(vw_tetmesh *m, const char *rest_path, const char *deformed_path,
                  const char *switches, char *msg, size_t n);

/* Deformed positions of points given_count .. point_count − 1 that make each coordinate
 * harmonic on the tetrahedral mesh: the linear finite-element (cotangent) Laplacian, the
 * given points fixed, solved by Jacobi-preconditioned conjugate gradients. Linear
 * functions are harmonic for it, so an affine cage deformation moves the added points
 * affinely. Returns 0, 1 (no memory) or 2 (no convergence; the message says). */
int vw_cage_harmonic(vw_tetmesh *m, char *msg, size_t n);

#ifdef __cplusplus
}
#endif

#endif
