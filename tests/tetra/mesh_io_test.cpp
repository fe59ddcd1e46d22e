// Mesh readers and writers (tetra/mesh/mesh_io.h): TetGen and legacy VTK on fixtures written by
// the tests, conforming cell splits, located errors, and write → read round trips.
#include "tetra/mesh/mesh_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "core/error.h"
#include "io_fixture.h"
#include "tetra/mesh/structured.h"

namespace tetrast::tetra {
namespace {

using test::Bytes;
using test::expectInputError;
using test::TempDir;

double totalVolume(const TetMesh& m) {
    double v = 0;
    for (size_t t = 0; t < m.tetCount(); ++t) v += m.signedVolume(t);
    return v;
}

bool allPositive(const TetMesh& m) {
    for (size_t t = 0; t < m.tetCount(); ++t)
        if (!(m.signedVolume(t) > 0)) return false;
    return true;
}

// Two tets sharing face (1,2,3); node attribute = 10 * index.
const char* kNode1 =
    "# two tets\n"
    "5 3 1 1  # header\n"
    "1  0 0 0  10 0\n"
    "2  1 0 0  20 0\n"
    "3  0 1 0  30 1\n"
    "4  0 0 1  40 0\n"
    "\n"
    "5  1 1 1  50 1\n";
const char* kEle1 =
    "2 4 1\n"
    "1 1 2 3 4 7\n"
    "# comment between records\n"
    "2 2 4 3 5 7\n";

TEST(TetgenReader, OneBasedWithAttributesAndComments) {
    TempDir d;
    d.write("m.node", kNode1);
    d.write("m.ele", kEle1);
    for (const char* named : {"m.node", "m.ele"}) {
        LoadReport rep;
        TetMesh m = readMesh(d / named, {}, &rep);
        ASSERT_EQ(m.vertexCount(), 5u);
        ASSERT_EQ(m.tetCount(), 2u);
        EXPECT_EQ(rep.tetsRead, 2u);
        EXPECT_EQ(m.x[4], 1.0);
        EXPECT_EQ(m.z[3], 1.0);
        ASSERT_EQ(m.fields.size(), 1u);
        EXPECT_EQ(m.fields[0].name, "attribute_0");
        EXPECT_EQ(m.fields[0].values, (std::vector<double>{10, 20, 30, 40, 50}));
        EXPECT_EQ(m.tets[0], (Tet{0, 1, 2, 3}));
        // The file's second tet (2,4,3,5) is negatively oriented; it is reoriented.
        EXPECT_EQ(m.tets[1], (Tet{1, 3, 4, 2}));
        EXPECT_EQ(rep.invertedTetsFixed, 1u);
        EXPECT_TRUE(allPositive(m));
        EXPECT_EQ(buildTopology(m).boundary.size(), 6u);
    }
}

std::string crlf(const std::string& s) {
    std::string o;
    for (char ch : s) o += ch == '\n' ? std::string("\r\n") : std::string(1, ch);
    return o;
}

TEST(TetgenReader, WindowsLineEndings) {
    TempDir d;
    d.write("w.node", crlf(kNode1));
    d.write("w.ele", crlf(kEle1));
    LoadOptions opt;
    opt.field = "attribute_0";
    const TetMesh m = readMesh(d / "w.node", opt);
    EXPECT_EQ(m.tetCount(), 2u);
    EXPECT_EQ(m.fields[0].values[4], 50.0);
    d.write("w.ele", crlf("1 4 0\n0 1 2 3 x\n"));
    expectInputError([&] { readMesh(d / "w.node"); }, {"w.ele:2:", "expected vertex index"});
}

TEST(TetgenReader, ZeroBasedOptionalHeaderFields) {
    TempDir d;
    d.write("z.node", "4\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n");
    d.write("z.ele", "1\n0 0 1 2 3\n");
    TetMesh m = readMesh(d / "z.ele");
    EXPECT_EQ(m.tets[0], (Tet{0, 1, 2, 3}));
    EXPECT_FALSE(m.hasScalar());
}

TEST(TetgenReader, SecondOrderTetsKeepCorners) {
    TempDir d;
    d.write("q.node", "5 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n4 0.5 0 0\n");
    d.write("q.ele", "1 10 0\n0 0 1 2 3 4 4 4 4 4 4\n");
    TetMesh m = readMesh(d / "q.ele");
    ASSERT_EQ(m.tetCount(), 1u);
    EXPECT_EQ(m.tets[0], (Tet{0, 1, 2, 3}));
}

TEST(TetgenReader, LocatedErrors) {
    TempDir d;
    const std::string ele = "1 4 0\n0 0 1 2 3\n";
    auto load = [&](const std::string& node, const std::string& e) {
        d.write("e.node", node);
        d.write("e.ele", e);
        return [&d] { readMesh(d / "e.node"); };
    };
    // Truncated: header declares 5 points, 4 present.
    expectInputError(load("5 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n", ele),
                     {"e.node:6:", "4 of the 5 points declared at line 1"});
    // Non-numeric token, with the bad token and what was expected.
    expectInputError(load("4 3 0 0\n0 0 0 0\n1 1 abc 0\n2 0 1 0\n3 0 0 1\n", ele),
                     {"e.node:3:", "expected y coordinate (a number), found 'abc'"});
    // NaN coordinate.
    expectInputError(load("4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 nan 0\n3 0 0 1\n", ele),
                     {"e.node:4:", "y coordinate is 'nan', expected a finite number"});
    // Bad index in the .ele.
    const std::string node = "4 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n3 0 0 1\n";
    expectInputError(load(node, "1 4 0\n\n0 0 1 9 3\n"),
                     {"e.ele:3:", "vertex index 9 of tet 0 is out of range, expected 0..3"});
    // Wrong count in the .ele (declares 2 tets, has 1).
    expectInputError(load(node, "2 4 0\n0 0 1 2 3\n"),
                     {"e.ele:3:", "1 of the 2 tets declared at line 1"});
    // More records than declared.
    expectInputError(load(node, "1 4 0\n0 0 1 2 3\n1 0 1 2 3\n"),
                     {"e.ele:3:", "unexpected data '1' after the 1 tets declared at line 1"});
    // A point line with too many values.
    expectInputError(load("4 3 0 0\n0 0 0 0 5\n1 1 0 0\n2 0 1 0\n3 0 0 1\n", ele),
                     {"e.node:2:", "unexpected extra value '5' on the point line"});
    // Non-consecutive numbering and a bad dimension.
    expectInputError(load("4 3 0 0\n0 0 0 0\n2 1 0 0\n2 0 1 0\n3 0 0 1\n", ele),
                     {"e.node:3:", "point index 2, expected 1"});
    expectInputError(load("4 2 0 0\n", ele), {"e.node:1:", "dimension 2, expected 3"});
    // A missing partner file.
    std::filesystem::remove(d / "e.ele");
    expectInputError([&] { readMesh(d / "e.node"); }, {"e.node", "missing", "e.ele"});
}

// ---------------------------------------------------------------------------------------
// Legacy VTK.

std::string vtkHeader(const char* format = "ASCII") {
    return std::string("# vtk DataFile Version 3.0\ntest\n") + format + "\n";
}

// A 3x3x3-cell hex grid as VTK hexahedra whose point ids are a seeded random permutation,
// so the face diagonals chosen by the smallest-id rule vary from face to face.
std::string hexGridVtk(uint32_t seed, int cellsPerAxis) {
    const int n = cellsPerAxis + 1;
    std::vector<int> perm(static_cast<size_t>(n * n * n));
    std::iota(perm.begin(), perm.end(), 0);
    std::mt19937 rng(seed);
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<std::array<int, 3>> pos(perm.size());
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                pos[static_cast<size_t>(perm[static_cast<size_t>(i + n * (j + n * k))])] = {i, j,
                                                                                            k};
    std::string s = vtkHeader() + "DATASET UNSTRUCTURED_GRID\nPOINTS " +
                    std::to_string(pos.size()) + " float\n";
    for (const auto& p : pos) s += fmt::format("{} {} {}\n", p[0], p[1], p[2]);
    const int cells = cellsPerAxis * cellsPerAxis * cellsPerAxis;
    s += fmt::format("CELLS {} {}\n", cells, cells * 9);
    auto id = [&](int i, int j, int k) { return perm[static_cast<size_t>(i + n * (j + n * k))]; };
    for (int k = 0; k < cellsPerAxis; ++k)
        for (int j = 0; j < cellsPerAxis; ++j)
            for (int i = 0; i < cellsPerAxis; ++i)
                s += fmt::format("8 {} {} {} {} {} {} {} {}\n", id(i, j, k), id(i + 1, j, k),
                                 id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                                 id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1));
    s += fmt::format("CELL_TYPES {}\n", cells);
    for (int c = 0; c < cells; ++c) s += "12\n";
    return s;
}

TEST(VtkReader, HexahedraSplitConformingForAnyNumbering) {
    TempDir d;
    for (uint32_t seed : {1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u}) {
        SCOPED_TRACE("seed " + std::to_string(seed));
        d.write("h.vtk", hexGridVtk(seed, 3));
        LoadReport rep;
        TetMesh m = readMesh(d / "h.vtk", {}, &rep);
        EXPECT_EQ(rep.tetsRead, 27u * 6u);  // coned from the smallest-id corner: 6 per hex
        EXPECT_EQ(rep.degenerateTetsRemoved, 0u);
        EXPECT_EQ(rep.invertedTetsFixed, 0u);  // the splitter orients
        EXPECT_TRUE(allPositive(m));
        EXPECT_NEAR(totalVolume(m), 27.0, 1e-12);
        // Conforming: only the 54 outer quads (108 triangles) are boundary, one component,
        // and the cube is convex.
        const MeshTopology topo = buildTopology(m);
        EXPECT_EQ(topo.boundary.size(), 108u);
        EXPECT_EQ(topo.componentCount, 1u);
        EXPECT_TRUE(topo.convex);
    }
}

TEST(VtkReader, MixedCellsConformAndSkipSurfaces) {
    // A unit cube (hex) with a pyramid on top (apex 8), a wedge on its +x side and a tet on
    // its -x side, plus a triangle, a line and a vertex that must be skipped and counted.
    TempDir d;
    const std::string s = vtkHeader() +
                          "DATASET UNSTRUCTURED_GRID\nPOINTS 13 double\n"
                          "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                          "0.5 0.5 1.5\n"
                          "2 0 0\n2 0 1\n"   // 9, 10: the wedge's +x corners
                          "-1 0 0\n2 1 0\n"  // 11: the tet's apex; 12: unused
                          "CELLS 7 36\n"
                          "8 0 1 2 3 4 5 6 7\n"
                          "5 4 5 6 7 8\n"
                          "6 1 9 2 5 10 6\n"
                          "4 0 3 7 11\n"
                          "3 0 1 2\n"
                          "2 0 1\n"
                          "1 0\n"
                          "CELL_TYPES 7\n12\n14\n13\n10\n5\n3\n1\n";
    d.write("mix.vtk", s);
    LoadReport rep;
    TetMesh m = readMesh(d / "mix.vtk", {}, &rep);
    EXPECT_EQ(rep.cellsSkipped, 3u);
    EXPECT_EQ(rep.tetsRead, 6u + 2u + 3u + 1u);
    EXPECT_TRUE(allPositive(m));
    // hex 1 + pyramid (unit base, height 1/2) 1/6 + wedge 1/2 + tet 1/6. The wedge shares
    // the hex's x = 1 face, the tet half of its x = 0 face, the pyramid its top face.
    EXPECT_NEAR(totalVolume(m), 1.0 + 1.0 / 6.0 + 0.5 + 1.0 / 6.0, 1e-12);
    const MeshTopology topo = buildTopology(m);
    EXPECT_EQ(topo.componentCount, 1u);  // every shared face matched, so one component
}

TEST(VtkReader, AsciiScalarsFieldsAndVectors) {
    TempDir d;
    const std::string s = vtkHeader() +
                          "DATASET UNSTRUCTURED_GRID\n"
                          "FIELD FieldData 1\nTIME 1 1 double\n2.5\n"
                          "POINTS 4 float\n0 0 0 1 0 0\n0 1 0 0 0 1\n"
                          "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n"
                          "CELL_DATA 1\nSCALARS cellid int\nLOOKUP_TABLE default\n7\n"
                          "POINT_DATA 4\n"
                          "VECTORS vel float\n3 4 0 0 0 0 1 0 0 0 0 2\n"
                          "SCALARS temp%20C float 1\nLOOKUP_TABLE default\n1 2 3 4.5\n"
                          "SCALARS two double 2\n1 10 2 20 3 30 4 40\n"
                          "FIELD FieldData 2\nrho 1 4 double\n.5 .25 .125 +1e-1\n"
                          "ids 1 4 vtkIdType\n0 1 2 3\n"
                          "NORMALS n float\n0 0 1 0 0 1 0 0 1 0 0 1\n";
    d.write("a.vtk", s);
    TetMesh m = readMesh(d / "a.vtk");
    std::vector<std::string> names;
    for (const auto& f : m.fields) names.push_back(f.name);
    EXPECT_EQ(names, (std::vector<std::string>{"vel_magnitude", "temp C", "two_0", "two_1", "rho",
                                               "ids"}));
    EXPECT_EQ(m.activeField, 1);  // the first SCALARS, as in VTK
    EXPECT_EQ(m.fields[1].values, (std::vector<double>{1, 2, 3, 4.5}));
    EXPECT_EQ(m.fields[0].values, (std::vector<double>{5, 0, 1, 2}));
    EXPECT_EQ(m.fields[3].values, (std::vector<double>{10, 20, 30, 40}));
    EXPECT_EQ(m.fields[4].values, (std::vector<double>{0.5, 0.25, 0.125, 0.1}));
    LoadOptions opt;
    opt.field = "rho";
    EXPECT_EQ(readMesh(d / "a.vtk", opt).activeField, 4);
    opt.field = "nope";
    expectInputError([&] { readMesh(d / "a.vtk", opt); },
                     {"a.vtk", "no scalar field named 'nope'", "temp C"});
}

TEST(VtkReader, WindowsLineEndingsAsciiAndBinary) {
    TempDir d;
    d.write("w.vtk", crlf(vtkHeader() +
                          "DATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n0 0 0 1 0 0\n0 1 0 0 0 1\n"
                          "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\nPOINT_DATA 4\n"
                          "SCALARS s float\nLOOKUP_TABLE default\n1 2 3 4\n"));
    EXPECT_EQ(readMesh(d / "w.vtk").fields[0].values[3], 4.0);
    Bytes b(true);
    b.text(crlf(vtkHeader("BINARY") + "DATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\n"
                                      "SPACING 1 1 1\nORIGIN 0 0 0\nPOINT_DATA 8\n"
                                      "SCALARS s short\nLOOKUP_TABLE default\n"));
    for (int16_t v = 0; v < 8; ++v) b.put<int16_t>(static_cast<int16_t>(-v));
    d.write("wb.vtk", b.str() + "\r\n");
    EXPECT_EQ(readMesh(d / "wb.vtk").fields[0].values[7], -7.0);
}

TEST(VtkReader, Version51OffsetsConnectivity) {
    TempDir d;
    const std::string s = vtkHeader() +
                          "DATASET UNSTRUCTURED_GRID\nPOINTS 5 float\n"
                          "0 0 0 1 0 0 0 1 0 0 0 1 1 1 1\n"
                          "CELLS 4 9\nOFFSETS vtktypeint64\n0 4 7 9\n"
                          "CONNECTIVITY vtktypeint64\n0 1 2 3 1 2 3 0 4\n"
                          "CELL_TYPES 3\n10\n5\n3\n";
    d.write("v5.vtk", s);
    LoadReport rep;
    TetMesh m = readMesh(d / "v5.vtk", {}, &rep);
    EXPECT_EQ(m.tetCount(), 1u);
    EXPECT_EQ(rep.cellsSkipped, 2u);
}

// Binary STRUCTURED_POINTS (big-endian, unsigned_char) and STRUCTURED_GRID (float).
TEST(VtkReader, BinaryStructured) {
    TempDir d;
    Bytes sp(true);
    sp.text(vtkHeader("BINARY") +
            "DATASET STRUCTURED_POINTS\nDIMENSIONS 3 2 2\nASPECT_RATIO 0.5 1 2\n"
            "ORIGIN 1 0 0\nPOINT_DATA 12\nSCALARS s unsigned_char\nLOOKUP_TABLE default\n");
    for (int i = 0; i < 12; ++i) sp.put<uint8_t>(static_cast<uint8_t>(i == 5 ? '\n' : 200 + i));
    sp.text("\n");
    d.write("sp.vtk", sp.str());
    for (int split : {5, 6}) {
        LoadOptions opt;
        opt.split = split;
        LoadReport rep;
        TetMesh m = readMesh(d / "sp.vtk", opt, &rep);
        EXPECT_EQ(rep.tetsRead, 2u * static_cast<size_t>(split));
        EXPECT_EQ(m.vertexCount(), 12u);
        EXPECT_EQ(m.x[2], 2.0);  // origin 1 + 2 * 0.5
        EXPECT_EQ(m.z[11], 2.0);
        EXPECT_EQ(m.fields[0].values[4], 204.0);
        EXPECT_EQ(m.fields[0].values[5], 10.0);  // a '\n' byte inside the payload is data
        EXPECT_NEAR(totalVolume(m), 0.5 * 2 * 1 * 2, 1e-12);
    }

    Bytes sg(true);
    sg.text(vtkHeader("BINARY") + "DATASET STRUCTURED_GRID\nDIMENSIONS 2 2 2\nPOINTS 8 float\n");
    for (int p = 0; p < 8; ++p) {
        sg.put<float>(static_cast<float>(p & 1));
        sg.put<float>(static_cast<float>((p >> 1) & 1));
        sg.put<float>(static_cast<float>((p >> 2) & 1) * 3.0f);
    }
    sg.text("\nPOINT_DATA 8\nSCALARS d double 1\nLOOKUP_TABLE default\n");
    for (int p = 0; p < 8; ++p) sg.put<double>(p * 0.25);
    sg.text("\nFIELD FieldData 1\nq 1 8 int\n");
    for (int p = 0; p < 8; ++p) sg.put<int32_t>(-p);
    sg.text("\n");
    d.write("sg.vtk", sg.str());
    TetMesh m = readMesh(d / "sg.vtk");
    EXPECT_NEAR(totalVolume(m), 3.0, 1e-12);
    EXPECT_EQ(m.fields[0].values[7], 1.75);
    EXPECT_EQ(m.fields[1].name, "q");
    EXPECT_EQ(m.fields[1].values[3], -3.0);

    // Short payload: the scalars stop 10 bytes early.
    const std::string cut = sg.str().substr(0, sg.str().find("\nFIELD") - 10);
    d.write("short.vtk", cut);
    const size_t at = sg.str().find("LOOKUP_TABLE default\n") + 21;
    expectInputError(
        [&] { readMesh(d / "short.vtk"); },
        {"short.vtk: offset " + std::to_string(at),
         fmt::format("expected 64 bytes of scalars d at offset {}, file has {}", at, cut.size())});
    // A NaN in binary coordinates names the byte offset.
    std::string bad = sg.str();
    const size_t p0 = bad.find("float\n") + 6 + 12 * 3 + 4;  // point 3, y
    Bytes nan(true);
    nan.put<float>(std::numeric_limits<float>::quiet_NaN());
    bad.replace(p0, 4, nan.str());
    d.write("nan.vtk", bad);
    expectInputError([&] { readMesh(d / "nan.vtk"); }, {"nan.vtk: offset " + std::to_string(p0),
                                                        "value 11 of 24 of point "
                                                        "coordinates is nan"});
}

TEST(VtkReader, BinaryUnstructured) {
    TempDir d;
    Bytes b(true);
    b.text(vtkHeader("BINARY") + "DATASET UNSTRUCTURED_GRID\nPOINTS 5 double\n");
    const double p[5][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    for (const auto& q : p)
        for (double c : q) b.put<double>(c);
    b.text("\nCELLS 3 12\n");
    for (int32_t v : {4, 0, 1, 2, 3, 4, 1, 3, 2, 4, 1, 0}) b.put<int32_t>(v);
    b.text("\nCELL_TYPES 3\n");
    for (int32_t v : {10, 10, 1}) b.put<int32_t>(v);
    b.text("\n");
    d.write("u.vtk", b.str());
    LoadReport rep;
    TetMesh m = readMesh(d / "u.vtk", {}, &rep);
    EXPECT_EQ(m.tetCount(), 2u);
    EXPECT_EQ(rep.cellsSkipped, 1u);
    EXPECT_EQ(rep.invertedTetsFixed, 1u);
    // A bad index in binary cells names the cell's byte offset.
    std::string bad = b.str();
    const size_t cells = bad.find("CELLS 3 12\n") + 11;
    Bytes nine(true);
    nine.put<int32_t>(9);
    bad.replace(cells + 4 * 7, 4, nine.str());
    d.write("bad.vtk", bad);
    expectInputError([&] { readMesh(d / "bad.vtk"); },
                     {"bad.vtk: offset " + std::to_string(cells + 20),
                      "cell 1: point index 9 is out of range, expected 0..4"});
}

TEST(VtkReader, LocatedAsciiErrors) {
    TempDir d;
    const std::string head = vtkHeader() + "DATASET UNSTRUCTURED_GRID\n";
    const std::string pts = "POINTS 4 float\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
    const std::string cells = "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n10\n";
    auto run = [&](const std::string& body) {
        d.write("e.vtk", head + body);
        return [&d] { readMesh(d / "e.vtk"); };
    };
    // Wrong count: POINTS declares 5, the 5th point's place holds the next keyword.
    expectInputError(run("POINTS 5 float\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n" + cells),
                     {"e.vtk:10:",
                      "expected value 13 of 15 of point coordinates (a number), "
                      "found 'CELLS'"});
    // Truncated file.
    expectInputError(run("POINTS 4 float\n0 0 0\n1 0 0\n0 1"),
                     {"e.vtk:8:", "unexpected end of file: 8 of 12 values"});
    // NaN coordinate and a non-numeric token.
    expectInputError(run("POINTS 4 float\n0 0 0\n1 NaN 0\n0 1 0\n0 0 1\n" + cells),
                     {"e.vtk:7:", "value 5 of 12 of point coordinates is 'NaN'"});
    expectInputError(run("POINTS 4 float\n0 0 0\n1 0x 0\n0 1 0\n0 0 1\n" + cells),
                     {"e.vtk:7:", "found '0x'"});
    // Bad index, with the cell's line.
    expectInputError(run(pts + "CELLS 1 5\n4 0 1 2 4\nCELL_TYPES 1\n10\n"),
                     {"e.vtk:11:", "cell 0: point index 4 is out of range, expected 0..3"});
    // Counts that disagree.
    expectInputError(run(pts + "CELLS 1 6\n4 0 1 2 3\nCELL_TYPES 1\n10\n"),
                     {"e.vtk:10:", "cell list size 6 does not match"});
    expectInputError(run(pts + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 2\n10 10\n"),
                     {"e.vtk:12:", "CELL_TYPES 2, expected 1"});
    expectInputError(run(pts + cells + "POINT_DATA 3\n"),
                     {"e.vtk:14:", "POINT_DATA 3, expected 4"});
    expectInputError(run(pts + cells + "POINT_DATA 4\nSCALARS s float\n1 2 3\n"),
                     {"e.vtk:", "unexpected end of file: 3 of 4 values of scalars s"});
    expectInputError(run(pts + "CELLS 1 4\n3 0 1 2\nCELL_TYPES 1\n10\n"),
                     {"e.vtk:11:", "cell 0 (VTK_TETRA) has 3 points, expected 4"});
    expectInputError(run(pts + cells + "BOGUS 1\n"), {"e.vtk:14:", "unexpected keyword 'BOGUS'"});
    expectInputError(run(pts + cells +
                         "POINT_DATA 4\nSCALARS s float\nLOOKUP_TABLE default\n"
                         "1 2 3 4\nCOLOUR x\n"),
                     {"e.vtk:18:", "unknown POINT_DATA attribute 'COLOUR'"});
    expectInputError(run("POINTS 4 flaot\n"), {"e.vtk:5:", "unknown data type 'flaot'"});
    d.write("e.vtk", "not vtk\n");
    expectInputError([&] { readMesh(d / "e.vtk"); }, {"e.vtk:1:", "not a legacy VTK file"});
    // Quadratic and polyhedral cells are unsupported, not dropped.
    d.write("e.vtk", head + pts + "CELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n24\n");
    EXPECT_THROW(readMesh(d / "e.vtk"), UnsupportedError);
}

// ---------------------------------------------------------------------------------------
// Writers: round trips are exact (shortest round-trip decimal output).

TetMesh sampleMesh() {
    TetMesh m = makeGrid({3, 2, 2}, {-1.1, 0.3, 1.0 / 3.0}, {2.7, 1e-3, 5e5}, 5);
    std::vector<double> a(m.vertexCount()), b(m.vertexCount());
    for (size_t i = 0; i < a.size(); ++i) {
        a[i] = std::sqrt(static_cast<double>(i)) - 0.1;
        b[i] = -1e-300 * static_cast<double>(i) + 1.0 / 7.0;
    }
    m.fields.push_back({"density", a});
    m.fields.push_back({"two words%", b});
    return m;
}

void expectSameMesh(const TetMesh& a, const TetMesh& b) {
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.z, b.z);
    EXPECT_EQ(a.tets, b.tets);
    ASSERT_EQ(a.fields.size(), b.fields.size());
    for (size_t f = 0; f < a.fields.size(); ++f) {
        EXPECT_EQ(a.fields[f].name, b.fields[f].name);
        EXPECT_EQ(a.fields[f].values, b.fields[f].values);
    }
}

TEST(MeshWriter, RoundTripsExactly) {
    TempDir d;
    const TetMesh m = sampleMesh();
    for (const char* name : {"r.vtk", "r.node", "s.ele"}) {
        SCOPED_TRACE(name);
        writeMesh(d / name, m);
        LoadReport rep;
        const TetMesh back = readMesh(d / name, {}, &rep);
        expectSameMesh(m, back);
        EXPECT_EQ(rep.invertedTetsFixed + rep.degenerateTetsRemoved + rep.duplicateVerticesMerged,
                  0u);
    }
    // And a second generation is byte-identical.
    writeMesh(d / "r2.vtk", readMesh(d / "r.vtk"));
    EXPECT_EQ(test::readBytes(d / "r.vtk"), test::readBytes(d / "r2.vtk"));
    expectInputError([&] { writeMesh(d / "x.obj", m); }, {"x.obj", "cannot write mesh format"});
    expectInputError([&] { writeMesh(d / "nodir" / "x.vtk", m); }, {"cannot write file"});
}

TEST(MeshReader, DispatchErrors) {
    TempDir d;
    expectInputError([&] { readMesh(d / "none.vtk"); }, {"none.vtk", "no such file"});
    d.write("a.xyz", "x");
    expectInputError([&] { readMesh(d / "a.xyz"); }, {"a.xyz", "PLOT3D needs the XYZ and Q pair"});
    d.write("a.stl", "x");
    expectInputError([&] { readMesh(d / "a.stl"); }, {"a.stl", "unknown mesh format '.stl'"});
    d.write("a.vtu", "x");
    expectInputError([&] { readMesh(d / "a.vtu"); }, {"a.vtu:1:", "not a VTK XML file"});
    LoadOptions opt;
    opt.split = 4;
    d.write("b.vtk", "x");
    expectInputError([&] { readMesh(d / "b.vtk", opt); }, {"split must be 5 or 6"});
}

}  // namespace
}  // namespace tetrast::tetra
