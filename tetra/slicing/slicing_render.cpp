// slicing/tex3d — Venkataraman & Poston 1997 §3 on the emulated device: the carrier's tets
// sorted by their lowest height Z, view-aligned planes Z = ζ_j from back to front, the
// polygon of each plane in each tet of the active window (slice_geometry.h) with corners in
// display position X and texture coordinate x, drawn as a triangle fan through the
// fixed-function transform, D sampled trilinearly from one 3D texture, classified after
// (a dependent 1D lookup) or before (an RGBA8 texture of TF(D)) interpolation, and
// over-blended.
//
// Optics of one slice of thickness δ with TF sample (c, τ): alpha = 1 − exp(−τ·δ) and
// premultiplied colour c·alpha — the emission-absorption integral over a slab of constant
// (c, τ). opacity_correction=on uses the drawn spacing δ (alpha = 1 − (1 − α₀)^(δ/δ₀) with
// α₀ of the sample spacing δ₀: the same number); off keeps α₀ whatever δ is (the paper's).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "pipeline/fragment_program.h"
#include "pipeline/nv_fragment.h"
#include "pipeline/texture_shader.h"
#include "tetra/context_caches.h"
#include "tetra/render_detail.h"
#include "tetra/slicing/slice_geometry.h"
#include "tetra/slicing/volume.h"

namespace tetrast::tetra::detail {

namespace {

using slicing::Carrier;
using slicing::Volume;

struct SlicingDraw {
    SlicingKnobs knobs;
    bool fragmentProgram = false;       // post on a profile with ARB_fragment_program
    double delta = 0, alphaLength = 0;  // spacing of the drawn planes; thickness of the alpha
    std::array<double, 3> colorScale{1, 1, 1};  // table colour = c·alpha / scale (fp path)
};

void checkRequest(const RenderRequest& rq, SlicingDraw& d) {
    if (rq.variant.method() != "tex3d")
        throw InputError(fmt::format("slicing/{} is not implemented", rq.variant.method()));
    if (!rq.volume || !rq.carrier)
        throw InputError(
            "slicing needs a volume: a scene whose mesh source is a regular grid (raw, "
            "structured-points VTK or the grid generator)");
    d.knobs = SlicingKnobs::from(rq.variant);
    if (rq.optics.model != OpticalModel::EmissionAbsorption || rq.optics.lighting ||
        rq.optics.depthCue)
        throw InputError(fmt::format(
            "slicing: only the emission_absorption model without lighting or depth cueing is "
            "implemented (the scene asks for {})",
            toString(rq.optics.model)));
    d.fragmentProgram = d.knobs.classify == SliceClassify::Post && rq.profile.fp.available;
    if (d.knobs.classify == SliceClassify::Post && !d.fragmentProgram) {
        if (d.knobs.tableFloat)
            throw InputError(fmt::format(
                "slicing: tf_table=rgba32f needs a fragment program, which profile '{}' does not "
                "expose (texture shaders have no result type for float textures): use tf_table="
                "rgba8 or profile nv3x, nv40, exact",
                rq.profile.name));
        if (d.knobs.format == slicing::VolumeFormat::Hilo16)
            throw InputError(fmt::format(
                "slicing: volume_format=hilo16 with classify=post needs a fragment program, "
                "which profile '{}' does not expose (DEPENDENT_AR_TEXTURE_2D reads an RGBA "
                "result, not a HILO one): use l8 or a8, or profile nv3x, nv40, exact",
                rq.profile.name));
        if (rq.profile.ts.version < 2)
            throw InputError(fmt::format(
                "slicing: classify=post without a fragment program needs TEXTURE_3D texture "
                "shaders (ts.version >= 2); profile '{}' has ts.version {}: use classify=pre",
                rq.profile.name, rq.profile.ts.version));
    }
}

double smallestSpacing(const Volume& v) {
    return std::min({v.spacing.x, v.spacing.y, v.spacing.z});
}

// (r, g, b, a) premultiplied for scalar s over a slab of thickness `length`.
std::array<double, 4> slab(const TransferFunction& tf, double s, double length) {
    const TfSample t = tf.evaluate(s);
    const double a = -std::expm1(-t.tau * length);
    return {t.r * a, t.g * a, t.b * a, a};
}

// The premultiplied slab colours of the table texels, or of the samples (pre), scaled
// into [0, 1] where the path can scale back (fragment program), else an error.
std::vector<float> classifiedTexels(const RenderRequest& rq, SlicingDraw& d,
                                    const std::vector<double>& scalars) {
    std::vector<std::array<double, 4>> c(scalars.size());
    std::array<double, 3> maxC{0, 0, 0};
    for (size_t i = 0; i < scalars.size(); ++i) {
        c[i] = slab(rq.tf, scalars[i], d.alphaLength);
        for (size_t k = 0; k < 3; ++k) maxC[k] = std::max(maxC[k], c[i][k]);
    }
    for (size_t k = 0; k < 3; ++k)
        if (maxC[k] > 1.0) {
            if (!d.fragmentProgram)
                throw InputError(fmt::format(
                    "slicing: the TF's premultiplied slab colour reaches {} (> 1) at spacing {}; "
                    "only the fragment-program path scales colours: lower the TF colours or the "
                    "spacing, or use classify=post on profile nv3x, nv40, exact",
                    maxC[k], d.alphaLength));
            d.colorScale[k] = maxC[k];
        }
    std::vector<float> texels(scalars.size() * 4);
    for (size_t i = 0; i < scalars.size(); ++i)
        for (size_t k = 0; k < 4; ++k)
            texels[i * 4 + k] = static_cast<float>(k < 3 ? c[i][k] / d.colorScale[k] : c[i][k]);
    return texels;
}

// The TF table: texel i holds the slab colour of the scalar at normalised value (i + ½)/N,
// so a lookup at the normalised sample u reads the TF at u (clamped within half a texel of
// the ends).
std::vector<double> tableScalars(const Volume& v, int n) {
    std::vector<double> s(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i)
        s[size_t(i)] = v.minValue + (i + 0.5) / n * (v.maxValue - v.minValue);
    return s;
}

std::shared_ptr<raster::Texture> tableTexture(const RenderRequest& rq, SlicingDraw& d,
                                              raster::TexTarget target, int w, int h) {
    const std::vector<float> texels =
        classifiedTexels(rq, d, tableScalars(*rq.volume, d.knobs.tableSize));
    auto tex = std::make_shared<raster::Texture>(
        target, d.knobs.tableFloat ? raster::TexFormat::RGBA32F : raster::TexFormat::RGBA8, w, h);
    tex->uploadFloat(texels, rq.profile.tex);
    return tex;
}

const char* fetchComponent(slicing::VolumeFormat f) {
    // fragment-program expansion: L → (L, L, L, 1), A → (0, 0, 0, A), HILO → (hi, lo, 1, 1)
    return f == slicing::VolumeFormat::A8 ? "w" : "x";
}

void bindFragmentProgram(const RenderRequest& rq, SlicingDraw& d, pipeline::Device& dev) {
    const std::string src = fmt::format(
        "!!ARBfp1.0\n"
        "PARAM scale = program.local[0];\n"
        "TEMP d, c;\n"
        "TEX d, fragment.texcoord[0], texture[0], 3D;\n"
        "MOV d.x, d.{};\n"
        "TEX c, d, texture[1], 1D;\n"
        "MUL result.color, c, scale;\n"
        "END\n",
        fetchComponent(d.knobs.format));
    const auto table = tableTexture(rq, d, raster::TexTarget::Tex1D, d.knobs.tableSize, 1);
    pipeline::FragmentProgram fp =
        pipeline::FragmentProgram::assemble(src, "slicing_post.fp", rq.profile.fp.limits);
    fp.setLocal(0, {d.colorScale[0], d.colorScale[1], d.colorScale[2], 1.0});
    const bool nearestTable = d.knobs.tableFloat && !rq.profile.tex.floatLinear;
    dev.bindTexture(
        1, table,
        clampedSampler(nearestTable ? raster::TexFilter::Nearest : raster::TexFilter::Linear));
    dev.setFragmentStage(std::make_shared<pipeline::FragmentProgramStage>(
        fp, pipeline::FpEnvironment(), rq.profile.fp));
}

// GeForce3 post-classification: TEXTURE_3D on unit 0, DEPENDENT_AR_TEXTURE_2D on unit 1
// (s = alpha, t = red of unit 0's texel as the shaders see it: L8 → (1, L), A8 → (A, 1)),
// the final combiner passing TEXTURE1 through.
void bindTextureShaders(const RenderRequest& rq, SlicingDraw& d, pipeline::Device& dev) {
    const bool alpha = d.knobs.format == slicing::VolumeFormat::A8;
    const int n = d.knobs.tableSize;
    const auto table = tableTexture(rq, d, raster::TexTarget::Tex2D, alpha ? n : 1, alpha ? 1 : n);
    dev.bindTexture(1, table, clampedSampler(raster::TexFilter::Linear));
    pipeline::NvFragmentSetup fs;
    pipeline::TextureShaderSetup ts;
    ts.stages[0].op = pipeline::TsOp::Texture3D;
    ts.stages[1].op = pipeline::TsOp::DependentArTexture2D;
    ts.stages[1].previous = 0;
    fs.textureShader = ts;
    pipeline::FinalCombiner& f = fs.combiners.final;
    const pipeline::CombInput zero{};
    f.a = f.b = f.c = f.e = f.f = zero;
    f.d = {pipeline::combTexture(1), pipeline::CombMapping::UnsignedIdentity,
           pipeline::CombUsage::Rgb};
    f.g = {pipeline::combTexture(1), pipeline::CombMapping::UnsignedIdentity,
           pipeline::CombUsage::Alpha};
    dev.setFragmentStage(std::make_shared<pipeline::NvFragmentStage>(fs, rq.profile));
}

void setUpDevice(const RenderRequest& rq, SlicingDraw& d, pipeline::Device& dev) {
    startDevice(dev, rq);
    dev.setMvp(rq.camera.viewProjection());
    dev.setCullFace(raster::CullFace::None);
    dev.setBlend(overBlend());
    const Volume& vol = *rq.volume;
    const raster::SamplerState smp = clampedSampler(raster::TexFilter::Linear);
    if (d.knobs.classify == SliceClassify::Pre) {
        auto tex =
            std::make_shared<raster::Texture>(raster::TexTarget::Tex3D, raster::TexFormat::RGBA8,
                                              int(vol.dims[0]), int(vol.dims[1]), int(vol.dims[2]));
        tex->uploadFloat(classifiedTexels(rq, d, vol.values), rq.profile.tex);
        dev.bindTexture(0, tex, smp);
        dev.enableTexture(0, true);
        dev.setTexEnv(0, pipeline::TexEnvMode::Replace);
        return;
    }
    dev.bindTexture(0, slicing::scalarTexture(vol, d.knobs.format, rq.profile.tex), smp);
    if (d.fragmentProgram)
        bindFragmentProgram(rq, d, dev);
    else
        bindTextureShaders(rq, d, dev);
}

// The frame's geometry: every drawn plane's polygons as fans, back to front.
struct SliceGeometry {
    std::vector<double> pos, tex;  // 3 per vertex
    std::vector<uint32_t> indices;
};

void emitPolygon(const slicing::SlicePolygon& p, SliceGeometry& g) {
    const uint32_t base = uint32_t(g.pos.size() / 3);
    for (int i = 0; i < p.count; ++i)
        for (int c = 0; c < 3; ++c) {
            g.pos.push_back(p.corner[size_t(i)].X[c]);
            g.tex.push_back(p.corner[size_t(i)].x[c]);
        }
    for (int i = 1; i + 1 < p.count; ++i)
        g.indices.insert(g.indices.end(), {base, base + uint32_t(i), base + uint32_t(i) + 1});
}

SliceGeometry sliceCarrier(const Frame& f, SlicingDraw& d) {
    const RenderRequest& rq = f.rq;
    const Carrier& car = *rq.carrier;
    const glm::dvec3 eye = rq.camera.eye, dir = rq.camera.viewDir();
    std::vector<double> z(car.vertices.size());
    for (size_t i = 0; i < z.size(); ++i) z[i] = -glm::dot(car.vertices[i].X - eye, dir);
    std::vector<uint32_t> drawn;
    std::vector<double> zMin, zMax;
    for (uint32_t t = 0; t < car.tets.size(); ++t) {
        if (d.knobs.cull && rq.tf.invisibleOver(car.range[t][0], car.range[t][1])) {
            ++f.st.tetsCulled;
            continue;
        }
        const auto& v = car.tets[t];
        drawn.push_back(t);
        zMin.push_back(std::min({z[v[0]], z[v[1]], z[v[2]], z[v[3]]}));
        zMax.push_back(std::max({z[v[0]], z[v[1]], z[v[2]], z[v[3]]}));
    }
    f.st.tetsDrawn = drawn.size();
    SliceGeometry g;
    if (drawn.empty()) return g;
    const double lo = *std::min_element(zMin.begin(), zMin.end());
    const double hi = *std::max_element(zMax.begin(), zMax.end());
    double delta = d.knobs.sliceSpacing > 0 ? d.knobs.sliceSpacing : smallestSpacing(*rq.volume);
    size_t n = d.knobs.slices > 0 ? size_t(d.knobs.slices) : size_t(std::ceil((hi - lo) / delta));
    if (d.knobs.slices > 0) delta = (hi - lo) / double(n);
    if (n > 1000000)
        throw InputError(
            fmt::format("slicing: {} slices over the depth range {} at spacing {}: at most 1e6", n,
                        hi - lo, delta));
    d.delta = delta;
    slicing::ActiveWindow window(zMin, zMax);
    std::vector<uint32_t> meeting;
    for (size_t j = 0; j < n; j += size_t(d.knobs.every)) {
        const double zeta = lo + (double(j) + 0.5) * delta;
        meeting.clear();
        window.meeting(zeta, meeting);
        ++f.st.slices;
        for (uint32_t w : meeting) {
            const auto& v = car.tets[drawn[w]];
            const slicing::SortedTet st = slicing::sortByHeight(
                {car.vertices[v[0]], car.vertices[v[1]], car.vertices[v[2]], car.vertices[v[3]]},
                {z[v[0]], z[v[1]], z[v[2]], z[v[3]]});
            const slicing::SlicePolygon p = slicing::sliceTet(st, zeta);
            if (p.count == 0) continue;
            ++f.st.slicePolygons;
            emitPolygon(p, g);
        }
    }
    return g;
}

}  // namespace

Image renderSlicing(const Frame& f) {
    const RenderRequest& rq = f.rq;
    RenderStats& st = f.st;
    SlicingDraw d;
    checkRequest(rq, d);
    st.sortMethod = "slices";
    const auto t0 = Clock::now();
    SliceGeometry g;
    {
        PhaseTimer t(st.splitSeconds);
        g = sliceCarrier(f, d);
    }
    st.sliceSpacing = d.delta * d.knobs.every;
    d.alphaLength = d.knobs.opacityCorrection ? st.sliceSpacing : smallestSpacing(*rq.volume);
    pipeline::Device dev(rq.profile, &f.caches.deviceScratch);
    {
        PhaseTimer t(st.setupSeconds);
        setUpDevice(rq, d, dev);
    }
    pipeline::VertexArrays va;
    va.count = g.pos.size() / 3;
    va.set(pipeline::kAttribPosition, g.pos.data(), 3);
    va.set(pipeline::kAttribTex0, g.tex.data(), 3);
    return drawFrame(dev, va, g.indices, st, t0);
}

}  // namespace tetrast::tetra::detail
