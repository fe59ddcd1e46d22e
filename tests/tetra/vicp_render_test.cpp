// vicp/gf3 (Weiler, Kraus & Ertl 2002) through tetra::render: the Figure 7 edge
// artifact measured on the debug=thickness image, and every optical model against the
// Embree reference (small images, stated tolerances).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <glm/geometric.hpp>

#include "core/error.h"
#include "core/parallel.h"
#include "reference/metrics.h"
#include "vicp_fixture.h"

namespace tetrast::tetra {
namespace {

using namespace vicptest;

TEST(VicpRender, PerspectiveCameraIsAClearError) {
    Case c = orbitalGrid(3);
    c.tf = TransferFunction({{0.0, 1, 1, 1, 1.0}});
    c.optics.model = OpticalModel::Emission;
    c.camera.projection = Projection::Perspective;
    try {
        renderVicpCase(c, pipeline::Profile::gf3());
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("orthographic only"), std::string::npos) << e.what();
    }
}

// Their Figure 7: each cell of a grid rendered alone as a thickness image (l / longest edge).
// A "seam" pixel is one well inside the projection (true thickness > q/4) that shows less
// than half of it. Without the edge fix the seams line every edge between two front faces;
// with it at most about one pixel per tet remains (their §4.3 claim).
TEST(VicpRender, EdgeFixRemovesTheFigure7Seams) {
    const Case grid = orbitalGrid(3);  // 2³ cells × 5 = 40 tets of different shapes
    long seams[2] = {0, 0};
    long inside = 0;
    for (size_t t = 0; t < grid.mesh.tetCount(); ++t) {
        const SingleTet one = singleTet(grid.mesh, t, Projection::Orthographic);
        for (int fix = 0; fix < 2; ++fix) {
            const Image img =
                renderVicpCase(one.c, pipeline::Profile::gf3(),
                               {"debug=thickness", fix ? "edge_fix=on" : "edge_fix=off"});
            forInteriorPixels(one, [&](int x, int y, double truth) {
                inside += fix;
                if (double(img.at(x, y)[0]) * one.q < 0.5 * truth) ++seams[fix];
            });
        }
    }
    const double perTet = double(seams[1]) / double(grid.mesh.tetCount());
    std::printf(
        "Figure 7 seams over %zu tets (%ld interior pixels): edge_fix=off %ld, on %ld "
        "(%.2f per tet)\n",
        grid.mesh.tetCount(), inside, seams[0], seams[1], perTet);
    EXPECT_GT(seams[0], 10 * std::max<long>(1, seams[1]));
    EXPECT_LE(perTet, 1.0);
}

struct ModelCase {
    const char* name;
    OpticalModel model;
    bool depthCue;
    double maxAbs, rmse, over4;  // tolerances, see the comment at the test
    reference::Channels channels = reference::Channels::Rgba;
};

// Every optical model of their §5 on a generated orbital field (6³ grid, 625 tets, 64²),
// on the gf3 profile against the Embree reference. What the GeForce3 path quantises: l/q in
// the 8-bit minimum texture (128³, ±1/256 plus the trilinear filter of min()), the 8-bit
// tables (128², 128²×16), 9-bit combiner registers, the 8-bit primary colour (q/qMax, shade,
// cue), the 8-bit framebuffer re-rounded by every blended fragment (emission sums 5-10 per
// pixel), and the per-vertex depth cue (the reference cues every point). Single pixels
// differ much more: the Fig. 7 remnants, sliver faces at the silhouette after 4-bit vertex
// snapping, and isosurface holes where a zero thickness hides the crossing (max 1). The
// tolerances are the measured values (2026-12-13: max / rmse / share > 4/255 printed by the
// test) with about 1.5x headroom on rmse and the share, and a max that still catches a
// wrong model (e.g. a missing l factor gives max 0.95 on emission).
TEST(VicpRender, EveryOpticalModelAgainstTheReferenceOnAnOrbitalField) {
    Case c = orbitalGrid(6);
    c.tf = orbitalTf();
    const ModelCase cases[] = {
        // emission's alpha (∫tau) has no channel here: the additive sum is of colour only
        {"emission", OpticalModel::Emission, false, 0.5, 0.022, 0.15, reference::Channels::Rgb},
        {"emission+cue", OpticalModel::Emission, true, 0.6, 0.023, 0.35, reference::Channels::Rgb},
        {"absorption", OpticalModel::Absorption, false, 0.35, 0.009, 0.07},
        {"mip", OpticalModel::Mip, false, 0.55, 0.008, 0.02},
        {"emission_absorption", OpticalModel::EmissionAbsorption, false, 0.35, 0.013, 0.08},
        {"isosurface", OpticalModel::Isosurface, false, 1.01, 0.09, 0.06},
    };
    for (const ModelCase& mc : cases) {
        c.optics = OpticalParams{};
        c.optics.model = mc.model;
        if (mc.depthCue) c.optics.depthCue = DepthCue{3.5, 6.0, 0.3};
        if (mc.model == OpticalModel::Isosurface) {
            c.optics.isovalues = {{0.1, {0.9, 0.3, 0.2}}, {0.5, {0.2, 0.8, 0.3}}};
            c.optics.lights = {{glm::normalize(glm::dvec3(0.5, 0.6, 1.0)), 0.6},
                               {glm::normalize(glm::dvec3(-1.0, 0.3, 0.2)), 0.3}};
        }
        RenderStats st;
        const Image img =
            renderVicpCase(c, pipeline::Profile::gf3(), {"lut_size=128", "lut_length=16"}, &st);
        const Image ref = clamp01(referenceOf(c));
        const auto m = reference::compareImages(img, ref, mc.channels);
        if (std::getenv("VICP_DUMP")) {
            writeImage(std::string("/tmp/vicp_") + mc.name + ".png", img);
            writeImage(std::string("/tmp/vicp_") + mc.name + "_ref.png", ref);
        }
        std::printf("vicp/gf3 %-20s max %.4f rmse %.5f >4/255 %.4f (tets %zu, fragments %llu)\n",
                    mc.name, m.maxAbs, m.rmse, m.over4, st.tetsDrawn,
                    static_cast<unsigned long long>(st.draw.fragments));
        EXPECT_GT(st.tetsDrawn, 0u) << mc.name;
        // Unsorted except emission_absorption (the convex grid gets MPVO).
        EXPECT_EQ(st.sortMethod, mc.model == OpticalModel::EmissionAbsorption ? "mpvo" : "none")
            << mc.name;
        EXPECT_LT(m.maxAbs, mc.maxAbs) << mc.name;
        EXPECT_LT(m.rmse, mc.rmse) << mc.name;
        EXPECT_LT(m.over4, mc.over4) << mc.name;
    }
}

// Their Table 2: the short arrays change the image negligibly; any thread count gives the same
// bits; MIP refuses a non-black background; EA refuses sort=none.
TEST(VicpRender, ShortLayoutThreadsAndModelErrors) {
    Case c = orbitalGrid(5);
    c.tf = orbitalTf();
    c.optics.model = OpticalModel::Emission;
    const std::vector<std::string> k = {"lut_size=64"};
    setThreadCount(1);
    const Image f1 = renderVicpCase(c, pipeline::Profile::gf3(), k);
    setThreadCount(2);
    const Image f2 = renderVicpCase(c, pipeline::Profile::gf3(), k);
    setThreadCount(0);
    EXPECT_EQ(reference::compareImages(f1, f2).maxAbs, 0.0);
    std::vector<std::string> ks = k;
    ks.push_back("layout=short");
    const auto m = reference::compareImages(renderVicpCase(c, pipeline::Profile::gf3(), ks), f1);
    std::printf("short vs float layout: max %.4f rmse %.5f\n", m.maxAbs, m.rmse);
    EXPECT_LT(m.rmse, 2e-3);
    c.optics.model = OpticalModel::Mip;
    RenderRequest rq;
    rq.mesh = &c.mesh;
    rq.topo = &c.topo;
    rq.camera = c.camera;
    rq.tf = c.tf;
    rq.optics = c.optics;
    rq.background = {0.2f, 0.2f, 0.2f, 1.f};
    rq.variant = Variant::make("vicp", "gf3");
    EXPECT_THROW(render(rq), InputError);
    rq.optics.model = OpticalModel::EmissionAbsorption;
    rq.background = {0, 0, 0, 0};
    rq.variant.set("sort", "none");
    EXPECT_THROW(render(rq), InputError);
}

}  // namespace
}  // namespace tetrast::tetra
