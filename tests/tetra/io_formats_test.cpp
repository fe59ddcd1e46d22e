// Gmsh MSH 2 ASCII and AVS UCD readers on fixtures written by the test, and the AVS UCD
// copy of SPX from the real data (its one degenerate cell and flipped orientation).
#include <gtest/gtest.h>

#include "io_fixture.h"
#include "test_data.h"
#include "tetra/mesh/mesh_io.h"

namespace tetrast::tetra {
namespace {

using test::expectInputError;
using test::TempDir;

double totalVolume(const TetMesh& m) {
    double v = 0;
    for (size_t t = 0; t < m.tetCount(); ++t) v += m.signedVolume(t);
    return v;
}

// A unit cube (hex) with a pyramid on its top face, node ids not starting at 0.
const char* kNodes =
    "$Nodes\n9\n10 0 0 0\n11 1 0 0\n12 1 1 0\n13 0 1 0\n14 0 0 1\n15 1 0 1\n16 1 1 1\n"
    "17 0 1 1\n20 0.5 0.5 1.5\n$EndNodes\n";

std::string gmsh(const std::string& elements, const std::string& extra = "") {
    return std::string(
               "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n3 1 \"vol\"\n"
               "$EndPhysicalNames\n") +
           kNodes + elements + extra;
}

const char* kElements =
    "$Elements\n3\n1 5 2 1 1 10 11 12 13 14 15 16 17\n2 7 2 1 1 14 15 16 17 20\n"
    "3 2 2 0 1 10 11 12\n$EndElements\n";

TEST(GmshReader, CellsAndNodeData) {
    TempDir d;
    const std::string data =
        "$NodeData\n1\n\"temperature\"\n1\n0.0\n3\n0\n1\n9\n10 1\n11 2\n12 3\n13 4\n14 5\n"
        "15 6\n16 7\n17 8\n20 9.5\n$EndNodeData\n"
        "$NodeData\n1\n\"velocity\"\n1\n0.0\n3\n0\n3\n1\n10 1 2 3\n$EndNodeData\n";
    d.write("m.msh", gmsh(kElements, data));
    LoadReport rep;
    TetMesh m = readMesh(d / "m.msh", {}, &rep);
    EXPECT_EQ(m.vertexCount(), 9u);
    EXPECT_EQ(rep.tetsRead, 8u);
    EXPECT_EQ(rep.cellsSkipped, 1u);
    EXPECT_NEAR(totalVolume(m), 1.0 + 1.0 / 6.0, 1e-12);
    EXPECT_EQ(buildTopology(m).componentCount, 1u);
    ASSERT_EQ(m.fields.size(), 1u);  // the 3-component view is not a scalar
    EXPECT_EQ(m.fields[0].name, "temperature");
    EXPECT_EQ(m.fields[0].values[8], 9.5);
}

TEST(GmshReader, Errors) {
    TempDir d;
    auto run = [&](const std::string& text) {
        d.write("e.msh", text);
        return [&d] { readMesh(d / "e.msh"); };
    };
    expectInputError(run(gmsh("$Elements\n1\n1 4 0 10 11 12 99\n$EndElements\n")),
                     {"e.msh:22:", "element 1: node id 99 is not in $Nodes"});
    expectInputError(run(gmsh("$Elements\n2\n1 4 0 10 11 12 14\n$EndElements\n")),
                     {"e.msh:23:", "expected element id (an integer), found '$EndElements'"});
    expectInputError(run(gmsh("$Elements\n1\n1 99 0 10\n$EndElements\n")),
                     {"e.msh:22:", "unknown element type 99"});
    expectInputError(run("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n1 0 0 0\n2 0 inf 0\n"),
                     {"e.msh:7:", "y coordinate is 'inf'"});
    expectInputError(run(gmsh("$Elements\n1\n1 4 0 10 11 12 14\n$EndElements\n",
                              "$NodeData\n1\n\"t\"\n0\n3\n0\n1\n1\n10 1\n$EndNodeData\n")),
                     {"e.msh", "$NodeData 't' has no value for 8 of the 9 nodes"});
    d.write("v4.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n");
    EXPECT_THROW(readMesh(d / "v4.msh"), UnsupportedError);
    d.write("q.msh", gmsh("$Elements\n1\n1 11 0 10 11 12 14 10 11 12 14 15 16\n$EndElements\n"));
    EXPECT_THROW(readMesh(d / "q.msh"), UnsupportedError);
}

const char* kUcd =
    "# AVS UCD\n"
    "9 3 2 0 0\n"
    "1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0 0 1\n6 1 0 1\n7 1 1 1\n8 0 1 1\n9 0.5 0.5 1.5\n"
    "1 1 hex 1 2 3 4 5 6 7 8\n"
    "2 1 pyr 9 5 6 7 8\n"
    "3 2 tri 1 2 3\n"
    "2 1 1\n"
    "temperature, K\n"
    "pressure, Pa\n"
    "1 1 10\n2 2 20\n3 3 30\n4 4 40\n5 5 50\n6 6 60\n7 7 70\n8 8 80\n9 9 90\n";

TEST(UcdReader, CellsAndNodeData) {
    TempDir d;
    d.write("m.inp", kUcd);
    LoadReport rep;
    TetMesh m = readMesh(d / "m.inp", {}, &rep);
    EXPECT_EQ(rep.tetsRead, 8u);
    EXPECT_EQ(rep.cellsSkipped, 1u);
    EXPECT_NEAR(totalVolume(m), 1.0 + 1.0 / 6.0, 1e-12);
    EXPECT_EQ(buildTopology(m).componentCount, 1u);
    ASSERT_EQ(m.fields.size(), 2u);
    EXPECT_EQ(m.fields[0].name, "temperature");
    EXPECT_EQ(m.fields[1].name, "pressure");
    EXPECT_EQ(m.fields[1].values[8], 90.0);

    std::string bad = kUcd;
    bad.replace(bad.find("pyr 9 5"), 7, "pyr 9 0");
    d.write("b.inp", bad);
    expectInputError([&] { readMesh(d / "b.inp"); },
                     {"b.inp:13:", "cell 2: node id 0 is not among the nodes"});
    d.write("t.inp", std::string(kUcd).substr(0, 60));
    expectInputError([&] { readMesh(d / "t.inp"); },
                     {"t.inp:", "of the 9 nodes declared at line 2"});
}

TEST(RealData, SpxAvsUcd) {
    TETRAST_REQUIRE_DATA(f, "spx/spx.inp");
    LoadReport rep;
    TetMesh m = readMesh(f, {}, &rep);
    EXPECT_EQ(m.vertexCount(), 2896u);
    EXPECT_EQ(rep.tetsRead, 12936u);
    // Data notes: cell 1 is degenerate (nodes 1 1 2 21); of the rest 12,924 are negatively
    // oriented and 11 positive.
    EXPECT_EQ(rep.degenerateTetsRemoved, 1u);
    EXPECT_EQ(rep.invertedTetsFixed, 12924u);
    EXPECT_EQ(m.tetCount(), 12935u);
    EXPECT_EQ(m.fields[0].name, "density");
    const auto s = m.scalar();
    EXPECT_EQ(*std::min_element(s.begin(), s.end()), 0.2);
    EXPECT_EQ(*std::max_element(s.begin(), s.end()), 1.0);
    LoadOptions strict;
    strict.strict = true;
    expectInputError([&] { readMesh(f, strict); }, {"spx.inp: tet 0: has zero volume"});
}

}  // namespace
}  // namespace tetrast::tetra
