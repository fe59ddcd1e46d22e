// The part of the ARB program grammar that ARB_vertex_program 1.0 and ARB_fragment_program
// 1.0 share (extensions/ARB/ARB_vertex_program.txt §2.14.2 grammar, ARB_fragment_program.txt
// §3.11.2): declarations (ATTRIB, PARAM with arrays, TEMP, ADDRESS, OUTPUT, ALIAS), parameter
// bindings (constants, program.env/local, state.*), operands with swizzles and negation, the
// SWZ extended swizzle, destinations with write masks, and the parameter-slot allocation of
// §2.14.3 (relatively addressed arrays contiguous, every other binding shared by equal state
// or equal value).  vp_assembler.cpp and fp_assembler.cpp derive their assemblers from it and
// add the attribute/result bindings, options and instruction set of their language.
// Internal to pipeline/front/: include only from an assembler.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/front/program_lexer.h"
#include "pipeline/vertex_program.h"

namespace tetrast::pipeline::arb {

std::optional<int64_t> parseInt(std::string_view s);
std::optional<double> parseFloat(std::string_view s);
// Swizzle text ("x", "yzzx") → selectors; nullopt if not 1 or 4 of xyzw.  rgba: the
// fragment-program alternative "r", "bgra" is accepted too (one set per swizzle).
std::optional<std::array<uint8_t, 4>> parseSwizzle(std::string_view s, bool rgba = false);
// Write mask text ("xw") → bits; nullopt unless a non-empty subset of xyzw (or, with rgba,
// of rgba) in order.
std::optional<uint8_t> parseMask(std::string_view s, bool rgba = false);
// An optional ".mask" after a destination register (NV and ARB syntax); `mask` keeps its
// value when there is none.
void parseOptionalWriteMask(ProgramLexer& lex, uint8_t& mask, bool rgba = false);

// Operand forms of the instructions of the vertex and fragment languages: what follows the
// opcode (Arl: A0.x / an address register, then a scalar; Vector1: dst, src; Scalar1: dst,
// scalar src; Binary / BinaryScalar / Trinary: dst and 2, 2 scalar or 3 sources; Swz: dst,
// src and the four extended-swizzle components; Tex: dst, src, texture[n], target; Kil: src).
enum class Form : uint8_t { Arl, Vector1, Scalar1, Binary, BinaryScalar, Trinary, Swz, Tex, Kil };
// The number of source operands of a form.
int sourceCount(Form f);

// What differs between the two ARB languages at the level of the shared grammar.
struct Dialect {
    std::string_view attribKeyword;         // "vertex" / "fragment"
    std::span<const char* const> reserved;  // words that cannot be names
    bool fragment = false;     // state.* set of ARB_fragment_program (texenv, depth; no texgen,
                               // clip, point) instead of ARB_vertex_program's
    bool allowAddress = true;  // ADDRESS declarations and relative array reads
    bool rgba = false;         // rgba component names besides xyzw (ARB_fragment_program)
    int maxParamSlots = kVpParams;  // allocated parameter slots (MAX_PROGRAM_PARAMETERS)
    int envParams = kVpParams;      // program.env[0..envParams-1]
    int localParams = kVpParams;    // program.local[0..localParams-1]
    int maxTemps = kVpTemps;
};

class Parser {
  public:
    Parser(std::string_view src, const std::string& file, size_t start, Dialect dialect);
    virtual ~Parser() = default;

  protected:
    enum class SymKind { Attrib, Param, Temp, Address, Output };
    struct Symbol {
        SymKind kind;
        int index;  // attribute / temp / address / output index, or param object id
    };
    struct ParamObject {
        std::vector<VpParamBinding> items;
        bool isArray = false;
        bool relative = false;
        std::vector<int> slots;
    };
    struct PendingParam {  // operand waiting for its final slot
        size_t instr;
        int src;
        int object;
        int element;
    };

    // Language hooks. attribBinding runs after the attribute keyword (vertex / fragment) was
    // consumed and returns the attribute index; outputBinding after `result`.  option parses
    // an OPTION statement (the next token is OPTION); instruction a statement that is not a
    // declaration (first: its first token, not yet consumed).
    virtual int attribBinding(const Token& keyword) = 0;
    virtual int outputBinding() = 0;
    virtual void option() = 0;
    virtual void instruction(const Token& first) = 0;

    // The program's statements up to END (readStatements): OPTIONs first, then declarations
    // and instructions.  Returns the END token.
    Token statements();
    // If the next token starts a declaration, parses it and returns true.
    bool declaration();
    Token newName();
    int expectIndex(int limit, const char* what);
    int optionalBracketIndex(int limit, const char* what, int def);

    // A source operand of instruction `instr`, operand `srcIndex`.  scalar: exactly one
    // swizzle component; allowSwizzle false for SWZ (components follow as operands).
    VpSrc source(size_t instr, int srcIndex, bool scalar, bool allowSwizzle);
    // The four extended-swizzle components of SWZ (each ", [-]{0,1,x,y,z,w}").
    void extendedSwizzle(VpSrc& s);
    // Destination (temporary, output name or result.*), with write mask.  Returns the
    // destination token in `where` for messages.
    VpDst destination(Token* where = nullptr);
    // Assigns parameter slots and patches every pending operand through `operand`.
    std::vector<VpParamBinding> allocateParameters(
        const Token& endTok, const std::function<VpSrc&(size_t instr, int src)>& operand);

    int tempCount() const { return temps_; }

    ProgramLexer lex_;
    Dialect dialect_;
    std::map<std::string, Symbol> symbols_;
    std::vector<ParamObject> objects_;
    std::vector<PendingParam> pending_;
    int temps_ = 0;
    int addresses_ = 0;

    int newParamObject(std::vector<VpParamBinding> items, bool isArray);

  private:
    void attribDecl();
    void tempDecl(bool address);
    void outputDecl();
    void aliasDecl();
    void paramDecl();
    double signedNumber();
    VpParamBinding constantVector();
    std::vector<VpParamBinding> programBinding(bool multi);
    std::vector<VpParamBinding> stateBinding(bool multi);
    std::vector<VpParamBinding> matrixBinding(bool multi);
    std::vector<VpParamBinding> paramItem(bool multi, bool declaration);
    size_t swizzleSuffix(VpSrc& s, Token& swzTok);
    void paramUse(VpSrc& s, int object, const Token& nameTok, size_t instr, int srcIndex);
};

}  // namespace tetrast::pipeline::arb
