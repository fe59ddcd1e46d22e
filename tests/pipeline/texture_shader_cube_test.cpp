// NV_texture_shader's cube-map operations (docs/pipeline.md §5.7, §7.2):
// TEXTURE_CUBE_MAP, DOT_PRODUCT_TEXTURE_CUBE_MAP, DOT_PRODUCT_REFLECT_CUBE_MAP (eye from the
// q coordinates), DOT_PRODUCT_CONST_EYE_REFLECT_CUBE_MAP and the ts3
// DEPENDENT_RGB_TEXTURE_CUBE_MAP. A coded 4×4-per-face cube map makes the face and texel of
// every fetch visible; the directions follow from the spec arithmetic by hand.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"
#include "pipeline/texture_shader.h"
#include "pipeline/ts_test_util.h"

namespace tetrast::pipeline {
namespace {

using namespace ts_test;

constexpr int kN = 4;

// Face f, texel (i, j): codes (40f, 30i, 30j, 255).
raster::Texture codedCube() {
    raster::Texture t(TexTarget::CubeMap, TexFormat::RGBA8, kN, kN, 6);
    std::vector<uint8_t> raw;
    for (int f = 0; f < 6; ++f)
        for (int j = 0; j < kN; ++j)
            for (int i = 0; i < kN; ++i) {
                raw.push_back(uint8_t(40 * f));
                raw.push_back(uint8_t(30 * i));
                raw.push_back(uint8_t(30 * j));
                raw.push_back(255);
            }
    t.uploadRaw(raw);
    return t;
}
std::array<float, 4> cubeTexel(int f, int i, int j) {
    return {float(40 * f) / 255.f, float(30 * i) / 255.f, float(30 * j) / 255.f, 1.f};
}

TEST(TextureShaderCube, TextureCubeMapIgnoresQ) {
    Rig<float> rig;
    rig.bind(0, codedCube());
    rig.coords(0, 0, {-0.5, -0.25, 1.0, 7.0});  // +Z: s = ¼, t = ⅝ → texel (1, 2)
    rig.coords(0, 1, {2.0, 1.0, -0.5, -3.0});   // +X: s = ⅝, t = ¼ → texel (2, 1)
    rig.coords(0, 2, {0.0, -3.0, 0.5, 0.0});    // −Y: s = ½, t = 0.4167 → texel (2, 1)
    rig.coords(0, 3, {-1.0, 0.0, 1.0, 1.0});    // tie x/z → −X: s = 1, t = ½ → texel (3, 2)
    const auto r = rig.run(ops({TsOp::TextureCubeMap}));
    EXPECT_EQ(r.consistent[0], 1);
    EXPECT_EQ(r.type[0], TsResultType::UnsignedRgba);
    expectTexel(r.tex[0], 0, cubeTexel(4, 1, 2));
    expectTexel(r.tex[0], 1, cubeTexel(0, 2, 1));
    expectTexel(r.tex[0], 2, cubeTexel(3, 2, 1));
    expectTexel(r.tex[0], 3, cubeTexel(1, 3, 2));
    // A 2D texture does not complete a cube-map stage, nor a cube map a TEXTURE_2D one.
    rig.bind(0, codedTexture2D(4, 4));
    EXPECT_EQ(rig.run(ops({TsOp::TextureCubeMap})).consistent[0], 0);
    rig.bind(0, codedCube());
    EXPECT_EQ(rig.run(ops({TsOp::Texture2D})).consistent[0], 0);
}

// PASS_THROUGH (0, 0, 1, 1) on unit 0 makes each DOT_PRODUCT's result its r coordinate, so
// N = (r1, r2, r3); the q coordinates of units 1..3 are the eye vector E.
struct ReflectRig : Rig<float> {
    ReflectRig(std::array<double, 3> n, std::array<double, 3> e) {
        bind(3, codedCube());
        coords(0, {0.0, 0.0, 1.0, 1.0});
        for (int u = 1; u <= 3; ++u) coords(u, {0.0, 0.0, n[size_t(u - 1)], e[size_t(u - 1)]});
    }
};
TextureShaderSetup cubeChain(TsOp last) {
    return ops({TsOp::PassThrough, TsOp::DotProduct, TsOp::DotProduct, last});
}

// §6.3.7: N = (0, 0, 2), E = (1, 0, 1) → R = 2·2/4·N − E = (−1, 0, 1) (N need not be unit):
// the x/z tie goes to x, face −X at (s, t) = (1, ½) → texel (3, 2). A direction off the tie,
// N = (0, 0, 1), E = (0.5, 0.25, 1) → R = (−0.5, −0.25, 1): +Z at (¼, ⅝) → texel (1, 2).
TEST(TextureShaderCube, ReflectEyeFromQs) {
    ReflectRig rig({0, 0, 2}, {1, 0, 1});
    auto r = rig.run(cubeChain(TsOp::DotProductReflectCubeMap));
    EXPECT_EQ(r.consistent[3], 1);
    expectTexel(r.tex[3], 0, cubeTexel(1, 3, 2));
    ReflectRig off({0, 0, 1}, {0.5, 0.25, 1});
    r = off.run(cubeChain(TsOp::DotProductReflectCubeMap));
    expectTexel(r.tex[3], 0, cubeTexel(4, 1, 2));
    // The same N with E = (0, 0, 1) reflects to E itself: +Z centre, texel (2, 2).
    ReflectRig same({0, 0, 3}, {0, 0, 1});
    expectTexel(same.run(cubeChain(TsOp::DotProductReflectCubeMap)).tex[3], 0, cubeTexel(4, 2, 2));
}

TEST(TextureShaderCube, ConstEyeReflectAndDotProductCubeMap) {
    ReflectRig rig({0, 0, 1}, {9, 9, 9});  // the q's are ignored with CONST_EYE
    TextureShaderSetup s = cubeChain(TsOp::DotProductConstEyeReflectCubeMap);
    s.constEye = {0.5f, 0.25f, 1.f};
    expectTexel(rig.run(s).tex[3], 0, cubeTexel(4, 1, 2));  // R = (−0.5, −0.25, 1)
    // The default eye (0, 0, −1) and N = (0, 0, 1): R = −2·N − E = (0, 0, −1): −Z centre.
    expectTexel(rig.run(cubeChain(TsOp::DotProductConstEyeReflectCubeMap)).tex[3], 0,
                cubeTexel(5, 2, 2));
    // DOT_PRODUCT_TEXTURE_CUBE_MAP fetches at N itself.
    ReflectRig dir({0, -3, 0.5}, {0, 0, 0});
    const auto r = dir.run(cubeChain(TsOp::DotProductTextureCubeMap));
    EXPECT_EQ(r.consistent[3], 1);
    expectTexel(r.tex[3], 0, cubeTexel(3, 2, 1));
    // Without the two DOT_PRODUCT_NV stages before it: inconsistent.
    TextureShaderSetup bad = ops(
        {TsOp::PassThrough, TsOp::PassThrough, TsOp::DotProduct, TsOp::DotProductReflectCubeMap});
    EXPECT_EQ(dir.run(bad).consistent[3], 0);
}

// ts3: DEPENDENT_RGB_TEXTURE_CUBE_MAP at 2c − 1 of an unsigned previous RGB: PASS_THROUGH
// (0.25, 0.5, 1) → (−0.5, 0, 1): +Z at (¼, ½) → texel (1, 2); a signed previous RGB as is.
TEST(TextureShaderCube, DependentRgbCubeMap) {
    Rig<float> rig;
    rig.profile = Profile::nv3x();
    rig.bind(1, codedCube());
    rig.coords(0, {0.25, 0.5, 1.0, 1.0});
    const TextureShaderSetup s = ops({TsOp::PassThrough, TsOp::DependentRgbTextureCubeMap});
    auto r = rig.run(s);
    EXPECT_EQ(r.consistent[1], 1);
    expectTexel(r.tex[1], 0, cubeTexel(4, 1, 2));
    raster::Texture sg(TexTarget::Tex2D, TexFormat::SIGNED_RGBA8, 1, 1);
    const int8_t sc[4] = {64, -32, -128, 0};  // (0.5, −0.25, −1): −Z, sc = −0.5, tc = 0.25
    sg.uploadRaw({reinterpret_cast<const uint8_t*>(sc), 4});
    rig.bind(0, std::move(sg));
    rig.coords(0, {0.5, 0.5, 0.0, 1.0});
    r = rig.run(ops({TsOp::Texture2D, TsOp::DependentRgbTextureCubeMap}));
    expectTexel(r.tex[1], 0, cubeTexel(5, 1, 2));  // s = ¼, t = ⅝
    // A HILO previous result is no RGB.
    rig.bind(0, raster::Texture(TexTarget::Tex2D, TexFormat::HILO16, 1, 1));
    EXPECT_EQ(rig.run(ops({TsOp::Texture2D, TsOp::DependentRgbTextureCubeMap})).consistent[1], 0);
}

}  // namespace
}  // namespace tetrast::pipeline
