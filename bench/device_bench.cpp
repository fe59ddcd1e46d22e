// Device throughput: fragments/s for the volume-rendering fragment workload (one trilinear
// 3D RGBA8 lookup, MODULATE with the interpolated colour, ONE/ONE_MINUS_SRC_ALPHA blending
// into RGBA8), for small (PT-like, ~30 px) and large triangles, on 1 and 2 threads, with the
// fast path and with the generic routine. Also the untextured PT workload.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <ctime>
#include <random>
#include <vector>

#include "bench_main.h"
#include "core/parallel.h"
#include "pipeline/device.h"

namespace {

using namespace tetrast;
using namespace tetrast::pipeline;

struct Workload {
    std::vector<float> pos, col, tex;
    std::vector<uint32_t> idx;
};

// `layers` screen-covering grids of n×n cells (2 triangles each), back to front, with
// per-vertex colours and 3D texcoords; every layer covers all W×H pixels once.
Workload makeWorkload(int n, int layers) {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    Workload w;
    for (int l = 0; l < layers; ++l) {
        const uint32_t base = uint32_t(w.pos.size() / 4);
        const float z = 0.9f - 1.8f * float(l) / float(layers);
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) {
                const float x = -1.f + 2.f * float(i) / float(n),
                            y = -1.f + 2.f * float(j) / float(n);
                w.pos.insert(w.pos.end(), {x, y, z, 1.f});
                w.col.insert(w.col.end(),
                             {u(rng) * 0.3f, u(rng) * 0.3f, u(rng) * 0.3f, u(rng) * 0.3f});
                w.tex.insert(w.tex.end(),
                             {0.5f * (x + 1), 0.5f * (y + 1), float(l) / float(layers), 1.f});
            }
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const uint32_t a = base + uint32_t(j * (n + 1) + i);
                w.idx.insert(w.idx.end(), {a, a + 1, a + uint32_t(n) + 2, a, a + uint32_t(n) + 2,
                                           a + uint32_t(n) + 1});
            }
    }
    return w;
}

void runDevice(benchmark::State& state, bool textured, bool fast) {
    const int threads = int(state.range(0));
    const int cells = int(state.range(1));  // grid cells per side (512/cells px per cell)
    const int W = 512, H = 512, layers = 8;
    setThreadCount(threads);
    tbb::task_arena arena(threads);
    const Workload w = makeWorkload(cells, layers);
    Device dev(Profile::gf3());
    dev.setFastPaths(fast);
    dev.resize(W, H);
    auto tex = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D, raster::TexFormat::RGBA8,
                                                 64, 64, 64);
    {
        std::mt19937 rng(7);
        std::vector<uint8_t> bytes(tex->raw().size());
        for (auto& b : bytes) b = uint8_t(rng());
        tex->uploadRaw(bytes);
    }
    raster::SamplerState ss;
    ss.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
               raster::WrapMode::ClampToEdge};
    if (textured) {
        dev.bindTexture(0, tex, ss);
        dev.enableTexture(0, true);
        dev.setTexEnv(0, TexEnvMode::Modulate);
    }
    raster::BlendState b;
    b.enabled = true;
    b.srcRgb = b.srcAlpha = raster::BlendFactor::One;
    b.dstRgb = b.dstAlpha = raster::BlendFactor::OneMinusSrcAlpha;
    dev.setBlend(b);
    VertexArrays va;
    va.count = w.pos.size() / 4;
    va.set(kAttribPosition, w.pos.data(), 4);
    va.set(kAttribColor0, w.col.data(), 4);
    if (textured) va.set(kAttribTex0, w.tex.data(), 4);
    arena.execute([&] { dev.draw(va, w.idx); });  // warm-up: buffers reach their size
    uint64_t frags = 0;
    auto processCpu = [] {
        timespec ts{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
    };
    const double cpu0 = processCpu();
    for (auto _ : state) {
        dev.clear({0, 0, 0, 0});
        arena.execute([&] { frags += dev.draw(va, w.idx).fragments; });
    }
    const double cpu = processCpu() - cpu0;
    setThreadCount(0);
    state.counters["frag/s"] = benchmark::Counter(double(frags), benchmark::Counter::kIsRate);
    // Fragments per CPU-second of all threads: the per-core rate, meaningful even when the
    // machine is shared (wall-clock rates then understate the device).
    state.counters["frag/cpu_s"] = double(frags) / cpu;
    state.counters["tris"] = double(w.idx.size() / 3);
    state.SetLabel(dev.lastRoutine());
}

void BM_Tex3dModulateBlend(benchmark::State& s) { runDevice(s, true, true); }
void BM_Tex3dModulateBlendGeneric(benchmark::State& s) { runDevice(s, true, false); }
void BM_ColorBlend(benchmark::State& s) { runDevice(s, false, true); }

// Args: threads, cells per side (128 → 4×4 px cells = 8 px triangles; 16 → 32×32 px cells).
BENCHMARK(BM_Tex3dModulateBlend)
    ->ArgsProduct({{1, 2}, {16, 64, 128}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Tex3dModulateBlendGeneric)
    ->ArgsProduct({{1, 2}, {64}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ColorBlend)->ArgsProduct({{1, 2}, {64}})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

TETRAST_BENCHMARK_MAIN();
