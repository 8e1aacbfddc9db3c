/* Which grids a morph blends, keeps or leaves out (morph.h, docs/morph.md "The output's
 * grids"). */
#include "sequence/morph.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { VW_KIND_FOG = 0, VW_KIND_LEVEL_SET = 1, VW_KIND_VEC3 = 2 };
static const char *const vw__kind_names[] = {"fog (float) grid", "level set", "vec3 grid"};

static int vw__kind(const vw_grid_info *g) {
    if (g->components == 3) return VW_KIND_VEC3;
    return g->grid_class == VW_CLASS_LEVEL_SET ? VW_KIND_LEVEL_SET : VW_KIND_FOG;
}

static const char *vw__kind_text(const vw_grid_info *g) {
    static const char *const a[] = {"a float grid", "a level set", "a vec3 grid"};
    return a[vw__kind(g)];
}

/* The first float / vec3 grid named `name`, or -1. */
static int vw__find(const vw_file *f, const char *name) {
    for (int i = 0; i < vw_file_grid_count(f); ++i) {
        const vw_grid_info *g = vw_file_grid(f, i);
        if (g->kind != VW_GRID_OTHER && strcmp(g->name, name) == 0) return i;
    }
    return -1;
}

/* A grid that takes part: float / vec3, the first of its name. */
static int vw__usable(const vw_file *f, int i) {
    const vw_grid_info *g = vw_file_grid(f, i);
    return g->kind != VW_GRID_OTHER && vw__find(f, g->name) == i;
}

static int vw__listed(const char *const *names, int n, const char *name) {
    for (int i = 0; i < n; ++i)
        if (name && strcmp(names[i], name) == 0) return 1;
    return 0;
}

static double vw__active_volume(const vw_grid_info *g) {
    double L[3][3];
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            L[r][c] = g->index_to_world[r][c];
    return (double)g->active_voxels * fabs(vw_mat3_det(L));
}

static int vw__rule_matches(const vw_morph_rule *r, const vw_morph_grid *g) {
    return !r->grid || (g->name_a && strcmp(r->grid, g->name_a) == 0) ||
           (g->name_b && strcmp(r->grid, g->name_b) == 0);
}

/* The rule for grid g: a grid's own setting beats one for every grid; the last one given
 * wins among equals. */
static void vw__resolve(const vw_morph_rule *rules, int n, vw_morph_grid *g) {
    int blend_own = 0, missing_own = 0;
    g->blend = (vw_blend){VW_BLEND_LINEAR, 0.0};
    g->missing = VW_MISSING_ERROR;
    for (int i = 0; i < n; ++i) {
        const vw_morph_rule *r = &rules[i];
        int own = r->grid != NULL;
        if (!vw__rule_matches(r, g)) continue;
        if (r->has_blend && (own || !blend_own)) g->blend = r->blend, blend_own = own;
        if (r->has_missing && (own || !missing_own)) g->missing = r->missing, missing_own = own;
    }
}

static int vw__own_missing_rule(const vw_morph_rule *rules, int n, const char *name) {
    for (int i = 0; i < n; ++i)
        if (rules[i].has_missing && rules[i].grid && strcmp(rules[i].grid, name) == 0) return 1;
    return 0;
}

void vw_morph_plan_free(vw_morph_plan *plan) {
    free(plan->grids);
    free(plan->warp_a);
    free(plan->warp_b);
    memset(plan, 0, sizeof *plan);
}

static int vw__plan_fail(vw_morph_plan *plan, int *partner) {
    free(partner);
    vw_morph_plan_free(plan);
    return 2;
}

/* Pairs A's grids with B's: partner[ia] = ib or -1; taken[ib] marks B's paired grids. */
static int vw__pair(const vw_file *a, const vw_file *b, const char *const *grids, int grid_count,
                    const vw_morph_pair *pairs, int pair_count, const vw_morph_rule *rules,
                    int rule_count, int *partner, int *taken, vw_morph_plan *plan, vw_error *err) {
    const char *pa = vw_file_path(a), *pb = vw_file_path(b);
    int na = vw_file_grid_count(a), nb = vw_file_grid_count(b);
    for (int i = 0; i < na; ++i)
        partner[i] = -1;
    for (int k = 0; k < pair_count; ++k) {
        int ia = vw__find(a, pairs[k].a), ib = vw__find(b, pairs[k].b);
        if (ia < 0 || ib < 0)
            return vw_fail(err, 2, "--pair %s=%s: no float or vec3 grid named \"%s\" in %s",
                           pairs[k].a, pairs[k].b, ia < 0 ? pairs[k].a : pairs[k].b,
                           ia < 0 ? pa : pb);
        if (partner[ia] >= 0 || taken[ib])
            return vw_fail(err, 2, "--pair %s=%s: grid \"%s\" is already paired", pairs[k].a,
                           pairs[k].b, partner[ia] >= 0 ? pairs[k].a : pairs[k].b);
        partner[ia] = ib, taken[ib] = 1;
    }
    int all = !grids || grid_count == 0;
    /* by name */
    for (int i = 0; i < na; ++i) {
        if (!vw__usable(a, i) || partner[i] >= 0) continue;
        int ib = vw__find(b, vw_file_grid(a, i)->name);
        if (ib >= 0 && !taken[ib]) partner[i] = ib, taken[ib] = 1;
    }
    /* the only grid of a kind in each file, both still single */
    for (int kind = 0; kind < 3; ++kind) {
        int ca = 0, cb = 0, ia = -1, ib = -1;
        for (int i = 0; i < na; ++i)
            if (vw__usable(a, i) && vw__kind(vw_file_grid(a, i)) == kind) ++ca, ia = i;
        for (int i = 0; i < nb; ++i)
            if (vw__usable(b, i) && vw__kind(vw_file_grid(b, i)) == kind) ++cb, ib = i;
        if (ca != 1 || cb != 1 || partner[ia] >= 0 || taken[ib]) continue;
        const char *ga = vw_file_grid(a, ia)->name, *gb = vw_file_grid(b, ib)->name;
        if (vw__own_missing_rule(rules, rule_count, ga) ||
            vw__own_missing_rule(rules, rule_count, gb))
            continue; /* the user said what to do with one of them */
        if (!all && !vw__listed(grids, grid_count, ga) && !vw__listed(grids, grid_count, gb))
            continue;
        partner[ia] = ib, taken[ib] = 1;
        if (plan->note_count < 4)
            snprintf(plan->notes[plan->note_count++], sizeof plan->notes[0],
                     "pairing grid \"%.80s\" of %.60s with grid \"%.80s\" of %.60s: the only %s in "
                     "each (--pair names pairs)",
                     ga, pa, gb, pb, vw__kind_names[kind]);
    }
    return 0;
}

int vw_morph_plan_build(const vw_file *a, const vw_file *b, const char *const *grids,
                        int grid_count, const vw_morph_pair *pairs, int pair_count,
                        const vw_morph_rule *rules, int rule_count, vw_morph_plan *plan,
                        vw_error *err) {
    memset(plan, 0, sizeof *plan);
    const char *pa = vw_file_path(a), *pb = vw_file_path(b);
    for (int i = 0; i < grid_count; ++i)
        if (vw__find(a, grids[i]) < 0 && vw__find(b, grids[i]) < 0)
            return vw_fail(err, 2, "--grid %s: no float or vec3 grid named \"%s\" in %s or %s",
                           grids[i], grids[i], pa, pb);
    for (int i = 0; i < rule_count; ++i)
        if (rules[i].grid && vw__find(a, rules[i].grid) < 0 && vw__find(b, rules[i].grid) < 0)
            return vw_fail(err, 2, "--%s %s=...: no float or vec3 grid named \"%s\" in %s or %s",
                           rules[i].has_blend ? "blend" : "missing", rules[i].grid, rules[i].grid,
                           pa, pb);
    int na = vw_file_grid_count(a), nb = vw_file_grid_count(b), cap = na + nb;
    int *partner = calloc((size_t)(cap ? cap : 1), sizeof *partner), *taken = partner + na;
    plan->grids = calloc((size_t)(cap ? cap : 1), sizeof *plan->grids);
    plan->warp_a = calloc((size_t)(cap ? cap : 1), sizeof *plan->warp_a);
    plan->warp_b = calloc((size_t)(cap ? cap : 1), sizeof *plan->warp_b);
    if (!partner || !plan->grids || !plan->warp_a || !plan->warp_b) {
        vw__plan_fail(plan, partner);
        return vw_fail(err, 1, "out of memory");
    }
    if (vw__pair(a, b, grids, grid_count, pairs, pair_count, rules, rule_count, partner, taken,
                 plan, err))
        return vw__plan_fail(plan, partner);
    int all = !grids || grid_count == 0;
    char missing[VW_ERROR_MAX / 2] = "";
    const char *missing_here = NULL, *missing_there = NULL, *missing_keep = NULL,
               *missing_first = NULL;
    int missing_n = 0, missing_mixed = 0;
    /* A's grids in A's order (with their partners), then those only in B */
    for (int pass = 0; pass < 2; ++pass) {
        const vw_file *f = pass ? b : a;
        for (int i = 0; i < vw_file_grid_count(f); ++i) {
            if (!vw__usable(f, i) || (pass && taken[i])) continue;
            int ia = pass ? -1 : i, ib = pass ? i : partner[i];
            const vw_grid_info *ga = ia >= 0 ? vw_file_grid(a, ia) : NULL;
            const vw_grid_info *gb = ib >= 0 ? vw_file_grid(b, ib) : NULL;
            if (!all && !(ga && vw__listed(grids, grid_count, ga->name)) &&
                !(gb && vw__listed(grids, grid_count, gb->name)))
                continue;
            vw_morph_grid *m = &plan->grids[plan->count++];
            const vw_grid_info *any = ga ? ga : gb;
            m->name = any->name;
            m->name_a = ga ? ga->name : NULL;
            m->name_b = gb ? gb->name : NULL;
            m->ia = ia;
            m->ib = ib;
            vw__resolve(rules, rule_count, m);
            m->components = any->components;
            /* a level set whose background is no distance (Mantaflow's phi_*: 0) is blended
             * as a plain grid: it cannot be rebuilt as a narrow band */
            m->level_set = any->grid_class == VW_CLASS_LEVEL_SET && any->background[0] > 0.0f;
            if (ga && gb && vw__kind(ga) != vw__kind(gb)) {
                vw_fail(err, 2,
                        "grid \"%s\" is %s in %s but grid \"%s\" is %s in %s; only grids of one "
                        "kind are blended",
                        ga->name, vw__kind_text(ga), pa, gb->name, vw__kind_text(gb), pb);
                return vw__plan_fail(plan, partner);
            }
            if (m->blend.kind == VW_BLEND_OPACITY && (m->components != 1 || m->level_set)) {
                vw_fail(err, 2,
                        "--blend %s=opacity: grid \"%s\" is %s; the opacity schedule is for fog "
                        "(density) grids",
                        m->name, m->name, vw__kind_text(any));
                return vw__plan_fail(plan, partner);
            }
            if (m->blend.kind == VW_BLEND_OPACITY && !(m->blend.depth > 0.0)) {
                /* sigma = 1 per unit density per world unit; L = the edge of a cube of the
                 * larger input's active volume: a typical path through the volume */
                double v = fmax(ga ? vw__active_volume(ga) : 0.0, gb ? vw__active_volume(gb) : 0.0);
                m->blend.depth = v > 0.0 ? cbrt(v) : 1.0;
            }
            if (ga && gb) continue;
            const char *here = ga ? pa : pb, *there = ga ? pb : pa;
            const char *keep = ga ? "a" : "b", *other = ga ? "b" : "a";
            if (m->missing == VW_MISSING_ERROR) {
                /* every such grid is named at once (a cache pair may differ by a dozen) */
                if (missing_n++ == 0) {
                    snprintf(missing, sizeof missing, "\"%s\"", m->name);
                    missing_here = here, missing_there = there, missing_keep = keep;
                    missing_first = m->name;
                } else if (strlen(missing) + strlen(m->name) + 8 < sizeof missing) {
                    strcat(missing, ", \""), strcat(missing, m->name), strcat(missing, "\"");
                }
                if (here != missing_here) missing_mixed = 1;
                continue;
            }
            if ((ga && m->missing == VW_MISSING_B) || (gb && m->missing == VW_MISSING_A)) {
                vw_fail(err, 2, "--missing %s=%s: grid \"%s\" is not in %s (only in %s)", m->name,
                        other, m->name, there, here);
                return vw__plan_fail(plan, partner);
            }
        }
    }
    free(partner);
    if (missing_n == 1) {
        vw_fail(err, 2,
                "grid %s is in %s but not in %s: choose --pair (A_GRID=B_GRID) or "
                "--missing %s=%s|skip|fade",
                missing, missing_here, missing_there, missing_first, missing_keep);
        return vw__plan_fail(plan, NULL);
    }
    if (missing_n > 1) {
        vw_fail(err, 2,
                "%d grids are in only one input (%s): %s; choose --pair A_GRID=B_GRID or "
                "--missing GRID=a|b|skip|fade for each, or one policy for all (e.g. --missing "
                "skip)",
                missing_n, missing_mixed ? "some in each" : missing_here, missing);
        return vw__plan_fail(plan, NULL);
    }
    /* The output holds the grids of one input (vw_file_write writes the grids of one
     * file): A's unless a grid only in A is left out or one only in B is kept. */
    const char *keep_a = NULL, *keep_b = NULL, *skip_a = NULL, *skip_b = NULL;
    for (int i = 0; i < plan->count; ++i) {
        const vw_morph_grid *m = &plan->grids[i];
        if (m->ia >= 0 && m->ib >= 0) continue;
        int skip = m->missing == VW_MISSING_SKIP;
        if (m->ia >= 0)
            *(skip ? &skip_a : &keep_a) = m->name;
        else
            *(skip ? &skip_b : &keep_b) = m->name;
    }
    if ((keep_a || skip_b) && (keep_b || skip_a)) {
        /* base A is ruled out by keep_b / skip_a, base B by keep_a / skip_b */
        const char *no_a = keep_b ? keep_b : skip_a, *no_b = keep_a ? keep_a : skip_b;
        vw_fail(err, 2,
                "a morph writes the grids of one input (all of A's or all of B's): grid \"%s\" "
                "(only in %s, %s) rules out %s's and grid \"%s\" (only in %s, %s) rules out "
                "%s's; change one of them with --missing",
                no_a, keep_b ? pb : pa, keep_b ? "kept" : "skipped", pa, no_b, keep_a ? pa : pb,
                keep_a ? "kept" : "skipped", pb);
        return vw__plan_fail(plan, NULL);
    }
    plan->base_b = keep_b || skip_a;
    plan->a_ok = !(keep_b || skip_a);
    plan->b_ok = !(keep_a || skip_b);
    /* drop the grids left out; list what each side warps */
    int n = 0;
    for (int i = 0; i < plan->count; ++i) {
        vw_morph_grid m = plan->grids[i];
        if ((m.ia < 0 || m.ib < 0) && m.missing == VW_MISSING_SKIP) continue;
        plan->grids[n++] = m;
        if (m.ia >= 0) plan->warp_a[plan->warp_a_count++] = m.name_a;
        if (m.ib >= 0) plan->warp_b[plan->warp_b_count++] = m.name_b;
    }
    plan->count = n;
    return 0;
}
