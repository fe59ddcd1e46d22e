// Exact and quadrature integration of one ray (see integrator.h for the model and the forms).
#include "reference/integrator.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <limits>
#include <vector>

#include "core/error.h"
#include "reference/quadrature.h"

namespace tetrast::reference {

namespace {

using detail::gk15;

constexpr int kMaxShininess = 64;
constexpr int kMaxDeg = kMaxShininess + 2;  // colour · cue · light
constexpr double kMaxPartDepth = 1.0;       // optical depth per series sub-piece

struct Poly {
    int deg = 0;
    std::array<double, kMaxDeg + 2> c{};
};

Poly constant(double v) {
    Poly p;
    p.c[0] = v;
    return p;
}
Poly linear(double a, double b) {  // value a at u = 0, b at u = 1
    Poly p;
    p.deg = 1;
    p.c[0] = a;
    p.c[1] = b - a;
    return p;
}
Poly mul(const Poly& x, const Poly& y) {
    Poly p;
    p.deg = x.deg + y.deg;
    TETRAST_CHECK_LE(p.deg, kMaxDeg);
    for (int i = 0; i <= x.deg; ++i)
        for (int j = 0; j <= y.deg; ++j)
            p.c[static_cast<size_t>(i + j)] +=
                x.c[static_cast<size_t>(i)] * y.c[static_cast<size_t>(j)];
    return p;
}
Poly add(const Poly& x, const Poly& y) {
    Poly p;
    p.deg = std::max(x.deg, y.deg);
    for (int i = 0; i <= p.deg; ++i)
        p.c[static_cast<size_t>(i)] = x.c[static_cast<size_t>(i)] + y.c[static_cast<size_t>(i)];
    return p;
}
Poly scale(const Poly& x, double s) {
    Poly p = x;
    for (int i = 0; i <= p.deg; ++i) p.c[static_cast<size_t>(i)] *= s;
    return p;
}
Poly power(const Poly& x, int n) {
    Poly p = constant(1.0);
    for (int i = 0; i < n; ++i) p = mul(p, x);
    return p;
}

// m_k = ∫₀¹ u^k exp(−(r0 u + r1 u²/2)) du for k = 0..K, by the power series of the exponential
// (|r0|, |r0 + r1| <= kMaxPartDepth keeps the alternating sum well conditioned).
// 1/n for the series (a multiply is much cheaper than a divide in the hot loop).
struct Reciprocals {
    std::array<double, 300> v{};
    Reciprocals() {
        for (size_t n = 1; n < v.size(); ++n) v[n] = 1.0 / static_cast<double>(n);
    }
};
const Reciprocals kInv;

void moments(double r0, double r1, int K, double* m) {
    for (int k = 0; k <= K; ++k) m[k] = 0.0;
    double dPrev = 0.0, d = 1.0;
    for (int i = 0; i < 200; ++i) {
        for (int k = 0; k <= K; ++k) m[k] += d * kInv.v[static_cast<size_t>(i + k + 1)];
        const double dNext = -(r0 * d + r1 * dPrev) * kInv.v[static_cast<size_t>(i + 1)];
        dPrev = d;
        d = dNext;
        if (i > 1 && std::fabs(d) + std::fabs(dPrev) < 1e-18) break;
    }
}

// m0 − T(1) = −Σ_{i>=1} d_i·i/(i + 1), summed without the cancellation of the difference.
double m0MinusT1(double r0, double r1) {
    double s = 0.0, dPrev = 1.0, d = -r0;
    for (int i = 1; i < 200; ++i) {
        s -= d * (1.0 - kInv.v[static_cast<size_t>(i + 1)]);
        const double dNext = -(r0 * d + r1 * dPrev) * kInv.v[static_cast<size_t>(i + 1)];
        dPrev = d;
        d = dNext;
        if (std::fabs(d) + std::fabs(dPrev) < 1e-18) break;
    }
    return s;
}

// The TF as a straight line around a given scalar (the linear piece containing `sMid`).
struct TfLine {
    TfSample at0, at1;  // values at scalars s0, s1 on that line
};

TfLine tfLine(const TransferFunction& tf, double sMid, double s0, double s1) {
    const auto p = tf.points();
    if (p.size() == 1 || sMid < p.front().s || sMid >= p.back().s) {
        const TfSample v = tf.evaluate(sMid);
        return {v, v};
    }
    auto it = std::upper_bound(p.begin(), p.end(), sMid,
                               [](double v, const TfPoint& q) { return v < q.s; });
    const TfPoint& b = *it;
    const TfPoint& a = *(it - 1);
    auto at = [&](double s) {
        const double w = (s - a.s) / (b.s - a.s);
        auto l = [w](double u, double v) { return std::max(0.0, u + (v - u) * w); };
        return TfSample{l(a.r, b.r), l(a.g, b.g), l(a.b, b.b), l(a.tau, b.tau)};
    };
    return {at(s0), at(s1)};
}

// A piece [xa, xb] of a segment with its linear end values.
struct PieceData {
    double hp;          // length in t
    TfSample ca, cb;    // TF values at both ends
    double cueA, cueB;  // depth-cue factor at both ends (1 without cue)
    glm::dvec3 gA, gB;  // vertex-gradient interpolation at both ends
    double xa, xb;
};

}  // namespace

Integrator::Integrator(const TransferFunction& tf, const OpticalParams& optics,
                       const IntegratorOptions& opt)
    : tf_(tf), optics_(optics), opt_(opt) {
    if (!(opt.epsilon >= 0.0 && opt.epsilon < 1.0))
        throw InputError(fmt::format("reference: epsilon {} must be in [0, 1)", opt.epsilon));
    if (!(opt.quadratureTolerance > 0.0 && opt.quadratureTolerance < 1.0))
        throw InputError(fmt::format("reference: quadrature tolerance {} must be in (0, 1)",
                                     opt.quadratureTolerance));
    if (optics.depthCue) {
        const DepthCue& c = *optics.depthCue;
        if (!std::isfinite(c.nearDepth) || !std::isfinite(c.farDepth) ||
            !(c.farDepth > c.nearDepth) || !(c.farFactor >= 0.0))
            throw InputError(
                fmt::format("depth cue: need finite near < far and far factor >= 0 "
                            "(got near {}, far {}, factor {})",
                            c.nearDepth, c.farDepth, c.farFactor));
    }
    if (optics.model == OpticalModel::Isosurface && optics.isovalues.empty())
        throw InputError("isosurface model: needs at least one isovalue");
    if (optics.model == OpticalModel::Mip && !(optics.mipUnitLength > 0.0))
        throw InputError(fmt::format("mip: unit length {} must be > 0", optics.mipUnitLength));
    if (optics.lighting) {
        if (optics.model != OpticalModel::EmissionAbsorption)
            throw InputError(
                fmt::format("lighting applies to emission_absorption only (model is {})",
                            toString(optics.model)));
        const VolumeLighting& l = *optics.lighting;
        if (glm::length(l.lightDir) == 0.0 || !std::isfinite(glm::length(l.lightDir)))
            throw InputError("lighting: light direction must be finite and non-zero");
        if (l.ambient < 0 || l.diffuse < 0 || l.specular < 0 || !(l.shininess >= 0))
            throw InputError("lighting: ambient, diffuse, specular and shininess must be >= 0");
        lighting_ = true;
        lightDir_ = glm::normalize(l.lightDir);
        if (l.specular > 0.0) {
            const double n = std::round(l.shininess);
            if (opt.mode == IntegrationMode::Exact && (n != l.shininess || n > kMaxShininess))
                TETRAST_UNSUPPORTED(fmt::format(
                    "exact reference with specular shininess {} (needs an integer in [0, {}]; use "
                    "--mode quadrature)",
                    l.shininess, kMaxShininess));
            shininess_ = static_cast<int>(std::min(n, static_cast<double>(kMaxShininess)));
        }
    }
    // Scalar intervals on which the TF is identically zero (segments inside them are skipped).
    {
        const auto pts = tf_.points();
        auto zero = [](const TfPoint& q) { return q.r == 0 && q.g == 0 && q.b == 0 && q.tau == 0; };
        const double inf = std::numeric_limits<double>::infinity();
        double start = zero(pts.front()) ? -inf : std::numeric_limits<double>::quiet_NaN();
        for (size_t i = 0; i < pts.size(); ++i) {
            const bool z = zero(pts[i]);
            if (z && std::isnan(start)) start = pts[i].s;
            const bool nextZero = i + 1 < pts.size() ? zero(pts[i + 1]) : true;
            if (z && !nextZero && !std::isnan(start)) {
                zeroRanges_.push_back({start, pts[i].s});
                start = std::numeric_limits<double>::quiet_NaN();
            }
            if (!z) start = std::numeric_limits<double>::quiet_NaN();
        }
        if (!std::isnan(start)) zeroRanges_.push_back({start, inf});
    }
    double cmax = 0.0;
    for (const TfPoint& p : tf_.points()) cmax = std::max({cmax, p.r, p.g, p.b});
    if (lighting_)
        cmax *= optics.lighting->ambient + optics.lighting->diffuse + optics.lighting->specular;
    if (optics.depthCue) cmax *= std::max(1.0, optics.depthCue->farFactor);
    maxEmission_ = cmax;
}

void Integrator::pieces(const Segment& sg, const RayInfo& ray, std::vector<double>& xs) const {
    xs.clear();
    xs.push_back(0.0);
    const double ds = sg.s1 - sg.s0;
    if (ds != 0.0)
        for (const TfPoint& p : tf_.points()) {
            const double x = (p.s - sg.s0) / ds;
            if (x > 0.0 && x < 1.0) xs.push_back(x);
        }
    if (optics_.depthCue) {
        const double d0 = ray.depth0 + ray.depthRate * sg.t0;
        const double d1 = ray.depth0 + ray.depthRate * sg.t1;
        if (d1 != d0)
            for (double d : {optics_.depthCue->nearDepth, optics_.depthCue->farDepth}) {
                const double x = (d - d0) / (d1 - d0);
                if (x > 0.0 && x < 1.0) xs.push_back(x);
            }
    }
    if (lighting_) {
        const glm::dvec3 h = glm::length(lightDir_ - ray.dir) > 0.0
                                 ? glm::normalize(lightDir_ - ray.dir)
                                 : glm::dvec3(0.0);
        for (const glm::dvec3& l : {lightDir_, h}) {
            const double a = glm::dot(sg.g0, l), b = glm::dot(sg.g1, l);
            if ((a < 0.0 && b > 0.0) || (a > 0.0 && b < 0.0)) {
                const double x = a / (a - b);
                if (x > 0.0 && x < 1.0) xs.push_back(x);
            }
        }
    }
    xs.push_back(1.0);
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
}

namespace {

PieceData makePiece(const TransferFunction& tf, const OpticalParams& optics, const Segment& sg,
                    const RayInfo& ray, double xa, double xb) {
    PieceData p;
    const double h = sg.t1 - sg.t0;
    p.hp = h * (xb - xa);
    p.xa = xa;
    p.xb = xb;
    const double ds = sg.s1 - sg.s0;
    const double sa = sg.s0 + ds * xa, sb = sg.s0 + ds * xb, sm = sg.s0 + ds * 0.5 * (xa + xb);
    const TfLine line = tfLine(tf, sm, sa, sb);
    p.ca = line.at0;
    p.cb = line.at1;
    p.cueA = p.cueB = 1.0;
    if (optics.depthCue) {
        const double da = ray.depth0 + ray.depthRate * (sg.t0 + h * xa);
        const double db = ray.depth0 + ray.depthRate * (sg.t0 + h * xb);
        p.cueA = optics.depthCue->factor(da);
        p.cueB = optics.depthCue->factor(db);
        // Inside a piece the ramp is linear; at a ramp end use the value from inside.
        const double dm = 0.5 * (da + db);
        const DepthCue& c = *optics.depthCue;
        if (dm <= c.nearDepth) p.cueA = p.cueB = 1.0;
        if (dm >= c.farDepth) p.cueA = p.cueB = c.farFactor;
    }
    if (optics.lighting) {
        p.gA = sg.g0 + (sg.g1 - sg.g0) * xa;
        p.gB = sg.g0 + (sg.g1 - sg.g0) * xb;
    } else {
        p.gA = p.gB = glm::dvec3(0.0);
    }
    return p;
}

}  // namespace

RayResult Integrator::integrate(std::span<const Segment> segments, const RayInfo& ray,
                                const Tracer& tracer) const {
    switch (optics_.model) {
        case OpticalModel::EmissionAbsorption:
            return integrateEA(segments, ray);
        case OpticalModel::Emission:
            return integrateEmission(segments, ray);
        case OpticalModel::Absorption:
            return integrateAbsorption(segments, ray);
        case OpticalModel::Mip:
            return integrateMip(segments, ray);
        case OpticalModel::Isosurface:
            return integrateIso(segments, ray, tracer);
    }
    TETRAST_UNREACHABLE();
}

namespace {

// What the emission–absorption pieces read: the model and the ray's light vectors.
struct EaModel {
    const TransferFunction& tf;
    const OpticalParams& optics;
    const VolumeLighting* lit;  // null without lighting
    glm::dvec3 lightDir;        // unit light direction
    glm::dvec3 hv;              // half vector normalize(lightDir − dir), or 0
    int shininess;              // exact mode's integer shininess
    double epsilon;             // early termination threshold on transmittance
    double quadratureTolerance;
};

// Colour and transmittance accumulated front to back, and the quadrature error estimates.
struct EaAccum {
    double C[3] = {0, 0, 0};
    double T = 1.0;
    double errorBound = 0;
};

// Early ray termination: the transmittance fell below epsilon (or to 0).
bool opaque(const EaAccum& acc, double epsilon) { return acc.T < epsilon || acc.T == 0.0; }

double lerpU(double a, double b, double u) { return a + (b - a) * u; }

// The polynomial emission factor cue·light on sub-piece [ua, ub] of piece p (u in [0, 1]).
Poly subPieceFactor(const EaModel& m, const PieceData& p, double ua, double ub, bool diffOn,
                    bool specOn) {
    Poly factor = linear(lerpU(p.cueA, p.cueB, ua), lerpU(p.cueA, p.cueB, ub));
    if (m.lit) {
        const VolumeLighting* lit = m.lit;
        const glm::dvec3 ga = p.gA + (p.gB - p.gA) * ua, gb = p.gA + (p.gB - p.gA) * ub;
        Poly light = constant(lit->ambient);
        if (diffOn)
            light = add(light, scale(linear(glm::dot(ga, m.lightDir), glm::dot(gb, m.lightDir)),
                                     lit->diffuse));
        if (specOn)
            light =
                add(light, scale(power(linear(glm::dot(ga, m.hv), glm::dot(gb, m.hv)), m.shininess),
                                 lit->specular));
        factor = mul(factor, light);
    }
    return factor;
}

// Exact mode: piece p in sub-pieces of optical depth at most kMaxPartDepth, each by the
// closed forms (integrator.h). Returns true when the ray terminated early.
bool exactPieceEA(const EaModel& m, const PieceData& p, EaAccum& acc) {
    const double tmax = std::max(p.ca.tau, p.cb.tau);
    const double want = std::ceil(tmax * p.hp / kMaxPartDepth);
    const int n = static_cast<int>(std::clamp(want, 1.0, 1e7));
    // Sign of the lighting dot products on this piece (constant inside it).
    const glm::dvec3 gm = 0.5 * (p.gA + p.gB);
    const bool diffOn = m.lit && glm::dot(gm, m.lightDir) > 0.0;
    const bool specOn = m.lit && m.lit->specular > 0.0 && glm::dot(gm, m.hv) > 0.0;
    double* C = acc.C;
    for (int j = 0; j < n; ++j) {
        const double ua = static_cast<double>(j) / n, ub = static_cast<double>(j + 1) / n;
        const double hq = p.hp / n;
        const double ta = lerpU(p.ca.tau, p.cb.tau, ua), tb = lerpU(p.ca.tau, p.cb.tau, ub);
        const double r0 = ta * hq, r1 = (tb - ta) * hq;
        const double col[3][2] = {{lerpU(p.ca.r, p.cb.r, ua), lerpU(p.ca.r, p.cb.r, ub)},
                                  {lerpU(p.ca.g, p.cb.g, ua), lerpU(p.ca.g, p.cb.g, ub)},
                                  {lerpU(p.ca.b, p.cb.b, ua), lerpU(p.ca.b, p.cb.b, ub)}};
        if (!m.lit && !m.optics.depthCue) {
            // Fast path, c linear: by parts, ∫ r T = 1 − T(1) and
            // ∫ u r T = m0 − T(1), so C = c_a (1 − T(1)) + Δc (m0 − T(1)).
            const double alpha = -std::expm1(-(r0 + 0.5 * r1));
            const double a1 = m0MinusT1(r0, r1);
            for (int ch = 0; ch < 3; ++ch)
                C[ch] += acc.T * (col[ch][0] * alpha + (col[ch][1] - col[ch][0]) * a1);
            acc.T *= 1.0 - alpha;
            if (opaque(acc, m.epsilon)) return true;
            continue;
        }
        const Poly factor = subPieceFactor(m, p, ua, ub, diffOn, specOn);
        double mom[kMaxDeg + 3];
        moments(r0, r1, factor.deg + 2, mom);
        for (int ch = 0; ch < 3; ++ch) {
            const Poly w = mul(factor, linear(col[ch][0], col[ch][1]));
            double sum = 0.0;
            for (int k = 0; k <= w.deg; ++k)
                sum += w.c[static_cast<size_t>(k)] * (r0 * mom[k] + r1 * mom[k + 1]);
            C[ch] += acc.T * sum;
        }
        acc.T *= std::exp(-(r0 + 0.5 * r1));
        if (opaque(acc, m.epsilon)) return true;
    }
    return false;
}

// Quadrature mode: piece p of segment sg with the integrand evaluated pointwise,
// independent of the polynomial forms. Returns true when the ray terminated early.
bool quadraturePieceEA(const EaModel& m, const Segment& sg, const RayInfo& ray, const PieceData& p,
                       EaAccum& acc) {
    const TransferFunction& tf = m.tf;
    const VolumeLighting* lit = m.lit;
    const double x0 = p.xa, dx = p.xb - p.xa, hseg = sg.t1 - sg.t0;
    auto sAt = [&](double v) { return sg.s0 + (sg.s1 - sg.s0) * (x0 + dx * v / p.hp); };
    auto tauAt = [&](double v) { return tf.evaluate(sAt(v)).tau; };
    auto depthOf = [&](double v) {  // ∫₀^v τ, 3-point Gauss–Legendre (exact for linear τ)
        const double q = std::sqrt(0.6);
        return v *
               (5.0 * tauAt(0.5 * v * (1 - q)) + 8.0 * tauAt(0.5 * v) +
                5.0 * tauAt(0.5 * v * (1 + q))) /
               18.0;
    };
    auto f = [&](double v, double* out) {
        const double x = x0 + dx * v / p.hp;
        const TfSample c = tf.evaluate(sAt(v));
        double fac = 1.0;
        if (m.optics.depthCue)
            fac *= m.optics.depthCue->factor(ray.depth0 + ray.depthRate * (sg.t0 + hseg * x));
        if (lit) {
            const glm::dvec3 g = sg.g0 + (sg.g1 - sg.g0) * x;
            double l = lit->ambient + lit->diffuse * std::max(0.0, glm::dot(g, m.lightDir));
            if (lit->specular > 0.0)
                l += lit->specular * std::pow(std::max(0.0, glm::dot(g, m.hv)), lit->shininess);
            fac *= l;
        }
        const double w = fac * c.tau * std::exp(-depthOf(v));
        out[0] = w * c.r;
        out[1] = w * c.g;
        out[2] = w * c.b;
    };
    std::array<double, 3> I{};
    double err = 0.0;
    gk15<3>(f, 0.0, p.hp, m.quadratureTolerance, m.quadratureTolerance * 1e-3, 0, I, err);
    for (int ch = 0; ch < 3; ++ch) acc.C[ch] += acc.T * I[static_cast<size_t>(ch)];
    acc.errorBound += acc.T * err;
    acc.T *= std::exp(-depthOf(p.hp));
    return opaque(acc, m.epsilon);
}

}  // namespace

// Per segment its polynomial pieces (pieces()), each integrated exactly or by quadrature,
// until the transmittance falls below epsilon.
RayResult Integrator::integrateEA(std::span<const Segment> segs, const RayInfo& ray) const {
    const bool exact = opt_.mode == IntegrationMode::Exact;
    const VolumeLighting* lit = lighting_ ? &*optics_.lighting : nullptr;
    const glm::dvec3 hv = glm::length(lightDir_ - ray.dir) > 0.0
                              ? glm::normalize(lightDir_ - ray.dir)
                              : glm::dvec3(0.0);
    const EaModel model{.tf = tf_,
                        .optics = optics_,
                        .lit = lit,
                        .lightDir = lightDir_,
                        .hv = hv,
                        .shininess = shininess_,
                        .epsilon = opt_.epsilon,
                        .quadratureTolerance = opt_.quadratureTolerance};
    EaAccum acc;
    thread_local std::vector<double> xs;  // scratch, no allocation per ray
    bool terminated = false;
    for (const Segment& sg : segs) {
        const double h = sg.t1 - sg.t0;
        if (!(h > 0.0) || invisible(sg.s0, sg.s1)) continue;
        pieces(sg, ray, xs);
        for (size_t pi = 0; pi + 1 < xs.size() && !terminated; ++pi) {
            const PieceData p = makePiece(tf_, optics_, sg, ray, xs[pi], xs[pi + 1]);
            if (!(p.hp > 0.0)) continue;
            terminated =
                exact ? exactPieceEA(model, p, acc) : quadraturePieceEA(model, sg, ray, p, acc);
        }
        if (terminated) break;
    }
    RayResult res;
    res.r = acc.C[0];
    res.g = acc.C[1];
    res.b = acc.C[2];
    res.a = 1.0 - acc.T;
    res.terminated = terminated;
    res.errorBound = acc.errorBound;
    if (terminated) res.errorBound += acc.T * std::max(1.0, maxEmission_);
    return res;
}

RayResult Integrator::integrateEmission(std::span<const Segment> segs, const RayInfo& ray) const {
    RayResult res;
    thread_local std::vector<double> xs;  // scratch, no allocation per ray
    const bool exact = opt_.mode == IntegrationMode::Exact;
    for (const Segment& sg : segs) {
        const double h = sg.t1 - sg.t0;
        if (!(h > 0.0)) continue;
        pieces(sg, ray, xs);
        for (size_t pi = 0; pi + 1 < xs.size(); ++pi) {
            const PieceData p = makePiece(tf_, optics_, sg, ray, xs[pi], xs[pi + 1]);
            if (!(p.hp > 0.0)) continue;
            if (exact) {
                const double r0 = p.ca.tau * p.hp, r1 = (p.cb.tau - p.ca.tau) * p.hp;
                const Poly cue = linear(p.cueA, p.cueB);
                auto integ = [&](const Poly& w) {
                    double s = 0.0;
                    for (int k = 0; k <= w.deg; ++k)
                        s += w.c[static_cast<size_t>(k)] * (r0 / (k + 1) + r1 / (k + 2));
                    return s;
                };
                res.r += integ(mul(cue, linear(p.ca.r, p.cb.r)));
                res.g += integ(mul(cue, linear(p.ca.g, p.cb.g)));
                res.b += integ(mul(cue, linear(p.ca.b, p.cb.b)));
                res.a += integ(cue);
            } else {
                const double x0 = p.xa, dx = p.xb - p.xa;
                auto f = [&](double v, double* out) {
                    const double x = x0 + dx * v / p.hp;
                    const TfSample c = tf_.evaluate(sg.s0 + (sg.s1 - sg.s0) * x);
                    double fac = c.tau;
                    if (optics_.depthCue)
                        fac *=
                            optics_.depthCue->factor(ray.depth0 + ray.depthRate * (sg.t0 + h * x));
                    out[0] = fac * c.r;
                    out[1] = fac * c.g;
                    out[2] = fac * c.b;
                    out[3] = fac;
                };
                std::array<double, 4> I{};
                double err = 0.0;
                gk15<4>(f, 0.0, p.hp, opt_.quadratureTolerance, opt_.quadratureTolerance * 1e-3, 0,
                        I, err);
                res.r += I[0];
                res.g += I[1];
                res.b += I[2];
                res.a += I[3];
                res.errorBound += err;
            }
        }
    }
    return res;
}

RayResult Integrator::integrateAbsorption(std::span<const Segment> segs, const RayInfo& ray) const {
    RayResult res;
    thread_local std::vector<double> xs;  // scratch, no allocation per ray
    const bool exact = opt_.mode == IntegrationMode::Exact;
    const double stopDepth =
        opt_.epsilon > 0.0 ? -std::log(opt_.epsilon) : std::numeric_limits<double>::infinity();
    double depth = 0.0;
    for (const Segment& sg : segs) {
        const double h = sg.t1 - sg.t0;
        if (!(h > 0.0)) continue;
        pieces(sg, ray, xs);
        for (size_t pi = 0; pi + 1 < xs.size(); ++pi) {
            const PieceData p = makePiece(tf_, optics_, sg, ray, xs[pi], xs[pi + 1]);
            if (!(p.hp > 0.0)) continue;
            if (exact) {
                const double dc = p.cueB - p.cueA, dt = p.cb.tau - p.ca.tau;
                depth += p.hp *
                         (p.cueA * p.ca.tau + 0.5 * (p.cueA * dt + p.ca.tau * dc) + dc * dt / 3.0);
            } else {
                const double x0 = p.xa, dx = p.xb - p.xa;
                auto f = [&](double v, double* out) {
                    const double x = x0 + dx * v / p.hp;
                    double fac = tf_.evaluate(sg.s0 + (sg.s1 - sg.s0) * x).tau;
                    if (optics_.depthCue)
                        fac *=
                            optics_.depthCue->factor(ray.depth0 + ray.depthRate * (sg.t0 + h * x));
                    out[0] = fac;
                };
                std::array<double, 1> I{};
                double err = 0.0;
                gk15<1>(f, 0.0, p.hp, opt_.quadratureTolerance, opt_.quadratureTolerance * 1e-3, 0,
                        I, err);
                depth += I[0];
                res.errorBound += err;  // |d exp(−D)| <= |dD|
            }
            if (depth > stopDepth) {
                res.terminated = true;
                res.errorBound += std::exp(-depth);
                res.a = -std::expm1(-depth);
                return res;
            }
        }
    }
    res.a = -std::expm1(-depth);
    return res;
}

RayResult Integrator::integrateMip(std::span<const Segment> segs, const RayInfo& ray) const {
    RayResult res;
    thread_local std::vector<double> xs;  // scratch, no allocation per ray
    const bool exact = opt_.mode == IntegrationMode::Exact;
    double best[4] = {0, 0, 0, 0};
    const double u = optics_.mipUnitLength;
    for (const Segment& sg : segs) {
        const double h = sg.t1 - sg.t0;
        if (!(h > 0.0)) continue;
        pieces(sg, ray, xs);
        for (size_t pi = 0; pi + 1 < xs.size(); ++pi) {
            const PieceData p = makePiece(tf_, optics_, sg, ray, xs[pi], xs[pi + 1]);
            if (exact) {
                const double ca[3] = {p.ca.r, p.ca.g, p.ca.b}, cb[3] = {p.cb.r, p.cb.g, p.cb.b};
                for (int ch = 0; ch < 3; ++ch) {
                    // (ca + Δc x)(qa + Δq x): endpoints and the parabola's vertex.
                    const double dc = cb[ch] - ca[ch], dq = p.cueB - p.cueA;
                    double m = std::max(ca[ch] * p.cueA, cb[ch] * p.cueB);
                    if (dc * dq != 0.0) {
                        const double x = -(dc * p.cueA + ca[ch] * dq) / (2.0 * dc * dq);
                        if (x > 0.0 && x < 1.0)
                            m = std::max(m, (ca[ch] + dc * x) * (p.cueA + dq * x));
                    }
                    best[ch] = std::max(best[ch], m);
                }
                best[3] = std::max(best[3], -std::expm1(-std::max(p.ca.tau, p.cb.tau) * u));
            } else {
                const double x0 = p.xa, dx = p.xb - p.xa;
                auto val = [&](double v, int ch) {  // v in [0, 1] across the piece
                    const double x = x0 + dx * v;
                    const TfSample c = tf_.evaluate(sg.s0 + (sg.s1 - sg.s0) * x);
                    if (ch == 3) return -std::expm1(-c.tau * u);
                    double fac = 1.0;
                    if (optics_.depthCue)
                        fac =
                            optics_.depthCue->factor(ray.depth0 + ray.depthRate * (sg.t0 + h * x));
                    return fac * (ch == 0 ? c.r : ch == 1 ? c.g : c.b);
                };
                for (int ch = 0; ch < 4; ++ch) {
                    // Golden-section search (the product of two linear functions is unimodal).
                    const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
                    double a = 1e-13, b = 1.0 - 1e-13;
                    double c = b - gr * (b - a), d = a + gr * (b - a);
                    double fc = val(c, ch), fd = val(d, ch);
                    for (int it = 0; it < 80 && b - a > 1e-13; ++it) {
                        if (fc > fd) {
                            b = d;
                            d = c;
                            fd = fc;
                            c = b - gr * (b - a);
                            fc = val(c, ch);
                        } else {
                            a = c;
                            c = d;
                            fc = fd;
                            d = a + gr * (b - a);
                            fd = val(d, ch);
                        }
                    }
                    best[ch] = std::max({best[ch], fc, fd, val(1e-13, ch), val(1.0 - 1e-13, ch)});
                }
            }
        }
    }
    res.r = best[0];
    res.g = best[1];
    res.b = best[2];
    res.a = best[3];
    return res;
}

RayResult Integrator::integrateIso(std::span<const Segment> segs, const RayInfo& ray,
                                   const Tracer& tracer) const {
    RayResult res;
    const bool exact = opt_.mode == IntegrationMode::Exact;
    for (const Segment& sg : segs) {
        const double h = sg.t1 - sg.t0;
        if (!(h > 0.0) || sg.s0 == sg.s1) continue;
        double bestX = 2.0;
        size_t bestIso = 0;
        for (size_t i = 0; i < optics_.isovalues.size(); ++i) {
            const double v = optics_.isovalues[i].value;
            if ((sg.s0 - v) * (sg.s1 - v) > 0.0) continue;
            double x;
            if (exact) {
                x = (v - sg.s0) / (sg.s1 - sg.s0);
            } else {  // bisection on the sign of s(x) − v
                double a = 0.0, b = 1.0;
                const bool up = sg.s1 > sg.s0;
                for (int it = 0; it < 100; ++it) {
                    const double m = 0.5 * (a + b);
                    const double sm = sg.s0 + (sg.s1 - sg.s0) * m;
                    if ((sm < v) == up)
                        a = m;
                    else
                        b = m;
                }
                x = 0.5 * (a + b);
            }
            if (x < bestX) {
                bestX = x;
                bestIso = i;
            }
        }
        if (bestX > 1.0) continue;
        glm::dvec3 n = tracer.tetGradient(sg.tet);
        const double nl = glm::length(n);
        n = nl > 0.0 ? n / nl : glm::dvec3(0.0);
        if (glm::dot(n, ray.dir) > 0.0) n = -n;
        double shade = optics_.isoAmbient;
        for (const DirectionalLight& l : optics_.lights) {
            const double ll = glm::length(l.direction);
            if (ll > 0.0) shade += l.diffuse * std::max(0.0, glm::dot(n, l.direction / ll));
        }
        if (optics_.depthCue)
            shade *= optics_.depthCue->factor(ray.depth0 + ray.depthRate * (sg.t0 + h * bestX));
        const auto& col = optics_.isovalues[bestIso].color;
        res.r = col[0] * shade;
        res.g = col[1] * shade;
        res.b = col[2] * shade;
        res.a = 1.0;
        return res;
    }
    return res;
}

Rgba composite(const RayResult& r, const Rgba& bg) {
    const double k = 1.0 - std::clamp(r.a, 0.0, 1.0);
    return {
        static_cast<float>(r.r + k * double{bg[0]}), static_cast<float>(r.g + k * double{bg[1]}),
        static_cast<float>(r.b + k * double{bg[2]}), static_cast<float>(r.a + k * double{bg[3]})};
}

}  // namespace tetrast::reference
