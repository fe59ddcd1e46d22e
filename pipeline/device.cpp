#include "pipeline/device.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "core/error.h"
#include "core/parallel.h"
#include "core/scratch_pool.h"
#include "pipeline/device_internal.h"
#include "raster/clip.h"
#include "raster/interpolate.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tetrast::pipeline {

using raster::Rect;
using namespace device_detail;

// ---- statistics ------------------------------------------------------------------------------

DrawStats& DrawStats::operator+=(const DrawStats& o) {
    vertices += o.vertices;
    triangles += o.triangles;
    clippedAway += o.clippedAway;
    invalid += o.invalid;
    trianglesClipped += o.trianglesClipped;
    culled += o.culled;
    degenerate += o.degenerate;
    offscreen += o.offscreen;
    rasterized += o.rasterized;
    tilesTouched += o.tilesTouched;
    fragments += o.fragments;
    killedStage += o.killedStage;
    killedAlpha += o.killedAlpha;
    killedDepth += o.killedDepth;
    written += o.written;
    return *this;
}

std::string DrawStats::str() const {
    return fmt::format(
        "vertices {} | triangles {} (outside {}, invalid {}) -> after clipping {} (culled {}, "
        "degenerate {}, offscreen {}, rasterized {}) | tiles {} | fragments {} (killed: stage "
        "{}, alpha {}, depth {}) written {}",
        vertices, triangles, clippedAway, invalid, trianglesClipped, culled, degenerate, offscreen,
        rasterized, tilesTouched, fragments, killedStage, killedAlpha, killedDepth, written);
}

namespace {

// ---- keys ------------------------------------------------------------------------------------

// The fragment-side key: everything that selects code, normalised (disabled features are
// zero). Built from a zero-filled object so padding compares equal.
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

bool sameKey(const FragmentKey& a, const FragmentKey& b) {
    return std::memcmp(&a, &b, sizeof(FragmentKey)) == 0;
}

// ---- the generic routine: the specification ---------------------------------------------

// Where interpolateInto puts each 4-lane value of a quad: kPacked = false, all four lanes
// (a FragmentQuad row); true, the covered lanes idx[0..n) one after the other (FragmentLanes).
template <class Real, bool kPacked>
struct LaneSink {
    int n = 4;
    int idx[4] = {0, 1, 2, 3};
    void put(Real* d, const Real v[4]) const {
        if constexpr (kPacked) {
            for (int j = 0; j < n; ++j) d[j] = v[idx[j]];
        } else {
            for (int k = 0; k < 4; ++k) d[k] = v[k];
        }
    }
#if defined(__SSE2__)
    void put(float* d, __m128 v) const {
        if constexpr (kPacked) {
            alignas(16) float t[4];
            _mm_store_ps(t, v);
            for (int j = 0; j < n; ++j) d[j] = t[idx[j]];
        } else {
            _mm_storeu_ps(d, v);
        }
    }
#endif
};

// The interpolated fragment.position (pos(c)) and varyings (var(g, c)) of the quad at
// (qx, qy), through `sink`; z also to zOut (all four lanes) when given.
template <class Real, bool kPacked, class PosAt, class VarAt>
void interpolateInto(const DrawContext<Real>& ctx, const RasterTri<Real>& t, int qx, int qy,
                     const raster::QuadEdges& qe, const LaneSink<Real, kPacked>& sink, PosAt pos,
                     VarAt var, Real* zOut = nullptr) {
    Real lam[3][4], p[3][4], invW[4];
    raster::barycentrics(qe, t.rArea, lam);
    raster::perspectiveWeights(lam, t.iw, p, invW);
    Real px[4], py[4], pz[4];
    for (int k = 0; k < 4; ++k) {
        px[k] = static_cast<Real>(qx + (k & 1)) + Real(0.5);
        py[k] = static_cast<Real>(qy + (k >> 1)) + Real(0.5);
        pz[k] = raster::interpolate3(lam, k, t.z[0], t.z[1], t.z[2]);
    }
    sink.put(pos(0), px);
    sink.put(pos(1), py);
    sink.put(pos(2), pz);
    sink.put(pos(3), invW);
    if (zOut)
        for (int k = 0; k < 4; ++k) zOut[k] = pz[k];
    const Real* a0 = t.attr[0];
    const Real* a1 = t.attr[1];
    const Real* a2 = t.attr[2];
#if defined(__SSE2__)
    if constexpr (sizeof(Real) == sizeof(float)) {
        // The loop below with the four lanes in one register: the same binary32 products,
        // sums (in interpolate3's order) and ÷q (no FMA: -ffp-contract=off, intrinsics).
        for (int j = 0; j < ctx.nslots; ++j) {
            const int g = ctx.slotGroup[j];
            const auto& w = ctx.slotLinear[j] ? lam : p;
            const __m128 w0 = _mm_loadu_ps(w[0]), w1 = _mm_loadu_ps(w[1]), w2 = _mm_loadu_ps(w[2]);
            const Real* f0 = a0 + j * 4;
            const Real* f1 = a1 + j * 4;
            const Real* f2 = a2 + j * 4;
            __m128 v[4];
            for (int c = 0; c < 4; ++c)
                v[c] = _mm_add_ps(_mm_add_ps(_mm_mul_ps(w0, _mm_set1_ps(f0[c])),
                                             _mm_mul_ps(w1, _mm_set1_ps(f1[c]))),
                                  _mm_mul_ps(w2, _mm_set1_ps(f2[c])));
            if (ctx.slotProjective[j])
                for (int c = 0; c < 3; ++c) v[c] = _mm_div_ps(v[c], v[3]);
            for (int c = 0; c < 4; ++c) {
                if (!ctx.slotQuant[j]) {
                    sink.put(var(g, c), v[c]);
                    continue;
                }
                alignas(16) Real u[4];
                _mm_store_ps(u, v[c]);
                for (int k = 0; k < 4; ++k)
                    u[k] = raster::quantizeUnorm(u[k], ctx.slotQuant[j], ctx.colorTie);
                sink.put(var(g, c), u);
            }
        }
        return;
    }
#endif
    // Component-major, lanes innermost; every value is the scalar interpolate3 /
    // projectiveDivide / quantizeUnorm of raster/interpolate.h in the same operation order.
    for (int j = 0; j < ctx.nslots; ++j) {
        const int g = ctx.slotGroup[j];
        const auto& w = ctx.slotLinear[j] ? lam : p;
        const Real* f0 = a0 + j * 4;
        const Real* f1 = a1 + j * 4;
        const Real* f2 = a2 + j * 4;
        Real v[4][4];
        for (int c = 0; c < 4; ++c)
            for (int k = 0; k < 4; ++k) v[c][k] = raster::interpolate3(w, k, f0[c], f1[c], f2[c]);
        if (ctx.slotProjective[j])
            for (int c = 0; c < 3; ++c)
                for (int k = 0; k < 4; ++k) v[c][k] = v[c][k] / v[3][k];
        if (ctx.slotQuant[j])
            for (int c = 0; c < 4; ++c)
                for (int k = 0; k < 4; ++k)
                    v[c][k] = raster::quantizeUnorm(v[c][k], ctx.slotQuant[j], ctx.colorTie);
        for (int c = 0; c < 4; ++c) sink.put(var(g, c), v[c]);
    }
}

template <class Real>
void interpolateQuad(const DrawContext<Real>& ctx, const RasterTri<Real>& t, int qx, int qy,
                     unsigned mask, const raster::QuadEdges& qe, FragmentQuad<Real>& q) {
    q.x = qx;
    q.y = qy;
    q.mask = mask;
    q.front = t.s.front ? 1 : 0;
    interpolateInto(
        ctx, t, qx, qy, qe, LaneSink<Real, false>{}, [&](int c) { return q.pos[c]; },
        [&](int g, int c) { return q.v[g][c]; });
}

// Alpha test, depth test and colour write of the quad at (x, y) with coverage `mask`;
// z: its interpolated window depths.
template <class Real>
void fragmentOps(const DrawContext<Real>& ctx, int x, int y, uint32_t mask, const Real* zq,
                 const FragmentResult<Real>& r, TileStats& st) {
    uint32_t m = mask & ~r.kill;
    st.killedStage += pop(mask & r.kill);
    if (ctx.alpha.enabled && m) {
        const uint32_t m2 = raster::alphaTestQuad<Real>(ctx.alpha, r.color.a, m);
        st.killedAlpha += pop(m) - pop(m2);
        m = m2;
    }
    if (ctx.depth.enabled && m) {
        const Real* z = ctx.stageWritesDepth ? r.depth : zq;
        const uint32_t m2 = raster::depthTestQuad<Real>(ctx.depth, *ctx.fb, x, y, z, m);
        st.killedDepth += pop(m) - pop(m2);
        m = m2;
    }
    if (m) {
        if constexpr (sizeof(Real) == sizeof(float)) {
            if (ctx.inlineOver8)
                writeOver8Quad(*ctx.fb, x, y, r.color, m);
            else
                ctx.write(ctx.cw, *ctx.fb, x, y, r.color, m);
        } else {
            ctx.write(ctx.cw, *ctx.fb, x, y, r.color, m);
        }
        st.written += pop(m);
    }
}

// The generic routine for a stage whose lanes are independent (DrawContext::compactLanes):
// only covered fragments are run, packed into FragmentLanes in rasterisation order (about
// half the lanes of small triangles are helper lanes). The results are unpacked to their
// quads, whose per-fragment operations then run in rasterisation order: the same pixels.
template <class Real>
void compactTile(const DrawContext<Real>& ctx, std::span<const RasterTri<Real>* const> tris,
                 const Rect& tile, TileStats& st) {
    struct Pending {
        int x, y;
        uint32_t mask;
        LaneSink<Real, true> lanes;  // covered lanes, in order
        Real z[4];
    };
    FragmentLanes<Real> in;
    LaneResults<Real> out;
    Pending pending[kLaneBatch];  // a quad has at least one covered lane
    int nLanes = 0, nPending = 0;
    // Without alpha and depth tests, the RGBA8 "over" write takes the gathered colour as is.
    const bool directOver8 = ctx.inlineOver8 && !ctx.alpha.enabled && !ctx.depth.enabled;
    auto flush = [&] {
        // Up to a multiple of 4: the extra lanes repeat lane 0 (valid inputs, results unused).
        in.n = (nLanes + 3) & ~3;
        for (int l = nLanes; l < in.n; ++l) {
            for (int c = 0; c < 4; ++c) in.pos[c][l] = in.pos[c][0];
            for (int j = 0; j < ctx.nslots; ++j)
                for (int c = 0; c < 4; ++c)
                    in.v[ctx.slotGroup[j]][c][l] = in.v[ctx.slotGroup[j]][c][0];
        }
        ctx.stage->runLanes(in, ctx.tex, out);
        int l = 0;
        for (int i = 0; i < nPending; ++i) {
            const Pending& p = pending[i];
            // Lane k of the quad is packed lane off[k] (−1: not covered).
            int off[4] = {-1, -1, -1, -1};
            uint32_t kill = 0;
            for (int j = 0; j < p.lanes.n; ++j) {
                const int k = p.lanes.idx[j];
                off[k] = l + j;
                kill |= uint32_t((out.kill >> (l + j)) & 1u) << k;
            }
            l += p.lanes.n;
            auto get = [&](int c, int k) { return off[k] < 0 ? Real(0) : out.color[c][off[k]]; };
#if defined(__SSE2__)
            if constexpr (sizeof(Real) == sizeof(float)) {
                if (directOver8) {
                    const uint32_t m = p.mask & ~kill;
                    st.killedStage += pop(p.mask & kill);
                    if (m) {
                        writeOver8Lanes(*ctx.fb, p.x, p.y,
                                        _mm_setr_ps(get(0, 0), get(0, 1), get(0, 2), get(0, 3)),
                                        _mm_setr_ps(get(1, 0), get(1, 1), get(1, 2), get(1, 3)),
                                        _mm_setr_ps(get(2, 0), get(2, 1), get(2, 2), get(2, 3)),
                                        _mm_setr_ps(get(3, 0), get(3, 1), get(3, 2), get(3, 3)), m);
                        st.written += pop(m);
                    }
                    continue;
                }
            }
#endif
            FragmentResult<Real> r;
            r.kill = kill;
            for (int k = 0; k < 4; ++k) {
                r.color.r[k] = get(0, k);
                r.color.g[k] = get(1, k);
                r.color.b[k] = get(2, k);
                r.color.a[k] = get(3, k);
                r.depth[k] = off[k] >= 0 && ctx.stageWritesDepth ? out.depth[off[k]] : Real(0);
            }
            fragmentOps(ctx, p.x, p.y, p.mask, p.z, r, st);
        }
        nLanes = nPending = 0;
    };
    for (const RasterTri<Real>* t : tris)
        raster::traverseQuads(
            t->s, tile, ctx.bits, [&](int qx, int qy, unsigned mask, const raster::QuadEdges& qe) {
                st.fragments += pop(mask);
                Pending& p = pending[nPending++];
                p.x = qx;
                p.y = qy;
                p.mask = mask;
                p.lanes.n = 0;
                for (int k = 0; k < 4; ++k)
                    if ((mask >> k) & 1u) p.lanes.idx[p.lanes.n++] = k;
                const int at = nLanes;
                interpolateInto(
                    ctx, *t, qx, qy, qe, p.lanes, [&](int c) { return in.pos[c] + at; },
                    [&](int g, int c) { return in.v[g][c] + at; }, p.z);
                nLanes += p.lanes.n;
                if (nLanes > kLaneBatch - 4) flush();
            });
    if (nPending) flush();
}

// Quads are batched across the tile's triangles: the fragment stage computes each quad from
// its own inputs (it never reads the framebuffer, and a quad carries its facing), so running
// it on up to kQuadBatch quads of several triangles, then the per-fragment operations quad by
// quad in rasterisation order, writes what one triangle at a time would.
template <class Real>
void genericTile(const DrawContext<Real>& ctx, std::span<const RasterTri<Real>* const> tris,
                 const Rect& tile, TileStats& st) {
    if (ctx.compactLanes) return compactTile(ctx, tris, tile, st);
    FragmentQuad<Real> quads[kQuadBatch];
    FragmentResult<Real> results[kQuadBatch];
    size_t n = 0;
    auto flush = [&] {
        ctx.stage->run(std::span<const FragmentQuad<Real>>(quads, n), ctx.tex,
                       std::span<FragmentResult<Real>>(results, n));
        for (size_t i = 0; i < n; ++i)
            fragmentOps(ctx, quads[i].x, quads[i].y, quads[i].mask, quads[i].pos[2], results[i],
                        st);
        n = 0;
    };
    for (const RasterTri<Real>* t : tris)
        raster::traverseQuads(t->s, tile, ctx.bits,
                              [&](int qx, int qy, unsigned mask, const raster::QuadEdges& qe) {
                                  st.fragments += pop(mask);
                                  interpolateQuad(ctx, *t, qx, qy, mask, qe, quads[n]);
                                  if (++n == kQuadBatch) flush();
                              });
    if (n) flush();
}

// ---- fast paths ------------------------------------------------------------------------------
// Fixed-function binary32, no alpha/depth test, COL0 perspective-correct and quantised to
// 8 bits (half up), optionally one unit 0 texture: 3D RGBA8 trilinear with MODULATE (the
// PT/slicing workload). Fused: no FragmentQuad materialisation, no virtual calls. Must be
// bit-identical to genericTile for the keys choose() gives it.

struct Unorm8Table {
    float v[256];
    Unorm8Table() {
        for (int k = 0; k < 256; ++k) v[k] = raster::decodeUnorm8(static_cast<uint8_t>(k));
    }
};
const Unorm8Table& unorm8Table() {
    static const Unorm8Table t;
    return t;
}

// = raster::quantizeUnorm<float>(c, 8, NearestHalfUp): c·255 + ½ is exact in binary64.
inline float quantize8(float c, const float* table) {
    if (!(c > 0.f)) return 0.f;
    if (c >= 1.f) return 1.f;
    return table[static_cast<int>(static_cast<double>(c) * 255.0 + 0.5)];
}

template <bool kTextured, bool kReplace = false>
void fastTile(const DrawContext<float>& ctx, const RasterTri<float>& t, const Rect& tile,
              TileStats& st) {
    const float* table = unorm8Table().v;
    const float* a0 = t.attr[0];
    const float* a1 = t.attr[1];
    const float* a2 = t.attr[2];
    // Slot 0 = COL0, slot 1 = TEX0 (groups in ascending order).
    const auto& unit = ctx.tex.units[0];
    raster::traverseQuads(
        t.s, tile, ctx.bits, [&](int qx, int qy, unsigned mask, const raster::QuadEdges& qe) {
            st.fragments += pop(mask);
            float lam[3][4], p[3][4], invW[4];
            raster::barycentrics(qe, t.rArea, lam);
            raster::perspectiveWeights(lam, t.iw, p, invW);
            raster::QuadColor<float> col;
            // REPLACE on an RGBA texture overwrites every component: COL0 is not needed.
            for (int k = 0; k < 4 && !kReplace; ++k) {
                col.r[k] = quantize8(raster::interpolate3(p, k, a0[0], a1[0], a2[0]), table);
                col.g[k] = quantize8(raster::interpolate3(p, k, a0[1], a1[1], a2[1]), table);
                col.b[k] = quantize8(raster::interpolate3(p, k, a0[2], a1[2], a2[2]), table);
                col.a[k] = quantize8(raster::interpolate3(p, k, a0[3], a1[3], a2[3]), table);
            }
            if constexpr (kTextured) {
                raster::QuadCoords<float> c;
                for (int k = 0; k < 4; ++k) {
                    float v[4];
                    for (int m = 0; m < 4; ++m)
                        v[m] = raster::interpolate3(p, k, a0[4 + m], a1[4 + m], a2[4 + m]);
                    raster::projectiveDivide(v);
                    c.s[k] = v[0];
                    c.t[k] = v[1];
                    c.r[k] = v[2];
                }
                raster::QuadColor<float> tc;
                raster::sampleTrilinearRgba8(unit.params, *unit.texture, c, tc);
                if constexpr (kReplace) {
                    col = tc;
                } else {
                    for (int k = 0; k < 4; ++k) {  // MODULATE, RGBA base
                        col.r[k] = col.r[k] * tc.r[k];
                        col.g[k] = col.g[k] * tc.g[k];
                        col.b[k] = col.b[k] * tc.b[k];
                        col.a[k] = col.a[k] * tc.a[k];
                    }
                }
            }
            if (ctx.inlineOver8) {
                writeOver8Quad(*ctx.fb, qx, qy, col, mask);
            } else {
                ctx.write(ctx.cw, *ctx.fb, qx, qy, col, mask);
            }
            st.written += pop(mask);
        });
}

// RGBA8, ONE/ONE_MINUS_SRC_ALPHA for both, ADD, full colour mask, no dither, exact blender,
// half up: raster::blend8OneInvSrcAlpha (writeOver8Quad and the fused routines).
bool isOver8(raster::ColorFormat format, uint8_t blend, raster::BlendEquation eqRgb,
             raster::BlendEquation eqAlpha, raster::BlendFactor srcRgb,
             raster::BlendFactor srcAlpha, raster::BlendFactor dstRgb, raster::BlendFactor dstAlpha,
             uint8_t colorMask, uint8_t dither, raster::BlendArith8 arith8, raster::FixRound tie) {
    return format == raster::ColorFormat::RGBA8 && blend && eqRgb == raster::BlendEquation::Add &&
           eqAlpha == raster::BlendEquation::Add && srcRgb == raster::BlendFactor::One &&
           srcAlpha == raster::BlendFactor::One &&
           dstRgb == raster::BlendFactor::OneMinusSrcAlpha &&
           dstAlpha == raster::BlendFactor::OneMinusSrcAlpha && colorMask == 0xF && !dither &&
           arith8 == raster::BlendArith8::Exact && tie == raster::FixRound::NearestHalfUp;
}

Routine chooseRoutine(const FragmentKey& k, bool fastPaths) {
    Routine generic{"generic", &genericTile<float>, &genericTile<double>};
    if (!fastPaths || k.real != 0 || k.programmable || k.alphaEnabled || k.depthEnabled ||
        k.linear != 0 || k.colorBits != 8 || k.colorTie != raster::FixRound::NearestHalfUp)
        return generic;
    const uint16_t col0 = varyingBit(Varying::Col0), tex0 = varyingBit(Varying::Tex0);
    for (int u = 1; u < kMaxTextureUnits; ++u)
        if (k.unit[u].enabled) return generic;
    // The fused SSE2 routines also need the RGBA8 "over" write (DrawContext::inlineOver8).
    const bool over8 = isOver8(k.cwFormat, k.blend, k.eqRgb, k.eqAlpha, k.srcRgb, k.srcAlpha,
                               k.dstRgb, k.dstAlpha, k.colorMask, k.dither, k.arith8, k.cwTie);
    auto with = [&](Routine r, FusedKind kind, const char* fusedName) {
        if (over8) {
            r.f32Fused = fusedOver8Routine(kind);
            r.fusedName = fusedName;
        }
        return r;
    };
    if (k.groups == col0 && !k.unit[0].enabled)
        return with(Routine{"fast:col0", &eachTriangle<float, &fastTile<false>>, nullptr},
                    FusedKind::Col0, "fused:col0>over8");
    if (k.groups == (col0 | tex0) && k.projective == tex0 && k.unit[0].enabled &&
        k.unit[0].env == TexEnvMode::Modulate && k.unit[0].base == raster::BaseFormat::Rgba &&
        k.unit[0].trilinearRgba8)
        return with(
            Routine{"fast:col0*tex3d_rgba8", &eachTriangle<float, &fastTile<true>>, nullptr},
            FusedKind::Col0TimesTex3d, "fused:col0*tex3d_rgba8>over8");
    if (k.groups == (col0 | tex0) && k.projective == tex0 && k.unit[0].enabled &&
        k.unit[0].env == TexEnvMode::Replace && k.unit[0].base == raster::BaseFormat::Rgba &&
        k.unit[0].trilinearRgba8)
        return with(Routine{"fast:replace(tex3d_rgba8)",
                            &eachTriangle<float, &fastTile<true, true>>, nullptr},
                    FusedKind::ReplaceTex3d, "fused:replace(tex3d_rgba8)>over8");
    return generic;
}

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

// Buffers of one draw. They are large (the Kraus Blunt Fin draw: ~32 MB of post-transform
// vertices, ~70 MB of triangle records) and the renderers create a Device per frame, so they
// live in a process-wide pool (ScratchPool) and keep their capacity from draw to draw: no
// page faults and no zero-fill in the steady state.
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

// Scratch objects shared by all Devices (several may draw at once; each draw leases its own
// Scratch for its duration, returned on exceptions too).
template <class Real>
ScratchPool<Scratch<Real>, 4>& scratchPool() {
    static ScratchPool<Scratch<Real>, 4> pool;
    return pool;
}

}  // namespace

struct Device::Impl {
    std::vector<std::pair<FragmentKey, Routine>> cache;
};

// ---- Device state ----------------------------------------------------------------------------

Device::Device(Profile profile) : profile_(std::move(profile)), impl_(std::make_unique<Impl>()) {
    for (auto& c : current_) c = {0.0, 0.0, 0.0, 1.0};
    current_[kAttribColor0] = {1.0, 1.0, 1.0, 1.0};
}
Device::~Device() = default;

void Device::setProfile(const Profile& p) {
    profile_ = p;
    impl_->cache.clear();
}

void Device::resize(int width, int height) {
    fb_ = raster::Framebuffer(width, height, profile_.fb.color, profile_.fb.depth);
    viewport_ = raster::Viewport{0, 0, width, height};
}

void Device::clear(const std::array<double, 4>& rgba, double depth) {
    fb_.clearColor(rgba, profile_.color);
    fb_.clearDepth(depth);
}

void Device::setViewport(int x, int y, int width, int height) {
    if (width <= 0 || height <= 0)
        throw InputError(fmt::format("viewport size {}x{} must be positive", width, height));
    viewport_ = raster::Viewport{x, y, width, height};
}

void Device::setDepthRange(double nearZ, double farZ) {
    depthNear_ = std::clamp(nearZ, 0.0, 1.0);
    depthFar_ = std::clamp(farZ, 0.0, 1.0);
}

void Device::setCurrentAttrib(int a, const std::array<double, 4>& v) {
    if (a < 0 || a >= kVertexAttribs)
        throw InputError(fmt::format("vertex attribute {} out of range 0..15", a));
    current_[size_t(a)] = v;
}

namespace {
void checkUnit(int unit) {
    if (unit < 0 || unit >= kMaxTextureUnits)
        throw InputError(
            fmt::format("texture unit {} out of range 0..{}", unit, kMaxTextureUnits - 1));
}
}  // namespace

void Device::bindTexture(int unit, std::shared_ptr<const raster::Texture> tex,
                         const raster::SamplerState& sampler) {
    checkUnit(unit);
    units_[size_t(unit)].texture = std::move(tex);
    units_[size_t(unit)].sampler = sampler;
}
void Device::setTexEnv(int unit, TexEnvMode mode) {
    checkUnit(unit);
    units_[size_t(unit)].env = mode;
}
void Device::enableTexture(int unit, bool on) {
    checkUnit(unit);
    units_[size_t(unit)].enabled = on;
}

// ---- draw ------------------------------------------------------------------------------------

namespace {

struct DrawInputs {
    const Profile* profile;
    raster::RasterState rs;
    raster::GuardBand guard;
    const VertexStage* vstage;
    const FragmentStage* fstage;
    VaryingSpec spec;
    uint16_t neededOutputs;
};

constexpr uint32_t kUnused = 0xFFFFFFFFu;
constexpr size_t kVertexChunk = 512;
constexpr size_t kTriangleChunk = 4096;

// Runs the vertex stage on every used vertex and packs [x y z w | slots × 4] per vertex.
template <class Real>
void runVertices(const DrawInputs& in, const VertexArrays& va,
                 const std::array<std::array<double, 4>, kVertexAttribs>& current,
                 const UninitVector<uint32_t>& usedList, int nslots, const int* slotGroup,
                 UninitVector<Real>& post) {
    const size_t nUsed = usedList.size();
    const size_t stride = 4 + size_t(nslots) * 4;
    post.resize(nUsed * stride);
    const size_t nChunks = (nUsed + kVertexChunk - 1) / kVertexChunk;
    parallelFor(nChunks, 1, [&](size_t cb, size_t ce) {
        // Per-task buffers, compact (present attributes, needed outputs only): small enough
        // to come from the heap without page faults, and never shared between tasks (a stage
        // may run nested parallel work, and TBB may then start another chunk on this thread).
        int inSlot[kVertexAttribs], nIn = 0;
        for (int a = 0; a < kVertexAttribs; ++a)
            inSlot[a] = va.attrib[size_t(a)].present() ? nIn++ : -1;
        int outSlot[kVertexOutputs], nOut = 0;
        for (int o = 0; o < kVertexOutputs; ++o)
            outSlot[o] = (in.neededOutputs & (1u << o)) ? nOut++ : -1;
        std::vector<double> inBuf(size_t(nIn) * 4 * kVertexChunk);
        std::vector<double> outBuf(size_t(nOut) * 4 * kVertexChunk);
        auto outAt = [&](int o, int c, size_t n) {
            return &outBuf[(size_t(outSlot[o]) * 4 + size_t(c)) * n];
        };
        for (size_t chunk = cb; chunk < ce; ++chunk) {
            const size_t v0 = chunk * kVertexChunk;
            const size_t n = std::min(kVertexChunk, nUsed - v0);
            VertexStageInput vin;
            vin.count = n;
            vin.current = current;
            for (int a = 0; a < kVertexAttribs; ++a) {
                const VertexArrays::Attrib& at = va.attrib[size_t(a)];
                if (inSlot[a] < 0) continue;
                const size_t st = at.stride ? at.stride : size_t(at.size);
                for (int c = 0; c < 4; ++c) {
                    double* dst = &inBuf[(size_t(inSlot[a]) * 4 + size_t(c)) * n];
                    vin.attrib[size_t(a)][size_t(c)] = dst;
                    if (c >= at.size) {
                        std::fill(dst, dst + n, c == 3 ? 1.0 : 0.0);
                        continue;
                    }
                    for (size_t i = 0; i < n; ++i) {
                        const size_t src = size_t(usedList[v0 + i]) * st + size_t(c);
                        dst[i] = at.f ? static_cast<double>(at.f[src]) : at.d[src];
                    }
                }
            }
            VertexStageOutput vout;
            for (int o = 0; o < kVertexOutputs; ++o) {
                if (outSlot[o] < 0) continue;
                for (int c = 0; c < 4; ++c) {
                    double* dst = outAt(o, c, n);
                    std::fill(dst, dst + n, c == 3 ? 1.0 : 0.0);
                    vout.out[size_t(o)][size_t(c)] = dst;
                }
            }
            in.vstage->run(vin, vout);
            for (size_t i = 0; i < n; ++i) {
                Real* dst = &post[(v0 + i) * stride];
                for (int c = 0; c < 4; ++c) dst[c] = static_cast<Real>(outAt(kOutHpos, c, n)[i]);
                for (int j = 0; j < nslots; ++j) {
                    const int g = slotGroup[j];
                    const int o = varyingSource(g);
                    for (int c = 0; c < 4; ++c) {
                        double v = outAt(o, c, n)[i];
                        if (g <= 1) v = v > 0.0 ? (v < 1.0 ? v : 1.0) : 0.0;  // colour clamp
                        dst[4 + j * 4 + c] = static_cast<Real>(v);
                    }
                }
            }
        }
    });
}

// Assembly, clipping, window transform and setup of triangles [t0, t1), appended to `out`
// in submission order. A triangle no plane cuts (nearly all of them) uses its vertices in
// place: toWindow of the vertex itself, varyings read from `post` (no copy).
template <class Real>
void processTriangles(const DrawInputs& in, const UninitVector<Real>& post, int nslots,
                      const UninitVector<uint32_t>& dense, std::span<const uint32_t> indices,
                      size_t t0, size_t t1, PrimOut<Real>& out) {
    const int stride = 4 + nslots * 4;
    const size_t vstride = size_t(nslots) * 4;
    raster::ClipPolygon<Real> poly;
    // Sets up window triangle (w[0], w[1], w[2]); attr(k) gives the varyings of its vertex k.
    auto emit = [&](const raster::WindowVertex<Real>* const w[3], auto&& attr) -> RasterTri<Real>* {
        ++out.stats.trianglesClipped;
        const int64_t X[3] = {w[0]->X, w[1]->X, w[2]->X};
        const int64_t Y[3] = {w[0]->Y, w[1]->Y, w[2]->Y};
        RasterTri<Real>& rt = out.tris.emplace_back();
        const raster::SetupResult sr = raster::setupTriangle(X, Y, in.rs, rt.s);
        if (sr != raster::SetupResult::Ok) {
            out.tris.pop_back();
            if (sr == raster::SetupResult::Culled) ++out.stats.culled;
            if (sr == raster::SetupResult::Degenerate) ++out.stats.degenerate;
            if (sr == raster::SetupResult::Empty) ++out.stats.offscreen;
            return nullptr;
        }
        ++out.stats.rasterized;
        rt.rArea = Real(1) / static_cast<Real>(rt.s.area);
        rt.arenaOffset = -1;
        for (int k = 0; k < 3; ++k) {
            const int src = rt.s.order[k];
            rt.z[k] = w[src]->z;
            rt.iw[k] = w[src]->invW;
            rt.attr[k] = attr(src);
        }
        return &rt;
    };
    for (size_t t = t0; t < t1; ++t) {
        ++out.stats.triangles;
        const Real* v[3];
        for (int k = 0; k < 3; ++k)
            v[k] = &post[size_t(dense[indices[t * 3 + size_t(k)]]) * size_t(stride)];
        raster::ClipResult cr = raster::classifyTriangle(v[0], v[1], v[2], in.guard);
        if (cr == raster::ClipResult::Inside) {
            const raster::WindowVertex<Real> wv[3] = {raster::toWindow<Real>(v[0], in.rs),
                                                      raster::toWindow<Real>(v[1], in.rs),
                                                      raster::toWindow<Real>(v[2], in.rs)};
            const raster::WindowVertex<Real>* const w[3] = {&wv[0], &wv[1], &wv[2]};
            emit(w, [&](int k) { return v[k] + 4; });
            continue;
        }
        if (cr == raster::ClipResult::Clipped)
            cr = raster::clipTriangle(v[0], v[1], v[2], stride, in.guard, poly);
        if (cr == raster::ClipResult::Outside) {
            ++out.stats.clippedAway;
            continue;
        }
        if (cr == raster::ClipResult::Invalid) {
            ++out.stats.invalid;
            continue;
        }
        raster::WindowVertex<Real> wv[raster::kMaxClipPolygon];
        for (int i = 0; i < poly.count; ++i) wv[i] = raster::toWindow<Real>(poly.v[i], in.rs);
        for (int i = 1; i + 1 < poly.count; ++i) {
            const int pv[3] = {0, i, i + 1};
            const raster::WindowVertex<Real>* const w[3] = {&wv[0], &wv[i], &wv[i + 1]};
            RasterTri<Real>* rt = emit(w, [](int) { return static_cast<const Real*>(nullptr); });
            if (!rt) continue;
            // Clipped vertices are not in `post`: copy their varyings to the chunk arena
            // (pointers resolved once it stops growing).
            rt->arenaOffset = static_cast<int32_t>(out.attr.size());
            for (int k = 0; k < 3; ++k) {
                const Real* a = poly.v[pv[rt->s.order[k]]] + 4;
                out.attr.insert(out.attr.end(), a, a + vstride);
            }
        }
    }
}

template <class Real>
DrawStats drawT(const DrawInputs& in, DrawContext<Real>& ctx, TileFn<Real> routine,
                const VertexArrays& va,
                const std::array<std::array<double, 4>, kVertexAttribs>& current,
                std::span<const uint32_t> indices, raster::Framebuffer& fb, Scratch<Real>& sc) {
    DrawStats stats;
    // Used vertices, in ascending index order.
    auto& dense = sc.dense;
    auto& usedList = sc.usedList;
    dense.resize(va.count);
    std::fill(dense.begin(), dense.end(), kUnused);
    for (uint32_t i : indices) dense[i] = 0;
    usedList.resize(va.count);
    uint32_t nUsed = 0;
    for (size_t i = 0; i < va.count; ++i)
        if (dense[i] != kUnused) {
            dense[i] = nUsed;
            usedList[nUsed++] = static_cast<uint32_t>(i);
        }
    usedList.resize(nUsed);
    stats.vertices = nUsed;
    runVertices<Real>(in, va, current, usedList, ctx.nslots, ctx.slotGroup, sc.post);

    // Assembly, clipping and setup in parallel chunks, kept in submission order; then each
    // chunk counts its triangles per tile (binning in parallel, submission order kept: a
    // tile's list is chunk by chunk, each chunk's triangles in order).
    const int tilesX = (fb.width() + kTileSize - 1) / kTileSize;
    const int tilesY = (fb.height() + kTileSize - 1) / kTileSize;
    const size_t nTiles = size_t(tilesX) * size_t(tilesY);
    const size_t nTris = indices.size() / 3;
    const size_t nChunks = (nTris + kTriangleChunk - 1) / kTriangleChunk;
    if (sc.chunks.size() < nChunks) sc.chunks.resize(nChunks);
    sc.chunkBins.resize(nChunks * nTiles);
    auto forTiles = [&](const RasterTri<Real>& t, auto&& f) {
        const raster::Rect& b = t.s.bbox;
        for (int ty = b.y0 / kTileSize; ty <= (b.y1 - 1) / kTileSize; ++ty)
            for (int tx = b.x0 / kTileSize; tx <= (b.x1 - 1) / kTileSize; ++tx)
                f(size_t(ty * tilesX + tx));
    };
    parallelFor(nChunks, 1, [&](size_t cb, size_t ce) {
        for (size_t c = cb; c < ce; ++c) {
            PrimOut<Real>& out = sc.chunks[c];
            out.tris.clear();
            out.attr.clear();
            // Most triangles stay one triangle: reserve for that (capacity is kept).
            out.tris.reserve(kTriangleChunk);
            out.stats = DrawStats{};
            processTriangles<Real>(in, sc.post, ctx.nslots, dense, indices, c * kTriangleChunk,
                                   std::min(nTris, (c + 1) * kTriangleChunk), out);
            uint32_t* counts = &sc.chunkBins[c * nTiles];
            std::fill(counts, counts + nTiles, 0u);
            for (auto& t : out.tris) {
                if (t.arenaOffset >= 0)
                    for (int k = 0; k < 3; ++k)
                        t.attr[k] = out.attr.data() + size_t(t.arenaOffset) +
                                    size_t(k) * size_t(ctx.nslots) * 4;
                forTiles(t, [&](size_t tile) { ++counts[tile]; });
            }
        }
    });
    for (size_t c = 0; c < nChunks; ++c) stats += sc.chunks[c].stats;

    // Bin offsets, tile-major then chunk: chunkBins becomes each chunk's fill position.
    auto& binStart = sc.binStart;
    binStart.resize(nTiles + 1);
    auto& activeTiles = sc.activeTiles;
    activeTiles.clear();
    uint32_t pos = 0;
    for (size_t tile = 0; tile < nTiles; ++tile) {
        binStart[tile] = pos;
        for (size_t c = 0; c < nChunks; ++c) {
            const uint32_t n = sc.chunkBins[c * nTiles + tile];
            sc.chunkBins[c * nTiles + tile] = pos;
            pos += n;
        }
        if (pos != binStart[tile]) activeTiles.push_back(static_cast<uint32_t>(tile));
    }
    binStart[nTiles] = pos;
    sc.binItems.resize(pos);
    parallelFor(nChunks, 1, [&](size_t cb, size_t ce) {
        for (size_t c = cb; c < ce; ++c) {
            uint32_t* fill = &sc.chunkBins[c * nTiles];
            for (const auto& t : sc.chunks[c].tris)
                forTiles(t, [&](size_t tile) { sc.binItems[fill[tile]++] = &t; });
        }
    });
    stats.tilesTouched = activeTiles.size();

    // Tiles are independent (own pixels, own statistics): drawn in any order, the busiest
    // first (binned triangles as the cost estimate) so that no long tile starts last.
    auto& schedule = sc.schedule;
    schedule.resize(activeTiles.size());
    for (uint32_t i = 0; i < schedule.size(); ++i) schedule[i] = i;
    auto binned = [&](uint32_t i) {
        return binStart[activeTiles[i] + 1] - binStart[activeTiles[i]];
    };
    std::stable_sort(schedule.begin(), schedule.end(),
                     [&](uint32_t a, uint32_t b) { return binned(a) > binned(b); });
    sc.tileStats.assign(activeTiles.size(), TileStats{});
    parallelForDynamic(schedule.size(), [&](size_t j) {
        const size_t i = schedule[j];
        const uint32_t tile = activeTiles[i];
        const int tx = int(tile) % tilesX, ty = int(tile) / tilesX;
        Rect r{tx * kTileSize, ty * kTileSize, std::min((tx + 1) * kTileSize, fb.width()),
               std::min((ty + 1) * kTileSize, fb.height())};
        r.x0 = std::max(r.x0, in.rs.scissor.x0);
        r.y0 = std::max(r.y0, in.rs.scissor.y0);
        r.x1 = std::min(r.x1, in.rs.scissor.x1);
        r.y1 = std::min(r.y1, in.rs.scissor.y1);
        // Counted on this thread's stack: neighbouring tiles' records share cache lines, and
        // the routines count every quad (false sharing cost half the 2-thread speed).
        TileStats ts;
        routine(ctx,
                std::span<const RasterTri<Real>* const>(sc.binItems.data() + binStart[tile],
                                                        binStart[tile + 1] - binStart[tile]),
                r, ts);
        sc.tileStats[i] = ts;
    });
    for (const auto& ts : sc.tileStats) {
        stats.fragments += ts.fragments;
        stats.killedStage += ts.killedStage;
        stats.killedAlpha += ts.killedAlpha;
        stats.killedDepth += ts.killedDepth;
        stats.written += ts.written;
    }
    return stats;
}

}  // namespace

DrawStats Device::draw(const VertexArrays& va, std::span<const uint32_t> indices) {
    if (fb_.width() == 0) throw InputError("draw: no framebuffer (call Device::resize first)");
    if (indices.size() % 3 != 0)
        throw InputError(
            fmt::format("draw: {} indices is not a multiple of 3 (triangles)", indices.size()));
    for (size_t i = 0; i < indices.size(); ++i)
        if (indices[i] >= va.count)
            throw InputError(
                fmt::format("draw: index {} at position {} is out of range (vertex count {})",
                            indices[i], i, va.count));
    for (int a = 0; a < kVertexAttribs; ++a) {
        const auto& at = va.attrib[size_t(a)];
        if (at.present() && (at.size < 1 || at.size > 4))
            throw InputError(
                fmt::format("draw: attribute {} has size {}; expected 1..4", a, at.size));
        if (at.present() && at.stride != 0 && at.stride < size_t(at.size))
            throw InputError(fmt::format("draw: attribute {} stride {} is smaller than its size {}",
                                         a, at.stride, at.size));
    }

    DrawInputs in{};
    in.profile = &profile_;
    in.rs.viewport = viewport_;
    in.rs.depthNear = depthNear_;
    in.rs.depthFar = depthFar_;
    in.rs.subpixelBits = profile_.raster.subpixelBits;
    in.rs.fillRule = profile_.raster.fillRule;
    in.rs.cull = cull_;
    in.rs.frontFace = front_;
    Rect sc{std::max(0, viewport_.x), std::max(0, viewport_.y),
            std::min(fb_.width(), viewport_.x + viewport_.width),
            std::min(fb_.height(), viewport_.y + viewport_.height)};
    if (scissor_) {
        sc.x0 = std::max(sc.x0, scissor_->x0);
        sc.y0 = std::max(sc.y0, scissor_->y0);
        sc.x1 = std::min(sc.x1, scissor_->x1);
        sc.y1 = std::min(sc.y1, scissor_->y1);
    }
    in.rs.scissor = sc;
    raster::validateRasterState(in.rs);
    in.guard = raster::guardBandFor(viewport_);

    // Fixed-function units: enabled with a texture bound.
    std::array<TexEnvUnit, kMaxTextureUnits> ffUnits{};
    for (int u = 0; u < kMaxTextureUnits; ++u) {
        const Unit& un = units_[size_t(u)];
        if (un.enabled && un.texture)
            ffUnits[size_t(u)] = TexEnvUnit{1, un.env, raster::baseFormat(un.texture->format())};
    }
    std::unique_ptr<FixedFunctionFragmentStage> ffFrag;
    if (!fragmentStage_) ffFrag = std::make_unique<FixedFunctionFragmentStage>(ffUnits);
    in.fstage = fragmentStage_ ? fragmentStage_.get() : ffFrag.get();
    in.spec = in.fstage->inputs();
    FixedFunctionVertexStage ffVert(mvp_, profile_.ff.transform);
    in.vstage = vertexStage_ ? vertexStage_.get() : &ffVert;
    if (!(in.vstage->outputsWritten() & (1u << kOutHpos)))
        TETRAST_UNSUPPORTED(
            fmt::format("vertex stage '{}' does not write HPOS", in.vstage->name()));
    in.neededOutputs = uint16_t(1u << kOutHpos);
    for (int g = 0; g < kVaryingGroups; ++g)
        if (in.spec.groups & (1u << g))
            in.neededOutputs = uint16_t(in.neededOutputs | (1u << varyingSource(g)));

    // Derived per-fragment state.
    const raster::ColorFormat cf = fb_.colorFormat();
    const raster::AlphaTestParams alpha = raster::deriveAlphaTest(alpha_, cf, profile_.color);
    const raster::DepthTestParams depth = raster::deriveDepthTest(depth_, fb_.depthFormat());
    const raster::ColorWriteParams cw =
        raster::deriveColorWrite(blend_, cf, profile_.blend, profile_.color);

    // Fragment key (zero-filled, normalised).
    FragmentKey key;
    std::memset(&key, 0, sizeof key);
    const bool f64 = profile_.raster.interp == Precision::Binary64;
    key.real = f64 ? 1 : 0;
    key.programmable = fragmentStage_ ? 1 : 0;
    key.groups = in.spec.groups;
    key.linear = uint16_t(in.spec.linear & in.spec.groups);
    key.projective = uint16_t(in.spec.projective & in.spec.groups);
    const uint16_t colGroups = varyingBit(Varying::Col0) | varyingBit(Varying::Col1);
    key.colorBits = (in.spec.groups & colGroups) ? uint8_t(profile_.raster.colorBits) : 0;
    key.colorTie = key.colorBits ? profile_.color.tie : raster::FixRound::NearestHalfUp;
    TextureAccess<float> texF;
    TextureAccess<double> texD;
    for (int u = 0; u < kMaxTextureUnits; ++u) {
        const Unit& un = units_[size_t(u)];
        const bool used = fragmentStage_ ? bool(un.texture) : bool(ffUnits[size_t(u)].enabled);
        if (!used) continue;
        const raster::SamplerParams sp =
            raster::deriveSampler(*un.texture, un.sampler, profile_.tex);
        texF.units[size_t(u)] = {un.texture.get(), sp};
        texD.units[size_t(u)] = {un.texture.get(), sp};
        if (!fragmentStage_) {
            key.unit[u].enabled = 1;
            key.unit[u].env = un.env;
            key.unit[u].base = ffUnits[size_t(u)].base;
            key.unit[u].trilinearRgba8 = raster::trilinearRgba8FastPathApplies(sp) ? 1 : 0;
        }
    }
    if (alpha.enabled) {
        key.alphaEnabled = 1;
        key.alphaFunc = alpha.func;
    }
    if (depth.enabled) {
        key.depthEnabled = 1;
        key.depthFunc = depth.func;
        key.depthWrite = depth.write;
        key.stageWritesDepth = in.fstage->writesDepth() ? 1 : 0;
    }
    key.cwFormat = cw.format;
    key.blend = cw.blend;
    key.eqRgb = cw.eqRgb;
    key.eqAlpha = cw.eqAlpha;
    key.srcRgb = cw.srcRgb;
    key.dstRgb = cw.dstRgb;
    key.srcAlpha = cw.srcAlpha;
    key.dstAlpha = cw.dstAlpha;
    key.colorMask = cw.colorMask;
    key.dither = cw.dither;
    key.arith8 = cw.arith8;
    key.cwTie = cw.tie;

    Routine chosen = chooseRoutine(key, false);
    if (fastPaths_) {
        ++counters_.routineLookups;
        const Routine* hit = nullptr;
        for (const auto& [k, r] : impl_->cache)
            if (sameKey(k, key)) hit = &r;
        if (!hit) {
            ++counters_.routineMisses;
            impl_->cache.emplace_back(key, chooseRoutine(key, true));
            hit = &impl_->cache.back().second;
        }
        chosen = *hit;
    }
    const bool useFused =
        !f64 && chosen.f32Fused && in.rs.subpixelBits <= device_detail::kFusedMaxSubpixelBits;
    lastRoutine_ = useFused ? chosen.fusedName : chosen.name;

    auto setupCtx = [&](auto& ctx) {
        ctx.fb = &fb_;
        ctx.bits = in.rs.subpixelBits;
        ctx.nslots = 0;
        for (int g = 0; g < kVaryingGroups; ++g) {
            if (!(key.groups & (1u << g))) continue;
            const int j = ctx.nslots++;
            ctx.slotGroup[j] = g;
            ctx.slotLinear[j] = (key.linear >> g) & 1u;
            ctx.slotProjective[j] = (key.projective >> g) & 1u;
            ctx.slotQuant[j] = g <= 1 ? key.colorBits : 0;
        }
        ctx.colorTie = key.colorTie;
        ctx.stage = in.fstage;
        ctx.stageWritesDepth = in.fstage->writesDepth();
        ctx.alpha = alpha;
        ctx.depth = depth;
        ctx.cw = cw;
    };
    if (f64) {
        DrawContext<double> ctx;
        setupCtx(ctx);
        ctx.tex = texD;
        ctx.tex.setGeneric(!fastPaths_);
        ctx.compactLanes = fastPaths_ && in.fstage->lanesIndependent(ctx.tex);
        const TileFn<double> routine = chosen.f64 ? chosen.f64 : &genericTile<double>;
        if (ctx.compactLanes && routine == &genericTile<double>) lastRoutine_ = "generic:compact";
        ctx.write = fastPaths_ ? raster::chooseColorWrite<double>(cw)
                               : &raster::writeColorQuadGeneric<double>;
        const auto scratch = scratchPool<double>().acquire();
        return drawT<double>(in, ctx, routine, va, current_, indices, fb_, *scratch);
    }
    DrawContext<float> ctx;
    setupCtx(ctx);
    ctx.tex = texF;
    ctx.tex.setGeneric(!fastPaths_);
    ctx.compactLanes = fastPaths_ && in.fstage->lanesIndependent(ctx.tex);
    const TileFn<float> routine = useFused ? chosen.f32Fused : chosen.f32;
    if (ctx.compactLanes && routine == &genericTile<float>) lastRoutine_ = "generic:compact";
    ctx.write =
        fastPaths_ ? raster::chooseColorWrite<float>(cw) : &raster::writeColorQuadGeneric<float>;
    ctx.inlineOver8 =
        fastPaths_ && isOver8(cw.format, cw.blend, cw.eqRgb, cw.eqAlpha, cw.srcRgb, cw.srcAlpha,
                              cw.dstRgb, cw.dstAlpha, cw.colorMask, cw.dither, cw.arith8, cw.tie);
    const auto scratch = scratchPool<float>().acquire();
    return drawT<float>(in, ctx, routine, va, current_, indices, fb_, *scratch);
}

}  // namespace tetrast::pipeline
