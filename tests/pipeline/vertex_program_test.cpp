// Vertex program execution: the spec-derived cases of docs/pipeline.md §2.2 and §2.3
// as exact bit patterns, the spec idioms, the Weiler et al. 2002 fragments, and the batch
// interpreter against one-vertex-at-a-time runs and an independent exact model.
#include "pipeline/vertex_program.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/mat4x4.hpp>
#include <limits>
#include <random>
#include <sstream>

#include "core/error.h"
#include "core/parallel.h"
#include "pipeline/device.h"
#include "pipeline/fixed_function.h"
#include "pipeline/vp_mixed_program.h"
#include "pipeline/vp_test_util.h"
#include "raster/exact_f32_model.h"
#include "raster/fp32.h"

namespace tetrast::pipeline {
namespace {

using namespace vptest;
using raster::f32Bits;
using raster::f32FromBits;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Runs `body` (instructions writing o[TEX0] from a = v[TEX0] and b = c[1]) as an NV program.
std::array<VpVec4, kVpOutputs> nv(const std::string& body, const VpVec4& a,
                                  const VpVec4& b = {0, 0, 0, 0},
                                  VpArith arith = VpArith::Binary32Rtz,
                                  const VertexKnobs* knobs = nullptr) {
    OneVertex v;
    v.knobs = knobs ? *knobs : knobsFor(arith);
    v.attribs[8] = a;
    v.params.set(1, b);  // second operand: one attribute and one parameter per instruction
    return v.run("!!VP1.1\nMOV o[HPOS], v[OPOS];\n" + body + "\nEND");
}
std::array<uint32_t, 4> bits4(const VpVec4& v) {
    return {b32(v[0]), b32(v[1]), b32(v[2]), b32(v[3])};
}
std::array<uint32_t, 4> u4(uint32_t a, uint32_t b, uint32_t c, uint32_t d) { return {a, b, c, d}; }

constexpr uint32_t kOne = 0x3F800000u, kZero = 0, kPInf = 0x7F800000u, kNInf = 0xFF800000u,
                   kNZero = 0x80000000u;

// 1. Swizzles.
TEST(VertexProgramSpec, Swizzle) {
    auto r = nv("MOV o[TEX0], v[TEX0].yzzx;", {2, 8, 9, 0});
    EXPECT_EQ(r[kOutTEX0], (VpVec4{8, 9, 9, 2}));
    r = nv("MOV o[TEX0], v[TEX0].x;", {2, 8, 9, 0});
    EXPECT_EQ(r[kOutTEX0], (VpVec4{2, 2, 2, 2}));
    r = nv("MOV o[TEX0], -v[TEX0].wzyx;", {2, 8, 9, 0});
    EXPECT_EQ(bits4(r[kOutTEX0]), u4(kNZero, b32(-9), b32(-8), b32(-2)));
    r = nv("MOV o[TEX0].yw, v[TEX0];", {2, 8, 9, 3});
    EXPECT_EQ(r[kOutTEX0], (VpVec4{0, 8, 0, 3}));  // unwritten components keep (0,0,0,1)
}

// 2. RCP.
TEST(VertexProgramSpec, Rcp) {
    EXPECT_EQ(b32(nv("RCP o[TEX0], v[TEX0].x;", {1, 0, 0, 0})[kOutTEX0][0]), kOne);
    EXPECT_EQ(b32(nv("RCP o[TEX0], v[TEX0].x;", {0, 0, 0, 0})[kOutTEX0][0]), kPInf);
    EXPECT_EQ(b32(nv("RCP o[TEX0], v[TEX0].x;", {-0.0, 0, 0, 0})[kOutTEX0][0]), kNInf);
    EXPECT_EQ(b32(nv("RCP o[TEX0], v[TEX0].x;", {kInf, 0, 0, 0})[kOutTEX0][0]), kZero);
    EXPECT_EQ(b32(nv("RCP o[TEX0], v[TEX0].x;", {-kInf, 0, 0, 0})[kOutTEX0][0]), kNZero);
    // Round toward zero: 1/3 = 0x3EAAAAAA (nearest would be ...AB); replicated.
    EXPECT_EQ(bits4(nv("RCP o[TEX0], v[TEX0].x;", {3, 0, 0, 0})[kOutTEX0]),
              u4(0x3EAAAAAAu, 0x3EAAAAAAu, 0x3EAAAAAAu, 0x3EAAAAAAu));
    EXPECT_EQ(
        b32(nv("RCP o[TEX0], v[TEX0].x;", {3, 0, 0, 0}, {}, VpArith::Binary32Rne)[kOutTEX0][0]),
        0x3EAAAAABu);
    // Denormal input is flushed: RCP(denormal) = +Inf.
    EXPECT_EQ(b32(nv("RCP o[TEX0], v[TEX0].x;", {fb(0x00000001u), 0, 0, 0})[kOutTEX0][0]), kPInf);
}

// 3. RSQ.
TEST(VertexProgramSpec, Rsq) {
    EXPECT_EQ(nv("RSQ o[TEX0], v[TEX0].x;", {-4, 0, 0, 0})[kOutTEX0][0], 0.5);
    EXPECT_EQ(b32(nv("RSQ o[TEX0], v[TEX0].x;", {0, 0, 0, 0})[kOutTEX0][0]), kPInf);
    EXPECT_EQ(b32(nv("RSQ o[TEX0], v[TEX0].x;", {-0.0, 0, 0, 0})[kOutTEX0][0]), kPInf);
    EXPECT_EQ(b32(nv("RSQ o[TEX0], v[TEX0].x;", {kInf, 0, 0, 0})[kOutTEX0][0]), kZero);
    EXPECT_EQ(b32(nv("RSQ o[TEX0], v[TEX0].x;", {-kInf, 0, 0, 0})[kOutTEX0][0]), kZero);
    EXPECT_EQ(b32(nv("RSQ o[TEX0], v[TEX0].x;", {2, 0, 0, 0})[kOutTEX0][0]), 0x3F3504F3u);
}

// 4. ARL floors; EXP.x == 2^ARL(s).
TEST(VertexProgramSpec, ArlFloorsAndMatchesExp) {
    OneVertex v;
    v.knobs = knobsFor(VpArith::Binary32Rtz);
    for (int i = 0; i < 8; ++i) v.params.set(i, {double(i), 0, 0, 0});
    const std::string prog =
        "!!VP1.0\nMOV o[HPOS], v[OPOS];\nARL A0.x, v[TEX0].x;\nMOV o[TEX0], c[A0.x + 4];\n"
        "EXP o[TEX1], v[TEX0].x;\nEND";
    const std::pair<double, double> cases[] = {{-0.5, -1}, {1.7, 1}, {-1.7, -2}, {3.0, 3},
                                               {-3.0, -3}, {0.0, 0}, {-0.0, 0},  {2.999999, 2}};
    for (auto [s, want] : cases) {
        v.attribs[8] = {s, 0, 0, 0};
        const auto r = v.run(prog);
        EXPECT_EQ(r[kOutTEX0][0], want + 4) << "ARL " << s;
        EXPECT_EQ(r[kOutTEX1][0], std::ldexp(1.0, int(want))) << "EXP " << s;
    }
}

// 5. EXP.
TEST(VertexProgramSpec, Exp) {
    auto r = nv("EXP o[TEX0], v[TEX0].x;", {2.5, 0, 0, 0})[kOutTEX0];
    EXPECT_EQ(r[0], 4.0);
    EXPECT_EQ(r[1], 0.5);
    EXPECT_LT(std::fabs(r[2] / 4.0 - std::sqrt(2.0)), 0x1p-11);
    EXPECT_EQ(r[3], 1.0);
    EXPECT_EQ(bits4(nv("EXP o[TEX0], v[TEX0].x;", {-kInf, 0, 0, 0})[kOutTEX0]),
              u4(kZero, kZero, kZero, kOne));
    EXPECT_EQ(bits4(nv("EXP o[TEX0], v[TEX0].x;", {200, 0, 0, 0})[kOutTEX0]),
              u4(kPInf, kZero, kPInf, kOne));
    EXPECT_EQ(bits4(nv("EXP o[TEX0], v[TEX0].x;", {kInf, 0, 0, 0})[kOutTEX0]),
              u4(kPInf, kZero, kPInf, kOne));
    EXPECT_EQ(bits4(nv("EXP o[TEX0], v[TEX0].x;", {-130, 0, 0, 0})[kOutTEX0]),
              u4(kZero, kZero, kZero, kOne));  // 2^-130 underflows (flushed)
    EXPECT_EQ(bits4(nv("EXP o[TEX0], v[TEX0].x;", {0, 0, 0, 0})[kOutTEX0]),
              u4(kOne, kZero, kOne, kOne));
    // spec_worst stays inside the bound and is exact at integers.
    VertexKnobs worst = knobsFor(VpArith::Binary32Rtz);
    worst.explog = VpExpLog::SpecWorst;
    r = nv("EXP o[TEX0], v[TEX0].x;", {2.5, 0, 0, 0}, {}, VpArith::Binary32Rtz, &worst)[kOutTEX0];
    EXPECT_LT(std::fabs(r[2] / 4.0 - std::sqrt(2.0)), 0x1p-11);
    EXPECT_GT(std::fabs(r[2] / 4.0 - std::sqrt(2.0)), 0x1p-12);
    EXPECT_EQ(
        nv("EXP o[TEX0], v[TEX0].x;", {3, 0, 0, 0}, {}, VpArith::Binary32Rtz, &worst)[kOutTEX0][2],
        8.0);
}

// 6. LOG.
TEST(VertexProgramSpec, Log) {
    for (double s : {8.0, -8.0}) {
        const auto r = nv("LOG o[TEX0], v[TEX0].x;", {s, 0, 0, 0})[kOutTEX0];
        EXPECT_EQ(r[0], 3.0);
        EXPECT_EQ(r[1], 1.0);
        EXPECT_LE(std::fabs(r[2] - 3.0), 0x1p-11);
        EXPECT_EQ(r[3], 1.0);
    }
    EXPECT_EQ(nv("LOG o[TEX0], v[TEX0].x;", {1, 0, 0, 0})[kOutTEX0][0], 0.0);
    auto r = nv("LOG o[TEX0], v[TEX0].x;", {6, 0, 0, 0})[kOutTEX0];
    EXPECT_EQ(r[0], 2.0);
    EXPECT_EQ(r[1], 1.5);
    EXPECT_LT(std::fabs(r[2] - std::log2(6.0)), 0x1p-11);
    EXPECT_EQ(bits4(nv("LOG o[TEX0], v[TEX0].x;", {0, 0, 0, 0})[kOutTEX0]),
              u4(kNInf, kOne, kNInf, kOne));
    EXPECT_EQ(bits4(nv("LOG o[TEX0], v[TEX0].x;", {kInf, 0, 0, 0})[kOutTEX0]),
              u4(kPInf, kOne, kPInf, kOne));
    EXPECT_EQ(bits4(nv("LOG o[TEX0], v[TEX0].x;", {-kInf, 0, 0, 0})[kOutTEX0]),
              u4(kPInf, kOne, kPInf, kOne));
}

// 7. LIT.
TEST(VertexProgramSpec, Lit) {
    EXPECT_EQ(nv("LIT o[TEX0], v[TEX0];", {0.5, 0, 7, 0})[kOutTEX0], (VpVec4{1, 0.5, 1, 1}));
    EXPECT_EQ(nv("LIT o[TEX0], v[TEX0];", {-0.2, 0.9, 7, 10})[kOutTEX0], (VpVec4{1, 0, 0, 1}));
    // Power 200 is clamped to 128 − 1/256: 2^127.99609375 is finite.
    const auto r = nv("LIT o[TEX0], v[TEX0];", {1, 2, 0, 200})[kOutTEX0];
    EXPECT_TRUE(std::isfinite(r[2]));
    EXPECT_LT(std::fabs(r[2] / std::exp2(127.99609375) - 1.0), 0x1p-10);
    const auto q = nv("LIT o[TEX0], v[TEX0];", {1, 0.5, 0, 2})[kOutTEX0];
    EXPECT_LT(std::fabs(q[2] - 0.25), 0x1p-10);
    // Negative power clamps to −(128 − 1/256): 0.5^-200 → 2^127.996.
    EXPECT_TRUE(std::isfinite(nv("LIT o[TEX0], v[TEX0];", {1, 0.5, 0, -200})[kOutTEX0][2]));
}

// 8. DST.
TEST(VertexProgramSpec, Dst) {
    EXPECT_EQ(nv("DST o[TEX0], v[TEX0], c[1];", {9, 4, 4, 9}, {9, 0.5, 9, 0.5})[kOutTEX0],
              (VpVec4{1, 2, 4, 0.5}));
}

// 9. 0·x = +0 for every x.
TEST(VertexProgramSpec, ZeroTimesAnythingIsPositiveZero) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    auto r = nv("MUL o[TEX0], v[TEX0], c[1];", {0, 0, -0.0, -0.0}, {kInf, nan, 5, -kInf});
    EXPECT_EQ(bits4(r[kOutTEX0]), u4(kZero, kZero, kZero, kZero));
    r = nv("MAD o[TEX0], v[TEX0], c[1], -v[TEX0];", {0, -0.0, 0, 0}, {kInf, nan, -3, nan});
    EXPECT_EQ(bits4(r[kOutTEX0]), u4(kZero, kZero, kZero, kZero));  // +0 + (−0) = +0
    r = nv("DP4 o[TEX0], v[TEX0], c[1];", {0, -0.0, 1, 0}, {kInf, nan, 2, -kInf});
    EXPECT_EQ(bits4(r[kOutTEX0]), u4(0x40000000u, 0x40000000u, 0x40000000u, 0x40000000u));
    // ARB programs follow IEEE: 0·Inf = NaN.
    OneVertex v;
    v.attribs[8] = {0, 0, 0, 0};
    v.attribs[9] = {kInf, 0, 0, 0};
    const auto a =
        v.run("!!ARBvp1.0\nMUL result.texcoord, vertex.texcoord[0], vertex.texcoord[1];\nEND");
    EXPECT_TRUE(std::isnan(a[kOutTEX0][0]));
}

// 10. SLT/SGE total order.
TEST(VertexProgramSpec, SetOnTotalOrder) {
    const double pnan = fb(0x7FC00000u), nnan = fb(0xFFC00000u);
    auto r = nv("SLT o[TEX0], v[TEX0], c[1];", {-0.0, nnan, 1, pnan}, {0.0, -kInf, 1, kInf});
    EXPECT_EQ(r[kOutTEX0], (VpVec4{1, 1, 0, 0}));
    r = nv("SGE o[TEX0], v[TEX0], c[1];", {-0.0, pnan, 1, -kInf}, {0.0, kInf, 1, nnan});
    EXPECT_EQ(r[kOutTEX0], (VpVec4{0, 1, 1, 1}));
    // MIN/MAX do not: their RTL compares as IEEE does (−0 == +0), so the tie selects the
    // second operand in MIN (t < u ? t : u) and the first in MAX (t >= u ? t : u).
    r = nv("MIN o[TEX0], v[TEX0], c[1];", {-0.0, 0.0, 3, 2}, {0.0, -0.0, 2, 3});
    EXPECT_EQ(bits4(r[kOutTEX0]), u4(kZero, kNZero, 0x40000000u, 0x40000000u));
    r = nv("MAX o[TEX0], v[TEX0], c[1];", {-0.0, 0.0, 3, 2}, {0.0, -0.0, 2, 3});
    EXPECT_EQ(bits4(r[kOutTEX0]), u4(kNZero, kZero, 0x40400000u, 0x40400000u));
}

// 11. Relative addressing outside c[0..95] reads zero.
TEST(VertexProgramSpec, RelativeOutOfRangeReadsZero) {
    OneVertex v;
    v.knobs = knobsFor(VpArith::Binary32Rtz);
    for (int i = 0; i < kVpParams; ++i) v.params.set(i, {double(i + 1), 1, 2, 3});
    const std::string prog =
        "!!VP1.0\nMOV o[HPOS], v[OPOS];\nARL A0.x, v[TEX0].x;\nMOV o[TEX0], c[A0.x + 10];\n"
        "MOV o[TEX1], c[A0.x + 1];\nMOV o[TEX2], c[A0.x - 64];\nEND";
    v.attribs[8] = {90, 0, 0, 0};
    auto r = v.run(prog);
    EXPECT_EQ(r[kOutTEX0], (VpVec4{0, 0, 0, 0}));   // c[100]
    EXPECT_EQ(r[kOutTEX1], (VpVec4{92, 1, 2, 3}));  // c[91]
    EXPECT_EQ(r[kOutTEX2], (VpVec4{27, 1, 2, 3}));  // c[26]
    v.attribs[8] = {63, 0, 0, 0};
    EXPECT_EQ(v.run(prog)[kOutTEX2], (VpVec4{0, 0, 0, 0}));  // c[-1]
    v.attribs[8] = {-1, 0, 0, 0};
    r = v.run(prog);
    EXPECT_EQ(r[kOutTEX1], (VpVec4{1, 1, 2, 3}));  // c[0]
    v.attribs[8] = {-1e30, 0, 0, 0};               // far out of range, no overflow
    EXPECT_EQ(v.run(prog)[kOutTEX1], (VpVec4{0, 0, 0, 0}));
    v.attribs[8] = {std::numeric_limits<double>::quiet_NaN(), 0, 0, 0};
    EXPECT_EQ(v.run(prog)[kOutTEX1], (VpVec4{0, 0, 0, 0}));
}

// 12. Denormal inputs are zero.
TEST(VertexProgramSpec, DenormalInputIsZero) {
    const double den = fb(0x00400000u), nden = fb(0x80000001u);
    auto r = nv("ADD o[TEX0], v[TEX0], c[1];", {den, nden, den, 1}, {0, -0.0, -0.0, 0x1p-126});
    EXPECT_EQ(bits4(r[kOutTEX0]), u4(kZero, kNZero, kZero, 0x3F800000u));
    r = nv("ADD o[TEX0], v[TEX0], c[1];", {den, 1, 1, 1}, {0x1p-126, 0, 0, 0});
    EXPECT_EQ(b32(r[kOutTEX0][0]), 0x00800000u);  // denormal + FLT_MIN = FLT_MIN
    // Denormal results are flushed too: 2^-126 · 0.5.
    r = nv("MUL o[TEX0], v[TEX0], c[1];", {0x1p-126, -0x1p-126, 1, 1}, {0.5, 0.5, 1, 1});
    EXPECT_EQ(bits4(r[kOutTEX0]), u4(kZero, kNZero, kOne, kOne));
    // Binary64 (`exact`) keeps them.
    r = nv("MUL o[TEX0], v[TEX0], c[1];", {0x1p-126, 1, 1, 1}, {0.5, 1, 1, 1}, VpArith::Binary64);
    EXPECT_EQ(r[kOutTEX0][0], 0x1p-127);
}

// 13a. Three-instruction normalize and two-instruction cross product.
TEST(VertexProgramSpec, NormalizeAndCrossProductIdioms) {
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> u(-10.f, 10.f);
    for (int i = 0; i < 200; ++i) {
        const VpVec4 a{u(rng), u(rng), u(rng), 0}, b{u(rng), u(rng), u(rng), 0};
        const auto r =
            nv("DP3 R0.w, v[TEX0], v[TEX0];\nRSQ R0.w, R0.w;\nMUL o[TEX0].xyz, v[TEX0], R0.w;\n"
               "MUL R2, v[TEX0].zxyw, c[1].yzxw;\nMAD o[TEX1], v[TEX0].yzxw, c[1].zxyw, -R2;",
               a, b);
        const double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        for (size_t c = 0; c < 3; ++c) EXPECT_NEAR(r[kOutTEX0][c], a[c] / len, 4e-7) << i;
        const double cx[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                              a[0] * b[1] - a[1] * b[0]};
        for (size_t c = 0; c < 3; ++c) EXPECT_NEAR(r[kOutTEX1][c], cx[c], 1e-4) << i;
    }
    // Small integers: exact.
    const auto r =
        nv("MUL R2, v[TEX0].zxyw, c[1].yzxw;\n"
           "MAD o[TEX1], v[TEX0].yzxw, c[1].zxyw, -R2;",
           {1, 2, 3, 0}, {4, 5, 6, 0});
    EXPECT_EQ(r[kOutTEX1], (VpVec4{-3, 6, -3, 0}));
}

// 13b. EXP/LOG refinement macros (polynomials on EXP's fraction / LOG's mantissa) reach the
// spec's simulated accuracy (|err| < 3.77e-7 relative for exp2, < 1.79e-7 for log2) within a
// factor-three slack for our round-toward-zero ALU.
TEST(VertexProgramSpec, ExpLogRefinementMacros) {
    OneVertex v;
    v.knobs = knobsFor(VpArith::Binary32Rtz);
    // 2^f on [0,1): Taylor coefficients (ln2)^k/k!, k = 0..9, Horner from the top.
    double ck[10];
    const double ln2 = std::log(2.0);
    ck[0] = 1;
    for (int k = 1; k < 10; ++k) ck[k] = ck[k - 1] * ln2 / k;
    for (int k = 0; k < 10; ++k) v.params.set(10 + k, {ck[k], ck[k], ck[k], ck[k]});
    // log2(m) = (2/ln2)·atanh(t), t = (m−1)/(m+1): odd series coefficients.
    for (int k = 0; k < 8; ++k) {
        const double c = 2.0 / ln2 / (2 * k + 1);
        v.params.set(30 + k, {c, c, c, c});
    }
    v.params.set(40, {1, -1, 0, 0});
    const std::string prog =
        "!!VP1.0\nMOV o[HPOS], v[OPOS];\n"
        "EXP R0, v[TEX0].x;\n"  // R0.x = 2^floor, R0.y = fraction
        "MOV R1, c[19];\n"
        "MAD R1, R1, R0.y, c[18];\nMAD R1, R1, R0.y, c[17];\nMAD R1, R1, R0.y, c[16];\n"
        "MAD R1, R1, R0.y, c[15];\nMAD R1, R1, R0.y, c[14];\nMAD R1, R1, R0.y, c[13];\n"
        "MAD R1, R1, R0.y, c[12];\nMAD R1, R1, R0.y, c[11];\nMAD R1, R1, R0.y, c[10];\n"
        "MUL o[TEX0], R1, R0.x;\n"
        "LOG R2, v[TEX1].x;\n"        // R2.x = exponent, R2.y = mantissa in [1,2)
        "ADD R3.x, R2.y, c[40].y;\n"  // m − 1
        "ADD R3.y, R2.y, c[40].x;\n"  // m + 1
        "RCP R3.y, R3.y;\n"
        "MUL R3.x, R3.x, R3.y;\n"  // t
        "MUL R3.z, R3.x, R3.x;\n"  // t²
        "MOV R4, c[37];\n"
        "MAD R4, R4, R3.z, c[36];\nMAD R4, R4, R3.z, c[35];\nMAD R4, R4, R3.z, c[34];\n"
        "MAD R4, R4, R3.z, c[33];\nMAD R4, R4, R3.z, c[32];\nMAD R4, R4, R3.z, c[31];\n"
        "MAD R4, R4, R3.z, c[30];\n"
        "MAD o[TEX1], R4, R3.x, R2.x;\n"
        "END";
    VertexProgram p = VertexProgram::assemble(prog);
    VpRoutine r(p, v.params, v.matrices, v.knobs);
    std::mt19937 rng(1313);
    std::uniform_real_distribution<float> ue(-20.f, 20.f), um(1.f, 2.f);
    double worstE = 0, worstL = 0;
    for (int i = 0; i < 2000; ++i) {
        std::array<VpVec4, kVpAttribs> at{};
        const float x = ue(rng), m = um(rng);
        at[8] = {x, 0, 0, 0};
        at[9] = {m, 0, 0, 0};
        const auto o = r.runOne(at);
        worstE = std::max(worstE, std::fabs(o[kOutTEX0][0] / std::exp2(double(x)) - 1.0));
        worstL = std::max(worstL, std::fabs(o[kOutTEX1][0] - std::log2(double(m))));
    }
    EXPECT_LT(worstE, 3 * 3.77e-7);
    EXPECT_LT(worstL, 3 * 1.79e-7);
    std::printf("refined exp2 worst rel err %.3g, log2 worst abs err %.3g\n", worstE, worstL);
}

// 15. RCC and DPH (VP1.1).
TEST(VertexProgramSpec, RccAndDph) {
    EXPECT_EQ(b32(nv("RCC o[TEX0], v[TEX0].x;", {0, 0, 0, 0})[kOutTEX0][0]), 0x5F800000u);
    EXPECT_EQ(b32(nv("RCC o[TEX0], v[TEX0].x;", {0x1p100, 0, 0, 0})[kOutTEX0][0]), 0x1F800000u);
    EXPECT_EQ(b32(nv("RCC o[TEX0], v[TEX0].x;", {-0.0, 0, 0, 0})[kOutTEX0][0]), 0xDF800000u);
    EXPECT_EQ(b32(nv("RCC o[TEX0], v[TEX0].x;", {-0x1p100, 0, 0, 0})[kOutTEX0][0]), 0x9F800000u);
    EXPECT_EQ(b32(nv("RCC o[TEX0], v[TEX0].x;", {1, 0, 0, 0})[kOutTEX0][0]), kOne);
    EXPECT_EQ(b32(nv("RCC o[TEX0], v[TEX0].x;", {kInf, 0, 0, 0})[kOutTEX0][0]), 0x1F800000u);
    EXPECT_EQ(nv("DPH o[TEX0], v[TEX0], c[1];", {1, 2, 3, 9}, {1, 1, 1, 4})[kOutTEX0],
              (VpVec4{10, 10, 10, 10}));
    EXPECT_EQ(nv("SUB o[TEX0], v[TEX0], c[1];", {1, 2, 3, 9}, {1, 1, 1, 4})[kOutTEX0],
              (VpVec4{0, 1, 2, 5}));
    EXPECT_EQ(bits4(nv("ABS o[TEX0], v[TEX0];", {-0.0, -2, 3, fb(0xFFC00000u)})[kOutTEX0]),
              u4(kNZero, 0x40000000u, 0x40400000u, 0x7FC00000u));  // RTL: (t >= 0) ? t : -t
}

TEST(VertexProgramSpec, Approx22KnobTruncatesOneBit) {
    VertexKnobs k = knobsFor(VpArith::Binary32Rtz);
    k.rcp = VpRcp::Approx22;
    EXPECT_EQ(
        b32(nv("RCP o[TEX0], v[TEX0].x;", {3, 0, 0, 0}, {}, VpArith::Binary32Rtz, &k)[kOutTEX0][0]),
        0x3EAAAAAAu);
    EXPECT_EQ(
        b32(nv("RCP o[TEX0], v[TEX0].x;", {7, 0, 0, 0}, {}, VpArith::Binary32Rtz, &k)[kOutTEX0][0]),
        0x3E124924u);  // exact-RTZ 0x3E124924 has a clear last bit already
    EXPECT_EQ(
        b32(nv("RSQ o[TEX0], v[TEX0].x;", {2, 0, 0, 0}, {}, VpArith::Binary32Rtz, &k)[kOutTEX0][0]),
        0x3F3504F2u);
    EXPECT_EQ(
        b32(nv("RCP o[TEX0], v[TEX0].x;", {1, 0, 0, 0}, {}, VpArith::Binary32Rtz, &k)[kOutTEX0][0]),
        kOne);
}

// Weiler et al. 2002, Figures 5 and 6: put the ray parameter t (v[TEX1].x) into the
// texture-coordinate component selected by the index in v[TEX0].z.
TEST(VertexProgramPapers, WeilerComponentSelection) {
    const std::string fig5 =
        "!!VP1.0\n"
        "# c[8] = (1,2,3,0), c[9] = (0,1,2,0)\n"
        "MOV o[HPOS], v[OPOS];\n"
        "SLT R1, v[TEX0].z, c[8];\n"
        "SGE R2, v[TEX0].z, c[9];\n"
        "MUL R1, R1, R2;\n"
        "MUL o[TEX0].xyz, R1, v[TEX1].x;\n"
        "END\n";
    const std::string fig6 =
        "!!VP1.0\n"
        "# c[18..20] = unit vectors e0, e1, e2\n"
        "MOV o[HPOS], v[OPOS];\n"
        "ARL A0.x, v[TEX0].z;\n"
        "MOV R1, c[A0.x + 18];\n"
        "MUL o[TEX0].xyz, R1, v[TEX1].x;\n"
        "END\n";
    OneVertex v;
    v.knobs = knobsFor(VpArith::Binary32Rtz);
    v.params.set(8, {1, 2, 3, 0});
    v.params.set(9, {0, 1, 2, 0});
    v.params.set(18, {1, 0, 0, 0});
    v.params.set(19, {0, 1, 0, 0});
    v.params.set(20, {0, 0, 1, 0});
    for (int i = 0; i < 3; ++i) {
        v.attribs[8] = {0, 0, double(i), 0};
        v.attribs[9] = {0.625, 0, 0, 0};
        VpVec4 want{0, 0, 0, 1};
        want[size_t(i)] = 0.625;
        EXPECT_EQ(v.run(fig5)[kOutTEX0], want) << "Fig. 5, index " << i;
        EXPECT_EQ(v.run(fig6)[kOutTEX0], want) << "Fig. 6, index " << i;
    }
}

// Tracked matrices: c[] rows, MVP = P·M, and a program MVP transform vs the double product.
TEST(VertexProgramState, TrackedMatricesAndMvpTransform) {
    VpMatrixState m;
    m.modelview = {{{1, 2, 0, 4}, {0, 1, 0, -2}, {0.5, 0, 1, 0}, {0, 0, 0, 1}}};
    m.projection = {{{2, 0, 0, 0}, {0, 3, 0, 0}, {0, 0, -1, -0.2}, {0, 0, -1, 0}}};
    VpParameterState p;
    p.trackMatrix(0, VpMatrix::Mvp);
    p.trackMatrix(4, VpMatrix::Modelview, 0, VpMatrixTransform::Transpose);
    p.trackMatrix(8, VpMatrix::Modelview, 0, VpMatrixTransform::Inverse);
    p.updateTracked(m);
    const VpMat4 mvp = multiply(m.projection, m.modelview);
    for (size_t r = 0; r < 4; ++r) {
        EXPECT_EQ(p.get(int(r)), mvp[r]);
        for (size_t c = 0; c < 4; ++c) EXPECT_EQ(p.get(4 + int(r))[c], m.modelview[c][r]);
    }
    const VpMat4 id = multiply(m.modelview, inverse(m.modelview));
    for (size_t r = 0; r < 4; ++r)
        for (size_t c = 0; c < 4; ++c) EXPECT_NEAR(id[r][c], r == c ? 1.0 : 0.0, 1e-15);
    EXPECT_THROW(p.trackMatrix(6, VpMatrix::Mvp), InputError);

    const std::string prog =
        "!!VP1.0\nDP4 o[HPOS].x, c[0], v[OPOS];\nDP4 o[HPOS].y, c[1], v[OPOS];\n"
        "DP4 o[HPOS].z, c[2], v[OPOS];\nDP4 o[HPOS].w, c[3], v[OPOS];\nEND";
    VertexProgram vp = VertexProgram::assemble(prog);
    std::mt19937 rng(77);
    std::uniform_real_distribution<float> u(-50.f, 50.f);
    for (VpArith arith : {VpArith::Binary64, VpArith::Binary32Rtz}) {
        VpRoutine r(vp, p, m, knobsFor(arith));
        for (int i = 0; i < 500; ++i) {
            std::array<VpVec4, kVpAttribs> at{};
            at[0] = {u(rng), u(rng), u(rng), 1};
            const auto o = r.runOne(at);
            for (size_t row = 0; row < 4; ++row) {
                // Fixed-function reference: left-to-right binary64 dot product.
                double want = 0;
                double mag = 0;
                for (size_t c = 0; c < 4; ++c) {
                    want += mvp[row][c] * at[0][c];
                    mag += std::fabs(mvp[row][c] * at[0][c]);
                }
                if (arith == VpArith::Binary64) {
                    EXPECT_EQ(o[kOutHPOS][row], want);
                } else {  // binary32 RTZ: row entries rounded, 4 products + 3 sums truncated
                    EXPECT_LE(std::fabs(o[kOutHPOS][row] - want), mag * 9 * 0x1p-23);
                }
            }
        }
    }
}

// ARB programs: state bindings, env/local, arrays with relative addressing, EX2/LG2/POW,
// FLR/FRC, SWZ, XPD, MIN/MAX ties, and position invariance.
TEST(VertexProgramArb, BindingsAndInstructions) {
    VpMatrixState m;
    m.modelview = {{{1, 0, 0, 1}, {0, 2, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};
    m.projection = {{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 2}}};
    VpParameterState p;
    p.set(3, {5, 6, 7, 8});
    const std::string src =
        "!!ARBvp1.0\n"
        "ATTRIB pos = vertex.position;\n"
        "PARAM mvp[4] = { state.matrix.mvp };\n"
        "PARAM tbl[] = { {1,0,0,0}, {0,1,0,0}, {0,0,1,0}, program.env[3] };\n"
        "PARAM k = 2.5;\n"
        "PARAM loc = program.local[7];\n"
        "ADDRESS a;\n"
        "TEMP t, u;\n"
        "OUTPUT tc1 = result.texcoord[1];\n"
        "DP4 result.position.x, mvp[0], pos;\nDP4 result.position.y, mvp[1], pos;\n"
        "DP4 result.position.z, mvp[2], pos;\nDP4 result.position.w, mvp[3], pos;\n"
        "ARL a.x, vertex.texcoord[0].x;\n"
        "MOV result.texcoord[0], tbl[a.x + 1];\n"
        "SWZ tc1, vertex.texcoord[0], -1, 0, x, -y;\n"
        "EX2 t.x, k.x;\nLG2 t.y, vertex.texcoord[0].w;\nPOW t.z, k.x, vertex.texcoord[0].z;\n"
        "FRC t.w, -k;\n"
        "MOV result.texcoord[2], t;\n"
        "XPD result.texcoord[3].xyz, {1,2,3}, {4,5,6};\n"
        "FLR u, {-0.5, 1.5, -2, 2.25};\n"
        "MOV result.texcoord[4], u;\n"
        "MAX result.texcoord[5], loc, state.matrix.modelview.row[1];\n"
        "MOV result.color, state.matrix.projection.transpose.row[3];\n"
        "END\n";
    VertexProgram vp = VertexProgram::assemble(src);
    vp.setLocal(7, {-1, 3, 0, 0});
    // Parameters: 4 (relative array mvp? no: mvp is absolute) ...
    VpRoutine r(vp, p, m, knobsFor(VpArith::Binary32Rtz));
    EXPECT_EQ(r.arith(), VpArith::Binary32Rne);
    std::array<VpVec4, kVpAttribs> at{};
    at[0] = {1, 2, 3, 1};
    at[8] = {2, 3, 2, 8};
    const auto o = r.runOne(at);
    EXPECT_EQ(o[kOutHPOS], (VpVec4{2, 4, 3, 5}));
    EXPECT_EQ(o[kOutTEX0], (VpVec4{5, 6, 7, 8}));  // tbl[2 + 1] = program.env[3]
    EXPECT_EQ(o[kOutTEX0 + 1], (VpVec4{-1, 0, 2, -3}));
    EXPECT_NEAR(o[kOutTEX0 + 2][0], std::exp2(2.5), 1e-5);
    EXPECT_EQ(o[kOutTEX0 + 2][1], 3.0);
    EXPECT_NEAR(o[kOutTEX0 + 2][2], 6.25, 1e-5);
    EXPECT_EQ(o[kOutTEX0 + 2][3], 0.5);
    EXPECT_EQ(o[kOutTEX0 + 3], (VpVec4{-3, 6, -3, 1}));  // w untouched (XPD w undefined)
    EXPECT_EQ(o[kOutTEX0 + 4], (VpVec4{-1, 1, -2, 2}));
    EXPECT_EQ(o[kOutTEX0 + 5], (VpVec4{0, 3, 0, 0}));
    EXPECT_EQ(o[kOutCOL0], (VpVec4{0, 0, 0, 2}));  // row 3 of Pᵀ = column 3 of P
    // Out-of-array relative read gives zero (our choice for "undefined").
    at[8] = {3, 0, 0, 1};
    EXPECT_EQ(r.runOne(at)[kOutTEX0], (VpVec4{0, 0, 0, 0}));
}

// Every ARB instruction on exactly representable inputs (binary32 RNE, IEEE specials).
TEST(VertexProgramArb, InstructionTable) {
    struct Case {
        const char* body;  // writes result.texcoord[0] from a = vertex.texcoord[0], b = [1]
        VpVec4 want;
    };
    const VpVec4 a{-2, 3, 0.5, 4}, b{1, -1, 2, 0.25};
    const Case cases[] = {
        {"ABS r, a;", {2, 3, 0.5, 4}},
        {"ADD r, a, b;", {-1, 2, 2.5, 4.25}},
        {"SUB r, a, b;", {-3, 4, -1.5, 3.75}},
        {"MUL r, a, b;", {-2, -3, 1, 1}},
        {"MAD r, a, b, a;", {-4, 0, 1.5, 5}},
        {"DP3 r, a, b;", {-4, -4, -4, -4}},
        {"DP4 r, a, b;", {-3, -3, -3, -3}},
        {"DPH r, a, b;", {-3.75, -3.75, -3.75, -3.75}},
        {"DST r, a, b;", {1, -3, 0.5, 0.25}},
        {"MIN r, a, b;", {-2, -1, 0.5, 0.25}},
        {"MAX r, a, b;", {1, 3, 2, 4}},
        {"SLT r, a, b;", {1, 0, 1, 0}},
        {"SGE r, a, b;", {0, 1, 0, 1}},
        {"RCP r, a.w;", {0.25, 0.25, 0.25, 0.25}},
        {"RSQ r, a.w;", {0.5, 0.5, 0.5, 0.5}},
        {"RSQ r, -a.w;", {0.5, 0.5, 0.5, 0.5}},  // |x|
        {"EX2 r, a.x;", {0.25, 0.25, 0.25, 0.25}},
        {"LG2 r, a.w;", {2, 2, 2, 2}},
        {"POW r, a.w, b.w;", {std::sqrt(2.0), std::sqrt(2.0), std::sqrt(2.0), std::sqrt(2.0)}},
        {"EXP r, a.y;", {8, 0, 8, 1}},
        {"LOG r, a.x;", {1, 1, 1, 1}},
        {"LIT r, a.zyxw;", {1, 0.5, 81, 1}},
        {"FLR r, -a.zzzz;", {-1, -1, -1, -1}},
        {"FRC r, -a.zzzz;", {0.5, 0.5, 0.5, 0.5}},
        {"SWZ r, a, 0, -1, -w, z;", {0, -1, -4, 0.5}},
        {"XPD r.xyz, a, b;", {3 * 2 - 0.5 * -1, 0.5 * 1 - -2 * 2, -2 * -1 - 3 * 1, 1}},
        {"ARL ad.x, b.w; MOV r, arr[ad.x + 1];", {7, 8, 9, 10}},
        {"ARL ad.x, -b.w; MOV r, arr[ad.x + 1];", {5, 6, 7, 8}},
    };
    for (const Case& c : cases) {
        OneVertex v;
        v.attribs[8] = a;
        v.attribs[9] = b;
        const std::string src =
            std::string(
                "!!ARBvp1.0\nATTRIB a = vertex.texcoord[0];\nATTRIB b = "
                "vertex.texcoord[1];\nPARAM arr[2] = { {5,6,7,8}, {7,8,9,10} };\n"
                "ADDRESS ad;\nOUTPUT r = result.texcoord[0];\n") +
            c.body + "\nMOV result.position, a;\nEND";
        const auto o = v.run(src)[kOutTEX0];
        for (size_t k = 0; k < 4; ++k) {
            const std::string body = c.body;
            if (body.rfind("POW", 0) == 0 || body.rfind("LIT", 0) == 0) {  // approximations
                EXPECT_NEAR(o[k], c.want[k], 1e-6 * std::fabs(c.want[k])) << c.body;
            } else {
                EXPECT_EQ(o[k], c.want[k]) << c.body << " component " << k;
            }
        }
    }
    // LIT: 0^0 = 1 also with IEEE multiplication (0·LOG(0) would be NaN).
    OneVertex v;
    v.attribs[8] = {0.5, 0, 0, 0};
    EXPECT_EQ(v.run("!!ARBvp1.0\nLIT result.texcoord[0], vertex.texcoord[0];\n"
                    "MOV result.position, 0;\nEND")[kOutTEX0],
              (VpVec4{1, 0.5, 1, 1}));
    // EXP.z within 2^-11 · 2^floor(x) (ARB wording), for random x.
    std::mt19937 rng(31);
    std::uniform_real_distribution<float> u(-30.f, 30.f);
    for (int i = 0; i < 200; ++i) {
        v.attribs[8] = {u(rng), 0, 0, 0};
        const auto o = v.run(
            "!!ARBvp1.0\nEXP result.texcoord[0], vertex.texcoord[0].x;\n"
            "LOG result.texcoord[1], vertex.texcoord[0].x;\n"
            "MOV result.position, 0;\nEND");
        const double x = v.attribs[8][0];
        EXPECT_LT(std::fabs(o[kOutTEX0][2] - std::exp2(x)), 0x1p-11 * std::exp2(std::floor(x)));
        EXPECT_LT(std::fabs(o[kOutTEX1][2] - std::log2(std::fabs(x))), 0x1p-11);
        EXPECT_EQ(o[kOutTEX1][0], std::floor(std::log2(std::fabs(x))));
    }
    // The header must start at byte 0.
    EXPECT_THROW(VertexProgram::assemble("\n!!ARBvp1.0\nMOV result.position, 0;\nEND"), InputError);
}

TEST(VertexProgramArb, MinMaxTiesAndPositionInvariance) {
    OneVertex v;
    v.attribs[8] = {-0.0, 0.0, 1, 2};
    v.attribs[9] = {0.0, -0.0, 1, 1};
    auto o = v.run(
        "!!ARBvp1.0\nMAX result.texcoord[0], vertex.texcoord[0], vertex.texcoord[1];\n"
        "MIN result.texcoord[1], vertex.texcoord[0], vertex.texcoord[1];\nEND");
    // ARB: MAX = t > u ? t : u → second operand on ties; MIN = t > u ? u : t → first.
    EXPECT_EQ(bits4(o[kOutTEX0]), u4(kZero, kNZero, kOne, 0x40000000u));
    EXPECT_EQ(bits4(o[kOutTEX0 + 1]), u4(kNZero, kZero, kOne, kOne));
    // Position-invariant: HPOS = MVP · position, as DP4 rows in the program's ALU.
    v.matrices.projection = {{{2, 0, 0, 0}, {0, 2, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}};
    v.attribs[0] = {1, 2, 3, 1};
    o = v.run("!!ARBvp1.0\nOPTION ARB_position_invariant;\nMOV result.color, 1;\nEND");
    EXPECT_EQ(o[kOutHPOS], (VpVec4{2, 4, 3, 1}));
    EXPECT_EQ(o[kOutCOL0], (VpVec4{1, 1, 1, 1}));
    o = v.run("!!VP1.1\nOPTION NV_position_invariant;\nMOV o[COL0], v[OPOS];\nEND");
    EXPECT_EQ(o[kOutHPOS], (VpVec4{2, 4, 3, 1}));
}

TEST(VertexProgramArb, StateVectorsComeFromTheDevice) {
    const std::string src =
        "!!ARBvp1.0\nMOV result.position, vertex.position;\n"
        "MOV result.color, state.light[1].diffuse;\nMOV result.fogcoord, state.fog.params;\nEND";
    VertexProgram vp = VertexProgram::assemble(src);
    VpParameterState p;
    VpMatrixState m;
    VpStateVectors sv;
    sv["state.light[1].diffuse"] = {0.25, 0.5, 0.75, 1};
    EXPECT_THROW(VpRoutine(vp, p, m, VertexKnobs{}, sv), UnsupportedError);
    sv["state.fog.params"] = {1, 2, 3, 4};
    VpRoutine r(vp, p, m, VertexKnobs{}, sv);
    const auto o = r.runOne({});
    EXPECT_EQ(o[kOutCOL0], (VpVec4{0.25, 0.5, 0.75, 1}));
    EXPECT_EQ(o[kOutFOGC], (VpVec4{1, 2, 3, 4}));
}

TEST(VertexProgramNv, StateProgramWritesParameters) {
    const std::string src =
        "!!VSP1.0\nMOV c[5], v[0];\nMUL c[6].xy, v[0], c[1];\nADD R0, v[0], c[1];\n"
        "MOV c[7], R0.wzyx;\nEND";
    VertexProgram vp = VertexProgram::assemble(src);
    VpParameterState p;
    p.set(1, {2, 3, 4, 5});
    VpRoutine r(vp, p, VpMatrixState{}, knobsFor(VpArith::Binary32Rtz));
    const auto c = r.runStateProgram({1, 2, 3, 4});
    EXPECT_EQ(c[5], (VpVec4{1, 2, 3, 4}));
    EXPECT_EQ(c[6], (VpVec4{2, 6, 0, 0}));
    EXPECT_EQ(c[7], (VpVec4{9, 7, 5, 3}));
    p.applyStateProgramResult(vp.decoded().paramsWritten, c);
    EXPECT_EQ(p.get(6), (VpVec4{2, 6, 0, 0}));
    EXPECT_EQ(p.get(1), (VpVec4{2, 3, 4, 5}));
}

// A 40-instruction program mixing every NV 1.1 instruction (shared with the benchmark).
std::string mixedProgram() { return tetrast::test::kMixedVp40; }

TEST(VertexProgramBatch, BatchEqualsScalarBitForBit) {
    VertexProgram vp = VertexProgram::assemble(mixedProgram());
    EXPECT_EQ(vp.decoded().code.size(), 40u);
    VpParameterState p;
    std::mt19937 rng(4242);
    std::uniform_real_distribution<float> u(-4.f, 4.f);
    for (int i = 0; i < kVpParams; ++i) p.set(i, {u(rng), u(rng), u(rng), u(rng)});
    constexpr size_t kN = 1000;
    std::vector<double> data[kVpAttribs][4];
    VpRoutine::Input in;
    in.count = kN;
    for (size_t a = 0; a < size_t(kVpAttribs); ++a)
        for (size_t c = 0; c < 4; ++c) {
            data[a][c].resize(kN);
            for (size_t i = 0; i < kN; ++i) {
                // Mix in special values now and then.
                const uint32_t pick = static_cast<uint32_t>(rng() % 50);
                data[a][c][i] = pick == 0   ? 0.0
                                : pick == 1 ? -0.0
                                : pick == 2 ? kInf
                                : pick == 3 ? fb(0x00000123u)
                                            : double(u(rng));
            }
            in.attrib[a][c] = data[a][c].data();
        }
    for (VpArith arith : {VpArith::Binary32Rtz, VpArith::Binary32Rne, VpArith::Binary64}) {
        VpRoutine r(vp, p, VpMatrixState{}, knobsFor(arith));
        std::vector<double> res[kVpOutputs][4];
        VpRoutine::Output out;
        for (size_t o = 0; o < size_t(kVpOutputs); ++o)
            for (size_t c = 0; c < 4; ++c) {
                res[o][c].assign(kN, -1.0);
                out.out[o][c] = res[o][c].data();
            }
        r.runBatch(in, out, true);
        for (size_t i = 0; i < kN; ++i) {
            std::array<VpVec4, kVpAttribs> at{};
            for (size_t a = 0; a < size_t(kVpAttribs); ++a)
                for (size_t c = 0; c < 4; ++c) at[a][c] = data[a][c][i];
            const auto one = r.runOne(at);
            for (size_t o = 0; o < size_t(kVpOutputs); ++o)
                for (size_t c = 0; c < 4; ++c)
                    ASSERT_EQ(raster::f64Bits(res[o][c][i]), raster::f64Bits(one[o][c]))
                        << "vertex " << i << " output " << outputName(int(o)) << "." << c;
        }
    }
}

// Results never depend on the thread count.
TEST(VertexProgramBatch, ThreadCountDoesNotChangeResults) {
    VertexProgram vp = VertexProgram::assemble(mixedProgram());
    VpParameterState p;
    std::mt19937 rng(99);
    std::uniform_real_distribution<float> u(-3.f, 3.f);
    for (int i = 0; i < kVpParams; ++i) p.set(i, {u(rng), u(rng), u(rng), u(rng)});
    constexpr size_t kN = 20000;
    std::vector<double> data[kVpAttribs][4];
    VpRoutine::Input in;
    in.count = kN;
    for (size_t a = 0; a < size_t(kVpAttribs); ++a)
        for (size_t c = 0; c < 4; ++c) {
            data[a][c].resize(kN);
            for (auto& x : data[a][c]) x = u(rng);
            in.attrib[a][c] = data[a][c].data();
        }
    VpRoutine r(vp, p, VpMatrixState{}, knobsFor(VpArith::Binary32Rtz));
    auto runWith = [&](int threads) {
        setThreadCount(threads);
        std::vector<double> res(size_t(kVpOutputs) * 4 * kN);
        VpRoutine::Output out;
        for (size_t o = 0; o < size_t(kVpOutputs); ++o)
            for (size_t c = 0; c < 4; ++c) out.out[o][c] = res.data() + (o * 4 + c) * kN;
        r.runBatch(in, out, true);
        return res;
    };
    const auto one = runWith(1);
    const auto two = runWith(2);
    const auto four = runWith(4);
    setThreadCount(0);
    EXPECT_EQ(std::memcmp(one.data(), two.data(), one.size() * sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(one.data(), four.data(), one.size() * sizeof(double)), 0);
}

// MUL/ADD/MAD/DP4 in the gf3 ALU against the independent exact-integer model, with the NV
// rules (FTZ in and out, 0·x = +0, NaN → +NaN) applied around it: > 10^6 operations.
namespace tm = tetrast::testmodel;
float nvIn(float x) {
    return (f32Bits(x) & 0x7F800000u) == 0 ? f32FromBits(f32Bits(x) & 0x80000000u) : x;
}
float nvOut(float x) {
    if (tm::nan(x)) return f32FromBits(0x7FC00000u);
    return nvIn(x);
}
float nvMul(float a, float b) {
    a = nvIn(a);
    b = nvIn(b);
    if (tm::zero(a) || tm::zero(b)) return 0.0f;
    return nvOut(tm::mul(a, b, tm::Mode::Rtz));
}
float nvAdd(float a, float b) { return nvOut(tm::add(nvIn(a), nvIn(b), tm::Mode::Rtz)); }

TEST(VertexProgramBatch, Gf3ArithmeticMatchesExactModel) {
    VertexProgram vp = VertexProgram::assemble(
        "!!VP1.0\nMOV o[HPOS], v[OPOS];\nMOV R0, v[TEX0];\nMOV R1, v[TEX1];\n"
        "MOV R2, v[TEX2];\nMUL o[TEX0], R0, R1;\nADD o[TEX1], R0, R1;\n"
        "MAD o[TEX2], R0, R1, R2;\nDP4 o[TEX3], R0, R1;\nEND");
    VpRoutine r(vp, VpParameterState{}, VpMatrixState{}, knobsFor(VpArith::Binary32Rtz));
    constexpr size_t kN = 1 << 17;
    std::mt19937_64 rng(0xD0D0);
    std::vector<double> v[3][4];
    VpRoutine::Input in;
    in.count = kN;
    for (size_t a = 0; a < 3; ++a)
        for (size_t c = 0; c < 4; ++c) {
            v[a][c].resize(kN);
            for (size_t i = 0; i < kN; ++i) {
                const uint32_t kind = static_cast<uint32_t>(rng() % 8);
                const uint32_t bits = static_cast<uint32_t>(rng());
                uint32_t b = kind < 3   ? bits
                             : kind < 6 ? ((bits & 0x807FFFFFu) | ((118u + bits % 20u) << 23))
                             : kind < 7 ? (bits & 0x807FFFFFu)
                                        : std::array<uint32_t, 6>{
                                              0,           0x80000000u, 0x7F800000u,
                                              0xFF800000u, 0x7FC00000u, 0x3F800000u}[bits % 6];
                // Opposite-sign near-equal pairs for cancellation.
                if (a == 1 && kind == 5)
                    b = f32Bits(static_cast<float>(v[0][c][i])) ^ 0x80000000u ^ (bits & 0xFu);
                v[a][c][i] = static_cast<double>(f32FromBits(b));
            }
            in.attrib[8 + a][c] = v[a][c].data();
        }
    std::vector<double> o[4][4];
    VpRoutine::Output out;
    for (size_t k = 0; k < 4; ++k)
        for (size_t c = 0; c < 4; ++c) {
            o[k][c].resize(kN);
            out.out[kOutTEX0 + k][c] = o[k][c].data();
        }
    r.runBatch(in, out);
    size_t checked = 0;
    auto same = [&](double got, float want) {
        ++checked;
        return f32Bits(static_cast<float>(got)) == f32Bits(want);
    };
    for (size_t i = 0; i < kN; ++i) {
        float x[4], y[4], z[4];
        for (size_t c = 0; c < 4; ++c) {
            x[c] = static_cast<float>(v[0][c][i]);
            y[c] = static_cast<float>(v[1][c][i]);
            z[c] = static_cast<float>(v[2][c][i]);
        }
        for (size_t c = 0; c < 4; ++c) {
            ASSERT_TRUE(same(o[0][c][i], nvMul(x[c], y[c]))) << i;
            ASSERT_TRUE(same(o[1][c][i], nvAdd(x[c], y[c]))) << i;
            ASSERT_TRUE(same(o[2][c][i], nvAdd(nvMul(x[c], y[c]), z[c]))) << i;
        }
        float d = nvMul(x[0], y[0]);
        for (size_t c = 1; c < 4; ++c) d = nvAdd(d, nvMul(x[c], y[c]));
        ASSERT_TRUE(same(o[3][0][i], d)) << i;
    }
    EXPECT_GE(checked, 1'000'000u);
}

// The Device draws with a program bound: a program MVP transform (TrackMatrixNV c[0..3] =
// MVP) equals the fixed-function vertex path bit for bit in `exact` and within the rounding
// of both paths in gf3 (fixed function binary32 nearest, the program round-toward-zero).
TEST(VertexProgramDevice, ProgramMvpMatchesFixedFunction) {
    std::mt19937 rng(2002);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    VpMatrixState m;
    for (size_t r = 0; r < 3; ++r)
        for (size_t c = 0; c < 4; ++c) m.modelview[r][c] = u(rng) + (r == c ? 2.0 : 0.0);
    m.modelview[2][3] -= 6.0;  // in front of the camera
    m.projection = {{{1.3, 0.1, 0.05, 0}, {0, 1.7, 0.1, 0}, {0, 0, -1.2, -2.2}, {0, 0, -1, 0}}};
    const VpMat4 mvp = m.mvp();
    glm::dmat4 g(1.0);
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) g[c][r] = mvp[size_t(r)][size_t(c)];
    VpParameterState params;
    params.trackMatrix(0, VpMatrix::Mvp);
    params.updateTracked(m);
    VertexProgram prog = VertexProgram::assemble(
        "!!VP1.0\nDP4 o[HPOS].x, c[0], v[OPOS];\nDP4 o[HPOS].y, c[1], v[OPOS];\n"
        "DP4 o[HPOS].z, c[2], v[OPOS];\nDP4 o[HPOS].w, c[3], v[OPOS];\n"
        "MOV o[COL0], v[COL0];\nMOV o[COL1], v[COL1];\nMOV o[FOGC], v[FOGC];\n"
        "MOV o[TEX0], v[TEX0];\nEND");

    // Stage level, on random vertices.
    constexpr size_t kN = 2000;
    std::vector<double> pos[4];
    VertexStageInput in;
    in.count = kN;
    for (size_t c = 0; c < 4; ++c) {
        pos[c].resize(kN);
        for (auto& x : pos[c]) x = c == 3 ? 1.0 : double(float(u(rng) * 3));
        in.attrib[0][c] = pos[c].data();
    }
    in.current[3] = {1, 1, 1, 1};
    for (const Profile& profile : {Profile::exact(), Profile::gf3()}) {
        FixedFunctionVertexStage ff(g, profile.ff.transform);
        VertexProgramStage vps(VpRoutine(prog, params, m, profile.vp));
        EXPECT_EQ(vps.outputsWritten() & 1u, 1u);
        std::vector<double> a[4], b[4];
        VertexStageOutput oa, ob;
        for (size_t c = 0; c < 4; ++c) {
            a[c].resize(kN);
            b[c].resize(kN);
            oa.out[kOutHpos][c] = a[c].data();
            ob.out[kOutHpos][c] = b[c].data();
        }
        ff.run(in, oa);
        vps.run(in, ob);
        const bool exact = profile.vp.nvArith == VpArith::Binary64;
        for (size_t i = 0; i < kN; ++i)
            for (size_t c = 0; c < 4; ++c) {
                if (exact) {
                    ASSERT_EQ(raster::f64Bits(a[c][i]), raster::f64Bits(b[c][i])) << i;
                } else {
                    double mag = 0;
                    for (size_t k = 0; k < 4; ++k) mag += std::fabs(mvp[c][k] * pos[k][i]);
                    ASSERT_LE(std::fabs(a[c][i] - b[c][i]), mag * 16 * 0x1p-23) << i;
                }
            }
    }

    // Position-invariant programs reproduce the fixed-function HPOS bit for bit in every
    // profile (they take it from the device's fixed-function transform).
    for (const char* src : {"!!VP1.1\nOPTION NV_position_invariant;\nMOV o[COL0], v[COL0];\nEND",
                            "!!ARBvp1.0\nOPTION ARB_position_invariant;\n"
                            "MOV result.color, vertex.color;\nEND"}) {
        VertexProgram pi = VertexProgram::assemble(src);
        for (const Profile& profile : {Profile::gf3(), Profile::exact()}) {
            FixedFunctionVertexStage ff(g, profile.ff.transform);
            VertexProgramStage vps(VpRoutine(pi, params, m, profile.vp), profile.ff.transform);
            std::vector<double> a[4], b[4];
            VertexStageOutput oa, ob;
            for (size_t c = 0; c < 4; ++c) {
                a[c].resize(kN);
                b[c].resize(kN);
                oa.out[kOutHpos][c] = a[c].data();
                ob.out[kOutHpos][c] = b[c].data();
            }
            ff.run(in, oa);
            vps.run(in, ob);
            for (size_t c = 0; c < 4; ++c)
                for (size_t i = 0; i < kN; ++i)
                    ASSERT_EQ(raster::f64Bits(a[c][i]), raster::f64Bits(b[c][i])) << src;
        }
    }

    // Whole draws in `exact`: identical framebuffers.
    std::vector<float> vpos, vcol;
    std::vector<uint32_t> idx;
    for (int t = 0; t < 40; ++t) {
        for (int k = 0; k < 3; ++k) {
            vpos.insert(vpos.end(), {float(u(rng) * 2), float(u(rng) * 2), float(u(rng)), 1.f});
            vcol.insert(vcol.end(), {float(0.5 + 0.5 * u(rng)), float(0.5 + 0.5 * u(rng)),
                                     float(0.5 + 0.5 * u(rng)), 1.f});
            idx.push_back(uint32_t(idx.size()));
        }
    }
    VertexArrays va;
    va.count = vpos.size() / 4;
    va.set(kAttribPosition, vpos.data(), 4);
    va.set(kAttribColor0, vcol.data(), 4);
    auto setup = [&](Device& dev, bool program) {
        dev.resize(48, 40);
        dev.clear({0, 0, 0, 0});
        dev.setMvp(g);
        if (program)
            dev.setVertexStage(
                std::make_shared<VertexProgramStage>(VpRoutine(prog, params, m, dev.profile().vp)));
        const DrawStats st = dev.draw(va, idx);
        EXPECT_GT(st.fragments, 100u);
    };
    Device ffDev(Profile::exact()), vpDev(Profile::exact());
    setup(ffDev, false);
    setup(vpDev, true);
    EXPECT_TRUE(ffDev.framebuffer() == vpDev.framebuffer());
    // gf3: the two paths round differently; the images agree except at a few edge pixels.
    Device ffGf3(Profile::gf3()), vpGf3(Profile::gf3());
    setup(ffGf3, false);
    setup(vpGf3, true);
    int differ = 0;
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 48; ++x)
            for (int k = 0; k < 4; ++k)
                if (ffGf3.framebuffer().rgba8(x, y)[k] != vpGf3.framebuffer().rgba8(x, y)[k]) {
                    ++differ;
                    break;
                }
    EXPECT_LT(differ, 48 * 40 / 50) << differ << " pixels differ";
}

// The interpreter computes componentwise instructions (MOV ABS ADD SUB MUL MAD MIN MAX SLT
// SGE, and ARB's FLR FRC) only on the components of the write mask. Differential test: random NV
// programs with random masks, swizzles and negations vs the same programs where every such
// instruction computes all four components into R11 and a masked MOV (a bit copy) stores
// them; on 200 random vertices the outputs are bit-identical, in every arithmetic.
TEST(VertexProgram, MaskedComponentwiseEqualsFullComputationThenMaskedMove) {
    std::mt19937 rng(20261213);
    // NV_vertex_program 1.1 (FLR and FRC are ARB-only; they share this code path)
    const char* ops[] = {"MOV", "ABS", "ADD", "MUL", "MAD", "MIN", "MAX", "SLT",
                         "SGE", "SUB", "DPH", "DP3", "DP4", "RCP", "RSQ"};
    const int nsrc[] = {1, 1, 2, 2, 3, 2, 2, 2, 2, 2, 2, 2, 2, 1, 1};
    const char* comps = "xyzw";
    auto pick = [&](int n) { return int(rng() % uint32_t(n)); };
    // NV programs read at most one v[] and one c[] register per instruction: vi, ci. Scalar
    // ops (RCP, RSQ: op >= 13) read one component. (ostringstream: GCC 12's -Wrestrict
    // misfires on chains of std::string +.)
    auto src = [&](std::ostringstream& o, int vi, int ci, bool scalar) {
        if (pick(4) == 0) o << '-';
        const int f = pick(3);
        if (f == 0)
            o << "v[" << vi << ']';
        else if (f == 1)
            o << 'R' << pick(6);
        else
            o << "c[" << ci << ']';
        if (scalar) {
            o << '.' << comps[pick(4)];
        } else if (pick(2)) {
            o << '.';
            for (int c = 0; c < 4; ++c) o << comps[pick(4)];
        }
    };
    int checked = 0;
    for (int prog = 0; prog < 40; ++prog) {
        std::ostringstream a, b;
        a << "!!VP1.1\n";
        b << "!!VP1.1\n";
        for (int t = 0; t < 6; ++t) {  // every temp defined before use
            a << "MOV R" << t << ", v[" << t % 4 << "].wzyx;\n";
            b << "MOV R" << t << ", v[" << t % 4 << "].wzyx;\n";
        }
        for (int i = 0; i < 24; ++i) {
            const int op = pick(15);
            std::ostringstream dst, args;
            dst << 'R' << pick(6);
            const int bits = 1 + pick(15);
            if (bits != 15) {
                dst << '.';
                for (int c = 0; c < 4; ++c)
                    if ((bits >> c) & 1) dst << comps[c];
            }
            const int vi = pick(4), ci = pick(4);
            for (int k = 0; k < nsrc[op]; ++k) {
                args << ", ";
                src(args, vi, ci, op >= 13);
            }
            a << ops[op] << ' ' << dst.str() << args.str() << ";\n";
            b << ops[op] << " R11" << args.str() << ";\nMOV " << dst.str() << ", R11;\n";
        }
        for (int t = 0; t < 4; ++t) {
            a << "MOV o[TEX" << t << "], R" << t << ";\n";
            b << "MOV o[TEX" << t << "], R" << t << ";\n";
        }
        a << "MOV o[HPOS], R4;\nMOV o[COL0], R5;\nEND\n";
        b << "MOV o[HPOS], R4;\nMOV o[COL0], R5;\nEND\n";
        const VertexProgram pa = VertexProgram::assemble(a.str()),
                            pb = VertexProgram::assemble(b.str());
        VpParameterState params;
        for (int i = 0; i < 4; ++i)
            params.set(i, {double(float(std::ldexp(double(int(rng() % 2001) - 1000), -7))),
                           double(float(std::ldexp(double(int(rng() % 2001) - 1000), -9))),
                           -1.5 + i, 0.375 * i});
        constexpr size_t kN = 200;
        std::vector<double> attr[4][4];
        VpRoutine::Input in;
        in.count = kN;
        for (size_t v = 0; v < 4; ++v)
            for (size_t c = 0; c < 4; ++c) {
                attr[v][c].resize(kN);
                for (auto& x : attr[v][c])
                    x = double(float(std::ldexp(double(int(rng() % 20001) - 10000), -pick(12))));
                in.attrib[v][c] = attr[v][c].data();
            }
        for (const VpArith arith :
             {VpArith::Binary32Rtz, VpArith::Binary32Rne, VpArith::Binary64}) {
            const VpRoutine ra(pa, params, {}, knobsFor(arith)),
                rb(pb, params, {}, knobsFor(arith));
            std::vector<double> oa[6][4], ob[6][4];
            VpRoutine::Output outA, outB;
            const int outs[6] = {kOutHPOS,     kOutCOL0,     kOutTEX0,
                                 kOutTEX0 + 1, kOutTEX0 + 2, kOutTEX0 + 3};
            for (size_t o = 0; o < 6; ++o)
                for (size_t c = 0; c < 4; ++c) {
                    oa[o][c].assign(kN, 0.0);
                    ob[o][c].assign(kN, 0.0);
                    outA.out[size_t(outs[o])][c] = oa[o][c].data();
                    outB.out[size_t(outs[o])][c] = ob[o][c].data();
                }
            ra.runBatch(in, outA, false);
            rb.runBatch(in, outB, false);
            for (size_t o = 0; o < 6; ++o)
                for (size_t c = 0; c < 4; ++c)
                    for (size_t v = 0; v < kN; ++v) {
                        ++checked;
                        ASSERT_EQ(std::memcmp(&oa[o][c][v], &ob[o][c][v], sizeof(double)), 0)
                            << "program " << prog << " output " << o << "." << comps[c]
                            << " vertex " << v << ": " << oa[o][c][v] << " vs " << ob[o][c][v]
                            << "\n"
                            << a.str();
                    }
        }
    }
    EXPECT_EQ(checked, 40 * 3 * 6 * 4 * 200);
}

}  // namespace
}  // namespace tetrast::pipeline
