/* vw_plain_threads.h - a parallel loop on plain threads for the finishing steps written
 * here (the band sweep, the band's dilation). */
#ifndef VW_PLAIN_THREADS_H
#define VW_PLAIN_THREADS_H

#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace vw {

/* f(i) for i = 0 .. count - 1 on plain threads (as many as TBB may use: --threads), each
 * taking the next index. Not TBB tasks: ThreadSanitizer sees these threads start and join,
 * so it checks the loops themselves (it cannot see TBB's hand-offs, tests/fuzz/tsan.supp). */
template <typename F> void for_each_index(size_t count, const F &f) {
    const size_t allowed =
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
    const size_t threads = std::max<size_t>(1, std::min(count, allowed));
    std::atomic<size_t> next{0};
    auto work = [&] {
        for (size_t i; (i = next.fetch_add(1)) < count;)
            f(i);
    };
    std::vector<std::thread> pool;
    for (size_t t = 1; t < threads; ++t)
        pool.emplace_back(work);
    work();
    for (std::thread &t : pool)
        t.join();
}

} // namespace vw

#endif
