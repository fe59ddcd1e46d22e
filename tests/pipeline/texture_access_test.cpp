// TextureAccess::setGeneric: the device's generic routine samples every bound unit through the
// specification (QuadPath::Specification) and sets the flag a fragment program reads; turning
// it off restores the routines deriveSampler chose. Sampling through the access (with and
// without a consumer override) equals sampleGeneric lane by lane either way.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "pipeline/stages.h"
#include "raster/texture.h"

namespace tetrast::pipeline {
namespace {

raster::Texture makeTexture(raster::TexTarget target, raster::TexFormat format, int w, int h,
                            int d) {
    raster::Texture tex(target, format, w, h, d);
    std::vector<uint8_t> raw(tex.raw().size());
    for (size_t i = 0; i < raw.size(); ++i) raw[i] = static_cast<uint8_t>(i * 73u + 11u);
    tex.uploadRaw(raw);
    return tex;
}

raster::SamplerState sampler(raster::TexFilter min, raster::TexFilter mag) {
    raster::SamplerState s;
    s.minFilter = min;
    s.magFilter = mag;
    s.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
              raster::WrapMode::ClampToEdge};
    return s;
}

template <typename Real>
void expectSamplesAsGeneric(const TextureAccess<Real>& tex, const raster::Texture* textures[]) {
    raster::QuadCoords<Real> q{};
    for (int l = 0; l < 4; ++l) {
        q.s[l] = Real(0.2) + Real(0.013) * Real(l);
        q.t[l] = Real(0.7) - Real(0.021) * Real(l);
        q.r[l] = Real(0.45) + Real(0.007) * Real(l);
    }
    for (int u = 0; u < kMaxTextureUnits; ++u) {
        for (raster::TexConsumer consumer :
             {raster::TexConsumer::Combiner, raster::TexConsumer::TextureShader,
              raster::TexConsumer::FragmentProgram}) {
            raster::QuadColor<Real> out{};
            tex.sample(u, q, out, 0xF, consumer);
            for (int l = 0; l < 4; ++l) {
                std::array<Real, 4> want{Real(0), Real(0), Real(0), Real(1)};
                if (textures[u]) {
                    raster::SamplerParams p = tex.units[size_t(u)].params;
                    p.consumer = consumer;
                    // The quads are magnified (lanes a hundredth of a texel apart).
                    want = raster::sampleGeneric<Real>(p, *textures[u], q.s[l], q.t[l], q.r[l],
                                                       p.magLinear != 0);
                }
                const Real got[4] = {out.r[l], out.g[l], out.b[l], out.a[l]};
                for (int c = 0; c < 4; ++c)
                    EXPECT_EQ(std::memcmp(&got[c], &want[size_t(c)], sizeof(Real)), 0)
                        << "unit " << u << " lane " << l << " comp " << c;
            }
        }
    }
}

template <typename Real>
void checkSetGeneric() {
    using raster::QuadPath;
    using raster::TexFilter;
    const raster::Texture rgba =
        makeTexture(raster::TexTarget::Tex3D, raster::TexFormat::RGBA8, 5, 4, 3);
    const raster::Texture hilo =
        makeTexture(raster::TexTarget::Tex2D, raster::TexFormat::HILO16, 6, 3, 1);
    const raster::Texture la =
        makeTexture(raster::TexTarget::Tex2D, raster::TexFormat::LA8, 4, 4, 1);
    TextureAccess<Real> tex;
    const raster::Texture* textures[kMaxTextureUnits] = {};
    auto bind = [&](int u, const raster::Texture& t, raster::SamplerState s) {
        tex.units[size_t(u)] = {&t, raster::deriveSampler(t, s, {})};
        textures[u] = &t;
    };
    bind(0, rgba, sampler(TexFilter::Linear, TexFilter::Linear));
    bind(1, hilo, sampler(TexFilter::Linear, TexFilter::Linear));
    bind(2, la, sampler(TexFilter::Nearest, TexFilter::Linear));
    bind(3, hilo, sampler(TexFilter::Linear, TexFilter::Nearest));
    const QuadPath derived[4] = {QuadPath::Rgba8Trilinear, QuadPath::Hilo16Edge,
                                 QuadPath::SwitchLinearFixed, QuadPath::SwitchHilo16Edge};
    for (int u = 0; u < 4; ++u) ASSERT_EQ(tex.units[size_t(u)].params.quadPath, derived[u]) << u;
    EXPECT_FALSE(tex.generic);
    expectSamplesAsGeneric(tex, textures);

    tex.setGeneric(true);
    EXPECT_TRUE(tex.generic);
    for (int u = 0; u < kMaxTextureUnits; ++u)
        EXPECT_EQ(tex.units[size_t(u)].params.quadPath, QuadPath::Specification) << u;
    expectSamplesAsGeneric(tex, textures);

    tex.setGeneric(false);
    EXPECT_FALSE(tex.generic);
    for (int u = 0; u < 4; ++u) EXPECT_EQ(tex.units[size_t(u)].params.quadPath, derived[u]) << u;
    for (int u = 4; u < kMaxTextureUnits; ++u)  // unbound units stay value-initialised
        EXPECT_EQ(tex.units[size_t(u)].params.quadPath, QuadPath::Specification) << u;
    expectSamplesAsGeneric(tex, textures);
}

TEST(TextureAccess, SetGenericRewritesTheUnitsQuadPaths) {
    checkSetGeneric<float>();
    checkSetGeneric<double>();
}

}  // namespace
}  // namespace tetrast::pipeline
