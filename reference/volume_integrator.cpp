// The trilinear volume along a ray (volume_integrator.h): voxel-plane and TF-breakpoint
// cuts, exact optical depth, adaptive G7/K15 emission.
#include "reference/volume_integrator.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/mat3x3.hpp>

#include "core/error.h"
#include "reference/quadrature.h"

namespace tetrast::reference {

namespace {

using Cubic = std::array<double, 4>;  // a0 + a1 v + a2 v² + a3 v³

double eval(const Cubic& a, double v) { return a[0] + v * (a[1] + v * (a[2] + v * a[3])); }

// The trilinear interpolant of one cell along the line q + v·r (cell-local coordinates):
// Σ over corners of value × Π_axis (x or 1 − x), each factor linear in v.
Cubic cellCubic(const TrilinearVolume& vol, const std::array<uint32_t, 3>& cell,
                const glm::dvec3& q, const glm::dvec3& r) {
    Cubic out{0, 0, 0, 0};
    for (uint32_t n = 0; n < 8; ++n) {
        Cubic w{1, 0, 0, 0};
        for (int a = 0; a < 3; ++a) {
            const bool hi = ((n >> a) & 1u) != 0;
            const double c0 = hi ? q[a] : 1.0 - q[a], c1 = hi ? r[a] : -r[a];
            // w *= (c0 + c1 v), degree ≤ 3
            for (int d = 3; d >= 0; --d)
                w[size_t(d)] = w[size_t(d)] * c0 + (d ? w[size_t(d - 1)] * c1 : 0.0);
        }
        const double s =
            vol.at(cell[0] + (n & 1u), cell[1] + ((n >> 1) & 1u), cell[2] + ((n >> 2) & 1u));
        for (size_t d = 0; d < 4; ++d) out[d] += s * w[d];
    }
    return out;
}

// s(va + w·(vb − va)) as a cubic in w (Taylor shift).
Cubic shifted(const Cubic& a, double va, double vb) {
    const double d = vb - va;
    const double s1 = a[1] + va * (2 * a[2] + 3 * a[3] * va);
    const double s2 = a[2] + 3 * a[3] * va;
    return {eval(a, va), d * s1, d * d * s2, d * d * d * a[3]};
}

// Roots of a(v) = level in (0, 1): the critical points split [0, 1] into monotone pieces,
// each bisected where it changes sign.
void roots(const Cubic& a, double level, std::vector<double>& out) {
    std::vector<double> stops{0.0};
    const double qa = 3 * a[3], qb = 2 * a[2], qc = a[1];
    if (qa != 0) {
        const double disc = qb * qb - 4 * qa * qc;
        if (disc >= 0) {
            const double sq = std::sqrt(disc);
            for (double v : {(-qb - sq) / (2 * qa), (-qb + sq) / (2 * qa)})
                if (v > 0 && v < 1) stops.push_back(v);
        }
    } else if (qb != 0) {
        const double v = -qc / qb;
        if (v > 0 && v < 1) stops.push_back(v);
    }
    stops.push_back(1.0);
    std::sort(stops.begin(), stops.end());
    for (size_t i = 0; i + 1 < stops.size(); ++i) {
        double lo = stops[i], hi = stops[i + 1];
        double flo = eval(a, lo) - level;
        const double fhi = eval(a, hi) - level;
        if (!(flo * fhi < 0)) continue;
        for (int it = 0; it < 200 && hi - lo > 1e-16; ++it) {
            const double m = 0.5 * (lo + hi), fm = eval(a, m) - level;
            if ((fm < 0) == (flo < 0)) {
                lo = m;
                flo = fm;
            } else {
                hi = m;
            }
        }
        out.push_back(0.5 * (lo + hi));
    }
}

}  // namespace

double TrilinearVolume::sample(const glm::dvec3& p) const {
    std::array<uint32_t, 3> cell;
    glm::dvec3 f;
    for (int a = 0; a < 3; ++a) {
        const double c = std::clamp(std::floor(p[a]), 0.0, double(dims[size_t(a)] - 2));
        cell[size_t(a)] = uint32_t(c);
        f[a] = p[a] - c;
    }
    return eval(cellCubic(*this, cell, f, glm::dvec3(0.0)), 0.0);
}

// One sub-piece on which the TF is one straight line: the scalar s(w) over w ∈ [0, 1] and
// the length h in t.
struct VolumeIntegrator::Piece {
    Cubic s;
    double h;
};

VolumeIntegrator::VolumeIntegrator(const TransferFunction& tf, const OpticalParams& optics,
                                   TrilinearVolume volume, const TetMesh& carrier,
                                   const std::vector<glm::dvec3>& index,
                                   const IntegratorOptions& opt)
    : tf_(tf), volume_(std::move(volume)), opt_(opt) {
    if (optics.model != OpticalModel::EmissionAbsorption || optics.lighting || optics.depthCue)
        throw InputError(fmt::format(
            "reference: the trilinear volume is integrated for emission_absorption without "
            "lighting or depth cueing only (the scene asks for {})",
            toString(optics.model)));
    if (index.size() != carrier.vertexCount())
        throw InputError("reference: one sample-index coordinate per carrier vertex expected");
    for (const auto& d : volume_.dims)
        if (d < 2) throw InputError("reference: the volume needs at least 2 samples per axis");
    map_.resize(carrier.tetCount());
    for (size_t t = 0; t < carrier.tetCount(); ++t) {
        const Tet& v = carrier.tets[t];
        const glm::dvec3 X0 = carrier.position(v[0]);
        glm::dmat3 dX, dI;
        for (int c = 0; c < 3; ++c) {
            dX[c] = carrier.position(v[size_t(c + 1)]) - X0;
            dI[c] = index[v[size_t(c + 1)]] - index[v[0]];
        }
        if (!(std::abs(glm::determinant(dX)) > 0))
            throw InputError(fmt::format("reference: carrier tet {} has zero volume", t));
        const glm::dmat3 M = dI * glm::inverse(dX);
        const glm::dvec3 b = index[v[0]] - M * X0;
        auto& m = map_[t];
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) m[size_t(r * 3 + c)] = M[c][r];
            m[size_t(9 + r)] = b[r];
        }
    }
    for (const TfPoint& p : tf_.points()) maxEmission_ = std::max({maxEmission_, p.r, p.g, p.b});
}

void VolumeIntegrator::integratePiece(const Piece& p, RayResult& r, double& T) const {
    // the TF line of the sub-piece, from its middle scalar
    const double sMid = eval(p.s, 0.5);
    const auto pts = tf_.points();
    double alpha = pts.back().tau, beta = 0;  // τ = alpha + beta·s
    if (sMid <= pts.front().s) {
        alpha = pts.front().tau;
    } else {
        for (size_t k = 0; k + 1 < pts.size(); ++k)
            if (pts[k].s <= sMid && sMid < pts[k + 1].s) {
                beta = (pts[k + 1].tau - pts[k].tau) / (pts[k + 1].s - pts[k].s);
                alpha = pts[k].tau - beta * pts[k].s;
                break;
            }
    }
    const Cubic tau{alpha + beta * p.s[0], beta * p.s[1], beta * p.s[2], beta * p.s[3]};
    auto depth = [&](double w) {  // P(w) = h ∫₀ʷ τ
        return p.h * w * (tau[0] + w * (tau[1] / 2 + w * (tau[2] / 3 + w * tau[3] / 4)));
    };
    const double P1 = depth(1.0);
    if (!(P1 > 0)) return;  // no extinction: no emission either
    auto f = [&](double w, double* out) {
        const TfSample c = tf_.evaluate(eval(p.s, w));
        const double k = std::max(0.0, eval(tau, w)) * p.h * std::exp(-depth(w));
        out[0] = c.r * k;
        out[1] = c.g * k;
        out[2] = c.b * k;
    };
    std::array<double, 3> I{0, 0, 0};
    double err = 0;
    detail::gk15<3>(f, 0.0, 1.0, opt_.quadratureTolerance, opt_.quadratureTolerance * 1e-3, 0, I,
                    err);
    r.r += T * I[0];
    r.g += T * I[1];
    r.b += T * I[2];
    r.errorBound += T * err;
    T *= std::exp(-P1);
}

RayResult VolumeIntegrator::integrate(std::span<const Segment> segs, const glm::dvec3& origin,
                                      const glm::dvec3& dir) const {
    RayResult r;
    double T = 1;
    std::vector<double> cuts, vcuts;
    for (const Segment& sg : segs) {
        const double L = sg.t1 - sg.t0;
        if (!(L > 0)) continue;
        const auto& m = map_[sg.tet];
        auto toIndex = [&](double t) {
            const glm::dvec3 X = origin + t * dir;
            glm::dvec3 p;
            for (int a = 0; a < 3; ++a)
                p[a] = m[size_t(a * 3)] * X.x + m[size_t(a * 3 + 1)] * X.y +
                       m[size_t(a * 3 + 2)] * X.z + m[size_t(9 + a)];
            return p;
        };
        const glm::dvec3 p0 = toIndex(sg.t0), p1 = toIndex(sg.t1), dp = p1 - p0;
        cuts.assign({0.0, 1.0});
        for (int a = 0; a < 3; ++a) {
            if (dp[a] == 0) continue;
            const double lo = std::min(p0[a], p1[a]), hi = std::max(p0[a], p1[a]);
            for (double plane = std::floor(lo) + 1; plane < hi; plane += 1)
                cuts.push_back((plane - p0[a]) / dp[a]);
        }
        std::sort(cuts.begin(), cuts.end());
        for (size_t i = 0; i + 1 < cuts.size(); ++i) {
            const double ua = cuts[i], ub = cuts[i + 1];
            if (!(ub > ua)) continue;
            const glm::dvec3 mid = p0 + (0.5 * (ua + ub)) * dp;
            std::array<uint32_t, 3> cell;
            for (int a = 0; a < 3; ++a)
                cell[size_t(a)] = uint32_t(
                    std::clamp(std::floor(mid[a]), 0.0, double(volume_.dims[size_t(a)] - 2)));
            const glm::dvec3 q = p0 + ua * dp - glm::dvec3(cell[0], cell[1], cell[2]);
            const Cubic s = cellCubic(volume_, cell, q, (ub - ua) * dp);
            vcuts.assign({0.0, 1.0});
            for (const TfPoint& pt : tf_.points()) roots(s, pt.s, vcuts);
            std::sort(vcuts.begin(), vcuts.end());
            for (size_t j = 0; j + 1 < vcuts.size(); ++j) {
                if (!(vcuts[j + 1] > vcuts[j])) continue;
                const Piece piece{shifted(s, vcuts[j], vcuts[j + 1]),
                                  L * (ub - ua) * (vcuts[j + 1] - vcuts[j])};
                integratePiece(piece, r, T);
                if (T < opt_.epsilon) {
                    r.terminated = true;
                    r.errorBound += T * maxEmission_;
                    r.a = 1 - T;
                    return r;
                }
            }
        }
    }
    r.a = 1 - T;
    return r;
}

}  // namespace tetrast::reference
