// Vertex program assemblers: decoded form, every load-time rule with its exact error position
// (byte offset, line, column, token), limits, and the ARB parameter counting rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>

#include "core/error.h"
#include "pipeline/front/program_lexer.h"
#include "pipeline/vertex_program.h"

namespace tetrast::pipeline {
namespace {

struct Failure {
    int64_t position;
    int line, column;
    std::string token, reason;
};

Failure fails(const std::string& src) {
    try {
        assembleVertexProgram(src, "test.vp");
    } catch (const ProgramError& e) {
        return {e.position(), e.line(), e.column(), e.token(), e.reason()};
    }
    ADD_FAILURE() << "assembled but should fail:\n" << src;
    return {};
}

// Offset of the n-th occurrence of `what` in `src`.
int64_t at(const std::string& src, const std::string& what, int n = 1) {
    size_t p = std::string::npos;
    size_t from = 0;
    for (int i = 0; i < n; ++i) {
        p = src.find(what, from);
        from = p + 1;
    }
    return static_cast<int64_t>(p);
}

std::string repeat(const std::string& line, int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += line;
    return s;
}

TEST(VpAssemblerNv, DecodesInstructions) {
    const auto p = assembleVertexProgram(
        "!!VP1.0 # comment\n"
        "DP4 o[HPOS].x, c[0], v[OPOS];\n"
        "MAD R3.xw, -v[TEX0].yzzx, c[A0.x - 5], R11.w;\n"
        "ARL A0.x, v[3].z;\n"
        "END # trailing comment\n");
    ASSERT_EQ(p.code.size(), 3u);
    EXPECT_EQ(p.language, VpLanguage::NV10);
    const VpInstruction& mad = p.code[1];
    EXPECT_EQ(mad.op, VpOpcode::MAD);
    EXPECT_EQ(mad.dst.file, VpFile::Temp);
    EXPECT_EQ(mad.dst.index, 3);
    EXPECT_EQ(mad.dst.mask, 0x9);
    EXPECT_EQ(mad.src[0].file, VpFile::Attrib);
    EXPECT_EQ(mad.src[0].index, 8);
    EXPECT_EQ(mad.src[0].negate, 0xF);
    EXPECT_EQ(mad.src[0].swizzle[0], kSelY);
    EXPECT_EQ(mad.src[0].swizzle[3], kSelX);
    EXPECT_EQ(mad.src[1].file, VpFile::ParamRel);
    EXPECT_EQ(mad.src[1].offset, -5);
    EXPECT_EQ(mad.src[2].swizzle[1], kSelW);
    EXPECT_EQ(p.code[2].op, VpOpcode::ARL);
    EXPECT_EQ(p.code[2].src[0].swizzle[0], kSelZ);
    EXPECT_EQ(p.attribsRead, (1u << 0) | (1u << 8) | (1u << 3));
    EXPECT_EQ(p.outputsWritten, 1u << kOutHPOS);
    EXPECT_EQ(p.tempsUsed, 12);
}

TEST(VpAssemblerNv, SwizzleAndMaskRules) {
    const std::string two = "!!VP1.0\nMOV o[HPOS], v[0].xy;\nEND";
    auto f = fails(two);
    EXPECT_EQ(f.position, at(two, "xy;"));
    EXPECT_EQ(f.line, 2);
    EXPECT_EQ(f.column, 19);
    EXPECT_EQ(f.token, "xy");
    const std::string order = "!!VP1.0\nMOV R0.yx, R1;\nMOV o[HPOS], R0;\nEND";
    f = fails(order);
    EXPECT_EQ(f.position, at(order, "yx"));
    EXPECT_EQ(f.token, "yx");
    EXPECT_EQ(fails("!!VP1.0\nMOV R0.xx, R1;\nMOV o[HPOS], R0;\nEND").token, "xx");
    EXPECT_EQ(fails("!!VP1.0\nMOV o[HPOS], R1.xyzq;\nEND").token, "xyzq");
    // Scalar operands need one component.
    const std::string sc = "!!VP1.0\nRCP R0, v[0];\nMOV o[HPOS], R0;\nEND";
    f = fails(sc);
    EXPECT_EQ(f.position, at(sc, ";"));
    EXPECT_EQ(fails("!!VP1.0\nRSQ R0, v[0].xyzw;\nMOV o[HPOS], R0;\nEND").token, "xyzw");
    // Accepted: replicate and full swizzles, ordered masks.
    EXPECT_NO_THROW(
        assembleVertexProgram("!!VP1.0\nMOV R0.xzw, R1.wwxy;\nRCP R1.y, R0.w;\n"
                              "MOV o[HPOS], R0.z;\nEND"));
}

TEST(VpAssemblerNv, OneParameterAndOneAttributePerInstruction) {
    const std::string two = "!!VP1.0\nADD R0, c[1], c[2];\nMOV o[HPOS], R0;\nEND";
    const auto f = fails(two);
    EXPECT_EQ(f.position, at(two, "c[2]"));
    EXPECT_EQ(f.token, "c");
    EXPECT_NE(f.reason.find("c[1] and c[2]"), std::string::npos) << f.reason;
    EXPECT_NO_THROW(assembleVertexProgram("!!VP1.0\nADD R0, c[1], c[1];\nMOV o[HPOS], R0;\nEND"));
    EXPECT_NO_THROW(assembleVertexProgram(
        "!!VP1.0\nMAD R0, c[A0.x+1], v[2], c[A0.x+1];\nMOV o[HPOS], R0;\nEND"));
    EXPECT_EQ(fails("!!VP1.0\nMAD R0, c[A0.x+1], v[2], c[1];\nMOV o[HPOS], R0;\nEND").position,
              at("!!VP1.0\nMAD R0, c[A0.x+1], v[2], c[1];", "c[1]"));
    const std::string va = "!!VP1.0\nMUL R0, v[1], v[NRML].x;\nMOV o[HPOS], R0;\nEND";
    EXPECT_EQ(fails(va).position, at(va, "v[NRML]"));
    EXPECT_NO_THROW(
        assembleVertexProgram("!!VP1.0\nMUL R0, v[2], -v[NRML].x;\n"
                              "MOV o[HPOS], R0;\nEND"));
}

TEST(VpAssemblerNv, HposMustBeWritten) {
    const std::string src = "!!VP1.0\nMOV o[COL0], v[0];\nEND\n";
    const auto f = fails(src);
    EXPECT_EQ(f.position, static_cast<int64_t>(src.size()));  // detectable only at the end
    EXPECT_EQ(f.line, 3);
    EXPECT_EQ(f.token, "END");
    EXPECT_NO_THROW(assembleVertexProgram("!!VSP1.0\nMOV c[1], v[0];\nEND"));  // VSP: no HPOS
}

TEST(VpAssemblerNv, InstructionLimits) {
    const std::string body = "MOV o[HPOS], v[0];\n";
    EXPECT_EQ(assembleVertexProgram("!!VP1.0\n" + repeat(body, 128) + "END").code.size(), 128u);
    const std::string over = "!!VP1.0\n" + repeat(body, 129) + "END";
    auto f = fails(over);
    EXPECT_EQ(f.line, 130);
    EXPECT_EQ(f.column, 1);
    EXPECT_EQ(f.token, "MOV");
    EXPECT_EQ(f.position, at(over, "MOV", 129));
    const std::string pi = "!!VP1.1\nOPTION NV_position_invariant;\n";
    const std::string body2 = "MOV o[COL0], v[0];\n";
    EXPECT_NO_THROW(assembleVertexProgram(pi + repeat(body2, 124) + "END"));
    f = fails(pi + repeat(body2, 125) + "END");
    EXPECT_EQ(f.line, 127);
    EXPECT_NE(f.reason.find("124"), std::string::npos);
}

TEST(VpAssemblerNv, PositionInvariantRules) {
    const std::string w = "!!VP1.1\nOPTION NV_position_invariant;\nMOV o[HPOS], v[0];\nEND";
    EXPECT_EQ(fails(w).position, at(w, "o[HPOS]"));
    const std::string off =
        "!!VP1.1\nOPTION NV_position_invariant;\nMOV o[COL0], c[A0.x + 2];\nEND";
    EXPECT_EQ(fails(off).position, at(off, "2]"));
    EXPECT_NO_THROW(assembleVertexProgram(
        "!!VP1.1\nOPTION NV_position_invariant;\nMOV o[COL0], c[A0.x];\nEND"));
    const std::string v10 = "!!VP1.0\nOPTION NV_position_invariant;\nMOV o[HPOS], v[0];\nEND";
    EXPECT_EQ(fails(v10).token, "OPTION");
    const std::string late = "!!VP1.1\nMOV o[HPOS], v[0];\nOPTION NV_position_invariant;\nEND";
    EXPECT_EQ(fails(late).line, 3);
}

TEST(VpAssemblerNv, RegisterRangesAndFiles) {
    const std::string rel = "!!VP1.0\nMOV R0, c[A0.x + 64];\nMOV o[HPOS], R0;\nEND";
    EXPECT_EQ(fails(rel).position, at(rel, "64"));
    EXPECT_NO_THROW(
        assembleVertexProgram("!!VP1.0\nMOV R0, c[A0.x + 63];\n"
                              "MOV R1, c[A0.x - 64];\nMOV o[HPOS], R0;\nEND"));
    EXPECT_EQ(fails("!!VP1.0\nMOV R0, c[A0.x - 65];\nMOV o[HPOS], R0;\nEND").token, "65");
    EXPECT_EQ(fails("!!VP1.0\nMOV R12, v[0];\nMOV o[HPOS], v[0];\nEND").token, "R12");
    EXPECT_EQ(fails("!!VP1.0\nMOV R0, c[96];\nMOV o[HPOS], R0;\nEND").token, "96");
    EXPECT_EQ(fails("!!VP1.0\nMOV R0, v[16];\nMOV o[HPOS], R0;\nEND").token, "16");
    EXPECT_EQ(fails("!!VP1.0\nMOV R0, v[TEX8];\nMOV o[HPOS], R0;\nEND").token, "TEX8");
    EXPECT_EQ(fails("!!VP1.0\nMOV o[TEX8], v[0];\nMOV o[HPOS], v[0];\nEND").token, "TEX8");
    EXPECT_EQ(fails("!!VP1.0\nMOV c[0], v[0];\nMOV o[HPOS], v[0];\nEND").token, "c");
    EXPECT_EQ(fails("!!VP1.0\nMOV v[0], R0;\nMOV o[HPOS], v[0];\nEND").token, "v");
    EXPECT_EQ(fails("!!VP1.0\nMOV R0, o[HPOS];\nMOV o[HPOS], v[0];\nEND").token, "o");
    EXPECT_EQ(fails("!!VP1.0\nARL A0.y, v[0].x;\nMOV o[HPOS], v[0];\nEND").token, "y");
    EXPECT_EQ(fails("!!VP1.0\nARL A0.x, v[0];\nMOV o[HPOS], v[0];\nEND").token, ";");
    // 1.1-only instructions and unary plus.
    EXPECT_EQ(fails("!!VP1.0\nDPH R0, v[0], c[0];\nMOV o[HPOS], v[0];\nEND").token, "DPH");
    EXPECT_EQ(fails("!!VP1.0\nMOV R0, +v[0];\nMOV o[HPOS], v[0];\nEND").token, "+");
    EXPECT_NO_THROW(
        assembleVertexProgram("!!VP1.1\nMOV R0, +v[0];\nSUB R0, R0, c[0];\n"
                              "ABS R0, R0;\nRCC R0.x, R0.y;\nMOV o[HPOS], R0;\nEND"));
    EXPECT_EQ(fails("!!VP1.1\nSWZ R0, v[0], x, y, z, w;\nMOV o[HPOS], v[0];\nEND").token, "SWZ");
    // VSP1.0: only v[0], no outputs.
    EXPECT_EQ(fails("!!VSP1.0\nMOV c[0], v[1];\nEND").token, "v");
    EXPECT_EQ(fails("!!VSP1.0\nMOV o[HPOS], v[0];\nEND").token, "o");
}

TEST(VpAssemblerNv, HeaderEndAndSyntax) {
    auto f = fails(" !!VP1.0\nMOV o[HPOS], v[0];\nEND");
    EXPECT_EQ(f.position, 1);
    EXPECT_EQ(f.token, "!");
    EXPECT_EQ(fails("!!VP2.0\nEND").position, 0);
    f = fails("!!VP1.0\nMOV o[HPOS], v[0];\n");
    EXPECT_NE(f.reason.find("missing END"), std::string::npos);
    EXPECT_EQ(fails("!!VP1.0\nMOV o[HPOS], v[0];\nEND\nMOV R0, R1;").token, "MOV");
    EXPECT_EQ(fails("!!VP1.0\nMOV o[HPOS], v[0]\nEND").token, "END");
    EXPECT_EQ(fails("!!VP1.0\nmov o[HPOS], v[0];\nEND").token, "mov");  // case-sensitive
}

TEST(VpAssemblerNv, ErrorMessageNamesFileLineColumnAndToken) {
    try {
        assembleVertexProgram("!!VP1.0\n  MOV R0.yx, R1;\nEND", "prog.vp");
        FAIL();
    } catch (const ProgramError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("prog.vp:2:"), std::string::npos) << what;
        EXPECT_NE(what.find("column 10"), std::string::npos) << what;
        EXPECT_NE(what.find("'yx'"), std::string::npos) << what;
    }
}

TEST(VpAssemblerArb, DecodesDeclarationsAndCountsParameters) {
    const auto p = assembleVertexProgram(
        "!!ARBvp1.0\n"
        "PARAM arr1[3] = { {1,2,3,4}, {5,6,7,8}, {1,2,3,4} };\n"  // relative: 3 slots
        "PARAM arr2[2] = { {1,2,3,4}, state.matrix.mvp.row[0] };\n"
        "PARAM x = {1,2,3,4};\n"                // same value as arr2[0]: shared
        "PARAM y = state.matrix.mvp.row[0];\n"  // same binding: shared
        "PARAM z = program.env[2];\n"
        "PARAM r = 1.5;\n"
        "ADDRESS a;\nTEMP t;\n"
        "ARL a.x, vertex.position.x;\n"
        "MOV t, arr1[a.x + 1];\n"
        "ADD t, t, arr2[1];\nADD t, t, x;\nADD t, t, y;\nADD t, t, z;\nMUL t, t, r;\n"
        "MOV result.position, t;\n"
        "END");
    // Slots: arr1 (3, relative, not shared), {1,2,3,4}, mvp.row[0], env[2], (1.5,1.5,1.5,1.5).
    ASSERT_EQ(p.params.size(), 7u);
    EXPECT_EQ(p.code[1].src[0].file, VpFile::ParamRel);
    EXPECT_EQ(p.code[1].src[0].index, 0);
    EXPECT_EQ(p.code[1].src[0].arraySize, 3);
    EXPECT_EQ(p.code[1].src[0].offset, 1);
    EXPECT_EQ(p.code[2].src[1].index, p.code[4].src[1].index);  // arr2[1] and y share
    EXPECT_EQ(p.params[p.code[6].src[1].index].value[3], 1.5);
    EXPECT_EQ(p.params[p.code[5].src[1].index].kind, VpParamBinding::Kind::Env);
}

TEST(VpAssemblerArb, ParameterLimit) {
    std::string src = "!!ARBvp1.0\nTEMP t;\nMOV t, vertex.position;\n";
    for (int i = 0; i < 97; ++i) src += "ADD t, t, {" + std::to_string(i) + ", 0, 0, 0};\n";
    src += "MOV result.position, t;\nEND\n";
    const auto f = fails(src);
    EXPECT_EQ(f.position, static_cast<int64_t>(src.size()));
    EXPECT_NE(f.reason.find("97"), std::string::npos);
    // Equal literals are shared, so 200 uses of one constant fit.
    std::string ok = "!!ARBvp1.0\nTEMP t;\nMOV t, vertex.position;\n";
    for (int i = 0; i < 120; ++i) ok += "ADD t, t, {1, 0, 0, 0};\n";
    ok += "MOV result.position, t;\nEND\n";
    EXPECT_EQ(assembleVertexProgram(ok).params.size(), 1u);
}

TEST(VpAssemblerArb, LoadTimeErrors) {
    auto pos = [](const std::string& src, const std::string& tok) {
        const auto f = fails(src);
        EXPECT_EQ(f.position, at(src, tok)) << f.reason;
        return f;
    };
    pos("!!ARBvp1.0\nTEMP a, b, c, d, e, f, g, h, i, j, k, l, m;\nEND", "m;");
    pos("!!ARBvp1.0\nADDRESS a, b;\nEND", "b;");
    pos("!!ARBvp1.0\nTEMP t;\nTEMP t;\nEND", "t;\nEND");
    pos("!!ARBvp1.0\nTEMP MOV;\nEND", "MOV");
    pos("!!ARBvp1.0\nMOV result.position, q;\nEND", "q;");
    pos("!!ARBvp1.0\nATTRIB p = vertex.position;\nATTRIB g = vertex.attrib[0];\nEND", "attrib[0]");
    pos("!!ARBvp1.0\nPARAM a[3] = { 1, 2 };\nEND", "3]");
    pos("!!ARBvp1.0\nPARAM a[2] = { 1, 2 };\nMOV result.position, a[2];\nEND", "2];\nEND");
    pos("!!ARBvp1.0\nPARAM a[2] = { 1, 2 };\nADDRESS r;\nMOV result.position, a[r.x + 64];\nEND",
        "64");
    pos("!!ARBvp1.0\nPARAM a[2] = { 1, 2 };\nADDRESS r;\nMOV result.position, a[r.x - 65];\nEND",
        "65");
    EXPECT_NO_THROW(
        assembleVertexProgram("!!ARBvp1.0\nPARAM a[2] = { 1, 2 };\nADDRESS r;\n"
                              "MOV result.position, a[r.x - 64];\nEND"));
    pos("!!ARBvp1.0\nTEMP t;\nRCP t, vertex.position;\nEND", ";\nEND");
    pos("!!ARBvp1.0\nTEMP t;\nPOW t, vertex.position.x, vertex.position.xy;\nEND", "xy;");
    pos("!!ARBvp1.0\nTEMP t;\nMOV t.yx, vertex.position;\nEND", "yx");
    pos("!!ARBvp1.0\nTEMP t;\nSWZ t, vertex.position.x, x, y, z, w;\nEND", ".x,");
    pos("!!ARBvp1.0\nTEMP t;\nSWZ t, vertex.position, x, y, 2, w;\nEND", "2,");
    pos("!!ARBvp1.0\nOPTION ARB_position_invariant;\nMOV result.position, vertex.position;\nEND",
        "position,");
    pos("!!ARBvp1.0\nTEMP t;\nOPTION ARB_position_invariant;\nEND", "OPTION");
    pos("!!ARBvp1.0\nOPTION NV_vertex_program2;\nEND", "NV_vertex_program2");
    pos("!!ARBvp1.0\nMOV vertex.position, vertex.position;\nEND", "vertex.position,");
    pos("!!ARBvp1.0\nPARAM p = state.matrix.mvp;\nEND", ";\nEND");
    pos("!!ARBvp1.0\nPARAM p = state.light[8].diffuse;\nEND", "8]");
    pos("!!ARBvp1.0\nPARAM p = state.material.glow;\nEND", "glow");
    pos("!!ARBvp1.0\nPARAM p = program.env[0..3];\nEND", "..3");
    pos("!!ARBvp1.0\nEX2 result.position, vertex.position.x;\nRCC result.color, 1;\nEND", "RCC");
    const std::string noEnd = "!!ARBvp1.0\nMOV result.position, vertex.position;\n";
    EXPECT_EQ(fails(noEnd).position, static_cast<int64_t>(noEnd.size()));
    EXPECT_THROW(
        assembleVertexProgram("!!ARBvp1.0\nPARAM m[4] = { state.matrix.palette[0] };\nEND"),
        UnsupportedError);
    // Limits: 128 instructions.
    std::string many = "!!ARBvp1.0\n";
    for (int i = 0; i < 129; ++i) many += "MOV result.position, vertex.position;\n";
    many += "END";
    EXPECT_EQ(fails(many).line, 130);
}

TEST(VpAssemblerArb, AcceptsTheFullBindingGrammar) {
    const auto p = assembleVertexProgram(
        "!!ARBvp1.0\n"
        "ATTRIB n = vertex.normal; ATTRIB c2 = vertex.color.secondary;\n"
        "ATTRIB t3 = vertex.texcoord[3]; ATTRIB g6 = vertex.attrib[6]; ATTRIB f = "
        "vertex.fogcoord;\n"
        "ATTRIB w = vertex.weight;\n"
        "PARAM mats[] = { state.matrix.modelview.invtrans, state.matrix.texture[2].row[1..2],\n"
        "                 state.matrix.program[3].inverse.row[0], program.local[0..2] };\n"
        "PARAM lp = state.lightprod[2].back.specular;\n"
        "PARAM tg = state.texgen[1].eye.q;\nPARAM fog = state.fog.color;\n"
        "PARAM clip = state.clip[5].plane;\nPARAM pt = state.point.attenuation;\n"
        "PARAM lm = state.lightmodel.scenecolor;\nPARAM sd = state.light[0].spot.direction;\n"
        "PARAM mat = state.material.shininess;\n"
        "OUTPUT bc = result.color.back.secondary;\nALIAS nn = n;\n"
        "TEMP t;\n"
        "MOV t, nn;\nADD t, t, c2;\nADD t, t, t3;\nADD t, t, g6;\nADD t, t, f;\nADD t, t, w;\n"
        "ADD t, t, mats[9];\nADD t, t, lp;\nADD t, t, tg;\nADD t, t, fog;\nADD t, t, clip;\n"
        "ADD t, t, pt;\nADD t, t, lm;\nADD t, t, sd;\nADD t, t, mat;\n"
        "MOV bc, t;\nMOV result.pointsize, -t.x;\nMOV result.fogcoord.x, t;\n"
        "MOV result.color.front.primary, 0.5;\nMOV result.position, vertex.position;\n"
        "END");
    EXPECT_EQ(p.attribsRead,
              (1u << 0) | (1u << 1) | (1u << 2) | (1u << 4) | (1u << 5) | (1u << 6) | (1u << 11));
    EXPECT_EQ(p.outputsWritten, (1u << kOutHPOS) | (1u << kOutCOL0) | (1u << kOutBFC1) |
                                    (1u << kOutFOGC) | (1u << kOutPSIZ));
    bool sawLightModel = false;
    for (const auto& b : p.params)
        if (b.stateKey == "state.lightmodel.front.scenecolor") sawLightModel = true;
    EXPECT_TRUE(sawLightModel);
}

// A swizzle or write mask right after vertex.color / result.color (vertex.color.x,
// result.color.xyz) is not taken for a .primary/.secondary/.front/.back binding word.
TEST(VpAssemblerArb, ColorBindingsTakeASwizzleOrWriteMaskAfterTheDot) {
    const auto p = assembleVertexProgram(
        "!!ARBvp1.0\nMOV result.position, vertex.position;\n"
        "MOV result.color.xyz, vertex.color.x;\n"
        "MOV result.color.back.w, vertex.color.secondary.zyxw;\n"
        "MOV result.color.secondary.y, -vertex.color.primary.w;\n"
        "MOV result.color.front.secondary.x, vertex.color;\nEND");
    ASSERT_EQ(p.code.size(), 5u);
    const VpInstruction& a = p.code[1];
    EXPECT_EQ(a.dst.file, VpFile::Output);
    EXPECT_EQ(a.dst.index, kOutCOL0);
    EXPECT_EQ(a.dst.mask, 0x7);
    EXPECT_EQ(a.src[0].file, VpFile::Attrib);
    EXPECT_EQ(a.src[0].index, 3);  // vertex.color = vertex.attrib[3]
    for (int c = 0; c < 4; ++c) EXPECT_EQ(a.src[0].swizzle[c], kSelX);
    const VpInstruction& b = p.code[2];
    EXPECT_EQ(b.dst.index, kOutBFC0);
    EXPECT_EQ(b.dst.mask, 0x8);
    EXPECT_EQ(b.src[0].index, 4);  // secondary
    EXPECT_EQ(std::vector<int>(b.src[0].swizzle, b.src[0].swizzle + 4),
              (std::vector<int>{kSelZ, kSelY, kSelX, kSelW}));
    const VpInstruction& c = p.code[3];
    EXPECT_EQ(c.dst.index, kOutCOL1);
    EXPECT_EQ(c.dst.mask, 0x2);
    EXPECT_EQ(c.src[0].index, 3);
    EXPECT_EQ(c.src[0].negate, 0xF);
    EXPECT_EQ(c.src[0].swizzle[0], kSelW);
    const VpInstruction& d = p.code[4];
    EXPECT_EQ(d.dst.index, kOutCOL1);
    EXPECT_EQ(d.dst.mask, 0x1);
    EXPECT_EQ(p.attribsRead, (1u << 0) | (1u << 3) | (1u << 4));
    // Any other word after the dot is a (bad) swizzle, located at the word.
    const Failure f = fails("!!ARBvp1.0\nMOV result.position, vertex.color.tertiary;\nEND");
    EXPECT_EQ(f.line, 2);
    EXPECT_EQ(f.token, "tertiary");
    const Failure g = fails("!!ARBvp1.0\nMOV result.color.left, vertex.color;\nEND");
    EXPECT_EQ(g.token, "left");
}

// Mutated programs never crash the assembler: they load or fail with a located error.
TEST(VpAssemblerFuzz, MutationsFailCleanly) {
    const std::string seeds[] = {
        "!!VP1.1\nOPTION NV_position_invariant;\nDP4 R0.x, c[A0.x], v[OPOS];\n"
        "ARL A0.x, v[TEX0].z;\nMAD o[TEX0].xyz, -R0.yzzx, c[4], R11;\nRCC o[COL0].w, R0.x;\nEND\n",
        "!!VSP1.0\nMUL c[3].xy, v[0], c[A0.x - 5];\nEXP R1, v[0].w;\nMOV c[4], R1;\nEND\n",
        "!!ARBvp1.0\nOPTION ARB_position_invariant;\nATTRIB p = vertex.attrib[3];\n"
        "PARAM a[] = { state.matrix.mvp.row[1..3], program.local[0..1], {1, -2.5e3, .5} };\n"
        "ADDRESS r; TEMP t, u; OUTPUT o = result.texcoord[2]; ALIAS q = t;\n"
        "ARL r.x, p.y;\nSWZ t, p, -x, 1, 0, -w;\nXPD u.xyz, a[r.x + 2], -q.wzyx;\n"
        "POW o.x, t.x, 2.0;\nMOV result.color.back.secondary, state.light[2].half;\nEND\n"};
    const char alphabet[] = "!#.,;[]{}+-=0123456789xyzwRcvoA ABSMOVPARAMEND\n";
    std::mt19937 rng(0xF022);
    int loaded = 0, rejected = 0;
    for (const std::string& seed : seeds) {
        ASSERT_NO_THROW(assembleVertexProgram(seed)) << seed;
        for (int i = 0; i < 3000; ++i) {
            std::string s = seed;
            const int edits = 1 + static_cast<int>(rng() % 3);
            for (int e = 0; e < edits; ++e) {
                // Built by concatenation (GCC 12 -O3 warns falsely on in-place insert/erase).
                const size_t pos = rng() % s.size();
                const std::string ch(1, alphabet[rng() % (sizeof(alphabet) - 1)]);
                const size_t cut = std::min(s.size(), pos + 1 + rng() % 4);
                switch (rng() % 3) {
                    case 0:
                        s = s.substr(0, pos) + s.substr(cut);
                        break;
                    case 1:
                        s = s.substr(0, pos) + ch + s.substr(pos);
                        break;
                    default:
                        s = s.substr(0, pos) + ch + s.substr(pos + 1);
                        break;
                }
                if (s.empty()) s.push_back('!');
            }
            try {
                assembleVertexProgram(s);
                ++loaded;
            } catch (const ProgramError& err) {
                ++rejected;
                ASSERT_GE(err.position(), 0);
                ASSERT_LE(err.position(), static_cast<int64_t>(s.size()));
                ASSERT_GE(err.line(), 1);
                ASSERT_GE(err.column(), 1);
            } catch (const UnsupportedError&) {
                ++rejected;
            }
        }
    }
    EXPECT_GT(rejected, 5000);
    EXPECT_GT(loaded, 50);
}

// The decoded form carries everything: NV programs disassemble and reassemble to the same
// decoded program (comments, spacing, register aliases and swizzle spelling are gone).
bool sameDecoded(const DecodedVertexProgram& a, const DecodedVertexProgram& b) {
    if (a.language != b.language || a.positionInvariant != b.positionInvariant ||
        a.code.size() != b.code.size() || a.attribsRead != b.attribsRead ||
        a.outputsWritten != b.outputsWritten || a.paramsWritten != b.paramsWritten)
        return false;
    for (size_t i = 0; i < a.code.size(); ++i) {
        const VpInstruction &x = a.code[i], &y = b.code[i];
        if (x.op != y.op || x.srcCount != y.srcCount || x.dst.file != y.dst.file ||
            x.dst.index != y.dst.index || x.dst.mask != y.dst.mask)
            return false;
        for (int k = 0; k < x.srcCount; ++k) {
            const VpSrc &s = x.src[k], &t = y.src[k];
            if (s.file != t.file || s.index != t.index || s.offset != t.offset ||
                s.negate != t.negate || !std::equal(s.swizzle, s.swizzle + 4, t.swizzle))
                return false;
        }
    }
    return true;
}

TEST(VpAssemblerNv, DisassemblyRoundTrips) {
    const std::string progs[] = {
        "!!VP1.0  # comment\nDP4   o[HPOS].x,c[0],v[OPOS] ;\nMAD R3.xw, -v[TEX0].yzzx, "
        "c[A0.x - 5], R11.w;\nARL A0.x, v[3].z;\nDST o[TEX7], R1.xyzw, -c[95];\n"
        "LIT o[COL1].yz, R3;\nSGE R0, v[NRML].wwww, c[A0.x+63];\nEND",
        "!!VP1.1\nOPTION NV_position_invariant;\nRCC R0.x, -R1.w;\nDPH o[BFC1], R0, c[A0.x];\n"
        "ABS R2, +R0.zyxw;\nSUB o[PSIZ].x, R2, v[15];\nEND",
        "!!VSP1.0\nMUL c[3].xy, v[0], c[A0.x - 64];\nEXP R1, v[0].w;\nMOV c[95], -R1.y;\nEND"};
    for (const std::string& src : progs) {
        const DecodedVertexProgram a = assembleVertexProgram(src);
        const std::string text = disassemble(a);
        const DecodedVertexProgram b = assembleVertexProgram(text);
        EXPECT_TRUE(sameDecoded(a, b)) << src << "\n---\n" << text;
        EXPECT_EQ(disassemble(b), text);
    }
    EXPECT_EQ(disassemble(assembleVertexProgram("!!VP1.0\nMOV o[HPOS], -v[0].yyyy;\nEND")),
              "!!VP1.0\nMOV o[HPOS], -v[0].y;\nEND\n");
}

TEST(VpAssembler, StatementLoopOptionsEndAndInstructionLimits) {
    // OPTION only before every other statement (NV: only in !!VP1.1), nothing after END.
    Failure f = fails("!!VP1.1\nMOV o[HPOS], v[0];\nOPTION NV_position_invariant;\nEND");
    EXPECT_EQ(f.token, "OPTION");
    EXPECT_EQ(f.line, 3);
    EXPECT_EQ(f.reason, "OPTION must come before the first instruction");
    f = fails("!!VP1.0\nOPTION NV_position_invariant;\nMOV o[COL0], v[0];\nEND");
    EXPECT_EQ(f.token, "OPTION");
    EXPECT_EQ(f.reason, "OPTION is only allowed in !!VP1.1 programs");
    f = fails("!!ARBvp1.0\nTEMP t;\nOPTION ARB_position_invariant;\nEND");
    EXPECT_EQ(f.token, "OPTION");
    EXPECT_EQ(f.line, 3);
    EXPECT_EQ(f.reason, "OPTION must come before every other statement");
    f = fails("!!ARBvp1.0\nMOV result.position, vertex.position;\nEND\nEND");
    EXPECT_EQ(f.token, "END");
    EXPECT_EQ(f.line, 4);
    EXPECT_EQ(f.reason, "text after END");
    f = fails("!!VP1.1\nOPTION NV_position_invariant;\nMOV o[COL0], v[0];\nEND\n;");
    EXPECT_EQ(f.token, ";");
    EXPECT_EQ(f.reason, "text after END");
    // One instruction over the limit fails at its first token; declarations do not count.
    auto repeat = [](const std::string& line, int times) {
        std::string s;
        for (int i = 0; i < times; ++i) s += line;
        return s;
    };
    f = fails("!!VP1.0\n" + repeat("MOV o[HPOS], v[0];\n", kVpMaxInstructions) +
              "MOV R0, v[0];\nEND");
    EXPECT_EQ(f.token, "MOV");
    EXPECT_EQ(f.line, kVpMaxInstructions + 2);
    EXPECT_EQ(f.reason, "more than 128 instructions");
    f = fails("!!VP1.1\nOPTION NV_position_invariant;\n" +
              repeat("MOV o[COL0], v[0];\n", kVpMaxInstructionsPositionInvariant) +
              "MOV R0, v[0];\nEND");
    EXPECT_EQ(f.token, "MOV");
    EXPECT_EQ(f.reason, "more than 124 instructions");
    const std::string arb =
        "!!ARBvp1.0\n" + repeat("MOV result.position, vertex.position;\n", kVpMaxInstructions);
    EXPECT_NO_THROW(assembleVertexProgram(arb + "TEMP t;\nEND"));
    f = fails(arb + "TEMP t;\nMOV t, vertex.position;\nEND");
    EXPECT_EQ(f.token, "MOV");
    EXPECT_EQ(f.line, kVpMaxInstructions + 3);
    EXPECT_EQ(f.reason, "more than 128 instructions");
}

}  // namespace
}  // namespace tetrast::pipeline
