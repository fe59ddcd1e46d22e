// NV_vertex_program 1.0/1.1 where the register-transfer descriptions (RTL) and the prose
// of section 2.14.1.11 meet: MIN/MAX/ABS/LIT comparisons, NaN results, and denormals in
// data moves (MOV, DST's copied components).  The expected values come from a model written
// here from the spec text (docs/spec-choices.md states the choices):
//  - the RTL's comparisons are IEEE comparisons (the total order is stated for SLT/SGE only);
//  - a NaN the RTL selects or computes is written as +NaN (0x7FC00000);
//  - a denormal input is treated as 0 (sign kept) by every instruction, data moves included,
//    unless vp.denorm_moves = keep.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <random>

#include "pipeline/profile.h"
#include "pipeline/vertex_program.h"
#include "pipeline/vp_test_util.h"

namespace tetrast::pipeline {
namespace {

using namespace vptest;

constexpr uint32_t kPNaN = 0x7FC00000u, kNNaN = 0xFFC00000u, kNZero = 0x80000000u;

// ---- the model, from the RTL of NV_vertex_program.txt 2.14.1.10 ---------------------------
// "if a denorm is input, it is treated as 0.0"
uint32_t in32(uint32_t b) { return (b & 0x7F800000u) == 0 ? (b & 0x80000000u) : b; }
float f(uint32_t b) { return raster::f32FromBits(b); }
// "Computations involving +NaN or -NaN generate +NaN"
uint32_t res32(float x) { return x != x ? kPNaN : raster::f32Bits(x); }
uint32_t modelMin(uint32_t a, uint32_t b) {  // (t < u) ? t : u
    const float t = f(in32(a)), u = f(in32(b));
    return res32(t < u ? t : u);
}
uint32_t modelMax(uint32_t a, uint32_t b) {  // (t >= u) ? t : u
    const float t = f(in32(a)), u = f(in32(b));
    return res32(t >= u ? t : u);
}
uint32_t modelAbs(uint32_t a) {  // (t >= 0) ? t : -t
    const float t = f(in32(a));
    return res32(t >= 0.0f ? t : -t);
}

std::array<uint32_t, 4> bits4(const VpVec4& v) {
    return {b32(v[0]), b32(v[1]), b32(v[2]), b32(v[3])};
}

// Runs `body` writing o[TEX0] from a = v[TEX0] and b = c[1] (an NV 1.1 program).
VpVec4 run(const std::string& body, const VpVec4& a, const VpVec4& b = {0, 0, 0, 0},
           const VertexKnobs& knobs = Profile::gf3().vp) {
    OneVertex v;
    v.knobs = knobs;
    v.attribs[8] = a;
    v.params.set(1, b);
    return v.run("!!VP1.1\nMOV o[HPOS], v[OPOS];\n" + body + "\nEND")[kOutTEX0];
}

TEST(VpSpecChoices, MinMaxUseIeeeComparisonsAndWritePositiveNaN) {
    const double nan = fb(kPNaN), nnan = fb(kNNaN);
    // The case: MIN(-0, +0) = +0 (−0 < +0 is false), MIN(+0, −0) = −0, NaN → +NaN.
    EXPECT_EQ(bits4(run("MIN o[TEX0], c[1], v[TEX0];", {0.0, -0.0, nan, nnan}, {-0.0, 0, 1, 1})),
              (std::array<uint32_t, 4>{0, kNZero, kPNaN, kPNaN}));
    // MAX(x, −NaN): x >= −NaN is false → −NaN, written +NaN; MAX(−0, +0) = +0 (−0 >= +0).
    EXPECT_EQ(bits4(run("MAX o[TEX0], v[TEX0], c[1];", {2, -0.0, 0.0, nan}, {nnan, 0.0, -0.0, 3})),
              (std::array<uint32_t, 4>{kPNaN, kNZero, 0, 0x40400000u}));
    // A NaN first operand selects the second (the RTL; docs/spec-choices.md).
    EXPECT_EQ(bits4(run("MIN o[TEX0], v[TEX0], c[1];", {nan, nnan, 1, 2}, {3, -4, 1, 1})),
              (std::array<uint32_t, 4>{0x40400000u, 0xC0800000u, 0x3F800000u, 0x3F800000u}));
}

TEST(VpSpecChoices, AbsKeepsNegativeZero) {  // VP1.1 RTL: (t >= 0) ? t : -t
    EXPECT_EQ(bits4(run("ABS o[TEX0], v[TEX0];", {-0.0, -2, fb(kPNaN), fb(kNNaN)})),
              (std::array<uint32_t, 4>{kNZero, 0x40000000u, kPNaN, kPNaN}));
}

TEST(VpSpecChoices, LitFollowsTheRtl) {
    const double nan = fb(kPNaN), nnan = fb(kNNaN);
    // x = NaN: `t.x < 0` false, y = +NaN; z: `t.x > 0` false → 0.
    EXPECT_EQ(bits4(run("LIT o[TEX0], v[TEX0];", {nan, 0.5, 0, 2})),
              (std::array<uint32_t, 4>{0x3F800000u, kPNaN, 0, 0x3F800000u}));
    // w = NaN is not clamped: EXP(NaN · LOG(0.5)) = +NaN.
    EXPECT_EQ(b32(run("LIT o[TEX0], v[TEX0];", {0.5, 0.5, 0, nan})[2]), kPNaN);
    // y = −NaN is not raised to 0: LOG(−NaN) = NaN → z = +NaN.
    EXPECT_EQ(b32(run("LIT o[TEX0], v[TEX0];", {0.5, nnan, 0, 2})[2]), kPNaN);
    // x = −0: `t.x < 0` false keeps −0 in y; `t.x > 0` false → z = 0.
    EXPECT_EQ(bits4(run("LIT o[TEX0], v[TEX0];", {-0.0, 0.5, 0, 2})),
              (std::array<uint32_t, 4>{0x3F800000u, kNZero, 0, 0x3F800000u}));
    // Exact powers still come out: 0.5^2 = 0.25, and y = −0 gives LOG = −Inf → 0.
    EXPECT_EQ(b32(run("LIT o[TEX0], v[TEX0];", {0.5, 0.5, 0, 2})[2]), 0x3E800000u);
    EXPECT_EQ(b32(run("LIT o[TEX0], v[TEX0];", {0.5, -0.0, 0, 2})[2]), 0u);
}

TEST(VpSpecChoices, DenormalMovesFlushOnGf3AndKeepWithTheKnob) {
    const double den = fb(0x00400001u), nden = fb(0x80000123u);
    // MOV and DST's copied components (z from source 0, w from source 1) see denormals as 0.
    EXPECT_EQ(bits4(run("MOV o[TEX0], v[TEX0];", {den, nden, 1, -den})),
              (std::array<uint32_t, 4>{0, kNZero, 0x3F800000u, kNZero}));
    EXPECT_EQ(bits4(run("DST o[TEX0], v[TEX0], c[1];", {7, 1, den, 9}, {5, 1, 6, nden})),
              (std::array<uint32_t, 4>{0x3F800000u, 0x3F800000u, 0, kNZero}));
    Profile p = Profile::gf3();
    EXPECT_EQ(p.knob("vp.denorm_moves"), "flush");
    p.setKnob("vp.denorm_moves", "keep");
    EXPECT_EQ(bits4(run("MOV o[TEX0], v[TEX0];", {den, nden, 1, -den}, {}, p.vp)),
              (std::array<uint32_t, 4>{0x00400001u, 0x80000123u, 0x3F800000u, 0x80400001u}));
    EXPECT_EQ(bits4(run("DST o[TEX0], v[TEX0], c[1];", {7, 1, den, 9}, {5, 1, 6, nden}, p.vp)),
              (std::array<uint32_t, 4>{0x3F800000u, 0x3F800000u, 0x00400001u, 0x80000123u}));
    // Arithmetic flushes either way.
    EXPECT_EQ(b32(run("ADD o[TEX0], v[TEX0], c[1];", {den, 0, 0, 0}, {}, p.vp)[0]), 0u);
}

// Every pair of a set of special and random bit patterns through MIN, MAX and ABS in the gf3
// ALU against the model.
TEST(VpSpecChoices, MinMaxAbsMatchTheModelOnBitPatterns) {
    std::vector<uint32_t> pats = {0,           kNZero,      0x7F800000u, 0xFF800000u, kPNaN,
                                  kNNaN,       0x7F800001u, 0xFFFFFFFFu, 0x00000001u, 0x807FFFFFu,
                                  0x00800000u, 0x3F800000u, 0xBF800000u, 0x7F7FFFFFu};
    std::mt19937 rng(0x5EC);
    for (int i = 0; i < 18; ++i) pats.push_back(static_cast<uint32_t>(rng()));
    VertexProgram prog = VertexProgram::assemble(
        "!!VP1.1\nMOV o[HPOS], v[OPOS];\nMOV R1, v[TEX1];\nMIN o[TEX0], v[TEX0], R1;\n"
        "MAX o[TEX1], v[TEX0], R1;\nABS o[TEX2], v[TEX0];\nEND");
    VpRoutine r(prog, VpParameterState{}, VpMatrixState{}, Profile::gf3().vp);
    const size_t n = pats.size() * pats.size();
    std::vector<double> a(n), b(n), o[3];
    for (size_t i = 0; i < n; ++i) {
        a[i] = fb(pats[i / pats.size()]);
        b[i] = fb(pats[i % pats.size()]);
    }
    VpRoutine::Input vin;
    vin.count = n;
    vin.attrib[8][0] = a.data();
    vin.attrib[9][0] = b.data();
    VpRoutine::Output vout;
    for (size_t k = 0; k < 3; ++k) {
        o[k].resize(n);
        vout.out[kOutTEX0 + k][0] = o[k].data();
    }
    r.runBatch(vin, vout, false);
    for (size_t i = 0; i < n; ++i) {
        const uint32_t x = pats[i / pats.size()], y = pats[i % pats.size()];
        ASSERT_EQ(b32(o[0][i]), modelMin(x, y)) << std::hex << x << " " << y;
        ASSERT_EQ(b32(o[1][i]), modelMax(x, y)) << std::hex << x << " " << y;
        ASSERT_EQ(b32(o[2][i]), modelAbs(x)) << std::hex << x;
    }
}

// The `exact` ALU (binary64) follows the same RTL for signed zeros.
TEST(VpSpecChoices, Binary64FollowsTheSameRtl) {
    const VertexKnobs k = Profile::exact().vp;
    const VpVec4 m = run("MIN o[TEX0], v[TEX0], c[1];", {-0.0, 0.0, 1, 1}, {0.0, -0.0, 2, 2}, k);
    EXPECT_FALSE(std::signbit(m[0]));
    EXPECT_TRUE(std::signbit(m[1]));
    EXPECT_TRUE(std::signbit(run("ABS o[TEX0], v[TEX0];", {-0.0, 1, 1, 1}, {}, k)[0]));
}

}  // namespace
}  // namespace tetrast::pipeline
