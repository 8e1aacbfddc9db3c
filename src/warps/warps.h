/* warps.h - the built-in construction functions, one file each, and their registry
 * (src/warps/registry.c). */
#ifndef VW_WARPS_H
#define VW_WARPS_H

#include "core/framework.h"

extern const vw_warp_class vw_warp_affine;   /* warps/affine.c */
extern const vw_warp_class vw_warp_features; /* warps/features.c: Lerios-style 3-D features */
extern const vw_warp_class vw_warp_ffd;      /* warps/ffd.c: free-form deformation lattices */
extern const vw_warp_class vw_warp_twist;    /* warps/barr_twist.c: Barr 1984 */
extern const vw_warp_class vw_warp_taper;    /* warps/barr_taper.c */
extern const vw_warp_class vw_warp_bend;     /* warps/barr_bend.c */
extern const vw_warp_class vw_warp_tets;     /* warps/tets.c: piecewise affine over a cage */
extern const vw_warp_class vw_warp_mesh;     /* warps/mesh_warp.c: the paper's §6 mesh warp */
extern const vw_warp_class vw_warp_wires;    /* warps/wires.c: Singh–Fiume wires (§4.5, §5.3) */
extern const vw_warp_class vw_warp_field;    /* warps/field.c: a map from `voxwarp map` */

/* Gives `out` one term, a copy of `term` that the fieldset owns (out->storage, freed by
 * vw_fieldset_free_storage, a class's destroy_fields). A construction function builds
 * its fields from parameters that every warp of the scene shares, from any thread (two
 * warps may run at once: docs/library.md, "Threads"), so it only reads them. Returns 0, or
 * 1 (err set) if out of memory. */
int vw_fieldset_one_term(const vw_term *term, vw_fieldset *out, vw_error *err);
void vw_fieldset_free_storage(vw_fieldset *f);

/* The class named `name`, or NULL. */
const vw_warp_class *vw_warp_class_find(const char *name);
/* Comma-separated list of registered names, for error messages. */
const char *vw_warp_class_names(void);
int vw_warp_class_count(void);
const vw_warp_class *vw_warp_class_at(int i);

#endif
