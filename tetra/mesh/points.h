// Filling a mesh's point arrays from the layouts that files and generators hold them in:
// interleaved x y z triples, and the points of rectilinear (and uniform) grids in grid order.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/tet_mesh.h"

namespace tetrast::tetra {

// Sets the mesh's points from interleaved x y z triples (xyz.size() / 3 points).
void setPointsXyz(TetMesh& mesh, std::span<const double> xyz);

// Sets the mesh's points to the grid with per-axis coordinates xs, ys, zs in grid order:
// point i + ni·(j + nj·k) is (xs[i], ys[j], zs[k]).
void setRectilinearPoints(TetMesh& mesh, std::span<const double> xs, std::span<const double> ys,
                          std::span<const double> zs);

// The n coordinates origin + spacing·i of one axis of a uniform grid.
std::vector<double> uniformAxis(double origin, double spacing, uint32_t n);

}  // namespace tetrast::tetra
