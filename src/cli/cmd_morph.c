/* voxwarp morph: feature-based volume metamorphosis of A into B (Lerios et al. 1995), one
 * file per frame. docs/morph.md. */
#include "cli/cli.h"
#include "cli/shares.h"
#include "scene/scene.h"
#include "sequence/frame_pattern.h"
#include "sequence/frame_range.h"
#include "sequence/morph.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { VW_MAX_RULES = 256 };

static void vw__morph_help(FILE *f) {
    fprintf(
        f,
        "usage: voxwarp morph SCENE.json A.vdb B.vdb OUT_PATTERN --frames N [options]\n\n"
        "Morphs A into B over N frames numbered 1..N: frame k is the morph at\n"
        "t = (k-1)/(N-1) (t = 0 for N = 1), so frame 1 is A and frame N is B. The scene's\n"
        "warps take A onto B (a features warp: each feature's source lies in A, its target\n"
        "in B). Each frame warps A and B onto the warps interpolated at t and blends the\n"
        "two, grid by grid. OUT_PATTERN names the frames: ####, %%04d or $F4 stand for k.\n\n"
        "  --frames N                 number of frames (>= 1)\n"
        "  --pair A_GRID=B_GRID       blend A's grid A_GRID with B's B_GRID (repeatable);\n"
        "                             grids also pair by name, or as the only grid of a kind\n"
        "  --blend [GRID=]SCHEDULE    linear (default) | smoothstep | opacity | opacity:K\n"
        "                             (repeatable; without GRID= for every grid)\n"
        "  --missing GRID=POLICY      a grid in only one input: a | b (keep that input's,\n"
        "                             warped) | skip (leave it out) | fade (blend with nothing)\n"
        "  --time-control C           animate-targets (default) | interpolate-d | strength |\n"
        "                             per-feature (paper section 8.1; see docs/morph.md)\n"
        "  --shard K/N, --resume      as for batch (docs/batch-and-farm.md)\n"
        "  --stats PATTERN            per-frame statistics, e.g. stats_####.json\n"
        "  --voxel-size S, --like R   the output's transform; default: A's, B's, or between\n"
        "                             them when their voxel sizes differ (docs/morph.md)\n\n"
        "warp options:\n%s",
        vw_common_opts_help);
}

/* ---- progress ----------------------------------------------------------------------- */

typedef struct vw__morph_bar {
    vw_progress bar;
    char label[96];
    long frame, frames;
    int quiet;
    double start; /* the morph's start: frames done so far give the time left */
} vw__morph_bar;

static void vw__stage(void *user, const char *what) {
    vw__morph_bar *m = user;
    vw_progress_end(&m->bar);
    double el = vw_cli_now() - m->start;
    if (m->frame > 1)
        snprintf(m->label, sizeof m->label, "frame %ld/%ld, %.0fs left: %s", m->frame, m->frames,
                 el / (double)(m->frame - 1) * (double)(m->frames - m->frame + 1), what);
    else
        snprintf(m->label, sizeof m->label, "frame %ld/%ld: %s", m->frame, m->frames, what);
    vw_progress_init(&m->bar, m->label, m->quiet);
    vw_progress_update(&m->bar, 0, 1);
}

/* ---- options ------------------------------------------------------------------------ */

/* "GRID=VALUE" or "VALUE": splits at the last '='. */
static void vw__split(char *arg, const char **grid, const char **value) {
    char *eq = strrchr(arg, '=');
    if (eq) {
        *eq = '\0';
        *grid = arg;
        *value = eq + 1;
    } else {
        *grid = NULL;
        *value = arg;
    }
}

typedef struct vw__morph_args {
    const char *pos[4];
    int npos;
    long frames;
    int tc, resume;
    const char *shard_text;
    vw_morph_rule rules[VW_MAX_RULES];
    int rule_count;
    vw_morph_pair pairs[VW_MAX_RULES];
    int pair_count;
} vw__morph_args;

/* Parses the morph's own options; 1 if argv[*i] was one, 0 if not, -1 on error. */
static int vw__morph_option(vw__morph_args *m, int argc, char **argv, int *i, vw_error *err) {
    const char *a = argv[*i];
    if (strcmp(a, "--resume") == 0) return m->resume = 1, 1;
    int takes = strcmp(a, "--frames") == 0 || strcmp(a, "--blend") == 0 ||
                strcmp(a, "--missing") == 0 || strcmp(a, "--time-control") == 0 ||
                strcmp(a, "--pair") == 0 || strcmp(a, "--shard") == 0;
    if (!takes) return 0;
    if (*i + 1 >= argc) return vw_fail(err, 2, "%s needs a value", a), -1;
    char *v = argv[++*i];
    if (strcmp(a, "--frames") == 0)
        return vw_cli_parse_int(a, v, 1, 1000000, &m->frames, err) ? -1 : 1;
    if (strcmp(a, "--shard") == 0) return m->shard_text = v, 1;
    if (strcmp(a, "--time-control") == 0) {
        if ((m->tc = vw_time_control_parse(v)) < 0)
            return vw_fail(err, 2,
                           "--time-control: expected animate-targets, interpolate-d, strength or "
                           "per-feature, got \"%s\"",
                           v),
                   -1;
        return 1;
    }
    if (m->rule_count == VW_MAX_RULES || m->pair_count == VW_MAX_RULES)
        return vw_fail(err, 2, "%s: at most %d of each of --pair, --blend and --missing", a,
                       VW_MAX_RULES),
               -1;
    const char *grid, *value;
    vw__split(v, &grid, &value);
    if (grid && !*grid) return vw_fail(err, 2, "%s: empty grid name in \"=%s\"", a, value), -1;
    if (strcmp(a, "--pair") == 0) {
        if (!grid || !*value)
            return vw_fail(err, 2, "--pair: expected A_GRID=B_GRID, got \"%s\"", v), -1;
        m->pairs[m->pair_count++] = (vw_morph_pair){grid, value};
        return 1;
    }
    vw_morph_rule *r = &m->rules[m->rule_count++];
    memset(r, 0, sizeof *r);
    r->grid = grid;
    if (strcmp(a, "--blend") == 0) {
        if (vw_blend_parse(value, &r->blend, err)) return -1;
        r->has_blend = 1;
        return 1;
    }
    int p = vw_missing_parse(value);
    if (p < 0)
        return vw_fail(err, 2, "--missing: expected GRID=a|b|skip|fade, got \"%s\"", value), -1;
    r->missing = (vw_missing_policy)p;
    r->has_missing = 1;
    return 1;
}

/* ---- one frame ---------------------------------------------------------------------- */

typedef struct vw__run {
    const vw__morph_args *m;
    const vw_common_opts *o;
    const vw_morph_plan *plan;
    const vw_file *a, *b;
    vw_morph_opts mo;
    vw_frame_pattern out_pat, stats_pat;
    char *out_name, *stats_name;
} vw__run;

static int vw__frame(vw__run *r, long k, vw_error *err) {
    long frames = r->m->frames;
    double t = frames == 1 ? 0.0 : (double)(k - 1) / (double)(frames - 1);
    double t0 = vw_cli_now();
    vw_scene scene;
    r->mo.warp.frame = (double)k;
    if (vw_frame_pattern_format(&r->out_pat, k, r->out_name, PATH_MAX, err) ||
        (r->o->stats_path &&
         vw_frame_pattern_format(&r->stats_pat, k, r->stats_name, PATH_MAX, err)) ||
        vw_cli_check_output(r->out_name, err) ||
        (r->o->stats_path && vw_cli_check_output(r->stats_name, err)))
        return err->code ? err->code : 1;
    if (vw_scene_read(r->m->pos[0], (double)k, &scene, err)) return 2;
    vw_morph_stats st;
    int rc = vw_morph_frame(&scene, r->plan, r->a, r->b, t, r->out_name, &r->mo, &st, err);
    vw_scene_free(&scene);
    if (!rc && r->o->stats_path) {
        vw_run_times times = {0.0, st.warp_seconds + st.blend_seconds, st.write_seconds,
                              vw_cli_now() - t0};
        rc = vw_cli_write_stats(r->stats_name, &st.warp, &times, err);
    }
    if (rc) {
        char reason[VW_ERROR_MAX];
        snprintf(reason, sizeof reason, "%s", err->message);
        if (vw_cli_interrupted)
            vw_fail(err, 1, "interrupted at frame %ld; %s not written", k, r->out_name);
        else
            vw_fail(err, rc, "frame %ld (t = %.6g): %s", k, t, reason);
    }
    return rc;
}

int vw_cmd_morph(int argc, char **argv) {
    vw_common_opts o;
    vw_common_opts_init(&o);
    static vw__morph_args m;
    memset(&m, 0, sizeof m);
    vw_error err = {0};
    for (int i = 1; i < argc; ++i) {
        char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            vw__morph_help(stdout);
            return VW_EXIT_OK;
        }
        if (strcmp(a, "--frame") == 0)
            return vw_cli_fail(VW_EXIT_USAGE, "morph: --frame does not apply: frame k's scene is "
                                              "read at frame k (use --frames N)");
        if (strcmp(a, "--preview") == 0)
            return vw_cli_fail(VW_EXIT_USAGE, "morph: --preview does not apply; render a frame "
                                              "with voxwarp preview");
        int r = vw__morph_option(&m, argc, argv, &i, &err);
        if (r == 0) r = vw_common_opts_parse(&o, argc, argv, &i, &err);
        if (r < 0) return vw_cli_report(&err);
        if (r == 1) continue;
        if ((r = vw_cli_take_positional("morph", "SCENE.json A.vdb B.vdb OUT_PATTERN --frames N", a,
                                        m.pos, &m.npos, 4)))
            return r;
    }
    if (vw_cli_check_positional("morph", "SCENE.json A.vdb B.vdb OUT_PATTERN", m.npos, 4))
        return VW_EXIT_USAGE;
    if (m.frames < 1) return vw_cli_fail(VW_EXIT_USAGE, "morph: --frames N is required (N >= 1)");
    vw__run run = {.m = &m, .o = &o};
    if (vw_frame_pattern_parse(m.pos[3], &run.out_pat, &err) ||
        (o.stats_path && vw_frame_pattern_parse(o.stats_path, &run.stats_pat, &err)))
        return vw_cli_report(&err);
    if (m.frames > 1 && !run.out_pat.has_token)
        return vw_cli_fail(VW_EXIT_USAGE,
                           "morph: OUT_PATTERN %s has no frame token (####, %%04d or $F4): every "
                           "frame would overwrite it",
                           m.pos[3]);
    if (m.frames > 1 && o.stats_path && !run.stats_pat.has_token)
        return vw_cli_fail(VW_EXIT_USAGE,
                           "morph: --stats %s has no frame token (e.g. stats_####.json)",
                           o.stats_path);
    vw_frame_range range = {1, m.frames, 1, (size_t)m.frames};
    vw_shard shard;
    size_t mine;
    if (vw_cli_shard_setup(m.shard_text, &range, o.quiet, &shard, &mine, &err))
        return vw_cli_report(&err);
    if (mine == 0) return VW_EXIT_OK;

    /* a scene that does not read, or cannot be morphed, is bad usage, said once */
    vw_scene scene;
    if (vw_scene_read(m.pos[0], 1.0, &scene, &err)) return vw_cli_report(&err);
    int rc = vw_morph_scene_check(&scene, (vw_time_control)m.tc, &err);
    vw_scene_free(&scene);
    if (rc) {
        char reason[VW_ERROR_MAX];
        snprintf(reason, sizeof reason, "%s", err.message);
        vw_fail(&err, 2, "%s: %s", m.pos[0], reason);
        return vw_cli_report(&err);
    }

    vw_file *fa = NULL, *fb = NULL;
    char msg[VW_ERROR_MAX];
    if (vw_file_open(m.pos[1], &fa, msg, sizeof msg))
        return vw_cli_fail(VW_EXIT_FAILURE, "%s", msg);
    if (vw_file_open(m.pos[2], &fb, msg, sizeof msg)) {
        vw_file_close(fa);
        return vw_cli_fail(VW_EXIT_FAILURE, "%s", msg);
    }
    vw_morph_plan plan;
    rc = vw_morph_plan_build(fa, fb, o.warp.grid_count ? o.grids : NULL, o.warp.grid_count, m.pairs,
                             m.pair_count, m.rules, m.rule_count, &plan, &err);
    if (rc) {
        vw_file_close(fa), vw_file_close(fb);
        return vw_cli_report(&err);
    }
    for (int i = 0; i < plan.note_count; ++i)
        vw_cli_note(o.quiet, "%s", plan.notes[i]);
    if (plan.count == 0)
        vw_cli_note(o.quiet, "no float or vec3 grid to morph; every frame is a copy of %s",
                    plan.base_b ? m.pos[2] : m.pos[1]);

    vw__morph_bar bar = {.frames = m.frames, .quiet = o.quiet, .start = vw_cli_now()};
    vw_progress_init(&bar.bar, "morph", 1);
    run.plan = &plan, run.a = fa, run.b = fb;
    run.mo = (vw_morph_opts){.warp = o.warp, .time_control = (vw_time_control)m.tc};
    if (o.out_spec.has_like) {
        run.mo.transform.space = VW_MORPH_SPACE_LIKE;
        memcpy(run.mo.transform.like, o.out_spec.like, sizeof o.out_spec.like);
    } else if (o.out_spec.voxel_size > 0.0) {
        run.mo.transform.space = VW_MORPH_SPACE_VOXEL;
        run.mo.transform.voxel_size = o.out_spec.voxel_size;
    }
    run.mo.warp.grids = NULL;
    run.mo.warp.grid_count = 0;
    run.mo.warp.cancel = &vw_cli_interrupted;
    run.mo.warp.progress = vw_progress_update;
    run.mo.warp.progress_user = &bar.bar;
    run.mo.warp.note_user = &o.quiet;
    run.mo.stage = vw__stage;
    run.mo.stage_user = &bar;
    run.out_name = malloc(PATH_MAX);
    run.stats_name = malloc(PATH_MAX);
    if (!run.out_name || !run.stats_name) rc = vw_fail(&err, 1, "out of memory");
    size_t written = 0, skipped = 0;
    for (size_t i = (size_t)(shard.index - 1); i < range.count && !rc; i += (size_t)shard.count) {
        long k = vw_frame_range_at(&range, i);
        if (vw_cli_interrupted) {
            rc = vw_fail(&err, 1,
                         "interrupted before frame %ld; %zu frames written, run again with "
                         "--resume to go on",
                         k, written + skipped);
            break;
        }
        if (m.resume) {
            char why[VW_ERROR_MAX];
            if (vw_frame_pattern_format(&run.out_pat, k, run.out_name, PATH_MAX, &err)) {
                rc = err.code;
                break;
            }
            int c = vw_cli_output_complete(run.out_name, why, sizeof why);
            if (c > 0) {
                ++skipped;
                continue;
            }
            if (c < 0)
                vw_cli_note(o.quiet, "frame %ld: %s does not read (%s); morphing it again", k,
                            run.out_name, why);
        }
        bar.frame = k;
        if ((rc = vw__frame(&run, k, &err)) == 0) ++written;
    }
    vw_progress_end(&bar.bar);
    if (!rc && skipped)
        vw_cli_note(o.quiet, "%zu frames written, %zu already there (--resume)", written, skipped);
    free(run.out_name);
    free(run.stats_name);
    vw_morph_plan_free(&plan);
    vw_file_close(fa);
    vw_file_close(fb);
    return rc ? vw_cli_report(&err) : VW_EXIT_OK;
}
