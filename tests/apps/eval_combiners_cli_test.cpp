// `tetrast eval combiners` as a process: the final colour and the written registers as numbers
// and raw 9-bit codes, profile knobs changing the arithmetic, located parse errors and usage
// errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "apps/cli_run.h"

namespace tetrast::test {
namespace {

// spare0 = N·L of expanded normals; spare1 = tex1 · const0 with a −½ bias; final: spare0.
const char* kSetup = R"(!!RC1.0
const0 = (0.5, 0.5, 0.5, 1);
{
  rgb {
    spare0 = expand(tex0) . expand(tex1);
    spare1 = tex1 * const0;
    bias_by_negative_one_half();
  }
}
out.rgb = unsigned(spare0);
out.a = col0;
)";

TEST(EvalCombinersCli, PrintsTheFinalColourAndWrittenRegistersWithRawCodes) {
    const fs::path f = tmpDir() / "ndotl.rc";
    writeText(f, kSetup);
    const CliRun r = run("eval combiners " + quote(f.string()) +
                         " --reg tex0=1,0.5,0.5,1 --reg tex1=1,0.5,0.5,0 --reg col0=0.2,0,0,0.6 "
                         "--json");
    ASSERT_EQ(r.rc, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["profile"], "gf3");
    EXPECT_EQ(j["arith"], "fixed");
    EXPECT_EQ(j["scale"], 255);
    // N·L = 1 + 2·(1/255)² → bias −½ → 0.5 + tiny → k = round(127.5 + 0.0078) = 128.
    EXPECT_EQ(j["raw"]["spare0"][0], 128);
    EXPECT_EQ(j["raw"]["spare0"][2], 128);
    // spare1 = tex1 · 0.5 − ½: 1·(128/255) − ½ = 0.5/255 → 0.5 rounds half up to 1;
    // 0.5·(128/255) − ½ = (64.25 − 127.5)/255 → −63.25 → −63.
    EXPECT_EQ(j["raw"]["spare1"][0], 1);
    EXPECT_EQ(j["raw"]["spare1"][1], -63);
    EXPECT_EQ(j["raw"]["spare1"][3], 0);  // alpha portion not written: stays 0
    EXPECT_DOUBLE_EQ(j["registers"]["spare1"][1].get<double>(), -63.0 / 255.0);
    // out.rgb = unsigned(spare0) = 128/255, out.a = col0.a = 0.6 → 153/255.
    EXPECT_EQ(j["raw"]["out"][0], 128);
    EXPECT_EQ(j["raw"]["out"][3], 153);
    EXPECT_EQ(j["reads"], nlohmann::json({"col0", "tex0", "tex1"}));
    EXPECT_FALSE(j["registers"].contains("col1"));  // not written: not printed

    // The exact profile computes in binary64: spare0 = (1 − ½) exactly.
    const CliRun e = run("eval combiners " + quote(f.string()) +
                         " --profile exact --reg tex0=1,0.5,0.5,1 --reg tex1=1,0.5,0.5,0 --json");
    ASSERT_EQ(e.rc, 0) << e.err;
    const nlohmann::json je = nlohmann::json::parse(e.out);
    EXPECT_EQ(je["arith"], "float");
    EXPECT_EQ(je["registers"]["spare0"][0].get<double>(), 0.5);
    EXPECT_TRUE(je["raw"]["spare0"][0].is_null());

    // Truncation: values load by floor too (0.5 → 127/255), then the write floors:
    // r: 1·(127/255) − ½ = −0.5/255 → −1; g: (127/255)² − ½ = −64.25/255 → −65.
    const CliRun t = run("eval combiners " + quote(f.string()) +
                         " --set combiner.round=write_truncate --reg tex1=1,0.5,0.5,0 --json");
    ASSERT_EQ(t.rc, 0) << t.err;
    const nlohmann::json jt = nlohmann::json::parse(t.out);
    EXPECT_EQ(jt["raw"]["spare1"][0], -1);
    EXPECT_EQ(jt["raw"]["spare1"][1], -65);

    // const0 from the command line overrides the script's constant: 1·(128/255)·1 − ½.
    const CliRun c = run("eval combiners " + quote(f.string()) +
                         " --reg tex1=1,0.5,0.5,0 --reg const0=1,1,1,1 --json");
    ASSERT_EQ(c.rc, 0) << c.err;
    EXPECT_EQ(nlohmann::json::parse(c.out)["raw"]["spare1"][1], 1);

    // Text output: one line per register with numbers and raw codes.
    const CliRun txt = run("eval combiners " + quote(f.string()) + " --reg tex1=1,0.5,0.5,0");
    ASSERT_EQ(txt.rc, 0) << txt.err;
    EXPECT_NE(txt.out.find("1 general combiner, profile gf3, fixed 9-bit k/255, write_nearest"),
              std::string::npos)
        << txt.out;
    EXPECT_NE(txt.out.find("spare1"), std::string::npos) << txt.out;
    EXPECT_NE(txt.out.find("| raw     1   -63   -63     0"), std::string::npos) << txt.out;
}

TEST(EvalCombinersCli, ParseErrorsAreLocatedAndUsageErrorsExitTwo) {
    const fs::path f = tmpDir() / "bad.rc";
    writeText(f, "!!RC1.0\n{ rgb {\n  spare0 = tex9 * col0;\n} }\nout.rgb = spare0;\n");
    expectInputError(run("eval combiners " + quote(f.string())), "bad.rc:3: column 12",
                     "unknown register");
    const fs::path ok = tmpDir() / "ok.rc";
    writeText(ok, "!!RC1.0\nout.rgb = tex0;\n");
    const CliRun u = run("eval combiners " + quote(ok.string()) + " --reg spare0=1,1,1,1");
    EXPECT_EQ(u.rc, 2) << u.err;
    EXPECT_NE(u.err.find("unknown register 'spare0'"), std::string::npos) << u.err;
    const CliRun v = run("eval combiners " + quote(ok.string()) + " --reg tex0=1,x");
    EXPECT_EQ(v.rc, 2) << v.err;
    EXPECT_NE(v.err.find("'x' is not a number"), std::string::npos) << v.err;
    expectInputError(run("eval combiners " + quote(ok.string()) + " --set combiner.bits=99"),
                     "combiner.bits", "2..16");
    expectInputError(run("eval combiners " + quote((tmpDir() / "missing.rc").string())),
                     "missing.rc", "cannot open the combiner setup file");
    EXPECT_EQ(run("eval combiners").rc, 2);
}

}  // namespace
}  // namespace tetrast::test
