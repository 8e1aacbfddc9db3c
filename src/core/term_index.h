/* term_index.h - the core's index over a fieldset's terms (private to src/core):
 * a BVH over the supports of the terms that have compact support, the list of those that
 * reach everywhere, and a BVH over the foci of sharp weighting fields. */
#ifndef VW_TERM_INDEX_H
#define VW_TERM_INDEX_H

#include "core/bvh.h"
#include "core/framework.h"

struct vw_term_index {
    int *everywhere; /* terms without support, in term order */
    int everywhere_count;
    vw_bvh supported; /* primitive k: term supported_terms[k] */
    int *supported_terms;
    vw_bvh foci; /* primitive k: term focus_terms[k] */
    int *focus_terms;
    double max_focus_scale; /* largest smoothing length a among the foci */
};

/* Calls visit(user, term) for every term whose weight may be non-zero at y: the
 * everywhere-terms in order, then the supported ones that hold y. */
typedef void (*vw_term_visit_fn)(void *user, int term);
void vw_term_index_visit(const vw_fieldset *f, const double y[3], vw_term_visit_fn visit,
                         void *user);

#endif
