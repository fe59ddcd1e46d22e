// The plane–tet cases of 3D-texture slicing (Venkataraman & Poston 1997 Fig. 2) with exact
// corner coordinates, and the active window of tets per slice level.
#include "tetra/slicing/slice_geometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

namespace tetrast::tetra::slicing {
namespace {

// A tet whose display positions have heights z (their third coordinate) and texture
// coordinates at the unit points, so a corner on edge (a, b) at fraction s has x =
// (1 − s)·e_a + s·e_b with e_0 = 0: every expected value is a short dyadic number.
struct CaseTet {
    std::array<SliceVertex, 4> v;
    std::array<double, 4> z;
};

CaseTet caseTet(const std::array<glm::dvec3, 4>& X) {
    CaseTet t;
    const std::array<glm::dvec3, 4> x{glm::dvec3(0, 0, 0), glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0),
                                      glm::dvec3(0, 0, 1)};
    for (size_t i = 0; i < 4; ++i) {
        t.v[i] = {X[i], x[i]};
        t.z[i] = X[i].z;
    }
    return t;
}

// Sorts the tet after presenting its vertices in the order `perm` (the sort must undo it).
SortedTet sortedFrom(const CaseTet& t, const std::array<size_t, 4>& perm) {
    std::array<SliceVertex, 4> v;
    std::array<double, 4> z;
    for (size_t i = 0; i < 4; ++i) {
        v[i] = t.v[perm[i]];
        z[i] = t.z[perm[i]];
    }
    return sortByHeight(v, z);
}

void expectCorners(const SlicePolygon& p, SliceCase kind,
                   const std::vector<std::pair<glm::dvec3, glm::dvec3>>& expected) {
    EXPECT_EQ(p.kind, kind) << toString(p.kind);
    ASSERT_EQ(p.count, static_cast<int>(expected.size()));
    for (size_t i = 0; i < expected.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            EXPECT_EQ(p.corner[i].X[c], expected[i].first[c]) << "corner " << i << " X" << c;
            EXPECT_EQ(p.corner[i].x[c], expected[i].second[c]) << "corner " << i << " x" << c;
        }
    }
}

using V = glm::dvec3;
constexpr std::array<size_t, 4> kShuffled{2, 0, 3, 1};
constexpr std::array<size_t, 4> kInOrder{0, 1, 2, 3};  // ties keep this order

// z = 0 < 4 < 8 < 16: the generic tet of the first cases.
CaseTet generic() { return caseTet({V(0, 0, 0), V(4, 0, 4), V(0, 4, 8), V(2, 2, 16)}); }

TEST(SliceGeometry, Case1_OneBelowThreeAbove) {
    const SortedTet t = sortedFrom(generic(), kShuffled);
    // ζ = 2: edges 01 (s = 1/2), 02 (1/4), 03 (1/8)
    expectCorners(sliceTet(t, 2.0), SliceCase::Tri1_0_3,
                  {{V(2, 0, 2), V(0.5, 0, 0)},
                   {V(0, 1, 2), V(0, 0.25, 0)},
                   {V(0.25, 0.25, 2), V(0, 0, 0.125)}});
}

TEST(SliceGeometry, Case2_PlaneThroughTheSecondVertex) {
    const SortedTet t = sortedFrom(generic(), kShuffled);
    // ζ = z1 = 4: vertex 1, edges 02 (s = 1/2), 03 (1/4)
    expectCorners(
        sliceTet(t, 4.0), SliceCase::Tri1_1_2,
        {{V(4, 0, 4), V(1, 0, 0)}, {V(0, 2, 4), V(0, 0.5, 0)}, {V(0.5, 0.5, 4), V(0, 0, 0.25)}});
}

TEST(SliceGeometry, Case3_PlaneThroughTheMiddleEdge) {
    // z1 = z2 = 4 = ζ: vertices 1 and 2, edge 03 (s = 1/4)
    const CaseTet c = caseTet({V(0, 0, 0), V(4, 0, 4), V(0, 4, 4), V(2, 2, 16)});
    expectCorners(
        sliceTet(sortedFrom(c, kInOrder), 4.0), SliceCase::Tri1_2_1,
        {{V(4, 0, 4), V(1, 0, 0)}, {V(0, 4, 4), V(0, 1, 0)}, {V(0.5, 0.5, 4), V(0, 0, 0.25)}});
}

TEST(SliceGeometry, Case4_TwoAndTwoGiveAQuadrilateralInCyclicOrder) {
    // z = 0, 4, 8, 12, ζ = 6: edges 02 (s = 3/4), 03 (1/2), 13 (1/4), 12 (1/2)
    const CaseTet c = caseTet({V(0, 0, 0), V(4, 0, 4), V(0, 4, 8), V(0, 0, 12)});
    expectCorners(sliceTet(sortedFrom(c, kShuffled), 6.0), SliceCase::Quad2_0_2,
                  {{V(0, 3, 6), V(0, 0.75, 0)},
                   {V(0, 0, 6), V(0, 0, 0.5)},
                   {V(3, 0, 6), V(0.75, 0, 0.25)},
                   {V(2, 2, 6), V(0.5, 0.5, 0)}});
}

TEST(SliceGeometry, Case4_QuadrilateralWithEqualLowerHeights) {
    // z0 = z1 = 0 (a degenerate equality on one side), z2 = z3 = 8, ζ = 4: all s = 1/2
    const CaseTet c = caseTet({V(0, 0, 0), V(4, 0, 0), V(0, 4, 8), V(0, 0, 8)});
    expectCorners(sliceTet(sortedFrom(c, kInOrder), 4.0), SliceCase::Quad2_0_2,
                  {{V(0, 2, 4), V(0, 0.5, 0)},
                   {V(0, 0, 4), V(0, 0, 0.5)},
                   {V(2, 0, 4), V(0.5, 0, 0.5)},
                   {V(2, 2, 4), V(0.5, 0.5, 0)}});
}

TEST(SliceGeometry, Case5_PlaneThroughTheThirdVertex) {
    // z = 0, 0, 8, 16, ζ = z2 = 8: vertex 2, edges 03 (s = 1/2), 13 (1/2)
    const CaseTet c = caseTet({V(0, 0, 0), V(4, 0, 0), V(0, 4, 8), V(2, 2, 16)});
    expectCorners(
        sliceTet(sortedFrom(c, kShuffled), 8.0), SliceCase::Tri2_1_1,
        {{V(0, 4, 8), V(0, 1, 0)}, {V(1, 1, 8), V(0, 0, 0.5)}, {V(3, 1, 8), V(0.5, 0, 0.5)}});
}

TEST(SliceGeometry, Case6_ThreeBelowOneAbove) {
    // z = 0, 8, 8, 16, ζ = 12: edges 03 (s = 3/4), 13 (1/2), 23 (1/2)
    const CaseTet c = caseTet({V(0, 0, 0), V(4, 0, 8), V(0, 4, 8), V(2, 2, 16)});
    expectCorners(sliceTet(sortedFrom(c, kInOrder), 12.0), SliceCase::Tri3_0_1,
                  {{V(1.5, 1.5, 12), V(0, 0, 0.75)},
                   {V(3, 1, 12), V(0.5, 0, 0.5)},
                   {V(1, 3, 12), V(0, 0.5, 0.5)}});
}

TEST(SliceGeometry, Case6_WithThreeEqualLowHeights) {
    // z0 = z1 = z2 = 0 (a face parallel to the slices), z3 = 16, ζ = 8: all s = 1/2
    const CaseTet c = caseTet({V(0, 0, 0), V(4, 0, 0), V(0, 4, 0), V(2, 2, 16)});
    expectCorners(
        sliceTet(sortedFrom(c, kInOrder), 8.0), SliceCase::Tri3_0_1,
        {{V(1, 1, 8), V(0, 0, 0.5)}, {V(3, 1, 8), V(0.5, 0, 0.5)}, {V(1, 3, 8), V(0, 0.5, 0.5)}});
}

TEST(SliceGeometry, Case1_WithThreeEqualHighHeights) {
    // z0 = 0, z1 = z2 = z3 = 16 (a face parallel to the slices on top), ζ = 4: all s = 1/4
    const CaseTet c = caseTet({V(0, 0, 0), V(4, 0, 16), V(0, 4, 16), V(4, 4, 16)});
    expectCorners(
        sliceTet(sortedFrom(c, kInOrder), 4.0), SliceCase::Tri1_0_3,
        {{V(1, 0, 4), V(0.25, 0, 0)}, {V(0, 1, 4), V(0, 0.25, 0)}, {V(1, 1, 4), V(0, 0, 0.25)}});
}

TEST(SliceGeometry, Case7_ContactAtOrBelowTheLowestVertexDrawsNothing) {
    const SortedTet t = sortedFrom(generic(), kShuffled);
    for (double zeta : {-1.0, 0.0}) {
        const SlicePolygon p = sliceTet(t, zeta);
        EXPECT_EQ(p.kind, SliceCase::Below);
        EXPECT_EQ(p.count, 0);
    }
    // a face at the bottom: the plane holds three vertices, zero area
    const CaseTet c = caseTet({V(0, 0, 0), V(4, 0, 0), V(0, 4, 0), V(2, 2, 16)});
    EXPECT_EQ(sliceTet(sortedFrom(c, kShuffled), 0.0).count, 0);
}

TEST(SliceGeometry, Case8_ContactAtOrAboveTheHighestVertexDrawsNothing) {
    const SortedTet t = sortedFrom(generic(), kShuffled);
    for (double zeta : {16.0, 17.0}) {
        const SlicePolygon p = sliceTet(t, zeta);
        EXPECT_EQ(p.kind, SliceCase::Above);
        EXPECT_EQ(p.count, 0);
    }
    // an edge at the top: two vertices on the plane, zero area
    const CaseTet c = caseTet({V(0, 0, 0), V(4, 0, 4), V(0, 4, 16), V(2, 2, 16)});
    EXPECT_EQ(sliceTet(sortedFrom(c, kShuffled), 16.0).count, 0);
}

TEST(SliceGeometry, SortKeepsTheInputOrderOfEqualHeights) {
    const CaseTet c = caseTet({V(0, 0, 0), V(4, 0, 8), V(0, 4, 8), V(2, 2, 16)});
    const SortedTet t = sortByHeight(c.v, c.z);
    EXPECT_EQ(t.v[1].X, V(4, 0, 8));
    EXPECT_EQ(t.v[2].X, V(0, 4, 8));
    EXPECT_EQ(t.z, (std::array<double, 4>{0, 8, 8, 16}));
}

// Every tet whose height range strictly contains a level is reported exactly once for it,
// and no other: random ranges on a grid of 1/8 so that levels hit range ends exactly.
TEST(ActiveWindowTest, EveryMeetingTetExactlyOncePerLevel) {
    std::mt19937_64 rng(20261222);
    std::uniform_int_distribution<int> start(0, 200), length(0, 40);
    for (int round = 0; round < 20; ++round) {
        const size_t n = 1 + size_t(rng() % 500);
        std::vector<double> zMin(n), zMax(n);
        for (size_t t = 0; t < n; ++t) {
            zMin[t] = start(rng) / 8.0;
            zMax[t] = zMin[t] + length(rng) / 8.0;
        }
        ActiveWindow w(zMin, zMax);
        // order() is sorted by the lowest height
        for (size_t i = 1; i < n; ++i) EXPECT_LE(zMin[w.order()[i - 1]], zMin[w.order()[i]]);
        std::vector<uint32_t> got;
        for (int level = -8; level <= 260; level += 1 + int(rng() % 3)) {
            const double zeta = level / 8.0;
            got.clear();
            w.meeting(zeta, got);
            std::set<uint32_t> want;
            for (uint32_t t = 0; t < n; ++t)
                if (zMin[t] < zeta && zeta < zMax[t]) want.insert(t);
            const std::set<uint32_t> gotSet(got.begin(), got.end());
            ASSERT_EQ(got.size(), gotSet.size()) << "a tet twice at level " << zeta;
            ASSERT_EQ(gotSet, want) << "round " << round << " level " << zeta;
        }
    }
}

TEST(ActiveWindowTest, WindowBoundsOnlyMoveUp) {
    const std::vector<double> zMin{0, 1, 2, 3}, zMax{5, 1.5, 2.5, 9};
    ActiveWindow w(zMin, zMax);
    EXPECT_EQ(w.advance(0.5), (std::array<size_t, 2>{0, 1}));
    EXPECT_EQ(w.advance(2.0), (std::array<size_t, 2>{0, 2}));  // tet 0 still open
    EXPECT_EQ(w.advance(6.0), (std::array<size_t, 2>{3, 4}));  // 0, 1, 2 finished
}

}  // namespace
}  // namespace tetrast::tetra::slicing
