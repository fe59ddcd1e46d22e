// reference::Tracer — the ray/mesh part of the Embree ground truth (docs/algorithms.md §7).
//
// An Embree 3 BVH over the mesh's boundary faces (user geometry, so every intersection test
// is our own exact double-precision predicate) finds every place a line enters the mesh; from
// each entry the ray walks tet to tet through face adjacency until it leaves the mesh again.
//
// Robust exit-face choice (Plücker / projected-orientation scheme with a symbolic tie rule):
// per ray we project every visited vertex onto the plane through the ray origin orthogonal to
// the direction, P_v = ((p_v − o)·U, (p_v − o)·V) with U×V = d. The ray is the point q = 0 of
// that plane. The sign of the Plücker product of the ray with the directed edge (a → b) is
// the sign of orient(P_a, P_b, q) = P_a.x·P_b.y − P_a.y·P_b.x, evaluated *exactly* (floating
// filter + error-free expansion arithmetic). Exact zeros (ray through an edge or vertex) are
// decided by Simulation of Simplicity: q is moved to q + (δ, δ²) for an infinitesimal δ > 0,
// giving sign(P_a.y − P_b.y), then sign(P_b.x − P_a.x). This is a *real* perturbation of the
// ray applied identically in every tet, and the value depends only on the two vertices' own
// projections, so the two tets sharing a face always agree: a face is crossed iff its three
// directed edges have the same non-zero sign (+ = leaving through an outward face, − =
// entering). An edge parallel to the ray (P_a = P_b) has sign 0 and its faces are never
// crossed. Each tet then has exactly one exit face for each entry face, so rays through
// vertices and edges never leak, loop or count a segment twice. Crossing depths and scalars
// are barycentric (from the same orient values) combinations of the vertex depths, so they
// stay inside the face's range and consecutive segments share their endpoint exactly.
//
// The traced object is the whole line o + t·d; segments are clipped to [tMin, tMax], so a near
// plane inside the mesh starts in the containing tet instead of dropping cells.
// Requirements: positively oriented tets (signedVolume > 0), an active scalar field.
#pragma once

#include <cstdint>
#include <glm/vec3.hpp>
#include <memory>
#include <span>
#include <vector>

#include "core/camera.h"
#include "core/tet_mesh.h"

namespace tetrast::reference {

// One piece of a ray inside one tet: parameter interval, scalar at both ends, and (when the
// tracer was built with vertex gradients) the interpolated per-vertex gradient at both ends.
struct Segment {
    double t0, t1;  // ray parameter (distance along the unit direction), t0 <= t1
    double s0, s1;  // scalar at t0, t1
    uint32_t tet;
    glm::dvec3 g0{0.0}, g1{0.0};  // vertex-gradient interpolation (lighting), else zero
};

struct TraceStats {
    uint64_t entries = 0;       // boundary entries found along the line
    uint64_t steps = 0;         // tets visited (including clipped ones)
    uint64_t walkFailures = 0;  // a tet without exit face / step limit (should stay 0)
};

struct TracerOptions {
    // Per-vertex gradients for volume lighting: volume-weighted mean of the incident tets'
    // scalar gradients, normalised (zero stays zero); interpolated barycentrically.
    bool vertexGradients = false;
};

class Tracer {
  public:
    // Builds the Embree scene; throws InputError for an empty mesh, a mesh without scalar, a
    // non-positive tet (element = tet index) or a face shared by more than two tets.
    explicit Tracer(const TetMesh& mesh, const TracerOptions& opt = {});
    ~Tracer();
    Tracer(const Tracer&) = delete;
    Tracer& operator=(const Tracer&) = delete;

    // Appends the segments of the line origin + t·dir (dir unit length) clipped to
    // [tMin, tMax], in increasing t. Thread safe.
    void trace(const glm::dvec3& origin, const glm::dvec3& dir, double tMin, double tMax,
               std::vector<Segment>& out, TraceStats& stats) const;

    const TetMesh& mesh() const { return mesh_; }
    const MeshTopology& topology() const { return topo_; }
    // Scalar gradient of a tet (constant inside it).
    glm::dvec3 tetGradient(uint32_t tet) const;
    size_t boundaryFaceCount() const { return topo_.boundary.size(); }

  private:
    struct Embree;
    friend struct TracerAccess;
    const TetMesh& mesh_;
    MeshTopology topo_;
    std::vector<glm::dvec3> vertexGradient_;
    std::unique_ptr<Embree> embree_;
    Bounds3 bounds_;
    double boxMargin_ = 0;
};

namespace detail {
// Exact sign of a.x·b.y − a.y·b.x (filter + expansion arithmetic), before the tie rule.
int orientSignExact(double ax, double ay, double bx, double by);
// Sign with the Simulation-of-Simplicity tie rule described above (0 only when a == b).
int edgeSign(double ax, double ay, double bx, double by);
}  // namespace detail

}  // namespace tetrast::reference
