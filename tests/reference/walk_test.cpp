// No-leak tests of the reference tet walk on real and generated non-convex meshes:
// for random lines, the sum of segment lengths equals the inside length computed
// independently by brute-force ray/triangle intersection of every boundary face.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <random>

#include "reference/renderer.h"
#include "test_data.h"
#include "tetra/mesh/generators.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/mesh/structured.h"

namespace tetrast::reference {
namespace {

// Möller–Trumbore in double, both sides; returns false when parallel.
bool hitTriangle(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& a, const glm::dvec3& b,
                 const glm::dvec3& c, double& t) {
    const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (det == 0.0) return false;
    const double inv = 1.0 / det;
    const glm::dvec3 s = o - a;
    const double u = glm::dot(s, p) * inv;
    if (u < 0.0 || u > 1.0) return false;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(d, q) * inv;
    if (v < 0.0 || u + v > 1.0) return false;
    t = glm::dot(e2, q) * inv;
    return true;
}

struct LeakReport {
    int rays = 0, skipped = 0, mismatches = 0;
    double worst = 0;
    uint64_t walkFailures = 0;
};

LeakReport checkRandomLines(const TetMesh& mesh, int count, uint64_t seed) {
    const TransferFunction tf({{0.0, 1, 1, 1, 1}});
    Renderer r(mesh, tf, {});
    const Tracer& tr = r.tracer();
    std::vector<std::array<glm::dvec3, 3>> tris;
    for (const BoundaryFace& f : tr.topology().boundary) {
        const auto v = boundaryFaceVertices(mesh, f);
        tris.push_back({mesh.position(v[0]), mesh.position(v[1]), mesh.position(v[2])});
    }
    const Bounds3 b = mesh.bounds();
    const double diag = glm::length(b.extent());
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    LeakReport rep;
    std::vector<Segment> segs;
    std::vector<double> hits;
    for (int i = 0; i < count; ++i) {
        const double z = 2 * u(rng) - 1, phi = 2 * M_PI * u(rng);
        const glm::dvec3 dirOut(std::sqrt(1 - z * z) * std::cos(phi),
                                std::sqrt(1 - z * z) * std::sin(phi), z);
        const glm::dvec3 o = b.center() + 2.0 * diag * dirOut;
        const glm::dvec3 target = b.lo + glm::dvec3(u(rng), u(rng), u(rng)) * b.extent();
        const glm::dvec3 d = glm::normalize(target - o);
        hits.clear();
        for (const auto& t : tris) {
            double th;
            if (hitTriangle(o, d, t[0], t[1], t[2], th)) hits.push_back(th);
        }
        ++rep.rays;
        if (hits.size() % 2 != 0) {  // grazing an edge: not in general position
            ++rep.skipped;
            continue;
        }
        std::sort(hits.begin(), hits.end());
        double inside = 0;
        for (size_t k = 0; k + 1 < hits.size(); k += 2) inside += hits[k + 1] - hits[k];
        segs.clear();
        TraceStats st;
        tr.trace(o, d, 0.0, 1e30, segs, st);
        rep.walkFailures += st.walkFailures;
        double len = 0;
        for (const Segment& s : segs) len += s.t1 - s.t0;
        const double err = std::fabs(len - inside);
        rep.worst = std::max(rep.worst, err / diag);
        if (err > 1e-9 * diag || st.entries != hits.size() / 2) ++rep.mismatches;
    }
    return rep;
}

TEST(Walk, SpxRandomLinesNoLeaks) {
    TETRAST_REQUIRE_DATA(path, "spx/spx.vtk");
    const TetMesh mesh = tetra::readMesh(path);
    ASSERT_EQ(mesh.tetCount(), 12936u);
    const LeakReport rep = checkRandomLines(mesh, 10000, 12936);
    EXPECT_EQ(rep.walkFailures, 0u);
    EXPECT_EQ(rep.mismatches, 0) << "worst relative length error " << rep.worst;
    EXPECT_LT(rep.skipped, 10);
    EXPECT_LT(rep.worst, 1e-9);
}

TEST(Walk, SpxRaysAimedAtVerticesAndEdges) {
    TETRAST_REQUIRE_DATA(path, "spx/spx.vtk");
    const TetMesh mesh = tetra::readMesh(path);
    Renderer r(mesh, TransferFunction({{0.0, 1, 1, 1, 1}}), {});
    const double diag = glm::length(mesh.bounds().extent());
    std::mt19937_64 rng(2896);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::uniform_int_distribution<uint32_t> pickV(0, static_cast<uint32_t>(mesh.vertexCount() - 1));
    std::uniform_int_distribution<size_t> pickT(0, mesh.tetCount() - 1);
    std::vector<Segment> a, b;
    int checked = 0;
    for (int i = 0; i < 3000; ++i) {
        const glm::dvec3 eye = mesh.bounds().center() +
                               1.5 * diag * glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
        // Aim at a vertex, or at the midpoint of a tet edge.
        glm::dvec3 aim;
        if (i % 2 == 0) {
            aim = mesh.position(pickV(rng));
        } else {
            const Tet& t = mesh.tets[pickT(rng)];
            aim = 0.5 * (mesh.position(t[0]) + mesh.position(t[static_cast<size_t>(1 + i % 3)]));
        }
        const glm::dvec3 d = glm::normalize(aim - eye);
        TraceStats sa, sb;
        a.clear();
        b.clear();
        r.tracer().trace(eye, d, 0.0, 1e30, a, sa);
        // The same line moved by 1e-9 of the mesh size.
        const glm::dvec3 side = glm::normalize(glm::cross(d, glm::dvec3(0.3, 0.7, 0.1)));
        r.tracer().trace(eye + 1e-9 * diag * side, d, 0.0, 1e30, b, sb);
        EXPECT_EQ(sa.walkFailures + sb.walkFailures, 0u);
        double la = 0, lb = 0;
        for (const Segment& s : a) la += s.t1 - s.t0;
        for (const Segment& s : b) lb += s.t1 - s.t0;
        for (size_t k = 1; k < a.size(); ++k) EXPECT_LE(a[k - 1].t1, a[k].t0 + 1e-12 * diag);
        EXPECT_NEAR(la, lb, 1e-6 * diag) << "ray " << i;
        EXPECT_TRUE(std::isfinite(la));
        checked += a.empty() ? 0 : 1;
    }
    EXPECT_GT(checked, 2500);
}

TEST(Walk, TorusReentryDoubleThickness) {
    tetra::TorusParams tp;  // R = 1, r = 0.4
    const TetMesh torus0 = tetra::tetrahedralize(tetra::makeTorusSurface(tp), "pq1.4", "torus");
    TetMesh torus = torus0;
    torus.setField("s", std::vector<double>(torus.vertexCount(), 0.0));
    const double tau = 0.9;
    const TransferFunction tf({{0.0, 1, 0.5, 0.25, tau}});
    RenderOptions ro;
    ro.integrator.epsilon = 0;
    Renderer r(torus, tf, {}, ro);
    // The x axis runs through the ring of surface vertices at u = 0 and u = π: it crosses
    // the tube twice, 2·(2r) inside, entering through vertices.
    std::vector<Segment> segs;
    TraceStats st;
    r.tracer().trace({-3, 0, 0}, {1, 0, 0}, 0.0, 100.0, segs, st);
    EXPECT_EQ(st.walkFailures, 0u);
    EXPECT_EQ(st.entries, 2u);
    double len = 0;
    for (const Segment& s : segs) len += s.t1 - s.t0;
    EXPECT_NEAR(len, 4 * tp.minorRadius, 1e-12);
    // Rendered with an orthographic camera down +x: alpha = 1 − exp(−tau·1.6) at the centre.
    Camera cam;
    cam.projection = Projection::Orthographic;
    cam.eye = {-3, 0, 0};
    cam.target = {0, 0, 0};
    cam.up = {0, 0, 1};
    cam.orthoHeight = 0.2;
    cam.width = cam.height = 1;
    std::vector<Segment> s2;
    const RayResult res = r.traceRay(cam.ray(0.5, 0.5), cam, s2, st);
    EXPECT_NEAR(res.a, 1 - std::exp(-tau * 4 * tp.minorRadius), 1e-12);
    EXPECT_NEAR(res.g, 0.5 * (1 - std::exp(-tau * 4 * tp.minorRadius)), 1e-12);
    const LeakReport rep = checkRandomLines(torus, 2000, 7);
    EXPECT_EQ(rep.walkFailures, 0u);
    EXPECT_EQ(rep.mismatches, 0) << rep.worst;
}

TEST(Walk, TwoGearsNoLeaks) {
    tetra::TwoGearsParams gp;
    TetMesh gears = tetra::tetrahedralize(tetra::makeTwoGearsSurface(gp), "pq1.4", "two_gears");
    gears.setField("s", std::vector<double>(gears.vertexCount(), 0.0));
    const LeakReport rep = checkRandomLines(gears, 2000, 11);
    EXPECT_EQ(rep.walkFailures, 0u);
    EXPECT_EQ(rep.mismatches, 0) << rep.worst;
    EXPECT_LT(rep.skipped, 5);
}

TEST(Walk, FarFromOriginNoLeaks) {
    // A small grid far from the origin: the float Embree boxes/ray must stay conservative.
    TetMesh m = tetra::makeGrid({6, 5, 4}, {1e4, -2e4, 3e4}, {1e4 + 1.0, -2e4 + 0.8, 3e4 + 0.6}, 5);
    m.setField("s", std::vector<double>(m.vertexCount(), 0.0));
    const LeakReport rep = checkRandomLines(m, 3000, 5);
    EXPECT_EQ(rep.walkFailures, 0u);
    EXPECT_EQ(rep.mismatches, 0) << rep.worst;
    EXPECT_LT(rep.skipped, 5);
}

}  // namespace
}  // namespace tetrast::reference
