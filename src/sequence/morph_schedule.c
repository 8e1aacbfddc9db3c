/* Blend schedules and the --missing words (morph.h). */
#include "sequence/morph.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

int vw_blend_parse(const char *text, vw_blend *b, vw_error *err) {
    b->depth = 0.0;
    if (strcmp(text, "linear") == 0) return b->kind = VW_BLEND_LINEAR, 0;
    if (strcmp(text, "smoothstep") == 0) return b->kind = VW_BLEND_SMOOTHSTEP, 0;
    if (strncmp(text, "opacity", 7) == 0 && (text[7] == '\0' || text[7] == ':')) {
        b->kind = VW_BLEND_OPACITY;
        if (text[7] == ':') {
            char *end;
            errno = 0;
            double k = strtod(text + 8, &end);
            if (end == text + 8 || *end || errno || !(k > 0.0) || !isfinite(k))
                return vw_fail(err, 2,
                               "--blend: \"%s\": the optical depth K of opacity:K must be a "
                               "number > 0",
                               text),
                       -1;
            b->depth = k;
        }
        return 0;
    }
    return vw_fail(err, 2,
                   "--blend: unknown schedule \"%s\" (linear, smoothstep, opacity, opacity:K)",
                   text),
           -1;
}

double vw_blend_weight(vw_blend_kind kind, double t) {
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
    return kind == VW_BLEND_SMOOTHSTEP ? t * t * (3.0 - 2.0 * t) : t;
}

double vw_blend_opacity(double a, double b, double t, double depth) {
    a = a > 0.0 ? a : 0.0;
    b = b > 0.0 ? b : 0.0;
    if (t <= 0.0 || a == b) return a;
    if (t >= 1.0) return b;
    /* -ln((1-t) e^{-K a} + t e^{-K b}) / K, factored about m = min(a, b) for large K */
    double m = a < b ? a : b;
    double s = (1.0 - t) * exp(-depth * (a - m)) + t * exp(-depth * (b - m));
    return m - log(s) / depth;
}

int vw_missing_parse(const char *name) {
    if (strcmp(name, "a") == 0) return VW_MISSING_A;
    if (strcmp(name, "b") == 0) return VW_MISSING_B;
    if (strcmp(name, "skip") == 0) return VW_MISSING_SKIP;
    if (strcmp(name, "fade") == 0) return VW_MISSING_FADE;
    return -1;
}
