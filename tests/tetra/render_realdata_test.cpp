// PT on the real data sets: Blunt Fin and SPX render without cracks —
// with constant extinction, no pixel the reference covers is left empty by the render, and
// the render covers nothing the reference leaves empty.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "reference/renderer.h"
#include "test_data.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/render.h"

namespace tetrast::tetra {
namespace {

Camera frame(const TetMesh& m, const glm::dvec3& dir, int w, int h) {
    const Bounds3 b = m.bounds();
    const double r = 0.5 * glm::length(b.extent());
    Camera c;
    c.projection = Projection::Perspective;
    c.fovYDeg = 30;
    c.target = b.center();
    c.eye = b.center() +
            glm::normalize(dir) * (r / std::sin(15.0 * 3.14159265358979323846 / 180.0) * 1.05);
    c.up = {0, 0, 1};
    if (std::abs(glm::dot(glm::normalize(dir), c.up)) > 0.9) c.up = {0, 1, 0};
    c.zNear = 0.05 * r;
    c.zFar = 10 * r + glm::length(c.eye - c.target);
    c.width = w;
    c.height = h;
    return c;
}

// Counts (reference covered, render empty) and (render covered, reference empty) pixels.
std::pair<int, int> coverageMismatch(const TetMesh& mesh, const Camera& cam, const char* method,
                                     const char* profile) {
    const MeshTopology topo = buildTopology(mesh);
    const TransferFunction tf({{0.0, 1, 1, 1, 1.0}});
    RenderRequest rq;
    rq.mesh = &mesh;
    rq.topo = &topo;
    rq.camera = cam;
    rq.tf = tf;
    rq.variant = Variant::make("pt", method);
    rq.variant.set("sort", "none");  // coverage does not depend on the order
    if (std::string(method) == "preint") {
        rq.variant.set("lut_size", "16");
        rq.variant.set("lut_length", "64");
    }
    rq.profile = pipeline::Profile::preset(profile);
    const Image img = render(rq);
    reference::RenderOptions ro;
    const Image ref =
        reference::Renderer(mesh, tf, OpticalParams{}, ro).render(cam, {0, 0, 0, 0}).image;
    // Thin silhouette slivers give opacities below half an 8-bit step, which an RGBA8
    // framebuffer rounds to 0: a pixel counts as covered by the reference when its opacity is
    // at least 2/255. With few sub-pixel bits (gf3: 4) a pixel centre within 1/32 px of the
    // silhouette may flip to the other side of the snapped edge — a silhouette shift, not a
    // crack — so on such profiles only pixels whose whole 3×3 neighbourhood agrees in the
    // reference count. With `exact` (16 bits) every pixel counts.
    const bool strict = rq.profile.raster.subpixelBits >= 16;
    auto covered = [&](int x, int y) { return ref.at(x, y)[3] >= 2.f / 255.f; };
    auto empty = [&](int x, int y) { return ref.at(x, y)[3] == 0.f; };
    auto all3x3 = [&](int x, int y, auto&& pred) {
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                const int u = std::clamp(x + dx, 0, img.width() - 1),
                          v = std::clamp(y + dy, 0, img.height() - 1);
                if (!pred(u, v)) return false;
            }
        return true;
    };
    int holes = 0, extra = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x) {
            const float a = img.at(x, y)[3];
            if (a == 0.f && (strict ? covered(x, y) : all3x3(x, y, covered))) ++holes;
            if (a > 0.f && (strict ? empty(x, y) : all3x3(x, y, empty))) ++extra;
        }
    return {holes, extra};
}

TEST(RenderRealData, SpxHasNoCracks) {
    TETRAST_REQUIRE_DATA(file, "spx/spx.vtk");
    const TetMesh mesh = readMesh(file);
    for (const char* profile : {"gf3", "exact"})
        for (const char* method : {"classic", "stein", "preint"}) {
            const auto [holes, extra] =
                coverageMismatch(mesh, frame(mesh, {1, 0.6, 0.4}, 160, 120), method, profile);
            EXPECT_EQ(holes, 0) << method << " on " << profile;
            EXPECT_EQ(extra, 0) << method << " on " << profile;
        }
}

TEST(RenderRealData, BluntFinHasNoCracks) {
    TETRAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    TETRAST_REQUIRE_DATA(q, "bluntfin/bluntfinq.bin");
    const TetMesh mesh = readPlot3d(xyz, q, "density");
    for (const char* method : {"classic", "stein", "preint"}) {
        const auto [holes, extra] =
            coverageMismatch(mesh, frame(mesh, {-0.5, -1, 0.6}, 200, 150), method, "gf3");
        EXPECT_EQ(holes, 0) << method;
        EXPECT_EQ(extra, 0) << method;
    }
}

}  // namespace
}  // namespace tetrast::tetra
