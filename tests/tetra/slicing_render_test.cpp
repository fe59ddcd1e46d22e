// slicing/tex3d on the emulated device: a slab volume (D linear in x) seen along z, where the
// slabs of the slices tile the volume's depth exactly, so the composited slices equal the
// closed-form emission-absorption integral c(x)·(1 − e^{−τ(x)·L}) up to the quantisation of
// the chosen formats; the knobs' bookkeeping and the errors of paths a profile lacks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "core/parallel.h"
#include "tetra/mesh/structured.h"
#include "tetra/render.h"
#include "tetra/slicing/volume.h"

namespace tetrast::tetra {
namespace {

struct SlabCase {
    slicing::Volume volume;
    slicing::Carrier carrier;
    TetMesh mesh;
    MeshTopology topo;
    RenderRequest rq;
};

// D = x on [0, 1]³ (n samples per axis), viewed orthographically along −z; TF linear in s:
// colour (0.2 + 0.6 s, 0.5, 0.8 − 0.6 s), tau 0.5 + 2 s.
std::unique_ptr<SlabCase> slabCase(int n, int block, const std::string& profile) {
    auto c = std::make_unique<SlabCase>();
    const uint32_t un = uint32_t(n);
    c->volume = slicing::makeVolume({un, un, un}, {0, 0, 0}, {1, 1, 1},
                                    [](const glm::dvec3& p) { return p.x; });
    c->carrier = slicing::makeCarrier(c->volume, block, 5, {});
    c->mesh = makeGrid({un, un, un}, {0, 0, 0}, {1, 1, 1}, 5);
    c->mesh.setField("s", c->volume.values);
    c->topo = buildTopology(c->mesh);
    RenderRequest& rq = c->rq;
    rq.mesh = &c->mesh;
    rq.topo = &c->topo;
    rq.volume = &c->volume;
    rq.carrier = &c->carrier;
    rq.camera.projection = Projection::Orthographic;
    rq.camera.eye = {0.5, 0.5, 3};
    rq.camera.target = {0.5, 0.5, 0.5};
    rq.camera.orthoHeight = 1.25;
    rq.camera.width = rq.camera.height = 40;
    rq.tf = TransferFunction({{0.0, 0.2, 0.5, 0.8, 0.5}, {1.0, 0.8, 0.5, 0.2, 2.5}});
    rq.variant = Variant::make("slicing", "tex3d");
    rq.profile = pipeline::Profile::preset(profile);
    return c;
}

// Largest and RMS difference from the closed form over the pixels whose centre lies at
// least one pixel inside the volume's footprint.
struct SlabError {
    double maxAbs = 0, rmse = 0;
    size_t pixels = 0;
};
SlabError slabError(const RenderRequest& rq, const Image& img) {
    SlabError e;
    const double px = rq.camera.orthoHeight / rq.camera.height;
    double sum = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            const double wx = 0.5 + (x + 0.5 - 0.5 * img.width()) * px;
            const double wy = 0.5 - (y + 0.5 - 0.5 * img.height()) * px;
            if (wx < px || wx > 1 - px || wy < px || wy > 1 - px) continue;
            const TfSample t = rq.tf.evaluate(wx);
            const double a = -std::expm1(-t.tau * 1.0);
            const std::array<double, 4> want{t.r * a, t.g * a, t.b * a, a};
            const Rgba got = img.at(x, y);
            for (size_t k = 0; k < 4; ++k) {
                const double d = std::abs(double(got[k]) - want[k]);
                e.maxAbs = std::max(e.maxAbs, d);
                sum += d * d;
            }
            ++e.pixels;
        }
    e.rmse = std::sqrt(sum / double(4 * e.pixels));
    std::printf("slab: %zu pixels, max |error| %.3g, rmse %.3g\n", e.pixels, e.maxAbs, e.rmse);
    return e;
}

TEST(SlicingRender, SlabMatchesTheClosedFormOnTheExactProfile) {
    auto c = slabCase(9, 2, "exact");
    c->rq.profile.setKnob("fb.color", "rgba32f");
    for (const char* k : {"slices=16", "volume_format=hilo16", "tf_table=rgba32f", "tf_size=4096"})
        c->rq.variant.setAssignment(k);
    RenderStats st;
    const Image img = render(c->rq, &st);
    const SlabError e = slabError(c->rq, img);
    EXPECT_GE(e.pixels, 900u);
    // Left: the TF table's linear interpolation of the slab alpha over 1/4096 of the range
    // (≤ (1/4096)²/8 · max|α''| ≈ 1e-8) and the 16-bit scalar (≤ 1/65535 · max|d(cα)/ds| ≈
    // 4e-5): 1e-4 bounds both with room.
    EXPECT_LT(e.maxAbs, 1e-4) << "rmse " << e.rmse;
    EXPECT_EQ(st.slices, 16u);
    EXPECT_DOUBLE_EQ(st.sliceSpacing, 1.0 / 16);
}

TEST(SlicingRender, SlabOnTheGeForce3PathsWithin8BitQuantisation) {
    for (const char* classify : {"post", "pre"}) {
        auto c = slabCase(9, 2, "gf3");
        c->rq.variant.setAssignment("slices=8");
        c->rq.variant.setAssignment(std::string("classify=") + classify);
        const SlabError e = slabError(c->rq, render(c->rq));
        // 8 slices, each alpha and colour rounded to 1/255 (≤ 0.5/255 per slice, summed over
        // the slices, ≤ 0.016) plus the 8-bit scalar and weights (≤ 1/255 in s, ≤ 0.01 in the
        // result): 0.03 bounds it.
        EXPECT_LT(e.maxAbs, 0.03) << classify;
        EXPECT_GE(e.pixels, 900u);
    }
}

TEST(SlicingRender, PolygonCountIsEveryTetMeetingEveryDrawnPlane) {
    auto c = slabCase(5, 1, "nv40");
    c->rq.camera.eye = {2.5, 1.8, 3.0};  // oblique: planes cut tets in all shapes
    c->rq.variant.setAssignment("slices=13");
    c->rq.variant.setAssignment("cull=off");
    RenderStats st;
    render(c->rq, &st);
    // brute force over every tet and plane level
    const glm::dvec3 eye = c->rq.camera.eye, dir = c->rq.camera.viewDir();
    const auto& car = c->carrier;
    auto zOf = [&](uint32_t v) { return -glm::dot(car.vertices[v].X - eye, dir); };
    double lo = 1e300, hi = -1e300;
    for (uint32_t v = 0; v < car.vertices.size(); ++v) {
        lo = std::min(lo, zOf(v));
        hi = std::max(hi, zOf(v));
    }
    size_t want = 0;
    for (int j = 0; j < 13; ++j) {
        const double zeta = lo + (j + 0.5) * ((hi - lo) / 13);
        for (const auto& t : car.tets) {
            const double a = std::min({zOf(t[0]), zOf(t[1]), zOf(t[2]), zOf(t[3])});
            const double b = std::max({zOf(t[0]), zOf(t[1]), zOf(t[2]), zOf(t[3])});
            want += a < zeta && zeta < b ? 1 : 0;
        }
    }
    EXPECT_EQ(st.slicePolygons, want);
    EXPECT_EQ(st.slices, 13u);
    EXPECT_EQ(st.tetsDrawn, car.tets.size());
}

TEST(SlicingRender, SlicesEveryDrawsEveryKthPlaneAndKeepsTheOpacity) {
    auto c = slabCase(9, 2, "exact");
    c->rq.profile.setKnob("fb.color", "rgba32f");
    for (const char* k : {"slices=16", "slices_every=4", "volume_format=hilo16", "tf_table=rgba32f",
                          "tf_size=4096"})
        c->rq.variant.setAssignment(k);
    RenderStats st;
    const SlabError e = slabError(c->rq, render(c->rq, &st));
    EXPECT_EQ(st.slices, 4u);
    EXPECT_DOUBLE_EQ(st.sliceSpacing, 0.25);
    // opacity corrected to the drawn spacing 1/4: still the closed form along z
    EXPECT_LT(e.maxAbs, 1e-4);
}

TEST(SlicingRender, OpacityCorrectionOffKeepsTheSampleSpacingAlpha) {
    auto c = slabCase(9, 2, "exact");
    c->rq.profile.setKnob("fb.color", "rgba32f");
    for (const char* k : {"slices=16", "opacity_correction=off", "volume_format=hilo16",
                          "tf_table=rgba32f", "tf_size=4096"})
        c->rq.variant.setAssignment(k);
    const Image img = render(c->rq);
    // 16 slices of the alpha of one sample spacing (1/8): optical depth τ·16/8 = 2τ
    const int x = 20, y = 20;
    const double wx = 0.5 + (x + 0.5 - 20) * (1.25 / 40);
    const TfSample t = c->rq.tf.evaluate(wx);
    EXPECT_NEAR(img.at(x, y)[3], -std::expm1(-2 * t.tau), 1e-4);
}

TEST(SlicingRender, ImagesDoNotDependOnTheThreadCount) {
    auto c = slabCase(9, 1, "gf3");
    c->rq.camera.eye = {2.5, 1.8, 3.0};
    c->rq.variant.setAssignment("slices=20");
    const int before = threadCount();
    setThreadCount(1);
    const Image one = render(c->rq);
    setThreadCount(std::max(2, before));
    const Image many = render(c->rq);
    setThreadCount(before);
    ASSERT_EQ(one.pixelCount(), many.pixelCount());
    for (int y = 0; y < one.height(); ++y)
        for (int x = 0; x < one.width(); ++x) ASSERT_EQ(one.at(x, y), many.at(x, y));
}

std::string errorOf(RenderRequest& rq) {
    try {
        render(rq);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

TEST(SlicingRender, PathsAProfileLacksAreClearErrors) {
    auto c = slabCase(5, 1, "gf3");
    c->rq.variant.setAssignment("tf_table=rgba32f");
    EXPECT_NE(errorOf(c->rq).find("tf_table=rgba32f needs a fragment program"), std::string::npos);
    c->rq.variant.setAssignment("tf_table=rgba8");
    c->rq.variant.setAssignment("volume_format=hilo16");
    EXPECT_NE(errorOf(c->rq).find("volume_format=hilo16 with classify=post"), std::string::npos);
    c->rq.volume = nullptr;
    EXPECT_NE(errorOf(c->rq).find("slicing needs a volume"), std::string::npos);
}

}  // namespace
}  // namespace tetrast::tetra
