// Kraus, Qiao & Ebert 2004 §2.2 (Fig. 3–4): each tetrahedron is split IN OBJECT SPACE into 3
// (class 1) or 4 (class 2) smaller tetrahedra, one per Projected-Tetrahedra triangle. Every
// small tet has one vertex pair — a front and a back vertex on one eye ray, so both project
// to the same screen point — and two more vertices shared by its front and back triangle.
// Rasterising the front triangle and interpolating every attribute with the same screen
// weights on the front and on the back triangle (both perspective-correct) gives, per
// fragment, the entry and exit point of the eye ray through the tet.
//
//  class 1, pair vertex v (projects inside the other three's triangle (a, b, c)), t = the
//    point where the eye ray through v meets face (a, b, c): tets (v, t, a, b), (v, t, b, c),
//    (v, t, c, a) — v and t in front/back order;
//  class 2, the eye ray through the crossing of edges ab and cd meets them at x1 and x2:
//    tets (x1, x2, a, c), (x1, x2, c, b), (x1, x2, b, d), (x1, x2, d, a).
// The pieces tile the tet (their volumes sum to its volume). Degenerate projections (a
// vertex on an edge, a face seen edge-on) come out of the classification as class 1 with
// zero-volume pieces, never dropped (tetra/pt/pt_classify.h).
//
// The pieces share their vertices, so they are returned as PT's five vertices with one
// index triple per piece: vertex[0] is the pair (front ≠ back), vertex[1..4] are corners
// whose front and back coincide; the vertex program reads (front, back, s_front, s_back)
// per vertex.
#pragma once

#include <array>
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "tetra/pt/pt_classify.h"

namespace tetrast::tetra {

struct KrausVertex {
    glm::dvec3 front, back;  // world space; equal except for the pair vertex
    double sFront, sBack;    // the linear field at front and back
};

struct KrausSplit {
    int ptClass = 1;  // 1 or 2 (Shirley–Tuchman)
    int count = 3;    // pieces: 3 (class 1) or 4 (class 2)
    std::array<KrausVertex, 5> vertex;
    // Piece k's front triangle as indices into vertex[]; [k][0] == 0 (the pair vertex).
    std::array<std::array<uint8_t, 3>, 4> piece;

    // Piece k as a tetrahedron (front of the pair, back of the pair, corner, corner).
    std::array<glm::dvec3, 4> smallTet(int k) const;
};

// p, s: the tet's vertices and scalars; the camera as for classifyTet (every vertex in
// front of the eye: w > 0, checked).
KrausSplit splitTet(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
                    const glm::dmat4& viewProj, bool perspective, const glm::dvec3& eye,
                    const glm::dvec3& viewDir);

// The same from an existing PT classification of the tet.
KrausSplit splitFromFan(const PtFan& fan);

}  // namespace tetrast::tetra
