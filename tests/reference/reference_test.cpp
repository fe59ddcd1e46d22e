// Tests of the Embree reference renderer: closed forms, exact vs quadrature vs
// brute force, non-convex re-entry, rays through vertices and edges, near plane inside the
// mesh, thread-count independence, input errors.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/geometric.hpp>
#include <numbers>
#include <random>

#include "core/error.h"
#include "core/parallel.h"
#include "reference/renderer.h"
#include "tetra/mesh/fields.h"
#include "tetra/mesh/structured.h"

namespace tetrast::reference {
namespace {

TetMesh unitCube(uint32_t n, const glm::dvec3& lo = {0, 0, 0}, const glm::dvec3& hi = {1, 1, 1}) {
    TetMesh m = tetra::makeGrid({n, n, n}, lo, hi, 5);
    tetra::AnalyticField f;
    f.kind = tetra::AnalyticField::Kind::Linear;
    f.gradient = {1, 0, 0};
    f.offset = 0;
    tetra::applyField(m, f);
    return m;
}

Camera orthoDown(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up,
                 double height, int w, int h) {
    Camera c;
    c.projection = Projection::Orthographic;
    c.eye = eye;
    c.target = target;
    c.up = up;
    c.orthoHeight = height;
    c.width = w;
    c.height = h;
    c.zNear = 0.01;
    c.zFar = 100;
    return c;
}

RayResult pixel(const Renderer& r, const Camera& cam, double px, double py,
                std::vector<Segment>* segsOut = nullptr) {
    std::vector<Segment> segs;
    TraceStats st;
    const RayResult res = r.traceRay(cam.ray(px, py), cam, segs, st);
    EXPECT_EQ(st.walkFailures, 0u);
    if (segsOut) *segsOut = segs;
    return res;
}

double totalLength(const std::vector<Segment>& s) {
    double l = 0;
    for (const auto& g : s) l += g.t1 - g.t0;
    return l;
}

TEST(Predicates, OrientExactAndTieRule) {
    EXPECT_EQ(detail::orientSignExact(1, 0, 0, 1), 1);
    EXPECT_EQ(detail::orientSignExact(0, 1, 1, 0), -1);
    EXPECT_EQ(detail::orientSignExact(2, 4, 1, 2), 0);
    // Products that round to the same double but differ exactly.
    const double a = 1.0 + std::ldexp(1.0, -30), b = 1.0 - std::ldexp(1.0, -30);
    EXPECT_EQ(detail::orientSignExact(a, 1.0, 1.0, b), -1);  // a·b − 1 = −2^-60
    EXPECT_EQ(detail::orientSignExact(1.0, b, a, 1.0), 1);
    // Antisymmetry and the symbolic tie rule on exactly collinear points.
    std::mt19937_64 rng(7);
    std::uniform_int_distribution<int> d(-4, 4);
    for (int i = 0; i < 2000; ++i) {
        const double ax = d(rng) * 0.25, ay = d(rng) * 0.25, bx = d(rng) * 0.25, by = d(rng) * 0.25;
        const int s = detail::edgeSign(ax, ay, bx, by);
        EXPECT_EQ(s, -detail::edgeSign(bx, by, ax, ay));
        if (ax != bx || ay != by) {
            EXPECT_NE(s, 0);
        } else {
            EXPECT_EQ(s, 0);
        }
        const double exact = ax * by - ay * bx;  // exact for these small dyadics
        if (exact != 0) {
            EXPECT_EQ(s, exact > 0 ? 1 : -1);
        }
    }
}

// Unit cube, split 5, s = x, looking down −z; tau linear in s, constant colour:
// pixel = c·(1 − exp(−tau(x)·1)).
TEST(ClosedForm, CubeDownZ) {
    const TetMesh mesh = unitCube(5);
    const double tau0 = 0.5, tau1 = 3.0;
    const TransferFunction tf({{0.0, 0.8, 0.4, 0.2, tau0}, {1.0, 0.8, 0.4, 0.2, tau1}});
    OpticalParams op;
    RenderOptions ro;
    ro.integrator.epsilon = 0;
    Renderer r(mesh, tf, op, ro);
    const Camera cam = orthoDown({0.5, 0.5, 3}, {0.5, 0.5, 0}, {0, 1, 0}, 1.0, 16, 16);
    for (int j = 0; j < 16; ++j)
        for (int i = 0; i < 16; ++i) {
            std::vector<Segment> segs;
            const RayResult res = pixel(r, cam, i + 0.5, j + 0.5, &segs);
            const double x = (i + 0.5) / 16.0;
            const double a = 1.0 - std::exp(-(tau0 + (tau1 - tau0) * x));
            EXPECT_NEAR(totalLength(segs), 1.0, 1e-12);
            EXPECT_NEAR(res.a, a, 1e-9) << i << "," << j;
            EXPECT_NEAR(res.r, 0.8 * a, 1e-9);
            EXPECT_NEAR(res.g, 0.4 * a, 1e-9);
            EXPECT_NEAR(res.b, 0.2 * a, 1e-9);
        }
    // The float image carries the same values.
    const RenderOutput out = r.render(cam, {0, 0, 0, 0});
    EXPECT_EQ(out.stats.walkFailures, 0u);
    for (int i = 0; i < 16; ++i) {
        const double x = (i + 0.5) / 16.0;
        EXPECT_NEAR(out.image.at(i, 5)[3], 1.0 - std::exp(-(tau0 + (tau1 - tau0) * x)), 1e-7);
    }
}

// A TF that is zero below s = 0.4 (those segments are skipped) and a ramp above it.
TEST(ClosedForm, CubeDownZWithInvisibleRange) {
    const TetMesh mesh = unitCube(6);
    const TransferFunction tf({{0.0, 0, 0, 0, 0}, {0.4, 0, 0, 0, 0}, {1.0, 1.0, 0.5, 0.25, 3.0}});
    RenderOptions ro;
    ro.integrator.epsilon = 0;
    for (IntegrationMode mode : {IntegrationMode::Exact, IntegrationMode::Quadrature}) {
        ro.integrator.mode = mode;
        Renderer r(mesh, tf, {}, ro);
        const Camera cam = orthoDown({0.5, 0.5, 3}, {0.5, 0.5, 0}, {0, 1, 0}, 1.0, 20, 20);
        for (int i = 0; i < 20; ++i) {
            const double x = (i + 0.5) / 20.0, w = std::max(0.0, (x - 0.4) / 0.6);
            const double a = 1.0 - std::exp(-3.0 * w);
            const RayResult res = pixel(r, cam, i + 0.5, 9.5);
            EXPECT_NEAR(res.a, a, 1e-9) << i;
            EXPECT_NEAR(res.r, w * a, 1e-9) << i;
            EXPECT_NEAR(res.b, 0.25 * w * a, 1e-9) << i;
        }
    }
}

// Down −x along the gradient: alpha = 1 − exp(−∫₀¹ tau(s) ds); looking down +x with colour
// c(s) = s the colour has the erf closed form (Williams & Max).
TEST(ClosedForm, CubeAlongGradient) {
    const TetMesh mesh = unitCube(4);
    const double tau0 = 0.5, tau1 = 2.5;
    const TransferFunction tf({{0.0, 0.0, 0.0, 1.0, tau0}, {1.0, 1.0, 1.0, 1.0, tau1}});
    RenderOptions ro;
    ro.integrator.epsilon = 0;
    Renderer r(mesh, tf, {}, ro);
    const double alpha = 1.0 - std::exp(-0.5 * (tau0 + tau1));
    // ∫₀¹ t·τ(t)·e^{−D(t)} dt with D = a t + b t², a = tau0, b = (tau1 − tau0)/2, by parts:
    // = −T(1) + ∫₀¹ e^{−D} dt, and ∫₀¹ e^{−(a t + b t²)} dt in erf form.
    const double a = tau0, b = 0.5 * (tau1 - tau0);
    const double sb = std::sqrt(b);
    const double m0 = std::exp(a * a / (4 * b)) * std::sqrt(std::numbers::pi) / (2 * sb) *
                      (std::erf(sb * (1 + a / (2 * b))) - std::erf(a / (2 * sb)));
    const double colourPlusX = -(1.0 - alpha) + m0;
    const Camera down = orthoDown({3, 0.5, 0.5}, {0, 0.5, 0.5}, {0, 0, 1}, 0.9, 9, 9);
    const Camera up = orthoDown({-3, 0.5, 0.5}, {0, 0.5, 0.5}, {0, 0, 1}, 0.9, 9, 9);
    for (int j = 0; j < 9; ++j)
        for (int i = 0; i < 9; ++i) {
            const RayResult rd = pixel(r, down, i + 0.5, j + 0.5);
            EXPECT_NEAR(rd.a, alpha, 1e-9);
            EXPECT_NEAR(rd.b, alpha, 1e-9);
            const RayResult ru = pixel(r, up, i + 0.5, j + 0.5);
            EXPECT_NEAR(ru.a, alpha, 1e-9);
            EXPECT_NEAR(ru.r, colourPlusX, 1e-9);
            EXPECT_NEAR(ru.b, alpha, 1e-9);
        }
}

// ---- a single tet with random scalars: exact vs quadrature vs brute force ----------------

struct BruteTet {
    glm::dvec3 p[4];
    double s[4];
    glm::dvec3 grad;
};

// Line/tet clip by the four face planes; s along the line.
bool clipTet(const BruteTet& t, const glm::dvec3& o, const glm::dvec3& d, double& t0, double& t1) {
    t0 = -1e30;
    t1 = 1e30;
    const int faces[4][4] = {{1, 2, 3, 0}, {0, 3, 2, 1}, {0, 1, 3, 2}, {0, 2, 1, 3}};
    for (const auto& f : faces) {
        glm::dvec3 n = glm::cross(t.p[f[1]] - t.p[f[0]], t.p[f[2]] - t.p[f[0]]);
        if (glm::dot(n, t.p[f[3]] - t.p[f[0]]) > 0) n = -n;  // outward
        const double num = glm::dot(n, t.p[f[0]] - o), den = glm::dot(n, d);
        if (den == 0) {
            if (num < 0) return false;
            continue;
        }
        const double tt = num / den;
        if (den > 0)
            t1 = std::min(t1, tt);
        else
            t0 = std::max(t0, tt);
    }
    return t1 > t0;
}

RayResult bruteForce(const BruteTet& tet, const TransferFunction& tf, const OpticalParams& op,
                     const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& eye,
                     const glm::dvec3& f) {
    RayResult r;
    double t0, t1;
    if (!clipTet(tet, o, d, t0, t1)) return r;
    auto sAt = [&](double t) { return tet.s[0] + glm::dot(tet.grad, o + t * d - tet.p[0]); };
    auto cue = [&](double t) {
        return op.depthCue ? op.depthCue->factor(glm::dot(o + t * d - eye, f)) : 1.0;
    };
    // 10^6 midpoint steps in all, the range cut where s crosses a TF control point (the TF
    // may jump there; a step across a jump would cost O(dt)).
    std::vector<double> cuts{t0, t1};
    const double sa = sAt(t0), sb = sAt(t1);
    for (const TfPoint& q : tf.points()) {
        const double w = (q.s - sa) / (sb - sa);
        if (w > 0 && w < 1) cuts.push_back(t0 + (t1 - t0) * w);
    }
    std::sort(cuts.begin(), cuts.end());
    const int total = 1000000;
    double T = 1, C[3] = {0, 0, 0}, em[4] = {0, 0, 0, 0}, mx[4] = {0, 0, 0, 0}, D = 0;
    glm::dvec3 G = glm::normalize(tet.grad);
    for (size_t piece = 0; piece + 1 < cuts.size(); ++piece) {
        const double ta = cuts[piece], tb = cuts[piece + 1];
        const int n = std::max(1, static_cast<int>(total * (tb - ta) / (t1 - t0)));
        const double dt = (tb - ta) / n;
        for (int k = 0; k < n; ++k) {
            const double t = ta + (k + 0.5) * dt;
            const TfSample c = tf.evaluate(sAt(t));
            double light = 1;
            if (op.lighting) {
                const auto& l = *op.lighting;
                const glm::dvec3 L = glm::normalize(l.lightDir), H = glm::normalize(L - d);
                light = l.ambient + l.diffuse * std::max(0.0, glm::dot(G, L)) +
                        l.specular * std::pow(std::max(0.0, glm::dot(G, H)), l.shininess);
            }
            const double w = cue(t) * light;
            const double att = std::exp(-c.tau * dt);
            // Exact for piecewise-constant samples: emission over the step is w·c·(1 − att).
            C[0] += T * w * c.r * (1 - att);
            C[1] += T * w * c.g * (1 - att);
            C[2] += T * w * c.b * (1 - att);
            T *= att;
            em[0] += cue(t) * c.r * c.tau * dt;
            em[1] += cue(t) * c.g * c.tau * dt;
            em[2] += cue(t) * c.b * c.tau * dt;
            em[3] += cue(t) * c.tau * dt;
            D += cue(t) * c.tau * dt;
        }
        for (int k = 0; k <= n; ++k) {  // mip: samples including both ends, from inside
            const double t =
                ta + (tb - ta) * std::clamp(static_cast<double>(k) / n, 1e-12, 1 - 1e-12);
            const TfSample c = tf.evaluate(sAt(t));
            mx[0] = std::max(mx[0], cue(t) * c.r);
            mx[1] = std::max(mx[1], cue(t) * c.g);
            mx[2] = std::max(mx[2], cue(t) * c.b);
            mx[3] = std::max(mx[3], 1 - std::exp(-c.tau * op.mipUnitLength));
        }
    }
    const int n = total;
    const double dt = (t1 - t0) / n;
    switch (op.model) {
        case OpticalModel::EmissionAbsorption:
            r = {C[0], C[1], C[2], 1 - T, 0, false};
            break;
        case OpticalModel::Emission:
            r = {em[0], em[1], em[2], em[3], 0, false};
            break;
        case OpticalModel::Absorption:
            r = {0, 0, 0, 1 - std::exp(-D), 0, false};
            break;
        case OpticalModel::Mip:
            r = {mx[0], mx[1], mx[2], mx[3], 0, false};
            break;
        case OpticalModel::Isosurface: {
            for (int k = 0; k < n; ++k) {
                const double ta = t0 + k * dt, tb = ta + dt;
                bool hit = false;
                for (const auto& iv : op.isovalues) {
                    if ((sAt(ta) - iv.value) * (sAt(tb) - iv.value) > 0) continue;
                    glm::dvec3 nn = G;
                    if (glm::dot(nn, d) > 0) nn = -nn;
                    double sh = op.isoAmbient;
                    for (const auto& l : op.lights)
                        sh += l.diffuse * std::max(0.0, glm::dot(nn, glm::normalize(l.direction)));
                    sh *= cue(0.5 * (ta + tb));
                    r = {iv.color[0] * sh, iv.color[1] * sh, iv.color[2] * sh, 1, 0, false};
                    hit = true;
                    break;
                }
                if (hit) break;
            }
            break;
        }
    }
    return r;
}

TEST(SingleTet, ExactQuadratureBruteForceAgree) {
    std::mt19937_64 rng(20021);  // seed printed by the name of the test
    std::uniform_real_distribution<double> u(0.0, 1.0);
    TetMesh mesh;
    mesh.addVertex({0.1, 0.0, 0.05});
    mesh.addVertex({1.0, 0.15, 0.0});
    mesh.addVertex({0.3, 1.0, 0.1});
    mesh.addVertex({0.4, 0.35, 1.0});
    mesh.tets.push_back({0, 1, 2, 3});
    if (mesh.signedVolume(0) < 0) std::swap(mesh.tets[0][1], mesh.tets[0][2]);
    std::vector<double> sv(4);
    for (double& v : sv) v = u(rng);
    mesh.setField("s", sv);
    BruteTet bt;
    for (int i = 0; i < 4; ++i) {
        bt.p[i] = mesh.position(mesh.tets[0][static_cast<size_t>(i)]);
        bt.s[i] = mesh.scalar()[mesh.tets[0][static_cast<size_t>(i)]];
    }
    // TF with several control points inside the scalar range and a step.
    const TransferFunction tf({{0.1, 0.2, 0.9, 0.1, 0.3},
                               {0.35, 1.0, 0.5, 0.0, 4.0},
                               {0.5, 0.1, 0.2, 0.9, 1.0},
                               {0.5, 0.6, 0.6, 0.2, 2.5},
                               {0.8, 0.0, 1.0, 0.5, 6.0}});
    const Camera cam = [] {
        Camera c;
        c.projection = Projection::Perspective;
        c.eye = {2.2, 1.7, 2.9};
        c.target = {0.4, 0.4, 0.3};
        c.fovYDeg = 25;
        c.width = c.height = 5;
        return c;
    }();
    std::vector<OpticalParams> models;
    for (OpticalModel m : {OpticalModel::EmissionAbsorption, OpticalModel::Emission,
                           OpticalModel::Absorption, OpticalModel::Mip, OpticalModel::Isosurface}) {
        OpticalParams p;
        p.model = m;
        p.mipUnitLength = 0.7;
        p.isovalues = {{0.45, {1.0, 0.5, 0.25}}, {0.6, {0.2, 0.9, 0.4}}};
        p.lights = {{{0.3, 0.5, 1.0}, 0.7}};
        models.push_back(p);
        p.depthCue = DepthCue{3.0, 4.0, 0.2};
        models.push_back(p);
    }
    {
        OpticalParams p;
        p.lighting = VolumeLighting{0.3, 0.6, 0.4, 8.0, {0.2, 0.9, 0.4}};
        models.push_back(p);
        p.depthCue = DepthCue{3.0, 4.0, 0.2};
        models.push_back(p);
    }
    // Gradient of the single tet.
    {
        const glm::dvec3 e1 = bt.p[1] - bt.p[0], e2 = bt.p[2] - bt.p[0], e3 = bt.p[3] - bt.p[0];
        bt.grad =
            ((bt.s[1] - bt.s[0]) * glm::cross(e2, e3) + (bt.s[2] - bt.s[0]) * glm::cross(e3, e1) +
             (bt.s[3] - bt.s[0]) * glm::cross(e1, e2)) /
            glm::dot(e1, glm::cross(e2, e3));
    }
    int checked = 0;
    for (const OpticalParams& op : models) {
        RenderOptions ex, qu;
        ex.integrator.epsilon = 0;
        qu.integrator.epsilon = 0;
        qu.integrator.mode = IntegrationMode::Quadrature;
        Renderer re(mesh, tf, op, ex), rq(mesh, tf, op, qu);
        for (int j = 1; j < 4; ++j)
            for (int i = 1; i < 4; ++i) {
                const Ray ray = cam.ray(i + 0.5, j + 0.5);
                std::vector<Segment> segs;
                TraceStats st;
                const RayResult a = re.traceRay(ray, cam, segs, st);
                const RayResult b = rq.traceRay(ray, cam, segs, st);
                const RayResult c =
                    bruteForce(bt, tf, op, ray.origin, ray.dir, cam.eye, cam.viewDir());
                const std::string what =
                    fmt::format("model {} cue {} light {} pixel {},{}", toString(op.model),
                                op.depthCue.has_value(), op.lighting.has_value(), i, j);
                for (auto [x, y, z] : {std::tuple{a.r, b.r, c.r}, std::tuple{a.g, b.g, c.g},
                                       std::tuple{a.b, b.b, c.b}, std::tuple{a.a, b.a, c.a}}) {
                    EXPECT_NEAR(x, y, 1e-7) << what << " exact vs quadrature";
                    EXPECT_NEAR(x, z, 1e-7) << what << " exact vs brute force";
                }
                checked += segs.empty() ? 0 : 1;
            }
    }
    EXPECT_GT(checked, 50);  // most rays hit the tet
}

// ---- non-convex: two components along the ray --------------------------------------------

TEST(NonConvex, TwoComponentsDoubleThickness) {
    TetMesh a = unitCube(3), b = unitCube(3, {2, 0, 0}, {3, 1, 1});
    const uint32_t off = static_cast<uint32_t>(a.vertexCount());
    for (size_t i = 0; i < b.vertexCount(); ++i) a.addVertex(b.position(static_cast<uint32_t>(i)));
    for (const Tet& t : b.tets) a.tets.push_back({t[0] + off, t[1] + off, t[2] + off, t[3] + off});
    std::vector<double> s(a.vertexCount(), 0.5);
    a.fields.clear();
    a.setField("s", s);
    const double tau = 0.7;
    const TransferFunction tf({{0.0, 1, 1, 1, tau}});
    RenderOptions ro;
    ro.integrator.epsilon = 0;
    Renderer r(a, tf, {}, ro);
    EXPECT_EQ(r.tracer().topology().componentCount, 2u);
    const Camera cam = orthoDown({-2, 0.5, 0.5}, {0, 0.5, 0.5}, {0, 0, 1}, 0.8, 7, 7);
    for (int j = 0; j < 7; ++j)
        for (int i = 0; i < 7; ++i) {
            std::vector<Segment> segs;
            std::vector<Segment> dummy;
            TraceStats st;
            const RayResult res = r.traceRay(cam.ray(i + 0.5, j + 0.5), cam, segs, st);
            EXPECT_EQ(st.entries, 2u);
            EXPECT_NEAR(totalLength(segs), 2.0, 1e-12);
            EXPECT_NEAR(res.a, 1 - std::exp(-2 * tau), 1e-12);
            EXPECT_NEAR(res.r, 1 - std::exp(-2 * tau), 1e-12);
        }
}

// ---- robustness: rays exactly through grid vertices and edges ----------------------------

TEST(Robustness, VertexAlignedRaysMatchShiftedCamera) {
    const TetMesh mesh = unitCube(9);  // vertices at k/8
    const TransferFunction tf({{0.0, 0.2, 0.5, 1.0, 0.5}, {1.0, 1.0, 0.3, 0.1, 3.0}});
    RenderOptions ro;
    ro.integrator.epsilon = 0;
    Renderer r(mesh, tf, {}, ro);
    // Orthographic, 9×9 pixel centres on x, y = k/8: every ray runs along a vertical edge
    // column through 9 vertices.
    Camera cam = orthoDown({0.5, 0.5, 3}, {0.5, 0.5, 0}, {0, 1, 0}, 9.0 / 8.0, 9, 9);
    Camera shifted = cam;
    shifted.eye += glm::dvec3(3e-9, -2e-9, 0);
    shifted.target += glm::dvec3(3e-9, -2e-9, 0);
    // Rays built exactly (camera arithmetic would round the origins off the grid lines).
    for (int j = 1; j < 8; ++j)
        for (int i = 1; i < 8; ++i) {
            std::vector<Segment> segs, segs2;
            const Ray ray{{i / 8.0, j / 8.0, 3.0}, {0, 0, -1}, 0.0};
            const Ray moved{ray.origin + glm::dvec3(3e-9, -2e-9, 0), ray.dir, 0.0};
            TraceStats st;
            const RayResult a = r.traceRay(ray, cam, segs, st);
            const RayResult b = r.traceRay(moved, shifted, segs2, st);
            EXPECT_EQ(st.walkFailures, 0u);
            EXPECT_EQ(totalLength(segs), 1.0);  // vertex depths are exact: telescoping sum
            for (const Segment& s : segs) EXPECT_LE(s.t0, s.t1);
            for (size_t k = 1; k < segs.size(); ++k) EXPECT_EQ(segs[k - 1].t1, segs[k].t0);
            for (double v : {a.r, a.g, a.b, a.a}) EXPECT_TRUE(std::isfinite(v));
            EXPECT_NEAR(a.r, b.r, 1e-6);
            EXPECT_NEAR(a.a, b.a, 1e-6);
            // Also along x and y through the vertex rows.
            for (const Ray& q : {Ray{{-1.0, i / 8.0, j / 8.0}, {1, 0, 0}, 0.0},
                                 Ray{{i / 8.0, 2.0, j / 8.0}, {0, -1, 0}, 0.0}}) {
                std::vector<Segment> sq;
                TraceStats sst;
                r.tracer().trace(q.origin, q.dir, 0, 100, sq, sst);
                EXPECT_EQ(sst.walkFailures, 0u);
                EXPECT_EQ(sst.entries, 1u);
                EXPECT_NEAR(totalLength(sq), 1.0, 1e-15);
            }
        }
    // Rays along face diagonals and the body diagonal through vertices (perspective).
    for (const glm::dvec3 dir : {glm::dvec3(1, 1, 0), glm::dvec3(1, 0, 1), glm::dvec3(1, 1, 1),
                                 glm::dvec3(-1, 1, 1), glm::dvec3(0, 1, 1)}) {
        const glm::dvec3 c(0.5, 0.5, 0.5);
        Camera p;
        p.projection = Projection::Perspective;
        p.eye = c - 3.0 * glm::normalize(dir);
        p.target = c;
        p.up = std::fabs(dir.z) > 0.5 && dir.x == 0 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 0, 1);
        if (glm::length(glm::cross(dir, p.up)) < 1e-9) p.up = {0, 1, 0};
        p.fovYDeg = 20;
        p.width = p.height = 7;
        Camera q = p;
        q.target += glm::dvec3(1e-9, 2e-9, -1.5e-9);
        for (int j = 0; j < 7; ++j)
            for (int i = 0; i < 7; ++i) {
                const RayResult a = pixel(r, p, i + 0.5, j + 0.5);
                const RayResult b = pixel(r, q, i + 0.5, j + 0.5);
                for (double v : {a.r, a.g, a.b, a.a}) EXPECT_TRUE(std::isfinite(v));
                EXPECT_NEAR(a.r, b.r, 1e-6);
                EXPECT_NEAR(a.a, b.a, 1e-6);
            }
        // The central ray through the cube centre, exactly along the diagonal: length is the
        // cube's chord.
        std::vector<Segment> segs;
        const Ray ray{c - 3.0 * glm::normalize(dir), glm::normalize(dir), 0.0};
        TraceStats st;
        r.tracer().trace(ray.origin, ray.dir, 0, 100, segs, st);
        EXPECT_EQ(st.walkFailures, 0u);
        const double chord =
            glm::length(dir) / std::max({std::fabs(dir.x), std::fabs(dir.y), std::fabs(dir.z)});
        EXPECT_NEAR(totalLength(segs), chord, 1e-12);
    }
}

// ---- near plane inside the mesh ----------------------------------------------------------

TEST(NearPlane, InsideMeshStartsInContainingTet) {
    const TetMesh mesh = unitCube(5);
    const double tau = 1.3;
    const TransferFunction tf({{0.0, 1, 1, 1, tau}});
    RenderOptions ro;
    ro.integrator.epsilon = 0;
    Renderer r(mesh, tf, {}, ro);
    // Orthographic: eye above the cube, near plane at z = 0.6 (inside).
    Camera c = orthoDown({0.5, 0.5, 1.5}, {0.5, 0.5, 0}, {0, 1, 0}, 0.9, 5, 5);
    c.zNear = 0.9;
    for (int i = 0; i < 5; ++i) {
        std::vector<Segment> segs;
        const RayResult res = pixel(r, c, i + 0.5, 2.5, &segs);
        EXPECT_NEAR(totalLength(segs), 0.6, 1e-12);
        EXPECT_NEAR(res.a, 1 - std::exp(-tau * 0.6), 1e-12);
    }
    // Perspective with the eye inside the cube: every ray sees the distance from the near
    // plane to the boundary.
    Camera p;
    p.projection = Projection::Perspective;
    p.eye = {0.5, 0.45, 0.55};
    p.target = {0.5, 0.45, 0.0};
    p.fovYDeg = 60;
    p.width = p.height = 6;
    p.zNear = 0.05;
    for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 6; ++i) {
            std::vector<Segment> segs;
            const Ray ray = p.ray(i + 0.5, j + 0.5);
            const RayResult res = pixel(r, p, i + 0.5, j + 0.5, &segs);
            // Exit distance through the box [0,1]^3 from the eye.
            double tExit = 1e30;
            for (int k = 0; k < 3; ++k) {
                if (ray.dir[k] > 0) tExit = std::min(tExit, (1 - ray.origin[k]) / ray.dir[k]);
                if (ray.dir[k] < 0) tExit = std::min(tExit, (0 - ray.origin[k]) / ray.dir[k]);
            }
            const double len = tExit - ray.tNear;
            EXPECT_NEAR(totalLength(segs), len, 1e-12);
            EXPECT_NEAR(res.a, 1 - std::exp(-tau * len), 1e-12);
        }
}

// ---- early termination, threads, errors --------------------------------------------------

TEST(EarlyTermination, BoundHolds) {
    const TetMesh mesh = unitCube(6);
    const TransferFunction tf({{0.0, 1.0, 0.5, 0.2, 5.0}, {1.0, 0.3, 0.9, 0.6, 40.0}});
    RenderOptions a, b;
    a.integrator.epsilon = 1e-3;
    b.integrator.epsilon = 0;
    Renderer ra(mesh, tf, {}, a), rb(mesh, tf, {}, b);
    const Camera cam = orthoDown({0.5, 0.5, 3}, {0.5, 0.5, 0}, {0, 1, 0}, 1.0, 8, 8);
    int terminated = 0;
    for (int i = 0; i < 8; ++i) {
        const RayResult x = pixel(ra, cam, i + 0.5, 3.5), y = pixel(rb, cam, i + 0.5, 3.5);
        terminated += x.terminated ? 1 : 0;
        EXPECT_LE(x.errorBound, 1e-3 * 1.0 + 1e-15);
        for (auto [p, q] : {std::pair{x.r, y.r}, std::pair{x.g, y.g}, std::pair{x.a, y.a}})
            EXPECT_LE(std::fabs(p - q), x.errorBound + 1e-15);
    }
    EXPECT_EQ(terminated, 8);
}

TEST(Render, SupersampleIsMeanOfStratifiedRaysAndBackgroundUnder) {
    const TetMesh mesh = unitCube(4);
    const TransferFunction tf({{0.0, 0.9, 0.6, 0.3, 0.4}, {1.0, 0.1, 0.2, 0.8, 2.0}});
    RenderOptions ro;
    ro.spp = 3;
    ro.integrator.epsilon = 0;
    Renderer r(mesh, tf, {}, ro);
    Camera cam;
    cam.eye = {1.9, 1.4, 2.6};
    cam.target = {0.5, 0.5, 0.5};
    cam.fovYDeg = 35;
    cam.width = 12;
    cam.height = 10;
    const Rgba bg{0.1f, 0.2f, 0.3f, 0.5f};
    const RenderOutput out = r.render(cam, bg);
    for (auto [x, y] : {std::pair{3, 4}, std::pair{6, 5}, std::pair{0, 0}, std::pair{11, 9}}) {
        double acc[4] = {0, 0, 0, 0};
        for (int b = 0; b < 3; ++b)
            for (int a = 0; a < 3; ++a) {
                const RayResult res = pixel(r, cam, x + (a + 0.5) / 3, y + (b + 0.5) / 3);
                const double k = 1 - res.a;  // background composited last, under
                acc[0] += res.r + k * double{bg[0]};
                acc[1] += res.g + k * double{bg[1]};
                acc[2] += res.b + k * double{bg[2]};
                acc[3] += res.a + k * double{bg[3]};
            }
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(out.image.at(x, y)[static_cast<size_t>(c)], acc[c] / 9, 1e-6)
                << x << "," << y;
    }
    EXPECT_EQ(out.image.at(0, 0), bg);  // a corner misses the cube
}

TEST(Render, BitIdenticalForAnyThreadCount) {
    const TetMesh mesh = unitCube(7);
    const TransferFunction tf(
        {{0.0, 0.2, 0.5, 1.0, 0.5}, {0.6, 1.0, 0.3, 0.1, 3.0}, {1.0, 0, 1, 0, 1}});
    RenderOptions ro;
    ro.spp = 2;
    ro.tileSize = 8;
    Renderer r(mesh, tf, {}, ro);
    Camera cam;
    cam.eye = {2.5, 1.8, 2.2};
    cam.target = {0.5, 0.5, 0.5};
    cam.width = 48;
    cam.height = 40;
    setThreadCount(1);
    const RenderOutput a = r.render(cam, {0.1f, 0.1f, 0.1f, 1.0f});
    setThreadCount(2);
    const RenderOutput b = r.render(cam, {0.1f, 0.1f, 0.1f, 1.0f});
    setThreadCount(0);
    EXPECT_TRUE(a.image == b.image);
    EXPECT_TRUE(a.segments == b.segments);
    EXPECT_EQ(a.stats.rays, 48u * 40u * 4u);
    EXPECT_EQ(a.stats.segments, b.stats.segments);
    EXPECT_EQ(a.stats.walkFailures, 0u);
    EXPECT_GT(a.stats.segmentsPerRay(), 1.0);
}

TEST(Errors, BadInputIsReported) {
    TetMesh m = unitCube(2);
    std::swap(m.tets[1][0], m.tets[1][1]);  // inverted tet 1
    try {
        Renderer r(m, TransferFunction({{0, 1, 1, 1, 1}}), {});
        FAIL() << "inverted tet accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("tet 1"), std::string::npos) << e.what();
    }
    const TetMesh ok = unitCube(2);
    OpticalParams iso;
    iso.model = OpticalModel::Isosurface;
    EXPECT_THROW(Renderer(ok, TransferFunction({{0, 1, 1, 1, 1}}), iso), InputError);
    OpticalParams lit;
    lit.lighting = VolumeLighting{0.3, 0.6, 0.5, 7.5, {0, 0, 1}};
    EXPECT_THROW(Renderer(ok, TransferFunction({{0, 1, 1, 1, 1}}), lit), UnsupportedError);
    RenderOptions q;
    q.integrator.mode = IntegrationMode::Quadrature;
    EXPECT_NO_THROW(Renderer(ok, TransferFunction({{0, 1, 1, 1, 1}}), lit, q));
    TetMesh noScalar = tetra::makeGrid({2, 2, 2}, {0, 0, 0}, {1, 1, 1}, 5);
    EXPECT_THROW(Renderer(noScalar, TransferFunction({{0, 1, 1, 1, 1}}), {}), InputError);
    RenderOptions badSpp;
    badSpp.spp = 0;
    EXPECT_THROW(Renderer(ok, TransferFunction({{0, 1, 1, 1, 1}}), {}, badSpp), InputError);
}

}  // namespace
}  // namespace tetrast::reference
