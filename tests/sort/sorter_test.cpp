#include "sort/sorter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/error.h"
#include "core/parallel.h"
#include "sort/cell_graph.h"
#include "sort/checker.h"
#include "sort/sort_test_meshes.h"

namespace tetrast::sort {
namespace {

using test::Rng;

void expectPermutation(const std::vector<uint32_t>& o, size_t n) {
    ASSERT_EQ(o.size(), n);
    std::vector<uint8_t> seen(n, 0);
    for (uint32_t t : o) {
        ASSERT_LT(t, n);
        ASSERT_EQ(seen[t], 0) << "tet " << t << " twice";
        seen[t] = 1;
    }
}

TEST(SortMethod, ParseAndName) {
    for (Method m : {Method::Centroid, Method::Mpvo, Method::Mpvonc, Method::Convexify})
        EXPECT_EQ(parseMethod(methodName(m)), m);
    try {
        parseMethod("bsp");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("'bsp'"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("mpvonc"), std::string::npos);
    }
}

TEST(SortMethod, RejectsBadOptionsAndForeignTopology) {
    const TetMesh a = test::jitteredGrid(3, 5, 0.0, 1);
    const TetMesh b = test::jitteredGrid(4, 5, 0.0, 1);
    const MeshTopology ta = buildTopology(a);
    EXPECT_THROW(makeSorter(Method::Mpvo, b, ta), InputError);
    SortOptions o;
    o.cutCandidates = 0;
    EXPECT_THROW(makeSorter(Method::Convexify, a, ta, o), InputError);
}

TEST(CentroidSort, MatchesAStableSortOfTheKeys) {
    const TetMesh mesh = test::jitteredGrid(9, 5, 0.3, 7);
    const MeshTopology topo = buildTopology(mesh);
    auto sorter = makeSorter(Method::Centroid, mesh, topo);
    Rng rng(11);
    for (Projection p : {Projection::Orthographic, Projection::Perspective}) {
        for (int view = 0; view < 4; ++view) {
            const Camera cam = test::randomCamera(rng, p);
            std::vector<uint32_t> order;
            sorter->sort(cam, order);
            expectPermutation(order, mesh.tetCount());
            // Reference: float key of the centroid, farthest first, ties by index.
            std::vector<float> key(mesh.tetCount());
            for (size_t t = 0; t < mesh.tetCount(); ++t) {
                glm::dvec3 c(0.0);
                for (uint32_t v : mesh.tets[t]) c += mesh.position(v);
                key[t] = static_cast<float>(depthKey(cam, c * 0.25));
            }
            std::vector<uint32_t> ref(mesh.tetCount());
            std::iota(ref.begin(), ref.end(), 0u);
            std::stable_sort(ref.begin(), ref.end(),
                             [&](uint32_t a, uint32_t b) { return key[a] > key[b]; });
            EXPECT_EQ(order, ref) << "view " << view;
        }
    }
}

TEST(CentroidSort, NegativeAndMixedSignKeys) {
    // Orthographic keys are signed depths: the float → integer map must keep their order.
    TetMesh mesh;
    // Centroid z exactly these values (vertices at z ± 1/8).
    const double zs[] = {-3.0, 2.0, -0.5, 0.0, 0.25, -0.25, 7.0};
    for (double z : zs) {
        const uint32_t b = static_cast<uint32_t>(mesh.vertexCount());
        mesh.addVertex({0, 0, z - 0.125});
        mesh.addVertex({1, 0, z - 0.125});
        mesh.addVertex({0, 1, z + 0.125});
        mesh.addVertex({0, 0, z + 0.125});
        mesh.tets.push_back({b, b + 1, b + 2, b + 3});
    }
    const MeshTopology topo = buildTopology(mesh);
    Camera cam;
    cam.projection = Projection::Orthographic;
    cam.eye = {0, 0, 10};
    cam.target = {0, 0, 0};  // looking down −z: smallest z is farthest
    std::vector<uint32_t> order;
    makeSorter(Method::Centroid, mesh, topo)->sort(cam, order);
    EXPECT_EQ(order, (std::vector<uint32_t>{0, 2, 5, 3, 4, 1, 6}));
}

// The defining property of MPVO: orders of convex meshes have no violation, for many
// random views, both projections and both grid splits; centroid orders do have some.
TEST(Mpvo, ConvexJitteredGridsHaveNoViolations) {
    uint64_t centroidInversions = 0, centroidRays = 0;
    for (int split : {5, 6}) {
        const uint64_t seed = 100 + static_cast<uint64_t>(split);
        size_t folded = 0;
        const TetMesh mesh = test::jitteredGrid(7, split, 0.2, seed, &folded);
        ASSERT_EQ(folded, 0u);
        const MeshTopology topo = buildTopology(mesh);
        ASSERT_TRUE(topo.convex);
        auto mpvo = makeSorter(Method::Mpvo, mesh, topo);
        auto mpvonc = makeSorter(Method::Mpvonc, mesh, topo);
        auto centroid = makeSorter(Method::Centroid, mesh, topo);
        Rng rng(seed);
        for (Projection p : {Projection::Orthographic, Projection::Perspective}) {
            for (int view = 0; view < 6; ++view) {
                const Camera cam = test::randomCamera(rng, p, view % 2 ? 3.0 : 6.0);
                SCOPED_TRACE(::testing::Message()
                             << "split " << split << " seed " << seed
                             << (p == Projection::Perspective ? " persp" : " ortho") << " view "
                             << view);
                std::vector<uint32_t> order;
                mpvo->sort(cam, order);
                expectPermutation(order, mesh.tetCount());
                EXPECT_EQ(mpvo->stats().cycles, 0u);
                const CheckResult r = checkOrder(mesh, cam, order, {4096});
                EXPECT_GT(r.raysChecked, 1000u);
                EXPECT_EQ(r.invertedPairs, 0u);
                EXPECT_EQ(r.raysWithViolations, 0u);
                // The depth-first variant is equally correct on a convex mesh.
                mpvonc->sort(cam, order);
                expectPermutation(order, mesh.tetCount());
                EXPECT_EQ(checkOrder(mesh, cam, order, {4096}).invertedPairs, 0u);
                centroid->sort(cam, order);
                const CheckResult c = checkOrder(mesh, cam, order, {4096});
                centroidInversions += c.invertedPairs;
                centroidRays += c.raysWithViolations;
            }
        }
    }
    EXPECT_GT(centroidInversions, 0u);
    EXPECT_GT(centroidRays, 0u);
}

TEST(Mpvo, CentroidFailsOnStretchedCells) {
    // Long thin cells seen obliquely: their centroids misorder neighbours on many rays.
    TetMesh mesh = tetra::makeGrid({3, 3, 12}, {-1, -1, -0.1}, {1, 1, 0.1}, 5);
    for (double& x : mesh.x) x *= 8.0;
    const MeshTopology topo = buildTopology(mesh);
    Camera cam;
    cam.projection = Projection::Orthographic;
    cam.eye = {6, 1, 3};
    cam.target = {0, 0, 0};
    cam.orthoHeight = 6;
    cam.width = cam.height = 64;
    std::vector<uint32_t> order;
    makeSorter(Method::Centroid, mesh, topo)->sort(cam, order);
    EXPECT_GT(checkOrder(mesh, cam, order).raysWithViolations, 0u);
    makeSorter(Method::Mpvo, mesh, topo)->sort(cam, order);
    EXPECT_EQ(checkOrder(mesh, cam, order).invertedPairs, 0u);
}

TEST(Mpvo, DeterministicAcrossRunsAndThreadCounts) {
    const TetMesh mesh = test::jitteredGrid(12, 5, 0.25, 3);
    const MeshTopology topo = buildTopology(mesh);
    Rng rng(5);
    const Camera cam = test::randomCamera(rng, Projection::Perspective);
    for (Method m : {Method::Centroid, Method::Mpvo, Method::Mpvonc}) {
        std::vector<uint32_t> a, b, c;
        setThreadCount(1);
        makeSorter(m, mesh, topo)->sort(cam, a);
        setThreadCount(2);
        auto s = makeSorter(m, mesh, topo);
        s->sort(cam, b);
        s->sort(cam, c);  // storage reuse
        setThreadCount(0);
        EXPECT_EQ(a, b) << methodName(m);
        EXPECT_EQ(b, c) << methodName(m);
    }
}

TEST(Mpvo, KahnEmitsBackToFrontOnAColumn) {
    // Three hexes (split 6) stacked along z: seen from above, the lowest go first.
    TetMesh mesh = tetra::makeGrid({2, 2, 4}, {0, 0, 0}, {1, 1, 3}, 6);
    const MeshTopology topo = buildTopology(mesh);
    Camera cam;
    cam.projection = Projection::Perspective;
    cam.eye = {0.4, 0.45, 10};
    cam.target = {0.5, 0.5, 0};
    std::vector<uint32_t> order;
    makeSorter(Method::Mpvo, mesh, topo)->sort(cam, order);
    // Hex layer k holds tets 6k..6k+5: the bottom layer starts, the top layer ends, and
    // every tet comes after all tets of the layers below it that share a face with it.
    ASSERT_EQ(order.size(), 18u);
    EXPECT_EQ(order.front() / 6, 0u);
    EXPECT_EQ(order.back() / 6, 2u);
    std::vector<size_t> pos(18);
    for (size_t i = 0; i < 18; ++i) pos[order[i]] = i;
    for (uint32_t t = 0; t < 18; ++t)
        for (uint32_t n : topo.neighbor[t])
            if (n != kNoTet && n / 6 < t / 6) {
                EXPECT_LT(pos[n], pos[t]) << n << " " << t;
            }
    cam.eye = {0.4, 0.45, -10};
    makeSorter(Method::Mpvo, mesh, topo)->sort(cam, order);
    EXPECT_EQ(order.front() / 6, 2u);
    EXPECT_EQ(order.back() / 6, 0u);
}

TEST(Cycles, TwistedRingSeenAlongItsAxis) {
    const uint32_t segments = 24;
    size_t folded = 0;
    const TetMesh mesh = test::twistedRing(segments, 0.6, 0.5, &folded);
    ASSERT_EQ(folded, 0u);
    const MeshTopology topo = buildTopology(mesh);
    Camera cam;
    cam.projection = Projection::Perspective;
    cam.eye = {0.05, 0.03, 9};
    cam.target = {0, 0, 0};
    cam.fovYDeg = 35;
    cam.width = cam.height = 96;
    for (Method m : {Method::Mpvo, Method::Mpvonc}) {
        auto s = makeSorter(m, mesh, topo);
        std::vector<uint32_t> order;
        s->sort(cam, order);
        expectPermutation(order, mesh.tetCount());
        SCOPED_TRACE(std::string(methodName(m)));
        EXPECT_GE(s->stats().cycles, 1u);
        // The cycle runs around the whole ring: at least one tet per segment.
        EXPECT_GE(s->stats().cellsInCycles, segments);
        EXPECT_EQ(s->stats().tetsInCycles, s->stats().cellsInCycles);
        // No order is right for a cyclic overlap; the checker sees it.
        const CheckResult r = checkOrder(mesh, cam, order);
        EXPECT_GT(r.raysWithViolations, 0u);
    }
    // Seen from the side, the ring's graph has no cycle.
    cam.eye = {9, 0.5, 0.25};
    cam.target = {0, 0, 0.25};
    auto s = makeSorter(Method::Mpvo, mesh, topo);
    std::vector<uint32_t> order;
    s->sort(cam, order);
    EXPECT_EQ(s->stats().cycles, 0u);
}

TEST(Cycles, TarjanMatchesAHandCountedGraph) {
    // Cells 0→1→2→0 form a cycle, 3 is behind 0 only, 4 in front of 2 only.
    CellGraph g;
    g.tetCount = g.cellCount = 5;
    g.centroid = {{0, 0, 0}, {0, 0, 1}, {0, 0, 2}, {0, 0, -5}, {0, 0, 5}};
    // sign +1 means A before B: build every edge with its plane facing the eye at +z∞.
    auto edge = [&](uint32_t a, uint32_t b) { g.addFace(a, b, {0, 0, 1}, 0.0); };
    edge(0, 1);
    edge(1, 2);
    edge(2, 0);
    edge(3, 0);
    edge(2, 4);
    g.finalize();
    Camera cam;
    cam.projection = Projection::Orthographic;
    cam.eye = {0, 0, 10};
    cam.target = {0, 0, 0};
    std::vector<int8_t> sign;
    faceSigns(g, cam, sign);
    ASSERT_EQ(sign, (std::vector<int8_t>{1, 1, 1, 1, 1}));
    TraversalScratch s;
    std::vector<uint32_t> out;
    CycleCount cc;
    kahnOrder(g, sign, cam, s, out, cc);
    // 3 first (no predecessor), then the cycle by centroid (farthest = lowest z first),
    // then 4.
    EXPECT_EQ(out, (std::vector<uint32_t>{3, 0, 1, 2, 4}));
    EXPECT_EQ(cc.components, 1u);
    EXPECT_EQ(cc.cells, 3u);
}

TEST(NonConvex, SlottedGridMpvoIsWrongSomewhereAndTheCheckerSaysSo) {
    const TetMesh mesh = test::slottedGrid(9, 5);
    const MeshTopology topo = buildTopology(mesh);
    ASSERT_FALSE(topo.convex);
    // Looking through both arms of the U along x: rays cross one arm, the slot, the other.
    Camera cam;
    cam.projection = Projection::Orthographic;
    cam.eye = {6, 0.5, 0.3};
    cam.target = {0, 0.3, 0};
    cam.orthoHeight = 3;
    cam.width = cam.height = 64;
    std::vector<uint32_t> order;
    uint64_t mpvoInv = 0;
    for (double sx : {1.0, -1.0}) {
        cam.eye.x = 6 * sx;
        makeSorter(Method::Mpvo, mesh, topo)->sort(cam, order);
        expectPermutation(order, mesh.tetCount());
        mpvoInv += checkOrder(mesh, cam, order).invertedPairs;
        makeSorter(Method::Mpvonc, mesh, topo)->sort(cam, order);
        expectPermutation(order, mesh.tetCount());
        // MPVONC's farthest-boundary-first start handles this separable case.
        EXPECT_EQ(checkOrder(mesh, cam, order).invertedPairs, 0u) << "eye x " << cam.eye.x;
    }
    EXPECT_GT(mpvoInv, 0u);
}

}  // namespace
}  // namespace tetrast::sort

namespace tetrast::sort {
namespace {

TEST(EdgeCases, EmptyAndSingleTetMeshes) {
    TetMesh empty;
    const MeshTopology te = buildTopology(empty);
    Camera cam;
    for (Method m : {Method::Centroid, Method::Mpvo, Method::Mpvonc, Method::Convexify}) {
        std::vector<uint32_t> order{7, 7};
        makeSorter(m, empty, te)->sort(cam, order);
        EXPECT_TRUE(order.empty()) << methodName(m);
        EXPECT_EQ(checkOrder(empty, cam, order).raysHit, 0u);
    }
    TetMesh one;
    one.addVertex({0, 0, 0});
    one.addVertex({1, 0, 0});
    one.addVertex({0, 1, 0});
    one.addVertex({0, 0, 1});
    one.tets.push_back({0, 2, 1, 3});  // negatively oriented on purpose
    const MeshTopology t1 = buildTopology(one);
    cam.eye = {2, 2, 2};
    cam.target = {0.2, 0.2, 0.2};
    for (Method m : {Method::Centroid, Method::Mpvo, Method::Mpvonc, Method::Convexify}) {
        std::vector<uint32_t> order;
        makeSorter(m, one, t1)->sort(cam, order);
        EXPECT_EQ(order, std::vector<uint32_t>{0}) << methodName(m);
        const CheckResult r = checkOrder(one, cam, order, {1024});
        EXPECT_GT(r.raysHit, 0u);
        EXPECT_EQ(r.raysChecked, 0u);
    }
}

TEST(EdgeCases, EyeInsideTheMesh) {
    // Perspective from inside a convex grid: MPVO still orders every ray exactly (cells
    // behind the eye plane are clipped by the checker's rays, which start at the near plane).
    const TetMesh mesh = test::jitteredGrid(8, 5, 0.15, 21);
    const MeshTopology topo = buildTopology(mesh);
    Camera cam;
    cam.projection = Projection::Perspective;
    cam.eye = {0.13, 0.07, 0.11};
    cam.target = {1, 0.4, -0.3};
    cam.fovYDeg = 70;
    cam.width = cam.height = 64;
    std::vector<uint32_t> order;
    auto s = makeSorter(Method::Mpvo, mesh, topo);
    s->sort(cam, order);
    expectPermutation(order, mesh.tetCount());
    const CheckResult r = checkOrder(mesh, cam, order);
    EXPECT_EQ(r.raysHit, r.raysCast);
    EXPECT_GT(r.raysChecked, 1000u);
    EXPECT_EQ(r.invertedPairs, 0u);
    EXPECT_EQ(s->stats().cycles, 0u);
}

TEST(EdgeCases, FacesParallelToTheViewGiveNoConstraint) {
    // An axis-aligned grid seen exactly along an axis: the side faces are parallel to the
    // view direction (sign 0); the order is still exact.
    const TetMesh mesh = tetra::makeGrid({5, 5, 5}, {-1, -1, -1}, {1, 1, 1}, 6);
    const MeshTopology topo = buildTopology(mesh);
    Camera cam;
    cam.projection = Projection::Orthographic;
    cam.eye = {0, 0, 5};
    cam.target = {0, 0, 0};
    cam.orthoHeight = 2.5;
    cam.width = cam.height = 50;
    const CellGraph g = buildTetGraph(mesh, topo);
    std::vector<int8_t> sign;
    faceSigns(g, cam, sign);
    size_t zeros = 0;
    for (int8_t v : sign) zeros += v == 0 ? 1u : 0u;
    EXPECT_GT(zeros, 0u);
    std::vector<uint32_t> order;
    makeSorter(Method::Mpvo, mesh, topo)->sort(cam, order);
    // Pixel (i, i) rays run inside the diagonal faces x = y of the 6-split: they belong
    // to neither tet there, so no pair is counted twice.
    const CheckResult r = checkOrder(mesh, cam, order);
    EXPECT_EQ(r.raysDegenerate, 0u);
    EXPECT_GT(r.raysChecked, 1000u);
    EXPECT_EQ(r.invertedPairs, 0u);
}

}  // namespace
}  // namespace tetrast::sort
