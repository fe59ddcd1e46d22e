// The quad routine deriveSampler chooses (SamplerParams::quadPath, raster::quadPathFor) for a
// seeded set of sampler states — every format, 1D/2D/3D/RECTANGLE/CUBE, NEAREST/LINEAR min and
// mag, every wrap, weight and result bits in and out of the fast paths' range, widths of 1 —
// against the choice the quad routine used to make on every quad from the fast-path
// predicates, and every path's samples against the specification (sampleGeneric with the
// quad's filter) bit for bit, in binary32 and binary64.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "raster/texture.h"

namespace tetrast::raster {
namespace {

constexpr uint64_t kSeed = 0x9a7d;

constexpr TexFormat kFormats[] = {TexFormat::RGBA8,
                                  TexFormat::LA8,
                                  TexFormat::L8,
                                  TexFormat::A8,
                                  TexFormat::I8,
                                  TexFormat::HILO16,
                                  TexFormat::SIGNED_HILO16,
                                  TexFormat::SIGNED_RGBA8,
                                  TexFormat::RGBA16F,
                                  TexFormat::RGBA32F,
                                  TexFormat::DSDT8,
                                  TexFormat::DSDT8_MAG8,
                                  TexFormat::DSDT8_MAG8_INTENSITY8};
constexpr TexTarget kTargets[] = {TexTarget::Tex1D, TexTarget::Tex2D, TexTarget::Tex3D,
                                  TexTarget::Rectangle, TexTarget::CubeMap};
constexpr WrapMode kWraps[] = {WrapMode::Repeat, WrapMode::Clamp, WrapMode::ClampToEdge,
                               WrapMode::ClampToBorder, WrapMode::MirroredRepeat};
constexpr TexConsumer kConsumers[] = {TexConsumer::Combiner, TexConsumer::TextureShader,
                                      TexConsumer::FragmentProgram};

// The choice sampleQuad made on every quad before the path was derived, from the public
// predicates: RGBA8 trilinear, then the HILO16 CLAMP_TO_EDGE routine (applies to a LINEAR quad
// whatever the min/mag pair: trilinearHilo16FastPathApplies with both filters LINEAR), then
// the int64 fixed-point routine (a fixed-point format, weight bits 1..8, the result on the
// format's own grid), else the specification; cube maps and NEAREST always the specification.
QuadPath predicateChoice(const SamplerParams& p) {
    if (p.target == TexTarget::CubeMap || (!p.minLinear && !p.magLinear))
        return QuadPath::Specification;
    const bool perQuad = p.minLinear != p.magLinear;
    SamplerParams linear = p;
    linear.minLinear = linear.magLinear = 1;
    const bool hilo = trilinearHilo16FastPathApplies(linear);
    const bool fixed = !isFloatFormat(p.format) && p.weightBits >= 1 && p.weightBits <= 8 &&
                       p.resultBits == componentBits(p.format);
    if (!perQuad && trilinearRgba8FastPathApplies(p)) return QuadPath::Rgba8Trilinear;
    if (hilo) return perQuad ? QuadPath::SwitchHilo16Edge : QuadPath::Hilo16Edge;
    if (fixed) return perQuad ? QuadPath::SwitchLinearFixed : QuadPath::LinearFixed;
    return QuadPath::Specification;
}

struct Case {
    Texture tex;
    SamplerState state;
    TextureKnobs knobs;
    TexConsumer consumer = TexConsumer::Combiner;
    std::string what;
};

template <typename E, size_t N>
E pick(std::mt19937_64& rng, const E (&values)[N]) {
    return values[rng() % N];
}

// A random valid sampler state on a random small texture with random contents. One state in
// two is biased into the fast paths' range (CLAMP_TO_EDGE, weight bits 1..8, the format's own
// result grid) so that every path is reached often.
Case randomCase(std::mt19937_64& rng) {
    Case c;
    const TexTarget target = pick(rng, kTargets);
    const TexFormat format = pick(rng, kFormats);
    const bool fastRange = rng() % 2 == 0;
    auto extent = [&] { return 1 + static_cast<int>(rng() % 7); };
    const int w = extent();
    const int h = target == TexTarget::Tex1D ? 1 : (target == TexTarget::CubeMap ? w : extent());
    const int d = target == TexTarget::Tex3D ? extent() : (target == TexTarget::CubeMap ? 6 : 1);
    c.tex = Texture(target, format, w, h, d);
    std::vector<float> values(c.tex.texelCount() * static_cast<size_t>(componentCount(format)));
    std::uniform_real_distribution<float> value(-1.2f, 1.2f);
    for (float& v : values) v = value(rng);
    c.knobs.weightBits = fastRange ? 1 + static_cast<int>(rng() % 8)
                                   : static_cast<int>(rng() % 17);  // 0 (exact) .. 16
    const int grid8[] = {0, 7, 8, 9, 12};
    const int grid16[] = {0, 15, 16, 17, 24};
    c.knobs.resultBits8 = fastRange ? 8 : pick(rng, grid8);
    c.knobs.resultBits16 = fastRange ? 16 : pick(rng, grid16);
    c.knobs.signedDecode = rng() % 2 ? SignedDecode::Nvidia : SignedDecode::Gl;
    c.tex.uploadFloat(values, c.knobs);
    const TexFilter filters[] = {TexFilter::Nearest, TexFilter::Linear};
    c.state.minFilter = pick(rng, filters);
    c.state.magFilter = target == TexTarget::CubeMap ? c.state.minFilter : pick(rng, filters);
    for (WrapMode& m : c.state.wrap) {
        m = fastRange ? WrapMode::ClampToEdge : pick(rng, kWraps);
        if (target == TexTarget::Rectangle &&
            (m == WrapMode::Repeat || m == WrapMode::MirroredRepeat))
            m = WrapMode::ClampToBorder;
    }
    for (float& b : c.state.borderColor) b = value(rng);
    c.consumer = pick(rng, kConsumers);
    c.what = std::string(toString(format)) + " target " + std::to_string(static_cast<int>(target)) +
             " " + std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(d) + " min " +
             toString(c.state.minFilter) + " mag " + toString(c.state.magFilter) + " wraps " +
             toString(c.state.wrap[0]) + "/" + toString(c.state.wrap[1]) + "/" +
             toString(c.state.wrap[2]) + " weight bits " + std::to_string(c.knobs.weightBits) +
             " result bits " + std::to_string(c.knobs.resultBits8) + "/" +
             std::to_string(c.knobs.resultBits16);
    return c;
}

TEST(TextureQuadPath, DerivedPathIsThePredicatesChoice) {
    std::mt19937_64 rng(kSeed);
    std::set<QuadPath> seen;
    for (int trial = 0; trial < 4000; ++trial) {
        const Case c = randomCase(rng);
        const SamplerParams p = deriveSampler(c.tex, c.state, c.knobs, c.consumer);
        ASSERT_EQ(p.quadPath, predicateChoice(p))
            << c.what << ": derived " << toString(p.quadPath) << ", predicates "
            << toString(predicateChoice(p));
        ASSERT_EQ(quadPathFor(p), p.quadPath) << c.what;
        // The consumer does not enter the choice (TextureAccess's consumer override copies the
        // unit's parameters and keeps the path).
        for (TexConsumer consumer : kConsumers) {
            const SamplerParams q = deriveSampler(c.tex, c.state, c.knobs, consumer);
            ASSERT_EQ(q.quadPath, p.quadPath) << c.what;
            SamplerParams copy = p;
            copy.consumer = consumer;
            ASSERT_EQ(quadPathFor(copy), p.quadPath) << c.what;
        }
        seen.insert(p.quadPath);
    }
    // The generator reaches every path (a choice that is never made is never checked).
    for (QuadPath q :
         {QuadPath::Specification, QuadPath::Rgba8Trilinear, QuadPath::Hilo16Edge,
          QuadPath::LinearFixed, QuadPath::SwitchHilo16Edge, QuadPath::SwitchLinearFixed})
        EXPECT_TRUE(seen.count(q)) << toString(q) << " never derived";
}

// A value-initialised SamplerParams (e.g. an unbound TextureAccess unit) samples through the
// specification.
TEST(TextureQuadPath, ZeroIsTheSpecification) {
    const SamplerParams p{};
    EXPECT_EQ(p.quadPath, QuadPath::Specification);
    EXPECT_EQ(static_cast<int>(QuadPath::Specification), 0);
}

template <typename T>
bool sameBits(T a, T b) {
    if constexpr (sizeof(T) == 4)
        return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b);
    else
        return std::bit_cast<uint64_t>(a) == std::bit_cast<uint64_t>(b);
}

// A quad around a random point, its lanes dx apart in window x and y: small dx magnifies,
// large dx minifies (ρ² against 1 texel²).
template <typename T>
QuadCoords<T> randomQuad(std::mt19937_64& rng, const SamplerParams& p) {
    std::uniform_real_distribution<double> base(-0.3, 1.3), unit(-1.0, 1.0);
    const double spreads[] = {0.0, 0.1, 0.6, 0.9, 1.1, 2.0, 5.0};
    QuadCoords<T> q{};
    if (p.target == TexTarget::CubeMap) {
        for (int l = 0; l < 4; ++l) {
            q.s[l] = static_cast<T>(unit(rng));
            q.t[l] = static_cast<T>(unit(rng));
            q.r[l] = static_cast<T>(unit(rng));
        }
        return q;
    }
    const bool rect = p.target == TexTarget::Rectangle;
    T* axes[3] = {q.s, q.t, q.r};
    const double spread = pick(rng, spreads);
    for (int a = 0; a < 3; ++a) {
        const double n = static_cast<double>(p.size[static_cast<size_t>(a)]);
        const double scale = rect ? n : 1.0;  // RECTANGLE: texel coordinates
        const double b = base(rng) * scale;
        const double dx = spread * unit(rng) / n * scale, dy = spread * unit(rng) / n * scale;
        axes[a][0] = static_cast<T>(b);
        axes[a][1] = static_cast<T>(b + dx);
        axes[a][2] = static_cast<T>(b + dy);
        axes[a][3] = static_cast<T>(b + dx + dy);
    }
    return q;
}

// sampleQuad through the derived path, and through the specification path, against
// sampleGeneric per lane with the filter the quad selects (min = mag: that filter; else
// magnification, ρ² ≤ 1, the mag filter).
template <typename T>
void expectPathMatchesSpecification(const Case& c, const SamplerParams& p, std::mt19937_64& rng) {
    SamplerParams spec = p;
    spec.quadPath = QuadPath::Specification;
    for (int n = 0; n < 12; ++n) {
        const QuadCoords<T> q = randomQuad<T>(rng, p);
        bool linear = p.minLinear != 0;
        if (p.minLinear != p.magLinear)
            linear = !(quadRho2(p, q) > 1.0) ? p.magLinear != 0 : p.minLinear != 0;
        QuadColor<T> viaPath{}, viaSpec{};
        sampleQuad(p, c.tex, q, viaPath);
        sampleQuad(spec, c.tex, q, viaSpec);
        for (int l = 0; l < 4; ++l) {
            const auto g = sampleGeneric<T>(p, c.tex, q.s[l], q.t[l], q.r[l], linear);
            const T got[4] = {viaPath.r[l], viaPath.g[l], viaPath.b[l], viaPath.a[l]};
            const T gotSpec[4] = {viaSpec.r[l], viaSpec.g[l], viaSpec.b[l], viaSpec.a[l]};
            for (int k = 0; k < 4; ++k) {
                ASSERT_TRUE(sameBits(got[k], g[static_cast<size_t>(k)]))
                    << c.what << " path " << toString(p.quadPath) << " sizeof(T) " << sizeof(T)
                    << " lane " << l << " comp " << k << " (" << q.s[l] << ", " << q.t[l] << ", "
                    << q.r[l] << ") linear " << linear << ": got " << got[k] << " want "
                    << g[static_cast<size_t>(k)];
                ASSERT_TRUE(sameBits(gotSpec[k], g[static_cast<size_t>(k)]))
                    << c.what << " specification path, lane " << l << " comp " << k;
            }
        }
    }
}

TEST(TextureQuadPath, EveryPathSamplesAsTheSpecification) {
    std::mt19937_64 rng(kSeed + 1);
    std::set<QuadPath> sampled;
    for (int trial = 0; trial < 1500; ++trial) {
        const Case c = randomCase(rng);
        const SamplerParams p = deriveSampler(c.tex, c.state, c.knobs, c.consumer);
        expectPathMatchesSpecification<float>(c, p, rng);
        expectPathMatchesSpecification<double>(c, p, rng);
        if (testing::Test::HasFatalFailure()) return;
        sampled.insert(p.quadPath);
    }
    EXPECT_EQ(sampled.size(), 6u);
}

// A path the state does not qualify for is not what the quad routine runs: forcing the RGBA8
// routine onto an RGBA8 sampler with NEAREST filters gives other values than the
// specification (so the comparison above can fail when the dispatch is wrong).
TEST(TextureQuadPath, TheComparisonSeesAWrongPath) {
    Texture tex(TexTarget::Tex2D, TexFormat::RGBA8, 4, 4);
    std::vector<uint8_t> raw(tex.raw().size());
    for (size_t i = 0; i < raw.size(); ++i) raw[i] = static_cast<uint8_t>(i * 37u);
    tex.uploadRaw(raw);
    SamplerState st;
    st.minFilter = st.magFilter = TexFilter::Nearest;
    st.wrap = {WrapMode::ClampToEdge, WrapMode::ClampToEdge, WrapMode::ClampToEdge};
    SamplerParams p = deriveSampler(tex, st, {});
    ASSERT_EQ(p.quadPath, QuadPath::Specification);
    const QuadCoords<float> q{{0.3f, 0.4f, 0.3f, 0.4f}, {0.3f, 0.3f, 0.4f, 0.4f}, {0, 0, 0, 0}};
    QuadColor<float> spec{}, wrong{};
    sampleQuad(p, tex, q, spec);
    p.quadPath = QuadPath::Rgba8Trilinear;  // the filter is then LINEAR
    sampleQuad(p, tex, q, wrong);
    int differ = 0;
    for (int l = 0; l < 4; ++l) differ += spec.r[l] != wrong.r[l] || spec.g[l] != wrong.g[l];
    EXPECT_GT(differ, 0);
}

}  // namespace
}  // namespace tetrast::raster
