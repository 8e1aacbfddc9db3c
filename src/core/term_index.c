/* Indexing a fieldset's terms: an evaluation visits only the terms whose support holds
 * y (B-spline lattice cells, tetrahedra, wire falloffs), and the sharpness query only the
 * foci near the ball it is asked about. */
#include "core/term_index.h"

#include <stdlib.h>
#include <string.h>

static int vw__index_boxes(vw_fieldset *f, int want_support, vw_bvh *bvh, int **terms,
                           int *count_out) {
    int n = 0;
    for (int i = 0; i < f->count; ++i)
        n += want_support ? f->terms[i].has_support : f->terms[i].has_focus;
    *count_out = n;
    if (n == 0) return 0;
    double(*lo)[3] = malloc((size_t)n * sizeof *lo), (*hi)[3] = malloc((size_t)n * sizeof *hi);
    *terms = malloc((size_t)n * sizeof **terms);
    int rc = -1;
    if (lo && hi && *terms) {
        int k = 0;
        for (int i = 0; i < f->count; ++i) {
            const vw_term *t = &f->terms[i];
            if (!(want_support ? t->has_support : t->has_focus)) continue;
            memcpy(lo[k], want_support ? t->support_min : t->focus_min, sizeof lo[k]);
            memcpy(hi[k], want_support ? t->support_max : t->focus_max, sizeof hi[k]);
            (*terms)[k++] = i;
        }
        rc = vw_bvh_build(bvh, (const double(*)[3])lo, (const double(*)[3])hi, n);
    }
    free(lo), free(hi);
    return rc;
}

int vw_fieldset_prepare(vw_fieldset *f) {
    if (f->index) return 0;
    struct vw_term_index *x = calloc(1, sizeof *x);
    if (!x) return -1;
    f->index = x;
    int supported = 0, foci = 0;
    x->everywhere = malloc((size_t)(f->count ? f->count : 1) * sizeof *x->everywhere);
    if (!x->everywhere || vw__index_boxes(f, 1, &x->supported, &x->supported_terms, &supported) ||
        vw__index_boxes(f, 0, &x->foci, &x->focus_terms, &foci)) {
        vw_fieldset_release(f);
        return -1;
    }
    for (int i = 0; i < f->count; ++i) {
        if (!f->terms[i].has_support) x->everywhere[x->everywhere_count++] = i;
        if (f->terms[i].has_focus && f->terms[i].focus_scale > x->max_focus_scale)
            x->max_focus_scale = f->terms[i].focus_scale;
    }
    return 0;
}

void vw_fieldset_release(vw_fieldset *f) {
    struct vw_term_index *x = f->index;
    if (!x) return;
    free(x->everywhere);
    vw_bvh_free(&x->supported);
    free(x->supported_terms);
    vw_bvh_free(&x->foci);
    free(x->focus_terms);
    free(x);
    f->index = NULL;
}

typedef struct vw__visit {
    const int *terms;
    vw_term_visit_fn visit;
    void *user;
} vw__visit;

static int vw__visit_prim(void *user, int prim) {
    vw__visit *v = user;
    v->visit(v->user, v->terms[prim]);
    return 0;
}

void vw_term_index_visit(const vw_fieldset *f, const double y[3], vw_term_visit_fn visit,
                         void *user) {
    const struct vw_term_index *x = f->index;
    if (!x) {
        for (int i = 0; i < f->count; ++i)
            visit(user, i);
        return;
    }
    for (int k = 0; k < x->everywhere_count; ++k)
        visit(user, x->everywhere[k]);
    vw__visit v = {x->supported_terms, visit, user};
    vw_bvh_query_point(&x->supported, y, vw__visit_prim, &v);
}
