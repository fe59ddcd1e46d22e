// nvparse `!!TS1.0` texture-shader scripts: every instruction form, the Weiler Figure 8
// setup as text, and load errors located by line, column and token.
#include <gtest/gtest.h>

#include "pipeline/front/program_lexer.h"
#include "pipeline/texture_shader.h"

namespace tetrast::pipeline {
namespace {

void expectSameSetup(const TextureShaderSetup& a, const TextureShaderSetup& b) {
    for (size_t i = 0; i < a.stages.size(); ++i) {
        const auto &x = a.stages[i], &y = b.stages[i];
        EXPECT_EQ(x.op, y.op) << "stage " << i << ": " << toString(x.op) << " vs "
                              << toString(y.op);
        EXPECT_EQ(x.previous, y.previous) << "stage " << i;
        EXPECT_EQ(x.cull, y.cull) << "stage " << i;
        EXPECT_EQ(x.mapping, y.mapping) << "stage " << i;
        EXPECT_EQ(x.offsetMatrix, y.offsetMatrix) << "stage " << i;
        EXPECT_EQ(x.offsetScale, y.offsetScale) << "stage " << i;
        EXPECT_EQ(x.offsetBias, y.offsetBias) << "stage " << i;
    }
    EXPECT_EQ(a.constEye, b.constEye);
}

TEST(TsParser, WeilerFigure8AsText) {
    const char* text = R"(!!TS1.0
// Weiler, Kraus & Ertl 2002, Fig. 8 (GeForce3 form: minimum texture RGBA8 (m, m, 1, 1))
texture_3d();                 /* stage 0: min(t1, t2, t3)/w, q divides */
dot_product_3d_1of3(tex0);    # stage 1: s_b = g_d*l + s_f
dot_product_3d_2of3(tex0);    // stage 2: s_f
dot_product_3d_3of3(tex0);    // stage 3: l, and the 3D lookup at (s_b, s_f, l)
)";
    const TextureShaderSetup s = parseTextureShaderText(text, "fig8.ts");
    expectSameSetup(s, weilerFigure8Setup(MinimumTextureLayout::Rgba8BlueOne));
    EXPECT_NO_THROW((void)TextureShaderProgram::compile(s, Profile::gf3()));
}

TEST(TsParser, EveryInstructionForm) {
    const char* text = R"(!!TS1.0
cull_fragment(GEQUAL_TO_ZERO, LESS_THAN_ZERO, LESS_THAN_ZERO, GEQUAL_TO_ZERO);
offset_2d_scale(tex0, 0.5, -0.25, 1e-1, +2, 4, -0.5);
dependent_gb(tex1);
dot_product_reflect_cube_map_const_eye_1of3(expand(tex2), 0.1, 0.2, -0.3);
dot_product_reflect_cube_map_const_eye_2of3(tex0);
dot_product_reflect_cube_map_const_eye_3of3(expand(tex1));
pass_through();
nop();
)";
    const TextureShaderSetup s = parseTextureShaderText(text, "", 8);
    EXPECT_EQ(s.stages[0].op, TsOp::CullFragment);
    EXPECT_EQ(s.stages[0].cull,
              (std::array<TsCull, 4>{TsCull::GEqual, TsCull::Less, TsCull::Less, TsCull::GEqual}));
    EXPECT_EQ(s.stages[1].op, TsOp::OffsetTexture2DScale);
    EXPECT_EQ(s.stages[1].previous, 0);
    EXPECT_EQ(s.stages[1].offsetMatrix, (std::array<float, 4>{0.5f, -0.25f, 0.1f, 2.f}));
    EXPECT_EQ(s.stages[1].offsetScale, 4.f);
    EXPECT_EQ(s.stages[1].offsetBias, -0.5f);
    const TextureShaderSetup rect = parseTextureShaderText(
        "!!TS1.0 texture_2d(); offset_rectangle_scale(tex0, 1, 0, 0, 1, -2, 0.75);");
    EXPECT_EQ(rect.stages[1].op, TsOp::OffsetTextureRectangleScale);
    EXPECT_EQ(rect.stages[1].offsetScale, -2.f);
    EXPECT_EQ(rect.stages[1].offsetBias, 0.75f);
    EXPECT_NO_THROW((void)TextureShaderProgram::compile(rect, Profile::gf3()));
    EXPECT_EQ(s.stages[2].op, TsOp::DependentGbTexture2D);
    EXPECT_EQ(s.stages[2].previous, 1);
    EXPECT_EQ(s.stages[3].op, TsOp::DotProduct);
    EXPECT_EQ(s.stages[3].previous, 2);
    EXPECT_EQ(s.stages[3].mapping, TsDotMapping::ExpandNormal);
    EXPECT_EQ(s.stages[4].op, TsOp::DotProduct);
    EXPECT_EQ(s.stages[4].mapping, TsDotMapping::UnsignedIdentity);
    EXPECT_EQ(s.stages[5].op, TsOp::DotProductConstEyeReflectCubeMap);
    EXPECT_EQ(s.stages[5].previous, 1);
    EXPECT_EQ(s.constEye, (std::array<float, 3>{0.1f, 0.2f, -0.3f}));
    EXPECT_EQ(s.stages[6].op, TsOp::PassThrough);
    EXPECT_EQ(s.stages[7].op, TsOp::None);

    const TextureShaderSetup d = parseTextureShaderText(
        "!!TS1.0\ntexture_2d();\ndot_product_depth_replace_1of2(tex0);\n"
        "dot_product_depth_replace_2of2(tex0);\n");
    EXPECT_EQ(d.stages[1].op, TsOp::DotProduct);
    EXPECT_EQ(d.stages[2].op, TsOp::DotProductDepthReplace);
    EXPECT_EQ(d.stages[3].op, TsOp::None);  // fewer instructions than units: NONE
    const TextureShaderSetup c = parseTextureShaderText(
        "!!TS1.0 texture_cube_map(); dot_product_cube_map_and_reflect_cube_map_eye_from_qs_1of3("
        "tex0); dot_product_cube_map_and_reflect_cube_map_eye_from_qs_2of3(tex0); "
        "dot_product_cube_map_and_reflect_cube_map_eye_from_qs_3of3(tex0);");
    EXPECT_EQ(c.stages[0].op, TsOp::TextureCubeMap);
    EXPECT_EQ(c.stages[2].op, TsOp::DotProductDiffuseCubeMap);
    EXPECT_EQ(c.stages[3].op, TsOp::DotProductReflectCubeMap);
    // Parsed, but compile() says the cube-map op is not emulated.
    EXPECT_THROW((void)TextureShaderProgram::compile(c, Profile::gf3()), UnsupportedError);
}

struct ErrorCase {
    const char* text;
    int line, column;
    const char* token;
    const char* message;
};

TEST(TsParser, ErrorsHaveLineColumnAndToken) {
    const ErrorCase cases[] = {
        {"texture_2d();\n", 1, 1, "texture_2d", "starts with !!TS1.0"},
        {"!!TS1.0\ntexture_2d();\n  texture_9d();\n", 3, 3, "texture_9d",
         "unknown texture shader instruction"},
        {"!!TS1.0\ntexture_2d()\nnop();\n", 3, 1, "nop", "expected ';'"},
        {"!!TS1.0\ncull_fragment(GEQUAL_TO_ZERO, LESS, LESS_THAN_ZERO, GEQUAL_TO_ZERO);\n", 2, 31,
         "LESS", "GEQUAL_TO_ZERO or LESS_THAN_ZERO"},
        {"!!TS1.0\ntexture_2d();\ndependent_ar(tex1);\n", 3, 14, "tex1",
         "not a previous stage of stage 1"},
        {"!!TS1.0\ntexture_2d();\ndot_product_2d_1of2(tex0);\ntexture_2d();\n", 4, 1, "texture_2d",
         "expected dot_product_2d_2of2"},
        {"!!TS1.0\ntexture_2d();\nnop();\ndot_product_2d_2of2(tex0);\n", 4, 1,
         "dot_product_2d_2of2", "without the dot_product_2d_1of2"},
        {"!!TS1.0\ntexture_2d();\n/* never closed\nnop();\n", 3, 1, "/*",
         "unterminated /* comment"},
        {"!!TS1.0\nnop();nop();nop();nop();\n  nop();\n", 3, 3, "nop",
         "more than 4 texture shader instructions"},
        {"!!TS1.0\ntexture_2d();\ndot_product_3d_1of3(tex0);\n", 3, 1, "dot_product_3d_1of3",
         "ends before dot_product_3d_2of3"},
        {"!!TS1.0\ntexture_2d();\noffset_2d(tex0, 1, 0, 0);\n", 3, 24, ")",
         "offset matrix a1, a2, a3, a4"},
        {"!!TS1.0\ntexture_2d();\ndot_product_2d_1of2(expand tex0);\n", 3, 28, "tex0",
         "'(' after expand"},
        // The _SCALE forms take the matrix, then scale and bias.
        {"!!TS1.0\ntexture_2d();\noffset_2d_scale(tex0, 1, 0, 0, 1);\n", 3, 33, ")",
         "',' and the offset scale"},
        {"!!TS1.0\ntexture_2d();\noffset_rectangle_scale(tex0, 1, 0, 0, 1, 2);\n", 3, 43, ")",
         "',' and the offset bias"},
        {"!!TS1.0\ntexture_2d();\noffset_2d_scale(tex0, 1, 0, 0, 1, 2, x);\n", 3, 38, "x",
         "expected a number"},
        {"!!TS1.0\ntexture_2d();\noffset_2d(tex0, 1, 0, 0, 1, 2, 0.5);\n", 3, 27, ",", "')'"},
    };
    for (const ErrorCase& c : cases) {
        try {
            (void)parseTextureShaderText(c.text, "bad.ts");
            ADD_FAILURE() << "accepted: " << c.text;
        } catch (const ProgramError& e) {
            EXPECT_EQ(e.line(), c.line) << e.what();
            EXPECT_EQ(e.column(), c.column) << e.what();
            EXPECT_EQ(e.token(), c.token) << e.what();
            EXPECT_NE(e.reason().find(c.message), std::string::npos) << e.what();
            EXPECT_EQ(std::string(e.what()).rfind("bad.ts:", 0), 0u) << e.what();
        }
    }
}

}  // namespace
}  // namespace tetrast::pipeline
