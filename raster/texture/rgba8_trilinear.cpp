// The RGBA8 trilinear fast path (texture.h: sampleTrilinearRgba8, sampleTrilinearRgba8Codes):
// SWAR on the 8-bit codes, with an SSE2 routine for CLAMP_TO_EDGE on every axis.
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "raster/texture.h"
#include "raster/texture/edge_axes.h"
#include "raster/texture/internal.h"

namespace tetrast::raster {

using namespace texture_detail;

namespace {

// k/255 in binary32 for every 8-bit code (computed by the compiler, correctly rounded as the
// division at run time).
struct Unorm8Table {
    float v[256];
    constexpr Unorm8Table() : v{} {
        for (int k = 0; k < 256; ++k) v[k] = static_cast<float>(k) / 255.f;
    }
};
constexpr Unorm8Table kUnorm8;

// SWAR: R and B (G and A) of an RGBA8 texel in the two 32-bit halves of a uint64. Every
// intermediate Σ w·c ≤ 255·2^24 < 2^32, so the halves never carry into each other.
inline void spreadTexel(const uint8_t* t, uint64_t& rb, uint64_t& ga) noexcept {
    uint32_t v;
    std::memcpy(&v, t, 4);
    rb = (v & 0xFFu) | (static_cast<uint64_t>(v & 0xFF0000u) << 16);
    ga = ((v >> 8) & 0xFFu) | (static_cast<uint64_t>(v >> 24) << 32);
}

#if defined(__SSE2__)

// The CLAMP_TO_EDGE trilinear sum of sampleTrilinearRgba8Codes with SSE2, one lane at a time,
// the four components of a lane in one register; the same integers as the SWAR loop:
//  * axes: edgeAxes in 4-wide float/int32 arithmetic (the same operations, lane for lane);
//  * x: the two taps i0, i1 are adjacent (or, at the upper edge, equal with weight 0 on i1):
//    load the pair (i0', i0'+1) with i0' = min(i0, n−2) as 8 bytes, moving the weight to
//    the tap that holds texel i0 (i0 = n−1 forces α = 0, so the pair (n−2, n−1) with
//    weights (0, 2^b) gives the same c·2^b). Products c·w ≤ 255·2^8 fit 16 bits, and so do
//    their sums X ≤ 255·2^b (weights sum to 2^b);
//  * y: Y = X0·wy0 + X1·wy1 < 2^24 as 16×16→32 products (pmullw/pmulhuw);
//  * z: S = Y0·wz0 + Y1·wz1 ≤ 255·2^(3b) < 2^32 with pmuludq, then (S + 2^(3b−1)) >> 3b.
// Needs width ≥ 2 (the pair load); heights/depths of 1 are handled by row strides of 0.
template <int L>
inline __m128i laneBroadcast(__m128i v) noexcept {
    return _mm_shuffle_epi32(v, _MM_SHUFFLE(L, L, L, L));
}

// [w0 ×4, w1 ×4] as uint16 from a lane of the packed (w0 | w1 << 16) vector.
template <int L>
inline __m128i pairWeights(__m128i packed) noexcept {
    const __m128i v = laneBroadcast<L>(packed);  // w0 w1 w0 w1 ...
    return _mm_shufflehi_epi16(_mm_shufflelo_epi16(v, _MM_SHUFFLE(0, 0, 0, 0)),
                               _MM_SHUFFLE(1, 1, 1, 1));
}

struct EdgeLaneInputs {
    __m128i wx, wy;            // packed (w0 | w1 << 16) per lane
    __m128i wz0, wz1;          // 32-bit per lane
    const uint8_t* row[4][4];  // lane → rows (j, k) = (0,0), (1,0), (0,1), (1,1)
};

// Σ (wx·wy·wz)·byte of the 8 taps of lane L for each of the 4 bytes of a 4-byte texel, as
// 4 × uint32 (each ≤ 255·2^(3b) < 2^32), not yet rounded.
template <int L>
inline __m128i trilinearLaneSums(const EdgeLaneInputs& in) noexcept {
    const __m128i zero = _mm_setzero_si128();
    const __m128i wx = pairWeights<L>(in.wx), wy = pairWeights<L>(in.wy);
    __m128i m[4];
    for (int r = 0; r < 4; ++r) {
        const __m128i t = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(in.row[L][r]));
        m[r] = _mm_mullo_epi16(_mm_unpacklo_epi8(t, zero), wx);
    }
    __m128i y[2];
    for (int k = 0; k < 2; ++k) {
        const __m128i a = m[2 * k], b = m[2 * k + 1];
        const __m128i x = _mm_add_epi16(_mm_unpacklo_epi64(a, b), _mm_unpackhi_epi64(a, b));
        const __m128i plo = _mm_mullo_epi16(x, wy), phi = _mm_mulhi_epu16(x, wy);
        y[k] = _mm_add_epi32(_mm_unpacklo_epi16(plo, phi), _mm_unpackhi_epi16(plo, phi));
    }
    const __m128i wz0 = laneBroadcast<L>(in.wz0), wz1 = laneBroadcast<L>(in.wz1);
    const __m128i s02 = _mm_add_epi64(_mm_mul_epu32(y[0], wz0), _mm_mul_epu32(y[1], wz1));
    const __m128i s13 = _mm_add_epi64(_mm_mul_epu32(_mm_srli_epi64(y[0], 32), wz0),
                                      _mm_mul_epu32(_mm_srli_epi64(y[1], 32), wz1));
    return _mm_or_si128(s02, _mm_slli_epi64(s13, 32));  // every sum < 2^32
}

template <int L>
inline __m128i trilinearLaneSse(const EdgeLaneInputs& in, __m128i shiftCount,
                                __m128i half) noexcept {
    return _mm_srl_epi32(_mm_add_epi32(trilinearLaneSums<L>(in), half), shiftCount);
}

// Axes, weights and row pointers of the 4 lanes (CLAMP_TO_EDGE on every axis, 4-byte texels,
// width ≥ 2).
inline void edgeLaneInputs(const SamplerParams& p, const Texture& tex,
                           const QuadCoords<float>& coords, EdgeLaneInputs& in) noexcept {
    const auto [ay, az, one, x0, wx1] = edgeQuadAxes(p, coords);
    in.wx = _mm_or_si128(_mm_sub_epi32(one, wx1), _mm_slli_epi32(wx1, 16));
    in.wy = _mm_or_si128(_mm_sub_epi32(one, ay.a), _mm_slli_epi32(ay.a, 16));
    in.wz0 = _mm_sub_epi32(one, az.a);
    in.wz1 = az.a;
    alignas(16) int32_t xs[4], y0[4], y1[4], z0[4], z1[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(xs), x0);
    _mm_store_si128(reinterpret_cast<__m128i*>(y0), ay.i0);
    _mm_store_si128(reinterpret_cast<__m128i*>(y1), ay.i1);
    _mm_store_si128(reinterpret_cast<__m128i*>(z0), az.i0);
    _mm_store_si128(reinterpret_cast<__m128i*>(z1), az.i1);
    const uint8_t* base = tex.raw().data();
    const size_t sy = 4 * static_cast<size_t>(p.size[0]), sz = sy * static_cast<size_t>(p.size[1]);
    for (int l = 0; l < 4; ++l) {
        const uint8_t* px = base + static_cast<size_t>(xs[l]) * 4;
        const size_t oy[2] = {static_cast<size_t>(y0[l]) * sy, static_cast<size_t>(y1[l]) * sy};
        const size_t oz[2] = {static_cast<size_t>(z0[l]) * sz, static_cast<size_t>(z1[l]) * sz};
        in.row[l][0] = px + oz[0] + oy[0];
        in.row[l][1] = px + oz[0] + oy[1];
        in.row[l][2] = px + oz[1] + oy[0];
        in.row[l][3] = px + oz[1] + oy[1];
    }
}

void trilinearEdgeSse(const SamplerParams& p, const Texture& tex, const QuadCoords<float>& coords,
                      uint32_t out[4], uint32_t mask) noexcept {
    const int b = p.weightBits;
    EdgeLaneInputs in;
    edgeLaneInputs(p, tex, coords, in);
    const __m128i shiftCount = _mm_cvtsi32_si128(3 * b);
    const __m128i half = _mm_set1_epi32(1 << (3 * b - 1));
    const __m128i zero = _mm_setzero_si128();
    const __m128i l0 = (mask & 1u) ? trilinearLaneSse<0>(in, shiftCount, half) : zero;
    const __m128i l1 = (mask & 2u) ? trilinearLaneSse<1>(in, shiftCount, half) : zero;
    const __m128i l2 = (mask & 4u) ? trilinearLaneSse<2>(in, shiftCount, half) : zero;
    const __m128i l3 = (mask & 8u) ? trilinearLaneSse<3>(in, shiftCount, half) : zero;
    const __m128i packed =
        _mm_packus_epi16(_mm_packs_epi32(l0, l1), _mm_packs_epi32(l2, l3));  // codes ≤ 255
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), packed);
}

#endif

}  // namespace

void sampleTrilinearRgba8Codes(const SamplerParams& p, const Texture& tex,
                               const QuadCoords<float>& coords, uint32_t out[4],
                               uint32_t mask) noexcept {
    // The exact sum Σ (wx·wy·wz)·code of the generic routine, evaluated as nested integer
    // lerps (x, then y, then z) without intermediate rounding: the same integer, fewer
    // multiplies. One half-up rounding at the end, as in sampleGeneric.
    const int b = p.weightBits;
    const uint64_t one = uint64_t{1} << b;
    const int shift = 3 * b;
    const uint64_t half = uint64_t{1} << (shift - 1);
    const uint8_t border[4] = {
        static_cast<uint8_t>(p.borderCode[0]), static_cast<uint8_t>(p.borderCode[1]),
        static_cast<uint8_t>(p.borderCode[2]), static_cast<uint8_t>(p.borderCode[3])};
    const uint8_t* base = tex.raw().data();
    const size_t sx = 4, sy = 4 * static_cast<size_t>(p.size[0]),
                 sz = sy * static_cast<size_t>(p.size[1]);
    const uint64_t lo32 = 0xFFFFFFFFu;
    auto pack = [&](uint64_t rb, uint64_t ga) {
        const auto r = static_cast<uint32_t>(((rb & lo32) + half) >> shift);
        const auto bl = static_cast<uint32_t>(((rb >> 32) + half) >> shift);
        const auto g = static_cast<uint32_t>(((ga & lo32) + half) >> shift);
        const auto a = static_cast<uint32_t>(((ga >> 32) + half) >> shift);
        return r | (g << 8) | (bl << 16) | (a << 24);
    };
    if (p.wrap[0] == WrapMode::ClampToEdge && p.wrap[1] == WrapMode::ClampToEdge &&
        p.wrap[2] == WrapMode::ClampToEdge) {
        // The common volume-rendering case: no border texels, no wrap branches.
#if defined(__SSE2__)
        if (p.size[0] >= 2) {
            trilinearEdgeSse(p, tex, coords, out, mask);
            return;
        }
#endif
        int32_t ix0[4], ix1[4], iy0[4], iy1[4], iz0[4], iz1[4];
        uint32_t ax[4], ay[4], az[4];
        edgeAxes(coords.s, p.size[0], b, ix0, ix1, ax);
        edgeAxes(coords.t, p.size[1], b, iy0, iy1, ay);
        edgeAxes(coords.r, p.size[2], b, iz0, iz1, az);
        for (int l = 0; l < 4; ++l) {
            out[l] = 0;
            if (!(mask & (1u << l))) continue;
            const int32_t ix[2] = {ix0[l], ix1[l]}, iy[2] = {iy0[l], iy1[l]},
                          iz[2] = {iz0[l], iz1[l]};
            const uint64_t wx1 = ax[l], wy1 = ay[l], wz1 = az[l];
            const uint64_t wx0 = one - wx1, wy0 = one - wy1, wz0 = one - wz1;
            uint64_t zrb[2], zga[2];
            for (int k = 0; k < 2; ++k) {
                uint64_t yrb[2], yga[2];
                for (int j = 0; j < 2; ++j) {
                    const uint8_t* row =
                        base + static_cast<size_t>(iz[k]) * sz + static_cast<size_t>(iy[j]) * sy;
                    uint64_t rb0, ga0, rb1, ga1;
                    spreadTexel(row + static_cast<size_t>(ix[0]) * sx, rb0, ga0);
                    spreadTexel(row + static_cast<size_t>(ix[1]) * sx, rb1, ga1);
                    yrb[j] = rb0 * wx0 + rb1 * wx1;
                    yga[j] = ga0 * wx0 + ga1 * wx1;
                }
                zrb[k] = yrb[0] * wy0 + yrb[1] * wy1;
                zga[k] = yga[0] * wy0 + yga[1] * wy1;
            }
            out[l] = pack(zrb[0] * wz0 + zrb[1] * wz1, zga[0] * wz0 + zga[1] * wz1);
        }
        return;
    }
    for (int l = 0; l < 4; ++l) {
        out[l] = 0;
        if (!(mask & (1u << l))) continue;
        const LinearAxis<float> ax = linearAxis(coords.s[l], p.size[0], p.wrap[0], false, b);
        const LinearAxis<float> ay = linearAxis(coords.t[l], p.size[1], p.wrap[1], false, b);
        const LinearAxis<float> az = linearAxis(coords.r[l], p.size[2], p.wrap[2], false, b);
        const uint64_t wx1 = static_cast<uint64_t>(ax.a), wx0 = one - wx1;
        const uint64_t wy1 = static_cast<uint64_t>(ay.a), wy0 = one - wy1;
        const uint64_t wz1 = static_cast<uint64_t>(az.a), wz0 = one - wz1;
        const int32_t ix[2] = {ax.i0, ax.i1}, iy[2] = {ay.i0, ay.i1}, iz[2] = {az.i0, az.i1};
        uint64_t zrb[2], zga[2];
        for (int k = 0; k < 2; ++k) {
            uint64_t yrb[2], yga[2];
            for (int j = 0; j < 2; ++j) {
                uint64_t rb[2], ga[2];
                for (int i = 0; i < 2; ++i) {
                    const uint8_t* t = (ix[i] < 0 || iy[j] < 0 || iz[k] < 0)
                                           ? border
                                           : base + static_cast<size_t>(iz[k]) * sz +
                                                 static_cast<size_t>(iy[j]) * sy +
                                                 static_cast<size_t>(ix[i]) * sx;
                    spreadTexel(t, rb[i], ga[i]);
                }
                yrb[j] = rb[0] * wx0 + rb[1] * wx1;
                yga[j] = ga[0] * wx0 + ga[1] * wx1;
            }
            zrb[k] = yrb[0] * wy0 + yrb[1] * wy1;
            zga[k] = yga[0] * wy0 + yga[1] * wy1;
        }
        out[l] = pack(zrb[0] * wz0 + zrb[1] * wz1, zga[0] * wz0 + zga[1] * wz1);
    }
}

void sampleTrilinearRgba8(const SamplerParams& p, const Texture& tex,
                          const QuadCoords<float>& coords, QuadColor<float>& out) noexcept {
    uint32_t codes[4];
    sampleTrilinearRgba8Codes(p, tex, coords, codes, 0xFu);
    for (int l = 0; l < 4; ++l) {
        out.r[l] = kUnorm8.v[codes[l] & 0xFFu];
        out.g[l] = kUnorm8.v[(codes[l] >> 8) & 0xFFu];
        out.b[l] = kUnorm8.v[(codes[l] >> 16) & 0xFFu];
        out.a[l] = kUnorm8.v[codes[l] >> 24];
    }
}

}  // namespace tetrast::raster
