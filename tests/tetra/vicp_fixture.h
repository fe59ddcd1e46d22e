// Test helpers shared by the vicp render tests (vicp/gf3 and vicp/fragment): the
// generated orbital scene, a render call, the Embree reference, the Cyrus–Beck thickness of a
// ray through one tet and the Figure 7 seam count on single-tet thickness images.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "reference/metrics.h"
#include "reference/renderer.h"
#include "tetra/mesh/fields.h"
#include "tetra/mesh/structured.h"
#include "tetra/render.h"

namespace tetrast::tetra::vicptest {

struct Case {
    TetMesh mesh;
    MeshTopology topo;
    Camera camera;
    TransferFunction tf;
    OpticalParams optics;
};

inline Case orbitalGrid(uint32_t n) {
    Case c;
    c.mesh = makeGrid({n, n, n}, {-1, -1, -1}, {1, 1, 1}, 5);
    AnalyticField f;
    f.kind = AnalyticField::Kind::Orbital;
    applyField(c.mesh, f, "orbital");
    c.topo = buildTopology(c.mesh);
    c.camera.projection = Projection::Orthographic;
    c.camera.eye = {2.5, 1.8, 3.5};
    c.camera.target = {0, 0, 0};
    c.camera.orthoHeight = 3.6;
    c.camera.width = c.camera.height = 64;
    return c;
}

inline TransferFunction orbitalTf() {
    return TransferFunction({{0.0, 0.0, 0.0, 0.0, 0.0},
                             {0.05, 0.1, 0.2, 1.0, 0.5},
                             {0.4, 0.2, 1.0, 0.4, 4.0},
                             {1.0, 1.0, 0.9, 0.2, 8.0}});
}

// `method` is gf3 or fragment; `knobs` are variant assignments.
inline Image renderVicpCase(const Case& c, const pipeline::Profile& prof,
                            std::vector<std::string> knobs = {}, RenderStats* st = nullptr,
                            const char* method = "gf3") {
    RenderRequest rq;
    rq.mesh = &c.mesh;
    rq.topo = &c.topo;
    rq.camera = c.camera;
    rq.tf = c.tf;
    rq.optics = c.optics;
    rq.variant = Variant::make("vicp", method);
    for (const auto& k : knobs) rq.variant.setAssignment(k);
    rq.profile = prof;
    return render(rq, st);
}

inline Image referenceOf(const Case& c) {
    reference::RenderOptions opt;
    reference::Renderer r(c.mesh, c.tf, c.optics, opt);
    return r.render(c.camera, {0, 0, 0, 0}).image;
}

// The 8-bit framebuffer holds [0, 1]: the reference clamped the same way.
inline Image clamp01(Image img) {
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int c = 0; c < 4; ++c)
                img.pixel(x, y)[c] = std::clamp(img.pixel(x, y)[c], 0.f, 1.f);
    return img;
}

// Cyrus–Beck thickness of the ray through tet 0 of `m`.
inline double chord(const TetMesh& m, const Ray& r) {
    double t0 = -1e300, t1 = 1e300;
    for (size_t f = 0; f < 4; ++f) {
        const auto& fv = kTetFace[f];
        const glm::dvec3 a = m.position(m.tets[0][size_t(fv[0])]);
        const glm::dvec3 n = glm::cross(m.position(m.tets[0][size_t(fv[1])]) - a,
                                        m.position(m.tets[0][size_t(fv[2])]) - a);
        const double num = glm::dot(n, a - r.origin), den = glm::dot(n, r.dir);
        if (den == 0.0) {
            if (num < 0.0) return 0.0;
            continue;
        }
        const double t = num / den;
        if (den < 0.0)
            t0 = std::max(t0, t);
        else
            t1 = std::min(t1, t);
    }
    return std::max(0.0, t1 - t0);
}

// Tet t of `grid` alone (scalars 0, 0.3, 0.6, 1) with its longest edge q, seen from a
// direction that varies with t, q ≈ 16 px (the cell size their Fig. 7 shows).
struct SingleTet {
    Case c;
    double q = 0;
};
inline SingleTet singleTet(const TetMesh& grid, size_t t, Projection proj) {
    SingleTet s;
    Case& c = s.c;
    for (uint32_t v : grid.tets[t]) c.mesh.addVertex(grid.position(v));
    c.mesh.tets.push_back({0, 1, 2, 3});
    c.mesh.setField("s", {0.0, 0.3, 0.6, 1.0});
    c.topo = buildTopology(c.mesh);
    glm::dvec3 ctr(0.0);
    for (uint32_t a = 0; a < 4; ++a) {
        ctr += 0.25 * c.mesh.position(a);
        for (uint32_t b = a + 1; b < 4; ++b)
            s.q = std::max(s.q, glm::length(c.mesh.position(a) - c.mesh.position(b)));
    }
    c.camera.projection = proj;
    c.camera.target = ctr;
    c.camera.eye = ctr + glm::dvec3(0.9, 0.55, 1.3 + 0.1 * double(t % 3));
    c.camera.orthoHeight = 3.0 * s.q;
    // perspective: the same q ≈ 16 px at the tet's distance (fov_y from the ortho height)
    c.camera.fovYDeg = 2.0 *
                       std::atan(0.5 * c.camera.orthoHeight / glm::length(c.camera.eye - ctr)) *
                       57.29577951308232;
    c.camera.width = c.camera.height = 48;
    c.tf = TransferFunction({{0.0, 1, 1, 1, 1.0}});
    c.optics.model = OpticalModel::Emission;
    return s;
}

// Pixels well inside the projection of a single tet and smooth over the pixel: the chord
// through the centre and the four corners is > q/4 and varies by at most q/4 (this leaves out
// pixels next to the silhouette, where vertex snapping moves sliver faces). `visit` gets the
// pixel and the chord through its centre.
inline void forInteriorPixels(const SingleTet& s,
                              const std::function<void(int, int, double)>& visit) {
    const Camera& cam = s.c.camera;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const double truth = chord(s.c.mesh, cam.ray(x + 0.5, y + 0.5));
            double lo = truth, hi = truth;
            for (const double dx : {0.0, 1.0})
                for (const double dy : {0.0, 1.0}) {
                    const double v = chord(s.c.mesh, cam.ray(x + dx, y + dy));
                    lo = std::min(lo, v);
                    hi = std::max(hi, v);
                }
            if (lo <= 0.25 * s.q || hi - lo > 0.25 * s.q) continue;
            visit(x, y, truth);
        }
}

}  // namespace tetrast::tetra::vicptest
