// The program texts of pt/kraus (tetra/programs/kraus.vp, kraus.fp) and the variant selection
// they are cut with (tetra::selectProgramText). The vertex program runs through our
// ARB_vertex_program interpreter and is compared with the closed form of Kraus, Qiao & Ebert
// 2004 §2.3 computed here in binary64.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/mat4x4.hpp>
#include <random>

#include "core/camera.h"
#include "core/error.h"
#include "pipeline/profile.h"
#include "pipeline/vertex_program.h"
#include "tetra/programs.h"

namespace tetrast::tetra {
namespace {

using pipeline::VpMat4;
using pipeline::VpVec4;

TEST(SelectProgramText, KeepsTheChosenBlocksAndTheLineNumbers) {
    const std::string text = "a\n#if x=1\nb\n#endif\n#if x=2|3\nc\n#endif\n#if y=q|1\nd\n#endif\ne";
    EXPECT_EQ(selectProgramText(text, "t", {{"x", "1"}, {"y", "1"}}), "a\n\nb\n\n\n\n\n\nd\n\ne");
    EXPECT_EQ(selectProgramText(text, "t", {{"x", "3"}, {"y", "z"}}), "a\n\n\n\n\nc\n\n\n\n\ne");
}

TEST(SelectProgramText, ErrorsNameTheFileLineAndProblem) {
    auto expectError = [](const std::string& text, const std::string& needle) {
        try {
            (void)selectProgramText(text, "p.fp", {{"x", "1"}});
            ADD_FAILURE() << "expected InputError for " << text;
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
    };
    expectError("a\n#if z=1\n#endif\n", "p.fp:2: #if on 'z', which is not a choice");
    expectError("a\n#if x=1\n#if x=2\n#endif\n", "p.fp:3: nested #if (the block of line 2");
    expectError("a\n#if x=1\nb\n", "p.fp:2: #if without #endif");
    expectError("#endif\n", "p.fp:1: #endif without #if");
    expectError("#if x\n#endif\n", "p.fp:1: '#if x': expected #if key=value");
}

VpMat4 toRows(const glm::dmat4& m) {
    VpMat4 r{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) r[size_t(i)][size_t(j)] = m[j][i];
    return r;
}

// Relative closeness with an absolute floor (binary32 ALUs: a few ulps of the operands).
void expectClose(double got, double want, double rel, const char* what) {
    EXPECT_NEAR(got, want, rel * (std::abs(want) + 1.0)) << what;
}

TEST(KrausVertexProgram, MatchesTheClosedFormInBothInterpolationModes) {
    Camera cam;
    cam.eye = {0.6, -0.4, 2.5};
    cam.target = {0.1, 0.2, 0};
    cam.fovYDeg = 60;
    cam.width = 800;
    cam.height = 600;
    const glm::dmat4 V = cam.view(), P = cam.projectionMatrix(), MVP = P * V;
    pipeline::VpMatrixState mats;
    mats.modelview = toRows(V);
    mats.projection = toRows(P);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> U(-1, 1);
    for (const char* interp : {"perspective", "screen"}) {
        const bool persp = std::string(interp) == "perspective";
        const std::string src =
            selectProgramText(programText("kraus.vp"), "kraus.vp", {{"interp", interp}});
        const pipeline::VertexProgram prog = pipeline::VertexProgram::assemble(src, "kraus.vp");
        EXPECT_TRUE(prog.decoded().isArb());
        for (const char* profile : {"exact", "nv40"}) {
            SCOPED_TRACE(std::string(interp) + " on " + profile);
            const pipeline::Profile pr = pipeline::Profile::preset(profile);
            const double tol = std::string(profile) == "exact" ? 1e-13 : 2e-6;
            const pipeline::VpRoutine routine(prog, pipeline::VpParameterState(), mats, pr.vp);
            for (int n = 0; n < 50; ++n) {
                const glm::dvec3 vf(U(rng), U(rng), U(rng)), vb(U(rng), U(rng), U(rng));
                const double sf = U(rng), sb = U(rng);
                std::array<VpVec4, pipeline::kVpAttribs> in{};
                for (auto& a : in) a = {0, 0, 0, 1};
                in[0] = {vf.x, vf.y, vf.z, 1};
                in[8] = {vb.x, vb.y, vb.z, 1};
                in[9] = {sf, sb, 0, 1};
                const auto out = routine.runOne(in);
                const glm::dvec4 cf = MVP * glm::dvec4(vf, 1), cb = MVP * glm::dvec4(vb, 1);
                const glm::dvec4 ef = V * glm::dvec4(vf, 1), eb = V * glm::dvec4(vb, 1);
                const auto& hpos = out[pipeline::kOutHPOS];
                expectClose(hpos[0], cf.x / cf.w, tol, "ndc x");
                expectClose(hpos[1], cf.y / cf.w, tol, "ndc y");
                expectClose(hpos[2], cf.z / cf.w, tol, "ndc z");
                EXPECT_EQ(hpos[3], 1.0);
                const double df = persp ? cf.w : 1.0, db = persp ? cb.w : 1.0;
                const auto& t0 = out[pipeline::kOutTEX0];
                expectClose(t0[0], sf / df, tol, "s_f/w_f");
                expectClose(t0[1], sb / db, tol, "s_b/w_b");
                expectClose(t0[2], 1.0 / df, tol, "1/w_f");
                expectClose(t0[3], 1.0 / db, tol, "1/w_b");
                const auto &t1 = out[pipeline::kOutTEX0 + 1], &t2 = out[pipeline::kOutTEX0 + 2];
                for (int c = 0; c < 3; ++c) {
                    expectClose(t1[size_t(c)], ef[c] / df, tol, "e_f/w_f");
                    expectClose(t2[size_t(c)], eb[c] / db, tol, "e_b/w_b");
                }
            }
        }
    }
}

TEST(KrausVertexProgram, FrontAndBackDivideBackToTheEyePointsOnOneRay) {
    // The division the fragment program undoes: (e/w)/(1/w) = e, and a pair vertex whose
    // front and back lie on one eye ray gets the same NDC position from both.
    Camera cam;
    cam.eye = {0, 0, 3};
    const glm::dmat4 V = cam.view(), P = cam.projectionMatrix();
    pipeline::VpMatrixState mats;
    mats.modelview = toRows(V);
    mats.projection = toRows(P);
    const std::string src =
        selectProgramText(programText("kraus.vp"), "kraus.vp", {{"interp", "perspective"}});
    const pipeline::VpRoutine routine(pipeline::VertexProgram::assemble(src),
                                      pipeline::VpParameterState(), mats,
                                      pipeline::Profile::exact().vp);
    const glm::dvec3 vf(0.2, 0.1, 0.5), vb = cam.eye + (vf - cam.eye) * 1.75;
    std::array<VpVec4, pipeline::kVpAttribs> in{};
    for (auto& a : in) a = {0, 0, 0, 1};
    in[0] = {vf.x, vf.y, vf.z, 1};
    in[8] = {vb.x, vb.y, vb.z, 1};
    in[9] = {0.25, 0.75, 0, 1};
    const auto out = routine.runOne(in);
    const auto &t0 = out[pipeline::kOutTEX0], &t1 = out[pipeline::kOutTEX0 + 1],
               &t2 = out[pipeline::kOutTEX0 + 2];
    const glm::dvec3 ef(t1[0] / t0[2], t1[1] / t0[2], t1[2] / t0[2]);
    const glm::dvec3 eb(t2[0] / t0[3], t2[1] / t0[3], t2[2] / t0[3]);
    // Eye space: the eye is the origin, so eb = 1.75·ef and the thickness is 0.75·|ef|.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(eb[c], 1.75 * ef[c], 1e-14);
    EXPECT_NEAR(glm::length(eb - ef), 0.75 * glm::length(vf - cam.eye), 1e-14);
    EXPECT_NEAR(t0[0] / t0[2], 0.25, 1e-15);
    EXPECT_NEAR(t0[1] / t0[3], 0.75, 1e-15);
}

}  // namespace
}  // namespace tetrast::tetra
