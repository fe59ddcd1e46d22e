// Mesh readers and writers (docs/scene-format.md) and load-time validation.
// Every reader reports errors as InputError with file and line (text) or element / byte
// offset (binary), the bad value and what was expected. Repairs are counted in LoadReport,
// or are errors with `strict`.
#pragma once

#include <array>
#include <filesystem>
#include <string>

#include "core/tet_mesh.h"

namespace tetrast::tetra {

struct LoadReport {
    size_t tetsRead = 0;                 // tets produced by the reader (before validation)
    size_t degenerateTetsRemoved = 0;    // zero-volume tets dropped
    size_t invertedTetsFixed = 0;        // negative-volume tets reoriented
    size_t duplicateVerticesMerged = 0;  // points merged within the relative tolerance
    size_t cellsSkipped = 0;             // non-volume cells (VTK polygons, lines, ...) and
                                         // PLOT3D cells with a blanked (IBLANK 0) corner
};

struct LoadOptions {
    int split = 5;                   // tets per hexahedron for structured data (5 or 6)
    std::string field;               // scalar field to make active (empty: the first one);
                                     // PLOT3D: the Q function name (density, pressure, ...)
    bool strict = false;             // every repair becomes an InputError
    double mergeTolerance = 1e-9;    // duplicate points: relative to the bounding-box diagonal
                                     // (0: exact copies only; negative: never merge)
    double volumeTolerance = 1e-12;  // zero volume: |6V| <= volumeTolerance * (longest edge)^3
    bool validate = true;            // run validateMesh after reading
};

// Reads by extension: .node/.ele (TetGen, either of the pair; 0- or 1-based; attributes
// become fields), .vtk (legacy VTK, ASCII or binary: UNSTRUCTURED_GRID, STRUCTURED_POINTS,
// STRUCTURED_GRID, RECTILINEAR_GRID; point SCALARS / FIELD arrays become fields, VECTORS
// "<name>_magnitude"), .msh (Gmsh 2 ASCII) and .inp (AVS UCD ASCII). Hexahedra, wedges and
// pyramids are split conformingly (each cell coned from its smallest-id vertex, each quad
// cut from its smallest-id vertex); 0-2D cells are skipped and counted; other 3D cells are
// unsupported. .vtu is unsupported. Validates unless told not; with opt.field, selects it.
// tetsRead counts the tets the reader produced, before validation.
TetMesh readMesh(const std::filesystem::path& file, const LoadOptions& opt = {},
                 LoadReport* report = nullptr);

// PLOT3D whole-grid single-zone XYZ (+ optional Q) files; endianness detected from the
// header, float32/float64, Fortran record markers, IBLANK (cells with a blanked corner
// dropped) and trailing zero padding handled. `function` (empty: opt.field, else density):
// density, x_momentum, y_momentum, z_momentum, energy, velocity_magnitude, pressure (ideal
// gas, gamma 1.4), mach; it becomes the mesh's one field. Without a Q file the mesh has no
// scalar.
TetMesh readPlot3d(const std::filesystem::path& xyz, const std::filesystem::path& q,
                   const std::string& function, const LoadOptions& opt = {},
                   LoadReport* report = nullptr);

enum class RawType { Uint8, Int8, Uint16, Int16, Uint32, Int32, Float32, Float64 };
RawType parseRawType(const std::string& name);  // uint8, int16, float32, ...

struct RawVolume {
    std::array<uint32_t, 3> dims{};  // points per axis, x fastest
    RawType type = RawType::Uint8;
    std::array<double, 3> spacing{1, 1, 1};
    std::array<double, 3> origin{0, 0, 0};
    bool bigEndian = false;
};
// The file must hold exactly dims product values; the field is named "scalars".
TetMesh readRaw(const std::filesystem::path& file, const RawVolume& vol,
                const LoadOptions& opt = {}, LoadReport* report = nullptr);

// Writes by extension: .node (with the matching .ele beside it) or .ele, or .vtk (legacy
// ASCII UNSTRUCTURED_GRID with every scalar field). Numbers are printed in the shortest
// form that reads back to the same double, so write → read gives an identical mesh (TetGen
// keeps field names in a "# attributes:" comment that readMesh understands).
void writeMesh(const std::filesystem::path& file, const TetMesh& mesh);

// Load-time validation, in this order:
//  * errors: NaN/Inf coordinates or scalars (element = point), vertex indices out of range;
//  * duplicate points (closer than mergeTolerance x bounding-box diagonal) merged into the
//    lowest-numbered one: tets renumbered, vertex order kept, merged points left unused;
//  * zero-volume tets removed: a repeated vertex, or |6V| <= volumeTolerance x Lmax^3 with
//    Lmax the longest edge (scale-free; a regular tet has 0.707, the default 1e-12 only
//    catches flat tets up to rounding of double coordinates);
//  * inverted tets (negative volume) reoriented by swapping vertices 2 and 3;
//  * error if a face is shared by more than two tets; error if no tet is left.
// Every repair is counted in `report`, or is an InputError with strict. `file` names the
// source in messages; tet numbers in messages are those before removal.
void validateMesh(TetMesh& mesh, const LoadOptions& opt, LoadReport& report,
                  const std::string& file);

}  // namespace tetrast::tetra
