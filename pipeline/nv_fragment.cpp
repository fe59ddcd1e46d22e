#include "pipeline/nv_fragment.h"

namespace tetrast::pipeline {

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
}

namespace {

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
    for (size_t i = 0; i < quads.size(); ++i) {
        const FragmentQuad<Real>& q = quads[i];
        FragmentResult<Real>& res = results[i];
        res.kill = 0;
        // Registers the combiners never read keep whatever they held: the program ignores
        // them (readMask), and ZERO / constants / spares are set by run() itself.
        if (ts_) {
            ts_->run(q, tex, tsr);
            res.kill = tsr.kill;
            for (int u = 0; u < kCombinerTextureUnits; ++u)
                if (texNeeded_ & (1u << u)) rc_.load(regs, combTexture(u), tsr.tex[size_t(u)]);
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
                raster::QuadColor<Real> texel;
                tex.sample(u, c, texel, q.mask);
                rc_.load(regs, combTexture(u), texel);
            }
        }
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
