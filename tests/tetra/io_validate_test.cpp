// Load-time validation (tetra::validateMesh): every problem is an error or a counted
// repair, strict turns repairs into errors; the duplicate-point hash grid is checked
// against a brute-force model.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <numeric>
#include <random>

#include "io_fixture.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/mesh/validate.h"

namespace tetrast::tetra {
namespace {

using test::expectInputError;

TetMesh mesh(std::vector<glm::dvec3> pts, std::vector<Tet> tets) {
    TetMesh m;
    for (const auto& p : pts) m.addVertex(p);
    m.tets = std::move(tets);
    return m;
}

// Tet A (0,1,2,3) and tet B built on copies 4,5,6 of A's face (1,2,3), apex 7 beyond it.
TetMesh splitFacePair(double offset) {
    return mesh({{0, 0, 0},
                 {1, 0, 0},
                 {0, 1, 0},
                 {0, 0, 1},
                 {1 + offset, 0, 0},
                 {0, 1, offset},
                 {0, 0, 1},
                 {1, 1, 1}},
                {{0, 1, 2, 3}, {4, 5, 6, 7}});
}

TEST(Validate, DuplicatePointsMergedStably) {
    TetMesh m = splitFacePair(1e-12);
    m.fields.push_back({"f", {0, 1, 2, 3, 4, 5, 6, 7}});
    LoadReport rep;
    validateMesh(m, {}, rep, "pair");
    EXPECT_EQ(rep.duplicateVerticesMerged, 3u);
    EXPECT_EQ(m.vertexCount(), 8u);  // order kept; merged points stay, unused
    EXPECT_EQ(m.fields[0].values[4], 4.0);
    EXPECT_EQ(m.tets[1], (Tet{1, 2, 3, 7}));
    EXPECT_EQ(rep.invertedTetsFixed, 0u);
    const MeshTopology topo = buildTopology(m);
    EXPECT_EQ(topo.componentCount, 1u);
    EXPECT_EQ(topo.boundary.size(), 6u);

    // Beyond the tolerance (1e-9 of the diagonal √3): not merged, two components.
    TetMesh far = splitFacePair(2e-9 * std::sqrt(3.0));
    LoadReport rep2;
    validateMesh(far, {}, rep2, "pair");
    EXPECT_EQ(rep2.duplicateVerticesMerged, 1u);  // only the exact copy of (0,0,1)
    EXPECT_EQ(buildTopology(far).componentCount, 2u);

    LoadOptions never;
    never.mergeTolerance = -1;
    TetMesh keep = splitFacePair(0);
    LoadReport rep3;
    validateMesh(keep, never, rep3, "pair");
    EXPECT_EQ(rep3.duplicateVerticesMerged, 0u);

    LoadOptions strict;
    strict.strict = true;
    TetMesh s = splitFacePair(0);
    expectInputError([&] { validateMesh(s, strict, rep3, "pair.vtk"); },
                     {"pair.vtk: point 4: duplicates point 1", "strict"});
}

// The hash grid against the O(n²) definition, on clustered points placed at distances just
// inside and outside the tolerance and straddling grid-cell boundaries.
TEST(Validate, DuplicateMapMatchesBruteForce) {
    for (uint32_t seed : {11u, 12u, 13u}) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> u(-1.0, 1.0);
        const double tol = 1e-3;
        TetMesh m;
        const double offsets[] = {0.0, 0.3, 0.7, 0.99, 1.01, 1.6};
        for (int c = 0; c < 150; ++c) {
            const glm::dvec3 centre(u(rng), u(rng), u(rng));
            for (int k = 0; k < 8; ++k) {
                glm::dvec3 dir(u(rng), u(rng), u(rng));
                dir /= glm::length(dir);
                m.addVertex(centre + dir * (offsets[static_cast<size_t>(k) % 6] * tol));
            }
        }
        // Shuffle so representatives are not always the cluster centre.
        std::vector<size_t> order(m.vertexCount());
        std::iota(order.begin(), order.end(), 0u);
        std::shuffle(order.begin(), order.end(), rng);
        TetMesh s;
        for (size_t i : order) s.addVertex(m.position(static_cast<uint32_t>(i)));
        const std::vector<uint32_t> got = duplicatePointMap(s, tol);
        std::vector<uint32_t> want(s.vertexCount());
        for (uint32_t i = 0; i < s.vertexCount(); ++i) {
            want[i] = i;
            for (uint32_t j = 0; j < i; ++j)
                if (want[j] == j && glm::dot(s.position(i) - s.position(j),
                                             s.position(i) - s.position(j)) <= tol * tol) {
                    want[i] = j;
                    break;
                }
        }
        EXPECT_EQ(got, want) << "seed " << seed;
        size_t merged = 0;
        for (uint32_t i = 0; i < got.size(); ++i) merged += got[i] != i;
        EXPECT_GT(merged, 300u);  // the test exercises merging, not just distinct points
    }
}

TEST(Validate, ZeroVolumeRemovedAndInvertedFixed) {
    // Tet 1 repeats a vertex, tet 2 is flat, tet 3 inverted, tet 4 a kept sliver (on its
    // own base: over the face of tet 0 it would overlap tet 0, which is an error).
    // Lmax of (0,0,0),(1,0,0),(0,1,0),(0.3,0.3,h) is √2; 6V = h (also shifted by 10 in x).
    const double l3 = 2.0 * std::sqrt(2.0);
    TetMesh m = mesh(
        {{0, 0, 0},
         {1, 0, 0},
         {0, 1, 0},
         {0, 0, 1},
         {0.5, 0.5, 0},
         {0.3, 0.3, 0.5e-12 * l3},
         {0.3, 0.3, 2e-12 * l3},
         {5, 0, 0},
         {6, 0, 0},
         {5, 1, 0},
         {5, 0, 1},
         {10, 0, 0},
         {11, 0, 0},
         {10, 1, 0},
         {10.3, 0.3, 2e-12 * l3}},
        {{0, 1, 2, 3}, {0, 1, 1, 3}, {0, 1, 2, 4}, {7, 9, 8, 10}, {11, 12, 13, 14}, {0, 1, 2, 5}});
    EXPECT_NEAR(relativeVolume(m, 4), 2e-12, 1e-20);
    EXPECT_EQ(relativeVolume(m, 1), 0.0);
    EXPECT_NEAR(relativeVolume(m, 0), 1.0 / l3, 1e-15);
    LoadOptions opt;
    opt.mergeTolerance = -1;
    LoadReport rep;
    TetMesh v = m;
    validateMesh(v, opt, rep, "t");
    EXPECT_EQ(rep.degenerateTetsRemoved, 3u);  // tets 1, 2 and 5
    EXPECT_EQ(rep.invertedTetsFixed, 1u);
    EXPECT_EQ(v.tets, (std::vector<Tet>{{0, 1, 2, 3}, {7, 9, 10, 8}, {11, 12, 13, 14}}));

    opt.strict = true;
    TetMesh s = m;
    expectInputError([&] { validateMesh(s, opt, rep, "t.ele"); },
                     {"t.ele: tet 1: has zero volume (vertices 0, 1, 1, 3"});
    TetMesh inv = mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1, 3}});
    expectInputError([&] { validateMesh(inv, opt, rep, "t.ele"); },
                     {"t.ele: tet 0: is inverted (vertices 0, 2, 1, 3", "expected positive"});
    TetMesh ok = mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2, 3}});
    EXPECT_NO_THROW(validateMesh(ok, opt, rep, "t.ele"));

    TetMesh flat = mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{0, 1, 2, 3}});
    LoadReport r2;
    expectInputError([&] { validateMesh(flat, {}, r2, "flat.vtk"); },
                     {"flat.vtk", "no tetrahedra left", "1 zero-volume removed"});
}

TEST(Validate, Errors) {
    LoadReport rep;
    TetMesh nan = mesh({{0, 0, 0}, {1, 0, 0}, {0, NAN, 0}, {0, 0, 1}}, {{0, 1, 2, 3}});
    expectInputError([&] { validateMesh(nan, {}, rep, "m.vtk"); },
                     {"m.vtk: point 2: coordinates (0, nan, 0) are not finite"});
    TetMesh inf = mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2, 3}});
    inf.fields.push_back({"rho", {1, 2, 3, INFINITY}});
    expectInputError([&] { validateMesh(inf, {}, rep, "m.vtk"); },
                     {"m.vtk: point 3: scalar 'rho' is inf"});
    TetMesh range = mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 7, 3}});
    expectInputError([&] { validateMesh(range, {}, rep, "m.vtk"); },
                     {"m.vtk: tet 0: vertex index 7 is out of range, expected 0..3"});
    // Three tets on face (0,1,2).
    TetMesh three = mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, -1}, {0.2, 0.2, 2}},
                         {{0, 1, 2, 3}, {0, 2, 1, 4}, {0, 1, 2, 5}});
    expectInputError([&] { validateMesh(three, {}, rep, "m.vtk"); },
                     {"m.vtk: tet 2: face (0, 1, 2) is shared by 3 tets (0, 1, 2)"});
}

}  // namespace
}  // namespace tetrast::tetra
