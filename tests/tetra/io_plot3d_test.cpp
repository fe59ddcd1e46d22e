// PLOT3D and raw volume readers on fixtures written by the test in every layout the reader
// detects: byte order, Fortran record markers, float32/float64, IBLANK, a leading grid
// count, and zero padding after the data.
#include <gtest/gtest.h>

#include <cmath>

#include "io_fixture.h"
#include "tetra/mesh/mesh_io.h"

namespace tetrast::tetra {
namespace {

using test::Bytes;
using test::expectInputError;
using test::TempDir;

constexpr int kNi = 3, kNj = 2, kNk = 2, kN = kNi * kNj * kNk;

struct Layout {
    bool big, records, dbl, iblank, multi;
    size_t pad;
};

glm::dvec3 point(int p) {
    const int i = p % kNi, j = (p / kNi) % kNj, k = p / (kNi * kNj);
    return {0.5 * i + 0.125 * j, 0.25 * j, 2.0 * k + 0.0625 * i};
}

// Q = density, momentum (x, y, z), energy for point p.
std::array<double, 5> qOf(int p) { return {1.0 + 0.125 * p, 0.5 * p, -0.25, 1.5, 10.0 + p}; }

class Writer {
  public:
    explicit Writer(const Layout& l) : l_(l), b_(l.big) {}
    // One Fortran record (or the bare bytes without markers).
    template <typename Fn>
    void record(size_t len, Fn body) {
        if (l_.records) b_.put<int32_t>(static_cast<int32_t>(len));
        body(b_);
        if (l_.records) b_.put<int32_t>(static_cast<int32_t>(len));
    }
    void real(Bytes& b, double v) const {
        if (l_.dbl)
            b.put<double>(v);
        else
            b.put<float>(static_cast<float>(v));
    }
    void header() {
        if (l_.multi) record(4, [](Bytes& b) { b.put<int32_t>(1); });
        record(12, [](Bytes& b) { b.put<int32_t>(kNi).put<int32_t>(kNj).put<int32_t>(kNk); });
    }
    std::string finish() {
        std::string s = b_.str();
        s.append(l_.pad, '\0');
        return s;
    }
    size_t realSize() const { return l_.dbl ? 8 : 4; }

  private:
    Layout l_;
    Bytes b_;
};

std::string xyzFile(const Layout& l, int blankedPoint = -1) {
    Writer w(l);
    w.header();
    const size_t len = 3 * kN * w.realSize() + (l.iblank ? 4 * kN : 0);
    w.record(len, [&](Bytes& b) {
        for (int a = 0; a < 3; ++a)
            for (int p = 0; p < kN; ++p) w.real(b, point(p)[a]);
        if (l.iblank)
            for (int p = 0; p < kN; ++p) b.put<int32_t>(p == blankedPoint ? 0 : 1);
    });
    return w.finish();
}

std::string qFile(const Layout& l) {
    Writer w(l);
    w.header();
    w.record(4 * w.realSize(), [&](Bytes& b) {
        for (double v : {2.95, 0.0, 2.1e6, 1.3911}) w.real(b, v);
    });
    w.record(5 * kN * w.realSize(), [&](Bytes& b) {
        for (size_t k = 0; k < 5; ++k)
            for (int p = 0; p < kN; ++p) w.real(b, qOf(p)[k]);
    });
    return w.finish();
}

TEST(Plot3dReader, EveryLayout) {
    TempDir d;
    int cases = 0;
    for (bool big : {true, false})
        for (bool records : {false, true})
            for (bool dbl : {false, true})
                for (bool iblank : {false, true})
                    for (bool multi : {false, true})
                        for (size_t pad : {size_t{0}, size_t{484}}) {
                            if (records && pad) continue;  // padding is a plain-binary habit
                            const Layout l{big, records, dbl, iblank, multi, pad};
                            SCOPED_TRACE(
                                fmt::format("big {} records {} double {} iblank {} "
                                            "multi {} pad {}",
                                            big, records, dbl, iblank, multi, pad));
                            const auto x = d.write("g.xyz", xyzFile(l));
                            const auto q = d.write("g.q", qFile(l));
                            LoadReport rep;
                            const TetMesh m = readPlot3d(x, q, "pressure", {}, &rep);
                            ASSERT_EQ(m.vertexCount(), size_t{kN});
                            EXPECT_EQ(rep.tetsRead, 10u);
                            EXPECT_EQ(rep.cellsSkipped, 0u);
                            for (int p = 0; p < kN; ++p) {
                                // Every coordinate is a dyadic fraction: exact in float32.
                                EXPECT_EQ(m.position(static_cast<uint32_t>(p)), point(p));
                                const auto qq = qOf(p);
                                const double rho = qq[0];
                                const double m2 = qq[1] * qq[1] + qq[2] * qq[2] + qq[3] * qq[3];
                                const double pressure = 0.4 * (qq[4] - 0.5 * m2 / rho);
                                EXPECT_NEAR(m.scalar()[static_cast<size_t>(p)], pressure,
                                            1e-12 * std::abs(pressure) + 1e-12);
                            }
                            EXPECT_EQ(m.fields[0].name, "pressure");
                            ++cases;
                        }
    EXPECT_EQ(cases, 48);
}

TEST(Plot3dReader, FunctionsAndIblank) {
    TempDir d;
    const Layout l{true, false, false, true, false, 0};
    const auto x = d.write("g.xyz", xyzFile(l, /*blankedPoint=*/0));
    const auto q = d.write("g.q", qFile(l));
    LoadReport rep;
    const TetMesh m = readPlot3d(x, q, "velocity_magnitude", {}, &rep);
    // Point 0 is a corner of cell 0 only: that cell is dropped, cell 1 kept.
    EXPECT_EQ(rep.cellsSkipped, 1u);
    EXPECT_EQ(rep.tetsRead, 5u);
    for (uint32_t t = 0; t < m.tetCount(); ++t)
        for (uint32_t v : m.tets[t]) EXPECT_NE(v, 0u);
    const auto q5 = qOf(5);
    EXPECT_EQ(m.scalar()[5], std::sqrt(q5[1] * q5[1] + q5[2] * q5[2] + q5[3] * q5[3]) / q5[0]);
    for (const char* fn : {"density", "x_momentum", "y_momentum", "z_momentum", "energy"}) {
        const TetMesh f = readPlot3d(x, q, fn);
        const size_t k = std::string(fn) == "density"      ? 0
                         : std::string(fn) == "x_momentum" ? 1
                         : std::string(fn) == "y_momentum" ? 2
                         : std::string(fn) == "z_momentum" ? 3
                                                           : 4;
        EXPECT_EQ(f.scalar()[7], qOf(7)[k]) << fn;
    }
    LoadOptions opt;
    opt.field = "energy";  // used when the function argument is empty
    EXPECT_EQ(readPlot3d(x, q, "", opt).fields[0].name, "energy");
    expectInputError([&] { readPlot3d(x, q, "vorticity"); },
                     {"g.q", "unknown PLOT3D function 'vorticity'", "velocity_magnitude"});
}

TEST(Plot3dReader, Errors) {
    TempDir d;
    const Layout l{true, false, false, false, false, 0};
    const std::string xyz = xyzFile(l);
    const auto q = d.write("g.q", qFile(l));
    const auto cut = d.write("cut.xyz", xyz.substr(0, xyz.size() - 4));
    expectInputError([&] { readPlot3d(cut, q, "density"); },
                     {"cut.xyz", "3 x 2 x 2 if big-endian", "fits the file's 152 bytes"});
    const auto junk = d.write("junk.xyz", xyz + "JUNK");
    expectInputError([&] { readPlot3d(junk, q, "density"); }, {"junk.xyz", "no layout"});
    const auto x = d.write("g.xyz", xyz);
    const auto qcut = d.write("cut.q", qFile(l).substr(0, 40));
    expectInputError([&] { readPlot3d(x, qcut, "density"); },
                     {"cut.q", "not a PLOT3D Q file for the 3 x 2 x 2 grid of g.xyz"});
    // A NaN in Q names its byte offset: Q0 of point 2 at 12 + 16 + 2 * 4.
    std::string qb = qFile(l);
    Bytes nan(true);
    nan.put<float>(std::numeric_limits<float>::quiet_NaN());
    qb.replace(36, 4, nan.str());
    const auto qnan = d.write("nan.q", qb);
    expectInputError([&] { readPlot3d(x, qnan, "density"); },
                     {"nan.q: offset 36: Q0 of point 2 is nan"});
    LoadOptions opt;
    opt.split = 7;
    expectInputError([&] { readPlot3d(x, q, "density", opt); }, {"split must be 5 or 6"});
}

TEST(RawReader, TypesByteOrderAndSpacing) {
    TempDir d;
    Bytes be(true);
    for (int p = 0; p < kN; ++p) be.put<uint16_t>(static_cast<uint16_t>(1000 * p + 7));
    const auto f = d.write("v.raw", be.str());
    RawVolume vol;
    vol.dims = {kNi, kNj, kNk};
    vol.type = parseRawType("uint16");
    vol.bigEndian = true;
    vol.spacing = {0.5, 2, 3};
    vol.origin = {-1, 0, 1};
    LoadReport rep;
    const TetMesh m = readRaw(f, vol, {}, &rep);
    EXPECT_EQ(rep.tetsRead, 10u);
    EXPECT_EQ(m.scalar()[11], 11007.0);
    EXPECT_EQ(m.position(11), glm::dvec3(0.0, 2.0, 4.0));
    EXPECT_EQ(m.fields[0].name, "scalars");

    Bytes le(false);
    for (int p = 0; p < kN; ++p) le.put<float>(-0.5f * static_cast<float>(p));
    const auto g = d.write("f.raw", le.str());
    vol.type = parseRawType("float32");
    vol.bigEndian = false;
    EXPECT_EQ(readRaw(g, vol).scalar()[3], -1.5);

    vol.type = RawType::Uint16;
    expectInputError([&] { readRaw(g, vol); },
                     {"f.raw", "expected 24 bytes (3 x 2 x 2 uint16), file has 48"});
    vol.dims = {1, 2, 2};
    expectInputError([&] { readRaw(g, vol); }, {"f.raw", "at least 2 points per axis"});
    vol.dims = {kNi, kNj, kNk};
    vol.spacing = {1, 0, 1};
    expectInputError([&] { readRaw(f, vol); }, {"v.raw", "nonzero spacing"});
    expectInputError([&] { parseRawType("uint12"); }, {"unknown raw volume type 'uint12'"});
    EXPECT_EQ(parseRawType("Float64"), RawType::Float64);
    EXPECT_EQ(parseRawType("int8"), RawType::Int8);
}

}  // namespace
}  // namespace tetrast::tetra
