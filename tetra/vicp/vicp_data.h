// View-independent vertex data of Weiler, Kraus & Ertl 2002 (§4.2, §4.3, §6;
// docs/algorithms.md §5): built once per mesh, reused for every view, transfer function and table.
//
// 12 vertices per tet, one triangle per face, no sharing. Vertex k (k = 0, 1, 2) of the
// triangle of face f_j (opposite v_j, counter-clockwise seen from outside, tet_mesh.h
// kTetFace) is the mesh vertex v_a and carries:
//   v[OPOS] = (x, y, z, a_a)      position, w = plane constant of the face f_a opposite v_a
//                                 (n_a·x = a_a, n_a the unit outward normal, negated together
//                                 with a_a when n_a.z < 0 so that eq. 4 rebuilds n_a.z ≥ 0)
//   v[TEX0] = (n_a.x, n_a.y, k, q) two normal components, the output component that holds
//                                 t_a in this triangle (every vertex of a triangle writes its
//                                 own component: 0, 1, 2), q = longest edge of the tet
//   v[COL0] = (g.x, g.y, g.z, s)  the tet's scalar gradient and the vertex scalar
//   v[NRML] = n_c                 unit outward normal of the face across the edge that starts
//                                 at this vertex (from vertex k to k+1: the face opposite the
//                                 triangle's vertex k+2, whose t lives in component k+2 mod 3)
//
// Layouts (their Table 1 and Table 2):
//   Float: 15 binary32 values per vertex, 720 bytes per tet.
//   Short: position and plane constant stay binary32, the 11 other values are int16 (their
//          "short values wherever possible", 456 bytes per tet). GL converts SHORT vertex
//          attributes to float without normalisation (NV_vertex_program VertexAttribPointerNV),
//          so the arrays hold the int16 codes as binary32 integers (exact) and the vertex
//          program multiplies by the scales below:
//            n.x, n.y, adjacent normal:  k = round(32767·n),            value = k / 32767
//            q:                          k = ceil(32767·q / qMax),       value = k · qMax/32767
//            gradient:                   k = round(32767·g_i / gMax),    value = k · gMax/32767
//            scalar:                     k = round(32767·(s − sMin)/(sMax − sMin))
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "core/lru_cache.h"
#include "core/tet_mesh.h"

namespace tetrast::tetra {

enum class VicpLayout { Float, Short };
VicpLayout parseVicpLayout(std::string_view s);  // float | short (InputError otherwise)

inline constexpr int kVicpVerticesPerTet = 12;

struct VicpVertexData {
    VicpLayout layout = VicpLayout::Float;
    size_t tetCount = 0;
    // Interleaved per attribute, 12 vertices per tet: vertex (12·t + 3·j + k).
    std::vector<float> pos;  // 4 per vertex
    std::vector<float> tex;  // 4 per vertex
    std::vector<float> col;  // 4 per vertex
    std::vector<float> nrm;  // 3 per vertex
    // Decode scales of the short layout (1 and 0 for the float layout): value = code·scale.
    double normalScale = 1.0;    // n.x, n.y and the adjacent normal
    double edgeScale = 1.0;      // q
    double gradientScale = 1.0;  // g
    double scalarScale = 1.0;    // s = sMin + code·scalarScale (float layout: s itself)
    double scalarOffset = 0.0;
    // Bytes per tet the layout sends (720 float, 456 short).
    size_t bytesPerTet() const;
};

// Builds the arrays for every tet of `mesh` (validated, positively oriented, scalar active).
VicpVertexData buildVicpVertexData(const TetMesh& mesh, VicpLayout layout);

// The same, kept across renders (tetra::RenderContext owns the cache), keyed by a 64-bit FNV-1a
// hash of the mesh's positions, tets and active scalar, the tet and vertex counts and the
// layout.
struct VicpDataKey {
    uint64_t hash = 0;
    size_t tets = 0, vertices = 0;
    VicpLayout layout = VicpLayout::Float;
    bool operator==(const VicpDataKey&) const = default;
};
using VicpDataCache = LruCache<VicpDataKey, VicpVertexData>;
std::shared_ptr<const VicpVertexData> cachedVicpVertexData(VicpDataCache& cache,
                                                           const TetMesh& mesh, VicpLayout layout);

}  // namespace tetrast::tetra
