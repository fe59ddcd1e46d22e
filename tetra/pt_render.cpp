// The Projected Tetrahedra variants of issue 9 on the emulated device:
//  pt/classic — Shirley & Tuchman 1990 as VTK's vtkProjectedTetrahedraMapper does it: the
//    thick vertex gets the mean of the TF colours and extinctions at its front and back
//    points and opacity 1 − exp(−tau·l), the silhouette vertices their TF colour with zero
//    opacity; premultiplied colours are sent as vertex colours (8-bit after interpolation on
//    the fixed-point profiles) and Gouraud shaded; back-to-front ONE / ONE_MINUS_SRC_ALPHA.
//  pt/stein — Stein, Becker & Max 1994: the mean extinction and the thickness of the segment
//    at each fan vertex become texture coordinates of a 2D INTENSITY8 texture holding
//    1 − exp(−tau·l), so the opacity is exponentiated per fragment; the mean TF colour is
//    Gouraud shaded and MODULATE gives premultiplied (c·α, α); same blending.
//  pt/preint — Röttger, Kraus & Ertl 2000: (s_front, s_back, l) as texture coordinates,
//    interpolated screen-linearly as they did, into the 3D pre-integrated table (tetra/preint),
//    the fetched RGBA is the fragment colour, same blending.
// Fragment path (variant knob `path`): `combiners` is the GeForce3 way — a texture-shader
// stage (TEXTURE_3D for preint, TEXTURE_2D for stein) feeding the register combiners
// (pipeline/nv_fragment.h): preint passes TEXTURE0 through general combiner 0, stein computes
// TEXTURE0 · PRIMARY there. `fixed` is the fixed-function texture environment (REPLACE /
// MODULATE). Float tables have no texture-shader result type, so `auto` takes `fixed` for them.
// Either path outputs colours in [0, 1] (the combiners clamp their registers), so a table whose
// cell colours exceed 1 is refused unless it is a float table.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "core/error.h"
#include "core/parallel.h"
#include "pipeline/nv_fragment.h"
#include "raster/texture.h"
#include "tetra/preint.h"
#include "tetra/pt_classify.h"
#include "tetra/render_detail.h"

namespace tetrast::tetra::detail {

namespace {

// Vertex data of the fans, 5 vertices per tet slot (thick vertex + 4 corners).
struct FanArrays {
    std::vector<double> pos, color, tex;
    std::vector<uint8_t> triCount;
    std::vector<FanTriangles> tri;
    std::vector<uint8_t> ptClass;
    std::vector<uint32_t> indices;
};

enum class PtMethod { Classic, Stein, Preint };

// The GeForce3 fragment setup of stein / preint: one texture-shader stage on unit 0, one
// general combiner into SPARE0, the final combiner passing SPARE0 through.
//  stein:  SPARE0 = TEXTURE0 · PRIMARY (rgb), TEXTURE0.a (alpha) — premultiplied (c·α, α).
//  preint: SPARE0 = TEXTURE0.rgb · 1, TEXTURE0.a.
pipeline::NvFragmentSetup ptCombinerSetup(bool stein) {
    using pipeline::CombInput;
    using pipeline::CombMapping;
    using pipeline::CombReg;
    using pipeline::CombUsage;
    pipeline::NvFragmentSetup s;
    pipeline::TextureShaderSetup ts;
    ts.stages[0].op = stein ? pipeline::TsOp::Texture2D : pipeline::TsOp::Texture3D;
    s.textureShader = ts;
    pipeline::CombinerSetup& c = s.combiners;
    c.numGeneral = 1;
    const CombInput one{CombReg::Zero, CombMapping::UnsignedInvert, CombUsage::Rgb};
    const CombInput oneA{CombReg::Zero, CombMapping::UnsignedInvert, CombUsage::Alpha};
    pipeline::GeneralCombiner& g = c.general[0];
    g.rgb = {};
    g.rgb.a = {CombReg::Texture0, CombMapping::UnsignedIdentity, CombUsage::Rgb};
    g.rgb.b =
        stein ? CombInput{CombReg::Primary, CombMapping::UnsignedIdentity, CombUsage::Rgb} : one;
    g.rgb.abOutput = CombReg::Spare0;
    g.alpha = {};
    g.alpha.a = {CombReg::Texture0, CombMapping::UnsignedIdentity, CombUsage::Alpha};
    g.alpha.b = oneA;
    g.alpha.c = g.alpha.d = {CombReg::Zero, CombMapping::UnsignedIdentity, CombUsage::Alpha};
    g.alpha.abOutput = CombReg::Spare0;
    const CombInput zero{CombReg::Zero, CombMapping::UnsignedIdentity, CombUsage::Rgb};
    c.final.a = c.final.b = c.final.c = c.final.e = c.final.f = zero;
    c.final.d = {CombReg::Spare0, CombMapping::UnsignedIdentity, CombUsage::Rgb};
    c.final.g = {CombReg::Spare0, CombMapping::UnsignedIdentity, CombUsage::Alpha};
    return s;
}

}  // namespace

Image renderPt(const RenderRequest& rq, RenderStats& st) {
    const TetMesh& mesh = *rq.mesh;
    const Variant& var = rq.variant;
    const PtMethod method = var.method() == "classic" ? PtMethod::Classic
                            : var.method() == "stein" ? PtMethod::Stein
                                                      : PtMethod::Preint;
    const OpticalModel model = rq.optics.model;
    if (model != OpticalModel::EmissionAbsorption &&
        !(method == PtMethod::Preint && model == OpticalModel::Absorption))
        throw InputError(fmt::format(
            "pt/{} renders emission_absorption{}; model '{}' is not available for it", var.method(),
            method == PtMethod::Preint ? " and absorption" : "", toString(model)));
    if (rq.optics.depthCue || rq.optics.lighting)
        throw InputError("pt: depth cueing and lighting are not available for the PT variants yet");

    const PreparedCells cells = prepareCells(rq, isOrderIndependent(model), st);
    const std::span<const uint32_t> drawList = cells.drawList;

    // ---- tables ------------------------------------------------------------------------
    auto t0 = Clock::now();
    const double sMin = cells.sMin, sMax = cells.sMax, lMax = cells.lMax;
    std::shared_ptr<const PreintTable> table;
    std::shared_ptr<raster::Texture> texture;
    const std::string path = method == PtMethod::Classic ? "fixed" : var.get("path");
    const bool combiners =
        path == "combiners" ||
        (path == "auto" && !(method == PtMethod::Preint && var.get("lut") == "float"));
    if (method == PtMethod::Preint) {
        TableLayout L;
        L.nFront = L.nBack = var.getInt("lut_size");
        L.nLength = var.getInt("lut_length");
        L.sMin = sMin;
        L.sMax = sMax;
        L.lMax = lMax;
        L.axis = parseLengthAxis(var.get("lut_scale"));
        // The fan interpolates the table coordinate of l between the thick vertex and the
        // silhouette (l = 0): exact when the coordinate is affine in l, i.e. uniform only. A
        // log or exp2 axis interpolated this way under-reads every interior thickness (on the
        // demo scene: RMSE 0.27 against the reference), so it is refused rather than drawn.
        if (L.axis != LengthAxis::Uniform)
            throw InputError(fmt::format(
                "pt/preint: lut_scale={} needs the table coordinate computed per fragment (the "
                "fan can only interpolate it, which is exact for lut_scale=uniform only); use "
                "method kraus, which computes it in a fragment program",
                var.get("lut_scale")));
        L.storage = parseTableStorage(var.get("lut"));
        TableOptions opt;
        opt.build = parseTableBuild(var.get("lut_build"));
        if (L.storage == TableStorage::Hilo16)
            TETRAST_UNSUPPORTED(
                "pt/preint with lut=hilo16 (two HILO lookups need the combiners or a "
                "fragment program: use method kraus once it lands)");
        if (combiners && L.storage == TableStorage::Float)
            TETRAST_UNSUPPORTED(
                "pt/preint with lut=float and path=combiners (texture shaders have no result "
                "type for float textures; use path=fixed or auto)");
        table = cachedTable(rq.tf, rq.optics, L, opt);
        for (int c = 0; c < 3; ++c)
            if (L.storage != TableStorage::Float && table->scale[static_cast<size_t>(c)] > 1.0)
                TETRAST_UNSUPPORTED(fmt::format(
                    "pt/preint: table colours reach {:.3g} (a cell's emitted colour above 1): an "
                    "8-bit table and the fragment path (register combiners clamp to [0, 1], as "
                    "does the fixed-function path) cannot carry it; use lut=float on a float "
                    "framebuffer",
                    std::max({table->scale[0], table->scale[1], table->scale[2]})));
        // The quantised texture depends only on the table and the upload knobs: built once.
        texture =
            cachedTableTextures(
                table, L.storage == TableStorage::Float ? "pt-float" : "pt-rgba8", rq.profile.tex,
                [&] {
                    const auto fmtTex = L.storage == TableStorage::Float
                                            ? raster::TexFormat::RGBA32F
                                            : raster::TexFormat::RGBA8;
                    auto tex = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D, fmtTex,
                                                                 L.nFront, L.nBack, L.nLength);
                    std::vector<float> texels(table->rgba.size());
                    for (size_t i = 0; i < texels.size(); ++i)
                        texels[i] = static_cast<float>(table->rgba[i]);
                    tex->uploadFloat(texels, rq.profile.tex);
                    return TextureList{tex};
                })
                .front();
    }
    double tauMax = 0.0;
    int expSize = 0;
    if (method == PtMethod::Stein) {
        for (const TfPoint& p : rq.tf.points()) tauMax = std::max(tauMax, p.tau);
        if (!(tauMax > 0.0)) tauMax = 1.0;
        expSize = var.getInt("exp_size");
        // Texel (i, j) holds 1 − exp(−tau_i·l_j), tau_i = tauMax·i/(n−1), l_j = lMax·j/(n−1).
        texture = std::make_shared<raster::Texture>(raster::TexTarget::Tex2D, raster::TexFormat::I8,
                                                    expSize, expSize);
        std::vector<float> texels(static_cast<size_t>(expSize) * static_cast<size_t>(expSize));
        for (int j = 0; j < expSize; ++j)
            for (int i = 0; i < expSize; ++i) {
                const double tau = tauMax * i / (expSize - 1), l = lMax * j / (expSize - 1);
                texels[static_cast<size_t>(j) * static_cast<size_t>(expSize) +
                       static_cast<size_t>(i)] = static_cast<float>(-std::expm1(-tau * l));
            }
        texture->uploadFloat(texels, rq.profile.tex);
    }
    st.tablesSeconds = since(t0);

    // ---- classify and build the fans (CPU work, as the papers did) ------------------------
    t0 = Clock::now();
    const glm::dmat4 vp = rq.camera.viewProjection();
    const bool persp = rq.camera.projection == Projection::Perspective;
    const glm::dvec3 eye = rq.camera.eye, dir = rq.camera.viewDir();
    const size_t nd = drawList.size();
    // The fan arrays (~40 MB for Blunt Fin) are reused from one frame to the next
    // (ScratchPool); every element the draw reads is written below (tets behind the eye get
    // zeros).
    static ScratchPool<FanArrays> pool;
    const ScratchPool<FanArrays>::Lease lease = pool.acquire();
    FanArrays& fa = *lease;
    fa.pos.resize(nd * 5 * 3);
    fa.color.resize(method != PtMethod::Preint ? nd * 5 * 4 : 0);
    fa.tex.resize(method != PtMethod::Classic ? nd * 5 * 3 : 0);
    fa.triCount.resize(nd);
    fa.tri.resize(nd);
    fa.ptClass.resize(nd);
    const TableLayout* L = table ? &table->layout : nullptr;
    parallelFor(nd, 1024, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            std::array<glm::dvec3, 4> p;
            std::array<double, 4> sv;
            std::array<glm::dvec4, 4> clip;
            if (!gatherTet(mesh, drawList[i], vp, p, sv, clip)) {
                fa.triCount[i] = 0;  // counted below; its five vertices are drawn by no index
                fa.ptClass[i] = 0;
                std::fill_n(fa.pos.begin() + std::ptrdiff_t(i * 15), 15, 0.0);
                if (!fa.color.empty())
                    std::fill_n(fa.color.begin() + std::ptrdiff_t(i * 20), 20, 0.0);
                if (!fa.tex.empty()) std::fill_n(fa.tex.begin() + std::ptrdiff_t(i * 15), 15, 0.0);
                continue;
            }
            const PtFan fan = classifyTet(p, sv, clip, persp, eye, dir);
            fa.triCount[i] = static_cast<uint8_t>(fan.triangleCount);
            fa.tri[i] = fan.triangle;
            fa.ptClass[i] = static_cast<uint8_t>(fan.ptClass);
            for (size_t k = 0; k < 5; ++k) {
                const PtVertex& pv = fan.vertex[k];
                double* P = &fa.pos[(i * 5 + k) * 3];
                if (method == PtMethod::Preint) {
                    // Projected on the CPU to NDC with w = 1, so the device interpolates the
                    // texture coordinates screen-linearly (as Röttger et al. did).
                    const glm::dvec4 c = vp * glm::dvec4(pv.position, 1.0);
                    P[0] = c.x / c.w;
                    P[1] = c.y / c.w;
                    P[2] = c.z / c.w;
                } else {
                    P[0] = pv.position.x;
                    P[1] = pv.position.y;
                    P[2] = pv.position.z;
                }
                if (method == PtMethod::Classic) {
                    const TfSample f = rq.tf.evaluate(pv.sFront), g = rq.tf.evaluate(pv.sBack);
                    const double tau = 0.5 * (f.tau + g.tau);
                    const double alpha =
                        pv.thickness > 0.0 ? -std::expm1(-tau * pv.thickness) : 0.0;
                    double* C = &fa.color[(i * 5 + k) * 4];
                    C[0] = 0.5 * (f.r + g.r) * alpha;
                    C[1] = 0.5 * (f.g + g.g) * alpha;
                    C[2] = 0.5 * (f.b + g.b) * alpha;
                    C[3] = alpha;
                } else if (method == PtMethod::Stein) {
                    const TfSample f = rq.tf.evaluate(pv.sFront), g = rq.tf.evaluate(pv.sBack);
                    double* C = &fa.color[(i * 5 + k) * 4];
                    C[0] = 0.5 * (f.r + g.r);
                    C[1] = 0.5 * (f.g + g.g);
                    C[2] = 0.5 * (f.b + g.b);
                    C[3] = 1.0;
                    // Texel-centre coordinates of (mean tau, thickness): affine, so
                    // interpolating them interpolates the two quantities.
                    const double n = expSize;
                    double* T = &fa.tex[(i * 5 + k) * 3];
                    T[0] =
                        (std::clamp(0.5 * (f.tau + g.tau) / tauMax, 0.0, 1.0) * (n - 1) + 0.5) / n;
                    T[1] = (std::clamp(pv.thickness / lMax, 0.0, 1.0) * (n - 1) + 0.5) / n;
                    T[2] = 0.0;
                } else {
                    double* T = &fa.tex[(i * 5 + k) * 3];
                    T[0] = L->sCoord(pv.sFront, L->nFront);
                    T[1] = L->sCoord(pv.sBack, L->nBack);
                    T[2] = L->lengthCoord(pv.thickness);
                }
            }
        }
    });
    std::vector<uint32_t>& indices = fa.indices;
    buildFanIndices(fa.triCount, fa.tri, fa.ptClass, st, indices);
    st.splitSeconds = since(t0);

    // ---- device state and draw ----------------------------------------------------------
    const auto tSetup = Clock::now();
    pipeline::Device dev(rq.profile);
    dev.resize(rq.camera.width, rq.camera.height);
    dev.clear({rq.background[0], rq.background[1], rq.background[2], rq.background[3]});
    dev.setMvp(method == PtMethod::Preint ? glm::dmat4(1.0) : vp);
    raster::BlendState blend;
    blend.enabled = true;
    blend.srcRgb = blend.srcAlpha = raster::BlendFactor::One;
    blend.dstRgb = blend.dstAlpha = raster::BlendFactor::OneMinusSrcAlpha;
    dev.setBlend(blend);
    pipeline::VertexArrays va;
    va.count = nd * 5;
    va.set(pipeline::kAttribPosition, fa.pos.data(), 3);
    if (method != PtMethod::Preint) va.set(pipeline::kAttribColor0, fa.color.data(), 4);
    if (method != PtMethod::Classic) {
        raster::SamplerState smp;
        smp.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
                    raster::WrapMode::ClampToEdge};
        smp.minFilter = smp.magFilter = raster::TexFilter::Linear;
        dev.bindTexture(0, texture, smp);
        if (combiners) {
            dev.setFragmentStage(std::make_shared<pipeline::NvFragmentStage>(
                ptCombinerSetup(method == PtMethod::Stein), rq.profile));
        } else {
            dev.setTexEnv(0, method == PtMethod::Stein ? pipeline::TexEnvMode::Modulate
                                                       : pipeline::TexEnvMode::Replace);
            dev.enableTexture(0, true);
        }
        va.set(pipeline::kAttribTex0, fa.tex.data(), 3);
    }
    st.setupSeconds = since(tSetup);
    const auto tDevice = Clock::now();
    st.draw = dev.draw(va, indices);
    Image img = dev.readBack();
    st.deviceSeconds = since(tDevice);
    st.drawSeconds = since(t0);
    return img;
}

}  // namespace tetrast::tetra::detail
