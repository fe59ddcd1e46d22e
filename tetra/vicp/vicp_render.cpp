// Weiler, Kraus & Ertl 2002 — view-independent cell projection on the
// emulated GeForce3 (vicp/gf3):
//  * the view-independent vertex arrays of tetra/vicp/vicp_data.h, built once per mesh, drawn with
//    back-face culling so that only front faces rasterize (indices in drawing order: all
//    cells, or a visibility order for emission_absorption);
//  * the !!VP1.0 program tetra/programs/vicp_gf3.vp (ray parameters, Fig. 6 placement, edge
//    fix, front scalar, gradient term, length scale, depth cue);
//  * the texture shaders of their Fig. 8 (pipeline::weilerFigure8Setup; stage 2 becomes
//    DOT_PRODUCT_TEXTURE_2D for the 2D tables) on the minimum texture and the pre-integrated
//    table, then the register combiners (pipeline/nv_fragment.h), then the blending of the
//    optical model:
//      emission           2D table (mean c·tau over [s_f, s_b]) × l/q (stage 0) × q/qMax
//                         (primary colour) × constant, additive blending, unsorted;
//      absorption         3D table's opacity, ONE / ONE_MINUS_SRC_ALPHA with black sources
//                         (a product of (1 − α): commutes), unsorted;
//      mip                2D table of the maxima, MAX blend equation, black background;
//      emission_absorption 3D table, back-to-front ONE / ONE_MINUS_SRC_ALPHA in sorted order;
//      isosurface         a 2D table (NEAREST) holding the colour of the first isovalue the
//                         segment crosses (thickened by half a texel) with alpha 1, else
//                         alpha 0; flat shading per tet in the vertex program (ambient + 3
//                         instructions per light) in the primary colour; alpha test + depth
//                         test, unsorted (§5.2);
//      depth cueing       the per-vertex cue in the primary colour multiplies the colour;
//      debug=thickness    stage 0 only: l/qMax as grey, summed over cells (additive).
// and in the per-fragment form of their §8 (vicp/fragment, profiles with ARB_fragment_program):
//  * the same vertex arrays, culling, tables and blending per model, drawn through
//    tetra/programs/vicp_fragment.vp (per vertex the ratio r = N(v)/N(eye) of its opposite
//    face's plane, placed as in Fig. 6, plus the eye vector and the gradient term) and
//    tetra/programs/vicp_fragment.fp (the three ray parameters per fragment, their positive
//    minimum taken exactly, s_b, the table lookup and the model's output colour); no
//    minimum texture, no edge fix, orthographic and perspective cameras.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "pipeline/fragment_program.h"
#include "pipeline/nv_fragment.h"
#include "pipeline/texture_shader.h"
#include "pipeline/vertex_program.h"
#include "raster/texture.h"
#include "tetra/context_caches.h"
#include "tetra/render_detail.h"
#include "tetra/tables/preint.h"
#include "tetra/vicp/vicp_data.h"
#include "tetra/vicp/vicp_program.h"

namespace tetrast::tetra::detail {

namespace {

using pipeline::CombBias;
using pipeline::CombInput;
using pipeline::CombMapping;
using pipeline::CombReg;
using pipeline::CombScale;
using pipeline::CombUsage;

CombInput rgbIn(CombReg r, CombUsage u = CombUsage::Rgb) {
    return {r, CombMapping::UnsignedIdentity, u};
}
CombInput alphaIn(CombReg r) { return {r, CombMapping::UnsignedIdentity, CombUsage::Alpha}; }
CombInput one(CombUsage u) { return {CombReg::Zero, CombMapping::UnsignedInvert, u}; }

// General stage i: SPARE0.rgb = a·b ·scale, SPARE0.a = c·d ·scale.
void mulStage(pipeline::CombinerSetup& s, int i, CombInput a, CombInput b, CombInput c, CombInput d,
              CombScale scale = CombScale::One) {
    pipeline::GeneralCombiner& g = s.general[size_t(i)];
    g.rgb = {};
    g.rgb.a = a;
    g.rgb.b = b;
    g.rgb.c = g.rgb.d = rgbIn(CombReg::Zero);
    g.rgb.abOutput = CombReg::Spare0;
    g.rgb.scale = scale;
    g.alpha = {};
    g.alpha.a = c;
    g.alpha.b = d;
    g.alpha.c = g.alpha.d = alphaIn(CombReg::Zero);
    g.alpha.abOutput = CombReg::Spare0;
    g.alpha.scale = scale;
    s.numGeneral = std::max(s.numGeneral, i + 1);
}

// Appends stages that multiply SPARE0.rgb by k[c] ≥ 0 (per channel): a constant k/S in
// CONSTANT_COLOR0 and S = 2^m through the stages' ×4 / ×2 output scales. Returns the next
// free stage.
int scaleStages(pipeline::CombinerSetup& s, int i, const std::array<double, 3>& k) {
    const double kmax = std::max({k[0], k[1], k[2]});
    if (kmax == 1.0 && k[0] == k[1] && k[1] == k[2]) return i;
    int m = 0;
    while (std::ldexp(1.0, m) < kmax) ++m;
    const double S = std::ldexp(1.0, m);
    s.constant0 = {k[0] / S, k[1] / S, k[2] / S, 1.0};
    mulStage(s, i++, rgbIn(CombReg::Spare0), rgbIn(CombReg::Constant0), alphaIn(CombReg::Spare0),
             one(CombUsage::Alpha),
             m >= 2   ? CombScale::Four
             : m == 1 ? CombScale::Two
                      : CombScale::One);
    m -= std::min(m, 2);
    while (m > 0) {
        if (i >= pipeline::kMaxGeneralCombiners)
            TETRAST_UNSUPPORTED(
                fmt::format("vicp: a colour scale of {} needs more than {} general combiners", kmax,
                            pipeline::kMaxGeneralCombiners));
        mulStage(s, i++, rgbIn(CombReg::Spare0), one(CombUsage::Rgb), alphaIn(CombReg::Spare0),
                 one(CombUsage::Alpha), m >= 2 ? CombScale::Four : CombScale::Two);
        m -= std::min(m, 2);
    }
    return i;
}

// Final combiner: rgb = SPARE0 (through D), alpha = SPARE0.alpha.
void finalSpare0(pipeline::CombinerSetup& s) {
    s.final.a = s.final.b = s.final.c = s.final.e = s.final.f = rgbIn(CombReg::Zero);
    s.final.d = rgbIn(CombReg::Spare0);
    s.final.g = alphaIn(CombReg::Spare0);
}

// Built once per (size, layout, upload rounding) into the context's cache.
std::shared_ptr<const raster::Texture> minimumTexture(MinimumTextureCache& cache, int n,
                                                      pipeline::MinimumTextureLayout lay,
                                                      const raster::TextureKnobs& knobs) {
    return cache.getOrBuild({n, lay, knobs.uploadRound},
                            [&] { return pipeline::makeMinimumTexture(n, lay, knobs); });
}

// Their Fig. 10 table: texel (i, j) at (s_f, s_b) = (sAt(i), sAt(j)) holds the colour of the
// first isovalue met going from s_f to s_b, the interval widened by half a texel at both ends
// (the "thickening" that closes gaps between adjacent cells), alpha 1; alpha 0 elsewhere.
std::vector<float> isoTable(const OpticalParams& optics, const TableLayout& L) {
    const int n = L.nFront;
    const double h = 0.5 * (L.sMax - L.sMin) / (n - 1);
    std::vector<float> t(size_t(n) * size_t(n) * 4, 0.f);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const double sf = L.sAt(i, n), sb = L.sAt(j, n);
            const double lo = std::min(sf, sb) - h, hi = std::max(sf, sb) + h;
            const Isovalue* best = nullptr;
            for (const Isovalue& iso : optics.isovalues) {
                if (!(iso.value > lo && iso.value < hi)) continue;
                // ray order: increasing s when s_f < s_b (the smallest first), else decreasing
                if (!best || (sf <= sb ? iso.value < best->value : iso.value > best->value))
                    best = &iso;
            }
            if (!best) continue;
            float* T = &t[(size_t(j) * size_t(n) + size_t(i)) * 4];
            for (int c = 0; c < 3; ++c)
                T[c] = static_cast<float>(std::clamp(best->color[size_t(c)], 0.0, 1.0));
            T[3] = 1.f;
        }
    return t;
}

raster::SamplerState tableSampler(bool nearest) {
    return clampedSampler(nearest ? raster::TexFilter::Nearest : raster::TexFilter::Linear);
}

// What a vicp draw shares between the two forms: the model's checks, the cells, the vertex
// arrays, the table and the vertex program parameters.
struct VicpDraw {
    VicpKnobs knobs;
    std::string name;  // "vicp/gf3", "vicp/fragment"
    bool iso = false, table3D = false;
    OpticalModel model = OpticalModel::Emission;
    PreparedCells cells;
    std::shared_ptr<const VicpVertexData> data;
    TableLayout L;
    std::shared_ptr<const PreintTable> table;   // null for iso and thickness
    std::shared_ptr<raster::Texture> tableTex;  // null for thickness
    VicpProgramParams pp;
};

void checkRequest(const RenderRequest& rq, VicpDraw& d) {
    const Variant& var = rq.variant;
    d.name = "vicp/" + var.method();
    if (var.method() != "gf3" && var.method() != "fragment")
        throw InputError(fmt::format("{} is not implemented", d.name));
    d.knobs = VicpKnobs::from(var);
    if (d.knobs.gf3)
        requireOrthographic(rq.camera, "vicp/gf3");
    else
        requireFragmentPrograms(rq.profile, "vicp/fragment");
    d.model = rq.optics.model;
    const char* name = d.name.c_str();
    if (rq.optics.lighting)
        throw InputError(
            fmt::format("{}: volume lighting is not available (their §5 has none)", name));
    d.iso = d.model == OpticalModel::Isosurface && !d.knobs.debugThickness;
    if (d.iso && rq.optics.isovalues.empty())
        throw InputError(fmt::format("{} isosurface: no isovalues given", name));
    if (d.model == OpticalModel::Absorption && rq.optics.depthCue)
        throw InputError(fmt::format(
            "{}: depth cueing of the absorption model would scale the optical depth, which a "
            "per-vertex intensity cannot do; remove depth_cue or pick another model",
            name));
    if (d.model == OpticalModel::Mip && !d.knobs.debugThickness &&
        (rq.background[0] != 0 || rq.background[1] != 0 || rq.background[2] != 0 ||
         rq.background[3] != 0))
        throw InputError(
            fmt::format("{} mip: the MAX blend equation needs a black background (§5.1)", name));
    if (!(d.knobs.debugThickness || d.iso || isOrderIndependent(d.model)) &&
        CellKnobs::from(var).sort == "none")
        throw InputError(fmt::format(
            "{}: emission_absorption needs a visibility order (sort=auto, mpvo, ...); unsorted "
            "rendering is for emission, absorption and mip",
            name));
    d.table3D = !d.knobs.debugThickness && (d.model == OpticalModel::Absorption ||
                                            d.model == OpticalModel::EmissionAbsorption);
}

// The pre-integrated table (iso: their Fig. 10 table; thickness: none) as an RGBA8 texture.
void buildTables(const Frame& f, VicpDraw& d) {
    const RenderRequest& rq = f.rq;
    d.L = tableLayout(d.knobs.lut, d.cells);  // RGBA8, uniform length axis
    TableLayout& L = d.L;
    const raster::TextureKnobs& knobs = rq.profile.tex;
    if (d.iso) {
        d.tableTex = std::make_shared<raster::Texture>(raster::TexTarget::Tex2D,
                                                       raster::TexFormat::RGBA8, L.nFront, L.nBack);
        d.tableTex->uploadFloat(isoTable(rq.optics, L), knobs);
    } else if (!d.knobs.debugThickness) {
        d.table = cachedTable(f.caches.tables, rq.tf, rq.optics, L, {});
        TETRAST_CHECK(d.table->is3D == d.table3D);
        // Quantised once per (table, upload knobs), like the PT variants' tables.
        d.tableTex = cachedTableTextures(f.caches.tableTextures, d.table, "vicp-rgba8", knobs, [&] {
                         return TextureList{rgbaTableTexture(*d.table, raster::TexFormat::RGBA8,
                                                             d.table->scale, knobs)};
                     }).front();
    }
}

// The vertex program parameters both forms read (vicp_program.h), before the form's own.
void baseProgramParams(const RenderRequest& rq, VicpDraw& d) {
    VicpProgramParams& pp = d.pp;
    pp.mvp = rq.camera.viewProjection();
    pp.viewDir = rq.camera.viewDir();
    pp.eye = rq.camera.eye;
    pp.perspective = rq.camera.projection == Projection::Perspective;
    pp.depthCue = d.knobs.debugThickness ? std::nullopt : rq.optics.depthCue;
    const TableLayout& L = d.L;
    const double c0 = L.sCoord(L.sMin, L.nFront), c1 = L.sCoord(L.sMax, L.nFront);
    pp.sAlpha = (c1 - c0) / (L.sMax - L.sMin);
    pp.sBeta = c0 - pp.sAlpha * L.sMin;
    const double l0 = L.lengthCoord(0.0), l1 = L.lengthCoord(L.lMax);
    pp.lKappa = (l1 - l0) / L.lMax;
    pp.lBeta = l0;
    if (d.iso) {  // shade = ambient + lights, sent halved (colours clamp to 1), ×2 later
        pp.colorOffset = rq.optics.isoAmbient;
        pp.colorScale = 0.5;
        pp.lights = rq.optics.lights;
    }
}

// vicp/gf3's fragment path: the minimum texture on unit 0, the Fig. 8 texture shaders, the
// table on unit 2 (2D) or 3 (3D), the register combiners.
void bindGf3Path(const Frame& f, VicpDraw& d, pipeline::Device& dev) {
    const RenderRequest& rq = f.rq;
    const pipeline::Profile& prof = rq.profile;
    const OpticalModel model = d.model;
    const bool thickness = d.knobs.debugThickness, iso = d.iso, table3D = d.table3D;
    const pipeline::MinimumTextureLayout minLayout = d.knobs.minimumLayout(prof.ts.version);
    dev.bindTexture(0,
                    minimumTexture(f.caches.minimumTextures, d.knobs.minTex, minLayout, prof.tex),
                    pipeline::minimumTextureSampler());

    VicpProgramParams& pp = d.pp;
    pp.edgeFix = d.knobs.edgeFix;
    pp.big = d.knobs.big;
    if (thickness || model == OpticalModel::Emission) {
        // PRIMARY = q / qMax turns stage 0's l/q into l/qMax
        pp.emissionScale = 1.0 / d.cells.lMax;
        pp.colorOffset = 0.0;
    }

    pipeline::NvFragmentSetup fs;
    pipeline::TextureShaderSetup ts = pipeline::weilerFigure8Setup(minLayout);
    const int tableUnit = table3D ? 3 : 2;
    if (thickness) {
        for (int u = 1; u < 4; ++u) ts.stages[size_t(u)].op = pipeline::TsOp::None;
    } else if (!table3D) {
        ts.stages[2].op = pipeline::TsOp::DotProductTexture2D;
        ts.stages[3].op = pipeline::TsOp::None;
    }
    fs.textureShader = ts;
    pipeline::CombinerSetup& rc = fs.combiners;
    rc.numGeneral = 1;
    const CombReg T0 = pipeline::combTexture(0), TT = pipeline::combTexture(tableUnit);
    const bool cue = pp.depthCue.has_value();
    std::array<double, 3> k{1, 1, 1};
    if (thickness || model == OpticalModel::Emission) {
        // Stage 0: SPARE1 = TEXTURE0 ∘ (1, 0, 0) = l/q in every channel (the RGBA8 minimum
        // texel is (l/q, l/q, 1, 1), the LA8 one (l/q, l/q, l/q, 1)).
        rc.constant1 = {1.0, 0.0, 0.0, 0.0};
        pipeline::GeneralCombiner& g = rc.general[0];
        g.rgb = {};
        g.rgb.a = rgbIn(T0);
        g.rgb.b = rgbIn(CombReg::Constant1);
        g.rgb.c = g.rgb.d = rgbIn(CombReg::Zero);
        g.rgb.abDot = true;
        g.rgb.abOutput = CombReg::Spare1;
        g.alpha = {};
        g.alpha.a = g.alpha.b = g.alpha.c = g.alpha.d = alphaIn(CombReg::Zero);
    }
    if (thickness) {  // l/q · q/qMax, alpha 1
        mulStage(rc, 1, rgbIn(CombReg::Spare1), rgbIn(CombReg::Primary), one(CombUsage::Alpha),
                 one(CombUsage::Alpha));
    } else if (model == OpticalModel::Emission) {
        // mean(c·tau)/scale · l/q · q/qMax (· cue) · scale·qMax; alpha 0 (emission only).
        mulStage(rc, 1, rgbIn(TT), rgbIn(CombReg::Spare1), alphaIn(CombReg::Zero),
                 alphaIn(CombReg::Zero));
        mulStage(rc, 2, rgbIn(CombReg::Spare0), rgbIn(CombReg::Primary), alphaIn(CombReg::Zero),
                 alphaIn(CombReg::Zero));
        for (int c = 0; c < 3; ++c) k[size_t(c)] = d.table->scale[size_t(c)] * d.cells.lMax;
        scaleStages(rc, 3, k);
    } else if (iso) {
        mulStage(rc, 0, rgbIn(TT), rgbIn(CombReg::Primary), alphaIn(TT), one(CombUsage::Alpha),
                 CombScale::Two);
        rc.general[0].alpha.scale = CombScale::One;
    } else if (model == OpticalModel::Absorption) {
        mulStage(rc, 0, rgbIn(CombReg::Zero), rgbIn(CombReg::Zero), alphaIn(TT),
                 one(CombUsage::Alpha));
    } else {  // mip, emission_absorption: the table's RGBA (× cue), colour scale
        mulStage(rc, 0, rgbIn(TT), cue ? rgbIn(CombReg::Primary) : one(CombUsage::Rgb), alphaIn(TT),
                 one(CombUsage::Alpha));
        for (int c = 0; c < 3; ++c) k[size_t(c)] = d.table->scale[size_t(c)];
        scaleStages(rc, 1, k);
    }
    finalSpare0(rc);
    if (d.tableTex) dev.bindTexture(tableUnit, d.tableTex, tableSampler(iso));
    dev.setFragmentStage(std::make_shared<pipeline::NvFragmentStage>(fs, prof));
}

// vicp/fragment's fragment path (their §8): vicp_fragment.fp with the table on unit 0.
void bindFragmentPath(const RenderRequest& rq, const VicpDraw& d, pipeline::Device& dev) {
    const std::string model = d.knobs.debugThickness ? "thickness" : std::string(toString(d.model));
    pipeline::FragmentProgram fprog =
        pipeline::FragmentProgram::assemble(vicpFragmentProgramSource(d.pp.perspective, model),
                                            "vicp_fragment.fp", rq.profile.fp.limits);
    fprog.setLocal(0, {d.pp.lKappa, d.pp.lBeta, 0.0, 0.0});
    pipeline::VpVec4 scale{1.0, 1.0, 1.0, 1.0};
    if (d.knobs.debugThickness)
        scale = {1.0 / d.cells.lMax, 1.0 / d.cells.lMax, 1.0 / d.cells.lMax, 1.0};
    else if (d.iso)
        scale = {2.0, 2.0, 2.0, 1.0};
    else if (d.table)
        for (size_t c = 0; c < 3; ++c) scale[c] = d.table->scale[c];
    fprog.setLocal(1, scale);
    if (d.tableTex) dev.bindTexture(0, d.tableTex, tableSampler(d.iso));
    dev.setFragmentStage(std::make_shared<pipeline::FragmentProgramStage>(
        fprog, pipeline::FpEnvironment(), rq.profile.fp));
}

// The blend (or, for isosurfaces, the alpha and depth tests) of the model: additive for
// emission and the thickness image, MAX for mip, over for the others.
void setBlending(const VicpDraw& d, pipeline::Device& dev) {
    raster::BlendState blend = overBlend();
    if (d.knobs.debugThickness || d.model == OpticalModel::Emission) {
        blend.dstRgb = blend.dstAlpha = raster::BlendFactor::One;
    } else if (d.model == OpticalModel::Mip) {
        blend.equationRgb = blend.equationAlpha = raster::BlendEquation::Max;
        blend.dstRgb = blend.dstAlpha = raster::BlendFactor::One;
    }
    if (d.iso) {  // opaque: alpha test + depth test instead of blending
        blend.enabled = false;
        dev.setAlphaTest({true, raster::CompareFunc::Greater, 0.5f});
        dev.setDepthTest({true, raster::CompareFunc::Less, true});
    }
    dev.setBlend(blend);
}

// Device state both forms share, then the form's fragment path and the vertex program.
void setUpDevice(const Frame& f, VicpDraw& d, pipeline::Device& dev) {
    const RenderRequest& rq = f.rq;
    const pipeline::Profile& prof = rq.profile;
    baseProgramParams(rq, d);
    startDevice(dev, rq);
    dev.setCullFace(raster::CullFace::Back);
    dev.setFrontFace(raster::FrontFace::Ccw);
    setBlending(d, dev);
    if (d.knobs.gf3)
        bindGf3Path(f, d, dev);
    else
        bindFragmentPath(rq, d, dev);
    pipeline::VpParameterState params;
    pipeline::VpMatrixState matrices;
    vicpProgramState(*d.data, d.pp, params, matrices);
    const auto program =
        vicpVertexProgram(f.caches.vicpPrograms, static_cast<int>(d.pp.lights.size()),
                          d.knobs.gf3 ? VicpForm::Gf3 : VicpForm::Fragment);
    dev.setVertexStage(std::make_shared<pipeline::VertexProgramStage>(
        pipeline::VpRoutine(*program, params, matrices, prof.vp), prof.ff.transform));
}

}  // namespace

Image renderVicp(const Frame& f) {
    const RenderRequest& rq = f.rq;
    RenderStats& st = f.st;
    VicpDraw d;
    checkRequest(rq, d);
    d.cells = prepareCells(f, d.knobs.debugThickness || d.iso || isOrderIndependent(d.model));
    {
        PhaseTimer t(st.prepareSeconds);
        d.data = cachedVicpVertexData(f.caches.vicpData, *rq.mesh, d.knobs.layout);
    }
    {
        PhaseTimer t(st.tablesSeconds);
        buildTables(f, d);
    }

    const auto t0 = Clock::now();  // draw: set-up and the device
    pipeline::Device dev(rq.profile, &f.caches.deviceScratch);
    {
        PhaseTimer t(st.setupSeconds);
        setUpDevice(f, d, dev);
    }
    const VicpVertexData& data = *d.data;
    pipeline::VertexArrays va;
    va.count = data.tetCount * kVicpVerticesPerTet;
    va.set(pipeline::kAttribPosition, data.pos.data(), 4);
    va.set(pipeline::kAttribTex0, data.tex.data(), 4);
    va.set(pipeline::kAttribColor0, data.col.data(), 4);
    va.set(pipeline::kAttribNormal, data.nrm.data(), 3);
    std::vector<uint32_t> indices;
    indices.reserve(d.cells.drawList.size() * kVicpVerticesPerTet);
    for (uint32_t t : d.cells.drawList)
        for (uint32_t i = 0; i < kVicpVerticesPerTet; ++i)
            indices.push_back(t * kVicpVerticesPerTet + i);
    st.tetsDrawn = d.cells.drawList.size();
    return drawFrame(dev, va, indices, st, t0);
}

}  // namespace tetrast::tetra::detail
