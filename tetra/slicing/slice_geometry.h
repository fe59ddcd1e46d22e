// The geometry of 3D-texture slicing of a tetrahedral carrier (Venkataraman & Poston 1997,
// §3 steps 1–3 and Fig. 2): each tet's vertices sorted by their height Z along the view
// axis, the tets sorted by their lowest Z, the active window of tets that can meet a slice
// plane Z = ζ, and the polygon where the plane meets one tet, with its corners interpolated
// along the tet's edges in both the display position X and the texture coordinate x.
//
// Z grows towards the viewer (the paper's viewpoint on +Z): Z(X) = −(X − eye)·viewDir.
// Slices run from the lowest Z (farthest) to the highest (nearest): back to front.
#pragma once

#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <span>
#include <vector>

namespace tetrast::tetra::slicing {

// One carrier vertex: display position X = F(x) and texture coordinate x.
struct SliceVertex {
    glm::dvec3 X{0.0};
    glm::dvec3 x{0.0};
};

// A tet with its vertices sorted by Z (z[0] ≤ z[1] ≤ z[2] ≤ z[3]); ties keep the input order.
struct SortedTet {
    std::array<SliceVertex, 4> v;
    std::array<double, 4> z{};
};
SortedTet sortByHeight(const std::array<SliceVertex, 4>& v, const std::array<double, 4>& z);

// How a plane Z = ζ meets a tet, by the number of vertices below / on / above it (b, a, c).
// Nothing is drawn unless z[0] < ζ < z[3] (strict, as the paper tests): the plane then cuts
// the tet in non-zero area in one of six ways. The two contact classes (ζ at or below the
// lowest vertex, at or above the highest) draw nothing.
enum class SliceCase : uint8_t {
    Below,      // ζ ≤ z0: the plane touches or misses the tet below it; nothing
    Above,      // ζ ≥ z3: touches or misses above; nothing
    Tri1_0_3,   // z0 < ζ < z1: triangle on edges 01, 02, 03
    Tri1_1_2,   // z0 < ζ = z1 < z2: triangle v1, edges 02, 03
    Tri1_2_1,   // z0 < ζ = z1 = z2 < z3: triangle v1, v2, edge 03
    Quad2_0_2,  // z1 < ζ < z2: quadrilateral on edges 02, 03, 13, 12 (cyclic order)
    Tri2_1_1,   // z1 < ζ = z2 < z3: triangle v2, edges 03, 13
    Tri3_0_1,   // z2 < ζ < z3: triangle on edges 03, 13, 23
};
const char* toString(SliceCase c);

// The polygon where the plane meets the tet: 0, 3 or 4 corners in cyclic order (convex; a
// triangle fan from corner 0 covers it).
struct SlicePolygon {
    SliceCase kind = SliceCase::Below;
    int count = 0;
    std::array<SliceVertex, 4> corner;
};

// The classification only (no interpolation).
SliceCase classifySlice(const std::array<double, 4>& z, double zeta);

// The polygon of the plane Z = ζ in the sorted tet t. A corner on edge (a, b) is
// v_a + s·(v_b − v_a) with s = (ζ − z_a)/(z_b − z_a), for X and x alike (binary64, one
// rounding per operation, no fused multiply-add); a corner at a vertex is that vertex.
SlicePolygon sliceTet(const SortedTet& t, double zeta);

// Steps 2 and 3: the tets sorted by their lowest Z, and for each slice level (increasing)
// the window [lo, hi) of sorted positions that can meet it. lo only moves up: it passes the
// tets whose highest Z is ≤ ζ (they can meet no later slice either), stopping at the first
// that does not; hi = the number of tets whose lowest Z is < ζ. Every tet with
// zMin < ζ < zMax lies in [lo, hi); the caller still tests each one strictly.
class ActiveWindow {
  public:
    // zMin[t], zMax[t] of every tet t (zMin ≤ zMax).
    ActiveWindow(std::span<const double> zMin, std::span<const double> zMax);
    // Tets in drawing order: sorted by zMin (ties: by index, so the order is deterministic).
    std::span<const uint32_t> order() const { return order_; }
    // Moves the window to level ζ (not below the previous level) and returns [lo, hi) as
    // positions into order().
    std::array<size_t, 2> advance(double zeta);
    // The tets of order()[lo, hi) that meet level ζ strictly (zMin < ζ < zMax), appended to
    // `out` in window order, after advance(ζ).
    void meeting(double zeta, std::vector<uint32_t>& out);

  private:
    std::vector<uint32_t> order_;
    std::vector<double> zMinSorted_, zMaxSorted_;
    size_t lo_ = 0, hi_ = 0;
    double last_;
};

}  // namespace tetrast::tetra::slicing
