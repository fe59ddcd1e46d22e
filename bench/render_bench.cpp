// Whole-scene PT renders: Blunt Fin (187K tets), 800×600, each variant on 1 and 2
// threads, gf3 profile. Reports tets/s over sort + draw and the render statistics.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <memory>

#include "bench/bench_scene.h"
#include "bench_main.h"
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

// Warms the caches with one render (tables, their textures and the sorter are reused across
// frames), then times whole frames: counters tets, fragments, the mean of each phase —
// prepare_s, sort_s, tables_s, draw_s (tetra::RenderStats) — and of draw's parts split_s (CPU
// classification / split and indices), setup_s (programs, device, state) and device_s
// (Device::draw + read-back), tets_per_s over sort + draw, and page_faults: the process's
// minor page faults per timed frame (getrusage), i.e. memory the frame takes from the kernel
// anew instead of reusing. Resets the thread count afterwards.
void timeFrames(benchmark::State& st, const tetra::RenderRequest& rq, bool tetsPerSecond) {
    tetra::RenderStats rs;
    tetra::render(rq, &rs);
    double prepare = 0, sort = 0, tables = 0, draw = 0, split = 0, setup = 0, device = 0;
    rusage before{}, after{};
    getrusage(RUSAGE_SELF, &before);
    for (auto _ : st) {
        Image img = tetra::render(rq, &rs);
        benchmark::DoNotOptimize(img.data().data());
        prepare += rs.prepareSeconds;
        sort += rs.sortSeconds;
        tables += rs.tablesSeconds;
        draw += rs.drawSeconds;
        split += rs.splitSeconds;
        setup += rs.setupSeconds;
        device += rs.deviceSeconds;
    }
    getrusage(RUSAGE_SELF, &after);
    const double n = static_cast<double>(st.iterations());
    st.counters["page_faults"] = static_cast<double>(after.ru_minflt - before.ru_minflt) / n;
    st.counters["tets"] = static_cast<double>(rs.tetsDrawn);
    st.counters["fragments"] = static_cast<double>(rs.draw.fragments);
    st.counters["prepare_s"] = prepare / n;
    st.counters["sort_s"] = sort / n;
    st.counters["tables_s"] = tables / n;
    st.counters["draw_s"] = draw / n;
    st.counters["split_s"] = split / n;
    st.counters["setup_s"] = setup / n;
    st.counters["device_s"] = device / n;
    if (tetsPerSecond)
        st.counters["tets_per_s"] = static_cast<double>(rs.tetsDrawn) * n / (sort + draw);
    setThreadCount(0);
}

void BM_BluntFin(benchmark::State& st, const char* method) {
    const LoadedScene* l = bluntFin();
    if (!l) {
        st.SkipWithError("Blunt Fin data not found (the data root: data/ or $TETRAST_DATA)");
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
        st.SkipWithError("Blunt Fin data not found (the data root: data/ or $TETRAST_DATA)");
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
// The paper drew all 187,318 cells; by default we skip the 86.5 K whose scalar range the TF
// maps to nothing (same image). This row draws every cell, for the like-for-like time.
TETRAST_KRAUS_ROW(t1_log_total8_nocull, "nv3x", {"lut=hilo16", "lut_scale=log", "cull=off"});

}  // namespace

TETRAST_BENCHMARK_MAIN();
