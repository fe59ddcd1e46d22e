#include "pipeline/fixed_function.h"

#include "core/error.h"

namespace tetrast::pipeline {

FixedFunctionVertexStage::FixedFunctionVertexStage(const glm::dmat4& mvp, Precision precision)
    : precision_(precision) {
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            const double v = mvp[c][r];  // glm: m[column][row]
            rows_[size_t(r)][size_t(c)] =
                precision == Precision::Binary32 ? static_cast<double>(static_cast<float>(v)) : v;
        }
}

uint16_t FixedFunctionVertexStage::outputsWritten() const {
    uint16_t bits = (1u << kOutHpos) | (1u << kOutCol0) | (1u << kOutCol1) | (1u << kOutFogc);
    for (int t = 0; t < 8; ++t) bits = uint16_t(bits | (1u << (kOutTex0 + t)));
    return bits;
}

namespace {

template <class Real>
void transform(const std::array<std::array<double, 4>, 4>& rows, const VertexStageInput& in,
               const VertexStageOutput& out) {
    const auto& a = in.attrib[kAttribPosition];
    const auto& cur = in.current[kAttribPosition];
    Real m[4][4];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m[r][c] = static_cast<Real>(rows[size_t(r)][size_t(c)]);
    for (size_t i = 0; i < in.count; ++i) {
        Real p[4];
        for (int c = 0; c < 4; ++c)
            p[c] = static_cast<Real>(a[size_t(c)] ? a[size_t(c)][i] : cur[size_t(c)]);
        for (int r = 0; r < 4; ++r) {
            double* dst = out.out[kOutHpos][size_t(r)];
            if (!dst) continue;
            const Real v = ((m[r][0] * p[0] + m[r][1] * p[1]) + m[r][2] * p[2]) + m[r][3] * p[3];
            dst[i] = static_cast<double>(v);
        }
    }
}

template <class Real>
void passThrough(const VertexStageInput& in, int attrib, const std::array<double*, 4>& dst) {
    for (int c = 0; c < 4; ++c) {
        double* d = dst[size_t(c)];
        if (!d) continue;
        const double* s = in.attrib[size_t(attrib)][size_t(c)];
        const double cur = in.current[size_t(attrib)][size_t(c)];
        for (size_t i = 0; i < in.count; ++i)
            d[i] = static_cast<double>(static_cast<Real>(s ? s[i] : cur));
    }
}

}  // namespace

void FixedFunctionVertexStage::run(const VertexStageInput& in, const VertexStageOutput& out) const {
    const bool f32 = precision_ == Precision::Binary32;
    if (f32) {
        transform<float>(rows_, in, out);
    } else {
        transform<double>(rows_, in, out);
    }
    const std::pair<int, int> pass[] = {
        {kOutCol0, kAttribColor0}, {kOutCol1, kAttribColor1}, {kOutFogc, kAttribFog}};
    for (const auto& [o, a] : pass) {
        if (f32) {
            passThrough<float>(in, a, out.out[size_t(o)]);
        } else {
            passThrough<double>(in, a, out.out[size_t(o)]);
        }
    }
    for (int t = 0; t < 8; ++t) {
        if (f32) {
            passThrough<float>(in, kAttribTex0 + t, out.out[size_t(kOutTex0 + t)]);
        } else {
            passThrough<double>(in, kAttribTex0 + t, out.out[size_t(kOutTex0 + t)]);
        }
    }
    // Unused outputs (BFC0/1, PSIZ) are (0,0,0,1).
    for (int o : {kOutBfc0, kOutBfc1, kOutPsiz})
        for (int c = 0; c < 4; ++c)
            if (double* d = out.out[size_t(o)][size_t(c)])
                for (size_t i = 0; i < in.count; ++i) d[i] = c == 3 ? 1.0 : 0.0;
}

void validateTexEnv(int unit, const TexEnvUnit& u) {
    if (!u.enabled) return;
    using raster::BaseFormat;
    if (u.base == BaseFormat::Hilo)
        TETRAST_UNSUPPORTED(fmt::format(
            "texture unit {}: HILO texture in the fixed-function texture environment (use a "
            "texture shader)",
            unit));
    if (u.base == BaseFormat::DsdtMag || u.base == BaseFormat::DsdtMagIntensity)
        TETRAST_UNSUPPORTED(fmt::format(
            "texture unit {}: DSDT_MAG texture-offset texture in the fixed-function texture "
            "environment (use a texture shader)",
            unit));
    if (u.mode == TexEnvMode::Decal && u.base != BaseFormat::Rgba)
        TETRAST_UNSUPPORTED(fmt::format(
            "texture unit {}: DECAL is undefined for a non-RGB(A) base format (GL 1.5 Table 3.22)",
            unit));
}

template <class Real>
void applyTexEnv(TexEnvMode mode, raster::BaseFormat base, const raster::QuadColor<Real>& ct,
                 raster::QuadColor<Real>& cf) noexcept {
    using raster::BaseFormat;
    auto clamp1 = [](Real v) { return v > Real(1) ? Real(1) : v; };
    // "colour" of the texel per base format (L, I replicate into r; ALPHA has none).
    const bool hasColor = base != BaseFormat::Alpha;
    const bool hasAlpha = base == BaseFormat::Rgba || base == BaseFormat::LuminanceAlpha ||
                          base == BaseFormat::Alpha || base == BaseFormat::Intensity;
    for (int k = 0; k < 4; ++k) {
        const Real tr = ct.r[k], tg = ct.g[k], tb = ct.b[k], ta = ct.a[k];
        switch (mode) {
            case TexEnvMode::Replace:
                if (hasColor) {
                    cf.r[k] = tr;
                    cf.g[k] = tg;
                    cf.b[k] = tb;
                }
                if (hasAlpha) cf.a[k] = ta;
                break;
            case TexEnvMode::Modulate:
                if (hasColor) {
                    cf.r[k] = cf.r[k] * tr;
                    cf.g[k] = cf.g[k] * tg;
                    cf.b[k] = cf.b[k] * tb;
                }
                if (hasAlpha) cf.a[k] = cf.a[k] * ta;
                break;
            case TexEnvMode::Decal:  // RGBA only (validated)
                cf.r[k] = cf.r[k] * (Real(1) - ta) + tr * ta;
                cf.g[k] = cf.g[k] * (Real(1) - ta) + tg * ta;
                cf.b[k] = cf.b[k] * (Real(1) - ta) + tb * ta;
                break;
            case TexEnvMode::Add:
                if (hasColor) {
                    cf.r[k] = clamp1(cf.r[k] + tr);
                    cf.g[k] = clamp1(cf.g[k] + tg);
                    cf.b[k] = clamp1(cf.b[k] + tb);
                }
                if (base == BaseFormat::Intensity) {
                    cf.a[k] = clamp1(cf.a[k] + ta);
                } else if (hasAlpha) {
                    cf.a[k] = cf.a[k] * ta;
                }
                break;
        }
    }
}

template void applyTexEnv<float>(TexEnvMode, raster::BaseFormat, const raster::QuadColor<float>&,
                                 raster::QuadColor<float>&) noexcept;
template void applyTexEnv<double>(TexEnvMode, raster::BaseFormat, const raster::QuadColor<double>&,
                                  raster::QuadColor<double>&) noexcept;

FixedFunctionFragmentStage::FixedFunctionFragmentStage(
    const std::array<TexEnvUnit, kMaxTextureUnits>& units)
    : units_(units) {
    for (int u = 0; u < kMaxTextureUnits; ++u) validateTexEnv(u, units_[size_t(u)]);
}

VaryingSpec FixedFunctionFragmentStage::inputs() const {
    VaryingSpec s;
    s.groups = varyingBit(Varying::Col0);
    for (int u = 0; u < kMaxTextureUnits; ++u)
        if (units_[size_t(u)].enabled) {
            s.groups = uint16_t(s.groups | varyingBit(texVarying(u)));
            s.projective = uint16_t(s.projective | varyingBit(texVarying(u)));
        }
    return s;
}

template <class Real>
void FixedFunctionFragmentStage::runT(std::span<const FragmentQuad<Real>> quads,
                                      const TextureAccess<Real>& tex,
                                      std::span<FragmentResult<Real>> results) const noexcept {
    for (size_t q = 0; q < quads.size(); ++q) {
        const FragmentQuad<Real>& in = quads[q];
        FragmentResult<Real>& out = results[q];
        out.kill = 0;
        const int c0 = static_cast<int>(Varying::Col0);
        for (int k = 0; k < 4; ++k) {
            out.color.r[k] = in.v[c0][0][k];
            out.color.g[k] = in.v[c0][1][k];
            out.color.b[k] = in.v[c0][2][k];
            out.color.a[k] = in.v[c0][3][k];
        }
        for (int u = 0; u < kMaxTextureUnits; ++u) {
            const TexEnvUnit& unit = units_[size_t(u)];
            if (!unit.enabled) continue;
            const int g = static_cast<int>(texVarying(u));
            raster::QuadCoords<Real> c;
            for (int k = 0; k < 4; ++k) {
                c.s[k] = in.v[g][0][k];
                c.t[k] = in.v[g][1][k];
                c.r[k] = in.v[g][2][k];
            }
            raster::QuadColor<Real> ct;
            tex.sample(u, c, ct, in.mask);
            applyTexEnv(unit.mode, unit.base, ct, out.color);
        }
    }
}

void FixedFunctionFragmentStage::run(std::span<const FragmentQuad<float>> quads,
                                     const TextureAccess<float>& tex,
                                     std::span<FragmentResult<float>> results) const {
    runT<float>(quads, tex, results);
}
void FixedFunctionFragmentStage::run(std::span<const FragmentQuad<double>> quads,
                                     const TextureAccess<double>& tex,
                                     std::span<FragmentResult<double>> results) const {
    runT<double>(quads, tex, results);
}

}  // namespace tetrast::pipeline
