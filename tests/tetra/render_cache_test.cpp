// What the renderers keep across frames (the sorter, the table textures, per-thread split
// and index arrays) must never change an image: cached frames against fresh ones when the
// camera, the mesh or the TF change, the parallel index builder against the serial loop it
// replaced, and thread counts 1 vs 2 with cells behind the eye.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "sort/sorter.h"
#include "tetra/context_caches.h"
#include "tetra/mesh/fields.h"
#include "tetra/mesh/structured.h"
#include "tetra/render.h"
#include "tetra/render_detail.h"

namespace tetrast::tetra {
namespace {

// The process context's caches (tetra::render without a context uses it).
void clearSorters() { RenderContext::process().caches().sorters.clear(); }
size_t tableTextureCount() { return RenderContext::process().caches().tableTextures.size(); }

struct Scene {
    TetMesh mesh;
    MeshTopology topo;
    Camera camera;
    TransferFunction tf;
};

Scene gridScene(uint32_t n, const glm::dvec3& eye) {
    Scene s;
    s.mesh = makeGrid({n, n, n}, {-1, -1, -1}, {1, 1, 1}, 5);
    AnalyticField f;
    f.kind = AnalyticField::Kind::Sphere;
    applyField(s.mesh, f, "r");
    s.topo = buildTopology(s.mesh);
    s.camera.projection = Projection::Perspective;
    s.camera.eye = eye;
    s.camera.target = {0.1, -0.05, 0};
    s.camera.fovYDeg = 50;
    s.camera.zNear = 0.01;
    s.camera.width = s.camera.height = 40;
    s.tf = TransferFunction(
        {{0.0, 0.9, 0.2, 0.1, 1.0}, {0.5, 0.2, 0.8, 0.3, 3.0}, {1.0, 0.1, 0.3, 0.9, 2.0}});
    return s;
}

Image renderScene(const Scene& s, const char* method, const char* profile,
                  std::initializer_list<const char*> knobs = {}, RenderStats* st = nullptr,
                  RenderContext* context = nullptr) {
    RenderRequest rq;
    rq.mesh = &s.mesh;
    rq.topo = &s.topo;
    rq.camera = s.camera;
    rq.tf = s.tf;
    rq.variant = Variant::make("pt", method);
    rq.variant.set("sort", "mpvonc");
    for (const char* k : knobs) rq.variant.setAssignment(k);
    rq.profile = pipeline::Profile::preset(profile);
    return render(rq, st, context);
}

bool sameImage(const Image& a, const Image& b) {
    return a.data().size() == b.data().size() &&
           std::equal(a.data().begin(), a.data().end(), b.data().begin());
}

const char* const kKrausHilo[] = {"lut=hilo16", "lut_scale=log", "lut_size=64"};

Image renderKrausHilo(const Scene& s, RenderStats* st = nullptr, RenderContext* context = nullptr) {
    return renderScene(s, "kraus", "nv3x", {kKrausHilo[0], kKrausHilo[1], kKrausHilo[2]}, st,
                       context);
}

TEST(RenderCaches, CameraChangesBetweenCachedFramesGiveTheFreshImages) {
    Scene s = gridScene(6, {2.5, 1.8, 3.5});
    Camera other = s.camera;
    other.eye = {-3.0, 0.7, -2.4};
    auto freshRender = [&](const Camera& cam) {
        clearSorters();
        Scene c = s;
        c.camera = cam;
        return renderKrausHilo(c);
    };
    const Image freshA = freshRender(s.camera), freshB = freshRender(other);
    EXPECT_FALSE(sameImage(freshA, freshB));
    // One sorter now serves both views, alternately.
    RenderStats st;
    for (int rep = 0; rep < 2; ++rep) {
        Scene c = s;
        EXPECT_TRUE(sameImage(renderKrausHilo(c, &st), freshA)) << rep;
        EXPECT_EQ(st.sortBuildSeconds, 0.0);  // the cached sorter
        c.camera = other;
        EXPECT_TRUE(sameImage(renderKrausHilo(c), freshB)) << rep;
    }
}

double maxDifference(const Image& a, const Image& b) {
    double m = 0.0;
    for (size_t i = 0; i < a.data().size(); ++i)
        m = std::max(m, static_cast<double>(std::abs(a.data()[i] - b.data()[i])));
    return m;
}

TEST(RenderCaches, AMeshEditedInPlaceRendersLikeAFreshOne) {
    Scene s = gridScene(6, {2.5, 1.8, 3.5});
    const Image before = renderKrausHilo(s);
    // Half a turn about y (orientation kept) of a grid and field symmetric under it: the
    // same volume with its cells renumbered, so the image stays (up to the rounding of other
    // vertex orders) — but a stale sorter would now emit the cells front to back.
    for (size_t v = 0; v < s.mesh.vertexCount(); ++v) {
        s.mesh.x[v] = -s.mesh.x[v];
        s.mesh.z[v] = -s.mesh.z[v];
    }
    RenderStats st;
    const Image after = renderKrausHilo(s, &st);
    EXPECT_GT(st.sortBuildSeconds, 0.0);  // rebuilt for the new content
    clearSorters();
    const Image fresh = renderKrausHilo(s);
    EXPECT_TRUE(sameImage(after, fresh));
    EXPECT_LE(maxDifference(after, before), 2.0 / 255);
    // The scene is order-sensitive: the cells in index order (front to back for parts of the
    // view) are far from the sorted image.
    Scene c = s;
    const Image unsorted =
        renderScene(c, "kraus", "nv3x", {kKrausHilo[0], kKrausHilo[1], kKrausHilo[2], "sort=none"});
    EXPECT_GT(maxDifference(unsorted, after), 0.05);
}

TEST(RenderCaches, TableTexturesFollowTheTable) {
    Scene s = gridScene(5, {2.5, 1.8, 3.5});
    for (const char* method : {"kraus", "preint"}) {
        SCOPED_TRACE(method);
        auto draw = [&] {
            return std::string(method) == "kraus"
                       ? renderKrausHilo(s)
                       : renderScene(s, "preint", "gf3", {"lut_size=64", "path=fixed"});
        };
        const Image a = draw();
        const size_t entries = tableTextureCount();
        EXPECT_TRUE(sameImage(draw(), a));
        EXPECT_EQ(tableTextureCount(), entries);  // reused, not rebuilt
        const TransferFunction tf = s.tf;
        s.tf = TransferFunction({{0.0, 0.1, 0.9, 0.2, 4.0}, {1.0, 0.8, 0.1, 0.6, 0.5}});
        const Image b = draw();  // a new table: new textures
        EXPECT_FALSE(sameImage(a, b));
        s.tf = tf;
        EXPECT_TRUE(sameImage(draw(), a));
    }
}

// The parts of the draw phase are disjoint intervals inside it, the sorter build is part of
// the sort, and JSON reports them under seconds_detail.
TEST(RenderCaches, PhaseBreakdownAddsUpAndIsReported) {
    Scene s = gridScene(6, {2.2, -1.5, 3.1});
    for (const char* method : {"kraus", "classic"}) {
        SCOPED_TRACE(method);
        clearSorters();
        RenderStats st;
        if (std::string(method) == "kraus")
            renderKrausHilo(s, &st);
        else
            renderScene(s, method, "gf3", {}, &st);
        EXPECT_GT(st.sortBuildSeconds, 0.0);  // built: the cache was cleared
        EXPECT_LE(st.sortBuildSeconds, st.sortSeconds);
        EXPECT_GT(st.splitSeconds, 0.0);
        EXPECT_GT(st.setupSeconds, 0.0);
        EXPECT_GT(st.deviceSeconds, 0.0);
        EXPECT_LE(st.splitSeconds + st.setupSeconds + st.deviceSeconds, st.drawSeconds);
        const nlohmann::json j = st.toJson();
        EXPECT_EQ(j["seconds_detail"]["split"].get<double>(), st.splitSeconds);
        EXPECT_EQ(j["seconds_detail"]["setup"].get<double>(), st.setupSeconds);
        EXPECT_EQ(j["seconds_detail"]["device"].get<double>(), st.deviceSeconds);
        EXPECT_EQ(j["seconds_detail"]["sort_build"].get<double>(), st.sortBuildSeconds);
        EXPECT_EQ(j["seconds"]["draw"].get<double>(), st.drawSeconds);
    }
}

// The parallel index builder against the serial loop it replaced.
TEST(RenderCaches, FanIndicesEqualTheSerialLoop) {
    const size_t n = 3 * 4096 + 1234;  // several chunks, a partial last one
    std::vector<uint8_t> count(n), cls(n);
    std::vector<detail::FanTriangles> tri(n);
    uint64_t x = 12345;
    auto next = [&] { return (x = x * 6364136223846793005ull + 1442695040888963407ull) >> 33; };
    for (size_t i = 0; i < n; ++i) {
        const uint64_t r = next() % 10;
        count[i] = r == 0 ? 0 : r < 6 ? 3 : 4;
        cls[i] = count[i] == 4 ? 2 : 1;
        for (auto& t : tri[i])
            for (auto& v : t) v = static_cast<uint8_t>(next() % 5);
    }
    std::vector<uint32_t> expected;
    RenderStats want;
    for (size_t i = 0; i < n; ++i) {
        if (count[i] == 0) {
            ++want.tetsBehindEye;
            continue;
        }
        ++want.tetsDrawn;
        (cls[i] == 1 ? want.class1 : want.class2)++;
        for (int k = 0; k < count[i]; ++k)
            for (int c = 0; c < 3; ++c)
                expected.push_back(static_cast<uint32_t>(i * 5 + tri[i][size_t(k)][size_t(c)]));
    }
    for (int threads : {1, 2}) {
        setThreadCount(threads);
        RenderStats st;
        std::vector<uint32_t> got(7, 99);  // stale contents and size are replaced
        detail::buildFanIndices(count, tri, cls, st, got);
        EXPECT_EQ(got, expected) << threads;
        EXPECT_EQ(st.tetsDrawn, want.tetsDrawn);
        EXPECT_EQ(st.tetsBehindEye, want.tetsBehindEye);
        EXPECT_EQ(st.class1, want.class1);
        EXPECT_EQ(st.class2, want.class2);
    }
    setThreadCount(0);
}

// Eye inside a grid of 8640 tets (several index chunks): cells behind the eye are skipped
// and counted, and every variant draws the same image and statistics on 1 and 2 threads.
TEST(RenderCaches, EyeInsideTheMeshIdenticalOnOneAndTwoThreads) {
    const Scene s = gridScene(13, {0.3, 0.2, 0.45});
    for (const char* method : {"kraus", "classic", "preint"}) {
        SCOPED_TRACE(method);
        RenderStats a, b;
        auto draw = [&](RenderStats* st) {
            if (std::string(method) == "kraus") return renderKrausHilo(s, st);
            if (std::string(method) == "classic") return renderScene(s, method, "gf3", {}, st);
            return renderScene(s, method, "gf3", {"lut_size=64", "path=fixed"}, st);
        };
        setThreadCount(1);
        const Image ia = draw(&a);
        setThreadCount(2);
        const Image ib = draw(&b);
        setThreadCount(0);
        EXPECT_TRUE(sameImage(ia, ib));
        EXPECT_GT(a.tetsBehindEye, 0u);
        EXPECT_GT(a.tetsDrawn, 4096u);
        EXPECT_EQ(a.tetsDrawn + a.tetsBehindEye + a.tetsCulled, s.mesh.tetCount());
        EXPECT_EQ(a.tetsDrawn, b.tetsDrawn);
        EXPECT_EQ(a.tetsBehindEye, b.tetsBehindEye);
        EXPECT_EQ(a.class1, b.class1);
        EXPECT_EQ(a.class2, b.class2);
        EXPECT_EQ(a.draw.fragments, b.draw.fragments);
    }
}

// Each context owns its caches: a render through one never reuses another's sorter or table,
// the images are the same, and what each holds is bounded and reported.
TEST(RenderContext, OwnsBoundedCachesAndReportsThem) {
    Scene s = gridScene(5, {2.5, 1.8, 3.5});
    RenderContextLimits limits;
    limits.tables = 1;
    RenderContext a(limits), b;
    RenderStats st;
    const Image first = renderKrausHilo(s, &st, &a);
    EXPECT_GT(st.sortBuildSeconds, 0.0);
    EXPECT_TRUE(sameImage(renderKrausHilo(s, &st, &a), first));
    EXPECT_EQ(st.sortBuildSeconds, 0.0);  // a's sorter
    EXPECT_TRUE(sameImage(renderKrausHilo(s, &st, &b), first));
    EXPECT_GT(st.sortBuildSeconds, 0.0);  // b built its own
    nlohmann::json r = a.cacheReport();
    EXPECT_EQ(r["tables"]["size"], 1u);
    EXPECT_EQ(r["tables"]["capacity"], 1u);
    EXPECT_EQ(r["tables"]["misses"], 1u);
    EXPECT_EQ(r["tables"]["hits"], 1u);
    EXPECT_EQ(r["sorters"]["size"], 1u);
    EXPECT_EQ(r["table_textures"]["size"], 1u);
    EXPECT_EQ(r["scratch_idle"]["kraus"], 1u);   // the split arrays, back in the pool
    EXPECT_EQ(r["scratch_idle"]["device"], 1u);  // the draw's buffers (one binary32 draw)
    // A second transfer function evicts the first table from a (capacity 1).
    const TransferFunction tf = s.tf;
    s.tf = TransferFunction({{0.0, 0.1, 0.9, 0.2, 4.0}, {1.0, 0.8, 0.1, 0.6, 0.5}});
    renderKrausHilo(s, &st, &a);
    r = a.cacheReport();
    EXPECT_EQ(r["tables"]["size"], 1u);
    EXPECT_EQ(r["tables"]["evictions"], 1u);
    s.tf = tf;
    EXPECT_TRUE(sameImage(renderKrausHilo(s, &st, &a), first));  // rebuilt, same image
    a.clear();
    r = a.cacheReport();
    EXPECT_EQ(r["tables"]["size"], 0u);
    EXPECT_EQ(r["sorters"]["size"], 0u);
    EXPECT_EQ(b.cacheReport()["tables"]["size"], 1u);  // b untouched
}

}  // namespace
}  // namespace tetrast::tetra
