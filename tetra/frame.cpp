#include "tetra/frame.h"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <numeric>

#include "core/error.h"
#include "pipeline/device.h"
#include "sort/sorter.h"
#include "tetra/context_caches.h"

namespace tetrast::tetra::detail {

namespace {

// Per cell: 1 when it can contribute to the image: for the isosurface model, when its scalar
// range holds an isovalue (the model draws no TF); otherwise when the TF maps some of its
// scalar range to something visible.
void markVisible(const TetMesh& mesh, const TransferFunction& tf, const OpticalParams& optics,
                 std::vector<uint8_t>& visible) {
    const bool iso = optics.model == OpticalModel::Isosurface;
    const auto s = mesh.scalar();
    visible.resize(mesh.tetCount());  // every element written below
    parallelFor(mesh.tetCount(), 4096, [&](size_t b, size_t e) {
        for (size_t t = b; t < e; ++t) {
            const Tet& v = mesh.tets[t];
            double lo = s[v[0]], hi = s[v[0]];
            for (int k = 1; k < 4; ++k) {
                lo = std::min(lo, s[v[static_cast<size_t>(k)]]);
                hi = std::max(hi, s[v[static_cast<size_t>(k)]]);
            }
            bool shows = false;
            if (iso) {
                for (const Isovalue& i : optics.isovalues) shows |= lo <= i.value && i.value <= hi;
            } else {
                shows = !tf.invisibleOver(lo, hi);
            }
            visible[t] = shows ? 1 : 0;
        }
    });
}

// The back-to-front order of every cell by the knob `sort` (identity for "none"); returns the
// method used ("auto" resolved).
std::string orderCells(const Frame& f, const std::string& sortKnob, bool orderIndependent,
                       std::vector<uint32_t>& order) {
    const RenderRequest& rq = f.rq;
    std::string sortName = sortKnob;
    if (sortName == "auto")
        sortName = orderIndependent ? "none" : (rq.topo->convex ? "mpvo" : "mpvonc");
    if (sortName == "none") {
        const auto nt = static_cast<uint32_t>(rq.mesh->tetCount());
        order.resize(nt);
        for (uint32_t t = 0; t < nt; ++t) order[t] = t;
        return sortName;
    }
    // The sorter (cell graph, face planes) depends only on the mesh: kept across frames.
    const sort::SorterLease sorter =
        f.caches.sorters.lease(sort::parseMethod(sortName), *rq.mesh, *rq.topo);
    if (sorter.built()) f.st.sortBuildSeconds = sorter->stats().preprocessSeconds;
    sorter->sort(rq.camera, order);
    f.st.cellsInCycles = sorter->stats().tetsInCycles;
    return sortName;
}

// Longest edge of the drawn cells: per fixed chunk in parallel, then the maximum of the chunk
// maxima (max is exact, so the result does not depend on the thread count); 1 when 0.
double longestEdge(const TetMesh& mesh, std::span<const uint32_t> drawList) {
    constexpr size_t kChunk = 8192;
    const size_t nd = drawList.size();
    std::vector<double> chunkMax((nd + kChunk - 1) / kChunk, 0.0);
    parallelFor(chunkMax.size(), 1, [&](size_t cb, size_t ce) {
        for (size_t c = cb; c < ce; ++c) {
            double m = 0.0;
            for (size_t i = c * kChunk; i < std::min(nd, (c + 1) * kChunk); ++i) {
                const Tet& v = mesh.tets[drawList[i]];
                for (int a = 0; a < 4; ++a)
                    for (int b = a + 1; b < 4; ++b)
                        m = std::max(m, glm::length(mesh.position(v[static_cast<size_t>(a)]) -
                                                    mesh.position(v[static_cast<size_t>(b)])));
            }
            chunkMax[c] = m;
        }
    });
    double lMax = 0.0;
    for (double m : chunkMax) lMax = std::max(lMax, m);
    return lMax > 0.0 ? lMax : 1.0;
}

}  // namespace

PreparedCells prepareCells(const Frame& f, bool orderIndependent) {
    const RenderRequest& rq = f.rq;
    RenderStats& st = f.st;
    const TetMesh& mesh = *rq.mesh;
    const CellKnobs knobs = CellKnobs::from(rq.variant);
    PreparedCells pc;
    pc.arrays = f.caches.cellArrays.acquire();
    {  // prepare: cull cells that cannot contribute (TF invisible, or no isovalue inside)
        PhaseTimer t(st.prepareSeconds);
        if (knobs.cull) markVisible(mesh, rq.tf, rq.optics, pc.arrays->visible);
    }
    {  // sort (order-dependent models only), then the drawn list
        PhaseTimer t(st.sortSeconds);
        const std::vector<uint32_t>& order = pc.arrays->order;
        st.sortMethod = orderCells(f, knobs.sort, orderIndependent, pc.arrays->order);
        std::vector<uint32_t>& drawList = pc.arrays->drawList;
        drawList.clear();
        drawList.reserve(mesh.tetCount());
        if (knobs.cull) {
            const std::vector<uint8_t>& visible = pc.arrays->visible;
            for (uint32_t c : order) {
                if (visible[c])
                    drawList.push_back(c);
                else
                    ++st.tetsCulled;
            }
        } else {
            drawList.assign(order.begin(), order.end());
        }
    }
    PhaseTimer t(st.prepareSeconds);  // the ranges count as prepare
    pc.drawList = pc.arrays->drawList;
    const auto s = mesh.scalar();
    double sMin = s[0], sMax = s[0];
    for (double v : s) {
        sMin = std::min(sMin, v);
        sMax = std::max(sMax, v);
    }
    if (!(sMax > sMin)) sMax = sMin + std::max(1e-6, std::abs(sMin) * 1e-6);
    pc.sMin = sMin;
    pc.sMax = sMax;
    pc.lMax = longestEdge(mesh, pc.drawList);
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

TableLayout tableLayout(const LutKnobs& lut, const PreparedCells& cells) {
    TableLayout L;
    L.nFront = L.nBack = lut.size;
    L.nLength = lut.length;
    L.sMin = cells.sMin;
    L.sMax = cells.sMax;
    L.lMax = cells.lMax;
    L.axis = lut.axis;
    L.storage = lut.storage;
    return L;
}

void startDevice(pipeline::Device& dev, const RenderRequest& rq) {
    dev.resize(rq.camera.width, rq.camera.height);
    dev.clear({rq.background[0], rq.background[1], rq.background[2], rq.background[3]});
}

raster::BlendState overBlend() {
    raster::BlendState blend;
    blend.enabled = true;
    blend.srcRgb = blend.srcAlpha = raster::BlendFactor::One;
    blend.dstRgb = blend.dstAlpha = raster::BlendFactor::OneMinusSrcAlpha;
    return blend;
}

raster::SamplerState clampedSampler(raster::TexFilter filter) {
    raster::SamplerState smp;
    smp.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
                raster::WrapMode::ClampToEdge};
    smp.minFilter = smp.magFilter = filter;
    return smp;
}

Image drawFrame(pipeline::Device& dev, const pipeline::VertexArrays& va,
                std::span<const uint32_t> indices, RenderStats& st, Clock::time_point drawStart) {
    const auto tDevice = Clock::now();
    st.draw = dev.draw(va, indices);
    Image img = dev.readBack();
    st.deviceSeconds = since(tDevice);
    st.drawSeconds = since(drawStart);
    return img;
}

bool SameTableTextures::operator()(const TableTextureKey& a, const TableTextureKey& b) const {
    return a.table == b.table && a.tag == b.tag && a.knobs == b.knobs;
}

TextureList cachedTableTextures(TableTextureCache& cache,
                                const std::shared_ptr<const PreintTable>& table,
                                const std::string& tag, const raster::TextureKnobs& knobs,
                                const std::function<TextureList()>& build) {
    return *cache.getOrBuild(TableTextureKey{table, tag, knobs}, build);
}

std::shared_ptr<raster::Texture> rgbaTableTexture(const PreintTable& table,
                                                  raster::TexFormat format,
                                                  const std::array<double, 4>& divide,
                                                  const raster::TextureKnobs& knobs) {
    const TableLayout& L = table.layout;
    auto tex = table.is3D ? std::make_shared<raster::Texture>(raster::TexTarget::Tex3D, format,
                                                              L.nFront, L.nBack, L.nLength)
                          : std::make_shared<raster::Texture>(raster::TexTarget::Tex2D, format,
                                                              L.nFront, L.nBack);
    std::vector<float> texels(table.rgba.size());
    for (size_t i = 0; i < texels.size(); ++i)
        texels[i] = static_cast<float>(table.rgba[i] / divide[i % 4]);
    tex->uploadFloat(texels, knobs);
    return tex;
}

}  // namespace tetrast::tetra::detail
