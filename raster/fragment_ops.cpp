// Per-fragment operations — see fragment_ops.h (docs/pipeline.md §10, §11).
#include "raster/fragment_ops.h"

#include <fmt/format.h>

#include <cstring>
#include <type_traits>

#include "core/error.h"
#include "raster/half_f16c.h"

namespace tetrast::raster {

const char* toString(BlendArith8 a) { return a == BlendArith8::Exact ? "exact" : "hw"; }

namespace {

inline int laneX(int x, int l) { return x + (l & 1); }
inline int laneY(int y, int l) { return y + (l >> 1); }

template <typename T>
inline uint8_t toUnorm8(T v, FixRound tie) noexcept {
    if constexpr (std::is_same_v<T, float>) {
        return encodeUnorm8(v, tie);
    } else {
        return static_cast<uint8_t>(encodeUnorm(static_cast<double>(v), 8, tie));
    }
}

// Round x/255 to nearest for x ∈ [0, 255·255 + 255] (exact; no ties exist for integer x).
inline int div255Round(int x) noexcept {
    const int y = x + 128;
    return (y + (y >> 8)) >> 8;
}

}  // namespace

// ---- alpha test ------------------------------------------------------------------------------

AlphaTestParams deriveAlphaTest(const AlphaTestState& s, ColorFormat fb,
                                const ColorKnobs& knobs) noexcept {
    AlphaTestParams p;
    std::memset(&p, 0, sizeof p);
    p.enabled = s.enabled && s.func != CompareFunc::Always;
    if (!p.enabled) {
        p.func = CompareFunc::Always;
        return p;
    }
    p.func = s.func;
    p.fixedPoint = !isFloatBuffer(fb);
    p.tie = knobs.tie;
    if (p.fixedPoint) {
        p.refCode = static_cast<int32_t>(encodeUnorm(static_cast<double>(s.ref), 8, knobs.tie));
    } else {
        p.ref = static_cast<double>(s.ref);
    }
    return p;
}

template <typename T>
uint32_t alphaTestQuad(const AlphaTestParams& p, const T a[4], uint32_t mask) noexcept {
    if (!p.enabled) return mask;
    uint32_t out = 0;
    for (int l = 0; l < 4; ++l) {
        if (!(mask & (1u << l))) continue;
        const bool pass =
            p.fixedPoint ? compare(p.func, static_cast<int32_t>(toUnorm8(a[l], p.tie)), p.refCode)
                         : compare(p.func, static_cast<double>(a[l]), p.ref);
        if (pass) out |= 1u << l;
    }
    return out;
}

// ---- depth test ------------------------------------------------------------------------------

DepthTestParams deriveDepthTest(const DepthTestState& s, DepthFormat fb) noexcept {
    DepthTestParams p;
    std::memset(&p, 0, sizeof p);
    p.enabled = s.enabled;
    p.func = s.enabled ? s.func : CompareFunc::Always;
    p.write = s.enabled && s.writeMask;
    p.format = fb;
    return p;
}

template <typename T>
uint32_t depthTestQuad(const DepthTestParams& p, Framebuffer& fb, int x, int y, const T z[4],
                       uint32_t mask) noexcept {
    if (!p.enabled) return mask;
    uint32_t out = 0;
    for (int l = 0; l < 4; ++l) {
        if (!(mask & (1u << l))) continue;
        const int px = laneX(x, l), py = laneY(y, l);
        TETRAST_DCHECK(px >= 0 && py >= 0 && px < fb.width() && py < fb.height());
        bool pass;
        if (p.format == DepthFormat::Fixed24) {
            const uint32_t zc = encodeDepth24(z[l]);
            uint32_t* d = fb.depth24(px, py);
            pass = compare(p.func, zc, *d);
            if (pass && p.write) *d = zc;
        } else {
            double zd = static_cast<double>(z[l]);
            if (!(zd > 0.0)) zd = 0.0;
            if (zd > 1.0) zd = 1.0;
            double* d = fb.depth64(px, py);
            pass = compare(p.func, zd, *d);
            if (pass && p.write) *d = zd;
        }
        if (pass) out |= 1u << l;
    }
    return out;
}

// ---- blending --------------------------------------------------------------------------------

ColorWriteParams deriveColorWrite(const BlendState& s, ColorFormat fb, const BlendKnobs& blend,
                                  const ColorKnobs& color) {
    ColorWriteParams p;
    std::memset(&p, 0, sizeof p);
    p.format = fb;
    p.colorMask = static_cast<uint8_t>((s.colorMask[0] ? 1 : 0) | (s.colorMask[1] ? 2 : 0) |
                                       (s.colorMask[2] ? 4 : 0) | (s.colorMask[3] ? 8 : 0));
    p.tie = color.tie;
    p.dither = s.dither && !isFloatBuffer(fb);
    p.eqRgb = p.eqAlpha = BlendEquation::Add;
    p.srcRgb = p.srcAlpha = BlendFactor::One;
    p.dstRgb = p.dstAlpha = BlendFactor::Zero;
    p.arith8 = BlendArith8::Exact;
    if (!s.enabled) return p;
    if (s.dstRgb == BlendFactor::SrcAlphaSaturate || s.dstAlpha == BlendFactor::SrcAlphaSaturate)
        TETRAST_UNSUPPORTED("SRC_ALPHA_SATURATE as a destination blend factor (source only)");
    if (isFloatBuffer(fb)) {
        const bool ok = blend.floatBlend == FloatBlend::All ||
                        (blend.floatBlend == FloatBlend::Half && fb == ColorFormat::RGBA16F);
        if (!ok)
            TETRAST_UNSUPPORTED(fmt::format(
                "blending into a {} colour buffer (blend.float={}: this profile's float buffers "
                "{})",
                toString(fb), toString(blend.floatBlend),
                blend.floatBlend == FloatBlend::None ? "cannot blend (NV_float_buffer)"
                                                     : "blend only in fp16"));
    }
    p.blend = 1;
    p.eqRgb = s.equationRgb;
    p.eqAlpha = s.equationAlpha;
    p.srcRgb = s.srcRgb;
    p.dstRgb = s.dstRgb;
    p.srcAlpha = s.srcAlpha;
    p.dstAlpha = s.dstAlpha;
    // MIN/MAX ignore factors: normalise them away so equivalent states share a key.
    if (p.eqRgb == BlendEquation::Min || p.eqRgb == BlendEquation::Max) {
        p.srcRgb = BlendFactor::One;
        p.dstRgb = BlendFactor::One;
    }
    if (p.eqAlpha == BlendEquation::Min || p.eqAlpha == BlendEquation::Max) {
        p.srcAlpha = BlendFactor::One;
        p.dstAlpha = BlendFactor::One;
    }
    p.arith8 = isFloatBuffer(fb) ? BlendArith8::Exact : blend.arith8;
    for (size_t c = 0; c < 4; ++c) {
        const float k = s.constant[c];
        if (isFloatBuffer(fb)) {
            p.constant[c] = static_cast<double>(k);
        } else {
            p.constantCode[c] =
                static_cast<int32_t>(encodeUnorm(static_cast<double>(k), 8, color.tie));
        }
    }
    return p;
}

int ditherThreshold(int x, int y) noexcept {
    // 4×4 Bayer matrix, indexed [y & 3][x & 3].
    static constexpr int kBayer[4][4] = {
        {0, 8, 2, 10}, {12, 4, 14, 6}, {3, 11, 1, 9}, {15, 7, 13, 5}};
    return kBayer[y & 3][x & 3];
}

int blend8(BlendEquation eq, int s, int d, int srcF, int dstF, BlendArith8 arith, FixRound tie,
           int ditherB) noexcept {
    if (eq == BlendEquation::Min) return s < d ? s : d;
    if (eq == BlendEquation::Max) return s > d ? s : d;
    if (arith == BlendArith8::Exact) {
        // N/255 is the result in units of 1/255 (N = Σ ± c·F, exact).
        int64_t N;
        switch (eq) {
            case BlendEquation::Subtract:
                N = int64_t{s} * srcF - int64_t{d} * dstF;
                break;
            case BlendEquation::ReverseSubtract:
                N = int64_t{d} * dstF - int64_t{s} * srcF;
                break;
            default:
                N = int64_t{s} * srcF + int64_t{d} * dstF;
                break;
        }
        if (N <= 0) return 0;
        // N > 0 here and N/255 is never a tie (2N is even, 255·odd is odd), so both nearest
        // rules give (2N + 255)/510; the truncating rules give N/255.
        int64_t k;
        if (ditherB >= 0) {
            k = (32 * N + 255 * (2 * ditherB + 1)) / 8160;
        } else if (tie == FixRound::NearestHalfUp || tie == FixRound::NearestEven) {
            k = (2 * N + 255) / 510;
        } else {
            k = N / 255;
        }
        return static_cast<int>(k > 255 ? 255 : k);
    }
    const int64_t fs = srcF + (srcF >> 7), fd = dstF + (dstF >> 7);
    int64_t X;
    switch (eq) {
        case BlendEquation::Subtract:
            X = s * fs - d * fd;
            break;
        case BlendEquation::ReverseSubtract:
            X = d * fd - s * fs;
            break;
        default:
            X = s * fs + d * fd;
            break;
    }
    if (X <= 0) return 0;
    if (ditherB >= 0) X += 8 * (2 * ditherB + 1);
    const int64_t k = X >> 8;
    return static_cast<int>(k > 255 ? 255 : k);
}

namespace {

inline int factor8(BlendFactor f, int c, const int s[4], const int d[4], const int32_t k[4]) {
    switch (f) {
        case BlendFactor::Zero:
            return 0;
        case BlendFactor::One:
            return 255;
        case BlendFactor::SrcColor:
            return s[c];
        case BlendFactor::OneMinusSrcColor:
            return 255 - s[c];
        case BlendFactor::DstColor:
            return d[c];
        case BlendFactor::OneMinusDstColor:
            return 255 - d[c];
        case BlendFactor::SrcAlpha:
            return s[3];
        case BlendFactor::OneMinusSrcAlpha:
            return 255 - s[3];
        case BlendFactor::DstAlpha:
            return d[3];
        case BlendFactor::OneMinusDstAlpha:
            return 255 - d[3];
        case BlendFactor::ConstantColor:
            return k[c];
        case BlendFactor::OneMinusConstantColor:
            return 255 - k[c];
        case BlendFactor::ConstantAlpha:
            return k[3];
        case BlendFactor::OneMinusConstantAlpha:
            return 255 - k[3];
        case BlendFactor::SrcAlphaSaturate: {
            if (c == 3) return 255;
            const int f1 = 255 - d[3];
            return s[3] < f1 ? s[3] : f1;
        }
    }
    return 0;
}

template <typename F>
inline F factorF(BlendFactor f, int c, const F s[4], const F d[4], const F k[4]) {
    switch (f) {
        case BlendFactor::Zero:
            return F(0);
        case BlendFactor::One:
            return F(1);
        case BlendFactor::SrcColor:
            return s[c];
        case BlendFactor::OneMinusSrcColor:
            return F(1) - s[c];
        case BlendFactor::DstColor:
            return d[c];
        case BlendFactor::OneMinusDstColor:
            return F(1) - d[c];
        case BlendFactor::SrcAlpha:
            return s[3];
        case BlendFactor::OneMinusSrcAlpha:
            return F(1) - s[3];
        case BlendFactor::DstAlpha:
            return d[3];
        case BlendFactor::OneMinusDstAlpha:
            return F(1) - d[3];
        case BlendFactor::ConstantColor:
            return k[c];
        case BlendFactor::OneMinusConstantColor:
            return F(1) - k[c];
        case BlendFactor::ConstantAlpha:
            return k[3];
        case BlendFactor::OneMinusConstantAlpha:
            return F(1) - k[3];
        case BlendFactor::SrcAlphaSaturate: {
            if (c == 3) return F(1);
            const F f1 = F(1) - d[3];
            return s[3] < f1 ? s[3] : f1;
        }
    }
    return F(0);
}

template <typename F>
inline F blendF(BlendEquation eq, F s, F d, F fs, F fd) {
    switch (eq) {
        case BlendEquation::Add:
            return s * fs + d * fd;
        case BlendEquation::Subtract:
            return s * fs - d * fd;
        case BlendEquation::ReverseSubtract:
            return d * fd - s * fs;
        case BlendEquation::Min:
            return s < d ? s : d;
        case BlendEquation::Max:
            return s > d ? s : d;
    }
    return s;
}

// Float-buffer write/blend in arithmetic type F (binary32 for RGBA16F/RGBA32F, binary64 for
// RGBA64F).
template <typename F, typename T>
inline void writeFloatLane(const ColorWriteParams& p, F dst[4], const T src[4]) noexcept {
    F s[4];
    for (int c = 0; c < 4; ++c) s[c] = static_cast<F>(src[c]);
    F out[4];
    if (!p.blend) {
        for (int c = 0; c < 4; ++c) out[c] = s[c];
    } else {
        F k[4];
        for (int c = 0; c < 4; ++c) k[c] = static_cast<F>(p.constant[static_cast<size_t>(c)]);
        for (int c = 0; c < 4; ++c) {
            const bool alpha = c == 3;
            const F fs = factorF(alpha ? p.srcAlpha : p.srcRgb, c, s, dst, k);
            const F fd = factorF(alpha ? p.dstAlpha : p.dstRgb, c, s, dst, k);
            out[c] = blendF(alpha ? p.eqAlpha : p.eqRgb, s[c], dst[c], fs, fd);
        }
    }
    for (int c = 0; c < 4; ++c)
        if (p.colorMask & (1u << c)) dst[c] = out[c];
}

}  // namespace

template <typename T>
void writeColorQuadGeneric(const ColorWriteParams& p, Framebuffer& fb, int x, int y,
                           const QuadColor<T>& col, uint32_t mask) noexcept {
    for (int l = 0; l < 4; ++l) {
        if (!(mask & (1u << l))) continue;
        const int px = laneX(x, l), py = laneY(y, l);
        TETRAST_DCHECK(px >= 0 && py >= 0 && px < fb.width() && py < fb.height());
        const T src[4] = {col.r[l], col.g[l], col.b[l], col.a[l]};
        switch (p.format) {
            case ColorFormat::RGBA8: {
                uint8_t* dst = fb.rgba8(px, py);
                const int B = p.dither ? ditherThreshold(px, py) : -1;
                int out[4];
                if (!p.blend) {
                    for (int c = 0; c < 4; ++c) {
                        if (B < 0) {
                            out[c] = toUnorm8(src[c], p.tie);
                        } else {
                            // ⌊c·255 + (B+½)/16⌋ = ⌊(c·8160 + 2B+1)/32⌋, exact.
                            double v = static_cast<double>(src[c]);
                            if (!(v > 0.0)) v = 0.0;
                            if (v > 1.0) v = 1.0;
                            const int64_t k = roundScaled(v, 8160, 2 * B + 1, 32, FixRound::Floor);
                            out[c] = static_cast<int>(k > 255 ? 255 : k);
                        }
                    }
                } else {
                    int s[4], d[4];
                    for (int c = 0; c < 4; ++c) {
                        s[c] = toUnorm8(src[c], p.tie);
                        d[c] = dst[c];
                    }
                    for (int c = 0; c < 4; ++c) {
                        const bool alpha = c == 3;
                        const int fs =
                            factor8(alpha ? p.srcAlpha : p.srcRgb, c, s, d, p.constantCode.data());
                        const int fd =
                            factor8(alpha ? p.dstAlpha : p.dstRgb, c, s, d, p.constantCode.data());
                        out[c] = blend8(alpha ? p.eqAlpha : p.eqRgb, s[c], d[c], fs, fd, p.arith8,
                                        p.tie, B);
                    }
                }
                for (int c = 0; c < 4; ++c)
                    if (p.colorMask & (1u << c)) dst[c] = static_cast<uint8_t>(out[c]);
                break;
            }
            case ColorFormat::RGBA16F: {
                uint16_t* dst = fb.rgba16f(px, py);
                float d[4];
                for (int c = 0; c < 4; ++c) d[c] = decodeHalf(dst[c]);
                writeFloatLane<float>(p, d, src);
                for (int c = 0; c < 4; ++c)
                    if (p.colorMask & (1u << c)) dst[c] = encodeHalf(d[c]);
                break;
            }
            case ColorFormat::RGBA32F:
                writeFloatLane<float>(p, fb.rgba32f(px, py), src);
                break;
            case ColorFormat::RGBA64F:
                writeFloatLane<double>(p, fb.rgba64f(px, py), src);
                break;
        }
    }
}

namespace {

// RGBA8 fast paths (no dither, all components written, Exact arithmetic).
template <typename T>
void writeRgba8Plain(const ColorWriteParams& p, Framebuffer& fb, int x, int y,
                     const QuadColor<T>& col, uint32_t mask) noexcept {
    for (int l = 0; l < 4; ++l) {
        if (!(mask & (1u << l))) continue;
        uint8_t* dst = fb.rgba8(laneX(x, l), laneY(y, l));
        dst[0] = toUnorm8(col.r[l], p.tie);
        dst[1] = toUnorm8(col.g[l], p.tie);
        dst[2] = toUnorm8(col.b[l], p.tie);
        dst[3] = toUnorm8(col.a[l], p.tie);
    }
}

enum class Fast8 { OneInvSrcAlpha, SrcAlphaInvSrcAlpha, OneOne };

template <Fast8 kMode, typename T>
void writeRgba8Blend(const ColorWriteParams& p, Framebuffer& fb, int x, int y,
                     const QuadColor<T>& col, uint32_t mask) noexcept {
    for (int l = 0; l < 4; ++l) {
        if (!(mask & (1u << l))) continue;
        uint8_t* dst = fb.rgba8(laneX(x, l), laneY(y, l));
        const int s[4] = {toUnorm8(col.r[l], p.tie), toUnorm8(col.g[l], p.tie),
                          toUnorm8(col.b[l], p.tie), toUnorm8(col.a[l], p.tie)};
        const int as = s[3];
        for (int c = 0; c < 4; ++c) {
            const int d = dst[c];
            int v;
            if constexpr (kMode == Fast8::OneInvSrcAlpha) {
                v = blend8OneInvSrcAlpha(s[c], d, as);
            } else if constexpr (kMode == Fast8::SrcAlphaInvSrcAlpha) {
                v = div255Round(s[c] * as + d * (255 - as));
            } else {
                v = s[c] + d;
                v = v > 255 ? 255 : v;
            }
            dst[c] = static_cast<uint8_t>(v);
        }
    }
}

// RGBA16F ONE/ONE_MINUS_SRC_ALPHA (nv40 back-to-front compositing): c = s + d·(1 − As) in
// binary32 — the generic routine's s·1 + d·(1 − As) with the exact multiplication by one
// dropped — then one RNE encode.
template <typename T>
void writeRgba16fOver(const ColorWriteParams&, Framebuffer& fb, int x, int y,
                      const QuadColor<T>& col, uint32_t mask) noexcept {
    for (int l = 0; l < 4; ++l) {
        if (!(mask & (1u << l))) continue;
        uint16_t* dst = fb.rgba16f(laneX(x, l), laneY(y, l));
        const float s[4] = {static_cast<float>(col.r[l]), static_cast<float>(col.g[l]),
                            static_cast<float>(col.b[l]), static_cast<float>(col.a[l])};
        const float k = 1.f - s[3];
        for (int c = 0; c < 4; ++c) dst[c] = encodeHalf(s[c] + decodeHalf(dst[c]) * k);
    }
}

#if TETRAST_HAVE_F16C_CODE
// The same with the binary16 conversions in hardware (half_f16c.h, bit-identical to
// decodeHalf / encodeHalf) and the four components of a pixel in one register: the
// multiplication and the addition are the same binary32 operations lane by lane.
template <typename T>
TETRAST_F16C void writeRgba16fOverF16c(const ColorWriteParams&, Framebuffer& fb, int x, int y,
                                       const QuadColor<T>& col, uint32_t mask) noexcept {
    const __m128 one = _mm_set1_ps(1.f);
    for (int l = 0; l < 4; ++l) {
        if (!(mask & (1u << l))) continue;
        uint16_t* dst = fb.rgba16f(laneX(x, l), laneY(y, l));
        const __m128 s = _mm_setr_ps(static_cast<float>(col.r[l]), static_cast<float>(col.g[l]),
                                     static_cast<float>(col.b[l]), static_cast<float>(col.a[l]));
        const __m128 k = _mm_sub_ps(one, _mm_shuffle_ps(s, s, _MM_SHUFFLE(3, 3, 3, 3)));
        const __m128 d = decodeHalf4F16c(dst);
        // The NaN payloads of the scalar routine (d·k, then the product + s: the product is
        // the first source of the addition, d of the multiplication).
        const __m128 prod = firstNaN(d, k, _mm_mul_ps(d, k));
        storeHalf4(dst, encodeHalf4F16c(firstNaN(prod, s, _mm_add_ps(prod, s))));
    }
}
#endif

bool uniformBlend(const ColorWriteParams& p, BlendFactor src, BlendFactor dst) {
    return p.eqRgb == BlendEquation::Add && p.eqAlpha == BlendEquation::Add && p.srcRgb == src &&
           p.srcAlpha == src && p.dstRgb == dst && p.dstAlpha == dst;
}

}  // namespace

template <typename T>
ColorWriteFn<T> chooseColorWrite(const ColorWriteParams& p, bool hardwareHalf) noexcept {
    if (p.format == ColorFormat::RGBA8 && !p.dither && p.colorMask == 0xF &&
        p.arith8 == BlendArith8::Exact) {
        if (!p.blend) return &writeRgba8Plain<T>;
        if (uniformBlend(p, BlendFactor::One, BlendFactor::OneMinusSrcAlpha))
            return &writeRgba8Blend<Fast8::OneInvSrcAlpha, T>;
        if (uniformBlend(p, BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha))
            return &writeRgba8Blend<Fast8::SrcAlphaInvSrcAlpha, T>;
        if (uniformBlend(p, BlendFactor::One, BlendFactor::One))
            return &writeRgba8Blend<Fast8::OneOne, T>;
    }
    if (p.format == ColorFormat::RGBA16F && p.blend && p.colorMask == 0xF &&
        uniformBlend(p, BlendFactor::One, BlendFactor::OneMinusSrcAlpha)) {
#if TETRAST_HAVE_F16C_CODE
        if (hardwareHalf && f16cAvailable()) return &writeRgba16fOverF16c<T>;
#endif
        return &writeRgba16fOver<T>;
    }
    return &writeColorQuadGeneric<T>;
}

template uint32_t alphaTestQuad<float>(const AlphaTestParams&, const float[4], uint32_t) noexcept;
template uint32_t alphaTestQuad<double>(const AlphaTestParams&, const double[4], uint32_t) noexcept;
template uint32_t depthTestQuad<float>(const DepthTestParams&, Framebuffer&, int, int,
                                       const float[4], uint32_t) noexcept;
template uint32_t depthTestQuad<double>(const DepthTestParams&, Framebuffer&, int, int,
                                        const double[4], uint32_t) noexcept;
template void writeColorQuadGeneric<float>(const ColorWriteParams&, Framebuffer&, int, int,
                                           const QuadColor<float>&, uint32_t) noexcept;
template void writeColorQuadGeneric<double>(const ColorWriteParams&, Framebuffer&, int, int,
                                            const QuadColor<double>&, uint32_t) noexcept;
template <typename T>
ColorWriteFn<T> chooseColorWrite(const ColorWriteParams& p) noexcept {
    return chooseColorWrite<T>(p, true);
}

template ColorWriteFn<float> chooseColorWrite<float>(const ColorWriteParams&, bool) noexcept;
template ColorWriteFn<double> chooseColorWrite<double>(const ColorWriteParams&, bool) noexcept;
template ColorWriteFn<float> chooseColorWrite<float>(const ColorWriteParams&) noexcept;
template ColorWriteFn<double> chooseColorWrite<double>(const ColorWriteParams&) noexcept;

}  // namespace tetrast::raster
