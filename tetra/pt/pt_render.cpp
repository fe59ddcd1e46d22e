// The Projected Tetrahedra variants on the emulated device:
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
//    interpolated screen-linearly as they did, into the 3D pre-integrated table
//    (tetra/tables/preint.h), the fetched RGBA is the fragment colour, same blending.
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
#include "tetra/context_caches.h"
#include "tetra/pt/arrays.h"
#include "tetra/pt/pt_classify.h"
#include "tetra/render_detail.h"
#include "tetra/tables/preint.h"

namespace tetrast::tetra::detail {

namespace {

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

void checkModel(const PtKnobs& k, const Variant& var, const OpticalParams& optics) {
    const OpticalModel model = optics.model;
    if (model != OpticalModel::EmissionAbsorption &&
        !(k.method == PtMethod::Preint && model == OpticalModel::Absorption))
        throw InputError(fmt::format(
            "pt/{} renders emission_absorption{}; model '{}' is not available for it", var.method(),
            k.method == PtMethod::Preint ? " and absorption" : "", toString(model)));
    if (optics.depthCue || optics.lighting)
        throw InputError("pt: depth cueing and lighting are not available for the PT variants yet");
}

// What the fans read from the tables phase.
struct PtTables {
    std::shared_ptr<const PreintTable> table;  // preint
    std::shared_ptr<raster::Texture> texture;  // stein, preint
    double tauMax = 0.0;                       // stein: the exponential texture's tau range
    int expSize = 0;
};

// pt/preint: the 3D pre-integrated table (context cache) and its RGBA8 or float texture.
void preintTable(const Frame& f, const PtKnobs& k, const PreparedCells& cells, PtTables& out) {
    const RenderRequest& rq = f.rq;
    const TableLayout L = tableLayout(k.lut, cells);
    // The fan interpolates the table coordinate of l between the thick vertex and the
    // silhouette (l = 0): exact when the coordinate is affine in l, i.e. uniform only. A
    // log or exp2 axis interpolated this way under-reads every interior thickness (on the
    // demo scene: RMSE 0.27 against the reference), and two HILO16 lookups need a fragment
    // program: the registry offers pt/preint neither (pt/kraus draws both).
    TETRAST_CHECK(L.axis == LengthAxis::Uniform && L.storage != TableStorage::Hilo16);
    TableOptions opt;
    opt.build = k.lut.build;
    if (k.combiners() && L.storage == TableStorage::Float)
        TETRAST_UNSUPPORTED(
            "pt/preint with lut=float and path=combiners (texture shaders have no result "
            "type for float textures; use path=fixed or auto)");
    out.table = cachedTable(f.caches.tables, rq.tf, rq.optics, L, opt);
    const PreintTable& table = *out.table;
    for (int c = 0; c < 3; ++c)
        if (L.storage != TableStorage::Float && table.scale[static_cast<size_t>(c)] > 1.0)
            TETRAST_UNSUPPORTED(fmt::format(
                "pt/preint: table colours reach {:.3g} (a cell's emitted colour above 1): an "
                "8-bit table and the fragment path (register combiners clamp to [0, 1], as "
                "does the fixed-function path) cannot carry it; use lut=float on a float "
                "framebuffer",
                std::max({table.scale[0], table.scale[1], table.scale[2]})));
    // The quantised texture depends only on the table and the upload knobs: built once.
    const bool isFloat = L.storage == TableStorage::Float;
    out.texture =
        cachedTableTextures(
            f.caches.tableTextures, out.table, isFloat ? "pt-float" : "pt-rgba8", rq.profile.tex,
            [&] {
                return TextureList{rgbaTableTexture(
                    table, isFloat ? raster::TexFormat::RGBA32F : raster::TexFormat::RGBA8,
                    {1, 1, 1, 1}, rq.profile.tex)};
            })
            .front();
}

// pt/stein: texel (i, j) holds 1 − exp(−tau_i·l_j), tau_i = tauMax·i/(n−1), l_j = lMax·j/(n−1).
void steinTexture(const Frame& f, const PtKnobs& k, const PreparedCells& cells, PtTables& out) {
    const RenderRequest& rq = f.rq;
    const double lMax = cells.lMax;
    for (const TfPoint& p : rq.tf.points()) out.tauMax = std::max(out.tauMax, p.tau);
    if (!(out.tauMax > 0.0)) out.tauMax = 1.0;
    const double tauMax = out.tauMax;
    const int expSize = out.expSize = k.expSize;
    out.texture = std::make_shared<raster::Texture>(raster::TexTarget::Tex2D, raster::TexFormat::I8,
                                                    expSize, expSize);
    std::vector<float> texels(static_cast<size_t>(expSize) * static_cast<size_t>(expSize));
    for (int j = 0; j < expSize; ++j)
        for (int i = 0; i < expSize; ++i) {
            const double tau = tauMax * i / (expSize - 1), l = lMax * j / (expSize - 1);
            texels[static_cast<size_t>(j) * static_cast<size_t>(expSize) + static_cast<size_t>(i)] =
                static_cast<float>(-std::expm1(-tau * l));
        }
    out.texture->uploadFloat(texels, rq.profile.tex);
}

// The five vertices of slot i: position (preint: projected to NDC on the CPU), colour
// (classic, stein) and texture coordinates (stein, preint).
struct FanWriter {
    const RenderRequest& rq;
    const PtKnobs& k;
    const PtTables& tables;
    const glm::dmat4& vp;
    double lMax;
    FanArrays& fa;

    void vertex(size_t i, size_t k5, const PtVertex& pv) const {
        double* P = &fa.pos[(i * 5 + k5) * 3];
        if (k.method == PtMethod::Preint) {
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
        if (k.method == PtMethod::Classic)
            classic(&fa.color[(i * 5 + k5) * 4], pv);
        else if (k.method == PtMethod::Stein)
            stein(&fa.color[(i * 5 + k5) * 4], &fa.tex[(i * 5 + k5) * 3], pv);
        else
            preint(&fa.tex[(i * 5 + k5) * 3], pv);
    }
    // Shirley–Tuchman: mean colour and extinction of the front and back points, opacity
    // 1 − exp(−tau·l), premultiplied.
    void classic(double* C, const PtVertex& pv) const {
        const TfSample f = rq.tf.evaluate(pv.sFront), g = rq.tf.evaluate(pv.sBack);
        const double tau = 0.5 * (f.tau + g.tau);
        const double alpha = pv.thickness > 0.0 ? -std::expm1(-tau * pv.thickness) : 0.0;
        C[0] = 0.5 * (f.r + g.r) * alpha;
        C[1] = 0.5 * (f.g + g.g) * alpha;
        C[2] = 0.5 * (f.b + g.b) * alpha;
        C[3] = alpha;
    }
    // Stein et al.: the mean colour, and texel-centre coordinates of (mean tau, thickness):
    // affine, so interpolating them interpolates the two quantities.
    void stein(double* C, double* T, const PtVertex& pv) const {
        const TfSample f = rq.tf.evaluate(pv.sFront), g = rq.tf.evaluate(pv.sBack);
        C[0] = 0.5 * (f.r + g.r);
        C[1] = 0.5 * (f.g + g.g);
        C[2] = 0.5 * (f.b + g.b);
        C[3] = 1.0;
        const double n = tables.expSize;
        T[0] = (std::clamp(0.5 * (f.tau + g.tau) / tables.tauMax, 0.0, 1.0) * (n - 1) + 0.5) / n;
        T[1] = (std::clamp(pv.thickness / lMax, 0.0, 1.0) * (n - 1) + 0.5) / n;
        T[2] = 0.0;
    }
    // Röttger et al.: (s_front, s_back, l) as table coordinates.
    void preint(double* T, const PtVertex& pv) const {
        const TableLayout& L = tables.table->layout;
        T[0] = L.sCoord(pv.sFront, L.nFront);
        T[1] = L.sCoord(pv.sBack, L.nBack);
        T[2] = L.lengthCoord(pv.thickness);
    }
};

// Classifies every drawn cell and writes its fan (CPU work, as the papers did), then the
// index list.
void buildFans(const Frame& f, const PtKnobs& k, const PreparedCells& cells, const PtTables& tables,
               FanArrays& fa) {
    const RenderRequest& rq = f.rq;
    const glm::dmat4 vp = rq.camera.viewProjection();
    const bool persp = rq.camera.projection == Projection::Perspective;
    const glm::dvec3 eye = rq.camera.eye, dir = rq.camera.viewDir();
    const size_t nd = cells.drawList.size();
    fa.pos.resize(nd * 5 * 3);
    fa.color.resize(k.method != PtMethod::Preint ? nd * 5 * 4 : 0);
    fa.tex.resize(k.method != PtMethod::Classic ? nd * 5 * 3 : 0);
    fa.triCount.resize(nd);
    fa.tri.resize(nd);
    fa.ptClass.resize(nd);
    const FanWriter w{rq, k, tables, vp, cells.lMax, fa};
    forEachProjectedCell(
        *rq.mesh, cells.drawList, vp,
        [&](size_t i, const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& sv,
            const std::array<glm::dvec4, 4>& clip) {
            const PtFan fan = classifyTet(p, sv, clip, persp, eye, dir);
            fa.triCount[i] = static_cast<uint8_t>(fan.triangleCount);
            fa.tri[i] = fan.triangle;
            fa.ptClass[i] = static_cast<uint8_t>(fan.ptClass);
            for (size_t v = 0; v < 5; ++v) w.vertex(i, v, fan.vertex[v]);
        },
        [&](size_t i) {
            fa.triCount[i] = 0;  // counted below; its five vertices are drawn by no index
            fa.ptClass[i] = 0;
            std::fill_n(fa.pos.begin() + std::ptrdiff_t(i * 15), 15, 0.0);
            if (!fa.color.empty()) std::fill_n(fa.color.begin() + std::ptrdiff_t(i * 20), 20, 0.0);
            if (!fa.tex.empty()) std::fill_n(fa.tex.begin() + std::ptrdiff_t(i * 15), 15, 0.0);
        });
    buildFanIndices(fa.triCount, fa.tri, fa.ptClass, f.st, fa.indices);
}

// The device: MVP (identity for preint's pre-projected positions), over blending, and the
// fragment path — texture shader + combiners or the fixed-function texture environment.
void setUpDevice(const Frame& f, const PtKnobs& k, const PtTables& tables, FanArrays& fa,
                 pipeline::Device& dev, pipeline::VertexArrays& va) {
    const RenderRequest& rq = f.rq;
    startDevice(dev, rq);
    dev.setMvp(k.method == PtMethod::Preint ? glm::dmat4(1.0) : rq.camera.viewProjection());
    dev.setBlend(overBlend());
    va.count = fa.triCount.size() * 5;
    va.set(pipeline::kAttribPosition, fa.pos.data(), 3);
    if (k.method != PtMethod::Preint) va.set(pipeline::kAttribColor0, fa.color.data(), 4);
    if (k.method == PtMethod::Classic) return;
    dev.bindTexture(0, tables.texture, clampedSampler(raster::TexFilter::Linear));
    if (k.combiners()) {
        dev.setFragmentStage(std::make_shared<pipeline::NvFragmentStage>(
            ptCombinerSetup(k.method == PtMethod::Stein), rq.profile));
    } else {
        dev.setTexEnv(0, k.method == PtMethod::Stein ? pipeline::TexEnvMode::Modulate
                                                     : pipeline::TexEnvMode::Replace);
        dev.enableTexture(0, true);
    }
    va.set(pipeline::kAttribTex0, fa.tex.data(), 3);
}

}  // namespace

Image renderPt(const Frame& f) {
    const RenderRequest& rq = f.rq;
    RenderStats& st = f.st;
    const PtKnobs k = PtKnobs::from(rq.variant, rq.profile);
    checkModel(k, rq.variant, rq.optics);
    const PreparedCells cells = prepareCells(f, isOrderIndependent(rq.optics.model));

    PtTables tables;
    {
        PhaseTimer t(st.tablesSeconds);
        if (k.method == PtMethod::Preint) preintTable(f, k, cells, tables);
        if (k.method == PtMethod::Stein) steinTexture(f, k, cells, tables);
    }

    const auto t0 = Clock::now();  // draw: the CPU per-cell work, set-up and the device
    const ScratchPool<FanArrays>::Lease lease = f.caches.fanArrays.acquire();
    FanArrays& fa = *lease;
    {
        PhaseTimer t(st.splitSeconds);
        buildFans(f, k, cells, tables, fa);
    }
    pipeline::Device dev(rq.profile, &f.caches.deviceScratch);
    pipeline::VertexArrays va;
    {
        PhaseTimer t(st.setupSeconds);
        setUpDevice(f, k, tables, fa, dev, va);
    }
    return drawFrame(dev, va, fa.indices, st, t0);
}

}  // namespace tetrast::tetra::detail
