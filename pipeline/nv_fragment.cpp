#include "pipeline/nv_fragment.h"

namespace tetrast::pipeline {

namespace {
NvFragmentStage::Fused recogniseFused(const CombinerProgram& rc);
}  // namespace

NvFragmentStage::NvFragmentStage(const NvFragmentSetup& setup, const Profile& profile)
    : setup_(setup), rc_(CombinerProgram::compile(setup.combiners, profile)) {
    if (setup_.textureShader) {
        ts_ = TextureShaderProgram::compile(*setup_.textureShader, profile);
        inputs_ = ts_->inputs();
        writesDepth_ = ts_->writesDepth();
    }
    for (int u = 0; u < kCombinerTextureUnits; ++u) {
        if (!rc_.readsRegister(combTexture(u))) continue;
        texNeeded_ = static_cast<uint8_t>(texNeeded_ | (1u << u));
        if (!ts_) {  // conventional texturing: projective (s/q, t/q, r/q), perspective-correct
            const uint16_t g = varyingBit(texVarying(u));
            inputs_.groups = static_cast<uint16_t>(inputs_.groups | g);
            inputs_.projective = static_cast<uint16_t>(inputs_.projective | g);
        }
    }
    if (rc_.readsRegister(CombReg::Primary))
        inputs_.groups = static_cast<uint16_t>(inputs_.groups | varyingBit(Varying::Col0));
    if (rc_.readsRegister(CombReg::Secondary))
        inputs_.groups = static_cast<uint16_t>(inputs_.groups | varyingBit(Varying::Col1));
    fused_ = recogniseFused(rc_);
}

namespace {

bool isZeroInput(const CombInput& in) {  // ZERO, identity mapping: 0 whatever the usage
    return in.reg == CombReg::Zero && in.mapping == CombMapping::UnsignedIdentity;
}
bool isOneInput(const CombInput& in) {  // ZERO, UNSIGNED_INVERT: 1 whatever the usage
    return in.reg == CombReg::Zero && in.mapping == CombMapping::UnsignedInvert;
}
bool sameInput(const CombInput& a, const CombInput& b) {
    return a.reg == b.reg && a.mapping == b.mapping && a.usage == b.usage;
}
// AB → SPARE0 only (CD and the sum discarded), no dot/mux, scale 1, no bias; A = TEXTURE0.
bool isTexture0Product(const CombPortion& p, CombUsage usage) {
    return sameInput(p.a, CombInput{CombReg::Texture0, CombMapping::UnsignedIdentity, usage}) &&
           p.abOutput == CombReg::Spare0 && p.cdOutput == CombReg::Discard &&
           p.sumOutput == CombReg::Discard && !p.abDot && !p.cdDot && !p.mux &&
           p.scale == CombScale::One && p.bias == CombBias::None;
}

NvFragmentStage::Fused recogniseFused(const CombinerProgram& rc) {
    using F = NvFragmentStage::Fused;
    const CombinerSetup& s = rc.setup();
    if (!rc.fixedPoint() || s.numGeneral != 1) return F::None;
    const GeneralCombiner& g = s.general[0];
    if (!isTexture0Product(g.rgb, CombUsage::Rgb) ||
        !isTexture0Product(g.alpha, CombUsage::Alpha) || !isOneInput(g.alpha.b))
        return F::None;
    const FinalCombiner& f = s.final;
    if (!isZeroInput(f.a) || !isZeroInput(f.b) || !isZeroInput(f.c) ||
        !sameInput(f.d,
                   CombInput{CombReg::Spare0, CombMapping::UnsignedIdentity, CombUsage::Rgb}) ||
        !sameInput(f.g,
                   CombInput{CombReg::Spare0, CombMapping::UnsignedIdentity, CombUsage::Alpha}))
        return F::None;
    if (isOneInput(g.rgb.b)) return F::Texture0;
    if (sameInput(g.rgb.b,
                  CombInput{CombReg::Primary, CombMapping::UnsignedIdentity, CombUsage::Rgb}))
        return F::Texture0TimesPrimary;
    return F::None;
}

// The fused forms on register codes (combiners.h fixed arithmetic): a register holds
// k = encode(x); UNSIGNED_IDENTITY maps it to max(0, k); the product of two mapped inputs
// (units 1/S²) is written to SPARE0 as roundDiv(k_a·k_b, S) — half up, or floor for the
// truncating modes, and the product_* modes round the same product onto the same grid once
// more, which changes nothing; ·ONE is exact. The final combiner's D (and G) pass SPARE0
// through unchanged (0 ≤ k ≤ S), and the colour is k/S in Real.
template <class Real>
void runFused(const CombinerProgram& rc, NvFragmentStage::Fused form,
              const raster::QuadColor<Real>& tex0, const Real (&primary)[4][4],
              raster::QuadColor<Real>& out) {
    const int64_t S = rc.gridScale();
    const bool trunc = combRoundTruncates(rc.knobs().round);
    auto code = [&](Real x) -> int64_t {
        const int64_t k = rc.encode(static_cast<double>(x));
        return k > 0 ? k : 0;
    };
    auto toReal = [&](int64_t k) { return static_cast<Real>(k) / static_cast<Real>(S); };
    const Real* t[3] = {tex0.r, tex0.g, tex0.b};
    Real* o[3] = {out.r, out.g, out.b};
    for (int l = 0; l < 4; ++l) {
        for (int c = 0; c < 3; ++c) {
            int64_t k = code(t[c][l]);
            if (form == NvFragmentStage::Fused::Texture0TimesPrimary) {
                const int64_t p = k * code(primary[c][l]);
                k = trunc ? p / S : (2 * p + S) / (2 * S);  // p ≥ 0
            }
            o[c][l] = toReal(k);
        }
        out.a[l] = toReal(code(tex0.a[l]));
    }
}

template <class Real>
void loadVarying(const CombinerProgram& rc, CombinerQuadRegs<Real>& regs, CombReg r,
                 const Real (&v)[4][4]) {
    raster::QuadColor<Real> c;
    for (int k = 0; k < 4; ++k) {
        c.r[k] = v[0][k];
        c.g[k] = v[1][k];
        c.b[k] = v[2][k];
        c.a[k] = v[3][k];
    }
    rc.load(regs, r, c);
}

}  // namespace

template <class Real>
void NvFragmentStage::runT(std::span<const FragmentQuad<Real>> quads,
                           const TextureAccess<Real>& tex,
                           std::span<FragmentResult<Real>> results) const {
    TextureShaderQuadResult<Real> tsr;
    CombinerQuadRegs<Real> regs{};  // zeroed once: run() may read registers it then overwrites
    raster::QuadColor<Real> fog;
    for (int k = 0; k < 4; ++k) {
        fog.r[k] = static_cast<Real>(setup_.fogColor[0]);
        fog.g[k] = static_cast<Real>(setup_.fogColor[1]);
        fog.b[k] = static_cast<Real>(setup_.fogColor[2]);
        fog.a[k] = static_cast<Real>(setup_.fogFactor);
    }
    // The texture-dependent consistency pass and the shader-consumer samplers, once per batch
    // (the textures are fixed for a draw) instead of once per quad.
    std::optional<TsPlan<Real>> plan;
    if (ts_) plan.emplace(ts_->resolve(tex));
    const bool fused = fastPaths_ && fused_ != Fused::None;
    for (size_t i = 0; i < quads.size(); ++i) {
        const FragmentQuad<Real>& q = quads[i];
        FragmentResult<Real>& res = results[i];
        res.kill = 0;
        // Registers the combiners never read keep whatever they held: the program ignores
        // them (readMask), and ZERO / constants / spares are set by run() itself.
        raster::QuadColor<Real> texel[kCombinerTextureUnits];
        if (ts_) {
            ts_->run(*plan, q, tsr);
            res.kill = tsr.kill;
            for (int u = 0; u < kCombinerTextureUnits; ++u)
                if (texNeeded_ & (1u << u)) texel[u] = tsr.tex[size_t(u)];
            if (writesDepth_)
                for (int k = 0; k < 4; ++k)
                    res.depth[k] = tsr.depthReplaced ? tsr.depth[k] : q.pos[2][k];
        } else {
            for (int u = 0; u < kCombinerTextureUnits; ++u) {
                if (!(texNeeded_ & (1u << u))) continue;
                const auto& tc = q.v[3 + u];  // projective groups arrive divided by q
                raster::QuadCoords<Real> c;
                for (int k = 0; k < 4; ++k) {
                    c.s[k] = tc[0][k];
                    c.t[k] = tc[1][k];
                    c.r[k] = tc[2][k];
                }
                tex.sample(u, c, texel[u], q.mask);
            }
        }
        if (fused) {
            runFused(rc_, fused_, texel[0], q.v[static_cast<int>(Varying::Col0)], res.color);
            continue;
        }
        for (int u = 0; u < kCombinerTextureUnits; ++u)
            if (texNeeded_ & (1u << u)) rc_.load(regs, combTexture(u), texel[u]);
        if (rc_.readsRegister(CombReg::Primary))
            loadVarying(rc_, regs, CombReg::Primary, q.v[static_cast<int>(Varying::Col0)]);
        if (rc_.readsRegister(CombReg::Secondary))
            loadVarying(rc_, regs, CombReg::Secondary, q.v[static_cast<int>(Varying::Col1)]);
        if (rc_.readsRegister(CombReg::Fog)) rc_.load(regs, CombReg::Fog, fog);
        rc_.run(regs, res.color);
    }
}

void NvFragmentStage::run(std::span<const FragmentQuad<float>> quads,
                          const TextureAccess<float>& tex,
                          std::span<FragmentResult<float>> results) const {
    runT(quads, tex, results);
}
void NvFragmentStage::run(std::span<const FragmentQuad<double>> quads,
                          const TextureAccess<double>& tex,
                          std::span<FragmentResult<double>> results) const {
    runT(quads, tex, results);
}

}  // namespace tetrast::pipeline
