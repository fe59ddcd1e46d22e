#include "sort/checker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "core/error.h"
#include "sort/sort_test_meshes.h"
#include "tetra/mesh/structured.h"

namespace tetrast::sort {
namespace {

// A column of `m` hexahedra (split 5) along z over [0,1]²×[0,m], seen from above along −z.
TetMesh column(uint32_t m) { return tetra::makeGrid({2, 2, m + 1}, {0, 0, 0}, {1, 1, m}, 5); }

Camera topOrtho(double m) {
    Camera c;
    c.projection = Projection::Orthographic;
    c.eye = {0.5, 0.5, m + 2.0};
    c.target = {0.5, 0.5, 0.0};
    c.up = {0, 1, 0};
    c.orthoHeight = 0.9;  // every ray hits the column's interior
    c.width = c.height = 16;
    return c;
}

std::vector<uint32_t> orderByCentroidZ(const TetMesh& mesh, bool backToFront) {
    std::vector<uint32_t> o(mesh.tetCount());
    std::iota(o.begin(), o.end(), 0u);
    auto cz = [&](uint32_t t) {
        double z = 0;
        for (uint32_t v : mesh.tets[t]) z += mesh.z[v];
        return z;
    };
    std::stable_sort(o.begin(), o.end(), [&](uint32_t a, uint32_t b) {
        return backToFront ? cz(a) < cz(b) : cz(a) > cz(b);
    });
    return o;
}

TEST(Checker, StackedColumnExactCounts) {
    // Rays straight down a column cross the hexes one after another, so ordering by the
    // hex layer is correct and the reverse inverts every pair on every ray.
    const uint32_t m = 6;
    const TetMesh mesh = column(m);
    const Camera cam = topOrtho(m);
    // Any order and its reverse: each pair on a ray is inverted in exactly one of them.
    CheckResult rGood = checkOrder(mesh, cam, orderByCentroidZ(mesh, true), {256});
    std::vector<uint32_t> front = orderByCentroidZ(mesh, false);
    CheckResult rBad = checkOrder(mesh, cam, front, {256});
    EXPECT_EQ(rGood.raysCast, 256u);
    EXPECT_EQ(rGood.raysHit, 256u);
    EXPECT_EQ(rGood.raysChecked, 256u);
    // Every ray crosses at least one tet per layer.
    EXPECT_GE(rGood.tetsOnRays, size_t{256} * m);
    // A reversed correct order inverts all pairs: pairs(bad) == inversions(bad), and
    // inversions(good) + inversions(bad) == pairs (each pair is wrong in exactly one).
    EXPECT_EQ(rBad.invertedPairs + rGood.invertedPairs, rBad.pairsChecked);
    EXPECT_EQ(rBad.pairsChecked, rGood.pairsChecked);
    EXPECT_EQ(rBad.raysWithViolations, 256u);
    EXPECT_GT(rBad.invertedPairs, rGood.invertedPairs);
}

TEST(Checker, TwoTetsSharingAFace) {
    // Tet 0 below the plane z = 0, tet 1 above, sharing the face (0,0,0),(1,0,0),(0,1,0).
    TetMesh mesh;
    mesh.addVertex({0, 0, 0});
    mesh.addVertex({1, 0, 0});
    mesh.addVertex({0, 1, 0});
    mesh.addVertex({0.25, 0.25, -1});
    mesh.addVertex({0.25, 0.25, 1});
    mesh.tets = {{0, 2, 1, 3}, {0, 1, 2, 4}};
    Camera cam = topOrtho(0);
    cam.eye = {0.3, 0.3, 5};
    cam.target = {0.3, 0.3, 0};
    cam.orthoHeight = 1.2;
    cam.width = cam.height = 32;
    const std::vector<uint32_t> right = {0, 1}, wrong = {1, 0};
    const CheckResult a = checkOrder(mesh, cam, right, {1024});
    const CheckResult b = checkOrder(mesh, cam, wrong, {1024});
    EXPECT_EQ(a.invertedPairs, 0u);
    EXPECT_EQ(a.raysWithViolations, 0u);
    EXPECT_GT(a.raysChecked, 0u);
    EXPECT_EQ(b.raysChecked, a.raysChecked);
    // Every ray through both tets crosses the shared face once: one pair per ray.
    EXPECT_EQ(b.invertedPairs, b.raysChecked);
    EXPECT_EQ(b.raysWithViolations, b.raysChecked);
    EXPECT_EQ(b.pairsChecked, b.raysChecked);
    // Seen from below the verdicts swap.
    cam.eye = {0.3, 0.3, -5};
    EXPECT_EQ(checkOrder(mesh, cam, right, {1024}).raysWithViolations, a.raysChecked);
    EXPECT_EQ(checkOrder(mesh, cam, wrong, {1024}).raysWithViolations, 0u);
    // Perspective from above agrees with orthographic.
    cam.eye = {0.3, 0.3, 5};
    cam.projection = Projection::Perspective;
    cam.fovYDeg = 20;
    EXPECT_EQ(checkOrder(mesh, cam, right, {1024}).invertedPairs, 0u);
    const CheckResult p = checkOrder(mesh, cam, wrong, {1024});
    EXPECT_GT(p.raysChecked, 0u);
    EXPECT_EQ(p.invertedPairs, p.raysChecked);
}

TEST(Checker, OverlappingTetsAreDegenerateRays) {
    // The same tet twice: every ray through it sees two overlapping segments.
    TetMesh mesh;
    mesh.addVertex({0, 0, 0});
    mesh.addVertex({1, 0, 0});
    mesh.addVertex({0, 1, 0});
    mesh.addVertex({0.25, 0.25, 1});
    mesh.tets = {{0, 1, 2, 3}, {0, 1, 2, 3}};
    Camera cam = topOrtho(0);
    cam.eye = {0.3, 0.3, 5};
    cam.target = {0.3, 0.3, 0};
    cam.orthoHeight = 1.2;
    const CheckResult r = checkOrder(mesh, cam, std::vector<uint32_t>{0, 1}, {256});
    EXPECT_GT(r.raysDegenerate, 0u);
    EXPECT_EQ(r.raysChecked, 0u);
    EXPECT_EQ(r.invertedPairs, 0u);
}

TEST(Checker, RejectsOrdersThatAreNotPermutations) {
    const TetMesh mesh = column(2);
    const Camera cam = topOrtho(2);
    std::vector<uint32_t> o(mesh.tetCount());
    std::iota(o.begin(), o.end(), 0u);
    EXPECT_NO_THROW(checkOrder(mesh, cam, o, {16}));
    std::vector<uint32_t> shortOrder(o.begin(), o.end() - 1);
    EXPECT_THROW(checkOrder(mesh, cam, shortOrder, {16}), InputError);
    std::vector<uint32_t> dup = o;
    dup[3] = dup[2];
    try {
        checkOrder(mesh, cam, dup, {16});
        FAIL() << "duplicate accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("appears twice"), std::string::npos) << e.what();
    }
    std::vector<uint32_t> range = o;
    range[0] = 1000;
    EXPECT_THROW(checkOrder(mesh, cam, range, {16}), InputError);
}

TEST(Checker, CountsOutsideTheCycleMaskEqualTheUnmaskedSubmesh) {
    // Independent model: the pairs of unmasked tets are exactly the pairs the checker finds
    // on the mesh of the unmasked tets alone, ordered as the full order orders them.
    const uint32_t m = 5;
    const TetMesh mesh = column(m);
    const Camera cam = topOrtho(m);
    const std::vector<uint32_t> order = orderByCentroidZ(mesh, false);  // all pairs inverted
    std::vector<uint8_t> mask(mesh.tetCount(), 0);
    for (size_t t = 0; t < mask.size(); t += 3) mask[t] = 1;
    CheckOptions co{256};
    const CheckResult full = checkOrder(mesh, cam, order, co);
    // No mask: the restricted counts equal the totals.
    EXPECT_EQ(full.invertedPairsOutsideCycles, full.invertedPairs);
    EXPECT_EQ(full.raysWithViolationsOutsideCycles, full.raysWithViolations);
    co.cycleTets = mask;
    const CheckResult r = checkOrder(mesh, cam, order, co);
    EXPECT_EQ(r.invertedPairs, full.invertedPairs);  // the totals do not change
    TetMesh sub = mesh;
    sub.tets.clear();
    std::vector<uint32_t> newId(mesh.tetCount(), kNoTet);
    for (uint32_t t = 0; t < mesh.tetCount(); ++t)
        if (!mask[t]) {
            newId[t] = static_cast<uint32_t>(sub.tets.size());
            sub.tets.push_back(mesh.tets[t]);
        }
    std::vector<uint32_t> subOrder;
    for (uint32_t t : order)
        if (!mask[t]) subOrder.push_back(newId[t]);
    const CheckResult s = checkOrder(sub, cam, subOrder, {256});
    ASSERT_GT(s.invertedPairs, 0u);
    EXPECT_EQ(r.invertedPairsOutsideCycles, s.invertedPairs);
    EXPECT_EQ(r.raysWithViolationsOutsideCycles, s.raysWithViolations);
    EXPECT_LT(r.invertedPairsOutsideCycles, r.invertedPairs);
    // Everything masked: nothing is left outside.
    std::fill(mask.begin(), mask.end(), uint8_t{1});
    const CheckResult all = checkOrder(mesh, cam, order, co);
    EXPECT_EQ(all.invertedPairsOutsideCycles, 0u);
    EXPECT_EQ(all.raysWithViolationsOutsideCycles, 0u);
    // A mask of the wrong size is an input error.
    mask.pop_back();
    co.cycleTets = mask;
    EXPECT_THROW(checkOrder(mesh, cam, order, co), InputError);
}

TEST(Checker, RayCountFollowsTheRequest) {
    const TetMesh mesh = column(2);
    Camera cam = topOrtho(2);
    cam.width = 640;
    cam.height = 480;
    std::vector<uint32_t> o(mesh.tetCount());
    std::iota(o.begin(), o.end(), 0u);
    const CheckResult r = checkOrder(mesh, cam, o, {10000});
    // Stride floor(sqrt(640·480/10000)) = 5: a 128 × 96 sub-grid.
    EXPECT_EQ(r.raysCast, 128u * 96u);
    EXPECT_EQ(checkOrder(mesh, cam, o, {1u << 30}).raysCast, 640u * 480u);
}

}  // namespace
}  // namespace tetrast::sort
