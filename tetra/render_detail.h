// Internal pieces shared by the algorithms behind tetra::render (design.md §2, §8): the
// common "prepare" and "sort" steps and one entry point per algorithm. Not part of the
// public API; include only from tetra/*.cpp.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <vector>

#include "core/image.h"
#include "raster/texture.h"
#include "tetra/render.h"

namespace tetrast::tetra::detail {

using Clock = std::chrono::steady_clock;
inline double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The cells an algorithm draws, in drawing order, and the ranges its tables need.
struct PreparedCells {
    std::vector<uint32_t> drawList;  // visible cells; sorted back to front when sorted
    double sMin = 0, sMax = 1;       // scalar range of the mesh (sMax > sMin)
    double lMax = 1;                 // longest edge of a drawn cell (> 0)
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
inline bool gatherTet(const TetMesh& mesh, uint32_t t, const glm::dmat4& viewProj,
                      std::array<glm::dvec3, 4>& p, std::array<double, 4>& sv) {
    const Tet& v = mesh.tets[t];
    const auto s = mesh.scalar();
    bool behind = false;
    for (size_t k = 0; k < 4; ++k) {
        p[k] = mesh.position(v[k]);
        sv[k] = s[v[k]];
        behind = behind || !((viewProj * glm::dvec4(p[k], 1.0)).w > 0.0);
    }
    return !behind;
}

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
