#include "core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>

namespace tetrast {

namespace {
std::unique_ptr<tbb::global_control> gControl;
int gThreads = 0;

}  // namespace

void tuneAllocator() {
#ifdef __GLIBC__
    // Every frame allocates and frees buffers of 1–30 MB (framebuffers, the device's draw
    // scratch, per-chunk triangle arenas). glibc maps each request at or above its mmap
    // threshold with a fresh mmap — and its dynamic threshold only rises to the size of the last
    // freed block, so a request of the same size is mapped again — and trims freed heap tops
    // back to the system, so every frame page-faults its buffers in anew (about a quarter of a
    // Blunt Fin pt/kraus frame on 2 cores, kernel fault handling plus zeroing). A fixed 32 MB
    // threshold (the largest glibc accepts) and no trimming below 1 GB keep that memory in the
    // process. Results do not depend on it: only where memory comes from changes.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

void setThreadCount(int n) {
    gControl.reset();
    if (n > 0) {
        gControl = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, static_cast<size_t>(n));
    }
    gThreads = n;
}

int threadCount() {
    return gThreads > 0 ? gThreads
                        : static_cast<int>(tbb::global_control::active_value(
                              tbb::global_control::max_allowed_parallelism));
}

void parallelFor(size_t n, size_t grain, const std::function<void(size_t, size_t)>& fn) {
    if (n == 0) return;
    if (grain == 0) grain = 1;
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, n, grain),
        [&](const tbb::blocked_range<size_t>& r) { fn(r.begin(), r.end()); },
        tbb::simple_partitioner());
}

void parallelForDynamic(size_t n, const std::function<void(size_t)>& fn) {
    if (n == 0) return;
    std::atomic<size_t> next{0};
    const size_t workers =
        std::min(n, static_cast<size_t>(std::max(1, tbb::this_task_arena::max_concurrency())));
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, workers, 1),
        [&](const tbb::blocked_range<size_t>& r) {
            for (size_t w = r.begin(); w < r.end(); ++w)
                for (size_t i = next.fetch_add(1); i < n; i = next.fetch_add(1)) fn(i);
        },
        tbb::simple_partitioner());
}

}  // namespace tetrast
