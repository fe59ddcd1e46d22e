// Pre-integration table builds (tetra/tables/preint.h): the default 256×256×16 layout, full and
// incremental, and the 2D emission table. Reported as texels/s.
#include <benchmark/benchmark.h>

#include "bench_main.h"
#include "core/parallel.h"
#include "tetra/tables/preint.h"

namespace {

using namespace tetrast;

TransferFunction peaks() {
    return TransferFunction({{0.0, 0, 0, 0, 0.0},
                             {0.2, 1.0, 0.3, 0.1, 8.0},
                             {0.35, 0, 0, 0, 0.0},
                             {0.6, 0.2, 0.9, 0.3, 2.0},
                             {0.8, 0.1, 0.2, 1.0, 20.0},
                             {1.0, 0, 0, 0, 0.0}});
}

tetra::TableLayout layout(int n, int nl) {
    tetra::TableLayout L;
    L.nFront = L.nBack = n;
    L.nLength = nl;
    L.lMax = 0.5;
    return L;
}

void BM_Table3D(benchmark::State& st) {
    setThreadCount(static_cast<int>(st.range(1)));
    const auto tf = peaks();
    const auto L = layout(256, 16);
    const tetra::TableOptions opt{
        st.range(0) == 0 ? tetra::TableBuild::Full : tetra::TableBuild::Incremental, 1e-7};
    for (auto _ : st) {
        auto t = tetra::buildTable3D(tf, OpticalModel::EmissionAbsorption, L, opt);
        benchmark::DoNotOptimize(t.rgba.data());
    }
    st.SetItemsProcessed(st.iterations() * 256 * 256 * 16);
    st.SetLabel(st.range(0) == 0 ? "full" : "incremental");
    setThreadCount(0);
}
BENCHMARK(BM_Table3D)
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 1})
    ->Args({1, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Table2DEmission(benchmark::State& st) {
    const auto tf = peaks();
    const auto L = layout(256, 1);
    for (auto _ : st) {
        auto t = tetra::buildTable2D(tf, OpticalModel::Emission, L);
        benchmark::DoNotOptimize(t.rgba.data());
    }
    st.SetItemsProcessed(st.iterations() * 256 * 256);
}
BENCHMARK(BM_Table2DEmission)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

TETRAST_BENCHMARK_MAIN();
