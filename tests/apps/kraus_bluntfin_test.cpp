// Issue 11 "must show": the all-remedies pt/kraus render of Blunt Fin (perspective
// interpolation, HILO16 table on the logarithmic length axis, MPVONC order; scenes/bluntfin.json)
// is within a mean absolute error of 1/255 of the Embree reference, with an fp16 colour buffer
// on the nv40 profile and with a binary32 buffer on the exact profile. The image is 400×300
// (the scene's camera, half the 800×600 of the paper's Table 1) to keep the test near 2 s;
// bench/render_bench.cpp times the full size.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "apps/scene/scene.h"
#include "reference/metrics.h"
#include "reference/renderer.h"
#include "test_data.h"
#include "tetra/render.h"

namespace tetrast {
namespace {

TEST(KrausBluntFin, AllRemediesAreWithinOneStepOfTheReference) {
    TETRAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    scene::Scene sc = scene::loadScene(test::sourceDir() / "scenes" / "bluntfin.json");
    sc.camera.camera.width = 400;
    sc.camera.camera.height = 300;
    const TetMesh mesh = scene::loadSceneMesh(sc);
    const MeshTopology topo = buildTopology(mesh);
    const Camera cam = scene::sceneCamera(sc, mesh);
    reference::RenderOptions ro;
    const Image ref =
        reference::Renderer(mesh, sc.tf, sc.optics, ro).render(cam, sc.background).image;
    for (const auto& [profile, fb] : {std::pair{"nv40", "rgba16f"}, {"exact", "rgba32f"}}) {
        tetra::RenderRequest rq;
        rq.mesh = &mesh;
        rq.topo = &topo;
        rq.camera = cam;
        rq.tf = sc.tf;
        rq.optics = sc.optics;
        rq.background = sc.background;
        rq.variant = tetra::Variant::make("pt", "kraus");
        rq.variant.set("interp", "perspective");
        rq.variant.set("lut", "hilo16");
        rq.variant.set("lut_scale", "log");
        rq.variant.set("sort", "mpvonc");
        rq.variant.set("fb", fb);
        rq.profile = pipeline::Profile::preset(profile);
        tetra::RenderStats st;
        const Image img = tetra::render(rq, &st);
        const auto m = reference::compareImages(img, ref);
        std::printf(
            "Blunt Fin 400x300 pt/kraus %s %s: mean abs %.6f (1/255 = %.6f), rmse %.5f, "
            "max %.4f, over 1/255 %.4f\n",
            profile, fb, m.meanAbs, 1 / 255.0, m.rmse, m.maxAbs, m.over1);
        EXPECT_LT(m.meanAbs, 1.0 / 255.0) << profile << " " << fb;
        EXPECT_EQ(st.sortMethod, "mpvonc");
    }
}

}  // namespace
}  // namespace tetrast
