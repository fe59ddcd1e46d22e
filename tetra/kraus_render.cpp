// pt/kraus — Kraus, Qiao & Ebert 2004, "Projecting Tetrahedra without Rendering Artifacts",
// on the emulated NV3x/NV40 (tetra/render.h):
//  - §2: each visible tet is split on the CPU in object space into 3 or 4 small tets, one
//    per PT triangle (tetra/kraus_split.h); the front triangle of each is drawn with, per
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
#include "tetra/kraus_split.h"
#include "tetra/preint.h"
#include "tetra/programs.h"
#include "tetra/render_detail.h"

namespace tetrast::tetra::detail {

namespace {

pipeline::VpMat4 toRows(const glm::dmat4& m) {
    pipeline::VpMat4 r{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) r[static_cast<size_t>(i)][static_cast<size_t>(j)] = m[j][i];
    return r;
}

raster::ColorFormat parseFb(const std::string& s) {
    if (s == "rgba8") return raster::ColorFormat::RGBA8;
    if (s == "rgba16f") return raster::ColorFormat::RGBA16F;
    return raster::ColorFormat::RGBA32F;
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
struct KrausScratch {
    std::vector<double> front, back, scal;
    std::vector<uint8_t> count, ptClass;
    std::vector<FanTriangles> piece;
    std::vector<uint32_t> indices;
};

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

KrausPrograms krausPrograms(const Variant& var) {
    const bool hilo = var.get("lut") == "hilo16";
    KrausPrograms p;
    p.vertex =
        selectProgramText(programText("kraus.vp"), "kraus.vp", {{"interp", var.get("interp")}});
    p.fragment = selectProgramText(programText("kraus.fp"), "kraus.fp",
                                   {{"interp", var.get("interp")},
                                    {"thickness", var.get("thickness")},
                                    {"scale", var.get("lut_scale")},
                                    {"lut", hilo ? "hilo" : "single"},
                                    {"dither", var.get("dither")}});
    return p;
}

Image renderKraus(const RenderRequest& rq, RenderStats& st) {
    const TetMesh& mesh = *rq.mesh;
    const Variant& var = rq.variant;
    const OpticalModel model = rq.optics.model;
    if (model != OpticalModel::EmissionAbsorption && model != OpticalModel::Absorption)
        throw InputError(fmt::format(
            "pt/kraus renders emission_absorption and absorption; model '{}' is not available "
            "for it",
            toString(model)));
    if (rq.optics.depthCue || rq.optics.lighting)
        throw InputError("pt/kraus: depth cueing and lighting are not available");
    pipeline::Profile profile = rq.profile;
    profile.fb.color = parseFb(var.get("fb"));
    const std::string dither = var.get("dither");
    if (dither != "none" && profile.fb.color != raster::ColorFormat::RGBA8)
        throw InputError(fmt::format(
            "pt/kraus: dither={} rounds to the 8-bit grid of an RGBA8 colour buffer; it cannot "
            "be combined with fb={}",
            dither, var.get("fb")));

    const PreparedCells cells = prepareCells(rq, isOrderIndependent(model), st);
    const std::span<const uint32_t> drawList = cells.drawList;

    // ---- tables -------------------------------------------------------------------------
    auto t0 = Clock::now();
    TableLayout L;
    L.nFront = L.nBack = var.getInt("lut_size");
    L.nLength = var.getInt("lut_length");
    L.sMin = cells.sMin;
    L.sMax = cells.sMax;
    L.lMax = cells.lMax;
    L.axis = parseLengthAxis(var.get("lut_scale"));
    L.storage = parseTableStorage(var.get("lut"));
    TableOptions opt;
    opt.build = parseTableBuild(var.get("lut_build"));
    const std::shared_ptr<const PreintTable> table = cachedTable(rq.tf, rq.optics, L, opt);
    // The quantised textures depend only on the table and the upload knobs: built once.
    const char* tag = L.storage == TableStorage::Hilo16  ? "kraus-hilo16"
                      : L.storage == TableStorage::Float ? "kraus-float"
                                                         : "kraus-rgba8";
    const TextureList tables = cachedTableTextures(table, tag, profile.tex, [&] {
        const size_t nTexels = table->rgba.size() / 4;
        TextureList out;
        auto scaled = [&](size_t i, size_t c) {
            return static_cast<float>(table->rgba[i * 4 + c] / table->scale[c]);
        };
        if (L.storage == TableStorage::Hilo16) {
            for (size_t half = 0; half < 2; ++half) {
                auto tex = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D,
                                                             raster::TexFormat::HILO16, L.nFront,
                                                             L.nBack, L.nLength);
                std::vector<float> texels(nTexels * 2);
                for (size_t i = 0; i < nTexels; ++i) {
                    texels[i * 2] = scaled(i, half * 2);
                    texels[i * 2 + 1] = scaled(i, half * 2 + 1);
                }
                tex->uploadFloat(texels, profile.tex);
                out.push_back(std::move(tex));
            }
        } else {
            auto tex = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D,
                                                         L.storage == TableStorage::Float
                                                             ? raster::TexFormat::RGBA32F
                                                             : raster::TexFormat::RGBA8,
                                                         L.nFront, L.nBack, L.nLength);
            std::vector<float> texels(nTexels * 4);
            for (size_t i = 0; i < nTexels; ++i)
                for (size_t c = 0; c < 4; ++c) texels[i * 4 + c] = scaled(i, c);
            tex->uploadFloat(texels, profile.tex);
            out.push_back(std::move(tex));
        }
        return out;
    });
    std::shared_ptr<raster::Texture> noise;
    if (dither != "none") noise = krausNoiseTexture();
    st.tablesSeconds = since(t0);

    // ---- split on the CPU (as the paper did) ------------------------------------------
    t0 = Clock::now();
    const glm::dmat4 vp = rq.camera.viewProjection();
    const bool persp = rq.camera.projection == Projection::Perspective;
    const glm::dvec3 eye = rq.camera.eye, dir = rq.camera.viewDir();
    const size_t nd = drawList.size();
    // The split's arrays (about 40 MB for Blunt Fin) are reused from one frame to the next
    // (ScratchPool). Every element the draw reads is written below (tets behind the eye get
    // zeros).
    static ScratchPool<KrausScratch> pool;
    const ScratchPool<KrausScratch>::Lease lease = pool.acquire();
    KrausScratch& buf = *lease;
    buf.front.resize(nd * 5 * 3);
    buf.back.resize(nd * 5 * 3);
    buf.scal.resize(nd * 5 * 2);
    buf.count.resize(nd);
    buf.ptClass.resize(nd);
    buf.piece.resize(nd);
    std::vector<double>& front = buf.front;
    std::vector<double>& back = buf.back;
    std::vector<double>& scal = buf.scal;
    std::vector<uint8_t>& count = buf.count;
    std::vector<uint8_t>& ptClass = buf.ptClass;
    std::vector<FanTriangles>& piece = buf.piece;
    parallelFor(nd, 1024, [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) {
            std::array<glm::dvec3, 4> p;
            std::array<double, 4> sv;
            std::array<glm::dvec4, 4> clip;
            if (!gatherTet(mesh, drawList[i], vp, p, sv, clip)) {
                count[i] = 0;  // counted below; its five vertices are drawn by no index
                std::fill_n(front.begin() + std::ptrdiff_t(i * 15), 15, 0.0);
                std::fill_n(back.begin() + std::ptrdiff_t(i * 15), 15, 0.0);
                std::fill_n(scal.begin() + std::ptrdiff_t(i * 10), 10, 0.0);
                continue;
            }
            const KrausSplit ks = splitFromFan(classifyTet(p, sv, clip, persp, eye, dir));
            count[i] = static_cast<uint8_t>(ks.count);
            ptClass[i] = static_cast<uint8_t>(ks.ptClass);
            piece[i] = ks.piece;
            for (size_t k = 0; k < 5; ++k) {
                const KrausVertex& kv = ks.vertex[k];
                const size_t j = i * 5 + k;
                for (int c = 0; c < 3; ++c) {
                    front[j * 3 + size_t(c)] = kv.front[c];
                    back[j * 3 + size_t(c)] = kv.back[c];
                }
                scal[j * 2] = kv.sFront;
                scal[j * 2 + 1] = kv.sBack;
            }
        }
    });
    std::vector<uint32_t>& indices = buf.indices;
    buildFanIndices(count, piece, ptClass, st, indices);
    st.splitSeconds = since(t0);

    // ---- programs and device state -------------------------------------------------------
    const auto tSetup = Clock::now();
    const KrausPrograms src = krausPrograms(var);
    pipeline::VpMatrixState mats;
    mats.modelview = toRows(rq.camera.view());
    mats.projection = toRows(rq.camera.projectionMatrix());
    const pipeline::VertexProgram vprog = pipeline::VertexProgram::assemble(src.vertex, "kraus.vp");
    pipeline::FragmentProgram fprog =
        pipeline::FragmentProgram::assemble(src.fragment, "kraus.fp", profile.fp.limits);
    {
        const double n = L.nFront, ds = L.sMax - L.sMin;
        const double a = (n - 1) / (n * ds);
        fprog.setLocal(0, {a, 0.5 / n - L.sMin * a, 0, 0});
        const double m = L.nLength;
        if (L.axis == LengthAxis::Log)
            fprog.setLocal(1, {1.0 / std::ldexp(L.lMax, 2 - L.nLength), 1.0 / m, 0.5 / m, 0});
        else
            fprog.setLocal(1, {(m - 1) / (m * L.lMax), 0.5 / m, 0, 0});
        fprog.setLocal(2, table->scale);
        fprog.setLocal(3, {1.0 / kKrausNoiseSize, 1.0 / kKrausNoiseSize, 0, 0});
    }

    pipeline::Device dev(profile);
    dev.resize(rq.camera.width, rq.camera.height);
    dev.clear({rq.background[0], rq.background[1], rq.background[2], rq.background[3]});
    dev.setVertexStage(std::make_shared<pipeline::VertexProgramStage>(
        pipeline::VpRoutine(vprog, pipeline::VpParameterState(), mats, profile.vp),
        profile.ff.transform));
    dev.setFragmentStage(std::make_shared<pipeline::FragmentProgramStage>(
        fprog, pipeline::FpEnvironment(), profile.fp));
    raster::SamplerState smp;
    smp.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
                raster::WrapMode::ClampToEdge};
    const bool nearest = L.storage == TableStorage::Float && !profile.tex.floatLinear;
    smp.minFilter = smp.magFilter =
        nearest ? raster::TexFilter::Nearest : raster::TexFilter::Linear;
    for (size_t u = 0; u < tables.size(); ++u) dev.bindTexture(int(u), tables[u], smp);
    if (noise) {
        dev.bindTexture(2, noise, krausNoiseSampler());
    }
    raster::BlendState blend;
    blend.enabled = true;
    blend.srcRgb = blend.srcAlpha = raster::BlendFactor::One;
    blend.dstRgb = blend.dstAlpha = raster::BlendFactor::OneMinusSrcAlpha;
    dev.setBlend(blend);
    pipeline::VertexArrays va;
    va.count = nd * 5;
    va.set(pipeline::kAttribPosition, front.data(), 3);
    va.set(pipeline::kAttribTex0, back.data(), 3);
    va.set(pipeline::kAttribTex0 + 1, scal.data(), 2);
    st.setupSeconds = since(tSetup);
    const auto tDevice = Clock::now();
    st.draw = dev.draw(va, indices);
    Image img = dev.readBack();
    st.deviceSeconds = since(tDevice);
    st.drawSeconds = since(t0);
    return img;
}

}  // namespace tetrast::tetra::detail
