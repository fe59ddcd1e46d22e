// The SIMD fixed-format LINEAR samplers of raster/texture/ against the generic routine
// (sampleGeneric, Int128 sums) bit for bit — random and adversarial coordinates (texel
// centres, half-way points, weight-rounding ties and their neighbours, ±0, out of range, huge,
// NaN, ±inf, denormals), non-power-of-two and 1-texel axes, weightBits 1..8, every consumer
// and signed decode — plus closed-form values (cube centres with half-up ties).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "raster/texture.h"

namespace tetrast::raster {
namespace {

constexpr uint64_t kSeed = 424242;

SamplerState edgeLinear() {
    SamplerState s;
    s.minFilter = s.magFilter = TexFilter::Linear;
    s.wrap = {WrapMode::ClampToEdge, WrapMode::ClampToEdge, WrapMode::ClampToEdge};
    return s;
}

Texture makeHilo(TexTarget target, TexFormat fmt, int w, int h, int d,
                 const std::vector<uint16_t>& codes) {
    Texture tex(target, fmt, w, h, d);
    std::vector<uint8_t> raw(tex.texelCount() * 4);
    EXPECT_EQ(codes.size() * 2, raw.size());
    std::memcpy(raw.data(), codes.data(), raw.size());
    tex.uploadRaw(raw);
    return tex;
}

// Coordinates on one axis of n texels that stress the fixed-point axis setup: texel centres,
// texel edges (half-way between centres), u − ½ on a weight-rounding tie k + ½ (in units of
// 2^−bits) and the floats next to all of these, the edges of [0, 1], and specials.
std::vector<float> adversarialCoords(int n, int bits) {
    std::vector<float> v;
    const float nn = static_cast<float>(n);
    auto around = [&](float s) {
        v.push_back(s);
        v.push_back(std::nextafter(s, -1e9f));
        v.push_back(std::nextafter(s, 1e9f));
    };
    for (int i = 0; i <= n && i < 6; ++i) {
        around((static_cast<float>(i) + 0.5f) / nn);  // texel centre
        around(static_cast<float>(i) / nn);           // between centres: α = ½
        const float tie =
            0.5f + static_cast<float>(i) +
            (static_cast<float>(i % (1 << bits)) + 0.5f) / static_cast<float>(1 << bits);
        around(tie / nn);
    }
    around(1.f - 0.5f / nn);
    const float inf = std::numeric_limits<float>::infinity();
    for (float s :
         {0.f, -0.f, 1.f, -1e-30f, 1e-40f, -0.5f, 1.5f, 2.f, -3.f, 1e30f, -1e30f, 16777216.f,
          -16777216.f, 3e38f, inf, -inf, std::numeric_limits<float>::quiet_NaN()})
        v.push_back(s);
    return v;
}

uint32_t bits(float x) { return std::bit_cast<uint32_t>(x); }

// Samples every lane with sampleQuad and sampleTrilinearHilo16 and compares both with
// sampleGeneric bit for bit (a −0 versus +0 difference fails too).
void expectQuadMatchesGeneric(const SamplerParams& p, const Texture& tex,
                              const QuadCoords<float>& c, const char* what) {
    QuadColor<float> viaQuad{}, direct{};
    sampleQuad(p, tex, c, viaQuad);
    const bool applies = trilinearHilo16FastPathApplies(p);
    if (applies) sampleTrilinearHilo16(p, tex, c, direct);
    for (int l = 0; l < 4; ++l) {
        const auto g = sampleGeneric<float>(p, tex, c.s[l], c.t[l], c.r[l], true);
        const float q[4] = {viaQuad.r[l], viaQuad.g[l], viaQuad.b[l], viaQuad.a[l]};
        const float f[4] = {direct.r[l], direct.g[l], direct.b[l], direct.a[l]};
        for (int k = 0; k < 4; ++k) {
            ASSERT_EQ(bits(q[k]), bits(g[static_cast<size_t>(k)]))
                << what << " sampleQuad lane " << l << " comp " << k << " coords (" << c.s[l]
                << ", " << c.t[l] << ", " << c.r[l] << ") got " << q[k] << " want "
                << g[static_cast<size_t>(k)];
            if (applies) {
                ASSERT_EQ(bits(f[k]), bits(g[static_cast<size_t>(k)]))
                    << what << " direct lane " << l << " comp " << k << " coords (" << c.s[l]
                    << ", " << c.t[l] << ", " << c.r[l] << ")";
            }
        }
    }
}

// Runs body once per HILO16 routine this machine has (baseline, AVX2), then restores the
// routine in use.
template <typename F>
void forEachHiloSimd(F&& body) {
    const HiloSimd saved = hilo16SimdLevel();
    int ran = 0;
    for (HiloSimd level : {HiloSimd::Baseline, HiloSimd::Avx2}) {
        if (!setHilo16SimdLevel(level)) continue;
        SCOPED_TRACE(level == HiloSimd::Avx2 ? "AVX2 routine" : "baseline routine");
        ++ran;
        body();
        if (::testing::Test::HasFatalFailure()) break;
    }
    EXPECT_GE(ran, 1);
    setHilo16SimdLevel(saved);
}

TEST(TextureSampler, Hilo16SimdLevelSwitches) {
    const HiloSimd saved = hilo16SimdLevel();
    ASSERT_TRUE(setHilo16SimdLevel(HiloSimd::Baseline));
    EXPECT_EQ(hilo16SimdLevel(), HiloSimd::Baseline);
    if (setHilo16SimdLevel(HiloSimd::Avx2)) {
        EXPECT_EQ(hilo16SimdLevel(), HiloSimd::Avx2);
        EXPECT_EQ(saved, HiloSimd::Avx2);  // the start-up choice on an AVX2 CPU
    } else {
        EXPECT_EQ(hilo16SimdLevel(), HiloSimd::Baseline);  // unchanged
    }
    setHilo16SimdLevel(saved);
}

void Hilo16EdgePathIsBitIdenticalToGenericBody() {
    std::mt19937_64 rng(kSeed);
    std::uniform_int_distribution<int> sizeDist(1, 11), bitsDist(1, 8), code(0, 65535);
    std::uniform_real_distribution<float> coord(-0.6f, 1.6f);
    const TexConsumer consumers[3] = {TexConsumer::Combiner, TexConsumer::TextureShader,
                                      TexConsumer::FragmentProgram};
    int fastCases = 0;
    for (int trial = 0; trial < 240; ++trial) {
        const TexFormat fmt = trial % 2 ? TexFormat::SIGNED_HILO16 : TexFormat::HILO16;
        const TexTarget target = trial % 6 < 3   ? TexTarget::Tex3D
                                 : trial % 6 < 5 ? TexTarget::Tex2D
                                                 : TexTarget::Tex1D;
        const int w = trial % 17 == 0 ? 1 : sizeDist(rng);
        const int h = target == TexTarget::Tex1D ? 1 : sizeDist(rng);
        const int d = target == TexTarget::Tex3D ? (trial % 7 == 0 ? 1 : sizeDist(rng)) : 1;
        std::vector<uint16_t> codes(static_cast<size_t>(w * h * d) * 2);
        const int mode = trial % 5;
        for (size_t i = 0; i < codes.size(); ++i) {
            switch (mode) {
                case 0:  // extremes: 0 / 0xFFFF checkerboard (unsigned max, signed −1)
                    codes[i] = (i / 2 + i) % 2 ? 0xFFFF : 0;
                    break;
                case 1:  // the signed boundary 0x7FFF / 0x8000
                    codes[i] = (code(rng) & 1) ? 0x8000 : 0x7FFF;
                    break;
                case 2:  // all maximal
                    codes[i] = 0xFFFF;
                    break;
                default:
                    codes[i] = static_cast<uint16_t>(code(rng));
                    break;
            }
        }
        const Texture tex = makeHilo(target, fmt, w, h, d, codes);
        TextureKnobs k;
        k.weightBits = 1 + trial % 8;
        k.signedDecode = (trial / 2) % 2 ? SignedDecode::Gl : SignedDecode::Nvidia;
        const SamplerParams p = deriveSampler(tex, edgeLinear(), k, consumers[trial % 3]);
        EXPECT_EQ(trilinearHilo16FastPathApplies(p), w >= 2) << w;
        fastCases += trilinearHilo16FastPathApplies(p) ? 1 : 0;
        const std::vector<float> adv[3] = {adversarialCoords(w, k.weightBits),
                                           adversarialCoords(h, k.weightBits),
                                           adversarialCoords(d, k.weightBits)};
        for (int i = 0; i < 60; ++i) {
            QuadCoords<float> c{};
            for (int l = 0; l < 4; ++l) {
                float* axes[3] = {c.s, c.t, c.r};
                for (int a = 0; a < 3; ++a) {
                    const auto& list = adv[a];
                    axes[a][l] = (i + l + a) % 3 == 0
                                     ? coord(rng)
                                     : list[static_cast<size_t>(rng() % list.size())];
                }
            }
            expectQuadMatchesGeneric(p, tex, c, toString(fmt));
            if (::testing::Test::HasFatalFailure()) return;
        }
        (void)bitsDist;
    }
    EXPECT_GT(fastCases, 200);
}

TEST(TextureSampler, Hilo16EdgePathIsBitIdenticalToGeneric) {
    forEachHiloSimd(Hilo16EdgePathIsBitIdenticalToGenericBody);
}

// Closed form: at the centre of a 2×2×2 volume every weight is 2^(3b−3)·… = W/8, so the
// filtered code is ⌊Σc/8 + ½⌋ (half up, also for negative signed sums), decoded c/65535
// (unsigned), c/32768 (NVIDIA signed) or (2c+1)/65535 (GL signed).
void Hilo16CubeCentreRoundsHalfUpBody() {
    // hi sums: 8·1000 + 4 (a tie: 1000.5 → 1001); lo sums 4·65535 + 4·65534 (65534.5 → 65535).
    std::vector<uint16_t> u = {1000, 65535, 1000, 65534, 1000, 65535, 1000, 65534,
                               1001, 65535, 1001, 65534, 1001, 65535, 1001, 65534};
    for (int bitsW = 1; bitsW <= 8; ++bitsW) {
        TextureKnobs k;
        k.weightBits = bitsW;
        const Texture tex = makeHilo(TexTarget::Tex3D, TexFormat::HILO16, 2, 2, 2, u);
        const SamplerParams p = deriveSampler(tex, edgeLinear(), k, TexConsumer::FragmentProgram);
        ASSERT_TRUE(trilinearHilo16FastPathApplies(p));
        QuadCoords<float> c{};
        for (int l = 0; l < 4; ++l) c.s[l] = c.t[l] = c.r[l] = 0.5f;
        c.s[3] = std::numeric_limits<float>::quiet_NaN();  // NaN → 0 → the x = 0 edge texel
        QuadColor<float> out{};
        sampleQuad(p, tex, c, out);
        EXPECT_EQ(out.r[0], 1001.f / 65535.f) << bitsW;
        EXPECT_EQ(out.g[0], 65535.f / 65535.f) << bitsW;
        EXPECT_EQ(out.b[0], 1.f);
        EXPECT_EQ(out.a[0], 1.f);
        // Lane 3 at x = texel 0: hi codes 1000,1000,1001,1001 → 1000.5 → 1001; lo all 65535.
        EXPECT_EQ(out.r[3], 1001.f / 65535.f) << bitsW;
        EXPECT_EQ(out.g[3], 1.f) << bitsW;
    }
    // Signed: hi Σ = −12 over 8 texels (−1.5 → −1), lo Σ = −4 (−0.5 → 0).
    const int16_t hs[8] = {-2, -2, -2, -2, -1, -1, -1, -1};
    const int16_t ls[8] = {-1, -1, -1, -1, 0, 0, 0, 0};
    std::vector<uint16_t> sc(16);
    for (int i = 0; i < 8; ++i) {
        sc[static_cast<size_t>(2 * i)] = static_cast<uint16_t>(hs[i]);
        sc[static_cast<size_t>(2 * i + 1)] = static_cast<uint16_t>(ls[i]);
    }
    for (SignedDecode sd : {SignedDecode::Nvidia, SignedDecode::Gl}) {
        TextureKnobs k;
        k.signedDecode = sd;
        const Texture tex = makeHilo(TexTarget::Tex3D, TexFormat::SIGNED_HILO16, 2, 2, 2, sc);
        const SamplerParams p = deriveSampler(tex, edgeLinear(), k, TexConsumer::TextureShader);
        ASSERT_TRUE(trilinearHilo16FastPathApplies(p));
        QuadCoords<float> c{};
        for (int l = 0; l < 4; ++l) c.s[l] = c.t[l] = c.r[l] = 0.5f;
        QuadColor<float> out{};
        sampleQuad(p, tex, c, out);
        const float hiWant = sd == SignedDecode::Nvidia ? -1.f / 32768.f : -1.f / 65535.f;
        const float loWant = sd == SignedDecode::Nvidia ? 0.f : 1.f / 65535.f;
        EXPECT_EQ(out.r[1], hiWant);
        EXPECT_EQ(bits(out.g[1]), bits(loWant));
        EXPECT_EQ(out.b[1], 0.f);
        EXPECT_EQ(out.a[1], 0.f);
    }
}

TEST(TextureSampler, Hilo16CubeCentreRoundsHalfUp) {
    forEachHiloSimd(Hilo16CubeCentreRoundsHalfUpBody);
}

TEST(TextureSampler, Hilo16FastPathScope) {
    const std::vector<uint16_t> codes(2 * 4 * 4 * 4, 7);
    const Texture tex = makeHilo(TexTarget::Tex3D, TexFormat::HILO16, 4, 4, 4, codes);
    EXPECT_TRUE(trilinearHilo16FastPathApplies(deriveSampler(tex, edgeLinear(), {})));
    SamplerState repeat = edgeLinear();
    repeat.wrap[2] = WrapMode::Repeat;
    EXPECT_FALSE(trilinearHilo16FastPathApplies(deriveSampler(tex, repeat, {})));
    TextureKnobs exact;
    exact.weightBits = 0;
    EXPECT_FALSE(trilinearHilo16FastPathApplies(deriveSampler(tex, edgeLinear(), exact)));
    TextureKnobs grid;
    grid.resultBits16 = 12;
    EXPECT_FALSE(trilinearHilo16FastPathApplies(deriveSampler(tex, edgeLinear(), grid)));
    const Texture rect =
        makeHilo(TexTarget::Rectangle, TexFormat::HILO16, 4, 4, 1, std::vector<uint16_t>(32, 7));
    EXPECT_FALSE(trilinearHilo16FastPathApplies(deriveSampler(rect, edgeLinear(), {})));
}

// The shared-setup pair: two lookups at the same coordinates into two textures of the same
// size (random formats HILO16 / SIGNED_HILO16, weight bits, decodes, consumers, codes) equal
// two single sampleTrilinearHilo16 calls bit for bit, and those equal sampleGeneric.
void Hilo16PairEqualsTwoSingleLookupsBody() {
    std::mt19937_64 rng(kSeed + 11);
    std::uniform_int_distribution<int> sizeDist(2, 9), code(0, 65535);
    std::uniform_real_distribution<float> coord(-0.6f, 1.6f);
    const TexConsumer consumers[3] = {TexConsumer::Combiner, TexConsumer::TextureShader,
                                      TexConsumer::FragmentProgram};
    for (int trial = 0; trial < 60; ++trial) {
        const TexTarget target = trial % 8 == 7   ? TexTarget::Tex1D
                                 : trial % 4 == 3 ? TexTarget::Tex2D
                                                  : TexTarget::Tex3D;
        const int w = sizeDist(rng), h = target == TexTarget::Tex1D ? 1 : sizeDist(rng);
        const int d = target == TexTarget::Tex3D ? sizeDist(rng) : 1;
        const TexFormat f0 = (trial & 1) ? TexFormat::SIGNED_HILO16 : TexFormat::HILO16;
        const TexFormat f1 = (trial & 2) ? TexFormat::SIGNED_HILO16 : TexFormat::HILO16;
        std::vector<uint16_t> c0(static_cast<size_t>(w * h * d) * 2), c1(c0.size());
        // Random codes, or the extremes of both formats (0, 0x7FFF, 0x8000, 0xFFFF: the
        // biased 32-bit sums of the kernel reach both ends of their range).
        const uint16_t extremes[4] = {0, 0x7FFF, 0x8000, 0xFFFF};
        const bool extreme = trial % 5 == 4;
        for (auto& v : c0) v = extreme ? extremes[rng() % 4] : static_cast<uint16_t>(code(rng));
        for (auto& v : c1) v = extreme ? extremes[rng() % 4] : static_cast<uint16_t>(code(rng));
        const Texture t0 = makeHilo(target, f0, w, h, d, c0);
        const Texture t1 = makeHilo(target, f1, w, h, d, c1);
        TextureKnobs k0, k1;
        k0.weightBits = k1.weightBits = 1 + trial % 8;
        k0.signedDecode = (trial / 4) % 2 ? SignedDecode::Gl : SignedDecode::Nvidia;
        k1.signedDecode = (trial / 8) % 2 ? SignedDecode::Gl : SignedDecode::Nvidia;
        const SamplerParams p0 = deriveSampler(t0, edgeLinear(), k0, consumers[trial % 3]);
        const SamplerParams p1 = deriveSampler(t1, edgeLinear(), k1, consumers[(trial / 3) % 3]);
        ASSERT_TRUE(hilo16PairApplies(p0, p1));
        const std::vector<float> adv[3] = {adversarialCoords(w, k0.weightBits),
                                           adversarialCoords(h, k0.weightBits),
                                           adversarialCoords(d, k0.weightBits)};
        for (int i = 0; i < 40; ++i) {
            QuadCoords<float> c{};
            float* axes[3] = {c.s, c.t, c.r};
            for (int l = 0; l < 4; ++l)
                for (int a = 0; a < 3; ++a)
                    axes[a][l] = (i + l + a) % 3 == 0
                                     ? coord(rng)
                                     : adv[a][static_cast<size_t>(rng() % adv[a].size())];
            QuadColor<float> pa{}, pb{}, sa{}, sb{};
            sampleTrilinearHilo16Pair(p0, t0, p1, t1, c, pa, pb);
            sampleTrilinearHilo16(p0, t0, c, sa);
            sampleTrilinearHilo16(p1, t1, c, sb);
            for (int l = 0; l < 4; ++l) {
                const auto g0 = sampleGeneric<float>(p0, t0, c.s[l], c.t[l], c.r[l], true);
                const auto g1 = sampleGeneric<float>(p1, t1, c.s[l], c.t[l], c.r[l], true);
                const float got[2][4] = {{pa.r[l], pa.g[l], pa.b[l], pa.a[l]},
                                         {pb.r[l], pb.g[l], pb.b[l], pb.a[l]}};
                const float single[2][4] = {{sa.r[l], sa.g[l], sa.b[l], sa.a[l]},
                                            {sb.r[l], sb.g[l], sb.b[l], sb.a[l]}};
                for (int k = 0; k < 4; ++k) {
                    const auto kk = static_cast<size_t>(k);
                    ASSERT_EQ(bits(got[0][k]), bits(single[0][k])) << trial << " lane " << l;
                    ASSERT_EQ(bits(got[1][k]), bits(single[1][k])) << trial << " lane " << l;
                    ASSERT_EQ(bits(got[0][k]), bits(g0[kk])) << trial << " lane " << l;
                    ASSERT_EQ(bits(got[1][k]), bits(g1[kk])) << trial << " lane " << l;
                }
            }
        }
    }
}

TEST(TextureSampler, Hilo16PairEqualsTwoSingleLookups) {
    forEachHiloSimd(Hilo16PairEqualsTwoSingleLookupsBody);
}

// Closed form: a constant table filters to its constant for every coordinate and weight
// split (the weights sum to 2^(3b)), so each lookup decodes the stored code exactly —
// including the codes whose biased sums reach the ends of the kernel's 32-bit range
// (HILO16 0 / 0xFFFF, SIGNED_HILO16 −32768 / 32767), single and pair.
void Hilo16ConstantTablesDecodeTheirCodeBody() {
    std::mt19937_64 rng(kSeed + 12);
    std::uniform_real_distribution<float> coord(-0.3f, 1.3f);
    const uint16_t codes[] = {0, 1, 0x7FFF, 0x8000, 0x8001, 0xFFFE, 0xFFFF};
    for (TexFormat f : {TexFormat::HILO16, TexFormat::SIGNED_HILO16}) {
        for (uint16_t hiCode : codes) {
            const uint16_t loCode = static_cast<uint16_t>(0xFFFF - hiCode);
            std::vector<uint16_t> cs(5 * 3 * 4 * 2);
            for (size_t i = 0; i < cs.size(); ++i) cs[i] = i % 2 ? loCode : hiCode;
            const Texture tex = makeHilo(TexTarget::Tex3D, f, 5, 3, 4, cs);
            for (int b = 1; b <= 8; ++b) {
                TextureKnobs k;
                k.weightBits = b;
                const SamplerParams p =
                    deriveSampler(tex, edgeLinear(), k, TexConsumer::TextureShader);
                ASSERT_TRUE(hilo16PairApplies(p, p));
                // NVIDIA decode: c/65535 unsigned, c/32768 signed (two's complement code).
                auto want = [&](uint16_t c) {
                    return f == TexFormat::HILO16
                               ? static_cast<float>(c) / 65535.f
                               : static_cast<float>(static_cast<int16_t>(c)) / 32768.f;
                };
                for (int i = 0; i < 8; ++i) {
                    QuadCoords<float> c{};
                    for (int l = 0; l < 4; ++l) {
                        c.s[l] = coord(rng);
                        c.t[l] = coord(rng);
                        c.r[l] = coord(rng);
                    }
                    QuadColor<float> one{}, a{}, bb{};
                    sampleTrilinearHilo16(p, tex, c, one);
                    sampleTrilinearHilo16Pair(p, tex, p, tex, c, a, bb);
                    for (int l = 0; l < 4; ++l) {
                        for (const QuadColor<float>* o : {&one, &a, &bb}) {
                            ASSERT_EQ(bits(o->r[l]), bits(want(hiCode))) << hiCode << " b " << b;
                            ASSERT_EQ(bits(o->g[l]), bits(want(loCode))) << loCode << " b " << b;
                            ASSERT_EQ(o->b[l], 0.f);
                            ASSERT_EQ(o->a[l], 0.f);
                        }
                    }
                }
            }
        }
    }
}

TEST(TextureSampler, Hilo16ConstantTablesDecodeTheirCode) {
    forEachHiloSimd(Hilo16ConstantTablesDecodeTheirCodeBody);
}

// The pt/kraus table shape (256×256×16, 8 weight bits, fragment-program consumer) with
// row and slice offsets far beyond 16 bits: the pair equals sampleGeneric on both tables at
// random and edge coordinates.
void Hilo16PairKrausTableShapeBody() {
    std::mt19937_64 rng(kSeed + 13);
    std::uniform_real_distribution<float> coord(-0.05f, 1.05f);
    const int w = 256, h = 256, d = 16;
    std::vector<uint16_t> c0(static_cast<size_t>(w * h * d) * 2), c1(c0.size());
    for (auto& v : c0) v = static_cast<uint16_t>(rng());
    for (auto& v : c1) v = static_cast<uint16_t>(rng());
    const Texture t0 = makeHilo(TexTarget::Tex3D, TexFormat::HILO16, w, h, d, c0);
    const Texture t1 = makeHilo(TexTarget::Tex3D, TexFormat::HILO16, w, h, d, c1);
    const SamplerParams p0 = deriveSampler(t0, edgeLinear(), {}, TexConsumer::FragmentProgram);
    const SamplerParams p1 = deriveSampler(t1, edgeLinear(), {}, TexConsumer::FragmentProgram);
    ASSERT_TRUE(hilo16PairApplies(p0, p1));
    const std::vector<float> adv[3] = {adversarialCoords(w, 8), adversarialCoords(h, 8),
                                       adversarialCoords(d, 8)};
    for (int i = 0; i < 400; ++i) {
        QuadCoords<float> c{};
        float* axes[3] = {c.s, c.t, c.r};
        for (int l = 0; l < 4; ++l)
            for (int a = 0; a < 3; ++a)
                axes[a][l] = (i + l + a) % 2 == 0
                                 ? coord(rng)
                                 : adv[a][static_cast<size_t>(rng() % adv[a].size())];
        QuadColor<float> pa{}, pb{};
        sampleTrilinearHilo16Pair(p0, t0, p1, t1, c, pa, pb);
        for (int l = 0; l < 4; ++l) {
            const auto g0 = sampleGeneric<float>(p0, t0, c.s[l], c.t[l], c.r[l], true);
            const auto g1 = sampleGeneric<float>(p1, t1, c.s[l], c.t[l], c.r[l], true);
            ASSERT_EQ(bits(pa.r[l]), bits(g0[0])) << i << " lane " << l;
            ASSERT_EQ(bits(pa.g[l]), bits(g0[1])) << i << " lane " << l;
            ASSERT_EQ(bits(pb.r[l]), bits(g1[0])) << i << " lane " << l;
            ASSERT_EQ(bits(pb.g[l]), bits(g1[1])) << i << " lane " << l;
            ASSERT_EQ(pa.b[l], 1.f);
            ASSERT_EQ(pb.a[l], 1.f);
        }
    }
}

TEST(TextureSampler, Hilo16PairKrausTableShape) { forEachHiloSimd(Hilo16PairKrausTableShapeBody); }

// The pair needs both samplers on the fast path with the same target, dims, size, wraps and
// weight bits; format, decode and consumer may differ.
TEST(TextureSampler, Hilo16PairScope) {
    const std::vector<uint16_t> codes(2 * 4 * 4 * 4, 7);
    const Texture a = makeHilo(TexTarget::Tex3D, TexFormat::HILO16, 4, 4, 4, codes);
    const Texture b = makeHilo(TexTarget::Tex3D, TexFormat::SIGNED_HILO16, 4, 4, 4, codes);
    const Texture wider = makeHilo(TexTarget::Tex3D, TexFormat::HILO16, 8, 4, 2, codes);
    const Texture flat =
        makeHilo(TexTarget::Tex2D, TexFormat::HILO16, 4, 4, 1, std::vector<uint16_t>(32, 7));
    const SamplerParams pa = deriveSampler(a, edgeLinear(), {});
    TextureKnobs gl;
    gl.signedDecode = SignedDecode::Gl;
    EXPECT_TRUE(
        hilo16PairApplies(pa, deriveSampler(b, edgeLinear(), gl, TexConsumer::TextureShader)));
    EXPECT_FALSE(hilo16PairApplies(pa, deriveSampler(wider, edgeLinear(), {})));
    EXPECT_FALSE(hilo16PairApplies(pa, deriveSampler(flat, edgeLinear(), {})));
    TextureKnobs fewer;
    fewer.weightBits = 4;
    EXPECT_FALSE(hilo16PairApplies(pa, deriveSampler(b, edgeLinear(), fewer)));
    SamplerState repeat = edgeLinear();
    repeat.wrap[0] = WrapMode::Repeat;
    EXPECT_FALSE(hilo16PairApplies(pa, deriveSampler(b, repeat, {})));
    EXPECT_FALSE(hilo16PairApplies(deriveSampler(b, repeat, {}), pa));
    SamplerState nearest = edgeLinear();
    nearest.minFilter = TexFilter::Nearest;
    EXPECT_FALSE(hilo16PairApplies(pa, deriveSampler(b, nearest, {})));
}

}  // namespace
}  // namespace tetrast::raster
