#include "core/parallel.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <vector>

namespace tetrast {
namespace {

// Every item exactly once, whatever the number of workers; with one worker the items are
// claimed in ascending order (the order the caller chose, e.g. heaviest first).
TEST(ParallelForDynamic, RunsEveryItemOnceInClaimOrder) {
    for (int threads : {1, 2, 4}) {
        tbb::task_arena arena(threads);
        arena.execute([&] {
            for (size_t n : {size_t(0), size_t(1), size_t(3), size_t(1000)}) {
                std::vector<std::atomic<int>> hits(n);
                std::vector<size_t> order;
                std::atomic<size_t> calls{0};
                parallelForDynamic(n, [&](size_t i) {
                    hits[i].fetch_add(1);
                    if (threads == 1) order.push_back(i);
                    calls.fetch_add(1);
                });
                EXPECT_EQ(calls.load(), n) << threads << " threads";
                for (size_t i = 0; i < n; ++i) EXPECT_EQ(hits[i].load(), 1) << i;
                if (threads == 1) {
                    ASSERT_EQ(order.size(), n);
                    for (size_t i = 0; i < n; ++i) EXPECT_EQ(order[i], i);
                }
            }
        });
    }
}

}  // namespace
}  // namespace tetrast
