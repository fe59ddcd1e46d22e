// Internal pieces shared by the algorithms behind tetra::render (design.md §2, §8): the
// common "prepare" and "sort" steps and one entry point per algorithm. Not part of the
// public API; include only from tetra/*.cpp.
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
#include "core/scratch_pool.h"
#include "raster/texture.h"
#include "tetra/preint.h"
#include "tetra/render.h"

namespace tetrast::tetra::detail {

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The cells an algorithm draws, in drawing order, and the ranges its tables need.
struct PreparedCells {
    struct Arrays {
        std::vector<uint8_t> visible;
        std::vector<uint32_t> order, drawList;
    };
    ScratchPool<Arrays>::Lease arrays;   // holds drawList's storage
    std::span<const uint32_t> drawList;  // visible cells; sorted back to front when sorted
    double sMin = 0, sMax = 1;           // scalar range of the mesh (sMax > sMin)
    double lMax = 1;                     // longest edge of a drawn cell (> 0)
};

// Culls cells whose scalar range the TF maps to nothing (variant knob `cull`), orders the
// rest by the variant's `sort` knob ("auto": none for order-independent models, else mpvo on
// convex meshes and mpvonc otherwise; `orderIndependent` says whether this algorithm's model
// commutes), and measures the ranges. Fills st.prepareSeconds, sortSeconds, tetsCulled,
// sortMethod, cellsInCycles.
PreparedCells prepareCells(const RenderRequest& rq, bool orderIndependent, RenderStats& st);

// Corner positions and scalars of cell t, for the CPU-side projection of PT and its
// variants. false when a corner is at or behind the eye plane (clip w ≤ 0): the cell is
// skipped and counted as tetsBehindEye.
// `clip` receives viewProj · (p, 1) per corner (for classifyTet).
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

// The textures of a pre-integrated table, built by `build` on the first request for this
// (table object, layout tag, texture knobs) and shared read-only by later renders: the
// quantising upload of a 256×256×16 table costs tens of ms per frame otherwise. `tag` names
// the texel layout the caller builds (e.g. "kraus-hilo"); the cache holds the most recent
// kTableTextureCacheEntries entries.
inline constexpr size_t kTableTextureCacheEntries = 4;
using TextureList = std::vector<std::shared_ptr<raster::Texture>>;
TextureList cachedTableTextures(const std::shared_ptr<const PreintTable>& table,
                                const std::string& tag, const raster::TextureKnobs& knobs,
                                const std::function<TextureList()>& build);
size_t tableTextureCacheSize();

// One entry point per algorithm (variant.algorithm); each fills the rest of `st`.
Image renderPt(const RenderRequest& rq, RenderStats& st);     // tetra/pt_render.cpp
Image renderKraus(const RenderRequest& rq, RenderStats& st);  // tetra/kraus_render.cpp
Image renderVicp(const RenderRequest& rq, RenderStats& st);   // tetra/vicp_render.cpp

// The program texts pt/kraus assembles for a variant (kraus.vp / kraus.fp cut by
// selectProgramText), exposed for tests and `tetrast eval`.
struct KrausPrograms {
    std::string vertex, fragment;
};
KrausPrograms krausPrograms(const Variant& variant);
// The pseudo-random RGBA8 texture of the dithering (texture unit 2, one texel per pixel,
// repeated; fixed SplitMix64 bytes) and its sampler (NEAREST, REPEAT).
inline constexpr int kKrausNoiseSize = 64;
std::shared_ptr<raster::Texture> krausNoiseTexture();
inline raster::SamplerState krausNoiseSampler() {
    raster::SamplerState s;
    s.minFilter = s.magFilter = raster::TexFilter::Nearest;
    return s;
}

}  // namespace tetrast::tetra::detail
