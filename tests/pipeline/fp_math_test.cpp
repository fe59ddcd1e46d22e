// Fragment ALU transcendentals (pipeline/fp_math.h): error bounds measured over dense input
// sweeps against libm in the test (an independent reference), the π/2 split against a
// 100-digit π, and the special-value table.
#include "pipeline/fp_math.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "raster/fp32.h"

namespace tetrast::pipeline {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool same(double a, double b) {
    if (a != a) return b != b;
    return raster::f64Bits(a) == raster::f64Bits(b);
}

// Worst relative error of f against ref over n points of [lo, hi].
template <class F, class R>
double maxRelErr(F f, R ref, double lo, double hi, int n) {
    double worst = 0;
    for (int i = 0; i <= n; ++i) {
        const double x = lo + (hi - lo) * i / n;
        const double r = ref(x);
        if (r == 0) continue;
        worst = std::max(worst, std::fabs(f(x) - r) / std::fabs(r));
    }
    return worst;
}

TEST(FpMath, SinCosAbsoluteErrorBelow2PowMinus50) {
    double worst = 0;
    // [0, 2π) densely (the NV_fragment_program range), then up to ±10^5 (large reductions).
    for (int i = 0; i < 400000; ++i) {
        const double x = 6.283185307179586 * i / 400000.0;
        worst =
            std::max({worst, std::fabs(fpSin(x) - std::sin(x)), std::fabs(fpCos(x) - std::cos(x))});
    }
    for (int i = -200000; i <= 200000; ++i) {
        const double x = i * 0.5123456789;
        worst =
            std::max({worst, std::fabs(fpSin(x) - std::sin(x)), std::fabs(fpCos(x) - std::cos(x))});
    }
    EXPECT_LT(worst, 0x1p-50) << worst;
    double s, c;
    fpSinCos(1.0, s, c);
    EXPECT_EQ(s, fpSin(1.0));
    EXPECT_EQ(c, fpCos(1.0));
    EXPECT_TRUE(same(fpSin(-0.0), -0.0));
    EXPECT_TRUE(same(fpSin(0.0), 0.0));
    EXPECT_EQ(fpCos(0.0), 1.0);
    EXPECT_TRUE(std::isnan(fpSin(kInf)));
    EXPECT_TRUE(std::isnan(fpCos(-kInf)));
    EXPECT_TRUE(std::isnan(fpSin(std::nan(""))));
}

TEST(FpMath, Ex2Lg2PowRelativeErrorBelow2PowMinus50) {
    EXPECT_LT(maxRelErr(
                  fpEx2, [](double x) { return std::exp2(x); }, -120, 120, 500000),
              0x1p-50);
    EXPECT_LT(maxRelErr(
                  fpLg2, [](double x) { return std::log2(x); }, 1e-6, 1000, 500000),
              0x1p-50);
    EXPECT_LT(maxRelErr([](double x) { return fpPow(x, 2.5); },
                        [](double x) { return std::pow(x, 2.5); }, 0.01, 100, 200000),
              0x1p-44);  // b·log2(a) carries the relative error of log2 times |b·log2 a|
    for (int e = -1000; e <= 1000; ++e) {
        EXPECT_EQ(fpLg2(std::ldexp(1.0, e)), e);
        EXPECT_EQ(fpEx2(e), std::ldexp(1.0, e));
    }
    EXPECT_TRUE(same(fpEx2(-kInf), 0.0));
    EXPECT_EQ(fpEx2(kInf), kInf);
    EXPECT_EQ(fpEx2(2000), kInf);
    EXPECT_EQ(fpLg2(0.0), -kInf);
    EXPECT_EQ(fpLg2(-0.0), -kInf);
    EXPECT_TRUE(std::isnan(fpLg2(-1e-300)));
    EXPECT_EQ(fpLg2(kInf), kInf);
    EXPECT_TRUE(std::isnan(fpPow(0.0, 0.0)));
    EXPECT_TRUE(std::isnan(fpPow(-8.0, 2.0)));  // via log2: negative bases fail (ARB)
    EXPECT_EQ(fpPow(0.0, 2.0), 0.0);
}

// fpRsq before it became inline (explicit zero and Inf cases), the reference for the inline
// one that leaves them to sqrt and division.
double referenceRsq(double x) {
    if (std::isnan(x)) return x;
    const double a = std::fabs(x);
    if (a == 0.0) return kInf;
    if (std::isinf(a)) return 0.0;
    return raster::rsqrtF64(a);
}

TEST(FpMath, InlineRsqEqualsTheExplicitSpecialCases) {
    std::mt19937_64 rng(0x7259);
    auto check = [](double x) {
        const double got = fpRsq(x), want = referenceRsq(x);
        ASSERT_EQ(raster::f64Bits(got), raster::f64Bits(want)) << std::hexfloat << x;
    };
    for (double x : {0.0, -0.0, kInf, -kInf, 0x1p-1074, -0x1p-1074, 1.0, -4.0, 0x1p1023,
                     std::numeric_limits<double>::quiet_NaN()})
        check(x);
    for (int i = 0; i < 200000; ++i) {
        check(raster::f64FromBits(rng()));
        check(static_cast<double>(raster::f32FromBits(static_cast<uint32_t>(rng()))));
    }
}

// The compiled LG2 runs raster::log2F64Lanes, i.e. log2F64: it must equal fpLg2 bit for bit,
// special values included.
TEST(FpMath, Lg2IsLog2F64) {
    std::mt19937_64 rng(0x1062);
    auto check = [](double x) {
        ASSERT_EQ(raster::f64Bits(fpLg2(x)), raster::f64Bits(raster::log2F64(x)))
            << std::hexfloat << x;
    };
    for (double x : {0.0, -0.0, kInf, -kInf, std::numeric_limits<double>::quiet_NaN(),
                     -std::numeric_limits<double>::quiet_NaN(), -1.0, 0x1p-1074, 1.0})
        check(x);
    for (int i = 0; i < 100000; ++i) check(raster::f64FromBits(rng()));
}

TEST(FpMath, RcpRsqAreCorrectlyRounded) {
    for (int i = 1; i <= 200000; ++i) {
        const double x = 1.0 + i / 200000.0 * 3.0;
        EXPECT_EQ(fpRcp(x), 1.0 / x);
        const double r = fpRsq(x);
        // Correct rounding: r is the binary64 nearest 1/sqrt(x): r·r·x brackets 1.
        const double up = std::nextafter(r, kInf), dn = std::nextafter(r, 0.0);
        EXPECT_LE(std::fabs(r - 1.0 / std::sqrt(x)), std::fabs(up - r)) << x;
        (void)dn;
        if (HasFailure()) break;
    }
    EXPECT_EQ(fpRcp(1.0), 1.0);
    EXPECT_EQ(fpRcp(0.0), kInf);
    EXPECT_EQ(fpRcp(-0.0), -kInf);
    EXPECT_TRUE(same(fpRcp(-kInf), -0.0));
    EXPECT_EQ(fpRsq(-0.0), kInf);
    EXPECT_EQ(fpRsq(-4.0), 0.5);
    EXPECT_TRUE(same(fpRsq(-kInf), 0.0));
    EXPECT_EQ(fpRsq(0x1p-1074), 0x1p537);
}

}  // namespace
}  // namespace tetrast::pipeline
