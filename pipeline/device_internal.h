// Internal to the Device (pipeline/device*.cpp): the per-draw context and triangle records the
// tile routines consume, and the fused SSE2 routines of device_fused.cpp. Not a public API.
#pragma once

#include <cstdint>
#include <span>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// popcount of a 4-lane quad mask without a libgcc call (the build has no -mpopcnt).
inline uint64_t pop(uint32_t m) {
    return static_cast<uint64_t>((m & 1u) + ((m >> 1) & 1u) + ((m >> 2) & 1u) + ((m >> 3) & 1u));
}

// Fused binary32 routines for the fixed-function volume-rendering fragment with the RGBA8
// ONE/ONE_MINUS_SRC_ALPHA blend (DrawContext::inlineOver8), SSE2, all four lanes of a quad in
// one register (device_fused.cpp). Bit-identical to the generic routine; they need edge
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

}  // namespace tetrast::pipeline::device_detail
