// The mesh readers on the real data sets of data/ (data/README.md): counts,
// ranges and topology the papers and the data notes quote. Skipped when the data is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "test_data.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/mesh/validate.h"

namespace tetrast::tetra {
namespace {

std::pair<double, double> range(const TetMesh& m) {
    const auto s = m.scalar();
    const auto [lo, hi] = std::minmax_element(s.begin(), s.end());
    return {*lo, *hi};
}

double round4(double v) { return std::round(v * 1e4) / 1e4; }

TEST(RealData, BluntFinPlot3dSplit5) {
    TETRAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    TETRAST_REQUIRE_DATA(q, "bluntfin/bluntfinq.bin");
    LoadReport rep;
    TetMesh m = readPlot3d(xyz, q, "density", {}, &rep);
    EXPECT_EQ(m.vertexCount(), 40u * 32u * 32u);
    EXPECT_EQ(rep.tetsRead, 187395u);  // 37,479 hexes x 5: the papers' count
    const auto [lo, hi] = range(m);
    EXPECT_EQ(round4(lo), 0.1926);
    EXPECT_EQ(round4(hi), 4.9775);
    // On the k = 0 floor, points (i,0,0) and (i,1,0) coincide for i = 1..39: 39 duplicate
    // points merged. The 39 hexes (i..i+1, j 0..1, k 0) lose bottom-face edges: hex i = 0
    // has one collapsed edge (c100 = c110), hexes 1..38 two (c000 = c010 and c100 = c110).
    // In the 5-split, a doubly collapsed hex loses exactly the two corner tets that hold a
    // collapsed edge (even parity: (c100,c000,c110,c101) and (c010,c000,c110,c011); odd:
    // (c000,c100,c010,c001) and (c110,c100,c010,c111)); hex 0 (even) loses only the first.
    // 38 x 2 + 1 = 77 zero-volume tets, all with a repeated vertex after the merge.
    EXPECT_EQ(rep.duplicateVerticesMerged, 39u);
    EXPECT_EQ(rep.degenerateTetsRemoved, 77u);
    EXPECT_EQ(rep.invertedTetsFixed, 0u);
    EXPECT_EQ(m.tetCount(), rep.tetsRead - rep.degenerateTetsRemoved);
    const MeshTopology topo = buildTopology(m);
    EXPECT_EQ(topo.componentCount, 1u);
}

// Merging keeps the lowest-numbered copy's scalar; on Blunt Fin the merged floor points
// carry the same density as the copies they merge into, so nothing is lost.
TEST(RealData, BluntFinMergedPointsAgree) {
    TETRAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    TETRAST_REQUIRE_DATA(q, "bluntfin/bluntfinq.bin");
    LoadOptions raw;
    raw.validate = false;
    const TetMesh m = readPlot3d(xyz, q, "density", raw);
    const std::vector<uint32_t> rep =
        duplicatePointMap(m, raw.mergeTolerance * glm::length(m.bounds().extent()));
    size_t merged = 0;
    double maxDiff = 0;
    for (uint32_t i = 0; i < rep.size(); ++i) {
        if (rep[i] == i) continue;
        ++merged;
        EXPECT_EQ(i, rep[i] + 40u) << "expected (i,1,0) merged into (i,0,0)";
        maxDiff = std::max(maxDiff, std::abs(m.scalar()[i] - m.scalar()[rep[i]]));
    }
    EXPECT_EQ(merged, 39u);
    EXPECT_EQ(maxDiff, 0.0);
}

TEST(RealData, BluntFinPlot3dSplit6) {
    TETRAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    TETRAST_REQUIRE_DATA(q, "bluntfin/bluntfinq.bin");
    LoadOptions opt;
    opt.split = 6;
    LoadReport rep;
    TetMesh m = readPlot3d(xyz, q, "", opt, &rep);
    EXPECT_EQ(rep.tetsRead, 224874u);
    // 6-split: the tets c000-c[a]-c[a+b]-c111 that walk along y first (2) or x then y (1)
    // contain a collapsed edge: 38 x 3 + 1 (hex 0: x then y only) = 115.
    EXPECT_EQ(rep.degenerateTetsRemoved, 115u);
    EXPECT_EQ(m.tetCount(), 224874u - 115u);
    EXPECT_EQ(m.fields[0].name, "density");
}

TEST(RealData, BluntFinOtherFunctions) {
    TETRAST_REQUIRE_DATA(xyz, "bluntfin/bluntfinxyz.bin");
    TETRAST_REQUIRE_DATA(q, "bluntfin/bluntfinq.bin");
    LoadOptions opt;
    opt.validate = false;
    auto r = [&](const char* fn) { return range(readPlot3d(xyz, q, fn, opt)); };
    const auto energy = r("energy");
    EXPECT_NEAR(energy.first, 0.769, 5e-4);
    EXPECT_NEAR(energy.second, 25.16, 5e-3);
    const auto vel = r("velocity_magnitude");
    EXPECT_NEAR(vel.first, 0.0, 5e-4);
    EXPECT_NEAR(vel.second, 3.123, 5e-4);
    const TetMesh m = readPlot3d(xyz, {}, "", opt);
    EXPECT_FALSE(m.hasScalar());
    const Bounds3 b = m.bounds();
    EXPECT_NEAR(b.lo.x, -7.816, 5e-4);
    EXPECT_NEAR(b.hi.x, 14.362, 5e-4);
    EXPECT_NEAR(b.hi.y, 8.328, 5e-4);
    EXPECT_NEAR(b.hi.z, 5.724, 5e-4);
}

TEST(RealData, SpxVtk) {
    TETRAST_REQUIRE_DATA(f, "spx/spx.vtk");
    LoadReport rep;
    TetMesh m = readMesh(f, {}, &rep);
    EXPECT_EQ(m.vertexCount(), 2896u);
    EXPECT_EQ(rep.tetsRead, 12936u);
    EXPECT_EQ(m.tetCount(), 12936u);
    EXPECT_EQ(rep.degenerateTetsRemoved, 0u);
    EXPECT_EQ(rep.invertedTetsFixed, 0u);  // all positively oriented (data README)
    EXPECT_EQ(rep.duplicateVerticesMerged, 0u);
    const MeshTopology topo = buildTopology(m);
    EXPECT_EQ(topo.boundary.size(), 2760u);
    EXPECT_FALSE(topo.convex);
    EXPECT_EQ(m.fields[0].name, "scalars");
    const auto [lo, hi] = range(m);
    EXPECT_EQ(lo, 0.0);
    EXPECT_NEAR(hi, 2.254, 5e-4);
    double vol = 0;
    for (size_t t = 0; t < m.tetCount(); ++t) vol += m.signedVolume(t);
    EXPECT_NEAR(vol, 118.38, 5e-3);
}

TEST(RealData, BuckyRaw) {
    TETRAST_REQUIRE_DATA(f, "bucky/Bucky.raw");
    RawVolume vol;
    vol.dims = {32, 32, 32};
    LoadReport rep;
    TetMesh m = readRaw(f, vol, {}, &rep);
    EXPECT_EQ(rep.tetsRead, 148955u);
    EXPECT_EQ(m.tetCount(), 148955u);
    const auto [lo, hi] = range(m);
    EXPECT_EQ(lo, 0.0);
    EXPECT_EQ(hi, 255.0);
    double sum = 0;
    for (double v : m.scalar()) sum += v;
    EXPECT_NEAR(sum / 32768.0, 35.85, 5e-3);
    LoadOptions six;
    six.split = 6;
    EXPECT_EQ(readRaw(f, vol, six).tetCount(), 178746u);
}

TEST(RealData, IronProtBinaryStructuredPoints) {
    TETRAST_REQUIRE_DATA(f, "ironprot/ironProt.vtk");
    LoadReport rep;
    TetMesh m = readMesh(f, {}, &rep);
    EXPECT_EQ(m.vertexCount(), 314432u);
    EXPECT_EQ(rep.tetsRead, 1503815u);
    EXPECT_EQ(m.tetCount(), 1503815u);
    const auto [lo, hi] = range(m);
    EXPECT_EQ(lo, 0.0);
    EXPECT_EQ(hi, 255.0);
    EXPECT_EQ(m.bounds().hi.x, 67.0);
}

TEST(RealData, OfficeBinaryStructuredGrid) {
    TETRAST_REQUIRE_DATA(f, "office/office.binary.vtk");
    LoadReport rep;
    TetMesh m = readMesh(f, {}, &rep);
    EXPECT_EQ(m.vertexCount(), 8400u);
    EXPECT_EQ(rep.tetsRead, 36100u);
    EXPECT_EQ(m.tetCount(), 36100u);
    ASSERT_EQ(m.fields.size(), 2u);
    EXPECT_EQ(m.fields[0].name, "scalars");
    EXPECT_EQ(m.fields[1].name, "vectors_magnitude");
    const auto [lo, hi] = range(m);
    EXPECT_NEAR(lo, -3.870, 5e-4);
    EXPECT_NEAR(hi, 0.719, 5e-4);
    m.selectField("vectors_magnitude");
    EXPECT_LE(range(m).second, 0.8055);
    const Bounds3 b = m.bounds();
    EXPECT_NEAR(b.lo.x, 0.01, 1e-6);
    EXPECT_NEAR(b.hi.x, 4.5, 1e-6);
    EXPECT_NEAR(b.hi.z, 2.5, 1e-6);
}

TEST(RealData, UGridExMixedCells) {
    TETRAST_REQUIRE_DATA(f, "ugridex/uGridEx.vtk");
    LoadReport rep;
    TetMesh m = readMesh(f, {}, &rep);
    // 12 cells: 2 hexahedra (6 tets each, coned from their smallest-id corner) and 2 tets
    // are kept; the polygon, strip, quad, 2 triangles, 2 lines and the vertex are skipped.
    EXPECT_EQ(rep.cellsSkipped, 8u);
    EXPECT_EQ(rep.tetsRead, 14u);
    EXPECT_EQ(m.tetCount(), 14u);
    double vol = 0;
    for (size_t t = 0; t < m.tetCount(); ++t) vol += m.signedVolume(t);
    // Two unit cubes plus tets (7,10,9,12) and (8,11,10,14), 1/6 each.
    EXPECT_NEAR(vol, 2.0 + 2.0 / 6.0, 1e-12);
    // The file itself is not conforming: tet (7,10,9,12) sits on the top face (6,7,10,9) of
    // hex 0 along the diagonal 7-9, but any conforming split of that face by a global rule
    // must cut it the same way for both cells, and ours (from the smallest id, 6) cuts 6-10. The
    // same holds for tet (8,11,10,14) on hex 1. So: the two hexes form one component (their shared
    // face (1,4,10,7) matches), each tet is its own.
    const MeshTopology topo = buildTopology(m);
    EXPECT_EQ(topo.componentCount, 3u);
}

}  // namespace
}  // namespace tetrast::tetra
