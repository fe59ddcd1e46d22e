// Binary32 rounding of binary64 lanes, two at a time with SSE2 (the build's baseline), for the
// emulated stages' lane loops.  roundF32FlushPd(v) is, lane by lane and bit for bit,
//     static_cast<double>(flushDenormal(static_cast<float>(x)))
// (raster/fp32.h): cvtpd2ps is the instruction static_cast<float> compiles to on x86-64
// (round to nearest even under the default MXCSR, overflow to ±Inf, NaN quieted with its
// payload truncated, as cvtsd2ss), cvtps2pd the widening, and the flush is done on the
// widened value: a binary32 value is denormal (or zero) iff its magnitude is below 2^-126,
// exactly; such a lane keeps only its sign bit.  NaN fails the comparison and passes through.
// tests/raster/fp32_sse2_test.cpp checks it against the scalar expression.
#pragma once

#include "raster/fp32.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tetrast::raster {

#if defined(__SSE2__)
inline __m128d roundF32FlushPd(__m128d v) {
    const __m128d r = _mm_cvtps_pd(_mm_cvtpd_ps(v));
    const __m128d magnitude = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFll));
    const __m128d tiny = _mm_cmplt_pd(_mm_and_pd(r, magnitude), _mm_set1_pd(0x1p-126));
    return _mm_andnot_pd(_mm_and_pd(tiny, magnitude), r);
}

// flushDenormal on four binary32 values: biased exponent 0 (denormal or zero) keeps the sign
// bit only.
inline __m128 flushDenormalPs(__m128 f) {
    const __m128i b = _mm_castps_si128(f);
    const __m128i zeroExp =
        _mm_cmpeq_epi32(_mm_and_si128(b, _mm_set1_epi32(0x7F800000)), _mm_setzero_si128());
    return _mm_castsi128_ps(
        _mm_andnot_si128(_mm_and_si128(zeroExp, _mm_set1_epi32(0x7FFFFFFF)), b));
}

// roundF32FlushPd on four lanes (v0, v1) at once: both narrowed, the flush done on the four
// binary32 values (flushDenormalPs), widened back.  Fewer instructions per lane than two
// roundF32FlushPd; the same bits.
inline void roundF32FlushPd4(__m128d& v0, __m128d& v1) {
    const __m128 r = flushDenormalPs(_mm_movelh_ps(_mm_cvtpd_ps(v0), _mm_cvtpd_ps(v1)));
    v0 = _mm_cvtps_pd(r);
    v1 = _mm_cvtps_pd(_mm_movehl_ps(r, r));
}

// floorF64 (raster/fp32.h) on two lanes: truncation through int32 (cvttpd2dq, exact for
// |x| < 2^31), minus 1 where that is above x; ±0 returned as is, (0, 1) gives +0 as
// floorF64 does.  Lanes with |x| >= 2^31, Inf or NaN go through floorF64 itself.
inline __m128d floorPd(__m128d x) {
    const __m128d magnitude = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFll));
    // not (|x| < 2^31): true for NaN too
    const __m128d big = _mm_cmpnlt_pd(_mm_and_pd(x, magnitude), _mm_set1_pd(2147483648.0));
    if (_mm_movemask_pd(big) != 0) {
        double v[2];
        _mm_storeu_pd(v, x);
        return _mm_set_pd(floorF64(v[1]), floorF64(v[0]));
    }
    __m128d t = _mm_cvtepi32_pd(_mm_cvttpd_epi32(x));
    t = _mm_sub_pd(t, _mm_and_pd(_mm_cmpgt_pd(t, x), _mm_set1_pd(1.0)));
    const __m128d zero = _mm_cmpeq_pd(x, _mm_setzero_pd());  // keep the sign of ±0
    return _mm_or_pd(_mm_and_pd(zero, x), _mm_andnot_pd(zero, t));
}

// The _SAT clamp of the fragment stage on two lanes: x > 0 ? (x < 1 ? x : 1) : 0 (NaN and
// −0 give +0).  minpd returns its second operand when the comparison fails (NaN → 1, then
// masked to +0 by x > 0 failing).
inline __m128d saturatePd(__m128d x) {
    const __m128d t = _mm_min_pd(x, _mm_set1_pd(1.0));
    return _mm_and_pd(_mm_cmpgt_pd(x, _mm_setzero_pd()), t);
}
#endif

// out[i] = flushDenormal(float(x[i])) as binary64, for i < n (SSE2 four lanes at a time, then
// two, when available; the scalar expression otherwise and for an odd tail).  out may equal x.
inline void roundF32FlushLanes(const double* x, double* out, int n) {
    int i = 0;
#if defined(__SSE2__)
    for (; i + 4 <= n; i += 4) {
        __m128d v0 = _mm_loadu_pd(x + i), v1 = _mm_loadu_pd(x + i + 2);
        roundF32FlushPd4(v0, v1);
        _mm_storeu_pd(out + i, v0);
        _mm_storeu_pd(out + i + 2, v1);
    }
    for (; i + 2 <= n; i += 2) _mm_storeu_pd(out + i, roundF32FlushPd(_mm_loadu_pd(x + i)));
#endif
    for (; i < n; ++i) out[i] = static_cast<double>(flushDenormal(static_cast<float>(x[i])));
}

}  // namespace tetrast::raster
