// `tetrast eval fp` as a process: result.color with the bit patterns of each register
// format, result.depth, KIL, env/local parameters, a texture from an image file, located
// load errors and usage errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "apps/cli_run.h"
#include "core/image.h"

namespace tetrast::test {
namespace {

const char* kProgram = R"(!!ARBfp1.0
TEMP r;
RCP r.x, fragment.texcoord[1].x;
MUL r.y, fragment.texcoord[1].y, program.local[0].x;
ADD r.z, program.env[2].z, 0.5;
MOV r.w, 1;
MOV result.color, r;
KIL fragment.color;
MOV result.depth.z, 0.25;
END
)";

std::string programFile() {
    const fs::path fp = tmpDir() / "rcp.fp";
    writeText(fp, kProgram);
    return quote(fp.string());
}

const std::string kArgs =
    " --attrib 'fragment.texcoord[1]=3,2' --local '0=5' --env 'program.env[2]=0,0,7'"
    " --attrib 'color=1,1,1,1' --json";

TEST(EvalFpCli, ResultBitsInEachRegisterFormat) {
    struct Case {
        const char* args;
        const char* arith;
        const char* third;  // RCP(3) in the register format
    };
    const Case cases[] = {{"", "binary32", "0x3eaaaaab"},  // nv3x: binary32 round to nearest
                          {" --set fp.arith=binary16", "binary16", "0x3555"},
                          {" --set fp.arith=fp24", "fp24", "0x3d5555"},
                          {" --profile exact", "binary64", "0x3fd5555555555555"}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.args);
        const CliRun r = run("eval fp " + programFile() + kArgs + c.args);
        ASSERT_EQ(r.rc, 0) << r.err;
        const nlohmann::json j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["arith"], c.arith);
        EXPECT_EQ(j["bits"]["result.color"][0], c.third);
        EXPECT_EQ(j["outputs"]["result.color"][1].get<double>(), 10.0);
        EXPECT_EQ(j["outputs"]["result.color"][2].get<double>(), 7.5);
        EXPECT_EQ(j["outputs"]["result.depth"][0].get<double>(), 0.25);
        EXPECT_EQ(j["killed"], false);
        EXPECT_EQ(j["instructions"], 7);
    }
    const CliRun k = run("eval fp " + programFile() + kArgs + " --attrib 'color=1,-1,1,1'");
    ASSERT_EQ(k.rc, 0) << k.err;
    EXPECT_EQ(nlohmann::json::parse(k.out)["killed"], true);
    const CliRun text = run("eval fp " + programFile() + " --attrib 'fragment.texcoord[1]=4'");
    ASSERT_EQ(text.rc, 0) << text.err;
    EXPECT_NE(text.out.find("0x3e800000"), std::string::npos) << text.out;  // 1/4
    EXPECT_NE(text.out.find("killed: no"), std::string::npos) << text.out;
}

TEST(EvalFpCli, TextureFromAnImageFile) {
    Image img(2, 2, {0.f, 0.f, 0.f, 1.f});
    img.set(1, 0, {1.f, 0.5f, 0.f, 1.f});
    const fs::path png = tmpDir() / "tex.png";
    writeImage(png, img, ImageWriteOptions{false, false, AlphaStorage::Stored});
    const fs::path fp = tmpDir() / "tex.fp";
    writeText(fp, "!!ARBfp1.0\nTEX result.color, fragment.texcoord[0], texture[2], 2D;\nEND\n");
    // Texel (1, 0) (file row 0 at t = 0) sampled at its centre: exact under LINEAR.
    const CliRun r = run("eval fp " + quote(fp.string()) + " --texture 2=" + quote(png.string()) +
                         " --attrib 'texcoord[0]=0.75,0.25' --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["bits"]["result.color"],
              nlohmann::json({"0x3f800000", "0x3f008081", "0x00000000", "0x3f800000"}));
}

TEST(EvalFpCli, LoadErrorsAreLocatedAndUsageErrorsExitTwo) {
    const fs::path fp = tmpDir() / "bad.fp";
    writeText(fp, "!!ARBfp1.0\nMOV result.color, fragment.color.xy;\nEND\n");
    expectInputError(run("eval fp " + quote(fp.string())), "bad.fp:2: column 34", "bad swizzle");
    std::string chain = "!!ARBfp1.0\nTEMP t;\nTEX t, fragment.texcoord[0], texture[0], 2D;\n";
    for (int i = 0; i < 4; ++i) chain += "TEX t, t, texture[0], 2D;\n";
    chain += "MOV result.color, t;\nEND\n";
    const fs::path deep = tmpDir() / "deep.fp";
    writeText(deep, chain);
    expectInputError(run("eval fp " + quote(deep.string()) + " --profile gf3"), "deep.fp:7",
                     "texture indirection 5 exceeds the limit of 4");
    EXPECT_EQ(run("eval fp " + quote(deep.string()) + " --profile nv3x --json").rc, 0);
    EXPECT_EQ(run("eval fp").rc, 2);
    EXPECT_EQ(run("eval fp " + programFile() + " --attrib 'fragment.normal=1'").rc, 2);
    EXPECT_EQ(run("eval fp " + programFile() + " --env 'program.env[999]=1'").rc, 2);
}

}  // namespace
}  // namespace tetrast::test
