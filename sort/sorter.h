// sort::Sorter — visibility-ordering services (docs/algorithms.md §6).
// Each method does its view-independent preprocessing once (centroids, face planes,
// adjacency, convexification) and then returns a back-to-front permutation of the tets
// per frame:
//   centroid   depth of the cell centroid along the view direction (orthographic) or
//              squared distance from the eye (perspective); LSD radix sort of 32-bit keys,
//              ties in tet index order. The baseline (what VTK's vtkCellCenterDepthSort does).
//   mpvo       Williams' MPVO (convexification paper §3): every shared face directs an edge
//              by the eye's side of the face plane (orthographic: sign of normal · view
//              direction); Kahn's algorithm with a FIFO seeded in index order emits back to
//              front in linear time. Correct for convex, acyclic meshes.
//   mpvonc     Williams' MPVO for non-convex meshes: the depth-first MPVO (emit a cell after
//              every cell behind it) started from the cells with front-facing boundary faces,
//              farthest face centroid first, so disconnected parts are laid down roughly back
//              to front. A heuristic; it can be wrong.
//   convexify  the seed's convexification (§6): the exterior between the boundary and the
//              convex container is cut into convex auxiliary cells (sort/convexify.h), cut
//              planes through triangles at concavities, neighbouring cells with a convex
//              union merged; they join the graph, never the output, and plain MPVO runs on
//              the extended graph. SortOptions::exteriorCuts: the seed's exterior-only
//              cutting instead of the BSP of the whole container.
// Cycles (any graph method): cells left when the traversal stalls are split into strongly
// connected components (iterative Tarjan), laid out in topological order. A component with
// auxiliary cells (convexify) is usually no cycle of the tets: the relations through a large
// convex auxiliary cell join rays that do not exist (it lies behind one tet on one ray and in
// front of another on a different ray), and on SPX every view has such components. There the
// auxiliary cells are dropped and the component's tets are ordered by their shared faces
// plus the exterior relations of their boundary faces (exteriorRelations in
// sort/cell_graph.h: pairs realised by rays, found by overlap of the faces' projections;
// quadratic in the component's boundary faces at worst, a sweep over x in practice). What is
// still cyclic, and every component of tets only, goes to the documented fall-back (used
// instead of the seed's MPVO-C): Kahn's algorithm taking the farthest ready cell first and,
// when every remaining cell waits on a predecessor, forcing out the farthest remaining cell
// (breaking the cycle edges into it). Stats count components, cells, the components ordered
// exactly and the forced cells; cycleTetMask() marks the tets of the components the fall-back
// had to break, so the checker can tell the inversions it causes from those of the order
// itself (CheckOptions::cycleTets).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/camera.h"
#include "core/tet_mesh.h"

namespace tetrast::sort {

enum class Method { Centroid, Mpvo, Mpvonc, Convexify };

// "centroid", "mpvo", "mpvonc", "convexify"; throws InputError listing the names.
Method parseMethod(std::string_view name);
std::string_view methodName(Method m);

// convexify's convex container (seed §6.1): the bounding box, or the convex hull (the box
// cut by every boundary-triangle plane with the whole mesh behind it).
enum class Container { Box, Hull };

struct SortOptions {
    int cutCandidates = 10;  // convexify: random cut candidates per cut (>= 1), seed §6.2
    uint64_t seed = 1;       // convexify: candidate choice (deterministic for a seed)
    // convexify: vertices closer than this (relative to the bounding-box diagonal) to a
    // cutting plane count as on it (seed §6). Larger values merge near-coplanar boundary
    // triangles but let leaves straddle the boundary: on SPX, 1e-6 leaves 0.5 % of the mesh
    // volume in "outside" leaves, 1e-9 partitions the box exactly.
    double snapRelative = 1e-9;
    Container container = Container::Hull;  // convexify
    // convexify, hull container: also cut the box by the facets of the true convex hull of
    // the boundary vertices (incremental hull), not only by the supporting boundary
    // triangles' planes; then the container is the convex hull (seed §6.1 step 3). Off by
    // default: on SPX it shrinks the container from 232 to 174 but saves only ~1 % of the
    // cells, and leaves 2 cells convex only to ~1e-8 of the diagonal (bench/RESULTS.md).
    bool trueHull = false;
    // convexify: the seed's exterior-only cutting (§6.1) instead of the BSP of the whole
    // container: one connected sub-volume of the exterior is cut at a time and disconnected
    // parts are separated for free (sort/convexify.h). Off by default: on SPX it gives
    // about as many cells as the BSP at a higher preprocessing cost (bench/RESULTS.md), and
    // its cells are convex only to ~2e-7 of the diagonal (slivers thinner than the snap
    // distance).
    bool exteriorCuts = false;
    // convexify: merge neighbouring exterior cells whose union is convex (sort/convexify.h);
    // the BSP leaves, or the sub-volumes of the exterior-only cutting.
    bool mergeAuxCells = true;
    // convexify: draw cut candidates only from triangles at a concavity of the exterior
    // (a neighbour bends behind the triangle's plane; seed §6.2) while the region has any.
    bool concavityCuts = true;
    // convexify: graph faces of auxiliary cells whose contact area is below this (relative
    // to the squared bounding-box diagonal) are dropped.
    double minContactRelative = 0.0;
};

struct SortStats {
    size_t cells = 0;                // tets ordered per frame
    size_t auxCells = 0;             // auxiliary (never drawn) cells in the graph
    size_t auxFaces = 0;             // graph faces joining auxiliary cells (to tets and each other)
    size_t cuts = 0;                 // convexify: cutting planes applied
    size_t exteriorLeaves = 0;       // convexify: exterior BSP leaves before merging
    size_t merges = 0;               // convexify: leaf pairs merged into one convex cell
    size_t exteriorCuts = 0;         // convexify: cuts of one sub-volume (exteriorCuts)
    size_t separations = 0;          // convexify: disconnected sub-volumes split off for free
    size_t droppedContacts = 0;      // convexify: contacts below minContactRelative
    double averageAuxCellFaces = 0;  // convexify: polygon faces per auxiliary cell
    size_t cycles = 0;               // last frame: strongly connected components with > 1 cell
    size_t cellsInCycles = 0;        // last frame: cells (tets + auxiliary) in those components
    size_t tetsInCycles = 0;         // last frame: tets among them
    size_t tetOnlyCycles = 0;        // last frame: components without auxiliary cells
    size_t forcedCells = 0;          // last frame: cells emitted with an unmet cycle edge
    size_t resolvedCycles = 0;       // last frame: components with auxiliary cells whose tets
                                     // the exterior relations ordered without forcing
    double preprocessSeconds = 0;    // view-independent preprocessing, once per Sorter
    double sortSeconds = 0;          // last frame
};

class Sorter {
  public:
    virtual ~Sorter() = default;
    Method method() const { return method_; }
    // Writes a back-to-front permutation of [0, tetCount) into `order` (its storage is
    // reused across frames). Deterministic: the same camera gives the same order for any
    // thread count. The camera must be valid (Camera::validate).
    virtual void sort(const Camera& camera, std::vector<uint32_t>& order) = 0;
    const SortStats& stats() const { return stats_; }
    // Last frame: per tet 1 when it lies in a strongly connected component the cycle
    // fall-back had to break (a cycle of tets remained; its place came from the fall-back),
    // else 0; empty when the frame had none (and always for centroid). Feeds
    // CheckOptions::cycleTets.
    const std::vector<uint8_t>& cycleTetMask() const { return cycleMask_; }

  protected:
    explicit Sorter(Method m) : method_(m) {}
    Method method_;
    SortStats stats_;
    std::vector<uint8_t> cycleMask_;
};

// Builds the sorter for `mesh` (positively oriented tets are not required: face planes are
// oriented by the opposite vertex). `topo` must be buildTopology(mesh). The sorter copies
// what it needs; mesh and topo may be dropped afterwards.
std::unique_ptr<Sorter> makeSorter(Method method, const TetMesh& mesh, const MeshTopology& topo,
                                   const SortOptions& options = {});

// Sorters kept across frames: the renderers sort the same mesh every frame, and building a
// sorter (cell graph, face planes, convexification) costs more than a frame's sort. A
// SorterCache (tetra::RenderContext owns one) keys on the mesh and topology CONTENT
// (positions, tets, neighbours, boundary faces, the convex flag: exact comparison, no hashing,
// so a mesh edited in place or a new mesh at the same address is a miss), the method and every
// SortOptions field; it keeps the most recently used `capacity` sorters. A lease holds the
// entry's lock for as long as it lives, so concurrent renders of one mesh sort one after the
// other (a sorter's per-frame buffers are not shared); renders of different meshes do not
// wait for each other.
inline constexpr size_t kSorterCacheEntries = 4;
class SorterCache;
class SorterLease {
  public:
    SorterLease(SorterLease&&) noexcept;
    SorterLease& operator=(SorterLease&&) noexcept;
    ~SorterLease();
    Sorter& operator*() const { return *sorter_; }
    Sorter* operator->() const { return sorter_; }
    bool built() const { return built_; }  // true when this call built the sorter (a miss)
    struct Impl;                           // the cache entry (sort/sorter_cache.cpp)

  private:
    friend class SorterCache;
    SorterLease(std::shared_ptr<Impl> impl, Sorter* s, bool built);
    std::shared_ptr<Impl> impl_;
    Sorter* sorter_ = nullptr;
    bool built_ = false;
};

class SorterCache {
  public:
    explicit SorterCache(size_t capacity = kSorterCacheEntries);
    ~SorterCache();
    SorterCache(const SorterCache&) = delete;
    SorterCache& operator=(const SorterCache&) = delete;
    // makeSorter through the cache (same validation and errors; a refused input leaves no
    // entry).
    SorterLease lease(Method method, const TetMesh& mesh, const MeshTopology& topo,
                      const SortOptions& options = {});
    size_t size() const;
    size_t capacity() const { return capacity_; }
    size_t hits() const;
    size_t misses() const;
    void clear();  // leases in use keep their entry alive

  private:
    struct State;
    size_t capacity_;
    std::unique_ptr<State> state_;
};

// The centroid depth key of a point: larger is farther from the viewer (orthographic:
// distance along the view direction; perspective: squared distance from the eye).
double depthKey(const Camera& camera, const glm::dvec3& p);

}  // namespace tetrast::sort
