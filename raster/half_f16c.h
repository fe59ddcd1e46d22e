// binary16 conversions in hardware (F16C: vcvtps2ph / vcvtph2ps), four values at a time, bit
// for bit the same as encodeHalf(float) / decodeHalf (raster/formats.h, the specification)
// with NearestEven and Denormals::Keep:
//  * encode: vcvtps2ph with the rounding given in the instruction (round to nearest even, not
//    MXCSR's), overflow to ±Inf from 65520 on, binary16 denormals produced, NaN quieted with
//    the top payload bits kept (sign | 0x7E00 | payload >> 13, as encodeHalf);
//  * decode: vcvtph2ps is exact, but it quiets a signalling NaN (sets the float's quiet bit)
//    where decodeHalf keeps the payload as it is: a group holding a signalling-NaN half is
//    decoded by decodeHalf instead (the blender never writes one; a raw pattern may).
// The functions carry target("f16c"): call them only when f16cAvailable() (CPUID F16C and
// AVX state saved by the OS), from code compiled for the same target or through a function
// pointer chosen once. tests/raster/half_f16c_test.cpp compares them with the specification
// over all 2^16 halves and a stride over all 2^32 floats.
#pragma once

#include <cstdint>
#include <cstring>

#include "raster/formats.h"
#include "raster/fragment_ops.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define TETRAST_HAVE_F16C_CODE 1
#else
#define TETRAST_HAVE_F16C_CODE 0
#endif

namespace tetrast::raster {

// The CPU converts binary16 in hardware and the OS saves the AVX state it needs (checked once).
bool f16cAvailable() noexcept;

// chooseColorWrite (fragment_ops.h) with the RGBA16F "over" fast path converting through F16C
// (hardwareHalf, where f16cAvailable()) or through encodeHalf / decodeHalf; chooseColorWrite(p)
// is chooseColorWrite(p, true). Both fast paths are bit-identical to the generic routine.
template <typename T>
ColorWriteFn<T> chooseColorWrite(const ColorWriteParams& p, bool hardwareHalf) noexcept;

#if TETRAST_HAVE_F16C_CODE
#define TETRAST_F16C __attribute__((target("avx,f16c")))

// encodeHalf of each of the four lanes of v (NearestEven, Denormals::Keep), in the low 64 bits.
TETRAST_F16C inline __m128i encodeHalf4F16c(__m128 v) noexcept {
    return _mm_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
}

// decodeHalf of the four halves at h (Denormals::Keep).
TETRAST_F16C inline __m128 decodeHalf4F16c(const uint16_t* h) noexcept {
    const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(h));
    // Signalling NaN: exponent all ones, quiet bit (0x200) clear, payload (0x1FF) non-zero.
    const __m128i expQuiet = _mm_and_si128(v, _mm_set1_epi16(0x7E00));
    const __m128i payload = _mm_and_si128(v, _mm_set1_epi16(0x01FF));
    const __m128i snan = _mm_andnot_si128(_mm_cmpeq_epi16(payload, _mm_setzero_si128()),
                                          _mm_cmpeq_epi16(expQuiet, _mm_set1_epi16(0x7C00)));
    if ((_mm_movemask_epi8(snan) & 0xFF) != 0) [[unlikely]]
        return _mm_setr_ps(decodeHalf(h[0]), decodeHalf(h[1]), decodeHalf(h[2]), decodeHalf(h[3]));
    return _mm_cvtph_ps(v);
}

// r = a ∘ b (an arithmetic result) with the NaN that x86's scalar instruction returns when a is
// its first source: a NaN → a quieted, else b NaN → b quieted. The compiler may swap the
// operands of a commutative intrinsic, so the payload is chosen here, not by the instruction.
TETRAST_F16C inline __m128 firstNaN(__m128 a, __m128 b, __m128 r) noexcept {
    const __m128 quiet = _mm_castsi128_ps(_mm_set1_epi32(0x00400000));
    const __m128 aNaN = _mm_cmpunord_ps(a, a), bNaN = _mm_cmpunord_ps(b, b);
    const __m128 anyNaN = _mm_or_ps(aNaN, bNaN);
    const __m128 pick = _mm_or_ps(_mm_and_ps(aNaN, a), _mm_andnot_ps(aNaN, _mm_and_ps(bNaN, b)));
    return _mm_or_ps(_mm_andnot_ps(anyNaN, r), _mm_and_ps(anyNaN, _mm_or_ps(pick, quiet)));
}

// Stores the four halves of encodeHalf4F16c's result at h.
TETRAST_F16C inline void storeHalf4(uint16_t* h, __m128i v) noexcept {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(h), v);
}
#endif

}  // namespace tetrast::raster
