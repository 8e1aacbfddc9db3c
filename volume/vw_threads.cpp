// The TBB limit behind vw_volume_limit_threads (vw_threads.h).
#include "vw_threads.h"

#include <tbb/global_control.h>

#include <memory>

extern "C" void vw_volume_limit_threads(int n) {
    // one global_control alive until exit: TBB applies the smallest live limit, so the old
    // one goes before the new one is made
    static std::unique_ptr<tbb::global_control> limit;
    limit.reset();
    if (n >= 1)
        limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      static_cast<size_t>(n));
}
