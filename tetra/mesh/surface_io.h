// Closed-surface readers for TetGen input: Object File Format (.off, ASCII),
// Stanford PLY (.ply: ascii, binary_little_endian, binary_big_endian; vertex x/y/z of any
// numeric type, face vertex_indices / vertex_index lists; other elements and properties
// skipped) and STL (.stl, ASCII and binary; binary is told apart by its exact size
// 84 + 50·n). STL has no shared vertices, so identical corner coordinates are welded.
// Errors are InputErrors with FILE:LINE (text) or FILE: byte N (binary), the bad value
// and what was expected.
#pragma once

#include <filesystem>

#include "tetra/mesh/generators.h"

namespace tetrast::tetra {

// Reads by extension (.off, .ply, .stl; case-insensitive).
SurfaceMesh readSurface(const std::filesystem::path& file);

SurfaceMesh readOff(const std::filesystem::path& file);
SurfaceMesh readPly(const std::filesystem::path& file);
SurfaceMesh readStl(const std::filesystem::path& file);

// True if the extension is one readSurface understands.
bool isSurfaceFile(const std::filesystem::path& file);

// Writes an ASCII OFF or PLY (by extension .off / .ply) or binary STL (.stl); polygons
// are fanned into triangles for STL. For tests and for handing shapes to other tools.
void writeSurface(const std::filesystem::path& file, const SurfaceMesh& s);

}  // namespace tetrast::tetra
