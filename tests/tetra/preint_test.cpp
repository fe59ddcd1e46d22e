#include "tetra/tables/preint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"

namespace tetrast::tetra {
namespace {

TableLayout smallLayout(int n = 32, int nl = 8, LengthAxis axis = LengthAxis::Uniform) {
    TableLayout L;
    L.nFront = L.nBack = n;
    L.nLength = nl;
    L.sMin = 0.0;
    L.sMax = 1.0;
    L.lMax = 2.0;
    L.axis = axis;
    return L;
}

// Brute-force midpoint rule of the emission–absorption integral (independent of the
// builder's piecewise Gauss–Kronrod): RGB colour and opacity.
std::array<double, 4> midpoint(const TransferFunction& tf, double sf, double sb, double l,
                               int steps) {
    std::array<double, 4> r{0, 0, 0, 0};
    double depth = 0.0;
    const double h = l / steps;
    for (int i = 0; i < steps; ++i) {
        const double t = (i + 0.5) * h;
        const TfSample e = tf.evaluate(sf + (sb - sf) * t / l);
        // Transmittance to the midpoint: depth so far plus half this step.
        const double trans = std::exp(-(depth + 0.5 * e.tau * h));
        r[0] += e.r * e.tau * trans * h;
        r[1] += e.g * e.tau * trans * h;
        r[2] += e.b * e.tau * trans * h;
        depth += e.tau * h;
    }
    r[3] = 1.0 - std::exp(-depth);
    return r;
}

TEST(Preint, ConstantTransferFunctionMatchesClosedForm) {
    TransferFunction tf({{0.0, 0.8, 0.4, 0.2, 3.0}});
    PreintTable t = buildTable3D(tf, OpticalModel::EmissionAbsorption, smallLayout());
    for (int k = 0; k < 8; ++k)
        for (int i : {0, 5, 31})
            for (int j : {0, 17, 31}) {
                const double l = t.layout.lengthAt(k), a = 1.0 - std::exp(-3.0 * l);
                const auto v = t.at(i, j, k);
                EXPECT_NEAR(v[0], 0.8 * a, 1e-9);
                EXPECT_NEAR(v[1], 0.4 * a, 1e-9);
                EXPECT_NEAR(v[2], 0.2 * a, 1e-9);
                EXPECT_NEAR(v[3], a, 1e-12);
            }
}

TEST(Preint, LinearExtinctionConstantColourIsColourTimesOpacity) {
    // tau(s) = 4s, colour 1: C = 1 − exp(−l·(tau_f + tau_b)/2) exactly.
    TransferFunction tf({{0.0, 1, 1, 1, 0.0}, {1.0, 1, 1, 1, 4.0}});
    PreintTable t = buildTable3D(tf, OpticalModel::EmissionAbsorption, smallLayout());
    for (int k = 1; k < 8; ++k)
        for (int i = 0; i < 32; i += 7)
            for (int j = 0; j < 32; j += 5) {
                const double sf = t.layout.sAt(i, 32), sb = t.layout.sAt(j, 32),
                             l = t.layout.lengthAt(k);
                const double a = 1.0 - std::exp(-l * 2.0 * (sf + sb));
                const auto v = t.at(i, j, k);
                EXPECT_NEAR(v[3], a, 1e-12);
                EXPECT_NEAR(v[0], a, 1e-7) << "texel " << i << "," << j << "," << k;
            }
}

TEST(Preint, SegmentIntegralAgreesWithBruteForceMidpoint) {
    std::mt19937 rng(1234);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<TfPoint> pts;
    for (int i = 0; i < 6; ++i) pts.push_back({i / 5.0, u(rng), u(rng), u(rng), 6.0 * u(rng)});
    TransferFunction tf(pts);
    for (int trial = 0; trial < 20; ++trial) {
        const double sf = u(rng), sb = u(rng), l = 2.0 * u(rng);
        const auto exact = integrateSegment(tf, sf, sb, l, 1e-10);
        const auto ref = midpoint(tf, sf, sb, l, 200000);
        for (size_t c = 0; c < 4; ++c)
            EXPECT_NEAR(exact[c], ref[c], 2e-7) << "trial " << trial << " c " << c;
    }
}

TEST(Preint, StepTransferFunctionIsIntegratedPiecewise) {
    // A step in tau at s = 0.5 (duplicated control point): half the segment absorbs.
    TransferFunction tf(
        {{0.0, 1, 0, 0, 0.0}, {0.5, 1, 0, 0, 0.0}, {0.5, 1, 0, 0, 2.0}, {1.0, 1, 0, 0, 2.0}});
    const auto v = integrateSegment(tf, 0.0, 1.0, 1.0);
    EXPECT_NEAR(v[3], 1.0 - std::exp(-1.0), 1e-12);
    EXPECT_NEAR(v[0], 1.0 - std::exp(-1.0), 1e-9);
}

TEST(Preint, IncrementalBuildErrorIsMeasurableAndShrinksWithResolution) {
    std::vector<TfPoint> pts = {
        {0.0, 0, 0, 1, 0.0}, {0.3, 1, 0, 0, 8.0}, {0.5, 0, 1, 0, 0.5}, {1.0, 1, 1, 0, 4.0}};
    TransferFunction tf(pts);
    double prev = 1.0;
    for (int n : {32, 64}) {
        TableLayout L = smallLayout(n, 16);
        PreintTable full = buildTable3D(tf, OpticalModel::EmissionAbsorption, L);
        PreintTable inc =
            buildTable3D(tf, OpticalModel::EmissionAbsorption, L, {TableBuild::Incremental, 1e-7});
        const double d = maxTableDifference(full, inc);
        EXPECT_GT(d, 1e-5) << "the incremental build must show its interpolation error";
        EXPECT_LT(d, 0.1);
        EXPECT_LT(d, prev) << "finer s axes must reduce the incremental error";
        prev = d;
    }
    TableLayout logL = smallLayout(16, 8, LengthAxis::Log);
    EXPECT_THROW(
        buildTable3D(tf, OpticalModel::EmissionAbsorption, logL, {TableBuild::Incremental, 1e-7}),
        InputError);
}

TEST(Preint, LogAxisFollowsKrausEquationOne) {
    TableLayout L = smallLayout(16, 16, LengthAxis::Log);
    L.lMax = 3.0;
    const double dl = std::ldexp(3.0, -(16 - 2));
    EXPECT_EQ(L.lengthAt(0), 0.0);
    EXPECT_DOUBLE_EQ(L.lengthAt(1), dl);
    EXPECT_DOUBLE_EQ(L.lengthAt(2), 2 * dl);
    EXPECT_DOUBLE_EQ(L.lengthAt(3), 4 * dl);
    EXPECT_DOUBLE_EQ(L.lengthAt(15), 3.0);
    for (int k = 0; k < 16; ++k) EXPECT_NEAR(L.lengthCoord(L.lengthAt(k)), (k + 0.5) / 16, 1e-12);
    // Eq. 1 at an arbitrary length: r(l) = (max(log2(l/Δl), 0) + min(l/Δl, 1))/n + 1/(2n).
    for (double l : {0.3 * dl, dl, 3.7 * dl, 0.9}) {
        const double r = (std::max(std::log2(l / dl), 0.0) + std::min(l / dl, 1.0)) / 16 + 1.0 / 32;
        EXPECT_NEAR(L.lengthCoord(l), r, 1e-12) << l;
    }
}

TEST(Preint, Exp2AxisIsUniformInOneMinusTwoToMinusL) {
    TableLayout L = smallLayout(16, 9, LengthAxis::Exp2);
    L.lMax = 4.0;
    const double top = 1.0 - std::pow(2.0, -4.0);
    for (int k = 0; k < 9; ++k) {
        const double l = L.lengthAt(k);
        EXPECT_NEAR(1.0 - std::pow(2.0, -l), top * k / 8.0, 1e-12);
        EXPECT_NEAR(L.lengthIndex(l), k, 1e-9);
    }
    EXPECT_NEAR(L.lengthAt(8), 4.0, 1e-12);
}

TEST(Preint, OpticalDensityStorageKeepsTheDepth) {
    TransferFunction tf({{0.0, 1, 1, 1, 5.0}});
    TableLayout L = smallLayout(8, 8);
    L.quantity = TableQuantity::OpticalDensity;
    PreintTable t = buildTable3D(tf, OpticalModel::EmissionAbsorption, L);
    EXPECT_NEAR(t.at(3, 3, 7)[3], 5.0 * 2.0, 1e-12);
    EXPECT_NEAR(t.scale[3], 10.0, 1e-12);  // fixed-point storage divides by the maximum depth
}

TEST(Preint, EmissionTableHoldsTheMeanOfColourTimesExtinction) {
    TransferFunction tf(
        {{0.0, 1.0, 0.5, 0.0, 0.0}, {0.4, 0.0, 0.5, 1.0, 2.0}, {1.0, 1.0, 0.5, 0.0, 1.0}});
    TableLayout L = smallLayout(11, 11);
    PreintTable t = buildTable2D(tf, OpticalModel::Emission, L);
    for (int i = 0; i < 11; i += 3)
        for (int j = 0; j < 11; j += 2) {
            const double sf = L.sAt(i, 11), sb = L.sAt(j, 11);
            // Brute-force mean over the interval.
            std::array<double, 4> m{0, 0, 0, 0};
            const int n = 100000;
            for (int q = 0; q < n; ++q) {
                const double s = sf + (sb - sf) * (q + 0.5) / n;
                const TfSample e = tf.evaluate(s);
                m[0] += e.r * e.tau / n;
                m[1] += e.g * e.tau / n;
                m[2] += e.b * e.tau / n;
                m[3] += e.tau / n;
            }
            const auto v = t.at(i, j);
            for (size_t c = 0; c < 4; ++c)
                EXPECT_NEAR(v[c], m[c], 1e-8) << i << "," << j << " c" << c;
        }
}

TEST(Preint, MipTableTakesTheMaximumInsideTheInterval) {
    TransferFunction tf({{0.0, 0.1, 0, 0, 0.0}, {0.5, 0.9, 0.2, 0, 3.0}, {1.0, 0.2, 0.4, 0, 0.0}});
    TableLayout L = smallLayout(11, 11);
    PreintTable t = buildTable2D(tf, OpticalModel::Mip, L, 0.5);
    const auto v = t.at(2, 8);  // [0.2, 0.8] contains the peak at 0.5
    EXPECT_DOUBLE_EQ(v[0], 0.9);
    EXPECT_DOUBLE_EQ(v[1], tf.evaluate(0.8).g);
    EXPECT_NEAR(v[3], 1.0 - std::exp(-1.5), 1e-15);
    const auto w = t.at(1, 3);  // [0.1, 0.3]: maximum at the upper end
    EXPECT_NEAR(w[0], tf.evaluate(0.3).r, 1e-15);
}

TEST(Preint, TablesAreCachedByTheirInputs) {
    TransferFunction a({{0.0, 1, 0, 0, 1.0}, {1.0, 0, 1, 0, 2.0}});
    TransferFunction b({{0.0, 1, 0, 0, 1.0}, {1.0, 0, 1, 0, 2.5}});
    OpticalParams optics;
    TableLayout L = smallLayout(8, 4);
    TableCache cache(2);
    auto t1 = cachedTable(cache, a, optics, L);
    auto t2 = cachedTable(cache, a, optics, L);
    auto t3 = cachedTable(cache, b, optics, L);
    EXPECT_EQ(t1.get(), t2.get());
    EXPECT_NE(t1.get(), t3.get());
    EXPECT_EQ(cache.size(), 2u);
    L.axis = LengthAxis::Log;
    EXPECT_NE(cachedTable(cache, a, optics, L).get(), t1.get());
    // Bounded: the third table evicted the least recently used one (a's uniform table, last
    // used before b's was built).
    EXPECT_EQ(cache.size(), 2u);
    const CacheCounters c = cache.counters();
    EXPECT_EQ(c.hits, 1u);
    EXPECT_EQ(c.misses, 3u);
    EXPECT_EQ(c.evictions, 1u);
    L.axis = LengthAxis::Uniform;
    EXPECT_EQ(cachedTable(cache, b, optics, L).get(), t3.get());                 // still held
    EXPECT_NE(cachedTable(cache, a, optics, L).get(), t1.get());                 // rebuilt
    EXPECT_EQ(maxTableDifference(*cachedTable(cache, a, optics, L), *t1), 0.0);  // same values
}

TEST(Preint, BadLayoutsAreInputErrors) {
    TransferFunction tf({{0.0, 1, 1, 1, 1.0}});
    TableLayout L = smallLayout();
    L.sMax = L.sMin;
    EXPECT_THROW(buildTable3D(tf, OpticalModel::EmissionAbsorption, L), InputError);
    L = smallLayout();
    L.nLength = 1;
    EXPECT_THROW(buildTable3D(tf, OpticalModel::EmissionAbsorption, L), InputError);
    EXPECT_THROW(buildTable3D(tf, OpticalModel::Mip, smallLayout()), InputError);
    EXPECT_THROW(buildTable2D(tf, OpticalModel::EmissionAbsorption, smallLayout()), InputError);
    EXPECT_THROW(parseLengthAxis("logarithmic"), InputError);
}

}  // namespace
}  // namespace tetrast::tetra
