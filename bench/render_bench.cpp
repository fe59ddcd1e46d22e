// Whole-scene PT renders (issue 9): Blunt Fin (187K tets), 800×600, each variant on 1 and 2
// threads, gf3 profile. Reports tets/s over sort + draw and the render statistics.
#include <benchmark/benchmark.h>

#include <memory>

#include "bench/bench_scene.h"
#include "core/parallel.h"
#include "tetra/render.h"

namespace {

using namespace tetrast;

using bench::LoadedScene;

const LoadedScene* bluntFin() {
    static std::unique_ptr<LoadedScene> l =
        bench::loadBenchScene("bluntfin.json", [](scene::Scene& sc) {
            sc.camera.camera.width = 800;
            sc.camera.camera.height = 600;
        });
    return l.get();
}

// Warms the table cache with one render (tables are reused across frames), then times whole
// frames: counters tets, fragments, mean sort_s and draw_s (and tets_per_s over both). Resets
// the thread count afterwards.
void timeFrames(benchmark::State& st, const tetra::RenderRequest& rq, bool tetsPerSecond) {
    tetra::RenderStats rs;
    tetra::render(rq, &rs);
    double sortSum = 0, drawSum = 0;
    for (auto _ : st) {
        Image img = tetra::render(rq, &rs);
        benchmark::DoNotOptimize(img.data().data());
        sortSum += rs.sortSeconds;
        drawSum += rs.drawSeconds;
    }
    const double n = static_cast<double>(st.iterations());
    st.counters["tets"] = static_cast<double>(rs.tetsDrawn);
    st.counters["fragments"] = static_cast<double>(rs.draw.fragments);
    st.counters["sort_s"] = sortSum / n;
    st.counters["draw_s"] = drawSum / n;
    if (tetsPerSecond)
        st.counters["tets_per_s"] = static_cast<double>(rs.tetsDrawn) * n / (sortSum + drawSum);
    setThreadCount(0);
}

void BM_BluntFin(benchmark::State& st, const char* method) {
    const LoadedScene* l = bluntFin();
    if (!l) {
        st.SkipWithError("Blunt Fin data not found (set TETRAST_DATA / ../shared/data)");
        return;
    }
    setThreadCount(static_cast<int>(st.range(0)));
    tetra::RenderRequest rq = bench::sceneRequest(*l, "pt", method);
    rq.profile = pipeline::Profile::gf3();
    timeFrames(st, rq, /*tetsPerSecond=*/true);
}
BENCHMARK_CAPTURE(BM_BluntFin, classic, "classic")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_BluntFin, stein, "stein")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_BluntFin, preint, "preint")
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Kraus, Qiao & Ebert 2004, Table 1 (Blunt Fin, 800×600, time per frame including sorting):
// the rows are cumulative, as in the paper; 8-bit rows on nv3x, the float-buffer row on nv40.
struct KrausRow {
    const char* profile;
    const char* knobs[8];
};
void BM_BluntFinKraus(benchmark::State& st, KrausRow row) {
    const LoadedScene* l = bluntFin();
    if (!l) {
        st.SkipWithError("Blunt Fin data not found (set TETRAST_DATA / ../shared/data)");
        return;
    }
    setThreadCount(static_cast<int>(st.range(0)));
    tetra::RenderRequest rq = bench::sceneRequest(*l, "pt", "kraus");
    rq.variant.set("sort", "mpvonc");
    for (const char* k : row.knobs)
        if (k) rq.variant.setAssignment(k);
    rq.profile = pipeline::Profile::preset(row.profile);
    timeFrames(st, rq, /*tetsPerSecond=*/false);
}
#define TETRAST_KRAUS_ROW(name, ...)                                 \
    BENCHMARK_CAPTURE(BM_BluntFinKraus, name, KrausRow{__VA_ARGS__}) \
        ->Arg(1)                                                     \
        ->Arg(2)                                                     \
        ->Unit(benchmark::kMillisecond)                              \
        ->UseRealTime()
TETRAST_KRAUS_ROW(t1_basic, "nv3x",
                  {"interp=screen", "thickness=approx", "lut=rgba8", "lut_scale=uniform"});
TETRAST_KRAUS_ROW(t1_perspective, "nv3x", {"lut=rgba8", "lut_scale=uniform"});
TETRAST_KRAUS_ROW(t1_hilo, "nv3x", {"lut=hilo16", "lut_scale=uniform"});
TETRAST_KRAUS_ROW(t1_log_total8, "nv3x", {"lut=hilo16", "lut_scale=log"});
TETRAST_KRAUS_ROW(t1_dither, "nv3x", {"lut=hilo16", "lut_scale=log", "dither=alpha"});
TETRAST_KRAUS_ROW(t1_fp16_nv40, "nv40", {"lut=hilo16", "lut_scale=log", "fb=rgba16f"});

}  // namespace

BENCHMARK_MAIN();
