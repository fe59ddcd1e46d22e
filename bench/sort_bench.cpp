// Per-frame cost of the visibility sorts: centroid, mpvo, mpvonc, convexify on a
// 32³ grid split 5 (148,955 tets), a 60³ grid split 5 (1,026,895 tets), Blunt Fin (PLOT3D,
// split 5) and SPX. One thread (the seed's 2.1 M tets/s MPVO was single-threaded); the
// view-independent preprocessing is reported as a counter, not timed per frame.
// Run: build/<dir>/bench/sort_bench [--benchmark_filter=...]; the data root (data/ or
// $TETRAST_DATA) holds the data.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <glm/geometric.hpp>
#include <map>
#include <memory>
#include <string>

#include "apps/scene/data_root.h"
#include "bench_main.h"
#include "core/camera.h"
#include "core/parallel.h"
#include "sort/sorter.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/mesh/structured.h"

namespace {

using namespace tetrast;

std::filesystem::path dataDir() { return scene::dataRoot().dir; }

struct Case {
    TetMesh mesh;
    MeshTopology topo;
    Camera camera;
};

Camera frame(const TetMesh& m) {
    const Bounds3 b = m.bounds();
    Camera c;
    c.projection = Projection::Perspective;
    const double r = 0.5 * glm::length(b.extent());
    c.target = b.center();
    c.eye = b.center() + glm::normalize(glm::dvec3(0.6, 0.45, 0.8)) * (3.0 * r);
    c.up = {0, 1, 0};
    c.fovYDeg = 30;
    c.zNear = 0.01 * r;
    c.zFar = 10 * r;
    c.width = c.height = 512;
    return c;
}

const Case* getCase(const std::string& name) {
    static std::map<std::string, std::unique_ptr<Case>> cache;
    auto it = cache.find(name);
    if (it != cache.end()) return it->second.get();
    auto c = std::make_unique<Case>();
    try {
        if (name == "grid32") {
            c->mesh = tetra::makeGrid({32, 32, 32}, {-1, -1, -1}, {1, 1, 1}, 5);
        } else if (name == "grid60") {
            c->mesh = tetra::makeGrid({60, 60, 60}, {-1, -1, -1}, {1, 1, 1}, 5);
        } else if (name == "spx") {
            c->mesh = tetra::readMesh(dataDir() / "spx/spx.vtk");
        } else if (name == "bluntfin") {
            c->mesh = tetra::readPlot3d(dataDir() / "bluntfin/bluntfinxyz.bin",
                                        dataDir() / "bluntfin/bluntfinq.bin", "density");
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "sort_bench: %s skipped: %s\n", name.c_str(), e.what());
        cache[name] = nullptr;
        return nullptr;
    }
    c->topo = buildTopology(c->mesh);
    c->camera = frame(c->mesh);
    return (cache[name] = std::move(c)).get();
}

void sortFrame(benchmark::State& state, const std::string& meshName, sort::Method method,
               const sort::SortOptions& options = {}) {
    setThreadCount(1);
    const Case* c = getCase(meshName);
    if (!c) {
        state.SkipWithError("data set not available");
        return;
    }
    auto sorter = sort::makeSorter(method, c->mesh, c->topo, options);
    std::vector<uint32_t> order;
    sorter->sort(c->camera, order);  // warm the buffers
    for (auto _ : state) {
        sorter->sort(c->camera, order);
        benchmark::DoNotOptimize(order.data());
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) *
                            static_cast<int64_t>(c->mesh.tetCount()));
    state.counters["tets"] = static_cast<double>(c->mesh.tetCount());
    state.counters["aux_cells"] = static_cast<double>(sorter->stats().auxCells);
    state.counters["cycles"] = static_cast<double>(sorter->stats().cycles);
    state.counters["preprocess_ms"] = sorter->stats().preprocessSeconds * 1e3;
}

const bool registered = [] {
    for (const char* mesh : {"grid32", "grid60", "bluntfin", "spx"})
        for (sort::Method m : {sort::Method::Centroid, sort::Method::Mpvo, sort::Method::Mpvonc,
                               sort::Method::Convexify}) {
            const std::string name =
                std::string("sort/") + mesh + "/" + std::string(sort::methodName(m));
            benchmark::RegisterBenchmark(name.c_str(), [mesh, m](benchmark::State& s) {
                sortFrame(s, mesh, m);
            })->Unit(benchmark::kMillisecond);
        }
    // The seed's exterior-only cutting (SortOptions::exteriorCuts) on the non-convex mesh.
    benchmark::RegisterBenchmark("sort/spx/convexify_exterior", [](benchmark::State& s) {
        sort::SortOptions o;
        o.exteriorCuts = true;
        sortFrame(s, "spx", sort::Method::Convexify, o);
    })->Unit(benchmark::kMillisecond);
    return true;
}();

}  // namespace

TETRAST_BENCHMARK_MAIN();
