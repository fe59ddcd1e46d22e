// Weiler, Kraus & Ertl 2002 — view-independent cell projection (issue 10; papers.md §1) on the
// emulated GeForce3 (vicp/gf3):
//  * the view-independent vertex arrays of tetra/vicp_data.h, built once per mesh, drawn with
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
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "core/error.h"
#include "pipeline/nv_fragment.h"
#include "pipeline/texture_shader.h"
#include "pipeline/vertex_program.h"
#include "raster/texture.h"
#include "tetra/preint.h"
#include "tetra/render_detail.h"
#include "tetra/vicp_data.h"
#include "tetra/vicp_program.h"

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

std::shared_ptr<const raster::Texture> minimumTexture(int n, pipeline::MinimumTextureLayout lay,
                                                      const raster::TextureKnobs& knobs) {
    // Built once per (size, layout, upload rounding): the only knob the upload reads.
    struct Entry {
        int n;
        pipeline::MinimumTextureLayout layout;
        raster::FixRound round;
        std::shared_ptr<const raster::Texture> tex;
    };
    static std::mutex mu;
    static std::vector<Entry> cache;
    std::lock_guard<std::mutex> lock(mu);
    for (const Entry& e : cache)
        if (e.n == n && e.layout == lay && e.round == knobs.uploadRound) return e.tex;
    auto tex = std::make_shared<const raster::Texture>(pipeline::makeMinimumTexture(n, lay, knobs));
    cache.push_back({n, lay, knobs.uploadRound, tex});
    if (cache.size() > 4) cache.erase(cache.begin());
    return tex;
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

}  // namespace

Image renderVicp(const RenderRequest& rq, RenderStats& st) {
    const TetMesh& mesh = *rq.mesh;
    const Variant& var = rq.variant;
    if (var.method() != "gf3")
        throw InputError(fmt::format("vicp/{} is not implemented yet", var.method()));
    requireOrthographic(rq.camera, "vicp/gf3");
    const bool thickness = var.get("debug") == "thickness";
    const OpticalModel model = rq.optics.model;
    if (rq.optics.lighting)
        throw InputError("vicp/gf3: volume lighting is not available (their §5 has none)");
    const bool iso = model == OpticalModel::Isosurface && !thickness;
    if (iso && rq.optics.isovalues.empty())
        throw InputError("vicp/gf3 isosurface: no isovalues given");
    if (model == OpticalModel::Absorption && rq.optics.depthCue)
        throw InputError(
            "vicp/gf3: depth cueing of the absorption model would scale the optical depth, which "
            "a per-vertex intensity cannot do; remove depth_cue or pick another model");
    if (model == OpticalModel::Mip && !thickness &&
        (rq.background[0] != 0 || rq.background[1] != 0 || rq.background[2] != 0 ||
         rq.background[3] != 0))
        throw InputError("vicp/gf3 mip: the MAX blend equation needs a black background (§5.1)");
    const bool orderIndependent = thickness || iso || isOrderIndependent(model);
    if (!orderIndependent && var.get("sort") == "none")
        throw InputError(
            "vicp/gf3: emission_absorption needs a visibility order (sort=auto, mpvo, ...); "
            "unsorted rendering is for emission, absorption and mip");

    const PreparedCells cells = prepareCells(rq, orderIndependent, st);
    auto t0 = Clock::now();
    const VicpLayout layout = parseVicpLayout(var.get("layout"));
    const std::shared_ptr<const VicpVertexData> data = cachedVicpVertexData(mesh, layout);
    st.prepareSeconds += since(t0);

    // ---- tables --------------------------------------------------------------------------
    t0 = Clock::now();
    const pipeline::Profile& prof = rq.profile;
    const std::string minFmt = var.get("min_format");
    const pipeline::MinimumTextureLayout minLayout =
        minFmt == "la8"        ? pipeline::MinimumTextureLayout::La8
        : minFmt == "rgba8"    ? pipeline::MinimumTextureLayout::Rgba8BlueOne
        : prof.ts.version >= 3 ? pipeline::MinimumTextureLayout::La8
                               : pipeline::MinimumTextureLayout::Rgba8BlueOne;
    const auto minTex = minimumTexture(var.getInt("min_tex"), minLayout, prof.tex);
    TableLayout L;
    L.nFront = L.nBack = var.getInt("lut_size");
    L.nLength = var.getInt("lut_length");
    L.sMin = cells.sMin;
    L.sMax = cells.sMax;
    L.lMax = cells.lMax;
    L.storage = TableStorage::Rgba8;
    const bool table3D =
        model == OpticalModel::Absorption || model == OpticalModel::EmissionAbsorption;
    std::shared_ptr<const PreintTable> table;
    std::shared_ptr<raster::Texture> tableTex;
    if (iso) {
        tableTex = std::make_shared<raster::Texture>(raster::TexTarget::Tex2D,
                                                     raster::TexFormat::RGBA8, L.nFront, L.nBack);
        tableTex->uploadFloat(isoTable(rq.optics, L), prof.tex);
    } else if (!thickness) {
        table = cachedTable(rq.tf, rq.optics, L, {});
        const int nl = table3D ? L.nLength : 1;
        tableTex = std::make_shared<raster::Texture>(
            table3D ? raster::TexTarget::Tex3D : raster::TexTarget::Tex2D, raster::TexFormat::RGBA8,
            L.nFront, L.nBack, nl);
        std::vector<float> texels(table->rgba.size());
        for (size_t i = 0; i < texels.size(); ++i)
            texels[i] = static_cast<float>(table->rgba[i] / table->scale[i % 4]);
        tableTex->uploadFloat(texels, prof.tex);
    }
    st.tablesSeconds = since(t0);

    // ---- program parameters ----------------------------------------------------------------
    t0 = Clock::now();
    VicpProgramParams pp;
    pp.mvp = rq.camera.viewProjection();
    pp.viewDir = rq.camera.viewDir();
    pp.eye = rq.camera.eye;
    pp.edgeFix = var.get("edge_fix") == "on";
    pp.big = var.getNumber("big");
    pp.depthCue = thickness ? std::nullopt : rq.optics.depthCue;
    {
        const double c0 = L.sCoord(L.sMin, L.nFront), c1 = L.sCoord(L.sMax, L.nFront);
        pp.sAlpha = (c1 - c0) / (L.sMax - L.sMin);
        pp.sBeta = c0 - pp.sAlpha * L.sMin;
        const double l0 = L.lengthCoord(0.0), l1 = L.lengthCoord(L.lMax);
        pp.lKappa = (l1 - l0) / L.lMax;
        pp.lBeta = l0;
    }
    if (iso) {  // shade = ambient + lights, sent halved (colours clamp to 1), ×2 in the combiners
        pp.colorOffset = rq.optics.isoAmbient;
        pp.colorScale = 0.5;
        pp.lights = rq.optics.lights;
    }
    const bool lengthFromPrimary = thickness || model == OpticalModel::Emission;
    if (lengthFromPrimary) {  // PRIMARY = q / qMax turns stage 0's l/q into l/qMax
        pp.emissionScale = 1.0 / cells.lMax;
        pp.colorOffset = 0.0;
    }
    pipeline::VpParameterState params;
    pipeline::VpMatrixState matrices;
    vicpProgramState(*data, pp, params, matrices);

    // ---- fragment path: texture shaders + register combiners ---------------------------------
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
        for (int c = 0; c < 3; ++c) k[size_t(c)] = table->scale[size_t(c)] * cells.lMax;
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
        for (int c = 0; c < 3; ++c) k[size_t(c)] = table->scale[size_t(c)];
        scaleStages(rc, 1, k);
    }
    finalSpare0(rc);

    // ---- device -------------------------------------------------------------------------------
    pipeline::Device dev(prof);
    dev.resize(rq.camera.width, rq.camera.height);
    dev.clear({rq.background[0], rq.background[1], rq.background[2], rq.background[3]});
    dev.setCullFace(raster::CullFace::Back);
    dev.setFrontFace(raster::FrontFace::Ccw);
    raster::BlendState blend;
    blend.enabled = true;
    if (thickness || model == OpticalModel::Emission) {
        blend.srcRgb = blend.srcAlpha = raster::BlendFactor::One;
        blend.dstRgb = blend.dstAlpha = raster::BlendFactor::One;
    } else if (model == OpticalModel::Mip) {
        blend.equationRgb = blend.equationAlpha = raster::BlendEquation::Max;
        blend.srcRgb = blend.srcAlpha = blend.dstRgb = blend.dstAlpha = raster::BlendFactor::One;
    } else {
        blend.srcRgb = blend.srcAlpha = raster::BlendFactor::One;
        blend.dstRgb = blend.dstAlpha = raster::BlendFactor::OneMinusSrcAlpha;
    }
    if (iso) {  // opaque: alpha test + depth test instead of blending
        blend.enabled = false;
        dev.setAlphaTest({true, raster::CompareFunc::Greater, 0.5f});
        dev.setDepthTest({true, raster::CompareFunc::Less, true});
    }
    dev.setBlend(blend);
    dev.bindTexture(0, minTex, pipeline::minimumTextureSampler());
    if (tableTex) {
        raster::SamplerState smp;
        smp.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
                    raster::WrapMode::ClampToEdge};
        smp.minFilter = smp.magFilter =
            iso ? raster::TexFilter::Nearest : raster::TexFilter::Linear;
        dev.bindTexture(tableUnit, tableTex, smp);
    }
    dev.setVertexStage(std::make_shared<pipeline::VertexProgramStage>(
        pipeline::VpRoutine(vicpVertexProgram(static_cast<int>(pp.lights.size())), params, matrices,
                            prof.vp),
        prof.ff.transform));
    dev.setFragmentStage(std::make_shared<pipeline::NvFragmentStage>(fs, prof));

    pipeline::VertexArrays va;
    va.count = data->tetCount * kVicpVerticesPerTet;
    va.set(pipeline::kAttribPosition, data->pos.data(), 4);
    va.set(pipeline::kAttribTex0, data->tex.data(), 4);
    va.set(pipeline::kAttribColor0, data->col.data(), 4);
    va.set(pipeline::kAttribNormal, data->nrm.data(), 3);
    std::vector<uint32_t> indices;
    indices.reserve(cells.drawList.size() * kVicpVerticesPerTet);
    for (uint32_t t : cells.drawList)
        for (uint32_t i = 0; i < kVicpVerticesPerTet; ++i)
            indices.push_back(t * kVicpVerticesPerTet + i);
    st.tetsDrawn = cells.drawList.size();
    st.draw = dev.draw(va, indices);
    Image img = dev.readBack();
    st.drawSeconds = since(t0);
    return img;
}

}  // namespace tetrast::tetra::detail
