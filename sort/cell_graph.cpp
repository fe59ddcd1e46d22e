#include "sort/cell_graph.h"

#include <algorithm>
#include <glm/geometric.hpp>
#include <numeric>

#include "core/error.h"
#include "core/parallel.h"
#include "sort/sorter.h"

namespace tetrast::sort {

void CellGraph::addFace(uint32_t a, uint32_t b, const glm::dvec3& n, double d) {
    faceA.push_back(a);
    faceB.push_back(b);
    nx.push_back(n.x);
    ny.push_back(n.y);
    nz.push_back(n.z);
    nd.push_back(d);
}

void CellGraph::finalize() {
    TETRAST_CHECK_LE(faceA.size(), size_t{kNoTet});
    cellFaceStart.assign(size_t{cellCount} + 1, 0);
    for (size_t f = 0; f < faceA.size(); ++f) {
        TETRAST_CHECK_LT(faceA[f], cellCount);
        TETRAST_CHECK_LT(faceB[f], cellCount);
        ++cellFaceStart[size_t{faceA[f]} + 1];
        ++cellFaceStart[size_t{faceB[f]} + 1];
    }
    std::partial_sum(cellFaceStart.begin(), cellFaceStart.end(), cellFaceStart.begin());
    cellFaces.resize(cellFaceStart.back());
    std::vector<uint32_t> fill(cellFaceStart.begin(), cellFaceStart.end() - 1);
    cellNeighbor.resize(cellFaceStart.back());
    for (uint32_t f = 0; f < faceA.size(); ++f) {
        cellNeighbor[fill[faceA[f]]] = faceB[f];
        cellFaces[fill[faceA[f]]++] = f;
        cellNeighbor[fill[faceB[f]]] = faceA[f];
        cellFaces[fill[faceB[f]]++] = f;
    }
}

glm::dvec4 outwardFacePlane(const TetMesh& mesh, uint32_t t, int f) {
    const Tet& v = mesh.tets[t];
    const auto& lf = kTetFace[static_cast<size_t>(f)];
    const glm::dvec3 p0 = mesh.position(v[static_cast<size_t>(lf[0])]);
    const glm::dvec3 p1 = mesh.position(v[static_cast<size_t>(lf[1])]);
    const glm::dvec3 p2 = mesh.position(v[static_cast<size_t>(lf[2])]);
    glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
    // Outward means away from the opposite vertex, whatever the tet's orientation.
    if (glm::dot(n, mesh.position(v[static_cast<size_t>(f)]) - p0) > 0.0) n = -n;
    return {n, glm::dot(n, p0)};
}

CellGraph buildTetGraph(const TetMesh& mesh, const MeshTopology& topo) {
    TETRAST_CHECK_EQ(topo.neighbor.size(), mesh.tetCount());
    TETRAST_CHECK_LT(mesh.tetCount(), size_t{kNoTet});
    CellGraph g;
    g.tetCount = g.cellCount = static_cast<uint32_t>(mesh.tetCount());
    const size_t shared = (4 * mesh.tetCount() - topo.boundary.size()) / 2;
    for (auto* v : {&g.nx, &g.ny, &g.nz, &g.nd}) v->reserve(shared);
    g.faceA.reserve(shared);
    g.faceB.reserve(shared);
    g.centroid.resize(mesh.tetCount());
    for (uint32_t t = 0; t < g.tetCount; ++t) {
        const Tet& v = mesh.tets[t];
        g.centroid[t] = (mesh.position(v[0]) + mesh.position(v[1]) + mesh.position(v[2]) +
                         mesh.position(v[3])) *
                        0.25;
        for (int f = 0; f < 4; ++f) {
            const uint32_t n = topo.neighbor[t][static_cast<size_t>(f)];
            if (n == kNoTet) {
                const glm::dvec4 p = outwardFacePlane(mesh, t, f);
                const auto& lf = kTetFace[static_cast<size_t>(f)];
                g.boundaryTet.push_back(t);
                g.boundaryPlane.push_back(p);
                const std::array<glm::dvec3, 3> corners = {
                    mesh.position(v[static_cast<size_t>(lf[0])]),
                    mesh.position(v[static_cast<size_t>(lf[1])]),
                    mesh.position(v[static_cast<size_t>(lf[2])])};
                g.boundaryCentroid.push_back((corners[0] + corners[1] + corners[2]) / 3.0);
                g.boundaryCorners.push_back(corners);
            } else if (t < n) {
                const glm::dvec4 p = outwardFacePlane(mesh, t, f);
                g.addFace(t, n, glm::dvec3(p), p.w);
            }
        }
    }
    g.finalize();
    return g;
}

void faceSigns(const CellGraph& g, const Camera& camera, std::vector<int8_t>& sign) {
    const size_t nf = g.faceCount();
    sign.resize(nf);
    const double* nx = g.nx.data();
    const double* ny = g.ny.data();
    const double* nz = g.nz.data();
    const double* nd = g.nd.data();
    int8_t* out = sign.data();
    if (camera.projection == Projection::Perspective) {
        // Eye on B's side of the plane: B lies between the eye and A, so A goes first.
        const glm::dvec3 e = camera.eye;
        parallelFor(nf, 1 << 16, [&](size_t b, size_t end) {
            for (size_t f = b; f < end; ++f) {
                const double s = nx[f] * e.x + ny[f] * e.y + nz[f] * e.z - nd[f];
                out[f] = static_cast<int8_t>((s > 0.0) - (s < 0.0));
            }
        });
    } else {
        // The eye is at infinity against the view direction: its side is the sign of −n·v.
        const glm::dvec3 v = camera.viewDir();
        parallelFor(nf, 1 << 16, [&](size_t b, size_t end) {
            for (size_t f = b; f < end; ++f) {
                const double s = -(nx[f] * v.x + ny[f] * v.y + nz[f] * v.z);
                out[f] = static_cast<int8_t>((s > 0.0) - (s < 0.0));
            }
        });
    }
}

void kahnOrder(const CellGraph& g, std::span<const int8_t> sign, const Camera& camera,
               TraversalScratch& s, std::vector<uint32_t>& out, CycleCount& cycles) {
    const uint32_t n = g.cellCount;
    s.indegree.assign(n, 0);
    const uint32_t* fa = g.faceA.data();
    const uint32_t* fb = g.faceB.data();
    uint32_t* indeg = s.indegree.data();
    for (size_t f = 0; f < sign.size(); ++f) {
        if (sign[f] > 0)
            ++indeg[fb[f]];
        else if (sign[f] < 0)
            ++indeg[fa[f]];
    }
    out.clear();
    out.reserve(n);
    s.cyclic.clear();
    for (uint32_t c = 0; c < n; ++c)
        if (indeg[c] == 0) out.push_back(c);
    // `out` doubles as the FIFO: emitted cells are exactly the queue prefix.
    const uint32_t* start = g.cellFaceStart.data();
    const uint32_t* faces = g.cellFaces.data();
    for (size_t head = 0; head < out.size(); ++head) {
        const uint32_t c = out[head];
        for (uint32_t k = start[c]; k < start[c + 1]; ++k) {
            const uint32_t f = faces[k];
            const int8_t sg = sign[f];
            uint32_t next;
            if (sg > 0 && fa[f] == c)
                next = fb[f];
            else if (sg < 0 && fb[f] == c)
                next = fa[f];
            else
                continue;
            if (--indeg[next] == 0) out.push_back(next);
        }
    }
    if (out.size() == n) return;
    // Stalled: the rest contains cycles. Finish with the SCC traversal.
    s.state.assign(n, 0);
    for (uint32_t c : out) s.state[c] = 2;
    tarjanOrder(g, sign, camera, {}, s, out, cycles);
}

namespace {

// The "behind" relation per CSR slot (1 when the cell across the face is drawn before the
// slot's cell), computed per cell in parallel (each cell writes only its own slots), so the
// serial traversals read one byte and one neighbour per slot.
void markBehind(const CellGraph& g, std::span<const int8_t> sign, std::vector<uint8_t>& out) {
    const uint32_t* fa = g.faceA.data();
    const uint32_t* fb = g.faceB.data();
    const uint32_t* start = g.cellFaceStart.data();
    const uint32_t* faces = g.cellFaces.data();
    out.resize(g.cellFaces.size());
    uint8_t* behind = out.data();
    parallelFor(g.cellCount, 1 << 14, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c)
            for (uint32_t k = start[c]; k < start[c + 1]; ++k) {
                const uint32_t f = faces[k];
                const int8_t sg = sign[f];
                behind[k] = static_cast<uint8_t>((sg > 0 && fb[f] == c) || (sg < 0 && fa[f] == c));
            }
    });
}

// What the depth-first traversals read per cell: its CSR slots, and per slot the neighbour
// and the "behind" byte.
struct SlotView {
    const uint32_t* start;
    const uint32_t* nbr;
    const uint8_t* behind;
};

// One frame's traversal: inputs, scratch, output and the cell states (0 unvisited, 1 on the
// SCC stack / call path, 2 emitted, 3 in the component being broken).
struct Traversal {
    const CellGraph& g;
    std::span<const int8_t> sign;
    const Camera& camera;
    TraversalScratch& s;
    std::vector<uint32_t>& out;
    CycleCount& cycles;
    SlotView v;
    uint8_t* state;
    uint32_t counter = 0;  // Tarjan's visit index
};

enum class Scan { Descend, Finished, Stop };

// Continues the scan of cell c's slots (c on top of the call stack, from its saved position)
// for a neighbour behind c: Descend with `pred` the first unvisited one (the position after
// it saved), Stop when onPath(pred) returns false for a neighbour on the path / SCC stack
// (state 1), Finished when the slots are exhausted.
template <class OnPath>
inline Scan scanBehind(SlotView v, const uint8_t* state, TraversalScratch& s, uint32_t c,
                       uint32_t& pred, OnPath onPath) {
    uint32_t pos = s.callPos.back();
    const uint32_t end = v.start[c + 1];
    while (pos < end) {
        const uint32_t k = pos++;
        if (!v.behind[k]) continue;
        pred = v.nbr[k];
        if (state[pred] == 0) {
            s.callPos.back() = pos;
            return Scan::Descend;
        }
        if (state[pred] == 1 && !onPath(pred)) return Scan::Stop;
    }
    return Scan::Finished;
}

// Kahn's algorithm over `cells` (state 3) and the edges (local indices into `cells`, "from is
// drawn before to"), taking the farthest ready cell first (max-heap on the centroid key, ties
// by lower index); when every remaining cell still waits for a predecessor, the farthest
// remaining cell is forced out, which breaks the cycle edges into it. Only cycle edges are
// violated. Emits into w.out (state 2); returns the number of forced cells.
size_t emitFarthestFirst(Traversal& w, const std::vector<uint32_t>& cells,
                         std::vector<std::pair<uint32_t, uint32_t>>& edges) {
    const CellGraph& g = w.g;
    uint8_t* state = w.state;
    const size_t size = cells.size();
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    std::vector<uint32_t> start(size + 1, 0), in(size, 0);
    for (const auto& e : edges) ++start[e.first + 1], ++in[e.second];
    for (size_t i = 0; i < size; ++i) start[i + 1] += start[i];
    using Entry = std::pair<double, uint32_t>;          // (key, local index)
    auto later = [&](const Entry& a, const Entry& b) {  // heap order: farthest, lower index
        return a.first < b.first || (a.first == b.first && cells[a.second] > cells[b.second]);
    };
    std::vector<Entry> ready, all;
    ready.reserve(size);
    all.reserve(size);
    for (uint32_t i = 0; i < size; ++i) {
        const Entry e{depthKey(w.camera, g.centroid[cells[i]]), i};
        all.push_back(e);
        if (in[i] == 0) ready.push_back(e);
    }
    std::make_heap(ready.begin(), ready.end(), later);
    std::make_heap(all.begin(), all.end(), later);
    size_t forced = 0;
    for (size_t emitted = 0; emitted < size; ++emitted) {
        uint32_t i = kNoTet;
        while (!ready.empty() && i == kNoTet) {
            std::pop_heap(ready.begin(), ready.end(), later);
            if (state[cells[ready.back().second]] == 3) i = ready.back().second;
            ready.pop_back();
        }
        if (i == kNoTet) {
            // Stalled inside the cycle: force out the farthest remaining cell.
            while (state[cells[all.front().second]] != 3) {
                std::pop_heap(all.begin(), all.end(), later);
                all.pop_back();
            }
            i = all.front().second;
            ++forced;
        }
        state[cells[i]] = 2;
        w.out.push_back(cells[i]);
        for (uint32_t k = start[i]; k < start[i + 1]; ++k) {
            const uint32_t j = edges[k].second;
            if (state[cells[j]] == 3 && --in[j] == 0) {
                ready.push_back({depthKey(w.camera, g.centroid[cells[j]]), j});
                std::push_heap(ready.begin(), ready.end(), later);
            }
        }
    }
    return forced;
}

// The graph edges among `cells` (state 3) as local index pairs; `local` maps a cell to its
// index in `cells`.
void componentEdges(const Traversal& w, const std::vector<uint32_t>& cells,
                    const std::vector<uint32_t>& local,
                    std::vector<std::pair<uint32_t, uint32_t>>& edges) {
    const CellGraph& g = w.g;
    const uint32_t* fa = g.faceA.data();
    const uint32_t* fb = g.faceB.data();
    for (uint32_t i = 0; i < cells.size(); ++i) {
        const uint32_t c = cells[i];
        for (uint32_t k = g.cellFaceStart[c]; k < g.cellFaceStart[c + 1]; ++k) {
            const uint32_t f = g.cellFaces[k];
            const int8_t sg = w.sign[f];
            const uint32_t next = sg > 0 && fa[f] == c   ? fb[f]
                                  : sg < 0 && fb[f] == c ? fa[f]
                                                         : kNoTet;
            if (next != kNoTet && w.state[next] == 3) edges.push_back({i, local[next]});
        }
    }
}

// Fall-back for a strongly connected component (the top `size` cells of the SCC stack from
// `first`). Auxiliary cells are never drawn, and a cycle through them need not be one of the
// tets: the relations through an auxiliary cell compose rays that do not exist (a large
// convex cell is behind one tet on one ray and in front of another on a different one). So
// when the component has auxiliary cells, they are emitted first and dropped, and its tets
// are ordered by their shared faces plus the exterior relations between their boundary
// faces (exteriorRelations: realised by rays), which together order every consecutive pair
// of the component's tets along any ray. What remains cyclic (or a component of tets only)
// is broken by emitFarthestFirst; only then are the cells reported as cyclic (s.cyclic).
void breakComponent(Traversal& w, size_t first, size_t size) {
    const CellGraph& g = w.g;
    TraversalScratch& s = w.s;
    s.comp.assign(s.sccStack.begin() + static_cast<std::ptrdiff_t>(first), s.sccStack.end());
    for (uint32_t c : s.comp) w.state[c] = 3;  // in this component, not yet emitted
    ++w.cycles.components;
    w.cycles.cells += size;
    std::vector<uint32_t> cells;
    for (uint32_t c : s.comp)
        if (c < g.tetCount) cells.push_back(c);
    w.cycles.tets += cells.size();
    const bool aux = cells.size() < size;
    if (aux) {
        for (uint32_t c : s.comp)
            if (c >= g.tetCount) {
                w.state[c] = 2;
                w.out.push_back(c);
            }
    } else {
        ++w.cycles.tetOnly;
    }
    s.local.resize(g.cellCount);
    for (uint32_t i = 0; i < cells.size(); ++i) s.local[cells[i]] = i;
    std::vector<std::pair<uint32_t, uint32_t>> edges;
    componentEdges(w, cells, s.local, edges);
    if (aux && !cells.empty() && !g.boundaryCorners.empty()) {
        std::vector<uint32_t> faces;
        for (uint32_t b = 0; b < g.boundaryTet.size(); ++b)
            if (w.state[g.boundaryTet[b]] == 3) faces.push_back(b);
        std::vector<std::pair<uint32_t, uint32_t>> rel;
        exteriorRelations(g, w.camera, faces, rel);
        for (const auto& [ta, tb] : rel) edges.push_back({s.local[ta], s.local[tb]});
    }
    const size_t forced = emitFarthestFirst(w, cells, edges);
    w.cycles.forced += forced;
    if (aux && forced == 0) {
        ++w.cycles.resolved;
        return;
    }
    s.cyclic.insert(s.cyclic.end(), cells.begin(), cells.end());
}

// Emits the component whose root (low == index) has just finished: a single cell directly,
// a larger one through breakComponent; pops it off the SCC stack.
void emitComponent(Traversal& w, uint32_t root) {
    TraversalScratch& s = w.s;
    size_t first = s.sccStack.size();
    do {
        --first;
    } while (s.sccStack[first] != root);
    const size_t size = s.sccStack.size() - first;
    if (size == 1) {
        w.state[root] = 2;
        w.out.push_back(root);
    } else {
        breakComponent(w, first, size);
    }
    s.sccStack.resize(first);
}

// Tarjan's algorithm from r (iterative, following "behind" edges: predecessors are the
// cells drawn before c, i.e. behind it).
void tarjanFrom(Traversal& w, uint32_t r) {
    uint8_t* state = w.state;
    if (state[r] != 0) return;
    TraversalScratch& s = w.s;
    const uint32_t* start = w.v.start;
    auto push = [&](uint32_t v) {
        s.index[v] = s.low[v] = w.counter++;
        state[v] = 1;
        s.sccStack.push_back(v);
        s.callCell.push_back(v);
        s.callPos.push_back(start[v]);
    };
    push(r);
    while (!s.callCell.empty()) {
        const uint32_t c = s.callCell.back();
        uint32_t pred = kNoTet;
        const auto onStack = [&](uint32_t p) {
            s.low[c] = std::min(s.low[c], s.index[p]);
            return true;
        };
        if (scanBehind(w.v, state, s, c, pred, onStack) == Scan::Descend) {
            push(pred);
            continue;
        }
        s.callCell.pop_back();
        s.callPos.pop_back();
        if (s.low[c] == s.index[c]) emitComponent(w, c);
        if (!s.callCell.empty()) {
            const uint32_t parent = s.callCell.back();
            s.low[parent] = std::min(s.low[parent], s.low[c]);
        }
    }
}

// The fast path from r: a plain depth-first post-order. As long as no "behind" edge reaches
// a cell on the current path, every strongly connected component is a single cell and
// Tarjan's algorithm would emit exactly this post-order (its SCC stack is then the call path
// and low == index at every finish). Returns false at the first edge into the path (a
// cycle), leaving the path on s.callCell.
bool plainPostOrderFrom(SlotView v, uint8_t* state, TraversalScratch& s, std::vector<uint32_t>& out,
                        uint32_t r) {
    if (state[r] != 0) return true;
    const uint32_t* start = v.start;
    state[r] = 1;
    s.callCell.push_back(r);
    s.callPos.push_back(start[r]);
    while (!s.callCell.empty()) {
        const uint32_t c = s.callCell.back();
        uint32_t pred = kNoTet;
        // An edge into the path: a cycle.
        const Scan scan = scanBehind(v, state, s, c, pred, [](uint32_t) { return false; });
        if (scan == Scan::Stop) return false;
        if (scan == Scan::Descend) {
            state[pred] = 1;
            s.callCell.push_back(pred);
            s.callPos.push_back(start[pred]);
            continue;
        }
        s.callCell.pop_back();
        s.callPos.pop_back();
        state[c] = 2;
        out.push_back(c);
    }
    return true;
}

}  // namespace

void tarjanOrder(const CellGraph& g, std::span<const int8_t> sign, const Camera& camera,
                 std::span<const uint32_t> roots, TraversalScratch& s, std::vector<uint32_t>& out,
                 CycleCount& cycles) {
    const uint32_t n = g.cellCount;
    TETRAST_CHECK_EQ(s.state.size(), size_t{n});
    s.index.resize(n);
    s.low.resize(n);
    s.indegree.resize(n);
    s.sccStack.clear();
    s.callCell.clear();
    s.callPos.clear();
    markBehind(g, sign, s.behind);
    const SlotView v{g.cellFaceStart.data(), g.cellNeighbor.data(), s.behind.data()};
    uint8_t* state = s.state.data();
    // The plain post-order first: it saves the index / low / SCC-stack bookkeeping on the
    // (usual) acyclic frames. At the first cycle its traversal is undone and redone by
    // Tarjan's algorithm.
    const size_t outStart = out.size();
    bool acyclic = true;
    for (uint32_t r : roots)
        if (!(acyclic = plainPostOrderFrom(v, state, s, out, r))) break;
    for (uint32_t c = 0; acyclic && c < n; ++c) acyclic = plainPostOrderFrom(v, state, s, out, c);
    if (acyclic) return;
    // Undo: every cell the fast path touched was unvisited (0) on entry.
    for (size_t i = outStart; i < out.size(); ++i) state[out[i]] = 0;
    for (uint32_t c : s.callCell) state[c] = 0;
    out.resize(outStart);
    s.callCell.clear();
    s.callPos.clear();

    Traversal w{g, sign, camera, s, out, cycles, v, state};
    for (uint32_t r : roots) tarjanFrom(w, r);
    for (uint32_t c = 0; c < n; ++c) tarjanFrom(w, c);
}

}  // namespace tetrast::sort
