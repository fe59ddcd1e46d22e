// Register combiner throughput (pipeline/combiners.h): fragments/s of the compiled routine
// (run) and of the generic specification routine (runGeneric), for a 2-stage diffuse-lighting
// setup (N·L of expanded normals, times the colour, plus the secondary colour in the final
// combiner) and for all 8 stages, in the 9-bit fixed-point (gf3) and binary64 (exact)
// arithmetic. One thread; a quad is 4 fragments.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench_main.h"
#include "pipeline/combiners.h"

namespace {

using namespace tetrast;
using namespace tetrast::pipeline;

CombinerSetup lightingSetup(int stages) {
    CombinerSetup s = parseRegisterCombiners(R"(!!RC1.0
const0 = (0.9, 0.8, 0.7, 1);
{ rgb { spare0 = expand(tex0) . expand(tex1); spare1 = col0 * const0; } }
{ rgb { spare0 = unsigned(spare0) * spare1; } alpha { spare0 = tex2 * col0; } }
out.rgb = spare0 + col1;
out.a = spare0;
)",
                                             "bench.rc");
    for (int k = 2; k < stages; ++k) s.general[size_t(k)] = s.general[1];
    s.numGeneral = stages;
    return s;
}

template <class Real>
void benchCombiners(benchmark::State& state) {
    const int stages = static_cast<int>(state.range(0));
    CombinerKnobs k;
    k.arith = state.range(1) ? CombArith::Float : CombArith::Fixed;
    const bool generic = state.range(2) != 0;
    const CombinerProgram p = CombinerProgram::compile(lightingSetup(stages), k);
    constexpr int kQuads = 256;
    std::vector<CombinerQuadRegs<Real>> regs(kQuads);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (auto& q : regs) {
        q = {};
        for (CombReg r : {CombReg::Primary, CombReg::Secondary, CombReg::Texture0,
                          CombReg::Texture1, CombReg::Texture2}) {
            raster::QuadColor<Real> c;
            for (int l = 0; l < 4; ++l) {
                c.r[l] = Real(u(rng));
                c.g[l] = Real(u(rng));
                c.b[l] = Real(u(rng));
                c.a[l] = Real(u(rng));
            }
            p.load(q, r, c);
        }
    }
    raster::QuadColor<Real> out;
    for (auto _ : state) {
        for (auto& q : regs) {
            CombinerQuadRegs<Real> work = q;
            if (generic) {
                p.runGeneric(work, out);
            } else {
                p.run(work, out);
            }
            benchmark::DoNotOptimize(out);
        }
    }
    state.SetItemsProcessed(state.iterations() * kQuads * 4);
    state.SetLabel(std::string(k.arith == CombArith::Fixed ? "fixed9" : "binary64") +
                   (generic ? " generic" : " compiled"));
}

BENCHMARK(benchCombiners<float>)
    ->ArgsProduct({{2, 8}, {0, 1}, {0, 1}})
    ->ArgNames({"stages", "float", "generic"});

}  // namespace

TETRAST_BENCHMARK_MAIN();
