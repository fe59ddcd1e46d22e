// Texture units (raster/texture.h): the cases of docs/pipeline.md §5, every format's
// decode and base-format expansion, state validation, and a random-differential test of
// trilinear filtering against an independent long-double model with the same weight
// quantisation, plus the RGBA8 trilinear fast path against the generic routine.
#include "raster/texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "core/error.h"

namespace tetrast::raster {
namespace {

constexpr uint64_t kSeed = 777001;

SamplerState samplerState(TexFilter f, WrapMode w, std::array<float, 4> border = {0, 0, 0, 0}) {
    SamplerState s;
    s.minFilter = s.magFilter = f;
    s.wrap = {w, w, w};
    s.borderColor = border;
    return s;
}

// 1D RGBA8 texture with texel i = (codes[i], codes[i], codes[i], codes[i]).
Texture ramp1D(const std::vector<uint8_t>& codes) {
    Texture t(TexTarget::Tex1D, TexFormat::RGBA8, static_cast<int>(codes.size()));
    std::vector<uint8_t> raw;
    for (uint8_t c : codes) raw.insert(raw.end(), {c, c, c, c});
    t.uploadRaw(raw);
    return t;
}

template <typename T>
T sample1(const Texture& tex, const SamplerState& st, const TextureKnobs& k, T s, bool linear) {
    const SamplerParams p = deriveSampler(tex, st, k);
    return sampleGeneric<T>(p, tex, s, T(0), T(0), linear)[0];
}

// Knob sets every exact-value test runs under: quantised (gf3-like), exact weights with an
// 8-bit result grid, and fully exact (no result grid: compared within a few ulp).
std::vector<TextureKnobs> knobSets() {
    TextureKnobs q;  // weightBits 8, resultBits 8
    TextureKnobs e8;
    e8.weightBits = 0;
    TextureKnobs e;
    e.weightBits = 0;
    e.resultBits8 = 0;
    e.resultBits16 = 0;
    return {q, e8, e};
}

// `got` is the 8-bit code `code` (bit-exact on a result grid, else within rounding).
#define EXPECT_TEXEL(k, got, code)                                           \
    do {                                                                     \
        if ((k).resultBits8 == 0) {                                          \
            EXPECT_NEAR(static_cast<double>(got), (code) / 255.0, 1e-6);     \
        } else {                                                             \
            EXPECT_EQ(static_cast<double>(got),                              \
                      static_cast<double>(static_cast<decltype(got)>(code) / \
                                          static_cast<decltype(got)>(255))); \
        }                                                                    \
    } while (0)

// §5.3 test 1.
TEST(Texture, Linear1DTexelCentreAndMidpoint) {
    const Texture tex = ramp1D({0, 10, 20, 40});
    const auto st = samplerState(TexFilter::Linear, WrapMode::ClampToEdge);
    for (const auto& k : knobSets()) {
        EXPECT_EQ(sample1<float>(tex, st, k, 0.375f, true), 10.f / 255.f);  // α = 0 exactly
        EXPECT_EQ(sample1<double>(tex, st, k, 0.375, true), 10.0 / 255.0);
        EXPECT_TEXEL(k, sample1<float>(tex, st, k, 0.5f, true), 15);
        EXPECT_TEXEL(k, sample1<double>(tex, st, k, 0.5, true), 15);
    }
}

// §5.3 test 2.
TEST(Texture, ClampVersusClampToEdgeVersusBorder) {
    const Texture tex = ramp1D({100, 10, 20, 40});
    const std::array<float, 4> border = {60.f / 255.f, 60.f / 255.f, 60.f / 255.f, 60.f / 255.f};
    for (const auto& k : knobSets()) {
        const auto clamp = samplerState(TexFilter::Linear, WrapMode::Clamp, border);
        const auto edge = samplerState(TexFilter::Linear, WrapMode::ClampToEdge, border);
        const auto cborder = samplerState(TexFilter::Linear, WrapMode::ClampToBorder, border);
        EXPECT_TEXEL(k, sample1<float>(tex, clamp, k, 0.f, true), 80);  // ½·100 + ½·60
        EXPECT_EQ(sample1<float>(tex, edge, k, 0.f, true), 100.f / 255.f);
        EXPECT_EQ(sample1<float>(tex, cborder, k, -1.f, true), 60.f / 255.f);
        EXPECT_EQ(sample1<float>(tex, cborder, k, 2.f, true), 60.f / 255.f);
        EXPECT_EQ(sample1<float>(tex, cborder, k, -1.f, false), 60.f / 255.f);
        EXPECT_EQ(sample1<float>(tex, clamp, k, -1.f, false), 100.f / 255.f);  // NEAREST clamps
    }
}

// §5.3 test 3.
TEST(Texture, RepeatAndMirroredRepeat) {
    const Texture tex = ramp1D({0, 10, 20, 40});
    for (const auto& k : knobSets()) {
        for (bool linear : {false, true}) {
            for (float s : {0.75f, 0.8125f, 0.5625f}) {  // few bits: s − 1, s + 3 exact
                const auto rep =
                    samplerState(linear ? TexFilter::Linear : TexFilter::Nearest, WrapMode::Repeat);
                EXPECT_EQ(sample1<float>(tex, rep, k, s - 1.f, linear),
                          sample1<float>(tex, rep, k, s, linear));
                EXPECT_EQ(sample1<float>(tex, rep, k, s + 3.f, linear),
                          sample1<float>(tex, rep, k, s, linear));
            }
            const auto mir = samplerState(linear ? TexFilter::Linear : TexFilter::Nearest,
                                          WrapMode::MirroredRepeat);
            EXPECT_EQ(sample1<float>(tex, mir, k, 1.25f, linear),
                      sample1<float>(tex, mir, k, 0.75f, linear));
            EXPECT_EQ(sample1<float>(tex, mir, k, -0.25f, linear),
                      sample1<float>(tex, mir, k, 0.25f, linear));
        }
        // REPEAT wraps the LINEAR taps: s = 0 mixes the last and first texel.
        const auto rep = samplerState(TexFilter::Linear, WrapMode::Repeat);
        EXPECT_TEXEL(k, sample1<float>(tex, rep, k, 0.f, true), 20);  // (40 + 0)/2
        // REPEAT at s = −0.25 ≡ 0.75 → texel 3 centre is 0.875; 0.75 is between 2 and 3.
        EXPECT_TEXEL(k, sample1<float>(tex, rep, k, -0.25f, true), 30);
    }
}

// §5.3 test 4.
TEST(Texture, NearestAtOneWithClampPicksLastTexel) {
    const Texture tex = ramp1D({0, 10, 20, 40});
    for (WrapMode w : {WrapMode::Clamp, WrapMode::ClampToEdge}) {
        const auto st = samplerState(TexFilter::Nearest, w);
        EXPECT_EQ(sample1<float>(tex, st, {}, 1.f, false), 40.f / 255.f);
        EXPECT_EQ(sample1<float>(tex, st, {}, 0.f, false), 0.f);
        EXPECT_EQ(sample1<float>(tex, st, {}, 0.49f, false), 10.f / 255.f);
        EXPECT_EQ(sample1<float>(tex, st, {}, 0.5f, false), 20.f / 255.f);
    }
    // REPEAT at exactly 1.0 wraps to texel 0.
    EXPECT_EQ(
        sample1<float>(tex, samplerState(TexFilter::Nearest, WrapMode::Repeat), {}, 1.f, false),
        0.f);
}

// §5.3 test 5.
TEST(Texture, Trilinear3DCellCentreAndCubeCentre) {
    Texture tex(TexTarget::Tex3D, TexFormat::RGBA8, 2, 2, 2);
    std::vector<uint8_t> raw;
    const uint8_t vals[8] = {0, 16, 32, 48, 64, 80, 96, 112};  // mean 56
    for (uint8_t v : vals) raw.insert(raw.end(), {v, static_cast<uint8_t>(255 - v), v, 255});
    tex.uploadRaw(raw);
    const auto st = samplerState(TexFilter::Linear, WrapMode::ClampToEdge);
    for (const auto& k : knobSets()) {
        const SamplerParams p = deriveSampler(tex, st, k);
        for (int z = 0; z < 2; ++z)
            for (int y = 0; y < 2; ++y)
                for (int x = 0; x < 2; ++x) {
                    const auto v =
                        sampleGeneric<float>(p, tex, 0.25f + 0.5f * static_cast<float>(x),
                                             0.25f + 0.5f * static_cast<float>(y),
                                             0.25f + 0.5f * static_cast<float>(z), true);
                    EXPECT_EQ(v[0], static_cast<float>(vals[4 * z + 2 * y + x]) / 255.f);
                    EXPECT_EQ(v[3], 1.f);
                }
        const auto c = sampleGeneric<double>(p, tex, 0.5, 0.5, 0.5, true);
        EXPECT_TEXEL(k, c[0], 56);
        EXPECT_TEXEL(k, c[1], 199);
    }
}

// §5.3 test 6 and each format's decode + base-format expansion for both consumers.
TEST(Texture, FormatDecodeAndExpansion) {
    struct Case {
        TexFormat f;
        std::vector<float> upload;  // one texel
        std::array<double, 4> combiner, shader;
    };
    const double k128 = 128.0 / 255.0, k64 = 64.0 / 255.0;
    const std::vector<Case> cases = {
        {TexFormat::RGBA8,
         {static_cast<float>(k128), 0.f, 1.f, static_cast<float>(k64)},
         {k128, 0, 1, k64},
         {k128, 0, 1, k64}},
        {TexFormat::LA8,
         {static_cast<float>(k128), static_cast<float>(k64)},
         {k128, k128, k128, k64},
         {k128, k128, k128, k64}},
        {TexFormat::L8, {static_cast<float>(k128)}, {k128, k128, k128, 1}, {k128, k128, k128, 1}},
        {TexFormat::A8, {static_cast<float>(k64)}, {0, 0, 0, k64}, {1, 1, 1, k64}},
        {TexFormat::I8, {static_cast<float>(k64)}, {k64, k64, k64, k64}, {k64, k64, k64, k64}},
        {TexFormat::HILO16, {0.5f, 1.f}, {0, 0, 0, 0}, {32768.0 / 65535.0, 1, 0, 0}},
        {TexFormat::SIGNED_HILO16, {-1.f, 0.5f}, {0, 0, 0, 0}, {-1, 0.5, 0, 0}},
        {TexFormat::SIGNED_RGBA8,
         {-1.f, 1.f, 0.f, 0.5f},
         {-1, 127.0 / 128.0, 0, 0.5},
         {-1, 127.0 / 128.0, 0, 0.5}},
        {TexFormat::RGBA16F,
         {0.1f, -2.f, 1000.f, 1.f},
         {static_cast<double>(quantizeHalf(0.1f)), -2, 1000, 1},
         {static_cast<double>(quantizeHalf(0.1f)), -2, 1000, 1}},
        {TexFormat::RGBA32F,
         {0.1f, -2.f, 1e10f, 1.f},
         {static_cast<double>(0.1f), -2, static_cast<double>(1e10f), 1},
         {static_cast<double>(0.1f), -2, static_cast<double>(1e10f), 1}},
        // Signed ds, dt (NVIDIA c/128: −1 → −128, 0.5 → 64), unsigned magnitude k/255; uploads
        // out of range clamp per component (ds 2 → 127, mag −1 → 0).
        {TexFormat::DSDT8_MAG8,
         {-1.f, 0.5f, static_cast<float>(k128)},
         {0, 0, 0, 0},
         {-1, 0.5, k128, 0}},
        {TexFormat::DSDT8_MAG8, {2.f, -0.25f, -1.f}, {0, 0, 0, 0}, {127.0 / 128.0, -0.25, 0, 0}},
        {TexFormat::DSDT8_MAG8_INTENSITY8,
         {0.25f, -1.f, static_cast<float>(k64), static_cast<float>(k128)},
         {0, 0, 0, k128},  // Table 3.E: the vibrance only, as alpha
         {0.25, -1, k64, k128}},
    };
    for (const auto& c : cases) {
        Texture tex(TexTarget::Tex2D, c.f, 1, 1);
        tex.uploadFloat(c.upload);
        for (TexConsumer consumer : {TexConsumer::Combiner, TexConsumer::TextureShader}) {
            const SamplerParams p = deriveSampler(
                tex, samplerState(TexFilter::Nearest, WrapMode::Repeat), {}, consumer);
            const auto v = sampleGeneric<double>(p, tex, 0.5, 0.5, 0.0, false);
            const auto& want = consumer == TexConsumer::Combiner ? c.combiner : c.shader;
            for (int i = 0; i < 4; ++i)
                EXPECT_EQ(v[static_cast<size_t>(i)], want[static_cast<size_t>(i)])
                    << toString(c.f) << " consumer " << static_cast<int>(consumer) << " comp " << i;
        }
    }
    // A fragment program's view: GL's table for ALPHA (like the combiners), HILO as
    // (hi, lo, 1, 1).
    const std::vector<std::pair<Case, std::array<double, 4>>> program = {
        {cases[3], {0, 0, 0, k64}},      {cases[5], {32768.0 / 65535.0, 1, 1, 1}},
        {cases[6], {-1, 0.5, 1, 1}},     {cases[1], {k128, k128, k128, k64}},
        {cases[10], {-1, 0.5, k128, 1}}, {cases[12], {0.25, -1, k64, k128}},
    };
    for (const auto& [c, want] : program) {
        Texture tex(TexTarget::Tex2D, c.f, 1, 1);
        tex.uploadFloat(c.upload);
        const SamplerParams p =
            deriveSampler(tex, samplerState(TexFilter::Nearest, WrapMode::Repeat), {},
                          TexConsumer::FragmentProgram);
        const auto v = sampleGeneric<double>(p, tex, 0.5, 0.5, 0.0, false);
        for (int i = 0; i < 4; ++i)
            EXPECT_EQ(v[static_cast<size_t>(i)], want[static_cast<size_t>(i)])
                << toString(c.f) << " fragment program comp " << i;
    }
    // Signed decode conventions (NVIDIA default, GL option).
    Texture s8(TexTarget::Tex1D, TexFormat::SIGNED_RGBA8, 1);
    s8.uploadRaw(std::vector<uint8_t>{0x80, 0x7F, 0x00, 0x01});  // −128, 127, 0, 1
    TextureKnobs gl;
    gl.signedDecode = SignedDecode::Gl;
    const auto nv = sampleGeneric<double>(
        deriveSampler(s8, samplerState(TexFilter::Nearest, WrapMode::Repeat), {}), s8, 0.5, 0, 0,
        false);
    EXPECT_EQ(nv[0], -1.0);
    EXPECT_EQ(nv[1], 0.9921875);
    EXPECT_EQ(nv[2], 0.0);
    const auto g = sampleGeneric<double>(
        deriveSampler(s8, samplerState(TexFilter::Nearest, WrapMode::Repeat), gl), s8, 0.5, 0, 0,
        false);
    EXPECT_EQ(g[0], -1.0);
    EXPECT_EQ(g[1], 1.0);
    EXPECT_EQ(g[2], 1.0 / 255.0);
    EXPECT_EQ(g[3], 3.0 / 255.0);
}

// §5.3 test 7: the magnification/minification switch point.
TEST(Texture, MagMinSwitchPoint) {
    EXPECT_EQ(magMinSwitch(TexFilter::NearestMipmapNearest, TexFilter::Linear), 0.5f);
    EXPECT_EQ(magMinSwitch(TexFilter::NearestMipmapLinear, TexFilter::Linear), 0.5f);
    EXPECT_EQ(magMinSwitch(TexFilter::LinearMipmapLinear, TexFilter::Linear), 0.f);
    EXPECT_EQ(magMinSwitch(TexFilter::NearestMipmapNearest, TexFilter::Nearest), 0.f);
    EXPECT_EQ(magMinSwitch(TexFilter::Nearest, TexFilter::Linear), 0.f);
    // Those min filters need mipmaps, so they are rejected; without mipmaps c = 0: the quad
    // magnifies while ρ ≤ 1 texel per pixel.
    const Texture tex = ramp1D({0, 10, 20, 40, 80, 160, 200, 255});
    SamplerState st = samplerState(TexFilter::Linear, WrapMode::ClampToEdge);
    st.minFilter = TexFilter::NearestMipmapNearest;
    EXPECT_THROW(deriveSampler(tex, st, {}), UnsupportedError);
    st.minFilter = TexFilter::Nearest;  // mag LINEAR, min NEAREST
    const SamplerParams p = deriveSampler(tex, st, {});
    EXPECT_EQ(p.magMinSwitch, 0.f);
    // Coordinates at s = 0.5 (between texels 3 and 4): LINEAR gives 60, NEAREST 80.
    auto quadAt = [&](float ds) {
        QuadCoords<float> c{};
        for (int l = 0; l < 4; ++l) c.s[l] = 0.5f + ds * static_cast<float>(l & 1);
        QuadColor<float> out{};
        sampleQuad(p, tex, c, out);
        return out.r[0];
    };
    EXPECT_EQ(quadAt(0.f), 60.f / 255.f);        // ρ = 0: magnify → LINEAR
    EXPECT_EQ(quadAt(1.f / 8.f), 60.f / 255.f);  // ρ = 1 exactly: still magnification
    EXPECT_EQ(quadAt(0.25f), 80.f / 255.f);      // ρ = 2: minify → NEAREST
}

TEST(Texture, WeightQuantisation) {
    const Texture tex = ramp1D({0, 200});
    const auto st = samplerState(TexFilter::Linear, WrapMode::ClampToEdge);
    // s maps to α = 0.3 (u − ½ = 0.3): 2 weight bits → α = 0.25 → 50; exact → 60.
    TextureKnobs k2;
    k2.weightBits = 2;
    TextureKnobs ex;
    ex.weightBits = 0;
    const float s = (0.5f + 0.3f) / 2.f;
    EXPECT_EQ(sample1<float>(tex, st, k2, s, true), 50.f / 255.f);
    EXPECT_NEAR(sample1<double>(tex, st, ex, static_cast<double>(s), true), 60.0 / 255.0, 1e-7);
    // Result rounding: 8 weight bits, α = 1/256 → 200/256 = 0.78 codes → rounds to 1 code.
    TextureKnobs k8;
    const float s1 = (0.5f + 1.f / 256.f) / 2.f;
    EXPECT_EQ(sample1<float>(tex, st, k8, s1, true), 1.f / 255.f);
    TextureKnobs noRound;
    noRound.resultBits8 = 0;
    EXPECT_EQ(sample1<double>(tex, st, noRound, static_cast<double>(s1), true),
              200.0 / 256.0 / 255.0);
    // α rounding that reaches 1 moves to the next texel with α = 0 (consistent i0/α).
    const float s2 = (0.5f + 0.999f) / 2.f;
    EXPECT_EQ(sample1<float>(tex, st, k2, s2, true), 200.f / 255.f);
}

TEST(Texture, ResultGridOtherThanTheFormatsOwn) {
    const Texture tex = ramp1D({0, 1});
    const auto st = samplerState(TexFilter::Linear, WrapMode::ClampToEdge);
    TextureKnobs fine;
    fine.resultBits8 = 12;
    EXPECT_EQ(sample1<double>(tex, st, fine, 0.5, true), 8.0 / 4095.0);  // round(8.03)
    TextureKnobs coarse;
    coarse.resultBits8 = 4;
    EXPECT_EQ(sample1<double>(tex, st, coarse, 0.5, true), 0.0);  // round(0.029)
    EXPECT_EQ(sample1<double>(ramp1D({200, 255}), st, coarse, 0.5, true), 13.0 / 15.0);  // 13.38
    // HILO16 rounded onto an 8-bit grid.
    Texture hilo(TexTarget::Tex1D, TexFormat::HILO16, 2);
    const std::vector<uint16_t> codes = {1000, 0, 1001, 0};
    std::vector<uint8_t> raw(8);
    std::memcpy(raw.data(), codes.data(), 8);
    hilo.uploadRaw(raw);
    TextureKnobs h8;
    h8.resultBits16 = 8;
    const auto hp = deriveSampler(hilo, st, h8, TexConsumer::TextureShader);
    EXPECT_EQ(sampleGeneric<double>(hp, hilo, 0.5, 0, 0, true)[0], 4.0 / 255.0);  // 3.89
    // Signed GL convention onto a 4-bit grid: mean of 1/255 and 3/255 → (2·0+1)/15.
    Texture s8(TexTarget::Tex1D, TexFormat::SIGNED_RGBA8, 2);
    s8.uploadRaw(std::vector<uint8_t>{0, 0, 0, 0, 1, 1, 1, 1});
    TextureKnobs g4;
    g4.signedDecode = SignedDecode::Gl;
    g4.resultBits8 = 4;
    EXPECT_EQ(sampleGeneric<double>(deriveSampler(s8, st, g4), s8, 0.5, 0, 0, true)[0], 1.0 / 15.0);
    TextureKnobs n4;
    n4.resultBits8 = 4;  // NVIDIA: mean of 0 and 1/128 = 1/256 → round(8/256) = 0 on c/8
    EXPECT_EQ(sampleGeneric<double>(deriveSampler(s8, st, n4), s8, 0.5, 0, 0, true)[0], 0.0);
}

TEST(Texture, Hilo16FiltersAt16Bits) {
    Texture tex(TexTarget::Tex1D, TexFormat::HILO16, 2);
    const std::vector<uint16_t> codes = {1000, 65535, 1001, 0};
    std::vector<uint8_t> raw(8);
    std::memcpy(raw.data(), codes.data(), 8);
    tex.uploadRaw(raw);
    const SamplerParams p =
        deriveSampler(tex, samplerState(TexFilter::Linear, WrapMode::ClampToEdge), {},
                      TexConsumer::TextureShader);
    const auto v = sampleGeneric<double>(p, tex, 0.5, 0, 0, true);
    EXPECT_EQ(v[0], 1001.0 / 65535.0);   // 1000.5 → half up
    EXPECT_EQ(v[1], 32768.0 / 65535.0);  // 32767.5 → half up
}

TEST(Texture, RectangleUsesUnnormalisedCoordinates) {
    Texture tex(TexTarget::Rectangle, TexFormat::L8, 4, 2);
    tex.uploadRaw(std::vector<uint8_t>{0, 10, 20, 30, 100, 110, 120, 130});
    const auto nearest =
        deriveSampler(tex, samplerState(TexFilter::Nearest, WrapMode::ClampToEdge), {});
    EXPECT_EQ(sampleGeneric<float>(nearest, tex, 2.5f, 0.5f, 0.f, false)[0], 20.f / 255.f);
    EXPECT_EQ(sampleGeneric<float>(nearest, tex, 3.9f, 1.5f, 0.f, false)[0], 130.f / 255.f);
    EXPECT_EQ(sampleGeneric<float>(nearest, tex, -5.f, 9.f, 0.f, false)[0], 100.f / 255.f);
    const auto linear =
        deriveSampler(tex, samplerState(TexFilter::Linear, WrapMode::ClampToEdge), {});
    EXPECT_EQ(sampleGeneric<float>(linear, tex, 2.0f, 0.5f, 0.f, true)[0], 15.f / 255.f);
    EXPECT_EQ(sampleGeneric<float>(linear, tex, 2.0f, 1.0f, 0.f, true)[0], 65.f / 255.f);
    EXPECT_THROW(deriveSampler(tex, samplerState(TexFilter::Linear, WrapMode::Repeat), {}),
                 UnsupportedError);
    EXPECT_THROW(deriveSampler(tex, samplerState(TexFilter::Linear, WrapMode::MirroredRepeat), {}),
                 UnsupportedError);
}

TEST(Texture, Bilinear2DAndBorderInStoredFormat) {
    Texture tex(TexTarget::Tex2D, TexFormat::L8, 2, 2);
    tex.uploadRaw(std::vector<uint8_t>{0, 40, 80, 120});
    const auto st = samplerState(TexFilter::Linear, WrapMode::ClampToEdge);
    const auto p = deriveSampler(tex, st, {});
    EXPECT_EQ(sampleGeneric<float>(p, tex, 0.5f, 0.5f, 0.f, true)[0], 60.f / 255.f);
    EXPECT_EQ(sampleGeneric<float>(p, tex, 0.5f, 0.5f, 0.f, true)[3], 1.f);
    // Border colour of a LUMINANCE texture takes R; it is stored at 8 bits.
    const auto bp = deriveSampler(
        tex, samplerState(TexFilter::Nearest, WrapMode::ClampToBorder, {0.2f, 0.9f, 0.9f, 0.7f}),
        {});
    EXPECT_EQ(bp.borderCode[0], 51);
    EXPECT_EQ(sampleGeneric<float>(bp, tex, -0.5f, 0.5f, 0.f, false)[0], 51.f / 255.f);
}

TEST(Texture, ProjectAndSafeCoordinates) {
    const float s[4] = {1, 2, 3, 4}, t[4] = {2, 2, 2, 2}, r[4] = {0, 1, 0, 1},
                q[4] = {2, 4, 0.5f, 1};
    QuadCoords<float> c{};
    projectCoords(s, t, r, q, c);
    EXPECT_EQ(c.s[0], 0.5f);
    EXPECT_EQ(c.t[1], 0.5f);
    EXPECT_EQ(c.s[2], 6.f);
    EXPECT_EQ(c.r[3], 1.f);
    const Texture tex = ramp1D({0, 10, 20, 40});
    for (WrapMode w : {WrapMode::Repeat, WrapMode::Clamp, WrapMode::ClampToEdge,
                       WrapMode::ClampToBorder, WrapMode::MirroredRepeat}) {
        const auto p = deriveSampler(tex, samplerState(TexFilter::Linear, w), {});
        for (float bad :
             {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
              -std::numeric_limits<float>::infinity(), 1e30f, -1e30f}) {
            for (bool linear : {false, true}) {
                const auto v = sampleGeneric<float>(p, tex, bad, 0.f, 0.f, linear);
                EXPECT_TRUE(v[0] >= 0.f && v[0] <= 1.f) << toString(w) << " " << bad;
            }
        }
        // NaN samples as coordinate 0.
        EXPECT_EQ(sampleGeneric<float>(p, tex, std::numeric_limits<float>::quiet_NaN(), 0, 0, true),
                  sampleGeneric<float>(p, tex, 0.f, 0, 0, true));
    }
}

TEST(Texture, StateValidation) {
    Texture f16(TexTarget::Rectangle, TexFormat::RGBA16F, 2, 2);
    TextureKnobs nv3x;
    nv3x.floatLinear = false;
    EXPECT_THROW(deriveSampler(f16, samplerState(TexFilter::Linear, WrapMode::ClampToEdge), nv3x),
                 UnsupportedError);
    SamplerState magOnly = samplerState(TexFilter::Nearest, WrapMode::ClampToEdge);
    magOnly.magFilter = TexFilter::Linear;
    EXPECT_THROW(deriveSampler(f16, magOnly, nv3x), UnsupportedError);
    EXPECT_NO_THROW(
        deriveSampler(f16, samplerState(TexFilter::Nearest, WrapMode::ClampToEdge), nv3x));
    EXPECT_NO_THROW(deriveSampler(f16, samplerState(TexFilter::Linear, WrapMode::ClampToEdge), {}));
    const Texture tex = ramp1D({0, 10});
    for (TexFilter f : {TexFilter::NearestMipmapNearest, TexFilter::LinearMipmapNearest,
                        TexFilter::NearestMipmapLinear, TexFilter::LinearMipmapLinear}) {
        SamplerState st = samplerState(TexFilter::Linear, WrapMode::Repeat);
        st.minFilter = f;
        try {
            deriveSampler(tex, st, {});
            FAIL() << "mipmap filter accepted";
        } catch (const UnsupportedError& e) {
            EXPECT_NE(std::string(e.what()).find("mipmap"), std::string::npos) << e.what();
        }
    }
    SamplerState bias = samplerState(TexFilter::Linear, WrapMode::Repeat);
    bias.lodBias = 0.5f;
    EXPECT_THROW(deriveSampler(tex, bias, {}), UnsupportedError);
    TextureKnobs bad;
    bad.weightBits = 40;
    EXPECT_THROW(deriveSampler(tex, samplerState(TexFilter::Linear, WrapMode::Repeat), bad),
                 InputError);
    EXPECT_THROW(deriveSampler(Texture{}, samplerState(TexFilter::Linear, WrapMode::Repeat), {}),
                 UnsupportedError);
    // Equal states derive memcmp-equal params.
    const auto a = deriveSampler(tex, samplerState(TexFilter::Linear, WrapMode::Repeat), {});
    const auto b = deriveSampler(tex, samplerState(TexFilter::Linear, WrapMode::Repeat), {});
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
}

TEST(Texture, UploadErrorsNameTheProblem) {
    EXPECT_THROW(Texture(TexTarget::Tex2D, TexFormat::RGBA8, 0, 4), InputError);
    EXPECT_THROW(Texture(TexTarget::Tex1D, TexFormat::RGBA8, 4, 2), InputError);
    EXPECT_THROW(Texture(TexTarget::Tex3D, TexFormat::RGBA8, 2000, 2, 2), InputError);
    EXPECT_THROW(Texture(TexTarget::Tex3D, TexFormat::RGBA32F, 1024, 1024, 1024), InputError);
    Texture t(TexTarget::Tex2D, TexFormat::LA8, 2, 2);
    try {
        t.uploadFloat(std::vector<float>(7, 0.f));
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("expected 8 floats"), std::string::npos) << e.what();
    }
    std::vector<float> v(8, 0.5f);
    v[5] = std::numeric_limits<float>::quiet_NaN();
    try {
        t.uploadFloat(v);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("texel 2 component 1 is NaN"), std::string::npos)
            << e.what();
    }
    EXPECT_THROW(t.uploadRaw(std::vector<uint8_t>(3)), InputError);
    // Clamping at upload: unsigned [0,1], signed [−1,1].
    Texture u(TexTarget::Tex1D, TexFormat::RGBA8, 1);
    u.uploadFloat(std::vector<float>{-1.f, 2.f, 0.5f, 1.f});
    EXPECT_EQ(u.raw()[0], 0);
    EXPECT_EQ(u.raw()[1], 255);
    EXPECT_EQ(u.raw()[2], 128);
}

// ---- random-differential: trilinear vs an independent long-double model ----------------------

struct ModelAxis {
    int64_t i0, i1;  // −1 = border
    long double w1;  // weight of i1
};

// Independent per-axis model for power-of-two sizes (s·N and u − ½ are exact in binary32).
ModelAxis modelAxis(float s, int n, WrapMode w, int bits) {
    long double u = static_cast<long double>(s) * n;
    const long double N = n;
    auto clampL = [](long double v, long double lo, long double hi) {
        return v < lo ? lo : (v > hi ? hi : v);
    };
    switch (w) {
        case WrapMode::Repeat:
            break;
        case WrapMode::MirroredRepeat: {
            const long double fl = std::floor(static_cast<long double>(s));
            const long double fr = static_cast<long double>(s) - fl;
            const long double m = (static_cast<int64_t>(fl) % 2 == 0) ? fr : 1 - fr;
            u = clampL(m * N, 0.5L, N - 0.5L);
            break;
        }
        case WrapMode::Clamp:
            u = clampL(u, 0, N);
            break;
        case WrapMode::ClampToEdge:
            u = clampL(u, 0.5L, N - 0.5L);
            break;
        case WrapMode::ClampToBorder:
            u = clampL(u, -0.5L, N + 0.5L);
            break;
    }
    const long double t = u - 0.5L;
    long double i0f, a;
    if (bits > 0) {
        const long double scaled = std::floor(t * std::ldexp(1.0L, bits) + 0.5L);
        i0f = std::floor(scaled / std::ldexp(1.0L, bits));
        a = (scaled - i0f * std::ldexp(1.0L, bits)) / std::ldexp(1.0L, bits);
    } else {
        i0f = std::floor(t);
        a = t - i0f;
    }
    auto fix = [&](int64_t i) -> int64_t {
        switch (w) {
            case WrapMode::Repeat:
                return ((i % n) + n) % n;
            case WrapMode::MirroredRepeat:
            case WrapMode::ClampToEdge:
                return i < 0 ? 0 : (i >= n ? n - 1 : i);
            default:
                return (i < 0 || i >= n) ? -1 : i;
        }
    };
    const auto i0 = static_cast<int64_t>(i0f);
    return {fix(i0), fix(i0 + 1), a};
}

TEST(Texture, TrilinearMatchesLongDoubleModel) {
    std::mt19937_64 rng(kSeed);
    std::uniform_int_distribution<int> logSize(0, 4), wrapDist(0, 4), byte(0, 255);
    std::uniform_real_distribution<float> coord(-1.5f, 2.5f);
    const int weightBitsSet[] = {0, 1, 4, 8, 12};
    const int resultBitsSet[] = {0, 8};
    int checked = 0;
    for (int trial = 0; trial < 60; ++trial) {
        const int nx = 1 << logSize(rng), ny = 1 << logSize(rng), nz = 1 << logSize(rng);
        Texture tex(TexTarget::Tex3D, TexFormat::RGBA8, nx, ny, nz);
        std::vector<uint8_t> raw(tex.texelCount() * 4);
        for (auto& b : raw) b = static_cast<uint8_t>(byte(rng));
        tex.uploadRaw(raw);
        SamplerState st = samplerState(TexFilter::Linear, WrapMode::Repeat);
        for (auto& w : st.wrap) w = static_cast<WrapMode>(wrapDist(rng));
        st.borderColor = {
            static_cast<float>(byte(rng)) / 255.f, static_cast<float>(byte(rng)) / 255.f,
            static_cast<float>(byte(rng)) / 255.f, static_cast<float>(byte(rng)) / 255.f};
        TextureKnobs k;
        k.weightBits = weightBitsSet[trial % 5];
        k.resultBits8 = resultBitsSet[(trial / 5) % 2];
        const SamplerParams p = deriveSampler(tex, st, k);
        const int n[3] = {nx, ny, nz};
        for (int i = 0; i < 300; ++i) {
            const float c[3] = {coord(rng), coord(rng), coord(rng)};
            ModelAxis ax[3];
            for (int a = 0; a < 3; ++a)
                ax[a] = modelAxis(c[a], n[a], st.wrap[static_cast<size_t>(a)], k.weightBits);
            long double acc[4] = {0, 0, 0, 0};
            for (int dz = 0; dz < 2; ++dz)
                for (int dy = 0; dy < 2; ++dy)
                    for (int dx = 0; dx < 2; ++dx) {
                        const int64_t ix = dx ? ax[0].i1 : ax[0].i0, iy = dy ? ax[1].i1 : ax[1].i0,
                                      iz = dz ? ax[2].i1 : ax[2].i0;
                        const long double w = (dx ? ax[0].w1 : 1 - ax[0].w1) *
                                              (dy ? ax[1].w1 : 1 - ax[1].w1) *
                                              (dz ? ax[2].w1 : 1 - ax[2].w1);
                        for (int ch = 0; ch < 4; ++ch) {
                            const long double code =
                                (ix < 0 || iy < 0 || iz < 0)
                                    ? static_cast<long double>(
                                          p.borderCode[static_cast<size_t>(ch)])
                                    : raw[static_cast<size_t>(((iz * ny + iy) * nx + ix) * 4 + ch)];
                            acc[ch] += w * code;
                        }
                    }
            const auto got = sampleGeneric<float>(p, tex, c[0], c[1], c[2], true);
            for (int ch = 0; ch < 4; ++ch) {
                long double want = acc[ch] / 255.0L;
                if (k.resultBits8 == 8) want = std::floor(acc[ch] + 0.5L) / 255.0L;
                const auto wantF = static_cast<float>(want);
                if (k.weightBits > 0) {
                    // Quantised weights: the model is exact, the result must match bit for bit.
                    ASSERT_EQ(got[static_cast<size_t>(ch)], wantF)
                        << "trial " << trial << " sample " << i << " ch " << ch;
                } else {
                    ASSERT_NEAR(got[static_cast<size_t>(ch)], wantF, 2e-6f)
                        << "trial " << trial << " sample " << i << " ch " << ch;
                }
                ++checked;
            }
        }
    }
    EXPECT_EQ(checked, 60 * 300 * 4);
}

// Every fixed-point format except RGBA8 (tested above), bilinear with quantised weights,
// against the long-double model: exact weighted sums of the codes, one half-up rounding onto
// the format's own grid, then the base-format expansion.
TEST(Texture, BilinearFixedFormatsMatchLongDoubleModel) {
    struct Fmt {
        TexFormat f;
        SignedDecode d;
    };
    const Fmt fmts[] = {{TexFormat::L8, SignedDecode::Nvidia},
                        {TexFormat::LA8, SignedDecode::Nvidia},
                        {TexFormat::A8, SignedDecode::Nvidia},
                        {TexFormat::I8, SignedDecode::Nvidia},
                        {TexFormat::SIGNED_RGBA8, SignedDecode::Nvidia},
                        {TexFormat::SIGNED_RGBA8, SignedDecode::Gl},
                        {TexFormat::HILO16, SignedDecode::Nvidia},
                        {TexFormat::SIGNED_HILO16, SignedDecode::Nvidia},
                        {TexFormat::SIGNED_HILO16, SignedDecode::Gl},
                        {TexFormat::DSDT8, SignedDecode::Nvidia},
                        {TexFormat::DSDT8_MAG8, SignedDecode::Nvidia},
                        {TexFormat::DSDT8_MAG8, SignedDecode::Gl},
                        {TexFormat::DSDT8_MAG8_INTENSITY8, SignedDecode::Nvidia},
                        {TexFormat::DSDT8_MAG8_INTENSITY8, SignedDecode::Gl}};
    std::mt19937_64 rng(kSeed + 2);
    std::uniform_int_distribution<int> logSize(0, 3), wrapDist(0, 4), bitsDist(1, 8);
    std::uniform_int_distribution<uint32_t> word;
    std::uniform_real_distribution<float> coord(-1.5f, 2.5f);
    for (const auto& fm : fmts) {
        for (int trial = 0; trial < 20; ++trial) {
            const int nx = 1 << logSize(rng), ny = 1 << logSize(rng);
            Texture tex(TexTarget::Tex2D, fm.f, nx, ny);
            std::vector<uint8_t> raw(tex.texelCount() * texelBytes(fm.f));
            for (auto& b : raw) b = static_cast<uint8_t>(word(rng));
            tex.uploadRaw(raw);
            SamplerState st =
                samplerState(TexFilter::Linear, WrapMode::Repeat, {0.3f, -0.6f, 0.9f, 0.1f});
            for (auto& w : st.wrap) w = static_cast<WrapMode>(wrapDist(rng));
            TextureKnobs k;
            k.weightBits = bitsDist(rng);
            k.signedDecode = fm.d;
            const auto consumer = trial % 2 ? TexConsumer::TextureShader : TexConsumer::Combiner;
            const SamplerParams p = deriveSampler(tex, st, k, consumer);
            const int bits = componentBits(fm.f), nc = componentCount(fm.f);
            for (int i = 0; i < 200; ++i) {
                const float cs = coord(rng), ct = coord(rng);
                const ModelAxis ax = modelAxis(cs, nx, st.wrap[0], k.weightBits);
                const ModelAxis ay = modelAxis(ct, ny, st.wrap[1], k.weightBits);
                std::array<double, 4> comps{0, 0, 0, 0};
                for (int c = 0; c < nc; ++c) {
                    const bool sgn = isSignedComponent(fm.f, c);  // DSDT_MAG: ds, dt only
                    long double X = 0;  // Σ w·c (unsigned, NVIDIA) or Σ w·(2c+1) (GL)
                    for (int dy = 0; dy < 2; ++dy)
                        for (int dx = 0; dx < 2; ++dx) {
                            const int64_t ix = dx ? ax.i1 : ax.i0, iy = dy ? ay.i1 : ay.i0;
                            const long double w =
                                (dx ? ax.w1 : 1 - ax.w1) * (dy ? ay.w1 : 1 - ay.w1);
                            int64_t code;
                            if (ix < 0 || iy < 0) {
                                code = p.borderCode[static_cast<size_t>(c)];
                            } else {
                                const uint8_t* t =
                                    tex.texelPtr(static_cast<int>(ix), static_cast<int>(iy), 0);
                                if (bits == 8) {
                                    code = sgn ? static_cast<int8_t>(t[c]) : t[c];
                                } else {
                                    uint16_t u16;
                                    std::memcpy(&u16, t + 2 * c, 2);
                                    code = sgn ? static_cast<int16_t>(u16) : u16;
                                }
                            }
                            X += w * static_cast<long double>(
                                         sgn && fm.d == SignedDecode::Gl ? 2 * code + 1 : code);
                        }
                    const double C = sgn ? (fm.d == SignedDecode::Gl ? std::ldexp(1.0, bits) - 1
                                                                     : std::ldexp(1.0, bits - 1))
                                         : std::ldexp(1.0, bits) - 1;
                    if (sgn && fm.d == SignedDecode::Gl) {
                        const auto code = static_cast<int64_t>(std::floor((X - 1) / 2 + 0.5L));
                        comps[static_cast<size_t>(c)] = static_cast<double>(2 * code + 1) / C;
                    } else {
                        const auto code = static_cast<int64_t>(std::floor(X + 0.5L));
                        comps[static_cast<size_t>(c)] = static_cast<double>(code) / C;
                    }
                }
                const auto want = expandBaseFormat(baseFormat(fm.f), consumer, comps);
                const auto got = sampleGeneric<double>(p, tex, static_cast<double>(cs),
                                                       static_cast<double>(ct), 0.0, true);
                for (size_t c = 0; c < 4; ++c)
                    ASSERT_EQ(got[c], want[c])
                        << toString(fm.f) << " " << toString(fm.d) << " trial " << trial
                        << " sample " << i << " comp " << c;
                // The quad routine (fixed-format fast path) agrees, in both precisions.
                QuadCoords<double> qc{};
                QuadCoords<float> qf{};
                for (int l = 0; l < 4; ++l) {
                    qc.s[l] = static_cast<double>(cs);
                    qc.t[l] = static_cast<double>(ct);
                    qf.s[l] = cs;
                    qf.t[l] = ct;
                }
                QuadColor<double> qd{};
                sampleQuad(p, tex, qc, qd);
                QuadColor<float> qo{};
                sampleQuad(p, tex, qf, qo);
                const auto gf = sampleGeneric<float>(p, tex, cs, ct, 0.f, true);
                ASSERT_EQ(qd.r[2], want[0]);
                ASSERT_EQ(qd.g[3], want[1]);
                ASSERT_EQ(qd.a[1], want[3]);
                ASSERT_EQ(qo.r[0], gf[0]);
                ASSERT_EQ(qo.g[0], gf[1]);
                ASSERT_EQ(qo.b[0], gf[2]);
                ASSERT_EQ(qo.a[0], gf[3]);
            }
        }
    }
}

// Seeded fuzz over every target, format, wrap, filter, consumer and knob setting with
// hostile coordinates: no crash (run under ASan/UBSan too), quad routine = per-lane generic,
// and every result inside its format's range.
TEST(Texture, FuzzEveryFormatWrapAndFilterStaysInRange) {
    std::mt19937_64 rng(kSeed + 3);
    std::uniform_int_distribution<int> fmtDist(0, 12), tgtDist(0, 3), wrapDist(0, 4), sz(1, 6),
        bitsDist(0, 10), rbits(0, 16), coin(0, 1);
    std::uniform_int_distribution<uint32_t> word;
    std::uniform_real_distribution<float> coord(-3.f, 4.f);
    const float specials[] = {std::numeric_limits<float>::quiet_NaN(),
                              std::numeric_limits<float>::infinity(),
                              -std::numeric_limits<float>::infinity(),
                              1e30f,
                              -1e30f,
                              0.f,
                              1.f,
                              -0.f};
    for (int trial = 0; trial < 400; ++trial) {
        const auto fmt = static_cast<TexFormat>(fmtDist(rng));
        const auto tgt = static_cast<TexTarget>(tgtDist(rng));
        const int w = sz(rng), h = tgt == TexTarget::Tex1D ? 1 : sz(rng),
                  d = tgt == TexTarget::Tex3D ? sz(rng) : 1;
        Texture tex(tgt, fmt, w, h, d);
        std::vector<uint8_t> raw(tex.texelCount() * texelBytes(fmt));
        for (auto& b : raw) b = static_cast<uint8_t>(word(rng));
        if (isFloatFormat(fmt)) {
            // Finite float texels in [−2, 2] so the range check below is meaningful.
            std::vector<float> v(tex.texelCount() * 4);
            for (auto& x : v) x = coord(rng) / 2.f;
            tex.uploadFloat(v);
        } else {
            tex.uploadRaw(raw);
        }
        SamplerState st;
        for (auto& wm : st.wrap) {
            wm = static_cast<WrapMode>(wrapDist(rng));
            if (tgt == TexTarget::Rectangle &&
                (wm == WrapMode::Repeat || wm == WrapMode::MirroredRepeat))
                wm = WrapMode::ClampToBorder;
        }
        st.minFilter = coin(rng) ? TexFilter::Linear : TexFilter::Nearest;
        st.magFilter = coin(rng) ? TexFilter::Linear : TexFilter::Nearest;
        st.borderColor = {coord(rng), coord(rng), coord(rng), coord(rng)};
        TextureKnobs k;
        k.weightBits = bitsDist(rng);
        k.resultBits8 = rbits(rng);
        k.resultBits16 = rbits(rng);
        if (trial % 2 == 0) {  // the profiles' settings (and the quad fast paths)
            k.weightBits = 1 + trial % 8;
            k.resultBits8 = 8;
            k.resultBits16 = 16;
        }
        k.signedDecode = coin(rng) ? SignedDecode::Gl : SignedDecode::Nvidia;
        const auto consumer = coin(rng) ? TexConsumer::TextureShader : TexConsumer::Combiner;
        const SamplerParams p = deriveSampler(tex, st, k, consumer);
        const double lo = isFloatFormat(fmt) ? -2.0 : (isSignedFormat(fmt) ? -1.0 : 0.0);
        const double hi = isFloatFormat(fmt) ? 2.0 : 1.0;
        for (int i = 0; i < 50; ++i) {
            QuadCoords<float> c{};
            for (int l = 0; l < 4; ++l) {
                c.s[l] = i % 7 == 0 ? specials[(i + l) % 8] : coord(rng);
                c.t[l] = i % 11 == 0 ? specials[(i + 3 * l) % 8] : coord(rng);
                c.r[l] = coord(rng);
            }
            QuadColor<float> q{};
            sampleQuad(p, tex, c, q);
            const bool minMag = p.minLinear != p.magLinear;
            for (int l = 0; l < 4; ++l) {
                const float v[4] = {q.r[l], q.g[l], q.b[l], q.a[l]};
                for (float x : v) {
                    // Border texels of float formats keep their (unclamped) border colour.
                    const double bl = isFloatFormat(fmt) ? -4.0 : lo,
                                 bh = isFloatFormat(fmt) ? 4.0 : hi;
                    ASSERT_TRUE(static_cast<double>(x) >= bl && static_cast<double>(x) <= bh)
                        << toString(fmt) << " trial " << trial << " value " << x;
                }
                if (!minMag) {
                    const auto g =
                        sampleGeneric<float>(p, tex, c.s[l], c.t[l], c.r[l], p.minLinear != 0);
                    ASSERT_EQ(q.r[l], g[0]) << toString(fmt) << " trial " << trial;
                    ASSERT_EQ(q.a[l], g[3]) << toString(fmt) << " trial " << trial;
                }
            }
            const auto gd = sampleGeneric<double>(p, tex, static_cast<double>(c.s[0]),
                                                  static_cast<double>(c.t[0]),
                                                  static_cast<double>(c.r[0]), true);
            for (double x : gd) ASSERT_TRUE(x >= -4.0 && x <= 4.0) << toString(fmt);
        }
    }
}

TEST(Texture, TrilinearFastPathIsBitIdenticalToGeneric) {
    std::mt19937_64 rng(kSeed + 1);
    std::uniform_int_distribution<int> size(1, 9), wrapDist(0, 4), byte(0, 255), bitsDist(1, 8);
    std::uniform_real_distribution<float> coord(-2.f, 3.f);
    for (int trial = 0; trial < 200; ++trial) {
        const TexTarget target = trial % 5 == 1   ? TexTarget::Tex2D
                                 : trial % 5 == 2 ? TexTarget::Tex1D
                                                  : TexTarget::Tex3D;
        const int wd = size(rng), h = target == TexTarget::Tex1D ? 1 : size(rng),
                  d = target == TexTarget::Tex3D ? size(rng) : 1;
        Texture tex(target, TexFormat::RGBA8, wd, h, d);
        std::vector<uint8_t> raw(tex.texelCount() * 4);
        for (auto& b : raw) b = static_cast<uint8_t>(byte(rng));
        tex.uploadRaw(raw);
        SamplerState st = samplerState(TexFilter::Linear, WrapMode::Repeat);
        for (auto& w : st.wrap) w = static_cast<WrapMode>(wrapDist(rng));
        if (trial % 3 == 0)
            st.wrap = {WrapMode::ClampToEdge, WrapMode::ClampToEdge,
                       WrapMode::ClampToEdge};  // the specialised edge loop
        st.borderColor = {0.1f, 0.5f, 0.9f, 0.3f};
        TextureKnobs k;
        k.weightBits = bitsDist(rng);
        const SamplerParams p = deriveSampler(tex, st, k);
        ASSERT_TRUE(trilinearRgba8FastPathApplies(p));
        for (int i = 0; i < 200; ++i) {
            QuadCoords<float> c{};
            for (int l = 0; l < 4; ++l) {
                c.s[l] = coord(rng);
                c.t[l] = coord(rng);
                c.r[l] = coord(rng);
            }
            if (i % 50 == 0) {  // special values
                c.s[0] = std::numeric_limits<float>::quiet_NaN();
                c.t[1] = std::numeric_limits<float>::infinity();
                c.r[2] = -std::numeric_limits<float>::infinity();
                c.s[3] = 1e30f;
            }
            QuadColor<float> fast{};
            sampleTrilinearRgba8(p, tex, c, fast);
            QuadColor<float> viaQuad{};
            sampleQuad(p, tex, c, viaQuad);
            for (int l = 0; l < 4; ++l) {
                const auto g = sampleGeneric<float>(p, tex, c.s[l], c.t[l], c.r[l], true);
                ASSERT_EQ(fast.r[l], g[0]);
                ASSERT_EQ(fast.g[l], g[1]);
                ASSERT_EQ(fast.b[l], g[2]);
                ASSERT_EQ(fast.a[l], g[3]);
                ASSERT_EQ(viaQuad.r[l], g[0]);
                ASSERT_EQ(viaQuad.a[l], g[3]);
            }
        }
    }
    TextureKnobs exact;
    exact.weightBits = 0;
    Texture tex(TexTarget::Tex3D, TexFormat::RGBA8, 2, 2, 2);
    EXPECT_FALSE(trilinearRgba8FastPathApplies(
        deriveSampler(tex, samplerState(TexFilter::Linear, WrapMode::Repeat), exact)));
    Texture rect(TexTarget::Rectangle, TexFormat::RGBA8, 2, 2);
    EXPECT_FALSE(trilinearRgba8FastPathApplies(
        deriveSampler(rect, samplerState(TexFilter::Linear, WrapMode::ClampToEdge), {})));
    Texture l8(TexTarget::Tex3D, TexFormat::L8, 2, 2, 2);
    EXPECT_FALSE(trilinearRgba8FastPathApplies(
        deriveSampler(l8, samplerState(TexFilter::Linear, WrapMode::ClampToEdge), {})));
}

}  // namespace
}  // namespace tetrast::raster
