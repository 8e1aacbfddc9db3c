/* vw_plain_threads.h - parallel loops on plain threads for the steps written here (the
 * band sweep, the band's dilation, reading leaf buffers). */
#ifndef VW_PLAIN_THREADS_H
#define VW_PLAIN_THREADS_H

#include <tbb/global_control.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace vw {

/* A team of plain threads (as many as TBB may use: --threads, the caller among them) that
 * runs loop after loop, started once: for a step that runs hundreds of short loops in turn
 * (the band sweep: 64 a round, most over leaves that have settled, where starting threads
 * for each loop cost more than the loop and the other threads rarely got an index before
 * the caller had taken them all). Not TBB tasks: ThreadSanitizer sees these threads start
 * and join and the hand-offs (a mutex and condition variables), so it checks the loops
 * themselves (it cannot see TBB's, tests/fuzz/tsan.supp). One caller at a time. */
class PlainTeam {
  public:
    /* at most `most` threads, the caller included */
    explicit PlainTeam(size_t most = SIZE_MAX) {
        const size_t allowed =
            tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
        for (size_t t = 1; t < std::min(std::max<size_t>(1, allowed), most); ++t)
            workers_.emplace_back([this] { serve(); });
    }
    ~PlainTeam() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        start_.notify_all();
        for (std::thread &t : workers_)
            t.join();
    }
    PlainTeam(const PlainTeam &) = delete;
    PlainTeam &operator=(const PlainTeam &) = delete;

    /* f(i) for i = 0 .. count - 1 on the caller and the team, each taking the next index;
     * returns when all are done. If f throws, no index is handed out after it and the first
     * exception is rethrown here once every thread has stopped (thrown on a plain thread, it
     * would end the process). */
    template <typename F> void for_each_index(size_t count, const F &f) {
        if (workers_.empty() || count < 2) {
            for (size_t i = 0; i < count; ++i)
                f(i);
            return;
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            job_ = &f;
            call_ = [](const void *job, size_t i) { (*static_cast<const F *>(job))(i); };
            count_ = count;
            next_ = 0;
            busy_ = workers_.size();
            ++loop_;
        }
        start_.notify_all();
        work();
        std::exception_ptr failure;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            done_.wait(lock, [this] { return busy_ == 0; });
            std::swap(failure, failure_);
        }
        if (failure) std::rethrow_exception(failure);
    }

  private:
    void work() {
        for (size_t i; (i = next_.fetch_add(1)) < count_;) {
            try {
                call_(job_, i);
            } catch (...) {
                std::lock_guard<std::mutex> lock(mutex_);
                if (!failure_) failure_ = std::current_exception();
                next_ = count_; /* (the others stop at their next index) */
            }
        }
    }
    void serve() {
        size_t seen = 0;
        for (;;) {
            {
                std::unique_lock<std::mutex> lock(mutex_);
                start_.wait(lock, [&] { return stop_ || loop_ != seen; });
                if (stop_) return;
                seen = loop_;
            }
            work();
            std::lock_guard<std::mutex> lock(mutex_);
            if (--busy_ == 0) done_.notify_one();
        }
    }

    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable start_, done_;
    bool stop_ = false;
    size_t loop_ = 0, busy_ = 0, count_ = 0; /* the loop's number, workers still in it */
    std::atomic<size_t> next_{0};
    const void *job_ = nullptr;
    void (*call_)(const void *, size_t) = nullptr;
    std::exception_ptr failure_; /* the loop's first exception */
};

/* One loop on a team of its own: f(i) for i = 0 .. count - 1, as PlainTeam::for_each_index
 * (no more threads than indices). */
template <typename F> void for_each_index(size_t count, const F &f) {
    PlainTeam(count).for_each_index(count, f);
}

} // namespace vw

#endif
