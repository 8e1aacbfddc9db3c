/* The table of construction functions, looked up by the scene's "type". */
#include "warps/warps.h"

#include <pthread.h>
#include <stdio.h>
#include <string.h>

static const vw_warp_class *const vw__classes[] = {
    &vw_warp_affine, &vw_warp_features, &vw_warp_ffd,  &vw_warp_twist, &vw_warp_taper,
    &vw_warp_bend,   &vw_warp_tets,     &vw_warp_mesh, &vw_warp_wires, &vw_warp_field,
};
enum { VW__CLASS_COUNT = sizeof vw__classes / sizeof vw__classes[0] };

const vw_warp_class *vw_warp_class_find(const char *name) {
    for (size_t i = 0; i < VW__CLASS_COUNT; ++i)
        if (strcmp(vw__classes[i]->name, name) == 0) return vw__classes[i];
    return NULL;
}

int vw_warp_class_count(void) {
    return VW__CLASS_COUNT;
}

const vw_warp_class *vw_warp_class_at(int i) {
    return i >= 0 && i < VW__CLASS_COUNT ? vw__classes[i] : NULL;
}

static char vw__names[512];
static pthread_once_t vw__names_once = PTHREAD_ONCE_INIT;

static void vw__make_names(void) {
    size_t n = 0;
    for (size_t i = 0; i < VW__CLASS_COUNT && n < sizeof vw__names; ++i)
        n += (size_t)snprintf(vw__names + n, sizeof vw__names - n, "%s%s", i ? ", " : "",
                              vw__classes[i]->name);
}

const char *vw_warp_class_names(void) {
    pthread_once(&vw__names_once, vw__make_names);
    return vw__names;
}
