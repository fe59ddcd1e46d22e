// PT variants against the Embree reference on the `exact` profile.
#include "tetra/render.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "reference/metrics.h"
#include "reference/renderer.h"
#include "tetra/mesh/fields.h"
#include "tetra/mesh/structured.h"

namespace tetrast::tetra {
namespace {

struct Case {
    TetMesh mesh;
    MeshTopology topo;
    Camera camera;
    TransferFunction tf;
};

Case singleTet(const TransferFunction& tf) {
    Case c;
    c.mesh.addVertex({-0.8, -0.6, -0.5});
    c.mesh.addVertex({0.9, -0.5, -0.3});
    c.mesh.addVertex({0.0, 0.9, -0.4});
    c.mesh.addVertex({0.1, 0.0, 0.8});
    c.mesh.tets.push_back({0, 1, 2, 3});
    if (c.mesh.signedVolume(0) < 0) std::swap(c.mesh.tets[0][2], c.mesh.tets[0][3]);
    c.mesh.setField("s", {0.0, 0.3, 0.7, 1.0});
    c.topo = buildTopology(c.mesh);
    c.camera.projection = Projection::Orthographic;
    c.camera.eye = {0.3, 0.4, 4.0};
    c.camera.target = {0, 0, 0};
    c.camera.orthoHeight = 2.4;
    c.camera.width = c.camera.height = 48;
    c.tf = tf;
    return c;
}

Case smallGrid(const TransferFunction& tf, bool perspective) {
    Case c;
    c.mesh = makeGrid({5, 5, 5}, {-1, -1, -1}, {1, 1, 1}, 5);
    AnalyticField f;
    f.kind = AnalyticField::Kind::Sphere;
    applyField(c.mesh, f, "r");
    c.topo = buildTopology(c.mesh);
    c.camera.projection = perspective ? Projection::Perspective : Projection::Orthographic;
    c.camera.eye = {2.5, 1.8, 3.5};
    c.camera.target = {0, 0, 0};
    c.camera.fovYDeg = 40;
    c.camera.orthoHeight = 3.6;
    c.camera.width = c.camera.height = 64;
    c.tf = tf;
    return c;
}

Image renderCase(const Case& c, const std::string& method, std::vector<std::string> knobs = {},
                 RenderStats* st = nullptr,
                 const pipeline::Profile& profile = pipeline::Profile::exact()) {
    RenderRequest rq;
    rq.mesh = &c.mesh;
    rq.topo = &c.topo;
    rq.camera = c.camera;
    rq.tf = c.tf;
    rq.variant = Variant::make("pt", method);
    for (const auto& k : knobs) rq.variant.setAssignment(k);
    rq.profile = profile;
    return render(rq, st);
}

Image referenceOf(const Case& c) {
    reference::RenderOptions opt;
    reference::Renderer r(c.mesh, c.tf, OpticalParams{}, opt);
    return r.render(c.camera, {0, 0, 0, 0}).image;
}

// A smooth TF (colour ≤ 1) whose table is well resolved.
TransferFunction smoothTf() {
    return TransferFunction(
        {{0.0, 0.9, 0.2, 0.1, 1.0}, {0.5, 0.2, 0.8, 0.3, 3.0}, {1.0, 0.1, 0.3, 0.9, 2.0}});
}

TEST(RenderPt, PreintSingleTetMatchesTheReferenceWithinTheTableError) {
    const Case c = singleTet(smoothTf());
    RenderStats st;
    const Image img = renderCase(c, "preint", {"lut_size=128", "lut_length=32"}, &st);
    const Image ref = referenceOf(c);
    const auto m = reference::compareImages(img, ref);
    EXPECT_EQ(st.tetsDrawn, 1u);
    // Bound: trilinear interpolation of a table of a C² function, texel spacing h_s = 1/127 and
    // h_l = l_max/31: |err| ≤ (h_s²·|f_ss|·2 + h_l²·|f_ll|)/8; here about 2e-3 (colour and
    // alpha vary by < 1 per unit s and have |f_ll| ≤ tau² ≤ 9). Measured max: see the test log.
    EXPECT_LT(m.maxAbs, 4e-3) << "rmse " << m.rmse;
    EXPECT_LT(m.rmse, 1e-3);
}

TEST(RenderPt, PreintGridOrthographicAndPerspectiveMatchTheReference) {
    for (bool persp : {false, true}) {
        const Case c = smallGrid(smoothTf(), persp);
        const Image img = renderCase(c, "preint", {"lut_size=128", "lut_length=32"});
        const Image ref = referenceOf(c);
        const auto m = reference::compareImages(img, ref);
        // Screen-linear interpolation of (s_f, s_b, l) is exact for orthographic views and
        // an approximation under perspective (the artifact Kraus et al. 2004 cure). The
        // per-cell table error of the single-tet test (≤ 4e-3) composites over the 3–6 cells
        // a ray crosses here, hence 1e-2 orthographic (measured 7.2e-3).
        EXPECT_LT(m.maxAbs, persp ? 0.03 : 1e-2)
            << (persp ? "perspective" : "orthographic") << " rmse " << m.rmse;
        EXPECT_LT(m.rmse, persp ? 5e-3 : 1.5e-3);
    }
}

TEST(RenderPt, ClassicMissesTransferFunctionFeaturesBetweenVertexValues) {
    // A narrow opaque peak at s = 0.5 between the vertex values 0.3 and 0.7: the vertex-only
    // classic variant never sees it, the pre-integrated table does.
    TransferFunction peak({{0.0, 1, 1, 1, 0.0},
                           {0.45, 1, 1, 1, 0.0},
                           {0.5, 1, 0.5, 0.2, 40.0},
                           {0.55, 1, 1, 1, 0.0},
                           {1.0, 1, 1, 1, 0.0}});
    const Case c = singleTet(peak);
    const Image ref = referenceOf(c);
    const auto mp =
        reference::compareImages(renderCase(c, "preint", {"lut_size=128", "lut_length=64"}), ref);
    const auto mc = reference::compareImages(renderCase(c, "classic"), ref);
    std::printf("peak TF: preint max %.4f rmse %.5f, classic max %.4f rmse %.5f\n", mp.maxAbs,
                mp.rmse, mc.maxAbs, mc.rmse);
    EXPECT_GT(mc.maxAbs, 0.3) << "classic must show the missed feature";
    EXPECT_LT(mp.maxAbs, 0.1) << "preint rmse " << mp.rmse << " classic max " << mc.maxAbs
                              << " rmse " << mc.rmse;
    EXPECT_LT(mp.rmse, mc.rmse / 4);
}

TEST(RenderPt, SteinExponentiatesPerFragmentWhereClassicInterpolatesOpacity) {
    // Constant colour, extinction linear in s: classic Gouraud-interpolates α between the
    // thick vertex and the silhouette (α is not linear in the thickness), Stein interpolates
    // thickness and mean extinction and exponentiates per fragment — nearly exact here.
    TransferFunction tf({{0.0, 1, 1, 1, 2.0}, {1.0, 1, 1, 1, 6.0}});
    const Case c = singleTet(tf);
    const Image ref = referenceOf(c);
    const auto ms = reference::compareImages(renderCase(c, "stein"), ref);
    const auto mc = reference::compareImages(renderCase(c, "classic"), ref);
    std::printf("linear-tau TF: stein max %.4f rmse %.5f, classic max %.4f rmse %.5f\n", ms.maxAbs,
                ms.rmse, mc.maxAbs, mc.rmse);
    EXPECT_LT(ms.rmse, mc.rmse / 2);
    EXPECT_GT(mc.maxAbs, 0.05) << "classic must show its opacity interpolation error";
    // Stein still averages the TF at the segment ends: for tau linear in s the mean of the
    // end values is the exact mean, so what remains is the 256² texture's resolution.
    EXPECT_LT(ms.maxAbs, 0.02);
    // And like classic it misses a TF feature between vertex values.
    TransferFunction peak({{0.0, 1, 1, 1, 0.0},
                           {0.45, 1, 1, 1, 0.0},
                           {0.5, 1, 0.5, 0.2, 40.0},
                           {0.55, 1, 1, 1, 0.0},
                           {1.0, 1, 1, 1, 0.0}});
    const Case p = singleTet(peak);
    EXPECT_GT(reference::compareImages(renderCase(p, "stein"), referenceOf(p)).maxAbs, 0.3);
}

TEST(RenderPt, ClosedGridHasNoCracks) {
    // Constant extinction: every pixel the reference covers must be covered by the render and
    // vice versa (coverage decided at alpha > 1e-6).
    TransferFunction constant({{0.0, 1, 1, 1, 2.0}});
    for (const char* method : {"preint", "classic", "stein"}) {
        const Case c = smallGrid(constant, true);
        const Image img = renderCase(c, method);
        const Image ref = referenceOf(c);
        int mismatched = 0;
        for (int y = 0; y < img.height(); ++y)
            for (int x = 0; x < img.width(); ++x)
                mismatched += (img.at(x, y)[3] > 1e-6f) != (ref.at(x, y)[3] > 1e-6f);
        EXPECT_EQ(mismatched, 0) << method;
    }
}

TEST(RenderPt, CulledCellsAreSkippedAndCounted) {
    // Only s > 0.75 is visible: the central tets around the grid centre (r ≤ 0.71) are culled.
    TransferFunction tf({{0.0, 0, 0, 0, 0.0}, {0.75, 0, 0, 0, 0.0}, {1.8, 1, 1, 1, 3.0}});
    const Case c = smallGrid(tf, false);
    RenderStats st;
    renderCase(c, "preint", {"lut_size=32", "lut_length=8"}, &st);
    EXPECT_GT(st.tetsCulled, 0u);
    EXPECT_EQ(st.tetsCulled + st.tetsDrawn, c.mesh.tetCount());
    EXPECT_EQ(st.sortMethod, "mpvo");  // the grid is convex
}

// ---- the GeForce3 fragment path: texture shader + register combiners ------------------------

TEST(RenderPtGf3, PreintCombinersEqualTheFixedFunctionReplace) {
    // An 8-bit texel filtered LINEAR, quantised onto the combiner grid k/255 (nearest) and
    // passed through, rounds exactly as REPLACE's colour rounds at the 8-bit write: the two
    // paths give the same bytes when the table needs no scale.
    const Case c = smallGrid(smoothTf(), false);
    const auto gf3 = pipeline::Profile::gf3();
    const Image a = renderCase(c, "preint", {"lut_size=64", "path=combiners"}, nullptr, gf3);
    const Image b = renderCase(c, "preint", {"lut_size=64", "path=fixed"}, nullptr, gf3);
    const auto m = reference::compareImages(a, b);
    EXPECT_EQ(m.maxAbs, 0.0);
    EXPECT_GT(reference::compareImages(a, Image(a.width(), a.height())).maxAbs, 0.1);  // not empty
}

TEST(RenderPtGf3, SteinCombinersMatchModulateWithinOneStep) {
    // TEXTURE0 · PRIMARY in the combiners (exact product, one rounding onto k/255) against
    // MODULATE's 8-bit product: at most one 8-bit step apart.
    const Case c = smallGrid(smoothTf(), false);
    const auto gf3 = pipeline::Profile::gf3();
    const Image a = renderCase(c, "stein", {"path=combiners"}, nullptr, gf3);
    const Image b = renderCase(c, "stein", {"path=fixed"}, nullptr, gf3);
    const auto m = reference::compareImages(a, b);
    std::printf("stein combiners vs modulate: max %.5f mean %.6f\n", m.maxAbs, m.meanAbs);
    EXPECT_LE(m.maxAbs, 1.0 / 255 + 1e-6);
}

TEST(RenderPtGf3, PreintTableColoursAboveOneAreRefusedNotClamped) {
    // Cell colours above 1 cannot leave an 8-bit table or the combiners (which clamp to
    // [0, 1]): a clear error on either path, never a silently clamped image.
    const TransferFunction bright(
        {{0.0, 3.0, 0.6, 0.3, 1.0}, {0.5, 0.6, 2.4, 0.9, 3.0}, {1.0, 0.3, 0.9, 2.7, 2.0}});
    const Case c = smallGrid(bright, false);
    const auto gf3 = pipeline::Profile::gf3();
    for (const char* path : {"path=combiners", "path=fixed"})
        EXPECT_THROW(renderCase(c, "preint", {"lut_size=32", path}, nullptr, gf3), UnsupportedError)
            << path;
}

// The registry does not offer pt/preint a non-uniform length axis (the fan cannot
// interpolate its table coordinate; pt/kraus computes it per fragment) nor HILO16 tables.
TEST(RenderPt, PreintRefusesANonUniformLengthAxis) {
    const Case c = smallGrid(smoothTf(), false);
    for (const char* knob : {"lut_scale=log", "lut_scale=exp2", "lut=hilo16"}) {
        try {
            renderCase(c, "preint", {knob});
            ADD_FAILURE() << knob << ": expected InputError";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("expected"), std::string::npos) << e.what();
        }
    }
}

TEST(RenderPtGf3, FloatTablesTakeTheFixedPathUnderAuto) {
    const Case c = smallGrid(smoothTf(), false);
    const auto exact = pipeline::Profile::exact();
    EXPECT_THROW(renderCase(c, "preint", {"lut=float", "path=combiners"}, nullptr, exact),
                 UnsupportedError);
    const Image img =
        renderCase(c, "preint", {"lut=float", "lut_size=128", "lut_length=32"}, nullptr, exact);
    const auto m = reference::compareImages(img, referenceOf(c));
    EXPECT_LT(m.maxAbs, 1e-2);
}

}  // namespace
}  // namespace tetrast::tetra
