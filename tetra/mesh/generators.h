// Mesh generators (docs/scene-format.md): structured grids carrying the analytic fields
// of tetra/mesh/fields.h, and TetGen tetrahedralizations of closed surfaces — read from
// .off/.ply/.stl (tetra/mesh/surface_io.h) or built in: torus, hollow_sphere (two boundary
// shells), gear (helical, i.e. slanted, teeth: a classic source of visibility cycles) and
// two_gears (two interleaved gears that never touch: two components). Every generated mesh
// goes through tetra::validateMesh, so it obeys the same rules as a mesh read from a file.
// TetGen: Si, "TetGen, a Delaunay-based quality tetrahedral mesh generator", ACM TOMS 2015;
// Debian's libtet 1.5.0, used through tetgenio / tetrahedralize() (TETLIBRARY).
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "core/tet_mesh.h"
#include "tetra/mesh/fields.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/mesh/structured.h"

namespace tetrast::tetra {

// A closed surface (a piecewise-linear complex for TetGen): points, planar polygonal faces
// (vertex indices; triangles for the built-in shapes), and one point inside every cavity
// that must stay empty (TetGen's hole list; e.g. the hollow sphere's centre).
struct SurfaceMesh {
    std::vector<glm::dvec3> points;
    std::vector<std::vector<uint32_t>> faces;
    std::vector<glm::dvec3> holes;
};

struct TorusParams {
    double majorRadius = 1.0;  // centre of the tube to the axis (z)
    double minorRadius = 0.4;  // tube radius, < majorRadius
    int segmentsMajor = 48;    // around the axis
    int segmentsMinor = 24;    // around the tube
};

struct HollowSphereParams {
    double outerRadius = 1.0;
    double innerRadius = 0.5;  // the spherical cavity, 0 < inner < outer
    int subdivisions = 3;      // icosphere subdivision level of both shells (0..6)
};

// A helical spur gear along z, centred on the origin: `teeth` trapezoidal teeth between
// rootRadius and outerRadius, extruded over `thickness` in `layers` slices, the profile
// rotating linearly by twistDeg from bottom to top (the slanted teeth).
struct GearParams {
    int teeth = 12;
    double outerRadius = 1.0;
    double rootRadius = 0.75;
    double thickness = 0.5;
    double twistDeg = 15.0;
    int layers = 6;
};

// Two identical gears of opposite hand on parallel axes, the second centred at
// (outer + root + gap, 0, 0) and turned by half a pitch, so the teeth interleave without
// touching: the meshes form two components.
struct TwoGearsParams {
    GearParams gear;
    double gap = 0.05;  // radial clearance between one gear's tips and the other's root
};

SurfaceMesh makeTorusSurface(const TorusParams& p);
SurfaceMesh makeHollowSphereSurface(const HollowSphereParams& p);
SurfaceMesh makeGearSurface(const GearParams& p);
SurfaceMesh makeTwoGearsSurface(const TwoGearsParams& p);

// Closed-form volume enclosed by a closed, consistently oriented triangulated surface
// (divergence theorem; holes subtract when their shells are oriented inward). Polygons
// are fanned. Used to check the tetrahedralization.
double enclosedVolume(const SurfaceMesh& s);

// Checks that a surface is fit for TetGen: indices in range, faces with >= 3 distinct
// vertices, finite coordinates, every edge shared by exactly two faces (closed, manifold).
// Throws InputError naming `name` and the face.
void checkClosedSurface(const SurfaceMesh& s, const std::string& name);

// Default TetGen switches: a quality mesh (radius-edge ratio 1.4).
inline constexpr const char* kDefaultTetgenSwitches = "pq1.4";

// The smallest radius-edge bound (switch q) accepted: TetGen may not terminate near 1.
inline constexpr double kMinTetgenRadiusEdge = 1.1;

// TetGen's time budget in seconds (default 300): a run still going after it is stopped and
// reported as an InputError. Its memory is capped at the memory budget (core/limits.h).
void setTetgenTimeLimit(double seconds);
double tetgenTimeLimit();

// Tetrahedralizes a closed surface with TetGen. `switches` are TetGen's command-line
// switches (e.g. "pq1.4a0.002"); "p" (the input is a surface), "z" (0-based numbering) and
// "Q" (quiet) are always added. Switches that change what TetGen outputs or needs as input
// (r, i, m, o2, w, d, N, E, F, V, ...) are rejected. TetGen's failures (self-intersecting
// input, out of memory, ...) become InputErrors naming `name` and TetGen's diagnosis. The
// tets are oriented positively, then go through validateMesh (`opt` gives strict/tolerance).
TetMesh tetrahedralize(const SurfaceMesh& s, const std::string& switches, const std::string& name,
                       const LoadOptions& opt = {}, LoadReport* report = nullptr);

// A regular grid (n points per axis over [lo, hi], split 5 or 6) with the field `f` stored
// as `fieldName`, validated.
TetMesh generateGrid(const GridDims& n, const glm::dvec3& lo, const glm::dvec3& hi, int split,
                     const AnalyticField& f, const std::string& fieldName = "scalar",
                     LoadReport* report = nullptr);

// A box-shaped volume over [lo, hi] with a hole through it along z (the shape of an
// O-grid around a post), as a structured grid split into tets (5 or 6 per hexahedron):
//   Box       the regular grid of n points per axis without the cells whose centre lies
//             within holeSize · h of the box's axis in x and in y (h: the smaller half-
//             extent in x, y); the hole is a box through the grid, at least one cell ring
//             stays around it. Unused vertices are dropped.
//   Cylinder  an O-grid: n.ni points around (a multiple of 4, >= 8: n.ni / 4 segments per
//             side of the box), n.nj points from the circle of radius holeSize · h to the
//             box's side along straight radial lines, n.nk points along z. Every
//             hexahedron has planar faces; the hole is a convex prism of n.ni sides.
// The field `f` is stored as `fieldName`; the mesh goes through validateMesh.
struct HoledGridParams {
    enum class Hole { Box, Cylinder } hole = Hole::Cylinder;
    GridDims n{16, 8, 8};
    glm::dvec3 lo{-1.0}, hi{1.0};
    double holeSize = 0.4;  // in (0, 1)
    int split = 5;
};
// The holed grid's points and tets only (no field, not validated).
TetMesh makeHoledGrid(const HoledGridParams& p);
TetMesh generateHoledGrid(const HoledGridParams& p, const AnalyticField& f,
                          const std::string& fieldName = "scalar", LoadReport* report = nullptr);

}  // namespace tetrast::tetra
