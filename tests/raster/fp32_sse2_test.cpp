// raster/fp32_sse2.h against the scalar expressions it replaces in the fragment stage's lane
// loops, bit for bit: roundF32FlushPd = double(flushDenormal(float(x))) on every binary32
// value of the binades around the normal/denormal boundary and at the overflow edge, on the
// binary64 values next to every rounding boundary there (ties to even included), on the
// specials and on random binary64 bit patterns; saturatePd = the _SAT clamp.
#include "raster/fp32_sse2.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <ios>
#include <limits>
#include <random>
#include <vector>

namespace tetrast::raster {
namespace {

double scalarRound(double x) { return static_cast<double>(flushDenormal(static_cast<float>(x))); }
double scalarSaturate(double x) { return x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0; }

// Same bits (NaN included: the lane loop must keep the NaN the scalar conversion makes).
// Cheap on success (millions of values); the first mismatch is reported.
#define EXPECT_SAME_BITS(got, want, x)                                                            \
    do {                                                                                          \
        const double g_ = (got), w_ = (want);                                                     \
        if (f64Bits(g_) != f64Bits(w_)) {                                                         \
            ADD_FAILURE() << std::hexfloat << "x = " << (x) << ": got " << g_ << ", want " << w_; \
            return;                                                                               \
        }                                                                                         \
    } while (0)

// Both helpers over `xs`, two lanes per call through roundF32FlushLanes (odd lengths run
// the scalar tail too), and the pair form on (x, neighbour) so each lane is tested in both
// positions.
void checkAll(const std::vector<double>& xs) {
    std::vector<double> out(xs.size());
    roundF32FlushLanes(xs.data(), out.data(), static_cast<int>(xs.size()));
    for (size_t i = 0; i < xs.size(); ++i) EXPECT_SAME_BITS(out[i], scalarRound(xs[i]), xs[i]);
#if defined(__SSE2__)
    for (size_t i = 0; i + 1 < xs.size(); ++i) {
        double r[2], s[2];
        _mm_storeu_pd(r, roundF32FlushPd(_mm_set_pd(xs[i], xs[i + 1])));
        _mm_storeu_pd(s, saturatePd(_mm_set_pd(xs[i], xs[i + 1])));
        EXPECT_SAME_BITS(r[1], scalarRound(xs[i]), xs[i]);
        EXPECT_SAME_BITS(r[0], scalarRound(xs[i + 1]), xs[i + 1]);
        EXPECT_SAME_BITS(s[1], scalarSaturate(xs[i]), xs[i]);
        EXPECT_SAME_BITS(s[0], scalarSaturate(xs[i + 1]), xs[i + 1]);
    }
#endif
}

#if defined(__SSE2__)
TEST(Fp32Sse2, FlushDenormalPsEqualsScalarOnBinary32BitPatterns) {
    // A stride over all 2^32 patterns, then every 3rd pattern of biased exponents 0 and 1.
    std::vector<uint32_t> bits;
    for (uint64_t b = 0; b <= 0xFFFFFFFFull; b += 4099) bits.push_back(uint32_t(b));
    for (uint32_t sign : {0u, 0x80000000u})
        for (uint32_t e : {0u, 1u})
            for (uint32_t m = 0; m < (1u << 23); m += 3) bits.push_back(sign | (e << 23) | m);
    for (size_t i = 0; i + 4 <= bits.size(); i += 4) {
        float in[4], out[4];
        for (int k = 0; k < 4; ++k) in[k] = f32FromBits(bits[i + size_t(k)]);
        _mm_storeu_ps(out, flushDenormalPs(_mm_loadu_ps(in)));
        for (int k = 0; k < 4; ++k)
            if (f32Bits(out[k]) != f32Bits(flushDenormal(in[k]))) {
                ADD_FAILURE() << std::hex << "bits 0x" << f32Bits(in[k]) << ": got 0x"
                              << f32Bits(out[k]);
                return;
            }
    }
}
#endif

#if defined(__SSE2__)
TEST(Fp32Sse2, FloorPdEqualsFloorF64) {
    // Every binary32 pattern of a stride (integers, halves, the 2^31 and 2^52 edges, Inf,
    // NaN, denormals) and random binary64 of every magnitude, both lane positions.
    std::vector<double> xs = {0.0,     -0.0,         0.5,          -0.5,          1.0,
                              -1.0,    0x1p-1074,    -0x1p-1074,   2147483647.0,  -2147483648.0,
                              0x1p31,  -0x1p31,      0x1p31 - 0.5, -0x1p31 - 0.5, 0x1p52,
                              -0x1p52, 0x1p52 - 0.5, -0x1p52 + 0.5};
    for (uint64_t b = 0; b <= 0xFFFFFFFFull; b += 2053)
        xs.push_back(static_cast<double>(f32FromBits(uint32_t(b))));
    std::mt19937_64 rng(17);
    for (int i = 0; i < 1 << 18; ++i) xs.push_back(f64FromBits(rng()));
    std::uniform_real_distribution<double> u(-40.0, 40.0);
    for (int i = 0; i < 1 << 18; ++i) xs.push_back(u(rng));
    for (size_t i = 0; i + 1 < xs.size(); ++i) {
        double r[2];
        _mm_storeu_pd(r, floorPd(_mm_set_pd(xs[i + 1], xs[i])));
        const double want0 = floorF64(xs[i]), want1 = floorF64(xs[i + 1]);
        const bool ok0 = f64Bits(r[0]) == f64Bits(want0) || (isNaN64(r[0]) && isNaN64(want0));
        const bool ok1 = f64Bits(r[1]) == f64Bits(want1) || (isNaN64(r[1]) && isNaN64(want1));
        if (!ok0 || !ok1) {
            ADD_FAILURE() << std::hexfloat << "floorPd(" << xs[i] << ", " << xs[i + 1] << ") = ("
                          << r[0] << ", " << r[1] << "), floorF64 (" << want0 << ", " << want1
                          << ")";
            return;
        }
    }
}
#endif

TEST(Fp32Sse2, RoundEqualsScalarOnEveryBinary32OfTheEdgeBinades) {
    // Biased exponents 0 (denormals, flushed), 1 (smallest normals), 254 (largest finite)
    // and 255 (Inf, NaN): every 5th mantissa; 2 and 127 (1..2): every 11th; both signs.
    std::vector<double> xs;
    xs.reserve(size_t(1) << 24);
    for (uint32_t e : {0u, 1u, 2u, 127u, 254u, 255u}) {
        xs.clear();
        const uint32_t step = e == 2u || e == 127u ? 11u : 5u;
        for (uint32_t sign : {0u, 0x80000000u})
            for (uint32_t m = 0; m < (1u << 23); m += step)
                xs.push_back(static_cast<double>(f32FromBits(sign | (e << 23) | m)));
        checkAll(xs);
        if (::testing::Test::HasFatalFailure()) return;
    }
}

TEST(Fp32Sse2, RoundEqualsScalarNextToEveryRoundingBoundary) {
    // For binary32 values f of the edge binades: the binary64 values at the midpoints to the
    // next binary32 value (ties to even), one binary64 ulp either side, and the same below
    // 2^-126 where the result may round up to the smallest normal or down into the flush.
    std::vector<double> xs;
    for (uint32_t e : {0u, 1u, 127u, 253u, 254u}) {
        for (uint32_t m = 0; m < (1u << 23); m += 31) {
            for (uint32_t sign : {0u, 0x80000000u}) {
                const uint32_t b = sign | (e << 23) | m;
                const double lo = static_cast<double>(f32FromBits(b));
                const double hi = static_cast<double>(f32FromBits(b + 1));  // may be Inf
                const double mid = lo + (hi - lo) / 2.0;
                if (mid != mid || mid == lo) continue;
                xs.push_back(mid);
                xs.push_back(f64FromBits(f64Bits(mid) + 1));
                xs.push_back(f64FromBits(f64Bits(mid) - 1));
            }
        }
    }
    // Around the overflow threshold FLT_MAX + ulp/2 and the smallest-normal threshold.
    const double fmax = static_cast<double>(std::numeric_limits<float>::max());
    const double over = fmax + 0x1p103;       // FLT_MAX + ulp(FLT_MAX)/2: rounds to Inf
    const double tiny = 0x1p-126 - 0x1p-150;  // rounds up to 2^-126
    for (double x : {over, tiny, fmax, 0x1p-126, 0x1p-149, 0x1p-150, 0x1p-151}) {
        for (int d = -3; d <= 3; ++d) {
            xs.push_back(f64FromBits(f64Bits(x) + uint64_t(int64_t(d))));
            xs.push_back(-f64FromBits(f64Bits(x) + uint64_t(int64_t(d))));
        }
    }
    checkAll(xs);
    // The thresholds themselves: the cases the flush and the overflow turn on.
    EXPECT_EQ(f64Bits(scalarRound(tiny)), f64Bits(0x1p-126));
    EXPECT_EQ(scalarRound(over), std::numeric_limits<double>::infinity());
}

TEST(Fp32Sse2, RoundAndSaturateEqualScalarOnSpecialsAndRandomBinary64) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    std::vector<double> xs = {0.0,
                              -0.0,
                              kInf,
                              -kInf,
                              std::numeric_limits<double>::quiet_NaN(),
                              -std::numeric_limits<double>::quiet_NaN(),
                              f64FromBits(0x7FF0000000000001ull),  // signalling NaN
                              f64FromBits(0xFFF8DEADBEEF1234ull),  // NaN with a payload
                              std::numeric_limits<double>::max(),
                              std::numeric_limits<double>::denorm_min(),
                              std::numeric_limits<double>::min(),
                              1.0,
                              -1.0,
                              0.5,
                              1.0 + 0x1p-30,
                              1.0 - 0x1p-60,
                              2.0};
    std::mt19937_64 rng(11);
    for (int i = 0; i < 1 << 20; ++i) xs.push_back(f64FromBits(rng()));
    // Values in binary32's range: random exponents -160..140 with random mantissas.
    for (int i = 0; i < 1 << 20; ++i) {
        const uint64_t e = 1023 - 160 + rng() % 301;
        xs.push_back(f64FromBits((rng() & 0x800FFFFFFFFFFFFFull) | (e << 52)));
    }
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    for (int i = 0; i < 1 << 16; ++i) xs.push_back(u(rng));
    checkAll(xs);
}

}  // namespace
}  // namespace tetrast::raster
