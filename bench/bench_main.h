// The benchmarks' main(): the process set-up of the CLI (allocator tuning), then Google
// Benchmark's own main. Every bench/*_bench.cpp ends with TETRAST_BENCHMARK_MAIN().
#pragma once

#include <benchmark/benchmark.h>

#include "core/parallel.h"

#define TETRAST_BENCHMARK_MAIN()                                            \
    int main(int argc, char** argv) {                                       \
        tetrast::tuneAllocator();                                           \
        ::benchmark::Initialize(&argc, argv);                               \
        if (::benchmark::ReportUnrecognizedArguments(argc, argv)) return 1; \
        ::benchmark::RunSpecifiedBenchmarks();                              \
        ::benchmark::Shutdown();                                            \
        return 0;                                                           \
    }                                                                       \
    static_assert(true, "")
