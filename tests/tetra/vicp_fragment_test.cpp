// vicp/fragment (Weiler, Kraus & Ertl 2002 §8): the exit search per fragment in an
// ARB fragment program. The thickness of single tets against the closed form (orthographic
// and perspective), the Figure 7 scene without seams, every optical model against the Embree
// reference next to vicp/gf3, thread-count independence and the profile error.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"
#include "tetra/vicp/vicp_program.h"
#include "vicp_fixture.h"

namespace tetrast::tetra {
namespace {

using namespace vicptest;

const char* projName(Projection p) {
    return p == Projection::Perspective ? "perspective" : "orthographic";
}

// debug=thickness writes l / l_max with l_max = the longest edge q of the single tet: on the
// exact profile (binary64 programs, 16 sub-pixel bits, float framebuffer) l equals the
// Cyrus–Beck chord of the pixel-centre ray to about 1e-6·q (the snapped vertices move the
// triangle by 2^-17 px); on nv3x (fp32 programs, 8 sub-pixel bits, RGBA8) to the 8-bit step.
TEST(VicpFragment, SingleTetThicknessMatchesTheClosedForm) {
    const Case grid = orbitalGrid(2);  // 5 tets of different shapes
    struct Prof {
        pipeline::Profile p;
        double tol;  // in units of q
    };
    const Prof profiles[] = {{pipeline::Profile::exact(), 2e-6},
                             {pipeline::Profile::nv3x(), 0.6 / 255 + 1e-4}};
    for (const Projection proj : {Projection::Orthographic, Projection::Perspective})
        for (const Prof& pr : profiles)
            for (size_t t = 0; t < grid.mesh.tetCount(); ++t) {
                const SingleTet one = singleTet(grid.mesh, t, proj);
                const Image img =
                    renderVicpCase(one.c, pr.p, {"debug=thickness"}, nullptr, "fragment");
                double worst = 0;
                long n = 0;
                forInteriorPixels(one, [&](int x, int y, double truth) {
                    ++n;
                    const double got = double(img.at(x, y)[0]) * one.q;
                    worst = std::max(worst, std::abs(got - truth) / one.q);
                    EXPECT_EQ(img.at(x, y)[3], 1.f);
                });
                EXPECT_GT(n, 5) << "tet " << t;
                EXPECT_LT(worst, pr.tol)
                    << projName(proj) << " " << pr.p.name << " tet " << t << " (" << n << " px)";
            }
}

// Their Figure 7 scene (the 40 tets of VicpRender.EdgeFixRemovesTheFigure7Seams, where
// vicp/gf3 with edge_fix=off shows about 3 seam pixels per tet): the per-fragment search has
// none, orthographic or perspective.
TEST(VicpFragment, NoFigure7Seams) {
    const Case grid = orbitalGrid(3);
    for (const Projection proj : {Projection::Orthographic, Projection::Perspective}) {
        long seams = 0, inside = 0;
        for (size_t t = 0; t < grid.mesh.tetCount(); ++t) {
            const SingleTet one = singleTet(grid.mesh, t, proj);
            const Image img = renderVicpCase(one.c, pipeline::Profile::nv3x(), {"debug=thickness"},
                                             nullptr, "fragment");
            forInteriorPixels(one, [&](int x, int y, double truth) {
                ++inside;
                if (double(img.at(x, y)[0]) * one.q < 0.5 * truth) ++seams;
            });
        }
        std::printf("vicp/fragment %s: %ld seam pixels of %ld interior pixels\n", projName(proj),
                    seams, inside);
        EXPECT_GT(inside, 500);
        EXPECT_EQ(seams, 0);
    }
}

struct ModelCase {
    const char* name;
    OpticalModel model;
    bool depthCue;
    double maxAbs, rmse;  // tolerances of vicp/fragment, see the comment at the tests
    bool belowGf3;        // rmse below vicp/gf3's (asserted where it holds)
    reference::Channels channels = reference::Channels::Rgba;
};

void setModel(Case& c, const ModelCase& mc) {
    c.optics = OpticalParams{};
    c.optics.model = mc.model;
    if (mc.depthCue) c.optics.depthCue = DepthCue{3.5, 6.0, 0.3};
    if (mc.model == OpticalModel::Isosurface) {
        c.optics.isovalues = {{0.1, {0.9, 0.3, 0.2}}, {0.5, {0.2, 0.8, 0.3}}};
        c.optics.lights = {{glm::normalize(glm::dvec3(0.5, 0.6, 1.0)), 0.6},
                           {glm::normalize(glm::dvec3(-1.0, 0.3, 0.2)), 0.3}};
    }
}

reference::ImageMetrics measure(const Case& c, const ModelCase& mc, const pipeline::Profile& p,
                                const char* method, const Image& ref) {
    RenderStats st;
    const Image img = renderVicpCase(c, p, {"lut_size=128", "lut_length=16"}, &st, method);
    if (std::getenv("VICP_DUMP"))
        writeImage(std::string("/tmp/vicp_") + method + "_" + mc.name + ".png", img);
    const auto m = reference::compareImages(img, ref, mc.channels);
    std::printf("vicp/%-8s %-6s %-20s max %.4f rmse %.5f >4/255 %.4f (tets %zu)\n", method,
                projName(c.camera.projection), mc.name, m.maxAbs, m.rmse, m.over4, st.tetsDrawn);
    EXPECT_GT(st.tetsDrawn, 0u) << mc.name;
    EXPECT_EQ(st.sortMethod, mc.model == OpticalModel::EmissionAbsorption ? "mpvo" : "none")
        << mc.name;
    return m;
}

void orthographicModels(const std::vector<ModelCase>& cases) {
    Case c = orbitalGrid(6);
    c.tf = orbitalTf();
    for (const ModelCase& mc : cases) {
        setModel(c, mc);
        const Image ref = clamp01(referenceOf(c));
        const auto g = measure(c, mc, pipeline::Profile::gf3(), "gf3", ref);
        const auto f = measure(c, mc, pipeline::Profile::nv3x(), "fragment", ref);
        EXPECT_LT(f.maxAbs, mc.maxAbs) << mc.name;
        EXPECT_LT(f.rmse, mc.rmse) << mc.name;
        if (mc.belowGf3) {
            EXPECT_LT(f.rmse, g.rmse) << mc.name;
        }
    }
}

// Every optical model on the orbital scene of VicpRender.EveryOpticalModelAgainstTheReference-
// OnAnOrbitalField (625 tets, 64², orthographic), vicp/fragment on nv3x next to vicp/gf3 on
// gf3 (two tests of three models, to keep each short). The per-fragment form has no 8-bit l/q
// from the minimum texture and its filtered min(), no Fig. 7 remnants, no 9-bit combiners;
// what remains is the 8-bit tables, the 8-bit primary colour (cue, shade), the per-vertex cue
// (emission+cue is the largest rmse for that reason) and the 8-bit framebuffer. Tolerances:
// the measured values (2026-12-13, printed: e.g. emission rmse 0.0022 vs gf3's 0.0144) with
// about 1.5x headroom on rmse and 2x on the maximum, except the isosurface's single-pixel
// maximum of 1 (a crossing found in one cell and missed by its neighbour at a shared edge).
// Every model's rmse is below vicp/gf3's.
TEST(VicpFragment, VolumeModelsAgainstTheReferenceOrthographic) {
    orthographicModels({
        {"emission", OpticalModel::Emission, false, 0.04, 0.0035, true, reference::Channels::Rgb},
        {"emission+cue", OpticalModel::Emission, true, 0.16, 0.013, true, reference::Channels::Rgb},
        {"absorption", OpticalModel::Absorption, false, 0.02, 0.0015, true},
    });
}

TEST(VicpFragment, MipEaIsosurfaceAgainstTheReferenceOrthographic) {
    orthographicModels({
        {"mip", OpticalModel::Mip, false, 0.05, 0.0022, true},
        {"emission_absorption", OpticalModel::EmissionAbsorption, false, 0.04, 0.0035, true},
        {"isosurface", OpticalModel::Isosurface, false, 1.01, 0.075, true},
    });
}

// An isosurface scene needs no transfer function (scene-format.md), so culling must not ask the
// (empty) TF: a cell is culled when no isovalue lies in its scalar range. Before this rule every
// cell was culled and the image was empty. Culled or not, the image is the same bit for bit.
TEST(VicpFragment, IsosurfaceCullingUsesTheIsovaluesNotTheTransferFunction) {
    Case c = orbitalGrid(6);
    c.tf = TransferFunction{};
    setModel(c, {"isosurface", OpticalModel::Isosurface, false, 0, 0, false});
    for (const char* method : {"fragment", "gf3"}) {
        SCOPED_TRACE(method);
        const pipeline::Profile p =
            std::string(method) == "gf3" ? pipeline::Profile::gf3() : pipeline::Profile::nv3x();
        RenderStats culled, all;
        const Image a = renderVicpCase(c, p, {"cull=on"}, &culled, method);
        const Image b = renderVicpCase(c, p, {"cull=off"}, &all, method);
        EXPECT_GT(culled.tetsDrawn, 0u);
        EXPECT_GT(culled.tetsCulled, 0u);  // cells between the isovalues are skipped
        EXPECT_EQ(culled.tetsDrawn + culled.tetsCulled, c.mesh.tetCount());
        EXPECT_EQ(all.tetsDrawn, c.mesh.tetCount());
        ASSERT_EQ(a.data().size(), b.data().size());
        EXPECT_TRUE(std::equal(a.data().begin(), a.data().end(), b.data().begin()));
    }
}

// The same scene through a perspective camera (vicp/gf3 refuses it): the eye at the same
// place, the field of view framing the same 3.6 units at the target. Errors as orthographic
// (measured 2026-12-13, printed), except one MIP pixel of 0.21 at a silhouette.
TEST(VicpFragment, EveryOpticalModelAgainstTheReferencePerspective) {
    Case c = orbitalGrid(6);
    c.tf = orbitalTf();
    c.camera.projection = Projection::Perspective;
    c.camera.fovYDeg = 2.0 * std::atan(0.5 * 3.6 / glm::length(c.camera.eye - c.camera.target)) *
                       57.29577951308232;
    const ModelCase cases[] = {
        {"emission", OpticalModel::Emission, false, 0.04, 0.0035, false, reference::Channels::Rgb},
        {"emission+cue", OpticalModel::Emission, true, 0.16, 0.013, false,
         reference::Channels::Rgb},
        {"absorption", OpticalModel::Absorption, false, 0.02, 0.0015, false},
        {"mip", OpticalModel::Mip, false, 0.4, 0.0035, false},
        {"emission_absorption", OpticalModel::EmissionAbsorption, false, 0.04, 0.0035, false},
        {"isosurface", OpticalModel::Isosurface, false, 1.01, 0.075, false},
    };
    for (const ModelCase& mc : cases) {
        setModel(c, mc);
        const Image ref = clamp01(referenceOf(c));
        const auto f = measure(c, mc, pipeline::Profile::nv3x(), "fragment", ref);
        EXPECT_LT(f.maxAbs, mc.maxAbs) << mc.name;
        EXPECT_LT(f.rmse, mc.rmse) << mc.name;
    }
}

// Any thread count gives the same bits (perspective, emission and EA); the short layout stays
// close to the float one; gf3 has no ARB_fragment_program.
TEST(VicpFragment, ThreadsLayoutAndProfileError) {
    Case c = orbitalGrid(5);
    c.tf = orbitalTf();
    c.camera.projection = Projection::Perspective;
    c.camera.fovYDeg = 40.0;
    for (const OpticalModel model : {OpticalModel::Emission, OpticalModel::EmissionAbsorption}) {
        c.optics.model = model;
        const std::vector<std::string> k = {"lut_size=64"};
        setThreadCount(1);
        const Image f1 = renderVicpCase(c, pipeline::Profile::nv3x(), k, nullptr, "fragment");
        setThreadCount(2);
        const Image f2 = renderVicpCase(c, pipeline::Profile::nv3x(), k, nullptr, "fragment");
        setThreadCount(0);
        ASSERT_EQ(f1.data().size(), f2.data().size());
        EXPECT_TRUE(std::equal(f1.data().begin(), f1.data().end(), f2.data().begin()))
            << toString(model);
        std::vector<std::string> ks = k;
        ks.push_back("layout=short");
        const auto m = reference::compareImages(
            renderVicpCase(c, pipeline::Profile::nv3x(), ks, nullptr, "fragment"), f1);
        std::printf("%s short vs float layout: max %.4f rmse %.5f\n",
                    std::string(toString(model)).c_str(), m.maxAbs, m.rmse);
        EXPECT_LT(m.rmse, 2e-3);
    }
    try {
        renderVicpCase(c, pipeline::Profile::gf3(), {}, nullptr, "fragment");
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("needs ARB_fragment_program"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("use profile nv3x"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace tetrast::tetra
