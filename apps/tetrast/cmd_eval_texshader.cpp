// `tetrast eval texshader SETUP_FILE`: runs an nvparse `!!TS1.0` texture-shader
// script on one fragment and prints, per stage, the op, its consistency and result type, the
// typed shader result and the texture unit RGBA result (the combiners' TEXTUREi) as numbers
// and bit patterns, plus the kill flag and a replaced depth.
//   --profile gf3|nv3x|nv40|exact   --set ts.version=3 (any profile knob)
//   --tex N=SPEC[@nearest|@linear]  SPEC = an image file (2D RGBA8, file row y = texel row y),
//        generated:min:R (Weiler minimum texture, LA8, R³) or generated:min-rgba:R (RGBA8
//        (m, m, 1, 1)); or one 2D texel of a texture offset format: generated:dsdt:DS,DT
//        (DSDT8), generated:dsdt-mag:DS,DT,MAG (DSDT8_MAG8), generated:dsdt-mag-vib:
//        DS,DT,MAG,VIB (DSDT8_MAG8_INTENSITY8), stored with the profile's upload rounding;
//        CLAMP_TO_EDGE, LINEAR unless @nearest
//   --coord N=s,t,r,q  (missing components default to (0, 0, 0, 1))   --json
// The fragment's four quad lanes get the same inputs; lane 0 is reported.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "apps/tetrast/commands.h"
#include "apps/tetrast/eval_args.h"
#include "apps/tetrast/eval_batch.h"
#include "core/error.h"
#include "core/image.h"
#include "pipeline/profile.h"
#include "pipeline/texture_shader.h"

namespace tetrast::cli {
namespace {

using nlohmann::json;

struct EvalTsOptions {
    std::string file;
    std::string profile = "gf3";
    std::vector<std::string> sets;
    std::vector<std::string> texs;
    std::vector<std::string> coords;
    bool json = false;
};

struct BoundTexture {
    std::shared_ptr<raster::Texture> tex;
    raster::SamplerState sampler;
    std::string spec;
};

int unitIndex(const std::string& name, const std::string& opt, int stages) {
    const auto n = parseIndex(name);
    if (!n || *n >= stages)
        throw UsageError(fmt::format("{}: unit '{}' is not 0..{} (ts.stages = {})", opt, name,
                                     stages - 1, stages));
    return *n;
}

BoundTexture loadTexture(const std::string& specIn, const pipeline::Profile& profile) {
    BoundTexture b;
    b.spec = specIn;
    std::string spec = specIn;
    b.sampler = pipeline::minimumTextureSampler();  // CLAMP_TO_EDGE, LINEAR
    if (const size_t at = spec.rfind('@'); at != std::string::npos) {
        const std::string f = spec.substr(at + 1);
        if (f == "nearest") {
            b.sampler.minFilter = b.sampler.magFilter = raster::TexFilter::Nearest;
        } else if (f != "linear") {
            throw UsageError(
                fmt::format("--tex '{}': unknown filter '@{}' (@nearest or @linear)", specIn, f));
        }
        spec = spec.substr(0, at);
    }
    constexpr std::string_view kGen = "generated:";
    if (spec.rfind(kGen, 0) == 0) {
        const std::string rest = spec.substr(kGen.size());
        const size_t colon = rest.find(':');
        const std::string kind = rest.substr(0, colon);
        if (kind == "dsdt" || kind == "dsdt-mag" || kind == "dsdt-mag-vib") {
            const raster::TexFormat f = kind == "dsdt" ? raster::TexFormat::DSDT8
                                        : kind == "dsdt-mag"
                                            ? raster::TexFormat::DSDT8_MAG8
                                            : raster::TexFormat::DSDT8_MAG8_INTENSITY8;
            const int n = raster::componentCount(f);
            const std::string values = colon == std::string::npos ? "" : rest.substr(colon + 1);
            if (values.empty() ||
                static_cast<int>(std::count(values.begin(), values.end(), ',')) != n - 1)
                throw UsageError(
                    fmt::format("--tex '{}': expected generated:{}:{} ({} comma-separated values)",
                                specIn, kind,
                                n == 2   ? "DS,DT"
                                : n == 3 ? "DS,DT,MAG"
                                         : "DS,DT,MAG,VIB",
                                n));
            const std::array<double, 4> v = parseVector(values, "--tex " + specIn);
            std::vector<float> texel;
            for (int c = 0; c < n; ++c) texel.push_back(static_cast<float>(v[size_t(c)]));
            b.tex = std::make_shared<raster::Texture>(raster::TexTarget::Tex2D, f, 1, 1);
            b.tex->uploadFloat(texel, profile.tex);  // NaN: InputError naming the component
            return b;
        }
        const auto n =
            colon == std::string::npos ? std::nullopt : parseIndex(rest.substr(colon + 1));
        pipeline::MinimumTextureLayout layout;
        if (kind == "min") {
            layout = pipeline::MinimumTextureLayout::La8;
        } else if (kind == "min-rgba") {
            layout = pipeline::MinimumTextureLayout::Rgba8BlueOne;
        } else {
            throw UsageError(
                fmt::format("--tex '{}': unknown generated texture '{}' (min:R, min-rgba:R, "
                            "dsdt:DS,DT, dsdt-mag:DS,DT,MAG or dsdt-mag-vib:DS,DT,MAG,VIB)",
                            specIn, kind));
        }
        if (!n || *n < 1 || *n > 256)
            throw UsageError(fmt::format(
                "--tex '{}': expected generated:{}:R with a resolution R in 1..256", specIn, kind));
        b.tex = std::make_shared<raster::Texture>(
            pipeline::makeMinimumTexture(*n, layout, profile.tex));
        return b;
    }
    // A texture holds the file's values as they are (as glTexImage2D uploads them).
    const Image img = readImage(spec, AlphaStorage::Stored);
    b.tex = std::make_shared<raster::Texture>(raster::TexTarget::Tex2D, raster::TexFormat::RGBA8,
                                              img.width(), img.height());
    std::vector<float> v;
    v.reserve(img.pixelCount() * 4);
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            for (int c = 0; c < 4; ++c) v.push_back(img.pixel(x, y)[c]);
    b.tex->uploadFloat(v, profile.tex);
    return b;
}

template <class Real>
void runEval(const EvalTsOptions& o, const pipeline::Profile& profile,
             const pipeline::TextureShaderProgram& prog, const std::vector<BoundTexture>& texs,
             const std::vector<std::array<double, 4>>& coords) {
    pipeline::TextureAccess<Real> access;
    for (size_t u = 0; u < texs.size(); ++u)
        if (texs[u].tex)
            access.units[u] = {texs[u].tex.get(),
                               raster::deriveSampler(*texs[u].tex, texs[u].sampler, profile.tex)};
    pipeline::FragmentQuad<Real> quad{};
    quad.mask = 0xF;
    for (size_t u = 0; u < coords.size(); ++u)
        for (int c = 0; c < 4; ++c)
            for (int k = 0; k < 4; ++k)
                quad.v[3 + u][c][k] = static_cast<Real>(coords[u][size_t(c)]);
    pipeline::TextureShaderQuadResult<Real> r;
    prog.run(quad, access, r);

    const bool f64 = profile.ts.arith == pipeline::TsArith::Binary64;
    const bool real64 = std::is_same_v<Real, double>;
    auto vec = [](const raster::QuadColor<Real>& c) {
        return std::array<double, 4>{double(c.r[0]), double(c.g[0]), double(c.b[0]),
                                     double(c.a[0])};
    };
    const bool killed = (r.kill & 1u) != 0;
    if (o.json) {
        json stages = json::array();
        for (int i = 0; i < prog.stages(); ++i) {
            json s;
            s["unit"] = i;
            s["op"] = pipeline::toString(prog.setup().stages[size_t(i)].op);
            s["consistent"] = r.consistent[size_t(i)] != 0;
            s["type"] = pipeline::toString(r.type[size_t(i)]);
            json sh = json::array(), shb = json::array(), tx = json::array(), txb = json::array();
            for (double x : vec(r.shader[size_t(i)])) {
                sh.push_back(jsonNumber(x));
                shb.push_back(hexBits(x, real64));
            }
            for (double x : vec(r.tex[size_t(i)])) {
                tx.push_back(jsonNumber(x));
                txb.push_back(hexBits(x, real64));
            }
            s["shader"] = sh;
            s["shader_bits"] = shb;
            s["tex"] = tx;
            s["tex_bits"] = txb;
            stages.push_back(s);
        }
        json j;
        j["profile"] = profile.name;
        j["arith"] = f64 ? "binary64" : "binary32";
        j["stages"] = stages;
        j["kill"] = killed;
        if (r.depthReplaced) {
            j["depth"] = jsonNumber(double(r.depth[0]));
            j["depth_bits"] = hexBits(double(r.depth[0]), real64);
        } else {
            j["depth"] = nullptr;
        }
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    std::printf("%s: profile %s, %d stages, shader math %s, values in %s\n", o.file.c_str(),
                profile.name.c_str(), prog.stages(), f64 ? "binary64" : "binary32",
                real64 ? "binary64" : "binary32");
    auto row = [&](const char* label, const std::array<double, 4>& v) {
        std::string nums, hex;
        for (double x : v) {
            nums += fmt::format(" {:>12}", real64 ? fmt::format("{:.17g}", x)
                                                  : fmt::format("{:.9g}", static_cast<float>(x)));
            hex += " " + hexBits(x, real64);
        }
        std::printf("    %-7s%s  |%s\n", label, nums.c_str(), hex.c_str());
    };
    for (int i = 0; i < prog.stages(); ++i) {
        std::printf("unit %d  %s  %s%s\n", i, pipeline::toString(prog.setup().stages[size_t(i)].op),
                    pipeline::toString(r.type[size_t(i)]),
                    r.consistent[size_t(i)] ? "" : "  (inconsistent: acts as NONE)");
        row("shader", vec(r.shader[size_t(i)]));
        row(fmt::format("tex{}", i).c_str(), vec(r.tex[size_t(i)]));
    }
    std::printf("kill: %s\n", killed ? "yes" : "no");
    if (r.depthReplaced) {
        std::printf("depth: %s  | %s\n", fmt::format("{:.17g}", double(r.depth[0])).c_str(),
                    hexBits(double(r.depth[0]), real64).c_str());
    }
}

void runEvalTexShader(const EvalTsOptions& o) {
    pipeline::Profile profile = pipeline::Profile::preset(o.profile);
    for (const std::string& s : o.sets) profile.setKnobAssignment(s);
    const int stages = profile.ts.stages;
    std::vector<BoundTexture> texs(static_cast<size_t>(stages));
    for (const std::string& t : o.texs) {
        auto [name, value] = splitAssign(t, "--tex");
        const int u = unitIndex(name, "--tex", stages);
        texs[size_t(u)] = loadTexture(trim(value), profile);
    }
    std::vector<std::array<double, 4>> coords(size_t(stages), {0, 0, 0, 1});
    for (const std::string& c : o.coords) {
        auto [name, value] = splitAssign(c, "--coord");
        const int u = unitIndex(name, "--coord", stages);
        coords[size_t(u)] = parseVector(value, "--coord " + name);
    }
    // Usage is checked first, then the script is read.
    const std::string src = readFile(o.file, "texture shader");
    const pipeline::TextureShaderSetup setup =
        pipeline::parseTextureShaderText(src, o.file, stages);
    const pipeline::TextureShaderProgram prog =
        pipeline::TextureShaderProgram::compile(setup, profile);
    if (profile.raster.interp == pipeline::Precision::Binary64) {
        runEval<double>(o, profile, prog, texs, coords);
    } else {
        runEval<float>(o, profile, prog, texs, coords);
    }
}

}  // namespace

void addEvalTexShaderCommand(CLI::App& eval) {
    auto o = std::make_shared<EvalTsOptions>();
    CLI::App* ts = eval.add_subcommand(
        "texshader", "run an nvparse !!TS1.0 texture-shader script on one fragment");
    ts->add_option("setup", o->file, "!!TS1.0 script file")->required();
    ts->add_option("--profile", o->profile, "precision profile: gf3, nv3x, nv40 or exact");
    ts->add_option("--set", o->sets, "profile knob NAME=VALUE (e.g. ts.version=3)");
    ts->add_option("--tex", o->texs,
                   "texture of unit N: N=IMAGE_FILE, N=generated:min:R, N=generated:min-rgba:R, "
                   "N=generated:dsdt:DS,DT, N=generated:dsdt-mag:DS,DT,MAG or "
                   "N=generated:dsdt-mag-vib:DS,DT,MAG,VIB; optional @nearest");
    ts->add_option("--coord", o->coords, "texture coordinates of unit N: N=s,t,r,q");
    ts->add_flag("--json", o->json, "print one JSON object");
    const auto batch = addBatchOptions(ts);
    ts->callback([o, ts, batch] {
        if (!runBatchIfRequested(ts, "texshader", *batch)) runEvalTexShader(*o);
    });
}

}  // namespace tetrast::cli
