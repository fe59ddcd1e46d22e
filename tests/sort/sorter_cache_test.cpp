// sort::SorterCache (sorters kept across frames, keyed on the mesh content) and the order
// the depth-first MPVO emits, pinned against an independent recursive model.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <glm/geometric.hpp>
#include <thread>

#include "core/error.h"
#include "core/parallel.h"
#include "sort/cell_graph.h"
#include "sort/sort_test_meshes.h"
#include "sort/sorter.h"

namespace tetrast::sort {
namespace {

using test::Rng;

// One cache for the file's tests (each test starts by clearing it).
SorterCache& testCache() {
    static SorterCache cache;
    return cache;
}
SorterLease cachedSorter(Method m, const TetMesh& mesh, const MeshTopology& topo,
                         const SortOptions& opt = {}) {
    return testCache().lease(m, mesh, topo, opt);
}
size_t sorterCacheSize() { return testCache().size(); }
void clearSorterCache() { testCache().clear(); }

std::vector<uint32_t> freshOrder(Method m, const TetMesh& mesh, const MeshTopology& topo,
                                 const Camera& cam, const SortOptions& opt = {}) {
    std::vector<uint32_t> order;
    makeSorter(m, mesh, topo, opt)->sort(cam, order);
    return order;
}

std::vector<uint32_t> cachedOrder(Method m, const TetMesh& mesh, const MeshTopology& topo,
                                  const Camera& cam, bool* built = nullptr,
                                  const SortOptions& opt = {}) {
    std::vector<uint32_t> order;
    const SorterLease s = cachedSorter(m, mesh, topo, opt);
    if (built) *built = s.built();
    s->sort(cam, order);
    return order;
}

TEST(SorterCache, CachedSortersGiveTheOrdersOfFreshOnes) {
    clearSorterCache();
    const TetMesh mesh = test::jitteredGrid(6, 5, 0.25, 21);
    const MeshTopology topo = buildTopology(mesh);
    Rng rng(4);
    for (Method m : {Method::Centroid, Method::Mpvo, Method::Mpvonc}) {
        for (int view = 0; view < 4; ++view) {
            const Camera cam = test::randomCamera(
                rng, view % 2 ? Projection::Perspective : Projection::Orthographic);
            bool built = false;
            const std::vector<uint32_t> cached = cachedOrder(m, mesh, topo, cam, &built);
            EXPECT_EQ(built, view == 0) << methodName(m) << " view " << view;
            EXPECT_EQ(cached, freshOrder(m, mesh, topo, cam)) << methodName(m) << " view " << view;
        }
    }
    EXPECT_EQ(sorterCacheSize(), 3u);  // one entry per method
}

TEST(SorterCache, CountsHitsAndMissesAndKeepsItsCapacity) {
    SorterCache cache(2);
    const TetMesh a = test::jitteredGrid(3, 5, 0.2, 5), b = test::jitteredGrid(4, 5, 0.2, 6);
    const MeshTopology ta = buildTopology(a), tb = buildTopology(b);
    EXPECT_TRUE(cache.lease(Method::Mpvo, a, ta).built());
    EXPECT_FALSE(cache.lease(Method::Mpvo, a, ta).built());
    EXPECT_TRUE(cache.lease(Method::Mpvonc, a, ta).built());
    EXPECT_TRUE(cache.lease(Method::Mpvo, b, tb).built());  // evicts (mpvo, a)
    EXPECT_EQ(cache.size(), 2u);
    EXPECT_EQ(cache.capacity(), 2u);
    EXPECT_TRUE(cache.lease(Method::Mpvo, a, ta).built());
    EXPECT_EQ(cache.hits(), 1u);
    EXPECT_EQ(cache.misses(), 4u);
}

// A mesh edited in place (same object, same sizes) must not reuse the old sorter: turned
// half-way round the y axis, its face planes face the other way and a stale sorter would
// emit the cells front to back.
TEST(SorterCache, AMeshEditedInPlaceIsRebuilt) {
    clearSorterCache();
    TetMesh mesh = test::jitteredGrid(6, 5, 0.25, 8);
    const MeshTopology topo = buildTopology(mesh);
    Rng rng(9);
    const Camera cam = test::randomCamera(rng, Projection::Perspective);
    const std::vector<uint32_t> before = cachedOrder(Method::Mpvonc, mesh, topo, cam);
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
        mesh.x[v] = -mesh.x[v];  // rotation by pi about y: orientation kept
        mesh.z[v] = -mesh.z[v];
    }
    bool built = false;
    const std::vector<uint32_t> after = cachedOrder(Method::Mpvonc, mesh, topo, cam, &built);
    EXPECT_TRUE(built);
    const std::vector<uint32_t> fresh = freshOrder(Method::Mpvonc, mesh, topo, cam);
    EXPECT_NE(fresh, before);  // the edit matters to the order, so the check below can fail
    EXPECT_EQ(after, fresh);
    // A one-ulp change of one coordinate is a different mesh too.
    mesh.y[3] = std::nextafter(mesh.y[3], 10.0);
    cachedOrder(Method::Mpvonc, mesh, topo, cam, &built);
    EXPECT_TRUE(built);
    // And an identical copy at another address is the same mesh.
    const TetMesh copy = mesh;
    cachedOrder(Method::Mpvonc, copy, topo, cam, &built);
    EXPECT_FALSE(built);
}

TEST(SorterCache, KeyedOnMethodOptionsAndBoundedInSize) {
    clearSorterCache();
    const TetMesh mesh = test::slottedGrid(4, 5);
    const MeshTopology topo = buildTopology(mesh);
    Rng rng(2);
    const Camera cam = test::randomCamera(rng, Projection::Perspective);
    bool built = false;
    SortOptions a;
    SortOptions b;
    b.seed = 7;
    cachedOrder(Method::Convexify, mesh, topo, cam, &built, a);
    EXPECT_TRUE(built);
    cachedOrder(Method::Convexify, mesh, topo, cam, &built, b);
    EXPECT_TRUE(built);
    EXPECT_EQ(cachedOrder(Method::Convexify, mesh, topo, cam, &built, b),
              freshOrder(Method::Convexify, mesh, topo, cam, b));
    EXPECT_FALSE(built);
    // More meshes than entries: the least recently used one is dropped, then rebuilt.
    std::vector<TetMesh> meshes;
    for (uint64_t s = 0; s <= kSorterCacheEntries; ++s)
        meshes.push_back(test::jitteredGrid(3, 5, 0.2, 50 + s));
    const MeshTopology gridTopo = buildTopology(meshes[0]);
    for (const TetMesh& m : meshes) cachedOrder(Method::Mpvo, m, gridTopo, cam);
    EXPECT_EQ(sorterCacheSize(), kSorterCacheEntries);
    cachedOrder(Method::Mpvo, meshes.back(), gridTopo, cam, &built);
    EXPECT_FALSE(built);
    cachedOrder(Method::Mpvo, meshes.front(), gridTopo, cam, &built);
    EXPECT_TRUE(built);
}

TEST(SorterCache, RefusedInputsLeaveNoEntry) {
    clearSorterCache();
    const TetMesh a = test::jitteredGrid(3, 5, 0.0, 1);
    const TetMesh b = test::jitteredGrid(4, 5, 0.0, 1);
    const MeshTopology ta = buildTopology(a);
    EXPECT_THROW(cachedSorter(Method::Mpvo, b, ta), InputError);
    SortOptions o;
    o.cutCandidates = 0;
    EXPECT_THROW(cachedSorter(Method::Convexify, a, ta, o), InputError);
    EXPECT_EQ(sorterCacheSize(), 0u);
}

// Renders of one mesh on several threads share one sorter: each lease holds it alone.
TEST(SorterCache, ConcurrentLeasesOfOneMeshSortOneAtATime) {
    clearSorterCache();
    const TetMesh mesh = test::jitteredGrid(6, 5, 0.25, 31);
    const MeshTopology topo = buildTopology(mesh);
    Rng rng(12);
    std::vector<Camera> cams;
    std::vector<std::vector<uint32_t>> expected;
    for (int i = 0; i < 4; ++i) {
        cams.push_back(test::randomCamera(rng, Projection::Perspective));
        expected.push_back(freshOrder(Method::Mpvonc, mesh, topo, cams.back()));
    }
    std::vector<int> mismatches(4, 0);
    std::vector<std::thread> threads;
    for (size_t t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            for (int rep = 0; rep < 10; ++rep) {
                const size_t v = (t + static_cast<size_t>(rep)) % cams.size();
                if (cachedOrder(Method::Mpvonc, mesh, topo, cams[v]) != expected[v])
                    ++mismatches[t];
            }
        });
    for (auto& th : threads) th.join();
    for (size_t t = 0; t < 4; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
    EXPECT_EQ(sorterCacheSize(), 1u);
}

// Independent model of mpvonc on an acyclic view: start cells are the tets with a boundary
// face the eye sees from outside, farthest face centroid first (stable); from each, then from
// every cell in index order, a recursive depth-first search over the "behind" neighbours in
// the cell's face order emits each cell after everything behind it (post-order).
std::vector<uint32_t> modelMpvonc(const TetMesh& mesh, const MeshTopology& topo,
                                  const Camera& cam) {
    const CellGraph g = buildTetGraph(mesh, topo);
    std::vector<int8_t> sign;
    faceSigns(g, cam, sign);
    std::vector<std::pair<double, uint32_t>> roots;
    const bool persp = cam.projection == Projection::Perspective;
    for (size_t i = 0; i < g.boundaryTet.size(); ++i) {
        const glm::dvec3 n(g.boundaryPlane[i]);
        const double side =
            persp ? glm::dot(n, cam.eye) - g.boundaryPlane[i].w : -glm::dot(n, cam.viewDir());
        if (side > 0.0) roots.push_back({depthKey(cam, g.boundaryCentroid[i]), g.boundaryTet[i]});
    }
    std::stable_sort(roots.begin(), roots.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<uint8_t> seen(g.cellCount, 0);
    std::vector<uint32_t> out;
    std::function<void(uint32_t)> visit = [&](uint32_t c) {
        seen[c] = 1;
        for (uint32_t k = g.cellFaceStart[c]; k < g.cellFaceStart[c + 1]; ++k) {
            const uint32_t f = g.cellFaces[k];
            uint32_t behind = kNoTet;
            if (sign[f] > 0 && g.faceB[f] == c) behind = g.faceA[f];
            if (sign[f] < 0 && g.faceA[f] == c) behind = g.faceB[f];
            if (behind != kNoTet && !seen[behind]) visit(behind);
        }
        out.push_back(c);
    };
    for (const auto& r : roots)
        if (!seen[r.second]) visit(r.second);
    for (uint32_t c = 0; c < g.cellCount; ++c)
        if (!seen[c]) visit(c);
    return out;
}

TEST(Mpvonc, OrderEqualsTheRecursiveDepthFirstModel) {
    const TetMesh mesh = test::jitteredGrid(7, 5, 0.2, 77);
    const MeshTopology topo = buildTopology(mesh);
    auto sorter = makeSorter(Method::Mpvonc, mesh, topo);
    Rng rng(77);
    for (int threads : {1, 2}) {
        setThreadCount(threads);
        for (Projection p : {Projection::Orthographic, Projection::Perspective})
            for (int view = 0; view < 4; ++view) {
                const Camera cam = test::randomCamera(rng, p, view % 2 ? 3.0 : 6.0);
                std::vector<uint32_t> order;
                sorter->sort(cam, order);
                ASSERT_EQ(sorter->stats().cycles, 0u);  // the model has no cycle handling
                EXPECT_EQ(order, modelMpvonc(mesh, topo, cam))
                    << threads << " threads, view " << view;
            }
    }
    setThreadCount(0);
}

}  // namespace
}  // namespace tetrast::sort
