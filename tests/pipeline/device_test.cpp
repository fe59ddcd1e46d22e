// Device: rasterization conformance through the whole draw path (closed tessellations, near
// plane crossing), fixed-function texture environment values, determinism for 1/2/8 threads,
// fast paths bit-identical to the generic routine on seeded random state and geometry,
// statistics, errors, the routine cache, and custom stages through the stage interfaces.
#include "pipeline/device.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <random>
#include <thread>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"
#include "pipeline/fragment_program.h"
#include "raster/interpolate.h"

namespace tetrast::pipeline {
namespace {

using raster::BlendEquation;
using raster::BlendFactor;

struct Mesh {
    std::vector<float> pos;  // xyzw
    std::vector<float> col;  // rgba
    std::vector<float> tex;  // strq
    std::vector<uint32_t> idx;
    size_t count() const { return pos.size() / 4; }
    VertexArrays arrays() const {
        VertexArrays va;
        va.count = count();
        va.set(kAttribPosition, pos.data(), 4);
        if (!col.empty()) va.set(kAttribColor0, col.data(), 4);
        if (!tex.empty()) va.set(kAttribTex0, tex.data(), 4);
        return va;
    }
};

// Jittered n×n grid over [lo, hi]² (NDC, z = 0), random diagonals and windings.
Mesh jitteredGrid(int n, double lo, double hi, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> jit(-0.25, 0.25);
    Mesh m;
    const double step = (hi - lo) / n;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            double x = lo + step * i, y = lo + step * j;
            if (i > 0 && j > 0 && i < n && j < n) {
                x += jit(rng) * step;
                y += jit(rng) * step;
            }
            m.pos.insert(m.pos.end(), {float(x), float(y), 0.f, 1.f});
        }
    auto id = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            std::array<uint32_t, 3> t1{a, b, c}, t2{a, c, d};
            if (rng() & 1) {
                t1 = {a, b, d};
                t2 = {b, c, d};
            }
            for (auto* t : {&t1, &t2}) {
                if (rng() & 1) std::swap((*t)[1], (*t)[2]);
                m.idx.insert(m.idx.end(), t->begin(), t->end());
            }
        }
    return m;
}

// Additive counting: every fragment adds 1/255 to red (ONE/ONE), so red = hit count.
void setCounting(Device& dev) {
    raster::BlendState b;
    b.enabled = true;
    b.srcRgb = b.srcAlpha = BlendFactor::One;
    b.dstRgb = b.dstAlpha = BlendFactor::One;
    dev.setBlend(b);
    dev.setCurrentAttrib(kAttribColor0, {1.0 / 255, 0, 0, 0});
}

TEST(Device, ClosedTessellationCoversEveryPixelExactlyOnce) {
    for (int bits : {2, 4, 8, 16}) {
        Profile p = Profile::gf3();
        p.raster.subpixelBits = bits;
        Device dev(p);
        dev.resize(131, 77);
        dev.clear({0, 0, 0, 0});
        setCounting(dev);
        Mesh m = jitteredGrid(29, -1.2, 1.2, 500u + uint32_t(bits));
        VertexArrays va = m.arrays();
        va.attrib[kAttribColor0] = {};
        const DrawStats st = dev.draw(va, m.idx);
        int bad = 0;
        for (int y = 0; y < 77; ++y)
            for (int x = 0; x < 131; ++x)
                if (dev.framebuffer().rgba8(x, y)[0] != 1) ++bad;
        EXPECT_EQ(bad, 0) << "bits " << bits;
        EXPECT_EQ(st.fragments, 131u * 77u);
        EXPECT_EQ(st.written, 131u * 77u);
        EXPECT_EQ(st.triangles, m.idx.size() / 3);
        EXPECT_EQ(st.tilesTouched, 3u * 2u);
    }
}

TEST(Device, NearPlaneCrossingKeepsCoverage) {
    // A plane tilted away from the camera that passes through the near plane: every pixel
    // whose ray meets the plane in front of the near plane (and inside the plane's extent) is
    // covered exactly once; pixels whose hit lies behind the near plane get nothing. Pixels
    // within 0.05 px-equivalent of the clip line are skipped.
    const int W = 96, H = 96;
    Profile p = Profile::gf3();
    Device dev(p);
    dev.resize(W, H);
    dev.clear({0, 0, 0, 0});
    setCounting(dev);
    const double zn = 1.0;
    const glm::dmat4 proj = glm::perspective(glm::radians(60.0), 1.0, zn, 100.0);
    dev.setMvp(proj);
    // Plane y = -1 + 0.5 (z + 0.5)... in eye space: points (x, y, z) with y = a + b z.
    const double a = -0.2, b = 0.4;
    Mesh m;
    const int n = 24;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = -30 + 60.0 * i / n;
            const double z = 0.5 - 40.0 * j / n;  // from behind the eye to far away
            m.pos.insert(m.pos.end(), {float(x), float(a + b * z), float(z), 1.f});
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const uint32_t v0 = uint32_t(j * (n + 1) + i);
            m.idx.insert(m.idx.end(), {v0, v0 + 1, v0 + uint32_t(n) + 2, v0, v0 + uint32_t(n) + 2,
                                       v0 + uint32_t(n) + 1});
        }
    VertexArrays va = m.arrays();
    const DrawStats st = dev.draw(va, m.idx);
    EXPECT_GT(st.trianglesClipped, st.triangles - st.clippedAway);  // some were cut in two
    const double t = std::tan(glm::radians(30.0));
    int checked = 0, bad = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            // Ray direction in eye space through the pixel centre.
            const double dx = (2 * (x + 0.5) / W - 1) * t, dy = (2 * (y + 0.5) / H - 1) * t;
            // Ray (s·dx, s·dy, −s) meets y = a + b z: s·dy = a − b s → s = a/(dy + b).
            const double den = dy + b;
            int expect = 0;
            double margin = 1e9;
            if (den != 0) {
                const double s = a / den;
                if (s > 0) {
                    const double depth = s;  // −z
                    const double xe = s * dx;
                    expect = (depth >= zn && depth <= 40 - 0.5 && std::abs(xe) < 30) ? 1 : 0;
                    // Distance in pixels to the near-clip line y_w where depth = zn.
                    const double dyNear = a / zn - b;  // dy at depth zn
                    margin = std::abs(dy - dyNear) / (2 * t) * H;
                }
            }
            if (margin < 0.05) continue;
            ++checked;
            if (dev.framebuffer().rgba8(x, y)[0] != expect) ++bad;
        }
    EXPECT_GT(checked, W * H - 2 * W);
    EXPECT_EQ(bad, 0);
}

std::shared_ptr<raster::Texture> solidTexture(raster::TexTarget target, raster::TexFormat fmt,
                                              const std::vector<float>& texel) {
    auto t = std::make_shared<raster::Texture>(target, fmt, 1, 1, 1);
    t->uploadFloat(texel);
    return t;
}

TEST(Device, TextureEnvironmentValues) {
    // Full-screen quad, primary colour (0.4, 0.6, 0.2, 0.5), 1×1 RGBA8 texture
    // (200, 100, 50, 128)/255 → every pixel gets the Table 3.22 result rounded to 8 bits.
    const float cf[4] = {0.4f, 0.6f, 0.2f, 0.5f};
    const double t[4] = {200 / 255.0, 100 / 255.0, 50 / 255.0, 128 / 255.0};
    Mesh m;
    m.pos = {-1, -1, 0, 1, 1, -1, 0, 1, 1, 1, 0, 1, -1, 1, 0, 1};
    m.tex = {0.5f, 0.5f, 0.5f, 1, 0.5f, 0.5f, 0.5f, 1, 0.5f, 0.5f, 0.5f, 1, 0.5f, 0.5f, 0.5f, 1};
    m.idx = {0, 1, 2, 0, 2, 3};
    auto q = [](double v) { return raster::encodeUnorm(v, 8); };
    // Interpolated colour is quantised to k/255 first (raster.color_bits = 8).
    double c[4];
    for (int i = 0; i < 4; ++i) c[i] = double(raster::quantizeUnorm(cf[i], 8));
    struct Case {
        TexEnvMode mode;
        double expect[4];
    } cases[] = {
        {TexEnvMode::Modulate, {c[0] * t[0], c[1] * t[1], c[2] * t[2], c[3] * t[3]}},
        {TexEnvMode::Replace, {t[0], t[1], t[2], t[3]}},
        {TexEnvMode::Decal,
         {c[0] * (1 - t[3]) + t[0] * t[3], c[1] * (1 - t[3]) + t[1] * t[3],
          c[2] * (1 - t[3]) + t[2] * t[3], c[3]}},
        {TexEnvMode::Add,
         {std::min(1.0, c[0] + t[0]), std::min(1.0, c[1] + t[1]), std::min(1.0, c[2] + t[2]),
          c[3] * t[3]}},
    };
    for (const auto& cs : cases) {
        Device dev(Profile::gf3());
        dev.resize(8, 8);
        dev.clear({0, 0, 0, 0});
        dev.bindTexture(0, solidTexture(raster::TexTarget::Tex2D, raster::TexFormat::RGBA8,
                                        {200 / 255.f, 100 / 255.f, 50 / 255.f, 128 / 255.f}));
        dev.enableTexture(0, true);
        dev.setTexEnv(0, cs.mode);
        dev.setCurrentAttrib(kAttribColor0, {cf[0], cf[1], cf[2], cf[3]});
        VertexArrays va = m.arrays();
        dev.draw(va, m.idx);
        for (int k = 0; k < 4; ++k)
            EXPECT_EQ(dev.framebuffer().rgba8(3, 5)[k], q(cs.expect[k]))
                << toString(cs.mode) << " component " << k;
    }
    // Luminance texture, MODULATE: C = Cf·L, A = Af.
    Device dev(Profile::gf3());
    dev.resize(8, 8);
    dev.bindTexture(0, solidTexture(raster::TexTarget::Tex2D, raster::TexFormat::L8, {0.5f}));
    dev.enableTexture(0, true);
    dev.setCurrentAttrib(kAttribColor0, {cf[0], cf[1], cf[2], cf[3]});
    VertexArrays va = m.arrays();
    dev.draw(va, m.idx);
    const double L = 128 / 255.0;
    EXPECT_EQ(dev.framebuffer().rgba8(1, 1)[0], q(c[0] * L));
    EXPECT_EQ(dev.framebuffer().rgba8(1, 1)[3], q(c[3]));
    // DECAL on a luminance texture is undefined in GL: rejected, never approximated.
    dev.setTexEnv(0, TexEnvMode::Decal);
    EXPECT_THROW(dev.draw(va, m.idx), UnsupportedError);
}

// A random scene: overlapping perspective triangles (some crossing the near plane), random
// colours and texcoords, blended back to front with order-dependent blending.
struct RandomScene {
    Mesh mesh;
    std::shared_ptr<raster::Texture> tex3d;
    raster::SamplerState sampler;
    raster::BlendState blend;
    bool textured = false;
    TexEnvMode env = TexEnvMode::Modulate;
};

RandomScene makeScene(uint32_t seed, bool textured, int tris) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    RandomScene s;
    s.textured = textured;
    for (int t = 0; t < tris; ++t) {
        const float cx = u(rng) * 6 - 3, cy = u(rng) * 6 - 3, cz = -(u(rng) * 10 + 0.2f);
        for (int k = 0; k < 3; ++k) {
            const float x = cx + (u(rng) - 0.5f) * 4, y = cy + (u(rng) - 0.5f) * 4,
                        z = cz + (u(rng) - 0.5f) * 3;
            s.mesh.pos.insert(s.mesh.pos.end(), {x, y, z, 1.f});
            s.mesh.col.insert(s.mesh.col.end(), {u(rng), u(rng), u(rng), u(rng)});
            const float q = 0.5f + u(rng);
            s.mesh.tex.insert(s.mesh.tex.end(), {(u(rng) * 3 - 1) * q, (u(rng) * 3 - 1) * q,
                                                 (u(rng) * 3 - 1) * q, q});
            s.mesh.idx.push_back(uint32_t(s.mesh.idx.size()));
        }
    }
    if (textured) {
        const int w = 1 + int(rng() % 9), h = 1 + int(rng() % 9), d = 1 + int(rng() % 9);
        s.tex3d = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D,
                                                    raster::TexFormat::RGBA8, w, h, d);
        std::vector<float> texels(size_t(w * h * d * 4));
        for (auto& v : texels) v = u(rng);
        s.tex3d->uploadFloat(texels);
        const raster::WrapMode wraps[] = {
            raster::WrapMode::Repeat, raster::WrapMode::Clamp, raster::WrapMode::ClampToEdge,
            raster::WrapMode::ClampToBorder, raster::WrapMode::MirroredRepeat};
        for (auto& wm : s.sampler.wrap) wm = wraps[rng() % 5];
        if (seed % 3 == 0)  // the volume-rendering case: the sampler's SSE2 edge routine
            s.sampler.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
                              raster::WrapMode::ClampToEdge};
        s.sampler.borderColor = {u(rng), u(rng), u(rng), u(rng)};
        s.env = (seed % 4 == 0) ? TexEnvMode::Replace : TexEnvMode::Modulate;
    }
    const BlendFactor factors[] = {BlendFactor::Zero,          BlendFactor::One,
                                   BlendFactor::SrcAlpha,      BlendFactor::OneMinusSrcAlpha,
                                   BlendFactor::DstColor,      BlendFactor::OneMinusDstAlpha,
                                   BlendFactor::ConstantColor, BlendFactor::SrcColor};
    const BlendEquation eqs[] = {BlendEquation::Add, BlendEquation::Subtract,
                                 BlendEquation::ReverseSubtract, BlendEquation::Min,
                                 BlendEquation::Max};
    s.blend.enabled = true;
    if (rng() % 2) {  // the common premultiplied "over" (hwformats' fast colour write)
        s.blend.srcRgb = s.blend.srcAlpha = BlendFactor::One;
        s.blend.dstRgb = s.blend.dstAlpha = BlendFactor::OneMinusSrcAlpha;
    } else {
        s.blend.srcRgb = factors[rng() % 8];
        s.blend.dstRgb = factors[rng() % 8];
        s.blend.srcAlpha = factors[rng() % 8];
        s.blend.dstAlpha = factors[rng() % 8];
        s.blend.equationRgb = eqs[rng() % 5];
        s.blend.equationAlpha = eqs[rng() % 5];
        s.blend.constant = {u(rng), u(rng), u(rng), u(rng)};
    }
    return s;
}

void drawScene(Device& dev, const RandomScene& s, int w, int h) {
    dev.resize(w, h);
    dev.clear({0.1, 0.2, 0.3, 0.4});
    dev.setMvp(glm::perspective(glm::radians(70.0), double(w) / h, 0.5, 50.0));
    dev.setBlend(s.blend);
    if (s.textured) {
        dev.bindTexture(0, s.tex3d, s.sampler);
        dev.enableTexture(0, true);
        dev.setTexEnv(0, s.env);
    }
    Mesh m = s.mesh;
    if (!s.textured) m.tex.clear();
    VertexArrays va = m.arrays();
    dev.draw(va, m.idx);
}

TEST(Device, FastPathsAreBitIdenticalToTheGenericRoutine) {
    int fastTextured = 0, fastPlain = 0, fastReplace = 0, fused = 0;
    constexpr int kRounds = 1;
    for (uint32_t seed = 1; seed <= 24 * kRounds; ++seed) {
        const bool textured = seed % 2 == 0;
        const RandomScene s = makeScene(seed, textured, 150);
        Profile p = Profile::gf3();
        std::mt19937 rng(seed * 31u);
        p.raster.subpixelBits = 1 + int(rng() % 16);
        p.tex.weightBits = 1 + int(rng() % 8);  // the trilinear fast path's domain
        Device fast(p), generic(p);
        generic.setFastPaths(false);
        drawScene(fast, s, 150, 100);
        drawScene(generic, s, 150, 100);
        EXPECT_EQ(generic.lastRoutine(), "generic");
        // The scalar fast paths and their fused SSE2 forms (RGBA8 "over" blend, subpixel bits
        // ≤ 11) are counted by the stages they fuse.
        const std::string& r = fast.lastRoutine();
        if (r == "fast:col0*tex3d_rgba8" || r == "fused:col0*tex3d_rgba8>over8") ++fastTextured;
        if (r == "fast:col0" || r == "fused:col0>over8") ++fastPlain;
        if (r == "fast:replace(tex3d_rgba8)" || r == "fused:replace(tex3d_rgba8)>over8")
            ++fastReplace;
        if (r.rfind("fused:", 0) == 0) ++fused;
        EXPECT_TRUE(fast.framebuffer() == generic.framebuffer())
            << "seed " << seed << " routine " << fast.lastRoutine();
    }
    EXPECT_EQ(fastTextured, 6 * kRounds);
    EXPECT_EQ(fastReplace, 6 * kRounds);
    EXPECT_EQ(fastPlain, 12 * kRounds);
    EXPECT_GE(fused, 8 * kRounds);
}

TEST(Device, GenericRoutineIsUsedOutsideTheFastPathDomain) {
    const RandomScene s = makeScene(7, true, 20);
    Profile p = Profile::gf3();
    p.raster.colorBits = 0;  // fast paths assume 8-bit colour quantisation
    Device dev(p);
    drawScene(dev, s, 64, 64);
    EXPECT_EQ(dev.lastRoutine(), "generic");
    Device ex(Profile::exact());
    drawScene(ex, s, 64, 64);
    EXPECT_EQ(ex.lastRoutine(), "generic");
}

raster::Framebuffer renderWithThreads(int threads, const RandomScene& s, const Profile& p) {
    setThreadCount(threads);
    tbb::task_arena arena(threads);
    Device dev(p);
    arena.execute([&] { drawScene(dev, s, 300, 200); });
    setThreadCount(0);
    return dev.framebuffer();
}

TEST(Device, FramebuffersAreBitIdenticalForOneTwoAndEightThreads) {
    for (const Profile& p : {Profile::gf3(), Profile::exact()}) {
        for (bool textured : {false, true}) {
            const RandomScene s = makeScene(textured ? 99 : 98, textured, 600);
            const raster::Framebuffer f1 = renderWithThreads(1, s, p);
            const raster::Framebuffer f2 = renderWithThreads(2, s, p);
            const raster::Framebuffer f8 = renderWithThreads(8, s, p);
            EXPECT_TRUE(f1 == f2) << p.name << " textured " << textured;
            EXPECT_TRUE(f1 == f8) << p.name << " textured " << textured;
        }
    }
}

TEST(Device, PooledScratchGivesTheSameImagesAcrossDevicesAndConcurrentDraws) {
    // Draw buffers come from a process-wide pool and keep their old contents: a draw after a
    // bigger one (more vertices, triangles and varying slots) and draws running at the same
    // time in several Devices must give exactly the images of the first, lone draws.
    const RandomScene small = makeScene(41, false, 200);
    const RandomScene big = makeScene(42, true, 900);
    const Profile p = Profile::gf3();
    auto render = [&](const RandomScene& s) {
        Device dev(p);
        drawScene(dev, s, 160, 120);
        return dev.framebuffer();
    };
    const raster::Framebuffer smallRef = render(small);
    const raster::Framebuffer bigRef = render(big);
    EXPECT_TRUE(render(small) == smallRef);
    EXPECT_FALSE(smallRef == bigRef);
    std::vector<raster::Framebuffer> got(6);
    std::vector<std::thread> threads;
    for (size_t i = 0; i < got.size(); ++i)
        threads.emplace_back([&, i] { got[i] = render(i % 2 ? big : small); });
    for (auto& t : threads) t.join();
    for (size_t i = 0; i < got.size(); ++i)
        EXPECT_TRUE(got[i] == (i % 2 ? bigRef : smallRef)) << "thread " << i;
}

TEST(Device, StatisticsCountEachStage) {
    Device dev(Profile::gf3());
    dev.resize(64, 64);
    dev.clear({0, 0, 0, 0}, 0.5);
    dev.setCullFace(raster::CullFace::Back);
    Mesh m;
    // 0: CCW front, full-screen lower-left half (covers 64·65/2 − 32 … counted below)
    // 1: CW (culled), 2: behind the far plane (clipped away), 3: degenerate.
    m.pos = {-1, -1, 0.2f, 1, 1,    -1,   0.2f, 1, -1, 1,  0.2f, 1,   // tri 0 at z = 0.2
             -1, -1, 0,    1, -1,   1,    0,    1, 1,  -1, 0,    1,   // tri 1 CW
             -1, -1, 2,    1, 1,    -1,   2,    1, -1, 1,  2,    1,   // tri 2 z > w
             0,  0,  0,    1, 0.5f, 0.5f, 0,    1, 1,  1,  0,    1};  // tri 3 collinear
    for (uint32_t i = 0; i < 12; ++i) m.idx.push_back(i);
    VertexArrays va = m.arrays();
    raster::DepthTestState ds;
    ds.enabled = true;
    ds.func = raster::CompareFunc::Less;  // window z of tri 0 = 0.6 > 0.5: all killed
    dev.setDepthTest(ds);
    DrawStats st = dev.draw(va, m.idx);
    EXPECT_EQ(st.vertices, 12u);
    EXPECT_EQ(st.triangles, 4u);
    EXPECT_EQ(st.clippedAway, 1u);
    EXPECT_EQ(st.culled, 1u);
    EXPECT_EQ(st.degenerate, 1u);
    EXPECT_EQ(st.rasterized, 1u);
    // Lower-left half of 64×64 with the diagonal x + y = 64 (pixel centres on it: top-left
    // rule gives them to this triangle iff the edge is a left/top edge; it goes down-left→
    // not owned): count centres with x + y + 1 < 64.
    uint64_t expected = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) expected += (x + y + 1 < 64) ? 1 : 0;
    EXPECT_EQ(st.fragments, expected);
    EXPECT_EQ(st.killedDepth, expected);
    EXPECT_EQ(st.written, 0u);
    ds.func = raster::CompareFunc::Greater;
    dev.setDepthTest(ds);
    raster::AlphaTestState as;
    as.enabled = true;
    as.func = raster::CompareFunc::Greater;
    as.ref = 0.5f;
    dev.setAlphaTest(as);
    dev.setCurrentAttrib(kAttribColor0, {1, 1, 1, 0.25});
    st = dev.draw(va, m.idx);
    EXPECT_EQ(st.killedAlpha, expected);
    EXPECT_EQ(st.killedDepth, 0u);
    std::printf("%s\n", st.str().c_str());
}

TEST(Device, BadInputIsALocatedError) {
    Device dev(Profile::gf3());
    Mesh m;
    m.pos = {0, 0, 0, 1, 1, 0, 0, 1, 0, 1, 0, 1};
    m.idx = {0, 1, 2};
    VertexArrays va = m.arrays();
    EXPECT_THROW(dev.draw(va, m.idx), InputError);  // no framebuffer yet
    dev.resize(16, 16);
    const std::vector<uint32_t> bad = {0, 1, 7};
    try {
        dev.draw(va, bad);
        ADD_FAILURE() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("index 7 at position 2"), std::string::npos)
            << e.what();
    }
    const std::vector<uint32_t> two = {0, 1};
    EXPECT_THROW(dev.draw(va, two), InputError);
    va.attrib[kAttribColor0] = VertexArrays::Attrib{m.pos.data(), nullptr, 5, 0};
    EXPECT_THROW(dev.draw(va, m.idx), InputError);
    EXPECT_THROW(dev.bindTexture(8, nullptr), InputError);
    EXPECT_THROW(dev.setViewport(0, 0, 0, 4), InputError);
}

TEST(Device, RoutineCacheKeysIgnoreUniforms) {
    Device dev(Profile::gf3());
    dev.resize(16, 16);
    Mesh m;
    m.pos = {-1, -1, 0, 1, 1, -1, 0, 1, 0, 1, 0, 1};
    m.idx = {0, 1, 2};
    VertexArrays va = m.arrays();
    raster::BlendState b;
    b.enabled = true;
    b.srcRgb = BlendFactor::ConstantColor;
    b.constant = {0.1f, 0.2f, 0.3f, 0.4f};
    dev.setBlend(b);
    dev.draw(va, m.idx);
    b.constant = {0.9f, 0.8f, 0.7f, 0.6f};  // a uniform: same key
    dev.setBlend(b);
    dev.draw(va, m.idx);
    EXPECT_EQ(dev.counters().routineLookups, 2u);
    EXPECT_EQ(dev.counters().routineMisses, 1u);
    b.srcRgb = BlendFactor::One;  // code changes: new key
    dev.setBlend(b);
    dev.draw(va, m.idx);
    EXPECT_EQ(dev.counters().routineMisses, 2u);
}

// Custom stages through the interfaces: a vertex stage that writes HPOS from v[0] and TEX3
// from v[0].xy, and a fragment stage that outputs TEX3 as colour and kills odd columns.
class TestVertexStage final : public VertexStage {
  public:
    const char* name() const override { return "test vs"; }
    uint16_t outputsWritten() const override { return (1u << kOutHpos) | (1u << (kOutTex0 + 3)); }
    void run(const VertexStageInput& in, const VertexStageOutput& out) const override {
        for (size_t i = 0; i < in.count; ++i) {
            for (int c = 0; c < 4; ++c)
                if (out.out[kOutHpos][size_t(c)])
                    out.out[kOutHpos][size_t(c)][i] = in.attrib[0][size_t(c)][i];
            auto& t = out.out[kOutTex0 + 3];
            if (t[0]) t[0][i] = in.attrib[0][0][i] * 0.5 + 0.5;
            if (t[1]) t[1][i] = in.attrib[0][1][i] * 0.5 + 0.5;
        }
    }
};

// A test fragment stage written once as a template runT(quads, results) for both reals.
template <class Derived>
class QuadFnStage : public FragmentStage {
  public:
    void run(std::span<const FragmentQuad<float>> q, const TextureAccess<float>&,
             std::span<FragmentResult<float>> r) const override {
        static_cast<const Derived*>(this)->runT(q, r);
    }
    void run(std::span<const FragmentQuad<double>> q, const TextureAccess<double>&,
             std::span<FragmentResult<double>> r) const override {
        static_cast<const Derived*>(this)->runT(q, r);
    }
};

class TestFragmentStage final : public QuadFnStage<TestFragmentStage> {
  public:
    const char* name() const override { return "test fs"; }
    VaryingSpec inputs() const override {
        VaryingSpec s;
        s.groups = varyingBit(Varying::Tex3);
        s.linear = varyingBit(Varying::Tex3);
        return s;
    }
    template <class Real>
    void runT(std::span<const FragmentQuad<Real>> q, std::span<FragmentResult<Real>> r) const {
        for (size_t i = 0; i < q.size(); ++i) {
            r[i].kill = 0xA;  // lanes 1 and 3: odd x
            for (int k = 0; k < 4; ++k) {
                r[i].color.r[k] = q[i].v[int(Varying::Tex3)][0][k];
                r[i].color.g[k] = q[i].v[int(Varying::Tex3)][1][k];
                r[i].color.b[k] = q[i].pos[0][k] / 16;
                r[i].color.a[k] = Real(1);
            }
        }
    }
};

TEST(Device, CustomStagesPlugIntoTheDrawLoop) {
    Device dev(Profile::gf3());
    dev.resize(16, 16);
    dev.clear({0, 0, 0, 0});
    dev.setVertexStage(std::make_shared<TestVertexStage>());
    dev.setFragmentStage(std::make_shared<TestFragmentStage>());
    Mesh m;
    m.pos = {-1, -1, 0, 1, 1, -1, 0, 1, 1, 1, 0, 1, -1, 1, 0, 1};
    m.idx = {0, 1, 2, 0, 2, 3};
    VertexArrays va = m.arrays();
    const DrawStats st = dev.draw(va, m.idx);
    EXPECT_EQ(st.fragments, 256u);
    EXPECT_EQ(st.killedStage, 128u);
    EXPECT_EQ(dev.lastRoutine(), "generic");
    // Pixel (4, 10): linear TEX3 = window position / 16 → (4.5/16, 10.5/16).
    EXPECT_EQ(dev.framebuffer().rgba8(4, 10)[0], raster::encodeUnorm(4.5 / 16, 8));
    EXPECT_EQ(dev.framebuffer().rgba8(4, 10)[1], raster::encodeUnorm(10.5 / 16, 8));
    EXPECT_EQ(dev.framebuffer().rgba8(4, 10)[2], raster::encodeUnorm(4.5 / 16, 8));
    EXPECT_EQ(dev.framebuffer().rgba8(5, 10)[3], 0);  // killed
}

// A fragment stage reading COL0, projective TEX0 and screen-linear TEX1 that outputs colours
// partly outside [0, 1] (and NaN in some lanes) and kills some lanes: the programmable path's
// colour write under the RGBA8 "over" blend (SSE2 writeOver8Quad with fast paths on) must
// equal the generic write.
class MixFragmentStage final : public QuadFnStage<MixFragmentStage> {
  public:
    const char* name() const override { return "mix fs"; }
    VaryingSpec inputs() const override {
        VaryingSpec s;
        s.groups =
            varyingBit(Varying::Col0) | varyingBit(Varying::Tex0) | varyingBit(Varying::Tex1);
        s.linear = varyingBit(Varying::Tex1);
        s.projective = varyingBit(Varying::Tex0);
        return s;
    }
    template <class Real>
    void runT(std::span<const FragmentQuad<Real>> q, std::span<FragmentResult<Real>> r) const {
        for (size_t i = 0; i < q.size(); ++i) {
            const auto& v = q[i].v;
            r[i].kill = (q[i].x / 2 + q[i].y / 2) % 5 == 0 ? 0x6u : 0u;
            for (int k = 0; k < 4; ++k) {
                const Real s = v[int(Varying::Tex0)][0][k], t = v[int(Varying::Tex0)][1][k];
                r[i].color.r[k] = v[int(Varying::Col0)][0][k] * Real(1.5) - t;
                r[i].color.g[k] = s * v[int(Varying::Col0)][1][k];
                r[i].color.b[k] = (q[i].x + k) % 7 == 0 ? std::numeric_limits<Real>::quiet_NaN()
                                                        : Real(1) - s * t;
                r[i].color.a[k] = v[int(Varying::Col0)][3][k] + v[int(Varying::Tex1)][0][k];
            }
        }
    }
};

// A setter marks the state dirty and the next draw derives it again (a new routine when the
// key changes, a cache hit when it returns to a known one); draws with unchanged state reuse
// the derived routine without a look-up.
TEST(Device, StateChangesReDeriveAndUnchangedStateReusesTheRoutine) {
    Device dev(Profile::gf3());
    dev.resize(16, 16);
    Mesh m;
    m.pos = {-1, -1, 0, 1, 1, -1, 0, 1, 1, 1, 0, 1, -1, 1, 0, 1};
    m.idx = {0, 1, 2, 0, 2, 3};
    VertexArrays va = m.arrays();
    DrawStats st = dev.draw(va, m.idx);
    EXPECT_EQ(dev.lastRoutine(), "fast:col0");
    EXPECT_EQ(st.fragments, 256u);
    EXPECT_EQ(dev.counters().derivations, 1u);
    EXPECT_EQ(dev.counters().routineLookups, 1u);
    st = dev.draw(va, m.idx);  // unchanged: no derivation, no look-up
    EXPECT_EQ(dev.lastRoutine(), "fast:col0");
    EXPECT_EQ(st.written, 256u);
    EXPECT_EQ(dev.counters().derivations, 1u);
    EXPECT_EQ(dev.counters().routineLookups, 1u);

    raster::BlendState over;
    over.enabled = true;
    over.srcRgb = over.srcAlpha = BlendFactor::One;
    over.dstRgb = over.dstAlpha = BlendFactor::OneMinusSrcAlpha;
    dev.setBlend(over);
    dev.draw(va, m.idx);
    EXPECT_EQ(dev.lastRoutine(), "fused:col0>over8");
    EXPECT_EQ(dev.counters().derivations, 2u);
    EXPECT_EQ(dev.counters().routineMisses, 2u);

    dev.setFragmentStage(std::make_shared<TestFragmentStage>());
    st = dev.draw(va, m.idx);
    EXPECT_EQ(dev.lastRoutine(), "generic");
    EXPECT_EQ(st.killedStage, 128u);
    dev.setFragmentStage(nullptr);  // back to a cached key
    st = dev.draw(va, m.idx);
    EXPECT_EQ(dev.lastRoutine(), "fused:col0>over8");
    EXPECT_EQ(st.killedStage, 0u);
    EXPECT_EQ(dev.counters().derivations, 4u);
    EXPECT_EQ(dev.counters().routineLookups, 4u);
    EXPECT_EQ(dev.counters().routineMisses, 3u);

    // A vertex-side change re-derives the vertex stage only: the same routine, no look-up.
    dev.setMvp(glm::dmat4(glm::dvec4(0.5, 0, 0, 0), glm::dvec4(0, 0.5, 0, 0),
                          glm::dvec4(0, 0, 1, 0), glm::dvec4(0, 0, 0, 1)));
    st = dev.draw(va, m.idx);
    EXPECT_EQ(st.fragments, 64u);
    EXPECT_EQ(dev.lastRoutine(), "fused:col0>over8");
    EXPECT_EQ(dev.counters().derivations, 5u);
    EXPECT_EQ(dev.counters().routineLookups, 4u);
    // Without fast paths: the generic routine, chosen without the cache.
    dev.setFastPaths(false);
    dev.draw(va, m.idx);
    EXPECT_EQ(dev.lastRoutine(), "generic");
    EXPECT_EQ(dev.counters().derivations, 6u);
    EXPECT_EQ(dev.counters().routineLookups, 4u);
}

TEST(Device, ProgrammableOverBlendWriteEqualsTheGenericWrite) {
    for (uint32_t seed = 60; seed < 66; ++seed) {
        RandomScene s = makeScene(seed, true, 300);
        s.blend = raster::BlendState{};
        s.blend.enabled = true;
        s.blend.srcRgb = s.blend.srcAlpha = BlendFactor::One;
        s.blend.dstRgb = s.blend.dstAlpha = BlendFactor::OneMinusSrcAlpha;
        Profile p = Profile::gf3();
        p.raster.subpixelBits = 4 + int(seed % 9);
        Device fast(p), generic(p);
        generic.setFastPaths(false);
        for (Device* d : {&fast, &generic}) {
            d->setFragmentStage(std::make_shared<MixFragmentStage>());
            d->setCurrentAttrib(kAttribTex0 + 1, {0.25, 0.5, 0, 1});
        }
        drawScene(fast, s, 170, 90);
        drawScene(generic, s, 170, 90);
        EXPECT_TRUE(fast.framebuffer() == generic.framebuffer()) << "seed " << seed;
        // drawScene clears to (0.1, 0.2, 0.3, 0.4); count the pixels the draw changed.
        const uint8_t clear[4] = {
            uint8_t(raster::encodeUnorm(0.1, 8)), uint8_t(raster::encodeUnorm(0.2, 8)),
            uint8_t(raster::encodeUnorm(0.3, 8)), uint8_t(raster::encodeUnorm(0.4, 8))};
        int touched = 0;
        for (int y = 0; y < 90; ++y)
            for (int x = 0; x < 170; ++x)
                if (std::memcmp(fast.framebuffer().rgba8(x, y), clear, 4) != 0) ++touched;
        EXPECT_GT(touched, 1000) << "seed " << seed;
    }
}

// An ARB fragment program whose lanes are independent (min filter = mag filter) runs on the
// covered fragments only, packed across quads and triangles ("generic:compact"); with
// min ≠ mag the LOD reads the quad's other lanes and the device keeps whole quads. Either way
// the pixels (colour and depth, under order-dependent blending, KIL, alpha and depth tests,
// with and without result.depth) equal the generic routine's.
TEST(Device, CompactedProgramLanesEqualTheGenericRoutine) {
    const char* kBody =
        "TEMP a, b;\n"
        "TXP a, fragment.texcoord[0], texture[0], 3D;\n"
        "MAD b, fragment.position, 0.01, -0.5;\n"
        "SUB b.w, fragment.color.x, 0.2;\n"
        "KIL b.wwww;\n"
        "MUL b.xyz, a, fragment.color;\n"
        "MAD result.color, b, 1.5, -0.1;\n"
        "MOV result.color.w, a.w;\n";
    int compacted = 0;
    for (uint32_t seed = 80; seed < 92; ++seed) {
        RandomScene s = makeScene(seed, true, 250);
        const bool sameFilters = seed % 3 != 0;
        s.sampler.minFilter = sameFilters ? raster::TexFilter::Linear : raster::TexFilter::Nearest;
        s.sampler.magFilter = raster::TexFilter::Linear;
        const bool writesDepth = seed % 2 == 0;
        const std::string src = std::string("!!ARBfp1.0\n") + kBody +
                                (writesDepth ? "MUL result.depth.z, a.x, 0.9;\n" : "") + "END\n";
        Profile p = Profile::nv3x();
        p.raster.subpixelBits = 4 + int(seed % 9);
        Device fast(p), generic(p);
        generic.setFastPaths(false);
        for (Device* d : {&fast, &generic}) {
            d->setFragmentStage(std::make_shared<FragmentProgramStage>(
                FragmentProgram::assemble(src), FpEnvironment{}, p.fp));
            if (seed % 4 < 2) d->setDepthTest({true, raster::CompareFunc::Less, true});
            if (seed % 5 < 2) d->setAlphaTest({true, raster::CompareFunc::Greater, 0.3f});
        }
        drawScene(fast, s, 170, 90);
        drawScene(generic, s, 170, 90);
        EXPECT_EQ(generic.lastRoutine(), "generic");
        EXPECT_EQ(fast.lastRoutine(), sameFilters ? "generic:compact" : "generic")
            << "seed " << seed;
        compacted += fast.lastRoutine() == "generic:compact";
        EXPECT_TRUE(fast.framebuffer() == generic.framebuffer()) << "seed " << seed;
    }
    EXPECT_EQ(compacted, 8);
}

// A custom stage that declares its lanes independent but does not override runLanes: the
// device packs covered fragments and the default FragmentStage::runLanes regroups them into
// quads for run(); the pixels equal the generic routine's.
class LaneFragmentStage final : public QuadFnStage<LaneFragmentStage> {
  public:
    const char* name() const override { return "lane fs"; }
    VaryingSpec inputs() const override {
        VaryingSpec s;
        s.groups = varyingBit(Varying::Col0) | varyingBit(Varying::Tex0);
        s.projective = varyingBit(Varying::Tex0);
        return s;
    }
    bool lanesIndependent(const TextureAccess<float>&) const override { return true; }
    bool lanesIndependent(const TextureAccess<double>&) const override { return true; }
    template <class Real>
    void runT(std::span<const FragmentQuad<Real>> q, std::span<FragmentResult<Real>> r) const {
        for (size_t i = 0; i < q.size(); ++i) {
            const auto& v = q[i].v;
            r[i].kill = 0;
            for (int k = 0; k < 4; ++k) {
                const Real s = v[int(Varying::Tex0)][0][k], t = v[int(Varying::Tex0)][1][k];
                if (s * t < Real(0.05)) r[i].kill |= 1u << k;
                r[i].color.r[k] = v[int(Varying::Col0)][0][k] * s;
                r[i].color.g[k] = q[i].pos[0][k] / Real(170);
                r[i].color.b[k] = q[i].pos[2][k];
                r[i].color.a[k] = v[int(Varying::Col0)][3][k];
            }
        }
    }
};

TEST(Device, DefaultRunLanesEqualsTheGenericRoutine) {
    for (uint32_t seed = 100; seed < 106; ++seed) {
        RandomScene s = makeScene(seed, false, 250);
        Profile p = Profile::gf3();
        p.raster.subpixelBits = 4 + int(seed % 9);
        Device fast(p), generic(p);
        generic.setFastPaths(false);
        for (Device* d : {&fast, &generic}) {
            d->setFragmentStage(std::make_shared<LaneFragmentStage>());
            if (seed % 2) d->setDepthTest({true, raster::CompareFunc::Less, true});
        }
        drawScene(fast, s, 170, 90);
        drawScene(generic, s, 170, 90);
        EXPECT_EQ(fast.lastRoutine(), "generic:compact");
        EXPECT_TRUE(fast.framebuffer() == generic.framebuffer()) << "seed " << seed;
    }
}

TEST(Device, EdgeCasesNeverCrash) {
    Device dev(Profile::gf3());
    dev.resize(32, 32);
    dev.clear({0, 0, 0, 0});
    Mesh m;
    const float nan = std::nanf("");
    m.pos = {-1e6f, -1e6f, 0, 1, 1e6f, -1e6f, 0, 1, 0, 1e6f, 0, 1,   // huge: covers all
             nan,   0,     0, 1, 1,    0,     0, 1, 0, 1,    0, 1,   // NaN: invalid
             0,     0,     0, 0, 0,    0,     0, 0, 0, 0,    0, 0};  // w = 0 everywhere
    for (uint32_t i = 0; i < 9; ++i) m.idx.push_back(i);
    VertexArrays va = m.arrays();
    DrawStats st = dev.draw(va, m.idx);
    EXPECT_EQ(st.invalid, 1u);
    EXPECT_EQ(st.fragments, 32u * 32u);
    EXPECT_EQ(dev.framebuffer().rgba8(31, 31)[0], 255);  // default colour (1,1,1,1)
    st = dev.draw(va, std::span<const uint32_t>());
    EXPECT_EQ(st.triangles, 0u);
    EXPECT_EQ(st.fragments, 0u);
}

TEST(Device, ViewportOffsetAndScissorLimitFragments) {
    Device dev(Profile::gf3());
    dev.resize(40, 30);
    dev.clear({0, 0, 0, 0});
    dev.setViewport(10, 5, 20, 10);
    Mesh m;
    m.pos = {-1, -1, 0, 1, 1, -1, 0, 1, 1, 1, 0, 1, -1, 1, 0, 1};
    m.idx = {0, 1, 2, 0, 2, 3};
    VertexArrays va = m.arrays();
    DrawStats st = dev.draw(va, m.idx);
    EXPECT_EQ(st.fragments, 200u);
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            const bool in = x >= 10 && x < 30 && y >= 5 && y < 15;
            EXPECT_EQ(dev.framebuffer().rgba8(x, y)[0], in ? 255 : 0) << x << "," << y;
        }
    dev.setScissor(raster::Rect{0, 0, 15, 40});
    st = dev.draw(va, m.idx);
    EXPECT_EQ(st.fragments, 50u);
}

TEST(Device, DepthTestKeepsTheNearestInAnyOrder) {
    for (bool nearFirst : {false, true}) {
        Device dev(Profile::gf3());
        dev.resize(16, 16);
        dev.clear({0, 0, 0, 0}, 1.0);
        raster::DepthTestState ds;
        ds.enabled = true;
        ds.func = raster::CompareFunc::Less;
        dev.setDepthTest(ds);
        Mesh m;
        m.pos = {-1, -1, 0.5f,  1, 1, -1, 0.5f,  1, 0, 1, 0.5f,  1,   // far, red
                 -1, -1, -0.5f, 1, 1, -1, -0.5f, 1, 0, 1, -0.5f, 1};  // near, green
        m.col = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1, 0, 1};
        m.idx = nearFirst ? std::vector<uint32_t>{3, 4, 5, 0, 1, 2}
                          : std::vector<uint32_t>{0, 1, 2, 3, 4, 5};
        VertexArrays va = m.arrays();
        const DrawStats st = dev.draw(va, m.idx);
        EXPECT_EQ(dev.framebuffer().rgba8(8, 4)[1], 255) << nearFirst;
        EXPECT_EQ(dev.framebuffer().rgba8(8, 4)[0], 0) << nearFirst;
        EXPECT_EQ(st.killedDepth, nearFirst ? st.fragments / 2 : 0u);
        // Depth stored: window z of the near triangle = 0.25 in 24-bit fixed point.
        EXPECT_EQ(*dev.framebuffer().depth24(8, 4), raster::encodeDepth24(0.25));
    }
}

TEST(Device, FloatFramebufferBlendingFollowsTheProfile) {
    Mesh m;
    m.pos = {-1, -1, 0, 1, 1, -1, 0, 1, 0, 1, 0, 1};
    m.idx = {0, 1, 2};
    raster::BlendState b;
    b.enabled = true;
    b.srcRgb = b.srcAlpha = BlendFactor::One;
    b.dstRgb = b.dstAlpha = BlendFactor::One;
    Profile p40 = Profile::nv40();
    p40.fb.color = raster::ColorFormat::RGBA16F;
    Device dev(p40);
    dev.resize(8, 8);
    dev.clear({0.75, 0, 0, 0});
    dev.setBlend(b);
    dev.setCurrentAttrib(kAttribColor0, {0.75, 0, 0, 1});
    VertexArrays va = m.arrays();
    dev.draw(va, m.idx);
    // fp16 blending in binary32, unclamped; the source colour was quantised to k/255 by the
    // interpolator (raster.color_bits = 8): 0.75 → 191/255.
    const float src = raster::quantizeUnorm(0.75f, 8);
    EXPECT_EQ(dev.framebuffer().colorAt(4, 2)[0], double(raster::quantizeHalf(0.75f + src)));
    EXPECT_GT(dev.framebuffer().colorAt(4, 2)[0], 1.0);
    Profile p3 = Profile::nv3x();
    p3.fb.color = raster::ColorFormat::RGBA16F;
    Device dev3(p3);
    dev3.resize(8, 8);
    dev3.setBlend(b);
    EXPECT_THROW(dev3.draw(va, m.idx), UnsupportedError);  // NV_float_buffer: no blending
}

TEST(Device, ExactProfileInterpolatesColourByTheGlFormula) {
    // End to end on `exact` (binary64 transform, 16 sub-pixel bits, binary64 interpolation,
    // RGBA64F buffer, no blending): each pixel holds eq. 3.6 of its centre. Independent model:
    // project the vertices in binary64, barycentrics of the centre, perspective-correct mix.
    const int W = 64, H = 48;
    Device dev(Profile::exact());
    dev.resize(W, H);
    dev.clear({0, 0, 0, 0});
    const glm::dmat4 mvp = glm::perspective(glm::radians(50.0), double(W) / H, 0.3, 30.0);
    dev.setMvp(mvp);
    Mesh m;
    const double P[3][3] = {{-2.0, -1.5, -2.5}, {3.0, -1.0, -9.0}, {-0.5, 2.5, -4.0}};
    const double C[3][4] = {{1, 0, 0.25, 1}, {0, 1, 0.5, 0.5}, {0.2, 0.3, 1, 0}};
    std::vector<double> pos, col;
    for (int i = 0; i < 3; ++i) {
        pos.insert(pos.end(), {P[i][0], P[i][1], P[i][2], 1.0});
        col.insert(col.end(), {C[i][0], C[i][1], C[i][2], C[i][3]});
    }
    VertexArrays va;
    va.count = 3;
    va.set(kAttribPosition, pos.data(), 4);
    va.set(kAttribColor0, col.data(), 4);
    const std::vector<uint32_t> idx = {0, 1, 2};
    const DrawStats st = dev.draw(va, idx);
    double wx[3], wy[3], w[3];
    for (int i = 0; i < 3; ++i) {
        const glm::dvec4 c = mvp * glm::dvec4(P[i][0], P[i][1], P[i][2], 1.0);
        wx[i] = (c.x / c.w + 1) * 0.5 * W;
        wy[i] = (c.y / c.w + 1) * 0.5 * H;
        w[i] = c.w;
    }
    auto cross = [](double ax, double ay, double bx, double by, double cx, double cy) {
        return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    };
    const double A = cross(wx[0], wy[0], wx[1], wy[1], wx[2], wy[2]);
    double maxErr = 0;
    uint64_t covered = 0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double px = x + 0.5, py = y + 0.5;
            const double l[3] = {cross(wx[1], wy[1], wx[2], wy[2], px, py) / A,
                                 cross(wx[2], wy[2], wx[0], wy[0], px, py) / A,
                                 cross(wx[0], wy[0], wx[1], wy[1], px, py) / A};
            const double minL = std::min({l[0], l[1], l[2]});
            const auto got = dev.framebuffer().colorAt(x, y);
            if (minL < -1e-3) {
                EXPECT_EQ(got[3], 0.0) << x << "," << y;  // clearly outside: untouched
                continue;
            }
            if (minL < 1e-3) continue;  // near an edge: coverage is the snapped one
            ++covered;
            const double den = l[0] / w[0] + l[1] / w[1] + l[2] / w[2];
            for (int c = 0; c < 4; ++c) {
                const double f =
                    (l[0] * C[0][c] / w[0] + l[1] * C[1][c] / w[1] + l[2] * C[2][c] / w[2]) / den;
                maxErr = std::max(maxErr, std::abs(got[size_t(c)] - f));
            }
        }
    EXPECT_GT(covered, 300u);
    EXPECT_LE(covered, st.fragments);
    // 16 sub-pixel bits move vertices by ≤ 2^-17 px; with colour gradients of ~0.03/px the
    // snapped attribute differs by ≲ 3e-7 (measured 2.6e-7); binary32 would be ~1e-7 + snap.
    EXPECT_LT(maxErr, 1e-6);
    std::printf("exact profile: max |colour - GL eq. 3.6| = %.3g over %llu pixels\n", maxErr,
                static_cast<unsigned long long>(covered));
}

}  // namespace
}  // namespace tetrast::pipeline
