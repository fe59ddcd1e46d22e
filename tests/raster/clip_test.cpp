// Clipping: trivial accept/reject, near/far cuts with interpolated attributes, the
// up-to-two-triangle case of a near-plane crossing, bit-identical shared clip vertices for
// both windings, guard band, invalid input.
#include "raster/clip.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "raster/rasterizer.h"

namespace tetrast::raster {
namespace {

TEST(Clip, TrivialAcceptAndReject) {
    ClipPolygon<double> poly;
    const double a[5] = {0, 0, 0, 1, 7}, b[5] = {0.5, 0, 0, 1, 8}, c[5] = {0, 0.5, 0.5, 1, 9};
    EXPECT_EQ(clipTriangle(a, b, c, 5, GuardBand{}, poly), ClipResult::Inside);
    ASSERT_EQ(poly.count, 3);
    EXPECT_EQ(poly.v[2][4], 9);
    const double d[4] = {0, 0, -2, 1}, e[4] = {1, 0, -3, 1}, f[4] = {0, 1, -1.5, 1};
    EXPECT_EQ(clipTriangle(d, e, f, 4, GuardBand{}, poly), ClipResult::Outside);
    const double g[4] = {0, 0, 2, 1}, h[4] = {1, 0, 3, 1}, i[4] = {0, 1, 1.5, 1};
    EXPECT_EQ(clipTriangle(g, h, i, 4, GuardBand{}, poly), ClipResult::Outside);
}

TEST(Clip, NearPlaneCrossingGivesAQuadWithInterpolatedAttributes) {
    // One vertex behind the near plane (z < −w): the polygon is a quad (2 triangles).
    ClipPolygon<double> poly;
    const double a[5] = {0, 0, -3, 1, 0};  // d_near = −2
    const double b[5] = {1, 0, 0, 1, 1};   // d_near = 1
    const double c[5] = {0, 1, 1, 1, 2};   // d_near = 2
    ASSERT_EQ(clipTriangle(a, b, c, 5, GuardBand{}, poly), ClipResult::Clipped);
    ASSERT_EQ(poly.count, 4);
    // Every output vertex is on or inside the near plane; the two new ones lie on it.
    int onPlane = 0;
    for (int k = 0; k < 4; ++k) {
        const double dn = poly.v[k][2] + poly.v[k][3];
        EXPECT_GE(dn, 0);
        if (dn == 0) ++onPlane;
    }
    EXPECT_EQ(onPlane, 2);
    // Edge b→a: from inside b, t = 1/(1+2) = 1/3: x = 1 − 1/3, attr = 1 − 1/3.
    bool foundBA = false, foundCA = false;
    for (int k = 0; k < 4; ++k) {
        if (std::abs(poly.v[k][0] - 2.0 / 3) < 1e-15 && poly.v[k][1] == 0) {
            foundBA = true;
            EXPECT_NEAR(poly.v[k][4], 2.0 / 3, 1e-15);
        }
        // Edge c→a: t = 2/(2+2) = 1/2: y = 0.5, z = −1, attr = 1.
        if (poly.v[k][0] == 0 && poly.v[k][1] == 0.5) {
            foundCA = true;
            EXPECT_EQ(poly.v[k][2], -1.0);
            EXPECT_EQ(poly.v[k][4], 1.0);
        }
    }
    EXPECT_TRUE(foundBA);
    EXPECT_TRUE(foundCA);
}

TEST(Clip, TwoVerticesBehindGiveOneTriangle) {
    ClipPolygon<float> poly;
    const float a[4] = {0, 0, -3, 1}, b[4] = {1, 0, -5, 1}, c[4] = {0, 1, 0.5f, 1};
    ASSERT_EQ(clipTriangle(a, b, c, 4, GuardBand{}, poly), ClipResult::Clipped);
    EXPECT_EQ(poly.count, 3);
}

TEST(Clip, SharedEdgeClipsToBitIdenticalVerticesForBothWindings) {
    // Random triangles sharing edge (p, q) that crosses the near and far planes: the new
    // vertices on that edge must be bit-identical in both triangles, in binary32.
    std::mt19937 rng(4242);
    std::uniform_real_distribution<float> u(-4.f, 4.f);
    for (int iter = 0; iter < 2000; ++iter) {
        const float p[6] = {u(rng), u(rng), u(rng), std::abs(u(rng)) + 0.1f, u(rng), u(rng)};
        const float q[6] = {u(rng), u(rng), u(rng), std::abs(u(rng)) + 0.1f, u(rng), u(rng)};
        const float r1[6] = {u(rng), u(rng), u(rng), std::abs(u(rng)) + 0.1f, u(rng), u(rng)};
        const float r2[6] = {u(rng), u(rng), u(rng), std::abs(u(rng)) + 0.1f, u(rng), u(rng)};
        ClipPolygon<float> A, B;
        const GuardBand g{2.0, 3.0};
        const auto ra = clipTriangle(p, q, r1, 6, g, A);
        const auto rb = clipTriangle(q, p, r2, 6, g, B);  // opposite winding on the edge
        if (ra != ClipResult::Clipped || rb != ClipResult::Clipped) continue;
        // Every vertex of A lying on segment pq (collinear by construction of clipping)
        // whose coordinates match a vertex of B exactly counts; we check that each new
        // vertex of A computed on pq appears bit-identically in B.
        auto onPQ = [&](const float* v) {
            // v = p + t(q − p) for the clip planes' t: test collinearity in double.
            double best = 1e30;
            for (int k = 0; k < 4; ++k) {
                const double d = double(q[k]) - double(p[k]);
                if (std::abs(d) > 1e-3) {
                    const double t = (double(v[k]) - double(p[k])) / d;
                    double err = 0;
                    for (int m = 0; m < 6; ++m)
                        err = std::max(err,
                                       std::abs(double(p[m]) + t * (double(q[m]) - double(p[m])) -
                                                double(v[m])));
                    best = std::min(best, err);
                    break;
                }
            }
            return best < 1e-4;
        };
        for (int i = 0; i < A.count; ++i) {
            if (!onPQ(A.v[i])) continue;
            bool found = false;
            for (int j = 0; j < B.count && !found; ++j) {
                bool same = true;
                for (int m = 0; m < 6; ++m) same = same && (A.v[i][m] == B.v[j][m]);
                found = same;
            }
            if (!found) {
                // A vertex on pq that B lacks is only possible if it is p or q clipped away
                // in B by a plane that cuts r2's side: it must then not be a new vertex.
                const bool isP = std::equal(A.v[i], A.v[i] + 6, p);
                const bool isQ = std::equal(A.v[i], A.v[i] + 6, q);
                EXPECT_TRUE(isP || isQ) << "iteration " << iter << " vertex " << i;
            }
        }
    }
}

TEST(Clip, GuardBandKeepsWindowCoordinatesInRange) {
    Viewport vp{0, 0, 800, 600};
    const GuardBand g = guardBandFor(vp);
    EXPECT_GT(g.gx, 1.0);
    EXPECT_GT(g.gy, 1.0);
    // A huge triangle: after clipping every vertex maps inside |x_w| < 2^14.
    ClipPolygon<double> poly;
    const double a[4] = {-1e6, -1e6, 0, 1}, b[4] = {1e6, -1e6, 0, 1}, c[4] = {0, 1e6, 0, 1};
    ASSERT_EQ(clipTriangle(a, b, c, 4, g, poly), ClipResult::Clipped);
    RasterState s;
    s.viewport = vp;
    s.subpixelBits = 8;
    for (int k = 0; k < poly.count; ++k) {
        const auto w = toWindow<double>(poly.v[k], s);
        EXPECT_LT(std::abs(w.X), int64_t{1} << (14 + 8));
        EXPECT_LT(std::abs(w.Y), int64_t{1} << (14 + 8));
    }
}

TEST(Clip, NonFinitePositionsAreInvalid) {
    ClipPolygon<float> poly;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    const float a[4] = {nan, 0, 0, 1}, b[4] = {1, 0, 0, 1}, c[4] = {0, 1, 0, 1};
    const float d[4] = {0, 0, 0, inf};
    EXPECT_EQ(clipTriangle(a, b, c, 4, GuardBand{}, poly), ClipResult::Invalid);
    EXPECT_EQ(clipTriangle(b, c, d, 4, GuardBand{}, poly), ClipResult::Invalid);
}

TEST(Clip, ClassifyTriangleAgreesWithClipTriangle) {
    // The Device uses classifyTriangle to take vertices in place when nothing is cut: Inside
    // must be exactly clipTriangle's Inside (and then its polygon is the input), Outside and
    // Invalid must be clipTriangle's too, and Clipped must be a real cut (Clipped or a
    // non-trivial Outside).
    std::mt19937 rng(2024);
    std::uniform_real_distribution<float> u(-2.5f, 2.5f);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const GuardBand guard{1.7, 2.1};
    int counts[4] = {0, 0, 0, 0};
    for (int n = 0; n < 20000; ++n) {
        float v[3][6];
        for (auto& vert : v) {
            for (int c = 0; c < 3; ++c) vert[c] = u(rng);
            vert[3] = 0.25f + std::abs(u(rng));  // w > 0
            vert[4] = u(rng);
            vert[5] = u(rng);
        }
        if (n % 97 == 0) v[n % 3][n % 4] = nan;
        ClipPolygon<float> poly;
        const ClipResult k = classifyTriangle(v[0], v[1], v[2], guard);
        const ClipResult c = clipTriangle(v[0], v[1], v[2], 6, guard, poly);
        ++counts[int(k)];
        if (k == ClipResult::Clipped) {
            EXPECT_TRUE(c == ClipResult::Clipped || c == ClipResult::Outside) << n;
            continue;
        }
        ASSERT_EQ(k, c) << n;
        if (k == ClipResult::Inside) {
            ASSERT_EQ(poly.count, 3);
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 6; ++j) EXPECT_EQ(poly.v[i][j], v[i][j]);
        }
    }
    for (int r = 0; r < 4; ++r) EXPECT_GT(counts[r], 100) << "result " << r;  // all exercised
}

}  // namespace
}  // namespace tetrast::raster
