// NV_texture_shader's DS/DT/MAG offset ops (docs/pipeline.md §7.1, §7.2):
// OFFSET_TEXTURE_2D/RECTANGLE_SCALE_NV and the ts3 projective forms. The fetch is that of
// OFFSET_TEXTURE_2D; the texture unit RGB is then scaled by clamp01(scale·mag + bias) with mag
// the previous stage's magnitude; alpha and the shader result stay unscaled. Expected values
// are the spec arithmetic evaluated here in binary32 (gf3/nv3x) or binary64 (exact).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"
#include "pipeline/texture_shader.h"
#include "pipeline/ts_test_util.h"

namespace tetrast::pipeline {
namespace {

using namespace ts_test;

// A 4×1 DSDT8_MAG8 (or _INTENSITY8) texture: every texel ds = 16 (0.125), dt = −32 (−0.25)
// (NVIDIA c/128); magnitudes (and vibrances) per texel as codes.
raster::Texture dsdtMag(std::array<uint8_t, 4> mag, bool vib = false,
                        std::array<uint8_t, 4> vibCodes = {}) {
    raster::Texture t(TexTarget::Tex2D,
                      vib ? TexFormat::DSDT8_MAG8_INTENSITY8 : TexFormat::DSDT8_MAG8, 4, 1);
    std::vector<uint8_t> raw;
    for (size_t i = 0; i < 4; ++i) {
        raw.push_back(16);
        raw.push_back(static_cast<uint8_t>(int8_t(-32)));
        raw.push_back(mag[i]);
        if (vib) raw.push_back(vibCodes[i]);
    }
    t.uploadRaw(raw);
    return t;
}

// Lane k reads texel k of the 4×1 offset texture on unit 0; unit 1 sits at (0.3, 0.7), so the
// offset fetch lands at (0.425, 0.45): texel (3, 3) of the 8×8 coded texture.
template <class Real>
void offsetRig(Rig<Real>& rig, raster::Texture offsets) {
    rig.bind(0, std::move(offsets));
    rig.bind(1, codedTexture2D(8, 8));
    for (int k = 0; k < 4; ++k) rig.coords(0, k, {(k + 0.5) / 4.0, 0.5, 0.0, 1.0});
    rig.coords(1, {0.3, 0.7, 0.0, 1.0});
}

template <class M>
M clamp01(M v) {
    return v > M(0) ? (v < M(1) ? v : M(1)) : M(0);
}

// Expected TEXTUREi of a _SCALE stage: RGB × clamp01(scale·(code/255) + bias), alpha as is,
// all in the math type M.
template <class M>
std::array<M, 4> scaledTexel(std::array<float, 4> texel, uint8_t magCode, float scale, float bias) {
    const M mag = M(magCode) / M(255);
    const M f = clamp01(M(scale) * mag + M(bias));
    return {M(texel[0]) * f, M(texel[1]) * f, M(texel[2]) * f, M(texel[3])};
}

TextureShaderSetup scaleSetup(TsOp op, float scale, float bias) {
    TextureShaderSetup s = ops({TsOp::Texture2D, op});
    s.stages[1].offsetScale = scale;
    s.stages[1].offsetBias = bias;
    return s;
}

// §6.3.4: bias 0.5, scale 2 — mag 0.5 (code 128: 128/255) gives 1.5, clamped to 1; mag 0 gives
// RGB × 0.5 exactly with alpha unchanged; mag 0.2 (code 51) gives × (2·0.2 + 0.5) in binary32.
TEST(TextureShaderScale, Offset2DScaleClampsTheMagnitudeFactor) {
    Rig<float> rig;
    const std::array<uint8_t, 4> mags{128, 0, 51, 255};
    offsetRig(rig, dsdtMag(mags));
    const auto r = rig.run(scaleSetup(TsOp::OffsetTexture2DScale, 2.f, 0.5f));
    EXPECT_EQ(r.type[0], TsResultType::DsdtMag);
    EXPECT_EQ(r.consistent[1], 1);
    EXPECT_EQ(r.type[1], TsResultType::UnsignedRgba);
    const auto texel = codedTexel(3, 3);
    expectTexel(r.tex[1], 0, texel);  // × 1 (clamped)
    expectTexel(r.tex[1], 1, {texel[0] / 2, texel[1] / 2, texel[2] / 2, texel[3]});  // × 0.5
    const auto want2 = scaledTexel<float>(texel, 51, 2.f, 0.5f);
    EXPECT_EQ(lane(r.tex[1], 2), want2);
    EXPECT_NE(want2[0], texel[0]);  // the factor 0.9 really applies
    expectTexel(r.tex[1], 3, texel);
    for (int k = 0; k < 4; ++k) {
        expectTexel(r.shader[1], k, texel);  // the shader result is the unscaled texel
        // The DS/DT/MAG texel: (ds, dt, mag, 0) as the shader result, 0 to the combiners.
        expectTexel(r.shader[0], k, {0.125f, -0.25f, float(mags[size_t(k)]) / 255.f, 0.f});
        expectTexel(r.tex[0], k, {0.f, 0.f, 0.f, 0.f});
    }
    // A negative factor clamps to 0: scale −2, bias 0.25 leaves only mag 0 (× 0.25).
    const auto n = rig.run(scaleSetup(TsOp::OffsetTexture2DScale, -2.f, 0.25f));
    expectTexel(n.tex[1], 0, {0.f, 0.f, 0.f, texel[3]});
    expectTexel(n.tex[1], 1, {texel[0] / 4, texel[1] / 4, texel[2] / 4, texel[3]});
    expectTexel(n.tex[1], 2, {0.f, 0.f, 0.f, texel[3]});
    expectTexel(n.tex[1], 3, {0.f, 0.f, 0.f, texel[3]});
}

// The offset itself is OFFSET_TEXTURE_2D's, column-major matrix included.
TEST(TextureShaderScale, OffsetUsesTheColumnMajorMatrix) {
    Rig<float> rig;
    offsetRig(rig, dsdtMag({0, 0, 0, 0}));
    TextureShaderSetup s = scaleSetup(TsOp::OffsetTexture2DScale, 1.f, 1.f);  // factor 1
    s.stages[1].offsetMatrix = {0.f, 1.f, 1.f, 0.f};  // s' = s + dt, t' = t + ds
    const auto r = rig.run(s);
    for (int k = 0; k < 4; ++k) expectTexel(r.tex[1], k, codedTexel(0, 6));  // (0.05, 0.825)
}

// DSDT8_MAG8_INTENSITY8 as the previous input: the same scale; its own TEXTURE0 register is
// (0, 0, 0, vibrance) (Table 3.E) and its shader result (ds, dt, mag, vib).
TEST(TextureShaderScale, MagIntensityTexelsScaleAndShowTheirVibrance) {
    Rig<float> rig;
    offsetRig(rig, dsdtMag({128, 0, 51, 255}, true, {10, 20, 30, 40}));
    const auto r = rig.run(scaleSetup(TsOp::OffsetTexture2DScale, 2.f, 0.5f));
    EXPECT_EQ(r.type[0], TsResultType::DsdtMagVib);
    EXPECT_EQ(r.consistent[1], 1);
    const auto texel = codedTexel(3, 3);
    EXPECT_EQ(lane(r.tex[1], 2), scaledTexel<float>(texel, 51, 2.f, 0.5f));
    for (int k = 0; k < 4; ++k) {
        const float vib = float(10 * (k + 1)) / 255.f;
        expectTexel(r.tex[0], k, {0.f, 0.f, 0.f, vib});
        EXPECT_EQ(r.shader[0].a[k], vib);
    }
}

// Binary64 shader math (exact): the factor and the products in double.
TEST(TextureShaderScale, ExactProfileScalesInBinary64) {
    Rig<double> rig;
    rig.profile = Profile::exact();
    offsetRig(rig, dsdtMag({51, 77, 200, 1}));
    const auto r = rig.run(scaleSetup(TsOp::OffsetTexture2DScale, 0.75f, 0.125f));
    const std::array<double, 4> texel{90.0 / 255.0, 90.0 / 255.0, 7.0 / 255.0, 200.0 / 255.0};
    const uint8_t mags[4] = {51, 77, 200, 1};
    for (int k = 0; k < 4; ++k) {
        const double f = clamp01(0.75 * (mags[k] / 255.0) + 0.125);
        EXPECT_EQ(lane(r.tex[1], k),
                  (std::array<double, 4>{texel[0] * f, texel[1] * f, texel[2] * f, texel[3]}))
            << "lane " << k;
    }
}

// OFFSET_TEXTURE_RECTANGLE_SCALE: unnormalised coordinates, same scale.
TEST(TextureShaderScale, RectangleScale) {
    Rig<float> rig;
    rig.bind(0, dsdtMag({0, 0, 0, 0}));
    rig.bind(1, codedTexture2D(8, 8, TexTarget::Rectangle));
    for (int k = 0; k < 4; ++k) rig.coords(0, k, {(k + 0.5) / 4.0, 0.5, 0.0, 1.0});
    rig.coords(1, {2.5, 5.5, 0.0, 1.0});  // + (0.125, −0.25) → (2.625, 5.25): texel (2, 5)
    const auto r = rig.run(scaleSetup(TsOp::OffsetTextureRectangleScale, 4.f, 0.5f));
    EXPECT_EQ(r.consistent[1], 1);
    const auto t = codedTexel(2, 5);
    for (int k = 0; k < 4; ++k) expectTexel(r.tex[1], k, {t[0] / 2, t[1] / 2, t[2] / 2, t[3]});
}

// ts3 projective forms divide (s, t) by q before the offset.
TEST(TextureShaderScale, ProjectiveScaleFormsDivideByQ) {
    Rig<float> rig;
    rig.profile = Profile::nv3x();
    offsetRig(rig, dsdtMag({0, 0, 0, 0}));
    rig.coords(1, {0.6, 1.4, 0.0, 2.0});
    const auto r = rig.run(scaleSetup(TsOp::OffsetProjectiveTexture2DScale, 1.f, 0.5f));
    const auto t = codedTexel(3, 3);
    for (int k = 0; k < 4; ++k) expectTexel(r.tex[1], k, {t[0] / 2, t[1] / 2, t[2] / 2, t[3]});
    EXPECT_THROW((void)TextureShaderProgram::compile(
                     scaleSetup(TsOp::OffsetProjectiveTexture2DScale, 1.f, 0.f), Profile::gf3()),
                 UnsupportedError);  // NV_texture_shader3
}

// Consistency (§6.1): a _SCALE stage needs a DS/DT/MAG previous input (DSDT8 has no
// magnitude) and an unsigned RGBA texture; plain OFFSET_TEXTURE_2D accepts any offset group.
TEST(TextureShaderScale, ConsistencyOfTheScaleOps) {
    Rig<float> rig;
    raster::Texture dsdt(TexTarget::Tex2D, TexFormat::DSDT8, 1, 1);
    const int8_t codes[2] = {16, -32};
    dsdt.uploadRaw({reinterpret_cast<const uint8_t*>(codes), 2});
    offsetRig(rig, std::move(dsdt));
    auto r = rig.run(scaleSetup(TsOp::OffsetTexture2DScale, 1.f, 0.f));
    EXPECT_EQ(r.consistent[1], 0);
    expectTexel(r.tex[1], 0, {0.f, 0.f, 0.f, 0.f});
    EXPECT_EQ(rig.run(ops({TsOp::Texture2D, TsOp::OffsetTexture2D})).consistent[1], 1);

    offsetRig(rig, dsdtMag({1, 2, 3, 4}));
    r = rig.run(ops({TsOp::Texture2D, TsOp::OffsetTexture2D}));
    EXPECT_EQ(r.consistent[1], 1);
    expectTexel(r.tex[1], 0, codedTexel(3, 3));  // no scaling without _SCALE
    raster::Texture sg(TexTarget::Tex2D, TexFormat::SIGNED_RGBA8, 1, 1);
    rig.bind(1, std::move(sg));
    EXPECT_EQ(rig.run(scaleSetup(TsOp::OffsetTexture2DScale, 1.f, 0.f)).consistent[1], 0);
    rig.bind(1, raster::Texture(TexTarget::Tex2D, TexFormat::HILO16, 1, 1));
    EXPECT_EQ(rig.run(scaleSetup(TsOp::OffsetTexture2DScale, 1.f, 0.f)).consistent[1], 0);
    rig.bind(1, raster::Texture(TexTarget::Tex2D, TexFormat::A8, 1, 1));
    r = rig.run(scaleSetup(TsOp::OffsetTexture2DScale, 1.f, 0.5f));
    EXPECT_EQ(r.consistent[1], 1);  // ALPHA is an unsigned RGBA result: (1,1,1,A), scaled
    EXPECT_EQ(lane(r.tex[1], 0), scaledTexel<float>({1.f, 1.f, 1.f, 0.f}, 1, 1.f, 0.5f));
}

}  // namespace
}  // namespace tetrast::pipeline
