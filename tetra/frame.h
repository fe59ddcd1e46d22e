// The skeleton every renderer's frame follows (tetra/pt, tetra/vicp), written once:
//   prepare + sort   prepareCells: cull the cells the TF maps to nothing, order the rest
//   tables           the pre-integrated table through the context's caches, its textures
//   CPU per-cell     forEachProjectedCell: the corners of each drawn cell projected once
//   device set-up    startDevice, overBlend, clampedSampler
//   draw             drawFrame: Device::draw and read-back
// with each phase's time in RenderStats (PhaseTimer) and every per-frame array leased from the
// context's scratch pools. Not public API: include only from tetra/ sources.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/lru_cache.h"
#include "core/parallel.h"
#include "core/scratch_pool.h"
#include "raster/texture.h"
#include "tetra/knobs.h"
#include "tetra/render.h"
#include "tetra/tables/preint.h"

namespace tetrast::tetra::detail {

struct ContextCaches;  // tetra/context_caches.h

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Adds the seconds from construction to stop() (or destruction) to one RenderStats field.
class PhaseTimer {
  public:
    explicit PhaseTimer(double& into) : into_(&into), t0_(Clock::now()) {}
    ~PhaseTimer() { stop(); }
    PhaseTimer(const PhaseTimer&) = delete;
    PhaseTimer& operator=(const PhaseTimer&) = delete;
    void stop() {
        if (into_) *into_ += since(t0_);
        into_ = nullptr;
    }
    Clock::time_point started() const { return t0_; }

  private:
    double* into_;
    Clock::time_point t0_;
};

// One frame: the request, the statistics it fills, and the context's caches it draws from.
struct Frame {
    const RenderRequest& rq;
    RenderStats& st;
    ContextCaches& caches;
};

// The cells an algorithm draws, in drawing order, and the ranges its tables need.
struct PreparedCells {
    struct Arrays {
        std::vector<uint8_t> visible;
        std::vector<uint32_t> order, drawList;
    };
    ScratchPool<PreparedCells::Arrays>::Lease arrays;  // holds drawList's storage
    std::span<const uint32_t> drawList;  // visible cells; sorted back to front when sorted
    double sMin = 0, sMax = 1;           // scalar range of the mesh (sMax > sMin)
    double lMax = 1;                     // longest edge of a drawn cell (> 0)
};

// Culls cells whose scalar range the TF maps to nothing (knob `cull`), orders the rest by the
// knob `sort` ("auto": none for order-independent models, else mpvo on convex meshes and
// mpvonc otherwise; `orderIndependent` says whether this algorithm's model commutes), and
// measures the ranges. Fills st.prepareSeconds, sortSeconds, sortBuildSeconds, tetsCulled,
// sortMethod, cellsInCycles.
PreparedCells prepareCells(const Frame& f, bool orderIndependent);

// The table layout of the knobs over the prepared cells' ranges: lut_size² × lut_length
// texels over [sMin, sMax] and lengths up to lMax, the knobs' length axis and storage.
TableLayout tableLayout(const LutKnobs& lut, const PreparedCells& cells);

// Corner positions and scalars of cell t, for the CPU-side projection of PT and its
// variants. false when a corner is at or behind the eye plane (clip w ≤ 0): the cell is
// skipped and counted as tetsBehindEye. `clip` receives viewProj · (p, 1) per corner.
inline bool gatherTet(const TetMesh& mesh, uint32_t t, const glm::dmat4& viewProj,
                      std::array<glm::dvec3, 4>& p, std::array<double, 4>& sv,
                      std::array<glm::dvec4, 4>& clip) {
    const Tet& v = mesh.tets[t];
    const auto s = mesh.scalar();
    bool behind = false;
    for (size_t k = 0; k < 4; ++k) {
        p[k] = mesh.position(v[k]);
        sv[k] = s[v[k]];
        clip[k] = viewProj * glm::dvec4(p[k], 1.0);
        behind = behind || !(clip[k].w > 0.0);
    }
    return !behind;
}

// The CPU-side projection loop of PT and its variants, over the drawn-list slots in parallel
// (chunks of 1024; each slot is independent, so the result does not depend on the thread
// count): onCell(i, p, sv, clip) for slot i whose corners are all in front of the eye,
// onBehind(i) for the others (their vertex data must still be written: the draw reads every
// slot's five vertices).
template <class OnCell, class OnBehind>
void forEachProjectedCell(const TetMesh& mesh, std::span<const uint32_t> drawList,
                          const glm::dmat4& viewProj, OnCell&& onCell, OnBehind&& onBehind) {
    parallelFor(drawList.size(), 1024, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            std::array<glm::dvec3, 4> p;
            std::array<double, 4> sv;
            std::array<glm::dvec4, 4> clip;
            if (gatherTet(mesh, drawList[i], viewProj, p, sv, clip))
                onCell(i, p, sv, clip);
            else
                onBehind(i);
        }
    });
}

// The index list of PT fans / Kraus splits, 5 vertices per drawn-list slot: for every slot i
// with count[i] > 0, in slot order, its count[i] triangles tri[i][k] offset by 5·i. Slots with
// count 0 (a corner behind the eye) are counted in st.tetsBehindEye, the others in
// st.tetsDrawn and st.class1 / class2 by ptClass[i]. Built in parallel over fixed chunks (a
// prefix sum of their triangle counts places each chunk), so the list does not depend on the
// thread count; `indices` keeps its storage from one frame to the next.
using FanTriangles = std::array<std::array<uint8_t, 3>, 4>;
void buildFanIndices(const std::vector<uint8_t>& count, const std::vector<FanTriangles>& tri,
                     const std::vector<uint8_t>& ptClass, RenderStats& st,
                     std::vector<uint32_t>& indices);

// ---- device set-up and draw ---------------------------------------------------------------

// The frame's viewport (the camera's size) and cleared colour (the request's background).
void startDevice(pipeline::Device& dev, const RenderRequest& rq);
// Back-to-front "over" for premultiplied colour: ONE, ONE_MINUS_SRC_ALPHA (RGB and alpha).
raster::BlendState overBlend();
// CLAMP_TO_EDGE on every axis, one filter for minification and magnification.
raster::SamplerState clampedSampler(raster::TexFilter filter);
// Device::draw and read-back: fills st.draw and st.deviceSeconds, and st.drawSeconds with
// the time since drawStart (the start of the frame's CPU per-cell work).
Image drawFrame(pipeline::Device& dev, const pipeline::VertexArrays& va,
                std::span<const uint32_t> indices, RenderStats& st, Clock::time_point drawStart);

// ---- table textures -----------------------------------------------------------------------

// The textures of a pre-integrated table, built by `build` on the first request for this
// (table object, layout tag, texture knobs) and shared read-only by later renders: the
// quantising upload of a 256×256×16 table costs tens of ms per frame otherwise. `tag` names
// the texel layout the caller builds (e.g. "kraus-hilo16").
using TextureList = std::vector<std::shared_ptr<raster::Texture>>;
struct TableTextureKey {
    std::shared_ptr<const PreintTable> table;  // held, so its address is never reused
    std::string tag;
    raster::TextureKnobs knobs;
};
struct SameTableTextures {
    bool operator()(const TableTextureKey& a, const TableTextureKey& b) const;
};
using TableTextureCache = LruCache<TableTextureKey, TextureList, SameTableTextures>;
TextureList cachedTableTextures(TableTextureCache& cache,
                                const std::shared_ptr<const PreintTable>& table,
                                const std::string& tag, const raster::TextureKnobs& knobs,
                                const std::function<TextureList()>& build);
// A 3D texture of the table's RGBA texels (RGBA8 or RGBA32F), channel c divided by
// divide[c] (pt/preint uploads the colours as they are; pt/kraus scales them into [0, 1]).
std::shared_ptr<raster::Texture> rgbaTableTexture(const PreintTable& table,
                                                  raster::TexFormat format,
                                                  const std::array<double, 4>& divide,
                                                  const raster::TextureKnobs& knobs);

}  // namespace tetrast::tetra::detail
