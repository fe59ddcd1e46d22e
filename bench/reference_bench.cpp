// Reference renderer speed: Blunt Fin (187K tets, PLOT3D density, split 5),
// 800×600, emission_absorption, exact mode, on 1 and 2 threads. The scene is
// scenes/bluntfin.json with the image size overridden. Also checks that the images of the
// thread counts are bit-identical (aborts otherwise). Results: bench/RESULTS.md.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

#include "apps/scene/scene.h"
#include "bench_main.h"
#include "core/parallel.h"
#include "reference/renderer.h"

namespace {

using namespace tetrast;

struct BluntFin {
    scene::Scene sc;
    TetMesh mesh;
    Camera cam;
    std::unique_ptr<reference::Renderer> renderer;
    Image firstImage;
};

BluntFin& bluntFin() {
    static BluntFin* bf = [] {
        auto* b = new BluntFin;
        b->sc = scene::loadScene(std::string(TETRAST_SOURCE_DIR) + "/scenes/bluntfin.json");
        b->sc.camera.camera.width = 800;
        b->sc.camera.camera.height = 600;
        b->mesh = scene::loadSceneMesh(b->sc);
        b->cam = scene::sceneCamera(b->sc, b->mesh);
        reference::RenderOptions ro;
        b->renderer = std::make_unique<reference::Renderer>(b->mesh, b->sc.tf, b->sc.optics, ro);
        return b;
    }();
    return *bf;
}

void BM_ReferenceBluntFin(benchmark::State& state) {
    BluntFin& bf = bluntFin();
    setThreadCount(static_cast<int>(state.range(0)));
    reference::RenderOutput out;
    for (auto _ : state) {
        out = bf.renderer->render(bf.cam, bf.sc.background);
        benchmark::DoNotOptimize(out.image.data().data());
    }
    if (bf.firstImage.empty()) {
        bf.firstImage = out.image;
    } else if (!(bf.firstImage == out.image)) {
        std::fprintf(stderr, "reference_bench: images differ between thread counts\n");
        std::abort();
    }
    state.counters["rays/s"] = benchmark::Counter(
        static_cast<double>(out.stats.rays) * static_cast<double>(state.iterations()),
        benchmark::Counter::kIsRate);
    state.counters["segments/ray"] = out.stats.segmentsPerRay();
    state.counters["tets"] = static_cast<double>(bf.mesh.tetCount());
    state.counters["walk_failures"] = static_cast<double>(out.stats.walkFailures);
    setThreadCount(0);
}
BENCHMARK(BM_ReferenceBluntFin)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(3.0);

void BM_ReferenceSetupBluntFin(benchmark::State& state) {
    BluntFin& bf = bluntFin();
    for (auto _ : state) {
        reference::RenderOptions ro;
        reference::Renderer r(bf.mesh, bf.sc.tf, bf.sc.optics, ro);
        benchmark::DoNotOptimize(&r);
    }
}
BENCHMARK(BM_ReferenceSetupBluntFin)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

TETRAST_BENCHMARK_MAIN();
