// pt/kraus (Kraus, Qiao & Ebert 2004) end to end: the fragment program through our ARB
// interpreter against closed forms (table coordinates, thickness, dithering), and renders
// against the Embree reference.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <glm/geometric.hpp>

#include "core/error.h"
#include "core/parallel.h"
#include "pipeline/fragment_program.h"
#include "reference/metrics.h"
#include "reference/renderer.h"
#include "tetra/mesh/fields.h"
#include "tetra/mesh/structured.h"
#include "tetra/render.h"
#include "tetra/render_detail.h"
#include "tetra/tables/preint.h"

namespace tetrast::tetra {
namespace {

using pipeline::VpVec4;

Variant krausVariant(std::initializer_list<std::pair<const char*, const char*>> knobs) {
    Variant v = Variant::make("pt", "kraus");
    for (const auto& [k, val] : knobs) v.set(k, val);
    return v;
}

// ALU / TEX instruction counts of every variant of kraus.fp, from the program text's blocks:
// division 5 (perspective) or 3 MOVs (screen); thickness 4 (exact) or 2 (approx); scalar
// coordinates 1; length coordinate 1 (uniform) or 6 (log); lookup 1 TEX (+1 TEX + 1 MOV for
// HILO); colour scale 1; output 1 (none), 1 + 1 + 8 ALU and 2 TEX (alpha), 1 + 1 + 8 and 2
// TEX (rgb).
TEST(KrausPrograms, EveryVariantAssemblesWithTheExpectedInstructionCounts) {
    for (const char* interp : {"perspective", "screen"})
        for (const char* thick : {"exact", "approx"})
            for (const char* scale : {"uniform", "log"})
                for (const char* lut : {"rgba8", "hilo16", "float"})
                    for (const char* dither : {"none", "alpha", "rgb"}) {
                        const Variant v = krausVariant({{"interp", interp},
                                                        {"thickness", thick},
                                                        {"lut_scale", scale},
                                                        {"lut", lut},
                                                        {"dither", dither}});
                        const detail::KrausPrograms p =
                            detail::krausPrograms(v, pipeline::Profile::nv40());
                        SCOPED_TRACE(p.fragment);
                        const auto vp = pipeline::assembleVertexProgram(p.vertex, "kraus.vp");
                        EXPECT_EQ(vp.code.size(), std::string(interp) == "perspective" ? 19u : 17u);
                        const auto fp = pipeline::assembleFragmentProgram(p.fragment, "kraus.fp");
                        const bool hilo = std::string(lut) == "hilo16";
                        const int alu = (std::string(interp) == "perspective" ? 5 : 3) +
                                        (std::string(thick) == "exact" ? 4 : 2) + 1 +
                                        (std::string(scale) == "log" ? 6 : 1) + (hilo ? 1 : 0) + 1 +
                                        (std::string(dither) == "none" ? 1 : 10);
                        const int tex =
                            1 + (hilo ? 1 : 0) + (std::string(dither) == "none" ? 0 : 2);
                        EXPECT_EQ(fp.aluInstructions, alu);
                        EXPECT_EQ(fp.texInstructions, tex);
                        EXPECT_TRUE(fp.writesColor);
                    }
}

// A 3D texture whose texels hold their own texel-centre coordinates: LINEAR filtering of a
// linear function returns it exactly, so the fetched colour IS the coordinate the fragment
// program computed (inside the texel-centre box).
std::shared_ptr<raster::Texture> coordinateTexture(raster::TexFormat fmt, int n, int m, int half) {
    auto t = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D, fmt, n, n, m);
    const int comps = raster::componentCount(fmt);
    std::vector<float> v(static_cast<size_t>(n) * size_t(n) * size_t(m) * size_t(comps));
    size_t o = 0;
    for (int k = 0; k < m; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const float c[4] = {static_cast<float>((i + 0.5) / n),
                                    static_cast<float>((j + 0.5) / n),
                                    static_cast<float>((k + 0.5) / m), 0.25f};
                for (int q = 0; q < comps; ++q) v[o++] = c[half * 2 + q];
            }
    t->uploadFloat(v, {});
    return t;
}

struct FpCase {
    glm::dvec3 ef, eb;  // eye-space front / back points
    double wf, wb;      // their clip w
    double sf, sb;
};

// The fragment program on one fragment whose interpolated inputs are those of `c`.
std::array<double, 4> runKrausFp(const Variant& v, const FpCase& c, const TableLayout& L,
                                 bool perspective, const char* profile) {
    const detail::KrausPrograms p = detail::krausPrograms(v, pipeline::Profile::preset(profile));
    pipeline::FragmentProgram prog = pipeline::FragmentProgram::assemble(p.fragment, "kraus.fp");
    const double n = L.nFront;
    const double a = (n - 1) / (n * (L.sMax - L.sMin));
    prog.setLocal(0, {a, 0.5 / n - L.sMin * a, 0, 0});
    const double m = L.nLength;
    if (L.axis == LengthAxis::Log)
        prog.setLocal(1, {1.0 / std::ldexp(L.lMax, 2 - L.nLength), 1.0 / m, 0.5 / m, 0});
    else
        prog.setLocal(1, {(m - 1) / (m * L.lMax), 0.5 / m, 0, 0});
    prog.setLocal(2, {1, 1, 1, 1});
    prog.setLocal(3, {1.0 / 64, 1.0 / 64, 0, 0});
    const pipeline::Profile pr = pipeline::Profile::preset(profile);
    const pipeline::FragmentProgramStage stage(prog, pipeline::FpEnvironment(), pr.fp);
    std::array<VpVec4, pipeline::kFpAttribs> in{};
    const double df = perspective ? c.wf : 1.0, db = perspective ? c.wb : 1.0;
    in[3] = {c.sf / df, c.sb / db, 1 / df, 1 / db};
    in[4] = {c.ef.x / df, c.ef.y / df, c.ef.z / df, 1};
    in[5] = {c.eb.x / db, c.eb.y / db, c.eb.z / db, 1};
    in[pipeline::kFpAttribPosition] = {10.5, 20.5, 0.5, 1};
    pipeline::TextureAccess<double> tex;
    raster::SamplerState smp;
    smp.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
                raster::WrapMode::ClampToEdge};
    std::vector<std::shared_ptr<raster::Texture>> keep;
    if (v.get("lut") == "hilo16") {
        keep = {coordinateTexture(raster::TexFormat::HILO16, L.nFront, L.nLength, 0),
                coordinateTexture(raster::TexFormat::HILO16, L.nFront, L.nLength, 1)};
    } else {
        keep = {coordinateTexture(raster::TexFormat::RGBA32F, L.nFront, L.nLength, 0)};
    }
    for (size_t u = 0; u < keep.size(); ++u)
        tex.units[u] = {keep[u].get(), raster::deriveSampler(*keep[u], smp, pr.tex)};
    return pipeline::runFragmentOnce(stage, in, tex).color;
}

// Dithering: at every pixel of one noise tile, the fragment program stores floor(255v)/255
// or ceil(255v)/255, rounding up with probability frac(255v) (Kraus et al. §4.2), for the
// alpha (dither=alpha) or for each colour channel (dither=rgb).
TEST(KrausFragmentProgram, DitheringRoundsUpWithTheFractionAsProbability) {
    TableLayout L;
    L.nFront = L.nBack = 64;
    L.nLength = 16;
    L.lMax = 2.0;
    L.axis = LengthAxis::Log;
    const FpCase c{{0.1, 0.2, -1.5}, {0.12, 0.22, -2.2}, 1.5, 2.2, 0.37, 0.61};
    const auto noise = detail::krausNoiseTexture();
    for (const char* dither : {"alpha", "rgb"})
        for (const char* profile : {"exact", "nv40"}) {
            SCOPED_TRACE(std::string(dither) + " on " + profile);
            const pipeline::Profile pr = pipeline::Profile::preset(profile);
            const Variant v = krausVariant({{"lut", "float"}, {"dither", dither}});
            const detail::KrausPrograms p = detail::krausPrograms(v, pr);
            pipeline::FragmentProgram prog =
                pipeline::FragmentProgram::assemble(p.fragment, "kraus.fp");
            const double n = L.nFront, a = (n - 1) / n;
            prog.setLocal(0, {a, 0.5 / n, 0, 0});
            prog.setLocal(1, {1.0 / std::ldexp(L.lMax, 2 - L.nLength), 1.0 / 16, 0.5 / 16, 0});
            prog.setLocal(2, {1, 1, 1, 1});
            prog.setLocal(3, {1.0 / detail::kKrausNoiseSize, 1.0 / detail::kKrausNoiseSize, 0, 0});
            const pipeline::FragmentProgramStage stage(prog, pipeline::FpEnvironment(), pr.fp);
            const auto table = coordinateTexture(raster::TexFormat::RGBA32F, 64, 16, 0);
            raster::SamplerState smp;
            smp.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
                        raster::WrapMode::ClampToEdge};
            pipeline::TextureAccess<double> tex;
            tex.units[0] = {table.get(), raster::deriveSampler(*table, smp, pr.tex)};
            tex.units[2] = {noise.get(),
                            raster::deriveSampler(*noise, detail::krausNoiseSampler(), pr.tex)};
            std::array<VpVec4, pipeline::kFpAttribs> in{};
            in[3] = {c.sf / c.wf, c.sb / c.wb, 1 / c.wf, 1 / c.wb};
            in[4] = {c.ef.x / c.wf, c.ef.y / c.wf, c.ef.z / c.wf, 1};
            in[5] = {c.eb.x / c.wb, c.eb.y / c.wb, c.eb.z / c.wb, 1};
            // The undithered value of each channel: the same program without dithering.
            in[pipeline::kFpAttribPosition] = {0.5, 0.5, 0.5, 1};
            const auto plain = runKrausFp(krausVariant({{"lut", "float"}}), c, L, true, profile);
            const bool rgb = std::string(dither) == "rgb";
            const int n2 = detail::kKrausNoiseSize;
            std::array<double, 4> ups{}, sum{};
            for (int y = 0; y < n2; ++y)
                for (int x = 0; x < n2; ++x) {
                    in[pipeline::kFpAttribPosition] = {x + 0.5, y + 0.5, 0.5, 1};
                    const auto col = pipeline::runFragmentOnce(stage, in, tex).color;
                    for (size_t ch = 0; ch < 4; ++ch) {
                        const bool dithered = rgb ? ch < 3 : ch == 3;
                        if (!dithered) {
                            EXPECT_EQ(col[ch], plain[ch]) << ch;
                            continue;
                        }
                        const double lo = std::floor(255 * plain[ch]);
                        const double k = std::round(255 * col[ch]);
                        ASSERT_NEAR(255 * col[ch], k, 1e-4) << "not on the 8-bit grid";
                        ASSERT_TRUE(k == lo || k == lo + 1) << ch << ": " << k << " vs " << lo;
                        ups[ch] += k - lo;
                        sum[ch] += col[ch];
                    }
                }
            const double count = n2 * n2;
            for (size_t ch = 0; ch < 4; ++ch) {
                if (!(rgb ? ch < 3 : ch == 3)) continue;
                const double f = 255 * plain[ch] - std::floor(255 * plain[ch]);
                // Binomial: 4 standard deviations of the share of up-roundings.
                EXPECT_NEAR(ups[ch] / count, f, 4 * std::sqrt(f * (1 - f) / count) + 1e-3)
                    << "channel " << ch;
                EXPECT_NEAR(sum[ch] / count, plain[ch], 0.03 / 255) << "channel " << ch;
            }
        }
}

TEST(KrausFragmentProgram, ComputesTheTableCoordinatesOfTheSegment) {
    TableLayout L;
    L.nFront = L.nBack = 64;
    L.nLength = 16;
    L.sMin = -0.5;
    L.sMax = 2.0;
    L.lMax = 3.0;
    // A segment on an eye ray: front at distance 2.1 from the eye, back 0.9 further.
    const glm::dvec3 d = glm::normalize(glm::dvec3(0.3, -0.2, -1.0));
    FpCase c{d * 2.1, d * 3.0, 2.1 * -d.z + 0.01, 3.0 * -d.z + 0.01, 0.4, 1.3};
    for (const char* scale : {"uniform", "log"})
        for (const char* thick : {"exact", "approx"})
            for (const char* lut : {"float", "hilo16"})
                for (const char* profile : {"exact", "nv40"}) {
                    SCOPED_TRACE(std::string(scale) + " " + thick + " " + lut + " " + profile);
                    L.axis = parseLengthAxis(scale);
                    const Variant v =
                        krausVariant({{"lut_scale", scale}, {"thickness", thick}, {"lut", lut}});
                    const auto col = runKrausFp(v, c, L, true, profile);
                    const double l = std::string(thick) == "exact" ? glm::length(c.eb - c.ef)
                                                                   : std::abs(c.eb.z - c.ef.z);
                    // Tolerances: HILO16 texels are 16-bit (±0.5/65535 each; the filter of a
                    // linear function is exact up to that); on nv40 the filter weights are
                    // quantised to 2^-weight_bits, which moves the fetched coordinate by up to
                    // half a weight step of a texel, 0.5/(2^bits·n), plus binary32 rounding.
                    const pipeline::Profile pr = pipeline::Profile::preset(profile);
                    const double wq =
                        pr.tex.weightBits ? 0.5 / std::ldexp(1.0, pr.tex.weightBits) : 0.0;
                    const double base = std::string(lut) == "hilo16"      ? 2e-5
                                        : std::string(profile) == "exact" ? 1e-12
                                                                          : 2e-6;
                    EXPECT_NEAR(col[0], L.sCoord(c.sf, L.nFront), base + wq / L.nFront);
                    EXPECT_NEAR(col[1], L.sCoord(c.sb, L.nBack), base + wq / L.nBack);
                    EXPECT_NEAR(col[2], L.lengthCoord(l), base + wq / L.nLength);
                    EXPECT_NEAR(col[3], 0.25, base);
                }
}

TEST(KrausFragmentProgram, ScreenInterpolationUsesTheValuesUndivided) {
    TableLayout L;
    L.nFront = L.nBack = 32;
    L.nLength = 8;
    L.lMax = 2.0;
    L.axis = LengthAxis::Log;
    FpCase c{{0.1, 0.2, -1.5}, {0.12, 0.22, -2.2}, 1.0, 1.0, 0.3, 0.7};
    const auto col =
        runKrausFp(krausVariant({{"interp", "screen"}, {"lut", "float"}}), c, L, false, "exact");
    EXPECT_NEAR(col[0], L.sCoord(0.3, 32), 1e-12);
    EXPECT_NEAR(col[1], L.sCoord(0.7, 32), 1e-12);
    EXPECT_NEAR(col[2], L.lengthCoord(glm::length(c.eb - c.ef)), 1e-12);
}

// ---- renders against the reference ---------------------------------------------------------

struct Case {
    TetMesh mesh;
    MeshTopology topo;
    Camera camera;
    TransferFunction tf;
};

Case grid(const TransferFunction& tf, uint32_t n, bool perspective, glm::dvec3 eye, double fov) {
    Case c;
    c.mesh = makeGrid({n, n, n}, {-1, -1, -1}, {1, 1, 1}, 5);
    AnalyticField f;
    f.kind = AnalyticField::Kind::Sphere;
    applyField(c.mesh, f, "r");
    c.topo = buildTopology(c.mesh);
    c.camera.projection = perspective ? Projection::Perspective : Projection::Orthographic;
    c.camera.eye = eye;
    c.camera.target = {0, 0, 0};
    c.camera.fovYDeg = fov;
    c.camera.orthoHeight = 3.6;
    c.camera.width = c.camera.height = 64;
    c.tf = tf;
    return c;
}

Image renderKrausCase(const Case& c, Variant v, const char* profile, RenderStats* st = nullptr) {
    RenderRequest rq;
    rq.mesh = &c.mesh;
    rq.topo = &c.topo;
    rq.camera = c.camera;
    rq.tf = c.tf;
    rq.variant = std::move(v);
    rq.profile = pipeline::Profile::preset(profile);
    return render(rq, st);
}

Image referenceOf(const Case& c) {
    reference::RenderOptions opt;
    reference::Renderer r(c.mesh, c.tf, OpticalParams{}, opt);
    return r.render(c.camera, {0, 0, 0, 0}).image;
}

TransferFunction smoothTf() {
    return TransferFunction(
        {{0.0, 0.9, 0.2, 0.1, 1.0}, {0.5, 0.2, 0.8, 0.3, 3.0}, {1.0, 0.1, 0.3, 0.9, 2.0}});
}

TEST(RenderKraus, FloatPathMatchesTheReferenceUnderPerspective) {
    const Case c = grid(smoothTf(), 5, true, {2.5, 1.8, 3.5}, 40);
    RenderStats st;
    const Image img = renderKrausCase(c,
                                      krausVariant({{"lut", "float"},
                                                    {"fb", "rgba32f"},
                                                    {"lut_size", "128"},
                                                    {"lut_length", "32"},
                                                    {"lut_scale", "uniform"}}),
                                      "exact", &st);
    const auto m = reference::compareImages(img, referenceOf(c));
    std::printf("kraus exact/float/rgba32f 5^3 grid: max %.5f rmse %.6f mean %.6f\n", m.maxAbs,
                m.rmse, m.meanAbs);
    EXPECT_EQ(st.tetsDrawn, c.mesh.tetCount());
    EXPECT_EQ(st.class1 + st.class2, st.tetsDrawn);
    // The per-cell table error of pt/preint's single-tet test (≤ 4e-3 for 128×128×32) over the
    // 3–6 cells a ray crosses: the orthographic bound of pt/preint (1e-2), now also under
    // perspective.
    EXPECT_LT(m.maxAbs, 1e-2);
    EXPECT_LT(m.rmse, 1.5e-3);
}

TEST(RenderKraus, PerspectiveInterpolationRemovesTheScreenLinearError) {
    // Close wide-angle view of a sharply peaked TF (Fig. 8 of the paper).
    const TransferFunction peak({{0.0, 0, 0, 0, 0.0},
                                 {0.52, 0, 0, 0, 0.0},
                                 {0.6, 1.0, 0.8, 0.3, 30.0},
                                 {0.68, 0, 0, 0, 0.0},
                                 {2.0, 0, 0, 0, 0.0}});
    Case c = grid(peak, 6, true, {0.4, 0.3, 1.7}, 80);
    c.camera.width = c.camera.height = 48;
    const Image ref = referenceOf(c);
    auto err = [&](const char* interp) {
        return reference::compareImages(renderKrausCase(c,
                                                        krausVariant({{"interp", interp},
                                                                      {"lut", "float"},
                                                                      {"fb", "rgba32f"},
                                                                      {"lut_length", "32"}}),
                                                        "exact"),
                                        ref);
    };
    const auto screen = err("screen"), persp = err("perspective");
    std::printf(
        "peaked TF, 80 deg: screen rmse %.5f max %.4f; perspective rmse %.5f max %.4f "
        "(factor %.1f)\n",
        screen.rmse, screen.maxAbs, persp.rmse, persp.maxAbs, screen.rmse / persp.rmse);
    EXPECT_LT(persp.rmse * 3, screen.rmse);
}

TEST(RenderKraus, ImagesAreIdenticalForAnyThreadCount) {
    const Case c = grid(smoothTf(), 5, true, {2.5, 1.8, 3.5}, 40);
    const Variant v = krausVariant({{"dither", "alpha"}, {"lut_size", "64"}});
    setThreadCount(1);
    const Image a = renderKrausCase(c, v, "nv40");
    setThreadCount(2);
    const Image b = renderKrausCase(c, v, "nv40");
    setThreadCount(0);
    ASSERT_EQ(a.data().size(), b.data().size());
    EXPECT_TRUE(std::equal(a.data().begin(), a.data().end(), b.data().begin()));
}

// Alpha dithering (§4.2, Fig. 9) where it matters: a white background seen through a faint
// absorbing medium whose per-fragment opacities are all below 0.5/255.  The 8-bit blend
// then receives A_s = round(255a) = 0 for every fragment and the background is never
// attenuated (the whole 1 − T is lost); with dithering A_s = 1 with probability 255a, and each
// such fragment takes one step of 1/255 off a destination that is still ≥ 128/255, so the
// attenuation is kept in expectation (to a relative error of about 1 − d ≈ 1 − T, since the
// exact step would be d/255).  This is most likely also why dithering does not help on a dark
// background with emissive cells (the first attempt on a 10³ grid, 0.0051 vs 0.0050): there the
// error is the rounding of the premultiplied colour, which dithering alpha leaves alone, and the
// attenuated destination d·a is below half a step anyway.
TEST(RenderKraus, AlphaDitheringKeepsFaintAttenuationOnAnEightBitBuffer) {
    // tau 0.02 at the centre of a 16^3 grid (cells 0.125 wide): a ≤ 0.02 · 0.125·√3 ≈ 0.0043
    // per fragment in the thickest pieces, below 0.5/255 in most; the ray through the centre
    // loses about 3 %.
    Case c = grid(TransferFunction({{0.0, 0, 0, 0, 0.02}, {1.8, 0, 0, 0, 0.006}}), 16, true,
                  {2.5, 1.8, 3.5}, 40);
    c.camera.width = c.camera.height = 40;
    OpticalParams optics;
    optics.model = OpticalModel::Absorption;
    const Rgba white{1, 1, 1, 1};
    reference::RenderOptions opt;
    reference::Renderer ref(c.mesh, c.tf, optics, opt);
    const Image refImg = ref.render(c.camera, white).image;
    auto err = [&](const char* dither) {
        RenderRequest rq;
        rq.mesh = &c.mesh;
        rq.topo = &c.topo;
        rq.camera = c.camera;
        rq.tf = c.tf;
        rq.optics = optics;
        rq.background = white;
        rq.variant = krausVariant({{"dither", dither}, {"fb", "rgba8"}, {"lut_size", "64"}});
        rq.profile = pipeline::Profile::preset("nv40");
        return reference::compareImages(render(rq), refImg);
    };
    const auto plain = err("none"), dithered = err("alpha");
    std::printf(
        "faint absorption on white, rgba8: plain mean %.5f rmse %.5f; dither=alpha mean %.5f "
        "rmse %.5f (factors %.2f, %.2f)\n",
        plain.meanAbs, plain.rmse, dithered.meanAbs, dithered.rmse,
        plain.meanAbs / dithered.meanAbs, plain.rmse / dithered.rmse);
    // Measured (deterministic: fixed noise texture, identical on any thread count): mean abs
    // 0.00654 → 0.00233 (2.81×), RMSE 0.01199 → 0.00470 (2.55×).  The bounds keep about 20 %
    // headroom for legitimate changes elsewhere (rasterization, table, noise layout); losing
    // the effect (factor ≈ 1, as on the dark emissive grid) fails them.
    EXPECT_GT(plain.meanAbs, 2.2 * dithered.meanAbs);
    EXPECT_GT(plain.rmse, 2.0 * dithered.rmse);
    // And the plain error is the lost attenuation, not noise: at least 1/510 on average.
    EXPECT_GT(plain.meanAbs, 1.0 / 510);
}

TEST(RenderKraus, BadCombinationsAreClearErrors) {
    const Case c = grid(smoothTf(), 3, true, {2.5, 1.8, 3.5}, 40);
    EXPECT_THROW(
        renderKrausCase(
            c, krausVariant({{"dither", "alpha"}, {"fb", "rgba16f"}, {"lut_size", "8"}}), "nv40"),
        InputError);
    // NV3x (NV_float_buffer) cannot blend into float buffers.
    EXPECT_THROW(renderKrausCase(c, krausVariant({{"fb", "rgba16f"}, {"lut_size", "8"}}), "nv3x"),
                 UnsupportedError);
}

}  // namespace
}  // namespace tetrast::tetra
