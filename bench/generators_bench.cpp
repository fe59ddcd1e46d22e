// Generators and the scene loader: grid generation with an analytic field (+ validation),
// TetGen tetrahedralization of the built-in gear shapes (forked child included), and
// scene-file parsing/validation.
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <string>

#include "apps/scene/scene.h"
#include "bench_main.h"
#include "tetra/mesh/generators.h"

namespace {

using namespace tetrast;

void BM_GridOrbital(benchmark::State& st) {
    const auto n = static_cast<uint32_t>(st.range(0));
    tetra::AnalyticField f;
    f.kind = tetra::AnalyticField::Kind::Orbital;
    size_t tets = 0;
    for (auto _ : st) {
        const TetMesh m = tetra::generateGrid({n, n, n}, glm::dvec3(-1.0), glm::dvec3(1.0), 5, f);
        tets = m.tetCount();
        benchmark::DoNotOptimize(m.tets.data());
    }
    st.counters["tets/s"] =
        benchmark::Counter(static_cast<double>(tets) * static_cast<double>(st.iterations()),
                           benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GridOrbital)->Arg(32)->Arg(64)->Unit(benchmark::kMillisecond);

void BM_TetgenGear(benchmark::State& st) {
    const tetra::SurfaceMesh s =
        st.range(0) ? tetra::makeTwoGearsSurface({}) : tetra::makeGearSurface({});
    const std::string sw = st.range(1) ? "pq1.4a0.002" : "pq1.4";
    size_t tets = 0;
    for (auto _ : st) {
        const TetMesh m = tetra::tetrahedralize(s, sw, "bench");
        tets = m.tetCount();
    }
    st.counters["tets"] = static_cast<double>(tets);
    st.counters["tets/s"] =
        benchmark::Counter(static_cast<double>(tets) * static_cast<double>(st.iterations()),
                           benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TetgenGear)
    ->Args({0, 0})
    ->Args({1, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();  // TetGen runs in a forked child: its CPU time is not ours

void BM_ParseScene(benchmark::State& st) {
    std::string text = R"({"mesh": {"generate": "grid", "n": [32, 32, 32]},
      "transfer_function": {"points": [)";
    for (int i = 0; i < 256; ++i) {
        if (i) text += ',';
        text += fmt::format("[{}, 1, 0.5, 0.25, {}]", i / 255.0, i % 7);
    }
    text += R"(]}, "camera": {"fit": true}, "variant": {"algorithm": "pt"}})";
    for (auto _ : st) {
        const scene::Scene s = scene::parseScene(text, "bench.json");
        benchmark::DoNotOptimize(&s);
    }
    st.SetBytesProcessed(static_cast<int64_t>(text.size()) * st.iterations());
}
BENCHMARK(BM_ParseScene);

}  // namespace

TETRAST_BENCHMARK_MAIN();
