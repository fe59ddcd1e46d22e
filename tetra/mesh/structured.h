// Structured grids split into tetrahedra (data/README.md "Turning structured grids into
// tetrahedra"): 5 tets per hexahedron with the central tet alternating by the parity of
// i+j+k so neighbouring faces share their diagonal, or 6 tets around the c000–c111
// diagonal. Point index p = i + ni·(j + nj·k).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/error.h"
#include "core/tet_mesh.h"

namespace tetrast::tetra {

struct GridDims {
    uint32_t ni = 0, nj = 0, nk = 0;  // points per axis (>= 2 each)
    size_t pointCount() const { return size_t{ni} * nj * nk; }
    size_t cellCount() const { return size_t{ni - 1} * (nj - 1) * (nk - 1); }
};

// Throws InputError at `loc` unless a grid of these dims fits the memory budget: its points
// (coordinates plus `fields` scalars each) and its split tets. The dims are checked for
// overflow as 64-bit products first.
void requireGridMemory(size_t ni, size_t nj, size_t nk, int split, size_t fields,
                       const FileLoc& loc);

// A strictly monotonic axis (increasing or decreasing; a fold would make cells overlap):
// InputError at `loc` naming the first coordinate out of order.
void requireMonotonicAxis(std::span<const double> axis, char name, const FileLoc& loc);

// Appends the tets of every hexahedral cell of a structured grid whose points are already
// in `mesh` (in grid order). split = 5 or 6. Tets come out positively oriented where the
// cell is not degenerate (orientation is fixed per tet by its signed volume).
void appendStructuredTets(TetMesh& mesh, const GridDims& dims, int split);

// The tets of one hexahedron with corners c[a][b][d] given as 8 vertex indices in the order
// c000 c100 c010 c110 c001 c101 c011 c111; `odd` selects the mirrored 5-split.
std::vector<Tet> splitHexahedron(const std::array<uint32_t, 8>& corner, int split, bool odd);

// A regular grid of n points per axis over [lo, hi] (points only, no fields).
TetMesh makeGrid(const GridDims& dims, const glm::dvec3& lo, const glm::dvec3& hi, int split);

}  // namespace tetrast::tetra
