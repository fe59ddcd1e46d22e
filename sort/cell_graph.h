// sort::CellGraph — the view-independent part of MPVO (convexification paper §3): cells
// (tets first, then auxiliary cells) joined by faces, each face with its plane oriented
// from side A into side B. Per frame, the eye's side of each plane directs the face's
// edge ("A is drawn before B" when the eye is on B's side); graph traversals then emit a
// back-to-front order. Used by the mpvo / mpvonc / convexify sorters and their tests.
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <span>
#include <vector>

#include "core/camera.h"
#include "core/tet_mesh.h"

namespace tetrast::sort {

struct CellGraph {
    uint32_t tetCount = 0;
    uint32_t cellCount = 0;  // tets [0, tetCount), auxiliary cells [tetCount, cellCount)

    // Faces, SoA. Plane n·x = d with n pointing from A's side into B's side.
    std::vector<uint32_t> faceA, faceB;
    std::vector<double> nx, ny, nz, nd;
    // Per cell the faces it takes part in (CSR; filled by finalize()).
    std::vector<uint32_t> cellFaceStart, cellFaces;
    // Per CSR slot, the cell on the other side of cellFaces[k] (filled by finalize()), so the
    // traversals need not look faceA / faceB up.
    std::vector<uint32_t> cellNeighbor;
    std::vector<glm::dvec3> centroid;  // per cell (auxiliary: mean of its vertices)

    // Boundary faces of tets that have no partner in the graph (mpvonc's start cells):
    // outward plane (xyz = n, w = d), the face centroid and its corners.
    std::vector<uint32_t> boundaryTet;
    std::vector<glm::dvec4> boundaryPlane;
    std::vector<glm::dvec3> boundaryCentroid;
    std::vector<std::array<glm::dvec3, 3>> boundaryCorners;

    size_t faceCount() const { return faceA.size(); }
    void addFace(uint32_t a, uint32_t b, const glm::dvec3& n, double d);
    void finalize();  // builds the CSR lists from faceA / faceB
};

// The tet graph: one face per shared tet face (plane from the lower-index tet's outward
// normal), and the unshared faces as boundary faces. Orientation of each face plane comes
// from the opposite vertex, so inverted tets are handled.
CellGraph buildTetGraph(const TetMesh& mesh, const MeshTopology& topo);

// The outward plane of local face f of tet t: xyz = normal (not unit), w = d.
glm::dvec4 outwardFacePlane(const TetMesh& mesh, uint32_t t, int f);

// Per-frame edge directions: sign[f] = +1 when A is drawn before B, −1 when B before A,
// 0 when the face plane contains the eye (perspective) or the view direction (ortho).
void faceSigns(const CellGraph& g, const Camera& camera, std::vector<int8_t>& sign);

// Per-frame relations through the exterior between boundary faces of the mesh (indices into
// g.boundaryTet): for every pair of a face fa the eye sees from outside (front-facing) and a
// face fb it sees from inside (back-facing), of different tets, whose screen projections
// overlap with positive area and where fa lies farther from the eye than fb at a point of
// the overlap, appends (tet of fa, tet of fb): a ray leaves fb's tet through fb and later
// enters fa's tet through fa, so fa's tet is drawn first. Every pair appended is realised by
// a ray; together with the shared faces they contain every consecutive pair of tets along
// every ray. Faces crossing the eye plane (perspective) are left out.
void exteriorRelations(const CellGraph& g, const Camera& camera, std::span<const uint32_t> faces,
                       std::vector<std::pair<uint32_t, uint32_t>>& out);

// Cycle bookkeeping of one traversal.
struct CycleCount {
    size_t components = 0;  // strongly connected components with > 1 cell
    size_t cells = 0;       // cells in them
    size_t tets = 0;        // tets among those cells
    size_t forced = 0;      // cells emitted before all their in-component predecessors
    size_t tetOnly = 0;     // components of tets only (cycles of the mesh itself, no
                            // auxiliary cell involved)
    size_t resolved = 0;    // components with auxiliary cells whose tets the exterior
                            // relations ordered without forcing (the cycle ran through
                            // auxiliary cells only)
};

// Reusable per-frame buffers.
struct TraversalScratch {
    std::vector<uint32_t> indegree, queue, index, low, sccStack, callCell, callPos, comp, local;
    std::vector<uint8_t> state;
    // Per CSR slot of the frame: 1 when the cell across the face lies behind the slot's cell
    // (is drawn before it), filled by tarjanOrder in parallel before its serial traversal.
    std::vector<uint8_t> behind;
    std::vector<double> key;
    // The tets of every component the fall-back had to break (a cycle of tets remained),
    // appended by tarjanOrder (the caller clears it per frame; kahnOrder does).
    std::vector<uint32_t> cyclic;
};

// Kahn's algorithm (FIFO seeded with in-degree-0 cells in index order); cells it cannot
// reach (cycles and what lies in front of them) are finished by tarjanOrder. Appends every
// cell to `out` back to front.
void kahnOrder(const CellGraph& g, std::span<const int8_t> sign, const Camera& camera,
               TraversalScratch& s, std::vector<uint32_t>& out, CycleCount& cycles);

// Depth-first MPVO with cycle detection (Tarjan's algorithm following "behind" edges, so a
// strongly connected component is emitted after everything behind it). Starts from each
// cell of `roots` in turn, then from every remaining cell in index order; skips cells with
// s.state[c] == 2 (already emitted), whose state the caller initialises. Components with
// more than one cell are counted and ordered as sort/sorter.h ("Cycles") describes: with
// auxiliary cells by the tets' shared faces and exteriorRelations, what stays cyclic (and
// components of tets only) farthest first with forcing.
void tarjanOrder(const CellGraph& g, std::span<const int8_t> sign, const Camera& camera,
                 std::span<const uint32_t> roots, TraversalScratch& s, std::vector<uint32_t>& out,
                 CycleCount& cycles);

}  // namespace tetrast::sort
