// `tetrast eval vp PROGRAM_FILE`: runs a vertex program (!!VP1.0, !!VP1.1,
// !!VSP1.0, !!ARBvp1.0) on one vertex in a precision profile and prints every written output
// register as numbers and as hex bit patterns — the tool for precision experiments.
//   --profile gf3|nv3x|nv40|exact   --set vp.rcp=approx22 (any profile knob)
//   --attrib v[3]=x,y,z,w  (also v[COL0], 3, COL0, vertex.color, vertex.attrib[3], ...)
//   --param c[4]=x,y,z,w   (also 4, program.env[4]; program.local[4] sets a local)
//   --track c[0]=mvp[.inverse|.transpose|.invtrans] with --modelview/--projection m00,...,m33
//   --json   --disasm (print the decoded program)
// Component values are decimal numbers, hex floats (-0x1p-60), inf/-inf/nan, or binary32
// bit patterns (0x3f800000).
// Missing components default to (0, 0, 0, 1).  A state program prints the c[] it wrote.
#include <fmt/format.h>

#include <charconv>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "apps/tetrast/commands.h"
#include "apps/tetrast/eval_args.h"
#include "apps/tetrast/eval_batch.h"
#include "core/error.h"
#include "pipeline/profile.h"
#include "pipeline/vertex_program.h"
#include "raster/fp32.h"

namespace tetrast::cli {
namespace {

using nlohmann::json;
using pipeline::VpVec4;

struct EvalVpOptions {
    std::string file;
    std::string profile = "gf3";
    std::vector<std::string> sets;
    std::vector<std::string> attribs;
    std::vector<std::string> params;
    std::vector<std::string> tracks;
    std::string modelview, projection;
    bool json = false;
    bool disasm = false;
};

int attribIndex(const std::string& name) {
    static const std::pair<const char*, int> kArb[] = {
        {"vertex.position", 0}, {"vertex.weight", 1},        {"vertex.normal", 2},
        {"vertex.color", 3},    {"vertex.color.primary", 3}, {"vertex.color.secondary", 4},
        {"vertex.fogcoord", 5}, {"vertex.texcoord", 8}};
    for (auto [n, i] : kArb)
        if (name == n) return i;
    std::string inner = name;
    if (auto b = bracketed(name, "v")) return *b >= 0 && *b < 16 ? *b : -1;
    if (name.size() > 3 && name.compare(0, 2, "v[") == 0 && name.back() == ']')
        inner = name.substr(2, name.size() - 3);
    for (int a = 0; a < pipeline::kVpAttribs; ++a)
        if (inner == pipeline::attribName(a) && a != 6 && a != 7) return a;
    if (auto n = parseIndex(inner)) return *n >= 0 && *n < 16 ? *n : -1;
    if (auto b = bracketed(name, "vertex.attrib")) return *b >= 0 && *b < 16 ? *b : -1;
    if (auto b = bracketed(name, "vertex.texcoord")) return *b >= 0 && *b < 8 ? 8 + *b : -1;
    return -1;
}

pipeline::VpMat4 parseMatrix(const std::string& text, const std::string& option) {
    std::stringstream ss(text);
    std::string part;
    std::vector<double> v;
    while (std::getline(ss, part, ',')) v.push_back(parseComponent(part, option));
    if (v.size() != 16)
        throw UsageError(fmt::format("{}: expected 16 comma-separated values (row-major), got {}",
                                     option, v.size()));
    pipeline::VpMat4 m{};
    for (size_t r = 0; r < 4; ++r)
        for (size_t c = 0; c < 4; ++c) m[r][c] = v[r * 4 + c];
    return m;
}

// --attrib NAME=x,y,z,w: the vertex attributes (missing components and attributes
// (0, 0, 0, 1)).
std::array<VpVec4, pipeline::kVpAttribs> parseAttribs(const std::vector<std::string>& args) {
    std::array<VpVec4, pipeline::kVpAttribs> attribs{};
    for (auto& a : attribs) a = {0, 0, 0, 1};
    for (const std::string& a : args) {
        auto [name, value] = splitAssign(a, "--attrib");
        const int idx = attribIndex(name);
        if (idx < 0)
            throw UsageError(
                fmt::format("--attrib: unknown attribute '{}' (v[0..15], v[OPOS], "
                            "OPOS, vertex.position, vertex.attrib[n], ...)",
                            name));
        attribs[size_t(idx)] = parseVector(value, "--attrib " + name);
    }
    return attribs;
}

// --param NAME=x,y,z,w: program parameters (c[n], program.env[n]) and program locals.
void parseParams(const std::vector<std::string>& args, pipeline::VertexProgram& prog,
                 pipeline::VpParameterState& params) {
    for (const std::string& p : args) {
        auto [name, value] = splitAssign(p, "--param");
        const VpVec4 v = parseVector(value, "--param " + name);
        std::optional<int> idx;
        bool local = false;
        if (auto b = bracketed(name, "c")) idx = b;
        if (auto b = bracketed(name, "program.env")) idx = b;
        if (auto b = bracketed(name, "program.local")) {
            idx = b;
            local = true;
        }
        if (!idx) idx = parseIndex(name);
        if (!idx || *idx < 0 || *idx >= pipeline::kVpParams)
            throw UsageError(fmt::format(
                "--param: '{}' is not c[0..95], program.env[0..95] or program.local[0..95]", name));
        if (local) {
            prog.setLocal(*idx, v);
        } else {
            params.set(*idx, v);
        }
    }
}

// --track c[n]=MATRIX[.TRANSFORM]: matrices tracked into c[n..n+3].
void parseTracks(const std::vector<std::string>& args, pipeline::VpParameterState& params) {
    for (const std::string& t : args) {
        auto [name, value] = splitAssign(t, "--track");
        auto idx = bracketed(name, "c");
        if (!idx) idx = parseIndex(name);
        if (!idx || *idx < 0 || *idx >= pipeline::kVpParams || *idx % 4 != 0)
            throw UsageError(
                fmt::format("--track: '{}' must be c[n] with n a multiple of 4", name));
        std::string m = trim(value), mod;
        if (const size_t dot = m.find('.'); dot != std::string::npos) {
            mod = m.substr(dot + 1);
            m = m.substr(0, dot);
        }
        pipeline::VpMatrix which;
        if (m == "mvp") {
            which = pipeline::VpMatrix::Mvp;
        } else if (m == "modelview") {
            which = pipeline::VpMatrix::Modelview;
        } else if (m == "projection") {
            which = pipeline::VpMatrix::Projection;
        } else {
            throw UsageError(
                fmt::format("--track: unknown matrix '{}' (mvp, modelview or projection)", m));
        }
        pipeline::VpMatrixTransform tf = pipeline::VpMatrixTransform::Identity;
        if (mod == "inverse") {
            tf = pipeline::VpMatrixTransform::Inverse;
        } else if (mod == "transpose") {
            tf = pipeline::VpMatrixTransform::Transpose;
        } else if (mod == "invtrans") {
            tf = pipeline::VpMatrixTransform::InverseTranspose;
        } else if (!mod.empty()) {
            throw UsageError(
                fmt::format("--track: unknown transform '{}' (inverse, transpose, invtrans)", mod));
        }
        params.trackMatrix(*idx, which, 0, tf);
    }
}

// Runs the program once and names every register it wrote: the c[] of a state program, else
// the written outputs.
RegisterRows runVertex(pipeline::VpRoutine& routine, const pipeline::DecodedVertexProgram& d,
                       const std::array<VpVec4, pipeline::kVpAttribs>& attribs) {
    RegisterRows rows;
    const auto addRow = [&rows](std::string name, const VpVec4& v) {
        rows.emplace_back(std::move(name), std::vector<double>(v.begin(), v.end()));
    };
    if (d.isStateProgram()) {
        const auto c = routine.runStateProgram(attribs[0]);
        for (size_t i = 0; i < size_t(pipeline::kVpParams); ++i)
            if (d.paramsWritten.test(i)) addRow(fmt::format("c[{}]", i), c[i]);
    } else {
        const auto out = routine.runOne(attribs);
        for (int r = 0; r < pipeline::kVpOutputs; ++r)
            if ((d.outputsWritten >> r) & 1)
                addRow(d.isArb() ? pipeline::arbOutputName(r) : pipeline::outputName(r),
                       out[size_t(r)]);
    }
    return rows;
}

// Profile → program (or its disassembly) → inputs → one run → the register report.
void runEvalVp(const EvalVpOptions& o) {
    pipeline::Profile profile = pipeline::Profile::preset(o.profile);
    for (const std::string& s : o.sets) profile.setKnobAssignment(s);
    const std::string src = readFile(o.file, "program");
    pipeline::VertexProgram prog = pipeline::VertexProgram::assemble(src, o.file);
    const auto& d = prog.decoded();
    if (o.disasm) {
        std::printf("%s", pipeline::disassemble(d).c_str());
        return;
    }
    pipeline::VpParameterState params;
    pipeline::VpMatrixState matrices;
    if (!o.modelview.empty()) matrices.modelview = parseMatrix(o.modelview, "--modelview");
    if (!o.projection.empty()) matrices.projection = parseMatrix(o.projection, "--projection");
    const std::array<VpVec4, pipeline::kVpAttribs> attribs = parseAttribs(o.attribs);
    parseParams(o.params, prog, params);
    parseTracks(o.tracks, params);
    params.updateTracked(matrices);

    pipeline::VpRoutine routine(prog, params, matrices, profile.vp);
    const bool f64 = routine.arith() == pipeline::VpArith::Binary64;
    const char* arith = routine.arith() == pipeline::VpArith::Binary32Rtz   ? "binary32 rtz"
                        : routine.arith() == pipeline::VpArith::Binary32Rne ? "binary32 rne"
                                                                            : "binary64";
    const RegisterRows rows = runVertex(routine, d, attribs);
    const ValueFormat bitsOf = [f64](double x) { return hexBits(x, f64); };
    if (o.json) {
        json j;
        addRegisterJson(j, rows, bitsOf);
        j["profile"] = profile.name;
        j["arith"] = arith;
        j["instructions"] = d.code.size();
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    std::printf("%s: %zu instructions, profile %s, ALU %s\n", o.file.c_str(), d.code.size(),
                profile.name.c_str(), arith);
    size_t width = 4;
    for (const auto& r : rows) width = std::max(width, r.first.size());
    printRegisterRows(
        rows, width,
        [f64](double x) {
            return f64 ? fmt::format("{:.17g}", x) : fmt::format("{:.9g}", static_cast<float>(x));
        },
        bitsOf);
}

}  // namespace

void addEvalCommands(CLI::App& app) {
    CLI::App* eval = app.add_subcommand("eval", "evaluate GPU programs on single inputs");
    eval->require_subcommand(1);
    auto o = std::make_shared<EvalVpOptions>();
    CLI::App* vp = eval->add_subcommand(
        "vp", "run a vertex program (!!VP1.0/1.1, !!VSP1.0, !!ARBvp1.0) on one vertex");
    vp->add_option("program", o->file, "program file")->required();
    vp->add_option("--profile", o->profile, "precision profile: gf3, nv3x, nv40 or exact");
    vp->add_option("--set", o->sets, "profile knob NAME=VALUE (e.g. vp.rcp=approx22)");
    vp->add_option("--attrib", o->attribs,
                   "vertex attribute NAME=x,y,z,w (v[3], v[COL0], vertex.normal, ...)");
    vp->add_option("--param", o->params,
                   "parameter NAME=x,y,z,w (c[4], program.env[4], program.local[4])");
    vp->add_option("--track", o->tracks,
                   "track a matrix into c[n..n+3]: c[0]=mvp (mvp|modelview|projection, "
                   "optional .inverse/.transpose/.invtrans)");
    vp->add_option("--modelview", o->modelview, "modelview matrix, 16 values row-major");
    vp->add_option("--projection", o->projection, "projection matrix, 16 values row-major");
    vp->add_flag("--json", o->json, "print one JSON object");
    vp->add_flag("--disasm", o->disasm, "print the decoded program as text and exit");
    const auto batch = addBatchOptions(vp);
    vp->callback([o, vp, batch] {
        if (!runBatchIfRequested(vp, "vp", *batch)) runEvalVp(*o);
    });
    addEvalTexShaderCommand(*eval);
    addEvalFpCommand(*eval);
    addEvalCombinersCommand(*eval);
}

}  // namespace tetrast::cli
