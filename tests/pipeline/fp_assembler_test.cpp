// ARB_fragment_program assembler: decoding, declarations and bindings, options, the texture
// indirection count of §3.11.6 (the spec's rules on dependent chains) and the limits, and
// located load errors (line, column, token).
#include <gtest/gtest.h>

#include "core/error.h"
#include "pipeline/fragment_program.h"
#include "pipeline/front/program_lexer.h"

namespace tetrast::pipeline {
namespace {

struct Failure {
    int line = 0, column = 0;
    std::string token, reason, what;
};

Failure fails(const std::string& src, const FpLimits& limits = {}) {
    try {
        assembleFragmentProgram(src, "test.fp", limits);
    } catch (const ProgramError& e) {
        return {e.line(), e.column(), e.token(), e.reason(), e.what()};
    }
    ADD_FAILURE() << "assembled but should fail:\n" << src;
    return {};
}

TEST(FpAssembler, DecodesInstructionsOperandsAndTextures) {
    const auto p = assembleFragmentProgram(
        "!!ARBfp1.0 # comment\n"
        "OPTION ARB_precision_hint_fastest;\n"
        "ATTRIB tc = fragment.texcoord[2];\n"
        "PARAM c[2] = { {1, 2, 3, 4}, program.local[1] };\n"
        "TEMP r, s;\n"
        "OUTPUT out = result.color;\n"
        "ALIAS q = r;\n"
        "TXP r, tc, texture[3], RECT;\n"
        "MAD_SAT q.xw, -tc.yzzx, c[1], r.w;\n"
        "KIL -r;\n"
        "CMP out, r, c[0], fragment.color.secondary;\n"
        "MOV result.depth.z, fragment.position.w;\n"
        "END\n");
    ASSERT_EQ(p.code.size(), 5u);
    EXPECT_EQ(p.hint, FpPrecisionHint::Fastest);
    const FpInstruction& txp = p.code[0];
    EXPECT_EQ(txp.op, FpOpcode::TXP);
    EXPECT_EQ(txp.unit, 3);
    EXPECT_EQ(txp.target, FpTarget::Rectangle);
    EXPECT_EQ(txp.src[0].file, VpFile::Attrib);
    EXPECT_EQ(txp.src[0].index, 3 + 2);
    const FpInstruction& mad = p.code[1];
    EXPECT_EQ(mad.op, FpOpcode::MAD);
    EXPECT_EQ(mad.saturate, 1);
    EXPECT_EQ(mad.dst.file, VpFile::Temp);
    EXPECT_EQ(mad.dst.mask, 0x9);
    EXPECT_EQ(mad.src[0].negate, 0xF);
    EXPECT_EQ(mad.src[0].swizzle[0], kSelY);
    EXPECT_EQ(mad.src[0].swizzle[3], kSelX);
    EXPECT_EQ(mad.src[1].file, VpFile::Param);
    EXPECT_EQ(p.params[mad.src[1].index].kind, VpParamBinding::Kind::Local);
    EXPECT_EQ(p.params[mad.src[1].index].index, 1);
    EXPECT_EQ(mad.src[2].swizzle[1], kSelW);
    EXPECT_EQ(p.code[2].op, FpOpcode::KIL);
    EXPECT_EQ(p.code[2].dst.file, VpFile::None);
    EXPECT_EQ(p.code[3].dst.file, VpFile::Output);
    EXPECT_EQ(p.code[3].dst.index, kFpOutColor);
    EXPECT_EQ(p.code[3].src[2].index, 1);  // fragment.color.secondary
    EXPECT_EQ(p.code[4].dst.index, kFpOutDepth);
    EXPECT_EQ(p.code[4].src[0].index, kFpAttribPosition);
    EXPECT_TRUE(p.writesColor);
    EXPECT_TRUE(p.writesDepth);
    EXPECT_EQ(p.aluInstructions, 3);
    EXPECT_EQ(p.texInstructions, 2);
    EXPECT_EQ(p.unitTarget[3], static_cast<int8_t>(FpTarget::Rectangle));
    EXPECT_EQ(p.attribsRead, (1u << 5) | (1u << 1) | (1u << kFpAttribPosition));
    EXPECT_EQ(fpAttribName(5), "fragment.texcoord[2]");
}

TEST(FpAssembler, ConstantsAreSharedByValueAndStateBindingsResolve) {
    const auto p = assembleFragmentProgram(
        "!!ARBfp1.0\nPARAM a = {1, 2, 3, 4};\nPARAM b = {1, 2, 3, 4};\n"
        "PARAM f = state.fog.color;\nPARAM t = state.texenv[2].color;\n"
        "PARAM d = state.depth.range;\nPARAM m = state.matrix.texture[1].row[2];\n"
        "ADD result.color, a, b;\nADD result.color, f, t;\nADD result.color, d, m;\n"
        "MUL result.color, 0.5, {2};\nEND\n");
    EXPECT_EQ(p.code[0].src[0].index, p.code[0].src[1].index);
    ASSERT_EQ(p.params.size(), 7u);
    EXPECT_EQ(p.params[p.code[1].src[0].index].stateKey, "state.fog.color");
    EXPECT_EQ(p.params[p.code[1].src[1].index].stateKey, "state.texenv[2].color");
    EXPECT_EQ(p.params[p.code[2].src[0].index].stateKey, "state.depth.range");
    EXPECT_EQ(p.params[p.code[2].src[1].index].matrix, VpMatrix::Texture);
    EXPECT_EQ(p.params[p.code[3].src[1].index].value, (std::array<double, 4>{2, 0, 0, 1}));
}

// The spec's indirection rules (§3.11.6): a node ends at a texture instruction whose
// coordinate was written in the node, or whose result register an ALU instruction of the
// node read or wrote.  Masks and swizzles do not matter.
TEST(FpAssembler, CountsTextureIndirections) {
    auto count = [](const std::string& body) {
        return assembleFragmentProgram("!!ARBfp1.0\nTEMP a, b, c;\n" + body + "END\n").indirections;
    };
    EXPECT_EQ(count("MOV result.color, fragment.color;\n"), 1);  // every program has one
    // Independent lookups: one node.
    EXPECT_EQ(count("TEX a, fragment.texcoord[0], texture[0], 2D;\n"
                    "TEX b, fragment.texcoord[1], texture[1], 2D;\n"
                    "ADD result.color, a, b;\n"),
              1);
    // A dependent read: TEX result used as TEX coordinate.
    EXPECT_EQ(count("TEX a, fragment.texcoord[0], texture[0], 2D;\n"
                    "TEX b, a, texture[1], 2D;\nMOV result.color, b;\n"),
              2);
    // Three levels of dependency.
    EXPECT_EQ(count("TEX a, fragment.texcoord[0], texture[0], 2D;\n"
                    "TEX b, a, texture[1], 2D;\nTEX c, b, texture[2], 3D;\nMOV result.color, c;\n"),
              3);
    // Coordinate computed by ALU code: dependent too (the temp was written in the node).
    EXPECT_EQ(count("MUL a, fragment.texcoord[0], 2;\nTEX b, a, texture[0], 2D;\n"
                    "MOV result.color, b;\n"),
              2);
    // Result register read by an earlier ALU op of the node (a write-after-read hazard).
    EXPECT_EQ(count("TEX a, fragment.texcoord[0], texture[0], 2D;\nMOV b, a;\n"
                    "TEX a, fragment.texcoord[1], texture[1], 2D;\nADD result.color, a, b;\n"),
              2);
    // KIL of a computed value does not end a node by its (absent) result, but by its operand.
    EXPECT_EQ(count("MUL a, fragment.texcoord[0], 2;\nKIL fragment.texcoord[1];\n"
                    "TEX b, fragment.texcoord[2], texture[0], 2D;\nADD result.color, a, b;\n"),
              1);
    EXPECT_EQ(count("MUL a, fragment.texcoord[0], 2;\nKIL a;\nMOV result.color, a;\n"), 2);
    // Masks are ignored: writing a.x and reading a.y still counts.
    EXPECT_EQ(count("MOV a.x, fragment.texcoord[0];\nTEX b, a.yyyy, texture[0], 1D;\n"
                    "MOV result.color, b;\n"),
              2);
}

TEST(FpAssembler, DependentChainPastTheLimitFailsToLoad) {
    std::string src = "!!ARBfp1.0\nTEMP t;\nTEX t, fragment.texcoord[0], texture[0], 2D;\n";
    for (int i = 1; i < 5; ++i) src += "TEX t, t, texture[0], 2D;\n";  // 5 indirections
    src += "MOV result.color, t;\nEND\n";
    FpLimits limits;  // ARB minimum: 4 indirections
    const Failure f = fails(src, limits);
    EXPECT_EQ(f.line, 7);
    EXPECT_EQ(f.column, 1);
    EXPECT_EQ(f.token, "TEX");
    EXPECT_NE(f.reason.find("texture indirection 5 exceeds the limit of 4"), std::string::npos)
        << f.reason;
    EXPECT_NE(f.what.find("test.fp:7"), std::string::npos) << f.what;
    limits.indirections = 5;  // an NV3x-like profile loads it
    EXPECT_EQ(assembleFragmentProgram(src, "test.fp", limits).indirections, 5);
}

TEST(FpAssembler, LimitsOnInstructionsTemporariesAndParameters) {
    std::string alu = "!!ARBfp1.0\n";
    for (int i = 0; i < 49; ++i) alu += "MOV result.color, fragment.color;\n";
    alu += "END\n";
    Failure f = fails(alu);
    EXPECT_EQ(f.line, 50);
    EXPECT_NE(f.reason.find("more than 48 ALU instructions"), std::string::npos) << f.reason;
    std::string tex = "!!ARBfp1.0\nTEMP t;\n";
    for (int i = 0; i < 25; ++i) tex += "TEX t, fragment.texcoord[0], texture[0], 2D;\n";
    tex += "END\n";
    f = fails(tex);
    EXPECT_NE(f.reason.find("more than 24 texture instructions"), std::string::npos);
    std::string temps = "!!ARBfp1.0\nTEMP ";
    for (int i = 0; i < 17; ++i) temps += (i ? ", t" : "t") + std::to_string(i);
    temps += ";\nEND\n";
    f = fails(temps);
    EXPECT_EQ(f.token, "t16");
    EXPECT_NE(f.reason.find("too many temporaries (limit 16)"), std::string::npos);
    std::string params = "!!ARBfp1.0\n";
    for (int i = 0; i < 25; ++i)
        params += "ADD result.color, {" + std::to_string(i) + ", 1}, fragment.color;\n";
    params += "END\n";
    f = fails(params);
    EXPECT_NE(f.reason.find("too many program parameters: 25 (limit 24)"), std::string::npos);
    EXPECT_NE(fails("!!ARBfp1.0\nPARAM p = program.env[24];\nEND\n").reason.find("0..23"),
              std::string::npos);
}

TEST(FpAssembler, LocatedErrors) {
    struct Case {
        const char* src;
        int line, column;
        const char* token;
        const char* reason;
    };
    const Case cases[] = {
        {"!!ARBfp1.0\nFOO result.color, fragment.color;\nEND\n", 2, 1, "FOO",
         "unknown instruction"},
        {"!!ARBfp1.0\nKIL_SAT fragment.color;\nEND\n", 2, 1, "KIL_SAT", "unknown instruction"},
        {"!!ARBfp1.0\nMOV result.color, fragment.color.xy;\nEND\n", 2, 34, "xy", "bad swizzle"},
        {"!!ARBfp1.0\nMOV result.color, fragment.color.xgba;\nEND\n", 2, 34, "xgba", "bad swizzle"},
        {"!!ARBfp1.0\nMOV result.color.yx, fragment.color;\nEND\n", 2, 18, "yx", "bad write mask"},
        {"!!ARBfp1.0\nRCP result.color, fragment.color;\nEND\n", 2, 33, ";", "scalar operand"},
        {"!!ARBfp1.0\nTEX result.color, fragment.texcoord[0], texture[0], 2D;\n"
         "TEX result.depth, fragment.texcoord[1], texture[0], 3D;\nEND\n",
         3, 53, "3", "another target"},
        {"!!ARBfp1.0\nTEX result.color, fragment.texcoord, texture[8], 2D;\nEND\n", 2, 46, "8",
         "texture unit index out of range (0..7)"},
        {"!!ARBfp1.0\nTEX result.color, fragment.texcoord, texture, 4D;\nEND\n", 2, 47, "4",
         "texture target"},
        {"!!ARBfp1.0\nMOV result.color, vertex.color;\nEND\n", 2, 19, "vertex", "undeclared"},
        {"!!ARBfp1.0\nMOV result.position, fragment.color;\nEND\n", 2, 12, "position",
         "unknown result binding"},
        {"!!ARBfp1.0\nPARAM a[2] = {1, 2};\nADDRESS x;\nEND\n", 3, 1, "ADDRESS", "unknown"},
        {"!!ARBfp1.0\nOPTION ARB_precision_hint_fastest;\nOPTION ARB_precision_hint_nicest;\nEND\n",
         3, 8, "ARB_precision_hint_nicest", "exclude each other"},
        {"!!ARBfp1.0\nOPTION ARB_fog_exp;\nOPTION ARB_fog_linear;\nEND\n", 3, 8, "ARB_fog_linear",
         "only one of"},
        {"!!ARBfp1.0\nOPTION NV_fragment_program;\nEND\n", 2, 8, "NV_fragment_program",
         "unknown option"},
        {"!!ARBfp1.0\nTEMP MOV_SAT;\nEND\n", 2, 6, "MOV_SAT", "reserved"},
        {"!!ARBfp1.0\nMOV result.color, fragment.color;\n", 3, 1, "end of input", "missing END"},
        {" !!ARBfp1.0\nEND\n", 1, 2, "!", "header"},
        {"!!ARBfp1.0\nATTRIB a = fragment.normal;\nEND\n", 2, 21, "normal",
         "unknown fragment attribute"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.src);
        const Failure f = fails(c.src);
        EXPECT_EQ(f.line, c.line);
        EXPECT_EQ(f.column, c.column);
        EXPECT_EQ(f.token, c.token);
        EXPECT_NE(f.reason.find(c.reason), std::string::npos) << f.reason;
    }
    EXPECT_THROW(assembleFragmentProgram("!!ARBfp1.0\nTEX result.color, fragment.texcoord, "
                                         "texture, CUBE;\nEND\n"),
                 UnsupportedError);
    // More attributes than MAX_PROGRAM_ATTRIBS (10 by default).
    std::string many = "!!ARBfp1.0\nTEMP t;\n";
    for (int i = 0; i < 8; ++i) many += "ADD t, t, fragment.texcoord[" + std::to_string(i) + "];\n";
    many +=
        "ADD t, t, fragment.color;\nADD t, t, fragment.fogcoord;\nADD t, t, "
        "fragment.position;\nEND\n";
    const Failure f = fails(many);
    EXPECT_EQ(f.token, "position");
    EXPECT_NE(f.reason.find("more than 10 fragment attributes"), std::string::npos);
}

TEST(FpAssembler, FogOptionAppendsTheBlend) {
    const auto p = assembleFragmentProgram(
        "!!ARBfp1.0\nOPTION ARB_fog_linear;\nMOV result.color, fragment.color;\nEND\n");
    EXPECT_EQ(p.fog, FpFog::Linear);
    EXPECT_EQ(p.aluInstructions, 1);
    ASSERT_EQ(p.code.size(), 5u);  // MOV → hidden temp, SUB, MUL_SAT, LRP, MOV
    EXPECT_EQ(p.code[0].dst.file, VpFile::Temp);
    EXPECT_EQ(p.code[2].saturate, 1);
    EXPECT_EQ(p.code[3].op, FpOpcode::LRP);
    EXPECT_EQ(p.code[3].dst.file, VpFile::Output);
    EXPECT_TRUE(p.attribsRead & (1u << 2));
}

TEST(FpAssembler, StatementLoopOptionsAndEnd) {
    // OPTION only before every other statement, nothing after END.
    Failure f = fails("!!ARBfp1.0\nTEMP t;\nOPTION ARB_precision_hint_fastest;\nEND\n");
    EXPECT_EQ(f.token, "OPTION");
    EXPECT_EQ(f.line, 3);
    EXPECT_EQ(f.reason, "OPTION must come before every other statement");
    f = fails("!!ARBfp1.0\nOPTION ARB_fog_exp;\nMOV result.color, fragment.color;\nEND\nMOV");
    EXPECT_EQ(f.token, "MOV");
    EXPECT_EQ(f.line, 5);
    EXPECT_EQ(f.reason, "text after END");
    EXPECT_NO_THROW(assembleFragmentProgram(
        "!!ARBfp1.0\nOPTION ARB_fog_exp;\nOPTION ARB_precision_hint_nicest;\nEND\n"));
}

}  // namespace
}  // namespace tetrast::pipeline
