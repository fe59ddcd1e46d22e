// Binary32 <-> binary64 conversions that keep a NaN's bits (raster/fp32.h has the
// arithmetic). Used where binary32 values travel as binary64: the CLI's bit-pattern inputs and
// the vertex stage's register loads and reports.
#pragma once

#include "raster/fp32.h"

namespace tetrast::raster {

// Binary32 <-> binary64 conversions that carry a NaN bit for bit. The hardware conversions
// quiet a signalling NaN; these keep its sign, its quiet/signalling bit and its 22-bit
// payload: a binary32 NaN's 23 fraction bits are the top 23 fraction bits of the binary64
// NaN. Every other value converts as the cast does (widening exact, narrowing to nearest).
inline double widenF32(float x) {
    const uint32_t b = f32Bits(x);
    if (!isNaN32(x)) return static_cast<double>(x);
    return f64FromBits((uint64_t{b >> 31} << 63) | (uint64_t{0x7FF} << 52) |
                       (uint64_t{b & 0x7FFFFFu} << 29));
}
inline float narrowF64(double x) {
    if (!isNaN64(x)) return static_cast<float>(x);
    const uint64_t b = f64Bits(x);
    uint32_t frac = static_cast<uint32_t>((b >> 29) & 0x7FFFFFu);
    if (frac == 0) frac = 0x400000u;  // a payload only in the low bits: the quiet NaN
    return f32FromBits((static_cast<uint32_t>(b >> 63) << 31) | 0x7F800000u | frac);
}

}  // namespace tetrast::raster
