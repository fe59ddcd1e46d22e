// Vertex program interpreter throughput: vertices/s for a 40-instruction
// NV_vertex_program 1.1 program (every instruction kind) on 1 and 2 threads, in each ALU
// (binary32 round-toward-zero = gf3, binary32 nearest, binary64 = exact).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench_main.h"
#include "core/parallel.h"
#include "pipeline/vertex_program.h"
#include "tests/pipeline/vp_mixed_program.h"

namespace {

using namespace tetrast::pipeline;

const char* const kProgram40 = tetrast::test::kMixedVp40;

struct Fixture {
    static constexpr size_t kN = 1 << 16;
    std::vector<double> in[kVpAttribs][4];
    std::vector<double> out[kVpOutputs][4];
    VpRoutine::Input vin;
    VpRoutine::Output vout;
    Fixture() {
        std::mt19937 rng(5);
        std::uniform_real_distribution<float> u(-4.f, 4.f);
        vin.count = kN;
        for (size_t a = 0; a < size_t(kVpAttribs); ++a)
            for (size_t c = 0; c < 4; ++c) {
                in[a][c].resize(kN);
                for (auto& x : in[a][c]) x = u(rng);
                vin.attrib[a][c] = in[a][c].data();
            }
        for (size_t o = 0; o < size_t(kVpOutputs); ++o)
            for (size_t c = 0; c < 4; ++c) {
                out[o][c].resize(kN);
                vout.out[o][c] = out[o][c].data();
            }
    }
};

void BM_VertexProgram40(benchmark::State& state) {
    static Fixture f;
    const auto arith = static_cast<VpArith>(state.range(0));
    const int threads = static_cast<int>(state.range(1));
    tetrast::setThreadCount(threads);
    VertexProgram prog = VertexProgram::assemble(kProgram40);
    VpParameterState params;
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(-2.f, 2.f);
    for (int i = 0; i < kVpParams; ++i) params.set(i, {u(rng), u(rng), u(rng), u(rng)});
    VertexKnobs k;
    k.nvArith = arith;
    VpRoutine r(prog, params, VpMatrixState{}, k);
    for (auto _ : state) {
        r.runBatch(f.vin, f.vout, threads > 1);
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) *
                            static_cast<int64_t>(Fixture::kN));
    state.SetLabel(arith == VpArith::Binary32Rtz   ? "gf3 rtz"
                   : arith == VpArith::Binary32Rne ? "binary32 rne"
                                                   : "binary64");
    tetrast::setThreadCount(0);
}

BENCHMARK(BM_VertexProgram40)
    ->ArgsProduct({{static_cast<int64_t>(VpArith::Binary32Rtz),
                    static_cast<int64_t>(VpArith::Binary32Rne),
                    static_cast<int64_t>(VpArith::Binary64)},
                   {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

TETRAST_BENCHMARK_MAIN();
