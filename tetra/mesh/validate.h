// Pieces of load-time validation (tetra/mesh/validate.cpp) exposed for tests and tools; the
// whole check is tetra::validateMesh in tetra/mesh/mesh_io.h.
#pragma once

#include <cstdint>
#include <vector>

#include "core/tet_mesh.h"

namespace tetrast::tetra {

// rep[i] = the point i merges into: the smallest-numbered earlier point that is itself kept
// and lies within `tolerance` (absolute, Euclidean), or i. A hash grid makes it O(n) for
// any tolerance small against the point spacing. tolerance 0 merges exact copies only.
std::vector<uint32_t> duplicatePointMap(const TetMesh& mesh, double tolerance);

// |6V| / Lmax³ of tet t (0 for a repeated vertex): the scale-free flatness measure that
// LoadOptions::volumeTolerance bounds (0.7071 for a regular tet).
double relativeVolume(const TetMesh& mesh, size_t t);

}  // namespace tetrast::tetra
