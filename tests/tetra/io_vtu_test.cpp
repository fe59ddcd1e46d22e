// VTK XML .vtu reader on fixtures written by the test: ascii, inline base64 and appended
// raw data, both byte orders and header types, and located errors.
#include <gtest/gtest.h>

#include "io_fixture.h"
#include "tetra/mesh/mesh_io.h"

namespace tetrast::tetra {
namespace {

using test::Bytes;
using test::expectInputError;
using test::TempDir;

std::string base64(const std::string& in) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    size_t i = 0;
    for (; i + 2 < in.size(); i += 3) {
        const uint32_t v = (static_cast<uint32_t>(static_cast<unsigned char>(in[i])) << 16) |
                           (static_cast<uint32_t>(static_cast<unsigned char>(in[i + 1])) << 8) |
                           static_cast<unsigned char>(in[i + 2]);
        for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63u];
    }
    if (i < in.size()) {
        uint32_t v = static_cast<uint32_t>(static_cast<unsigned char>(in[i])) << 16;
        if (i + 1 < in.size())
            v |= static_cast<uint32_t>(static_cast<unsigned char>(in[i + 1])) << 8;
        out += k[(v >> 18) & 63u];
        out += k[(v >> 12) & 63u];
        out += i + 1 < in.size() ? k[(v >> 6) & 63u] : '=';
        out += '=';
    }
    return out;
}

// A unit cube (hexahedron) plus a tet on its x = 0 face and a skipped triangle.
const double kPts[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1,  0, 0, 0,
                       1, 1, 0, 1, 1, 1, 1, 0, 1, 1, -1, 0, 0};
const int kConn[] = {0, 1, 2, 3, 4, 5, 6, 7, 0, 3, 7, 8, 0, 1, 2};
const int kOffsets[] = {8, 12, 15};
const int kTypes[] = {12, 10, 5};

std::string asciiVtu() {
    std::string s =
        "<?xml version=\"1.0\"?>\n<!-- a comment -->\n"
        "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
        "<UnstructuredGrid>\n<Piece NumberOfPoints=\"9\" NumberOfCells=\"3\">\n"
        "<PointData Scalars=\"s\">\n<DataArray type=\"Float32\" Name=\"s\" format=\"ascii\">\n"
        "0 1 2 3 4 5 6 7 8.5\n</DataArray>\n"
        "<DataArray type=\"Float64\" Name=\"v\" NumberOfComponents=\"2\" format=\"ascii\">\n";
    for (int i = 0; i < 9; ++i) s += fmt::format("{} {} ", i, -i);
    s += "\n</DataArray>\n</PointData>\n<CellData>\n<DataArray type=\"Int32\" Name=\"c\" "
         "format=\"ascii\">1 2 3</DataArray>\n</CellData>\n<Points>\n<DataArray "
         "type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (double p : kPts) s += fmt::format("{} ", p);
    s += "\n</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" "
         "format=\"ascii\">\n";
    for (int v : kConn) s += fmt::format("{} ", v);
    s += "\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">8 12 "
         "15</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">12 10 "
         "5</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
    return s;
}

void expectCubeAndTet(const TetMesh& m, const LoadReport& rep) {
    EXPECT_EQ(m.vertexCount(), 9u);
    EXPECT_EQ(rep.tetsRead, 7u);
    EXPECT_EQ(rep.cellsSkipped, 1u);
    double v = 0;
    for (size_t t = 0; t < m.tetCount(); ++t) v += m.signedVolume(t);
    EXPECT_NEAR(v, 1.0 + 1.0 / 6.0, 1e-12);
    EXPECT_EQ(buildTopology(m).componentCount, 1u);  // the tet matches the hex's face split
}

TEST(VtuReader, Ascii) {
    TempDir d;
    d.write("a.vtu", asciiVtu());
    LoadReport rep;
    const TetMesh m = readMesh(d / "a.vtu", {}, &rep);
    expectCubeAndTet(m, rep);
    ASSERT_EQ(m.fields.size(), 3u);
    EXPECT_EQ(m.fields[0].name, "s");
    EXPECT_EQ(m.fields[0].values[8], 8.5);
    EXPECT_EQ(m.fields[2].name, "v_1");
    EXPECT_EQ(m.fields[2].values[4], -4.0);
}

// Base64 inline (little-endian, UInt32 header) and appended raw (big-endian, UInt64).
TEST(VtuReader, BinaryAndAppended) {
    TempDir d;
    for (bool appended : {false, true}) {
        SCOPED_TRACE(appended ? "appended" : "binary");
        const bool big = appended;
        std::string appendedBytes;
        auto array = [&](const std::string& attrs, const Bytes& payload) {
            Bytes block(big);
            if (appended)
                block.put<uint64_t>(payload.size());
            else
                block.put<uint32_t>(static_cast<uint32_t>(payload.size()));
            block.text(payload.str());
            if (!appended)
                return "<DataArray " + attrs + " format=\"binary\">" + base64(block.str()) +
                       "</DataArray>\n";
            const size_t off = appendedBytes.size();
            appendedBytes += block.str();
            return "<DataArray " + attrs + " format=\"appended\" offset=\"" + std::to_string(off) +
                   "\"/>\n";
        };
        Bytes pts(big), conn(big), offs(big), types(big), s(big);
        for (double p : kPts) pts.put<double>(p);
        for (int v : kConn) conn.put<int32_t>(v);
        for (int v : kOffsets) offs.put<int32_t>(v);
        for (int v : kTypes) types.put<uint8_t>(static_cast<uint8_t>(v));
        for (int i = 0; i < 9; ++i) s.put<uint16_t>(static_cast<uint16_t>(1000 + i));
        std::string x = std::string(
                            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" "
                            "byte_order=\"") +
                        (big ? "BigEndian\" header_type=\"UInt64\">\n" : "LittleEndian\">\n") +
                        "<UnstructuredGrid><Piece NumberOfPoints=\"9\" NumberOfCells=\"3\">\n"
                        "<PointData>" +
                        array("type=\"UInt16\" Name=\"s\"", s) + "</PointData><Points>" +
                        array("type=\"Float64\" NumberOfComponents=\"3\"", pts) +
                        "</Points><Cells>" + array("type=\"Int32\" Name=\"connectivity\"", conn) +
                        array("type=\"Int32\" Name=\"offsets\"", offs) +
                        array("type=\"UInt8\" Name=\"types\"", types) +
                        "</Cells></Piece></UnstructuredGrid>\n";
        if (appended)
            x += "<AppendedData encoding=\"raw\">\n_" + appendedBytes + "\n</AppendedData>\n";
        x += "</VTKFile>\n";
        d.write("b.vtu", x);
        LoadReport rep;
        const TetMesh m = readMesh(d / "b.vtu", {}, &rep);
        expectCubeAndTet(m, rep);
        EXPECT_EQ(m.fields[0].values[7], 1007.0);
        if (appended) {
            // Cut into the last array of the block (which one depends on the order the
            // operands above were evaluated in): the short payload names its offset.
            d.write("short.vtu", x.substr(0, x.find("</AppendedData>") - 3));
            expectInputError([&] { readMesh(d / "short.vtu"); },
                             {"short.vtu: offset", "bytes of DataArray",
                              "file has " + std::to_string(x.find("</AppendedData>") - 3)});
        }
    }
}

TEST(VtuReader, Errors) {
    TempDir d;
    std::string bad = asciiVtu();
    bad.replace(bad.find("8.5"), 3, "8.x");
    d.write("e.vtu", bad);
    expectInputError([&] { readMesh(d / "e.vtu"); },
                     {"e.vtu:8:", "expected value 9 of 9 of DataArray s (a number), found '8.x'"});
    bad = asciiVtu();
    bad.replace(bad.find("8 12 \n15") == std::string::npos ? bad.find("8 12 15") : 0, 7, "8 12 16");
    d.write("o.vtu", bad);
    expectInputError([&] { readMesh(d / "o.vtu"); }, {"o.vtu", "offset 16 is not in order"});
    bad = asciiVtu();
    bad.replace(bad.find("byte_order"), 10, "compressor=\"vtkZLibDataCompressor\" byte_order");
    d.write("z.vtu", bad);
    EXPECT_THROW(readMesh(d / "z.vtu"), UnsupportedError);
    bad = asciiVtu();
    bad.replace(bad.find("UnstructuredGrid"), 16, "ImageData");
    d.write("i.vtu", bad);
    EXPECT_THROW(readMesh(d / "i.vtu"), UnsupportedError);
}

}  // namespace
}  // namespace tetrast::tetra
