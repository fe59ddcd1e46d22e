// The object-space split of Kraus, Qiao & Ebert 2004 §2.2 (tetra/pt/kraus_split.h), checked
// against independent geometry: signed volumes, barycentric point location, projection.
#include "tetra/pt/kraus_split.h"

#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <random>

#include "core/camera.h"

namespace tetrast::tetra {
namespace {

double volume(const std::array<glm::dvec3, 4>& t) {
    return glm::dot(t[1] - t[0], glm::cross(t[2] - t[0], t[3] - t[0])) / 6.0;
}

// Barycentric coordinates of x in tet t (Cramer's rule on the 3×3 edge system).
std::array<double, 4> barycentric(const std::array<glm::dvec3, 4>& t, const glm::dvec3& x) {
    const double v = volume(t);
    std::array<double, 4> b{};
    for (size_t i = 0; i < 4; ++i) {
        auto u = t;
        u[i] = x;
        b[i] = volume(u) / v;
    }
    return b;
}

glm::dvec2 ndc(const glm::dmat4& vp, const glm::dvec3& x) {
    const glm::dvec4 c = vp * glm::dvec4(x, 1.0);
    return {c.x / c.w, c.y / c.w};
}

struct View {
    Camera cam;
    glm::dmat4 vp;
    bool persp;
};

View makeCamera(Projection proj, glm::dvec3 eye) {
    View s;
    s.cam.projection = proj;
    s.cam.eye = eye;
    s.cam.target = {0, 0, 0};
    s.cam.fovYDeg = 40;
    s.cam.orthoHeight = 3;
    s.vp = s.cam.viewProjection();
    s.persp = proj == Projection::Perspective;
    return s;
}

KrausSplit split(const View& c, const std::array<glm::dvec3, 4>& p,
                 const std::array<double, 4>& s) {
    return splitTet(p, s, c.vp, c.persp, c.cam.eye, c.cam.viewDir());
}

// Every property the renderer relies on, for one tet.
void checkSplit(const View& c, const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
                std::mt19937_64& rng, const char* what) {
    SCOPED_TRACE(what);
    const KrausSplit k = split(c, p, s);
    ASSERT_EQ(k.count, k.ptClass == 1 ? 3 : 4);
    const double vol = std::abs(volume(p));
    const double scale =
        std::max({glm::length(p[1] - p[0]), glm::length(p[2] - p[0]), glm::length(p[3] - p[0])});
    // The pieces' volumes sum to the tet's.
    double sum = 0;
    for (int i = 0; i < k.count; ++i) sum += std::abs(volume(k.smallTet(i)));
    EXPECT_NEAR(sum, vol, 1e-10 * scale * scale * scale);
    // The pair's front and back project to one point; corners are vertices of the tet.
    const KrausVertex& pair = k.vertex[0];
    EXPECT_NEAR(glm::length(ndc(c.vp, pair.front) - ndc(c.vp, pair.back)), 0.0, 1e-10);
    for (int i = 0; i < k.count; ++i)
        for (int j = 1; j < 3; ++j) {
            const KrausVertex& v =
                k.vertex[k.piece[static_cast<size_t>(i)][static_cast<size_t>(j)]];
            EXPECT_EQ(v.front, v.back);
            EXPECT_EQ(v.sFront, v.sBack);
            bool isVertex = false;
            for (const auto& q : p) isVertex = isVertex || q == v.front;
            EXPECT_TRUE(isVertex);
        }
    // Front is nearer the eye than back (perspective: along the ray from the eye).
    const glm::dvec3 d = c.persp ? pair.front - c.cam.eye : c.cam.viewDir();
    EXPECT_LE(glm::dot(pair.front - pair.back, d), 1e-12 * scale * glm::length(d));
    // Both pair points lie on the tet's boundary (entry and exit of the eye ray), and carry
    // the linear field's values there.
    for (const auto& [x, sx] : {std::pair{pair.front, pair.sFront}, {pair.back, pair.sBack}}) {
        const auto b = barycentric(p, x);
        double lo = 1, field = 0;
        for (size_t i = 0; i < 4; ++i) {
            EXPECT_GE(b[i], -1e-9);
            lo = std::min(lo, b[i]);
            field += b[i] * s[i];
        }
        EXPECT_NEAR(lo, 0.0, 1e-9);
        EXPECT_NEAR(sx, field, 1e-9 * (1 + std::abs(field)));
    }
    // The pieces tile the tet: random interior points lie in exactly one piece.
    if (vol < 1e-9 * scale * scale * scale) return;
    std::uniform_real_distribution<double> U(0, 1);
    for (int n = 0; n < 200; ++n) {
        double w[4], tot = 0;
        for (double& x : w) tot += (x = -std::log(U(rng) + 1e-300));
        glm::dvec3 x(0);
        for (size_t i = 0; i < 4; ++i) x += p[i] * (w[i] / tot);
        int inside = 0, onBorder = 0;
        for (int i = 0; i < k.count; ++i) {
            const auto t = k.smallTet(i);
            if (std::abs(volume(t)) < 1e-14 * scale * scale * scale) continue;
            const auto b = barycentric(t, x);
            const double m = std::min({b[0], b[1], b[2], b[3]});
            if (m > 1e-9)
                ++inside;
            else if (m > -1e-9)
                ++onBorder;
        }
        if (onBorder == 0) {
            EXPECT_EQ(inside, 1) << "point " << n;
        }
    }
}

TEST(KrausSplit, Class1GivesThreePiecesThroughTheFaceHit) {
    // Orthographic view down −z: the apex projects inside the base triangle.
    const View c = makeCamera(Projection::Orthographic, {0, 0, 5});
    const std::array<glm::dvec3, 4> p = {glm::dvec3{0.1, 0.2, 0.8}, glm::dvec3{-1, -1, 0},
                                         glm::dvec3{1, -1, 0}, glm::dvec3{0, 1, 0}};
    const std::array<double, 4> s = {1.0, 0.0, 0.5, 0.25};
    const KrausSplit k = split(c, p, s);
    EXPECT_EQ(k.ptClass, 1);
    EXPECT_EQ(k.count, 3);
    // The apex is in front; the ray leaves through z = 0 at (0.1, 0.2, 0).
    EXPECT_EQ(k.vertex[0].front, p[0]);
    EXPECT_NEAR(k.vertex[0].back.x, 0.1, 1e-15);
    EXPECT_NEAR(k.vertex[0].back.y, 0.2, 1e-15);
    EXPECT_NEAR(k.vertex[0].back.z, 0.0, 1e-15);
    // Closed form of the field at the hit: barycentrics of (0.1, 0.2) in the base.
    // (x, y) = a·(−1,−1) + b·(1,−1) + c·(0,1): c = (y+1)/2 = 0.6, b − a = 0.1, a + b = 0.4.
    EXPECT_NEAR(k.vertex[0].sBack, 0.15 * 0.0 + 0.25 * 0.5 + 0.6 * 0.25, 1e-15);
    std::mt19937_64 rng(1);
    checkSplit(c, p, s, rng, "class 1 orthographic");
}

TEST(KrausSplit, Class2GivesFourPiecesAroundTheCrossing) {
    // Two crossing edges seen from above: (−1,0,1)–(1,0,1) over (0,−1,0)–(0,1,0).
    const View c = makeCamera(Projection::Orthographic, {0, 0, 5});
    const std::array<glm::dvec3, 4> p = {glm::dvec3{-1, 0, 1}, glm::dvec3{1, 0, 1},
                                         glm::dvec3{0, -1, 0}, glm::dvec3{0, 1, 0}};
    const std::array<double, 4> s = {0.0, 1.0, 2.0, 4.0};
    const KrausSplit k = split(c, p, s);
    EXPECT_EQ(k.ptClass, 2);
    EXPECT_EQ(k.count, 4);
    EXPECT_NEAR(glm::length(k.vertex[0].front - glm::dvec3(0, 0, 1)), 0.0, 1e-15);
    EXPECT_NEAR(glm::length(k.vertex[0].back - glm::dvec3(0, 0, 0)), 0.0, 1e-15);
    EXPECT_NEAR(k.vertex[0].sFront, 0.5, 1e-15);
    EXPECT_NEAR(k.vertex[0].sBack, 3.0, 1e-15);
    std::mt19937_64 rng(2);
    checkSplit(c, p, s, rng, "class 2 orthographic");
}

TEST(KrausSplit, PerspectivePairLiesOnOneEyeRay) {
    // Close wide-angle camera: the eye ray through the crossing is not the view direction.
    const View c = makeCamera(Projection::Perspective, {0.7, 0.4, 2.2});
    const std::array<glm::dvec3, 4> p = {glm::dvec3{-1, 0, 1}, glm::dvec3{1, 0, 1},
                                         glm::dvec3{0, -1, 0}, glm::dvec3{0, 1, 0}};
    const std::array<double, 4> s = {0.0, 1.0, 2.0, 4.0};
    const KrausSplit k = split(c, p, s);
    const glm::dvec3 a = glm::normalize(k.vertex[0].front - c.cam.eye),
                     b = glm::normalize(k.vertex[0].back - c.cam.eye);
    EXPECT_NEAR(glm::length(glm::cross(a, b)), 0.0, 1e-12);
    std::mt19937_64 rng(3);
    checkSplit(c, p, s, rng, "perspective");
}

TEST(KrausSplit, DegenerateProjectionsAreSplitNotDropped) {
    std::mt19937_64 rng(4);
    const View c = makeCamera(Projection::Orthographic, {0, 0, 5});
    const std::array<double, 4> s = {0.0, 1.0, 2.0, 3.0};
    // A vertex projecting exactly onto an edge of the others' triangle.
    checkSplit(
        c,
        {glm::dvec3{0, -1, 0.9}, glm::dvec3{-1, -1, 0}, glm::dvec3{1, -1, 1}, glm::dvec3{0, 1, 0}},
        s, rng, "vertex on an edge");
    // A face seen edge-on (its plane contains the view direction).
    checkSplit(
        c, {glm::dvec3{-1, 0, 0}, glm::dvec3{1, 0, 0}, glm::dvec3{0, 0, 1}, glm::dvec3{0, 1, 0.3}},
        s, rng, "face edge-on");
    // Two vertices projecting to the same point (an edge along the view direction).
    const KrausSplit k = split(
        c, {glm::dvec3{0, 0, 1}, glm::dvec3{0, 0, -1}, glm::dvec3{1, 0, 0}, glm::dvec3{0, 1, 0}},
        s);
    EXPECT_EQ(k.ptClass, 1);
    EXPECT_EQ(k.count, 3);
    EXPECT_NEAR(glm::length(k.vertex[0].front - k.vertex[0].back), 2.0, 1e-12);
    checkSplit(
        c, {glm::dvec3{0, 0, 1}, glm::dvec3{0, 0, -1}, glm::dvec3{1, 0, 0}, glm::dvec3{0, 1, 0}}, s,
        rng, "edge along the view");
}

TEST(KrausSplit, RandomTetsTileUnderBothProjections) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> U(-1, 1);
    int classes[3] = {0, 0, 0};
    for (Projection proj : {Projection::Orthographic, Projection::Perspective}) {
        const View c = makeCamera(proj, {0.3, 0.5, 3.0});
        for (int n = 0; n < 150; ++n) {
            std::array<glm::dvec3, 4> p;
            for (auto& x : p) x = {U(rng), U(rng), U(rng)};
            if (std::abs(volume(p)) < 1e-3) continue;
            const std::array<double, 4> s = {U(rng), U(rng), U(rng), U(rng)};
            ++classes[split(c, p, s).ptClass];
            checkSplit(c, p, s, rng, "random");
        }
    }
    EXPECT_GT(classes[1], 20);
    EXPECT_GT(classes[2], 20);
}

}  // namespace
}  // namespace tetrast::tetra
