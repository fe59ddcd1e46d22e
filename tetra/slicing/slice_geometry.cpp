// Plane–tet intersection and the active window of 3D-texture slicing (Venkataraman & Poston
// 1997 §3, Fig. 2); see slice_geometry.h.
#include "tetra/slicing/slice_geometry.h"

#include <algorithm>
#include <limits>
#include <numeric>

#include "core/error.h"

namespace tetrast::tetra::slicing {

SortedTet sortByHeight(const std::array<SliceVertex, 4>& v, const std::array<double, 4>& z) {
    std::array<int, 4> idx{0, 1, 2, 3};
    // insertion sort: stable, so equal heights keep the input order
    for (size_t i = 1; i < 4; ++i)
        for (size_t j = i; j > 0 && z[size_t(idx[j])] < z[size_t(idx[j - 1])]; --j)
            std::swap(idx[j], idx[j - 1]);
    SortedTet t;
    for (size_t i = 0; i < 4; ++i) {
        t.v[i] = v[size_t(idx[i])];
        t.z[i] = z[size_t(idx[i])];
    }
    return t;
}

const char* toString(SliceCase c) {
    switch (c) {
        case SliceCase::Below:
            return "below";
        case SliceCase::Above:
            return "above";
        case SliceCase::Tri1_0_3:
            return "triangle 1|0|3";
        case SliceCase::Tri1_1_2:
            return "triangle 1|1|2";
        case SliceCase::Tri1_2_1:
            return "triangle 1|2|1";
        case SliceCase::Quad2_0_2:
            return "quadrilateral 2|0|2";
        case SliceCase::Tri2_1_1:
            return "triangle 2|1|1";
        case SliceCase::Tri3_0_1:
            return "triangle 3|0|1";
    }
    return "?";
}

SliceCase classifySlice(const std::array<double, 4>& z, double zeta) {
    if (!(zeta > z[0])) return SliceCase::Below;
    if (!(zeta < z[3])) return SliceCase::Above;
    int below = 0, on = 0;
    for (double h : z) {
        below += h < zeta ? 1 : 0;
        on += h == zeta ? 1 : 0;
    }
    if (below == 1)
        return on == 0 ? SliceCase::Tri1_0_3 : on == 1 ? SliceCase::Tri1_1_2 : SliceCase::Tri1_2_1;
    if (below == 2) return on == 0 ? SliceCase::Quad2_0_2 : SliceCase::Tri2_1_1;
    return SliceCase::Tri3_0_1;
}

namespace {

// The point of edge (a, b) at height ζ: v_a + s·(v_b − v_a), s = (ζ − z_a)/(z_b − z_a).
SliceVertex onEdge(const SortedTet& t, size_t a, size_t b, double zeta) {
    const double s = (zeta - t.z[a]) / (t.z[b] - t.z[a]);
    SliceVertex p;
    for (int c = 0; c < 3; ++c) {
        p.X[c] = t.v[a].X[c] + s * (t.v[b].X[c] - t.v[a].X[c]);
        p.x[c] = t.v[a].x[c] + s * (t.v[b].x[c] - t.v[a].x[c]);
    }
    return p;
}

}  // namespace

SlicePolygon sliceTet(const SortedTet& t, double zeta) {
    SlicePolygon p;
    p.kind = classifySlice(t.z, zeta);
    auto e = [&](size_t a, size_t b) { p.corner[size_t(p.count++)] = onEdge(t, a, b, zeta); };
    auto vertex = [&](size_t a) { p.corner[size_t(p.count++)] = t.v[a]; };
    switch (p.kind) {
        case SliceCase::Below:
        case SliceCase::Above:
            break;
        case SliceCase::Tri1_0_3:
            e(0, 1);
            e(0, 2);
            e(0, 3);
            break;
        case SliceCase::Tri1_1_2:
            vertex(1);
            e(0, 2);
            e(0, 3);
            break;
        case SliceCase::Tri1_2_1:
            vertex(1);
            vertex(2);
            e(0, 3);
            break;
        case SliceCase::Quad2_0_2:  // faces 023, 013, 123, 012 join consecutive corners
            e(0, 2);
            e(0, 3);
            e(1, 3);
            e(1, 2);
            break;
        case SliceCase::Tri2_1_1:
            vertex(2);
            e(0, 3);
            e(1, 3);
            break;
        case SliceCase::Tri3_0_1:
            e(0, 3);
            e(1, 3);
            e(2, 3);
            break;
    }
    return p;
}

ActiveWindow::ActiveWindow(std::span<const double> zMin, std::span<const double> zMax)
    : last_(-std::numeric_limits<double>::infinity()) {
    TETRAST_CHECK_EQ(zMin.size(), zMax.size());
    order_.resize(zMin.size());
    std::iota(order_.begin(), order_.end(), 0u);
    std::stable_sort(order_.begin(), order_.end(),
                     [&](uint32_t a, uint32_t b) { return zMin[a] < zMin[b]; });
    zMinSorted_.resize(order_.size());
    zMaxSorted_.resize(order_.size());
    for (size_t i = 0; i < order_.size(); ++i) {
        zMinSorted_[i] = zMin[order_[i]];
        zMaxSorted_[i] = zMax[order_[i]];
    }
}

std::array<size_t, 2> ActiveWindow::advance(double zeta) {
    TETRAST_CHECK(zeta >= last_);
    last_ = zeta;
    while (hi_ < order_.size() && zMinSorted_[hi_] < zeta) ++hi_;
    while (lo_ < hi_ && zMaxSorted_[lo_] <= zeta) ++lo_;
    return {lo_, hi_};
}

void ActiveWindow::meeting(double zeta, std::vector<uint32_t>& out) {
    const auto [lo, hi] = advance(zeta);
    for (size_t i = lo; i < hi; ++i)
        if (zMinSorted_[i] < zeta && zeta < zMaxSorted_[i]) out.push_back(order_[i]);
}

}  // namespace tetrast::tetra::slicing
