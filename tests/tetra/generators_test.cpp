// Generators (grids with analytic fields, TetGen shapes) and the surface readers.
#include "tetra/mesh/generators.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/geometric.hpp>
#include <map>
#include <numbers>
#include <string>

#include "core/error.h"
#include "tetra/mesh/surface_io.h"

namespace tetrast::tetra {
namespace {

namespace fs = std::filesystem;

double meshVolume(const TetMesh& m) {
    double v = 0.0;
    for (size_t t = 0; t < m.tetCount(); ++t) v += m.signedVolume(t);
    return v;
}

// Every boundary edge shared by exactly two boundary faces.
bool boundaryClosed(const TetMesh& m, const MeshTopology& topo) {
    std::map<std::pair<uint32_t, uint32_t>, int> edges;
    for (const BoundaryFace& f : topo.boundary) {
        const auto v = boundaryFaceVertices(m, f);
        for (size_t k = 0; k < 3; ++k) {
            const auto e = std::minmax(v[k], v[(k + 1) % 3]);
            ++edges[{e.first, e.second}];
        }
    }
    for (const auto& [e, n] : edges)
        if (n != 2) return false;
    return !edges.empty();
}

void expectAllPositive(const TetMesh& m) {
    for (size_t t = 0; t < m.tetCount(); ++t) ASSERT_GT(m.signedVolume(t), 0.0) << "tet " << t;
}

std::string errorOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

fs::path tempFile(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / "tetrast_generators_test";
    fs::create_directories(dir);
    return dir / name;
}

void writeText(const fs::path& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

// --- grids ---------------------------------------------------------------------------

TEST(Generators, GridCountsAndLinearField) {
    AnalyticField f;
    f.kind = AnalyticField::Kind::Linear;
    f.gradient = {1.0, 2.0, -3.0};
    f.offset = 0.5;
    LoadReport rep;
    const TetMesh m = generateGrid({5, 4, 3}, {-1, -1, -1}, {1, 1, 1}, 5, f, "lin", &rep);
    EXPECT_EQ(m.vertexCount(), 60u);
    EXPECT_EQ(m.tetCount(), 4u * 3u * 2u * 5u);
    EXPECT_EQ(rep.tetsRead, m.tetCount());
    EXPECT_EQ(rep.degenerateTetsRemoved, 0u);
    EXPECT_EQ(rep.invertedTetsFixed, 0u);
    EXPECT_EQ(rep.duplicateVerticesMerged, 0u);
    EXPECT_NEAR(meshVolume(m), 8.0, 1e-12);
    expectAllPositive(m);
    ASSERT_TRUE(m.hasScalar());
    EXPECT_EQ(m.fields[static_cast<size_t>(m.activeField)].name, "lin");
    for (uint32_t v = 0; v < m.vertexCount(); ++v) {
        const glm::dvec3 p = m.position(v);
        EXPECT_DOUBLE_EQ(m.scalar()[v], p.x + 2.0 * p.y - 3.0 * p.z + 0.5);
    }
    const MeshTopology topo = buildTopology(m);
    EXPECT_TRUE(topo.convex);
    EXPECT_EQ(topo.componentCount, 1u);
    // 2 triangles per boundary quad: 2·(4·3 + 4·2 + 3·2)·2.
    EXPECT_EQ(topo.boundary.size(), 2u * 2u * (4u * 3u + 4u * 2u + 3u * 2u));
}

TEST(Generators, GridSplit6) {
    const TetMesh m = generateGrid({3, 3, 3}, {0, 0, 0}, {2, 2, 2}, 6, AnalyticField{});
    EXPECT_EQ(m.tetCount(), 8u * 6u);
    EXPECT_NEAR(meshVolume(m), 8.0, 1e-12);
    EXPECT_TRUE(buildTopology(m).convex);
}

TEST(Generators, GridRejectsBadInput) {
    EXPECT_NE(errorOf([] {
                  generateGrid({3, 3, 3}, {0, 0, 0}, {0, 1, 1}, 5, AnalyticField{});
              }).find("min < max"),
              std::string::npos);
    EXPECT_NE(errorOf([] {
                  generateGrid({3, 3, 3}, {0, 0, 0}, {1, 1, 1}, 4, AnalyticField{});
              }).find("split must be 5 or 6"),
              std::string::npos);
}

TEST(Fields, ClosedForms) {
    AnalyticField s;
    s.kind = AnalyticField::Kind::Sphere;
    s.center = {1, 0, 0};
    EXPECT_DOUBLE_EQ(s({4, 4, 0}), 5.0);
    AnalyticField g;
    g.kind = AnalyticField::Kind::Gaussians;
    g.gaussians = {{{0, 0, 0}, 0.5, 2.0}};
    EXPECT_DOUBLE_EQ(g({0, 0, 0}), 2.0);
    EXPECT_DOUBLE_EQ(g({0.5, 0, 0}), 2.0 * std::exp(-0.5));
    AnalyticField o;
    o.kind = AnalyticField::Kind::Orbital;
    // Peak 1 on the z axis at r = 6 Bohr radii (6/8 world units at the default scale).
    EXPECT_NEAR(o({0, 0, 0.75}), 1.0, 1e-15);
    EXPECT_NEAR(o({0, 0, -0.75}), 1.0, 1e-15);
    EXPECT_LT(o({0, 0, 0.7}), 1.0);
    EXPECT_LT(o({0, 0, 0.8}), 1.0);
    // The nodal cone 3cos²θ = 1.
    const double th = std::acos(1.0 / std::sqrt(3.0));
    EXPECT_NEAR(o({0.75 * std::sin(th), 0, 0.75 * std::cos(th)}), 0.0, 1e-15);
}

// --- built-in shapes -----------------------------------------------------------------

TEST(Generators, TorusVolume) {
    TorusParams p;
    p.majorRadius = 1.0;
    p.minorRadius = 0.4;
    p.segmentsMajor = 48;
    p.segmentsMinor = 24;
    const SurfaceMesh s = makeTorusSurface(p);
    checkClosedSurface(s, "torus");
    const double exact = 2.0 * std::numbers::pi * std::numbers::pi * 1.0 * 0.4 * 0.4;
    const double poly = enclosedVolume(s);
    // The inscribed polyhedron loses ~ (π/n)²/3 per direction: well under 1.5 %.
    EXPECT_LT(poly, exact);
    EXPECT_GT(poly, exact * 0.985);
    LoadReport rep;
    const TetMesh m = tetrahedralize(s, "pq1.4a0.005", "torus", {}, &rep);
    expectAllPositive(m);
    // TetGen adds Steiner points on the planar facets only: the volume is the polyhedron's.
    EXPECT_NEAR(meshVolume(m), poly, 1e-9 * poly);
    for (size_t t = 0; t < m.tetCount(); ++t) EXPECT_LE(m.signedVolume(t), 0.005 * (1 + 1e-9));
    const MeshTopology topo = buildTopology(m);
    EXPECT_EQ(topo.componentCount, 1u);
    EXPECT_FALSE(topo.convex);
    EXPECT_TRUE(boundaryClosed(m, topo));
}

TEST(Generators, HollowSphereHasTwoShells) {
    HollowSphereParams p;
    p.subdivisions = 2;
    const SurfaceMesh s = makeHollowSphereSurface(p);
    checkClosedSurface(s, "hollow_sphere");
    const double poly = enclosedVolume(s);  // outer minus inner (inner shell faces inward)
    const double exact = 4.0 / 3.0 * std::numbers::pi * (1.0 - 0.125);
    EXPECT_GT(poly, 0.9 * exact);
    EXPECT_LT(poly, exact);
    const TetMesh m = tetrahedralize(s, "pq1.4", "hollow_sphere");
    EXPECT_NEAR(meshVolume(m), poly, 1e-9 * poly);
    const MeshTopology topo = buildTopology(m);
    EXPECT_EQ(topo.componentCount, 1u);
    EXPECT_FALSE(topo.convex);
    EXPECT_TRUE(boundaryClosed(m, topo));
    // Two shells: the boundary vertices split into |p| = 1 and |p| = 0.5.
    size_t outer = 0, inner = 0;
    for (const BoundaryFace& f : topo.boundary) {
        const auto v = boundaryFaceVertices(m, f);
        const double r = glm::length(m.position(v[0]));
        if (std::abs(r - 1.0) < 1e-9)
            ++outer;
        else if (std::abs(r - 0.5) < 1e-9)
            ++inner;
    }
    EXPECT_GT(outer, 0u);
    EXPECT_GT(inner, 0u);
    EXPECT_EQ(outer + inner, topo.boundary.size());
}

TEST(Generators, GearIsValidClosedNonConvex) {
    GearParams g;
    const SurfaceMesh s = makeGearSurface(g);
    checkClosedSurface(s, "gear");
    EXPECT_GT(enclosedVolume(s), 0.0);
    LoadReport rep;
    const TetMesh m = tetrahedralize(s, "pq1.4", "gear", {}, &rep);
    expectAllPositive(m);
    EXPECT_EQ(rep.degenerateTetsRemoved, 0u);
    EXPECT_NEAR(meshVolume(m), enclosedVolume(s), 1e-9);
    const MeshTopology topo = buildTopology(m);
    EXPECT_EQ(topo.componentCount, 1u);
    EXPECT_FALSE(topo.convex);
    EXPECT_TRUE(boundaryClosed(m, topo));
    // The twist: the top ring is the bottom ring turned by twist_deg.
    const Bounds3 b = m.bounds();
    EXPECT_NEAR(b.hi.z - b.lo.z, g.thickness, 1e-12);
}

TEST(Generators, TwoGearsAreTwoInterleavedComponents) {
    TwoGearsParams p;
    const SurfaceMesh s = makeTwoGearsSurface(p);
    checkClosedSurface(s, "two_gears");
    const TetMesh m = tetrahedralize(s, "pq1.4", "two_gears");
    expectAllPositive(m);
    const MeshTopology topo = buildTopology(m);
    EXPECT_EQ(topo.componentCount, 2u);
    EXPECT_FALSE(topo.convex);
    EXPECT_TRUE(boundaryClosed(m, topo));
    EXPECT_NEAR(meshVolume(m), enclosedVolume(s), 1e-9);
    // Interleaved: gear B (centre x = d) reaches closer to A's axis than A's tips.
    const double d = p.gear.outerRadius + p.gear.rootRadius + p.gap;
    double minDistB = 1e9;
    for (size_t t = 0; t < m.tetCount(); ++t)
        if (topo.component[t] != topo.component[0])
            for (uint32_t v : m.tets[t]) {
                const glm::dvec3 q = m.position(v);
                minDistB = std::min(minDistB, std::hypot(q.x, q.y));
            }
    EXPECT_LT(minDistB, p.gear.outerRadius);
    EXPECT_NEAR(minDistB, d - p.gear.outerRadius, 0.02);
}

TEST(Generators, TetgenSwitchesAndErrors) {
    const SurfaceMesh s = makeTorusSurface({});
    // Unsupported switches are rejected with the letter named.
    EXPECT_NE(errorOf([&] { tetrahedralize(s, "pq1.4r", "t"); }).find("switch 'r'"),
              std::string::npos);
    EXPECT_NE(errorOf([&] { tetrahedralize(s, "pVq", "t"); }).find("switch 'V'"),
              std::string::npos);
    // A finer volume bound gives more tets.
    const TetMesh coarse = tetrahedralize(s, "pq1.4", "t");
    const TetMesh fine = tetrahedralize(s, "-pq1.4a0.002", "t");
    EXPECT_GT(fine.tetCount(), coarse.tetCount());
    // An open surface is an InputError naming the face, before TetGen sees it.
    SurfaceMesh open = s;
    open.faces.pop_back();
    EXPECT_NE(errorOf([&] { tetrahedralize(open, "pq1.4", "open"); }).find("hole"),
              std::string::npos);
    // Self-intersecting input: TetGen's error code becomes an InputError.
    TwoGearsParams clash;
    clash.gap = 0.05;
    SurfaceMesh a = makeGearSurface(clash.gear);
    SurfaceMesh b = makeGearSurface(clash.gear);
    const uint32_t off = static_cast<uint32_t>(a.points.size());
    for (auto p : b.points) a.points.push_back(p + glm::dvec3(0.3, 0.1, 0.05));
    for (auto f : b.faces) {
        for (auto& v : f) v += off;
        a.faces.push_back(f);
    }
    const std::string e = errorOf([&] { tetrahedralize(a, "pq1.4", "clash"); });
    EXPECT_NE(e.find("TetGen failed"), std::string::npos) << e;
}

TEST(Generators, ShapeParameterChecks) {
    EXPECT_NE(errorOf([] {
                  makeTorusSurface({1.0, 1.5, 8, 8});
              }).find("minor_radius"),
              std::string::npos);
    EXPECT_NE(errorOf([] {
                  makeHollowSphereSurface({1.0, 1.0, 2});
              }).find("inner_radius"),
              std::string::npos);
    GearParams g;
    g.rootRadius = 1.2;
    EXPECT_NE(errorOf([&] { makeGearSurface(g); }).find("root_radius"), std::string::npos);
    TwoGearsParams t;
    t.gap = 0.5;
    EXPECT_NE(errorOf([&] { makeTwoGearsSurface(t); }).find("interleave"), std::string::npos);
}

// --- surface readers -----------------------------------------------------------------

// A unit cube as OFF with quads (planar polygons go to TetGen as they are).
const char* kCubeOff =
    "OFF\n# a cube\n8 6 12\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n4 0 4 7 3\n";

TEST(SurfaceIo, OffCube) {
    const fs::path p = tempFile("cube.off");
    writeText(p, kCubeOff);
    const SurfaceMesh s = readSurface(p);
    EXPECT_EQ(s.points.size(), 8u);
    EXPECT_EQ(s.faces.size(), 6u);
    EXPECT_DOUBLE_EQ(enclosedVolume(s), 1.0);
    const TetMesh m = tetrahedralize(s, "pq1.4a0.01", p.string());
    EXPECT_NEAR(meshVolume(m), 1.0, 1e-12);
    EXPECT_TRUE(buildTopology(m).convex);
}

TEST(SurfaceIo, OffErrorsHaveLines) {
    const fs::path p = tempFile("bad.off");
    writeText(p,
              "OFF\n8 6 12\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
              "4 0 3 2 1\n4 4 5 6 9\n");
    std::string e = errorOf([&] { readSurface(p); });
    EXPECT_NE(e.find("bad.off:12:"), std::string::npos) << e;
    EXPECT_NE(e.find("index 9 out of range"), std::string::npos) << e;
    writeText(p, "OFF\n8 6 12\n0 0 0\n1 0 nan\n");
    e = errorOf([&] { readSurface(p); });
    EXPECT_NE(e.find("bad.off:4:"), std::string::npos) << e;
    writeText(p, "OFF\n8 6 12\n0 0 0\n1 0 0\n");
    e = errorOf([&] { readSurface(p); });
    EXPECT_NE(e.find("unexpected end of file"), std::string::npos) << e;
}

SurfaceMesh tetraSurface() {
    SurfaceMesh s;
    s.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    s.faces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    return s;
}

TEST(SurfaceIo, WriteReadRoundTrip) {
    const SurfaceMesh s = makeGearSurface({});
    for (const char* ext : {".off", ".ply", ".stl"}) {
        const fs::path p = tempFile(std::string("gear") + ext);
        writeSurface(p, s);
        const SurfaceMesh r = readSurface(p);
        EXPECT_EQ(r.faces.size(), s.faces.size()) << ext;
        EXPECT_EQ(r.points.size(), s.points.size()) << ext;  // STL welds back to shared points
        EXPECT_NEAR(enclosedVolume(r), enclosedVolume(s), 1e-5) << ext;
        checkClosedSurface(r, p.string());
    }
}

TEST(SurfaceIo, AsciiStl) {
    const fs::path p = tempFile("tet.stl");
    std::string t = "solid tet\n";
    const SurfaceMesh s = tetraSurface();
    for (const auto& f : s.faces) {
        t += " facet normal 0 0 0\n  outer loop\n";
        for (uint32_t v : f)
            t += "   vertex " + std::to_string(s.points[v].x) + " " +
                 std::to_string(s.points[v].y) + " " + std::to_string(s.points[v].z) + "\n";
        t += "  endloop\n endfacet\n";
    }
    t += "endsolid tet\n";
    writeText(p, t);
    const SurfaceMesh r = readSurface(p);
    EXPECT_EQ(r.points.size(), 4u);
    EXPECT_EQ(r.faces.size(), 4u);
    EXPECT_NEAR(enclosedVolume(r), 1.0 / 6.0, 1e-12);
    writeText(p, "solid tet\n facet normal 0 0 0\n  outer loop\n   vertex 0 0 0\n   vertx 1 0 0\n");
    const std::string e = errorOf([&] { readSurface(p); });
    EXPECT_NE(e.find("tet.stl:5:"), std::string::npos) << e;
    EXPECT_NE(e.find("'vertx'"), std::string::npos) << e;
}

TEST(SurfaceIo, BinaryStlShortPayload) {
    const fs::path p = tempFile("short.stl");
    writeSurface(p, tetraSurface());
    std::string bytes;
    {
        std::ifstream in(p, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    ASSERT_EQ(bytes.size(), 84u + 4u * 50u);
    writeText(p, bytes.substr(0, bytes.size() - 10));
    const std::string e = errorOf([&] { readSurface(p); });
    EXPECT_NE(e.find("header says 4 triangles"), std::string::npos) << e;
    EXPECT_NE(e.find("274"), std::string::npos) << e;
}

TEST(SurfaceIo, BinaryPlyLittleAndBigEndian) {
    const SurfaceMesh s = tetraSurface();
    for (bool be : {false, true}) {
        std::string b = std::string("ply\nformat ") +
                        (be ? "binary_big_endian" : "binary_little_endian") +
                        " 1.0\ncomment test\nelement vertex 4\nproperty float x\nproperty float "
                        "y\nproperty float z\nproperty uchar red\nelement face 4\nproperty list "
                        "uchar int vertex_indices\nend_header\n";
        auto put = [&](const void* v, size_t n) {
            std::string x(static_cast<const char*>(v), n);
            if (be) std::reverse(x.begin(), x.end());
            b += x;
        };
        for (const auto& q : s.points) {
            for (int c = 0; c < 3; ++c) {
                const float f = static_cast<float>(q[c]);
                put(&f, 4);
            }
            b += '\x7f';
        }
        for (const auto& f : s.faces) {
            b += '\x03';
            for (uint32_t v : f) {
                const int32_t i = static_cast<int32_t>(v);
                put(&i, 4);
            }
        }
        const fs::path p = tempFile(be ? "be.ply" : "le.ply");
        writeText(p, b);
        const SurfaceMesh r = readSurface(p);
        ASSERT_EQ(r.points.size(), 4u);
        EXPECT_EQ(r.faces, s.faces);
        EXPECT_NEAR(enclosedVolume(r), 1.0 / 6.0, 1e-7);
        // A short payload names the element and the byte offset.
        writeText(p, b.substr(0, b.size() - 3));
        const std::string e = errorOf([&] { readSurface(p); });
        EXPECT_NE(e.find("face 3 of 4"), std::string::npos) << e;
        EXPECT_NE(e.find("byte"), std::string::npos) << e;
    }
}

TEST(SurfaceIo, AsciiPlyErrors) {
    const fs::path p = tempFile("bad.ply");
    writeText(p,
              "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
              "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
              "end_header\n0 0 0\n1 0 0\n0 1 x\n3 0 1 2\n");
    std::string e = errorOf([&] { readSurface(p); });
    EXPECT_NE(e.find("bad.ply:12:"), std::string::npos) << e;
    writeText(p, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float w\nend_header\n");
    e = errorOf([&] { readSurface(p); });
    EXPECT_NE(e.find("face"), std::string::npos) << e;
}

}  // namespace
}  // namespace tetrast::tetra

namespace tetrast::tetra {
namespace {

// Every truncation (at a stride) of each surface format is an InputError, never a crash
// and never a silently short surface.
TEST(SurfaceIo, TruncationsAreInputErrors) {
    GearParams g;
    g.teeth = 4;
    g.layers = 1;
    const SurfaceMesh s = makeGearSurface(g);
    for (const char* ext : {".off", ".ply", ".stl"}) {
        const fs::path full = tempFile(std::string("trunc_full") + ext);
        writeSurface(full, s);
        std::string bytes;
        {
            std::ifstream in(full, std::ios::binary);
            bytes.assign(std::istreambuf_iterator<char>(in), {});
        }
        const fs::path p = tempFile(std::string("trunc") + ext);
        const size_t stride = std::max<size_t>(1, bytes.size() / 300);
        for (size_t n = 0; n + 1 < bytes.size(); n += stride) {
            // A text file cut inside trailing whitespace is still complete.
            if (bytes.find_first_not_of(" \n", n) == std::string::npos) break;
            writeText(p, bytes.substr(0, n));
            try {
                const SurfaceMesh r = readSurface(p);
                // Cutting an ASCII number short can still parse: then the face count must
                // be complete (the last line) and the surface otherwise intact.
                EXPECT_EQ(r.faces.size(), s.faces.size()) << ext << " cut at " << n;
            } catch (const InputError&) {
            } catch (const std::exception& e) {
                ADD_FAILURE() << ext << " cut at " << n << ": " << e.what();
            }
        }
    }
}

}  // namespace
}  // namespace tetrast::tetra
