// The GeForce3 fragment path through the Device (pipeline/nv_fragment.h): texture-unit results
// reach the combiners' TEXTUREi registers, COL0 reaches PRIMARY, texture-shader kills and the
// Weiler et al. Figure 8 chain work on real draws, and images do not depend on the thread count.
#include "pipeline/nv_fragment.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <bit>
#include <cmath>
#include <memory>
#include <random>
#include <set>
#include <vector>

#include "core/parallel.h"
#include "pipeline/device.h"

namespace tetrast::pipeline {
namespace {

constexpr int kW = 16, kH = 16;

// A full-viewport quad (two triangles) with per-corner texture coordinates for units 0..3
// (corners: (−1,−1), (1,−1), (1,1), (−1,1)) and colours.
struct Quad {
    std::vector<float> pos{-1, -1, 0, 1, 1, -1, 0, 1, 1, 1, 0, 1, -1, 1, 0, 1};
    std::array<std::vector<float>, 4> tex;
    std::vector<float> col;
    std::vector<uint32_t> idx{0, 1, 2, 0, 2, 3};
    void setTex(int u, std::array<std::array<float, 4>, 4> corners) {
        tex[size_t(u)].clear();
        for (const auto& c : corners)
            tex[size_t(u)].insert(tex[size_t(u)].end(), c.begin(), c.end());
    }
    void setTexConstant(int u, std::array<float, 4> v) { setTex(u, {v, v, v, v}); }
    DrawStats draw(Device& dev) const {
        VertexArrays va;
        va.count = 4;
        va.set(kAttribPosition, pos.data(), 4);
        if (!col.empty()) va.set(kAttribColor0, col.data(), 4);
        for (int u = 0; u < 4; ++u)
            if (!tex[size_t(u)].empty()) va.set(kAttribTex0 + u, tex[size_t(u)].data(), 4);
        return dev.draw(va, idx);
    }
};

CombInput in(CombReg r, CombUsage u = CombUsage::Rgb) {
    return CombInput{r, CombMapping::UnsignedIdentity, u};
}

// Final combiner output = register r (rgb via D, alpha via G); the general stage is the GL
// default (PRIMARY into SPARE0), which the final combiner then ignores.
CombinerSetup passThrough(CombReg r) {
    CombinerSetup s;
    s.final.a = s.final.b = s.final.c = s.final.e = s.final.f = in(CombReg::Zero);
    s.final.d = in(r);
    s.final.g = in(r, CombUsage::Alpha);
    return s;
}

void prepare(Device& dev) {
    dev.resize(kW, kH);
    dev.clear({0, 0, 0, 0});
}

std::vector<uint8_t> bytes(const Device& dev) {
    std::vector<uint8_t> out;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const uint8_t* p = dev.framebuffer().rgba8(x, y);
            out.insert(out.end(), p, p + 4);
        }
    return out;
}

TEST(NvFragment, ConventionalTexturingPutsTheTexelInTexture0) {
    // 16×16 RGBA8 texture, NEAREST, texel centres on pixel centres: every pixel is its texel,
    // which lies on the combiner grid (k/255) and so passes through unchanged.
    std::mt19937 rng(7);
    std::vector<uint8_t> raw(kW * kH * 4);
    for (auto& b : raw) b = uint8_t(rng());
    auto tex = std::make_shared<raster::Texture>(raster::TexTarget::Tex2D, raster::TexFormat::RGBA8,
                                                 kW, kH);
    tex->uploadRaw(raw);
    raster::SamplerState smp;  // default NEAREST
    smp.minFilter = smp.magFilter = raster::TexFilter::Nearest;
    Device dev(Profile::gf3());
    prepare(dev);
    dev.bindTexture(1, tex, smp);
    NvFragmentSetup setup;
    setup.combiners = passThrough(CombReg::Texture1);
    dev.setFragmentStage(std::make_shared<NvFragmentStage>(setup, dev.profile()));
    Quad q;
    // q = 2 everywhere: the projective division must happen (s/q, t/q).
    q.setTex(1, {{{0, 0, 0, 2}, {2, 0, 0, 2}, {2, 2, 0, 2}, {0, 2, 0, 2}}});
    const DrawStats st = q.draw(dev);
    EXPECT_EQ(st.fragments, uint64_t(kW * kH));
    EXPECT_EQ(bytes(dev), raw);
}

TEST(NvFragment, PrimaryColourEqualsTheFixedFunctionGouraudColour) {
    Quad q;
    q.col = {0.1f, 0.9f, 0.3f, 1.0f, 0.8f, 0.2f, 0.5f,  0.25f,
             0.0f, 0.4f, 1.0f, 0.6f, 0.7f, 0.7f, 0.05f, 0.9f};
    for (const Profile& p : {Profile::gf3(), Profile::exact()}) {
        Device ff(p);
        prepare(ff);
        q.draw(ff);
        Device nv(p);
        prepare(nv);
        NvFragmentSetup setup;
        setup.combiners = passThrough(CombReg::Primary);
        nv.setFragmentStage(std::make_shared<NvFragmentStage>(setup, nv.profile()));
        q.draw(nv);
        if (p.fb.color == raster::ColorFormat::RGBA8) {
            EXPECT_EQ(bytes(nv), bytes(ff)) << p.name;
        } else {
            for (int y = 0; y < kH; ++y)
                for (int x = 0; x < kW; ++x)
                    EXPECT_EQ(nv.framebuffer().colorAt(x, y), ff.framebuffer().colorAt(x, y))
                        << p.name;
        }
    }
}

// Table texel (i, j, k) = codes (30i, 30j, 30k, 255 − 9(i+j+k)) of an 8³ RGBA8 table.
std::shared_ptr<raster::Texture> table8() {
    auto t = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D, raster::TexFormat::RGBA8,
                                               8, 8, 8);
    std::vector<uint8_t> raw;
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 8; ++j)
            for (int i = 0; i < 8; ++i)
                raw.insert(raw.end(), {uint8_t(30 * i), uint8_t(30 * j), uint8_t(30 * k),
                                       uint8_t(255 - 9 * (i + j + k))});
    t->uploadRaw(raw);
    return t;
}

// Weiler et al. 2002 Fig. 8 on a real draw: minimum texture on unit 0 (ray parameters
// (t1, t2, t3)·w, q = w), then s_b = g·l + s_f, s_f, and the 3D lookup at (s_b, s_f, l) on
// unit 3 into a NEAREST table; the combiners pass TEXTURE3 through.
void figure8Draw(Device& dev, const Quad& q) {
    constexpr int n = 16;
    dev.bindTexture(0,
                    std::make_shared<raster::Texture>(makeMinimumTexture(
                        n, MinimumTextureLayout::Rgba8BlueOne, dev.profile().tex)),
                    minimumTextureSampler());
    raster::SamplerState smp;
    smp.minFilter = smp.magFilter = raster::TexFilter::Nearest;
    dev.bindTexture(3, table8(), smp);
    NvFragmentSetup setup;
    setup.textureShader = weilerFigure8Setup(MinimumTextureLayout::Rgba8BlueOne);
    setup.combiners = passThrough(CombReg::Texture3);
    dev.setFragmentStage(std::make_shared<NvFragmentStage>(setup, dev.profile()));
    q.draw(dev);
}

TEST(NvFragment, WeilerFigure8ChainReturnsTheTableTexel) {
    // Constant coordinates over the quad: minimum-texture texel centres (m + ½)/16 with
    // m = (9, 5, 12) → l/w = code(5.5/16) = 88/255, w = 2, so l = 176/255; g = 0.5,
    // s_f = 0.3 → s_b = 0.3 + 88/255. Table cells (8 per axis): i = ⌊8·s_b⌋ = 5,
    // j = ⌊8·0.3⌋ = 2, k = ⌊8·l⌋ = 5.
    const double w = 2.0, g = 0.5, sf = 0.3;
    Quad q;
    q.setTexConstant(0, {float(w * 9.5 / 16), float(w * 5.5 / 16), float(w * 12.5 / 16), float(w)});
    q.setTexConstant(1, {float(w * g), 0.f, float(sf), 0.f});
    q.setTexConstant(2, {0.f, 0.f, float(sf), 0.f});
    q.setTexConstant(3, {float(w), 0.f, 0.f, 0.f});
    const double l = w * 88.0 / 255.0, sb = g * l + sf;
    const int i = int(8 * sb), j = int(8 * sf), k = int(8 * l);
    ASSERT_EQ(i, 5);
    ASSERT_EQ(j, 2);
    ASSERT_EQ(k, 5);
    const std::vector<uint8_t> texel{uint8_t(30 * i), uint8_t(30 * j), uint8_t(30 * k),
                                     uint8_t(255 - 9 * (i + j + k))};
    Device dev(Profile::gf3());
    prepare(dev);
    figure8Draw(dev, q);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const uint8_t* p = dev.framebuffer().rgba8(x, y);
            ASSERT_EQ(std::vector<uint8_t>(p, p + 4), texel) << x << "," << y;
        }
}

TEST(NvFragment, ImagesAreIdenticalForAnyThreadCount) {
    // Varying ray parameters and scalars across the quad: many minimum-texture and table
    // cells are hit; the image must not depend on how tiles are spread over threads.
    Quad q;
    q.setTex(0, {{{0.1f, 1.9f, 0.7f, 2},
                  {1.8f, 0.2f, 1.1f, 2},
                  {1.2f, 1.5f, 0.1f, 2},
                  {0.4f, 0.6f, 1.9f, 2}}});
    q.setTex(1,
             {{{1.0f, 0, 0.05f, 0}, {0.5f, 0, 0.6f, 0}, {0.2f, 0, 0.3f, 0}, {0.8f, 0, 0.1f, 0}}});
    q.setTex(2, {{{0, 0, 0.05f, 0}, {0, 0, 0.6f, 0}, {0, 0, 0.3f, 0}, {0, 0, 0.1f, 0}}});
    q.setTexConstant(3, {2.f, 0.f, 0.f, 0.f});
    std::vector<std::vector<uint8_t>> images;
    for (int threads : {1, 2, 3}) {
        setThreadCount(threads);
        tbb::task_arena arena(threads);
        arena.execute([&] {
            Device dev(Profile::gf3());
            prepare(dev);
            figure8Draw(dev, q);
            images.push_back(bytes(dev));
        });
    }
    setThreadCount(0);
    EXPECT_EQ(images[0], images[1]);
    EXPECT_EQ(images[0], images[2]);
    // Not a constant image (the test would prove nothing otherwise).
    std::set<uint32_t> distinct;
    for (size_t p = 0; p < images[0].size(); p += 4)
        distinct.insert(uint32_t(images[0][p]) | uint32_t(images[0][p + 1]) << 8 |
                        uint32_t(images[0][p + 2]) << 16);
    EXPECT_GT(distinct.size(), 4u);
}

TEST(NvFragment, CullFragmentKillsTheLanesItRejects) {
    // s = x_ndc at the pixel centres (never 0 on a 16-pixel grid): GEQUAL kills the left half.
    Quad q;
    q.setTex(0, {{{-1, 0, 0, 1}, {1, 0, 0, 1}, {1, 0, 0, 1}, {-1, 0, 0, 1}}});
    Device dev(Profile::gf3());
    prepare(dev);
    NvFragmentSetup setup;
    TextureShaderSetup ts;
    ts.stages[0].op = TsOp::CullFragment;
    setup.textureShader = ts;
    setup.combiners = passThrough(CombReg::Constant0);
    setup.combiners.constant0 = {1.0, 0.5, 0.0, 1.0};
    dev.setFragmentStage(std::make_shared<NvFragmentStage>(setup, dev.profile()));
    const DrawStats st = q.draw(dev);
    EXPECT_EQ(st.fragments, uint64_t(kW * kH));
    EXPECT_EQ(st.killedStage, uint64_t(kW * kH / 2));
    EXPECT_EQ(st.written, uint64_t(kW * kH / 2));
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const uint8_t* p = dev.framebuffer().rgba8(x, y);
            if (x < kW / 2)
                EXPECT_EQ(p[0], 0) << x;
            else
                EXPECT_EQ(std::vector<uint8_t>(p, p + 4), (std::vector<uint8_t>{255, 128, 0, 255}))
                    << x;
        }
}

}  // namespace
}  // namespace tetrast::pipeline

namespace tetrast::pipeline {
namespace {

// The pt/preint (pass-through) and pt/stein (· PRIMARY) combiner setups, as tetra/pt/pt_render.cpp
// builds them.
CombinerSetup ptCombiners(bool modulate) {
    CombinerSetup c;
    c.numGeneral = 1;
    GeneralCombiner& g = c.general[0];
    g.rgb = {};
    g.rgb.a = in(CombReg::Texture0);
    g.rgb.b = modulate ? in(CombReg::Primary)
                       : CombInput{CombReg::Zero, CombMapping::UnsignedInvert, CombUsage::Rgb};
    g.rgb.abOutput = CombReg::Spare0;
    g.alpha = {};
    g.alpha.a = in(CombReg::Texture0, CombUsage::Alpha);
    g.alpha.b = {CombReg::Zero, CombMapping::UnsignedInvert, CombUsage::Alpha};
    g.alpha.c = g.alpha.d = in(CombReg::Zero, CombUsage::Alpha);
    g.alpha.abOutput = CombReg::Spare0;
    c.final.a = c.final.b = c.final.c = c.final.e = c.final.f = in(CombReg::Zero);
    c.final.d = in(CombReg::Spare0);
    c.final.g = in(CombReg::Spare0, CombUsage::Alpha);
    return c;
}

// Fused combiner forms vs the combiner program on random knobs, textures, coordinates and
// colours: every output bit and kill mask equal.
TEST(NvFragment, FusedCombinerFormsAreBitIdenticalToTheProgram) {
    std::mt19937 rng(4242);
    std::uniform_real_distribution<float> u(-0.25f, 1.25f), coord(-0.5f, 1.5f);
    const raster::TexFormat formats[] = {raster::TexFormat::RGBA8, raster::TexFormat::L8,
                                         raster::TexFormat::LA8,   raster::TexFormat::A8,
                                         raster::TexFormat::I8,    raster::TexFormat::SIGNED_RGBA8};
    const CombRound rounds[] = {CombRound::WriteNearest, CombRound::WriteTruncate,
                                CombRound::ProductNearest, CombRound::ProductTruncate};
    int fusedSeen[3] = {0, 0, 0};
    for (int trial = 0; trial < 240; ++trial) {
        Profile p = Profile::gf3();
        p.combiner.bits = trial % 3 == 0 ? 9 : 2 + int(rng() % 15);
        p.combiner.round = rounds[rng() % 4];
        NvFragmentSetup setup;
        setup.combiners = ptCombiners(trial % 2 == 1);
        const int shape = int(rng() % 8);  // a few non-fused neighbours of the two forms
        if (shape == 0) setup.combiners.general[0].rgb.scale = CombScale::Two;
        if (shape == 1) setup.combiners.final.a = in(CombReg::Primary);
        if (shape == 2) setup.combiners.general[0].alpha.b = in(CombReg::Primary, CombUsage::Alpha);
        const bool is3d = rng() % 2 == 0;
        const bool shaders = rng() % 4 != 0;  // else conventional texturing
        if (shaders) {
            TextureShaderSetup ts;
            ts.stages[0].op = is3d ? TsOp::Texture3D : TsOp::Texture2D;
            setup.textureShader = ts;
        }
        NvFragmentStage fast(setup, p), program(setup, p);
        program.setFastPaths(false);
        const auto expected = shape <= 2  ? NvFragmentStage::Fused::None
                              : trial % 2 ? NvFragmentStage::Fused::Texture0TimesPrimary
                                          : NvFragmentStage::Fused::Texture0;
        ASSERT_EQ(fast.fused(), expected) << "trial " << trial;
        ++fusedSeen[int(fast.fused())];

        const raster::TexFormat fmt = formats[rng() % 6];
        const int n = 1 + int(rng() % 5);
        auto texture = std::make_shared<raster::Texture>(
            is3d ? raster::TexTarget::Tex3D : raster::TexTarget::Tex2D, fmt, n, n, is3d ? n : 1);
        std::vector<uint8_t> raw(texture->raw().size());
        for (auto& b : raw) b = uint8_t(rng());
        texture->uploadRaw(raw);
        raster::SamplerState ss;
        ss.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::Repeat,
                   raster::WrapMode::ClampToEdge};
        TextureAccess<float> tex;
        tex.units[0] = {texture.get(), raster::deriveSampler(*texture, ss, p.tex)};

        std::vector<FragmentQuad<float>> quads(kQuadBatch);
        for (auto& q : quads) {
            q.mask = 1 + uint32_t(rng() % 15);
            for (auto& g : q.v)
                for (auto& c : g)
                    for (float& x : c) x = coord(rng);
            for (auto& c : q.v[int(Varying::Col0)])
                for (float& x : c) x = u(rng);
            for (float& x : q.v[3][3]) x = 0.5f + coord(rng);  // q of TEX0
            for (auto& c : q.pos)
                for (float& x : c) x = coord(rng);
        }
        std::vector<FragmentResult<float>> a(kQuadBatch), b(kQuadBatch);
        fast.run(quads, tex, a);
        program.run(quads, tex, b);
        for (size_t i = 0; i < quads.size(); ++i) {
            ASSERT_EQ(a[i].kill, b[i].kill);
            for (int l = 0; l < 4; ++l) {
                const float fa[4] = {a[i].color.r[l], a[i].color.g[l], a[i].color.b[l],
                                     a[i].color.a[l]};
                const float fb[4] = {b[i].color.r[l], b[i].color.g[l], b[i].color.b[l],
                                     b[i].color.a[l]};
                for (int c = 0; c < 4; ++c)
                    ASSERT_EQ(std::bit_cast<uint32_t>(fa[c]), std::bit_cast<uint32_t>(fb[c]))
                        << "trial " << trial << " quad " << i << " lane " << l << " comp " << c
                        << " bits " << p.combiner.bits << " format " << raster::toString(fmt);
            }
        }
    }
    EXPECT_GT(fusedSeen[1], 40);
    EXPECT_GT(fusedSeen[2], 40);
    EXPECT_GT(fusedSeen[0], 40);
}

}  // namespace
}  // namespace tetrast::pipeline
