// `tetrast eval combiners SETUP_FILE`: runs one fragment through the register
// combiners of an nvparse `!!RC1.0` setup in a precision profile and prints the final colour
// and every register a general stage wrote, as numbers and as raw combiner codes k (value
// k/S, S = 2^(combiner.bits−1) − 1: k/255 for the 9-bit default).
//   --profile gf3|nv3x|nv40|exact   --set combiner.round=write_truncate (any profile knob)
//   --reg NAME=r,g,b,a  NAME ∈ tex0..tex3, col0, col1, fog, const0, const1 (the constants
//   override the script's global CONSTANT_COLOR0/1). Missing components default to (0,0,0,1),
//   registers not given are 0. Values are loaded as the hardware loads them (quantised to the
//   combiner grid: CombinerProgram::quantize).
//   --json: one JSON object.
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
#include "pipeline/combiners.h"
#include "pipeline/profile.h"

namespace tetrast::cli {
namespace {

using nlohmann::json;
using pipeline::CombReg;

struct EvalCombinersOptions {
    std::string file;
    std::string profile = "gf3";
    std::vector<std::string> sets;
    std::vector<std::string> regs;
    bool json = false;
};

// nvparse register names, in register-file order.
const char* regName(CombReg r) {
    return static_cast<int>(r) < pipeline::kCombRegs ? pipeline::kCombRegNvparseNames.name(r) : "?";
}

const char* roundName(pipeline::CombRound r) { return pipeline::kCombRoundNames.name(r); }

void runEvalCombiners(const EvalCombinersOptions& o) {
    pipeline::Profile profile = pipeline::Profile::preset(o.profile);
    for (const std::string& s : o.sets) profile.setKnobAssignment(s);
    const std::string src = readFile(o.file, "combiner setup");
    pipeline::CombinerSetup setup = pipeline::parseRegisterCombiners(src, o.file);

    std::array<std::array<double, 4>, pipeline::kCombRegs> given{};
    std::array<bool, pipeline::kCombRegs> isGiven{};
    for (const std::string& a : o.regs) {
        auto [name, value] = splitAssign(a, "--reg");
        int idx = -1;
        for (int r = 0; r < pipeline::kCombRegs; ++r)
            if (name == regName(static_cast<CombReg>(r))) idx = r;
        const CombReg reg = static_cast<CombReg>(idx);
        if (idx < 0 || reg == CombReg::Zero || reg == CombReg::Spare0 || reg == CombReg::Spare1)
            throw UsageError(fmt::format(
                "--reg: unknown register '{}' (tex0..tex3, col0, col1, fog, const0, const1)",
                name));
        given[size_t(idx)] = parseVector(value, "--reg " + name);
        isGiven[size_t(idx)] = true;
    }
    if (isGiven[size_t(CombReg::Constant0)]) setup.constant0 = given[size_t(CombReg::Constant0)];
    if (isGiven[size_t(CombReg::Constant1)]) setup.constant1 = given[size_t(CombReg::Constant1)];

    const pipeline::CombinerProgram prog = pipeline::CombinerProgram::compile(setup, profile);
    const bool fixed = prog.fixedPoint();
    pipeline::CombinerQuadRegs<double> regs{};
    for (int r = 0; r < pipeline::kCombRegs; ++r) {
        if (!isGiven[size_t(r)]) continue;
        raster::QuadColor<double> c;
        for (int l = 0; l < 4; ++l) {
            c.r[l] = given[size_t(r)][0];
            c.g[l] = given[size_t(r)][1];
            c.b[l] = given[size_t(r)][2];
            c.a[l] = given[size_t(r)][3];
        }
        prog.load(regs, static_cast<CombReg>(r), c);
    }
    const pipeline::CombinerQuadRegs<double> inputs = regs;
    raster::QuadColor<double> out;
    prog.run(regs, out);

    struct Row {
        std::string name;
        std::array<double, 4> v;
    };
    auto rowOf = [](const pipeline::CombinerQuadRegs<double>& rr, int r) {
        return std::array<double, 4>{rr.v[r][0][0], rr.v[r][1][0], rr.v[r][2][0], rr.v[r][3][0]};
    };
    std::vector<Row> rows, inRows;
    rows.push_back({"out", {out.r[0], out.g[0], out.b[0], out.a[0]}});
    for (int r = 0; r < pipeline::kCombRegs; ++r) {
        if (prog.writeMask() & (1u << r))
            rows.push_back({regName(static_cast<CombReg>(r)), rowOf(regs, r)});
        if (isGiven[size_t(r)] && r != int(CombReg::Constant0) && r != int(CombReg::Constant1))
            inRows.push_back({regName(static_cast<CombReg>(r)), rowOf(inputs, r)});
    }
    const std::string arith = fixed
                                  ? fmt::format("fixed {}-bit k/{}, {}", profile.combiner.bits,
                                                prog.gridScale(), roundName(profile.combiner.round))
                                  : std::string("binary64 (float)");
    std::vector<std::string> reads;
    for (int r = 0; r < pipeline::kCombRegs; ++r)
        if (prog.readMask() & (1u << r)) reads.push_back(regName(static_cast<CombReg>(r)));

    if (o.json) {
        json registers = json::object(), raw = json::object(), in = json::object();
        for (const Row& row : rows) {
            json a = json::array(), b = json::array();
            for (double x : row.v) {
                a.push_back(jsonNumber(x));
                b.push_back(fixed ? json(prog.rawOf(x)) : json(nullptr));
            }
            registers[row.name] = a;
            raw[row.name] = b;
        }
        for (const Row& row : inRows) {
            json a = json::array();
            for (double x : row.v) a.push_back(jsonNumber(x));
            in[row.name] = a;
        }
        json j;
        j["registers"] = registers;  // "out" = the final combiner's colour
        j["raw"] = raw;
        j["inputs"] = in;
        j["reads"] = reads;
        j["profile"] = profile.name;
        j["arith"] = fixed ? "fixed" : "float";
        j["bits"] = profile.combiner.bits;
        j["scale"] = prog.gridScale();
        j["round"] = roundName(profile.combiner.round);
        j["general_combiners"] = setup.numGeneral;
        std::printf("%s\n", j.dump().c_str());
        return;
    }
    std::printf("%s: %d general combiner%s, profile %s, %s\n", o.file.c_str(), setup.numGeneral,
                setup.numGeneral == 1 ? "" : "s", profile.name.c_str(), arith.c_str());
    std::string readList;
    for (const std::string& r : reads) readList += (readList.empty() ? "" : " ") + r;
    std::printf("reads: %s\n", readList.empty() ? "(nothing)" : readList.c_str());
    for (const Row& row : rows) {
        std::string nums, rawText;
        for (double x : row.v) {
            nums += fmt::format(" {:>12.9g}", x);
            if (fixed) rawText += fmt::format(" {:>5}", prog.rawOf(x));
        }
        std::printf("%-7s%s%s%s\n", row.name.c_str(), nums.c_str(), fixed ? "  | raw" : "",
                    rawText.c_str());
    }
}

}  // namespace

void addEvalCombinersCommand(CLI::App& eval) {
    auto o = std::make_shared<EvalCombinersOptions>();
    CLI::App* c = eval.add_subcommand(
        "combiners", "run one fragment through an nvparse !!RC1.0 register-combiner setup");
    c->add_option("setup", o->file, "!!RC1.0 setup file")->required();
    c->add_option("--profile", o->profile, "precision profile: gf3, nv3x, nv40 or exact");
    c->add_option("--set", o->sets, "profile knob NAME=VALUE (e.g. combiner.bits=10)");
    c->add_option("--reg", o->regs,
                  "register input NAME=r,g,b,a (tex0..tex3, col0, col1, fog, const0, const1)");
    c->add_flag("--json", o->json, "print one JSON object");
    const auto batch = addBatchOptions(c);
    c->callback([o, c, batch] {
        if (!runBatchIfRequested(c, "combiners", *batch)) runEvalCombiners(*o);
    });
}

}  // namespace tetrast::cli
