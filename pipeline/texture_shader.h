// NV_texture_shader / NV_texture_shader2 / NV_texture_shader3 stages (docs/pipeline.md §7):
// the GL state as a plain struct (TextureShaderSetup), compiled once per draw into a
// TextureShaderProgram that runs 2×2 quads. Its output per unit is the texture unit RGBA result
// — what the register combiners read as TEXTUREi — plus the typed shader result, a kill mask
// (CULL_FRAGMENT, depth-replace reject) and an optional replaced depth. The glue FragmentStage
// (texture shaders → register combiners) is not here.
//
// Semantics, as implemented:
//  * Stages run in unit order over every lane of the quad (helper lanes too, so dependent
//    fetches see a full quad). Coordinates are the unit's interpolated (s,t,r,q), read
//    non-projective; ops that divide by q do it here, in the ts.arith type.
//  * Consistency (§6.1): compile() checks what depends only on the setup (placement errors
//    are GL INVALID_OPERATION → InputError; ops beyond ts.version or not emulated →
//    UnsupportedError). Whatever depends on the bound textures (target, format, result types
//    of previous stages, the one-depth-replace rule) is a forward pass once per draw over
//    the TextureAccess (resolve() → TsPlan); an inconsistent stage behaves as NONE: RGBA (0,0,0,0),
//    result invalid, and every stage reading it is inconsistent too.
//  * Arithmetic (ts.arith, [F]): each operation rounded in binary32 or binary64, no fused
//    multiply-add, fixed evaluation order: dot = (s·a + t·b) + r·c; offset s' = (s + a1·ds) +
//    a3·dt, t' = (t + a2·ds) + a4·dt; signed HILO's third component
//    sqrt(max(0, (1 − hi·hi) − lo·lo)) (IEEE sqrt, correctly rounded). Texture fetches take
//    their coordinates in the interpolator's type (the quad's Real).
//  * Results: unsigned RGBA in [0,1]; signed RGBA in [−1,1]; HILO shader results are
//    (hi, lo, 0, 0) and reach the combiners as (0,0,0,0); DOT_PRODUCT's shader result is
//    the float dot (stored in r), RGBA (0,0,0,0); PASS_THROUGH clamp01(s,t,r,q);
//    DOT_PRODUCT_PASS_THROUGH clamp01(dot)×4; an ALPHA texel's RGB in the register is
//    ts.alpha_rgb (1 per Table 3.E by default).
//  * CULL_FRAGMENT compares with IEEE semantics: GEQUAL passes iff x ≥ 0 (−0 passes),
//    LESS passes iff x < 0 (so −0 and NaN fail under LESS, NaN fails under GEQUAL).
//  * DOT_PRODUCT_DEPTH_REPLACE: depth = dotP/dotC; DOT_PRODUCT_AFFINE_DEPTH_REPLACE (ts3):
//    depth = dotC; a lane whose depth is outside [min(n,f), max(n,f)] of setup.depthRange
//    (or NaN) is killed.
//  * Offset ops: (ds, dt) from a texture offset group — a DSDT8, DSDT8_MAG8 or
//    DSDT8_MAG8_INTENSITY8 texel (OFFSET_TEXTURE_*, OFFSET_PROJECTIVE_*) — or a signed HILO
//    (OFFSET_HILO_*); the projective forms divide s, t by q before the offset.
//  * The _SCALE offset ops (OFFSET_TEXTURE_2D/RECTANGLE_SCALE, ts3 OFFSET_PROJECTIVE_*_SCALE)
//    fetch as their unscaled form, need a DS/DT/MAG previous input (DSDT8_MAG8 or
//    DSDT8_MAG8_INTENSITY8) and an unsigned RGBA texture of their own (else inconsistent),
//    and scale the RGB of the texture unit result by f = clamp01((scale·mag) + bias) — mag
//    the previous input's magnitude, scale/bias the stage's OFFSET_TEXTURE_SCALE/BIAS —
//    each of the ·, +, and the three products rounded once in ts.arith (the clamp maps NaN
//    to 0). Alpha is not scaled; the typed shader result is the unscaled texel.
//  * Cube maps (raster TexTarget::CubeMap): TEXTURE_CUBE_MAP fetches at (s, t, r), q
//    ignored; DOT_PRODUCT_TEXTURE_CUBE_MAP at (dotPP, dotP, dotC); the REFLECT ops at
//    R = f·N − E with N = (dotPP, dotP, dotC), f = (2·(N·E)) / (N·N), N·E = (Nx·Ex + Ny·Ey) +
//    Nz·Ez (likewise N·N), E = (q_{i−2}, q_{i−1}, q_i) or CONST_EYE, each operation rounded
//    once in ts.arith (N = 0 gives NaN, which samples as coordinate 0);
//    DEPENDENT_RGB_TEXTURE_CUBE_MAP (ts3) at 2c − 1 of an unsigned previous RGB, c of a
//    signed one.
//  * Not emulated (UnsupportedError at compile, naming the op): DOT_PRODUCT_DIFFUSE_CUBE_MAP
//    (its look-ahead to stage i+1's dot product).
//  * Float textures (RGBA16F/RGBA32F) have no texture-shader result type here: a stage
//    fetching one is inconsistent.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "core/enum_names.h"
#include "pipeline/front/program_lexer.h"
#include "pipeline/profile.h"
#include "pipeline/stages.h"
#include "raster/texture.h"

namespace tetrast::pipeline {

// SHADER_OPERATION_NV values (GL names without the _NV suffix in comments).
enum class TsOp : uint8_t {
    None,
    Texture1D,
    Texture2D,
    TextureRectangle,
    TextureCubeMap,
    PassThrough,
    CullFragment,
    OffsetTexture2D,
    OffsetTexture2DScale,
    OffsetTextureRectangle,
    OffsetTextureRectangleScale,
    DependentArTexture2D,
    DependentGbTexture2D,
    DotProduct,
    DotProductTexture2D,
    DotProductTextureRectangle,
    DotProductTextureCubeMap,
    DotProductReflectCubeMap,
    DotProductConstEyeReflectCubeMap,
    DotProductDiffuseCubeMap,
    DotProductDepthReplace,
    // NV_texture_shader2
    Texture3D,
    DotProductTexture3D,
    // NV_texture_shader3
    OffsetProjectiveTexture2D,
    OffsetProjectiveTexture2DScale,
    OffsetProjectiveTextureRectangle,
    OffsetProjectiveTextureRectangleScale,
    OffsetHiloTexture2D,
    OffsetHiloTextureRectangle,
    OffsetHiloProjectiveTexture2D,
    OffsetHiloProjectiveTextureRectangle,
    DependentHiloTexture2D,
    DependentRgbTexture3D,
    DependentRgbTextureCubeMap,
    DotProductPassThrough,
    DotProductTexture1D,
    DotProductAffineDepthReplace,
};
inline constexpr int kTsOpCount = static_cast<int>(TsOp::DotProductAffineDepthReplace) + 1;

// GL spelling ("DOT_PRODUCT_NV", "TEXTURE_2D", ...).
const char* toString(TsOp op);
// Accepts the GL spelling with or without the GL_ prefix and the _NV suffix.
std::optional<TsOp> tsOpFromName(std::string_view name);
// 1, 2 or 3: the NV_texture_shader level that defines the op.
int tsOpVersion(TsOp op);

enum class TsCull : uint8_t { GEqual, Less };  // CULL_MODES_NV entries
enum class TsDotMapping : uint8_t {            // RGBA_UNSIGNED_DOT_PRODUCT_MAPPING_NV
    UnsignedIdentity,
    ExpandNormal,
    ForceBlueToOne,  // NV_texture_shader3
};
inline constexpr auto kTsDotMappingNames =
    enumNames<TsDotMapping>({"UNSIGNED_IDENTITY_NV", "EXPAND_NORMAL_NV", "FORCE_BLUE_TO_ONE_NV"});
inline const char* toString(TsDotMapping m) { return kTsDotMappingNames.name(m); }

// TexEnv(TEXTURE_SHADER_NV, ...) state of one texture unit; defaults are the GL defaults.
struct TextureShaderStage {
    TsOp op = TsOp::None;
    int previous = 0;  // PREVIOUS_TEXTURE_INPUT_NV as a unit index (TEXTURE0 + previous)
    std::array<TsCull, 4> cull{TsCull::GEqual, TsCull::GEqual, TsCull::GEqual, TsCull::GEqual};
    TsDotMapping mapping = TsDotMapping::UnsignedIdentity;
    std::array<float, 4> offsetMatrix{1.f, 0.f, 0.f, 1.f};  // a1..a4, column-major [a1 a3; a2 a4]
    float offsetScale = 1.f;  // OFFSET_TEXTURE_SCALE_NV (the _SCALE ops)
    float offsetBias = 0.f;   // OFFSET_TEXTURE_BIAS_NV
};

struct TextureShaderSetup {
    std::array<TextureShaderStage, kMaxTextureUnits> stages{};
    std::array<float, 3> constEye{0.f, 0.f, -1.f};  // CONST_EYE_NV
    // glDepthRange(n, f) of the draw: a replaced depth outside [min, max] kills the lane.
    std::array<double, 2> depthRange{0.0, 1.0};
};

// Typed shader result of a stage (NV_texture_shader "texture shader results").
enum class TsResultType : uint8_t {
    Invalid,
    UnsignedRgba,
    SignedRgba,
    UnsignedHilo,
    SignedHilo,
    Float,       // DOT_PRODUCT_NV
    Dsdt,        // texture offset group (DSDT8 fetch): (ds, dt, 0, 0); (0,0,0,0) to the combiners
    DsdtMag,     // DS/DT/MAG group (DSDT8_MAG8): (ds, dt, mag, 0); (0,0,0,0) to the combiners
    DsdtMagVib,  // DS/DT/MAG/VIB group (DSDT8_MAG8_INTENSITY8): (ds, dt, mag, vib); the
                 // combiners get (0,0,0,vib) (Table 3.E)
};
inline constexpr auto kTsResultTypeNames =
    enumNames<TsResultType>({"invalid", "unsigned_rgba", "signed_rgba", "unsigned_hilo",
                             "signed_hilo", "float", "dsdt", "dsdt_mag", "dsdt_mag_vib"});
inline const char* toString(TsResultType t) { return kTsResultTypeNames.name(t); }

// Per-quad output. Units ≥ stages() are (0,0,0,0), Invalid.
template <class Real>
struct TextureShaderQuadResult {
    // Texture unit RGBA result = combiner register TEXTUREi.
    std::array<raster::QuadColor<Real>, kMaxTextureUnits> tex{};
    // Typed shader result: RGBA; (hi, lo, 0, 0); (dot, 0, 0, 0) for Float; 0 for Invalid.
    std::array<raster::QuadColor<Real>, kMaxTextureUnits> shader{};
    std::array<TsResultType, kMaxTextureUnits> type{};
    std::array<uint8_t, kMaxTextureUnits> consistent{};
    uint32_t kill = 0;           // lanes discarded: CULL_FRAGMENT, depth replace out of range
    bool depthReplaced = false;  // a consistent depth-replace stage ran: depth[] is valid
    Real depth[4]{};
};

// The texture-dependent part of consistency (§6.1) for one set of bound textures.
struct TsResolution {
    std::array<uint8_t, kMaxTextureUnits> consistent{};
    std::array<TsResultType, kMaxTextureUnits> type{};
    int depthStage = -1;  // the consistent depth-replace stage, if any
};

// The working state of one quad in TextureShaderProgram::run (texture_shader.cpp), and the
// routine of one stage's op on it: Real the quad's type, M the ts.arith math type.
template <class Real, class M>
struct TsQuadState;
template <class Real, class M>
using TsStageFn = void (*)(TsQuadState<Real, M>& q, int stage);

// The per-draw plan of a program (TextureShaderProgram::resolve): everything that depends on
// the bound textures but not on the fragment, worked out once per draw instead of per quad —
// the consistency pass, each stage's op routine, and each unit's sampler already set for the
// texture-shader consumer (ALPHA → (1,1,1,A), HILO/DSDT → their typed components;
// TextureAccess's consumer form would otherwise copy the sampler on every fetch). Plain
// data; a draw shares one plan across threads (run() only reads it).
template <class Real>
struct TsPlan {
    TsResolution resolution;
    TextureAccess<Real> tex;  // the draw's units, consumer = TexConsumer::TextureShader
    // Unit i fetches an ALPHA texture and ts.alpha_rgb = zero: its TEXTUREi RGB is 0.
    std::array<uint8_t, kMaxTextureUnits> alphaRgbZero{};
    // Stage i's op with binary32 / binary64 arithmetic; nullptr for an inconsistent stage.
    std::array<TsStageFn<Real, float>, kMaxTextureUnits> stageF{};
    std::array<TsStageFn<Real, double>, kMaxTextureUnits> stageD{};
};

class TextureShaderProgram {
  public:
    TextureShaderProgram() = default;
    // Validates the setup against the profile (ts.stages, ts.version, ts.arith, ts.alpha_rgb).
    // InputError for GL INVALID_OPERATION placements (an op needing a previous stage on unit
    // 0, the dot-product ops on too early a unit, DOT_PRODUCT_NV on the last unit, a previous
    // input ≥ the unit, a non-NONE op on a unit ≥ ts.stages); UnsupportedError naming an op
    // that is above ts.version or not emulated (see the file comment).
    static TextureShaderProgram compile(const TextureShaderSetup& setup, const Profile& profile);

    const TextureShaderSetup& setup() const { return setup_; }
    int stages() const { return stages_; }
    // TEXn groups read (all stages whose op reads its coordinates), perspective-correct and
    // NON-projective.
    VaryingSpec inputs() const { return inputs_; }
    bool writesDepth() const { return writesDepth_; }

    // The per-draw plan for the bound textures: call once per draw (the textures and their
    // samplers are fixed for it), then run(plan, quad, out) for every quad.
    template <class Real>
    TsPlan<Real> resolve(const TextureAccess<Real>& tex) const noexcept;

    // Runs one quad with a plan from resolve(). const, thread safe, no allocation.
    // Real = float or double.
    template <class Real>
    void run(const TsPlan<Real>& plan, const FragmentQuad<Real>& quad,
             TextureShaderQuadResult<Real>& out) const noexcept;

    // One-off form: resolve(tex) then run — the same result, with the per-draw work redone on
    // every call (for single fragments such as `tetrast eval texshader`, and tests).
    template <class Real>
    void run(const FragmentQuad<Real>& quad, const TextureAccess<Real>& tex,
             TextureShaderQuadResult<Real>& out) const noexcept {
        run(resolve(tex), quad, out);
    }

  private:
    template <class Real, class M>
    void runT(const TsPlan<Real>& plan, const FragmentQuad<Real>& quad,
              TextureShaderQuadResult<Real>& out) const noexcept;

    TextureShaderSetup setup_{};
    int stages_ = 0;
    TextureShaderKnobs knobs_{};
    VaryingSpec inputs_{};
    bool writesDepth_ = false;
};

// ---- nvparse "!!TS1.0" text (pipeline/front/ts_parser.cpp)
// ---------------------------------------------

// Parses an nvparse texture-shader script: the header `!!TS1.0`, then one instruction per
// stage ending in `;` (nop(), texture_1d/2d/3d/rectangle/cube_map(), pass_through(),
// cull_fragment(GEQUAL_TO_ZERO|LESS_THAN_ZERO ×4), offset_[projective_]2d|rectangle[_scale]
// (texN, a1, a2, a3, a4[, scale, bias]), dependent_ar|gb(texN), and the dot-product families
// dot_product_2d|rectangle|depth_replace_1of2/2of2, dot_product_3d|cube_map|
// reflect_cube_map_eye_from_qs|reflect_cube_map_const_eye|
// cube_map_and_reflect_cube_map_eye_from_qs|cube_map_and_reflect_cube_map_const_eye_1of3..3of3
// whose argument is texN or expand(texN) (EXPAND_NORMAL); the const_eye 1of3 forms add
// the eye vector ex, ey, ez). `//`, `/* */` and `#` comments. A family must appear complete
// and in order (1of2 then 2of2). Fewer than `maxStages` instructions leave NONE.
// Errors are ProgramError (an InputError): "FILE:LINE: column C: message (at 'TOKEN')".
TextureShaderSetup parseTextureShaderText(std::string_view source, const std::string& file = "",
                                          int maxStages = 4);

// ---- Weiler, Kraus & Ertl 2002 minimum texture (§4.1, Fig. 8; docs/pipeline.md §12) ----------

// Layout of the minimum texture's texel.
enum class MinimumTextureLayout : uint8_t {
    // LUMINANCE8_ALPHA8 (L = min, A = 1): the paper's choice. Under NV_texture_shader a
    // DOT_PRODUCT reads (L, L, L) — the constant 1 is reachable only with the ts3
    // FORCE_BLUE_TO_ONE mapping (s·L + t·L + r).
    La8,
    // RGBA8 (min, min, 1, 1): the same trick within NV_texture_shader 1/2 (GeForce3): the
    // blue 1 lets DOT_PRODUCT add the r coordinate as a constant.
    Rgba8BlueOne,
};

// An n×n×n 3D texture whose texel (i, j, k) holds min of its texel centre
// ((i+½)/n, (j+½)/n, (k+½)/n) = (min(i,j,k)+½)/n, stored as an uploaded float (rounded to
// 8 bits with the profile's tex.upload_round). Sample it with minimumTextureSampler() and
// the homogeneous coordinate q (TEXTURE_3D divides by q). n: 1..1024 (InputError otherwise).
raster::Texture makeMinimumTexture(int n, MinimumTextureLayout layout = MinimumTextureLayout::La8,
                                   const raster::TextureKnobs& knobs = {});
// CLAMP_TO_EDGE on s, t, r (ray parameters > 1 clamp harmlessly, §4.1), LINEAR.
raster::SamplerState minimumTextureSampler();

// The Figure 8 setup: stage 0 TEXTURE_3D (minimum texture, coordinates (t1, t2, t3, w));
// stage 1 DOT_PRODUCT (w·g_d, 0, s_f) → s_b = g_d·l + s_f; stage 2 DOT_PRODUCT (0, 0, s_f) →
// s_f; stage 3 DOT_PRODUCT_TEXTURE_3D (w, 0, 0) → l, and the 3D lookup at (s_b, s_f, l) —
// the paper's order; the stages only take dot products, so the caller's coordinates decide
// (vicp_gf3.vp feeds s_f to stage 1 and s_b to stage 2: the (front, back, length) table axes).
// The constant s_f rides in r (the paper puts it in q, which NV_texture_shader's 3-component
// dot product does not read). La8 sets FORCE_BLUE_TO_ONE on stages 1–2 (needs ts.version 3);
// Rgba8BlueOne uses UNSIGNED_IDENTITY (any version ≥ 2).
TextureShaderSetup weilerFigure8Setup(MinimumTextureLayout layout);

}  // namespace tetrast::pipeline
