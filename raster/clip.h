// Clipping of triangles in homogeneous clip space (OpenGL 1.5 §2.12, Sutherland–Hodgman).
// We clip against the near and far planes of the view volume (−w ≤ z ≤ w) and against a
// guard band |x| ≤ g_x·w, |y| ≤ g_y·w far outside the viewport, so that snapped window
// coordinates stay in the range where 64-bit edge functions are exact
// (raster/rasterizer.h). The guard band never changes which pixels inside the viewport are
// covered: the viewport scissors the rest, as guard-band hardware does.
//
// Watertightness: a new vertex on a plane is always computed from the edge's inside
// endpoint towards its outside endpoint, t = d_in/(d_in − d_out), V = P_in + t·(P_out − P_in),
// component by component in `Real` (binary32 or binary64 per profile). Two triangles that
// share an edge therefore create bit-identical clip vertices on it, whatever their winding.
#pragma once

#include <cstdint>

namespace tetrast::raster {

// Clip-space vertex layout used by the clipper: x, y, z, w followed by `stride − 4`
// attributes that are interpolated linearly in clip space along clipped edges.
inline constexpr int kClipPlaneCount = 6;                    // near, far, 4 guard planes
inline constexpr int kMaxClipPolygon = 3 + kClipPlaneCount;  // each plane adds ≤ 1 vertex
inline constexpr int kMaxClipStride = 4 + 44;                // position + 11 groups of 4

struct GuardBand {
    double gx = 1e30, gy = 1e30;  // |x| ≤ gx·w, |y| ≤ gy·w
};

enum class ClipResult : uint8_t {
    Inside,   // no plane cut the triangle: the polygon is the input triangle
    Clipped,  // at least one plane cut it; polygon has 3..9 vertices
    Outside,  // nothing of the triangle is inside the clip volume
    Invalid,  // a position component is NaN or infinite (GL: undefined) — dropped
};

template <class Real>
struct ClipPolygon {
    int count = 0;
    Real v[kMaxClipPolygon][kMaxClipStride];
};

// Clips triangle (a, b, c) — each `stride` Reals, position first — against the near/far
// planes and the guard band. The output polygon keeps the input winding and starts with
// the first surviving input vertex; fan triangulation (0, i, i+1) gives ≤ 7 triangles.
template <class Real>
ClipResult clipTriangle(const Real* a, const Real* b, const Real* c, int stride,
                        const GuardBand& guard, ClipPolygon<Real>& out);

// The outcome clipTriangle would have without building the polygon: Inside (no plane cuts
// it: the polygon would be a, b, c), Outside only when all three vertices are outside one
// plane (trivial reject), Invalid, or Clipped = "a plane cuts it; call clipTriangle" (which
// may still find nothing inside). Lets callers use the vertices in place when nothing is cut.
template <class Real>
ClipResult classifyTriangle(const Real* a, const Real* b, const Real* c, const GuardBand& guard);

// Signed distance of a clip-space position to plane `plane` (0 near, 1 far, 2 left,
// 3 right, 4 bottom, 5 top); ≥ 0 inside. Exposed for tests.
template <class Real>
Real clipDistance(const Real* pos, int plane, Real gx, Real gy);

}  // namespace tetrast::raster
