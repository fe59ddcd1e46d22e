// Sampler derivation: the GL sampler state validated against the texture and the knobs
// (deriveSampler), and the state tests that choose the quad routine (texture.h).
#include <fmt/format.h>

#include <cstring>

#include "core/error.h"
#include "raster/texture.h"
#include "raster/texture/internal.h"

namespace tetrast::raster {

float magMinSwitch(TexFilter minFilter, TexFilter magFilter) noexcept {
    if (magFilter == TexFilter::Linear && (minFilter == TexFilter::NearestMipmapNearest ||
                                           minFilter == TexFilter::NearestMipmapLinear))
        return 0.5f;
    return 0.f;
}

namespace {

bool isMipmapFilter(TexFilter f) { return f != TexFilter::Nearest && f != TexFilter::Linear; }

int formatCodeBits(TexFormat f) { return componentBits(f); }

// The state and knobs deriveSampler accepts (texture.h); UnsupportedError or InputError otherwise.
void validateSampler(const Texture& tex, const SamplerState& state, const TextureKnobs& knobs) {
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
}

// The border colour in stored component order, converted like an uploaded texel: codes of the
// format (fixed-point formats) or floats (float formats).
void convertBorder(const Texture& tex, const SamplerState& state, const TextureKnobs& knobs,
                   SamplerParams& p) {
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
}

}  // namespace

SamplerParams deriveSampler(const Texture& tex, const SamplerState& state,
                            const TextureKnobs& knobs, TexConsumer consumer) {
    validateSampler(tex, state, knobs);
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
    convertBorder(tex, state, knobs, p);
    p.quadPath = quadPathFor(p);
    return p;
}

bool trilinearRgba8FastPathApplies(const SamplerParams& p) noexcept {
    // 1D and 2D too: their unused axes have size 1 and CLAMP_TO_EDGE (deriveSampler), so the
    // extra taps coincide and carry weight 2^b each — the same rounded result.
    return p.target != TexTarget::Rectangle && p.target != TexTarget::CubeMap &&
           p.format == TexFormat::RGBA8 && p.minLinear && p.magLinear && p.weightBits >= 1 &&
           p.weightBits <= 8 && p.resultBits == 8;
}

bool trilinearHilo16FastPathApplies(const SamplerParams& p) noexcept {
    return p.minLinear && p.magLinear && texture_detail::hilo16EdgeApplies(p);
}

QuadPath quadPathFor(const SamplerParams& p) noexcept {
    // A cube map samples a face per lane (min = mag, deriveSampler); NEAREST has no fast path.
    if (p.target == TexTarget::CubeMap || (!p.minLinear && !p.magLinear))
        return QuadPath::Specification;
    const bool perQuad = p.minLinear != p.magLinear;
    if (!perQuad && trilinearRgba8FastPathApplies(p)) return QuadPath::Rgba8Trilinear;
    if (texture_detail::hilo16EdgeApplies(p))
        return perQuad ? QuadPath::SwitchHilo16Edge : QuadPath::Hilo16Edge;
    if (texture_detail::linearFixedApplies(p))
        return perQuad ? QuadPath::SwitchLinearFixed : QuadPath::LinearFixed;
    return QuadPath::Specification;
}

}  // namespace tetrast::raster

namespace tetrast::raster::texture_detail {

bool linearFixedApplies(const SamplerParams& p) noexcept {
    return !isFloatFormat(p.format) && p.weightBits >= 1 && p.weightBits <= 8 &&
           p.resultBits == componentBits(p.format);
}

bool hilo16EdgeApplies(const SamplerParams& p) noexcept {
    return p.target != TexTarget::Rectangle && p.target != TexTarget::CubeMap &&
           (p.format == TexFormat::HILO16 || p.format == TexFormat::SIGNED_HILO16) &&
           p.weightBits >= 1 && p.weightBits <= 8 && p.resultBits == 16 && p.size[0] >= 2 &&
           p.wrap[0] == WrapMode::ClampToEdge && p.wrap[1] == WrapMode::ClampToEdge &&
           p.wrap[2] == WrapMode::ClampToEdge;
}

}  // namespace tetrast::raster::texture_detail
