// The CLAMP_TO_EDGE axes of the RGBA8 and HILO16 fast paths for the 4 lanes of a quad:
// scalar (edgeAxes) and SSE2 (edgeAxesSse, edgeQuadAxes). Same results as linearAxis.
#pragma once

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "raster/texture.h"

namespace tetrast::raster::texture_detail {

// The CLAMP_TO_EDGE axes of the fast path for all 4 lanes (SoA, branch-free so the compiler
// can vectorise): the same result as linearAxis<float>(s, n, ClampToEdge, false, bits).
// NaN → the low edge (= coordinate 0 clamped), ±Inf → the edges. y = (u − ½)·2^bits is exact
// (power-of-two scale of t ∈ [0, n−1]) and fl + (y − fl ≥ ½) is its exact half-up rounding.
inline void edgeAxes(const float s[4], int32_t n, int bits, int32_t i0[4], int32_t i1[4],
                     uint32_t a[4]) noexcept {
    const float nn = static_cast<float>(n);
    const float lo = 0.5f, hi = nn - 0.5f;
    const float scale = static_cast<float>(1 << bits);
    const int32_t mask = (1 << bits) - 1;
    for (int l = 0; l < 4; ++l) {
        float u = s[l] * nn;
        u = u >= lo ? u : lo;  // NaN → lo
        u = u <= hi ? u : hi;
        const float y = (u - 0.5f) * scale;
        const auto fl = static_cast<int32_t>(y);  // y ≥ 0: truncation = floor
        const int32_t tq = fl + (y - static_cast<float>(fl) >= 0.5f ? 1 : 0);
        i0[l] = tq >> bits;
        a[l] = static_cast<uint32_t>(tq & mask);
        i1[l] = i0[l] + 1 < n ? i0[l] + 1 : n - 1;
    }
}

#if defined(__SSE2__)
struct EdgeAxesSse {
    __m128i i0, i1, a;
};

inline EdgeAxesSse edgeAxesSse(const float* s, int32_t n, int bits) noexcept {
    const __m128 nn = _mm_set1_ps(static_cast<float>(n));
    const __m128 lo = _mm_set1_ps(0.5f), hi = _mm_set1_ps(static_cast<float>(n) - 0.5f);
    __m128 u = _mm_mul_ps(_mm_loadu_ps(s), nn);
    u = _mm_max_ps(u, lo);  // NaN → lo (MAXPS returns the second operand on NaN)
    u = _mm_min_ps(u, hi);
    const __m128 y = _mm_mul_ps(_mm_sub_ps(u, lo), _mm_set1_ps(static_cast<float>(1 << bits)));
    const __m128i fl = _mm_cvttps_epi32(y);
    const __m128i up = _mm_castps_si128(_mm_cmpge_ps(_mm_sub_ps(y, _mm_cvtepi32_ps(fl)), lo));
    const __m128i tq = _mm_sub_epi32(fl, up);  // up = −1 where rounding up
    EdgeAxesSse r;
    r.i0 = _mm_srl_epi32(tq, _mm_cvtsi32_si128(bits));
    r.a = _mm_and_si128(tq, _mm_set1_epi32((1 << bits) - 1));
    const __m128i notLast =
        _mm_cmplt_epi32(_mm_add_epi32(r.i0, _mm_set1_epi32(1)), _mm_set1_epi32(n));
    r.i1 = _mm_sub_epi32(r.i0, notLast);
    return r;
}

// The three CLAMP_TO_EDGE axes of a quad (texture width ≥ 2), with one = 2^b and, for x,
// the pair base min(i0, n−2) and the weight of its second texel (the whole weight on the
// last texel).
struct EdgeQuadAxes {
    EdgeAxesSse y, z;
    __m128i one, x0, wx1;
};
inline EdgeQuadAxes edgeQuadAxes(const SamplerParams& p, const QuadCoords<float>& coords) noexcept {
    const int b = p.weightBits;
    const EdgeAxesSse ax = edgeAxesSse(coords.s, p.size[0], b);
    EdgeQuadAxes e{edgeAxesSse(coords.t, p.size[1], b),
                   edgeAxesSse(coords.r, p.size[2], b),
                   _mm_set1_epi32(1 << b),
                   {},
                   {}};
    const __m128i atLast = _mm_cmpeq_epi32(ax.i0, _mm_set1_epi32(p.size[0] - 1));
    e.x0 = _mm_add_epi32(ax.i0, atLast);
    e.wx1 = _mm_or_si128(_mm_andnot_si128(atLast, ax.a), _mm_and_si128(atLast, e.one));
    return e;
}

#endif

}  // namespace tetrast::raster::texture_detail
