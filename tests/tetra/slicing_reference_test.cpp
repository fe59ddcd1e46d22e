// slicing/tex3d against the trilinear-volume reference (reference/volume_integrator.h) on a
// smooth volume: the error falls as the slice spacing shrinks, and with a float framebuffer
// on the exact profile it converges below 1e-3 RMSE.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "reference/metrics.h"
#include "reference/renderer.h"
#include "reference/volume_integrator.h"
#include "tetra/mesh/structured.h"
#include "tetra/render.h"
#include "tetra/slicing/volume.h"

namespace tetrast::tetra {
namespace {

struct SmoothCase {
    slicing::Volume volume;
    slicing::Carrier carrier;
    TetMesh mesh, carrierMesh;
    MeshTopology topo;
    RenderRequest rq;
};

// A Gaussian blob on 12³ samples over [0, 1]³ (small at the box faces), an affine-free view
// from an oblique direction, a TF with a breakpoint inside the range.
std::unique_ptr<SmoothCase> smoothCase(const slicing::Morph& morph = {}) {
    auto c = std::make_unique<SmoothCase>();
    c->volume = slicing::makeVolume({12, 12, 12}, {0, 0, 0}, {1, 1, 1}, [](const glm::dvec3& p) {
        const glm::dvec3 d = p - glm::dvec3(0.45, 0.55, 0.5);
        return std::exp(-glm::dot(d, d) / 0.08);
    });
    c->carrier = slicing::makeCarrier(c->volume, 3, 5, morph);
    c->carrierMesh = slicing::carrierMesh(c->carrier);
    c->mesh = makeGrid({12, 12, 12}, {0, 0, 0}, {1, 1, 1}, 5);
    c->mesh.setField("s", c->volume.values);
    c->topo = buildTopology(c->mesh);
    RenderRequest& rq = c->rq;
    rq.mesh = &c->mesh;
    rq.topo = &c->topo;
    rq.volume = &c->volume;
    rq.carrier = &c->carrier;
    rq.camera.projection = Projection::Orthographic;
    rq.camera.eye = {2.0, 1.6, 3.2};
    rq.camera.target = {0.5, 0.5, 0.5};
    rq.camera.orthoHeight = 1.9;
    rq.camera.width = rq.camera.height = 48;
    rq.tf = TransferFunction(
        {{0.0, 0.0, 0.0, 0.0, 0.0}, {0.4, 0.9, 0.3, 0.1, 2.0}, {1.0, 0.3, 0.6, 1.0, 6.0}});
    rq.variant = Variant::make("slicing", "tex3d");
    rq.profile = pipeline::Profile::exact();
    rq.profile.setKnob("fb.color", "rgba32f");
    for (const char* k : {"volume_format=hilo16", "tf_table=rgba32f", "tf_size=4096"})
        rq.variant.setAssignment(k);
    return c;
}

Image referenceImage(const SmoothCase& c, double* bound) {
    reference::RenderOptions ro;
    const reference::VolumeIntegrator vi(c.rq.tf, c.rq.optics, {c.volume.dims, c.volume.values},
                                         c.carrierMesh, c.carrier.index, ro.integrator);
    ro.volume = &vi;
    const reference::Renderer r(c.carrierMesh, c.rq.tf, c.rq.optics, ro);
    const reference::RenderOutput out = r.render(c.rq.camera, c.rq.background);
    *bound = out.stats.maxErrorBound;
    return out.image;
}

std::vector<double> spacingSweep(SmoothCase& c, const Image& ref) {
    std::vector<double> rmse;
    for (int n : {16, 32, 64, 128, 256}) {
        c.rq.variant.set("slices", std::to_string(n));
        const double e = reference::compareImages(render(c.rq), ref).rmse;
        std::printf("slices %3d: rmse %.3e\n", n, e);
        rmse.push_back(e);
    }
    return rmse;
}

TEST(SlicingReference, ErrorFallsWithTheSpacingAndConverges) {
    auto c = smoothCase();
    double bound = 0;
    const Image ref = referenceImage(*c, &bound);
    EXPECT_LT(bound, 1e-6);
    const std::vector<double> e = spacingSweep(*c, ref);
    for (size_t i = 0; i + 1 < e.size(); ++i)
        EXPECT_GE(e[i] / e[i + 1], 1.5) << "halving the spacing from step " << i;
    EXPECT_LT(e.back(), 1e-3);
}

TEST(SlicingReference, AnAffineMorphConvergesToo) {
    slicing::Morph m;
    m.affine = true;  // a shear and a stretch
    m.matrix = glm::dmat3(glm::dvec3(1.1, 0.0, 0.2), glm::dvec3(0.3, 0.9, 0.0),
                          glm::dvec3(0.0, -0.2, 1.0));
    m.offset = glm::dvec3(-0.1, 0.05, 0.0);
    auto c = smoothCase(m);
    double bound = 0;
    const Image ref = referenceImage(*c, &bound);
    const std::vector<double> e = spacingSweep(*c, ref);
    for (size_t i = 0; i + 1 < e.size(); ++i) EXPECT_GE(e[i] / e[i + 1], 1.5) << i;
    EXPECT_LT(e.back(), 1e-3);
}

}  // namespace
}  // namespace tetrast::tetra
