#include "tetra/tables/preint.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"
#include "core/parallel.h"

namespace tetrast::tetra {

LengthAxis parseLengthAxis(std::string_view s) {
    if (s == "uniform") return LengthAxis::Uniform;
    if (s == "log") return LengthAxis::Log;
    if (s == "exp2") return LengthAxis::Exp2;
    throw InputError(fmt::format("unknown length axis '{}' (expected uniform, log or exp2)", s));
}

TableStorage parseTableStorage(std::string_view s) {
    if (s == "rgba8") return TableStorage::Rgba8;
    if (s == "hilo16") return TableStorage::Hilo16;
    if (s == "float") return TableStorage::Float;
    throw InputError(
        fmt::format("unknown table storage '{}' (expected rgba8, hilo16 or float)", s));
}

TableBuild parseTableBuild(std::string_view s) {
    if (s == "full") return TableBuild::Full;
    if (s == "incremental") return TableBuild::Incremental;
    throw InputError(fmt::format("unknown table build '{}' (expected full or incremental)", s));
}

// ---- layout -------------------------------------------------------------------------------

double TableLayout::sAt(int i, int n) const {
    if (n <= 1) return sMin;
    return sMin + (sMax - sMin) * (static_cast<double>(i) / static_cast<double>(n - 1));
}

double TableLayout::lengthAt(int k) const {
    const int n = nLength;
    if (n <= 1 || k <= 0) return 0.0;
    switch (axis) {
        case LengthAxis::Uniform:
            return lMax * (static_cast<double>(k) / static_cast<double>(n - 1));
        case LengthAxis::Log:
            // Δl = 2^−(n−2)·l_max; texel k ≥ 1 sits at 2^(k−1)·Δl = l_max·2^(k+1−n).
            return std::ldexp(lMax, k + 1 - n);
        case LengthAxis::Exp2: {
            const double top = -std::expm1(-lMax * std::log(2.0));  // 1 − 2^−l_max
            const double lp = top * (static_cast<double>(k) / static_cast<double>(n - 1));
            return -std::log2(1.0 - lp);
        }
    }
    TETRAST_UNREACHABLE();
}

double TableLayout::lengthIndex(double l) const {
    const int n = nLength;
    if (n <= 1 || !(l > 0.0)) return 0.0;
    double k = 0.0;
    switch (axis) {
        case LengthAxis::Uniform:
            k = l / lMax * (n - 1);
            break;
        case LengthAxis::Log: {
            const double dl = std::ldexp(lMax, 2 - n);
            const double r = l / dl;
            k = std::max(std::log2(r), 0.0) + std::min(r, 1.0);
            break;
        }
        case LengthAxis::Exp2: {
            const double top = -std::expm1(-lMax * std::log(2.0));
            const double lp = -std::expm1(-l * std::log(2.0));
            k = lp / top * (n - 1);
            break;
        }
    }
    return std::clamp(k, 0.0, static_cast<double>(n - 1));
}

double TableLayout::sCoord(double s, int n) const {
    const double u = sMax > sMin ? std::clamp((s - sMin) / (sMax - sMin), 0.0, 1.0) : 0.0;
    return (u * (n - 1) + 0.5) / n;
}

double TableLayout::lengthCoord(double l) const { return (lengthIndex(l) + 0.5) / nLength; }

// ---- the integrator -----------------------------------------------------------------------

namespace {

// QUADPACK's 7/15-point Gauss–Kronrod rule on [-1, 1] (nodes ±x_k and 0).
constexpr double kXk[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                           0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                           0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                           0.207784955007898467600689403773245, 0.0};
constexpr double kWk[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
// Gauss weights belong to the odd-indexed Kronrod nodes (1, 3, 5) and the centre.
constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                           0.381830050505118944950369775488975,
                           0.417959183673469387755102040816327};

struct Linear {  // v(t) = v0 + dv·(t − t0) on one piece
    double v0, dv;
};

// One piece [t0, t1] where colour and extinction are linear; D0 the optical depth at t0.
struct Piece {
    double t0, t1, d0;
    Linear c[3], tau;
    double depthAt(double t) const {
        const double x = t - t0;
        return d0 + tau.v0 * x + 0.5 * tau.dv * x * x;
    }
};

using Vec3 = std::array<double, 3>;

void evalColour(const Piece& p, double t, Vec3& out) {
    const double x = t - p.t0;
    const double w = (p.tau.v0 + p.tau.dv * x) * std::exp(-p.depthAt(t));
    for (int c = 0; c < 3; ++c) out[static_cast<size_t>(c)] = (p.c[c].v0 + p.c[c].dv * x) * w;
}

// Adaptive GK15 of the colour integrand over [a, b] to absolute tolerance tol.
void gk15(const Piece& p, double a, double b, double tol, int depth, Vec3& sum) {
    const double h = 0.5 * (b - a), m = 0.5 * (a + b);
    Vec3 k{}, g{}, f1, f2;
    evalColour(p, m, f1);
    for (int c = 0; c < 3; ++c) {
        k[static_cast<size_t>(c)] = kWk[7] * f1[static_cast<size_t>(c)];
        g[static_cast<size_t>(c)] = kWg[3] * f1[static_cast<size_t>(c)];
    }
    for (int i = 0; i < 7; ++i) {
        evalColour(p, m - h * kXk[i], f1);
        evalColour(p, m + h * kXk[i], f2);
        for (size_t c = 0; c < 3; ++c) {
            k[c] += kWk[i] * (f1[c] + f2[c]);
            if (i % 2 == 1) g[c] += kWg[i / 2] * (f1[c] + f2[c]);
        }
    }
    double err = 0.0;
    for (size_t c = 0; c < 3; ++c) err = std::max(err, std::abs((k[c] - g[c]) * h));
    if (err <= tol || depth >= 40) {
        for (size_t c = 0; c < 3; ++c) sum[c] += k[c] * h;
        return;
    }
    gk15(p, a, m, 0.5 * tol, depth + 1, sum);
    gk15(p, m, b, 0.5 * tol, depth + 1, sum);
}

// Splits the segment at the TF control points and returns colour (RGB) and optical depth.
std::array<double, 4> segmentIntegral(const TransferFunction& tf, double sf, double sb, double l,
                                      double tol) {
    if (!(l > 0.0)) return {0, 0, 0, 0};
    std::vector<double> cuts{0.0};
    if (sb != sf)
        for (const TfPoint& q : tf.points()) {
            const double t = l * (q.s - sf) / (sb - sf);
            if (t > 0.0 && t < l) cuts.push_back(t);
        }
    cuts.push_back(l);
    std::sort(cuts.begin(), cuts.end());
    auto sAt = [&](double t) { return sf + (sb - sf) * (t / l); };
    Vec3 colour{0, 0, 0};
    double depth = 0.0;
    for (size_t i = 0; i + 1 < cuts.size(); ++i) {
        const double t0 = cuts[i], t1 = cuts[i + 1];
        if (!(t1 > t0)) continue;
        // The TF is linear strictly inside the piece: sample at 1/4 and 3/4 (away from steps)
        // and extrapolate to the ends.
        const double ta = t0 + 0.25 * (t1 - t0), tb = t0 + 0.75 * (t1 - t0);
        const TfSample A = tf.evaluate(sAt(ta)), B = tf.evaluate(sAt(tb));
        auto line = [&](double va, double vb) {
            const double dv = (vb - va) / (tb - ta);
            return Linear{va - dv * (ta - t0), dv};
        };
        Piece p{
            t0, t1, depth, {line(A.r, B.r), line(A.g, B.g), line(A.b, B.b)}, line(A.tau, B.tau)};
        gk15(p, t0, t1, tol * (t1 - t0) / l, 0, colour);
        depth = p.depthAt(t1);
    }
    return {colour[0], colour[1], colour[2], depth};
}

size_t texelIndex(const TableLayout& L, int i, int j, int k) {
    return ((static_cast<size_t>(k) * static_cast<size_t>(L.nBack) + static_cast<size_t>(j)) *
                static_cast<size_t>(L.nFront) +
            static_cast<size_t>(i)) *
           4;
}

void validateLayout(const TableLayout& L, bool is3D) {
    auto bad = [](const std::string& m) { throw InputError("pre-integration table: " + m); };
    if (L.nFront < 2 || L.nBack < 2 || L.nFront > 4096 || L.nBack > 4096)
        bad(fmt::format("s axes need 2..4096 texels, got {}x{}", L.nFront, L.nBack));
    if (is3D && (L.nLength < 2 || L.nLength > 1024))
        bad(fmt::format("length axis needs 2..1024 texels, got {}", L.nLength));
    if (!(L.sMax > L.sMin) || !std::isfinite(L.sMin) || !std::isfinite(L.sMax))
        bad(fmt::format("scalar range [{}, {}] is empty or not finite", L.sMin, L.sMax));
    if (is3D && !(L.lMax > 0.0 && std::isfinite(L.lMax)))
        bad(fmt::format("maximum length {} must be positive and finite", L.lMax));
}

// Bilinear interpolation in the (s_front, s_back) plane of slice k.
std::array<double, 4> sampleSlice(const PreintTable& t, int k, double sf, double sb) {
    const TableLayout& L = t.layout;
    auto idx = [&](double s, int n) {
        return std::clamp((s - L.sMin) / (L.sMax - L.sMin), 0.0, 1.0) * (n - 1);
    };
    const double u = idx(sf, L.nFront), v = idx(sb, L.nBack);
    const int i0 = std::min(static_cast<int>(u), L.nFront - 2),
              j0 = std::min(static_cast<int>(v), L.nBack - 2);
    const double a = u - i0, b = v - j0;
    std::array<double, 4> r{};
    for (size_t c = 0; c < 4; ++c) {
        const double v00 = t.rgba[texelIndex(L, i0, j0, k) + c],
                     v10 = t.rgba[texelIndex(L, i0 + 1, j0, k) + c];
        const double v01 = t.rgba[texelIndex(L, i0, j0 + 1, k) + c],
                     v11 = t.rgba[texelIndex(L, i0 + 1, j0 + 1, k) + c];
        r[c] = (1 - b) * ((1 - a) * v00 + a * v10) + b * ((1 - a) * v01 + a * v11);
    }
    return r;
}

// Fixed-point storage divides channel c by scale[c]. Channels that already lie in [0, 1]
// keep scale 1; the integrator's tolerance may push a premultiplied colour a hair above its
// bound (e.g. 1 + 1.5e-11 where the opacity saturates), which is clamped, not rescaled.
void finishScale(PreintTable& t, bool colourOnlyAbove1, double tolerance) {
    std::array<double, 4> mx{0, 0, 0, 0};
    for (size_t i = 0; i < t.rgba.size(); i += 4)
        for (size_t c = 0; c < 4; ++c) mx[c] = std::max(mx[c], t.rgba[i + c]);
    const double slack = std::max(1e-9, 16.0 * tolerance);
    for (size_t c = 0; c < 4; ++c) {
        if (colourOnlyAbove1 && mx[c] <= 1.0 + slack) {
            t.scale[c] = 1.0;
            for (size_t i = c; i < t.rgba.size(); i += 4) t.rgba[i] = std::min(t.rgba[i], 1.0);
        } else {
            t.scale[c] = std::max(mx[c], 1e-300);
        }
    }
}

}  // namespace

std::array<double, 4> integrateSegment(const TransferFunction& tf, double sFront, double sBack,
                                       double length, double tolerance) {
    auto r = segmentIntegral(tf, sFront, sBack, length, tolerance);
    r[3] = -std::expm1(-r[3]);
    return r;
}

// ---- tables -------------------------------------------------------------------------------

std::array<double, 4> PreintTable::at(int i, int j, int k) const {
    const size_t o = texelIndex(layout, i, j, k);
    return {rgba[o], rgba[o + 1], rgba[o + 2], rgba[o + 3]};
}

std::array<double, 4> PreintTable::sample(double sf, double sb, double length) const {
    if (!is3D) return sampleSlice(*this, 0, sf, sb);
    const double w = layout.lengthIndex(length);
    const int k0 = std::min(static_cast<int>(w), layout.nLength - 2);
    const double g = w - k0;
    auto a = sampleSlice(*this, k0, sf, sb), b = sampleSlice(*this, k0 + 1, sf, sb);
    for (size_t c = 0; c < 4; ++c) a[c] = (1 - g) * a[c] + g * b[c];
    return a;
}

PreintTable buildTable3D(const TransferFunction& tf, OpticalModel model, const TableLayout& L,
                         const TableOptions& opt) {
    if (model != OpticalModel::EmissionAbsorption && model != OpticalModel::Absorption)
        throw InputError(
            fmt::format("a 3D pre-integration table is for emission_absorption or "
                        "absorption, not {}",
                        toString(model)));
    validateLayout(L, true);
    if (!(opt.tolerance > 0.0)) throw InputError("pre-integration tolerance must be > 0");
    if (opt.build == TableBuild::Incremental && L.axis != LengthAxis::Uniform)
        throw InputError(
            "incremental table build needs the uniform length axis (lut_scale=uniform)");
    PreintTable t;
    t.model = model;
    t.layout = L;
    t.is3D = true;
    t.tolerance = opt.tolerance;
    t.rgba.assign(static_cast<size_t>(L.nFront) * static_cast<size_t>(L.nBack) *
                      static_cast<size_t>(L.nLength) * 4,
                  0.0);
    // Internally alpha holds the optical depth D; converted to opacity at the end if asked.
    auto fullSlice = [&](int k) {
        const double l = L.lengthAt(k);
        parallelFor(static_cast<size_t>(L.nBack), 4, [&](size_t j0, size_t j1) {
            for (size_t j = j0; j < j1; ++j)
                for (int i = 0; i < L.nFront; ++i) {
                    auto v = segmentIntegral(tf, L.sAt(i, L.nFront),
                                             L.sAt(static_cast<int>(j), L.nBack), l, opt.tolerance);
                    std::copy(v.begin(), v.end(),
                              t.rgba.begin() +
                                  static_cast<ptrdiff_t>(texelIndex(L, i, static_cast<int>(j), k)));
                }
        });
    };
    if (opt.build == TableBuild::Full) {
        for (int k = 1; k < L.nLength; ++k) fullSlice(k);
    } else {
        fullSlice(1);
        for (int k = 2; k < L.nLength; ++k) {
            // Segment of length l_k = front part of length l_1 over back part of length l_(k−1);
            // the scalar at the split is s_f + (s_b − s_f)/k.
            parallelFor(static_cast<size_t>(L.nBack), 4, [&](size_t j0, size_t j1) {
                for (size_t j = j0; j < j1; ++j)
                    for (int i = 0; i < L.nFront; ++i) {
                        const double sf = L.sAt(i, L.nFront),
                                     sb = L.sAt(static_cast<int>(j), L.nBack);
                        const double sm = sf + (sb - sf) / k;
                        const auto f = sampleSlice(t, 1, sf, sm), b = sampleSlice(t, k - 1, sm, sb);
                        const double tf_ = std::exp(-f[3]);
                        const size_t o = texelIndex(L, i, static_cast<int>(j), k);
                        for (size_t c = 0; c < 3; ++c) t.rgba[o + c] = f[c] + tf_ * b[c];
                        t.rgba[o + 3] = f[3] + b[3];
                    }
            });
        }
    }
    for (size_t o = 0; o < t.rgba.size(); o += 4) {
        if (model == OpticalModel::Absorption) t.rgba[o] = t.rgba[o + 1] = t.rgba[o + 2] = 0.0;
        if (L.quantity == TableQuantity::Opacity) t.rgba[o + 3] = -std::expm1(-t.rgba[o + 3]);
    }
    finishScale(t, true, opt.tolerance);
    if (L.quantity == TableQuantity::Opacity) t.scale[3] = 1.0;
    return t;
}

PreintTable buildTable2D(const TransferFunction& tf, OpticalModel model, const TableLayout& L,
                         double mipUnitLength) {
    if (model != OpticalModel::Emission && model != OpticalModel::Mip)
        throw InputError(fmt::format("a 2D pre-integration table is for emission or mip, not {}",
                                     toString(model)));
    validateLayout(L, false);
    PreintTable t;
    t.model = model;
    t.layout = L;
    t.layout.nLength = 1;
    t.is3D = false;
    t.rgba.assign(static_cast<size_t>(L.nFront) * static_cast<size_t>(L.nBack) * 4, 0.0);
    const auto pts = tf.points();
    parallelFor(static_cast<size_t>(L.nBack), 8, [&](size_t j0, size_t j1) {
        for (size_t j = j0; j < j1; ++j)
            for (int i = 0; i < L.nFront; ++i) {
                const double sf = L.sAt(i, L.nFront), sb = L.sAt(static_cast<int>(j), L.nBack);
                const double lo = std::min(sf, sb), hi = std::max(sf, sb);
                std::array<double, 4> v{0, 0, 0, 0};
                if (model == OpticalModel::Mip) {
                    auto take = [&](double r, double g, double b, double tau) {
                        v[0] = std::max(v[0], r);
                        v[1] = std::max(v[1], g);
                        v[2] = std::max(v[2], b);
                        v[3] = std::max(v[3], -std::expm1(-tau * mipUnitLength));
                    };
                    for (double s : {lo, hi}) {
                        const TfSample e = tf.evaluate(s);
                        take(e.r, e.g, e.b, e.tau);
                    }
                    for (const TfPoint& p : pts)
                        if (p.s > lo && p.s < hi) take(p.r, p.g, p.b, p.tau);
                } else if (hi == lo) {
                    const TfSample e = tf.evaluate(lo);
                    v = {e.r * e.tau, e.g * e.tau, e.b * e.tau, e.tau};
                } else {
                    // Mean of c·tau and tau over [lo, hi]: on each piece both are linear, so
                    // Simpson's rule is exact for the quadratic product.
                    std::vector<double> cuts{lo};
                    for (const TfPoint& p : pts)
                        if (p.s > lo && p.s < hi) cuts.push_back(p.s);
                    cuts.push_back(hi);
                    for (size_t c = 0; c + 1 < cuts.size(); ++c) {
                        const double a = cuts[c], b = cuts[c + 1];
                        if (!(b > a)) continue;
                        const double qa = a + 0.25 * (b - a), qb = a + 0.75 * (b - a);
                        const TfSample A = tf.evaluate(qa), B = tf.evaluate(qb);
                        auto end = [&](double u) {  // linear extrapolation to u
                            const double w = (u - qa) / (qb - qa);
                            return TfSample{A.r + (B.r - A.r) * w, A.g + (B.g - A.g) * w,
                                            A.b + (B.b - A.b) * w, A.tau + (B.tau - A.tau) * w};
                        };
                        const TfSample e0 = end(a), em = end(0.5 * (a + b)), e1 = end(b);
                        const double h = (b - a) / 6.0;
                        v[0] += h * (e0.r * e0.tau + 4 * em.r * em.tau + e1.r * e1.tau);
                        v[1] += h * (e0.g * e0.tau + 4 * em.g * em.tau + e1.g * e1.tau);
                        v[2] += h * (e0.b * e0.tau + 4 * em.b * em.tau + e1.b * e1.tau);
                        v[3] += h * (e0.tau + 4 * em.tau + e1.tau);
                    }
                    for (double& x : v) x /= (hi - lo);
                }
                std::copy(v.begin(), v.end(),
                          t.rgba.begin() + static_cast<ptrdiff_t>(
                                               texelIndex(t.layout, i, static_cast<int>(j), 0)));
            }
    });
    finishScale(t, model == OpticalModel::Mip, 0.0);
    return t;
}

double maxTableDifference(const PreintTable& a, const PreintTable& b) {
    TETRAST_CHECK_EQ(a.rgba.size(), b.rgba.size());
    double m = 0.0;
    for (size_t i = 0; i < a.rgba.size(); ++i) m = std::max(m, std::abs(a.rgba[i] - b.rgba[i]));
    return m;
}

// ---- cache --------------------------------------------------------------------------------

namespace {
template <typename T>
void appendBytes(std::string& key, const T& v) {
    key.append(reinterpret_cast<const char*>(&v), sizeof(v));
}
}  // namespace

std::shared_ptr<const PreintTable> cachedTable(TableCache& cache, const TransferFunction& tf,
                                               const OpticalParams& optics, const TableLayout& L,
                                               const TableOptions& opt) {
    // The key is the exact bytes of every input (no hash collisions possible).
    std::string key;
    for (const TfPoint& p : tf.points()) {
        appendBytes(key, p.s);
        appendBytes(key, p.r);
        appendBytes(key, p.g);
        appendBytes(key, p.b);
        appendBytes(key, p.tau);
    }
    appendBytes(key, static_cast<int>(optics.model));
    appendBytes(key, optics.mipUnitLength);
    for (auto v :
         {L.nFront, L.nBack, L.nLength, static_cast<int>(L.axis), static_cast<int>(L.storage),
          static_cast<int>(L.quantity), static_cast<int>(opt.build)})
        appendBytes(key, v);
    for (double v : {L.sMin, L.sMax, L.lMax, opt.tolerance}) appendBytes(key, v);
    return cache.getOrBuild(key, [&] {
        const bool twoD =
            optics.model == OpticalModel::Emission || optics.model == OpticalModel::Mip;
        return twoD ? buildTable2D(tf, optics.model, L, optics.mipUnitLength)
                    : buildTable3D(tf, optics.model, L, opt);
    });
}

}  // namespace tetrast::tetra
