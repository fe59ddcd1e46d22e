#include "core/transfer_function.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace tetrast {

TransferFunction::TransferFunction(std::vector<TfPoint> points) : points_(std::move(points)) {
    if (points_.empty()) throw InputError("transfer function: needs at least one control point");
    for (size_t i = 0; i < points_.size(); ++i) {
        const TfPoint& p = points_[i];
        for (double v : {p.s, p.r, p.g, p.b, p.tau})
            if (!std::isfinite(v))
                throw InputError(
                    fmt::format("transfer function: point {} has a non-finite value", i));
        if (p.tau < 0.0)
            throw InputError(fmt::format("transfer function: point {} has tau {} < 0", i, p.tau));
        if (p.r < 0.0 || p.g < 0.0 || p.b < 0.0)
            throw InputError(fmt::format("transfer function: point {} has a negative colour", i));
        if (i > 0 && p.s < points_[i - 1].s)
            throw InputError(fmt::format(
                "transfer function: point {} has s = {} below the previous point's s = {}", i, p.s,
                points_[i - 1].s));
    }
}

TfSample TransferFunction::evaluate(double s) const {
    const auto& p = points_;
    // A NaN scalar takes the first point's values: no comparison below holds for it, and
    // the table search must never see it.
    if (!(s >= p.front().s)) return {p.front().r, p.front().g, p.front().b, p.front().tau};
    if (s >= p.back().s) return {p.back().r, p.back().g, p.back().b, p.back().tau};
    // First point with p.s > s; the segment is [i-1, i].
    auto it =
        std::upper_bound(p.begin(), p.end(), s, [](double v, const TfPoint& q) { return v < q.s; });
    const TfPoint& b = *it;
    const TfPoint& a = *(it - 1);
    const double w = (s - a.s) / (b.s - a.s);  // b.s > s >= a.s, so b.s > a.s
    auto lerp = [w](double u, double v) { return u + (v - u) * w; };
    return {lerp(a.r, b.r), lerp(a.g, b.g), lerp(a.b, b.b), lerp(a.tau, b.tau)};
}

bool TransferFunction::invisibleOver(double lo, double hi) const {
    auto zero = [](const TfSample& v) { return v.r == 0 && v.g == 0 && v.b == 0 && v.tau == 0; };
    if (!zero(evaluate(lo)) || !zero(evaluate(hi))) return false;
    for (const TfPoint& p : points_)
        if (p.s >= lo && p.s <= hi && (p.r != 0 || p.g != 0 || p.b != 0 || p.tau != 0))
            return false;
    return true;
}

}  // namespace tetrast
