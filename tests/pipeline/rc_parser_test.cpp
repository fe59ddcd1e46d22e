// nvparse `!!RC1.0` scripts → CombinerSetup (pipeline/front/rc_parser.cpp): every construct of the
// rc1.0 grammar lands in the right CombinerSetup field, nvparse's defaults and rewrites, a parsed
// setup computes what the text says, and errors carry line, column and token.
#include <gtest/gtest.h>

#include "pipeline/combiners.h"
#include "pipeline/front/program_lexer.h"

namespace tetrast::pipeline {
namespace {

using M = CombMapping;
using R = CombReg;
using U = CombUsage;

void expectInput(const CombInput& in, R reg, M m, U u, const char* what) {
    EXPECT_EQ(in.reg, reg) << what << ": " << toString(in.reg);
    EXPECT_EQ(in.mapping, m) << what << ": " << toString(in.mapping);
    EXPECT_EQ(in.usage, u) << what << ": " << toString(in.usage);
}

constexpr const char* kFull = R"(!!RC1.0
// global constant, C++ comment
const0 = (0.5, 0.25, 1, 0);   /* C comment */
{
  rgb {
    spare0 = expand(tex0) . expand(col0);
    spare1 = -tex1 * one;
    scale_by_two();
  }
  alpha {
    spare0 = tex0.b * unsigned_invert(col0);
  }
}
{
  const1 = (0, 1, 0, 1);   # local constant: per-stage constants on
  rgb {
    discard = -half_bias(spare0) * const0;
    discard = half_bias(spare1.a) . -expand(one);
    tex2 = mux();
    bias_by_negative_one_half();
  }
}
final_product = spare0 * unsigned_invert(col1.a);
clamp_color_sum();
out.rgb = lerp(fog.a, color_sum, fog) + final_product;
out.a = unsigned_invert(spare0.b);
)";

TEST(RcParser, EveryConstructLandsInTheSetup) {
    const CombinerSetup s = parseRegisterCombiners(kFull, "full.rc");
    EXPECT_EQ(s.numGeneral, 2);
    EXPECT_EQ(s.constant0, (std::array<double, 4>{0.5, 0.25, 1, 0}));
    EXPECT_TRUE(s.perStageConstants);
    EXPECT_EQ(s.general[0].constant0, s.constant0);  // stage without a local: the global
    EXPECT_EQ(s.general[1].constant1, (std::array<double, 4>{0, 1, 0, 1}));
    EXPECT_EQ(s.general[1].constant0, s.constant0);
    const CombPortion& r0 = s.general[0].rgb;
    expectInput(r0.a, R::Texture0, M::ExpandNormal, U::Rgb, "0 rgb A");
    expectInput(r0.b, R::Primary, M::ExpandNormal, U::Rgb, "0 rgb B");
    EXPECT_TRUE(r0.abDot);
    EXPECT_EQ(r0.abOutput, R::Spare0);
    expectInput(r0.c, R::Texture1, M::SignedNegate, U::Rgb, "0 rgb C");
    expectInput(r0.d, R::Zero, M::UnsignedInvert, U::Rgb, "0 rgb D (one)");
    EXPECT_FALSE(r0.cdDot);
    EXPECT_EQ(r0.cdOutput, R::Spare1);
    EXPECT_EQ(r0.sumOutput, R::Discard);
    EXPECT_EQ(r0.scale, CombScale::Two);
    EXPECT_EQ(r0.bias, CombBias::None);
    const CombPortion& a0 = s.general[0].alpha;
    expectInput(a0.a, R::Texture0, M::SignedIdentity, U::Blue, "0 alpha A");
    expectInput(a0.b, R::Primary, M::UnsignedInvert, U::Alpha, "0 alpha B");
    expectInput(a0.c, R::Zero, M::UnsignedIdentity, U::Alpha, "0 alpha C");
    EXPECT_EQ(a0.abOutput, R::Spare0);
    EXPECT_EQ(a0.cdOutput, R::Discard);
    const CombPortion& r1 = s.general[1].rgb;
    expectInput(r1.a, R::Spare0, M::HalfBiasNegate, U::Rgb, "1 rgb A");
    expectInput(r1.b, R::Constant0, M::SignedIdentity, U::Rgb, "1 rgb B");
    expectInput(r1.c, R::Spare1, M::HalfBiasNormal, U::Alpha, "1 rgb C");
    expectInput(r1.d, R::Zero, M::ExpandNormal, U::Rgb, "1 rgb D (-expand(one) = -1)");
    EXPECT_TRUE(r1.cdDot);
    EXPECT_TRUE(r1.mux);
    EXPECT_EQ(r1.sumOutput, R::Texture2);
    EXPECT_EQ(r1.bias, CombBias::MinusHalf);
    EXPECT_EQ(r1.scale, CombScale::One);
    // The missing alpha portion is zeroed out: everything DISCARD.
    const CombPortion& a1 = s.general[1].alpha;
    EXPECT_EQ(a1.abOutput, R::Discard);
    EXPECT_EQ(a1.sumOutput, R::Discard);
    const FinalCombiner& f = s.final;
    expectInput(f.a, R::Fog, M::UnsignedIdentity, U::Alpha, "final A");
    expectInput(f.b, R::Spare0PlusSecondary, M::UnsignedIdentity, U::Rgb, "final B");
    expectInput(f.c, R::Fog, M::UnsignedIdentity, U::Rgb, "final C");
    expectInput(f.d, R::EfProduct, M::UnsignedIdentity, U::Rgb, "final D");
    expectInput(f.e, R::Spare0, M::UnsignedIdentity, U::Rgb, "final E");
    expectInput(f.f, R::Secondary, M::UnsignedInvert, U::Alpha, "final F");
    expectInput(f.g, R::Spare0, M::UnsignedInvert, U::Blue, "final G");
    EXPECT_TRUE(s.colorSumClamp);
    // And it is a valid setup.
    EXPECT_NO_THROW((void)CombinerProgram::compile(s, CombinerKnobs{}));
}

CombinerSetup parseFinal(const std::string& body) {
    return parseRegisterCombiners("!!RC1.0\n" + body, "final.rc");
}

TEST(RcParser, FinalCombinerShorthandsAndNvparseRewrites) {
    const CombInput zero{R::Zero, M::UnsignedIdentity, U::Rgb};
    CombinerSetup s = parseFinal("out.rgb = spare0;");
    EXPECT_EQ(s.numGeneral, 1);  // no general combiner: one zeroed-out stage
    EXPECT_EQ(s.general[0].rgb.sumOutput, R::Discard);
    EXPECT_EQ(s.general[0].rgb.abOutput, R::Discard);
    expectInput(s.final.a, R::Zero, M::UnsignedIdentity, U::Rgb, "A");
    expectInput(s.final.d, R::Spare0, M::UnsignedIdentity, U::Rgb, "D");
    expectInput(s.final.g, R::Zero, M::UnsignedIdentity, U::Alpha, "G (no out.a)");

    s = parseFinal("out.a = tex0; out.rgb = col0 + unsigned_invert(col1);");
    expectInput(s.final.a, R::Primary, M::UnsignedIdentity, U::Rgb, "A");
    expectInput(s.final.b, R::Zero, M::UnsignedInvert, U::Rgb, "B = 1");
    expectInput(s.final.c, zero.reg, zero.mapping, zero.usage, "C");
    expectInput(s.final.d, R::Secondary, M::UnsignedInvert, U::Rgb, "D");
    expectInput(s.final.g, R::Texture0, M::UnsignedIdentity, U::Alpha, "G");

    s = parseFinal("out.rgb = color_sum * tex1;");  // A and B swapped
    expectInput(s.final.a, R::Texture1, M::UnsignedIdentity, U::Rgb, "A");
    expectInput(s.final.b, R::Spare0PlusSecondary, M::UnsignedIdentity, U::Rgb, "B");

    s = parseFinal("out.rgb = color_sum + tex1;");  // A = color_sum, B = 1 swapped: 1·cs + D
    expectInput(s.final.a, R::Zero, M::UnsignedInvert, U::Rgb, "A");
    expectInput(s.final.b, R::Spare0PlusSecondary, M::UnsignedIdentity, U::Rgb, "B");
    expectInput(s.final.d, R::Texture1, M::UnsignedIdentity, U::Rgb, "D");

    s = parseFinal("out.rgb = tex3 + lerp(tex0, one, unsigned_invert(one));");
    expectInput(s.final.a, R::Texture0, M::UnsignedIdentity, U::Rgb, "A");
    expectInput(s.final.b, R::Zero, M::UnsignedInvert, U::Rgb, "B = one");
    expectInput(s.final.c, R::Zero, M::UnsignedIdentity, U::Rgb, "C = unsigned_invert(one)");
    expectInput(s.final.d, R::Texture3, M::UnsignedIdentity, U::Rgb, "D");

    s = parseFinal("final_product = tex0 * tex1; out.rgb = final_product * col0 + spare1.a;");
    expectInput(s.final.a, R::EfProduct, M::UnsignedIdentity, U::Rgb, "A");
    expectInput(s.final.b, R::Primary, M::UnsignedIdentity, U::Rgb, "B");
    expectInput(s.final.d, R::Spare1, M::UnsignedIdentity, U::Alpha, "D");
}

TEST(RcParser, AParsedSetupComputesWhatTheTextSays) {
    // N·L with expanded normals, scaled by the constant, into the final colour.
    const CombinerSetup s = parseRegisterCombiners(R"(!!RC1.0
const0 = (1, 0.5, 0.25, 1);
{ rgb { spare0 = expand(tex0) . expand(tex1); } }
{ rgb { spare0 = spare0 * const0; } alpha { spare0 = one; } }
out.rgb = spare0; out.a = spare0;
)",
                                                   "ndotl.rc");
    for (CombArith arith : {CombArith::Float, CombArith::Fixed}) {
        CombinerKnobs k;
        k.arith = arith;
        const CombinerProgram p = CombinerProgram::compile(s, k);
        EXPECT_TRUE(p.readsRegister(R::Texture0));
        EXPECT_TRUE(p.readsRegister(R::Texture1));
        EXPECT_FALSE(p.readsRegister(R::Primary));
        CombinerQuadRegs<double> regs{};
        raster::QuadColor<double> n, l;
        for (int i = 0; i < 4; ++i) {
            n.r[i] = 1.0, n.g[i] = 0.5, n.b[i] = 0.5, n.a[i] = 0;  // (1, 0, 0) expanded
            l.r[i] = 1.0, l.g[i] = 0.5, l.b[i] = 0.5, l.a[i] = 0;
        }
        p.load(regs, R::Texture0, n);
        p.load(regs, R::Texture1, l);
        raster::QuadColor<double> out;
        p.run(regs, out);
        EXPECT_EQ(out.r[0], 1.0);
        EXPECT_EQ(out.g[1], p.quantize(0.5));
        EXPECT_EQ(out.b[2], p.quantize(0.25));
        EXPECT_EQ(out.a[3], 1.0);
    }
}

struct BadCase {
    const char* text;
    int line, column;
    const char* token;
    const char* message;
};

TEST(RcParser, ErrorsGiveLineColumnAndToken) {
    const BadCase cases[] = {
        {"!!TS1.0\n", 1, 1, "!", "starts with !!RC1.0"},
        {"!!RC1.0\n{ alpha { spare0 = tex0.rgb; } }\nout.rgb = spare0;", 2, 20, "tex0",
         "rgb register used in alpha portion"},
        {"!!RC1.0\n{ rgb { spare0 = tex0.b; } }\nout.rgb = spare0;", 2, 18, "tex0",
         "blue register used in rgb portion"},
        {"!!RC1.0\nconst0 = 1, 0, 0, 0;\n", 2, 10, "1", "expected '(' starting the constant"},
        {"!!RC1.0\n{ rgb {\n  spare0 = tex4 * col0; } }\nout.rgb = spare0;", 3, 12, "tex4",
         "unknown register"},
        {"!!RC1.0\n{ rgb { const0 = tex0; } }\nout.rgb = spare0;", 2, 9, "const0",
         "writing to a read-only register"},
        {"!!RC1.0\n{ rgb { spare0 = tex0; spare0 = tex1; } }\nout.rgb = spare0;", 2, 24, "spare0",
         "writing to same register twice"},
        {"!!RC1.0\n{ alpha { spare0 = tex0 . tex1; } }\nout.rgb = spare0;", 2, 25, ".",
         "dot used in alpha portion"},
        {"!!RC1.0\n{ alpha { spare0 = fog * col0; } }\nout.rgb = spare0;", 2, 20, "fog",
         "fog.a is a final-combiner register"},
        {"!!RC1.0\nout.rgb = final_product;\n", 2, 11, "final_product",
         "final_product used but not set"},
        {"!!RC1.0\n/* never closed\nout.rgb = spare0;", 2, 1, "/*", "unterminated /* comment"},
        {"!!RC1.0\n{ rgb { spare0 = tex0; spare1 = mux(); } }\nout.rgb = spare0;", 2, 33, "mux",
         "mux() and sum() need two products"},
        {"!!RC1.0\n{ rgb { spare0 = tex0; } }\n", 3, 1, "end of input",
         "expected the final combiner"},
        {"!!RC1.0\nout.rgb = expand(tex0);\n", 2, 11, "expand", "only with unsigned()"},
        {"!!RC1.0\nout.a = tex0.rgb;\n", 2, 9, "tex0", "rgb register used in final alpha"},
        {"!!RC1.0\nout.rgb = spare0;\nconst0 = (1, 1, 1, 1);\n", 3, 1, "const0",
         "come before the final combiner"},
        {"!!RC1.0\n{ rgb { spare0 = tex0; } scale_by_two(); }\nout.rgb = spare0;", 2, 26,
         "scale_by_two", "expected '}' closing the general combiner"},
    };
    for (const BadCase& c : cases) {
        try {
            (void)parseRegisterCombiners(c.text, "bad.rc");
            ADD_FAILURE() << "accepted: " << c.text;
        } catch (const ProgramError& e) {
            EXPECT_EQ(e.line(), c.line) << e.what();
            EXPECT_EQ(e.column(), c.column) << e.what();
            EXPECT_EQ(e.token(), c.token) << e.what();
            EXPECT_NE(e.reason().find(c.message), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("bad.rc:"), std::string::npos) << e.what();
        }
    }
    // Nine general combiners: the ninth '{' is the error.
    std::string nine = "!!RC1.0\n";
    for (int i = 0; i < 9; ++i) nine += "{ rgb { spare0 = tex0; } }\n";
    nine += "out.rgb = spare0;";
    try {
        (void)parseRegisterCombiners(nine, "nine.rc");
        ADD_FAILURE() << "nine general combiners accepted";
    } catch (const ProgramError& e) {
        EXPECT_EQ(e.line(), 10);
        EXPECT_EQ(e.column(), 1);
        EXPECT_NE(e.reason().find("more than 8 general combiners"), std::string::npos);
    }
}

}  // namespace
}  // namespace tetrast::pipeline
