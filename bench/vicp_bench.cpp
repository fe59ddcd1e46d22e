// Their Table 1 / Table 2 analogue (Weiler, Kraus & Ertl 2002 §7): tets/s of
// vicp/gf3 (profile gf3) and of the per-fragment form vicp/fragment (their §8, profile nv3x),
// unsorted emission, orthographic, on Blunt Fin (scenes/bluntfin.json, 187,395 tets)
// and a generated orbital field of 148,955 tets (32³ grid split 5, as theirs), 1 and 2 threads,
// float vs short vertex layouts. The vertex arrays are built once per mesh and cached (their
// point): the first render warms that cache and the tables, the loop times whole frames.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string_view>
#include <vector>

#include "bench/bench_scene.h"
#include "bench_main.h"
#include "core/parallel.h"
#include "pipeline/vertex_program.h"
#include "tetra/render.h"
#include "tetra/vicp/vicp_data.h"
#include "tetra/vicp/vicp_program.h"

namespace {

using namespace tetrast;

using bench::LoadedScene;

std::unique_ptr<LoadedScene> load(const char* file) {
    return bench::loadBenchScene(file, [](scene::Scene& sc) {
        sc.camera.camera.projection = Projection::Orthographic;
        sc.camera.camera.width = 512;
        sc.camera.camera.height = 512;
        sc.optics.model = OpticalModel::Emission;
    });
}

const LoadedScene* dataset(int which) {
    static std::unique_ptr<LoadedScene> bf = load("bluntfin.json");
    static std::unique_ptr<LoadedScene> orb = load("demo.json");  // 32³ split 5 = 148,955 tets
    return which == 0 ? bf.get() : orb.get();
}

void BM_Vicp(benchmark::State& st, int which, const char* layout, const char* method) {
    const LoadedScene* l = dataset(which);
    if (!l) {
        st.SkipWithError("data set not found (the data root: data/ or $TETRAST_DATA)");
        return;
    }
    setThreadCount(static_cast<int>(st.range(0)));
    tetra::RenderRequest rq = bench::sceneRequest(*l, "vicp", method);
    rq.variant.set("layout", layout);
    rq.variant.set("cull", "off");  // every cell drawn, as their unsorted Table 1 runs
    rq.profile =
        std::string_view(method) == "gf3" ? pipeline::Profile::gf3() : pipeline::Profile::nv3x();
    tetra::RenderStats rs;
    tetra::render(rq, &rs);  // builds and caches the vertex arrays and tables
    double drawSum = 0;
    for (auto _ : st) {
        Image img = tetra::render(rq, &rs);
        benchmark::DoNotOptimize(img.data().data());
        drawSum += rs.sortSeconds + rs.drawSeconds;
    }
    const double n = static_cast<double>(st.iterations());
    st.counters["tets"] = static_cast<double>(rs.tetsDrawn);
    st.counters["fragments"] = static_cast<double>(rs.draw.fragments);
    st.counters["frame_s"] = drawSum / n;
    st.counters["tets_per_s"] = static_cast<double>(rs.tetsDrawn) * n / drawSum;
    setThreadCount(0);
}
// Each row on 1 and 2 threads, wall-clock milliseconds.
#define VICP_ROW(name, scene, layout, method)               \
    BENCHMARK_CAPTURE(BM_Vicp, name, scene, layout, method) \
        ->Arg(1)                                            \
        ->Arg(2)                                            \
        ->Unit(benchmark::kMillisecond)                     \
        ->UseRealTime()
VICP_ROW(bluntfin_float, 0, "float", "gf3");
VICP_ROW(bluntfin_short, 0, "short", "gf3");
VICP_ROW(orbital_float, 1, "float", "gf3");
VICP_ROW(orbital_short, 1, "short", "gf3");
VICP_ROW(bluntfin_fragment_float, 0, "float", "fragment");
VICP_ROW(bluntfin_fragment_short, 0, "short", "fragment");
VICP_ROW(orbital_fragment_float, 1, "float", "fragment");
VICP_ROW(orbital_fragment_short, 1, "short", "fragment");

// The vertex programs alone (their "6.4 M vertices/s through our vertex programs"): vicp_gf3.vp
// and vicp_fragment.vp on the float arrays of the first 20,000 Blunt Fin tets (240,000
// vertices), one thread, the gf3 profile's NV arithmetic (binary32 RTZ); vertices/s per
// CPU second.
void BM_VicpVertexProgram(benchmark::State& st, tetra::VicpForm form) {
    const LoadedScene* l = dataset(0);
    if (!l) {
        st.SkipWithError("data set not found (the data root: data/ or $TETRAST_DATA)");
        return;
    }
    const auto data = std::make_shared<const tetra::VicpVertexData>(
        tetra::buildVicpVertexData(l->mesh, tetra::VicpLayout::Float));
    const size_t n = std::min<size_t>(data->tetCount, 20000) * tetra::kVicpVerticesPerTet;
    std::vector<double> soa(size_t(4) * 4 * n);
    pipeline::VpRoutine::Input in;
    in.count = n;
    const std::vector<float>* arrays[4] = {&data->pos, &data->tex, &data->col, &data->nrm};
    const int attribs[4] = {pipeline::kAttribPosition, pipeline::kAttribTex0,
                            pipeline::kAttribColor0, pipeline::kAttribNormal};
    for (size_t a = 0; a < 4; ++a) {
        const size_t size = a == 3 ? 3 : 4;
        for (size_t c = 0; c < size; ++c) {
            double* d = &soa[(a * 4 + c) * n];
            for (size_t i = 0; i < n; ++i) d[i] = (*arrays[a])[i * size + c];
            in.attrib[size_t(attribs[a])][c] = d;
        }
    }
    tetra::VicpProgramParams pp;
    pp.mvp = l->camera.viewProjection();
    pp.viewDir = l->camera.viewDir();
    pp.eye = l->camera.eye;
    pipeline::VpParameterState params;
    pipeline::VpMatrixState matrices;
    tetra::vicpProgramState(*data, pp, params, matrices);
    const pipeline::VpRoutine r(tetra::assembleVicpVertexProgram(0, form), params, matrices,
                                pipeline::Profile::gf3().vp);
    std::vector<double> out(size_t(pipeline::kVpOutputs) * 4 * n);
    pipeline::VpRoutine::Output o;
    for (size_t k = 0; k < size_t(pipeline::kVpOutputs); ++k)
        for (size_t c = 0; c < 4; ++c) o.out[k][c] = &out[(k * 4 + c) * n];
    for (auto _ : st) {
        r.runBatch(in, o, false);
        benchmark::DoNotOptimize(out.data());
    }
    st.counters["vertices_per_s"] =
        benchmark::Counter(double(n), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK_CAPTURE(BM_VicpVertexProgram, gf3, tetra::VicpForm::Gf3)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_VicpVertexProgram, fragment, tetra::VicpForm::Fragment)
    ->Unit(benchmark::kMillisecond);

}  // namespace

TETRAST_BENCHMARK_MAIN();
