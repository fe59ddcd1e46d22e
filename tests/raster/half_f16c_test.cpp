// raster/half_f16c.h against the specification (encodeHalf / decodeHalf, NearestEven and
// Denormals::Keep): every one of the 2^16 halves decoded, and binary32 inputs encoded over a
// stride through all 2^32 patterns plus every rounding boundary of binary16 (the two floats
// either side of each tie and the tie itself), every binary32 denormal exponent, ±0, ±Inf and
// NaN payloads of every position.
#include "raster/half_f16c.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

namespace tetrast::raster {
namespace {

#if TETRAST_HAVE_F16C_CODE

TETRAST_F16C void encode4(const uint32_t in[4], uint16_t out[4]) {
    __m128 v;
    std::memcpy(&v, in, 16);
    storeHalf4(out, encodeHalf4F16c(v));
}

TETRAST_F16C void decode4(const uint16_t in[4], uint32_t out[4]) {
    const __m128 v = decodeHalf4F16c(in);
    std::memcpy(out, &v, 16);
}

// Encodes the patterns four at a time; counts (and reports the first of) the mismatches.
void expectEncodeMatches(const std::vector<uint32_t>& bits) {
    size_t bad = 0;
    for (size_t i = 0; i < bits.size(); i += 4) {
        uint32_t in[4];
        for (size_t k = 0; k < 4; ++k) in[k] = bits[std::min(i + k, bits.size() - 1)];
        uint16_t got[4];
        encode4(in, got);
        for (int k = 0; k < 4; ++k) {
            const uint16_t want = encodeHalf(std::bit_cast<float>(in[k]));
            if (got[k] != want && bad++ == 0)
                ADD_FAILURE() << std::hex << "float 0x" << in[k] << ": F16C 0x" << got[k]
                              << ", encodeHalf 0x" << want;
        }
    }
    EXPECT_EQ(bad, 0u);
}

TEST(HalfF16c, DecodesEveryHalfAsTheSpecification) {
    if (!f16cAvailable()) GTEST_SKIP() << "no F16C on this CPU";
    size_t bad = 0, snans = 0;
    for (uint32_t h0 = 0; h0 < 0x10000; h0 += 4) {
        uint16_t in[4];
        for (uint32_t k = 0; k < 4; ++k) in[k] = static_cast<uint16_t>(h0 + k);
        uint32_t got[4];
        decode4(in, got);
        for (int k = 0; k < 4; ++k) {
            const uint32_t want = std::bit_cast<uint32_t>(decodeHalf(in[k]));
            const bool snan =
                (in[k] & 0x7C00) == 0x7C00 && (in[k] & 0x3FF) != 0 && (in[k] & 0x200) == 0;
            snans += snan;
            if (got[k] != want && bad++ == 0)
                ADD_FAILURE() << std::hex << "half 0x" << in[k] << ": F16C 0x" << got[k]
                              << ", decodeHalf 0x" << want;
        }
    }
    EXPECT_EQ(bad, 0u);
    EXPECT_EQ(snans, 2u * 511u);  // the signalling NaNs went through decodeHalf, payload kept
    uint32_t one[4];
    const uint16_t patterns[4] = {0x3C00, 0x0001, 0x8000, 0x7D01};  // 1, 2^-24, -0, sNaN
    decode4(patterns, one);
    EXPECT_EQ(one[0], 0x3F800000u);
    EXPECT_EQ(one[1], 0x33800000u);
    EXPECT_EQ(one[2], 0x80000000u);
    EXPECT_EQ(one[3], 0x7FA02000u);  // signalling: quiet bit still clear
}

TEST(HalfF16c, EncodesAStrideOfAllFloatsAsTheSpecification) {
    if (!f16cAvailable()) GTEST_SKIP() << "no F16C on this CPU";
    std::vector<uint32_t> bits;
    bits.reserve(1u << 24);
    for (uint64_t b = 0; b < (uint64_t{1} << 32); b += 257) bits.push_back(uint32_t(b));
    expectEncodeMatches(bits);
}

TEST(HalfF16c, EncodesTiesDenormalsZerosAndNaNsAsTheSpecification) {
    if (!f16cAvailable()) GTEST_SKIP() << "no F16C on this CPU";
    std::vector<uint32_t> bits;
    // Each half h (finite, positive) and the next one up: the binary32 midpoint between them
    // (a tie, resolved to even) and its two neighbours, both signs.
    for (uint32_t h = 0; h < 0x7C00; ++h) {
        const double lo = static_cast<double>(decodeHalf(static_cast<uint16_t>(h)));
        const double hi = h + 1 == 0x7C00
                              ? 65536.0
                              : static_cast<double>(decodeHalf(static_cast<uint16_t>(h + 1)));
        const auto mid = std::bit_cast<uint32_t>(static_cast<float>((lo + hi) / 2));  // exact
        for (uint32_t m : {mid - 1, mid, mid + 1, std::bit_cast<uint32_t>(float(lo))})
            for (uint32_t sign : {0u, 0x80000000u}) bits.push_back(m | sign);
    }
    // Every binary32 exponent with a few significands (denormals: exponent 0).
    for (uint32_t e = 0; e < 256; ++e)
        for (uint32_t m : {0u, 1u, 0x1FFFu, 0x2000u, 0x400000u, 0x7FFFFFu})
            for (uint32_t sign : {0u, 0x80000000u}) bits.push_back(sign | e << 23 | m);
    // NaN payloads: each single bit, and each bit with the quiet bit, both signs.
    for (uint32_t b = 0; b < 23; ++b)
        for (uint32_t sign : {0u, 0x80000000u}) {
            bits.push_back(sign | 0x7F800000u | 1u << b);
            bits.push_back(sign | 0x7FC00000u | 1u << b);
        }
    expectEncodeMatches(bits);
    // The rounding-boundary values encode as the spec says, so the set above has them.
    EXPECT_EQ(encodeHalf(65519.99f), 0x7BFFu);
    EXPECT_EQ(encodeHalf(65520.f), 0x7C00u);
    EXPECT_EQ(encodeHalf(std::bit_cast<float>(0x33000000u)), 0x0000u);  // 2^-25: tie to even 0
    EXPECT_EQ(encodeHalf(std::bit_cast<float>(0x33000001u)), 0x0001u);
}

#else
TEST(HalfF16c, NotBuiltForThisArchitecture) { EXPECT_FALSE(f16cAvailable()); }
#endif

}  // namespace
}  // namespace tetrast::raster
