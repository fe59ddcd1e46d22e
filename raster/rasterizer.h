// Triangle rasterization (OpenGL 1.5 §2.11.1 viewport, §3.5.1 polygon coverage): perspective
// divide and viewport transform, snapping to a sub-pixel grid, triangle setup with exact
// 64-bit integer edge functions, a tie rule for centres on edges, facing and culling, and
// traversal of a screen tile in 2×2 quads.
//
// Window coordinates follow GL: x right, y up, pixel (i, j) has its centre at (i+½, j+½).
// Snapping happens once, after the viewport transform: X = ⌊x_w·2^b + ½⌋ with b =
// `subpixelBits` (docs/pipeline.md §3.2). Coverage, facing and barycentrics are all
// computed from the snapped integers, so a translation by whole pixels gives identical
// fragments (GL invariance rule) and two triangles that share an edge evaluate exactly
// opposite edge functions — a centre on a shared edge is produced by exactly one of them.
//
// Exactness bound: snapped coordinates are clamped to |X| < 2^(14+b) (the guard band keeps
// real vertices well inside; the clamp is a per-vertex function, so it cannot open cracks),
// hence edge functions are < 2^(31+2b) ≤ 2^63 for b ≤ 16.
#pragma once

#include <algorithm>
#include <cstdint>

#include "raster/clip.h"

namespace tetrast::raster {

inline constexpr int kMinSubpixelBits = 1;       // the pixel centre must lie on the grid
inline constexpr int kMaxSubpixelBits = 16;      // keeps edge functions exact in int64
inline constexpr int kWindowLimitLog2 = 14;      // |x_w|, |y_w| < 2^14 after clamping
inline constexpr int kMaxViewportExtent = 8192;  // |origin| + size per axis

// Which edge owns fragment centres that lie exactly on it (GL leaves the choice free but
// requires exactly one of two adjacent polygons to produce the fragment). "Top" and
// "left" are in GL window coordinates (y up).
enum class FillRule : uint8_t { TopLeft, TopRight, BottomLeft, BottomRight };
enum class CullFace : uint8_t { None, Front, Back, FrontAndBack };
enum class FrontFace : uint8_t { Ccw, Cw };

struct Viewport {
    int x = 0, y = 0, width = 0, height = 0;
};
struct Rect {  // half-open pixel rectangle [x0, x1) × [y0, y1)
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool empty() const { return x1 <= x0 || y1 <= y0; }
};

struct RasterState {
    Viewport viewport;
    double depthNear = 0.0, depthFar = 1.0;  // DepthRange, clamped to [0,1]
    Rect scissor;  // pixels that may be written: viewport ∩ framebuffer (∩ user scissor)
    int subpixelBits = 8;
    FillRule fillRule = FillRule::TopLeft;
    CullFace cull = CullFace::None;
    FrontFace frontFace = FrontFace::Ccw;
};

// Throws InputError if the viewport is empty, too large for exact edge functions, or the
// depth range / sub-pixel bits are out of range.
void validateRasterState(const RasterState& s);

// Guard-band factors for this viewport: every clip-space point with |x| ≤ gx·w, |y| ≤ gy·w
// lands at |x_w|, |y_w| < 2^14 − 64.
GuardBand guardBandFor(const Viewport& vp);

// A vertex after divide, viewport transform and snap.
template <class Real>
struct WindowVertex {
    int64_t X = 0, Y = 0;  // snapped window position, units of 2^−b pixel
    Real z = 0;            // window depth, z_w = ((f−n)/2)·z_ndc + (n+f)/2
    Real invW = 0;         // 1 / w_clip
};

// Perspective divide and viewport transform in `Real`, then snap (x_w·2^b is exact).
template <class Real>
WindowVertex<Real> toWindow(const Real* clipPos, const RasterState& s);

// One edge: E(P) = dX·(P_y − aY) − dY·(P_x − aX) on the snapped grid, ≥ 0 on the
// interior side after orientation. `bias` is 0 if the edge owns its centres, −1 if not
// (coverage test E + bias ≥ 0).
struct Edge {
    int64_t aX = 0, aY = 0, dX = 0, dY = 0;
    int64_t bias = 0;
    int64_t at(int64_t px, int64_t py) const { return dX * (py - aY) - dY * (px - aX); }
};

// Setup of a triangle for traversal. Vertex order is made counter-clockwise (in y-up
// window space); `order` maps setup vertex k to the caller's vertex order[k]. Edge i is
// opposite vertex i, so barycentric λ_i = E_i / area.
struct TriangleSetup {
    Edge edge[3];
    int64_t area = 0;  // twice the signed area after orientation, > 0
    Rect bbox;         // covered pixel candidates, clipped to the scissor
    uint8_t order[3] = {0, 1, 2};
    bool front = true;
};

enum class SetupResult : uint8_t { Ok, Culled, Degenerate, Empty };

// Facing from the snapped signed area (GL §3.5.1), culling, orientation, tie rule and
// bounding box. Degenerate = zero snapped area; Empty = bounding box misses the scissor.
SetupResult setupTriangle(const int64_t X[3], const int64_t Y[3], const RasterState& s,
                          TriangleSetup& out);

// Fixed-point position of the centre of pixel (i, j): (i·2^b + 2^(b−1), ...).
inline int64_t pixelCentre(int i, int bits) {
    return (static_cast<int64_t>(i) << bits) + (int64_t{1} << (bits - 1));
}

// Edge function values of one 2×2 quad. Lane order: 0 = (x, y), 1 = (x+1, y),
// 2 = (x, y+1), 3 = (x+1, y+1).
struct QuadEdges {
    int64_t e[3][4];
};

// Visits every 2×2 quad (even-aligned) of `region` ∩ t.bbox that contains at least one
// covered pixel centre, in row-major order (y up, then x). For each it calls
// sink(qx, qy, mask, edges) with mask bit k set for covered lane k (lanes outside the
// region are never set). Exact integer arithmetic; no allocation.
template <class Sink>
inline void traverseQuads(const TriangleSetup& t, const Rect& region, int bits, Sink&& sink) {
    const int x0 = std::max(t.bbox.x0, region.x0), x1 = std::min(t.bbox.x1, region.x1);
    const int y0 = std::max(t.bbox.y0, region.y0), y1 = std::min(t.bbox.y1, region.y1);
    if (x0 >= x1 || y0 >= y1) return;
    const int qx0 = x0 & ~1, qy0 = y0 & ~1;
    const int64_t step = int64_t{1} << bits;
    int64_t stepX[3], stepY[3], rowE[3], biasE[3];
    for (int i = 0; i < 3; ++i) {
        stepX[i] = -t.edge[i].dY * step;
        stepY[i] = t.edge[i].dX * step;
        rowE[i] = t.edge[i].at(pixelCentre(qx0, bits), pixelCentre(qy0, bits));
        biasE[i] = t.edge[i].bias;
    }
    for (int qy = qy0; qy < y1; qy += 2) {
        const unsigned rowMask = (qy >= y0 ? 0x3u : 0u) | (qy + 1 < y1 ? 0xCu : 0u);
        int64_t e[3] = {rowE[0], rowE[1], rowE[2]};
        for (int qx = qx0; qx < x1; qx += 2) {
            const unsigned colMask = (qx >= x0 ? 0x5u : 0u) | (qx + 1 < x1 ? 0xAu : 0u);
            QuadEdges q;
            for (int i = 0; i < 3; ++i) {
                q.e[i][0] = e[i];
                q.e[i][1] = e[i] + stepX[i];
                q.e[i][2] = e[i] + stepY[i];
                q.e[i][3] = e[i] + stepX[i] + stepY[i];
            }
            unsigned mask = 0;
            for (int k = 0; k < 4; ++k) {
                const int64_t s =
                    (q.e[0][k] + biasE[0]) | (q.e[1][k] + biasE[1]) | (q.e[2][k] + biasE[2]);
                mask |= (s >= 0 ? 1u : 0u) << k;
            }
            mask &= rowMask & colMask;
            if (mask) sink(qx, qy, mask, q);
            for (int i = 0; i < 3; ++i) e[i] += 2 * stepX[i];
        }
        for (int i = 0; i < 3; ++i) rowE[i] += 2 * stepY[i];
    }
}

}  // namespace tetrast::raster
