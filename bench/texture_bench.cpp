// Throughput of the texture units and the RGBA8 blender (raster/texture.h,
// raster/fragment_ops.h): trilinear 3D RGBA8 samples/s (fast path and generic routine) and
// RGBA8 and RGBA16F blends/s (ONE/ONE_MINUS_SRC_ALPHA fast path and the generic routine),
// single thread.
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "bench_main.h"
#include "raster/fragment_ops.h"
#include "raster/half_f16c.h"
#include "raster/texture.h"

namespace tr = tetrast::raster;

namespace {

tr::Texture makeVolume(int n) {
    tr::Texture tex(tr::TexTarget::Tex3D, tr::TexFormat::RGBA8, n, n, n);
    std::vector<uint8_t> raw(tex.texelCount() * 4);
    std::mt19937 rng(1);
    for (auto& b : raw) b = static_cast<uint8_t>(rng() & 0xFF);
    tex.uploadRaw(raw);
    return tex;
}

// Coordinates of a slice-like sweep: neighbouring quads are neighbours in the volume.
std::vector<tr::QuadCoords<float>> makeCoords(int count) {
    std::vector<tr::QuadCoords<float>> c(static_cast<size_t>(count));
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (auto& q : c) {
        const float s = u(rng), t = u(rng), r = u(rng);
        for (int l = 0; l < 4; ++l) {
            q.s[l] = s + 0.002f * static_cast<float>(l & 1);
            q.t[l] = t + 0.002f * static_cast<float>(l >> 1);
            q.r[l] = r;
        }
    }
    return c;
}

// Coordinates of a rasterised 64×64-pixel slice through the volume (quads in scan order),
// the access pattern of slicing and projected tetrahedra: coherent, neighbouring texels.
std::vector<tr::QuadCoords<float>> makeSliceCoords() {
    std::vector<tr::QuadCoords<float>> c;
    for (int y = 0; y < 64; y += 2)
        for (int x = 0; x < 64; x += 2) {
            tr::QuadCoords<float> q{};
            for (int l = 0; l < 4; ++l) {
                const float px = static_cast<float>(x + (l & 1)) + 0.5f;
                const float py = static_cast<float>(y + (l >> 1)) + 0.5f;
                q.s[l] = px / 64.f;
                q.t[l] = 0.3f + 0.5f * py / 64.f;
                q.r[l] = 0.2f + 0.6f * (px + py) / 128.f;
            }
            c.push_back(q);
        }
    return c;  // 1024 quads
}

tr::SamplerParams trilinearParams(const tr::Texture& tex, int weightBits) {
    tr::SamplerState st;
    st.minFilter = st.magFilter = tr::TexFilter::Linear;
    st.wrap = {tr::WrapMode::ClampToEdge, tr::WrapMode::ClampToEdge, tr::WrapMode::ClampToEdge};
    tr::TextureKnobs k;
    k.weightBits = weightBits;
    return tr::deriveSampler(tex, st, k);
}

// sampleQuad over `coords` in turn (a power-of-two count), on a volume of range(0)³ texels.
void sampleQuadLoop(benchmark::State& state, const std::vector<tr::QuadCoords<float>>& coords) {
    const tr::Texture tex = makeVolume(static_cast<int>(state.range(0)));
    const auto p = trilinearParams(tex, 8);
    const size_t mask = coords.size() - 1;
    tr::QuadColor<float> out{};
    size_t i = 0;
    for (auto _ : state) {
        tr::sampleQuad(p, tex, coords[i], out);
        benchmark::DoNotOptimize(out);
        i = (i + 1) & mask;
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 4);
}

void BM_Trilinear3DRgba8_FastPath(benchmark::State& state) {
    sampleQuadLoop(state, makeCoords(4096));
}
BENCHMARK(BM_Trilinear3DRgba8_FastPath)->Arg(32)->Arg(128);

void BM_Trilinear3DRgba8_FastPath_Slice(benchmark::State& state) {
    sampleQuadLoop(state, makeSliceCoords());
}
BENCHMARK(BM_Trilinear3DRgba8_FastPath_Slice)->Arg(32)->Arg(128);

void BM_Trilinear3DRgba8_Generic(benchmark::State& state) {
    const tr::Texture tex = makeVolume(static_cast<int>(state.range(0)));
    const auto p = trilinearParams(tex, 8);
    const auto coords = makeCoords(4096);
    size_t i = 0;
    for (auto _ : state) {
        const auto& q = coords[i];
        for (int l = 0; l < 4; ++l)
            benchmark::DoNotOptimize(
                tr::sampleGeneric<float>(p, tex, q.s[l], q.t[l], q.r[l], true));
        i = (i + 1) & 4095;
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 4);
}
BENCHMARK(BM_Trilinear3DRgba8_Generic)->Arg(32);

void BM_Trilinear3DRgba8_ExactWeights(benchmark::State& state) {
    const tr::Texture tex = makeVolume(32);
    const auto p = trilinearParams(tex, 0);
    const auto coords = makeCoords(4096);
    tr::QuadColor<float> out{};
    size_t i = 0;
    for (auto _ : state) {
        tr::sampleQuad(p, tex, coords[i], out);
        benchmark::DoNotOptimize(out);
        i = (i + 1) & 4095;
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 4);
}
BENCHMARK(BM_Trilinear3DRgba8_ExactWeights);

// A HILO16 2D table lookup (the Kraus et al. 16-bit pre-integration tables), bilinear with
// 8-bit weights and 16-bit results, through sampleQuad.
void BM_Bilinear2DHilo16(benchmark::State& state) {
    tr::Texture tex(tr::TexTarget::Tex2D, tr::TexFormat::HILO16, 256, 256);
    std::vector<uint8_t> raw(tex.texelCount() * 4);
    std::mt19937 rng(4);
    for (auto& b : raw) b = static_cast<uint8_t>(rng() & 0xFF);
    tex.uploadRaw(raw);
    tr::SamplerState st;
    st.minFilter = st.magFilter = tr::TexFilter::Linear;
    st.wrap = {tr::WrapMode::ClampToEdge, tr::WrapMode::ClampToEdge, tr::WrapMode::ClampToEdge};
    const auto p = tr::deriveSampler(tex, st, {}, tr::TexConsumer::TextureShader);
    const auto coords = makeSliceCoords();
    tr::QuadColor<float> out{};
    size_t i = 0;
    for (auto _ : state) {
        tr::sampleQuad(p, tex, coords[i], out);
        benchmark::DoNotOptimize(out);
        i = (i + 1) & 1023;
    }
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 4);
}
BENCHMARK(BM_Bilinear2DHilo16);

// The pt/kraus 3D HILO16 table lookup (e.g. 256×256×16, CLAMP_TO_EDGE, 8-bit weights,
// 16-bit results) through sampleQuad (the SSE2 fast path) and lane by lane through
// sampleGeneric (the specification).
tr::Texture makeHiloVolume(int n, int depth) {
    tr::Texture tex(tr::TexTarget::Tex3D, tr::TexFormat::HILO16, n, n, depth);
    std::vector<uint8_t> raw(tex.texelCount() * 4);
    std::mt19937 rng(5);
    for (auto& b : raw) b = static_cast<uint8_t>(rng() & 0xFF);
    tex.uploadRaw(raw);
    return tex;
}

void BM_Trilinear3DHilo16(benchmark::State& state) {
    const tr::Texture tex = makeHiloVolume(256, 16);
    tr::SamplerState st;
    st.minFilter = st.magFilter = tr::TexFilter::Linear;
    st.wrap = {tr::WrapMode::ClampToEdge, tr::WrapMode::ClampToEdge, tr::WrapMode::ClampToEdge};
    const auto p = tr::deriveSampler(tex, st, {}, tr::TexConsumer::FragmentProgram);
    const auto coords = makeSliceCoords();
    const bool generic = state.range(0) != 0;
    tr::QuadColor<float> out{};
    size_t i = 0;
    for (auto _ : state) {
        const auto& q = coords[i];
        if (generic) {
            for (int l = 0; l < 4; ++l)
                benchmark::DoNotOptimize(
                    tr::sampleGeneric<float>(p, tex, q.s[l], q.t[l], q.r[l], true));
        } else {
            tr::sampleQuad(p, tex, q, out);
            benchmark::DoNotOptimize(out);
        }
        i = (i + 1) & 1023;
    }
    state.SetLabel(generic ? "sampleGeneric" : "sampleQuad");
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 4);
}
BENCHMARK(BM_Trilinear3DHilo16)->Arg(0)->Arg(1);

// The pt/kraus pair lookup: two 256×256×16 HILO16 tables (8 MB together, as the Kraus
// fragment program's two 3D tables) at the same coordinates, through
// sampleTrilinearHilo16Pair. Arg 0: the coherent slice sweep; arg 1: random coordinates
// (every quad somewhere else in the tables: the cache-miss bound).
void BM_Trilinear3DHilo16Pair(benchmark::State& state) {
    const tr::Texture tex0 = makeHiloVolume(256, 16);
    tr::Texture tex1(tr::TexTarget::Tex3D, tr::TexFormat::HILO16, 256, 256, 16);
    {
        std::vector<uint8_t> raw(tex1.texelCount() * 4);
        std::mt19937 rng(6);
        for (auto& b : raw) b = static_cast<uint8_t>(rng() & 0xFF);
        tex1.uploadRaw(raw);
    }
    tr::SamplerState st;
    st.minFilter = st.magFilter = tr::TexFilter::Linear;
    st.wrap = {tr::WrapMode::ClampToEdge, tr::WrapMode::ClampToEdge, tr::WrapMode::ClampToEdge};
    const auto p0 = tr::deriveSampler(tex0, st, {}, tr::TexConsumer::FragmentProgram);
    const auto p1 = tr::deriveSampler(tex1, st, {}, tr::TexConsumer::FragmentProgram);
    const bool random = state.range(0) != 0;
    const bool baseline = state.range(1) == 0;
    if (!tr::setHilo16SimdLevel(baseline ? tr::HiloSimd::Baseline : tr::HiloSimd::Avx2)) {
        state.SkipWithError("no AVX2 on this CPU");
        return;
    }
    const auto coords = random ? makeCoords(4096) : makeSliceCoords();
    const size_t wrap = coords.size() - 1;
    tr::QuadColor<float> out0{}, out1{};
    size_t i = 0;
    for (auto _ : state) {
        tr::sampleTrilinearHilo16Pair(p0, tex0, p1, tex1, coords[i], out0, out1);
        benchmark::DoNotOptimize(out0);
        benchmark::DoNotOptimize(out1);
        i = (i + 1) & wrap;
    }
    state.SetLabel(std::string(random ? "random" : "slice") + (baseline ? " sse2" : " avx2"));
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 4);
}
// Args: (0 slice / 1 random, 0 baseline SSE2 / 1 AVX2 routine).
BENCHMARK(BM_Trilinear3DHilo16Pair)->Args({0, 0})->Args({0, 1})->Args({1, 0})->Args({1, 1});

void blendBench(benchmark::State& state, bool fast, tr::ColorFormat format = tr::ColorFormat::RGBA8,
                bool hardwareHalf = true) {
    tr::BlendState b;
    b.enabled = true;
    b.srcRgb = b.srcAlpha = tr::BlendFactor::One;
    b.dstRgb = b.dstAlpha = tr::BlendFactor::OneMinusSrcAlpha;
    const auto p = tr::deriveColorWrite(b, format);
    const tr::ColorWriteFn<float> fn =
        fast ? tr::chooseColorWrite<float>(p, hardwareHalf) : &tr::writeColorQuadGeneric<float>;
    tr::Framebuffer fb(64, 64, format);
    fb.clearColor({0.2, 0.3, 0.4, 0.5});
    std::vector<tr::QuadColor<float>> cols(256);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (auto& c : cols)
        for (int l = 0; l < 4; ++l) {
            c.a[l] = u(rng);
            c.r[l] = c.a[l] * u(rng);
            c.g[l] = c.a[l] * u(rng);
            c.b[l] = c.a[l] * u(rng);
        }
    int x = 0, y = 0;
    size_t i = 0;
    for (auto _ : state) {
        fn(p, fb, x, y, cols[i], 0xF);
        i = (i + 1) & 255;
        x += 2;
        if (x == 64) {
            x = 0;
            y = (y + 2) & 63;
        }
    }
    benchmark::DoNotOptimize(fb.colorAt(0, 0));
    state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * 4);
}
void BM_BlendRgba8_OneInvSrcAlpha_FastPath(benchmark::State& state) { blendBench(state, true); }
void BM_BlendRgba8_OneInvSrcAlpha_Generic(benchmark::State& state) { blendBench(state, false); }
BENCHMARK(BM_BlendRgba8_OneInvSrcAlpha_FastPath);
BENCHMARK(BM_BlendRgba8_OneInvSrcAlpha_Generic);
void BM_BlendRgba16F_OneInvSrcAlpha_FastPath(benchmark::State& state) {
    blendBench(state, true, tr::ColorFormat::RGBA16F);
}
void BM_BlendRgba16F_OneInvSrcAlpha_Generic(benchmark::State& state) {
    blendBench(state, false, tr::ColorFormat::RGBA16F);
}
// The fast path with the scalar binary16 conversions (FastPath uses F16C where the CPU has it).
void BM_BlendRgba16F_OneInvSrcAlpha_FastPathScalar(benchmark::State& state) {
    blendBench(state, true, tr::ColorFormat::RGBA16F, false);
}
BENCHMARK(BM_BlendRgba16F_OneInvSrcAlpha_FastPath);
BENCHMARK(BM_BlendRgba16F_OneInvSrcAlpha_FastPathScalar);
BENCHMARK(BM_BlendRgba16F_OneInvSrcAlpha_Generic);

}  // namespace

TETRAST_BENCHMARK_MAIN();
