#include "tetra/pt/pt_classify.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <random>

#include "core/camera.h"

namespace tetrast::tetra {
namespace {

// Independent model: the chord of a ray through a tet by clipping against its four face
// half-spaces (Cyrus–Beck). Returns false if the ray misses.
bool rayChord(const std::array<glm::dvec3, 4>& p, const glm::dvec3& o, const glm::dvec3& d,
              double& t0, double& t1) {
    t0 = -1e300;
    t1 = 1e300;
    for (int f = 0; f < 4; ++f) {
        glm::dvec3 v[3];
        int n = 0;
        for (int k = 0; k < 4; ++k)
            if (k != f) v[n++] = p[static_cast<size_t>(k)];
        glm::dvec3 nrm = glm::cross(v[1] - v[0], v[2] - v[0]);
        if (glm::dot(nrm, p[static_cast<size_t>(f)] - v[0]) > 0) nrm = -nrm;  // outward
        const double num = glm::dot(nrm, v[0] - o), den = glm::dot(nrm, d);
        if (den == 0.0) {
            if (num < 0) return false;
            continue;
        }
        const double t = num / den;
        if (den < 0)
            t0 = std::max(t0, t);
        else
            t1 = std::min(t1, t);
    }
    return t1 >= t0;
}

double ndcArea(const glm::dmat4& vp, const glm::dvec3& a, const glm::dvec3& b,
               const glm::dvec3& c) {
    auto pr = [&](const glm::dvec3& x) {
        const glm::dvec4 h = vp * glm::dvec4(x, 1.0);
        return glm::dvec2(h.x / h.w, h.y / h.w);
    };
    const glm::dvec2 A = pr(a), B = pr(b), C = pr(c);
    return 0.5 * std::abs((B.x - A.x) * (C.y - A.y) - (B.y - A.y) * (C.x - A.x));
}

double hullArea(const glm::dmat4& vp, const std::array<glm::dvec3, 4>& p) {
    // Area of the convex hull of four projected points: the largest of the two ways of
    // splitting, i.e. max over the 3 quadrilateral orders and the 4 triangles.
    double best = 0;
    for (int i = 0; i < 4; ++i) {
        int o[3], n = 0;
        for (int k = 0; k < 4; ++k)
            if (k != i) o[n++] = k;
        best = std::max(best, ndcArea(vp, p[static_cast<size_t>(o[0])],
                                      p[static_cast<size_t>(o[1])], p[static_cast<size_t>(o[2])]));
    }
    const int quads[3][4] = {{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 1, 3, 2}};
    auto pr = [&](int k) {
        const glm::dvec4 h = vp * glm::dvec4(p[static_cast<size_t>(k)], 1.0);
        return glm::dvec2(h.x / h.w, h.y / h.w);
    };
    for (const auto& qd : quads) {
        double a = 0;
        for (int k = 0; k < 4; ++k) {
            const glm::dvec2 u = pr(qd[k]), v = pr(qd[(k + 1) % 4]);
            a += u.x * v.y - u.y * v.x;
        }
        // Only a simple (non-self-intersecting) order gives the hull; its area is the max.
        best = std::max(best, 0.5 * std::abs(a));
    }
    return best;
}

struct View {
    glm::dmat4 vp;
    bool persp;
    glm::dvec3 eye, dir;
};

View makeView(std::mt19937& rng, bool persp) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Camera cam;
    cam.projection = persp ? Projection::Perspective : Projection::Orthographic;
    cam.eye = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng))) * 6.0;
    cam.target = {0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)};
    cam.orthoHeight = 4.0;
    cam.width = cam.height = 256;
    return {cam.viewProjection(), persp, cam.eye, cam.viewDir()};
}

// The linear scalar field of the tet at point x (barycentric).
double fieldAt(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
               const glm::dvec3& x) {
    const glm::dvec3 a = p[1] - p[0], b = p[2] - p[0], c = p[3] - p[0], r = x - p[0];
    const double det = glm::dot(a, glm::cross(b, c));
    const double l1 = glm::dot(r, glm::cross(b, c)) / det, l2 = glm::dot(a, glm::cross(r, c)) / det,
                 l3 = glm::dot(a, glm::cross(b, r)) / det;
    return s[0] * (1 - l1 - l2 - l3) + s[1] * l1 + s[2] * l2 + s[3] * l3;
}

void checkFan(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s, const View& v,
              int seed) {
    const PtFan fan = classifyTet(p, s, v.vp, v.persp, v.eye, v.dir);
    // Coverage: the fan's triangles tile the projected hull (no gap, no overlap).
    double area = 0;
    for (int t = 0; t < fan.triangleCount; ++t) {
        const auto& tri = fan.triangle[static_cast<size_t>(t)];
        area += ndcArea(v.vp, fan.vertex[tri[0]].position, fan.vertex[tri[1]].position,
                        fan.vertex[tri[2]].position);
    }
    const double hull = hullArea(v.vp, p);
    EXPECT_NEAR(area, hull, 1e-9 * std::max(1.0, hull))
        << "seed " << seed << " class " << fan.ptClass;
    // The thick vertex: front and back lie on one eye ray, the chord of the tet along it.
    const PtVertex& tv = fan.vertex[0];
    const glm::dvec3 dir = v.persp ? glm::normalize(tv.position - v.eye) : v.dir;
    double t0, t1;
    ASSERT_TRUE(rayChord(p, tv.position - dir * 1e-3, dir, t0, t1)) << "seed " << seed;
    EXPECT_NEAR(t1 - t0, tv.thickness, 1e-7) << "seed " << seed << " class " << fan.ptClass;
    EXPECT_NEAR(glm::length(tv.back - tv.position), tv.thickness, 1e-9);
    EXPECT_NEAR(tv.sFront, fieldAt(p, s, tv.position), 1e-7) << "seed " << seed;
    EXPECT_NEAR(tv.sBack, fieldAt(p, s, tv.back), 1e-7) << "seed " << seed;
    if (tv.thickness > 1e-9) {
        // Front is nearer the eye than back.
        EXPECT_LE(glm::dot(tv.position - v.eye, dir), glm::dot(tv.back - v.eye, dir) + 1e-12);
    }
}

TEST(PtClassify, RandomTetsOrthographicAndPerspective) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int classCount[3] = {0, 0, 0};
    for (int seed = 0; seed < 400; ++seed) {
        std::array<glm::dvec3, 4> p;
        for (auto& x : p) x = {u(rng), u(rng), u(rng)};
        const std::array<double, 4> s = {u(rng), u(rng), u(rng), u(rng)};
        const View v = makeView(rng, seed % 2 == 1);
        checkFan(p, s, v, seed);
        classCount[classifyTet(p, s, v.vp, v.persp, v.eye, v.dir).ptClass]++;
    }
    EXPECT_GT(classCount[1], 50);  // both classes are exercised
    EXPECT_GT(classCount[2], 50);
}

TEST(PtClassify, DegenerateProjectionsKeepTheirThickness) {
    // Looking down −z orthographically: vertex 3 projects exactly onto edge 0–1's midpoint.
    const std::array<glm::dvec3, 4> p = {glm::dvec3{-1, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}};
    const std::array<double, 4> s = {0, 1, 2, 3};
    Camera cam;
    cam.projection = Projection::Orthographic;
    cam.eye = {0, 0, 5};
    cam.target = {0, 0, 0};
    cam.orthoHeight = 4;
    cam.width = cam.height = 64;
    const View v{cam.viewProjection(), false, cam.eye, cam.viewDir()};
    const PtFan fan = classifyTet(p, s, v.vp, false, v.eye, v.dir);
    EXPECT_EQ(fan.ptClass, 1);
    checkFan(p, s, v, -1);
    // Thick vertex at (0,0): from the edge midpoint (z = 0) to vertex 3 (z = −1).
    EXPECT_NEAR(fan.vertex[0].thickness, 1.0, 1e-12);
    EXPECT_NEAR(fan.vertex[0].sFront, 0.5, 1e-12);
    EXPECT_NEAR(fan.vertex[0].sBack, 3.0, 1e-12);

    // Two vertices on one eye ray (coincident projections).
    const std::array<glm::dvec3, 4> q = {glm::dvec3{0, 0, 0.5}, {0, 0, -0.5}, {1, 0, 0}, {0, 1, 0}};
    checkFan(q, s, v, -2);
    EXPECT_NEAR(classifyTet(q, s, v.vp, false, v.eye, v.dir).vertex[0].thickness, 1.0, 1e-12);

    // Seen edge-on: all four project onto one line (zero area, still classified).
    const std::array<glm::dvec3, 4> r = {glm::dvec3{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, {1, 0, 1}};
    const PtFan flat = classifyTet(r, s, v.vp, false, v.eye, v.dir);
    EXPECT_EQ(flat.ptClass, 1);
}

}  // namespace
}  // namespace tetrast::tetra
