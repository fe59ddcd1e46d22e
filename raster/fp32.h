// IEEE binary32 arithmetic with an explicit rounding mode, implemented in software so that
// no translation unit has to change the FPU rounding mode (pipeline-semantics.md §2.4, §2.5).
//
// NV_vertex_program arithmetic is "s1e8m23 or better, round toward zero", denormals flushed.
// Rounding toward zero is done exactly: every result is formed as an exact (or exactly
// bracketed) value in binary64 — products of two binary32 values are exact in binary64, sums
// carry their TwoSum error term, quotients and square roots are checked with an exact
// residual — and then truncated.  We never round to binary64 first and then truncate the
// binary64 value without the error term (that double rounding breaks e.g. 1 + (-2^-60)).
//
// The RNE variants are the native IEEE operations (the build uses -ffp-contract=off, SSE2).
// Every function here is deterministic and uses no libm.
#pragma once

#include <bit>
#include <cstdint>

namespace tetrast::raster {

enum class Rounding : uint8_t { NearestEven, TowardZero };

inline uint32_t f32Bits(float x) { return std::bit_cast<uint32_t>(x); }
inline float f32FromBits(uint32_t b) { return std::bit_cast<float>(b); }
inline uint64_t f64Bits(double x) { return std::bit_cast<uint64_t>(x); }
inline double f64FromBits(uint64_t b) { return std::bit_cast<double>(b); }

inline bool isNaN32(float x) { return (f32Bits(x) & 0x7FFFFFFFu) > 0x7F800000u; }
inline bool isInf32(float x) { return (f32Bits(x) & 0x7FFFFFFFu) == 0x7F800000u; }
inline bool isNaN64(double x) {
    return (f64Bits(x) & ~(uint64_t{1} << 63)) > 0x7FF0000000000000ull;
}
inline bool isInf64(double x) {
    return (f64Bits(x) & ~(uint64_t{1} << 63)) == 0x7FF0000000000000ull;
}

// Denormal → zero of the same sign (FTZ on outputs, DAZ on inputs).
inline float flushDenormal(float x) {
    const uint32_t b = f32Bits(x);
    return (b & 0x7F800000u) == 0 ? f32FromBits(b & 0x80000000u) : x;
}
inline double flushDenormal(double x) {
    const uint64_t b = f64Bits(x);
    return (b & 0x7FF0000000000000ull) == 0 ? f64FromBits(b & (uint64_t{1} << 63)) : x;
}

// The binary32 value hi + lo (lo a binary64 error term, |lo| <= ulp64(hi)/2 or exact
// residual) rounded toward zero.  NaN → the quiet NaN of hi; ±Inf stays; overflow of a
// finite value gives ±FLT_MAX as IEEE round-toward-zero does.  Denormal results are kept
// (callers flush).
float roundToF32RtzSpecial(double hi);  // hi NaN/Inf, or overflow of a finite value
inline float roundToF32Rtz(double hi, double lo = 0.0) {
    // Round to nearest, then step one ulp toward zero if that went past the exact value.
    // hi − f is exact (Sterbenz: f is within a factor two of hi, or zero); adding lo keeps the
    // sign of the residual.  Branch-free on the common path (the sign is data dependent).
    const float f = static_cast<float>(hi);
    const uint32_t b = std::bit_cast<uint32_t>(f);
    if ((b & 0x7F800000u) == 0x7F800000u) return roundToF32RtzSpecial(hi);
    const double residual = (hi - static_cast<double>(f)) + lo;
    const bool negative = (b >> 31) != 0;
    const uint32_t above =
        static_cast<uint32_t>((residual != 0.0) & ((residual < 0.0) != negative));
    return std::bit_cast<float>(b - above);
}

// Exact IEEE round-toward-zero results (denormal inputs and outputs honoured; callers that
// model FTZ flush around them).  NaN in → quiet NaN out; Inf − Inf = NaN, 0 · Inf = NaN.
float addRtz(float a, float b);
float mulRtz(float a, float b);
float divRtz(float a, float b);
// 1/sqrt(x) for x >= 0 rounded toward zero or to nearest even (correctly rounded).
float rsqrtRtz(float x);
float rsqrtRne(float x);
// 1/sqrt(x) in binary64, correctly rounded to nearest (x >= 0).
double rsqrtF64(double x);

// Native IEEE round-to-nearest-even operations, spelled out so call sites name the mode.
inline float addRne(float a, float b) { return a + b; }
inline float mulRne(float a, float b) { return a * b; }
inline float divRne(float a, float b) { return a / b; }

inline float add(float a, float b, Rounding r) {
    return r == Rounding::TowardZero ? addRtz(a, b) : addRne(a, b);
}
inline float mul(float a, float b, Rounding r) {
    return r == Rounding::TowardZero ? mulRtz(a, b) : mulRne(a, b);
}

// Floor of a binary32 / binary64 value (exact; NaN and ±Inf returned unchanged).
float floorF32(float x);
double floorF64(double x);

// 2^n · x for integer n (exact unless the result over/underflows; underflow goes through
// denormals with round-to-nearest as ldexp does).
double scaleF64(double x, int n);

// Accurate software binary64 exp2 and log2 (relative error a few ulp of binary64; no libm).
// exp2: +Inf → +Inf, −Inf → 0, overflow → +Inf, NaN → NaN.
// log2: 0 → −Inf, +Inf → +Inf, x < 0 or NaN → NaN.  Exact for powers of two.
double exp2F64(double x);
double log2F64(double x);

// The arithmetic of log2F64 for a positive, normal, finite x, branch-free and inline so that
// loops over many values vectorise (log2F64 calls it: one arithmetic).  x = m·2^e with m in
// [1, 2), halved above √2; ln m = 2·atanh(t), t = (m − 1)/(m + 1), |t| <= 0.1716: series to
// t^29 in Horner form; result e + ln m / ln 2.  `bias` is the exponent bias subtracted
// (1023; 1023 + 54 for a denormal log2F64 scaled by 2^54).
inline double log2F64Normal(double x, double bias = 1023.0) {
    constexpr double kTwo52 = 4503599627370496.0;
    const uint64_t b = f64Bits(x);
    // The biased exponent k as a double, exactly: the bits of 2^52 with k in the low
    // mantissa bits are the value 2^52 + k.
    double e = (f64FromBits(0x4330000000000000ull | (b >> 52)) - kTwo52) - bias;
    double m = f64FromBits((b & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);  // [1, 2)
    // m > √2: m·½ and e + 1, as products and sums with constants selected by a bit mask
    // (all exact); a conditional operation would be compiled as a branch (it may trap) and
    // keep the callers' lane loops scalar.
    const uint64_t high = uint64_t{0} - static_cast<uint64_t>(m > 1.4142135623730951);
    m = m * f64FromBits(0x3FF0000000000000ull - (high & 0x0010000000000000ull));  // 1 or ½
    e = e + f64FromBits(high & 0x3FF0000000000000ull);                            // +0 or 1
    const double t = (m - 1.0) / (m + 1.0);
    const double s = t * t;
    // Written out (a loop here keeps the vectoriser off the callers' lane loops).
    double sum = 1.0 / 29.0;
    sum = 1.0 / 27.0 + s * sum;
    sum = 1.0 / 25.0 + s * sum;
    sum = 1.0 / 23.0 + s * sum;
    sum = 1.0 / 21.0 + s * sum;
    sum = 1.0 / 19.0 + s * sum;
    sum = 1.0 / 17.0 + s * sum;
    sum = 1.0 / 15.0 + s * sum;
    sum = 1.0 / 13.0 + s * sum;
    sum = 1.0 / 11.0 + s * sum;
    sum = 1.0 / 9.0 + s * sum;
    sum = 1.0 / 7.0 + s * sum;
    sum = 1.0 / 5.0 + s * sum;
    sum = 1.0 / 3.0 + s * sum;
    sum = 1.0 + s * sum;
    constexpr double kInvLn2 = 1.4426950408889634074;
    const double lnm = 2.0 * t * sum;
    return e + lnm * kInvLn2;
}
// out[i] = log2F64(x[i]) for i < n, bit for bit: log2F64Normal two values per SSE2
// operation, then the values outside its domain (zero, negative, denormal, Inf, NaN) again
// through log2F64.  out and x must not overlap.
void log2F64Lanes(const double* x, double* out, int n);
// x positive, normal and finite (the domain of log2F64Normal with bias 1023).
inline bool isPositiveNormal64(double x) {
    return f64Bits(x) - 0x0010000000000000ull < 0x7FE0000000000000ull;
}

// Next binary32 value toward zero (x finite and non-zero).
inline float stepTowardZero(float x) { return f32FromBits(f32Bits(x) - 1u); }

}  // namespace tetrast::raster
