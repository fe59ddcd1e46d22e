// ARB_fragment_program where the spec leaves the arithmetic open (docs/spec-choices.md):
//  - fp.mad: how MAD and DP3/DP4/DPH combine products and sums — `separate` (every product and
//    sum rounded into the register format, as the spec's pseudo-code reads with register
//    arithmetic; the default), `fused` (each multiply-add rounded once: MAD, and the dot
//    products as MUL then MADs), `wide` (the whole expression in binary64, rounded once);
//  - fp.frc: FRC's result is in [0, 1) as the spec states (`below_one`: a value that would
//    round to 1.0 gives the largest register value below 1; the default) or the rounded
//    x − floor(x) (`rounded`, may be 1.0).
// Expected values: hand-derived bit patterns and an exact integer model of binary32
// (tests/raster/exact_f32_model.h plus an exact fused multiply-add written here).
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "pipeline/fp_test_util.h"
#include "pipeline/profile.h"
#include "raster/exact_f32_model.h"

namespace tetrast::pipeline {
namespace {

using namespace fptest;
namespace tm = tetrast::testmodel;

// ---- exact model: binary32 register format (no denormals), round to nearest even ----------
float flush(float x) {
    return (tm::bitsOf(x) & 0x7F800000u) == 0 ? tm::fromBits(tm::bitsOf(x) & 0x80000000u) : x;
}
float mulR(float a, float b) { return flush(tm::mul(a, b, tm::Mode::Rne)); }
float addR(float a, float b) { return flush(tm::add(a, b, tm::Mode::Rne)); }
// a·b + c rounded once, for normal non-zero a, b, c (exact integer sum of the 48-bit product
// and c, the smaller one reduced to a sticky bit when it lies far below the other).
float fmaR(float a, float b, float c) {
    uint64_t ma, mb, mc;
    int ea, eb, ec;
    tm::split(a, ma, ea);
    tm::split(b, mb, eb);
    tm::split(c, mc, ec);
    tm::i128 vp = static_cast<tm::i128>(ma * mb), vc = static_cast<tm::i128>(mc);
    if (tm::neg(a) != tm::neg(b)) vp = -vp;
    if (tm::neg(c)) vc = -vc;
    int ep = ea + eb;
    if (ep < ec) {
        std::swap(vp, vc);
        std::swap(ep, ec);
    }
    // vp · 2^ep is the operand with the larger exponent now.
    tm::i128 sum;
    int e;
    if (ep - ec <= 60) {
        sum = vp * (static_cast<tm::i128>(1) << (ep - ec)) + vc;
        e = ec;
    } else {
        sum = vp * (static_cast<tm::i128>(1) << 70) + (vc < 0 ? -1 : 1);
        e = ep - 70;
    }
    if (sum == 0) return 0.0f;
    const bool s = sum < 0;
    return flush(tm::round(s, static_cast<tm::u128>(s ? -sum : sum), e, tm::Mode::Rne));
}

FragmentKnobs knobsWith(FpArith a, FpMad mad, FpFrc frc = FpFrc::BelowOne) {
    FragmentKnobs k = knobs(a);
    k.mad = mad;
    k.frc = frc;
    return k;
}

std::vector<Vec4> runProgram(const std::string& body, const FragmentKnobs& k,
                             const std::vector<Vec4>& a, const std::vector<Vec4>& b = {},
                             const std::vector<Vec4>& c = {}) {
    const std::string src =
        "!!ARBfp1.0\nTEMP r;\nATTRIB a = fragment.texcoord[0];\nATTRIB b = fragment.texcoord[1];\n"
        "ATTRIB c = fragment.texcoord[2];\n" +
        body + "\nMOV result.color, r;\nEND";
    const FragmentProgramStage stage(FragmentProgram::assemble(src, "spec.fp"), FpEnvironment{}, k);
    return runLanes(stage, a, b, c).color;
}

uint32_t b32(double x) { return tm::bitsOf(static_cast<float>(x)); }
double f(uint32_t bits) { return static_cast<double>(tm::fromBits(bits)); }

TEST(FpSpecChoices, MadSeparateFusedWideOnBitPatterns) {
    // A: a·b = 1 + 2^-11 + 2^-24 exactly; c = −1.  Rounding the product first loses 2^-24
    // (a tie, to even): separate 2^-11; fused and wide 2^-11 + 2^-24.
    // B: a·b = 2^-24 (1 − 2^-36), c = 1 + 2^-23: the exact sum lies just below the binary32
    // tie 1 + 2^-23 + 2^-24; fused rounds down (0x3F800001); binary64 first rounds onto the
    // tie, which then goes to even (0x3F800002), and so does the rounded product.
    const double a1 = 1 + 0x1p-12, a2 = 0x1p-12 * (1 + 0x1p-18), b2 = 0x1p-12 * (1 - 0x1p-18);
    const std::vector<Vec4> a = {{a1, a2, 0, 0}}, b = {{a1, b2, 0, 0}},
                            c = {{-1, 1 + 0x1p-23, 0, 0}};
    struct Case {
        FpMad mad;
        uint32_t x, y;
    };
    for (const Case& k : {Case{FpMad::Separate, 0x3A000000u, 0x3F800002u},
                          Case{FpMad::Fused, 0x3A000400u, 0x3F800001u},
                          Case{FpMad::Wide, 0x3A000400u, 0x3F800002u}}) {
        const Vec4 r =
            runProgram("MAD r, a, b, c;", knobsWith(FpArith::Binary32, k.mad), a, b, c)[0];
        EXPECT_EQ(b32(r[0]), k.x) << int(k.mad);
        EXPECT_EQ(b32(r[1]), k.y) << int(k.mad);
    }
    // The profiles' default is separate.
    for (const Profile& p : {Profile::gf3(), Profile::nv3x(), Profile::nv40(), Profile::exact()})
        EXPECT_EQ(p.knob("fp.mad"), "separate") << p.name;
}

TEST(FpSpecChoices, MadAndDotProductsMatchTheExactModel) {
    std::mt19937 rng(0xFADu);
    auto rnd = [&] {  // normal binary32 values of both signs, exponents −20..20
        const uint32_t e = 107u + uint32_t(rng()) % 41u, m = uint32_t(rng()) & 0x7FFFFFu,
                       s = (uint32_t(rng()) & 1u) << 31;
        return f(s | (e << 23) | m);
    };
    std::vector<Vec4> a(2048), b(2048), c(2048);
    for (size_t i = 0; i < a.size(); ++i) {
        a[i] = {rnd(), rnd(), rnd(), rnd()};
        b[i] = {rnd(), rnd(), rnd(), rnd()};
        c[i] = {rnd(), rnd(), rnd(), rnd()};
        if (i % 4 == 0) c[i][0] = -static_cast<double>(static_cast<float>(a[i][0] * b[i][0]));
    }
    const auto sep =
        runProgram("MAD r, a, b, c;", knobsWith(FpArith::Binary32, FpMad::Separate), a, b, c);
    const auto fus =
        runProgram("MAD r, a, b, c;", knobsWith(FpArith::Binary32, FpMad::Fused), a, b, c);
    const auto dsep = runProgram("DP4 r.x, a, b;\nDP3 r.y, a, b;\nDPH r.z, a, c;",
                                 knobsWith(FpArith::Binary32, FpMad::Separate), a, b, c);
    const auto dfus = runProgram("DP4 r.x, a, b;\nDP3 r.y, a, b;\nDPH r.z, a, c;",
                                 knobsWith(FpArith::Binary32, FpMad::Fused), a, b, c);
    int separateDiffersFromFused = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        float x[4], y[4], z[4];
        for (size_t k = 0; k < 4; ++k) {
            x[k] = static_cast<float>(a[i][k]);
            y[k] = static_cast<float>(b[i][k]);
            z[k] = static_cast<float>(c[i][k]);
        }
        for (size_t k = 0; k < 4; ++k) {
            ASSERT_EQ(b32(sep[i][k]), tm::bitsOf(addR(mulR(x[k], y[k]), z[k]))) << i;
            ASSERT_EQ(b32(fus[i][k]), tm::bitsOf(fmaR(x[k], y[k], z[k]))) << i;
            separateDiffersFromFused += b32(sep[i][k]) != b32(fus[i][k]);
        }
        float s3 = addR(addR(mulR(x[0], y[0]), mulR(x[1], y[1])), mulR(x[2], y[2]));
        float f3 = fmaR(x[2], y[2], fmaR(x[1], y[1], mulR(x[0], y[0])));
        ASSERT_EQ(b32(dsep[i][1]), tm::bitsOf(s3)) << i;
        ASSERT_EQ(b32(dfus[i][1]), tm::bitsOf(f3)) << i;
        ASSERT_EQ(b32(dsep[i][0]), tm::bitsOf(addR(s3, mulR(x[3], y[3])))) << i;
        ASSERT_EQ(b32(dfus[i][0]), tm::bitsOf(fmaR(x[3], y[3], f3))) << i;
        float sh = addR(addR(addR(mulR(x[0], z[0]), mulR(x[1], z[1])), mulR(x[2], z[2])), z[3]);
        ASSERT_EQ(b32(dsep[i][2]), tm::bitsOf(sh)) << i;
    }
    EXPECT_GT(separateDiffersFromFused, 100);  // the cases do tell the modes apart
}

TEST(FpSpecChoices, FrcStaysBelowOne) {
    // FRC(−2^-30) = 1 − 2^-30: the largest register value below 1 in each format.
    struct Case {
        FpArith arith;
        double x;
        double below;
    };
    for (const Case& k : {Case{FpArith::Binary32, -0x1p-30, 1 - 0x1p-24},
                          Case{FpArith::Fp24, -0x1p-30, 1 - 0x1p-17},
                          Case{FpArith::Binary16, -0x1p-12, 1 - 0x1p-11},
                          Case{FpArith::Binary64, -0x1p-60, 1 - 0x1p-53}}) {
        SCOPED_TRACE(fpArithName(k.arith));
        const std::vector<Vec4> in = {{k.x, 2.75, -0.25, -3.0}};
        const Vec4 r = runProgram("FRC r, a;", knobsWith(k.arith, FpMad::Separate), in)[0];
        EXPECT_EQ(r[0], k.below);
        EXPECT_EQ(quantize(k.arith, k.below), k.below);  // representable
        EXPECT_EQ(r[1], 0.75);
        EXPECT_EQ(r[2], 0.75);
        EXPECT_EQ(r[3], 0.0);
        const Vec4 raw =
            runProgram("FRC r, a;", knobsWith(k.arith, FpMad::Separate, FpFrc::Rounded), in)[0];
        EXPECT_EQ(raw[0], 1.0);
    }
    EXPECT_EQ(raster::encodeFp24(1 - 0x1p-17), 0x3EFFFFu);
    EXPECT_EQ(raster::encodeHalf(1 - 0x1p-11), 0x3BFFu);
    EXPECT_EQ(Profile::gf3().knob("fp.frc"), "below_one");
}

}  // namespace
}  // namespace tetrast::pipeline
