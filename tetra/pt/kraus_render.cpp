// pt/kraus — Kraus, Qiao & Ebert 2004, "Projecting Tetrahedra without Rendering Artifacts",
// on the emulated NV3x/NV40 (tetra/render.h):
//  - §2: each visible tet is split on the CPU in object space into 3 or 4 small tets, one
//    per PT triangle (tetra/pt/kraus_split.h); the front triangle of each is drawn with, per
//    vertex, its front point, the back point on the same eye ray and both scalars;
//  - tetra/programs/kraus.vp (ARB_vertex_program) outputs NDC with w = 1 and the attributes
//    divided by clip w (interp=perspective) or not (interp=screen);
//  - tetra/programs/kraus.fp (ARB_fragment_program) divides them back, computes the
//    thickness (exact eye-space distance or |z_b − z_f|), the table coordinate on the
//    uniform or logarithmic length axis (§3, eq. 1), looks the pre-integrated table up (one
//    RGBA8/float lookup or two HILO16 lookups) and optionally dithers the 8-bit output
//    (§4.2, randomized rounding of alpha, or of RGB);
//  - back-to-front ONE / ONE_MINUS_SRC_ALPHA blending into the colour buffer the `fb` knob
//    names (RGBA8, or float buffers where the profile's blend.float allows blending).
// The program texts are resources, cut to the variant by selectProgramText and assembled by
// our own assemblers at every render.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/parallel.h"
#include "pipeline/fragment_program.h"
#include "pipeline/vertex_program.h"
#include "raster/texture.h"
#include "tetra/context_caches.h"
#include "tetra/programs.h"
#include "tetra/pt/arrays.h"
#include "tetra/pt/kraus_split.h"
#include "tetra/render_detail.h"
#include "tetra/tables/preint.h"

namespace tetrast::tetra::detail {

namespace {

pipeline::VpMat4 toRows(const glm::dmat4& m) {
    pipeline::VpMat4 r{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) r[static_cast<size_t>(i)][static_cast<size_t>(j)] = m[j][i];
    return r;
}

// Pseudo-random bytes for the dithering texture (SplitMix64; fixed seed, so every render
// is reproducible).
std::vector<uint8_t> noiseBytes(int size) {
    std::vector<uint8_t> b(static_cast<size_t>(size) * static_cast<size_t>(size) * 4);
    uint64_t x = 0x6b7261757332303aull;  // "kraus20:"
    for (size_t i = 0; i < b.size(); i += 8) {
        uint64_t z = (x += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        z ^= z >> 31;
        for (size_t k = 0; k < 8 && i + k < b.size(); ++k) b[i + k] = uint8_t(z >> (8 * k));
    }
    return b;
}

// The arrays of the CPU split, reused across frames (renderKraus, ScratchPool).
}  // namespace

std::shared_ptr<raster::Texture> krausNoiseTexture() {
    // Fixed bytes: made once, shared read-only by every render.
    static const std::shared_ptr<raster::Texture> t = [] {
        auto n = std::make_shared<raster::Texture>(
            raster::TexTarget::Tex2D, raster::TexFormat::RGBA8, kKrausNoiseSize, kKrausNoiseSize);
        n->uploadRaw(noiseBytes(kKrausNoiseSize));
        return n;
    }();
    return t;
}

KrausPrograms krausPrograms(const Variant& var, const pipeline::Profile& profile) {
    const KrausKnobs k = KrausKnobs::from(var, profile);
    const bool hilo = k.lut.storage == TableStorage::Hilo16;
    KrausPrograms p;
    p.vertex = selectProgramText(programText("kraus.vp"), "kraus.vp", {{"interp", k.interp}});
    p.fragment = selectProgramText(programText("kraus.fp"), "kraus.fp",
                                   {{"interp", k.interp},
                                    {"thickness", k.thickness},
                                    {"scale", k.lut.axisName},
                                    {"lut", hilo ? "hilo" : "single"},
                                    {"dither", k.ditherName}});
    return p;
}

namespace {

void checkRequest(const RenderRequest& rq, const KrausKnobs& k) {
    requireFragmentPrograms(rq.profile, "pt/kraus");
    const OpticalModel model = rq.optics.model;
    if (model != OpticalModel::EmissionAbsorption && model != OpticalModel::Absorption)
        throw InputError(fmt::format(
            "pt/kraus renders emission_absorption and absorption; model '{}' is not available "
            "for it",
            toString(model)));
    if (rq.optics.depthCue || rq.optics.lighting)
        throw InputError("pt/kraus: depth cueing and lighting are not available");
    if (k.dither != KrausDither::None && k.fb != raster::ColorFormat::RGBA8)
        throw InputError(fmt::format(
            "pt/kraus: dither={} rounds to the 8-bit grid of an RGBA8 colour buffer; it cannot "
            "be combined with fb={}",
            k.ditherName, k.fbName));
}

// The table's textures, its values divided by the table's scale: two HILO16 textures (R,G) and
// (B,A), or one RGBA8 / RGBA32F texture.
TextureList krausTextures(const PreintTable& table, const raster::TextureKnobs& knobs) {
    const TableLayout& L = table.layout;
    if (L.storage != TableStorage::Hilo16)
        return {rgbaTableTexture(table,
                                 L.storage == TableStorage::Float ? raster::TexFormat::RGBA32F
                                                                  : raster::TexFormat::RGBA8,
                                 table.scale, knobs)};
    const size_t nTexels = table.rgba.size() / 4;
    TextureList out;
    for (size_t half = 0; half < 2; ++half) {
        auto tex = std::make_shared<raster::Texture>(
            raster::TexTarget::Tex3D, raster::TexFormat::HILO16, L.nFront, L.nBack, L.nLength);
        std::vector<float> texels(nTexels * 2);
        for (size_t i = 0; i < nTexels; ++i)
            for (size_t c = 0; c < 2; ++c)
                texels[i * 2 + c] = static_cast<float>(table.rgba[i * 4 + half * 2 + c] /
                                                       table.scale[half * 2 + c]);
        tex->uploadFloat(texels, knobs);
        out.push_back(std::move(tex));
    }
    return out;
}

struct KrausTables {
    std::shared_ptr<const PreintTable> table;
    TextureList textures;                    // units 0 (and 1 for HILO16)
    std::shared_ptr<raster::Texture> noise;  // unit 2, when dithering
};

KrausTables krausTables(const Frame& f, const KrausKnobs& k, const PreparedCells& cells,
                        const pipeline::Profile& profile) {
    const TableLayout L = tableLayout(k.lut, cells);
    TableOptions opt;
    opt.build = k.lut.build;
    KrausTables t;
    t.table = cachedTable(f.caches.tables, f.rq.tf, f.rq.optics, L, opt);
    // The quantised textures depend only on the table and the upload knobs: built once.
    const char* tag = L.storage == TableStorage::Hilo16  ? "kraus-hilo16"
                      : L.storage == TableStorage::Float ? "kraus-float"
                                                         : "kraus-rgba8";
    t.textures = cachedTableTextures(f.caches.tableTextures, t.table, tag, profile.tex,
                                     [&] { return krausTextures(*t.table, profile.tex); });
    if (k.dither != KrausDither::None) t.noise = krausNoiseTexture();
    return t;
}

// The object-space split of every drawn cell on the CPU (as the paper did), then the index
// list.
void splitCells(const Frame& f, const PreparedCells& cells, KrausArrays& buf) {
    const RenderRequest& rq = f.rq;
    const glm::dmat4 vp = rq.camera.viewProjection();
    const bool persp = rq.camera.projection == Projection::Perspective;
    const glm::dvec3 eye = rq.camera.eye, dir = rq.camera.viewDir();
    const size_t nd = cells.drawList.size();
    buf.front.resize(nd * 5 * 3);
    buf.back.resize(nd * 5 * 3);
    buf.scal.resize(nd * 5 * 2);
    buf.count.resize(nd);
    buf.ptClass.resize(nd);
    buf.piece.resize(nd);
    forEachProjectedCell(
        *rq.mesh, cells.drawList, vp,
        [&](size_t i, const std::array<glm::dvec3, 4>& p, const std::array<double, 4>& sv,
            const std::array<glm::dvec4, 4>& clip) {
            const KrausSplit ks = splitFromFan(classifyTet(p, sv, clip, persp, eye, dir));
            buf.count[i] = static_cast<uint8_t>(ks.count);
            buf.ptClass[i] = static_cast<uint8_t>(ks.ptClass);
            buf.piece[i] = ks.piece;
            for (size_t k = 0; k < 5; ++k) {
                const KrausVertex& kv = ks.vertex[k];
                const size_t j = i * 5 + k;
                for (int c = 0; c < 3; ++c) {
                    buf.front[j * 3 + size_t(c)] = kv.front[c];
                    buf.back[j * 3 + size_t(c)] = kv.back[c];
                }
                buf.scal[j * 2] = kv.sFront;
                buf.scal[j * 2 + 1] = kv.sBack;
            }
        },
        [&](size_t i) {
            buf.count[i] = 0;  // counted below; its five vertices are drawn by no index
            std::fill_n(buf.front.begin() + std::ptrdiff_t(i * 15), 15, 0.0);
            std::fill_n(buf.back.begin() + std::ptrdiff_t(i * 15), 15, 0.0);
            std::fill_n(buf.scal.begin() + std::ptrdiff_t(i * 10), 10, 0.0);
        });
    buildFanIndices(buf.count, buf.piece, buf.ptClass, f.st, buf.indices);
}

// kraus.fp's program.local: 0 the scalar → texel-centre map, 1 the length axis (eq. 1 for
// log), 2 the table's colour scale, 3 the noise texture's texel size.
void setProgramLocals(pipeline::FragmentProgram& fprog, const PreintTable& table) {
    const TableLayout& L = table.layout;
    const double n = L.nFront, ds = L.sMax - L.sMin;
    const double a = (n - 1) / (n * ds);
    fprog.setLocal(0, {a, 0.5 / n - L.sMin * a, 0, 0});
    const double m = L.nLength;
    if (L.axis == LengthAxis::Log)
        fprog.setLocal(1, {1.0 / std::ldexp(L.lMax, 2 - L.nLength), 1.0 / m, 0.5 / m, 0});
    else
        fprog.setLocal(1, {(m - 1) / (m * L.lMax), 0.5 / m, 0, 0});
    fprog.setLocal(2, table.scale);
    fprog.setLocal(3, {1.0 / kKrausNoiseSize, 1.0 / kKrausNoiseSize, 0, 0});
}

// Programs, textures, blending and vertex arrays.
void setUpDevice(const Frame& f, const KrausKnobs& k, const KrausTables& t,
                 const pipeline::Profile& profile, KrausArrays& buf, pipeline::Device& dev,
                 pipeline::VertexArrays& va) {
    const RenderRequest& rq = f.rq;
    const KrausPrograms src = krausPrograms(rq.variant, rq.profile);
    pipeline::VpMatrixState mats;
    mats.modelview = toRows(rq.camera.view());
    mats.projection = toRows(rq.camera.projectionMatrix());
    const pipeline::VertexProgram vprog = pipeline::VertexProgram::assemble(src.vertex, "kraus.vp");
    pipeline::FragmentProgram fprog =
        pipeline::FragmentProgram::assemble(src.fragment, "kraus.fp", profile.fp.limits);
    setProgramLocals(fprog, *t.table);

    startDevice(dev, rq);
    dev.setVertexStage(std::make_shared<pipeline::VertexProgramStage>(
        pipeline::VpRoutine(vprog, pipeline::VpParameterState(), mats, profile.vp),
        profile.ff.transform));
    dev.setFragmentStage(std::make_shared<pipeline::FragmentProgramStage>(
        fprog, pipeline::FpEnvironment(), profile.fp));
    const bool nearest = k.lut.storage == TableStorage::Float && !profile.tex.floatLinear;
    const raster::SamplerState smp =
        clampedSampler(nearest ? raster::TexFilter::Nearest : raster::TexFilter::Linear);
    for (size_t u = 0; u < t.textures.size(); ++u) dev.bindTexture(int(u), t.textures[u], smp);
    if (t.noise) dev.bindTexture(2, t.noise, krausNoiseSampler());
    dev.setBlend(overBlend());
    va.count = buf.count.size() * 5;
    va.set(pipeline::kAttribPosition, buf.front.data(), 3);
    va.set(pipeline::kAttribTex0, buf.back.data(), 3);
    va.set(pipeline::kAttribTex0 + 1, buf.scal.data(), 2);
}

}  // namespace

Image renderKraus(const Frame& f) {
    const RenderRequest& rq = f.rq;
    RenderStats& st = f.st;
    const KrausKnobs k = KrausKnobs::from(rq.variant, rq.profile);
    checkRequest(rq, k);
    pipeline::Profile profile = rq.profile;
    profile.fb.color = k.fb;
    const PreparedCells cells = prepareCells(f, isOrderIndependent(rq.optics.model));

    KrausTables tables;
    {
        PhaseTimer t(st.tablesSeconds);
        tables = krausTables(f, k, cells, profile);
    }

    const auto t0 = Clock::now();  // draw: the CPU split, set-up and the device
    const ScratchPool<KrausArrays>::Lease lease = f.caches.krausArrays.acquire();
    KrausArrays& buf = *lease;
    {
        PhaseTimer t(st.splitSeconds);
        splitCells(f, cells, buf);
    }
    pipeline::Device dev(profile, &f.caches.deviceScratch);
    pipeline::VertexArrays va;
    {
        PhaseTimer t(st.setupSeconds);
        setUpDevice(f, k, tables, profile, buf, dev, va);
    }
    return drawFrame(dev, va, buf.indices, st, t0);
}

}  // namespace tetrast::tetra::detail
