// ARB fragment program throughput through the Device: fragments/s for a 30-instruction
// program with two trilinear 3D RGBA8 lookups (the second one dependent on the first) on a
// full-screen 512×512 quad, ONE/ONE_MINUS_SRC_ALPHA blending into RGBA8, on 1 and 2 threads,
// at the binary32 (nv40) and binary64 (exact registers, binary32 interpolation) formats.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <ctime>
#include <random>
#include <vector>

#include "core/parallel.h"
#include "pipeline/device.h"
#include "pipeline/fragment_program.h"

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

BENCHMARK_MAIN();
