// The holed-grid generator (a box with a box or cylindrical hole through it, the shape of an
// O-grid around a post) and the sorts on it: closed-form tet counts and volumes, one
// auxiliary cell filling the convex hole (as the convexification paper reports for its
// Oxygen Post), exact orders from every view; and the exterior relations that order the
// tets of a cycle through auxiliary cells.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.h"
#include "sort/cell_graph.h"
#include "sort/checker.h"
#include "sort/convexify.h"
#include "sort/sort_test_meshes.h"
#include "sort/sorter.h"
#include "tetra/mesh/generators.h"

namespace tetrast::sort {
namespace {

using Hole = tetra::HoledGridParams::Hole;

double meshVolume(const TetMesh& m) {
    double v = 0;
    for (size_t t = 0; t < m.tetCount(); ++t) v += std::abs(m.signedVolume(t));
    return v;
}

TEST(HoledGrid, BoxHoleCountsAndVolume) {
    // 8 x 8 cells of width 1/4 over [−1, 1]²; centres within 0.4 of the axis: 4 x 4 cells.
    tetra::HoledGridParams p;
    p.hole = Hole::Box;
    p.n = {9, 9, 5};
    p.holeSize = 0.4;
    for (int split : {5, 6}) {
        p.split = split;
        const TetMesh m = tetra::generateHoledGrid(p, {});
        EXPECT_EQ(m.tetCount(), size_t{64 - 16} * 4 * static_cast<size_t>(split));
        // The vertices strictly inside the hole (3 x 3 per layer) are dropped.
        EXPECT_EQ(m.vertexCount(), size_t{81 - 9} * 5);
        EXPECT_NEAR(meshVolume(m), 8.0 - 1.0 * 1.0 * 2.0, 1e-12);
        for (size_t t = 0; t < m.tetCount(); ++t) ASSERT_GT(m.signedVolume(t), 0.0);
        const MeshTopology topo = buildTopology(m);
        EXPECT_FALSE(topo.convex);
        EXPECT_EQ(topo.componentCount, 1u);
        // Outer box: 2 triangles per boundary square; hole walls: 4 sides of 4 x 4 squares.
        EXPECT_EQ(topo.boundary.size(), size_t{2} * (4 * 8 * 4 + 2 * 48 + 4 * 4 * 4));
    }
}

TEST(HoledGrid, CylinderHoleCountsAndVolume) {
    tetra::HoledGridParams p;
    p.hole = Hole::Cylinder;
    p.n = {16, 6, 5};
    p.holeSize = 0.4;
    const TetMesh m = tetra::generateHoledGrid(p, {});
    EXPECT_EQ(m.tetCount(), size_t{16} * 5 * 4 * 5);
    EXPECT_EQ(m.vertexCount(), size_t{16} * 6 * 5);
    // The hole: a prism over the 16-gon inscribed in the circle of radius 0.4 at the
    // directions of the box outline's points (4 segments per side from the corner (1, −1)).
    const double corner[5][2] = {{1, -1}, {1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
    std::vector<double> angle;
    for (int s = 0; s < 4; ++s)
        for (int t = 0; t < 4; ++t) {
            const double x = corner[s][0] + (corner[s + 1][0] - corner[s][0]) * t / 4.0;
            const double y = corner[s][1] + (corner[s + 1][1] - corner[s][1]) * t / 4.0;
            angle.push_back(std::atan2(y, x));
        }
    double area = 0;
    for (size_t a = 0; a < 16; ++a) {
        double d = angle[(a + 1) % 16] - angle[a];
        if (d < 0) d += 2 * std::numbers::pi;
        area += 0.5 * 0.4 * 0.4 * std::sin(d);
    }
    EXPECT_NEAR(meshVolume(m), (4.0 - area) * 2.0, 1e-12);
    const MeshTopology topo = buildTopology(m);
    EXPECT_FALSE(topo.convex);
    EXPECT_EQ(topo.componentCount, 1u);
    // Outer box 4 x 4 squares per side wall, 16 x 4 wall squares, 2 x 16 x 5 end cells.
    EXPECT_EQ(topo.boundary.size(), size_t{2} * (16 * 4 + 16 * 4 + 2 * 16 * 5));
}

TEST(HoledGrid, BadParametersAreInputErrors) {
    tetra::HoledGridParams p;
    p.n = {18, 4, 4};  // not a multiple of 4 around
    EXPECT_THROW(tetra::generateHoledGrid(p, {}), InputError);
    p.n = {16, 4, 4};
    p.holeSize = 1.0;
    EXPECT_THROW(tetra::generateHoledGrid(p, {}), InputError);
    p.hole = Hole::Box;
    p.holeSize = 0.95;  // no cell ring left around the box hole
    p.n = {9, 9, 3};
    EXPECT_THROW(tetra::generateHoledGrid(p, {}), InputError);
    p.holeSize = 0.01;  // removes no cell
    EXPECT_THROW(tetra::generateHoledGrid(p, {}), InputError);
}

// The convex hole takes one auxiliary cell, and convexify orders every view exactly (as
// MPVONC does here); plain MPVO does not.
TEST(HoledGrid, ConvexifyFillsTheHoleWithOneCellAndSortsExactly) {
    struct Case {
        Hole hole;
        tetra::GridDims n;
        int split;
    };
    for (const Case& k : {Case{Hole::Cylinder, {16, 5, 5}, 5}, Case{Hole::Cylinder, {24, 4, 6}, 6},
                          Case{Hole::Box, {9, 9, 5}, 5}, Case{Hole::Box, {8, 10, 4}, 6}}) {
        tetra::HoledGridParams p;
        p.hole = k.hole;
        p.n = k.n;
        p.split = k.split;
        p.lo = {-1, -1, -1.5};
        p.hi = {1, 1, 1.5};
        const TetMesh mesh = tetra::generateHoledGrid(p, {});
        const MeshTopology topo = buildTopology(mesh);
        auto conv = makeSorter(Method::Convexify, mesh, topo);
        auto mpvo = makeSorter(Method::Mpvo, mesh, topo);
        EXPECT_EQ(conv->stats().auxCells, 1u);
        test::Rng rng(11);
        uint64_t mpvoInverted = 0;
        for (int v = 0; v < 8; ++v) {
            Camera cam = test::randomCamera(
                rng, v % 2 ? Projection::Perspective : Projection::Orthographic, 6.0, 96);
            cam.orthoHeight = 4.5;
            std::vector<uint32_t> order;
            conv->sort(cam, order);
            const CheckResult c = checkOrder(mesh, cam, order, {8192});
            EXPECT_GT(c.raysChecked, 500u);
            EXPECT_EQ(c.raysWithViolations, 0u) << "view " << v;
            EXPECT_EQ(c.invertedPairs, 0u) << "view " << v;
            mpvo->sort(cam, order);
            mpvoInverted += checkOrder(mesh, cam, order, {8192}).invertedPairs;
        }
        EXPECT_GT(mpvoInverted, 0u);
    }
}

// Two tets one above the other with a gap, seen from above: the lower one's top face is
// front-facing, the upper one's bottom face back-facing, their projections overlap and the
// lower face is farther: one relation (lower, upper); seen from below, the reverse. The
// other face pairs are of one tet or have the front-facing face nearer.
TEST(ExteriorRelations, StackedTetsThroughAGap) {
    TetMesh m;
    for (double z : {0.0, 2.0}) {
        const uint32_t b = static_cast<uint32_t>(m.vertexCount());
        m.addVertex({0, 0, z});
        m.addVertex({1, 0, z});
        m.addVertex({0, 1, z});
        m.addVertex({0.2, 0.2, z + (z == 0.0 ? -1.0 : 1.0)});
        m.tets.push_back({b, b + 1, b + 2, b + 3});
    }
    const MeshTopology topo = buildTopology(m);
    const CellGraph g = buildTetGraph(m, topo);
    ASSERT_EQ(g.boundaryTet.size(), 8u);
    std::vector<uint32_t> faces(8);
    for (uint32_t i = 0; i < 8; ++i) faces[i] = i;
    for (Projection proj : {Projection::Orthographic, Projection::Perspective}) {
        Camera cam;
        cam.projection = proj;
        cam.eye = {0.3, 0.3, 10};
        cam.target = {0.3, 0.3, 0};
        cam.up = {0, 1, 0};
        std::vector<std::pair<uint32_t, uint32_t>> rel;
        exteriorRelations(g, cam, faces, rel);
        ASSERT_EQ(rel.size(), 1u);
        EXPECT_EQ(rel[0], (std::pair<uint32_t, uint32_t>{0, 1}));
        cam.eye = {0.3, 0.3, -10};
        rel.clear();
        exteriorRelations(g, cam, faces, rel);
        ASSERT_EQ(rel.size(), 1u);
        EXPECT_EQ(rel[0], (std::pair<uint32_t, uint32_t>{1, 0}));
    }
}

}  // namespace
}  // namespace tetrast::sort
