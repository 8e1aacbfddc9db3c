/* vw_common.cpp - library initialisation and error-message helpers. */
#include "vw_internal.h"
#include "vw_parallel_read.h"

#include <cstring>
#include <exception>
#include <mutex>
#include <new>

namespace vw {

void ensure_initialized() {
    static std::once_flag once;
    std::call_once(once, [] {
        openvdb::initialize();
        install_parallel_leaf_reading();
    });
}

void set_error(char *err, size_t errlen, const std::string &msg) {
    if (!err || errlen == 0) return;
    size_t n = msg.size() < errlen - 1 ? msg.size() : errlen - 1;
    for (size_t i = 0; i < n; ++i) {
        char c = msg[i];
        err[i] = (c == '\n' || c == '\r' || c == '\t') ? ' ' : c;
    }
    err[n] = '\0';
}

/* Exception texts from corrupt files can quote garbage read from the file (e.g. a grid
 * type name): keep them printable, collapse whitespace runs and cap their length. */
static std::string tidy(const char *text) {
    constexpr size_t kMax = 200;
    std::string out;
    for (const char *p = text; *p && out.size() < kMax; ++p) {
        const unsigned char c = static_cast<unsigned char>(*p);
        if (c == ' ' || c == '\n' || c == '\r' || c == '\t') {
            if (!out.empty() && out.back() != ' ') out += ' ';
        } else {
            out += (c < 0x20 || c >= 0x7f) ? '?' : char(c);
        }
    }
    while (!out.empty() && out.back() == ' ')
        out.pop_back();
    if (out.size() >= kMax) out += "...";
    return out.empty() ? "unknown error" : out;
}

std::string describe_current_exception() {
    try {
        throw;
    } catch (const std::bad_alloc &) {
        return "out of memory";
    } catch (const std::exception &e) {
        return tidy(e.what() ? e.what() : "");
    } catch (...) {
        return "unknown error";
    }
}

} // namespace vw
