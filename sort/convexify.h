// sort::convexify — the convexification of the seed paper (§6): the exterior volume between
// the mesh boundary and a convex container (its bounding box, or the box cut by the boundary
// triangles' planes that support the mesh — the convex hull where its facets are boundary
// triangles) is cut into convex auxiliary cells by planes through boundary triangles.
// Formulated as a binary space partition of the container over the boundary triangles: a
// region is split until no boundary fragment crosses its interior; the leaves outside the
// mesh are the auxiliary cells. Cut choice (§6.2): candidates are drawn from the fragments
// of triangles at a concavity of the exterior (a neighbouring triangle bends behind the
// triangle's plane) while the region has such fragments, and among `cutCandidates` random
// candidates the one whose plane straddles the fewest other fragments wins. Because a BSP
// plane also splits exterior parts that needed no cut (the seed cuts one connected
// sub-volume only), neighbouring exterior leaves whose union is convex are merged again
// afterwards (exact test: each cell's vertices inside the other's face planes). The cells
// join the cell graph (faces to the tets' boundary faces they touch and to each other), are
// never drawn, and plain MPVO orders the extended graph; its cycles through auxiliary cells
// are ordered by the tets' exterior relations (sort/sorter.h, "Cycles").
//
// With SortOptions::exteriorCuts the BSP leaves outside the mesh are only atoms of the
// exterior, and the seed's own loop (§6.1) runs on them (sort/convexify_exterior.cpp): one
// connected sub-volume at a time is cut by the plane of a boundary triangle that does not
// support it, only that sub-volume is cut, and disconnected parts are separated for free;
// the convex-union merge then runs on the resulting sub-volumes. On SPX this gives about as
// many cells as the BSP (bench/RESULTS.md), so the BSP stays the default.
#pragma once

#include <cstddef>
#include <glm/vec3.hpp>
#include <vector>

#include "core/tet_mesh.h"
#include "sort/cell_graph.h"
#include "sort/sorter.h"

namespace tetrast::sort {

struct ConvexifyResult {
    size_t auxCells = 0;         // convex exterior cells added to the graph
    size_t auxFaces = 0;         // graph faces added (aux–tet and aux–aux)
    size_t auxTetFaces = 0;      // of those, aux–tet
    size_t cuts = 0;             // splitting planes applied
    size_t leaves = 0;           // BSP leaves (exterior + interior)
    size_t exteriorLeaves = 0;   // BSP leaves outside the mesh (before merging)
    size_t droppedContacts = 0;  // contacts below SortOptions::minContactRelative
    size_t merges = 0;           // pairs of exterior leaves merged (convex union)
    // Exterior-only cutting (SortOptions::exteriorCuts):
    size_t exteriorCuts = 0;       // planes applied to one sub-volume
    size_t separations = 0;        // disconnected sub-volumes split off for free
    size_t atoms = 0;              // convex atoms the sub-volumes consist of, after the cuts
    size_t rejectedCuts = 0;       // candidate planes with only slivers behind them (skipped)
    size_t boundaryTriangles = 0;  // boundary faces of the mesh
    double averageAuxFaces = 0;    // polygon faces per auxiliary cell
    bool alreadyConvex = false;    // topology says convex: nothing added
    size_t containerPlanes = 0;    // hull container: supporting boundary planes used
    double containerVolume = 0;    // volume of the convex container
    double exteriorVolume = 0;     // total volume of the auxiliary cells
    double interiorVolume = 0;     // total volume of the leaves inside the mesh (≈ mesh volume)
    size_t conflictingLeaves = 0;  // leaves touching boundary triangles from both sides
                                   // (classified by winding number)
    // Per auxiliary cell (id − tetCount) its face polygons (for checks and tests).
    std::vector<std::vector<std::vector<glm::dvec3>>> auxCellFaces;
};

// Extends `g` (buildTetGraph(mesh, topo)) with the auxiliary cells and calls g.finalize().
ConvexifyResult convexify(const TetMesh& mesh, const MeshTopology& topo, const SortOptions& options,
                          CellGraph& g);

}  // namespace tetrast::sort
