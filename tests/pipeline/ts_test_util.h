// Shared rig of the texture-shader tests: bind textures (with the Combiner consumer, as the
// Device does), set per-lane coordinates, compile and run one quad; coded RGBA8 textures and
// lane comparisons.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <initializer_list>
#include <memory>
#include <vector>

#include "pipeline/texture_shader.h"

namespace tetrast::pipeline::ts_test {

using raster::TexFormat;
using raster::TexTarget;

inline raster::SamplerState nearestClamp() {
    raster::SamplerState s;
    s.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
              raster::WrapMode::ClampToEdge};
    s.minFilter = s.magFilter = raster::TexFilter::Nearest;
    return s;
}

// A w×h RGBA8 texture (w, h ≤ 8) whose texel (i, j) has codes (30i, 30j, 7, 200).
inline raster::Texture codedTexture2D(int w, int h, TexTarget target = TexTarget::Tex2D) {
    raster::Texture t(target, TexFormat::RGBA8, w, h);
    std::vector<uint8_t> raw;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            raw.push_back(uint8_t(30 * i));
            raw.push_back(uint8_t(30 * j));
            raw.push_back(7);
            raw.push_back(200);
        }
    t.uploadRaw(raw);
    return t;
}
inline std::array<float, 4> codedTexel(int i, int j) {
    return {float(30 * i) / 255.f, float(30 * j) / 255.f, 7.f / 255.f, 200.f / 255.f};
}

template <class Real>
struct Rig {
    Profile profile = Profile::gf3();
    std::vector<std::shared_ptr<raster::Texture>> keep;
    TextureAccess<Real> tex;
    FragmentQuad<Real> quad{};

    Rig() { quad.mask = 0xF; }
    // Binds with the Combiner consumer, as the Device does: the program must still read HILO
    // and ALPHA as texture-shader results.
    void bind(int u, raster::Texture t, raster::SamplerState s = nearestClamp()) {
        auto p = std::make_shared<raster::Texture>(std::move(t));
        keep.push_back(p);
        tex.units[size_t(u)] = {p.get(), raster::deriveSampler(*p, s, profile.tex)};
    }
    void coords(int unit, std::array<double, 4> v) {
        for (int k = 0; k < 4; ++k) coords(unit, k, v);
    }
    void coords(int unit, int lane, std::array<double, 4> v) {
        for (int c = 0; c < 4; ++c) quad.v[3 + unit][c][lane] = static_cast<Real>(v[size_t(c)]);
    }
    TextureShaderQuadResult<Real> run(const TextureShaderSetup& s) {
        const TextureShaderProgram p = TextureShaderProgram::compile(s, profile);
        TextureShaderQuadResult<Real> r;
        p.run(quad, tex, r);
        return r;
    }
};

template <class Real>
std::array<Real, 4> lane(const raster::QuadColor<Real>& c, int k) {
    return {c.r[k], c.g[k], c.b[k], c.a[k]};
}
// RGBA8 codes decoded in the sampling type: code/255.
template <class Real>
void expectCodes(const raster::QuadColor<Real>& c, int k, std::array<int, 4> codes) {
    const auto got = lane(c, k);
    for (size_t i = 0; i < 4; ++i)
        EXPECT_EQ(got[i], Real(codes[i]) / Real(255)) << "component " << i << ", lane " << k;
}
template <class Real>
void expectTexel(const raster::QuadColor<Real>& c, int k, std::array<float, 4> want) {
    const auto got = lane(c, k);
    for (size_t i = 0; i < 4; ++i) EXPECT_EQ(got[i], Real(want[i])) << "component " << i;
}

inline TextureShaderSetup ops(std::initializer_list<TsOp> list) {
    TextureShaderSetup s;
    size_t i = 0;
    for (TsOp op : list) s.stages[i++].op = op;
    return s;
}

}  // namespace tetrast::pipeline::ts_test
