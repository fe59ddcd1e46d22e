// NV_texture_shader 1–3 stages: the spec-derived tests of docs/pipeline.md §7, stage
// consistency, previous-stage inputs, HILO/signed results, and the Weiler et al. 2002 Figure 8
// setup (minimum texture → DOT_PRODUCT stages → 3D dependent lookup).
#include "pipeline/texture_shader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/error.h"
#include "pipeline/ts_test_util.h"

namespace tetrast::pipeline {
namespace {

using raster::TexFormat;
using raster::TexTarget;
using namespace ts_test;

// §6.3.1
TEST(TextureShader, PassThroughClampsCoordinates) {
    Rig<float> rig;
    rig.coords(0, {-0.5, 0.25, 1.5, 1.0});
    const auto r = rig.run(ops({TsOp::PassThrough}));
    expectTexel(r.tex[0], 2, {0.f, 0.25f, 1.f, 1.f});
    EXPECT_EQ(r.type[0], TsResultType::UnsignedRgba);
    EXPECT_EQ(r.kill, 0u);
}

// §6.3.2
TEST(TextureShader, CullFragmentPerLaneIeeeCompare) {
    Rig<float> rig;
    rig.coords(0, 0, {0.0, 0.0, 0.0, 0.0});   // all GEQUAL: 0 passes
    rig.coords(0, 1, {-0.0, 0.0, 0.0, 0.0});  // −0 ≥ 0 passes
    rig.coords(0, 2, {0.0, -1.0, 0.0, 0.0});  // t < 0 fails GEQUAL
    rig.coords(0, 3, {0.0, 0.0, 0.0, 5.0});   // passes
    TextureShaderSetup s = ops({TsOp::CullFragment});
    auto r = rig.run(s);
    EXPECT_EQ(r.kill, 0b0100u);
    expectTexel(r.tex[0], 0, {0.f, 0.f, 0.f, 0.f});
    EXPECT_EQ(r.type[0], TsResultType::Invalid);

    s.stages[0].cull = {TsCull::Less, TsCull::GEqual, TsCull::GEqual, TsCull::GEqual};
    rig.coords(0, 0, {-1.0, 0.0, 0.0, 0.0});  // −1 < 0 passes LESS
    rig.coords(0, 1, {0.0, 0.0, 0.0, 0.0});   // 0 fails LESS
    rig.coords(0, 2, {-0.0, 0.0, 0.0, 0.0});  // −0 < 0 is false: culled
    rig.coords(0, 3, {std::nan(""), 0.0, 0.0, 0.0});
    r = rig.run(s);
    EXPECT_EQ(r.kill, 0b1110u);
}

// §6.3.3 through the ts3 OFFSET_HILO op: s' = s + a1·ds + a3·dt, t' = t + a2·ds + a4·dt with (ds,
// dt) = signed (hi, lo).
TEST(TextureShader, OffsetHiloAppliesTheColumnMajorMatrix) {
    Rig<float> rig;
    rig.profile = Profile::nv3x();  // ts.version 3
    raster::Texture hilo(TexTarget::Tex2D, TexFormat::SIGNED_HILO16, 1, 1);
    const int16_t codes[2] = {8192, -16384};  // ds = 0.25, dt = −0.5 (NVIDIA c/32768)
    hilo.uploadRaw({reinterpret_cast<const uint8_t*>(codes), 4});
    rig.bind(0, std::move(hilo));
    rig.bind(1, codedTexture2D(8, 8));
    rig.coords(0, {0.5, 0.5, 0.0, 1.0});
    rig.coords(1, {0.3, 0.7, 0.0, 1.0});
    TextureShaderSetup s = ops({TsOp::Texture2D, TsOp::OffsetHiloTexture2D});
    auto r = rig.run(s);  // identity: (0.3 + 0.25, 0.7 − 0.5) = (0.55, 0.2) → texel (4, 1)
    EXPECT_EQ(r.type[0], TsResultType::SignedHilo);
    expectTexel(r.tex[0], 0, {0.f, 0.f, 0.f, 0.f});  // HILO reaches the combiners as 0
    EXPECT_EQ(r.shader[0].r[0], 0.25f);
    EXPECT_EQ(r.shader[0].g[0], -0.5f);
    expectTexel(r.tex[1], 0, codedTexel(4, 1));
    // (a1, a2, a3, a4) = (0, 1, 1, 0): s' = s + dt = −0.2 → clamps to texel 0,
    // t' = t + ds = 0.95 → texel 7. A row-major reading would give the same here, so also
    // (a1, a2, a3, a4) = (0, 2, 0, 0): s' = 0.3, t' = 0.7 + 0.5 = 1.2 → (2, 7); row-major
    // would put a2 on dt (s' = s − 1.0).
    s.stages[1].offsetMatrix = {0.f, 1.f, 1.f, 0.f};
    r = rig.run(s);
    expectTexel(r.tex[1], 0, codedTexel(0, 7));
    s.stages[1].offsetMatrix = {0.f, 2.f, 0.f, 0.f};
    rig.coords(1, {0.3, 0.2, 0.0, 1.0});  // t' = 0.2 + 0.5 = 0.7 → texel 5
    r = rig.run(s);
    expectTexel(r.tex[1], 0, codedTexel(2, 5));
    // Projective variant divides s, t by q before offsetting.
    s.stages[1].op = TsOp::OffsetHiloProjectiveTexture2D;
    s.stages[1].offsetMatrix = {1.f, 0.f, 0.f, 1.f};
    rig.coords(1, {0.6, 1.4, 0.0, 2.0});  // (0.3 + 0.25, 0.7 − 0.5)
    r = rig.run(s);
    expectTexel(r.tex[1], 0, codedTexel(4, 1));
}

// §6.3.3 with a DSDT8 texture: OFFSET_TEXTURE_2D, column-major matrix, projective form (ts3).
TEST(TextureShader, OffsetTexture2DFromDsdt) {
    Rig<float> rig;
    rig.profile = Profile::nv3x();
    raster::Texture dsdt(TexTarget::Tex2D, TexFormat::DSDT8, 1, 1);
    const int8_t codes[2] = {16, -32};  // ds = 0.125, dt = −0.25 (NVIDIA c/128)
    dsdt.uploadRaw({reinterpret_cast<const uint8_t*>(codes), 2});
    rig.bind(0, std::move(dsdt));
    rig.bind(1, codedTexture2D(8, 8));
    rig.coords(0, {0.5, 0.5, 0.0, 1.0});
    rig.coords(1, {0.3, 0.7, 0.0, 1.0});
    TextureShaderSetup s = ops({TsOp::Texture2D, TsOp::OffsetTexture2D});
    auto r = rig.run(s);  // (0.3 + 0.125, 0.7 − 0.25) = (0.425, 0.45) → texel (3, 3)
    EXPECT_EQ(r.type[0], TsResultType::Dsdt);
    expectTexel(r.shader[0], 0, {0.125f, -0.25f, 0.f, 0.f});
    expectTexel(r.tex[0], 0, {0.f, 0.f, 0.f, 0.f});  // DSDT reaches the combiners as 0
    expectTexel(r.tex[1], 0, codedTexel(3, 3));
    s.stages[1].offsetMatrix = {0.f, 1.f, 1.f, 0.f};  // s' = s + dt, t' = t + ds
    r = rig.run(s);
    expectTexel(r.tex[1], 0, codedTexel(0, 6));  // (0.05, 0.825)
    s.stages[1].op = TsOp::OffsetProjectiveTexture2D;
    s.stages[1].offsetMatrix = {1.f, 0.f, 0.f, 1.f};
    rig.coords(1, {0.6, 1.4, 0.0, 2.0});
    r = rig.run(s);
    expectTexel(r.tex[1], 0, codedTexel(3, 3));
    // A DSDT result is no dot-product input, and a HILO one no OFFSET_TEXTURE_2D input.
    rig.coords(1, {1.0, 1.0, 1.0, 1.0});
    r = rig.run(ops({TsOp::Texture2D, TsOp::DotProduct, TsOp::DotProductTexture2D}));
    EXPECT_EQ(r.consistent[1], 0);
    raster::Texture hilo(TexTarget::Tex2D, TexFormat::SIGNED_HILO16, 1, 1);
    rig.bind(0, std::move(hilo));
    EXPECT_EQ(rig.run(ops({TsOp::Texture2D, TsOp::OffsetTexture2D})).consistent[1], 0);
}

// What is not emulated (DOT_PRODUCT_DIFFUSE_CUBE_MAP) says so, naming the op.
TEST(TextureShader, NotEmulatedOpsAreUnsupportedErrorsNamingThem) {
    TextureShaderSetup s;
    s.stages[2].op = TsOp::DotProductDiffuseCubeMap;  // unit 2: no placement error
    s.stages[1].op = TsOp::DotProduct;
    s.stages[3].op = TsOp::DotProductReflectCubeMap;
    try {
        (void)TextureShaderProgram::compile(s, Profile::nv3x());
        ADD_FAILURE() << "DOT_PRODUCT_DIFFUSE_CUBE_MAP_NV compiled";
    } catch (const UnsupportedError& e) {
        EXPECT_NE(std::string(e.what()).find("DOT_PRODUCT_DIFFUSE_CUBE_MAP_NV"), std::string::npos)
            << e.what();
    }
    int compiled = 0;  // every other op compiles somewhere
    for (int o = 0; o < kTsOpCount; ++o) {
        const TsOp op = static_cast<TsOp>(o);
        if (op == TsOp::DotProductDiffuseCubeMap) continue;
        TextureShaderSetup t;
        t.stages[3].op = op;
        t.stages[1].op = t.stages[2].op = TsOp::DotProduct;
        if (op == TsOp::DotProduct) t.stages[3].op = TsOp::None, t.stages[2].op = op;
        EXPECT_NO_THROW((void)TextureShaderProgram::compile(t, Profile::nv3x())) << toString(op);
        ++compiled;
    }
    EXPECT_EQ(compiled, kTsOpCount - 1);
}

TEST(TextureShader, OpsAboveTheProfileVersionAreUnsupported) {
    const TextureShaderSetup s = ops({TsOp::PassThrough, TsOp::DotProductPassThrough});
    try {
        (void)TextureShaderProgram::compile(s, Profile::gf3());
        ADD_FAILURE() << "gf3 accepted an NV_texture_shader3 op";
    } catch (const UnsupportedError& e) {
        EXPECT_NE(std::string(e.what()).find("DOT_PRODUCT_PASS_THROUGH_NV"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("ts.version=2"), std::string::npos);
    }
    EXPECT_NO_THROW((void)TextureShaderProgram::compile(s, Profile::nv3x()));
    TextureShaderSetup blue = ops({TsOp::PassThrough, TsOp::DotProduct, TsOp::DotProductTexture2D});
    blue.stages[1].mapping = TsDotMapping::ForceBlueToOne;
    EXPECT_THROW((void)TextureShaderProgram::compile(blue, Profile::gf3()), UnsupportedError);
    Profile v1 = Profile::gf3();
    v1.setKnob("ts.version", "1");
    EXPECT_THROW((void)TextureShaderProgram::compile(ops({TsOp::Texture3D}), v1), UnsupportedError);
}

// §6.3.5: signed HILO (0.6, 0) with (s,t,r) = (0,0,1) → sqrt(1 − 0.6²) = 0.8; unsigned HILO →
// s·hi + t·lo + r.
TEST(TextureShader, HiloDotProducts) {
    Rig<float> rig;
    raster::Texture sh(TexTarget::Tex2D, TexFormat::SIGNED_HILO16, 1, 1);
    const int16_t sc[2] = {19661, 0};  // round(0.6·32768)
    sh.uploadRaw({reinterpret_cast<const uint8_t*>(sc), 4});
    rig.bind(0, std::move(sh));
    rig.coords(0, {0.5, 0.5, 0.0, 1.0});
    rig.coords(1, {0.0, 0.0, 1.0, 1.0});
    const TextureShaderSetup s =
        ops({TsOp::Texture2D, TsOp::DotProduct, TsOp::DotProductTexture2D, TsOp::None});
    auto r = rig.run(s);
    const float hi = 19661.f / 32768.f;
    EXPECT_EQ(r.type[1], TsResultType::Float);
    EXPECT_EQ(r.shader[1].r[0], std::sqrt((1.f - hi * hi) - 0.f * 0.f));
    EXPECT_NEAR(r.shader[1].r[0], 0.8f, 1e-5f);
    expectTexel(r.tex[1], 0, {0.f, 0.f, 0.f, 0.f});  // DOT_PRODUCT's RGBA is 0

    raster::Texture uh(TexTarget::Tex2D, TexFormat::HILO16, 1, 1);
    const uint16_t uc[2] = {40000, 1000};
    uh.uploadRaw({reinterpret_cast<const uint8_t*>(uc), 4});
    rig.bind(0, std::move(uh));
    rig.coords(1, {0.5, 2.0, 0.25, 1.0});
    r = rig.run(s);
    const float h = 40000.f / 65535.f, l = 1000.f / 65535.f;
    EXPECT_EQ(r.type[0], TsResultType::UnsignedHilo);
    EXPECT_EQ(r.shader[1].r[0], (0.5f * h + 2.f * l) + 0.25f * 1.f);
}

// §6.3.6: EXPAND_NORMAL maps each unsigned component to 2c − 1 before the dot.
TEST(TextureShader, ExpandNormalMapping) {
    Rig<float> rig;
    raster::Texture t(TexTarget::Tex2D, TexFormat::RGBA8, 1, 1);
    const uint8_t c[4] = {255, 128, 0, 255};
    t.uploadRaw(c);
    rig.bind(0, std::move(t));
    rig.coords(0, {0.5, 0.5, 0.0, 1.0});
    rig.coords(1, {1.0, 1.0, 1.0, 1.0});
    TextureShaderSetup s =
        ops({TsOp::Texture2D, TsOp::DotProduct, TsOp::DotProductTexture2D, TsOp::None});
    s.stages[1].mapping = TsDotMapping::ExpandNormal;
    auto r = rig.run(s);
    const float g = 128.f / 255.f;
    // (2·1 − 1) + (2·128/255 − 1) + (2·0 − 1) = 1/255·(256 − 255): the 8-bit ½ is not ½.
    EXPECT_EQ(r.shader[1].r[0], (1.f + (2.f * g - 1.f)) + -1.f);
    EXPECT_NEAR(r.shader[1].r[0], 1.f / 255.f, 1e-6f);
    s.stages[1].mapping = TsDotMapping::UnsignedIdentity;
    r = rig.run(s);
    EXPECT_EQ(r.shader[1].r[0], (1.f + g) + 0.f);
}

// §6.3.8: depth = dotP/dotC; outside DepthRange → killed. PASS_THROUGH (1, 0, 0, 1) supplies
// the previous RGBA, so the dots are the s coordinates.
TEST(TextureShader, DepthReplace) {
    Rig<float> rig;
    rig.coords(0, {1.0, 0.0, 0.0, 1.0});
    rig.coords(1, 0, {1.0, 0.0, 0.0, 1.0});
    rig.coords(1, 1, {3.0, 0.0, 0.0, 1.0});
    rig.coords(1, 2, {-1.0, 0.0, 0.0, 1.0});
    rig.coords(1, 3, {0.0, 0.0, 0.0, 1.0});
    rig.coords(2, {2.0, 0.0, 0.0, 1.0});
    const TextureShaderSetup s =
        ops({TsOp::PassThrough, TsOp::DotProduct, TsOp::DotProductDepthReplace});
    const auto prog = TextureShaderProgram::compile(s, rig.profile);
    EXPECT_TRUE(prog.writesDepth());
    const auto r = rig.run(s);
    EXPECT_TRUE(r.depthReplaced);
    EXPECT_EQ(r.depth[0], 0.5f);
    EXPECT_EQ(r.depth[1], 1.5f);
    EXPECT_EQ(r.depth[3], 0.f);
    EXPECT_EQ(r.kill, 0b0110u);  // 1.5 > 1 and −0.5 < 0 are outside DepthRange (0, 1)
    EXPECT_EQ(r.type[2], TsResultType::Invalid);
    expectTexel(r.tex[2], 0, {0.f, 0.f, 0.f, 0.f});
    TextureShaderSetup far = s;
    far.depthRange = {2.0, 0.25};  // reversed range: [0.25, 2]
    EXPECT_EQ(rig.run(far).kill, 0b1100u);
}

// §6.3.9: inconsistent stages act as NONE, and so does everything reading them.
TEST(TextureShader, InconsistentStagesBehaveAsNone) {
    Rig<float> rig;
    rig.profile = Profile::nv3x();
    rig.bind(2, codedTexture2D(4, 4));
    rig.bind(3, codedTexture2D(4, 4));
    for (int u = 0; u < 4; ++u) rig.coords(u, {0.6, 0.6, 0.6, 0.6});
    // DOT_PRODUCT_TEXTURE_2D whose stage i−1 is not DOT_PRODUCT_NV.
    auto r = rig.run(ops({TsOp::PassThrough, TsOp::PassThrough, TsOp::DotProductTexture2D}));
    EXPECT_EQ(r.consistent[2], 0);
    EXPECT_EQ(r.type[2], TsResultType::Invalid);
    expectTexel(r.tex[2], 0, {0.f, 0.f, 0.f, 0.f});
    EXPECT_EQ(r.consistent[1], 1);
    // A stage whose previous input is a DOT_PRODUCT_NV stage; then one reading that stage.
    TextureShaderSetup s =
        ops({TsOp::PassThrough, TsOp::DotProduct, TsOp::DotProduct, TsOp::DependentArTexture2D});
    s.stages[2].previous = 1;
    s.stages[3].previous = 2;
    r = rig.run(s);
    EXPECT_EQ(r.consistent[1], 1);
    EXPECT_EQ(r.consistent[2], 0);
    EXPECT_EQ(r.consistent[3], 0);
    // A second consistent depth replace.
    rig.coords(0, {1.0, 0.0, 0.0, 1.0});
    rig.coords(1, {1.0, 0.0, 0.0, 1.0});
    rig.coords(2, {2.0, 0.0, 0.0, 1.0});
    rig.coords(3, {0.25, 0.0, 0.0, 1.0});
    r = rig.run(ops({TsOp::PassThrough, TsOp::DotProduct, TsOp::DotProductDepthReplace,
                     TsOp::DotProductAffineDepthReplace}));
    EXPECT_EQ(r.consistent[2], 1);
    EXPECT_EQ(r.consistent[3], 0);
    EXPECT_EQ(r.depth[0], 0.5f);  // from stage 2; stage 3 (0.25) did not run
    // Wrong texture target; a dependent read of a HILO result; no texture bound.
    rig.bind(0, raster::Texture(TexTarget::Tex2D, TexFormat::HILO16, 1, 1));
    r = rig.run(ops({TsOp::Texture2D, TsOp::Texture3D, TsOp::DependentGbTexture2D}));
    EXPECT_EQ(r.consistent[0], 1);
    EXPECT_EQ(r.consistent[1], 0);  // no 3D texture on unit 1
    EXPECT_EQ(r.consistent[2], 0);  // HILO is not unsigned RGBA
    rig.bind(1, raster::Texture(TexTarget::Tex3D, TexFormat::RGBA8, 1, 1, 1));
    r = rig.run(ops({TsOp::Texture2D, TsOp::Texture2D}));
    EXPECT_EQ(r.consistent[1], 0);  // a 3D texture does not complete TEXTURE_2D
}

// The per-draw plan (resolve once, run many quads) gives exactly the one-off results, and its
// inconsistent stages stay NONE on every quad: unit 0 TEXTURE_2D with a 3D texture bound,
// unit 1 DEPENDENT_AR reading it, unit 2 a consistent TEXTURE_2D, unit 3 PASS_THROUGH.
TEST(TextureShader, PlanResolvedOncePerDrawMatchesOneOffRuns) {
    Rig<float> rig;
    rig.bind(0, raster::Texture(TexTarget::Tex3D, TexFormat::RGBA8, 2, 2, 2));
    rig.bind(1, codedTexture2D(8, 8));
    rig.bind(2, codedTexture2D(8, 8));
    const TextureShaderSetup s =
        ops({TsOp::Texture2D, TsOp::DependentArTexture2D, TsOp::Texture2D, TsOp::PassThrough});
    const auto prog = TextureShaderProgram::compile(s, rig.profile);
    const TsPlan<float> plan = prog.resolve(rig.tex);
    EXPECT_EQ(plan.resolution.consistent, (std::array<uint8_t, kMaxTextureUnits>{0, 0, 1, 1}));
    EXPECT_EQ(plan.resolution.type[2], TsResultType::UnsignedRgba);
    for (int u = 0; u < 3; ++u)  // bound for the combiners; the plan samples for the shader
        EXPECT_EQ(plan.tex.units[size_t(u)].params.consumer, raster::TexConsumer::TextureShader);
    for (int q = 0; q < 3; ++q) {
        for (int k = 0; k < 4; ++k) {
            const int i = (q + k) % 8, j = (3 * q + k) % 8;
            rig.coords(0, k, {0.5, 0.5, 0.5, 1.0});
            rig.coords(2, k, {(i + 0.5) / 8.0, (j + 0.5) / 8.0, 0.0, 1.0});
            rig.coords(3, k, {0.1 * q, 0.2, 1.5, -1.0});
        }
        TextureShaderQuadResult<float> viaPlan, oneOff;
        prog.run(plan, rig.quad, viaPlan);
        prog.run(rig.quad, rig.tex, oneOff);
        for (int u = 0; u < kMaxTextureUnits; ++u) {
            EXPECT_EQ(viaPlan.consistent[size_t(u)], oneOff.consistent[size_t(u)]);
            EXPECT_EQ(viaPlan.type[size_t(u)], oneOff.type[size_t(u)]);
            for (int k = 0; k < 4; ++k) {
                EXPECT_EQ(lane(viaPlan.tex[size_t(u)], k), lane(oneOff.tex[size_t(u)], k));
                EXPECT_EQ(lane(viaPlan.shader[size_t(u)], k), lane(oneOff.shader[size_t(u)], k));
            }
        }
        EXPECT_EQ(viaPlan.kill, oneOff.kill);
        for (int k = 0; k < 4; ++k) {
            expectTexel(viaPlan.tex[0], k, {0.f, 0.f, 0.f, 0.f});  // inconsistent: NONE
            expectTexel(viaPlan.tex[1], k, {0.f, 0.f, 0.f, 0.f});  // reads an inconsistent stage
            expectTexel(viaPlan.tex[2], k, codedTexel((q + k) % 8, (3 * q + k) % 8));
            expectTexel(viaPlan.tex[3], k, {float(0.1 * q), 0.2f, 1.f, 0.f});
        }
        EXPECT_EQ(viaPlan.type[0], TsResultType::Invalid);
        EXPECT_EQ(viaPlan.type[1], TsResultType::Invalid);
    }
}

// §6.3.10: placement errors (GL INVALID_OPERATION) and the GL defaults.
TEST(TextureShader, PlacementErrorsAndDefaults) {
    const Profile p = Profile::gf3();
    auto refused = [&](const TextureShaderSetup& s, const std::string& what) {
        try {
            (void)TextureShaderProgram::compile(s, p);
            ADD_FAILURE() << "accepted: " << what;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("INVALID_OPERATION"), std::string::npos)
                << e.what();
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    refused(ops({TsOp::DotProduct}), "stage 0 (DOT_PRODUCT_NV)");
    refused(ops({TsOp::DependentArTexture2D}), "stage 0");
    refused(ops({TsOp::PassThrough, TsOp::DotProductTexture2D}), "stage 1");
    refused(ops({TsOp::PassThrough, TsOp::DotProductDepthReplace}), "stage 1");
    refused(ops({TsOp::PassThrough, TsOp::DotProduct, TsOp::DotProductTexture3D}), "stage 2");
    refused(ops({TsOp::PassThrough, TsOp::PassThrough, TsOp::PassThrough, TsOp::DotProduct}),
            "last texture shader stage");
    TextureShaderSetup prev = ops({TsOp::PassThrough, TsOp::DotProduct, TsOp::DotProductTexture2D});
    prev.stages[1].previous = 1;
    refused(prev, "PREVIOUS_TEXTURE_INPUT_NV = TEXTURE1");
    // ts.stages: gf3 has 4; a fifth stage is refused until the knob allows it.
    TextureShaderSetup five;
    five.stages[4].op = TsOp::PassThrough;
    EXPECT_THROW((void)TextureShaderProgram::compile(five, p), InputError);
    Profile p8 = p;
    p8.setKnob("ts.stages", "8");
    EXPECT_EQ(TextureShaderProgram::compile(five, p8).stages(), 8);
    EXPECT_EQ(p.ts.stages, 4);

    const TextureShaderStage d{};
    EXPECT_EQ(d.op, TsOp::None);
    EXPECT_EQ(d.previous, 0);
    for (TsCull c : d.cull) EXPECT_EQ(c, TsCull::GEqual);
    EXPECT_EQ(d.mapping, TsDotMapping::UnsignedIdentity);
    EXPECT_EQ(d.offsetMatrix, (std::array<float, 4>{1.f, 0.f, 0.f, 1.f}));
    EXPECT_EQ(d.offsetScale, 1.f);
    EXPECT_EQ(d.offsetBias, 0.f);
    EXPECT_EQ(TextureShaderSetup{}.constEye, (std::array<float, 3>{0.f, 0.f, -1.f}));
    // All NONE: every TEXTUREi is (0,0,0,0), nothing read.
    EXPECT_EQ(TextureShaderProgram::compile(TextureShaderSetup{}, p).inputs().groups, 0);
}

// §6.3.11 and the texel → register conversions: HILO → 0, signed stays signed, ALPHA's RGB
// per ts.alpha_rgb, q division of the conventional ops.
TEST(TextureShader, ResultFormatsAndRegisterConversion) {
    Rig<float> rig;
    raster::Texture h(TexTarget::Tex2D, TexFormat::HILO16, 1, 1);
    const uint16_t hc[2] = {65535, 32768};
    h.uploadRaw({reinterpret_cast<const uint8_t*>(hc), 4});
    rig.bind(0, std::move(h));
    raster::Texture sg(TexTarget::Tex2D, TexFormat::SIGNED_RGBA8, 1, 1);
    const int8_t sc[4] = {-128, 64, 127, -1};
    sg.uploadRaw({reinterpret_cast<const uint8_t*>(sc), 4});
    rig.bind(1, std::move(sg));
    raster::Texture a(TexTarget::Tex2D, TexFormat::A8, 1, 1);
    const uint8_t ac[1] = {51};
    a.uploadRaw(ac);
    rig.bind(2, std::move(a));
    rig.bind(3, codedTexture2D(4, 4));
    for (int u = 0; u < 3; ++u) rig.coords(u, {0.5, 0.5, 0.0, 1.0});
    rig.coords(3, {1.25, 0.25, 0.0, 2.0});  // (s/q, t/q) = (0.625, 0.125) → texel (2, 0)
    const TextureShaderSetup s =
        ops({TsOp::Texture2D, TsOp::Texture2D, TsOp::Texture2D, TsOp::Texture2D});
    auto r = rig.run(s);
    EXPECT_EQ(r.type[0], TsResultType::UnsignedHilo);
    expectTexel(r.shader[0], 1, {1.f, 32768.f / 65535.f, 0.f, 0.f});
    expectTexel(r.tex[0], 1, {0.f, 0.f, 0.f, 0.f});
    EXPECT_EQ(r.type[1], TsResultType::SignedRgba);
    expectTexel(r.tex[1], 1, {-1.f, 0.5f, 127.f / 128.f, -1.f / 128.f});
    EXPECT_EQ(r.type[2], TsResultType::UnsignedRgba);
    expectTexel(r.tex[2], 1, {1.f, 1.f, 1.f, 0.2f});  // Table 3.E
    expectTexel(r.tex[3], 1, codedTexel(2, 0));
    rig.profile.setKnob("ts.alpha_rgb", "zero");
    r = rig.run(s);
    expectTexel(r.tex[2], 1, {0.f, 0.f, 0.f, 0.2f});
    expectTexel(r.shader[2], 1, {1.f, 1.f, 1.f, 0.2f});  // the shader result is unchanged
}

TEST(TextureShader, DependentArAndGbReadThePreviousStage) {
    Rig<float> rig;
    rig.bind(1, codedTexture2D(8, 8));
    rig.bind(2, codedTexture2D(8, 8));
    rig.coords(0, {0.1, 0.6, 0.9, 0.35});
    TextureShaderSetup s =
        ops({TsOp::PassThrough, TsOp::DependentArTexture2D, TsOp::DependentGbTexture2D});
    const auto prog = TextureShaderProgram::compile(s, rig.profile);
    EXPECT_EQ(prog.inputs().groups, varyingBit(Varying::Tex0));  // dependent ops read no TEXn
    EXPECT_EQ(prog.inputs().projective, 0);
    const auto r = rig.run(s);
    expectTexel(r.tex[1], 0, codedTexel(2, 0));  // (A, R) = (0.35, 0.1)
    expectTexel(r.tex[2], 0, codedTexel(4, 7));  // (G, B) = (0.6, 0.9)
}

// ---- Weiler et al. 2002, Figure 8 -----------------------------------------------------------

constexpr int kMinN = 16;  // minimum texture resolution
constexpr int kTabN = 8;   // pre-integrated table resolution

// Table texel (i, j, k) = codes (30i, 30j, 30k, 255 − 9(i+j+k)), NEAREST.
raster::Texture preintTable() {
    raster::Texture t(TexTarget::Tex3D, TexFormat::RGBA8, kTabN, kTabN, kTabN);
    std::vector<uint8_t> raw;
    for (int k = 0; k < kTabN; ++k)
        for (int j = 0; j < kTabN; ++j)
            for (int i = 0; i < kTabN; ++i) {
                raw.push_back(uint8_t(30 * i));
                raw.push_back(uint8_t(30 * j));
                raw.push_back(uint8_t(30 * k));
                raw.push_back(uint8_t(255 - 9 * (i + j + k)));
            }
    t.uploadRaw(raw);
    return t;
}

template <class Real>
void runFigure8(MinimumTextureLayout layout, const Profile& profile) {
    Rig<Real> rig;
    rig.profile = profile;
    rig.bind(0, makeMinimumTexture(kMinN, layout, profile.tex), minimumTextureSampler());
    rig.bind(3, preintTable());
    // Per lane: ray parameters at texel centres (m_a + ½)/16 of the minimum texture times w,
    // with the minimum on a different axis in each lane; scalar s_f, gradient g_d.
    const int m[4][3] = {{3, 7, 10}, {9, 2, 12}, {14, 11, 5}, {6, 6, 8}};
    const double w = 2.0, gd = 0.5;
    const double sf[4] = {0.3, 0.1, 0.55, 0.2};
    for (int k = 0; k < 4; ++k) {
        std::array<double, 4> t{};
        for (int a = 0; a < 3; ++a) t[size_t(a)] = w * (m[k][a] + 0.5) / kMinN;
        t[3] = w;
        rig.coords(0, k, t);
        rig.coords(1, k, {w * gd, 0.0, sf[k], 0.0});
        rig.coords(2, k, {0.0, 0.0, sf[k], 0.0});
        rig.coords(3, k, {w, 0.0, 0.0, 0.0});
    }
    const auto r = rig.run(weilerFigure8Setup(layout));
    for (int k = 0; k < 4; ++k) {
        const int mi = std::min(m[k][0], std::min(m[k][1], m[k][2]));
        // Independent scalar model: the 8-bit code of the texel centre, l = w·m, s_b.
        const int code = int(std::lround((mi + 0.5) / kMinN * 255.0));
        const double lw = code / 255.0;
        const double l = w * lw, sb = gd * l + sf[k];
        EXPECT_NEAR(double(r.shader[1].r[k]), sb, 1e-6) << "s_b, lane " << k;
        EXPECT_NEAR(double(r.shader[2].r[k]), sf[k], 1e-7) << "s_f, lane " << k;
        EXPECT_EQ(r.type[0], TsResultType::UnsignedRgba);
        EXPECT_EQ(r.tex[0].r[k], Real(code) / Real(255)) << "l/w, lane " << k;
        const int i = int(sb * kTabN), j = int(sf[k] * kTabN), kk = int(l * kTabN);
        // Away from table cell boundaries, so the chain's rounding cannot flip an index.
        for (double x : {sb, sf[k], l}) {
            const double f = x * kTabN - std::floor(x * kTabN);
            ASSERT_GT(f, 0.05);
            ASSERT_LT(f, 0.95);
        }
        expectCodes(r.tex[3], k, {30 * i, 30 * j, 30 * kk, 255 - 9 * (i + j + kk)});
        EXPECT_EQ(r.consistent[3], 1);
    }
}

TEST(TextureShader, WeilerFigure8OnGeForce3) {
    runFigure8<float>(MinimumTextureLayout::Rgba8BlueOne, Profile::gf3());
}
TEST(TextureShader, WeilerFigure8LuminanceAlphaWithForceBlueToOne) {
    runFigure8<float>(MinimumTextureLayout::La8, Profile::nv3x());
    runFigure8<double>(MinimumTextureLayout::La8, Profile::exact());
}
// The paper's literal LA8 setup under NV_texture_shader 1/2 cannot add s_f: the 3-component
// dot reads (L, L, L), so s_b comes out as g_d·l + s_f·l/w.
TEST(TextureShader, WeilerFigure8LuminanceAlphaWithoutShader3DropsTheConstant) {
    Rig<float> rig;
    rig.bind(0, makeMinimumTexture(kMinN), minimumTextureSampler());
    rig.bind(3, preintTable());
    rig.coords(0, {2.0 * 3.5 / 16, 2.0 * 7.5 / 16, 2.0 * 10.5 / 16, 2.0});
    rig.coords(1, {1.0, 0.0, 0.3, 0.0});
    rig.coords(2, {0.0, 0.0, 0.3, 0.0});
    rig.coords(3, {2.0, 0.0, 0.0, 0.0});
    TextureShaderSetup s = weilerFigure8Setup(MinimumTextureLayout::La8);
    for (auto& st : s.stages) st.mapping = TsDotMapping::UnsignedIdentity;
    const auto r = rig.run(s);
    const float lw = 56.f / 255.f;  // round(3.5/16·255) = 56
    EXPECT_EQ(r.shader[1].r[0], (1.f * lw + 0.f * lw) + 0.3f * lw);
}

TEST(TextureShader, MinimumTextureTexels) {
    const raster::Texture t = makeMinimumTexture(4);
    EXPECT_EQ(t.target(), TexTarget::Tex3D);
    EXPECT_EQ(t.format(), TexFormat::LA8);
    // Texel (3, 1, 2): min index 1 → (1.5/4)·255 = 95.6 → 96; alpha 255.
    const uint8_t* p = t.texelPtr(3, 1, 2);
    EXPECT_EQ(p[0], 96);
    EXPECT_EQ(p[1], 255);
    const raster::Texture b = makeMinimumTexture(4, MinimumTextureLayout::Rgba8BlueOne);
    const uint8_t* q = b.texelPtr(0, 3, 3);
    EXPECT_EQ(q[0], 32);  // 0.5/4·255 = 31.9
    EXPECT_EQ(q[1], 32);
    EXPECT_EQ(q[2], 255);
    EXPECT_THROW((void)makeMinimumTexture(0), InputError);
}

}  // namespace
}  // namespace tetrast::pipeline
