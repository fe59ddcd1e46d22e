// pipeline::Device — the emulated GL-like device (docs/architecture.md §3).
//
// Bound state (PipelineState: viewport, depth range, cull/front face, scissor, texture units
// with textures and env modes, alpha/depth test, blend state, and optional programmable
// vertex/fragment stages), with the profile and the framebuffer's formats, is reduced to
// per-stage normalised keys (zero-filled, memcmp-comparable, disabled features zeroed) and
// the draw's routines. The setters mark what they change dirty; the next draw derives the
// dirty parts once and every later draw with unchanged state reuses them. A hash map caches
// a routine per fragment key: the generic routine (the specification) or a fused fast path
// that is bit-identical to it (tests/pipeline/device_test.cpp checks this on seeded random
// state). The implementation lives in pipeline/device/ (state.cpp: the setters and the
// derivation; draw.cpp: the draw; tiles.cpp: binning and the tile schedule; routines.cpp and
// fused.cpp: the tile routines).
//
// draw(vertices, indices): the vertex stage runs once on every vertex the indices use;
// triangles are assembled, clipped (near/far + guard band, raster/clip.h), snapped, set up
// (raster/rasterizer.h), culled, and binned to 64×64 tiles in submission order. Tiles are
// rasterized in parallel with TBB; within a tile, primitives are processed strictly in
// submission order, so every framebuffer is bit-identical for any thread count.
#pragma once

#include <array>
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/image.h"
#include "pipeline/fixed_function.h"
#include "pipeline/profile.h"
#include "pipeline/stages.h"
#include "raster/fragment_ops.h"
#include "raster/framebuffer.h"
#include "raster/rasterizer.h"
#include "raster/texture.h"

namespace tetrast::pipeline {

inline constexpr int kTileSize = 64;  // pixels per tile side (binning granularity)

// Vertex arrays as glVertexAttribPointer would describe them: `size` components (1..4;
// missing ones default to (0, 0, 0, 1)), `stride` in elements between vertices (0 = size),
// binary32 or binary64 data. An absent array uses the current attribute value.
struct VertexArrays {
    struct Attrib {
        const float* f = nullptr;
        const double* d = nullptr;
        int size = 4;
        size_t stride = 0;
        bool present() const { return f || d; }
    };
    size_t count = 0;
    std::array<Attrib, kVertexAttribs> attrib{};

    VertexArrays& set(int a, const float* data, int size, size_t stride = 0) {
        attrib[size_t(a)] = Attrib{data, nullptr, size, stride};
        return *this;
    }
    VertexArrays& set(int a, const double* data, int size, size_t stride = 0) {
        attrib[size_t(a)] = Attrib{nullptr, data, size, stride};
        return *this;
    }
};

// Statistics of one draw (or summed over draws).
struct DrawStats {
    uint64_t vertices = 0;          // vertex-stage invocations (distinct used vertices)
    uint64_t triangles = 0;         // submitted
    uint64_t clippedAway = 0;       // entirely outside near/far
    uint64_t invalid = 0;           // NaN / infinite positions
    uint64_t trianglesClipped = 0;  // triangles after clipping (fan pieces), before culling
    uint64_t culled = 0;            // back/front-face culling
    uint64_t degenerate = 0;        // zero snapped area
    uint64_t offscreen = 0;         // bounding box misses the scissor
    uint64_t rasterized = 0;        // triangles binned
    uint64_t tilesTouched = 0;      // tiles with at least one triangle
    uint64_t fragments = 0;         // covered pixel centres
    uint64_t killedStage = 0;       // discarded by the fragment stage (KIL, CULL, ...)
    uint64_t killedAlpha = 0;       // failed the alpha test
    uint64_t killedDepth = 0;       // failed the depth test
    uint64_t written = 0;           // reached the colour write
    DrawStats& operator+=(const DrawStats& o);
    std::string str() const;
};

struct PipelineCounters {  // state derivation and routine cache behaviour, for tests and reports
    uint64_t derivations = 0;     // draws that derived their state (a setter changed it)
    uint64_t routineLookups = 0;  // fragment-key lookups (derivations with fast paths on)
    uint64_t routineMisses = 0;
};

// The bound state: what the application set, field for field as the GL names it. A bound
// texture's target, format and size, and a bound stage's interface (inputs, depth write,
// lane independence), are read when the state is derived; texel data is read by every draw.
struct PipelineState {
    raster::Viewport viewport{};
    double depthNear = 0.0, depthFar = 1.0;
    raster::CullFace cull = raster::CullFace::None;
    raster::FrontFace front = raster::FrontFace::Ccw;
    std::optional<raster::Rect> scissor;
    glm::dmat4 mvp{1.0};  // fixed-function clip-from-object matrix
    // Current attributes (no derived part: every draw reads them as they are).
    std::array<std::array<double, 4>, kVertexAttribs> current{};
    struct Unit {
        std::shared_ptr<const raster::Texture> texture;
        raster::SamplerState sampler;
        TexEnvMode env = TexEnvMode::Modulate;
        bool enabled = false;
    };
    std::array<Unit, kMaxTextureUnits> units{};
    raster::AlphaTestState alpha{};
    raster::DepthTestState depth{};
    raster::BlendState blend{};
    std::shared_ptr<const VertexStage> vertexStage;
    std::shared_ptr<const FragmentStage> fragmentStage;
};

// What a setter invalidates (Device::draw re-derives the marked parts).
enum DirtyBits : uint32_t {
    kDirtyRaster = 1u,    // viewport, depth range, faces, scissor, framebuffer size
    kDirtyVertex = 2u,    // MVP, vertex stage
    kDirtyFragment = 4u,  // texture units, fragment stage, tests, blend, formats, fast paths
    kDirtyAll = 7u,
};

// The per-draw buffers of Devices (post-transform vertices, triangle records, tile bins): tens
// of MB for the largest meshes, and renderers create a Device per frame, so they are leased
// from pools and keep their capacity from draw to draw (no page faults, no zero-fill in the
// steady state). Several Devices may draw at once: each draw leases its own buffers. A
// tetra::RenderContext owns one; a Device given none uses DeviceScratch::process().
class DeviceScratch {
  public:
    DeviceScratch();
    ~DeviceScratch();
    DeviceScratch(const DeviceScratch&) = delete;
    DeviceScratch& operator=(const DeviceScratch&) = delete;
    static DeviceScratch& process();
    // Buffers kept idle for the next draws (binary32 and binary64 draws have their own).
    size_t idle() const;
    struct Pools;  // device/internal.h
    Pools& pools() { return *pools_; }

  private:
    std::unique_ptr<Pools> pools_;
};

class Device {
  public:
    // `scratch`: where draws lease their buffers (null: DeviceScratch::process()); it must
    // outlive the Device.
    explicit Device(Profile profile = Profile::gf3(), DeviceScratch* scratch = nullptr);
    ~Device();
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    const Profile& profile() const { return profile_; }
    // Changes knobs; the framebuffer keeps its format until the next resize().
    void setProfile(const Profile& p);

    // ---- framebuffer ------------------------------------------------------------------
    // (Re)creates the framebuffer in the profile's formats (fb.color, fb.depth) and sets
    // the viewport to cover it.
    void resize(int width, int height);
    raster::Framebuffer& framebuffer() { return fb_; }
    const raster::Framebuffer& framebuffer() const { return fb_; }
    void clear(const std::array<double, 4>& rgba, double depth = 1.0);
    Image readBack() const { return fb_.readBack(); }

    // ---- transform and rasterization state (GL names) ----------------------------------
    void setViewport(int x, int y, int width, int height);
    void setDepthRange(double nearZ, double farZ);  // clamped to [0, 1]
    void setCullFace(raster::CullFace c) { set(state_.cull, c, kDirtyRaster); }
    void setFrontFace(raster::FrontFace f) { set(state_.front, f, kDirtyRaster); }
    void setScissor(std::optional<raster::Rect> r) { set(state_.scissor, r, kDirtyRaster); }
    // Fixed-function clip-from-object matrix (column-major glm).
    void setMvp(const glm::dmat4& mvp) { set(state_.mvp, mvp, kDirtyVertex); }
    // The GL current attribute a (used where no array is bound). Default (0,0,0,1), except
    // COL0 = (1,1,1,1).
    void setCurrentAttrib(int a, const std::array<double, 4>& v);

    // ---- texture units ------------------------------------------------------------------
    void bindTexture(int unit, std::shared_ptr<const raster::Texture> tex,
                     const raster::SamplerState& sampler = {});
    void setTexEnv(int unit, TexEnvMode mode);
    void enableTexture(int unit, bool on);  // glEnable(GL_TEXTURE_xD) for the unit

    // ---- per-fragment operations ----------------------------------------------------------
    void setAlphaTest(const raster::AlphaTestState& s) { set(state_.alpha, s, kDirtyFragment); }
    void setDepthTest(const raster::DepthTestState& s) { set(state_.depth, s, kDirtyFragment); }
    void setBlend(const raster::BlendState& s) { set(state_.blend, s, kDirtyFragment); }

    // ---- programmable stages (nullptr = fixed function) ----------------------------------
    void setVertexStage(std::shared_ptr<const VertexStage> s) {
        set(state_.vertexStage, std::move(s), kDirtyVertex);
    }
    void setFragmentStage(std::shared_ptr<const FragmentStage> s) {
        set(state_.fragmentStage, std::move(s), kDirtyFragment);
    }
    const PipelineState& state() const { return state_; }

    // Draws indexed triangles (3 indices each). Bad indices → InputError naming the
    // position and value; state the hardware cannot do → UnsupportedError before any pixel
    // is touched.
    DrawStats draw(const VertexArrays& vertices, std::span<const uint32_t> indices);

    // Testing / reporting: disable fast paths (always run the generic routine); the name
    // of the routine the last draw used; cache counters.
    void setFastPaths(bool on) { set(fastPaths_, on, kDirtyFragment); }
    const std::string& lastRoutine() const { return lastRoutine_; }
    const PipelineCounters& counters() const { return counters_; }

    struct Impl;

  private:
    template <class T, class V>
    void set(T& field, V&& value, uint32_t dirty) {
        field = std::forward<V>(value);
        dirty_ |= dirty;
    }
    // Derives the dirty parts of the state (device/state.cpp); clears dirty_ once all succeed.
    void derive();
    void deriveFragment(const std::array<TexEnvUnit, kMaxTextureUnits>& ffUnits);

    Profile profile_;
    raster::Framebuffer fb_;
    PipelineState state_;
    uint32_t dirty_ = kDirtyAll;
    bool fastPaths_ = true;
    std::string lastRoutine_;
    PipelineCounters counters_{};
    std::unique_ptr<Impl> impl_;  // derived state and routine cache
    DeviceScratch* scratch_;
};

}  // namespace tetrast::pipeline
