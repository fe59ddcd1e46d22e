// NV_texture_shader 1–3 stages (see texture_shader.h for the semantics and arithmetic).
#include "pipeline/texture_shader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/error.h"

namespace tetrast::pipeline {
namespace {

using raster::TexTarget;

// What an op needs; one row per TsOp, in enum order.
enum class Tgt : uint8_t { None, T1D, T2D, T3D, Rect, Cube };
enum class Prev : uint8_t {
    None,     // reads no previous texture input
    AnyDot,   // RGBA (unsigned/signed) or HILO (unsigned/signed) — the dot-product rules
    UnsRgba,  // unsigned RGBA
    UnsHilo,  // unsigned HILO
    SgnHilo,  // signed HILO
    Dsdt,     // a texture offset group (DS/DT, DS/DT/MAG or DS/DT/MAG/VIB)
    DsdtMag,  // a texture offset group with a magnitude (DS/DT/MAG or DS/DT/MAG/VIB)
    AnyRgba,  // unsigned or signed RGBA (DEPENDENT_RGB_TEXTURE_CUBE_MAP)
};
struct OpInfo {
    TsOp op;
    const char* name;
    int version;
    Tgt target;               // texture the stage fetches from (its own unit)
    Prev prev;                // previous-texture-input requirement
    int dotsBefore;           // stages i−1 (and i−2) that must be DOT_PRODUCT_NV
    bool coords;              // reads its own (s, t, r, q)
    const char* unsupported;  // non-null: not emulated, why
};

constexpr const char* kNoDiffuse =
    "its look-ahead to the next stage's reflection dot product is not emulated";

constexpr OpInfo kOps[kTsOpCount] = {
    {TsOp::None, "NONE", 1, Tgt::None, Prev::None, 0, false, nullptr},
    {TsOp::Texture1D, "TEXTURE_1D", 1, Tgt::T1D, Prev::None, 0, true, nullptr},
    {TsOp::Texture2D, "TEXTURE_2D", 1, Tgt::T2D, Prev::None, 0, true, nullptr},
    {TsOp::TextureRectangle, "TEXTURE_RECTANGLE_NV", 1, Tgt::Rect, Prev::None, 0, true, nullptr},
    {TsOp::TextureCubeMap, "TEXTURE_CUBE_MAP_ARB", 1, Tgt::Cube, Prev::None, 0, true, nullptr},
    {TsOp::PassThrough, "PASS_THROUGH_NV", 1, Tgt::None, Prev::None, 0, true, nullptr},
    {TsOp::CullFragment, "CULL_FRAGMENT_NV", 1, Tgt::None, Prev::None, 0, true, nullptr},
    {TsOp::OffsetTexture2D, "OFFSET_TEXTURE_2D_NV", 1, Tgt::T2D, Prev::Dsdt, 0, true, nullptr},
    {TsOp::OffsetTexture2DScale, "OFFSET_TEXTURE_2D_SCALE_NV", 1, Tgt::T2D, Prev::DsdtMag, 0, true,
     nullptr},
    {TsOp::OffsetTextureRectangle, "OFFSET_TEXTURE_RECTANGLE_NV", 1, Tgt::Rect, Prev::Dsdt, 0, true,
     nullptr},
    {TsOp::OffsetTextureRectangleScale, "OFFSET_TEXTURE_RECTANGLE_SCALE_NV", 1, Tgt::Rect,
     Prev::DsdtMag, 0, true, nullptr},
    {TsOp::DependentArTexture2D, "DEPENDENT_AR_TEXTURE_2D_NV", 1, Tgt::T2D, Prev::UnsRgba, 0, false,
     nullptr},
    {TsOp::DependentGbTexture2D, "DEPENDENT_GB_TEXTURE_2D_NV", 1, Tgt::T2D, Prev::UnsRgba, 0, false,
     nullptr},
    {TsOp::DotProduct, "DOT_PRODUCT_NV", 1, Tgt::None, Prev::AnyDot, 0, true, nullptr},
    {TsOp::DotProductTexture2D, "DOT_PRODUCT_TEXTURE_2D_NV", 1, Tgt::T2D, Prev::AnyDot, 1, true,
     nullptr},
    {TsOp::DotProductTextureRectangle, "DOT_PRODUCT_TEXTURE_RECTANGLE_NV", 1, Tgt::Rect,
     Prev::AnyDot, 1, true, nullptr},
    {TsOp::DotProductTextureCubeMap, "DOT_PRODUCT_TEXTURE_CUBE_MAP_NV", 1, Tgt::Cube, Prev::AnyDot,
     2, true, nullptr},
    {TsOp::DotProductReflectCubeMap, "DOT_PRODUCT_REFLECT_CUBE_MAP_NV", 1, Tgt::Cube, Prev::AnyDot,
     2, true, nullptr},
    {TsOp::DotProductConstEyeReflectCubeMap, "DOT_PRODUCT_CONST_EYE_REFLECT_CUBE_MAP_NV", 1,
     Tgt::Cube, Prev::AnyDot, 2, true, nullptr},
    {TsOp::DotProductDiffuseCubeMap, "DOT_PRODUCT_DIFFUSE_CUBE_MAP_NV", 1, Tgt::Cube, Prev::AnyDot,
     1, true, kNoDiffuse},
    {TsOp::DotProductDepthReplace, "DOT_PRODUCT_DEPTH_REPLACE_NV", 1, Tgt::None, Prev::AnyDot, 1,
     true, nullptr},
    {TsOp::Texture3D, "TEXTURE_3D", 2, Tgt::T3D, Prev::None, 0, true, nullptr},
    {TsOp::DotProductTexture3D, "DOT_PRODUCT_TEXTURE_3D_NV", 2, Tgt::T3D, Prev::AnyDot, 2, true,
     nullptr},
    {TsOp::OffsetProjectiveTexture2D, "OFFSET_PROJECTIVE_TEXTURE_2D_NV", 3, Tgt::T2D, Prev::Dsdt, 0,
     true, nullptr},
    {TsOp::OffsetProjectiveTexture2DScale, "OFFSET_PROJECTIVE_TEXTURE_2D_SCALE_NV", 3, Tgt::T2D,
     Prev::DsdtMag, 0, true, nullptr},
    {TsOp::OffsetProjectiveTextureRectangle, "OFFSET_PROJECTIVE_TEXTURE_RECTANGLE_NV", 3, Tgt::Rect,
     Prev::Dsdt, 0, true, nullptr},
    {TsOp::OffsetProjectiveTextureRectangleScale, "OFFSET_PROJECTIVE_TEXTURE_RECTANGLE_SCALE_NV", 3,
     Tgt::Rect, Prev::DsdtMag, 0, true, nullptr},
    {TsOp::OffsetHiloTexture2D, "OFFSET_HILO_TEXTURE_2D_NV", 3, Tgt::T2D, Prev::SgnHilo, 0, true,
     nullptr},
    {TsOp::OffsetHiloTextureRectangle, "OFFSET_HILO_TEXTURE_RECTANGLE_NV", 3, Tgt::Rect,
     Prev::SgnHilo, 0, true, nullptr},
    {TsOp::OffsetHiloProjectiveTexture2D, "OFFSET_HILO_PROJECTIVE_TEXTURE_2D_NV", 3, Tgt::T2D,
     Prev::SgnHilo, 0, true, nullptr},
    {TsOp::OffsetHiloProjectiveTextureRectangle, "OFFSET_HILO_PROJECTIVE_TEXTURE_RECTANGLE_NV", 3,
     Tgt::Rect, Prev::SgnHilo, 0, true, nullptr},
    {TsOp::DependentHiloTexture2D, "DEPENDENT_HILO_TEXTURE_2D_NV", 3, Tgt::T2D, Prev::UnsHilo, 0,
     false, nullptr},
    {TsOp::DependentRgbTexture3D, "DEPENDENT_RGB_TEXTURE_3D_NV", 3, Tgt::T3D, Prev::UnsRgba, 0,
     false, nullptr},
    {TsOp::DependentRgbTextureCubeMap, "DEPENDENT_RGB_TEXTURE_CUBE_MAP_NV", 3, Tgt::Cube,
     Prev::AnyRgba, 0, false, nullptr},
    {TsOp::DotProductPassThrough, "DOT_PRODUCT_PASS_THROUGH_NV", 3, Tgt::None, Prev::AnyDot, 0,
     true, nullptr},
    {TsOp::DotProductTexture1D, "DOT_PRODUCT_TEXTURE_1D_NV", 3, Tgt::T1D, Prev::AnyDot, 0, true,
     nullptr},
    {TsOp::DotProductAffineDepthReplace, "DOT_PRODUCT_AFFINE_DEPTH_REPLACE_NV", 3, Tgt::None,
     Prev::AnyDot, 0, true, nullptr},
};

const OpInfo& info(TsOp op) { return kOps[static_cast<int>(op)]; }

constexpr bool isDepthReplace(TsOp op) {
    return op == TsOp::DotProductDepthReplace || op == TsOp::DotProductAffineDepthReplace;
}
bool computesDot(TsOp op) { return info(op).prev == Prev::AnyDot; }
constexpr bool isOffsetScale(TsOp op) { return kOps[static_cast<int>(op)].prev == Prev::DsdtMag; }
constexpr bool isProjectiveOffset(TsOp op) {
    return op == TsOp::OffsetProjectiveTexture2D || op == TsOp::OffsetProjectiveTexture2DScale ||
           op == TsOp::OffsetProjectiveTextureRectangle ||
           op == TsOp::OffsetProjectiveTextureRectangleScale ||
           op == TsOp::OffsetHiloProjectiveTexture2D ||
           op == TsOp::OffsetHiloProjectiveTextureRectangle;
}

bool targetMatches(Tgt t, TexTarget target) {
    switch (t) {
        case Tgt::T1D:
            return target == TexTarget::Tex1D;
        case Tgt::T2D:
            return target == TexTarget::Tex2D;
        case Tgt::T3D:
            return target == TexTarget::Tex3D;
        case Tgt::Rect:
            return target == TexTarget::Rectangle;
        case Tgt::Cube:
            return target == TexTarget::CubeMap;
        default:
            return false;
    }
}

// Result type of a texel fetch, Invalid for formats without a shader result type.
TsResultType fetchType(raster::TexFormat f) {
    using raster::BaseFormat;
    if (raster::isFloatFormat(f)) return TsResultType::Invalid;
    const bool sgn = raster::isSignedFormat(f);
    switch (raster::baseFormat(f)) {
        case BaseFormat::DsdtMag:
            return TsResultType::DsdtMag;
        case BaseFormat::DsdtMagIntensity:
            return TsResultType::DsdtMagVib;
        case BaseFormat::Hilo:  // HILO16, SIGNED_HILO16 and DSDT8 (two signed components)
            if (f == raster::TexFormat::DSDT8) return TsResultType::Dsdt;
            return sgn ? TsResultType::SignedHilo : TsResultType::UnsignedHilo;
        default:  // the colour base formats
            return sgn ? TsResultType::SignedRgba : TsResultType::UnsignedRgba;
    }
}

bool prevAccepts(Prev p, TsResultType t) {
    switch (p) {
        case Prev::None:
            return true;
        case Prev::AnyDot:
            return t == TsResultType::UnsignedRgba || t == TsResultType::SignedRgba ||
                   t == TsResultType::UnsignedHilo || t == TsResultType::SignedHilo;
        case Prev::UnsRgba:
            return t == TsResultType::UnsignedRgba;
        case Prev::UnsHilo:
            return t == TsResultType::UnsignedHilo;
        case Prev::SgnHilo:
            return t == TsResultType::SignedHilo;
        case Prev::Dsdt:
            return t == TsResultType::Dsdt || t == TsResultType::DsdtMag ||
                   t == TsResultType::DsdtMagVib;
        case Prev::DsdtMag:
            return t == TsResultType::DsdtMag || t == TsResultType::DsdtMagVib;
        case Prev::AnyRgba:
            return t == TsResultType::UnsignedRgba || t == TsResultType::SignedRgba;
    }
    return false;
}

std::string stageName(int i, TsOp op) {
    return fmt::format("texture shader stage {} ({})", i, toString(op));
}

template <class T>
inline T clamp01(T v) noexcept {
    // NaN → 0 (a NaN coordinate passes through as 0, like a NaN texture coordinate).
    if (!(v > T(0))) return T(0);
    return v > T(1) ? T(1) : v;
}

}  // namespace

const char* toString(TsOp op) { return info(op).name; }

std::optional<TsOp> tsOpFromName(std::string_view name) {
    if (name.substr(0, 3) == "GL_") name.remove_prefix(3);
    for (const OpInfo& o : kOps) {
        std::string_view n = o.name;
        if (name == n) return o.op;
        // Without the vendor suffix (_NV, _ARB).
        for (std::string_view suf : {std::string_view("_NV"), std::string_view("_ARB")})
            if (n.size() > suf.size() && n.substr(n.size() - suf.size()) == suf &&
                name == n.substr(0, n.size() - suf.size()))
                return o.op;
        // TEXTURE_1D etc. also spelled with _NV? No such names; nothing else to try.
    }
    return std::nullopt;
}

int tsOpVersion(TsOp op) { return info(op).version; }

// ---- compile ----------------------------------------------------------------------------------

TextureShaderProgram TextureShaderProgram::compile(const TextureShaderSetup& setup,
                                                   const Profile& profile) {
    TextureShaderProgram p;
    p.setup_ = setup;
    p.knobs_ = profile.ts;
    const int n = profile.ts.stages;
    if (n < 1 || n > kMaxTextureUnits)
        throw InputError(fmt::format("ts.stages = {}: expected 1..{}", n, kMaxTextureUnits));
    if (profile.ts.version < 1 || profile.ts.version > 3)
        throw InputError(fmt::format("ts.version = {}: expected 1..3", profile.ts.version));
    p.stages_ = n;
    for (int i = 0; i < kMaxTextureUnits; ++i) {
        const TextureShaderStage& st = setup.stages[size_t(i)];
        const OpInfo& oi = info(st.op);
        if (i >= n) {
            if (st.op != TsOp::None)
                throw InputError(
                    fmt::format("{}: this profile has {} texture shader stages (ts.stages)",
                                stageName(i, st.op), n));
            continue;
        }
        if (oi.version > profile.ts.version)
            TETRAST_UNSUPPORTED(fmt::format(
                "{}: {} is an NV_texture_shader{} operation; this profile has ts.version={}",
                stageName(i, st.op), oi.name, oi.version, profile.ts.version));
        if (oi.unsupported)
            TETRAST_UNSUPPORTED(fmt::format("{}: {} is not emulated: {}", stageName(i, st.op),
                                            oi.name, oi.unsupported));
        if (st.mapping == TsDotMapping::ForceBlueToOne && computesDot(st.op) &&
            profile.ts.version < 3)
            TETRAST_UNSUPPORTED(fmt::format(
                "{}: FORCE_BLUE_TO_ONE_NV is NV_texture_shader3; this profile has ts.version={}",
                stageName(i, st.op), profile.ts.version));
        // Placement errors (GL INVALID_OPERATION at TexEnv).
        if (oi.prev != Prev::None) {
            if (i == 0)
                throw InputError(
                    fmt::format("{}: INVALID_OPERATION: unit 0 has no previous texture input",
                                stageName(i, st.op)));
            if (st.previous < 0 || st.previous >= i)
                throw InputError(fmt::format(
                    "{}: INVALID_OPERATION: PREVIOUS_TEXTURE_INPUT_NV = TEXTURE{} must be a unit "
                    "below {}",
                    stageName(i, st.op), st.previous, i));
        }
        if (i < oi.dotsBefore + 1 && oi.dotsBefore > 0)
            throw InputError(fmt::format(
                "{}: INVALID_OPERATION: needs {} DOT_PRODUCT_NV stage(s) and a previous input "
                "before it, so it cannot be on unit {}",
                stageName(i, st.op), oi.dotsBefore, i));
        if (i == n - 1 && (st.op == TsOp::DotProduct || st.op == TsOp::DotProductDiffuseCubeMap))
            throw InputError(fmt::format(
                "{}: INVALID_OPERATION: the last texture shader stage (unit {}) cannot be {}",
                stageName(i, st.op), i, oi.name));
        if (oi.coords) {
            const auto bit = varyingBit(texVarying(i));
            p.inputs_.groups = uint16_t(p.inputs_.groups | bit);
        }
        if (isDepthReplace(st.op)) p.writesDepth_ = true;
    }
    return p;
}

// ---- the stage ops ------------------------------------------------------------------------------

template <class Real, class M>
struct TsQuadState {
    const TextureShaderSetup& setup;
    const TsPlan<Real>& plan;
    const FragmentQuad<Real>& quad;
    TextureShaderQuadResult<Real>& out;
    // Shader results in the math type: [stage][component][lane]; dots per stage.
    M val[kMaxTextureUnits][4][4] = {};
    M dot[kMaxTextureUnits][4] = {};
    // The current stage's texel (when `fetched`) and the _SCALE ops' RGB factor (`scaled`).
    raster::QuadColor<Real> texel{};
    bool fetched = false;
    bool scaled = false;
    M rgbScale[4] = {};

    M coord(int unit, int c, int k) const { return static_cast<M>(quad.v[3 + unit][c][k]); }
    // Fetches unit's texture at (s, t, r) into texel.
    void fetch(int unit, const M s[4], const M t[4], const M r[4]) {
        raster::QuadCoords<Real> qc;
        for (int k = 0; k < 4; ++k) {
            qc.s[k] = static_cast<Real>(s[k]);
            qc.t[k] = static_cast<Real>(t[k]);
            qc.r[k] = static_cast<Real>(r[k]);
        }
        constexpr uint32_t allLanes = 0xF;
        plan.tex.sample(unit, qc, texel,
                        allLanes);  // the plan's samplers expand for texture shaders
        fetched = true;
    }
    // Dot product of the stage's (s, t, r) with the remapped previous result.
    M dotWith(int i, int k) const {
        const TextureShaderStage& st = setup.stages[size_t(i)];
        const int p = st.previous;
        const M s = coord(i, 0, k), t = coord(i, 1, k), r = coord(i, 2, k);
        const M a = val[p][0][k], b = val[p][1][k], c = val[p][2][k];
        M z = c;
        M x = a, y = b;
        switch (plan.resolution.type[size_t(p)]) {
            case TsResultType::UnsignedHilo:
                z = M(1);
                break;
            case TsResultType::SignedHilo: {
                M w = (M(1) - a * a) - b * b;
                if (!(w > M(0))) w = M(0);
                z = std::sqrt(w);
                break;
            }
            case TsResultType::UnsignedRgba:
                if (st.mapping == TsDotMapping::ExpandNormal) {
                    x = M(2) * a - M(1);
                    y = M(2) * b - M(1);
                    z = M(2) * c - M(1);
                } else if (st.mapping == TsDotMapping::ForceBlueToOne) {
                    z = M(1);
                }
                break;
            default:  // signed RGBA: as is
                break;
        }
        const M st0 = s * x;
        const M st1 = t * y;
        const M st2 = r * z;
        return (st0 + st1) + st2;
    }
};

namespace {

template <class Real, class M>
using Q = TsQuadState<Real, M>;

// NONE (consistent: a zero result), and the ops compile() refuses.
template <class Real, class M>
void opNone(Q<Real, M>&, int) {}

// TEXTURE_1D/2D/RECTANGLE/3D: at (s, t, r)/q.
template <class Real, class M>
void opTexture(Q<Real, M>& q, int i) {
    M s[4], t[4], r[4];
    for (int k = 0; k < 4; ++k) {
        const M w = q.coord(i, 3, k);
        s[k] = q.coord(i, 0, k) / w;
        t[k] = q.coord(i, 1, k) / w;
        r[k] = q.coord(i, 2, k) / w;
    }
    q.fetch(i, s, t, r);
}

// TEXTURE_CUBE_MAP: the direction (s, t, r); q is ignored.
template <class Real, class M>
void opTextureCubeMap(Q<Real, M>& q, int i) {
    M s[4], t[4], r[4];
    for (int k = 0; k < 4; ++k) {
        s[k] = q.coord(i, 0, k);
        t[k] = q.coord(i, 1, k);
        r[k] = q.coord(i, 2, k);
    }
    q.fetch(i, s, t, r);
}

template <class Real, class M>
void opPassThrough(Q<Real, M>& q, int i) {
    for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 4; ++c) q.val[i][c][k] = clamp01(q.coord(i, c, k));
}

template <class Real, class M>
void opCullFragment(Q<Real, M>& q, int i) {
    const TextureShaderStage& st = q.setup.stages[size_t(i)];
    for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 4; ++c) {
            const M x = q.coord(i, c, k);
            const bool pass = st.cull[size_t(c)] == TsCull::Less ? x < M(0) : x >= M(0);
            if (!pass) q.out.kill |= 1u << k;
        }
}

// The OFFSET_ ops: (ds, dt) from a texture offset group (ds, dt, mag, vib) or a signed HILO
// (hi, lo, 0, 0): components 0 and 1 either way. kProj: s, t ÷ q first; kScale: the RGB
// scale from the previous input's magnitude (component 2).
template <class Real, class M, bool kProj, bool kScale>
void opOffset(Q<Real, M>& q, int i) {
    const TextureShaderStage& st = q.setup.stages[size_t(i)];
    const auto& m = st.offsetMatrix;
    const M a1 = M(m[0]), a2 = M(m[1]), a3 = M(m[2]), a4 = M(m[3]);
    const int p = st.previous;
    M s[4], t[4], r[4];
    for (int k = 0; k < 4; ++k) {
        M s0 = q.coord(i, 0, k), t0 = q.coord(i, 1, k);
        if constexpr (kProj) {
            const M w = q.coord(i, 3, k);
            s0 = s0 / w;
            t0 = t0 / w;
        }
        const M ds = q.val[p][0][k], dt = q.val[p][1][k];
        s[k] = (s0 + a1 * ds) + a3 * dt;
        t[k] = (t0 + a2 * ds) + a4 * dt;
        r[k] = M(0);
    }
    q.fetch(i, s, t, r);
    if constexpr (kScale) {
        const M scale = M(st.offsetScale), bias = M(st.offsetBias);
        for (int k = 0; k < 4; ++k) q.rgbScale[k] = clamp01(scale * q.val[p][2][k] + bias);
        q.scaled = true;
    }
}

// DEPENDENT_RGB_TEXTURE_CUBE_MAP: unsigned RGB expands to 2c − 1 (the spec's 2(c − ½));
// signed RGB as is.
template <class Real, class M>
void opDependentRgbCubeMap(Q<Real, M>& q, int i) {
    const int p = q.setup.stages[size_t(i)].previous;
    const bool expand = q.plan.resolution.type[size_t(p)] == TsResultType::UnsignedRgba;
    M s[4], t[4], r[4];
    M* dst[3] = {s, t, r};
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 4; ++k)
            dst[c][k] = expand ? M(2) * q.val[p][c][k] - M(1) : q.val[p][c][k];
    q.fetch(i, s, t, r);
}

// DOT_PRODUCT_TEXTURE_CUBE_MAP at N = (dotPP, dotP, dotC); the REFLECT ops at
// R = 2(N·E)/(N·N)·N − E, E = the q of stages i−2, i−1, i, or CONST_EYE.
template <class Real, class M, TsOp kOp>
void opDotCubeMap(Q<Real, M>& q, int i) {
    M s[4], t[4], r[4];
    for (int k = 0; k < 4; ++k) {
        q.dot[i][k] = q.dotWith(i, k);
        const M nx = q.dot[i - 2][k], ny = q.dot[i - 1][k], nz = q.dot[i][k];
        if constexpr (kOp == TsOp::DotProductTextureCubeMap) {
            s[k] = nx;
            t[k] = ny;
            r[k] = nz;
            continue;
        }
        M ex, ey, ez;
        if constexpr (kOp == TsOp::DotProductReflectCubeMap) {
            ex = q.coord(i - 2, 3, k);
            ey = q.coord(i - 1, 3, k);
            ez = q.coord(i, 3, k);
        } else {
            ex = M(q.setup.constEye[0]);
            ey = M(q.setup.constEye[1]);
            ez = M(q.setup.constEye[2]);
        }
        const M ne = (nx * ex + ny * ey) + nz * ez;
        const M nn = (nx * nx + ny * ny) + nz * nz;
        const M f = (M(2) * ne) / nn;
        s[k] = f * nx - ex;
        t[k] = f * ny - ey;
        r[k] = f * nz - ez;
    }
    q.fetch(i, s, t, r);
}

// DEPENDENT_AR/GB/HILO_TEXTURE_2D, DEPENDENT_RGB_TEXTURE_3D: at components of the previous
// result.
template <class Real, class M, TsOp kOp>
void opDependent(Q<Real, M>& q, int i) {
    const int p = q.setup.stages[size_t(i)].previous;
    const auto& v = q.val[p];
    M s[4], t[4], r[4];
    for (int k = 0; k < 4; ++k) {
        if constexpr (kOp == TsOp::DependentArTexture2D) {
            s[k] = v[3][k];
            t[k] = v[0][k];
            r[k] = M(0);
        } else if constexpr (kOp == TsOp::DependentGbTexture2D) {
            s[k] = v[1][k];
            t[k] = v[2][k];
            r[k] = M(0);
        } else if constexpr (kOp == TsOp::DependentHiloTexture2D) {
            s[k] = v[0][k];
            t[k] = v[1][k];
            r[k] = M(0);
        } else {
            s[k] = v[0][k];
            t[k] = v[1][k];
            r[k] = v[2][k];
        }
    }
    q.fetch(i, s, t, r);
}

template <class Real, class M>
void opDotProduct(Q<Real, M>& q, int i) {
    for (int k = 0; k < 4; ++k) {
        q.dot[i][k] = q.dotWith(i, k);
        q.val[i][0][k] = q.dot[i][k];
    }
}

template <class Real, class M>
void opDotProductPassThrough(Q<Real, M>& q, int i) {
    for (int k = 0; k < 4; ++k) {
        q.dot[i][k] = q.dotWith(i, k);
        const M v = clamp01(q.dot[i][k]);
        for (int c = 0; c < 4; ++c) q.val[i][c][k] = v;
    }
}

// DOT_PRODUCT_TEXTURE_1D at (dotC), 2D/RECTANGLE at (dotP, dotC), 3D at (dotPP, dotP, dotC).
template <class Real, class M, TsOp kOp>
void opDotTexture(Q<Real, M>& q, int i) {
    M s[4], t[4], r[4];
    for (int k = 0; k < 4; ++k) {
        q.dot[i][k] = q.dotWith(i, k);
        if constexpr (kOp == TsOp::DotProductTexture1D) {
            s[k] = q.dot[i][k];
            t[k] = M(0);
            r[k] = M(0);
        } else if constexpr (kOp == TsOp::DotProductTexture3D) {
            s[k] = q.dot[i - 2][k];
            t[k] = q.dot[i - 1][k];
            r[k] = q.dot[i][k];
        } else {
            s[k] = q.dot[i - 1][k];
            t[k] = q.dot[i][k];
            r[k] = M(0);
        }
    }
    q.fetch(i, s, t, r);
}

// DOT_PRODUCT_DEPTH_REPLACE: depth = dotP/dotC; the AFFINE form (kAffine): depth = dotC. A
// lane outside the depth range (or NaN) is killed.
template <class Real, class M, bool kAffine>
void opDepthReplace(Q<Real, M>& q, int i) {
    const double lo = std::min(q.setup.depthRange[0], q.setup.depthRange[1]);
    const double hi = std::max(q.setup.depthRange[0], q.setup.depthRange[1]);
    q.out.depthReplaced = true;
    for (int k = 0; k < 4; ++k) {
        q.dot[i][k] = q.dotWith(i, k);
        const M z = kAffine ? q.dot[i][k] : q.dot[i - 1][k] / q.dot[i][k];
        q.out.depth[k] = static_cast<Real>(z);
        const double zd = static_cast<double>(z);
        if (!(zd >= lo && zd <= hi)) q.out.kill |= 1u << k;
    }
}

// The routine of op kOp: its family's template, instantiated for kOp where the family's
// ops differ only in a compile-time branch. NONE and the ops compile() refuses get opNone.
template <class Real, class M, TsOp kOp>
constexpr TsStageFn<Real, M> routineOf() {
    using enum TsOp;
    constexpr auto in = [](std::initializer_list<TsOp> ops) {
        return std::find(ops.begin(), ops.end(), kOp) != ops.end();
    };
    if constexpr (in({Texture1D, Texture2D, TextureRectangle, Texture3D}))
        return &opTexture<Real, M>;
    else if constexpr (kOp == TextureCubeMap)
        return &opTextureCubeMap<Real, M>;
    else if constexpr (kOp == PassThrough)
        return &opPassThrough<Real, M>;
    else if constexpr (kOp == CullFragment)
        return &opCullFragment<Real, M>;
    else if constexpr (in({OffsetTexture2D, OffsetTexture2DScale, OffsetTextureRectangle,
                           OffsetTextureRectangleScale, OffsetProjectiveTexture2D,
                           OffsetProjectiveTexture2DScale, OffsetProjectiveTextureRectangle,
                           OffsetProjectiveTextureRectangleScale, OffsetHiloTexture2D,
                           OffsetHiloTextureRectangle, OffsetHiloProjectiveTexture2D,
                           OffsetHiloProjectiveTextureRectangle}))
        return &opOffset<Real, M, isProjectiveOffset(kOp), isOffsetScale(kOp)>;
    else if constexpr (kOp == DependentRgbTextureCubeMap)
        return &opDependentRgbCubeMap<Real, M>;
    else if constexpr (in({DotProductTextureCubeMap, DotProductReflectCubeMap,
                           DotProductConstEyeReflectCubeMap}))
        return &opDotCubeMap<Real, M, kOp>;
    else if constexpr (in({DependentArTexture2D, DependentGbTexture2D, DependentHiloTexture2D,
                           DependentRgbTexture3D}))
        return &opDependent<Real, M, kOp>;
    else if constexpr (kOp == DotProduct)
        return &opDotProduct<Real, M>;
    else if constexpr (kOp == DotProductPassThrough)
        return &opDotProductPassThrough<Real, M>;
    else if constexpr (in({DotProductTexture1D, DotProductTexture2D, DotProductTextureRectangle,
                           DotProductTexture3D}))
        return &opDotTexture<Real, M, kOp>;
    else if constexpr (isDepthReplace(kOp))
        return &opDepthReplace<Real, M, kOp == DotProductAffineDepthReplace>;
    else
        return &opNone<Real, M>;
}

template <class Real, class M, size_t... I>
constexpr std::array<TsStageFn<Real, M>, kTsOpCount> routineTable(std::index_sequence<I...>) {
    return {routineOf<Real, M, static_cast<TsOp>(I)>()...};
}

// The routine of an op (resolve() stores one per consistent stage).
template <class Real, class M>
TsStageFn<Real, M> stageRoutine(TsOp op) {
    static constexpr auto kRoutines =
        routineTable<Real, M>(std::make_index_sequence<size_t{kTsOpCount}>());
    return kRoutines[static_cast<size_t>(op)];
}

// Stage i's shader result (the typed result, from val) and texture unit RGBA result (the
// TEXTUREi register), after its op ran.
template <class Real, class M>
void storeStageResult(Q<Real, M>& q, int i) {
    if (q.fetched) {
        for (int k = 0; k < 4; ++k) {
            q.val[i][0][k] = static_cast<M>(q.texel.r[k]);
            q.val[i][1][k] = static_cast<M>(q.texel.g[k]);
            q.val[i][2][k] = static_cast<M>(q.texel.b[k]);
            q.val[i][3][k] = static_cast<M>(q.texel.a[k]);
        }
    }
    const TsResultType type = q.plan.resolution.type[size_t(i)];
    const bool alphaRgbZero = q.plan.alphaRgbZero[size_t(i)];
    auto& sh = q.out.shader[size_t(i)];
    auto& reg = q.out.tex[size_t(i)];
    for (int k = 0; k < 4; ++k) {
        sh.r[k] = static_cast<Real>(q.val[i][0][k]);
        sh.g[k] = static_cast<Real>(q.val[i][1][k]);
        sh.b[k] = static_cast<Real>(q.val[i][2][k]);
        sh.a[k] = static_cast<Real>(q.val[i][3][k]);
    }
    if (type == TsResultType::UnsignedRgba || type == TsResultType::SignedRgba) {
        reg = sh;
        if (alphaRgbZero)
            for (int k = 0; k < 4; ++k) reg.r[k] = reg.g[k] = reg.b[k] = Real(0);
        if (q.scaled && !alphaRgbZero)  // (0 stays 0)
            for (int k = 0; k < 4; ++k) {
                reg.r[k] = static_cast<Real>(q.val[i][0][k] * q.rgbScale[k]);
                reg.g[k] = static_cast<Real>(q.val[i][1][k] * q.rgbScale[k]);
                reg.b[k] = static_cast<Real>(q.val[i][2][k] * q.rgbScale[k]);
            }
    } else if (type == TsResultType::DsdtMagVib) {
        for (int k = 0; k < 4; ++k) reg.a[k] = sh.a[k];  // (0, 0, 0, vibrance): Table 3.E
    }
    // HILO, DS/DT(/MAG), Float, Invalid: the texture unit RGBA result is (0,0,0,0).
}

}  // namespace
// ---- resolve ------------------------------------------------------------------------------------

template <class Real>
TsPlan<Real> TextureShaderProgram::resolve(const TextureAccess<Real>& tex) const noexcept {
    TsPlan<Real> plan;
    plan.tex = tex;
    for (auto& unit : plan.tex.units) unit.params.consumer = raster::TexConsumer::TextureShader;
    TsResolution& r = plan.resolution;
    for (int i = 0; i < stages_; ++i) {
        const TextureShaderStage& st = setup_.stages[size_t(i)];
        const OpInfo& oi = info(st.op);
        bool ok = true;
        TsResultType type = TsResultType::Invalid;
        // Own texture.
        TsResultType texType = TsResultType::Invalid;
        if (oi.target != Tgt::None) {
            const auto& unit = tex.units[size_t(i)];
            ok = unit.texture && targetMatches(oi.target, unit.texture->target());
            if (ok) texType = fetchType(unit.texture->format());
            ok = ok && texType != TsResultType::Invalid;
            // The _SCALE ops scale an RGB colour: their texture must be unsigned RGBA.
            if (isOffsetScale(st.op)) ok = ok && texType == TsResultType::UnsignedRgba;
        }
        // Previous texture input: consistent, not DOT_PRODUCT_NV, of an accepted type.
        if (ok && oi.prev != Prev::None) {
            const int pi = st.previous;
            ok = r.consistent[size_t(pi)] && setup_.stages[size_t(pi)].op != TsOp::DotProduct &&
                 prevAccepts(oi.prev, r.type[size_t(pi)]);
        }
        // Required DOT_PRODUCT_NV stages right before.
        for (int d = 1; ok && d <= oi.dotsBefore; ++d)
            ok = setup_.stages[size_t(i - d)].op == TsOp::DotProduct && r.consistent[size_t(i - d)];
        // Only one consistent depth replace (the first).
        if (ok && isDepthReplace(st.op)) {
            if (r.depthStage >= 0) {
                ok = false;
            } else {
                r.depthStage = i;
            }
        }
        if (ok) {
            switch (st.op) {
                case TsOp::None:
                case TsOp::CullFragment:
                case TsOp::DotProductDepthReplace:
                case TsOp::DotProductAffineDepthReplace:
                    type = TsResultType::Invalid;
                    break;
                case TsOp::PassThrough:
                case TsOp::DotProductPassThrough:
                    type = TsResultType::UnsignedRgba;
                    break;
                case TsOp::DotProduct:
                    type = TsResultType::Float;
                    break;
                default:
                    type = texType;
                    break;
            }
        }
        r.consistent[size_t(i)] = ok ? 1 : 0;
        r.type[size_t(i)] = type;
        plan.alphaRgbZero[size_t(i)] =
            ok && oi.target != Tgt::None && knobs_.alphaRgb == TsAlphaRgb::Zero &&
            raster::baseFormat(tex.units[size_t(i)].texture->format()) == raster::BaseFormat::Alpha;
        if (ok) {
            plan.stageF[size_t(i)] = stageRoutine<Real, float>(st.op);
            plan.stageD[size_t(i)] = stageRoutine<Real, double>(st.op);
        }
    }
    return plan;
}

// ---- run ----------------------------------------------------------------------------------------

template <class Real>
void TextureShaderProgram::run(const TsPlan<Real>& plan, const FragmentQuad<Real>& quad,
                               TextureShaderQuadResult<Real>& out) const noexcept {
    if (knobs_.arith == TsArith::Binary64) {
        runT<Real, double>(plan, quad, out);
    } else {
        runT<Real, float>(plan, quad, out);
    }
}

template <class Real, class M>
void TextureShaderProgram::runT(const TsPlan<Real>& plan, const FragmentQuad<Real>& quad,
                                TextureShaderQuadResult<Real>& out) const noexcept {
    out = TextureShaderQuadResult<Real>{};
    const TsResolution& res = plan.resolution;
    const auto& routines = [&]() -> const auto& {
        if constexpr (std::is_same_v<M, double>)
            return plan.stageD;
        else
            return plan.stageF;
    }
    ();
    TsQuadState<Real, M> q{setup_, plan, quad, out};
    for (int i = 0; i < stages_; ++i) {
        const TsStageFn<Real, M> op = routines[size_t(i)];
        if (!op) continue;  // inconsistent: NONE, (0,0,0,0), invalid
        q.texel = raster::QuadColor<Real>{};
        q.fetched = false;
        q.scaled = false;
        for (M& f : q.rgbScale) f = M(0);
        op(q, i);
        storeStageResult(q, i);
    }
    for (int i = 0; i < kMaxTextureUnits; ++i) {
        out.type[size_t(i)] = i < stages_ ? res.type[size_t(i)] : TsResultType::Invalid;
        out.consistent[size_t(i)] = i < stages_ ? res.consistent[size_t(i)] : 0;
    }
}

template TsPlan<float> TextureShaderProgram::resolve<float>(
    const TextureAccess<float>&) const noexcept;
template TsPlan<double> TextureShaderProgram::resolve<double>(
    const TextureAccess<double>&) const noexcept;
template void TextureShaderProgram::run<float>(const TsPlan<float>&, const FragmentQuad<float>&,
                                               TextureShaderQuadResult<float>&) const noexcept;
template void TextureShaderProgram::run<double>(const TsPlan<double>&, const FragmentQuad<double>&,
                                                TextureShaderQuadResult<double>&) const noexcept;

// ---- minimum texture ----------------------------------------------------------------------------

raster::Texture makeMinimumTexture(int n, MinimumTextureLayout layout,
                                   const raster::TextureKnobs& knobs) {
    if (n < 1 || n > 1024)
        throw InputError(fmt::format("minimum texture resolution {}: expected 1..1024", n));
    const bool la = layout == MinimumTextureLayout::La8;
    raster::Texture tex(raster::TexTarget::Tex3D,
                        la ? raster::TexFormat::LA8 : raster::TexFormat::RGBA8, n, n, n);
    const size_t nc = la ? 2 : 4;
    std::vector<float> v(static_cast<size_t>(n) * size_t(n) * size_t(n) * nc);
    size_t o = 0;
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const int m = std::min(i, std::min(j, k));
                // Texel centre (m + ½)/n, formed in binary64 and rounded once to binary32.
                const float c = static_cast<float>((m + 0.5) / n);
                if (la) {
                    v[o++] = c;
                    v[o++] = 1.f;
                } else {
                    v[o++] = c;
                    v[o++] = c;
                    v[o++] = 1.f;
                    v[o++] = 1.f;
                }
            }
    tex.uploadFloat(v, knobs);
    return tex;
}

raster::SamplerState minimumTextureSampler() {
    raster::SamplerState s;
    s.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
              raster::WrapMode::ClampToEdge};
    s.minFilter = raster::TexFilter::Linear;
    s.magFilter = raster::TexFilter::Linear;
    return s;
}

TextureShaderSetup weilerFigure8Setup(MinimumTextureLayout layout) {
    TextureShaderSetup s;
    const TsDotMapping m = layout == MinimumTextureLayout::La8 ? TsDotMapping::ForceBlueToOne
                                                               : TsDotMapping::UnsignedIdentity;
    s.stages[0].op = TsOp::Texture3D;
    s.stages[1].op = TsOp::DotProduct;
    s.stages[1].mapping = m;
    s.stages[2].op = TsOp::DotProduct;
    s.stages[2].mapping = m;
    s.stages[3].op = TsOp::DotProductTexture3D;
    s.stages[3].mapping = m;
    for (int i = 1; i < 4; ++i) s.stages[size_t(i)].previous = 0;
    return s;
}

}  // namespace tetrast::pipeline
