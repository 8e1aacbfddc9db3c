/* test_plain_team.cpp - vw::PlainTeam (volume/vw_plain_threads.h): loop after loop on the
 * same threads, every index visited exactly once per loop, loops of 0, 1 and many indices,
 * the work shared with the team's threads when there are two, and no thread besides the
 * caller under a limit of one (--threads 1). And vw::for_each_index hands an exception back
 * to its caller. */
#include "vw_plain_threads.h"

#include <tbb/global_control.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace {

int failures = 0;

void expect(bool ok, const char *what, size_t loop) {
    if (ok) return;
    if (++failures <= 10) std::fprintf(stderr, "FAIL %s (loop %zu)\n", what, loop);
}

/* 300 loops of varying length (the sweep's pattern: many, mostly short), each index's
 * visits counted; returns the threads that took part */
std::set<std::thread::id> run_loops(vw::PlainTeam &team) {
    std::set<std::thread::id> seen;
    std::mutex seen_mutex;
    for (size_t loop = 0; loop < 300; ++loop) {
        const size_t count = loop % 7 == 0 ? 0 : loop % 5 == 0 ? 1 : 40 + loop % 900;
        std::vector<std::atomic<int>> visits(count);
        team.for_each_index(count, [&](size_t i) {
            visits[i].fetch_add(1);
            volatile double spin = 0; /* a little work, so that both threads get some */
            for (int k = 0; k < 200; ++k)
                spin = spin + k;
            std::lock_guard<std::mutex> lock(seen_mutex);
            seen.insert(std::this_thread::get_id());
        });
        bool once = true;
        for (const auto &v : visits)
            once &= v.load() == 1;
        expect(once, "every index visited exactly once", loop);
    }
    return seen;
}

/* for_each_index: an exception thrown by f on any thread comes out of the call, once (not
 * std::terminate, as from a plain thread), and stops the loop */
void test_for_each_index_rethrows() {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    std::atomic<size_t> calls{0};
    bool caught = false;
    try {
        vw::for_each_index(100000, [&](size_t i) {
            ++calls;
            if (i == 37) throw std::runtime_error("leaf 37");
        });
    } catch (const std::runtime_error &e) {
        caught = std::string(e.what()) == "leaf 37";
    }
    expect(caught, "the exception comes out of for_each_index", 0);
    expect(calls.load() < 100000, "no index handed out after it", 0);
}

} // namespace

int main() {
    test_for_each_index_rethrows();
    {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
        vw::PlainTeam team;
        const auto seen = run_loops(team);
        expect(seen.size() == 1 && *seen.begin() == std::this_thread::get_id(),
               "one thread: only the caller works", 0);
    }
    if (std::thread::hardware_concurrency() >= 2) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
        vw::PlainTeam team;
        const auto seen = run_loops(team);
        expect(seen.size() == 2, "two threads: both work", 0);
    }
    if (failures)
        std::fprintf(stderr, "%d failure(s)\n", failures);
    else
        std::printf("test_plain_team: every loop's indices visited once\n");
    return failures ? 1 : 0;
}
