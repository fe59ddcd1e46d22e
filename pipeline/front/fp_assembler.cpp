// Assembler for ARB_fragment_program 1.0 (OpenGL-Registry extensions/ARB/ARB_fragment_program.txt
// §3.11.1–3.11.6; docs/pipeline.md §9).  The grammar shared with ARB_vertex_program
// (declarations, parameter bindings, operands, SWZ, slot allocation) is arb::Parser; this file
// adds the fragment attribute and result bindings, the options, the instruction set with _SAT,
// texture instructions, the resource limits and the texture-indirection count.
#include <fmt/format.h>

#include <bitset>
#include <string>
#include <vector>

#include "pipeline/fragment_program.h"
#include "pipeline/front/arb_program_parser.h"

namespace tetrast::pipeline {
namespace {

using arb::Form;
using arb::sourceCount;

struct OpInfo {
    const char* name;
    FpOpcode op;
    Form form;
};

constexpr OpInfo kOps[] = {
    {"ABS", FpOpcode::ABS, Form::Vector1},      {"ADD", FpOpcode::ADD, Form::Binary},
    {"CMP", FpOpcode::CMP, Form::Trinary},      {"COS", FpOpcode::COS, Form::Scalar1},
    {"DP3", FpOpcode::DP3, Form::Binary},       {"DP4", FpOpcode::DP4, Form::Binary},
    {"DPH", FpOpcode::DPH, Form::Binary},       {"DST", FpOpcode::DST, Form::Binary},
    {"EX2", FpOpcode::EX2, Form::Scalar1},      {"FLR", FpOpcode::FLR, Form::Vector1},
    {"FRC", FpOpcode::FRC, Form::Vector1},      {"KIL", FpOpcode::KIL, Form::Kil},
    {"LG2", FpOpcode::LG2, Form::Scalar1},      {"LIT", FpOpcode::LIT, Form::Vector1},
    {"LRP", FpOpcode::LRP, Form::Trinary},      {"MAD", FpOpcode::MAD, Form::Trinary},
    {"MAX", FpOpcode::MAX, Form::Binary},       {"MIN", FpOpcode::MIN, Form::Binary},
    {"MOV", FpOpcode::MOV, Form::Vector1},      {"MUL", FpOpcode::MUL, Form::Binary},
    {"POW", FpOpcode::POW, Form::BinaryScalar}, {"RCP", FpOpcode::RCP, Form::Scalar1},
    {"RSQ", FpOpcode::RSQ, Form::Scalar1},      {"SCS", FpOpcode::SCS, Form::Scalar1},
    {"SGE", FpOpcode::SGE, Form::Binary},       {"SIN", FpOpcode::SIN, Form::Scalar1},
    {"SLT", FpOpcode::SLT, Form::Binary},       {"SUB", FpOpcode::SUB, Form::Binary},
    {"SWZ", FpOpcode::SWZ, Form::Swz},          {"TEX", FpOpcode::TEX, Form::Tex},
    {"TXB", FpOpcode::TXB, Form::Tex},          {"TXP", FpOpcode::TXP, Form::Tex},
    {"XPD", FpOpcode::XPD, Form::Binary},
};

// Reserved words: every instruction (also with _SAT), the statement keywords and the
// binding prefixes (ARB_fragment_program §3.11.2).
std::span<const char* const> reservedWords() {
    static const std::vector<std::string> words = [] {
        std::vector<std::string> w = {"ALIAS",    "ATTRIB",    "END",      "OPTION",  "OUTPUT",
                                      "PARAM",    "TEMP",      "fragment", "program", "result",
                                      "state",    "texture",   "RECT",     "CUBE",    "SHADOW1D",
                                      "SHADOW2D", "SHADOWRECT"};
        for (const OpInfo& o : kOps) {
            w.emplace_back(o.name);
            if (o.form != Form::Kil) w.push_back(std::string(o.name) + "_SAT");
        }
        return w;
    }();
    static const std::vector<const char*> ptrs = [] {
        std::vector<const char*> p;
        for (const std::string& s : words) p.push_back(s.c_str());
        return p;
    }();
    return ptrs;
}

class FpAssembler final : public arb::Parser {
  public:
    FpAssembler(std::string_view src, const std::string& file, size_t start, const FpLimits& limits)
        : Parser(src, file, start, dialect(limits)), limits_(limits) {}

    DecodedFragmentProgram run() {
        const Token endTok = statements();
        prog_.tempsUsed = tempCount();
        if (prog_.fog != FpFog::None) appendFog();
        prog_.params = allocateParameters(
            endTok, [this](size_t instr, int src) -> VpSrc& { return prog_.code[instr].src[src]; });
        return std::move(prog_);
    }

  private:
    static arb::Dialect dialect(const FpLimits& l) {
        arb::Dialect d;
        d.attribKeyword = "fragment";
        d.reserved = reservedWords();
        d.fragment = true;
        d.allowAddress = false;
        d.rgba = true;
        d.maxParamSlots = l.params;
        d.envParams = std::min(l.env, kFpMaxEnv);
        d.localParams = std::min(l.local, kFpMaxEnv);
        d.maxTemps = l.temps;
        return d;
    }

    void option() override {
        lex_.next();
        const Token name = lex_.expectIdentifier("option name");
        const std::string_view n = name.text;
        if (n == "ARB_precision_hint_fastest" || n == "ARB_precision_hint_nicest") {
            const FpPrecisionHint h = n == "ARB_precision_hint_fastest" ? FpPrecisionHint::Fastest
                                                                        : FpPrecisionHint::Nicest;
            if (prog_.hint != FpPrecisionHint::None && prog_.hint != h)
                lex_.fail(name,
                          "ARB_precision_hint_fastest and ARB_precision_hint_nicest exclude each "
                          "other");
            prog_.hint = h;
        } else if (n == "ARB_fog_exp" || n == "ARB_fog_exp2" || n == "ARB_fog_linear") {
            const FpFog f = n == "ARB_fog_exp"    ? FpFog::Exp
                            : n == "ARB_fog_exp2" ? FpFog::Exp2
                                                  : FpFog::Linear;
            if (prog_.fog != FpFog::None && prog_.fog != f)
                lex_.fail(name, "only one of ARB_fog_exp, ARB_fog_exp2, ARB_fog_linear");
            prog_.fog = f;
        } else {
            lex_.fail(name,
                      "unknown option (expected ARB_precision_hint_fastest, "
                      "ARB_precision_hint_nicest, ARB_fog_exp, ARB_fog_exp2 or ARB_fog_linear)");
        }
        lex_.expect(';', "';' after the option");
    }

    int attribBinding(const Token& keyword) override {
        (void)keyword;
        lex_.expect('.', "'.' after fragment");
        const Token b = lex_.expectIdentifier("an attribute binding");
        int index = -1;
        if (b.text == "color") {
            index = 0;
            // fragment.color.primary / .secondary, or a swizzle suffix (fragment.color.x):
            // look one token past the dot.
            if (lex_.peek().is('.')) {
                ProgramLexer ahead = lex_;
                ahead.next();
                const Token& c = ahead.peek();
                if (c.is("primary") || c.is("secondary")) {
                    lex_ = ahead;
                    index = lex_.next().is("secondary") ? 1 : 0;
                }
            }
        } else if (b.text == "fogcoord") {
            index = 2;
        } else if (b.text == "texcoord") {
            index = 3 + optionalBracketIndex(kMaxTextureUnits, "texture coordinate", 0);
        } else if (b.text == "position") {
            index = kFpAttribPosition;
        } else {
            lex_.fail(b,
                      "unknown fragment attribute (expected color, texcoord, fogcoord or "
                      "position)");
        }
        const uint16_t bit = uint16_t(1u << index);
        if ((prog_.attribsRead & bit) == 0 &&
            std::bitset<16>(prog_.attribsRead).count() + 1 > size_t(limits_.attribs))
            lex_.fail(b, fmt::format("more than {} fragment attributes (fp.max_attribs)",
                                     limits_.attribs));
        prog_.attribsRead |= bit;
        return index;
    }

    int outputBinding() override {
        lex_.expect('.', "'.' after result");
        const Token b = lex_.expectIdentifier("a result binding");
        if (b.text == "color") return kFpOutColor;
        if (b.text == "depth") return kFpOutDepth;
        lex_.fail(b, "unknown result binding (expected result.color or result.depth)");
    }

    // texture[n], 1D|2D|3D|RECT (CUBE is unsupported).
    void textureOperand(FpInstruction& ins) {
        lex_.expect(',', "',' and texture[n]");
        const Token t = lex_.expectIdentifier("texture[n]");
        if (t.text != "texture") lex_.fail(t, "expected texture or texture[n]");
        ins.unit = static_cast<uint8_t>(optionalBracketIndex(kMaxTextureUnits, "texture unit", 0));
        lex_.expect(',', "',' and a texture target");
        const Token tt = lex_.next();
        if (tt.kind == TokenKind::Number) {
            const Token d = lex_.peek();
            if (!d.is("D") || !ProgramLexer::adjacent(tt, d) ||
                (tt.text != "1" && tt.text != "2" && tt.text != "3"))
                lex_.fail(tt, "expected a texture target (1D, 2D, 3D, RECT or CUBE)");
            lex_.next();
            ins.target = tt.text == "1"   ? FpTarget::Tex1D
                         : tt.text == "2" ? FpTarget::Tex2D
                                          : FpTarget::Tex3D;
        } else if (tt.is("RECT")) {
            ins.target = FpTarget::Rectangle;
        } else if (tt.is("CUBE")) {
            TETRAST_UNSUPPORTED(
                fmt::format("{}:{}: CUBE texture target (no cube maps are emulated)",
                            lex_.fileName(), tt.line));
        } else {
            lex_.fail(tt, "expected a texture target (1D, 2D, 3D, RECT or CUBE)");
        }
        int8_t& bound = prog_.unitTarget[ins.unit];
        if (bound >= 0 && bound != static_cast<int8_t>(ins.target))
            lex_.fail(tt, fmt::format("texture unit {} is already sampled with another target "
                                      "(one target per unit)",
                                      ins.unit));
        bound = static_cast<int8_t>(ins.target);
    }

    void instruction(const Token& first) override {
        (void)first;
        const Token opTok = lex_.expectIdentifier("an instruction or declaration");
        std::string_view name = opTok.text;
        bool sat = false;
        if (name.size() > 4 && name.substr(name.size() - 4) == "_SAT") {
            sat = true;
            name = name.substr(0, name.size() - 4);
        }
        const OpInfo* info = nullptr;
        for (const OpInfo& o : kOps)
            if (name == o.name) info = &o;
        if (info == nullptr || (sat && info->form == Form::Kil))
            lex_.fail(opTok, "unknown instruction or declaration");
        const bool tex = isTextureOp(info->op);
        const int total = prog_.aluInstructions + prog_.texInstructions;
        if (total == limits_.instructions)
            lex_.fail(opTok, fmt::format("more than {} instructions (fp.max_instructions)",
                                         limits_.instructions));
        if (tex && prog_.texInstructions == limits_.tex)
            lex_.fail(opTok,
                      fmt::format("more than {} texture instructions (fp.max_tex)", limits_.tex));
        if (!tex && prog_.aluInstructions == limits_.alu)
            lex_.fail(opTok,
                      fmt::format("more than {} ALU instructions (fp.max_alu)", limits_.alu));
        FpInstruction ins;
        ins.op = info->op;
        ins.saturate = sat ? 1 : 0;
        ins.srcCount = static_cast<uint8_t>(sourceCount(info->form));
        const size_t idx = prog_.code.size();
        if (info->form != Form::Kil) {
            Token dstTok;
            ins.dst = destination(&dstTok);
            lex_.expect(',', "','");
        } else {
            ins.dst.file = VpFile::None;
            ins.dst.mask = 0;
        }
        for (int i = 0; i < ins.srcCount; ++i) {
            if (i > 0) lex_.expect(',', "','");
            const bool scalar = info->form == Form::Scalar1 || info->form == Form::BinaryScalar;
            ins.src[i] = source(idx, i, scalar, info->form != Form::Swz);
        }
        if (info->form == Form::Swz) extendedSwizzle(ins.src[0]);
        if (info->form == Form::Tex) textureOperand(ins);
        lex_.expect(';', "';' at the end of the instruction");
        countIndirection(ins, opTok);
        if (tex) {
            ++prog_.texInstructions;
        } else {
            ++prog_.aluInstructions;
        }
        if (ins.dst.file == VpFile::Output) {
            if (ins.dst.index == kFpOutColor) prog_.writesColor = true;
            if (ins.dst.index == kFpOutDepth) prog_.writesDepth = true;
        }
        prog_.code.push_back(ins);
    }

    // ARB_fragment_program §3.11.6: a texture instruction starts a new node if its coordinate
    // is a temporary written in the current node, or (not KIL) its result is a temporary that
    // an ALU instruction of the current node read or wrote.  Masks and swizzles are ignored.
    void countIndirection(const FpInstruction& ins, const Token& opTok) {
        auto isTemp = [](VpFile f) { return f == VpFile::Temp; };
        if (isTextureOp(ins.op)) {
            const bool coordWritten =
                isTemp(ins.src[0].file) && nodeWritten_.test(ins.src[0].index);
            const bool resultTouched = ins.op != FpOpcode::KIL && isTemp(ins.dst.file) &&
                                       nodeAluTouched_.test(ins.dst.index);
            if (coordWritten || resultTouched) {
                ++prog_.indirections;
                if (prog_.indirections > limits_.indirections)
                    lex_.fail(opTok,
                              fmt::format("texture indirection {} exceeds the limit of {} "
                                          "(fp.max_indirections): this texture instruction {} "
                                          "in the current dependency node",
                                          prog_.indirections, limits_.indirections,
                                          coordWritten ? "reads a coordinate written"
                                                       : "writes a temporary used by ALU code"));
                nodeWritten_.reset();
                nodeAluTouched_.reset();
            }
        } else {
            for (int i = 0; i < ins.srcCount; ++i)
                if (isTemp(ins.src[i].file)) nodeAluTouched_.set(ins.src[i].index);
            if (isTemp(ins.dst.file)) nodeAluTouched_.set(ins.dst.index);
        }
        if (isTemp(ins.dst.file)) nodeWritten_.set(ins.dst.index);
    }

    // OPTION ARB_fog_*: result.color is redirected to a hidden temporary; appended code
    // computes the fog factor f from fragment.fogcoord.x and state.fog.params (GL 1.3 §3.10),
    // clamps it (_SAT) and writes result.rgb = f·color + (1 − f)·fog.color, result.a = alpha.
    void appendFog() {
        const uint16_t col = static_cast<uint16_t>(prog_.tempsUsed);
        const uint16_t f = static_cast<uint16_t>(prog_.tempsUsed + 1);
        prog_.tempsUsed += 2;
        for (FpInstruction& ins : prog_.code)
            if (ins.dst.file == VpFile::Output && ins.dst.index == kFpOutColor) {
                ins.dst.file = VpFile::Temp;
                ins.dst.index = col;
            }
        prog_.writesColor = true;
        prog_.attribsRead |= uint16_t(1u << 2);
        auto state = [&](const char* key) {
            VpParamBinding b;
            b.kind = VpParamBinding::Kind::StateVector;
            b.stateKey = key;
            return newParamObject({b}, false);
        };
        const int params = state("state.fog.params");
        const int color = state("state.fog.color");
        VpParamBinding k;
        k.value = {-1.4426950408889634, -1.4426950408889634, -1.4426950408889634,
                   -1.4426950408889634};  // −log2(e)
        const int negLog2e = newParamObject({k}, false);
        auto scalar = [](VpSrc s, uint8_t c) {
            for (uint8_t& x : s.swizzle) x = c;
            return s;
        };
        VpSrc tf{};
        tf.file = VpFile::Temp;
        tf.index = f;
        VpSrc tcol{};
        tcol.file = VpFile::Temp;
        tcol.index = col;
        VpSrc fogc{};
        fogc.file = VpFile::Attrib;
        fogc.index = 2;
        auto param = [&](int object, uint8_t comp) {
            VpSrc s{};
            s.file = VpFile::Param;
            for (uint8_t& x : s.swizzle) x = comp;
            (void)object;  // bound by emit()
            return s;
        };
        auto emit = [&](FpOpcode op, bool sat, VpDst dst, std::initializer_list<VpSrc> srcs,
                        std::initializer_list<int> objects) {
            FpInstruction ins;
            ins.op = op;
            ins.saturate = sat ? 1 : 0;
            ins.dst = dst;
            int i = 0;
            auto obj = objects.begin();
            for (const VpSrc& s : srcs) {
                ins.src[i] = s;
                if (s.file == VpFile::Param) pending_.push_back({prog_.code.size(), i, *obj++, 0});
                ++i;
            }
            ins.srcCount = static_cast<uint8_t>(i);
            prog_.code.push_back(ins);
        };
        VpDst fx{VpFile::Temp, f, 0x1};
        switch (prog_.fog) {
            case FpFog::Linear:
                emit(FpOpcode::SUB, false, fx, {param(params, kSelZ), scalar(fogc, kSelX)},
                     {params});
                emit(FpOpcode::MUL, true, fx, {scalar(tf, kSelX), param(params, kSelW)}, {params});
                break;
            case FpFog::Exp:
            case FpFog::Exp2:
                emit(FpOpcode::MUL, false, fx, {param(params, kSelX), scalar(fogc, kSelX)},
                     {params});
                if (prog_.fog == FpFog::Exp2)
                    emit(FpOpcode::MUL, false, fx, {scalar(tf, kSelX), scalar(tf, kSelX)}, {});
                emit(FpOpcode::MUL, false, fx, {scalar(tf, kSelX), param(negLog2e, kSelX)},
                     {negLog2e});
                emit(FpOpcode::EX2, true, fx, {scalar(tf, kSelX)}, {});
                break;
            case FpFog::None:
                break;
        }
        VpSrc fogColor{};
        fogColor.file = VpFile::Param;
        emit(FpOpcode::LRP, false, VpDst{VpFile::Output, kFpOutColor, 0x7},
             {scalar(tf, kSelX), tcol, fogColor}, {color});
        emit(FpOpcode::MOV, false, VpDst{VpFile::Output, kFpOutColor, 0x8}, {tcol}, {});
    }

    FpLimits limits_;
    DecodedFragmentProgram prog_;
    std::bitset<256> nodeWritten_;     // temporaries written in the current node
    std::bitset<256> nodeAluTouched_;  // temporaries an ALU op of the node read or wrote
};

}  // namespace

const char* opcodeName(FpOpcode op) {
    for (const OpInfo& o : kOps)
        if (o.op == op) return o.name;
    return "?";
}

bool isTextureOp(FpOpcode op) {
    return op == FpOpcode::TEX || op == FpOpcode::TXP || op == FpOpcode::TXB || op == FpOpcode::KIL;
}

std::string fpAttribName(int a) {
    if (a == 0) return "fragment.color";
    if (a == 1) return "fragment.color.secondary";
    if (a == 2) return "fragment.fogcoord";
    if (a == kFpAttribPosition) return "fragment.position";
    return fmt::format("fragment.texcoord[{}]", a - 3);
}

DecodedFragmentProgram assembleFragmentProgram(std::string_view source, const std::string& file,
                                               const FpLimits& limits) {
    static constexpr std::string_view kHeader = "!!ARBfp1.0";
    if (source.substr(0, kHeader.size()) != kHeader) {
        ProgramLexer lex(source, file, 0);
        lex.fail(lex.peek(), "expected the header !!ARBfp1.0 at the very start");
    }
    return FpAssembler(source, file, kHeader.size(), limits).run();
}

}  // namespace tetrast::pipeline
