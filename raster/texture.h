// Texture units of the emulated pipeline (docs/pipeline.md §5; GL 1.5 §3.8.7–3.8.9,
// NV_texture_rectangle, NV_texture_shader formats, ARB_texture_border_clamp, GL 1.4
// MIRRORED_REPEAT, NV_float_buffer float textures).
//
// Storage keeps the texel format's raw codes; sampling decodes them, filters (NEAREST or
// LINEAR = bi/trilinear with texel centres at (i+½)/N, i0 = ⌊u−½⌋, α = frac(u−½)) and expands
// the base format to RGBA for the consumer (combiners/texture env or texture shaders, which
// differ for ALPHA). Mipmaps are not emulated: asking for them is TETRAST_UNSUPPORTED.
//
// Filter arithmetic (§5.2 [F] → knobs):
//  * weightBits > 0: the coordinate u−½ is rounded (half up) to a fixed-point number with
//    weightBits fraction bits; i0 is its integer part, α its fraction, so weights are
//    multiples of 2^−weightBits and i0/α are always consistent. weightBits = 0: exact
//    (i0 = ⌊u−½⌋, α = u−½−i0 in the sampling type).
//  * Fixed-point formats with quantised weights: the filtered value Σ w·τ is formed exactly
//    from the integer codes and rounded ONCE (half up) to the result grid of resultBits
//    bits of the same kind (unsigned k/(2^r−1); signed per the decode convention).
//    resultBits = 0: no rounding, the value is computed in the sampling type.
//  * Float formats (RGBA16F/RGBA32F): decode to the sampling type, Σ w·τ in that type in
//    texel order (i fastest, then j, then k); weights products (wi·wj)·wk.
//  * Border colour is converted to the texel format like an uploaded texel (clamped and
//    rounded), so border texels enter the exact filter on the format's own grid.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/enum_names.h"
#include "raster/formats.h"

namespace tetrast::raster {

// CubeMap (ARB_texture_cube_map): six square faces stored as the 6 z slices of one image, in
// GL order +X, −X, +Y, −Y, +Z, −Z; sampled with a direction (s, t, r), see sampleGeneric.
enum class TexTarget : uint8_t { Tex1D, Tex2D, Tex3D, Rectangle, CubeMap };
enum class TexFormat : uint8_t {
    RGBA8,          // unsigned 8-bit ×4
    LA8,            // LUMINANCE8_ALPHA8
    L8,             // LUMINANCE8
    A8,             // ALPHA8
    I8,             // INTENSITY8
    HILO16,         // NV_texture_shader: unsigned 16-bit hi, lo
    SIGNED_HILO16,  // signed 16-bit hi, lo
    SIGNED_RGBA8,   // signed 8-bit ×4
    RGBA16F,        // binary16 ×4
    RGBA32F,        // binary32 ×4
    DSDT8,          // NV_texture_shader: signed 8-bit ds, dt (a texture-offset group; base
                    // format treated as HILO: (0,0,0,0) to combiners, (ds, dt, 0, 0) to shaders)
    DSDT8_MAG8,     // DSDT8_MAG8_NV: signed 8-bit ds, dt, UNSIGNED 8-bit magnitude (base
                    // DSDT_MAG_NV: (0,0,0,0) to combiners, (ds, dt, mag, 0) to shaders)
    DSDT8_MAG8_INTENSITY8,  // DSDT8_MAG8_INTENSITY8_NV: signed ds, dt, unsigned mag and
                            // vibrance (base DSDT_MAG_INTENSITY_NV: (0,0,0,vib) to combiners
                            // per Table 3.E, (ds, dt, mag, vib) to shaders)
};
// DsdtMag / DsdtMagIntensity: NV_texture_shader's DSDT_MAG_NV and DSDT_MAG_INTENSITY_NV.
enum class BaseFormat : uint8_t {
    Rgba,
    LuminanceAlpha,
    Luminance,
    Alpha,
    Intensity,
    Hilo,
    DsdtMag,
    DsdtMagIntensity,
};
enum class WrapMode : uint8_t { Repeat, Clamp, ClampToEdge, ClampToBorder, MirroredRepeat };
enum class TexFilter : uint8_t {
    Nearest,
    Linear,
    // Accepted names so a request can be rejected clearly (no mipmaps are emulated).
    NearestMipmapNearest,
    LinearMipmapNearest,
    NearestMipmapLinear,
    LinearMipmapLinear,
};
// Who consumes the texel: texture env / register combiners (ALPHA → (0,0,0,A), HILO →
// (0,0,0,0)), texture shaders (ALPHA → (1,1,1,A) per NV_texture_shader Table 3.E, HILO →
// (hi, lo, 0, 0) as the typed shader result) or a fragment program's TEX/TXP/TXB (ALPHA →
// (0,0,0,A) as GL's texture-environment table; HILO → (hi, lo, 1, 1): NVIDIA documents that
// the w of a HILO fetch in an NV3x fragment program is always 1 [?], and z = 1 is the unsigned
// HILO expansion of NV_texture_shader's dot products (hi, lo, 1); signed HILO gets the same).
enum class TexConsumer : uint8_t { Combiner, TextureShader, FragmentProgram };

inline constexpr auto kTexFormatNames = enumNames<TexFormat>(
    {"RGBA8", "LUMINANCE8_ALPHA8", "LUMINANCE8", "ALPHA8", "INTENSITY8", "HILO16", "SIGNED_HILO16",
     "SIGNED_RGBA8", "RGBA16F", "RGBA32F", "DSDT8", "DSDT8_MAG8", "DSDT8_MAG8_INTENSITY8"});
inline const char* toString(TexFormat f) { return kTexFormatNames.name(f); }
inline constexpr auto kWrapModeNames =
    enumNames<WrapMode>({"REPEAT", "CLAMP", "CLAMP_TO_EDGE", "CLAMP_TO_BORDER", "MIRRORED_REPEAT"});
inline const char* toString(WrapMode w) { return kWrapModeNames.name(w); }
inline constexpr auto kTexFilterNames =
    enumNames<TexFilter>({"NEAREST", "LINEAR", "NEAREST_MIPMAP_NEAREST", "LINEAR_MIPMAP_NEAREST",
                          "NEAREST_MIPMAP_LINEAR", "LINEAR_MIPMAP_LINEAR"});
inline const char* toString(TexFilter f) { return kTexFilterNames.name(f); }
// The component layout of each format, inline: the samplers ask per texel.
//   componentCount: stored components per texel (RGBA8 4, LA8 2, ...)
//   isSignedFormat: any stored component signed
//   isSignedComponent: stored component c (0-based, storage order) is signed — the DSDT_MAG
//     formats mix signed ds, dt with unsigned magnitude (and vibrance); every other format
//     is uniform
//   componentBits: 8, 16 or 32 (RGBA16F: 16)
inline BaseFormat baseFormat(TexFormat f) noexcept {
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
inline int componentCount(TexFormat f) noexcept {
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
inline bool isSignedFormat(TexFormat f) noexcept {
    return f == TexFormat::SIGNED_HILO16 || f == TexFormat::SIGNED_RGBA8 || f == TexFormat::DSDT8 ||
           f == TexFormat::DSDT8_MAG8 || f == TexFormat::DSDT8_MAG8_INTENSITY8;
}
inline bool isSignedComponent(TexFormat f, int c) noexcept {
    if (f == TexFormat::DSDT8_MAG8 || f == TexFormat::DSDT8_MAG8_INTENSITY8) return c < 2;
    return isSignedFormat(f);
}
inline bool isFloatFormat(TexFormat f) noexcept {
    return f == TexFormat::RGBA16F || f == TexFormat::RGBA32F;
}
inline int componentBits(TexFormat f) noexcept {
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
inline size_t texelBytes(TexFormat f) noexcept {
    return static_cast<size_t>(componentCount(f) * componentBits(f) / 8);
}

// Precision knobs of the texture units (the Profile aggregates these).
struct TextureKnobs {
    int weightBits = 8;       // tex.weight_bits: fraction bits of filter weights; 0 = exact
    int resultBits8 = 8;      // tex.result_bits8: result grid for 8-bit formats; 0 = none
    int resultBits16 = 16;    // tex.result_bits16: result grid for HILO16 formats; 0 = none
    bool floatLinear = true;  // tex.float_linear: LINEAR on RGBA16F/RGBA32F (nv3x: false)
    SignedDecode signedDecode = SignedDecode::Nvidia;  // tex.signed_decode
    FixRound uploadRound = FixRound::NearestHalfUp;    // float → code rounding at upload
    bool operator==(const TextureKnobs&) const = default;
};

// A texture image (one level). Dimensions: 1D (w), 2D/RECTANGLE (w, h), 3D (w, h, d); any
// size from 1 to 4096 per axis (3D ≤ 1024), unused axes 1. Texels are stored x fastest,
// then y, then z, each texel texelBytes(format) bytes in component order (RGBA / LA / HI,LO).
class Texture {
  public:
    Texture() = default;
    // Throws InputError for a bad size (names the axis and value). CubeMap: width = height
    // (the face size), depth = 6.
    Texture(TexTarget target, TexFormat format, int width, int height = 1, int depth = 1);

    TexTarget target() const { return target_; }
    TexFormat format() const { return format_; }
    int width() const { return size_[0]; }
    int height() const { return size_[1]; }
    int depth() const { return size_[2]; }
    int size(int axis) const { return size_[static_cast<size_t>(axis)]; }
    size_t texelCount() const;

    // Uploads componentCount(format) floats per texel. Unsigned components clamp to [0,1],
    // signed ones to [−1,1] (per component: isSignedComponent), then round per §5.1 with
    // knobs.uploadRound and (signed) knobs.signedDecode; RGBA16F rounds RNE; RGBA32F stores as is.
    // NaN, or a size mismatch, throws InputError naming the texel index / the expected count.
    void uploadFloat(std::span<const float> values, const TextureKnobs& knobs = {});
    // Raw texel bytes in the storage layout above (RGBA16F: binary16 bit patterns, host
    // endian uint16). Size mismatch throws InputError.
    void uploadRaw(std::span<const uint8_t> bytes);

    std::span<const uint8_t> raw() const { return data_; }
    const uint8_t* texelPtr(int x, int y, int z) const {
        return data_.data() +
               ((static_cast<size_t>(z) * static_cast<size_t>(size_[1]) + static_cast<size_t>(y)) *
                    static_cast<size_t>(size_[0]) +
                static_cast<size_t>(x)) *
                   texelBytes(format_);
    }

  private:
    TexTarget target_ = TexTarget::Tex2D;
    TexFormat format_ = TexFormat::RGBA8;
    std::array<int, 3> size_{0, 1, 1};
    std::vector<uint8_t> data_;
};

// GL sampler state of one texture unit, as the application sets it.
struct SamplerState {
    std::array<WrapMode, 3> wrap{WrapMode::Repeat, WrapMode::Repeat, WrapMode::Repeat};  // s,t,r
    TexFilter minFilter = TexFilter::Linear;  // GL default NEAREST_MIPMAP_LINEAR is rejected
    TexFilter magFilter = TexFilter::Linear;
    std::array<float, 4> borderColor{0.f, 0.f, 0.f, 0.f};
    float lodBias = 0.f;  // only 0 is supported (no mipmaps)
};

// The routine sampleQuad samples a quad of a sampler with, chosen once by deriveSampler from
// the sampler parameters (quadPathFor) so that the quad routine is one switch. Every path gives
// the bits of the specification (sampleGeneric); the fast ones form them with fewer operations.
enum class QuadPath : uint8_t {
    // Lane by lane through sampleGeneric, the filter chosen per quad when min ≠ mag: cube maps,
    // NEAREST, float formats, knobs outside the fast paths' range, and the device's generic
    // routine. 0, so that a value-initialised SamplerParams samples through it.
    Specification,
    Rgba8Trilinear,  // LINEAR (min = mag): sampleTrilinearRgba8 (binary64: as LinearFixed)
    Hilo16Edge,      // LINEAR (min = mag): sampleTrilinearHilo16 (binary64: as LinearFixed)
    LinearFixed,     // LINEAR (min = mag): the fixed-point sum in int64 (same integers)
    // min ≠ mag: the quad's ρ² picks the filter (quadRho2); a LINEAR quad takes the HILO16
    // routine (binary64: the fixed-point one) or the fixed-point one, a NEAREST quad the
    // specification.
    SwitchHilo16Edge,
    SwitchLinearFixed,
};

// Validated, derived sampling parameters (plain data, memcmp-comparable; the device keys on
// it). Construct only through deriveSampler().
struct SamplerParams {
    TexTarget target;
    TexFormat format;
    TexConsumer consumer;
    uint8_t dims;       // 1, 2 or 3
    uint8_t minLinear;  // 1 = LINEAR
    uint8_t magLinear;
    uint8_t weightBits;    // 0 = exact
    uint8_t resultBits;    // for this format (0 = none / float format)
    uint8_t signedDecode;  // SignedDecode
    // quadPathFor(*this), or QuadPath::Specification to sample through the specification
    // (the device's generic routine). The consumer does not enter the choice: a copy with
    // another consumer keeps a valid path.
    QuadPath quadPath;
    std::array<WrapMode, 3> wrap;
    float magMinSwitch;  // c of §5.2 (0 here; 0.5 only with mipmap min filters)
    std::array<int32_t, 3> size;
    // Border colour as raw codes of the format (fixed formats) and as floats (float formats),
    // already expanded to the stored component order.
    std::array<int32_t, 4> borderCode;
    std::array<float, 4> borderFloat;
};

// c of GL 1.5 §3.8.8 for the (min, mag) pair: 0.5 when mag = LINEAR and min ∈
// {NEAREST_MIPMAP_NEAREST, NEAREST_MIPMAP_LINEAR}, else 0.
float magMinSwitch(TexFilter minFilter, TexFilter magFilter) noexcept;

// Validates state against the texture and the knobs. TETRAST_UNSUPPORTED for: mipmap
// filters, lodBias ≠ 0, different min and mag filters on a cube map, LINEAR on a float format with
// knobs.floatLinear = false, REPEAT/MIRRORED_REPEAT on a RECTANGLE texture, an empty texture.
SamplerParams deriveSampler(const Texture& tex, const SamplerState& state,
                            const TextureKnobs& knobs,
                            TexConsumer consumer = TexConsumer::Combiner);

// The fastest quad routine that gives the specification's bits for p (p.quadPath ignored):
// depends on the target, format, filters, weight and result bits, wraps and width only.
QuadPath quadPathFor(const SamplerParams& p) noexcept;
inline constexpr auto kQuadPathNames =
    enumNames<QuadPath>({"specification", "rgba8-trilinear", "hilo16-edge", "linear-fixed",
                         "switch:hilo16-edge", "switch:linear-fixed"});
inline const char* toString(QuadPath q) { return kQuadPathNames.name(q); }

// A 2×2 quad of coordinates / colours in SoA. Lane order: 0 = (x, y), 1 = (x+1, y),
// 2 = (x, y+1), 3 = (x+1, y+1) in window coordinates.
template <typename T>
struct QuadCoords {
    T s[4], t[4], r[4];
};
template <typename T>
struct QuadColor {
    T r[4], g[4], b[4], a[4];
};

// Homogeneous division s/q, t/q, r/q (q ≤ 0 is undefined in GL: the IEEE quotient is used,
// no trap; NaN coordinates later sample as coordinate 0).
template <typename T>
void projectCoords(const T s[4], const T t[4], const T r[4], const T q[4],
                   QuadCoords<T>& out) noexcept;

// Samples the 4 lanes of a quad (lanes not in `mask` are still valid coordinates — helper
// pixels — but their outputs are unspecified). Unnormalised coordinates for RECTANGLE.
// Mag/min choice is per quad from the quad's coordinate differences (ρ² ≤ 2^(2c) →
// magnification); with equal min and mag filters no derivative is formed.
// T = float (gf3/nv3x/nv40) or double (exact). The routine is p.quadPath: LINEAR on
// fixed-point formats with 1..8 weight bits and a result on the format's own grid takes fast
// paths (RGBA8 SWAR/SSE2, HILO16 SSE2/AVX2, others int64), all bit-identical to sampleGeneric.
template <typename T>
void sampleQuad(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                QuadColor<T>& out, uint32_t mask = 0xF) noexcept;

// ρ² of GL 1.5 §3.8.8 for a quad, in texel units, from the lane differences (x: lane 1 − lane
// 0, y: lane 2 − lane 0): the max of the two squared derivative lengths.  sampleQuad
// magnifies iff ρ² ≤ (2^c)² (c = magMinSwitch); a LOD bias b moves the limit to (2^(c−b))².
template <typename T>
double quadRho2(const SamplerParams& p, const QuadCoords<T>& coords) noexcept;

// One lane, explicit filter (the generic specification the quad routine and fast paths
// are tested against). CubeMap: (s, t, r) is a direction; the face is its major axis
// (GL 1.3 Table 3.19; ties go to x, then y — the first largest |component| — and a NaN
// component counts as 0), s_face = (sc/|ma| + 1)/2, t_face = (tc/|ma| + 1)/2 in T (one
// rounding per operation), then the face is sampled as a 2D image with the s, t wraps (no
// filtering across faces).

template <typename T>
std::array<T, 4> sampleGeneric(const SamplerParams& p, const Texture& tex, T s, T t, T r,
                               bool linear) noexcept;

// The routine of QuadPath::Rgba8Trilinear, which deriveSampler chooses when it applies: RGBA8
// 1D/2D/3D (not RECTANGLE), LINEAR (min = mag), weightBits 1..8, resultBits 8, any consumer,
// any wrap (CLAMP_TO_EDGE on every axis with width ≥ 2 takes the SSE2 routine). Exposed for
// tests (bit-identical to sampleGeneric) and benchmarks.
bool trilinearRgba8FastPathApplies(const SamplerParams& p) noexcept;
void sampleTrilinearRgba8(const SamplerParams& p, const Texture& tex,
                          const QuadCoords<float>& coords, QuadColor<float>& out) noexcept;
// The same filter returning the RGBA8 result codes of each lane packed as
// r | g << 8 | b << 16 | a << 24 (sampleTrilinearRgba8 decodes them as k/255). Only lanes in
// `mask` are computed; the others are 0. CLAMP_TO_EDGE on every axis with width ≥ 2 takes an
// SSE2 routine (same integers; see raster/texture/rgba8_trilinear.cpp). Fused device routines
// use the codes directly.
void sampleTrilinearRgba8Codes(const SamplerParams& p, const Texture& tex,
                               const QuadCoords<float>& coords, uint32_t out[4],
                               uint32_t mask = 0xF) noexcept;

// The routine of QuadPath::Hilo16Edge (and of a LINEAR quad under SwitchHilo16Edge), which
// deriveSampler chooses when it applies: HILO16 or SIGNED_HILO16 1D/2D/3D (not RECTANGLE),
// weightBits 1..8, resultBits 16, any consumer, CLAMP_TO_EDGE on every axis, width ≥ 2;
// trilinearHilo16FastPathApplies also asks for LINEAR min and mag. SSE2 PMADDWD on the 16-bit
// codes (exact integer sums; see hilo16Sse in raster/texture/hilo16.cpp), bit-identical to
// sampleGeneric. Exposed for tests and benchmarks.
bool trilinearHilo16FastPathApplies(const SamplerParams& p) noexcept;
void sampleTrilinearHilo16(const SamplerParams& p, const Texture& tex,
                           const QuadCoords<float>& coords, QuadColor<float>& out) noexcept;
// Two lookups at the same coordinates into two textures whose samplers both take the HILO16
// fast path with the same target, dims, size, wraps and weight bits (hilo16PairApplies):
// the coordinate setup (clamp, floor, weights, texel offsets) is done once. Bit-identical to
// sampleTrilinearHilo16(p0, tex0, coords, out0); sampleTrilinearHilo16(p1, tex1, coords, out1).
// Format (HILO16 / SIGNED_HILO16), signed decode and consumer may differ between the two.
bool hilo16PairApplies(const SamplerParams& p0, const SamplerParams& p1) noexcept;
void sampleTrilinearHilo16Pair(const SamplerParams& p0, const Texture& tex0,
                               const SamplerParams& p1, const Texture& tex1,
                               const QuadCoords<float>& coords, QuadColor<float>& out0,
                               QuadColor<float>& out1) noexcept;

// The HILO16 fast path (sampleTrilinearHilo16 / sampleTrilinearHilo16Pair, and sampleQuad
// through it) has a baseline routine (SSE2; the int64 fixed-point routine without SSE2) and,
// on x86 CPUs with AVX2, an AVX2 routine forming the same integers; both are bit-identical to
// sampleGeneric. The CPU is asked once, thread-safely, on the first use of the routine or of
// hilo16SimdLevel / setHilo16SimdLevel. setHilo16SimdLevel lets tests and benchmarks run each:
// false (level unchanged) when the CPU or the build lacks it. Process-wide; set it before
// sampling starts, not while another thread samples.
enum class HiloSimd : uint8_t { Baseline, Avx2 };
HiloSimd hilo16SimdLevel() noexcept;
bool setHilo16SimdLevel(HiloSimd level) noexcept;

// Expands decoded stored components (in storage order) to RGBA for the consumer (§5.1).
template <typename T>
std::array<T, 4> expandBaseFormat(BaseFormat base, TexConsumer consumer,
                                  const std::array<T, 4>& comps) noexcept;

}  // namespace tetrast::raster
