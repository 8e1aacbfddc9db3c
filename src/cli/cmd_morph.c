/* voxwarp morph: feature-based volume metamorphosis of A into B (Lerios et al. 1995), one
 * file per frame. docs/morph.md. */
#include "cli/cli.h"
#include "scene/scene.h"
#include "sequence/frame_pattern.h"
#include "sequence/morph.h"
#include "warps/warps.h"

#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { VW_MAX_RULES = 256 };

static void vw__morph_help(FILE *f) {
    fprintf(
        f,
        "usage: voxwarp morph SCENE.json A.vdb B.vdb OUT_PATTERN --frames N [options]\n\n"
        "Morphs A into B over N frames numbered 1..N: frame k is the morph at\n"
        "t = (k-1)/(N-1), so frame 1 is A and frame N is B. The scene holds one features\n"
        "warp: each feature's source lies in A, its target in B. Each frame warps A and B\n"
        "onto the features interpolated at t and blends the two, grid by grid (by name).\n"
        "OUT_PATTERN names the frames: ####, %%04d or $F4 stand for k.\n\n"
        "  --frames N                 number of frames (>= 1)\n"
        "  --blend [GRID=]SCHEDULE    linear (default) | smoothstep | opacity | opacity:K\n"
        "                             (repeatable; without GRID= for every grid)\n"
        "  --missing GRID=POLICY      a grid in only one input: a | b (keep that input's,\n"
        "                             warped) | skip (leave it out) | fade (blend with nothing)\n"
        "  --time-control C           animate-targets (default) | interpolate-d | strength |\n"
        "                             per-feature (paper section 8.1; see docs/morph.md)\n\n"
        "warp options:\n%s",
        vw_common_opts_help);
}

/* ---- signals: the warped temporaries go too ----------------------------------------- */

static struct sigaction vw__prev[2];

static void vw__on_signal(int sig) {
    vw_morph_remove_temporaries();
    const struct sigaction *p = &vw__prev[sig == SIGTERM];
    if (p->sa_handler != SIG_DFL && p->sa_handler != SIG_IGN)
        p->sa_handler(sig);
    else
        vw_cli_interrupted = sig;
}

static void vw__install_signals(void) {
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = vw__on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &vw__prev[0]);
    sigaction(SIGTERM, &sa, &vw__prev[1]);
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

/* "GRID=VALUE" or (allow_all) "VALUE": splits at the last '='. */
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

/* The scene's one features warp, at frame `frame`. */
static int vw__read_features(const char *path, double frame, vw_scene *scene,
                             const vw_features_params **features, vw_error *err) {
    if (vw_scene_read(path, frame, scene, err)) return 2;
    if (scene->count != 1 || scene->warps[0].cls != &vw_warp_features) {
        int n = scene->count;
        const char *what = n ? scene->warps[n > 1 ? 1 : 0].cls->name : "";
        vw_scene_free(scene);
        if (n == 0)
            return vw_fail(err, 2, "%s: warps: a morph needs one features warp, the scene has none",
                           path);
        if (n > 1)
            return vw_fail(
                err, 2,
                "%s: warps: a morph needs exactly one features warp, the scene has %d warps", path,
                n);
        return vw_fail(err, 2, "%s: warps[0].type: a morph needs a features warp, not %s", path,
                       what);
    }
    *features = scene->warps[0].params;
    return 0;
}

int vw_cmd_morph(int argc, char **argv) {
    vw_common_opts o;
    vw_common_opts_init(&o);
    const char *pos[4];
    int npos = 0, rule_count = 0, tc = VW_TIME_ANIMATE_TARGETS;
    long frames = 0;
    static vw_morph_rule rules[VW_MAX_RULES];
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
        if (strcmp(a, "--stats") == 0)
            return vw_cli_fail(
                VW_EXIT_USAGE,
                "morph: --stats is not supported (each frame runs two warps and a blend)");
        int takes = strcmp(a, "--frames") == 0 || strcmp(a, "--blend") == 0 ||
                    strcmp(a, "--missing") == 0 || strcmp(a, "--time-control") == 0;
        if (takes) {
            if (i + 1 >= argc) return vw_cli_fail(VW_EXIT_USAGE, "%s needs a value", a);
            char *v = argv[++i];
            if (strcmp(a, "--frames") == 0) {
                if (vw_cli_parse_int(a, v, 1, 1000000, &frames, &err)) return vw_cli_report(&err);
            } else if (strcmp(a, "--time-control") == 0) {
                if ((tc = vw_time_control_parse(v)) < 0)
                    return vw_cli_fail(VW_EXIT_USAGE,
                                       "--time-control: expected animate-targets, interpolate-d, "
                                       "strength or per-feature, got \"%s\"",
                                       v);
            } else {
                if (rule_count == VW_MAX_RULES)
                    return vw_cli_fail(VW_EXIT_USAGE,
                                       "%s: at most %d --blend and --missing options", a,
                                       VW_MAX_RULES);
                vw_morph_rule *r = &rules[rule_count++];
                memset(r, 0, sizeof *r);
                const char *value;
                vw__split(v, &r->grid, &value);
                if (r->grid && !*r->grid)
                    return vw_cli_fail(VW_EXIT_USAGE, "%s: empty grid name in \"=%s\"", a, value);
                if (strcmp(a, "--blend") == 0) {
                    if (vw_blend_parse(value, &r->blend, &err)) return vw_cli_report(&err);
                    r->has_blend = 1;
                } else {
                    int m = vw_missing_parse(value);
                    if (m < 0)
                        return vw_cli_fail(VW_EXIT_USAGE,
                                           "--missing: expected GRID=a|b|skip|fade, got \"%s\"",
                                           value);
                    r->missing = (vw_missing_policy)m;
                    r->has_missing = 1;
                }
            }
            continue;
        }
        int r = vw_common_opts_parse(&o, argc, argv, &i, &err);
        if (r < 0) return vw_cli_report(&err);
        if (r == 1) continue;
        if ((r = vw_cli_take_positional("morph", "SCENE.json A.vdb B.vdb OUT_PATTERN --frames N", a,
                                        pos, &npos, 4)))
            return r;
    }
    if (vw_cli_check_positional("morph", "SCENE.json A.vdb B.vdb OUT_PATTERN", npos, 4))
        return VW_EXIT_USAGE;
    if (frames < 1) return vw_cli_fail(VW_EXIT_USAGE, "morph: --frames N is required (N >= 1)");
    vw_frame_pattern out_pat;
    if (vw_frame_pattern_parse(pos[3], &out_pat, &err)) return vw_cli_report(&err);
    if (frames > 1 && !out_pat.has_token)
        return vw_cli_fail(VW_EXIT_USAGE,
                           "morph: OUT_PATTERN %s has no frame token (####, %%04d or $F4): every "
                           "frame would overwrite it",
                           pos[3]);

    vw_scene scene;
    const vw_features_params *features;
    if (vw__read_features(pos[0], 1.0, &scene, &features, &err)) return vw_cli_report(&err);
    vw_scene_free(&scene);

    vw__install_signals();
    vw_file *fa = NULL, *fb = NULL;
    char msg[VW_ERROR_MAX];
    if (vw_file_open(pos[1], &fa, msg, sizeof msg)) return vw_cli_fail(VW_EXIT_FAILURE, "%s", msg);
    if (vw_file_open(pos[2], &fb, msg, sizeof msg)) {
        vw_file_close(fa);
        return vw_cli_fail(VW_EXIT_FAILURE, "%s", msg);
    }
    vw_morph_plan plan;
    int rc = vw_morph_plan_build(fa, fb, o.warp.grid_count ? o.grids : NULL, o.warp.grid_count,
                                 rules, rule_count, &plan, &err);
    if (rc) {
        vw_file_close(fa), vw_file_close(fb);
        return vw_cli_report(&err);
    }
    if (plan.count == 0)
        vw_cli_note(o.quiet, "no float or vec3 grid to morph; every frame is a copy of %s",
                    plan.base_b ? pos[2] : pos[1]);

    vw__morph_bar bar = {.frames = frames, .quiet = o.quiet, .start = vw_cli_now()};
    vw_progress_init(&bar.bar, "morph", 1);
    vw_morph_opts mo = {.warp = o.warp, .time_control = (vw_time_control)tc};
    mo.warp.grids = NULL;
    mo.warp.grid_count = 0;
    mo.warp.cancel = &vw_cli_interrupted;
    mo.warp.progress = vw_progress_update;
    mo.warp.progress_user = &bar.bar;
    mo.warp.note_user = &o.quiet;
    mo.stage = vw__stage;
    mo.stage_user = &bar;
    char *out_name = malloc(PATH_MAX);
    if (!out_name) rc = vw_fail(&err, 1, "out of memory");
    long k = 1;
    for (; k <= frames && !rc; ++k) {
        if (vw_cli_interrupted) {
            rc = vw_fail(&err, 1, "interrupted before frame %ld; frames 1 to %ld are written", k,
                         k - 1);
            break;
        }
        double t = frames == 1 ? 0.0 : (double)(k - 1) / (double)(frames - 1);
        bar.frame = k;
        mo.warp.frame = (double)k;
        if (vw_frame_pattern_format(&out_pat, k, out_name, PATH_MAX, &err) ||
            vw_cli_check_output(out_name, &err) ||
            vw__read_features(pos[0], (double)k, &scene, &features, &err)) {
            rc = err.code ? err.code : 1;
            break;
        }
        vw_morph_stats st;
        rc = vw_morph_frame(features, &plan, fa, fb, t, out_name, &mo, &st, &err);
        vw_scene_free(&scene);
        if (rc) {
            char reason[VW_ERROR_MAX];
            snprintf(reason, sizeof reason, "%s", err.message);
            if (vw_cli_interrupted)
                vw_fail(&err, 1, "interrupted at frame %ld; %s not written (frames 1 to %ld are)",
                        k, out_name, k - 1);
            else
                vw_fail(&err, rc, "frame %ld (t = %.6g): %s", k, t, reason);
        }
    }
    vw_progress_end(&bar.bar);
    free(out_name);
    vw_morph_plan_free(&plan);
    vw_file_close(fa);
    vw_file_close(fb);
    return rc ? vw_cli_report(&err) : VW_EXIT_OK;
}
