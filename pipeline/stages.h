// Interfaces of the programmable stages the Device draw loop calls (docs/architecture.md
// §3). The fixed-function paths (pipeline/fixed_function.h) implement the same
// interfaces, so NV/ARB vertex programs, texture shaders + register combiners and ARB
// fragment programs attach later without changing the draw loop.
//
//  * A VertexStage runs over SoA batches of vertices: attribute arrays v[0..15] in,
//    o[HPOS], o[COL0], o[COL1], o[BFC0], o[BFC1], o[FOGC], o[PSIZ], o[TEX0..7] out (the
//    NV_vertex_program register set). Values travel as binary64; a binary32 stage stores
//    binary32 values, which binary64 holds exactly.
//  * A FragmentStage runs over batches of 2×2 quads of one triangle: interpolated inputs
//    (window position, COL0, COL1, FOGC, TEX0..7) and texture access in; colour, optional
//    depth, and a kill mask out. It is called with binary32 quads on the gf3/nv3x/nv40
//    interpolators and binary64 quads for `raster.interp = binary64`.
// Both are called concurrently from several threads on disjoint data: run() must be const
// and thread safe, and must not allocate per fragment.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "raster/texture.h"

namespace tetrast::pipeline {

inline constexpr int kVertexAttribs = 16;  // v[0..15]; NV aliases OPOS=0 … TEX0..7=8..15
inline constexpr int kVertexOutputs = 15;  // o[HPOS] … o[TEX7]
inline constexpr int kMaxTextureUnits = 8;

// Attribute aliases of NV_vertex_program.
enum VertexAttrib : int {
    kAttribPosition = 0,
    kAttribWeight = 1,
    kAttribNormal = 2,
    kAttribColor0 = 3,
    kAttribColor1 = 4,
    kAttribFog = 5,
    kAttribTex0 = 8,
};
// Output registers, in NV_vertex_program order.
enum VertexOut : int {
    kOutHpos = 0,
    kOutCol0 = 1,
    kOutCol1 = 2,
    kOutBfc0 = 3,
    kOutBfc1 = 4,
    kOutFogc = 5,
    kOutPsiz = 6,
    kOutTex0 = 7,
};

// SoA batch. attrib[a][c] points at `count` values of component c of v[a]; a null pointer
// means "current[a][c] for every vertex" (the GL current attribute).
struct VertexStageInput {
    size_t count = 0;
    std::array<std::array<const double*, 4>, kVertexAttribs> attrib{};
    std::array<std::array<double, 4>, kVertexAttribs> current{};
};
// out[o][c] receives `count` values of o[o].c; null pointers are outputs the device does
// not need (skip them). Unwritten outputs must be (0, 0, 0, 1).
struct VertexStageOutput {
    std::array<std::array<double*, 4>, kVertexOutputs> out{};
};

class VertexStage {
  public:
    virtual ~VertexStage() = default;
    virtual const char* name() const = 0;
    // Bit o set if o[o] is written (HPOS must be).
    virtual uint16_t outputsWritten() const = 0;
    virtual void run(const VertexStageInput& in, const VertexStageOutput& out) const = 0;
};

// Interpolated inputs of the fragment stage: 11 groups of 4 components.
enum class Varying : uint8_t {
    Col0,
    Col1,
    Fogc,  // x = fog coordinate, y..w = 0
    Tex0,
    Tex1,
    Tex2,
    Tex3,
    Tex4,
    Tex5,
    Tex6,
    Tex7,
};
inline constexpr int kVaryingGroups = 11;
inline constexpr uint16_t varyingBit(Varying v) { return uint16_t(1u << static_cast<int>(v)); }
inline constexpr Varying texVarying(int unit) { return static_cast<Varying>(3 + unit); }
// The vertex output that feeds varying group g.
inline constexpr int varyingSource(int g) {
    return g == 0 ? kOutCol0 : g == 1 ? kOutCol1 : g == 2 ? kOutFogc : kOutTex0 + (g - 3);
}

// What a fragment stage reads and how each group is interpolated.
struct VaryingSpec {
    uint16_t groups = 0;      // bit g: group g is read
    uint16_t linear = 0;      // bit g: screen-linear (else perspective-correct, eq. 3.6)
    uint16_t projective = 0;  // bit g: s,t,r divided by q after interpolation (α = q form)
};

// One 2×2 quad (lanes 0 = (x, y), 1 = (x+1, y), 2 = (x, y+1), 3 = (x+1, y+1), y up).
template <class Real>
struct FragmentQuad {
    int x = 0, y = 0;              // lower-left pixel (even)
    uint32_t mask = 0;             // covered lanes; others are helper lanes with valid inputs
    uint8_t front = 1;             // facing of the triangle
    Real pos[4][4];                // [x_w, y_w, z_w, 1/w][lane] — fragment.position
    Real v[kVaryingGroups][4][4];  // [group][component][lane]; only spec.groups are set
};

template <class Real>
struct FragmentResult {
    raster::QuadColor<Real> color;
    Real depth[4];      // written only by stages with writesDepth()
    uint32_t kill = 0;  // lanes discarded (KIL, texture-shader CULL, depth replace reject)
};

// Texture units as a fragment stage sees them (bound texture + derived sampler).
template <class Real>
class TextureAccess {
  public:
    struct Unit {
        const raster::Texture* texture = nullptr;
        raster::SamplerParams params{};
    };
    // Read-only outside TextureAccess: set through setGeneric, which keeps the units' sampler
    // routines consistent with it.
    class GenericFlag {
      public:
        operator bool() const noexcept { return on_; }

      private:
        friend class TextureAccess;
        bool on_ = false;
    };
    std::array<Unit, kMaxTextureUnits> units{};
    // true: the device's generic routine — the units sample through raster::sampleGeneric (the
    // specification, QuadPath::Specification) instead of the quad routine's fast paths, and a
    // fragment program runs its generic interpreter.
    GenericFlag generic;
    // Sets `generic` and rewrites the quad routine of every unit that has a texture: the
    // specification, or again the one deriveSampler chose (raster::quadPathFor). Call it
    // after the units are set.
    void setGeneric(bool on) noexcept {
        generic.on_ = on;
        for (Unit& u : units)
            if (u.texture)
                u.params.quadPath =
                    on ? raster::QuadPath::Specification : raster::quadPathFor(u.params);
    }
    // Samples unit u; a unit with no texture returns (0, 0, 0, 1) (ARB_fragment_program's
    // incomplete-texture rule).
    void sample(int u, const raster::QuadCoords<Real>& c, raster::QuadColor<Real>& out,
                uint32_t mask) const noexcept {
        sampleUnit(units[static_cast<size_t>(u)], c, out, mask);
    }
    // The same, expanding the texel for `consumer` whatever the unit's sampler says (texture
    // shaders read ALPHA as (1,1,1,A) and HILO as (hi,lo,0,0), NV_texture_shader Table 3.E).
    // The copy keeps the unit's quad routine: the consumer does not enter its choice.
    void sample(int u, const raster::QuadCoords<Real>& c, raster::QuadColor<Real>& out,
                uint32_t mask, raster::TexConsumer consumer) const noexcept {
        const Unit& unit = units[static_cast<size_t>(u)];
        if (!unit.texture || unit.params.consumer == consumer) {
            sampleUnit(unit, c, out, mask);
            return;
        }
        Unit copy = unit;
        copy.params.consumer = consumer;
        sampleUnit(copy, c, out, mask);
    }

  private:
    static void sampleUnit(const Unit& unit, const raster::QuadCoords<Real>& c,
                           raster::QuadColor<Real>& out, uint32_t mask) noexcept {
        if (!unit.texture) {
            for (int k = 0; k < 4; ++k) {
                out.r[k] = out.g[k] = out.b[k] = Real(0);
                out.a[k] = Real(1);
            }
            return;
        }
        raster::sampleQuad<Real>(unit.params, *unit.texture, c, out, mask);
    }
};

inline constexpr int kQuadBatch = 16;
inline constexpr int kLaneBatch = kQuadBatch * 4;

// Fragments as independent lanes (FragmentStage::lanesIndependent): component-major arrays
// over n lanes (a multiple of 4, at most kLaneBatch); only the draw's varying groups set.
template <class Real>
struct FragmentLanes {
    int n = 0;
    alignas(16) Real pos[4][kLaneBatch];                // fragment.position per lane
    alignas(16) Real v[kVaryingGroups][4][kLaneBatch];  // [group][component][lane]
};
template <class Real>
struct LaneResults {
    alignas(16) Real color[4][kLaneBatch];
    alignas(16) Real depth[kLaneBatch];  // written only by stages with writesDepth()
    uint64_t kill = 0;                   // bit l: lane l discarded
};

class FragmentStage {
  public:
    virtual ~FragmentStage() = default;
    virtual const char* name() const = 0;
    virtual VaryingSpec inputs() const = 0;
    virtual bool writesDepth() const { return false; }
    // quads and results have the same length (≤ kQuadBatch). The quads may come from several
    // triangles (the device batches a tile's quads in rasterisation order): a stage computes
    // each quad from its own inputs only (FragmentQuad carries position, varyings, facing).
    virtual void run(std::span<const FragmentQuad<float>> quads, const TextureAccess<float>& tex,
                     std::span<FragmentResult<float>> results) const = 0;
    virtual void run(std::span<const FragmentQuad<double>> quads, const TextureAccess<double>& tex,
                     std::span<FragmentResult<double>> results) const = 0;
    // true when, with these texture units, every lane's result depends only on that lane's
    // pos and varyings: not on the other lanes of its quad (no derivative, no LOD choice)
    // nor on the quad's x, y, mask or facing. The device may then pack the covered fragments
    // of several quads into the lanes it hands over, and not run helper lanes at all.
    virtual bool lanesIndependent(const TextureAccess<float>&) const { return false; }
    virtual bool lanesIndependent(const TextureAccess<double>&) const { return false; }
    // Runs lanes that need not form quads; the device calls it only when lanesIndependent.
    // The default groups them four by four into quads for run().
    virtual void runLanes(const FragmentLanes<float>& in, const TextureAccess<float>& tex,
                          LaneResults<float>& out) const {
        runLanesAsQuads(in, tex, out);
    }
    virtual void runLanes(const FragmentLanes<double>& in, const TextureAccess<double>& tex,
                          LaneResults<double>& out) const {
        runLanesAsQuads(in, tex, out);
    }

  protected:
    template <class Real>
    void runLanesAsQuads(const FragmentLanes<Real>& in, const TextureAccess<Real>& tex,
                         LaneResults<Real>& out) const {
        FragmentQuad<Real> quads[kQuadBatch];
        FragmentResult<Real> res[kQuadBatch];
        const int nq = in.n / 4;
        const uint16_t groups = inputs().groups;
        for (int q = 0; q < nq; ++q) {
            quads[q].mask = 0xF;
            for (int k = 0; k < 4; ++k) {
                for (int c = 0; c < 4; ++c) quads[q].pos[c][k] = in.pos[c][q * 4 + k];
                for (int g = 0; g < kVaryingGroups; ++g)
                    if ((groups >> g) & 1u)
                        for (int c = 0; c < 4; ++c) quads[q].v[g][c][k] = in.v[g][c][q * 4 + k];
            }
        }
        run(std::span<const FragmentQuad<Real>>(quads, size_t(nq)), tex,
            std::span<FragmentResult<Real>>(res, size_t(nq)));
        out.kill = 0;
        for (int q = 0; q < nq; ++q)
            for (int k = 0; k < 4; ++k) {
                const int l = q * 4 + k;
                out.color[0][l] = res[q].color.r[k];
                out.color[1][l] = res[q].color.g[k];
                out.color[2][l] = res[q].color.b[k];
                out.color[3][l] = res[q].color.a[k];
                out.depth[l] = writesDepth() ? res[q].depth[k] : Real(0);
                out.kill |= uint64_t((res[q].kill >> k) & 1u) << l;
            }
    }
};

}  // namespace tetrast::pipeline
