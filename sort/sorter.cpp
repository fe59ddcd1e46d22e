#include "sort/sorter.h"

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstring>
#include <glm/geometric.hpp>

#include "core/error.h"
#include "core/parallel.h"
#include "sort/cell_graph.h"
#include "sort/convexify.h"

namespace tetrast::sort {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

constexpr std::array<std::string_view, 4> kMethodNames = {"centroid", "mpvo", "mpvonc",
                                                          "convexify"};

// Monotone map of a float onto uint32 (ascending floats give ascending integers), then
// inverted so that an ascending radix sort yields farthest first.
inline uint32_t descendingKey(float f) {
    const uint32_t u = std::bit_cast<uint32_t>(f);
    const uint32_t asc = (u & 0x80000000u) ? ~u : (u | 0x80000000u);
    return ~asc;
}

class CentroidSorter final : public Sorter {
  public:
    CentroidSorter(const TetMesh& mesh) : Sorter(Method::Centroid) {
        const auto t0 = Clock::now();
        const size_t n = mesh.tetCount();
        TETRAST_CHECK_LT(n, size_t{kNoTet});
        cx_.resize(n);
        cy_.resize(n);
        cz_.resize(n);
        for (size_t t = 0; t < n; ++t) {
            const Tet& v = mesh.tets[t];
            const glm::dvec3 c = (mesh.position(v[0]) + mesh.position(v[1]) + mesh.position(v[2]) +
                                  mesh.position(v[3])) *
                                 0.25;
            cx_[t] = c.x;
            cy_[t] = c.y;
            cz_[t] = c.z;
        }
        stats_.cells = n;
        stats_.preprocessSeconds = secondsSince(t0);
    }

    void sort(const Camera& camera, std::vector<uint32_t>& order) override {
        const auto t0 = Clock::now();
        const size_t n = cx_.size();
        keys_.resize(n);
        keys2_.resize(n);
        order.resize(n);
        tmp_.resize(n);
        const double* x = cx_.data();
        const double* y = cy_.data();
        const double* z = cz_.data();
        uint32_t* k = keys_.data();
        if (camera.projection == Projection::Perspective) {
            const glm::dvec3 e = camera.eye;
            parallelFor(n, 1 << 16, [&](size_t b, size_t end) {
                for (size_t i = b; i < end; ++i) {
                    const double dx = x[i] - e.x, dy = y[i] - e.y, dz = z[i] - e.z;
                    k[i] = descendingKey(static_cast<float>(dx * dx + dy * dy + dz * dz));
                }
            });
        } else {
            const glm::dvec3 v = camera.viewDir();
            parallelFor(n, 1 << 16, [&](size_t b, size_t end) {
                for (size_t i = b; i < end; ++i)
                    k[i] = descendingKey(static_cast<float>(x[i] * v.x + y[i] * v.y + z[i] * v.z));
            });
        }
        radixSort(order);
        stats_.sortSeconds = secondsSince(t0);
    }

  private:
    // LSD radix sort of (key, index) in three stable passes of 11, 11 and 10 bits; the
    // indices start in ascending order, so equal keys stay in index order.
    void radixSort(std::vector<uint32_t>& order) {
        const size_t n = keys_.size();
        uint32_t* keyIn = keys_.data();
        uint32_t* keyOut = keys2_.data();
        uint32_t* idxIn = tmp_.data();
        uint32_t* idxOut = order.data();
        for (size_t i = 0; i < n; ++i) idxIn[i] = static_cast<uint32_t>(i);
        constexpr uint32_t kShift[3] = {0, 11, 22};
        constexpr uint32_t kMask[3] = {0x7FFu, 0x7FFu, 0x3FFu};
        // One pass over the keys builds all three histograms.
        std::array<std::array<uint32_t, 2048>, 3> hist{};
        for (size_t i = 0; i < n; ++i)
            for (size_t p = 0; p < 3; ++p) ++hist[p][(keyIn[i] >> kShift[p]) & kMask[p]];
        for (size_t p = 0; p < 3; ++p) {
            uint32_t sum = 0;
            for (uint32_t& h : hist[p]) {
                const uint32_t c = h;
                h = sum;
                sum += c;
            }
            auto& hp = hist[p];
            for (size_t i = 0; i < n; ++i) {
                const uint32_t key = keyIn[i];
                const uint32_t dst = hp[(key >> kShift[p]) & kMask[p]]++;
                keyOut[dst] = key;
                idxOut[dst] = idxIn[i];
            }
            std::swap(keyIn, keyOut);
            std::swap(idxIn, idxOut);
        }
        // After the last swap `idxIn` points at the sorted indices.
        if (idxIn != order.data()) std::memcpy(order.data(), idxIn, n * sizeof(uint32_t));
    }

    std::vector<double> cx_, cy_, cz_;
    std::vector<uint32_t> keys_, keys2_, tmp_;
};

class GraphSorter final : public Sorter {
  public:
    GraphSorter(Method m, const TetMesh& mesh, const MeshTopology& topo, const SortOptions& opt)
        : Sorter(m) {
        const auto t0 = Clock::now();
        graph_ = buildTetGraph(mesh, topo);
        if (m == Method::Convexify) {
            const ConvexifyResult r = convexify(mesh, topo, opt, graph_);
            stats_.auxCells = r.auxCells;
            stats_.auxFaces = r.auxFaces;
            stats_.cuts = r.cuts;
            stats_.exteriorLeaves = r.exteriorLeaves;
            stats_.merges = r.merges;
            stats_.exteriorCuts = r.exteriorCuts;
            stats_.separations = r.separations;
            stats_.droppedContacts = r.droppedContacts;
            stats_.averageAuxCellFaces = r.averageAuxFaces;
        }
        stats_.cells = mesh.tetCount();
        stats_.preprocessSeconds = secondsSince(t0);
    }

    void sort(const Camera& camera, std::vector<uint32_t>& order) override {
        const auto t0 = Clock::now();
        faceSigns(graph_, camera, sign_);
        CycleCount cycles;
        std::vector<uint32_t>& cells = graph_.cellCount == graph_.tetCount ? order : cells_;
        if (method_ == Method::Mpvonc) {
            mpvoncRoots(camera);
            scratch_.state.assign(graph_.cellCount, 0);
            scratch_.cyclic.clear();
            cells.clear();
            cells.reserve(graph_.cellCount);
            tarjanOrder(graph_, sign_, camera, roots_, scratch_, cells, cycles);
        } else {
            kahnOrder(graph_, sign_, camera, scratch_, cells, cycles);
        }
        TETRAST_CHECK_EQ(cells.size(), size_t{graph_.cellCount});
        if (&cells != &order) {
            // Auxiliary cells only constrain the order; they are never drawn.
            order.clear();
            order.reserve(graph_.tetCount);
            for (uint32_t c : cells)
                if (c < graph_.tetCount) order.push_back(c);
        }
        cycleMask_.clear();
        if (!scratch_.cyclic.empty()) {
            cycleMask_.assign(graph_.tetCount, 0);
            for (uint32_t c : scratch_.cyclic)
                if (c < graph_.tetCount) cycleMask_[c] = 1;
        }
        stats_.cycles = cycles.components;
        stats_.cellsInCycles = cycles.cells;
        stats_.tetsInCycles = cycles.tets;
        stats_.tetOnlyCycles = cycles.tetOnly;
        stats_.forcedCells = cycles.forced;
        stats_.resolvedCycles = cycles.resolved;
        stats_.sortSeconds = secondsSince(t0);
    }

  private:
    // Williams' MPVONC start cells: cells with a boundary face the eye sees from outside,
    // farthest face centroid first (ties: boundary face order, i.e. tet index order).
    void mpvoncRoots(const Camera& camera) {
        rootKey_.clear();
        const bool persp = camera.projection == Projection::Perspective;
        const glm::dvec3 v = camera.viewDir();
        for (size_t i = 0; i < graph_.boundaryTet.size(); ++i) {
            const glm::dvec4& p = graph_.boundaryPlane[i];
            const glm::dvec3 n(p);
            const double side = persp ? glm::dot(n, camera.eye) - p.w : -glm::dot(n, v);
            if (side > 0.0)
                rootKey_.push_back(
                    {depthKey(camera, graph_.boundaryCentroid[i]), graph_.boundaryTet[i]});
        }
        std::stable_sort(rootKey_.begin(), rootKey_.end(),
                         [](const auto& a, const auto& b) { return a.first > b.first; });
        roots_.resize(rootKey_.size());
        for (size_t i = 0; i < rootKey_.size(); ++i) roots_[i] = rootKey_[i].second;
    }

    CellGraph graph_;
    std::vector<int8_t> sign_;
    TraversalScratch scratch_;
    std::vector<uint32_t> cells_, roots_;
    std::vector<std::pair<double, uint32_t>> rootKey_;
};

}  // namespace

Method parseMethod(std::string_view name) {
    for (size_t i = 0; i < kMethodNames.size(); ++i)
        if (name == kMethodNames[i]) return static_cast<Method>(i);
    throw InputError(fmt::format(
        "unknown sort method '{}' (expected one of: centroid, mpvo, mpvonc, convexify)", name));
}

std::string_view methodName(Method m) { return kMethodNames[static_cast<size_t>(m)]; }

double depthKey(const Camera& camera, const glm::dvec3& p) {
    if (camera.projection == Projection::Perspective) {
        const glm::dvec3 d = p - camera.eye;
        return glm::dot(d, d);
    }
    return glm::dot(p, camera.viewDir());
}

std::unique_ptr<Sorter> makeSorter(Method method, const TetMesh& mesh, const MeshTopology& topo,
                                   const SortOptions& options) {
    if (topo.neighbor.size() != mesh.tetCount())
        throw InputError("sort: topology does not belong to the mesh (run buildTopology)");
    if (options.cutCandidates < 1)
        throw InputError(
            fmt::format("sort: --cut-candidates must be >= 1, got {}", options.cutCandidates));
    if (!(options.snapRelative >= 0.0 && options.snapRelative < 1e-2))
        throw InputError(
            fmt::format("sort: convexify snap must be in [0, 0.01), got {}", options.snapRelative));
    if (!(options.minContactRelative >= 0.0 && options.minContactRelative < 1e-2))
        throw InputError(fmt::format("sort: convexify minimum contact must be in [0, 0.01), got {}",
                                     options.minContactRelative));
    if (method == Method::Centroid) return std::make_unique<CentroidSorter>(mesh);
    return std::make_unique<GraphSorter>(method, mesh, topo, options);
}

}  // namespace tetrast::sort
