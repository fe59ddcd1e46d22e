// The HILO16 / SIGNED_HILO16 trilinear fast path (texture.h: sampleTrilinearHilo16, the pair
// routine and the SIMD level): SSE2 PMADDWD on the 16-bit codes, with an AVX2 variant.
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
// The HILO16 fast path has an AVX2 variant chosen at run time (GCC/Clang on x86).
#if defined(__SSE2__) && defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define TETRAST_HILO_AVX2 1
#include <immintrin.h>

#include <atomic>
#else
#define TETRAST_HILO_AVX2 0
#endif

#include "raster/texture.h"
#include "raster/texture/edge_axes.h"
#include "raster/texture/internal.h"

namespace tetrast::raster {

using namespace texture_detail;

#if defined(__SSE2__)
namespace {

// HILO16 / SIGNED_HILO16 (two 16-bit components, 4 bytes a texel), CLAMP_TO_EDGE, width ≥ 2:
// the exact sum S = Σ wx·wy·wz·c of sampleLinearFixed, formed on the 16-bit codes with
// PMADDWD, for one or two tables at the same coordinates (same size and weight bits: the
// axes, weights and texel offsets are shared, only the texel base differs).
//  * Codes are read as signed int16 c': SIGNED_HILO16 as stored, HILO16 XOR 0x8000
//    (c' = c − 32768). With P_ij = wx_i·wy_j (the 2D weights, Σ P = 2^(2b)), the bias
//    32768·2^(2b) turns Σ P·c' back into the non-negative Σ P·(c' + 32768) ≤ 65535·2^(2b)
//    < 2^32 (= Σ P·c for HILO16, = Σ P·c + 32768·2^(2b) for SIGNED_HILO16).
//  * y first: the taps (x_i, y_0) and (x_i, y_1) of one component are adjacent after
//    PUNPCKLWD of the two rows, so one PMADDWD forms Σ_j P_ij·c' for x_0 and x_1, both
//    components. P_ij ≤ 2^16 does not fit int16, so it is split into bytes
//    P = 256·h + l (h ≤ 256, l ≤ 255): Σ P·c' = 256·Σ h·c' + Σ l·c'. Each PMADDWD is exact
//    (|c'·h| ≤ 2^23, two products ≤ 2^24); the combination, the x sum and the bias are
//    formed modulo 2^32, which is exact because the biased result lies in [0, 2^32).
//  * z: T_k (k = 0, 1; < 2^32 unsigned) × wz_k with PMULUDQ, S = T_0·wz_0 + T_1·wz_1
//    ≤ 65535·2^(3b) < 2^40 in 64-bit lanes, then (S + 2^(3b−1)) >> 3b as sampleLinearFixed
//    (≤ 65535, so the result-grid clamp never acts); SIGNED_HILO16 subtracts 32768 after
//    the rounding (the bias is a multiple of 2^(3b), so this is exact).
//  * x: the pair base min(i0, n−2) with the weight moved to the tap holding texel i0, as
//    edgeLaneInputs. Heights/depths of 1 (1D/2D) give weights (2^b, 0) on coinciding rows:
//    S is the generic sum times 2^((3−dims)·b), the same rounded code.
struct HiloLaneInputs {
    __m128i wh[4], wl[4];  // lane → int16 [h00 h01 h00 h01 h10 h11 h10 h11] (l: low bytes)
    __m128i wz[4];         // lane → [wz0, ·, wz1, ·] (32-bit)
    uint64_t off[4][4];    // row (j, k) = (0,0), (1,0), (0,1), (1,1) → lane → byte offset
};

// (a_l | b_l << 16) per lane from two 32-bit vectors of values < 2^16.
inline __m128i packPairs(__m128i a, __m128i b) noexcept {
    return _mm_or_si128(a, _mm_slli_epi32(b, 16));
}

// out[l] = [a_l, a_l, b_l, b_l] (32-bit).
inline void spreadLanes(__m128i a, __m128i b, __m128i out[4]) noexcept {
    const __m128i z01 = _mm_unpacklo_epi32(a, b), z23 = _mm_unpackhi_epi32(a, b);
    out[0] = _mm_shuffle_epi32(z01, _MM_SHUFFLE(1, 1, 0, 0));
    out[1] = _mm_shuffle_epi32(z01, _MM_SHUFFLE(3, 3, 2, 2));
    out[2] = _mm_shuffle_epi32(z23, _MM_SHUFFLE(1, 1, 0, 0));
    out[3] = _mm_shuffle_epi32(z23, _MM_SHUFFLE(3, 3, 2, 2));
}

inline void hiloLaneInputs(const SamplerParams& p, const QuadCoords<float>& coords,
                           HiloLaneInputs& in) noexcept {
    const auto [ay, az, one, x0, wx1] = edgeQuadAxes(p, coords);
    const __m128i wx0 = _mm_sub_epi32(one, wx1);
    const __m128i wy0 = _mm_sub_epi32(one, ay.a), wy1 = ay.a;
    // P_ij = wx_i·wy_j: each 32-bit lane holds (w, 0) as int16 pairs, PMADDWD gives w·w'.
    const __m128i p00 = _mm_madd_epi16(wx0, wy0), p01 = _mm_madd_epi16(wx0, wy1);
    const __m128i p10 = _mm_madd_epi16(wx1, wy0), p11 = _mm_madd_epi16(wx1, wy1);
    const __m128i low8 = _mm_set1_epi32(0xFF);
    spreadLanes(packPairs(_mm_srli_epi32(p00, 8), _mm_srli_epi32(p01, 8)),
                packPairs(_mm_srli_epi32(p10, 8), _mm_srli_epi32(p11, 8)), in.wh);
    spreadLanes(packPairs(_mm_and_si128(p00, low8), _mm_and_si128(p01, low8)),
                packPairs(_mm_and_si128(p10, low8), _mm_and_si128(p11, low8)), in.wl);
    spreadLanes(_mm_sub_epi32(one, az.a), az.a, in.wz);
    // Byte offsets x0·4 + y_j·sy + z_k·sz in 64-bit lanes (a 3D texture may exceed 2^32
    // bytes): PMULUDQ on the even lanes (0, 2) and on the odd lanes (1, 3) shifted down.
    const __m128i sy = _mm_set1_epi32(4 * p.size[0]);
    const __m128i sz = _mm_set1_epi32(4 * p.size[0] * p.size[1]);
    const __m128i lo32 = _mm_set_epi32(0, -1, 0, -1);
    auto even = [](__m128i v, __m128i s) { return _mm_mul_epu32(v, s); };
    auto odd = [](__m128i v, __m128i s) { return _mm_mul_epu32(_mm_srli_epi64(v, 32), s); };
    const __m128i xe = _mm_slli_epi64(_mm_and_si128(x0, lo32), 2);
    const __m128i xo = _mm_slli_epi64(_mm_srli_epi64(x0, 32), 2);
    const __m128i ye[2] = {_mm_add_epi64(xe, even(ay.i0, sy)), _mm_add_epi64(xe, even(ay.i1, sy))};
    const __m128i yo[2] = {_mm_add_epi64(xo, odd(ay.i0, sy)), _mm_add_epi64(xo, odd(ay.i1, sy))};
    const __m128i ze[2] = {even(az.i0, sz), even(az.i1, sz)};
    const __m128i zo[2] = {odd(az.i0, sz), odd(az.i1, sz)};
    for (int r = 0; r < 4; ++r) {
        const int j = r & 1, k = r >> 1;
        const __m128i e = _mm_add_epi64(ye[j], ze[k]);  // lanes 0, 2
        const __m128i o = _mm_add_epi64(yo[j], zo[k]);  // lanes 1, 3
        _mm_storeu_si128(reinterpret_cast<__m128i*>(&in.off[r][0]), _mm_unpacklo_epi64(e, o));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(&in.off[r][2]), _mm_unpackhi_epi64(e, o));
    }
}

// The rounded (biased) codes of lane l of one table as 64-bit lanes [hi, lo].
inline __m128i hiloLaneCodes(const uint8_t* base, const HiloLaneInputs& in, int l, __m128i flip,
                             __m128i bias, __m128i half, __m128i shift) noexcept {
    auto row = [&](int r) {
        return _mm_loadl_epi64(
            reinterpret_cast<const __m128i*>(base + static_cast<size_t>(in.off[r][l])));
    };
    // [h(x0) h'(x0) l(x0) l'(x0) h(x1) h'(x1) l(x1) l'(x1)], ' = row y_1.
    const __m128i u0 = _mm_xor_si128(_mm_unpacklo_epi16(row(0), row(1)), flip);  // z_0
    const __m128i u1 = _mm_xor_si128(_mm_unpacklo_epi16(row(2), row(3)), flip);  // z_1
    const __m128i wh = in.wh[l], wl = in.wl[l];
    // [Th(x0), Tl(x0), Th(x1), Tl(x1)] per z layer (mod 2^32).
    const __m128i v0 =
        _mm_add_epi32(_mm_slli_epi32(_mm_madd_epi16(u0, wh), 8), _mm_madd_epi16(u0, wl));
    const __m128i v1 =
        _mm_add_epi32(_mm_slli_epi32(_mm_madd_epi16(u1, wh), 8), _mm_madd_epi16(u1, wl));
    // [Th_z0, Tl_z0, Th_z1, Tl_z1], biased to [0, 2^32).
    const __m128i t =
        _mm_add_epi32(_mm_add_epi32(_mm_unpacklo_epi64(v0, v1), _mm_unpackhi_epi64(v0, v1)), bias);
    const __m128i ph = _mm_mul_epu32(t, in.wz[l]);                      // [Th_z0·wz0, Th_z1·wz1]
    const __m128i pl = _mm_mul_epu32(_mm_srli_epi64(t, 32), in.wz[l]);  // [Tl_z0·wz0, Tl_z1·wz1]
    const __m128i s = _mm_add_epi64(_mm_unpacklo_epi64(ph, pl), _mm_unpackhi_epi64(ph, pl));
    return _mm_srl_epi64(_mm_add_epi64(s, half), shift);
}

// Decoded value (A·c + B)/C in binary32 (decodeCode<float>): |A·c + B| < 2^17 converts
// exactly and DIVPS rounds correctly, as the scalar division does; a power-of-two C
// (SIGNED_HILO16, Nvidia decode: c/32768) is an exact multiplication instead.
inline __m128 decodeCodesSse(__m128i code, const FixedDecode& fd) noexcept {
    __m128i num = fd.A == 2 ? _mm_add_epi32(code, code) : code;
    num = _mm_add_epi32(num, _mm_set1_epi32(static_cast<int32_t>(fd.B)));
    const __m128 v = _mm_cvtepi32_ps(num);
    if ((fd.C & (fd.C - 1)) == 0) return _mm_mul_ps(v, _mm_set1_ps(1.f / static_cast<float>(fd.C)));
    return _mm_div_ps(v, _mm_set1_ps(static_cast<float>(fd.C)));
}

// Decodes the (biased) hi and lo codes of 4 lanes and expands them for the consumer
// (expandBaseFormat(Hilo, consumer, (hi, lo))).
inline void storeHilo(const SamplerParams& p, __m128i hi, __m128i lo,
                      QuadColor<float>& out) noexcept {
    const bool sgn = p.format == TexFormat::SIGNED_HILO16;
    if (p.consumer == TexConsumer::Combiner) {
        for (float* c : {out.r, out.g, out.b, out.a}) _mm_storeu_ps(c, _mm_setzero_ps());
        return;
    }
    if (sgn) {
        const __m128i bias = _mm_set1_epi32(32768);
        hi = _mm_sub_epi32(hi, bias);
        lo = _mm_sub_epi32(lo, bias);
    }
    const FixedDecode fd = fixedDecode(sgn, static_cast<SignedDecode>(p.signedDecode), 16);
    _mm_storeu_ps(out.r, decodeCodesSse(hi, fd));
    _mm_storeu_ps(out.g, decodeCodesSse(lo, fd));
    const __m128 ba =
        p.consumer == TexConsumer::FragmentProgram ? _mm_set1_ps(1.f) : _mm_setzero_ps();
    _mm_storeu_ps(out.b, ba);
    _mm_storeu_ps(out.a, ba);
}

// The per-call state of hilo16Sse / hilo16Avx2 (NT = 1 or 2 tables; the caller checked
// hilo16EdgeApplies, and hilo16PairApplies for 2).
template <size_t NT>
struct HiloCall {
    HiloLaneInputs in;
    const uint8_t* base[NT];
    __m128i flip[NT];  // per table: 0x8000 per 16 bits (HILO16) or 0 (SIGNED_HILO16)
    __m128i bias, half, shift;
};

template <size_t NT>
inline void hiloCallSetup(const SamplerParams* const p[], const Texture* const tex[],
                          const QuadCoords<float>& coords, HiloCall<NT>& c) noexcept {
    hiloLaneInputs(*p[0], coords, c.in);
    const int b = p[0]->weightBits;
    c.bias = _mm_set1_epi32(static_cast<int32_t>(uint32_t{1} << (15 + 2 * b)));
    c.half = _mm_set1_epi64x(int64_t{1} << (3 * b - 1));
    c.shift = _mm_cvtsi32_si128(3 * b);
    for (size_t t = 0; t < NT; ++t) {
        c.base[t] = tex[t]->raw().data();
        c.flip[t] = p[t]->format == TexFormat::SIGNED_HILO16
                        ? _mm_setzero_si128()
                        : _mm_set1_epi16(static_cast<int16_t>(0x8000));
    }
}

// lane[l] = [hi_0, hi_1, lo_0, lo_1] (table 0, 1; NT = 1: [hi, ·, lo, ·]) → decoded output.
template <size_t NT>
inline void hiloFinish(const SamplerParams* const p[], const __m128i lane[4],
                       QuadColor<float>* const out[]) noexcept {
    const __m128i a = _mm_unpacklo_epi32(lane[0], lane[1]),
                  c = _mm_unpacklo_epi32(lane[2], lane[3]);
    const __m128i d = _mm_unpackhi_epi32(lane[0], lane[1]),
                  e = _mm_unpackhi_epi32(lane[2], lane[3]);
    storeHilo(*p[0], _mm_unpacklo_epi64(a, c), _mm_unpacklo_epi64(d, e), *out[0]);
    if constexpr (NT == 2)
        storeHilo(*p[1], _mm_unpackhi_epi64(a, c), _mm_unpackhi_epi64(d, e), *out[1]);
}

template <size_t NT>
void hilo16Sse(const SamplerParams* const p[], const Texture* const tex[],
               const QuadCoords<float>& coords, QuadColor<float>* const out[]) noexcept {
    HiloCall<NT> c;
    hiloCallSetup<NT>(p, tex, coords, c);
    __m128i lane[4];
    for (int l = 0; l < 4; ++l) {
        lane[l] = hiloLaneCodes(c.base[0], c.in, l, c.flip[0], c.bias, c.half, c.shift);
        if constexpr (NT == 2)
            lane[l] = _mm_or_si128(
                lane[l],
                _mm_slli_epi64(
                    hiloLaneCodes(c.base[1], c.in, l, c.flip[1], c.bias, c.half, c.shift), 32));
    }
    hiloFinish<NT>(p, lane, out);
}

#if TETRAST_HILO_AVX2
// AVX2 (chosen at run time when the CPU has it): the integers of hiloLaneCodes for two jobs
// (table base, lane) at once, one per 128-bit half — the two tables of a pair at one lane, or
// two lanes of one table. VPMADDWD, VPMULUDQ and the 64-bit shifts act per element and the
// unpacks per 128-bit half, so each half computes exactly what hiloLaneCodes computes.
__attribute__((target("avx2"))) inline __m256i join128(__m128i lo, __m128i hi) noexcept {
    return _mm256_inserti128_si256(_mm256_castsi128_si256(lo), hi, 1);
}

__attribute__((target("avx2"))) inline __m256i hiloLaneCodes2(
    const uint8_t* b0, int l0, const uint8_t* b1, int l1, const HiloLaneInputs& in, __m256i flip,
    __m256i bias, __m256i half, __m128i shift) noexcept {
    auto rows = [&](const uint8_t* base, int l, int r) {  // rows (0, k), (1, k) interleaved
        const auto at = [&](int rr) {
            return _mm_loadl_epi64(
                reinterpret_cast<const __m128i*>(base + static_cast<size_t>(in.off[rr][l])));
        };
        return _mm_unpacklo_epi16(at(r), at(r + 1));
    };
    const __m256i u0 = _mm256_xor_si256(join128(rows(b0, l0, 0), rows(b1, l1, 0)), flip);
    const __m256i u1 = _mm256_xor_si256(join128(rows(b0, l0, 2), rows(b1, l1, 2)), flip);
    const __m256i wh = join128(in.wh[l0], in.wh[l1]), wl = join128(in.wl[l0], in.wl[l1]);
    const __m256i wz = join128(in.wz[l0], in.wz[l1]);
    const __m256i v0 = _mm256_add_epi32(_mm256_slli_epi32(_mm256_madd_epi16(u0, wh), 8),
                                        _mm256_madd_epi16(u0, wl));
    const __m256i v1 = _mm256_add_epi32(_mm256_slli_epi32(_mm256_madd_epi16(u1, wh), 8),
                                        _mm256_madd_epi16(u1, wl));
    const __m256i t = _mm256_add_epi32(
        _mm256_add_epi32(_mm256_unpacklo_epi64(v0, v1), _mm256_unpackhi_epi64(v0, v1)), bias);
    const __m256i ph = _mm256_mul_epu32(t, wz);
    const __m256i pl = _mm256_mul_epu32(_mm256_srli_epi64(t, 32), wz);
    const __m256i s =
        _mm256_add_epi64(_mm256_unpacklo_epi64(ph, pl), _mm256_unpackhi_epi64(ph, pl));
    return _mm256_srl_epi64(_mm256_add_epi64(s, half), shift);
}

template <size_t NT>
__attribute__((target("avx2"))) void hilo16Avx2(const SamplerParams* const p[],
                                                const Texture* const tex[],
                                                const QuadCoords<float>& coords,
                                                QuadColor<float>* const out[]) noexcept {
    HiloCall<NT> c;
    hiloCallSetup<NT>(p, tex, coords, c);
    const __m256i bias = _mm256_broadcastsi128_si256(c.bias);
    const __m256i half = _mm256_broadcastsi128_si256(c.half);
    __m128i lane[4];
    if constexpr (NT == 2) {
        const __m256i flip = join128(c.flip[0], c.flip[1]);
        for (int l = 0; l < 4; ++l) {
            const __m256i r =
                hiloLaneCodes2(c.base[0], l, c.base[1], l, c.in, flip, bias, half, c.shift);
            lane[l] = _mm_or_si128(_mm256_castsi256_si128(r),
                                   _mm_slli_epi64(_mm256_extracti128_si256(r, 1), 32));
        }
    } else {
        const __m256i flip = _mm256_broadcastsi128_si256(c.flip[0]);
        for (int l = 0; l < 4; l += 2) {
            const __m256i r =
                hiloLaneCodes2(c.base[0], l, c.base[0], l + 1, c.in, flip, bias, half, c.shift);
            lane[l] = _mm256_castsi256_si128(r);
            lane[l + 1] = _mm256_extracti128_si256(r, 1);
        }
    }
    hiloFinish<NT>(p, lane, out);
}

// Whether the CPU runs AVX2, asked once on first use (a function-local static: thread-safe).
// __builtin_cpu_init first, as GCC documents for a use that may come before libgcc's own
// CPU-model constructor (from another static initialiser). libgcc reports AVX2 only when the
// OS saves the YMM state (XGETBV).
bool cpuHasAvx2() noexcept {
    static const bool has = [] {
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx2") != 0;
    }();
    return has;
}

// The routine in use (hilo16SimdLevel). kHiloUndetected until the first use, which stores the
// detected level (AVX2 where the CPU has it, else SSE2) unless setHilo16SimdLevel stored one
// first; constant-initialised, so no code runs at start-up.
constexpr uint8_t kHiloUndetected = 0xFF;
constinit std::atomic<uint8_t> gHiloSimd{kHiloUndetected};

[[gnu::noinline]] uint8_t detectHiloSimd() noexcept {
    const auto detected = static_cast<uint8_t>(cpuHasAvx2() ? HiloSimd::Avx2 : HiloSimd::Baseline);
    uint8_t expected = kHiloUndetected;
    // A level stored by a concurrent setHilo16SimdLevel wins (expected then holds it).
    return gHiloSimd.compare_exchange_strong(expected, detected, std::memory_order_relaxed)
               ? detected
               : expected;
}

inline HiloSimd hiloSimdInUse() noexcept {
    const uint8_t v = gHiloSimd.load(std::memory_order_relaxed);
    return static_cast<HiloSimd>(v != kHiloUndetected ? v : detectHiloSimd());
}
#endif

template <size_t NT>
inline void hilo16Dispatch(const SamplerParams* const p[], const Texture* const tex[],
                           const QuadCoords<float>& coords,
                           QuadColor<float>* const out[]) noexcept {
#if TETRAST_HILO_AVX2
    if (hiloSimdInUse() == HiloSimd::Avx2) {
        hilo16Avx2<NT>(p, tex, coords, out);
        return;
    }
#endif
    hilo16Sse<NT>(p, tex, coords, out);
}

}  // namespace
#endif

void sampleTrilinearHilo16(const SamplerParams& p, const Texture& tex,
                           const QuadCoords<float>& coords, QuadColor<float>& out) noexcept {
#if defined(__SSE2__)
    const SamplerParams* const ps[1] = {&p};
    const Texture* const ts[1] = {&tex};
    QuadColor<float>* const os[1] = {&out};
    hilo16Dispatch<1>(ps, ts, coords, os);
#else
    sampleLinearFixedQuad<float>(p, tex, coords, out);  // the int64 routine of the format
#endif
}

bool hilo16PairApplies(const SamplerParams& p0, const SamplerParams& p1) noexcept {
    return trilinearHilo16FastPathApplies(p0) && trilinearHilo16FastPathApplies(p1) &&
           p0.target == p1.target && p0.dims == p1.dims && p0.weightBits == p1.weightBits &&
           p0.size == p1.size && p0.wrap == p1.wrap;
}

void sampleTrilinearHilo16Pair(const SamplerParams& p0, const Texture& tex0,
                               const SamplerParams& p1, const Texture& tex1,
                               const QuadCoords<float>& coords, QuadColor<float>& out0,
                               QuadColor<float>& out1) noexcept {
#if defined(__SSE2__)
    // The axes, weights and texel offsets depend only on the coordinates, the size and the
    // weight bits (the same for both); only the texel base differs (same size, same 4-byte
    // texels, so the same offsets address tex1).
    const SamplerParams* const ps[2] = {&p0, &p1};
    const Texture* const ts[2] = {&tex0, &tex1};
    QuadColor<float>* const os[2] = {&out0, &out1};
    hilo16Dispatch<2>(ps, ts, coords, os);
#else
    sampleTrilinearHilo16(p0, tex0, coords, out0);
    sampleTrilinearHilo16(p1, tex1, coords, out1);
#endif
}

HiloSimd hilo16SimdLevel() noexcept {
#if TETRAST_HILO_AVX2
    return hiloSimdInUse();
#else
    return HiloSimd::Baseline;
#endif
}

bool setHilo16SimdLevel(HiloSimd level) noexcept {
#if TETRAST_HILO_AVX2
    if (level == HiloSimd::Avx2 && !cpuHasAvx2()) return false;
    gHiloSimd.store(static_cast<uint8_t>(level), std::memory_order_relaxed);
    return true;
#else
    return level == HiloSimd::Baseline;
#endif
}

}  // namespace tetrast::raster
