// Texture shader throughput: quads/s of TextureShaderProgram::run for the Weiler et al. 2002
// Figure 8 setup (minimum-texture TEXTURE_3D, two DOT_PRODUCT_NV, DOT_PRODUCT_TEXTURE_3D into
// a 64³ RGBA8 table), one thread, on gf3 (binary32, 8-bit weights) and exact (binary64), with
// the per-draw plan resolved once (as a draw runs) and, for comparison, the one-off run form
// that resolves per quad.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "bench_main.h"
#include "pipeline/texture_shader.h"

namespace {

using namespace tetrast;
using namespace tetrast::pipeline;

template <class Real>
void figure8(benchmark::State& state, const Profile& profile, MinimumTextureLayout layout,
             bool perDrawPlan) {
    const raster::Texture minTex = makeMinimumTexture(64, layout, profile.tex);
    raster::Texture table(raster::TexTarget::Tex3D, raster::TexFormat::RGBA8, 64, 64, 64);
    std::vector<uint8_t> raw(table.raw().size());
    std::mt19937 rng(7);
    for (auto& b : raw) b = uint8_t(rng());
    table.uploadRaw(raw);
    TextureAccess<Real> tex;
    tex.units[0] = {&minTex, raster::deriveSampler(minTex, minimumTextureSampler(), profile.tex)};
    tex.units[3] = {&table, raster::deriveSampler(table, minimumTextureSampler(), profile.tex)};
    const TextureShaderProgram prog =
        TextureShaderProgram::compile(weilerFigure8Setup(layout), profile);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<FragmentQuad<Real>> quads(256);
    for (auto& q : quads) {
        q.mask = 0xF;
        for (int k = 0; k < 4; ++k) {
            const double w = 0.5 + u(rng), sf = 0.8 * u(rng), gd = 0.2 * u(rng);
            for (int a = 0; a < 3; ++a) q.v[3][a][k] = Real(w * 1.2 * u(rng));
            q.v[3][3][k] = Real(w);
            const double c1[4] = {w * gd, 0.0, sf, 1.0}, c2[4] = {0.0, 0.0, sf, 1.0},
                         c3[4] = {w, 0.0, 0.0, 1.0};
            for (int c = 0; c < 4; ++c) {
                q.v[4][c][k] = Real(c1[c]);
                q.v[5][c][k] = Real(c2[c]);
                q.v[6][c][k] = Real(c3[c]);
            }
        }
    }
    TextureShaderQuadResult<Real> r;
    size_t i = 0;
    if (perDrawPlan) {  // as a draw runs it: the texture-dependent pass once
        const TsPlan<Real> plan = prog.resolve(tex);
        for (auto _ : state) {
            prog.run(plan, quads[i++ & 255], r);
            benchmark::DoNotOptimize(r.tex[3].r[0]);
        }
    } else {  // the one-off form: resolve() on every quad
        for (auto _ : state) {
            prog.run(quads[i++ & 255], tex, r);
            benchmark::DoNotOptimize(r.tex[3].r[0]);
        }
    }
    state.SetItemsProcessed(int64_t(state.iterations()));
    state.counters["fragments/s"] =
        benchmark::Counter(double(state.iterations()) * 4, benchmark::Counter::kIsRate);
}

void BM_Figure8Gf3(benchmark::State& s) {
    figure8<float>(s, Profile::gf3(), MinimumTextureLayout::Rgba8BlueOne, true);
}
void BM_Figure8Exact(benchmark::State& s) {
    figure8<double>(s, Profile::exact(), MinimumTextureLayout::La8, true);
}
void BM_Figure8Gf3OneOff(benchmark::State& s) {
    figure8<float>(s, Profile::gf3(), MinimumTextureLayout::Rgba8BlueOne, false);
}
BENCHMARK(BM_Figure8Gf3);
BENCHMARK(BM_Figure8Exact);
BENCHMARK(BM_Figure8Gf3OneOff);

}  // namespace

TETRAST_BENCHMARK_MAIN();
