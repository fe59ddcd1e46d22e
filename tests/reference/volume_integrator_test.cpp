// The trilinear-volume reference: closed forms for slab volumes (D linear), an independent
// fine midpoint-rule integration for a cubic (trilinear) scalar, and early termination.
#include "reference/volume_integrator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "reference/tracer.h"
#include "tetra/slicing/volume.h"

namespace tetrast::reference {
namespace {

struct VolumeCase {
    tetra::slicing::Volume volume;
    tetra::slicing::Carrier carrier;
    TetMesh mesh;
};

VolumeCase volumeCase(uint32_t n, const std::function<double(const glm::dvec3&)>& f, int block) {
    VolumeCase c;
    c.volume = tetra::slicing::makeVolume({n, n, n}, {0, 0, 0}, {1, 1, 1}, f);
    c.carrier = tetra::slicing::makeCarrier(c.volume, block, 5, {});
    c.mesh = tetra::slicing::carrierMesh(c.carrier);
    return c;
}

RayResult traceOne(const VolumeCase& c, const TransferFunction& tf, const glm::dvec3& o,
                   const glm::dvec3& dir, const IntegratorOptions& opt = {}) {
    const Tracer tracer(c.mesh);
    const VolumeIntegrator vi(tf, {}, {c.volume.dims, c.volume.values}, c.mesh, c.carrier.index,
                              opt);
    std::vector<Segment> segs;
    TraceStats ts;
    tracer.trace(o, dir, 0, 100, segs, ts);
    EXPECT_EQ(ts.walkFailures, 0u);
    return vi.integrate(segs, o, dir);
}

TEST(VolumeIntegrator, SlabAcrossTheRayIsConstantAlongIt) {
    // D = x, ray along −z at x = 0.3: s = 0.3 over the length 1
    const VolumeCase c = volumeCase(
        5, [](const glm::dvec3& p) { return p.x; }, 1);
    const TransferFunction tf({{0.0, 0.2, 0.5, 0.8, 0.5}, {1.0, 0.8, 0.5, 0.2, 2.5}});
    const RayResult r = traceOne(c, tf, {0.3, 0.55, 3}, {0, 0, -1});
    const TfSample t = tf.evaluate(0.3);
    const double a = -std::expm1(-t.tau);
    EXPECT_NEAR(r.a, a, 1e-14);
    EXPECT_NEAR(r.r, t.r * a, 1e-12);
    EXPECT_NEAR(r.b, t.b * a, 1e-12);
    EXPECT_LT(r.errorBound, 1e-9);
}

TEST(VolumeIntegrator, SlabAlongTheRayWithConstantColourIsTheClosedForm) {
    // D = z, oblique ray; TF colour constant, tau linear in s: C = c·(1 − e^{−P}), P the exact
    // integral of the linear tau along the chord
    const VolumeCase c = volumeCase(
        4, [](const glm::dvec3& p) { return p.z; }, 1);
    const TransferFunction tf({{0.0, 0.6, 0.3, 0.1, 0.5}, {1.0, 0.6, 0.3, 0.1, 4.5}});
    const glm::dvec3 dir = glm::normalize(glm::dvec3(0.1, 0.05, -1));
    const glm::dvec3 o(0.4, 0.45, 3);
    const RayResult r = traceOne(c, tf, o, dir);
    // the chord from z = 1 to z = 0: length 1/|dir.z|, tau from 4.5 to 0.5 linearly
    const double L = 1.0 / std::abs(dir.z), P = L * (4.5 + 0.5) / 2;
    EXPECT_NEAR(r.a, -std::expm1(-P), 1e-13);
    EXPECT_NEAR(r.r, 0.6 * -std::expm1(-P), 1e-11);
    EXPECT_NEAR(r.g, 0.3 * -std::expm1(-P), 1e-11);
}

TEST(VolumeIntegrator, TrilinearCubicAgainstAFineMidpointRule) {
    // D = product-like field on a coarse grid, TF with a breakpoint inside the range; the
    // block-2 carrier makes tets span several voxels (the piece cuts at voxel planes matter)
    auto f = [](const glm::dvec3& p) { return std::sin(3 * p.x) * std::cos(2 * p.y) + p.z * p.x; };
    const VolumeCase c = volumeCase(5, f, 2);
    const TransferFunction tf(
        {{-0.5, 0.1, 0.2, 0.9, 0.2}, {0.3, 1.0, 0.4, 0.1, 3.0}, {1.2, 0.2, 0.9, 0.3, 1.0}});
    const glm::dvec3 dir = glm::normalize(glm::dvec3(0.3, -0.2, -1));
    const glm::dvec3 o(-0.5, 1.2, 3);  // enters at z = 1, leaves at z = 0
    const RayResult r = traceOne(c, tf, o, dir);
    // independent: the chord through the unit box, D sampled trilinearly, midpoint rule in
    // optical depth and emission with 2e5 steps (error O(h²) ≈ 1e-10 · |f''|)
    const TrilinearVolume tv{c.volume.dims, c.volume.values};
    const double t0 = (1 - 3) / dir.z, t1 = (0 - 3) / dir.z;  // z = 1 → z = 0
    const int n = 200000;
    const double h = (t1 - t0) / n;
    double T = 1, C[3] = {0, 0, 0};
    for (int i = 0; i < n; ++i) {
        const glm::dvec3 p = o + (t0 + (i + 0.5) * h) * dir;
        const TfSample s = tf.evaluate(tv.sample(p * 4.0));  // index space: 4 per unit
        const double a = -std::expm1(-s.tau * h);
        C[0] += T * s.r * a;
        C[1] += T * s.g * a;
        C[2] += T * s.b * a;
        T *= 1 - a;
    }
    EXPECT_NEAR(r.a, 1 - T, 1e-8);
    EXPECT_NEAR(r.r, C[0], 1e-8);
    EXPECT_NEAR(r.g, C[1], 1e-8);
    EXPECT_NEAR(r.b, C[2], 1e-8);
    EXPECT_LT(r.errorBound, 1e-8);
}

TEST(VolumeIntegrator, EarlyTerminationAddsItsBound) {
    const VolumeCase c = volumeCase(
        3, [](const glm::dvec3& p) { return p.x; }, 1);
    const TransferFunction tf({{0.0, 1, 1, 1, 40}, {1.0, 1, 1, 1, 40}});
    IntegratorOptions opt;
    opt.epsilon = 1e-3;
    const RayResult r = traceOne(c, tf, {0.5, 0.5, 3}, {0, 0, -1}, opt);
    EXPECT_TRUE(r.terminated);
    EXPECT_GT(r.a, 1 - 1e-3);
    EXPECT_LE(r.errorBound, 1.01e-3);
    EXPECT_NEAR(r.r, 1.0, 1.01e-3);
}

TEST(VolumeIntegrator, OtherModelsAreRejected) {
    const VolumeCase c = volumeCase(
        3, [](const glm::dvec3& p) { return p.x; }, 1);
    OpticalParams op;
    op.model = OpticalModel::Mip;
    EXPECT_THROW(
        VolumeIntegrator({}, op, {c.volume.dims, c.volume.values}, c.mesh, c.carrier.index),
        InputError);
}

}  // namespace
}  // namespace tetrast::reference
