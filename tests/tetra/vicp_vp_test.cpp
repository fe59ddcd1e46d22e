// Weiler, Kraus & Ertl 2002 vertex data and vertex program: the 12 vertices
// of a tet run through the emulated NV_vertex_program stage, every output checked against a
// closed-form binary64 computation of eq. 3 / eq. 4 / §4.3 / Fig. 8's coordinates, and the
// interpolated ray parameters against an independent ray–tet clip.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/geometric.hpp>
#include <vector>

#include "core/error.h"
#include "pipeline/profile.h"
#include "pipeline/vertex_program.h"
#include "tetra/vicp/vicp_data.h"
#include "tetra/vicp/vicp_program.h"

namespace tetrast::tetra {
namespace {

using pipeline::VpVec4;

TetMesh oneTet() {
    TetMesh m;
    m.addVertex({-0.8, -0.6, -0.5});
    m.addVertex({0.9, -0.5, -0.3});
    m.addVertex({0.0, 0.9, -0.4});
    m.addVertex({0.1, 0.0, 0.8});
    m.tets.push_back({0, 1, 2, 3});
    if (m.signedVolume(0) < 0) std::swap(m.tets[0][2], m.tets[0][3]);
    m.setField("s", {0.0, 0.3, 0.7, 1.0});
    return m;
}

struct Closed {  // binary64 geometry of tet 0
    std::array<glm::dvec3, 4> p, n;
    std::array<double, 4> a, s;
    glm::dvec3 g;
    double q = 0;
};

Closed closedForm(const TetMesh& m) {
    Closed c;
    for (size_t k = 0; k < 4; ++k) {
        c.p[k] = m.position(m.tets[0][k]);
        c.s[k] = m.scalar()[m.tets[0][k]];
    }
    for (size_t j = 0; j < 4; ++j) {
        const auto& f = kTetFace[j];
        glm::dvec3 n = glm::normalize(glm::cross(c.p[size_t(f[1])] - c.p[size_t(f[0])],
                                                 c.p[size_t(f[2])] - c.p[size_t(f[0])]));
        // outward: away from the opposite vertex
        EXPECT_LT(glm::dot(n, c.p[j] - c.p[size_t(f[0])]), 0.0);
        c.n[j] = n;
        c.a[j] = glm::dot(n, c.p[size_t(f[0])]);
    }
    // Gradient by least squares is exact for a linear field: solve with Cramer's rule.
    const glm::dvec3 e1 = c.p[1] - c.p[0], e2 = c.p[2] - c.p[0], e3 = c.p[3] - c.p[0];
    const double det = glm::dot(e1, glm::cross(e2, e3));
    const glm::dvec3 ds(c.s[1] - c.s[0], c.s[2] - c.s[0], c.s[3] - c.s[0]);
    c.g = (ds.x * glm::cross(e2, e3) + ds.y * glm::cross(e3, e1) + ds.z * glm::cross(e1, e2)) / det;
    for (size_t i = 0; i < 4; ++i)
        for (size_t k = i + 1; k < 4; ++k) c.q = std::max(c.q, glm::length(c.p[i] - c.p[k]));
    return c;
}

// Runs the program on the 12 vertices of tet 0; out[vertex][output] .
std::vector<std::array<VpVec4, pipeline::kVpOutputs>> runProgram(const VicpVertexData& d,
                                                                 const VicpProgramParams& pp,
                                                                 const pipeline::Profile& prof,
                                                                 VicpForm form = VicpForm::Gf3) {
    const int lights = static_cast<int>(pp.lights.size());
    pipeline::VpParameterState params;
    pipeline::VpMatrixState matrices;
    vicpProgramState(d, pp, params, matrices);
    pipeline::VpRoutine r(assembleVicpVertexProgram(lights, form), params, matrices, prof.vp);
    std::vector<std::array<VpVec4, pipeline::kVpOutputs>> out;
    for (size_t i = 0; i < kVicpVerticesPerTet; ++i) {
        std::array<VpVec4, pipeline::kVpAttribs> at{};
        for (auto& v : at) v = {0, 0, 0, 1};
        for (int c = 0; c < 4; ++c) {
            at[pipeline::kAttribPosition][size_t(c)] = d.pos[i * 4 + size_t(c)];
            at[pipeline::kAttribTex0][size_t(c)] = d.tex[i * 4 + size_t(c)];
            at[pipeline::kAttribColor0][size_t(c)] = d.col[i * 4 + size_t(c)];
        }
        for (int c = 0; c < 3; ++c)
            at[pipeline::kAttribNormal][size_t(c)] = d.nrm[i * 3 + size_t(c)];
        out.push_back(r.runOne(at));
    }
    return out;
}

VicpProgramParams paramsFor(const glm::dvec3& dir) {
    VicpProgramParams pp;
    pp.viewDir = glm::normalize(dir);
    pp.mvp = glm::dmat4(1.0);
    pp.mvp[0][0] = 0.7;  // some non-trivial matrix: columns
    pp.mvp[1][1] = -0.9;
    pp.mvp[3][0] = 0.125;
    pp.mvp[2][2] = 0.3;
    pp.mvp[2][0] = 0.2;
    pp.sAlpha = 0.75;
    pp.sBeta = 0.0625;
    pp.lKappa = 0.4;
    pp.lBeta = 0.03125;
    pp.emissionScale = 0.5;
    pp.colorOffset = 0.125;
    pp.big = 4.0;
    pp.eye = {0.2, 0.1, 3.0};
    pp.depthCue = DepthCue{2.5, 3.5, 0.25};
    return pp;
}

void near(double got, double want, double rel, const char* what, size_t i) {
    EXPECT_NEAR(got, want, rel * std::max(1.0, std::abs(want))) << what << " vertex " << i;
}

// Every output of every vertex vs the closed form.
void checkOutputs(VicpLayout layout, const pipeline::Profile& prof, bool edgeFix, double rel) {
    const TetMesh m = oneTet();
    const Closed C = closedForm(m);
    const VicpVertexData d = buildVicpVertexData(m, layout);
    const glm::dvec3 dir(0.3, -0.4, -1.0);
    VicpProgramParams pp = paramsFor(dir);
    pp.edgeFix = edgeFix;
    const auto out = runProgram(d, pp, prof);
    const glm::dvec3 D = pp.viewDir;
    const double bigq = pp.big * C.q;
    int entering = 0, fixed = 0;
    std::vector<double> cues;
    for (size_t j = 0; j < 4; ++j)
        for (size_t k = 0; k < 3; ++k) {
            const size_t i = j * 3 + k;
            const size_t a = size_t(kTetFace[j][k]), c = size_t(kTetFace[j][(k + 2) % 3]);
            const auto& o = out[i];
            const glm::dvec4 h = pp.mvp * glm::dvec4(C.p[a], 1.0);
            for (int e = 0; e < 4; ++e)
                near(o[pipeline::kOutHPOS][size_t(e)], h[e], rel, "HPOS", i);
            // eq. 3 for the face opposite this vertex
            const double t = (C.a[a] - glm::dot(C.n[a], C.p[a])) / glm::dot(C.n[a], D);
            EXPECT_GT(C.a[a] - glm::dot(C.n[a], C.p[a]), 0.0);
            const double placed = t >= 0 ? std::min(t, bigq) : bigq;
            entering += t < 0;
            const bool adjEntering = glm::dot(C.n[c], D) < 0.0;
            std::array<double, 3> want{0, 0, 0};
            want[k] = placed;
            if (edgeFix && adjEntering) {
                want[(k + 2) % 3] = bigq;
                ++fixed;
            }
            for (size_t e = 0; e < 3; ++e) near(o[pipeline::kOutTEX0][e], want[e], rel, "TEX0", i);
            near(o[pipeline::kOutTEX0][3], C.q, rel, "TEX0.q", i);
            const double sf = C.s[a] * pp.sAlpha + pp.sBeta;
            const double gd = C.q * pp.sAlpha * glm::dot(C.g, D);
            const VpVec4 tex1{0, 0, sf, 1}, tex2{gd, 0, sf, 1};
            const VpVec4 tex3{C.q * pp.lKappa, 0, pp.lBeta, 1};
            const double depth = glm::dot(D, C.p[a] - pp.eye);
            const double cue = pp.depthCue->factor(depth);
            cues.push_back(cue);
            const double col = (C.q * pp.emissionScale + pp.colorOffset) * cue;  // unclamped here
            for (size_t e = 0; e < 4; ++e) {
                near(o[pipeline::kOutTEX1][e], tex1[e], rel, "TEX1", i);
                near(o[pipeline::kOutTEX2][e], tex2[e], rel, "TEX2", i);
                near(o[pipeline::kOutTEX3][e], tex3[e], rel, "TEX3", i);
                near(o[pipeline::kOutCOL0][e], e < 3 ? col : 1.0, rel, "COL0", i);
            }
        }
    // The view direction makes some faces entering and some leaving: both branches ran.
    EXPECT_GT(entering, 0);
    EXPECT_LT(entering, 12);
    if (edgeFix) {
        EXPECT_GT(fixed, 0);
    }
    // The depth cue ramps across this tet (some vertices inside the ramp).
    const auto [lo, hi] = std::minmax_element(cues.begin(), cues.end());
    EXPECT_LT(*lo, *hi);
}

TEST(VicpProgram, OutputsMatchClosedFormOnGf3) {
    checkOutputs(VicpLayout::Float, pipeline::Profile::gf3(), true, 2e-6);
    checkOutputs(VicpLayout::Float, pipeline::Profile::gf3(), false, 2e-6);
}

TEST(VicpProgram, OutputsMatchClosedFormOnExact) {
    // binary64 ALU; the data are binary32 (rounded once on the CPU), hence 1e-7.
    checkOutputs(VicpLayout::Float, pipeline::Profile::exact(), true, 1e-7);
}

TEST(VicpProgram, ShortLayoutDecodesWithinItsQuantisation) {
    // int16 normals give |Δn| ≤ 2^-16 per component; the rebuilt third component and the
    // ray parameters inherit a few of those (this tet has no nearly-vertical face).
    checkOutputs(VicpLayout::Short, pipeline::Profile::gf3(), true, 2e-3);
}

TEST(VicpData, LayoutsAndCache) {
    const TetMesh m = oneTet();
    const VicpVertexData f = buildVicpVertexData(m, VicpLayout::Float);
    const VicpVertexData s = buildVicpVertexData(m, VicpLayout::Short);
    EXPECT_EQ(f.bytesPerTet(), 720u);  // their 12 · 15 floats
    EXPECT_EQ(s.bytesPerTet(), 456u);  // their Table 2
    EXPECT_EQ(f.pos.size(), 48u);
    EXPECT_EQ(f.nrm.size(), 36u);
    // Short codes are integers in the int16 range; the component index is 0, 1, 2 per face.
    for (size_t i = 0; i < 12; ++i) {
        for (int c = 0; c < 4; ++c) {
            const float v = s.tex[i * 4 + size_t(c)];
            EXPECT_EQ(v, std::round(v));
            EXPECT_LE(std::abs(v), 32767.f);
        }
        EXPECT_EQ(s.tex[i * 4 + 2], static_cast<float>(i % 3));
        EXPECT_EQ(f.tex[i * 4 + 2], static_cast<float>(i % 3));
    }
    // q rounds up so that q·scale is never below the longest edge.
    EXPECT_GE(double(s.tex[3]) * s.edgeScale, double(f.tex[3]) * (1 - 1e-7));
    VicpDataCache cache(2);
    auto c1 = cachedVicpVertexData(cache, m, VicpLayout::Float);
    auto c2 = cachedVicpVertexData(cache, m, VicpLayout::Float);
    EXPECT_EQ(c1.get(), c2.get());
    EXPECT_NE(c1.get(), cachedVicpVertexData(cache, m, VicpLayout::Short).get());
    EXPECT_EQ(cache.size(), 2u);
    EXPECT_EQ(c1->pos, f.pos);
    EXPECT_THROW(parseVicpLayout("half"), InputError);
}

// Thickness along the ray from v with direction d: smallest positive exit parameter (an
// independent Cyrus–Beck clip, not the per-vertex scheme).
double exitDistance(const Closed& C, const glm::dvec3& v, const glm::dvec3& d, size_t front) {
    double best = 1e300;
    for (size_t i = 0; i < 4; ++i) {
        if (i == front) continue;
        const double den = glm::dot(C.n[i], d);
        if (den <= 0.0) continue;  // potentially entering (or parallel)
        best = std::min(best, (C.a[i] - glm::dot(C.n[i], v)) / den);
    }
    return best;
}

// Interpolating the per-vertex parameters over a front face and taking the minimum / q is the
// cell thickness / q (§4, §4.1); on an edge between two front faces it is 0 without the edge
// fix (the Figure 7 seam) and correct with it, except near the edge's unclassified end.
TEST(VicpProgram, InterpolatedMinimumIsTheThicknessAndTheEdgeFixRemovesTheSeam) {
    const TetMesh m = oneTet();
    const Closed C = closedForm(m);
    const VicpVertexData d = buildVicpVertexData(m, VicpLayout::Float);
    for (const glm::dvec3 dir :
         {glm::dvec3(0.3, -0.4, -1.0), glm::dvec3(-0.2, 1.0, 0.1), glm::dvec3(0.9, 0.2, 0.3)}) {
        for (const bool fix : {false, true}) {
            VicpProgramParams pp = paramsFor(dir);
            pp.edgeFix = fix;
            pp.big = 64.0;  // interior points keep every entering component above 1
            const glm::dvec3 D = pp.viewDir;
            const auto out = runProgram(d, pp, pipeline::Profile::exact());
            int seams = 0, frontFaces = 0;
            for (size_t j = 0; j < 4; ++j) {
                if (!(glm::dot(C.n[j], D) < 0.0)) continue;  // back faces are culled
                ++frontFaces;
                auto minAt = [&](const std::array<double, 3>& w) {
                    double mn = 1e300;
                    for (size_t e = 0; e < 3; ++e) {
                        double v = 0;
                        for (size_t k = 0; k < 3; ++k)
                            v += w[k] * out[j * 3 + k][pipeline::kOutTEX0][e];
                        mn = std::min(mn, v);
                    }
                    return std::min(mn / C.q, 1.0);  // CLAMP_TO_EDGE of the minimum texture
                };
                auto truth = [&](const std::array<double, 3>& w) {
                    glm::dvec3 v(0.0);
                    for (size_t k = 0; k < 3; ++k) v += w[k] * C.p[size_t(kTetFace[j][k])];
                    return exitDistance(C, v, D, j) / C.q;
                };
                for (const auto& w :
                     {std::array<double, 3>{0.2, 0.3, 0.5}, std::array<double, 3>{0.6, 0.25, 0.15},
                      std::array<double, 3>{1.0 / 3, 1.0 / 3, 1.0 / 3}})
                    EXPECT_NEAR(minAt(w), truth(w), 1e-6) << "interior point";
                // Midpoint and a point at 1/4 of each edge k -> k+1.
                for (size_t k = 0; k < 3; ++k) {
                    const size_t c = size_t(kTetFace[j][(k + 2) % 3]);
                    const bool sharedWithFront = glm::dot(C.n[c], D) < 0.0;
                    for (const double u : {0.5, 0.25}) {
                        std::array<double, 3> w{0, 0, 0};
                        w[k] = 1.0 - u;
                        w[(k + 1) % 3] = u;
                        const double got = minAt(w), want = truth(w);
                        if (!sharedWithFront) {
                            EXPECT_NEAR(got, want, 1e-6) << "silhouette edge";
                        } else if (fix) {
                            // big·q·(1−u) ≥ 32 q in the fixed component: the true value wins.
                            EXPECT_NEAR(got, want, 1e-6) << "fixed edge";
                        } else {
                            EXPECT_EQ(got, 0.0) << "the Figure 7 seam";
                            EXPECT_GT(want, 1e-3);
                            ++seams;
                        }
                    }
                }
            }
            EXPECT_GT(frontFaces, 0);
            if (!fix && frontFaces > 1) {
                EXPECT_GT(seams, 0);
            }
        }
    }
}

// Isosurface flat shading (§5.2): the gradient normal turned towards the viewer, ambient plus
// two parameters and three instructions per light, halved by the colour scale.
TEST(VicpProgram, FlatShadingWithSeveralLights) {
    const TetMesh m = oneTet();
    const Closed C = closedForm(m);
    int litTotal = 0;
    for (const VicpLayout layout : {VicpLayout::Float, VicpLayout::Short}) {
        const VicpVertexData d = buildVicpVertexData(m, layout);
        for (const glm::dvec3 dir : {glm::dvec3(0.3, -0.4, -1.0), glm::dvec3(-0.3, 0.4, 1.0)}) {
            VicpProgramParams pp = paramsFor(dir);
            pp.depthCue.reset();
            pp.emissionScale = 0.0;
            pp.colorOffset = 0.2;
            pp.colorScale = 0.5;
            pp.lights = {{{0.0, 0.0, 1.0}, 0.7}, {{1.0, 1.0, 0.0}, 0.5}, {{-1.0, 0.2, 0.3}, 0.4}};
            for (const VicpForm form : {VicpForm::Gf3, VicpForm::Fragment}) {
                const auto out = runProgram(d, pp, pipeline::Profile::gf3(), form);
                glm::dvec3 n = glm::normalize(C.g);
                if (glm::dot(n, pp.viewDir) > 0.0) n = -n;
                double shade = pp.colorOffset;
                int lit = 0;
                for (const auto& l : pp.lights) {
                    const double c = glm::dot(n, glm::normalize(l.direction));
                    lit += c > 0.0;
                    shade += l.diffuse * std::max(0.0, c);
                }
                litTotal += form == VicpForm::Gf3 ? lit : 0;
                for (size_t i = 0; i < 12; ++i)
                    for (size_t e = 0; e < 3; ++e)
                        near(out[i][pipeline::kOutCOL0][e], 0.5 * shade,
                             layout == VicpLayout::Float ? 2e-6 : 2e-4, "COL0 lit", i);
            }
        }
    }
    // Lit and unlit (MAX-clamped) light terms both occurred: 3 lights × 2 views × 2 layouts.
    EXPECT_GT(litTotal, 0);
    EXPECT_LT(litTotal, 12);
    EXPECT_THROW(vicpProgramSource(kVicpMaxLights + 1), InputError);
    EXPECT_NO_THROW(assembleVicpVertexProgram(kVicpMaxLights));  // fits in 128 instructions
    EXPECT_NO_THROW(assembleVicpVertexProgram(kVicpMaxLights, VicpForm::Fragment));
}

// vicp_fragment.vp (their §8, vicp/fragment): per vertex the plane ratio r = N(v)/N(E) of
// its opposite face in its component k (0 in the others), the scalar's table coordinate, the
// eye vector P and the gradient term, vs the closed form; then the fragment program's formula
// on points of each face (the interpolated ratios are the barycentric combination, exact for
// perspective-correct interpolation of an attribute affine in object space): t = |P|·r/(1−r)
// (orthographic: t = r) reaches the plane of every other face along the eye ray.
TEST(VicpProgram, FragmentFormRatiosAndRayParameters) {
    const TetMesh m = oneTet();
    const Closed C = closedForm(m);
    const VicpVertexData d = buildVicpVertexData(m, VicpLayout::Float);
    for (const bool persp : {false, true}) {
        VicpProgramParams pp = paramsFor({0.3, -0.4, -1.0});
        pp.perspective = persp;
        const auto out = runProgram(d, pp, pipeline::Profile::exact(), VicpForm::Fragment);
        const glm::dvec4 E = persp ? glm::dvec4(pp.eye, 1.0) : glm::dvec4(-pp.viewDir, 0.0);
        auto N = [&](size_t f, const glm::dvec4& p) {
            return C.a[f] * p.w - glm::dot(C.n[f], glm::dvec3(p));
        };
        int exits = 0;
        for (size_t j = 0; j < 4; ++j) {
            std::array<double, 3> r{};
            for (size_t k = 0; k < 3; ++k) {
                const size_t i = j * 3 + k, a = size_t(kTetFace[j][k]);
                const auto& o = out[i];
                r[k] = N(a, glm::dvec4(C.p[a], 1.0)) / N(a, E);
                for (size_t e = 0; e < 3; ++e)
                    near(o[pipeline::kOutTEX0][e], e == k ? r[k] : 0.0, 2e-6, "TEX0 ratio", i);
                near(o[pipeline::kOutTEX0][3], C.s[a] * pp.sAlpha + pp.sBeta, 2e-6, "TEX0.w", i);
                const glm::dvec3 P = persp ? C.p[a] - pp.eye : pp.viewDir;
                for (int e = 0; e < 3; ++e)
                    near(o[pipeline::kOutTEX1][size_t(e)], P[e], 2e-6, "TEX1 eye vector", i);
                near(o[pipeline::kOutTEX1][3], glm::dot(C.g, P) * pp.sAlpha, 2e-6, "TEX1.w", i);
                near(o[pipeline::kOutTEX2][0], C.q, 2e-6, "TEX2.x q", i);
            }
            for (const glm::dvec3 b : {glm::dvec3(1.0 / 3, 1.0 / 3, 1.0 / 3),
                                       glm::dvec3(0.6, 0.3, 0.1), glm::dvec3(0.05, 0.15, 0.8)}) {
                glm::dvec3 x(0.0);
                for (int k = 0; k < 3; ++k) x += b[k] * C.p[size_t(kTetFace[j][size_t(k)])];
                const glm::dvec3 P = persp ? x - pp.eye : pp.viewDir;
                const double L = glm::length(P);
                for (int k = 0; k < 3; ++k) {
                    const size_t a = size_t(kTetFace[j][size_t(k)]);
                    const double ri = b[k] * r[size_t(k)];
                    const double t = persp ? L * ri / (1.0 - ri) : ri;
                    EXPECT_NEAR(N(a, glm::dvec4(x + t * P / L, 1.0)), 0.0, 1e-12)
                        << "face " << j << " plane " << a;
                    exits += t > 0.0;
                }
            }
        }
        EXPECT_GT(exits, 0);
    }
}

TEST(VicpProgram, PerspectiveIsRejected) {
    Camera cam;
    cam.projection = Projection::Perspective;
    try {
        requireOrthographic(cam, "vicp/gf3");
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("orthographic only"), std::string::npos) << e.what();
    }
    cam.projection = Projection::Orthographic;
    EXPECT_NO_THROW(requireOrthographic(cam, "vicp/gf3"));
}

}  // namespace
}  // namespace tetrast::tetra
