// Robustness of every reader against damaged input: each file is truncated at many lengths
// and has seeded random bytes overwritten. The only acceptable outcomes are a mesh or an
// InputError / UnsupportedError whose message names the file: never a crash, an internal
// check failure, or another exception.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "io_fixture.h"
#include "test_data.h"
#include "tetra/mesh/mesh_io.h"

namespace tetrast::tetra {
namespace {

using test::Bytes;
using test::TempDir;

// Reads `file` with `load` and classifies the outcome; fails the test on anything else.
// An InputError must name a file of the fixture's folder.
template <typename Load>
void expectCleanOutcome(const std::filesystem::path& file, Load load, const std::string& what) {
    try {
        load();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(file.parent_path().string()), std::string::npos)
            << what << ": message does not name the file: " << e.what();
    } catch (const UnsupportedError&) {
    } catch (const std::exception& e) {
        ADD_FAILURE() << what << ": unexpected exception: " << e.what();
    }
}

struct Sample {
    std::string name;
    std::string bytes;
};

std::vector<Sample> samples() {
    std::vector<Sample> s;
    s.push_back({"a.vtk",
                 "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n"
                 "POINTS 9 float\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1 .5 .5 1.5\n"
                 "CELLS 3 20\n8 0 1 2 3 4 5 6 7\n5 4 5 6 7 8\n4 0 1 2 3\nCELL_TYPES 3\n12 14 9\n"
                 "POINT_DATA 9\nSCALARS s float 1\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 8 9\n"
                 "VECTORS v float\n1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0\n"});
    {
        Bytes b(true);
        b.text(
            "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET STRUCTURED_GRID\n"
            "DIMENSIONS 2 2 3\nPOINTS 12 float\n");
        for (int p = 0; p < 12; ++p)
            b.put<float>(static_cast<float>(p & 1))
                .put<float>(static_cast<float>((p >> 1) & 1))
                .put<float>(static_cast<float>(p >> 2));
        b.text("\nPOINT_DATA 12\nSCALARS s unsigned_char\nLOOKUP_TABLE default\n");
        for (int p = 0; p < 12; ++p) b.put<uint8_t>(static_cast<uint8_t>(p));
        b.text("\nFIELD f 1\nq 1 12 double\n");
        for (int p = 0; p < 12; ++p) b.put<double>(p);
        b.text("\n");
        s.push_back({"b.vtk", b.str()});
    }
    {
        Bytes b(true);
        b.text(
            "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS 5 "
            "double\n");
        for (double c : {0., 0., 0., 1., 0., 0., 0., 1., 0., 0., 0., 1., 1., 1., 1.})
            b.put<double>(c);
        b.text("\nCELLS 2 10\n");
        for (int32_t v : {4, 0, 1, 2, 3, 4, 1, 2, 3, 4}) b.put<int32_t>(v);
        b.text("\nCELL_TYPES 2\n");
        for (int32_t v : {10, 10}) b.put<int32_t>(v);
        s.push_back({"u.vtk", b.str()});
    }
    s.push_back({"m.msh",
                 "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n5\n1 0 0 0\n2 1 0 0\n3 0 1 0\n"
                 "4 0 0 1\n5 1 1 1\n$EndNodes\n$Elements\n3\n1 4 2 0 1 1 2 3 4\n"
                 "2 4 0 2 3 4 5\n3 2 0 1 2 3\n$EndElements\n$NodeData\n1\n\"t\"\n1\n0\n3\n0\n1\n"
                 "5\n1 1\n2 2\n3 3\n4 4\n5 5\n$EndNodeData\n"});
    s.push_back({"m.inp",
                 "5 3 1 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0 0 1\n5 1 1 1\n1 1 tet 1 2 3 4\n"
                 "2 1 tet 2 3 4 5\n3 1 tri 1 2 3\n1 1\nt,\n1 1\n2 2\n3 3\n4 4\n5 5\n"});
    s.push_back({"m.vtu",
                 "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">\n"
                 "<UnstructuredGrid><Piece NumberOfPoints=\"5\" NumberOfCells=\"2\">\n"
                 "<PointData><DataArray type=\"Float32\" Name=\"s\">1 2 3 4 5</DataArray>"
                 "</PointData>\n<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\">"
                 "0 0 0 1 0 0 0 1 0 0 0 1 1 1 1</DataArray></Points>\n<Cells>"
                 "<DataArray type=\"Int32\" Name=\"connectivity\">0 1 2 3 1 2 3 4</DataArray>"
                 "<DataArray type=\"Int32\" Name=\"offsets\">4 8</DataArray>"
                 "<DataArray type=\"UInt8\" Name=\"types\">10 10</DataArray></Cells>\n"
                 "</Piece></UnstructuredGrid></VTKFile>\n"});
    return s;
}

TEST(ReaderRobustness, TruncatedAndCorruptedFilesFailCleanly) {
    TempDir d;
    std::mt19937 rng(20261213);
    for (const Sample& s : samples()) {
        SCOPED_TRACE(s.name);
        const auto f = d / s.name;
        // The intact file loads.
        d.write(s.name, s.bytes);
        EXPECT_NO_THROW(readMesh(f));
        // Every length near the start and end, and a stride through the middle.
        const size_t stride = std::max<size_t>(1, s.bytes.size() / 150);
        for (size_t len = 0; len < s.bytes.size();
             len += (len < 64 || len + 64 > s.bytes.size()) ? 1 : stride) {
            d.write(s.name, s.bytes.substr(0, len));
            expectCleanOutcome(
                f, [&] { readMesh(f); }, fmt::format("truncated to {}", len));
        }
        std::uniform_int_distribution<size_t> pos(0, s.bytes.size() - 1);
        std::uniform_int_distribution<int> byte(0, 255);
        const char interesting[] = {'0', '9', '-', '.', 'e', ' ', '\n', '\0', '\xff', '<'};
        for (int m = 0; m < 150; ++m) {
            std::string b = s.bytes;
            for (int k = 0; k < 1 + m % 3; ++k)
                b[pos(rng)] = m % 2 ? static_cast<char>(byte(rng))
                                    : interesting[static_cast<size_t>(byte(rng)) % 10];
            d.write(s.name, b);
            expectCleanOutcome(
                f, [&] { readMesh(f); }, fmt::format("mutation {}", m));
        }
    }
}

TEST(ReaderRobustness, TetgenAndPlot3dDamage) {
    TempDir d;
    const std::string node = "5 3 1 0\n0 0 0 0 1\n1 1 0 0 2\n2 0 1 0 3\n3 0 0 1 4\n4 1 1 1 5\n";
    const std::string ele = "2 4 0\n0 0 1 2 3\n1 1 2 3 4\n";
    std::mt19937 rng(7);
    for (int which = 0; which < 2; ++which) {
        const std::string& s = which ? ele : node;
        for (size_t len = 0; len < s.size(); ++len) {
            d.write("t.node", which ? node : s.substr(0, len));
            d.write("t.ele", which ? s.substr(0, len) : ele);
            expectCleanOutcome(
                d / "t.node", [&] { readMesh(d / "t.node"); }, "truncated");
        }
    }
    // PLOT3D: a 2x2x2 big-endian grid and Q, truncated and corrupted.
    Bytes x(true), q(true);
    x.put<int32_t>(2).put<int32_t>(2).put<int32_t>(2);
    q.put<int32_t>(2).put<int32_t>(2).put<int32_t>(2);
    for (int a = 0; a < 3; ++a)
        for (int p = 0; p < 8; ++p) x.put<float>(static_cast<float>((p >> a) & 1));
    for (float v : {2.95f, 0.f, 2.1e6f, 1.f}) q.put<float>(v);
    for (int k = 0; k < 5; ++k)
        for (int p = 0; p < 8; ++p) q.put<float>(static_cast<float>(1 + k + p));
    const auto xf = d.write("g.xyz", x.str()), qf = d.write("g.q", q.str());
    EXPECT_NO_THROW(readPlot3d(xf, qf, "pressure"));
    for (size_t len = 0; len < q.size(); ++len) {
        d.write("g.xyz", x.str().substr(0, std::min(len, x.size())));
        d.write("g.q", q.str().substr(0, len));
        expectCleanOutcome(
            xf, [&] { readPlot3d(xf, qf, "density"); }, "truncated");
    }
    std::uniform_int_distribution<size_t> pos(0, x.size() - 1);
    std::uniform_int_distribution<int> byte(0, 255);
    for (int m = 0; m < 300; ++m) {
        std::string b = x.str(), c = q.str();
        b[pos(rng)] = static_cast<char>(byte(rng));
        c[pos(rng)] = static_cast<char>(byte(rng));
        d.write("g.xyz", b);
        d.write("g.q", c);
        try {
            readPlot3d(xf, qf, "velocity_magnitude");
        } catch (const InputError&) {
        } catch (const UnsupportedError&) {
        } catch (const std::exception& e) {
            ADD_FAILURE() << "mutation " << m << ": " << e.what();
        }
    }
}

// Header counts far beyond what the file can hold are errors before anything is allocated.
TEST(ReaderRobustness, HugeCountsFailBeforeAllocating) {
    TempDir d;
    const std::string vtk = "# vtk DataFile Version 3.0\nt\nASCII\nDATASET UNSTRUCTURED_GRID\n";
    d.write("h.vtk", vtk + "POINTS 1000000000 float\n0 0 0\n");
    test::expectInputError([&] { readMesh(d / "h.vtk"); },
                           {"h.vtk:5:",
                            "3000000000 values of point coordinates declared, but "
                            "only 7 bytes of the file are left"});
    d.write("c.vtk", vtk + "POINTS 1 float\n0 0 0\nCELLS 2000000 900000000\n4 0 0 0 0\n");
    test::expectInputError([&] { readMesh(d / "c.vtk"); },
                           {"c.vtk:7:", "900000000 cell list values declared"});
    d.write("b.vtk",
            "# vtk DataFile Version 3.0\nt\nBINARY\nDATASET UNSTRUCTURED_GRID\n"
            "POINTS 1000000000 double\n");
    test::expectInputError([&] { readMesh(d / "b.vtk"); },
                           {"b.vtk: offset 87", "expected 24000000000 bytes of point coordinates"});
    d.write("t.node", "4000000000 3 0 0\n0 0 0 0\n");
    d.write("t.ele", "1 4 0\n0 0 1 2 3\n");
    test::expectInputError([&] { readMesh(d / "t.node"); },
                           {"t.node:1:", "4000000000 points declared"});
    d.write("g.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n100000000\n1 0 0 0\n");
    test::expectInputError([&] { readMesh(d / "g.msh"); },
                           {"g.msh:5:", "100000000 nodes declared"});
}

}  // namespace
}  // namespace tetrast::tetra
