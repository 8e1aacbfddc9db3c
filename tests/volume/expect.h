/* expect.h - the volume tests' one check: a failed expectation printed as one line and
 * counted; main returns report(name, what) at the end. Header-only, one test per program. */
#pragma once

#include <cstdio>
#include <string>

namespace vw_test {

inline int failures = 0;

inline void expect(bool ok, const std::string &what) {
    if (ok) return;
    ++failures;
    std::fprintf(stderr, "FAIL %s\n", what.c_str());
}

/* 0 when nothing failed (then "<name>: <passed>" on stdout), else 1 */
inline int report(const char *name, const char *passed) {
    if (failures)
        std::fprintf(stderr, "%d failure(s)\n", failures);
    else
        std::printf("%s: %s\n", name, passed);
    return failures ? 1 : 0;
}

} // namespace vw_test
