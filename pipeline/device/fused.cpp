// Fused SSE2 tile routines of the Device (device/internal.h): fixed-function binary32, no
// alpha/depth test, COL0 perspective-correct and quantised to 8 bits (half up), optionally
// one unit-0 3D RGBA8 trilinear lookup with MODULATE or REPLACE, RGBA8 "over" blending
// (ONE/ONE_MINUS_SRC_ALPHA, exact blender, half up, no dither, full colour mask).
//
// The four lanes of a 2×2 quad sit in one register throughout, and every step reproduces
// the generic routine's arithmetic exactly:
//  * edge functions are carried in binary64, exact for |E| < 2^53 (subpixel bits ≤ 11), and
//    converted to binary32 once per lane (cvtpd2ps rounds to nearest-even exactly like the
//    int64 → float conversion of raster::barycentrics);
//  * barycentrics, perspective weights (one IEEE division), attribute interpolation and the
//    ÷q of the texture coordinates are the same binary32 operations in the same order
//    (raster/interpolate.h; -ffp-contract=off, no FMA);
//  * the colour quantisation code is ⌊c·255 + ½⌋ in binary64 after clamping to [0,1]
//    (NaN → 0), as raster::quantizeUnorm / encodeUnorm;
//  * the colour then stays an 8-bit code: MODULATE of decoded codes a/255 · b/255 in binary32
//    re-encoded half up equals raster::modulate8(a, b) (checked for all 65,536 pairs by
//    tests/raster/fragment_ops_test.cpp), and encode(decode(k)) = k;
//  * blending is raster::blend8OneInvSrcAlpha in 16-bit lanes (every intermediate < 2^16).
// tests/pipeline/device_test.cpp draws random scenes through these and the generic routine
// and compares the framebuffers.
#include <algorithm>
#include <cstring>

#include "pipeline/device/internal.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "raster/texture.h"

namespace tetrast::pipeline::device_detail {

#if defined(__SSE2__)
namespace {

// Per-lane byte masks for a 4-bit quad mask (lane l = bytes 4l..4l+3).
struct LaneMasks {
    alignas(16) uint32_t m[16][4];
    LaneMasks() {
        for (int k = 0; k < 16; ++k)
            for (int l = 0; l < 4; ++l) m[k][l] = (k >> l) & 1 ? 0xFFFFFFFFu : 0u;
    }
};
const LaneMasks kLaneMasks;

inline __m128 lanesToFloat(__m128d e01, __m128d e23) {
    return _mm_movelh_ps(_mm_cvtpd_ps(e01), _mm_cvtpd_ps(e23));
}

// (p0·f0 + p1·f1) + p2·f2, the order of raster::interpolate3.
inline __m128 interp(const __m128 p[3], const float* a0, const float* a1, const float* a2, int c) {
    return _mm_add_ps(
        _mm_add_ps(_mm_mul_ps(p[0], _mm_set1_ps(a0[c])), _mm_mul_ps(p[1], _mm_set1_ps(a1[c]))),
        _mm_mul_ps(p[2], _mm_set1_ps(a2[c])));
}

// ⌊clamp(c, 0, 1)·255 + ½⌋ per lane in binary64 (NaN → 0): quantizeUnorm's code.
inline __m128i quantizeCode(__m128 c) {
    c = _mm_min_ps(_mm_max_ps(c, _mm_setzero_ps()), _mm_set1_ps(1.f));  // MAXPS: NaN → 0
    const __m128d k255 = _mm_set1_pd(255.0), half = _mm_set1_pd(0.5);
    const __m128d lo = _mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(c), k255), half);
    const __m128d hi = _mm_add_pd(_mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(c, c)), k255), half);
    return _mm_unpacklo_epi64(_mm_cvttpd_epi32(lo), _mm_cvttpd_epi32(hi));
}

// t = x + 128, (t + (t >> 8)) >> 8 in 16-bit lanes (x ≤ 255·255).
inline __m128i div255(__m128i x) {
    const __m128i t = _mm_add_epi16(x, _mm_set1_epi16(128));
    return _mm_srli_epi16(_mm_add_epi16(t, _mm_srli_epi16(t, 8)), 8);
}

// Component codes per channel (4 lanes each, 32-bit) → lane-major 16-bit
// [r0 g0 b0 a0 r1 g1 b1 a1] and [lanes 2, 3].
inline void laneMajor(__m128i cr, __m128i cg, __m128i cb, __m128i ca, __m128i& col01,
                      __m128i& col23) {
    const __m128i rg = _mm_packs_epi32(cr, cg);  // r0..r3 g0..g3
    const __m128i ba = _mm_packs_epi32(cb, ca);
    const __m128i lo = _mm_unpacklo_epi16(rg, ba);  // r0 b0 r1 b1 ...
    const __m128i hi = _mm_unpackhi_epi16(rg, ba);  // g0 a0 g1 a1 ...
    col01 = _mm_unpacklo_epi16(lo, hi);
    col23 = _mm_unpackhi_epi16(lo, hi);
}

// The RGBA8 "over" write of one quad at (qx, qy): source codes src01/src23 (laneMajor)
// blended into the framebuffer for the lanes in `mask` (lanes outside the framebuffer are
// never in it).
inline void blendStoreOver8(raster::Framebuffer& fb, int qx, int qy, __m128i src01, __m128i src23,
                            unsigned mask) {
    const int fbW = fb.width(), fbH = fb.height();
    const __m128i zero = _mm_setzero_si128();
    // Blend: v = s + div255(d·(255 − a_s)), saturated to 255
    // (raster::blend8OneInvSrcAlpha).
    const bool inside = qx + 1 < fbW && qy + 1 < fbH;
    uint8_t* row0 = fb.rgba8(qx, qy);
    uint8_t* row1 = qy + 1 < fbH ? fb.rgba8(qx, qy + 1) : row0;
    __m128i dst;
    alignas(16) uint32_t lanes[4] = {0, 0, 0, 0};
    if (inside) {
        dst = _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(row0)),
                                 _mm_loadl_epi64(reinterpret_cast<const __m128i*>(row1)));
    } else {  // lanes outside the framebuffer are never in the mask
        for (int l = 0; l < 4; ++l)
            if (mask & (1u << l)) std::memcpy(&lanes[l], (l < 2 ? row0 : row1) + (l & 1) * 4, 4);
        dst = _mm_load_si128(reinterpret_cast<const __m128i*>(lanes));
    }
    const __m128i k255 = _mm_set1_epi16(255);
    auto blend = [&](__m128i src, __m128i d) {
        const __m128i as = _mm_shufflehi_epi16(_mm_shufflelo_epi16(src, _MM_SHUFFLE(3, 3, 3, 3)),
                                               _MM_SHUFFLE(3, 3, 3, 3));
        return _mm_add_epi16(src, div255(_mm_mullo_epi16(d, _mm_sub_epi16(k255, as))));
    };
    const __m128i out = _mm_packus_epi16(blend(src01, _mm_unpacklo_epi8(dst, zero)),
                                         blend(src23, _mm_unpackhi_epi8(dst, zero)));
    const __m128i lm = _mm_load_si128(reinterpret_cast<const __m128i*>(kLaneMasks.m[mask]));
    const __m128i res = _mm_or_si128(_mm_and_si128(lm, out), _mm_andnot_si128(lm, dst));
    if (inside) {
        _mm_storel_epi64(reinterpret_cast<__m128i*>(row0), res);
        _mm_storel_epi64(reinterpret_cast<__m128i*>(row1), _mm_srli_si128(res, 8));
    } else {
        _mm_store_si128(reinterpret_cast<__m128i*>(lanes), res);
        for (int l = 0; l < 4; ++l)
            if (mask & (1u << l)) std::memcpy((l < 2 ? row0 : row1) + (l & 1) * 4, &lanes[l], 4);
    }
}

template <FusedKind kKind>
void fusedTile(const DrawContext<float>& ctx, const RasterTri<float>& t, const Rect& tile,
               TileStats& st) {
    const raster::TriangleSetup& s = t.s;
    const int x0 = std::max(s.bbox.x0, tile.x0), x1 = std::min(s.bbox.x1, tile.x1);
    const int y0 = std::max(s.bbox.y0, tile.y0), y1 = std::min(s.bbox.y1, tile.y1);
    if (x0 >= x1 || y0 >= y1) return;
    const int bits = ctx.bits;
    const int qx0 = x0 & ~1, qy0 = y0 & ~1;
    const int64_t step = int64_t{1} << bits;
    // Edge values at the lanes of the quad at (qx0, qy0), then steps: exact in binary64.
    __m128d rowE01[3], rowE23[3], stepX2[3], stepY2[3], thr[3];
    for (int i = 0; i < 3; ++i) {
        const raster::Edge& e = s.edge[i];
        const auto sx = static_cast<double>(-e.dY * step), sy = static_cast<double>(e.dX * step);
        const auto e0 = static_cast<double>(
            e.at(raster::pixelCentre(qx0, bits), raster::pixelCentre(qy0, bits)));
        rowE01[i] = _mm_set_pd(e0 + sx, e0);
        rowE23[i] = _mm_set_pd(e0 + sx + sy, e0 + sy);
        stepX2[i] = _mm_set1_pd(2 * sx);
        stepY2[i] = _mm_set1_pd(2 * sy);
        thr[i] = _mm_set1_pd(static_cast<double>(-e.bias));  // E + bias ≥ 0 ⇔ E ≥ −bias
    }
    const __m128 rArea = _mm_set1_ps(t.rArea);
    const __m128 iw[3] = {_mm_set1_ps(t.iw[0]), _mm_set1_ps(t.iw[1]), _mm_set1_ps(t.iw[2])};
    const __m128 one = _mm_set1_ps(1.f);
    const float* a0 = t.attr[0];
    const float* a1 = t.attr[1];
    const float* a2 = t.attr[2];
    const auto& unit = ctx.tex.units[0];
    raster::Framebuffer& fb = *ctx.fb;
    const __m128i zero = _mm_setzero_si128();
    for (int qy = qy0; qy < y1; qy += 2) {
        const unsigned rowMask = (qy >= y0 ? 0x3u : 0u) | (qy + 1 < y1 ? 0xCu : 0u);
        __m128d e01[3] = {rowE01[0], rowE01[1], rowE01[2]};
        __m128d e23[3] = {rowE23[0], rowE23[1], rowE23[2]};
        for (int qx = qx0; qx < x1; qx += 2) {
            const unsigned colMask = (qx >= x0 ? 0x5u : 0u) | (qx + 1 < x1 ? 0xAu : 0u);
            const __m128d c01 =
                _mm_and_pd(_mm_and_pd(_mm_cmpge_pd(e01[0], thr[0]), _mm_cmpge_pd(e01[1], thr[1])),
                           _mm_cmpge_pd(e01[2], thr[2]));
            const __m128d c23 =
                _mm_and_pd(_mm_and_pd(_mm_cmpge_pd(e23[0], thr[0]), _mm_cmpge_pd(e23[1], thr[1])),
                           _mm_cmpge_pd(e23[2], thr[2]));
            const unsigned mask =
                unsigned(_mm_movemask_pd(c01) | (_mm_movemask_pd(c23) << 2)) & rowMask & colMask;
            if (mask) {
                st.fragments += pop(mask);
                // Barycentrics and perspective weights (raster::barycentrics,
                // raster::perspectiveWeights).
                __m128 p[3];
                for (int i = 0; i < 3; ++i)
                    p[i] = _mm_mul_ps(_mm_mul_ps(lanesToFloat(e01[i], e23[i]), rArea), iw[i]);
                const __m128 r = _mm_div_ps(one, _mm_add_ps(_mm_add_ps(p[0], p[1]), p[2]));
                for (int i = 0; i < 3; ++i) p[i] = _mm_mul_ps(p[i], r);
                // Source colour codes, lane-major 16-bit: [r0 g0 b0 a0 r1 g1 b1 a1], [lanes 2, 3].
                __m128i src01, src23;
                __m128i col01 = zero, col23 = zero;
                if constexpr (kKind != FusedKind::ReplaceTex3d) {
                    laneMajor(quantizeCode(interp(p, a0, a1, a2, 0)),
                              quantizeCode(interp(p, a0, a1, a2, 1)),
                              quantizeCode(interp(p, a0, a1, a2, 2)),
                              quantizeCode(interp(p, a0, a1, a2, 3)), col01, col23);
                }
                if constexpr (kKind == FusedKind::Col0) {
                    src01 = col01;  // encode(decode(k)) = k
                    src23 = col23;
                } else {
                    const __m128 q = interp(p, a0, a1, a2, 7);
                    raster::QuadCoords<float> tc;
                    _mm_storeu_ps(tc.s, _mm_div_ps(interp(p, a0, a1, a2, 4), q));
                    _mm_storeu_ps(tc.t, _mm_div_ps(interp(p, a0, a1, a2, 5), q));
                    _mm_storeu_ps(tc.r, _mm_div_ps(interp(p, a0, a1, a2, 6), q));
                    alignas(16) uint32_t codes[4];
                    raster::sampleTrilinearRgba8Codes(unit.params, *unit.texture, tc, codes, mask);
                    const __m128i tex = _mm_load_si128(reinterpret_cast<const __m128i*>(codes));
                    const __m128i t01 = _mm_unpacklo_epi8(tex, zero),
                                  t23 = _mm_unpackhi_epi8(tex, zero);
                    if constexpr (kKind == FusedKind::ReplaceTex3d) {
                        src01 = t01;
                        src23 = t23;
                    } else {  // MODULATE = raster::modulate8 per component
                        src01 = div255(_mm_mullo_epi16(col01, t01));
                        src23 = div255(_mm_mullo_epi16(col23, t23));
                    }
                }
                blendStoreOver8(fb, qx, qy, src01, src23, mask);
                st.written += pop(mask);
            }
            for (int i = 0; i < 3; ++i) {
                e01[i] = _mm_add_pd(e01[i], stepX2[i]);
                e23[i] = _mm_add_pd(e23[i], stepX2[i]);
            }
        }
        for (int i = 0; i < 3; ++i) {
            rowE01[i] = _mm_add_pd(rowE01[i], stepY2[i]);
            rowE23[i] = _mm_add_pd(rowE23[i], stepY2[i]);
        }
    }
}

}  // namespace

void writeOver8Lanes(raster::Framebuffer& fb, int x, int y, __m128 r, __m128 g, __m128 b, __m128 a,
                     unsigned mask) {
    // encodeUnorm8(·, half up) = quantizeCode: ⌊clamp(c, 0, 1)·255 + ½⌋, NaN → 0.
    __m128i src01, src23;
    laneMajor(quantizeCode(r), quantizeCode(g), quantizeCode(b), quantizeCode(a), src01, src23);
    blendStoreOver8(fb, x, y, src01, src23, mask);
}

void writeOver8Quad(raster::Framebuffer& fb, int x, int y, const raster::QuadColor<float>& c,
                    unsigned mask) {
    writeOver8Lanes(fb, x, y, _mm_loadu_ps(c.r), _mm_loadu_ps(c.g), _mm_loadu_ps(c.b),
                    _mm_loadu_ps(c.a), mask);
}

TileFn<float> fusedOver8Routine(FusedKind kind) {
    switch (kind) {
        case FusedKind::Col0:
            return &eachTriangle<float, &fusedTile<FusedKind::Col0>>;
        case FusedKind::Col0TimesTex3d:
            return &eachTriangle<float, &fusedTile<FusedKind::Col0TimesTex3d>>;
        case FusedKind::ReplaceTex3d:
            return &eachTriangle<float, &fusedTile<FusedKind::ReplaceTex3d>>;
    }
    return nullptr;
}
#else
void writeOver8Quad(raster::Framebuffer& fb, int x, int y, const raster::QuadColor<float>& c,
                    unsigned mask) {
    for (int l = 0; l < 4; ++l) {
        if (!(mask & (1u << l))) continue;
        uint8_t* dst = fb.rgba8(x + (l & 1), y + (l >> 1));
        const int s[4] = {raster::encodeUnorm8(c.r[l]), raster::encodeUnorm8(c.g[l]),
                          raster::encodeUnorm8(c.b[l]), raster::encodeUnorm8(c.a[l])};
        for (int k = 0; k < 4; ++k)
            dst[k] = static_cast<uint8_t>(raster::blend8OneInvSrcAlpha(s[k], dst[k], s[3]));
    }
}

TileFn<float> fusedOver8Routine(FusedKind) { return nullptr; }
#endif

}  // namespace tetrast::pipeline::device_detail
