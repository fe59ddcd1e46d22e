// Thread control and parallel helpers (TBB). Results must never depend on the thread
// count: work is split into fixed, index-ordered chunks whose outputs are disjoint.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>

#include "core/progress.h"  // Progress (was declared here)

namespace tetrast {

// Sets the number of worker threads for the whole process (0 = all cores). Keeps a
// tbb::global_control alive until the next call.
// Allocator tuning for frame-sized buffers (glibc: a fixed mmap threshold, no heap trimming),
// so a render loop reuses memory instead of faulting it in every frame. Called once at the
// start of main() by the CLI, the test and the benchmark mains; changes no result.
void tuneAllocator();

void setThreadCount(int n);
int threadCount();

// Calls fn(begin, end) on disjoint chunks of [0, n) of at most `grain` items.
void parallelFor(size_t n, size_t grain, const std::function<void(size_t, size_t)>& fn);

// Calls fn(i) for every i in [0, n): the workers claim items one at a time in ascending
// order as they become free (list scheduling). Given heaviest first, the longest item is
// started first instead of perhaps last. fn's outputs must be disjoint per item.
void parallelForDynamic(size_t n, const std::function<void(size_t)>& fn);

}  // namespace tetrast
