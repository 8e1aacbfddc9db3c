/* A fieldset of one term that owns its term (warps.h). */
#include "warps/warps.h"

#include <stdlib.h>

int vw_fieldset_one_term(const vw_term *term, vw_fieldset *out, vw_error *err) {
    vw_term *own = malloc(sizeof *own);
    if (!own) return vw_fail(err, 1, "out of memory");
    *own = *term;
    out->terms = own, out->count = 1, out->storage = own;
    return 0;
}

void vw_fieldset_free_storage(vw_fieldset *f) {
    free(f->storage);
    f->storage = NULL;
}
