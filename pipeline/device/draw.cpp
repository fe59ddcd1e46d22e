// Device::draw (device.h): validate the draw's inputs, derive the state a setter changed,
// then run the draw — the vertex stage on every used vertex, triangle assembly, clipping and
// setup in parallel chunks, binning to tiles and the tile routine on every touched tile
// (tiles.cpp).
#include <algorithm>

#include "core/error.h"
#include "core/parallel.h"
#include "core/scratch_pool.h"
#include "pipeline/device/internal.h"
#include "raster/clip.h"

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

// The used vertices in ascending index order (sc.usedList) and each one's position in it
// (sc.dense, kUnused for the others); returns their number.
template <class Real>
uint32_t markUsedVertices(size_t count, std::span<const uint32_t> indices, Scratch<Real>& sc) {
    auto& dense = sc.dense;
    auto& usedList = sc.usedList;
    dense.resize(count);
    std::fill(dense.begin(), dense.end(), kUnused);
    for (uint32_t i : indices) dense[i] = 0;
    usedList.resize(count);
    uint32_t nUsed = 0;
    for (size_t i = 0; i < count; ++i)
        if (dense[i] != kUnused) {
            dense[i] = nUsed;
            usedList[nUsed++] = static_cast<uint32_t>(i);
        }
    usedList.resize(nUsed);
    return nUsed;
}

// Assembly, clipping and setup in parallel chunks of kTriangleChunk triangles, kept in
// submission order; each chunk then counts its triangles per tile (sc.chunkBins). Returns
// the number of chunks.
template <class Real>
size_t setUpTriangles(const DrawInputs& in, int nslots, std::span<const uint32_t> indices,
                      const TileGrid& grid, Scratch<Real>& sc) {
    const size_t nTris = indices.size() / 3;
    const size_t nChunks = (nTris + kTriangleChunk - 1) / kTriangleChunk;
    if (sc.chunks.size() < nChunks) sc.chunks.resize(nChunks);
    sc.chunkBins.resize(nChunks * grid.nTiles);
    parallelFor(nChunks, 1, [&](size_t cb, size_t ce) {
        for (size_t c = cb; c < ce; ++c) {
            PrimOut<Real>& out = sc.chunks[c];
            out.tris.clear();
            out.attr.clear();
            // Most triangles stay one triangle: reserve for that (capacity is kept).
            out.tris.reserve(kTriangleChunk);
            out.stats = DrawStats{};
            processTriangles<Real>(in, sc.post, nslots, sc.dense, indices, c * kTriangleChunk,
                                   std::min(nTris, (c + 1) * kTriangleChunk), out);
            uint32_t* counts = &sc.chunkBins[c * grid.nTiles];
            std::fill(counts, counts + grid.nTiles, 0u);
            for (auto& t : out.tris) {
                if (t.arenaOffset >= 0)
                    for (int k = 0; k < 3; ++k)
                        t.attr[k] = out.attr.data() + size_t(t.arenaOffset) +
                                    size_t(k) * size_t(nslots) * 4;
                grid.forTiles(t.s.bbox, [&](size_t tile) { ++counts[tile]; });
            }
        }
    });
    return nChunks;
}

template <class Real>
DrawStats drawT(const DrawInputs& in, const DrawContext<Real>& ctx, TileFn<Real> routine,
                const VertexArrays& va,
                const std::array<std::array<double, 4>, kVertexAttribs>& current,
                std::span<const uint32_t> indices, const raster::Framebuffer& fb,
                Scratch<Real>& sc) {
    DrawStats stats;
    stats.vertices = markUsedVertices(va.count, indices, sc);
    runVertices<Real>(in, va, current, sc.usedList, ctx.nslots, ctx.slotGroup, sc.post);
    const TileGrid grid(fb.width(), fb.height());
    const size_t nChunks = setUpTriangles(in, ctx.nslots, indices, grid, sc);
    for (size_t c = 0; c < nChunks; ++c) stats += sc.chunks[c].stats;
    stats.tilesTouched = binTriangles(grid, nChunks, sc);
    drawTiles(ctx, routine, grid, in.rs.scissor, sc, stats);
    return stats;
}

// InputError for a draw without a framebuffer, or with bad indices or vertex arrays.
void validateDraw(const raster::Framebuffer& fb, const VertexArrays& va,
                  std::span<const uint32_t> indices) {
    if (fb.width() == 0) throw InputError("draw: no framebuffer (call Device::resize first)");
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
}

}  // namespace

DrawStats Device::draw(const VertexArrays& va, std::span<const uint32_t> indices) {
    validateDraw(fb_, va, indices);
    if (dirty_) derive();  // keys, the routine cache look-up and the draw context
    const DerivedState& d = impl_->derived;
    lastRoutine_ = d.routineName;
    if (d.f64) {
        const auto scratch = scratch_->pools().get<double>().acquire();
        return drawT<double>(d.in, d.ctxD, d.routineD, va, state_.current, indices, fb_, *scratch);
    }
    const auto scratch = scratch_->pools().get<float>().acquire();
    return drawT<float>(d.in, d.ctxF, d.routineF, va, state_.current, indices, fb_, *scratch);
}

}  // namespace tetrast::pipeline
