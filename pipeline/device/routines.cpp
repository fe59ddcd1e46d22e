// The Device's tile routines (device/internal.h): the generic routine, which is the
// specification (interpolation, the fragment stage, alpha/depth tests and the colour write of
// every covered fragment, in rasterisation order), the fast paths for fixed-function keys,
// and chooseRoutine, which maps a fragment key to one of them.
#include <cstring>

#include "pipeline/device/internal.h"
#include "raster/interpolate.h"
#include "raster/texture.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tetrast::pipeline::device_detail {

namespace {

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
}  // namespace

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

template void genericTile<float>(const DrawContext<float>&,
                                 std::span<const RasterTri<float>* const>, const Rect&, TileStats&);
template void genericTile<double>(const DrawContext<double>&,
                                  std::span<const RasterTri<double>* const>, const Rect&,
                                  TileStats&);

namespace {

// ---- fast paths ------------------------------------------------------------------------------
// Fixed-function binary32, no alpha/depth test, COL0 perspective-correct and quantised to
// 8 bits (half up), optionally one unit 0 texture: 3D RGBA8 trilinear with MODULATE (the
// PT/slicing workload). Fused: no FragmentQuad materialisation, no virtual calls. Must be
// bit-identical to genericTile for the keys chooseRoutine gives them.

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

}  // namespace

bool isOver8(const FragmentKey& k) {
    return k.cwFormat == raster::ColorFormat::RGBA8 && k.blend &&
           k.eqRgb == raster::BlendEquation::Add && k.eqAlpha == raster::BlendEquation::Add &&
           k.srcRgb == raster::BlendFactor::One && k.srcAlpha == raster::BlendFactor::One &&
           k.dstRgb == raster::BlendFactor::OneMinusSrcAlpha &&
           k.dstAlpha == raster::BlendFactor::OneMinusSrcAlpha && k.colorMask == 0xF && !k.dither &&
           k.arith8 == raster::BlendArith8::Exact && k.cwTie == raster::FixRound::NearestHalfUp;
}

Routine genericRoutine() { return Routine{"generic", &genericTile<float>, &genericTile<double>}; }

Routine chooseRoutine(const FragmentKey& k, bool fastPaths) {
    const Routine generic = genericRoutine();
    if (!fastPaths || k.real != 0 || k.programmable || k.alphaEnabled || k.depthEnabled ||
        k.linear != 0 || k.colorBits != 8 || k.colorTie != raster::FixRound::NearestHalfUp)
        return generic;
    const uint16_t col0 = varyingBit(Varying::Col0), tex0 = varyingBit(Varying::Tex0);
    for (int u = 1; u < kMaxTextureUnits; ++u)
        if (k.unit[u].enabled) return generic;
    // The fused SSE2 routines also need the RGBA8 "over" write (DrawContext::inlineOver8).
    const bool over8 = isOver8(k);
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

}  // namespace tetrast::pipeline::device_detail
