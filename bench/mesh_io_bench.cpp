// Mesh loading throughput (tetra/mesh/mesh_io.h) on the real data sets: read + split + validate,
// and the validation steps alone. Results in bench/RESULTS.md ("Mesh I/O").
#include <benchmark/benchmark.h>

#include <filesystem>

#include "apps/scene/data_root.h"
#include "bench_main.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/mesh/validate.h"

namespace {

using namespace tetrast;

std::filesystem::path data(const char* rel) {
    const std::filesystem::path p = scene::dataRoot().dir / rel;
    return std::filesystem::exists(p) ? p : std::filesystem::path{};
}

template <typename Load>
void run(benchmark::State& state, const std::filesystem::path& f, Load load) {
    if (f.empty()) {
        state.SkipWithError("data set not found (the data root: data/ or $TETRAST_DATA)");
        return;
    }
    size_t tets = 0;
    for (auto _ : state) {
        TetMesh m = load();
        tets = m.tetCount();
        benchmark::DoNotOptimize(m.tets.data());
    }
    state.counters["tets"] = static_cast<double>(tets);
    state.counters["tets/s"] =
        benchmark::Counter(static_cast<double>(tets) * static_cast<double>(state.iterations()),
                           benchmark::Counter::kIsRate);
}

void BM_BluntFinPlot3d(benchmark::State& state) {
    const auto xyz = data("bluntfin/bluntfinxyz.bin"), q = data("bluntfin/bluntfinq.bin");
    tetra::LoadOptions opt;
    opt.validate = state.range(0) != 0;
    run(state, q.empty() ? q : xyz, [&] { return tetra::readPlot3d(xyz, q, "density", opt); });
}
BENCHMARK(BM_BluntFinPlot3d)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_IronProtVtkBinary(benchmark::State& state) {
    const auto f = data("ironprot/ironProt.vtk");
    tetra::LoadOptions opt;
    opt.validate = state.range(0) != 0;
    run(state, f, [&] { return tetra::readMesh(f, opt); });
}
BENCHMARK(BM_IronProtVtkBinary)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_SpxVtkAscii(benchmark::State& state) {
    const auto f = data("spx/spx.vtk");
    tetra::LoadOptions opt;
    opt.validate = state.range(0) != 0;
    run(state, f, [&] { return tetra::readMesh(f, opt); });
}
BENCHMARK(BM_SpxVtkAscii)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The validation steps alone on ironProt's 1.5M tets.
void BM_ValidateIronProt(benchmark::State& state) {
    const auto f = data("ironprot/ironProt.vtk");
    if (f.empty()) {
        state.SkipWithError("data set not found (the data root: data/ or $TETRAST_DATA)");
        return;
    }
    tetra::LoadOptions raw;
    raw.validate = false;
    const TetMesh base = tetra::readMesh(f, raw);
    for (auto _ : state) {
        state.PauseTiming();
        TetMesh m = base;
        state.ResumeTiming();
        tetra::LoadReport rep;
        tetra::validateMesh(m, {}, rep, "ironProt");
        benchmark::DoNotOptimize(m.tets.data());
    }
    state.counters["tets"] = static_cast<double>(base.tetCount());
}
BENCHMARK(BM_ValidateIronProt)->Unit(benchmark::kMillisecond);

void BM_DuplicateMapIronProt(benchmark::State& state) {
    const auto f = data("ironprot/ironProt.vtk");
    if (f.empty()) {
        state.SkipWithError("data set not found (the data root: data/ or $TETRAST_DATA)");
        return;
    }
    tetra::LoadOptions raw;
    raw.validate = false;
    const TetMesh m = tetra::readMesh(f, raw);
    for (auto _ : state) benchmark::DoNotOptimize(tetra::duplicatePointMap(m, 1e-9 * 117.0));
    state.counters["points"] = static_cast<double>(m.vertexCount());
}
BENCHMARK(BM_DuplicateMapIronProt)->Unit(benchmark::kMillisecond);

}  // namespace

TETRAST_BENCHMARK_MAIN();
