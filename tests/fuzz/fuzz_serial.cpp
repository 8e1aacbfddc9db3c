// Linked into the fuzz targets: TBB (OpenVDB's and NanoVDB's loops while a volume is read
// and converted) runs every loop on the calling thread, as voxwarp_warp does with
// threads = 1. A fuzz input is small: handing its loops to other threads costs more than
// the loops, and one thread per fuzzer process leaves -jobs/-workers to use the cores.
#include <tbb/global_control.h>

namespace {
const tbb::global_control vw_fuzz_one_thread(tbb::global_control::max_allowed_parallelism, 1);
}
