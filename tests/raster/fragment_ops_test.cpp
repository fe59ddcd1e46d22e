// Per-fragment operations (raster/fragment_ops.h): alpha and depth tests (all functions),
// blending — exhaustive over every (source, destination, source alpha) 8-bit triple for the
// common modes against an independent double model, random-differential over every factor
// and equation, fast paths bit-identical to the generic routine over all inputs — fp16
// blending, dithering, colour mask and state validation (docs/pipeline.md §10, §11).
#include "raster/fragment_ops.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "raster/half_f16c.h"

namespace tetrast::raster {
namespace {

constexpr uint64_t kSeed = 424242;
constexpr CompareFunc kFuncs[] = {CompareFunc::Never,  CompareFunc::Less,    CompareFunc::Equal,
                                  CompareFunc::LEqual, CompareFunc::Greater, CompareFunc::NotEqual,
                                  CompareFunc::GEqual, CompareFunc::Always};

bool refCompare(CompareFunc f, double a, double b) {
    switch (f) {
        case CompareFunc::Never:
            return false;
        case CompareFunc::Less:
            return a < b;
        case CompareFunc::Equal:
            return a == b;
        case CompareFunc::LEqual:
            return a <= b;
        case CompareFunc::Greater:
            return a > b;
        case CompareFunc::NotEqual:
            return a != b;
        case CompareFunc::GEqual:
            return a >= b;
        case CompareFunc::Always:
            return true;
    }
    return false;
}

// ---- alpha test ------------------------------------------------------------------------------

TEST(AlphaTest, SpecExampleQuantisesBothSides) {
    // §8: alpha 0.199 vs ref 0.2, EQUAL passes with 8-bit conversion (both → 51).
    const auto fixed = deriveAlphaTest({true, CompareFunc::Equal, 0.2f}, ColorFormat::RGBA8);
    const float a[4] = {0.199f, 0.2f, 0.21f, 0.1f};
    EXPECT_EQ(alphaTestQuad(fixed, a, 0xF), 0x3u);
    // Float buffer: a float compare, so only the exact value passes.
    const auto flt = deriveAlphaTest({true, CompareFunc::Equal, 0.2f}, ColorFormat::RGBA16F);
    EXPECT_EQ(alphaTestQuad(flt, a, 0xF), 0x2u);
    // Float buffers do not clamp ref; fixed ones do.
    const float big[4] = {1.2f, 1.6f, 0.5f, 1.f};
    EXPECT_EQ(alphaTestQuad(deriveAlphaTest({true, CompareFunc::Less, 1.5f}, ColorFormat::RGBA32F),
                            big, 0xF),
              0xDu);
    EXPECT_EQ(alphaTestQuad(deriveAlphaTest({true, CompareFunc::Less, 1.5f}, ColorFormat::RGBA8),
                            big, 0xF),
              0x4u);
    // Disabled → everything passes; the mask is respected.
    EXPECT_EQ(alphaTestQuad(deriveAlphaTest({false, CompareFunc::Never, 0.f}, ColorFormat::RGBA8),
                            a, 0x5),
              0x5u);
    EXPECT_EQ(alphaTestQuad(fixed, a, 0x2), 0x2u);
}

TEST(AlphaTest, EveryCodePairAndFunctionOnRgba8) {
    for (CompareFunc f : kFuncs) {
        for (int r = 0; r < 256; ++r) {
            const auto p =
                deriveAlphaTest({true, f, static_cast<float>(r) / 255.f}, ColorFormat::RGBA8);
            for (int a0 = 0; a0 < 256; a0 += 4) {
                const double a[4] = {a0 / 255.0, (a0 + 1) / 255.0, (a0 + 2) / 255.0,
                                     (a0 + 3) / 255.0};
                uint32_t want = 0;
                for (int l = 0; l < 4; ++l)
                    if (refCompare(f, a0 + l, r)) want |= 1u << l;
                ASSERT_EQ(alphaTestQuad(p, a, 0xF), want) << toString(f) << " ref " << r;
            }
        }
    }
}

// ---- depth test ------------------------------------------------------------------------------

TEST(DepthTest, AllFunctionsWriteMaskAndDisabled) {
    for (CompareFunc f : kFuncs) {
        for (bool write : {false, true}) {
            Framebuffer fb(2, 2);
            fb.clearDepth(0.5);
            const uint32_t stored = *fb.depth24(0, 0);
            const float z[4] = {0.25f, 0.5f, 0.75f, 0.5f};
            const auto p = deriveDepthTest({true, f, write}, DepthFormat::Fixed24);
            const uint32_t pass = depthTestQuad(p, fb, 0, 0, z, 0x7);  // lane 3 not covered
            uint32_t want = 0;
            for (int l = 0; l < 3; ++l)
                if (refCompare(f, encodeDepth24(z[l]), stored)) want |= 1u << l;
            EXPECT_EQ(pass, want) << toString(f);
            for (int l = 0; l < 4; ++l) {
                const uint32_t d = *fb.depth24(l & 1, l >> 1);
                const bool written = write && (want & (1u << l));
                EXPECT_EQ(d, written ? encodeDepth24(z[l]) : stored)
                    << toString(f) << " lane " << l;
            }
        }
    }
    Framebuffer fb(2, 2);
    const float z[4] = {0.1f, 0.2f, 0.3f, 0.4f};
    const auto off = deriveDepthTest({false, CompareFunc::Never, true}, DepthFormat::Fixed24);
    EXPECT_EQ(depthTestQuad(off, fb, 0, 0, z, 0xF), 0xFu);
    EXPECT_EQ(*fb.depth24(1, 1), kDepth24Max);  // GL: a disabled depth test never writes
}

TEST(DepthTest, QuantisesTo24BitsAndExactUsesBinary64) {
    // Depths within half an LSB of the stored 24-bit code compare equal.
    const double M = 16777215.0, k = 4194304.0;
    Framebuffer fb(4, 4);
    fb.clearDepth(k / M);
    const double z[4] = {(k + 0.3) / M, (k - 0.3) / M, (k + 0.7) / M, k / M};
    const auto eq = deriveDepthTest({true, CompareFunc::Equal, false}, DepthFormat::Fixed24);
    EXPECT_EQ(depthTestQuad(eq, fb, 2, 2, z, 0xF), 0xBu);
    Framebuffer e(4, 4, ColorFormat::RGBA64F, DepthFormat::Float64);
    e.clearDepth(k / M);
    const auto eqE = deriveDepthTest({true, CompareFunc::Equal, false}, DepthFormat::Float64);
    EXPECT_EQ(depthTestQuad(eqE, e, 2, 2, z, 0xF), 0x8u);
    const auto lessE = deriveDepthTest({true, CompareFunc::Less, true}, DepthFormat::Float64);
    EXPECT_EQ(depthTestQuad(lessE, e, 2, 2, z, 0xF), 0x2u);
    EXPECT_EQ(*e.depth64(3, 2), z[1]);  // lane 1 = (x+1, y) passed and was written
    EXPECT_EQ(*e.depth64(2, 2), k / M);
    EXPECT_EQ(*e.depth64(2, 3), k / M);
    // NaN depth: fixed point maps it to 0 (passes LESS against 0.5).
    const float nan4[4] = {std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f, 0.f};
    const auto less = deriveDepthTest({true, CompareFunc::Less, true}, DepthFormat::Fixed24);
    EXPECT_EQ(depthTestQuad(less, fb, 0, 0, nan4, 0x1), 0x1u);
    EXPECT_EQ(*fb.depth24(0, 0), 0u);
}

// ---- blending: independent double model --------------------------------------------------

double refFactor(BlendFactor f, int c, const double s[4], const double d[4], const double k[4]) {
    switch (f) {
        case BlendFactor::Zero:
            return 0;
        case BlendFactor::One:
            return 1;
        case BlendFactor::SrcColor:
            return s[c];
        case BlendFactor::OneMinusSrcColor:
            return 1 - s[c];
        case BlendFactor::DstColor:
            return d[c];
        case BlendFactor::OneMinusDstColor:
            return 1 - d[c];
        case BlendFactor::SrcAlpha:
            return s[3];
        case BlendFactor::OneMinusSrcAlpha:
            return 1 - s[3];
        case BlendFactor::DstAlpha:
            return d[3];
        case BlendFactor::OneMinusDstAlpha:
            return 1 - d[3];
        case BlendFactor::ConstantColor:
            return k[c];
        case BlendFactor::OneMinusConstantColor:
            return 1 - k[c];
        case BlendFactor::ConstantAlpha:
            return k[3];
        case BlendFactor::OneMinusConstantAlpha:
            return 1 - k[3];
        case BlendFactor::SrcAlphaSaturate:
            return c == 3 ? 1.0 : std::min(s[3], 1 - d[3]);
    }
    return 0;
}

// GL blending "as if in floating point" on k/255 operands, clamped, rounded to nearest.
// (No ties can occur: the exact result times 255 is N/255 with integer N.)
int refBlend8(BlendEquation eq, BlendFactor sf, BlendFactor df, int c, const int s8[4],
              const int d8[4], const int k8[4]) {
    double s[4], d[4], k[4];
    for (int i = 0; i < 4; ++i) {
        s[i] = s8[i] / 255.0;
        d[i] = d8[i] / 255.0;
        k[i] = k8[i] / 255.0;
    }
    const double fs = refFactor(sf, c, s, d, k), fd = refFactor(df, c, s, d, k);
    double v = 0;
    switch (eq) {
        case BlendEquation::Add:
            v = s[c] * fs + d[c] * fd;
            break;
        case BlendEquation::Subtract:
            v = s[c] * fs - d[c] * fd;
            break;
        case BlendEquation::ReverseSubtract:
            v = d[c] * fd - s[c] * fs;
            break;
        case BlendEquation::Min:
            v = std::min(s[c], d[c]);
            break;
        case BlendEquation::Max:
            v = std::max(s[c], d[c]);
            break;
    }
    v = std::clamp(v, 0.0, 1.0);
    return static_cast<int>(std::floor(v * 255.0 + 0.5));
}

struct CommonMode {
    const char* name;
    BlendEquation eq;
    BlendFactor src, dst;
};
constexpr CommonMode kCommonModes[] = {
    {"ONE/ONE_MINUS_SRC_ALPHA", BlendEquation::Add, BlendFactor::One,
     BlendFactor::OneMinusSrcAlpha},
    {"SRC_ALPHA/ONE_MINUS_SRC_ALPHA", BlendEquation::Add, BlendFactor::SrcAlpha,
     BlendFactor::OneMinusSrcAlpha},
    {"ONE/ONE", BlendEquation::Add, BlendFactor::One, BlendFactor::One},
    {"DST_COLOR/ZERO", BlendEquation::Add, BlendFactor::DstColor, BlendFactor::Zero},
    {"MIN", BlendEquation::Min, BlendFactor::One, BlendFactor::One},
    {"MAX", BlendEquation::Max, BlendFactor::One, BlendFactor::One},
    {"SUBTRACT ONE/ONE", BlendEquation::Subtract, BlendFactor::One, BlendFactor::One},
};

BlendState uniformBlend(BlendEquation eq, BlendFactor src, BlendFactor dst) {
    BlendState b;
    b.enabled = true;
    b.equationRgb = b.equationAlpha = eq;
    b.srcRgb = b.srcAlpha = src;
    b.dstRgb = b.dstAlpha = dst;
    return b;
}

// Destination layout of the exhaustive tests: a 256×2 RGBA8 buffer, pixel (x, y) has
// rgb = x and alpha = x (row 0) or 255 − x (row 1).
Framebuffer exhaustiveDestination() {
    Framebuffer fb(256, 2);
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 256; ++x) {
            uint8_t* p = fb.rgba8(x, y);
            p[0] = p[1] = p[2] = static_cast<uint8_t>(x);
            p[3] = static_cast<uint8_t>(y ? 255 - x : x);
        }
    return fb;
}

// Runs `fn` over the whole destination for source alpha `as` and source red s0 (row 0) /
// s0 + 128 (row 1); green = 255 − red, blue = red ^ 0xA5. Together the loops over as and s0
// cover every (source, destination, source alpha) triple on every channel.
template <typename Fn>
void drawExhaustivePass(Fn fn, const ColorWriteParams& p, Framebuffer& fb, int as, int s0) {
    QuadColor<float> col{};
    for (int l = 0; l < 4; ++l) {
        const int r = (l >> 1) ? s0 + 128 : s0;
        col.r[l] = static_cast<float>(r) / 255.f;
        col.g[l] = static_cast<float>(255 - r) / 255.f;
        col.b[l] = static_cast<float>(r ^ 0xA5) / 255.f;
        col.a[l] = static_cast<float>(as) / 255.f;
    }
    for (int x = 0; x < 256; x += 2) fn(p, fb, x, 0, col, 0xFu);
}

TEST(Blend, ExhaustiveCommonModesMatchIndependentModel) {
    const Framebuffer init = exhaustiveDestination();
    std::vector<uint8_t> table(256 * 256 * 256);  // [as][s][d] → result
    const int k0[4] = {0, 0, 0, 0};
    for (const auto& m : kCommonModes) {
        for (int as = 0; as < 256; ++as)
            for (int sv = 0; sv < 256; ++sv)
                for (int dv = 0; dv < 256; ++dv) {
                    const int s8[4] = {sv, 0, 0, as}, d8[4] = {dv, 0, 0, 0};
                    table[(static_cast<size_t>(as) * 256 + static_cast<size_t>(sv)) * 256 +
                          static_cast<size_t>(dv)] =
                        static_cast<uint8_t>(refBlend8(m.eq, m.src, m.dst, 0, s8, d8, k0));
                }
        auto T = [&](int as, int sv, int dv) {
            return table[(static_cast<size_t>(as) * 256 + static_cast<size_t>(sv)) * 256 +
                         static_cast<size_t>(dv)];
        };
        const auto p = deriveColorWrite(uniformBlend(m.eq, m.src, m.dst), ColorFormat::RGBA8);
        int64_t checked = 0;
        for (int as = 0; as < 256; ++as) {
            for (int s0 = 0; s0 < 128; ++s0) {
                Framebuffer fb = init;
                drawExhaustivePass(&writeColorQuadGeneric<float>, p, fb, as, s0);
                for (int y = 0; y < 2; ++y)
                    for (int x = 0; x < 256; ++x) {
                        const int r = y ? s0 + 128 : s0;
                        const int ad = y ? 255 - x : x;
                        const uint8_t* px = fb.rgba8(x, y);
                        const uint8_t want[4] = {T(as, r, x), T(as, 255 - r, x), T(as, r ^ 0xA5, x),
                                                 T(as, as, ad)};
                        if (std::memcmp(px, want, 4) != 0) {
                            FAIL() << m.name << " as=" << as << " s=" << r << " d=" << x
                                   << " ad=" << ad << " got (" << int(px[0]) << "," << int(px[1])
                                   << "," << int(px[2]) << "," << int(px[3]) << ") want ("
                                   << int(want[0]) << "," << int(want[1]) << "," << int(want[2])
                                   << "," << int(want[3]) << ")";
                        }
                        checked += 4;
                    }
            }
        }
        EXPECT_EQ(checked, int64_t{256} * 128 * 512 * 4) << m.name;
    }
}

TEST(Blend, Modulate8EqualsTheBinary32ProductReencodedForEveryPair) {
    // The fused device routines rely on both identities (pipeline/device/fused.cpp).
    int mismatches = 0;
    for (int a = 0; a < 256; ++a) {
        const float fa = decodeUnorm8(static_cast<uint8_t>(a));
        ASSERT_EQ(encodeUnorm8(fa), a);  // encode(decode(k)) = k
        for (int b = 0; b < 256; ++b) {
            const float p = fa * decodeUnorm8(static_cast<uint8_t>(b));
            if (encodeUnorm8(p) != modulate8(a, b)) ++mismatches;
        }
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_EQ(modulate8(255, 255), 255);
    EXPECT_EQ(modulate8(128, 255), 128);
    EXPECT_EQ(modulate8(1, 127), 0);  // 127/255 < ½
    EXPECT_EQ(modulate8(1, 128), 1);  // 128/255 > ½
}

TEST(Blend, FastPathsAreBitIdenticalToGenericOverAllInputs) {
    const Framebuffer init = exhaustiveDestination();
    int fastPaths = 0;
    for (const auto& m : kCommonModes) {
        const auto p = deriveColorWrite(uniformBlend(m.eq, m.src, m.dst), ColorFormat::RGBA8);
        const ColorWriteFn<float> fast = chooseColorWrite<float>(p);
        if (fast == &writeColorQuadGeneric<float>) continue;
        ++fastPaths;
        for (int as = 0; as < 256; ++as) {
            for (int s0 = 0; s0 < 128; ++s0) {
                Framebuffer a = init, b = init;
                drawExhaustivePass(fast, p, a, as, s0);
                drawExhaustivePass(&writeColorQuadGeneric<float>, p, b, as, s0);
                if (!(a == b)) FAIL() << m.name << " as=" << as << " s0=" << s0;
            }
        }
    }
    EXPECT_EQ(fastPaths, 3);  // OVER (premultiplied), SRC_ALPHA over, additive
    // The scalar helper too, over every (s, d, as).
    for (int as = 0; as < 256; ++as)
        for (int s = 0; s < 256; ++s)
            for (int d = 0; d < 256; ++d)
                if (blend8OneInvSrcAlpha(s, d, as) != blend8(BlendEquation::Add, s, d, 255,
                                                             255 - as, BlendArith8::Exact,
                                                             FixRound::NearestHalfUp, -1))
                    FAIL() << s << " " << d << " " << as;
}

TEST(Blend, PlainWriteFastPathMatchesGenericOnRandomFloats) {
    std::mt19937_64 rng(kSeed);
    std::uniform_real_distribution<float> v(-0.2f, 1.2f);
    const auto p = deriveColorWrite(BlendState{}, ColorFormat::RGBA8);
    ASSERT_NE(chooseColorWrite<float>(p), &writeColorQuadGeneric<float>);
    ASSERT_NE(chooseColorWrite<double>(p), &writeColorQuadGeneric<double>);
    Framebuffer a(2, 2), b(2, 2);
    for (int i = 0; i < 200000; ++i) {
        QuadColor<float> c{};
        QuadColor<double> cd{};
        for (int l = 0; l < 4; ++l) {
            c.r[l] = v(rng);
            c.g[l] = v(rng);
            c.b[l] = v(rng);
            c.a[l] = v(rng);
            cd.r[l] = static_cast<double>(c.r[l]);
            cd.g[l] = static_cast<double>(c.g[l]);
            cd.b[l] = static_cast<double>(c.b[l]);
            cd.a[l] = static_cast<double>(c.a[l]);
        }
        const uint32_t mask = static_cast<uint32_t>(i) & 0xF;
        chooseColorWrite<float>(p)(p, a, 0, 0, c, mask);
        writeColorQuadGeneric<float>(p, b, 0, 0, c, mask);
        ASSERT_TRUE(a == b) << i;
        chooseColorWrite<double>(p)(p, a, 0, 0, cd, mask);
        writeColorQuadGeneric<double>(p, b, 0, 0, cd, mask);
        ASSERT_TRUE(a == b) << i;
    }
}

TEST(Blend, RandomStateMatchesIndependentModelForEveryFactorAndEquation) {
    std::mt19937_64 rng(kSeed + 1);
    std::uniform_int_distribution<int> byte(0, 255), eqDist(0, 4), srcF(0, 14), dstF(0, 13);
    for (int i = 0; i < 200000; ++i) {
        BlendState b;
        b.enabled = true;
        b.equationRgb = static_cast<BlendEquation>(eqDist(rng));
        b.equationAlpha = static_cast<BlendEquation>(eqDist(rng));
        b.srcRgb = static_cast<BlendFactor>(srcF(rng));
        b.srcAlpha = static_cast<BlendFactor>(srcF(rng));
        b.dstRgb = static_cast<BlendFactor>(dstF(rng));
        b.dstAlpha = static_cast<BlendFactor>(dstF(rng));
        int k8[4], s8[4], d8[4];
        for (int c = 0; c < 4; ++c) {
            k8[c] = byte(rng);
            s8[c] = byte(rng);
            d8[c] = byte(rng);
            b.constant[static_cast<size_t>(c)] = static_cast<float>(k8[c]) / 255.f;
        }
        const auto p = deriveColorWrite(b, ColorFormat::RGBA8);
        Framebuffer fb(2, 2);
        for (int c = 0; c < 4; ++c) fb.rgba8(1, 1)[c] = static_cast<uint8_t>(d8[c]);
        QuadColor<float> col{};
        col.r[3] = static_cast<float>(s8[0]) / 255.f;
        col.g[3] = static_cast<float>(s8[1]) / 255.f;
        col.b[3] = static_cast<float>(s8[2]) / 255.f;
        col.a[3] = static_cast<float>(s8[3]) / 255.f;
        chooseColorWrite<float>(p)(p, fb, 0, 0, col, 0x8u);
        for (int c = 0; c < 4; ++c) {
            const bool alpha = c == 3;
            const int want =
                refBlend8(alpha ? b.equationAlpha : b.equationRgb, alpha ? b.srcAlpha : b.srcRgb,
                          alpha ? b.dstAlpha : b.dstRgb, c, s8, d8, k8);
            ASSERT_EQ(fb.rgba8(1, 1)[c], want) << "sample " << i << " channel " << c << " eq "
                                               << toString(alpha ? b.equationAlpha : b.equationRgb)
                                               << " " << toString(alpha ? b.srcAlpha : b.srcRgb)
                                               << "/" << toString(alpha ? b.dstAlpha : b.dstRgb);
        }
        ASSERT_EQ(fb.rgba8(0, 0)[0], 0);  // masked-out lane untouched
    }
}

TEST(Blend, SpecCases) {  // §8 tests
    // FUNC_SUBTRACT with Cs·S < Cd·D → 0.
    EXPECT_EQ(blend8(BlendEquation::Subtract, 10, 200, 255, 255, BlendArith8::Exact,
                     FixRound::NearestHalfUp, -1),
              0);
    EXPECT_EQ(blend8(BlendEquation::ReverseSubtract, 200, 10, 255, 255, BlendArith8::Exact,
                     FixRound::NearestHalfUp, -1),
              0);
    // MIN / MAX ignore the factors (and their derived params normalise them away).
    const auto pm = deriveColorWrite(
        uniformBlend(BlendEquation::Min, BlendFactor::Zero, BlendFactor::Zero), ColorFormat::RGBA8);
    const auto pm2 = deriveColorWrite(
        uniformBlend(BlendEquation::Min, BlendFactor::SrcAlpha, BlendFactor::DstColor),
        ColorFormat::RGBA8);
    EXPECT_EQ(std::memcmp(&pm, &pm2, sizeof pm), 0);
    Framebuffer fb(2, 2);
    fb.clearColor({0.5, 0.2, 0.9, 0.4});
    QuadColor<float> c{};
    for (int l = 0; l < 4; ++l) {
        c.r[l] = 0.3f;
        c.g[l] = 0.6f;
        c.b[l] = 0.1f;
        c.a[l] = 0.8f;
    }
    chooseColorWrite<float>(pm)(pm, fb, 0, 0, c, 0xF);
    EXPECT_EQ(fb.rgba8(1, 0)[0], encodeUnorm8(0.3f));
    EXPECT_EQ(fb.rgba8(1, 0)[1], encodeUnorm8(0.2f));
    EXPECT_EQ(fb.rgba8(1, 0)[2], encodeUnorm8(0.1f));
    EXPECT_EQ(fb.rgba8(1, 0)[3], encodeUnorm8(0.4f));
    // SRC_ALPHA_SATURATE: alpha factor 1; rgb factor min(As, 1 − Ad).
    const auto ps = deriveColorWrite(
        uniformBlend(BlendEquation::Add, BlendFactor::SrcAlphaSaturate, BlendFactor::Zero),
        ColorFormat::RGBA8);
    Framebuffer f2(2, 2);
    f2.clearColor({0, 0, 0, 0.75});  // Ad = 191: 1 − Ad = 64/255 < As
    chooseColorWrite<float>(ps)(ps, f2, 0, 0, c, 0xF);
    EXPECT_EQ(f2.rgba8(0, 0)[3], encodeUnorm8(0.8f));  // A·1
    const int s8[4] = {encodeUnorm8(0.3f), encodeUnorm8(0.6f), encodeUnorm8(0.1f),
                       encodeUnorm8(0.8f)};
    const int d8[4] = {0, 0, 0, 191}, k0[4] = {0, 0, 0, 0};
    EXPECT_EQ(f2.rgba8(0, 0)[1], refBlend8(BlendEquation::Add, BlendFactor::SrcAlphaSaturate,
                                           BlendFactor::Zero, 1, s8, d8, k0));
    EXPECT_EQ(f2.rgba8(0, 0)[1], (153 * 64 * 2 + 255) / 510);
    // Colorub(128) survives an RGBA8 round trip bit-exactly (blending ONE/ZERO and plain).
    Framebuffer f3(2, 2);
    QuadColor<float> c128{};
    for (int l = 0; l < 4; ++l) c128.r[l] = c128.g[l] = c128.b[l] = c128.a[l] = decodeUnorm8(128);
    const auto one = deriveColorWrite(
        uniformBlend(BlendEquation::Add, BlendFactor::One, BlendFactor::Zero), ColorFormat::RGBA8);
    writeColorQuadGeneric<float>(one, f3, 0, 0, c128, 0xF);
    EXPECT_EQ(f3.rgba8(1, 1)[2], 128);
    EXPECT_EQ(f3.readBack().at(0, 0)[0], decodeUnorm8(128));
    // SRC_ALPHA_SATURATE is a source factor only.
    EXPECT_THROW(deriveColorWrite(uniformBlend(BlendEquation::Add, BlendFactor::One,
                                               BlendFactor::SrcAlphaSaturate),
                                  ColorFormat::RGBA8),
                 UnsupportedError);
}

TEST(Blend, DisabledStateIsNormalisedAndColorMaskApplies) {
    BlendState weird;
    weird.srcRgb = BlendFactor::DstColor;
    weird.equationAlpha = BlendEquation::Max;
    weird.constant = {0.3f, 0.3f, 0.3f, 0.3f};
    const auto a = deriveColorWrite(weird, ColorFormat::RGBA8);
    const auto b = deriveColorWrite(BlendState{}, ColorFormat::RGBA8);
    EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0);
    BlendState masked = uniformBlend(BlendEquation::Add, BlendFactor::One, BlendFactor::One);
    masked.colorMask = {true, false, true, false};
    const auto pm = deriveColorWrite(masked, ColorFormat::RGBA8);
    EXPECT_EQ(chooseColorWrite<float>(pm), &writeColorQuadGeneric<float>);
    Framebuffer fb(2, 2);
    fb.clearColor({0.1, 0.1, 0.1, 0.1});  // 26
    QuadColor<float> c{};
    for (int l = 0; l < 4; ++l) c.r[l] = c.g[l] = c.b[l] = c.a[l] = 0.2f;  // 51
    chooseColorWrite<float>(pm)(pm, fb, 0, 0, c, 0xF);
    EXPECT_EQ(fb.rgba8(0, 1)[0], 26 + 51);
    EXPECT_EQ(fb.rgba8(0, 1)[1], 26);
    EXPECT_EQ(fb.rgba8(0, 1)[2], 26 + 51);
    EXPECT_EQ(fb.rgba8(0, 1)[3], 26);
    Framebuffer h(2, 2, ColorFormat::RGBA16F);
    const auto ph = deriveColorWrite(masked, ColorFormat::RGBA16F);
    chooseColorWrite<float>(ph)(ph, h, 0, 0, c, 0xF);
    EXPECT_EQ(decodeHalf(h.rgba16f(1, 1)[0]), quantizeHalf(0.2f));
    EXPECT_EQ(h.rgba16f(1, 1)[1], 0);
}

TEST(Blend, HardwareApproximationStaysWithinOneLsb) {
    // ONE/ZERO is the identity in both arithmetics.
    for (int s = 0; s < 256; ++s) {
        EXPECT_EQ(blend8(BlendEquation::Add, s, 77, 255, 0, BlendArith8::HwApprox,
                         FixRound::NearestHalfUp, -1),
                  s);
    }
    int64_t differ = 0;
    for (int as = 0; as < 256; ++as)
        for (int s = 0; s < 256; ++s)
            for (int d = 0; d < 256; ++d) {
                const int hw = blend8(BlendEquation::Add, s, d, 255, 255 - as,
                                      BlendArith8::HwApprox, FixRound::NearestHalfUp, -1);
                const int ex = blend8OneInvSrcAlpha(s, d, as);
                if (std::abs(hw - ex) > 1) FAIL() << s << " " << d << " " << as;
                differ += hw != ex;
            }
    // A genuinely different (truncating) arithmetic: many results differ by one LSB.
    EXPECT_GT(differ, 1000000);
    // d = 200 under as = 128: F' = 127 → (200·127) >> 8 = 99 (exact: round(99.6) = 100).
    EXPECT_EQ(blend8(BlendEquation::Add, 0, 200, 255, 127, BlendArith8::HwApprox,
                     FixRound::NearestHalfUp, -1),
              99);
    EXPECT_EQ(blend8OneInvSrcAlpha(0, 200, 128), 100);
    EXPECT_EQ(blend8(BlendEquation::Subtract, 10, 200, 255, 255, BlendArith8::HwApprox,
                     FixRound::NearestHalfUp, -1),
              0);
    EXPECT_EQ(blend8(BlendEquation::ReverseSubtract, 10, 200, 255, 255, BlendArith8::HwApprox,
                     FixRound::NearestHalfUp, -1),
              190);
    EXPECT_EQ(blend8(BlendEquation::Max, 10, 200, 0, 0, BlendArith8::HwApprox,
                     FixRound::NearestHalfUp, -1),
              200);
    // Dithered: 127/256 of an LSB rounds up on 8 of the 16 thresholds, as in Exact.
    int up = 0, upExact = 0;
    for (int B = 0; B < 16; ++B) {
        up += blend8(BlendEquation::Add, 0, 1, 255, 127, BlendArith8::HwApprox,
                     FixRound::NearestHalfUp, B);
        upExact += blend8(BlendEquation::Add, 0, 1, 255, 127, BlendArith8::Exact,
                          FixRound::NearestHalfUp, B);
    }
    EXPECT_EQ(up, 8);
    EXPECT_EQ(upExact, 8);
    BlendKnobs hw;
    hw.arith8 = BlendArith8::HwApprox;
    const auto p = deriveColorWrite(
        uniformBlend(BlendEquation::Add, BlendFactor::One, BlendFactor::OneMinusSrcAlpha),
        ColorFormat::RGBA8, hw);
    EXPECT_EQ(chooseColorWrite<float>(p), &writeColorQuadGeneric<float>);
}

// ---- dithering -------------------------------------------------------------------------------

TEST(Dither, DisabledIsExactOnGridAndOrderedDitherAveragesOver4x4) {
    std::vector<int> seen(16, 0);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) ++seen[static_cast<size_t>(ditherThreshold(x, y))];
    for (int v : seen) EXPECT_EQ(v, 1);  // a permutation of 0..15
    EXPECT_EQ(ditherThreshold(5, 6), ditherThreshold(1, 2));
    BlendState on;
    on.dither = true;
    const auto p = deriveColorWrite(on, ColorFormat::RGBA8);
    const auto off = deriveColorWrite(BlendState{}, ColorFormat::RGBA8);
    EXPECT_EQ(chooseColorWrite<float>(p), &writeColorQuadGeneric<float>);
    // Grid values are unchanged with dithering on or off (internal m = buffer bits, so the
    // "disabled → truncate" rule is a no-op after §2.14.9 rounding).
    for (int k = 0; k < 256; ++k) {
        for (const auto* params : {&p, &off}) {
            Framebuffer fb(4, 4);
            QuadColor<float> c{};
            for (int l = 0; l < 4; ++l)
                c.r[l] = c.g[l] = c.b[l] = c.a[l] = decodeUnorm8(static_cast<uint8_t>(k));
            for (int y = 0; y < 4; y += 2)
                for (int x = 0; x < 4; x += 2)
                    writeColorQuadGeneric<float>(*params, fb, x, y, c, 0xF);
            for (int y = 0; y < 4; ++y)
                for (int x = 0; x < 4; ++x) ASSERT_EQ(fb.rgba8(x, y)[0], k);
        }
    }
    // Between grid values each pixel picks ⌈c⌉−1 or ⌈c⌉, and over a 4×4 tile exactly
    // 16·frac pixels round up.
    for (int k = 0; k < 255; ++k) {
        for (int q = 1; q < 16; ++q) {
            const double v = (k + q / 16.0) / 255.0;
            Framebuffer fb(4, 4);
            QuadColor<double> c{};
            for (int l = 0; l < 4; ++l) c.r[l] = c.g[l] = c.b[l] = c.a[l] = v;
            for (int y = 0; y < 4; y += 2)
                for (int x = 0; x < 4; x += 2) writeColorQuadGeneric<double>(p, fb, x, y, c, 0xF);
            int up = 0;
            for (int y = 0; y < 4; ++y)
                for (int x = 0; x < 4; ++x) {
                    const int got = fb.rgba8(x, y)[0];
                    ASSERT_TRUE(got == k || got == k + 1) << k << " " << q;
                    up += got == k + 1;
                }
            ASSERT_EQ(up, q) << k << " " << q;
        }
    }
    // Dithering the blend result: OVER with As = 128, s = 0, d = 1 gives 127/255 of an LSB:
    // rounding makes 0 everywhere, the dither sets 8 of 16 pixels to 1.
    BlendState over =
        uniformBlend(BlendEquation::Add, BlendFactor::One, BlendFactor::OneMinusSrcAlpha);
    over.dither = true;
    const auto po = deriveColorWrite(over, ColorFormat::RGBA8);
    Framebuffer fb(4, 4);
    fb.clearColor({1.0 / 255.0, 0, 0, 0});
    QuadColor<float> c{};
    for (int l = 0; l < 4; ++l) c.a[l] = decodeUnorm8(128);
    for (int y = 0; y < 4; y += 2)
        for (int x = 0; x < 4; x += 2) writeColorQuadGeneric<float>(po, fb, x, y, c, 0xF);
    int ones = 0;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) ones += fb.rgba8(x, y)[0];
    EXPECT_EQ(ones, 8);
    // Float buffers ignore dithering.
    EXPECT_EQ(deriveColorWrite(over, ColorFormat::RGBA16F).dither, 0);
}

// ---- float buffers (§9) ----------------------------------------------------------------------

TEST(FloatBlend, Fp16IsUnclampedRoundsOnceAndOverflowsToInf) {
    const auto add = uniformBlend(BlendEquation::Add, BlendFactor::One, BlendFactor::One);
    const auto p = deriveColorWrite(add, ColorFormat::RGBA16F);
    Framebuffer fb(2, 2, ColorFormat::RGBA16F);
    fb.clearColor({0.75, 40000.0, -1.0, std::numeric_limits<double>::quiet_NaN()});
    QuadColor<float> c{};
    for (int l = 0; l < 4; ++l) {
        c.r[l] = 0.75f;
        c.g[l] = 40000.f;
        c.b[l] = -0.25f;
        c.a[l] = 1.f;
    }
    chooseColorWrite<float>(p)(p, fb, 0, 0, c, 0xF);
    EXPECT_EQ(decodeHalf(fb.rgba16f(0, 0)[0]), 1.5f);  // stays unclamped
    EXPECT_EQ(decodeHalf(fb.rgba16f(0, 0)[1]), std::numeric_limits<float>::infinity());
    EXPECT_EQ(decodeHalf(fb.rgba16f(0, 0)[2]), -1.25f);
    EXPECT_TRUE(std::isnan(decodeHalf(fb.rgba16f(0, 0)[3])));  // NaN propagates
    // OVER in binary32 from the decoded fp16 destination, one RNE rounding at the end.
    const auto over = deriveColorWrite(
        uniformBlend(BlendEquation::Add, BlendFactor::One, BlendFactor::OneMinusSrcAlpha),
        ColorFormat::RGBA16F);
    Framebuffer f2(2, 2, ColorFormat::RGBA16F);
    f2.clearColor({0.3, 0.3, 0.3, 0.3});
    QuadColor<float> s{};
    for (int l = 0; l < 4; ++l) {
        s.r[l] = 0.1f;
        s.a[l] = 0.7f;
    }
    writeColorQuadGeneric<float>(over, f2, 0, 0, s, 0xF);
    const float d = decodeHalf(encodeHalf(0.3));
    EXPECT_EQ(f2.rgba16f(1, 0)[0], encodeHalf(0.1f + d * (1.f - 0.7f)));
    EXPECT_EQ(f2.rgba16f(1, 0)[3], encodeHalf(0.7f + d * (1.f - 0.7f)));
    // Plain writes to float buffers are unclamped too.
    const auto plain = deriveColorWrite(BlendState{}, ColorFormat::RGBA32F);
    Framebuffer f3(2, 2, ColorFormat::RGBA32F);
    QuadColor<float> big{};
    for (int l = 0; l < 4; ++l) big.r[l] = 7.5f;
    chooseColorWrite<float>(plain)(plain, f3, 0, 0, big, 0xF);
    EXPECT_EQ(f3.rgba32f(1, 1)[0], 7.5f);
    // The binary64 buffer blends in binary64.
    const auto pe = deriveColorWrite(add, ColorFormat::RGBA64F);
    Framebuffer f4(2, 2, ColorFormat::RGBA64F, DepthFormat::Float64);
    f4.clearColor({0.1, 0, 0, 0});
    QuadColor<double> cd{};
    for (int l = 0; l < 4; ++l) cd.r[l] = 0.2;
    chooseColorWrite<double>(pe)(pe, f4, 0, 0, cd, 0xF);
    EXPECT_EQ(f4.rgba64f(0, 0)[0], 0.1 + 0.2);
}

// Both RGBA16F OVER routines, scalar and F16C (where the CPU has it), float and double
// fragment colours.
TEST(FloatBlend, Fp16OverFastPathIsBitIdenticalToGeneric) {
    const auto p = deriveColorWrite(
        uniformBlend(BlendEquation::Add, BlendFactor::One, BlendFactor::OneMinusSrcAlpha),
        ColorFormat::RGBA16F);
    if (f16cAvailable()) {
        EXPECT_NE(chooseColorWrite<float>(p, true), chooseColorWrite<float>(p, false));
    }
    for (const bool hardwareHalf : {false, true}) {
        if (hardwareHalf && !f16cAvailable()) continue;
        SCOPED_TRACE(hardwareHalf ? "F16C" : "scalar");
        const ColorWriteFn<float> fast = chooseColorWrite<float>(p, hardwareHalf);
        const ColorWriteFn<double> fastD = chooseColorWrite<double>(p, hardwareHalf);
        ASSERT_NE(fast, &writeColorQuadGeneric<float>);
        ASSERT_NE(fastD, &writeColorQuadGeneric<double>);
        std::mt19937_64 rng(kSeed + 2);
        std::uniform_int_distribution<uint32_t> word;
        std::uniform_real_distribution<float> unit(-0.25f, 1.25f);
        const float specials[] = {0.f,
                                  -0.f,
                                  1.f,
                                  65504.f,
                                  -65504.f,
                                  1e-8f,
                                  std::numeric_limits<float>::infinity(),
                                  std::numeric_limits<float>::quiet_NaN()};
        // Every destination half pattern (all 4 channels), against varied sources.
        Framebuffer a(256, 2, ColorFormat::RGBA16F), b(256, 2, ColorFormat::RGBA16F);
        for (int pass = 0; pass < 256; ++pass) {  // 128 × 512 pixels = every pattern, twice
            for (int y = 0; y < 2; ++y)
                for (int x = 0; x < 256; ++x)
                    for (int c = 0; c < 4; ++c) {
                        const auto h =
                            static_cast<uint16_t>(((pass % 128 * 2 + y) * 256 + x) ^ (c * 0x1111));
                        a.rgba16f(x, y)[c] = b.rgba16f(x, y)[c] = h;
                    }
            QuadColor<float> col{};
            QuadColor<double> cd{};
            for (int l = 0; l < 4; ++l) {
                col.r[l] = pass % 8 == 0 ? specials[(pass / 8 + l) % 8] : unit(rng);
                col.g[l] = unit(rng);
                col.b[l] = std::bit_cast<float>(word(rng));  // any binary32, NaNs included
                col.a[l] = pass % 5 == 0 ? specials[(pass + l) % 8] : unit(rng);
                // binary64 colours that round to binary32 (ties and denormals among them)
                cd.r[l] = static_cast<double>(col.r[l]) * (1.0 + 0x1p-24);
                cd.g[l] = static_cast<double>(col.g[l]) + 0x1p-140;
                cd.b[l] = static_cast<double>(col.b[l]);
                cd.a[l] = static_cast<double>(col.a[l]) * (1.0 - 0x1p-25);
            }
            for (int x = 0; x < 256; x += 2) {
                const uint32_t mask = static_cast<uint32_t>(x) & 0xF;
                if (pass < 128) {
                    fast(p, a, x, 0, col, mask);
                    writeColorQuadGeneric<float>(p, b, x, 0, col, mask);
                } else {
                    fastD(p, a, x, 0, cd, mask);
                    writeColorQuadGeneric<double>(p, b, x, 0, cd, mask);
                }
            }
            ASSERT_TRUE(a == b) << "pass " << pass;
        }
    }
}

TEST(FloatBlend, ProfileRulesRejectBlendingWhereHardwareCouldNot) {
    const auto add = uniformBlend(BlendEquation::Add, BlendFactor::One, BlendFactor::One);
    BlendKnobs nv3x;
    nv3x.floatBlend = FloatBlend::None;
    BlendKnobs nv40;
    nv40.floatBlend = FloatBlend::Half;
    EXPECT_THROW(deriveColorWrite(add, ColorFormat::RGBA16F, nv3x), UnsupportedError);
    EXPECT_THROW(deriveColorWrite(add, ColorFormat::RGBA32F, nv3x), UnsupportedError);
    EXPECT_NO_THROW(deriveColorWrite(add, ColorFormat::RGBA8, nv3x));
    EXPECT_NO_THROW(deriveColorWrite(BlendState{}, ColorFormat::RGBA32F, nv3x));  // no blend
    EXPECT_NO_THROW(deriveColorWrite(add, ColorFormat::RGBA16F, nv40));
    EXPECT_THROW(deriveColorWrite(add, ColorFormat::RGBA32F, nv40), UnsupportedError);
    try {
        deriveColorWrite(add, ColorFormat::RGBA16F, nv3x);
        FAIL() << "accepted";
    } catch (const UnsupportedError& e) {
        EXPECT_NE(std::string(e.what()).find("blend.float=none"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace tetrast::raster
