// Texture units — see texture.h (pipeline-semantics.md §5).
#include "raster/texture.h"

#include <fmt/format.h>

#include <bit>
#include <cstring>
#include <string>
#include <type_traits>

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

#include "core/error.h"

namespace tetrast::raster {

const char* toString(TexFormat f) {
    switch (f) {
        case TexFormat::RGBA8:
            return "RGBA8";
        case TexFormat::LA8:
            return "LUMINANCE8_ALPHA8";
        case TexFormat::L8:
            return "LUMINANCE8";
        case TexFormat::A8:
            return "ALPHA8";
        case TexFormat::I8:
            return "INTENSITY8";
        case TexFormat::HILO16:
            return "HILO16";
        case TexFormat::SIGNED_HILO16:
            return "SIGNED_HILO16";
        case TexFormat::SIGNED_RGBA8:
            return "SIGNED_RGBA8";
        case TexFormat::RGBA16F:
            return "RGBA16F";
        case TexFormat::RGBA32F:
            return "RGBA32F";
        case TexFormat::DSDT8:
            return "DSDT8";
        case TexFormat::DSDT8_MAG8:
            return "DSDT8_MAG8";
        case TexFormat::DSDT8_MAG8_INTENSITY8:
            return "DSDT8_MAG8_INTENSITY8";
    }
    return "?";
}
const char* toString(WrapMode w) {
    switch (w) {
        case WrapMode::Repeat:
            return "REPEAT";
        case WrapMode::Clamp:
            return "CLAMP";
        case WrapMode::ClampToEdge:
            return "CLAMP_TO_EDGE";
        case WrapMode::ClampToBorder:
            return "CLAMP_TO_BORDER";
        case WrapMode::MirroredRepeat:
            return "MIRRORED_REPEAT";
    }
    return "?";
}
const char* toString(TexFilter f) {
    switch (f) {
        case TexFilter::Nearest:
            return "NEAREST";
        case TexFilter::Linear:
            return "LINEAR";
        case TexFilter::NearestMipmapNearest:
            return "NEAREST_MIPMAP_NEAREST";
        case TexFilter::LinearMipmapNearest:
            return "LINEAR_MIPMAP_NEAREST";
        case TexFilter::NearestMipmapLinear:
            return "NEAREST_MIPMAP_LINEAR";
        case TexFilter::LinearMipmapLinear:
            return "LINEAR_MIPMAP_LINEAR";
    }
    return "?";
}

BaseFormat baseFormat(TexFormat f) noexcept {
    switch (f) {
        case TexFormat::RGBA8:
        case TexFormat::SIGNED_RGBA8:
        case TexFormat::RGBA16F:
        case TexFormat::RGBA32F:
            return BaseFormat::Rgba;
        case TexFormat::LA8:
            return BaseFormat::LuminanceAlpha;
        case TexFormat::L8:
            return BaseFormat::Luminance;
        case TexFormat::A8:
            return BaseFormat::Alpha;
        case TexFormat::I8:
            return BaseFormat::Intensity;
        case TexFormat::HILO16:
        case TexFormat::SIGNED_HILO16:
        case TexFormat::DSDT8:  // two signed components, never a colour: as HILO
            return BaseFormat::Hilo;
        case TexFormat::DSDT8_MAG8:
            return BaseFormat::DsdtMag;
        case TexFormat::DSDT8_MAG8_INTENSITY8:
            return BaseFormat::DsdtMagIntensity;
    }
    return BaseFormat::Rgba;
}
int componentCount(TexFormat f) noexcept {
    switch (baseFormat(f)) {
        case BaseFormat::Rgba:
        case BaseFormat::DsdtMagIntensity:
            return 4;
        case BaseFormat::DsdtMag:
            return 3;
        case BaseFormat::LuminanceAlpha:
        case BaseFormat::Hilo:
            return 2;
        default:
            return 1;
    }
}
bool isSignedFormat(TexFormat f) noexcept {
    return f == TexFormat::SIGNED_HILO16 || f == TexFormat::SIGNED_RGBA8 || f == TexFormat::DSDT8 ||
           f == TexFormat::DSDT8_MAG8 || f == TexFormat::DSDT8_MAG8_INTENSITY8;
}
bool isSignedComponent(TexFormat f, int c) noexcept {
    if (f == TexFormat::DSDT8_MAG8 || f == TexFormat::DSDT8_MAG8_INTENSITY8) return c < 2;
    return isSignedFormat(f);
}
bool isFloatFormat(TexFormat f) noexcept {
    return f == TexFormat::RGBA16F || f == TexFormat::RGBA32F;
}
int componentBits(TexFormat f) noexcept {
    switch (f) {
        case TexFormat::HILO16:
        case TexFormat::SIGNED_HILO16:
        case TexFormat::RGBA16F:
            return 16;
        case TexFormat::RGBA32F:
            return 32;
        default:
            return 8;
    }
}
size_t texelBytes(TexFormat f) noexcept {
    return static_cast<size_t>(componentCount(f) * componentBits(f) / 8);
}

// ---- Texture ---------------------------------------------------------------------------------

Texture::Texture(TexTarget target, TexFormat format, int width, int height, int depth)
    : target_(target), format_(format), size_{width, height, depth} {
    const int dims = target == TexTarget::Tex1D ? 1 : target == TexTarget::Tex3D ? 3 : 2;
    const int maxSize = target == TexTarget::Tex3D ? 1024 : 4096;
    static const char* kAxis[3] = {"width", "height", "depth"};
    if (target == TexTarget::CubeMap && (width != height || depth != 6))
        throw InputError(fmt::format(
            "cube map texture {}x{}x{}: expected square faces and depth 6 (the faces +X, -X, "
            "+Y, -Y, +Z, -Z)",
            width, height, depth));
    for (int a = 0; a < 3; ++a) {
        const int n = size_[static_cast<size_t>(a)];
        if (target == TexTarget::CubeMap && a == 2) continue;  // the 6 faces
        if (a < dims) {
            if (n < 1 || n > maxSize)
                throw InputError(
                    fmt::format("texture {} = {}: expected 1..{}", kAxis[a], n, maxSize));
        } else if (n != 1) {
            throw InputError(fmt::format("texture {} = {}: a {}D texture has {} 1", kAxis[a], n,
                                         dims, kAxis[a]));
        }
    }
    const size_t bytes = texelCount() * texelBytes(format);
    constexpr size_t kMaxBytes = size_t{1} << 31;  // 2 GiB: a clear error, not a bad_alloc
    if (bytes > kMaxBytes)
        throw InputError(
            fmt::format("texture {}x{}x{} {} needs {} MiB: more than the {} MiB "
                        "limit of one texture",
                        width, height, depth, toString(format), bytes >> 20, kMaxBytes >> 20));
    data_.assign(bytes, 0);
}

size_t Texture::texelCount() const {
    return static_cast<size_t>(size_[0]) * static_cast<size_t>(size_[1]) *
           static_cast<size_t>(size_[2]);
}

void Texture::uploadFloat(std::span<const float> values, const TextureKnobs& knobs) {
    const size_t nc = static_cast<size_t>(componentCount(format_));
    if (values.size() != texelCount() * nc)
        throw InputError(fmt::format(
            "texture upload ({}, {}x{}x{}): expected {} floats ({} per "
            "texel), got {}",
            toString(format_), size_[0], size_[1], size_[2], texelCount() * nc, nc, values.size()));
    for (size_t i = 0; i < values.size(); ++i) {
        const float v = values[i];
        if (v != v)
            throw InputError(fmt::format("texture upload ({}): texel {} component {} is NaN",
                                         toString(format_), i / nc, i % nc));
        uint8_t* dst = data_.data() + i * static_cast<size_t>(componentBits(format_) / 8);
        switch (format_) {
            case TexFormat::RGBA8:
            case TexFormat::LA8:
            case TexFormat::L8:
            case TexFormat::A8:
            case TexFormat::I8:
                *dst = encodeUnorm8(v, knobs.uploadRound);  // = encodeUnorm(v, 8), float path
                break;
            case TexFormat::SIGNED_RGBA8:
            case TexFormat::DSDT8: {
                const auto c = static_cast<int8_t>(
                    encodeSnorm(static_cast<double>(v), 8, knobs.signedDecode, knobs.uploadRound));
                std::memcpy(dst, &c, 1);
                break;
            }
            case TexFormat::DSDT8_MAG8:
            case TexFormat::DSDT8_MAG8_INTENSITY8:
                if (isSignedComponent(format_, static_cast<int>(i % nc))) {
                    const auto c = static_cast<int8_t>(encodeSnorm(
                        static_cast<double>(v), 8, knobs.signedDecode, knobs.uploadRound));
                    std::memcpy(dst, &c, 1);
                } else {
                    *dst = encodeUnorm8(v, knobs.uploadRound);
                }
                break;
            case TexFormat::HILO16: {
                const uint16_t c = encodeUnorm16(v, knobs.uploadRound);
                std::memcpy(dst, &c, 2);
                break;
            }
            case TexFormat::SIGNED_HILO16: {
                const auto c = static_cast<int16_t>(
                    encodeSnorm(static_cast<double>(v), 16, knobs.signedDecode, knobs.uploadRound));
                std::memcpy(dst, &c, 2);
                break;
            }
            case TexFormat::RGBA16F: {
                const uint16_t h = encodeHalf(v);
                std::memcpy(dst, &h, 2);
                break;
            }
            case TexFormat::RGBA32F:
                std::memcpy(dst, &v, 4);
                break;
        }
    }
}

void Texture::uploadRaw(std::span<const uint8_t> bytes) {
    if (bytes.size() != data_.size())
        throw InputError(fmt::format("texture raw upload ({}, {}x{}x{}): expected {} bytes, got {}",
                                     toString(format_), size_[0], size_[1], size_[2], data_.size(),
                                     bytes.size()));
    std::memcpy(data_.data(), bytes.data(), bytes.size());
}

// ---- sampler derivation ----------------------------------------------------------------------

float magMinSwitch(TexFilter minFilter, TexFilter magFilter) noexcept {
    if (magFilter == TexFilter::Linear && (minFilter == TexFilter::NearestMipmapNearest ||
                                           minFilter == TexFilter::NearestMipmapLinear))
        return 0.5f;
    return 0.f;
}

namespace {

bool isMipmapFilter(TexFilter f) { return f != TexFilter::Nearest && f != TexFilter::Linear; }

int formatCodeBits(TexFormat f) { return componentBits(f); }

}  // namespace

SamplerParams deriveSampler(const Texture& tex, const SamplerState& state,
                            const TextureKnobs& knobs, TexConsumer consumer) {
    if (tex.texelCount() == 0 || tex.raw().empty())
        TETRAST_UNSUPPORTED("sampling an empty (never created) texture");
    if (isMipmapFilter(state.minFilter))
        TETRAST_UNSUPPORTED(
            fmt::format("texture min filter {}: mipmaps are not emulated (use "
                        "NEAREST or LINEAR)",
                        toString(state.minFilter)));
    if (isMipmapFilter(state.magFilter))
        TETRAST_UNSUPPORTED(fmt::format("texture mag filter {}: only NEAREST or LINEAR exist",
                                        toString(state.magFilter)));
    if (state.lodBias != 0.f)
        TETRAST_UNSUPPORTED(
            fmt::format("texture LOD bias {}: without mipmaps only 0 is emulated", state.lodBias));
    if (tex.target() == TexTarget::CubeMap && state.minFilter != state.magFilter)
        TETRAST_UNSUPPORTED(
            fmt::format("cube map with min filter {} and mag filter {}: the magnification "
                        "switch of a cube map is not emulated (use equal filters)",
                        toString(state.minFilter), toString(state.magFilter)));
    const bool anyLinear =
        state.minFilter == TexFilter::Linear || state.magFilter == TexFilter::Linear;
    if (isFloatFormat(tex.format()) && anyLinear && !knobs.floatLinear)
        TETRAST_UNSUPPORTED(
            fmt::format("LINEAR filtering of a {} texture: this profile's float "
                        "textures are NEAREST-only (tex.float_linear=false, "
                        "NV_float_buffer)",
                        toString(tex.format())));
    if (knobs.weightBits < 0 || knobs.weightBits > 16)
        throw InputError(
            fmt::format("tex.weight_bits = {}: expected 0 (exact) .. 16", knobs.weightBits));
    if (knobs.resultBits8 < 0 || knobs.resultBits8 > 24)
        throw InputError(
            fmt::format("tex.result_bits8 = {}: expected 0 (none) .. 24", knobs.resultBits8));
    if (knobs.resultBits16 < 0 || knobs.resultBits16 > 24)
        throw InputError(
            fmt::format("tex.result_bits16 = {}: expected 0 (none) .. 24", knobs.resultBits16));

    SamplerParams p;
    std::memset(&p, 0, sizeof p);  // padding too: memcmp-comparable
    p.target = tex.target();
    p.format = tex.format();
    p.consumer = consumer;
    p.dims = static_cast<uint8_t>(tex.target() == TexTarget::Tex1D   ? 1
                                  : tex.target() == TexTarget::Tex3D ? 3
                                                                     : 2);
    p.minLinear = state.minFilter == TexFilter::Linear;
    p.magLinear = state.magFilter == TexFilter::Linear;
    p.weightBits = static_cast<uint8_t>(knobs.weightBits);
    p.resultBits = static_cast<uint8_t>(isFloatFormat(tex.format())         ? 0
                                        : componentBits(tex.format()) == 16 ? knobs.resultBits16
                                                                            : knobs.resultBits8);
    p.signedDecode = static_cast<uint8_t>(knobs.signedDecode);
    p.magMinSwitch =
        p.minLinear == p.magLinear ? 0.f : magMinSwitch(state.minFilter, state.magFilter);
    for (size_t a = 0; a < 3; ++a) {
        p.size[a] = tex.size(static_cast<int>(a));
        p.wrap[a] = a < p.dims ? state.wrap[a] : WrapMode::ClampToEdge;
        if (tex.target() == TexTarget::Rectangle && a < 2 &&
            (p.wrap[a] == WrapMode::Repeat || p.wrap[a] == WrapMode::MirroredRepeat))
            TETRAST_UNSUPPORTED(
                fmt::format("wrap {} on a RECTANGLE texture (NV_texture_rectangle "
                            "allows CLAMP, CLAMP_TO_EDGE, CLAMP_TO_BORDER)",
                            toString(p.wrap[a])));
    }
    // Border colour in stored component order, converted like an uploaded texel.
    const auto& bc = state.borderColor;
    std::array<float, 4> comp{};
    switch (baseFormat(tex.format())) {
        case BaseFormat::Rgba:
            comp = bc;
            break;
        case BaseFormat::LuminanceAlpha:
            comp = {bc[0], bc[3], 0.f, 0.f};
            break;
        case BaseFormat::Luminance:
        case BaseFormat::Intensity:
            comp = {bc[0], 0.f, 0.f, 0.f};
            break;
        case BaseFormat::Alpha:
            comp = {bc[3], 0.f, 0.f, 0.f};
            break;
        case BaseFormat::Hilo:
            comp = {bc[0], bc[1], 0.f, 0.f};
            break;
        case BaseFormat::DsdtMag:  // (ds, dt, mag) from (r, g, b)
            comp = {bc[0], bc[1], bc[2], 0.f};
            break;
        case BaseFormat::DsdtMagIntensity:
            comp = bc;
            break;
    }
    const int bits = formatCodeBits(tex.format());
    for (size_t c = 0; c < 4; ++c) {
        const float v = comp[c] != comp[c] ? 0.f : comp[c];
        if (isFloatFormat(tex.format())) {
            p.borderFloat[c] = tex.format() == TexFormat::RGBA16F ? quantizeHalf(v) : v;
        } else if (isSignedComponent(tex.format(), static_cast<int>(c))) {
            p.borderCode[c] =
                encodeSnorm(static_cast<double>(v), bits, knobs.signedDecode, knobs.uploadRound);
        } else {
            p.borderCode[c] =
                static_cast<int32_t>(encodeUnorm(static_cast<double>(v), bits, knobs.uploadRound));
        }
    }
    return p;
}

// ---- sampling --------------------------------------------------------------------------------

namespace {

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

}  // namespace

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

namespace {

// The face of a cube-map direction and its face coordinates (texture.h, sampleGeneric).
template <typename T>
int cubeFace(T rx, T ry, T rz, T& s, T& t) noexcept {
    if (!(rx == rx)) rx = T(0);
    if (!(ry == ry)) ry = T(0);
    if (!(rz == rz)) rz = T(0);
    const T ax = rx < T(0) ? -rx : rx, ay = ry < T(0) ? -ry : ry, az = rz < T(0) ? -rz : rz;
    int face;
    T sc, tc, ma;
    if (ax >= ay && ax >= az) {
        face = rx < T(0) ? 1 : 0;
        sc = rx < T(0) ? rz : -rz;
        tc = -ry;
        ma = ax;
    } else if (ay >= az) {
        face = ry < T(0) ? 3 : 2;
        sc = rx;
        tc = ry < T(0) ? -rz : rz;
        ma = ay;
    } else {
        face = rz < T(0) ? 5 : 4;
        sc = rz < T(0) ? -rx : rx;
        tc = -ry;
        ma = az;
    }
    // ma = 0 (the zero direction): 0/0 = NaN samples as coordinate 0 (sanitize).
    s = (sc / ma + T(1)) * T(0.5);
    t = (tc / ma + T(1)) * T(0.5);
    return face;
}

template <typename T>
std::array<T, 4> sampleImage(const SamplerParams& p, const Texture& tex, T s, T t, T r, bool linear,
                             int32_t layer) noexcept;

}  // namespace

template <typename T>
std::array<T, 4> sampleGeneric(const SamplerParams& p, const Texture& tex, T s, T t, T r,
                               bool linear) noexcept {
    if (p.target == TexTarget::CubeMap) {
        T fs, ft;
        const int face = cubeFace(s, t, r, fs, ft);
        return sampleImage(p, tex, fs, ft, T(0), linear, face);
    }
    return sampleImage(p, tex, s, t, r, linear, 0);
}

namespace {

// One image of the texture: `layer` is the z slice of a 2D image (the cube face; 0 else).
template <typename T>
std::array<T, 4> sampleImage(const SamplerParams& p, const Texture& tex, T s, T t, T r, bool linear,
                             int32_t layer) noexcept {
    const bool rect = p.target == TexTarget::Rectangle;
    const int dims = p.dims;
    const T coord[3] = {s, t, r};
    const bool isFloat = isFloatFormat(p.format);
    const int nc = componentCount(p.format);
    std::array<T, 4> comps{T(0), T(0), T(0), T(0)};

    if (!linear) {
        int32_t idx[3] = {0, 0, layer};
        for (int a = 0; a < dims; ++a)
            idx[a] = nearestAxis(coord[a], p.size[static_cast<size_t>(a)],
                                 p.wrap[static_cast<size_t>(a)], rect);
        if (isFloat) {
            T v[4];
            loadFloats(p, tex, idx[0], idx[1], idx[2], v);
            for (int c = 0; c < 4; ++c) comps[static_cast<size_t>(c)] = v[c];
        } else {
            const ComponentGrid g = componentGrid(p, componentBits(p.format), 0);
            int32_t codes[4];
            loadCodes(p, tex, idx[0], idx[1], idx[2], codes);
            for (int c = 0; c < nc; ++c)
                comps[static_cast<size_t>(c)] = decodeCode<T>(g.fd[c], codes[c]);
        }
        return expandBaseFormat(baseFormat(p.format), p.consumer, comps);
    }

    LinearAxis<T> ax[3];
    for (int a = 0; a < 3; ++a) {
        if (a < dims) {
            ax[a] = linearAxis(coord[a], p.size[static_cast<size_t>(a)],
                               p.wrap[static_cast<size_t>(a)], rect, p.weightBits);
        } else {
            ax[a] = LinearAxis<T>{0, 0, 0, T(0)};
        }
    }
    const int nx = 2, ny = dims >= 2 ? 2 : 1, nz = dims >= 3 ? 2 : 1;
    const int b = p.weightBits;

    if (isFloat || b == 0) {
        // Weighted sum in T, taps in order i fastest, weight (wi·wj)·wk.
        const ComponentGrid g =
            isFloat ? ComponentGrid{} : componentGrid(p, componentBits(p.format), p.resultBits);
        T acc[4] = {T(0), T(0), T(0), T(0)};
        for (int k = 0; k < nz; ++k) {
            const T wk = nz == 1 ? T(1) : (k ? ax[2].alpha : T(1) - ax[2].alpha);
            const int32_t iz = nz == 1 ? layer : (k ? ax[2].i1 : ax[2].i0);
            for (int j = 0; j < ny; ++j) {
                const T wj = ny == 1 ? T(1) : (j ? ax[1].alpha : T(1) - ax[1].alpha);
                const int32_t iy = ny == 1 ? 0 : (j ? ax[1].i1 : ax[1].i0);
                for (int i = 0; i < nx; ++i) {
                    const T wi = i ? ax[0].alpha : T(1) - ax[0].alpha;
                    const int32_t ix = i ? ax[0].i1 : ax[0].i0;
                    const T w = (wi * wj) * wk;
                    T v[4];
                    if (isFloat) {
                        loadFloats(p, tex, ix, iy, iz, v);
                    } else {
                        int32_t codes[4];
                        loadCodes(p, tex, ix, iy, iz, codes);
                        for (int c = 0; c < 4; ++c) v[c] = decodeCode<T>(g.fd[c], codes[c]);
                    }
                    for (int c = 0; c < nc; ++c) acc[c] = acc[c] + w * v[c];
                }
            }
        }
        if (!isFloat && p.resultBits > 0) {
            // Round the filtered value onto the result grid (half up).
            for (int c = 0; c < nc; ++c) {
                // code = round((v·C' − B)/A)
                const FixedDecode& rd = g.rd[c];
                const double x = (static_cast<double>(acc[c]) * static_cast<double>(rd.C) -
                                  static_cast<double>(rd.B)) /
                                 static_cast<double>(rd.A);
                int64_t code = roundToInt(x, FixRound::NearestHalfUp);
                code = code < g.lo[c] ? g.lo[c] : (code > g.hi[c] ? g.hi[c] : code);
                acc[c] = decodeCode<T>(rd, code);
            }
        }
        for (int c = 0; c < nc; ++c) comps[static_cast<size_t>(c)] = acc[c];
        return expandBaseFormat(baseFormat(p.format), p.consumer, comps);
    }

    // Fixed-point format, quantised weights: exact integer sum S = Σ w·code, W = 2^(dims·b).
    const int64_t one = int64_t{1} << b;
    Int128 S[4] = {0, 0, 0, 0};
    for (int k = 0; k < nz; ++k) {
        const int64_t wk = nz == 1 ? 1 : (k ? ax[2].a : one - ax[2].a);
        const int32_t iz = nz == 1 ? layer : (k ? ax[2].i1 : ax[2].i0);
        for (int j = 0; j < ny; ++j) {
            const int64_t wj = ny == 1 ? 1 : (j ? ax[1].a : one - ax[1].a);
            const int32_t iy = ny == 1 ? 0 : (j ? ax[1].i1 : ax[1].i0);
            for (int i = 0; i < nx; ++i) {
                const int64_t wi = i ? ax[0].a : one - ax[0].a;
                const int32_t ix = i ? ax[0].i1 : ax[0].i0;
                int32_t codes[4];
                loadCodes(p, tex, ix, iy, iz, codes);
                const int64_t w = wi * wj * wk;
                for (int c = 0; c < nc; ++c) S[c] += static_cast<Int128>(w) * codes[c];
            }
        }
    }
    const int bits = componentBits(p.format);
    const ComponentGrid g = componentGrid(p, bits, p.resultBits);
    const Int128 W = static_cast<Int128>(1) << (dims * b);
    if (p.resultBits == 0) {
        for (int c = 0; c < nc; ++c) {
            const FixedDecode& fd = g.fd[c];
            const auto num = static_cast<double>(fd.A * S[c] + fd.B * W);
            const auto den = static_cast<double>(fd.C * W);
            comps[static_cast<size_t>(c)] = static_cast<T>(num / den);
        }
    } else {
        for (int c = 0; c < nc; ++c) {
            const FixedDecode &fd = g.fd[c], &rd = g.rd[c];
            const int64_t lo = g.lo[c], hi = g.hi[c];
            // code' = round((C'(A·S + B·W) − B·C·W) / (A·C·W)), exact. On the format's own
            // grid (C' = C) this is round(S/W) for every convention (GL: (2S+W−W)/(2W)), a
            // shift since W = 2^(dims·b).
            int64_t code;
            if (p.resultBits == bits) {
                code = static_cast<int64_t>((S[c] + (W >> 1)) >> (dims * b));  // floor
            } else {
                const Int128 num = rd.C * (fd.A * S[c] + fd.B * W) - rd.B * fd.C * W;
                const Int128 den = rd.A * fd.C * W;
                code = roundRational(num, den, FixRound::NearestHalfUp);
            }
            code = code < lo ? lo : (code > hi ? hi : code);
            comps[static_cast<size_t>(c)] = decodeCode<T>(rd, code);
        }
    }
    return expandBaseFormat(baseFormat(p.format), p.consumer, comps);
}

}  // namespace

template <typename T>
void projectCoords(const T s[4], const T t[4], const T r[4], const T q[4],
                   QuadCoords<T>& out) noexcept {
    for (int l = 0; l < 4; ++l) {
        out.s[l] = s[l] / q[l];
        out.t[l] = t[l] / q[l];
        out.r[l] = r[l] / q[l];
    }
}

bool trilinearRgba8FastPathApplies(const SamplerParams& p) noexcept {
    // 1D and 2D too: their unused axes have size 1 and CLAMP_TO_EDGE (deriveSampler), so the
    // extra taps coincide and carry weight 2^b each — the same rounded result.
    return p.target != TexTarget::Rectangle && p.target != TexTarget::CubeMap &&
           p.format == TexFormat::RGBA8 && p.minLinear && p.magLinear && p.weightBits >= 1 &&
           p.weightBits <= 8 && p.resultBits == 8;
}

namespace {

struct Unorm8Table {
    float v[256];
    Unorm8Table() {
        for (int k = 0; k < 256; ++k) v[k] = static_cast<float>(k) / 255.f;
    }
};
const Unorm8Table kUnorm8;

}  // namespace

namespace {

// SWAR: R and B (G and A) of an RGBA8 texel in the two 32-bit halves of a uint64. Every
// intermediate Σ w·c ≤ 255·2^24 < 2^32, so the halves never carry into each other.
inline void spreadTexel(const uint8_t* t, uint64_t& rb, uint64_t& ga) noexcept {
    uint32_t v;
    std::memcpy(&v, t, 4);
    rb = (v & 0xFFu) | (static_cast<uint64_t>(v & 0xFF0000u) << 16);
    ga = ((v >> 8) & 0xFFu) | (static_cast<uint64_t>(v >> 24) << 32);
}

}  // namespace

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
namespace {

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

// Called from a static initialiser (gHiloSimd), possibly before libgcc's own CPU-model
// constructor: __builtin_cpu_init first, as GCC documents for that case. libgcc reports
// AVX2 only when the OS saves the YMM state (XGETBV).
bool cpuHasAvx2() noexcept {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2");
}
#endif

// The routine in use (hilo16SimdLevel): AVX2 where the CPU has it, else SSE2.
#if TETRAST_HILO_AVX2
std::atomic<uint8_t> gHiloSimd{
    static_cast<uint8_t>(cpuHasAvx2() ? HiloSimd::Avx2 : HiloSimd::Baseline)};
#endif

template <size_t NT>
inline void hilo16Dispatch(const SamplerParams* const p[], const Texture* const tex[],
                           const QuadCoords<float>& coords,
                           QuadColor<float>* const out[]) noexcept {
#if TETRAST_HILO_AVX2
    if (gHiloSimd.load(std::memory_order_relaxed) == static_cast<uint8_t>(HiloSimd::Avx2)) {
        hilo16Avx2<NT>(p, tex, coords, out);
        return;
    }
#endif
    hilo16Sse<NT>(p, tex, coords, out);
}

}  // namespace
#endif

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

namespace {

// LINEAR on any fixed-point format with 1..8 weight bits and a result on the format's own
// grid: the generic routine's exact sum in int64 (≤ 3·8 + 16 + 1 bits) with the texel
// layout known at compile time. Identical to sampleGeneric (same axis code, same integer).
// SignMask: components stored unsigned in Store but read as signed (the DSDT_MAG formats'
// ds, dt next to an unsigned magnitude); 0 for the uniform formats, whose Store carries the
// sign.
template <typename Store, int NC, unsigned SignMask = 0, typename T>
void sampleLinearFixed(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                       QuadColor<T>& out) noexcept {
    const bool rect = p.target == TexTarget::Rectangle;
    const int dims = p.dims, b = p.weightBits;
    const int64_t one = int64_t{1} << b;
    const int shift = dims * b;
    const int64_t half = (int64_t{1} << shift) >> 1;
    const int bits = componentBits(p.format);
    const ComponentGrid g = componentGrid(p, bits, bits);
    const BaseFormat base = baseFormat(p.format);
    const T* cs[3] = {coords.s, coords.t, coords.r};
    const int nz = dims >= 3 ? 2 : 1, ny = dims >= 2 ? 2 : 1;
    for (int l = 0; l < 4; ++l) {
        LinearAxis<T> ax[3];
        for (int a = 0; a < 3; ++a)
            ax[a] = a < dims ? linearAxis(cs[a][l], p.size[static_cast<size_t>(a)],
                                          p.wrap[static_cast<size_t>(a)], rect, b)
                             : LinearAxis<T>{0, 0, 0, T(0)};
        int64_t S[static_cast<size_t>(NC)] = {};
        for (int k = 0; k < nz; ++k) {
            const int64_t wk = nz == 1 ? 1 : (k ? ax[2].a : one - ax[2].a);
            const int32_t iz = nz == 1 ? 0 : (k ? ax[2].i1 : ax[2].i0);
            for (int j = 0; j < ny; ++j) {
                const int64_t wj = ny == 1 ? 1 : (j ? ax[1].a : one - ax[1].a);
                const int32_t iy = ny == 1 ? 0 : (j ? ax[1].i1 : ax[1].i0);
                for (int i = 0; i < 2; ++i) {
                    const int64_t w = (i ? ax[0].a : one - ax[0].a) * wj * wk;
                    const int32_t ix = i ? ax[0].i1 : ax[0].i0;
                    if (ix < 0 || iy < 0 || iz < 0) {
                        for (int c = 0; c < NC; ++c)
                            S[c] += w * p.borderCode[static_cast<size_t>(c)];
                    } else {
                        const uint8_t* t = tex.texelPtr(ix, iy, iz);
                        for (int c = 0; c < NC; ++c) {
                            Store v;
                            std::memcpy(&v, t + static_cast<size_t>(c) * sizeof(Store),
                                        sizeof(Store));
                            int64_t code = static_cast<int64_t>(v);
                            if constexpr (SignMask != 0)
                                if ((SignMask >> c) & 1u)
                                    code = static_cast<int64_t>(
                                        static_cast<std::make_signed_t<Store>>(v));
                            S[c] += w * code;
                        }
                    }
                }
            }
        }
        std::array<T, 4> comps{T(0), T(0), T(0), T(0)};
        for (int c = 0; c < NC; ++c) {
            int64_t code = (S[c] + half) >> shift;
            code = code < g.lo[c] ? g.lo[c] : (code > g.hi[c] ? g.hi[c] : code);
            comps[static_cast<size_t>(c)] = decodeCode<T>(g.fd[c], code);
        }
        const auto v = expandBaseFormat(base, p.consumer, comps);
        out.r[l] = v[0];
        out.g[l] = v[1];
        out.b[l] = v[2];
        out.a[l] = v[3];
    }
}

template <typename T>
bool sampleLinearFixedFast(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                           QuadColor<T>& out) noexcept {
    if (isFloatFormat(p.format) || p.weightBits < 1 || p.weightBits > 8 ||
        p.resultBits != componentBits(p.format))
        return false;
    switch (p.format) {
        case TexFormat::RGBA8:
            sampleLinearFixed<uint8_t, 4>(p, tex, coords, out);
            return true;
        case TexFormat::LA8:
            sampleLinearFixed<uint8_t, 2>(p, tex, coords, out);
            return true;
        case TexFormat::L8:
        case TexFormat::A8:
        case TexFormat::I8:
            sampleLinearFixed<uint8_t, 1>(p, tex, coords, out);
            return true;
        case TexFormat::SIGNED_RGBA8:
            sampleLinearFixed<int8_t, 4>(p, tex, coords, out);
            return true;
        case TexFormat::DSDT8:
            sampleLinearFixed<int8_t, 2>(p, tex, coords, out);
            return true;
        case TexFormat::DSDT8_MAG8:
            sampleLinearFixed<uint8_t, 3, 0b0011u>(p, tex, coords, out);
            return true;
        case TexFormat::DSDT8_MAG8_INTENSITY8:
            sampleLinearFixed<uint8_t, 4, 0b0011u>(p, tex, coords, out);
            return true;
        case TexFormat::HILO16:
            sampleLinearFixed<uint16_t, 2>(p, tex, coords, out);
            return true;
        case TexFormat::SIGNED_HILO16:
            sampleLinearFixed<int16_t, 2>(p, tex, coords, out);
            return true;
        default:
            return false;
    }
}

// The SSE2 HILO16 path of sampleQuad (LINEAR chosen for the quad): see hilo16Sse.
bool hilo16EdgeApplies(const SamplerParams& p) noexcept {
    return p.target != TexTarget::Rectangle && p.target != TexTarget::CubeMap &&
           (p.format == TexFormat::HILO16 || p.format == TexFormat::SIGNED_HILO16) &&
           p.weightBits >= 1 && p.weightBits <= 8 && p.resultBits == 16 && p.size[0] >= 2 &&
           p.wrap[0] == WrapMode::ClampToEdge && p.wrap[1] == WrapMode::ClampToEdge &&
           p.wrap[2] == WrapMode::ClampToEdge;
}

}  // namespace

bool trilinearHilo16FastPathApplies(const SamplerParams& p) noexcept {
    return p.minLinear && p.magLinear && hilo16EdgeApplies(p);
}

void sampleTrilinearHilo16(const SamplerParams& p, const Texture& tex,
                           const QuadCoords<float>& coords, QuadColor<float>& out) noexcept {
#if defined(__SSE2__)
    const SamplerParams* const ps[1] = {&p};
    const Texture* const ts[1] = {&tex};
    QuadColor<float>* const os[1] = {&out};
    hilo16Dispatch<1>(ps, ts, coords, os);
#else
    if (p.format == TexFormat::SIGNED_HILO16)
        sampleLinearFixed<int16_t, 2>(p, tex, coords, out);
    else
        sampleLinearFixed<uint16_t, 2>(p, tex, coords, out);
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
    return static_cast<HiloSimd>(gHiloSimd.load(std::memory_order_relaxed));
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

template <typename T>
double quadRho2(const SamplerParams& p, const QuadCoords<T>& coords) noexcept {
    const bool rect = p.target == TexTarget::Rectangle;
    const T* c[3] = {coords.s, coords.t, coords.r};
    double rx = 0, ry = 0;
    for (int a = 0; a < p.dims; ++a) {
        const double n = rect ? 1.0 : static_cast<double>(p.size[static_cast<size_t>(a)]);
        const double dx = (static_cast<double>(c[a][1]) - static_cast<double>(c[a][0])) * n;
        const double dy = (static_cast<double>(c[a][2]) - static_cast<double>(c[a][0])) * n;
        rx += dx * dx;
        ry += dy * dy;
    }
    return rx > ry ? rx : ry;
}

template <typename T>
void sampleQuad(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                QuadColor<T>& out, uint32_t mask) noexcept {
    (void)mask;  // helper lanes are sampled too (their coordinates are valid)
    bool linear = p.minLinear != 0;
    if (p.target == TexTarget::CubeMap) {  // a face per lane; min = mag (deriveSampler)
        for (int l = 0; l < 4; ++l) {
            const auto v = sampleGeneric<T>(p, tex, coords.s[l], coords.t[l], coords.r[l], linear);
            out.r[l] = v[0];
            out.g[l] = v[1];
            out.b[l] = v[2];
            out.a[l] = v[3];
        }
        return;
    }
    if (p.minLinear != p.magLinear) {
        const double rho2 = quadRho2(p, coords);
        const double limit = p.magMinSwitch == 0.f ? 1.0 : 2.0;  // (2^c)²
        const bool magnify = !(rho2 > limit);                    // NaN → magnify
        linear = magnify ? p.magLinear != 0 : p.minLinear != 0;
    }
    if constexpr (std::is_same_v<T, float>) {
        if (linear && trilinearRgba8FastPathApplies(p)) {
            sampleTrilinearRgba8(p, tex, coords, out);
            return;
        }
        if (linear && hilo16EdgeApplies(p)) {
            sampleTrilinearHilo16(p, tex, coords, out);
            return;
        }
    }
    if (linear && sampleLinearFixedFast(p, tex, coords, out)) return;
    for (int l = 0; l < 4; ++l) {
        const auto v = sampleGeneric<T>(p, tex, coords.s[l], coords.t[l], coords.r[l], linear);
        out.r[l] = v[0];
        out.g[l] = v[1];
        out.b[l] = v[2];
        out.a[l] = v[3];
    }
}

template std::array<float, 4> expandBaseFormat<float>(BaseFormat, TexConsumer,
                                                      const std::array<float, 4>&) noexcept;
template std::array<double, 4> expandBaseFormat<double>(BaseFormat, TexConsumer,
                                                        const std::array<double, 4>&) noexcept;
template std::array<float, 4> sampleGeneric<float>(const SamplerParams&, const Texture&, float,
                                                   float, float, bool) noexcept;
template std::array<double, 4> sampleGeneric<double>(const SamplerParams&, const Texture&, double,
                                                     double, double, bool) noexcept;
template void projectCoords<float>(const float[4], const float[4], const float[4], const float[4],
                                   QuadCoords<float>&) noexcept;
template void projectCoords<double>(const double[4], const double[4], const double[4],
                                    const double[4], QuadCoords<double>&) noexcept;
template double quadRho2<float>(const SamplerParams&, const QuadCoords<float>&) noexcept;
template double quadRho2<double>(const SamplerParams&, const QuadCoords<double>&) noexcept;
template void sampleQuad<float>(const SamplerParams&, const Texture&, const QuadCoords<float>&,
                                QuadColor<float>&, uint32_t) noexcept;
template void sampleQuad<double>(const SamplerParams&, const Texture&, const QuadCoords<double>&,
                                 QuadColor<double>&, uint32_t) noexcept;

}  // namespace tetrast::raster
