// Assemblers for NV_vertex_program 1.0 / 1.1, NV vertex state programs (VSP1.0) and
// ARB_vertex_program 1.0 (OpenGL-Registry extensions/NV/NV_vertex_program.txt §2.14.1,
// NV_vertex_program1_1.txt, extensions/ARB/ARB_vertex_program.txt §2.14.2 grammar).
// Every load-time rule raises ProgramError with line, column and the offending token.
#include <fmt/format.h>

#include <charconv>
#include <initializer_list>
#include <optional>

#include "pipeline/front/arb_program_parser.h"
#include "pipeline/front/program_lexer.h"
#include "pipeline/vertex_program.h"

namespace tetrast::pipeline {
namespace {

using arb::Form;
using arb::sourceCount;

struct OpInfo {
    const char* name;
    VpOpcode op;
    Form form;
    bool nv10;  // in !!VP1.0 and !!VSP1.0
    bool nv11;  // in !!VP1.1
    bool arb;
};

constexpr OpInfo kOps[] = {
    {"ABS", VpOpcode::ABS, Form::Vector1, false, true, true},
    {"ADD", VpOpcode::ADD, Form::Binary, true, true, true},
    {"ARL", VpOpcode::ARL, Form::Arl, true, true, true},
    {"DP3", VpOpcode::DP3, Form::Binary, true, true, true},
    {"DP4", VpOpcode::DP4, Form::Binary, true, true, true},
    {"DPH", VpOpcode::DPH, Form::Binary, false, true, true},
    {"DST", VpOpcode::DST, Form::Binary, true, true, true},
    {"EX2", VpOpcode::EX2, Form::Scalar1, false, false, true},
    {"EXP", VpOpcode::EXP, Form::Scalar1, true, true, true},
    {"FLR", VpOpcode::FLR, Form::Vector1, false, false, true},
    {"FRC", VpOpcode::FRC, Form::Vector1, false, false, true},
    {"LG2", VpOpcode::LG2, Form::Scalar1, false, false, true},
    {"LIT", VpOpcode::LIT, Form::Vector1, true, true, true},
    {"LOG", VpOpcode::LOG, Form::Scalar1, true, true, true},
    {"MAD", VpOpcode::MAD, Form::Trinary, true, true, true},
    {"MAX", VpOpcode::MAX, Form::Binary, true, true, true},
    {"MIN", VpOpcode::MIN, Form::Binary, true, true, true},
    {"MOV", VpOpcode::MOV, Form::Vector1, true, true, true},
    {"MUL", VpOpcode::MUL, Form::Binary, true, true, true},
    {"POW", VpOpcode::POW, Form::BinaryScalar, false, false, true},
    {"RCC", VpOpcode::RCC, Form::Scalar1, false, true, false},
    {"RCP", VpOpcode::RCP, Form::Scalar1, true, true, true},
    {"RSQ", VpOpcode::RSQ, Form::Scalar1, true, true, true},
    {"SGE", VpOpcode::SGE, Form::Binary, true, true, true},
    {"SLT", VpOpcode::SLT, Form::Binary, true, true, true},
    {"SUB", VpOpcode::SUB, Form::Binary, false, true, true},
    {"SWZ", VpOpcode::SWZ, Form::Swz, false, false, true},
    {"XPD", VpOpcode::XPD, Form::Binary, false, false, true},
};

const OpInfo* findOp(std::string_view name) {
    for (const OpInfo& o : kOps)
        if (name == o.name) return &o;
    return nullptr;
}

using arb::parseInt;
using arb::parseOptionalWriteMask;
using arb::parseSwizzle;

constexpr const char* kNvOutputs[kVpOutputs] = {"HPOS", "COL0", "COL1", "BFC0", "BFC1",
                                                "FOGC", "PSIZ", "TEX0", "TEX1", "TEX2",
                                                "TEX3", "TEX4", "TEX5", "TEX6", "TEX7"};
constexpr const char* kNvAttribs[kVpAttribs] = {"OPOS", "WGHT", "NRML", "COL0", "COL1", "FOGC",
                                                "6",    "7",    "TEX0", "TEX1", "TEX2", "TEX3",
                                                "TEX4", "TEX5", "TEX6", "TEX7"};

bool sameSource(const VpSrc& a, const VpSrc& b) {
    return a.file == b.file && a.index == b.index && a.offset == b.offset;
}

std::string nvRegText(const VpSrc& s) {
    switch (s.file) {
        case VpFile::Attrib:
            return fmt::format("v[{}]", s.index);
        case VpFile::Param:
            return fmt::format("c[{}]", s.index);
        case VpFile::ParamRel:
            return s.offset == 0 ? std::string("c[A0.x]")
                                 : fmt::format("c[A0.x{:+d}]", static_cast<int>(s.offset));
        default:
            return "?";
    }
}

// Rejects a program whose HPOS/… rules are only checkable after a full scan.
void finishCommon(DecodedVertexProgram& prog) {
    int temps = 0;
    for (const VpInstruction& ins : prog.code) {
        if (ins.dst.file == VpFile::Temp) temps = std::max(temps, ins.dst.index + 1);
        for (int i = 0; i < ins.srcCount; ++i)
            if (ins.src[i].file == VpFile::Temp) temps = std::max(temps, ins.src[i].index + 1);
    }
    prog.tempsUsed = std::max(prog.tempsUsed, temps);
}

// ======================= NV_vertex_program 1.0 / 1.1 / VSP1.0 ==========================

class NvAssembler {
  public:
    NvAssembler(std::string_view src, const std::string& file, VpLanguage lang, size_t start)
        : lex_(src, file, start) {
        prog_.language = lang;
    }

    DecodedVertexProgram run() {
        const Token endTok = readStatements(
            lex_, "OPTION must come before the first instruction", [this] { option(); },
            [this](const Token& first) {
                // Options come first, so the limit is known from the first instruction on.
                const int limit = prog_.positionInvariant ? kVpMaxInstructionsPositionInvariant
                                                          : kVpMaxInstructions;
                if (static_cast<int>(prog_.code.size()) == limit)
                    lex_.fail(first, fmt::format("more than {} instructions", limit));
                instruction();
            });
        if (prog_.language != VpLanguage::NVState10 && !prog_.positionInvariant &&
            (prog_.outputsWritten & (1u << kOutHPOS)) == 0)
            lex_.failAtEnd(endTok, "the program never writes o[HPOS]");
        if (prog_.positionInvariant) prog_.outputsWritten |= 1u << kOutHPOS;
        finishCommon(prog_);
        return std::move(prog_);
    }

  private:
    bool isState() const { return prog_.language == VpLanguage::NVState10; }

    void option() {
        const Token opt = lex_.next();
        if (prog_.language != VpLanguage::NV11)
            lex_.fail(opt, "OPTION is only allowed in !!VP1.1 programs");
        const Token name = lex_.expectIdentifier("option name");
        if (name.text != "NV_position_invariant")
            lex_.fail(name, "unknown option (expected NV_position_invariant)");
        lex_.expect(';', "';' after the option");
        prog_.positionInvariant = true;
    }

    void instruction() {
        const Token opTok = lex_.expectIdentifier("an instruction");
        const OpInfo* info = findOp(opTok.text);
        const bool v11 = prog_.language == VpLanguage::NV11;
        if (info == nullptr || !(v11 ? info->nv11 : info->nv10))
            lex_.fail(opTok, v11 ? "unknown instruction for !!VP1.1"
                                 : "unknown instruction for !!VP1.0 / !!VSP1.0");
        VpInstruction ins;
        ins.op = info->op;
        ins.srcCount = static_cast<uint8_t>(sourceCount(info->form));
        if (info->form == Form::Arl) {
            const Token a = lex_.expectIdentifier("A0.x");
            if (a.text != "A0") lex_.fail(a, "ARL writes only the address register A0.x");
            lex_.expect('.', "'.x' after A0");
            const Token x = lex_.expectIdentifier("x");
            if (x.text != "x") lex_.fail(x, "the address register has only the x component");
            ins.dst.file = VpFile::Address;
            ins.dst.mask = 1;
        } else {
            ins.dst = destination();
        }
        std::array<Token, 3> srcTok;
        for (int i = 0; i < ins.srcCount; ++i) {
            lex_.expect(',', "','");
            srcTok[static_cast<size_t>(i)] = lex_.peek();
            const bool scalar = info->form == Form::Scalar1 || info->form == Form::Arl;
            ins.src[i] = source(scalar);
        }
        lex_.expect(';', "';' at the end of the instruction");
        // At most one distinct c[] and one distinct v[] per instruction.
        for (int i = 1; i < ins.srcCount; ++i) {
            for (int j = 0; j < i; ++j) {
                const VpSrc& a = ins.src[j];
                const VpSrc& b = ins.src[i];
                const bool bothParams = (a.file == VpFile::Param || a.file == VpFile::ParamRel) &&
                                        (b.file == VpFile::Param || b.file == VpFile::ParamRel);
                const bool bothAttribs = a.file == VpFile::Attrib && b.file == VpFile::Attrib;
                if ((bothParams || bothAttribs) && !sameSource(a, b))
                    lex_.fail(srcTok[static_cast<size_t>(i)],
                              fmt::format("an instruction may read only one {} register ({} "
                                          "and {})",
                                          bothParams ? "program parameter" : "vertex attribute",
                                          nvRegText(a), nvRegText(b)));
            }
        }
        if (ins.dst.file == VpFile::Output) prog_.outputsWritten |= uint16_t(1u << ins.dst.index);
        if (ins.dst.file == VpFile::Param) prog_.paramsWritten.set(ins.dst.index);
        prog_.code.push_back(ins);
    }

    int tempIndex(const Token& t) {
        if (t.text.size() < 2 || t.text[0] != 'R') return -1;
        const auto n = parseInt(t.text.substr(1));
        if (!n) return -1;
        if (*n < 0 || *n >= kVpTemps) lex_.fail(t, "temporary register out of range (R0..R11)");
        return static_cast<int>(*n);
    }

    int bracketIndex(int limit, const char* what, const char* const* names) {
        lex_.expect('[', "'['");
        const Token t = lex_.next();
        int index = -1;
        if (t.kind == TokenKind::Number) {
            const auto n = parseInt(t.text);
            if (!n || *n < 0 || *n >= limit)
                lex_.fail(t, fmt::format("{} index out of range (0..{})", what, limit - 1));
            index = static_cast<int>(*n);
        } else if (t.kind == TokenKind::Identifier && names != nullptr) {
            for (int i = 0; i < limit; ++i)
                if (t.text == names[i]) index = i;
            if (index < 0 || (t.text == "6" || t.text == "7"))
                lex_.fail(t, fmt::format("unknown {} name", what));
        } else {
            lex_.fail(t, fmt::format("expected a {} index", what));
        }
        lex_.expect(']', "']'");
        return index;
    }

    VpDst destination() {
        const Token t = lex_.expectIdentifier("a destination register");
        VpDst d;
        if (const int r = tempIndex(t); r >= 0) {
            d.file = VpFile::Temp;
            d.index = static_cast<uint16_t>(r);
        } else if (t.text == "o") {
            if (isState()) lex_.fail(t, "vertex state programs cannot write o[] registers");
            d.file = VpFile::Output;
            d.index = static_cast<uint16_t>(bracketIndex(kVpOutputs, "output", kNvOutputs));
            if (d.index == kOutHPOS && prog_.positionInvariant)
                lex_.fail(t, "position-invariant programs may not write o[HPOS]");
        } else if (t.text == "c") {
            if (!isState()) lex_.fail(t, "program parameters are read-only in vertex programs");
            if (lex_.peek().is('[')) {
                // c[A0.x] is not a valid destination.
                lex_.next();
                const Token n = lex_.next();
                const auto v = parseInt(n.text);
                if (n.kind != TokenKind::Number || !v || *v < 0 || *v >= kVpParams)
                    lex_.fail(n, "state programs write c[0..95] with an absolute index");
                lex_.expect(']', "']'");
                d.index = static_cast<uint16_t>(*v);
            } else {
                lex_.expect('[', "'['");
            }
            d.file = VpFile::Param;
        } else if (t.text == "v") {
            lex_.fail(t, "vertex attribute registers are read-only");
        } else {
            lex_.fail(t, "expected a destination register (R0..R11 or o[...])");
        }
        parseOptionalWriteMask(lex_, d.mask);
        return d;
    }

    VpSrc source(bool scalar) {
        VpSrc s;
        if (lex_.accept('-')) {
            s.negate = 0xF;
        } else if (prog_.language == VpLanguage::NV11 && lex_.accept('+')) {
        }
        const Token t = lex_.expectIdentifier("a source register");
        if (const int r = tempIndex(t); r >= 0) {
            s.file = VpFile::Temp;
            s.index = static_cast<uint16_t>(r);
        } else if (t.text == "v") {
            s.file = VpFile::Attrib;
            s.index = static_cast<uint16_t>(bracketIndex(kVpAttribs, "attribute", kNvAttribs));
            if (isState() && s.index != 0) lex_.fail(t, "vertex state programs may read only v[0]");
            prog_.attribsRead |= uint16_t(1u << s.index);
        } else if (t.text == "c") {
            lex_.expect('[', "'['");
            if (lex_.peek().is("A0")) {
                const Token a0 = lex_.next();
                lex_.expect('.', "'.x' after A0");
                const Token x = lex_.expectIdentifier("x");
                if (x.text != "x") lex_.fail(x, "relative addressing uses A0.x");
                int offset = 0;
                if (lex_.peek().is('+') || lex_.peek().is('-')) {
                    const bool minus = lex_.next().is('-');
                    const Token n = lex_.next();
                    const auto v = parseInt(n.text);
                    if (n.kind != TokenKind::Number || !v)
                        lex_.fail(n, "expected a relative offset");
                    if (prog_.positionInvariant)
                        lex_.fail(n,
                                  "position-invariant programs allow only c[A0.x] "
                                  "without an offset");
                    const int64_t off = minus ? -*v : *v;
                    if (off < -64 || off > 63)
                        lex_.fail(n, "relative offset out of range (-64..+63)");
                    offset = static_cast<int>(off);
                }
                (void)a0;
                s.file = VpFile::ParamRel;
                s.index = 0;
                s.offset = static_cast<int16_t>(offset);
                s.arraySize = kVpParams;
            } else {
                const Token n = lex_.next();
                const auto v = parseInt(n.text);
                if (n.kind != TokenKind::Number || !v)
                    lex_.fail(n, "expected a parameter index or A0.x");
                if (*v < 0 || *v >= kVpParams)
                    lex_.fail(n, "program parameter index out of range (0..95)");
                s.file = VpFile::Param;
                s.index = static_cast<uint16_t>(*v);
            }
            lex_.expect(']', "']'");
        } else if (t.text == "o") {
            lex_.fail(t, "output registers are write-only");
        } else if (t.text == "A0") {
            lex_.fail(t, "the address register can only be used for relative addressing");
        } else {
            lex_.fail(t, "expected a source register (R0..R11, v[...] or c[...])");
        }
        Token swzTok = lex_.peek();
        size_t swzLen = 4;
        if (lex_.accept('.')) {
            swzTok = lex_.expectIdentifier("a swizzle");
            const auto sel = parseSwizzle(swzTok.text);
            if (!sel) lex_.fail(swzTok, "bad swizzle (one component or four, from xyzw)");
            std::copy(sel->begin(), sel->end(), s.swizzle);
            swzLen = swzTok.text.size();
        }
        if (scalar && swzLen != 1)
            lex_.fail(swzTok, "a scalar operand needs exactly one component (e.g. .x)");
        return s;
    }

    ProgramLexer lex_;
    DecodedVertexProgram prog_;
};

// =============================== ARB_vertex_program ======================================

constexpr const char* kArbReserved[] = {
    "ABS", "ADD", "ADDRESS", "ALIAS",  "ARL",    "ATTRIB",  "DP3",    "DP4",   "DPH",   "DST",
    "END", "EX2", "EXP",     "FLR",    "FRC",    "LG2",     "LIT",    "LOG",   "MAD",   "MAX",
    "MIN", "MOV", "MUL",     "OPTION", "OUTPUT", "PARAM",   "POW",    "RCP",   "RSQ",   "SGE",
    "SLT", "SUB", "SWZ",     "TEMP",   "XPD",    "program", "result", "state", "vertex"};

class ArbAssembler final : public arb::Parser {
  public:
    ArbAssembler(std::string_view src, const std::string& file, size_t start)
        : Parser(src, file, start, dialect()) {
        prog_.language = VpLanguage::ARB10;
    }

    DecodedVertexProgram run() {
        const Token endTok = statements();
        prog_.params = allocateParameters(
            endTok, [this](size_t instr, int src) -> VpSrc& { return prog_.code[instr].src[src]; });
        if (prog_.positionInvariant) prog_.outputsWritten |= 1u << kOutHPOS;
        prog_.tempsUsed = tempCount();
        finishCommon(prog_);
        return std::move(prog_);
    }

  private:
    static arb::Dialect dialect() {
        arb::Dialect d;
        d.attribKeyword = "vertex";
        d.reserved = kArbReserved;
        d.fragment = false;
        d.allowAddress = true;
        return d;
    }

    void option() override {
        lex_.next();
        const Token name = lex_.expectIdentifier("option name");
        if (name.text == "ARB_position_invariant") {
            prog_.positionInvariant = true;
        } else {
            lex_.fail(name, "unknown or unsupported option (expected ARB_position_invariant)");
        }
        lex_.expect(';', "';' after the option");
    }

    // ".word" when the token after the next '.' is one of `words`: consumes both and returns
    // the word; otherwise consumes nothing and returns "" (the dot then starts a swizzle or a
    // write mask). One token of look-ahead past the dot, as the fragment assembler does.
    std::string_view acceptDotWord(std::initializer_list<std::string_view> words) {
        if (!lex_.peek().is('.')) return {};
        ProgramLexer ahead = lex_;
        ahead.next();
        for (std::string_view w : words)
            if (ahead.peek().is(w)) {
                lex_ = ahead;
                lex_.next();
                return w;
            }
        return {};
    }

    // vertex.<binding> → generic attribute index (conventional ones alias NV's numbering).
    int attribBinding(const Token& vertexTok) override {
        (void)vertexTok;
        lex_.expect('.', "'.' after vertex");
        const Token b = lex_.expectIdentifier("an attribute binding");
        int index = -1;
        bool conventional = true;
        if (b.text == "position") {
            index = 0;
        } else if (b.text == "weight") {
            if (optionalBracketIndex(32, "weight", 0) != 0)
                TETRAST_UNSUPPORTED("vertex.weight[n>0] (ARB_vertex_blend)");
            index = 1;
        } else if (b.text == "normal") {
            index = 2;
        } else if (b.text == "color") {
            // vertex.color[.primary|.secondary]; any other word after a dot is the operand's
            // swizzle (vertex.color.x), left for the caller.
            index = acceptDotWord({"primary", "secondary"}) == "secondary" ? 4 : 3;
        } else if (b.text == "fogcoord") {
            index = 5;
        } else if (b.text == "texcoord") {
            index = 8 + optionalBracketIndex(kVpTextureUnits, "texture coordinate", 0);
        } else if (b.text == "matrixindex") {
            TETRAST_UNSUPPORTED("vertex.matrixindex (ARB_matrix_palette)");
        } else if (b.text == "attrib") {
            lex_.expect('[', "'[' after attrib");
            index = expectIndex(kVpAttribs, "generic attribute");
            lex_.expect(']', "']'");
            conventional = false;
        } else {
            lex_.fail(b, "unknown vertex attribute binding");
        }
        // Conventional attributes alias generic ones: binding both fails to load.
        auto& kind = attribKind_[static_cast<size_t>(index)];
        const int want = conventional ? 1 : 2;
        if (kind != 0 && kind != want)
            lex_.fail(b, fmt::format("binds both a conventional attribute and its alias "
                                     "vertex.attrib[{}]",
                                     index));
        kind = want;
        prog_.attribsRead |= uint16_t(1u << index);
        return index;
    }

    int outputBinding() override {
        lex_.expect('.', "'.' after result");
        const Token b = lex_.expectIdentifier("a result binding");
        int out = -1;
        if (b.text == "position") {
            out = kOutHPOS;
        } else if (b.text == "color") {
            // result.color[.front|.back][.primary|.secondary]; another word after a dot is
            // the write mask (result.color.xyz), left for the caller.
            bool back = false, secondary = false;
            const std::string_view side = acceptDotWord({"front", "back", "primary", "secondary"});
            if (side == "front" || side == "back") {
                back = side == "back";
                secondary = acceptDotWord({"primary", "secondary"}) == "secondary";
            } else {
                secondary = side == "secondary";
            }
            out = back ? (secondary ? kOutBFC1 : kOutBFC0) : (secondary ? kOutCOL1 : kOutCOL0);
        } else if (b.text == "fogcoord") {
            out = kOutFOGC;
        } else if (b.text == "pointsize") {
            out = kOutPSIZ;
        } else if (b.text == "texcoord") {
            out = kOutTEX0 + optionalBracketIndex(kVpTextureUnits, "texture coordinate", 0);
        } else {
            lex_.fail(b, "unknown result binding");
        }
        if (out == kOutHPOS && prog_.positionInvariant)
            lex_.fail(b, "ARB_position_invariant programs may not write result.position");
        return out;
    }

    void instruction(const Token& first) override {
        if (static_cast<int>(prog_.code.size()) == kVpMaxInstructions)
            lex_.fail(first, fmt::format("more than {} instructions", kVpMaxInstructions));
        const Token opTok = lex_.expectIdentifier("an instruction or declaration");
        const OpInfo* info = findOp(opTok.text);
        if (info == nullptr || !info->arb) lex_.fail(opTok, "unknown instruction or declaration");
        VpInstruction ins;
        ins.op = info->op;
        ins.srcCount = static_cast<uint8_t>(sourceCount(info->form));
        const size_t idx = prog_.code.size();
        if (info->form == Form::Arl) {
            const Token a = lex_.expectIdentifier("an address register");
            const auto it = symbols_.find(std::string(a.text));
            if (it == symbols_.end() || it->second.kind != SymKind::Address)
                lex_.fail(a, "ARL writes a declared ADDRESS register");
            lex_.expect('.', "'.x'");
            const Token x = lex_.expectIdentifier("x");
            if (x.text != "x") lex_.fail(x, "address registers have only the x component");
            ins.dst.file = VpFile::Address;
            ins.dst.mask = 1;
        } else {
            ins.dst = destination();
        }
        for (int i = 0; i < ins.srcCount; ++i) {
            lex_.expect(',', "','");
            const bool scalar = info->form == Form::Scalar1 || info->form == Form::Arl ||
                                info->form == Form::BinaryScalar;
            ins.src[i] = source(idx, i, scalar, info->form != Form::Swz);
        }
        if (info->form == Form::Swz) extendedSwizzle(ins.src[0]);
        lex_.expect(';', "';' at the end of the instruction");
        if (ins.dst.file == VpFile::Output) prog_.outputsWritten |= uint16_t(1u << ins.dst.index);
        prog_.code.push_back(ins);
    }

    DecodedVertexProgram prog_;
    std::array<int, kVpAttribs> attribKind_{};  // 0 unbound, 1 conventional, 2 generic
};

}  // namespace

DecodedVertexProgram assembleVertexProgram(std::string_view source, const std::string& file) {
    struct Header {
        std::string_view text;
        VpLanguage lang;
    };
    static constexpr Header kHeaders[] = {{"!!ARBvp1.0", VpLanguage::ARB10},
                                          {"!!VSP1.0", VpLanguage::NVState10},
                                          {"!!VP1.0", VpLanguage::NV10},
                                          {"!!VP1.1", VpLanguage::NV11}};
    for (const Header& h : kHeaders) {
        if (source.substr(0, h.text.size()) != h.text) continue;
        if (h.lang == VpLanguage::ARB10) return ArbAssembler(source, file, h.text.size()).run();
        return NvAssembler(source, file, h.lang, h.text.size()).run();
    }
    // Report the first token (the header must start at byte 0, with no whitespace before).
    ProgramLexer lex(source, file, 0);
    lex.fail(lex.peek(),
             "expected the header !!VP1.0, !!VP1.1, !!VSP1.0 or !!ARBvp1.0 at the very start");
}

}  // namespace tetrast::pipeline
