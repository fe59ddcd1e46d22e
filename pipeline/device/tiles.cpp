// Binning and the tile schedule of a draw (device/internal.h): the chunks' triangles become
// per-tile lists in submission order, and the tile routine runs on every touched tile in
// parallel. Tiles own their pixels and their statistics, so any order gives the same
// framebuffer.
#include <algorithm>

#include "core/parallel.h"
#include "pipeline/device/internal.h"

namespace tetrast::pipeline::device_detail {

template <class Real>
size_t binTriangles(const TileGrid& grid, size_t nChunks, Scratch<Real>& sc) {
    const size_t nTiles = grid.nTiles;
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
                grid.forTiles(t.s.bbox, [&](size_t tile) { sc.binItems[fill[tile]++] = &t; });
        }
    });
    return activeTiles.size();
}

template <class Real>
void drawTiles(const DrawContext<Real>& ctx, TileFn<Real> routine, const TileGrid& grid,
               const Rect& scissor, Scratch<Real>& sc, DrawStats& stats) {
    const auto& binStart = sc.binStart;
    const auto& activeTiles = sc.activeTiles;
    const int width = ctx.fb->width(), height = ctx.fb->height();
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
        const int tx = int(tile) % grid.tilesX, ty = int(tile) / grid.tilesX;
        Rect r{tx * kTileSize, ty * kTileSize, std::min((tx + 1) * kTileSize, width),
               std::min((ty + 1) * kTileSize, height)};
        r.x0 = std::max(r.x0, scissor.x0);
        r.y0 = std::max(r.y0, scissor.y0);
        r.x1 = std::min(r.x1, scissor.x1);
        r.y1 = std::min(r.y1, scissor.y1);
        // Counted on this thread's stack: neighbouring tiles' records share cache lines, and
        // the routines count every quad (shared records would be falsely shared).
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
}

template size_t binTriangles<float>(const TileGrid&, size_t, Scratch<float>&);
template size_t binTriangles<double>(const TileGrid&, size_t, Scratch<double>&);
template void drawTiles<float>(const DrawContext<float>&, TileFn<float>, const TileGrid&,
                               const Rect&, Scratch<float>&, DrawStats&);
template void drawTiles<double>(const DrawContext<double>&, TileFn<double>, const TileGrid&,
                                const Rect&, Scratch<double>&, DrawStats&);

}  // namespace tetrast::pipeline::device_detail
