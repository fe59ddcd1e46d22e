// Internal to the Device (pipeline/device/*.cpp), not a public API: the fragment key, the
// derived state and the routine cache (state.cpp), the draw context and triangle records the
// tile routines consume (routines.cpp, fused.cpp), and the per-draw buffers and tile grid of
// the draw (draw.cpp, tiles.cpp).
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <span>
#include <type_traits>
#include <unordered_map>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/scratch_pool.h"
#include "pipeline/device.h"
#include "pipeline/fixed_function.h"
#include "pipeline/stages.h"
#include "raster/fragment_ops.h"
#include "raster/framebuffer.h"
#include "raster/rasterizer.h"

namespace tetrast::pipeline::device_detail {

using raster::Rect;

struct TileStats {
    uint64_t fragments = 0, killedStage = 0, killedAlpha = 0, killedDepth = 0, written = 0;
};

// A triangle ready for traversal: setup plus per-vertex interpolation data in setup order.
// attr[k] points at the nslots × 4 varyings of setup vertex k: straight into the
// post-transform vertex buffer for a triangle no plane cut (no copy), else into its chunk's
// attribute arena of clipped vertices (arenaOffset ≥ 0 until resolved, once the arena no
// longer grows).
template <class Real>
struct RasterTri {
    raster::TriangleSetup s;
    Real rArea;
    Real z[3], iw[3];
    int32_t arenaOffset;  // of 3 × nslots × 4 Reals in the chunk arena, or −1
    const Real* attr[3];
};

template <class Real>
struct DrawContext {
    raster::Framebuffer* fb = nullptr;
    int bits = 8;
    int nslots = 0;
    int slotGroup[kVaryingGroups] = {};
    uint8_t slotLinear[kVaryingGroups] = {};
    uint8_t slotProjective[kVaryingGroups] = {};
    uint8_t slotQuant[kVaryingGroups] = {};  // colour bits (0 = none)
    raster::FixRound colorTie = raster::FixRound::NearestHalfUp;
    const FragmentStage* stage = nullptr;
    bool stageWritesDepth = false;
    TextureAccess<Real> tex;
    raster::AlphaTestParams alpha{};
    raster::DepthTestParams depth{};
    raster::ColorWriteParams cw{};
    raster::ColorWriteFn<Real> write = nullptr;
    bool inlineOver8 = false;  // RGBA8, ONE/ONE_MINUS_SRC_ALPHA, ADD, exact, half up, no dither
    // The generic routine packs covered fragments densely (FragmentStage::lanesIndependent).
    bool compactLanes = false;
};

// A tile routine draws the triangles binned to one tile, in submission order, clipped to
// the tile's rectangle.
template <class Real>
using TileFn = void (*)(const DrawContext<Real>&, std::span<const RasterTri<Real>* const>,
                        const Rect&, TileStats&);

// A routine that draws one triangle at a time, as a TileFn.
template <class Real>
using TriangleFn = void (*)(const DrawContext<Real>&, const RasterTri<Real>&, const Rect&,
                            TileStats&);
template <class Real, TriangleFn<Real> F>
void eachTriangle(const DrawContext<Real>& ctx, std::span<const RasterTri<Real>* const> tris,
                  const Rect& tile, TileStats& st) {
    for (const RasterTri<Real>* t : tris) F(ctx, *t, tile, st);
}

struct Routine {
    const char* name = "";
    TileFn<float> f32 = nullptr;
    TileFn<double> f64 = nullptr;
    // Used instead of f32 when the draw's subpixel bits are ≤ kFusedMaxSubpixelBits.
    TileFn<float> f32Fused = nullptr;
    const char* fusedName = "";
};

// The generic routine (routines.cpp): the specification every other routine equals.
Routine genericRoutine();
template <class Real>
void genericTile(const DrawContext<Real>& ctx, std::span<const RasterTri<Real>* const> tris,
                 const Rect& tile, TileStats& st);

// popcount of a 4-lane quad mask without a libgcc call (the build has no -mpopcnt).
inline uint64_t pop(uint32_t m) {
    return static_cast<uint64_t>((m & 1u) + ((m >> 1) & 1u) + ((m >> 2) & 1u) + ((m >> 3) & 1u));
}

// Fused binary32 routines for the fixed-function volume-rendering fragment with the RGBA8
// ONE/ONE_MINUS_SRC_ALPHA blend (DrawContext::inlineOver8), SSE2, all four lanes of a quad in
// one register (fused.cpp). Bit-identical to the generic routine; they need edge
// functions exact in binary64, i.e. subpixel bits ≤ kFusedMaxSubpixelBits (|E| < 2^(31+2b)).
enum class FusedKind : uint8_t { Col0, Col0TimesTex3d, ReplaceTex3d };
inline constexpr int kFusedMaxSubpixelBits = 11;
// nullptr when the build has no SSE2.
TileFn<float> fusedOver8Routine(FusedKind kind);

// The RGBA8 "over" colour write (DrawContext::inlineOver8) of one binary32 quad: exactly
// raster::chooseColorWrite's writeRgba8Blend for it (encodeUnorm8 half up, then
// raster::blend8OneInvSrcAlpha), SSE2 when available.
void writeOver8Quad(raster::Framebuffer& fb, int x, int y, const raster::QuadColor<float>& c,
                    unsigned mask);
#if defined(__SSE2__)
// The same with the colour in registers (lane k of each vector is pixel k of the quad).
void writeOver8Lanes(raster::Framebuffer& fb, int x, int y, __m128 r, __m128 g, __m128 b, __m128 a,
                     unsigned mask);
#endif

// ---- keys and the routine cache --------------------------------------------------------------

// The fragment-side key: everything that selects code, normalised (disabled features are
// zero). Always made by zeroedKey(), so padding compares and hashes equal.
struct FragmentKey {
    uint8_t real;          // 0 binary32, 1 binary64
    uint8_t programmable;  // a FragmentStage is attached (its code is its own)
    uint16_t groups, linear, projective;
    uint8_t colorBits;
    raster::FixRound colorTie;
    struct UnitKey {
        uint8_t enabled;
        TexEnvMode env;
        raster::BaseFormat base;
        uint8_t trilinearRgba8;  // raster::trilinearRgba8FastPathApplies
    } unit[kMaxTextureUnits];
    uint8_t alphaEnabled;
    raster::CompareFunc alphaFunc;
    uint8_t depthEnabled;
    raster::CompareFunc depthFunc;
    uint8_t depthWrite;
    uint8_t stageWritesDepth;
    raster::ColorFormat cwFormat;
    uint8_t blend;
    raster::BlendEquation eqRgb, eqAlpha;
    raster::BlendFactor srcRgb, dstRgb, srcAlpha, dstAlpha;
    uint8_t colorMask, dither;
    raster::BlendArith8 arith8;
    raster::FixRound cwTie;
};

inline FragmentKey zeroedKey() {
    FragmentKey k;
    std::memset(&k, 0, sizeof k);
    return k;
}

// Hash (FNV-1a over the bytes) and equality (memcmp) of a zero-filled key.
struct FragmentKeyHash {
    size_t operator()(const FragmentKey& k) const noexcept {
        const auto* b = reinterpret_cast<const unsigned char*>(&k);
        uint64_t h = 1469598103934665603ull;
        for (size_t i = 0; i < sizeof k; ++i) h = (h ^ b[i]) * 1099511628211ull;
        return static_cast<size_t>(h);
    }
};
struct FragmentKeyEq {
    bool operator()(const FragmentKey& a, const FragmentKey& b) const noexcept {
        return std::memcmp(&a, &b, sizeof(FragmentKey)) == 0;
    }
};
using RoutineCache = std::unordered_map<FragmentKey, Routine, FragmentKeyHash, FragmentKeyEq>;

// The routine for a key: a fast path when fastPaths and the key is in its domain, else the
// generic routine (routines.cpp).
Routine chooseRoutine(const FragmentKey& k, bool fastPaths);

// RGBA8, ONE/ONE_MINUS_SRC_ALPHA for both, ADD, full colour mask, no dither, exact blender,
// half up: raster::blend8OneInvSrcAlpha (writeOver8Quad and the fused routines).
bool isOver8(const FragmentKey& k);

// ---- derived state ---------------------------------------------------------------------------

// The geometry-side inputs of a draw.
struct DrawInputs {
    const Profile* profile;
    raster::RasterState rs;
    raster::GuardBand guard;
    const VertexStage* vstage;
    const FragmentStage* fstage;
    VaryingSpec spec;
    uint16_t neededOutputs;
};

// Everything Device::draw derives from PipelineState, the profile and the framebuffer
// formats; rebuilt only for the dirty parts (Device::derive).
struct DerivedState {
    DrawInputs in{};
    std::unique_ptr<FixedFunctionFragmentStage> ffFrag;  // no fragment stage bound
    std::optional<FixedFunctionVertexStage> ffVert;      // no vertex stage bound
    FragmentKey key = zeroedKey();
    bool f64 = false;  // binary64 interpolation
    DrawContext<float> ctxF;
    DrawContext<double> ctxD;
    TileFn<float> routineF = nullptr;
    TileFn<double> routineD = nullptr;
    const char* routineName = "";
};

// ---- per-draw buffers ------------------------------------------------------------------------

// std::vector without the zero-fill of resize(): every element the draw reads it wrote first.
template <class T>
struct UninitAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = UninitAllocator<U>;
    };
    UninitAllocator() = default;
    template <class U>
    UninitAllocator(const UninitAllocator<U>&) noexcept {}
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        if constexpr (sizeof...(Args) == 0)
            ::new (static_cast<void*>(p)) U;  // default-initialised: POD left as is
        else
            ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};
template <class T>
using UninitVector = std::vector<T, UninitAllocator<T>>;

template <class Real>
struct PrimOut {
    UninitVector<RasterTri<Real>> tris;
    UninitVector<Real> attr;  // clipped vertices' varyings (3 × nslots × 4 per triangle)
    DrawStats stats;
};

// Buffers of one draw, leased from a DeviceScratch (pipeline/device.h) for its duration.
template <class Real>
struct Scratch {
    UninitVector<uint32_t> dense, usedList;
    UninitVector<Real> post;
    std::vector<PrimOut<Real>> chunks;
    UninitVector<uint32_t> chunkBins;  // [chunk][tile] counts, then fill positions
    UninitVector<uint32_t> binStart, activeTiles, schedule;
    UninitVector<const RasterTri<Real>*> binItems;
    std::vector<TileStats> tileStats;
};

}  // namespace tetrast::pipeline::device_detail

namespace tetrast::pipeline {

struct DeviceScratch::Pools {
    ScratchPool<device_detail::Scratch<float>, 4> f32;
    ScratchPool<device_detail::Scratch<double>, 4> f64;
    template <class Real>
    ScratchPool<device_detail::Scratch<Real>, 4>& get() {
        if constexpr (std::is_same_v<Real, double>)
            return f64;
        else
            return f32;
    }
};

}  // namespace tetrast::pipeline

namespace tetrast::pipeline::device_detail {

// The framebuffer's kTileSize × kTileSize tiles, row-major.
struct TileGrid {
    int tilesX = 0, tilesY = 0;
    size_t nTiles = 0;
    TileGrid(int width, int height)
        : tilesX((width + kTileSize - 1) / kTileSize),
          tilesY((height + kTileSize - 1) / kTileSize),
          nTiles(size_t(tilesX) * size_t(tilesY)) {}
    // f(tile) for every tile the bounding box touches.
    template <class F>
    void forTiles(const Rect& b, F&& f) const {
        for (int ty = b.y0 / kTileSize; ty <= (b.y1 - 1) / kTileSize; ++ty)
            for (int tx = b.x0 / kTileSize; tx <= (b.x1 - 1) / kTileSize; ++tx)
                f(size_t(ty * tilesX + tx));
    }
};

// Tile binning and drawing (tiles.cpp). binTriangles: each chunk's triangles counted per
// tile in sc.chunkBins (by the caller) become tile lists in sc.binItems, tile-major then
// chunk, each chunk's triangles in submission order; returns the tiles touched.
// drawTiles: runs `routine` on every touched tile (clipped to `scissor`), in parallel, and
// adds the tiles' statistics to `stats`.
template <class Real>
size_t binTriangles(const TileGrid& grid, size_t nChunks, Scratch<Real>& sc);
template <class Real>
void drawTiles(const DrawContext<Real>& ctx, TileFn<Real> routine, const TileGrid& grid,
               const Rect& scissor, Scratch<Real>& sc, DrawStats& stats);

}  // namespace tetrast::pipeline::device_detail

namespace tetrast::pipeline {

struct Device::Impl {
    device_detail::RoutineCache cache;
    device_detail::DerivedState derived;
};

}  // namespace tetrast::pipeline
