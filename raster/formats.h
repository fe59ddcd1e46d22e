// Numeric formats of the emulated GeForce3 → NV40 pipeline (docs/pipeline.md §1):
// unsigned/signed normalised fixed point (GL 1.5 Table 2.9 and §2.14.9,
// NV_texture_shader's signed convention), the 9-bit combiner value k/255
// (NV_texture_shader "9-bit signed fixed point"), IEEE binary16 (ARB_half_float_pixel,
// NV_half_float), fp24 s1e7m16, NV_fragment_program fx12, and 24-bit fixed window depth.
//
// Every conversion names its rounding. Encoders are exact: the result is the rounding of the
// mathematically exact value (floats are widened to binary64 where the product is exact, or
// handled with integer arithmetic). No libm; results do not depend on the FPU mode.
// NaN policy for fixed-point encoders: NaN → 0 (documented per function).
#pragma once

#include <cstdint>

#include "core/enum_names.h"

namespace tetrast::raster {

// 128-bit integer for exact rational rounding (GCC/Clang extension).
__extension__ typedef __int128 Int128;

// Rounding of a real value to an integer grid. In the unorm/snorm encoders (colours, texels)
// the truncating rules first add 1/256 LSB away from zero, so that decoded grid values, which
// binary32/binary64 may hold a hair below the exact k/(2^n−1), truncate back to k.
enum class FixRound : uint8_t {
    NearestHalfUp,  // floor(x + ½)  — GL final-colour rule, our [R] default (§1)
    NearestEven,    // round to nearest, ties to even
    Floor,          // toward −∞ (dropping the low bits of a two's-complement value)
    TowardZero,     // truncation of the magnitude
};
inline constexpr auto kFixRoundNames =
    enumNames<FixRound>({"half_up", "even", "floor", "toward_zero"});
inline const char* toString(FixRound r) { return kFixRoundNames.name(r); }

// Float colour → fixed point conversion knob (final colour conversion, texture upload, alpha
// reference, blend constant). Only the tie rule is free in GL (§1 [F]).
struct ColorKnobs {
    FixRound tie = FixRound::NearestHalfUp;  // color.tie = half_up | even | floor | toward_zero
};

// Signed normalised decode convention (§5.1): NVIDIA c/2^(n−1) (−128 → −1, 127 → 0.99219)
// or GL Table 2.9 (2c+1)/(2^n−1) (never 0).
enum class SignedDecode : uint8_t { Nvidia, Gl };
const char* toString(SignedDecode d);

// Rounds the exact binary64 value x to an integer with rule r. |x| must be < 2^62 (callers
// clamp first); NaN → 0.
int64_t roundToInt(double x, FixRound r) noexcept;

// Rounds the exact value (c·mul + add)/div to an integer with rule r; |c| ≤ 2^20,
// 0 < mul ≤ 2^33, |add| ≤ 2^8, 0 < div ≤ 2^8 (callers clamp c first); NaN → 0.
int64_t roundScaled(double c, int64_t mul, int64_t add, int64_t div, FixRound r) noexcept;

// Rounds the exact rational num/den (den > 0) to an integer with rule r.
int64_t roundRational(Int128 num, Int128 den, FixRound r) noexcept;

// ---- unsigned normalised (GL Table 2.9, §2.14.9) --------------------------------------------
// encode: clamp c to [0,1], k = round(c·(2^bits−1)) with rule r; NaN → 0. bits ∈ [1, 32].
uint32_t encodeUnorm(double c, int bits, FixRound r = FixRound::NearestHalfUp) noexcept;
uint8_t encodeUnorm8(float c, FixRound r = FixRound::NearestHalfUp) noexcept;
uint16_t encodeUnorm16(float c, FixRound r = FixRound::NearestHalfUp) noexcept;
// decode: k/(2^bits−1), correctly rounded in the result type (0 and 1 exact).
float decodeUnorm8(uint8_t k) noexcept;
float decodeUnorm16(uint16_t k) noexcept;
double decodeUnorm8d(uint8_t k) noexcept;
double decodeUnorm16d(uint16_t k) noexcept;
double decodeUnormd(uint32_t k, int bits) noexcept;

// ---- signed normalised (§5.1) ---------------------------------------------------------------
// decode c ∈ [−2^(bits−1), 2^(bits−1)−1]:  Nvidia c/2^(bits−1),  Gl (2c+1)/(2^bits−1).
double decodeSnormd(int32_t c, int bits, SignedDecode d) noexcept;
float decodeSnorm8(int8_t c, SignedDecode d) noexcept;
float decodeSnorm16(int16_t c, SignedDecode d) noexcept;
// encode: clamp c to [−1,1], then the nearest code under the convention (Nvidia:
// round(c·2^(bits−1)); Gl: round((c·(2^bits−1) − 1)/2)), saturated to the code range; NaN → 0.
int32_t encodeSnorm(double c, int bits, SignedDecode d,
                    FixRound r = FixRound::NearestHalfUp) noexcept;
int8_t encodeSnorm8(float c, SignedDecode d, FixRound r = FixRound::NearestHalfUp) noexcept;
int16_t encodeSnorm16(float c, SignedDecode d, FixRound r = FixRound::NearestHalfUp) noexcept;

// ---- 9-bit combiner value (§7.5): value k/255, k ∈ [−256, 255] ------------------------------
inline constexpr int kComb9Min = -256;
inline constexpr int kComb9Max = 255;
enum class Comb9Round : uint8_t {
    Nearest,   // round half up: floor(x·255 + ½)
    Truncate,  // floor(fl(x·255)): dropping the fraction bits of the two's-complement product
               // (the binary64 product, so decoded grid values fl(k/255) map back to k)
};
const char* toString(Comb9Round r);
// Exact: k = round(x·255) with the rule, saturated to [−256, 255]; NaN → 0.
int16_t encodeComb9(double x, Comb9Round r = Comb9Round::Nearest) noexcept;
double decodeComb9(int16_t k) noexcept;  // k/255 in binary64 (correctly rounded)
float decodeComb9f(int16_t k) noexcept;  // k/255 in binary32 (correctly rounded)
// x rounded onto the 9-bit grid and decoded again.
inline double quantizeComb9(double x, Comb9Round r = Comb9Round::Nearest) noexcept {
    return decodeComb9(encodeComb9(x, r));
}

// ---- IEEE binary16 (§9): s1 e5 m10, bias 15 -------------------------------------------------
enum class HalfRound : uint8_t { NearestEven, TowardZero };
enum class Denormals : uint8_t { Keep, Flush };  // Flush: denormal in or out → ±0 (sign kept)
const char* toString(HalfRound r);
const char* toString(Denormals d);
// Encode the exact value x (float or double; both exact, no double rounding).
//  NearestEven: |x| ≥ 65520 → ±Inf (the RNE overflow rule).
//  TowardZero: finite overflow saturates to ±65504 (IEEE RTZ never makes Inf from a finite);
//              ±Inf stays ±Inf.
//  NaN → quiet NaN, sign and top 9 payload bits kept (0x7E00 | …).
//  Flush: a result that would be denormal (|result| < 2^−14) becomes ±0; inputs are not
//  pre-flushed (a binary32 denormal is ≪ 2^−24 anyway).
uint16_t encodeHalf(double x, HalfRound r = HalfRound::NearestEven,
                    Denormals dn = Denormals::Keep) noexcept;
uint16_t encodeHalf(float x, HalfRound r = HalfRound::NearestEven,
                    Denormals dn = Denormals::Keep) noexcept;
// Exact decode (every binary16 is a binary32). Flush: denormal patterns decode to ±0.
float decodeHalf(uint16_t h, Denormals dn = Denormals::Keep) noexcept;
inline float quantizeHalf(float x, HalfRound r = HalfRound::NearestEven,
                          Denormals dn = Denormals::Keep) noexcept {
    return decodeHalf(encodeHalf(x, r, dn), dn);
}

// ---- fp24 s1e7m16 (ATI R300-style 24-bit float; used as a fragment-precision option) -------
// Bits (low 24 of a uint32): sign 23, exponent 22..16 (bias 63), mantissa 15..0.
//  Exponent 1..126: normal, ±2^(e−63)·(1 + m/2^16)  (range 2^−62 … (2−2^−16)·2^63).
//  Exponent 0: zero — NO denormals (encode flushes results below 2^−62 to ±0, decode maps
//  every e = 0 pattern to ±0).
//  Exponent 127: m = 0 → ±Inf, m ≠ 0 → NaN (IEEE-like; encode gives quiet 0x7F8000|sign).
//  Overflow: NearestEven → ±Inf once |x| rounds above the max finite; TowardZero saturates.
inline constexpr int kFp24Bias = 63;
uint32_t encodeFp24(double x, HalfRound r = HalfRound::NearestEven) noexcept;
uint32_t encodeFp24(float x, HalfRound r = HalfRound::NearestEven) noexcept;
float decodeFp24(uint32_t bits) noexcept;  // exact (16-bit mantissa, exponent fits binary32)
inline float quantizeFp24(float x, HalfRound r = HalfRound::NearestEven) noexcept {
    return decodeFp24(encodeFp24(x, r));
}

// ---- NV_fragment_program fx12 (§3.3): 12-bit two's complement, 10 fraction bits ------------
// Range [−2, 2047/1024]; raw ∈ [−2048, 2047]. Encode saturates, NaN → 0, rounding r
// (default NearestHalfUp [R]; the spec leaves it free).
inline constexpr int kFx12Min = -2048;
inline constexpr int kFx12Max = 2047;
int16_t encodeFx12(double x, FixRound r = FixRound::NearestHalfUp) noexcept;
int16_t encodeFx12(float x, FixRound r = FixRound::NearestHalfUp) noexcept;
inline float decodeFx12(int16_t raw) noexcept { return static_cast<float>(raw) / 1024.f; }

// ---- 24-bit fixed window depth (§1, §8 [R]) -------------------------------------------------
inline constexpr uint32_t kDepth24Max = (1u << 24) - 1;
// z clamped to [0,1], round(z·(2^24−1)) half up; NaN → 0.
uint32_t encodeDepth24(double z) noexcept;
uint32_t encodeDepth24(float z) noexcept;
double decodeDepth24(uint32_t k) noexcept;  // k/(2^24−1)

}  // namespace tetrast::raster
