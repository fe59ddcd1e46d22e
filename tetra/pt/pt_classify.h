// Shirley & Tuchman 1990 projected-tetrahedron classification, done on the CPU as the
// papers did (docs/algorithms.md §4; Kraus, Qiao & Ebert 2004 §2.2 for the perspective thick
// vertex).
//
// The four vertices are projected with the camera's view-projection matrix. Class 1: one
// vertex projects inside (or on the border of) the triangle of the other three → 3
// triangles around that "thick" vertex, whose eye ray leaves through the opposite face.
// Class 2: the projection is a quadrilateral whose diagonals are the projections of two
// opposite edges → 4 triangles around their crossing, where the eye ray runs from one edge
// to the other. Degenerate projections (a vertex on an edge, coincident vertices, a tet
// seen edge-on) fall into class 1 with zero-area triangles — never dropped: the thick
// vertex still carries the right thickness and scalars.
#pragma once

#include <array>
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace tetrast::tetra {

struct PtVertex {
    glm::dvec3 position;   // world space; for the thick vertex, its front point
    glm::dvec3 back;       // the back point on the same eye ray (= position except thick)
    double sFront, sBack;  // scalars at the front and back points
    double thickness;      // |back − position| in world units (0 except at the thick vertex)
};

struct PtFan {
    int ptClass = 1;                 // 1 or 2
    int triangleCount = 3;           // 3 (class 1) or 4 (class 2)
    std::array<PtVertex, 5> vertex;  // [0] = thick vertex, then the four silhouette corners
    // Triangles as indices into vertex[]; each has the thick vertex (0) first.
    std::array<std::array<uint8_t, 3>, 4> triangle;
};

// p: the tet's vertex positions, s: their scalars; viewProj: world → clip (GL convention);
// perspective: eye rays meet at `eye`, else they run along `viewDir`. All vertices must be
// in front of the eye (w > 0); the caller clips or culls tets crossing the eye plane.
PtFan classifyTet(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
                  const glm::dmat4& viewProj, bool perspective, const glm::dvec3& eye,
                  const glm::dvec3& viewDir);

// The same from the vertices' clip coordinates, clip[i] = viewProj · (p[i], 1) (every w > 0,
// checked): the renderers project each corner once for the eye-plane test and reuse it here.
// Bit for bit the overload above, which computes the same products.
PtFan classifyTet(const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& s,
                  const std::array<glm::dvec4, 4>& clip, bool perspective, const glm::dvec3& eye,
                  const glm::dvec3& viewDir);

}  // namespace tetrast::tetra
