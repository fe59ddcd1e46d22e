#include "sort/convexify.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "sort/cell_graph.h"
#include "sort/checker.h"
#include "sort/sort_test_meshes.h"
#include "sort/sorter.h"
#include "test_data.h"
#include "tetra/mesh/generators.h"
#include "tetra/mesh/mesh_io.h"

namespace tetrast::sort {
namespace {

using test::Rng;

double meshVolume(const TetMesh& m) {
    double v = 0;
    for (size_t t = 0; t < m.tetCount(); ++t) v += std::abs(m.signedVolume(t));
    return v;
}

double boxVolume(const TetMesh& m) {
    const glm::dvec3 e = m.bounds().extent();
    return e.x * e.y * e.z;
}

struct ViewTotals {
    uint64_t inverted = 0, invertedOutsideCycles = 0;
    size_t rays = 0, cycles = 0;
};

ViewTotals runViews(const TetMesh& mesh, Sorter& s, uint64_t seed, int views, double dist,
                    double height) {
    ViewTotals t;
    Rng rng(seed);
    for (int v = 0; v < views; ++v) {
        Camera cam = test::randomCamera(
            rng, v % 2 ? Projection::Perspective : Projection::Orthographic, dist, 96);
        cam.orthoHeight = height;
        std::vector<uint32_t> order;
        s.sort(cam, order);
        CheckOptions co{8192};
        co.cycleTets = s.cycleTetMask();
        const CheckResult r = checkOrder(mesh, cam, order, co);
        t.inverted += r.invertedPairs;
        t.invertedOutsideCycles += r.invertedPairsOutsideCycles;
        t.rays += r.raysWithViolations;
        t.cycles += s.stats().cycles;
    }
    return t;
}

TEST(Convexify, ConvexMeshNeedsNoAuxiliaryCells) {
    const TetMesh mesh = test::jitteredGrid(6, 5, 0.2, 9);
    const MeshTopology topo = buildTopology(mesh);
    CellGraph g = buildTetGraph(mesh, topo);
    const ConvexifyResult r = convexify(mesh, topo, {}, g);
    EXPECT_TRUE(r.alreadyConvex);
    EXPECT_EQ(r.auxCells, 0u);
    EXPECT_EQ(g.cellCount, g.tetCount);
    // Same order as plain MPVO.
    Rng rng(3);
    const Camera cam = test::randomCamera(rng, Projection::Perspective);
    std::vector<uint32_t> a, b;
    makeSorter(Method::Convexify, mesh, topo)->sort(cam, a);
    makeSorter(Method::Mpvo, mesh, topo)->sort(cam, b);
    EXPECT_EQ(a, b);
}

TEST(Convexify, SlottedGridGetsOneCellAndExactOrders) {
    // The slot of the U is itself convex: one auxiliary cell fills it (as the seed's
    // Blunt Fin needs one), and MPVO on the filled mesh is exact from every view.
    const TetMesh mesh = test::slottedGrid(9, 5);
    const MeshTopology topo = buildTopology(mesh);
    CellGraph g = buildTetGraph(mesh, topo);
    const ConvexifyResult r = convexify(mesh, topo, {}, g);
    EXPECT_FALSE(r.alreadyConvex);
    EXPECT_EQ(r.auxCells, 1u);
    EXPECT_NEAR(r.exteriorVolume, 1.0 * 1.5 * 2.0, 1e-9);
    EXPECT_NEAR(r.interiorVolume, meshVolume(mesh), 1e-9);
    EXPECT_EQ(r.conflictingLeaves, 0u);
    // The slot touches the tets on its three walls (two triangles per grid square).
    EXPECT_EQ(r.auxTetFaces, size_t{2} * (8 * 6 + 8 * 6 + 8 * 4));
    auto conv = makeSorter(Method::Convexify, mesh, topo);
    auto mpvo = makeSorter(Method::Mpvo, mesh, topo);
    EXPECT_EQ(conv->stats().auxCells, 1u);
    const ViewTotals c = runViews(mesh, *conv, 77, 12, 5.0, 3.6);
    EXPECT_EQ(c.inverted, 0u);
    EXPECT_EQ(c.cycles, 0u);
    const ViewTotals m = runViews(mesh, *mpvo, 77, 12, 5.0, 3.6);
    EXPECT_GT(m.inverted, 0u);
}

TEST(Convexify, TwoSeparateBlocksAreOrderedThroughTheGap) {
    // Two slabs |x| > 0.4 of a grid: disconnected, so MPVO alone cannot relate them.
    const TetMesh grid = tetra::makeGrid({11, 6, 6}, {-1, -1, -1}, {1, 1, 1}, 6);
    const TetMesh mesh =
        test::filterTets(grid, [](const glm::dvec3& c) { return std::abs(c.x) > 0.4; });
    const MeshTopology topo = buildTopology(mesh);
    ASSERT_EQ(topo.componentCount, 2u);
    auto conv = makeSorter(Method::Convexify, mesh, topo);
    EXPECT_GE(conv->stats().auxCells, 1u);
    const ViewTotals c = runViews(mesh, *conv, 5, 12, 5.0, 3.6);
    EXPECT_EQ(c.inverted, 0u);
    auto mpvo = makeSorter(Method::Mpvo, mesh, topo);
    EXPECT_GT(runViews(mesh, *mpvo, 5, 12, 5.0, 3.6).inverted, 0u);
}

TEST(Convexify, DeterministicForASeed) {
    const TetMesh mesh = test::slottedGrid(7, 6);
    const MeshTopology topo = buildTopology(mesh);
    SortOptions o;
    o.seed = 12345;
    CellGraph g1 = buildTetGraph(mesh, topo), g2 = buildTetGraph(mesh, topo);
    const ConvexifyResult a = convexify(mesh, topo, o, g1);
    const ConvexifyResult b = convexify(mesh, topo, o, g2);
    EXPECT_EQ(a.auxCells, b.auxCells);
    EXPECT_EQ(a.cuts, b.cuts);
    EXPECT_EQ(g1.faceA, g2.faceA);
    EXPECT_EQ(g1.faceB, g2.faceB);
}

// Independent check of the auxiliary cells: each is a closed convex polyhedron (every vertex
// on or behind the plane of every face polygon, the faces enclosing the fan volume), and
// their volumes add up to the exterior volume.
void expectConvexCells(const ConvexifyResult& r, double tol, double volumeTol = 1e-6) {
    double total = 0;
    size_t nonConvex = 0;
    for (const auto& cell : r.auxCellFaces) {
        glm::dvec3 c(0.0);
        size_t nv = 0;
        for (const auto& f : cell)
            for (const glm::dvec3& v : f) c += v, ++nv;
        ASSERT_GT(nv, 0u);
        c /= static_cast<double>(nv);
        bool convex = true;
        for (const auto& f : cell) {
            ASSERT_GE(f.size(), 3u);
            glm::dvec3 n(0.0);  // Newell normal, turned outward (away from c)
            for (size_t i = 0; i < f.size(); ++i) {
                const glm::dvec3& a = f[i];
                const glm::dvec3& b = f[(i + 1) % f.size()];
                n += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x),
                                (a.x - b.x) * (a.y + b.y));
            }
            n = glm::normalize(n);
            if (glm::dot(n, c - f[0]) > 0) n = -n;
            for (const auto& g : cell)
                for (const glm::dvec3& v : g) convex = convex && glm::dot(n, v - f[0]) <= tol;
        }
        nonConvex += convex ? 0u : 1u;
        for (const auto& f : cell)
            for (size_t i = 1; i + 1 < f.size(); ++i)
                total += std::abs(glm::dot(f[0] - c, glm::cross(f[i] - c, f[i + 1] - c))) / 6.0;
    }
    EXPECT_EQ(nonConvex, 0u);
    EXPECT_NEAR(total, r.exteriorVolume, volumeTol * r.containerVolume);
}

TEST(Convexify, MergedCellsAreConvexAndFewer) {
    // A block with two notches along different axes: notch 1 (x, y > 0.2, every z) and
    // notch 2 (x < −0.2, z > 0.2, every y). The wall planes of one notch cross the other,
    // so the BSP splits a notch that needed no cut; merging rebuilds convex cells (with
    // the box container exactly the two notches), keeps the volume and the exact orders.
    const TetMesh grid = tetra::makeGrid({6, 6, 6}, {-1, -1, -1}, {1, 1, 1}, 6);
    const TetMesh mesh = test::filterTets(grid, [](const glm::dvec3& c) {
        return !((c.x > 0.2 && c.y > 0.2) || (c.x < -0.2 && c.z > 0.2));
    });
    const MeshTopology topo = buildTopology(mesh);
    ASSERT_FALSE(topo.convex);
    for (Container ct : {Container::Box, Container::Hull}) {
        SortOptions on, off;
        on.container = off.container = ct;
        on.exteriorCuts = off.exteriorCuts = false;  // the BSP + merge method
        off.mergeAuxCells = false;
        CellGraph g1 = buildTetGraph(mesh, topo), g2 = buildTetGraph(mesh, topo);
        const ConvexifyResult a = convexify(mesh, topo, on, g1);
        const ConvexifyResult b = convexify(mesh, topo, off, g2);
        std::printf("two notches (%s): %zu exterior leaves, %zu merges, %zu aux cells\n",
                    ct == Container::Box ? "box" : "hull", a.exteriorLeaves, a.merges, a.auxCells);
        EXPECT_EQ(b.merges, 0u);
        EXPECT_EQ(b.auxCells, b.exteriorLeaves);
        EXPECT_EQ(a.exteriorLeaves, b.exteriorLeaves);
        EXPECT_EQ(a.auxCells + a.merges, a.exteriorLeaves);
        EXPECT_LE(a.auxCells, b.auxCells);
        if (ct == Container::Box) {
            EXPECT_EQ(a.auxCells, 2u);
            EXPECT_NEAR(a.exteriorVolume, 0.8 * 0.8 * 2.0 + 0.8 * 0.8 * 2.0, 1e-9);
        }
        expectConvexCells(a, 1e-9);
        expectConvexCells(b, 1e-9);
        EXPECT_NEAR(a.exteriorVolume, b.exteriorVolume, 1e-9);
        auto conv = makeSorter(Method::Convexify, mesh, topo, on);
        EXPECT_EQ(conv->stats().auxCells, a.auxCells);
        EXPECT_EQ(runViews(mesh, *conv, 5, 8, 5.0, 3.6).inverted, 0u);
    }
}

// SortOptions::trueHull makes the hull container the true convex hull: for a block with the notch
// x, y > 0.2 (every z) the hull cuts the notch corner off along the plane through the edges (1,
// 0.2, z) and (0.2, 1, z), which no boundary triangle lies on. The exterior is then one triangular
// prism (volume ½·0.8·0.8·2); with only the supporting triangles' planes (the default) it is the
// whole notch box.
TEST(Convexify, HullContainerIsTheConvexHull) {
    const TetMesh grid = tetra::makeGrid({6, 6, 6}, {-1, -1, -1}, {1, 1, 1}, 6);
    const TetMesh mesh =
        test::filterTets(grid, [](const glm::dvec3& c) { return !(c.x > 0.2 && c.y > 0.2); });
    const MeshTopology topo = buildTopology(mesh);
    ASSERT_FALSE(topo.convex);
    for (bool trueHull : {true, false}) {
        SCOPED_TRACE(trueHull ? "hull" : "supporting");
        SortOptions o;
        o.trueHull = trueHull;
        CellGraph g = buildTetGraph(mesh, topo);
        const ConvexifyResult r = convexify(mesh, topo, o, g);
        const double notch = 0.8 * 0.8 * 2.0;
        EXPECT_NEAR(r.containerVolume, trueHull ? 8.0 - 0.5 * notch : 8.0, 1e-9);
        EXPECT_NEAR(r.exteriorVolume, trueHull ? 0.5 * notch : notch, 1e-9);
        EXPECT_NEAR(r.interiorVolume, meshVolume(mesh), 1e-9);
        EXPECT_EQ(r.auxCells, 1u);
        expectConvexCells(r, 1e-9);
        auto conv = makeSorter(Method::Convexify, mesh, topo, o);
        EXPECT_EQ(runViews(mesh, *conv, 13, 8, 5.0, 3.6).inverted, 0u);
    }
}

// The seed's exterior-only cutting (§6.1) on closed forms, box container.
// Two notches (as above): the exterior is two disjoint boxes, separated for free — no cut.
// An L-shaped notch {x > 0.2} ∩ ({y > 0.2} ∪ {z > 0.2}): one cut through a concavity
// triangle splits it into two boxes. The cells are convex, fill the exterior exactly, and
// MPVO on them is exact.
TEST(Convexify, ExteriorCuttingSeparatesForFreeAndCutsOnlyConcavities) {
    const TetMesh grid = tetra::makeGrid({6, 6, 6}, {-1, -1, -1}, {1, 1, 1}, 6);
    struct Case {
        const char* name;
        bool (*removed)(const glm::dvec3&);
        size_t cells, cuts, separations;
        double volume;
    };
    const Case cases[] = {
        {"two notches",
         [](const glm::dvec3& c) { return (c.x > 0.2 && c.y > 0.2) || (c.x < -0.2 && c.z > 0.2); },
         2, 0, 1, 0.8 * 0.8 * 2.0 * 2},
        {"L notch", [](const glm::dvec3& c) { return c.x > 0.2 && (c.y > 0.2 || c.z > 0.2); }, 2, 1,
         0, 0.8 * (0.8 * 2.0 + 1.2 * 0.8)},
    };
    for (const Case& k : cases) {
        SCOPED_TRACE(k.name);
        const TetMesh mesh =
            test::filterTets(grid, [&](const glm::dvec3& c) { return !k.removed(c); });
        const MeshTopology topo = buildTopology(mesh);
        ASSERT_FALSE(topo.convex);
        SortOptions o;
        o.container = Container::Box;
        o.exteriorCuts = true;
        CellGraph g = buildTetGraph(mesh, topo);
        const ConvexifyResult r = convexify(mesh, topo, o, g);
        EXPECT_EQ(r.auxCells, k.cells);
        EXPECT_EQ(r.exteriorCuts, k.cuts);
        EXPECT_EQ(r.separations, k.separations);
        EXPECT_EQ(r.rejectedCuts, 0u);
        EXPECT_EQ(r.merges, 0u);
        EXPECT_NEAR(r.exteriorVolume, k.volume, 1e-9);
        EXPECT_NEAR(r.interiorVolume, meshVolume(mesh), 1e-9);
        expectConvexCells(r, 1e-9);
        auto conv = makeSorter(Method::Convexify, mesh, topo, o);
        EXPECT_EQ(conv->stats().auxCells, k.cells);
        EXPECT_EQ(runViews(mesh, *conv, 9, 8, 5.0, 3.6).inverted, 0u);
    }
}

// SPX (non-convex, 12,936 tets): the partition covers the container exactly, the merged
// cells are convex, the aux-cell count is recorded against the seed's table (all three
// candidate counts: bench/RESULTS.md), and convexify cuts the violations of plain MPVO and
// of the centroid sort by more than an order of magnitude on random views.
TEST(Convexify, SpxRealData) {
    TETRAST_REQUIRE_DATA(file, "spx/spx.vtk");
    const TetMesh mesh = tetra::readMesh(file);
    ASSERT_EQ(mesh.tetCount(), 12936u);
    const MeshTopology topo = buildTopology(mesh);
    ASSERT_FALSE(topo.convex);
    // Hull container only (the box adds 1 s; its counts are in bench/RESULTS.md).
    for (Container ct : {Container::Hull}) {
        SortOptions o;
        o.container = ct;
        CellGraph g = buildTetGraph(mesh, topo);
        const ConvexifyResult r = convexify(mesh, topo, o, g);
        std::printf(
            "SPX convexify (%s), 10 cut candidates: %zu auxiliary cells (seed: 1000) from %zu "
            "exterior leaves (%zu merges), %.1f faces each, %zu cuts, %zu container planes, "
            "%zu conflicting leaves\n",
            ct == Container::Hull ? "hull" : "box", r.auxCells, r.exteriorLeaves, r.merges,
            r.averageAuxFaces, r.cuts, r.containerPlanes, r.conflictingLeaves);
        // The leaves partition the container: inside ones are the mesh.
        EXPECT_NEAR(r.interiorVolume, meshVolume(mesh), 1e-3 * meshVolume(mesh));
        EXPECT_NEAR(r.interiorVolume + r.exteriorVolume, r.containerVolume,
                    1e-3 * r.containerVolume);
        if (ct == Container::Box) {
            EXPECT_NEAR(r.containerVolume, boxVolume(mesh), 1e-9 * boxVolume(mesh));
        } else {
            EXPECT_LT(r.containerVolume, boxVolume(mesh));
            EXPECT_GT(r.containerPlanes, 0u);
            expectConvexCells(r, 1e-9 * glm::length(mesh.bounds().extent()));
        }
        EXPECT_GT(r.merges, 0u);
        EXPECT_EQ(r.auxCells + r.merges, r.exteriorLeaves);
        EXPECT_GT(r.auxCells, 500u);
        EXPECT_LT(r.auxCells, 3000u);
    }

    const double dist = 20.0, height = 12.0;
    auto conv = makeSorter(Method::Convexify, mesh, topo);
    auto mpvo = makeSorter(Method::Mpvo, mesh, topo);
    auto centroid = makeSorter(Method::Centroid, mesh, topo);
    const ViewTotals c = runViews(mesh, *conv, 42, 4, dist, height);
    const ViewTotals m = runViews(mesh, *mpvo, 42, 4, dist, height);
    const ViewTotals z = runViews(mesh, *centroid, 42, 4, dist, height);
    std::printf(
        "SPX, 4 views: inverted pairs centroid %llu, mpvo %llu, convexify %llu "
        "(convexify cycles %zu)\n",
        static_cast<unsigned long long>(z.inverted), static_cast<unsigned long long>(m.inverted),
        static_cast<unsigned long long>(c.inverted), c.cycles);
    EXPECT_GT(m.inverted, 0u);
    EXPECT_GT(z.inverted, 0u);
    // The convexified graph has cycles on every view, all through auxiliary cells; the
    // exterior relations order their tets, so the order is exact (as MPVONC's is here).
    EXPECT_GT(c.cycles, 0u);
    EXPECT_EQ(c.inverted, 0u);
    EXPECT_EQ(c.rays, 0u);
    EXPECT_EQ(m.invertedOutsideCycles, m.inverted);
}

// SPX with the seed's exterior-only cutting: the atoms still fill the exterior exactly,
// every candidate plane that was applied split its sub-volume, the cells are convex up to
// slivers below the snap distance (~2e-7 of the diagonal measured; 1e-6 asserted), and the
// order inverts no pair of tets.
TEST(Convexify, SpxExteriorCutting) {
    TETRAST_REQUIRE_DATA(file, "spx/spx.vtk");
    const TetMesh mesh = tetra::readMesh(file);
    const MeshTopology topo = buildTopology(mesh);
    SortOptions o;
    o.exteriorCuts = true;
    CellGraph g = buildTetGraph(mesh, topo);
    const ConvexifyResult r = convexify(mesh, topo, o, g);
    std::printf(
        "SPX exterior-only cutting, 10 cut candidates: %zu auxiliary cells (seed: 1000) from "
        "%zu atoms, %zu cuts, %zu free separations, %zu merges, %zu rejected planes\n",
        r.auxCells, r.exteriorLeaves, r.exteriorCuts, r.separations, r.merges, r.rejectedCuts);
    EXPECT_NEAR(r.interiorVolume + r.exteriorVolume, r.containerVolume, 1e-3 * r.containerVolume);
    EXPECT_GT(r.exteriorCuts, 0u);
    EXPECT_GT(r.separations, 0u);
    EXPECT_GT(r.merges, 0u);
    EXPECT_GE(r.atoms, r.exteriorLeaves);
    // Every cell is one connected convex sub-volume: more cuts and separations than cells.
    EXPECT_LE(r.auxCells, r.exteriorCuts + r.separations + 1);
    EXPECT_GT(r.auxCells, 500u);
    EXPECT_LT(r.auxCells, 3000u);
    // (Faces of the few cells that are convex only to ~2e-7 can fail the support test
    // that picks a cell's faces, hence the looser volume check: 6e-4 of 114 measured.)
    expectConvexCells(r, 1e-6 * glm::length(mesh.bounds().extent()), 1e-5);
    auto conv = makeSorter(Method::Convexify, mesh, topo, o);
    Rng rng(42);
    Camera cam = test::randomCamera(rng, Projection::Orthographic, 20.0, 96);
    cam.orthoHeight = 12.0;
    std::vector<uint32_t> order;
    conv->sort(cam, order);
    CheckOptions co{8192};
    co.cycleTets = conv->cycleTetMask();
    const CheckResult c = checkOrder(mesh, cam, order, co);
    EXPECT_GT(c.raysChecked, 1000u);
    EXPECT_EQ(c.raysWithViolations, 0u);
    EXPECT_EQ(c.invertedPairs, 0u);
}

// Two interleaved gears with slanted teeth, seen along their axes: the auxiliary cells
// between the teeth close visibility cycles (seed §4); they are found and counted, and the
// exterior relations order their tets exactly.
TEST(Convexify, TwoGearsAlongTheAxisHaveCycles) {
    tetra::TwoGearsParams p;
    const TetMesh mesh = tetra::tetrahedralize(tetra::makeTwoGearsSurface(p), "p", "two_gears");
    const MeshTopology topo = buildTopology(mesh);
    ASSERT_EQ(topo.componentCount, 2u);
    const Bounds3 b = mesh.bounds();
    Camera cam;
    cam.projection = Projection::Perspective;
    cam.eye = {b.center().x + 0.01, 0.02, 8};
    cam.target = {b.center().x, 0, 0};
    cam.fovYDeg = 35;
    cam.width = cam.height = 96;
    auto conv = makeSorter(Method::Convexify, mesh, topo);
    std::vector<uint32_t> order;
    conv->sort(cam, order);
    const SortStats& st = conv->stats();
    EXPECT_GE(st.cycles, 1u);
    EXPECT_GT(st.cellsInCycles, 100u);
    // Every cycle runs through auxiliary cells, none through tets alone: the exterior
    // relations order the tets of each without forcing any, and the order is exact.
    EXPECT_EQ(st.tetOnlyCycles, 0u);
    EXPECT_EQ(st.resolvedCycles, st.cycles);
    EXPECT_EQ(st.forcedCells, 0u);
    CheckOptions co;
    co.cycleTets = conv->cycleTetMask();
    EXPECT_TRUE(co.cycleTets.empty());
    const CheckResult r = checkOrder(mesh, cam, order, co);
    EXPECT_EQ(r.raysWithViolations, 0u);
    EXPECT_EQ(r.invertedPairs, 0u);
    EXPECT_EQ(r.raysWithViolationsOutsideCycles, 0u);
    EXPECT_EQ(r.invertedPairsOutsideCycles, 0u);
    std::printf(
        "two_gears along the axis: %zu tets, %zu aux cells, %zu cycles with %zu cells "
        "(%zu forced, %zu resolved), %zu/%zu rays with violations, %llu inverted pairs\n",
        mesh.tetCount(), st.auxCells, st.cycles, st.cellsInCycles, st.forcedCells,
        st.resolvedCycles, r.raysWithViolations, r.raysChecked,
        static_cast<unsigned long long>(r.invertedPairs));
    EXPECT_GT(r.raysChecked, 1000u);
}

}  // namespace
}  // namespace tetrast::sort
