// Shared internals of the texture units (raster/texture/*.cpp): the per-axis wrap and
// filter arithmetic, texel loads, fixed-point decode parameters and the base-format expansion
// of the generic routine, which the fast paths reuse so that they form the same numbers.
#pragma once

#include <cstring>
#include <type_traits>

#include "raster/texture.h"

namespace tetrast::raster::texture_detail {

inline int64_t floorI(double x) noexcept {
    auto t = static_cast<int64_t>(x);
    if (static_cast<double>(t) > x) --t;
    return t;
}

// NaN → 0; |s| limited so that scaled coordinates stay far inside int64.
template <typename T>
inline T sanitize(T s) noexcept {
    if (!(s == s)) return T(0);
    const T lim = T(16777216);
    if (s > lim) return lim;
    if (s < -lim) return -lim;
    return s;
}

template <typename T>
inline T clampT(T v, T lo, T hi) noexcept {
    return v < lo ? lo : (v > hi ? hi : v);
}

inline int32_t clampI(int64_t v, int32_t lo, int32_t hi) noexcept {
    return static_cast<int32_t>(v < lo ? lo : (v > hi ? hi : v));
}

inline int32_t modI(int64_t i, int32_t n) noexcept {
    int64_t m = i % n;
    if (m < 0) m += n;
    return static_cast<int32_t>(m);
}

template <typename T>
inline T mirror(T s) noexcept {
    const int64_t fl = floorI(static_cast<double>(s));
    const T fr = s - static_cast<T>(fl);
    return (fl & 1) ? T(1) - fr : fr;
}

// Index of the NEAREST texel on one axis; −1 = border.
template <typename T>
inline int32_t nearestAxis(T s, int32_t n, WrapMode w, bool rect) noexcept {
    s = sanitize(s);
    const T nn = static_cast<T>(n);
    switch (w) {
        case WrapMode::Repeat:
            return modI(floorI(static_cast<double>(s * nn)), n);
        case WrapMode::MirroredRepeat:
            return clampI(floorI(static_cast<double>(mirror(s) * nn)), 0, n - 1);
        case WrapMode::Clamp:
        case WrapMode::ClampToEdge: {
            const T u = rect ? s : s * nn;
            return clampI(floorI(static_cast<double>(u)), 0, n - 1);
        }
        case WrapMode::ClampToBorder: {
            const T u = rect ? s : s * nn;
            const int64_t i = floorI(static_cast<double>(u));
            return (i < 0 || i >= n) ? -1 : static_cast<int32_t>(i);
        }
    }
    return 0;
}

// The two LINEAR taps on one axis: indices (−1 = border), the fixed-point weight `a` of tap 1
// in units of 2^−bits (bits > 0) or the exact α (bits = 0).
template <typename T>
struct LinearAxis {
    int32_t i0, i1;
    int32_t a;
    T alpha;
};

template <typename T>
inline LinearAxis<T> linearAxis(T s, int32_t n, WrapMode w, bool rect, int bits) noexcept {
    s = sanitize(s);
    const T nn = static_cast<T>(n);
    T u = rect ? s : s * nn;
    switch (w) {
        case WrapMode::Repeat:
            break;
        case WrapMode::MirroredRepeat:
            u = clampT(mirror(s) * nn, T(0.5), nn - T(0.5));
            break;
        case WrapMode::Clamp:
            u = clampT(u, T(0), nn);
            break;
        case WrapMode::ClampToEdge:
            u = clampT(u, T(0.5), nn - T(0.5));
            break;
        case WrapMode::ClampToBorder:
            u = clampT(u, T(-0.5), nn + T(0.5));
            break;
    }
    const T t = u - T(0.5);
    LinearAxis<T> r;
    int64_t i0;
    if (bits > 0) {
        // t·2^bits is exact in binary64 (power-of-two scale); one rounding, half up.
        const double x = static_cast<double>(t) * static_cast<double>(int64_t{1} << bits);
        int64_t tq;
        if constexpr (std::is_same_v<T, float>) {
            // x has ≤ 24 significant bits and |x| < 2^41, so x + ½ is exact in binary64 and
            // floor(x + ½) is the exact half-up rounding (the cheap form for the hot path).
            tq = floorI(x + 0.5);
        } else {
            tq = roundToInt(x, FixRound::NearestHalfUp);
        }
        i0 = tq >> bits;  // arithmetic shift: floor
        r.a = static_cast<int32_t>(tq & ((int64_t{1} << bits) - 1));
        r.alpha = static_cast<T>(r.a) / static_cast<T>(int64_t{1} << bits);
    } else {
        i0 = floorI(static_cast<double>(t));
        r.a = 0;
        r.alpha = t - static_cast<T>(i0);
    }
    const int64_t i1 = i0 + 1;
    switch (w) {
        case WrapMode::Repeat:
            r.i0 = modI(i0, n);
            r.i1 = modI(i1, n);
            break;
        case WrapMode::MirroredRepeat:
        case WrapMode::ClampToEdge:
            // Only a zero-weight tap can fall outside; keep it on the edge texel.
            r.i0 = clampI(i0, 0, n - 1);
            r.i1 = clampI(i1, 0, n - 1);
            break;
        case WrapMode::Clamp:
        case WrapMode::ClampToBorder:
            r.i0 = (i0 < 0 || i0 >= n) ? -1 : static_cast<int32_t>(i0);
            r.i1 = (i1 < 0 || i1 >= n) ? -1 : static_cast<int32_t>(i1);
            break;
    }
    return r;
}

// Raw codes of one texel (stored order); border when any index is −1.
inline void loadCodes(const SamplerParams& p, const Texture& tex, int32_t x, int32_t y, int32_t z,
                      int32_t out[4]) noexcept {
    if (x < 0 || y < 0 || z < 0) {
        for (int c = 0; c < 4; ++c) out[c] = p.borderCode[static_cast<size_t>(c)];
        return;
    }
    const uint8_t* t = tex.texelPtr(x, y, z);
    const int nc = componentCount(p.format);
    switch (p.format) {
        case TexFormat::SIGNED_RGBA8:
        case TexFormat::DSDT8:
            for (int c = 0; c < nc; ++c) out[c] = static_cast<int8_t>(t[c]);
            break;
        case TexFormat::DSDT8_MAG8:
        case TexFormat::DSDT8_MAG8_INTENSITY8:  // signed ds, dt; unsigned mag, vibrance
            for (int c = 0; c < nc; ++c) out[c] = c < 2 ? static_cast<int8_t>(t[c]) : t[c];
            break;
        case TexFormat::HILO16:
            for (int c = 0; c < 2; ++c) {
                uint16_t v;
                std::memcpy(&v, t + 2 * c, 2);
                out[c] = v;
            }
            break;
        case TexFormat::SIGNED_HILO16:
            for (int c = 0; c < 2; ++c) {
                int16_t v;
                std::memcpy(&v, t + 2 * c, 2);
                out[c] = v;
            }
            break;
        default:
            for (int c = 0; c < nc; ++c) out[c] = t[c];
            break;
    }
    for (int c = nc; c < 4; ++c) out[c] = 0;
}

template <typename T>
inline void loadFloats(const SamplerParams& p, const Texture& tex, int32_t x, int32_t y, int32_t z,
                       T out[4]) noexcept {
    if (x < 0 || y < 0 || z < 0) {
        for (int c = 0; c < 4; ++c) out[c] = static_cast<T>(p.borderFloat[static_cast<size_t>(c)]);
        return;
    }
    const uint8_t* t = tex.texelPtr(x, y, z);
    if (p.format == TexFormat::RGBA16F) {
        for (int c = 0; c < 4; ++c) {
            uint16_t h;
            std::memcpy(&h, t + 2 * c, 2);
            out[c] = static_cast<T>(decodeHalf(h));
        }
    } else {
        for (int c = 0; c < 4; ++c) {
            float f;
            std::memcpy(&f, t + 4 * c, 4);
            out[c] = static_cast<T>(f);
        }
    }
}

// Integer parameters of a fixed-point decode: value = (A·c + B)/C.
struct FixedDecode {
    int64_t A, B, C;
};
// Of one component: `sgn` = isSignedComponent(format, c).
inline FixedDecode fixedDecode(bool sgn, SignedDecode d, int bits) noexcept {
    if (!sgn) return {1, 0, (int64_t{1} << bits) - 1};
    if (d == SignedDecode::Nvidia) return {1, 0, int64_t{1} << (bits - 1)};
    return {2, 1, (int64_t{1} << bits) - 1};
}

template <typename T>
inline T decodeCode(const FixedDecode& fd, int64_t c) noexcept {
    return static_cast<T>(fd.A * c + fd.B) / static_cast<T>(fd.C);
}

// Code range on the result grid of `bits` bits (of one component, signed or not).
inline void codeRange(bool sgn, int bits, int64_t& lo, int64_t& hi) noexcept {
    if (sgn) {
        lo = -(int64_t{1} << (bits - 1));
        hi = (int64_t{1} << (bits - 1)) - 1;
    } else {
        lo = 0;
        hi = (int64_t{1} << bits) - 1;
    }
}

// The decode and result-grid parameters of every stored component of p's format.
struct ComponentGrid {
    FixedDecode fd[4];     // decode of the stored codes (componentBits bits)
    FixedDecode rd[4];     // decode on the result grid (p.resultBits bits)
    int64_t lo[4], hi[4];  // code range on the result grid
};
inline ComponentGrid componentGrid(const SamplerParams& p, int bits, int resultBits) noexcept {
    ComponentGrid g{};
    const auto d = static_cast<SignedDecode>(p.signedDecode);
    for (int c = 0; c < 4; ++c) {
        const bool sgn = isSignedComponent(p.format, c);
        g.fd[c] = fixedDecode(sgn, d, bits);
        if (resultBits > 0) {
            g.rd[c] = fixedDecode(sgn, d, resultBits);
            codeRange(sgn, resultBits, g.lo[c], g.hi[c]);
        }
    }
    return g;
}

// The specification for a quad: the 4 lanes through sampleGeneric with one filter
// (generic.cpp, next to sampleGeneric so that the lane loop calls it directly).
template <typename T>
void sampleLanesGeneric(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                        QuadColor<T>& out, bool linear) noexcept;

// LINEAR on a fixed-point format with 1..8 weight bits and a result on its own grid, in int64
// (linear_fixed.cpp): the routine of QuadPath::LinearFixed when linearFixedApplies(p).
template <typename T>
void sampleLinearFixedQuad(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                           QuadColor<T>& out) noexcept;

// State tests of the fast paths (sampler.cpp; quadPathFor combines them):
// the int64 fixed-point routine applies to a LINEAR quad of this sampler;
bool linearFixedApplies(const SamplerParams& p) noexcept;
// the HILO16 CLAMP_TO_EDGE routine applies to a LINEAR quad of this sampler.
bool hilo16EdgeApplies(const SamplerParams& p) noexcept;

}  // namespace tetrast::raster::texture_detail

namespace tetrast::raster {

template <typename T>
std::array<T, 4> expandBaseFormat(BaseFormat base, TexConsumer consumer,
                                  const std::array<T, 4>& c) noexcept {
    switch (base) {
        case BaseFormat::Rgba:
            return c;
        case BaseFormat::LuminanceAlpha:
            return {c[0], c[0], c[0], c[1]};
        case BaseFormat::Luminance:
            return {c[0], c[0], c[0], T(1)};
        case BaseFormat::Intensity:
            return {c[0], c[0], c[0], c[0]};
        case BaseFormat::Alpha:
            return consumer == TexConsumer::TextureShader
                       ? std::array<T, 4>{T(1), T(1), T(1), c[0]}
                       : std::array<T, 4>{T(0), T(0), T(0), c[0]};
        case BaseFormat::Hilo:
            switch (consumer) {
                case TexConsumer::Combiner:
                    return {T(0), T(0), T(0), T(0)};
                case TexConsumer::TextureShader:
                    return {c[0], c[1], T(0), T(0)};
                case TexConsumer::FragmentProgram:
                    return {c[0], c[1], T(1), T(1)};
            }
            return c;
        case BaseFormat::DsdtMag:
            switch (consumer) {
                case TexConsumer::Combiner:
                    return {T(0), T(0), T(0), T(0)};
                case TexConsumer::TextureShader:
                    return {c[0], c[1], c[2], T(0)};
                case TexConsumer::FragmentProgram:  // like HILO: the missing w reads 1
                    return {c[0], c[1], c[2], T(1)};
            }
            return c;
        case BaseFormat::DsdtMagIntensity:
            // Table 3.E: only the vibrance reaches the combiners, as alpha.
            return consumer == TexConsumer::Combiner ? std::array<T, 4>{T(0), T(0), T(0), c[3]} : c;
    }
    return c;
}

}  // namespace tetrast::raster
