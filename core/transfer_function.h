// core::TransferFunction — piecewise linear in s over control points (s_i, r, g, b, tau)
// (docs/algorithms.md §1): rgb is the emitted colour, tau >= 0 the extinction per world unit.
// Outside the first/last control point the end values hold. Equal consecutive s values
// give a step (the value jumps at s_i; evaluate() takes the right-hand value there).
#pragma once

#include <span>
#include <vector>

namespace tetrast {

struct TfPoint {
    double s;
    double r, g, b;
    double tau;
};

struct TfSample {
    double r, g, b, tau;
};

class TransferFunction {
  public:
    TransferFunction() = default;
    // Validates: at least one point, finite values, s non-decreasing, tau >= 0, colours >= 0.
    explicit TransferFunction(std::vector<TfPoint> points);

    std::span<const TfPoint> points() const { return points_; }
    TfSample evaluate(double s) const;
    double sMin() const { return points_.front().s; }
    double sMax() const { return points_.back().s; }
    // True if colour and tau are zero over the whole closed interval [lo, hi].
    bool invisibleOver(double lo, double hi) const;

  private:
    std::vector<TfPoint> points_{{0.0, 0, 0, 0, 0}};
};

}  // namespace tetrast
