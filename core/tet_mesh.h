// core::TetMesh — the tetrahedral mesh every module shares: SoA positions,
// tets as four vertex indices, named point scalars. Topology (face adjacency, boundary,
// components, convexity) is derived once by buildTopology() and kept beside the mesh.
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <limits>
#include <span>
#include <string>
#include <vector>

namespace tetrast {

inline constexpr uint32_t kNoTet = std::numeric_limits<uint32_t>::max();

using Tet = std::array<uint32_t, 4>;

struct ScalarField {
    std::string name;
    std::vector<double> values;  // one per vertex
};

struct Bounds3 {
    glm::dvec3 lo{std::numeric_limits<double>::infinity()};
    glm::dvec3 hi{-std::numeric_limits<double>::infinity()};
    void extend(const glm::dvec3& p);
    glm::dvec3 center() const { return (lo + hi) * 0.5; }
    glm::dvec3 extent() const { return hi - lo; }
    bool valid() const { return lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z; }
};

// Face f of a tet is the face opposite vertex f; its vertices are kTetFace[f], ordered so
// that for a positively oriented tet (signedVolume > 0) the face normal points outward.
inline constexpr std::array<std::array<int, 3>, 4> kTetFace = {
    {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}}};

struct TetMesh {
    std::vector<double> x, y, z;      // vertex positions, SoA
    std::vector<Tet> tets;            // vertex indices
    std::vector<ScalarField> fields;  // named point scalars
    int activeField = 0;              // index into fields (the scalar that is rendered)

    size_t vertexCount() const { return x.size(); }
    size_t tetCount() const { return tets.size(); }
    glm::dvec3 position(uint32_t v) const { return {x[v], y[v], z[v]}; }
    void addVertex(const glm::dvec3& p) {
        x.push_back(p.x);
        y.push_back(p.y);
        z.push_back(p.z);
    }

    bool hasScalar() const { return !fields.empty(); }
    std::span<const double> scalar() const {
        return fields.at(static_cast<size_t>(activeField)).values;
    }
    std::span<double> scalar() { return fields.at(static_cast<size_t>(activeField)).values; }
    // Selects the named field; throws InputError listing the available names if absent.
    void selectField(const std::string& name);
    // Adds or replaces a field and makes it active.
    void setField(const std::string& name, std::vector<double> values);

    double signedVolume(size_t tet) const;  // (b−a)·((c−a)×(d−a)) / 6
    Bounds3 bounds() const;
};

// Face adjacency and boundary. neighbor[t][f] is the tet across face f of tet t, or kNoTet.
struct BoundaryFace {
    uint32_t tet;
    uint8_t face;  // local face index (opposite vertex)
};

struct MeshTopology {
    std::vector<std::array<uint32_t, 4>> neighbor;
    std::vector<BoundaryFace> boundary;
    std::vector<uint32_t> component;  // per tet, connected component id (face connectivity)
    uint32_t componentCount = 0;
    bool convex = false;  // one component whose boundary is a closed, locally convex surface
};

// Builds adjacency by hashing faces. Throws InputError (element = tet index) if a face is
// shared by more than two tets. Tets are expected positively oriented (for convexity).
MeshTopology buildTopology(const TetMesh& mesh);

// Boundary face vertices, outward for positively oriented tets.
std::array<uint32_t, 3> boundaryFaceVertices(const TetMesh& mesh, const BoundaryFace& f);

}  // namespace tetrast
