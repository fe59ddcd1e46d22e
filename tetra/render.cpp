// The render driver (design.md §2): validation common to every algorithm, then the
// algorithm's entry point (tetra/render_detail.h). The shared prepare + sort step lives here
// too, so every algorithm culls and orders cells the same way and counts the same skips.
#include "tetra/render.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <list>
#include <mutex>
#include <numeric>

#include "core/error.h"
#include "core/parallel.h"
#include "sort/sorter.h"
#include "tetra/render_detail.h"

namespace tetrast::tetra {

double RenderStats::tetsPerSecond() const {
    const double t = sortSeconds + drawSeconds;
    return t > 0 ? static_cast<double>(tetsDrawn) / t : 0.0;
}

nlohmann::json RenderStats::toJson() const {
    return {{"seconds",
             {{"prepare", prepareSeconds},
              {"sort", sortSeconds},
              {"tables", tablesSeconds},
              {"draw", drawSeconds},
              {"total", totalSeconds()}}},
            {"seconds_detail",
             {{"sort_build", sortBuildSeconds},
              {"split", splitSeconds},
              {"setup", setupSeconds},
              {"device", deviceSeconds}}},
            {"tets_drawn", tetsDrawn},
            {"tets_culled", tetsCulled},
            {"tets_behind_eye", tetsBehindEye},
            {"class1", class1},
            {"class2", class2},
            {"sort", sortMethod},
            {"cells_in_cycles", cellsInCycles},
            {"triangles", draw.triangles},
            {"fragments", draw.fragments},
            {"tiles_touched", draw.tilesTouched},
            {"tets_per_second", tetsPerSecond()}};
}

namespace detail {

PreparedCells prepareCells(const RenderRequest& rq, bool orderIndependent, RenderStats& st) {
    const TetMesh& mesh = *rq.mesh;
    const Variant& var = rq.variant;
    // ---- prepare: cull cells the TF makes invisible ------------------------------------
    auto t0 = Clock::now();
    const auto s = mesh.scalar();
    const size_t nt = mesh.tetCount();
    static ScratchPool<PreparedCells::Arrays> pool;
    PreparedCells pc;
    pc.arrays = pool.acquire();
    std::vector<uint8_t>& visible = pc.arrays->visible;
    const bool cull = var.get("cull") == "on";
    if (cull) {
        visible.resize(nt);  // every element written below
        parallelFor(nt, 4096, [&](size_t b, size_t e) {
            for (size_t t = b; t < e; ++t) {
                const Tet& v = mesh.tets[t];
                double lo = s[v[0]], hi = s[v[0]];
                for (int k = 1; k < 4; ++k) {
                    lo = std::min(lo, s[v[static_cast<size_t>(k)]]);
                    hi = std::max(hi, s[v[static_cast<size_t>(k)]]);
                }
                visible[t] = rq.tf.invisibleOver(lo, hi) ? 0 : 1;
            }
        });
    }
    st.prepareSeconds = since(t0);

    // ---- sort (order-dependent models only) --------------------------------------------
    t0 = Clock::now();
    std::vector<uint32_t>& order = pc.arrays->order;
    std::string sortName = var.get("sort");
    if (sortName == "auto")
        sortName = orderIndependent ? "none" : (rq.topo->convex ? "mpvo" : "mpvonc");
    if (sortName == "none") {
        order.resize(nt);
        for (uint32_t t = 0; t < nt; ++t) order[t] = t;
    } else {
        // The sorter (cell graph, face planes) depends only on the mesh: kept across frames.
        const sort::SorterLease sorter =
            sort::cachedSorter(sort::parseMethod(sortName), mesh, *rq.topo);
        if (sorter.built()) st.sortBuildSeconds = sorter->stats().preprocessSeconds;
        sorter->sort(rq.camera, order);
        st.cellsInCycles = sorter->stats().tetsInCycles;
    }
    st.sortMethod = sortName;
    std::vector<uint32_t>& drawList = pc.arrays->drawList;
    drawList.clear();
    drawList.reserve(nt);
    if (cull) {
        for (uint32_t t : order) {
            if (visible[t])
                drawList.push_back(t);
            else
                ++st.tetsCulled;
        }
    } else {
        drawList.assign(order.begin(), order.end());
    }
    st.sortSeconds = since(t0);

    t0 = Clock::now();  // the ranges count as prepare
    pc.drawList = drawList;
    double sMin = s[0], sMax = s[0], lMax = 0.0;
    for (double v : s) {
        sMin = std::min(sMin, v);
        sMax = std::max(sMax, v);
    }
    if (!(sMax > sMin)) sMax = sMin + std::max(1e-6, std::abs(sMin) * 1e-6);
    // Longest edge: per fixed chunk in parallel, then the maximum of the chunk maxima (max is
    // exact, so the result does not depend on the thread count).
    constexpr size_t kChunk = 8192;
    const size_t nd = pc.drawList.size();
    std::vector<double> chunkMax((nd + kChunk - 1) / kChunk, 0.0);
    parallelFor(chunkMax.size(), 1, [&](size_t cb, size_t ce) {
        for (size_t c = cb; c < ce; ++c) {
            double m = 0.0;
            for (size_t i = c * kChunk; i < std::min(nd, (c + 1) * kChunk); ++i) {
                const Tet& v = mesh.tets[pc.drawList[i]];
                for (int a = 0; a < 4; ++a)
                    for (int b = a + 1; b < 4; ++b)
                        m = std::max(m, glm::length(mesh.position(v[static_cast<size_t>(a)]) -
                                                    mesh.position(v[static_cast<size_t>(b)])));
            }
            chunkMax[c] = m;
        }
    });
    for (double m : chunkMax) lMax = std::max(lMax, m);
    if (!(lMax > 0.0)) lMax = 1.0;
    pc.sMin = sMin;
    pc.sMax = sMax;
    pc.lMax = lMax;
    st.prepareSeconds += since(t0);
    return pc;
}

void buildFanIndices(const std::vector<uint8_t>& count, const std::vector<FanTriangles>& tri,
                     const std::vector<uint8_t>& ptClass, RenderStats& st,
                     std::vector<uint32_t>& indices) {
    constexpr size_t kChunk = 4096;
    const size_t nd = count.size();
    const size_t nChunks = (nd + kChunk - 1) / kChunk;
    struct ChunkCount {
        size_t triangles = 0, drawn = 0, class1 = 0;
    };
    std::vector<ChunkCount> cc(nChunks);
    parallelFor(nChunks, 1, [&](size_t cb, size_t ce) {
        for (size_t c = cb; c < ce; ++c) {
            ChunkCount n;
            for (size_t i = c * kChunk; i < std::min(nd, (c + 1) * kChunk); ++i) {
                n.triangles += count[i];
                n.drawn += count[i] != 0;
                n.class1 += count[i] != 0 && ptClass[i] == 1;
            }
            cc[c] = n;
        }
    });
    std::vector<size_t> first(nChunks + 1, 0);
    for (size_t c = 0; c < nChunks; ++c) {
        first[c + 1] = first[c] + cc[c].triangles * 3;
        st.tetsDrawn += cc[c].drawn;
        st.class1 += cc[c].class1;
        st.class2 += cc[c].drawn - cc[c].class1;
    }
    st.tetsBehindEye +=
        nd - std::accumulate(cc.begin(), cc.end(), size_t{0},
                             [](size_t a, const ChunkCount& n) { return a + n.drawn; });
    indices.resize(first[nChunks]);  // kept storage: no zero-fill when the size repeats
    uint32_t* out = indices.data();
    parallelFor(nChunks, 1, [&](size_t cb, size_t ce) {
        for (size_t c = cb; c < ce; ++c) {
            uint32_t* o = out + first[c];
            for (size_t i = c * kChunk; i < std::min(nd, (c + 1) * kChunk); ++i) {
                const auto base = static_cast<uint32_t>(i * 5);
                for (size_t k = 0; k < count[i]; ++k)
                    for (size_t v = 0; v < 3; ++v) *o++ = base + tri[i][k][v];
            }
        }
    });
}

namespace {

struct TextureEntry {
    std::shared_ptr<const PreintTable> table;  // held, so its address is never reused
    std::string tag;
    raster::TextureKnobs knobs;
    TextureList textures;
};

bool sameKnobs(const raster::TextureKnobs& a, const raster::TextureKnobs& b) {
    return a.weightBits == b.weightBits && a.resultBits8 == b.resultBits8 &&
           a.resultBits16 == b.resultBits16 && a.floatLinear == b.floatLinear &&
           a.signedDecode == b.signedDecode && a.uploadRound == b.uploadRound;
}

std::mutex gTextureMutex;
std::list<TextureEntry> gTextures;  // most recently used first

}  // namespace

TextureList cachedTableTextures(const std::shared_ptr<const PreintTable>& table,
                                const std::string& tag, const raster::TextureKnobs& knobs,
                                const std::function<TextureList()>& build) {
    {
        std::lock_guard lock(gTextureMutex);
        for (auto it = gTextures.begin(); it != gTextures.end(); ++it)
            if (it->table == table && it->tag == tag && sameKnobs(it->knobs, knobs)) {
                gTextures.splice(gTextures.begin(), gTextures, it);
                return it->textures;
            }
    }
    // Built outside the lock (two renders missing at once both build; the first one stored
    // wins, and both results are the same texels).
    TextureList t = build();
    std::lock_guard lock(gTextureMutex);
    for (const TextureEntry& e : gTextures)
        if (e.table == table && e.tag == tag && sameKnobs(e.knobs, knobs)) return e.textures;
    gTextures.push_front({table, tag, knobs, t});
    if (gTextures.size() > kTableTextureCacheEntries) gTextures.pop_back();
    return t;
}

size_t tableTextureCacheSize() {
    std::lock_guard lock(gTextureMutex);
    return gTextures.size();
}

}  // namespace detail

Image render(const RenderRequest& rq, RenderStats* statsOut) {
    RenderStats st;
    TETRAST_CHECK(rq.mesh && rq.topo);
    rq.camera.validate();
    if (!rq.mesh->hasScalar()) throw InputError("the mesh has no scalar field to render");
    const std::string& algorithm = rq.variant.algorithm();
    Image img;
    if (algorithm == "pt")
        img =
            rq.variant.method() == "kraus" ? detail::renderKraus(rq, st) : detail::renderPt(rq, st);
    else if (algorithm == "vicp")
        img = detail::renderVicp(rq, st);
    else
        throw InputError(fmt::format("algorithm '{}' is not implemented yet", algorithm));
    if (statsOut) *statsOut = st;
    return img;
}

}  // namespace tetrast::tetra
