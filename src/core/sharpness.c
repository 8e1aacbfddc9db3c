/* The default near_sharp of a fieldset: may its map have a kink, or change too fast for
 * a trilinear interpolant, inside a ball? It looks only at the foci near the ball (the
 * BVH of src/core/term_index.c).
 *
 * A ball of radius r is sharp without looking at any sample
 *   - when it may hold a point where a weighting field is not smooth (a feature's
 *     geometry, a box's surface: the distance d has a kink there, and so does the map;
 *     trilinear interpolation is only O(h) accurate across a kink, and check points
 *     can miss it), so that every voxel next to the geometry is evaluated exactly; and
 *   - when a sharp weighting field of smoothing length a lies within distance d of it and
 *     2r > VW_FOCUS_RATIO (a + d): w = (l^p/(a+d))^b changes by a large factor across
 *     such a ball, and a spike between the check points could otherwise go unseen. */
#include "core/term_index.h"

#include <math.h>

#define VW_FOCUS_RATIO 4.0

typedef struct vw__query {
    const vw_fieldset *f;
    const double *c;
    double r;
} vw__query;

/* 1 if term t's focus makes the ball sharp */
static int vw__sharp_term(const vw__query *q, const vw_term *t) {
    double reach = q->r + fmax(0.0, 2.0 * q->r / VW_FOCUS_RATIO - t->focus_scale);
    double d = sqrt(vw_box_distance2(t->focus_min, t->focus_max, q->c));
    if (d > reach) return 0;
    if (t->focus_distance_fn) {
        d = t->focus_distance_fn(t->ctx, q->c);
        if (d <= q->r) return 1; /* the kink may lie inside */
    }
    return 2.0 * q->r > VW_FOCUS_RATIO * (t->focus_scale + fmax(0.0, d - q->r));
}

static int vw__sharp_focus(void *user, int prim) {
    const vw__query *q = user;
    return vw__sharp_term(q, &q->f->terms[q->f->index->focus_terms[prim]]);
}

int vw_fieldset_near_sharp(const vw_fieldset *f, const double centre[3], double radius) {
    if (f->methods && f->methods->near_sharp) return f->methods->near_sharp(f, centre, radius);
    vw__query q = {f, centre, radius};
    if (!f->index) { /* not prepared: every focus */
        for (int i = 0; i < f->count; ++i)
            if (f->terms[i].has_focus && vw__sharp_term(&q, &f->terms[i])) return 1;
        return 0;
    }
    /* every focus that can pass either test lies within this reach of the centre */
    double reach = radius + 2.0 * radius / VW_FOCUS_RATIO;
    return vw_bvh_query_ball(&f->index->foci, centre, reach, vw__sharp_focus, &q) != 0;
}
