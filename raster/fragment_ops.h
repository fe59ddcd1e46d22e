// Per-fragment operations after the fragment stage (docs/pipeline.md §10, §11; GL 1.5
// §4.1.4 alpha test, §4.1.6 depth buffer test, §4.1.8 blending (EXT_blend_minmax,
// EXT_blend_subtract, EXT_blend_func_separate / GL 1.4, EXT_blend_color), §4.1.9 dithering,
// §4.2.2 colour mask; ARB_color_buffer_float for float buffers; NV_float_buffer's "no
// blending").
//
// All routines work on one 2×2 quad (lanes as in texture.h's QuadColor: 0 = (x, y),
// 1 = (x+1, y), 2 = (x, y+1), 3 = (x+1, y+1), window coordinates, y up) with a 4-bit lane
// mask, are noexcept and allocate nothing. State is validated once by the derive*()
// functions (which throw TETRAST_UNSUPPORTED); the quad routines trust the derived params.
//
// RGBA8 arithmetic (§8 [R]): the source colour is clamped and rounded to 8 bits (ColorKnobs
// tie rule), every factor is then an integer F/255 (SRC_ALPHA_SATURATE: min(As, 255−Ad);
// constant colour quantised to 8 bits), and the result N/255² is
//  * Exact (default): rounded once to the nearest k/255 (no ties can occur: 2N is even,
//    255·odd is odd), clamped to [0,255];
//  * HwApprox (`blend.arith8 = hw`): a fixed-point blender model — each factor widened to
//    9 bits F' = F + (F >> 7) (0..256), Σ ± c·F' formed exactly, then truncated (>> 8) and
//    clamped. A plausible hardware shape, not a measured one [?].
// With dithering on, the final conversion of a fixed-point buffer uses the 4×4 ordered dither
// c1 = ⌊c·255 + (B(x&3, y&3) + ½)/16⌋ (clamped) instead of rounding; for HwApprox the same
// offset is added before the truncation.
// Float buffers (§9 [R]): RGBA16F decodes the destination to binary32, blends in binary32
// without clamps, encodes RNE (|x| ≥ 65520 → ±Inf, NaN propagates); RGBA32F blends in
// binary32; RGBA64F in binary64. Dithering does not apply to float buffers.
#pragma once

#include <array>
#include <cstdint>

#include "core/enum_names.h"
#include "raster/formats.h"
#include "raster/framebuffer.h"
#include "raster/texture.h"

namespace tetrast::raster {

enum class CompareFunc : uint8_t { Never, Less, Equal, LEqual, Greater, NotEqual, GEqual, Always };
inline constexpr auto kCompareFuncNames = enumNames<CompareFunc>(
    {"NEVER", "LESS", "EQUAL", "LEQUAL", "GREATER", "NOTEQUAL", "GEQUAL", "ALWAYS"});
inline const char* toString(CompareFunc f) { return kCompareFuncNames.name(f); }
// "a FUNC b" on any ordered type (IEEE compares for floats: NaN fails all but NotEqual/Always).
template <typename T>
constexpr bool compare(CompareFunc f, T a, T b) noexcept {
    switch (f) {
        case CompareFunc::Never:
            return false;
        case CompareFunc::Less:
            return a < b;
        case CompareFunc::Equal:
            return a == b;
        case CompareFunc::LEqual:
            return a <= b;
        case CompareFunc::Greater:
            return a > b;
        case CompareFunc::NotEqual:
            return !(a == b);
        case CompareFunc::GEqual:
            return a >= b;
        case CompareFunc::Always:
            return true;
    }
    return false;
}

// ---- alpha test (§8) -------------------------------------------------------------------------
struct AlphaTestState {
    bool enabled = false;
    CompareFunc func = CompareFunc::Always;
    float ref = 0.f;
};
// Derived: on fixed-point buffers ref is clamped to [0,1] and converted to 8 bits like an A
// component; the fragment alpha is also rounded to 8 bits before the integer compare. On
// float buffers the compare is in float (ref unclamped, ARB_color_buffer_float).
struct AlphaTestParams {
    uint8_t enabled;
    CompareFunc func;
    uint8_t fixedPoint;  // 1: compare 8-bit codes
    FixRound tie;
    int32_t refCode;  // fixed-point ref
    double ref;       // float ref (float buffers)
};
AlphaTestParams deriveAlphaTest(const AlphaTestState& s, ColorFormat fb,
                                const ColorKnobs& knobs = {}) noexcept;
// Returns the subset of `mask` whose lanes pass.
template <typename T>
uint32_t alphaTestQuad(const AlphaTestParams& p, const T a[4], uint32_t mask) noexcept;

// ---- depth test (§8) -------------------------------------------------------------------------
struct DepthTestState {
    bool enabled = false;
    CompareFunc func = CompareFunc::Less;
    bool writeMask = true;  // DepthMask
};
struct DepthTestParams {
    uint8_t enabled;
    CompareFunc func;
    uint8_t write;  // enabled && writeMask (GL: a disabled test never writes depth)
    DepthFormat format;
};
DepthTestParams deriveDepthTest(const DepthTestState& s, DepthFormat fb) noexcept;
// Window z of each lane (any value; Fixed24 clamps to [0,1] and rounds half up, NaN → 0) is
// compared "incoming FUNC stored"; passing lanes store their z when writing is on. Returns
// the passing subset of mask. The quad's lanes in `mask` must lie inside the framebuffer.
template <typename T>
uint32_t depthTestQuad(const DepthTestParams& p, Framebuffer& fb, int x, int y, const T z[4],
                       uint32_t mask) noexcept;

// ---- blending, dithering, colour mask (§8, §9) -----------------------------------------------
enum class BlendEquation : uint8_t { Add, Subtract, ReverseSubtract, Min, Max };
enum class BlendFactor : uint8_t {
    Zero,
    One,
    SrcColor,
    OneMinusSrcColor,
    DstColor,
    OneMinusDstColor,
    SrcAlpha,
    OneMinusSrcAlpha,
    DstAlpha,
    OneMinusDstAlpha,
    ConstantColor,
    OneMinusConstantColor,
    ConstantAlpha,
    OneMinusConstantAlpha,
    SrcAlphaSaturate,  // source factor only
};
inline constexpr auto kBlendEquationNames =
    enumNames<BlendEquation>({"FUNC_ADD", "FUNC_SUBTRACT", "FUNC_REVERSE_SUBTRACT", "MIN", "MAX"});
inline const char* toString(BlendEquation e) { return kBlendEquationNames.name(e); }
inline constexpr auto kBlendFactorNames =
    enumNames<BlendFactor>({"ZERO", "ONE", "SRC_COLOR", "ONE_MINUS_SRC_COLOR", "DST_COLOR",
                            "ONE_MINUS_DST_COLOR", "SRC_ALPHA", "ONE_MINUS_SRC_ALPHA", "DST_ALPHA",
                            "ONE_MINUS_DST_ALPHA", "CONSTANT_COLOR", "ONE_MINUS_CONSTANT_COLOR",
                            "CONSTANT_ALPHA", "ONE_MINUS_CONSTANT_ALPHA", "SRC_ALPHA_SATURATE"});
inline const char* toString(BlendFactor f) { return kBlendFactorNames.name(f); }

struct BlendState {
    bool enabled = false;
    BlendEquation equationRgb = BlendEquation::Add;
    BlendEquation equationAlpha = BlendEquation::Add;
    BlendFactor srcRgb = BlendFactor::One, dstRgb = BlendFactor::Zero;
    BlendFactor srcAlpha = BlendFactor::One, dstAlpha = BlendFactor::Zero;
    std::array<float, 4> constant{0.f, 0.f, 0.f, 0.f};  // BlendColor
    std::array<bool, 4> colorMask{true, true, true, true};
    bool dither = false;  // GL_DITHER (GL's default is on; tests and profiles default off)
};

enum class BlendArith8 : uint8_t { Exact, HwApprox };
// Which float colour buffers may blend: nv3x None (NV_float_buffer), nv40 Half, exact All.
enum class FloatBlend : uint8_t { None, Half, All };
const char* toString(BlendArith8 a);
inline constexpr auto kFloatBlendNames = enumNames<FloatBlend>({"none", "half", "all"});
inline const char* toString(FloatBlend f) { return kFloatBlendNames.name(f); }

struct BlendKnobs {
    BlendArith8 arith8 = BlendArith8::Exact;  // blend.arith8 = exact | hw
    FloatBlend floatBlend = FloatBlend::All;  // blend.float = none | half | all
};

// Derived colour-write state: normalised (blending off → factors ONE/ZERO, equations ADD;
// dither off on float buffers), memcmp-comparable when value-initialised by derive.
struct ColorWriteParams {
    ColorFormat format;
    uint8_t blend;  // 0: plain write
    BlendEquation eqRgb, eqAlpha;
    BlendFactor srcRgb, dstRgb, srcAlpha, dstAlpha;
    uint8_t colorMask;  // bit c = component c (R=0 … A=3) written
    uint8_t dither;     // fixed-point buffer only
    BlendArith8 arith8;
    FixRound tie;
    std::array<int32_t, 4> constantCode;  // RGBA8: BlendColor clamped and rounded to 8 bits
    std::array<double, 4> constant;       // float buffers: unclamped BlendColor
};
// TETRAST_UNSUPPORTED: blending on a float buffer the knobs do not allow (e.g. nv3x
// NV_float_buffer), SRC_ALPHA_SATURATE as a destination factor.
ColorWriteParams deriveColorWrite(const BlendState& s, ColorFormat fb, const BlendKnobs& blend = {},
                                  const ColorKnobs& color = {});

// The generic routine (the specification): blend/convert/dither/mask the quad's colours
// into the framebuffer for the lanes in mask. T = float or double fragment colours.
template <typename T>
void writeColorQuadGeneric(const ColorWriteParams& p, Framebuffer& fb, int x, int y,
                           const QuadColor<T>& c, uint32_t mask) noexcept;

// A routine selected once per draw for the derived params: a fast path where one exists
// (RGBA8 plain write; RGBA8 ADD with ONE/ONE_MINUS_SRC_ALPHA, SRC_ALPHA/ONE_MINUS_SRC_ALPHA or
// ONE/ONE; RGBA16F ONE/ONE_MINUS_SRC_ALPHA), else the generic routine. Every fast path is
// bit-identical to the generic one (tested exhaustively for RGBA8, over every destination
// half value for RGBA16F).
template <typename T>
using ColorWriteFn = void (*)(const ColorWriteParams&, Framebuffer&, int, int, const QuadColor<T>&,
                              uint32_t) noexcept;
template <typename T>
ColorWriteFn<T> chooseColorWrite(const ColorWriteParams& p) noexcept;

// Scalar building blocks (exposed for tests and for stage code that needs them).
// 4×4 ordered-dither matrix entry B(x&3, y&3) ∈ [0,15].
int ditherThreshold(int x, int y) noexcept;
// RGBA8 blend of one component from integer operands: s, d ∈ [0,255] (colour), srcF, dstF
// the factor numerators ∈ [0,255]; returns the 8-bit result (eq Add/Sub/RevSub; Min/Max
// ignore factors). ditherB < 0: no dithering.
int blend8(BlendEquation eq, int s, int d, int srcF, int dstF, BlendArith8 arith, FixRound tie,
           int ditherB) noexcept;
// Fast formula for ONE/ONE_MINUS_SRC_ALPHA, ADD, Exact, no dither: s + round(d(255−as)/255),
// clamped.
inline int blend8OneInvSrcAlpha(int s, int d, int as) noexcept {
    const int x = d * (255 - as) + 128;
    const int v = s + ((x + (x >> 8)) >> 8);
    return v > 255 ? 255 : v;
}
// MODULATE of two 8-bit codes, round(a·b/255) half up as (t + (t >> 8)) >> 8, t = a·b + 128.
// It equals the binary32 texture-environment product re-encoded for an RGBA8 write,
// encodeUnorm8(decodeUnorm8(a) · decodeUnorm8(b)), for every pair (exhaustive test in
// tests/raster/fragment_ops_test.cpp): fused device routines keep colours as codes.
inline int modulate8(int a, int b) noexcept {
    const int t = a * b + 128;
    return (t + (t >> 8)) >> 8;
}

}  // namespace tetrast::raster
