// `tetrast eval fp PROGRAM_FILE`: runs an ARB fragment program (!!ARBfp1.0) on one
// fragment in a precision profile and prints result.color (and result.depth if written) as
// numbers and as bit patterns of the register format, and whether KIL killed the fragment.
//   --profile gf3|nv3x|nv40|exact (default nv3x)   --set fp.arith=binary16 (any profile knob)
//   --attrib NAME=x,y,z,w   NAME: fragment.color[.primary|.secondary], fragment.texcoord[n],
//                           fragment.fogcoord, fragment.position (the fragment. prefix may be
//                           left out); unset attributes are (0, 0, 0, 1)
//   --env N=x,y,z,w / --local N=x,y,z,w   (N or program.env[N] / program.local[N])
//   --texture UNIT=FILE     a 2D texture from an image file (row 0 of the file at t = 0):
//                           .exr/.pfm/.hdr as RGBA32F NEAREST, anything else RGBA8 LINEAR;
//                           REPEAT wrap
//   --json                  one JSON object, as eval vp, plus "killed": true|false
// The four fragments of the quad the program runs on are identical (derivatives are zero).
#include <fmt/format.h>

#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/tetrast/commands.h"
#include "apps/tetrast/eval_args.h"
#include "apps/tetrast/eval_batch.h"
#include "core/error.h"
#include "core/image.h"
#include "pipeline/fragment_program.h"
#include "pipeline/profile.h"
#include "raster/formats.h"
#include "raster/fp32.h"

namespace tetrast::cli {
namespace {

using nlohmann::json;
using pipeline::FpArith;
using pipeline::VpVec4;

struct EvalFpOptions {
    std::string file;
    std::string profile = "nv3x";
    std::vector<std::string> sets;
    std::vector<std::string> attribs;
    std::vector<std::string> envs, locals;
    std::vector<std::string> textures;
    bool json = false;
};

// fragment.* name (prefix optional) → attribute index, or −1.
int fpAttribIndex(std::string name) {
    if (name.rfind("fragment.", 0) == 0) name = name.substr(9);
    if (name == "color" || name == "color.primary") return 0;
    if (name == "color.secondary") return 1;
    if (name == "fogcoord") return 2;
    if (name == "position") return pipeline::kFpAttribPosition;
    if (name == "texcoord") return 3;
    if (auto b = bracketed(name, "texcoord")) return *b >= 0 && *b < 8 ? 3 + *b : -1;
    return -1;
}

int paramIndex(const std::string& name, const char* kind, const std::string& option) {
    std::optional<int> idx = bracketed(name, std::string("program.") + kind);
    if (!idx) idx = parseIndex(name);
    if (!idx || *idx < 0 || *idx >= pipeline::kFpMaxEnv)
        throw UsageError(fmt::format("{}: '{}' is not N or program.{}[N] with N in 0..{}", option,
                                     name, kind, pipeline::kFpMaxEnv - 1));
    return *idx;
}

// Bit pattern of a register value in its format.
std::string formatBits(double v, FpArith a) {
    switch (a) {
        case FpArith::Binary16:
            return fmt::format("0x{:04x}", raster::encodeHalf(v));
        case FpArith::Fp24:
            return fmt::format("0x{:06x}", raster::encodeFp24(v));
        case FpArith::Binary32:
            return hexBits(v, false);
        case FpArith::Binary64:
            return hexBits(v, true);
    }
    return "?";
}

std::shared_ptr<raster::Texture> loadTexture(const std::string& path,
                                             const raster::TextureKnobs& knobs, bool& isFloat) {
    // A texture holds the file's values as they are (as glTexImage2D uploads them).
    const Image img = readImage(path, AlphaStorage::Stored);
    const std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
    isFloat = ext == ".exr" || ext == ".pfm" || ext == ".hdr";
    auto tex = std::make_shared<raster::Texture>(
        raster::TexTarget::Tex2D, isFloat ? raster::TexFormat::RGBA32F : raster::TexFormat::RGBA8,
        img.width(), img.height());
    tex->uploadFloat(img.data(), knobs);
    return tex;
}

void runEvalFp(const EvalFpOptions& o) {
    pipeline::Profile profile = pipeline::Profile::preset(o.profile);
    for (const std::string& s : o.sets) profile.setKnobAssignment(s);
    const std::string src = readFile(o.file, "program");
    pipeline::FragmentProgram prog =
        pipeline::FragmentProgram::assemble(src, o.file, profile.fp.limits);
    const auto& d = prog.decoded();

    std::array<VpVec4, pipeline::kFpAttribs> attribs{};
    for (auto& a : attribs) a = {0, 0, 0, 1};
    for (const std::string& a : o.attribs) {
        auto [name, value] = splitAssign(a, "--attrib");
        const int idx = fpAttribIndex(name);
        if (idx < 0)
            throw UsageError(fmt::format(
                "--attrib: unknown attribute '{}' (fragment.color[.primary|.secondary], "
                "fragment.texcoord[0..7], fragment.fogcoord, fragment.position)",
                name));
        attribs[size_t(idx)] = parseVector(value, "--attrib " + name);
    }
    pipeline::FpEnvironment env;
    for (const std::string& e : o.envs) {
        auto [name, value] = splitAssign(e, "--env");
        env.set(paramIndex(name, "env", "--env"), parseVector(value, "--env " + name));
    }
    for (const std::string& l : o.locals) {
        auto [name, value] = splitAssign(l, "--local");
        prog.setLocal(paramIndex(name, "local", "--local"), parseVector(value, "--local " + name));
    }
    pipeline::TextureAccess<double> tex;
    std::vector<std::shared_ptr<raster::Texture>> keep;
    for (const std::string& t : o.textures) {
        auto [unitText, path] = splitAssign(t, "--texture");
        const auto unit = parseIndex(unitText);
        if (!unit || *unit < 0 || *unit >= pipeline::kMaxTextureUnits)
            throw UsageError(fmt::format("--texture: unit '{}' is not 0..{}", unitText,
                                         pipeline::kMaxTextureUnits - 1));
        bool isFloat = false;
        keep.push_back(loadTexture(trim(path), profile.tex, isFloat));
        raster::SamplerState ss;
        ss.minFilter = ss.magFilter =
            isFloat ? raster::TexFilter::Nearest : raster::TexFilter::Linear;
        tex.units[size_t(*unit)] = {keep.back().get(),
                                    raster::deriveSampler(*keep.back(), ss, profile.tex,
                                                          raster::TexConsumer::FragmentProgram)};
    }

    const pipeline::FragmentProgramStage stage(prog, env, profile.fp);
    const pipeline::FpOneResult r = pipeline::runFragmentOnce(stage, attribs, tex);
    const FpArith arith = stage.arith();

    RegisterRows rows;
    rows.emplace_back("result.color", std::vector<double>(r.color.begin(), r.color.end()));
    if (d.writesDepth) rows.emplace_back("result.depth", std::vector<double>{r.depth});
    const ValueFormat bitsOf = [arith](double x) { return formatBits(x, arith); };
    if (o.json) {
        json j;
        addRegisterJson(j, rows, bitsOf);
        j["profile"] = profile.name;
        j["arith"] = fpArithName(arith);
        j["instructions"] = d.aluInstructions + d.texInstructions;
        j["indirections"] = d.indirections;
        j["killed"] = r.killed;
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    std::printf(
        "%s: %d instructions (%d ALU, %d texture, %d indirections), profile %s, "
        "registers %s\n",
        o.file.c_str(), d.aluInstructions + d.texInstructions, d.aluInstructions, d.texInstructions,
        d.indirections, profile.name.c_str(), fpArithName(arith));
    printRegisterRows(
        rows, 13,
        [arith](double x) {
            return arith == FpArith::Binary64 ? fmt::format("{:.17g}", x)
                                              : fmt::format("{:.9g}", static_cast<float>(x));
        },
        bitsOf);
    std::printf("killed: %s\n", r.killed ? "yes" : "no");
}

}  // namespace

void addEvalFpCommand(CLI::App& eval) {
    auto o = std::make_shared<EvalFpOptions>();
    CLI::App* fp = eval.add_subcommand("fp",
                                       "run an ARB fragment program (!!ARBfp1.0) on one "
                                       "fragment");
    fp->add_option("program", o->file, "program file")->required();
    fp->add_option("--profile", o->profile, "precision profile: gf3, nv3x, nv40 or exact");
    fp->add_option("--set", o->sets, "profile knob NAME=VALUE (e.g. fp.arith=binary16)");
    fp->add_option("--attrib", o->attribs,
                   "fragment attribute NAME=x,y,z,w (fragment.texcoord[1], color, position, ...)");
    fp->add_option("--env", o->envs, "program.env[N]: N=x,y,z,w");
    fp->add_option("--local", o->locals, "program.local[N]: N=x,y,z,w");
    fp->add_option("--texture", o->textures,
                   "UNIT=IMAGE: 2D texture on a unit (.exr RGBA32F NEAREST, else RGBA8 LINEAR)");
    fp->add_flag("--json", o->json, "print one JSON object");
    const auto batch = addBatchOptions(fp);
    fp->callback([o, fp, batch] {
        if (!runBatchIfRequested(fp, "fp", *batch)) runEvalFp(*o);
    });
}

}  // namespace tetrast::cli
