// raster::log2F64 (now log2F64Normal inline, branch-free, for the vectorised fragment LG2)
// against the implementation it replaced, kept here verbatim as the reference: bit for bit on
// every binary32 input of a few exponent ranges, a stride over all binary32 values, the
// special values and random binary64 inputs (normal and denormal).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "raster/fp32.h"

namespace tetrast::raster {
namespace {

// The session-3 log2F64 (integer exponent, branchy halving), unchanged.
double referenceLog2(double x) {
    static constexpr auto kInverse = [] {
        std::array<double, 32> t{};
        for (std::size_t k = 1; k < t.size(); ++k) t[k] = 1.0 / static_cast<double>(k);
        return t;
    }();
    if (isNaN64(x)) return x;
    if (x < 0.0) return std::numeric_limits<double>::quiet_NaN();
    if (x == 0.0) return -std::numeric_limits<double>::infinity();
    if (isInf64(x)) return x;
    int e = 0;
    if ((f64Bits(x) & 0x7FF0000000000000ull) == 0) {
        x *= 18014398509481984.0;
        e -= 54;
    }
    const uint64_t b = f64Bits(x);
    e += static_cast<int>((b >> 52) & 0x7FF) - 1023;
    double m = f64FromBits((b & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
    if (m > 1.4142135623730951) {
        m *= 0.5;
        ++e;
    }
    const double t = (m - 1.0) / (m + 1.0);
    const double s = t * t;
    double sum = 0.0;
    for (int k = 14; k >= 0; --k) sum = kInverse[static_cast<std::size_t>(2 * k + 1)] + s * sum;
    constexpr double kInvLn2 = 1.4426950408889634074;
    const double lnm = 2.0 * t * sum;
    return static_cast<double>(e) + lnm * kInvLn2;
}

// Same bits, or both NaN (the NaN bits are not part of the contract).
::testing::AssertionResult sameLog2(double x) {
    const double got = log2F64(x), want = referenceLog2(x);
    if (f64Bits(got) == f64Bits(want) || (isNaN64(got) && isNaN64(want)))
        return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure()
           << std::hexfloat << "log2F64(" << x << ") = " << got << ", reference " << want;
}

TEST(Fp32Log2, EqualsReferenceOnEveryBinary32OfSomeBinades) {
    // All of [0.5, 2): both sides of the √2 split and the cancellation near 1; then 2^-126 (the
    // smallest normal binade), 2^100 and 2^-107, every fifth value.
    for (uint32_t exponent : {126u, 127u, 1u, 227u, 20u}) {
        const uint32_t step = exponent >= 126u && exponent <= 127u ? 1u : 5u;
        for (uint32_t m = 0; m < (1u << 23); m += step) {
            const float x = f32FromBits((exponent << 23) | m);
            ASSERT_TRUE(sameLog2(static_cast<double>(x)));
        }
    }
}

TEST(Fp32Log2, EqualsReferenceOnAStrideOverAllBinary32AndSpecials) {
    for (uint64_t b = 0; b <= 0xFFFFFFFFull; b += 1021) {
        ASSERT_TRUE(sameLog2(static_cast<double>(f32FromBits(static_cast<uint32_t>(b)))));
    }
    constexpr double kInf = std::numeric_limits<double>::infinity();
    for (double x :
         {0.0, -0.0, kInf, -kInf, std::numeric_limits<double>::quiet_NaN(), -1.0, 1.0, 2.0,
          0x1p-1074, 0x1p-1022, f64FromBits(0x000FFFFFFFFFFFFFull), 0x1.fffffffffffffp1023,
          1.4142135623730951, 0x1.6a09e667f3bcdp0, 0x1.6a09e667f3bcbp0})
        EXPECT_TRUE(sameLog2(x));
    EXPECT_EQ(log2F64(0x1p-1074), -1074.0);
    EXPECT_EQ(log2F64(0x1p1023), 1023.0);
}

TEST(Fp32Log2, EqualsReferenceOnRandomBinary64) {
    std::mt19937_64 rng(0x10c2f64);
    for (int i = 0; i < 2'000'000; ++i) {
        uint64_t b = rng();
        if (i % 8 == 0) b &= 0x800FFFFFFFFFFFFFull;  // denormals (and their negatives)
        ASSERT_TRUE(sameLog2(f64FromBits(b)));
    }
}

// log2F64Lanes against log2F64 value by value, over batches of every length 1..67 (odd tails,
// special lanes between normal ones).
TEST(Fp32Log2, LanesEqualScalar) {
    std::mt19937_64 rng(0x1a9e5);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    const double specials[] = {0.0,
                               -0.0,
                               kInf,
                               -kInf,
                               std::numeric_limits<double>::quiet_NaN(),
                               -2.5,
                               0x1p-1074,
                               f64FromBits(0x000FFFFFFFFFFFFFull),
                               0x1p-1022,
                               1.0};
    double x[67], out[67];
    for (int round = 0; round < 20000; ++round) {
        const int n = 1 + round % 67;
        for (int i = 0; i < n; ++i) {
            const uint64_t r = rng();
            switch (r % 8) {
                case 0:
                    x[i] = specials[(r >> 8) % 10];
                    break;
                case 1:
                    x[i] = f64FromBits(rng());
                    break;
                case 2:
                    x[i] = f64FromBits(rng() & 0x000FFFFFFFFFFFFFull);
                    break;
                default:  // binary32 values as the fragment registers hold them
                    x[i] = static_cast<double>(
                        f32FromBits(static_cast<uint32_t>(r >> 32) & 0x7FFFFFFFu));
            }
        }
        log2F64Lanes(x, out, n);
        for (int i = 0; i < n; ++i) {
            const double want = log2F64(x[i]);
            ASSERT_TRUE(f64Bits(out[i]) == f64Bits(want) || (isNaN64(out[i]) && isNaN64(want)))
                << std::hexfloat << "lane " << i << " of " << n << ": x = " << x[i] << " got "
                << out[i] << " want " << want;
        }
    }
    // Every binary32 of [1, 2) through the lanes too (the SSE2 path proper).
    std::vector<double> all(1u << 23), res(1u << 23);
    for (uint32_t m = 0; m < (1u << 23); ++m)
        all[m] = static_cast<double>(f32FromBits((127u << 23) | m));
    log2F64Lanes(all.data(), res.data(), static_cast<int>(all.size()));
    for (size_t i = 0; i < all.size(); ++i)
        ASSERT_EQ(f64Bits(res[i]), f64Bits(referenceLog2(all[i]))) << std::hexfloat << all[i];
}

TEST(Fp32Log2, PositiveNormalPredicate) {
    EXPECT_TRUE(isPositiveNormal64(0x1p-1022));
    EXPECT_TRUE(isPositiveNormal64(0x1.fffffffffffffp1023));
    EXPECT_TRUE(isPositiveNormal64(1.0));
    EXPECT_FALSE(isPositiveNormal64(f64FromBits(0x000FFFFFFFFFFFFFull)));
    EXPECT_FALSE(isPositiveNormal64(0.0));
    EXPECT_FALSE(isPositiveNormal64(-0.0));
    EXPECT_FALSE(isPositiveNormal64(-1.0));
    EXPECT_FALSE(isPositiveNormal64(std::numeric_limits<double>::infinity()));
    EXPECT_FALSE(isPositiveNormal64(std::numeric_limits<double>::quiet_NaN()));
    EXPECT_FALSE(isPositiveNormal64(-std::numeric_limits<double>::quiet_NaN()));
}

}  // namespace
}  // namespace tetrast::raster
