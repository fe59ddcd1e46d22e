// ARB fragment program throughput through the Device: fragments/s for a 30-instruction
// program with two trilinear 3D RGBA8 lookups (the second one dependent on the first) on a
// full-screen 512×512 quad, ONE/ONE_MINUS_SRC_ALPHA blending into RGBA8, on 1 and 2 threads,
// at the binary32 (nv40) and binary64 (exact registers, binary32 interpolation) formats.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <ctime>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_main.h"
#include "core/parallel.h"
#include "pipeline/device.h"
#include "pipeline/fragment_program.h"
#include "raster/texture.h"
#include "tetra/programs.h"

namespace {

using namespace tetrast;
using namespace tetrast::pipeline;

// 30 instructions: 28 ALU + 2 TEX (2 texture indirections).
constexpr const char* kProgram = R"(!!ARBfp1.0
ATTRIB tc = fragment.texcoord[0];
ATTRIB col = fragment.color;
PARAM s = program.env[0];
PARAM b = {0.5, 0.25, 0.125, 1};
TEMP p, q, t0, t1, n, c;
MAD p, tc, s, b.z;
TEX t0, p, texture[0], 3D;
MUL q, t0, s.w;
ADD q, q, tc;
FRC q.xyz, q;
TEX t1, q, texture[1], 3D;
DP3 n.x, t0, t1;
DP3 n.y, t0, t0;
RSQ n.z, n.y;
MUL c, t0, n.z;
MAD c, t1, b.x, c;
LRP c, col.w, c, t1;
MAX c, c, b.z;
MIN c, c, b.w;
MUL n.w, n.x, n.x;
SUB c.xyz, c, n.w;
ABS c, c;
DP4 n.x, c, b;
SGE p, c, b.y;
SLT q, c, b.x;
ADD p, p, q;
MUL c, c, p;
CMP c, -c, c, b.z;
MAD c, c, col, b.z;
EX2 n.y, -n.x;
MUL c.xyz, c, n.y;
XPD q.xyz, c, t1;
ADD c.xyz, c, q;
MUL c.w, c.w, b.y;
MOV_SAT result.color, c;
END
)";

std::shared_ptr<raster::Texture> noise3d(uint32_t seed) {
    auto tex = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D, raster::TexFormat::RGBA8,
                                                 64, 64, 64);
    std::mt19937 rng(seed);
    std::vector<uint8_t> bytes(tex->raw().size());
    for (auto& x : bytes) x = uint8_t(rng());
    tex->uploadRaw(bytes);
    return tex;
}

void runProgram(benchmark::State& state, FpArith arith) {
    const int threads = int(state.range(0));
    const int W = 512, H = 512;
    setThreadCount(threads);
    tbb::task_arena arena(threads);
    Profile profile = Profile::nv40();
    profile.fp.arith = arith;
    Device dev(profile);
    dev.resize(W, H);
    raster::SamplerState ss;
    ss.wrap = {raster::WrapMode::Repeat, raster::WrapMode::Repeat, raster::WrapMode::Repeat};
    dev.bindTexture(0, noise3d(7), ss);
    dev.bindTexture(1, noise3d(8), ss);
    raster::BlendState b;
    b.enabled = true;
    b.srcRgb = b.srcAlpha = raster::BlendFactor::One;
    b.dstRgb = b.dstAlpha = raster::BlendFactor::OneMinusSrcAlpha;
    dev.setBlend(b);
    const FragmentProgram prog = FragmentProgram::assemble(kProgram, "bench.fp", profile.fp.limits);
    if (prog.decoded().aluInstructions + prog.decoded().texInstructions != 30)
        state.SkipWithError("the benchmark program must have 30 instructions");
    FpEnvironment env;
    env.set(0, {1.5, 1.25, 1.0, 0.75});
    dev.setFragmentStage(std::make_shared<FragmentProgramStage>(prog, env, profile.fp));
    const std::vector<float> pos = {-1, -1, 0, 1, 1, -1, 0, 1, 1, 1, 0, 1, -1, 1, 0, 1};
    const std::vector<float> col = {0.2f, 0.4f, 0.6f, 0.8f, 0.3f, 0.1f, 0.5f, 0.7f,
                                    0.9f, 0.2f, 0.1f, 0.6f, 0.4f, 0.8f, 0.3f, 0.5f};
    const std::vector<float> tex = {0, 0, 0, 1, 1, 0, 0.5f, 1, 1, 1, 1, 1, 0, 1, 0.5f, 1};
    const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
    VertexArrays va;
    va.count = 4;
    va.set(kAttribPosition, pos.data(), 4);
    va.set(kAttribColor0, col.data(), 4);
    va.set(kAttribTex0, tex.data(), 4);
    arena.execute([&] { dev.draw(va, idx); });  // warm-up
    uint64_t frags = 0;
    auto processCpu = [] {
        timespec ts{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
    };
    const double cpu0 = processCpu();
    for (auto _ : state) {
        dev.clear({0, 0, 0, 0});
        arena.execute([&] { frags += dev.draw(va, idx).fragments; });
    }
    const double cpu = processCpu() - cpu0;
    setThreadCount(0);
    state.counters["frag/s"] = benchmark::Counter(double(frags), benchmark::Counter::kIsRate);
    state.counters["frag/cpu_s"] = double(frags) / cpu;  // per core, robust on a shared machine
}

void BM_FragmentProgram30Binary32(benchmark::State& s) { runProgram(s, FpArith::Binary32); }
void BM_FragmentProgram30Binary16(benchmark::State& s) { runProgram(s, FpArith::Binary16); }
void BM_FragmentProgram30Binary64(benchmark::State& s) { runProgram(s, FpArith::Binary64); }

// The Blunt Fin Kraus "total 8 bits" fragment program (tetra/programs/kraus.fp: perspective,
// exact thickness, log length axis, two HILO16 3D lookups, no dither) straight through
// FragmentProgramStage::run on batches of `nq` quads of one triangle, as the device hands
// them over (Blunt Fin: 38 % of the batches are one quad, the mean is 4.3): the interpreter
// and its texture lookups without rasterisation or framebuffer.  Counter: fragments per CPU
// second of the calling thread.
void runKrausBatch(benchmark::State& state, const char* dither) {
    const size_t nq = size_t(state.range(0));
    const Profile profile = Profile::nv3x();
    const std::string text = tetra::selectProgramText(tetra::programText("kraus.fp"), "kraus.fp",
                                                      {{"interp", "perspective"},
                                                       {"thickness", "exact"},
                                                       {"scale", "log"},
                                                       {"lut", "hilo"},
                                                       {"dither", dither}});
    FragmentProgram prog = FragmentProgram::assemble(text, "kraus.fp", profile.fp.limits);
    prog.setLocal(0, {31.0 / 32.0, 1.0 / 64.0, 0, 0});
    prog.setLocal(1, {16384.0, 1.0 / 32.0, 1.0 / 64.0, 0});
    prog.setLocal(2, {1.0, 1.0, 1.0, 0.5});
    prog.setLocal(3, {1.0 / 64.0, 1.0 / 64.0, 0, 0});
    const FragmentProgramStage stage(prog, FpEnvironment(), profile.fp);
    std::vector<std::shared_ptr<raster::Texture>> tables;
    raster::SamplerState smp;
    smp.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
                raster::WrapMode::ClampToEdge};
    TextureAccess<float> tex;
    std::mt19937 rng(5);
    for (int u = 0; u < 2; ++u) {
        auto t = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D,
                                                   raster::TexFormat::HILO16, 32, 32, 32);
        std::vector<uint8_t> bytes(t->raw().size());
        for (auto& x : bytes) x = uint8_t(rng());
        t->uploadRaw(bytes);
        tex.units[size_t(u)] = {t.get(), raster::deriveSampler(*t, smp, profile.tex)};
        tables.push_back(std::move(t));
    }
    {  // texture[2]: the 64×64 RGBA8 noise of the dither variants (NEAREST, REPEAT)
        auto t = std::make_shared<raster::Texture>(raster::TexTarget::Tex2D,
                                                   raster::TexFormat::RGBA8, 64, 64);
        std::vector<uint8_t> bytes(t->raw().size());
        for (auto& x : bytes) x = uint8_t(rng());
        t->uploadRaw(bytes);
        raster::SamplerState ns;
        ns.minFilter = ns.magFilter = raster::TexFilter::Nearest;
        ns.wrap = {raster::WrapMode::Repeat, raster::WrapMode::Repeat, raster::WrapMode::Repeat};
        tex.units[2] = {t.get(), raster::deriveSampler(*t, ns, profile.tex)};
        tables.push_back(std::move(t));
    }
    // 64 batches of inputs: texcoord[0] = (s/w, s'/w, 1/w_f, 1/w_b), texcoord[1..2] = eye
    // positions of the front and back faces divided by their w.
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    std::mt19937 prng(9);  // positions (read by the dither variants only)
    std::vector<std::vector<FragmentQuad<float>>> batches(64, std::vector<FragmentQuad<float>>(nq));
    for (auto& b : batches)
        for (FragmentQuad<float>& q : b) {
            q.mask = 0xF;
            for (int k = 0; k < 4; ++k) {
                const float wf = 1.0f + u01(rng), wb = 1.0f + u01(rng);
                q.v[3][0][k] = u01(rng) / wf;
                q.v[3][1][k] = u01(rng) / wf;
                q.v[3][2][k] = 1.0f / wf;
                q.v[3][3][k] = 1.0f / wb;
                q.pos[0][k] = float(2 * int(prng() % 256) + (k & 1)) + 0.5f;  // window x, y
                q.pos[1][k] = float(2 * int(prng() % 256) + (k >> 1)) + 0.5f;
                for (int c = 0; c < 3; ++c) {
                    const float e = u01(rng);
                    q.v[4][c][k] = e / wf;
                    q.v[5][c][k] = (e + 0.05f * u01(rng)) / wb;
                }
            }
        }
    std::vector<FragmentResult<float>> results(nq);
    auto threadCpu = [] {
        timespec ts{};
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
        return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
    };
    uint64_t frags = 0;
    size_t i = 0;
    const double cpu0 = threadCpu();
    for (auto _ : state) {
        for (int rep = 0; rep < 64; ++rep) {
            stage.run(batches[i++ % batches.size()], tex, results);
            frags += nq * 4;
        }
        benchmark::DoNotOptimize(results.data());
    }
    state.counters["frag/cpu_s"] = double(frags) / (threadCpu() - cpu0);
}
void BM_KrausFragmentBatch(benchmark::State& state) { runKrausBatch(state, "none"); }
BENCHMARK(BM_KrausFragmentBatch)->Arg(1)->Arg(4)->Arg(16);
// The same with dither=alpha (§4.2: two noise lookups, DP3, FLR, SLT on the alpha byte).
void BM_KrausFragmentBatchDitherAlpha(benchmark::State& state) { runKrausBatch(state, "alpha"); }
BENCHMARK(BM_KrausFragmentBatchDitherAlpha)->Arg(4)->Arg(16);

BENCHMARK(BM_FragmentProgram30Binary32)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_FragmentProgram30Binary16)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_FragmentProgram30Binary64)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

TETRAST_BENCHMARK_MAIN();
