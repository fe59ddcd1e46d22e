// Batch mode of every `tetrast eval` subcommand (JSON lines in, one JSON result per line,
// errors located by line without stopping the batch), and bit-pattern inputs that reach the
// vertex stage as exactly those bits (a signalling NaN stays signalling).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "apps/cli_run.h"

namespace tetrast::test {
namespace {

using nlohmann::json;

std::vector<json> jsonLines(const std::string& out) {
    std::vector<json> v;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line))
        if (!line.empty()) v.push_back(json::parse(line));
    return v;
}

fs::path file(const std::string& name, const std::string& text) {
    const fs::path p = tmpDir() / name;
    writeText(p, text);
    return p;
}

TEST(EvalBits, ASignallingNaNReachesTheVertexStageUnquieted) {
    // MOV copies without arithmetic: the output holds the input's bits in every profile whose
    // register file is binary32.
    const fs::path vp = file("mov.vp",
                             "!!ARBvp1.0\nMOV result.position, vertex.position;\n"
                             "ADD result.texcoord[0], vertex.position, 1;\nEND\n");
    for (const char* profile : {"gf3", "nv40"}) {
        SCOPED_TRACE(profile);
        const CliRun r = run("eval vp " + quote(vp.string()) + " --profile " + profile +
                             " --attrib 'vertex.position=0x7f800001,0xffbfffff,0x00000001,"
                             "0x80000000' --json");
        ASSERT_EQ(r.rc, 0) << r.err;
        const json j = json::parse(r.out);
        // MOV is a register copy (no flush, no NaN rule): denormal and NaNs keep their bits.
        EXPECT_EQ(j["bits"]["result.position"],
                  json({"0x7f800001", "0xffbfffff", "0x00000001", "0x80000000"}))
            << r.out;
        // An ARB program computes by IEEE 754: arithmetic on a signalling NaN delivers it
        // quieted (quiet bit set, sign and payload kept), so ADD is where it changes.
        EXPECT_EQ(j["bits"]["result.texcoord[0]"][0], "0x7fc00001") << r.out;
        EXPECT_EQ(j["bits"]["result.texcoord[0]"][1], "0xffffffff") << r.out;
    }
}

TEST(EvalBits, BitPatternsParseExactlyForEveryEvalCommand) {
    // 0x3eaaaaab is the binary32 nearest to 1/3: MOV/ADD of it by 0 keep it.
    const fs::path fp = file("b.fp", "!!ARBfp1.0\nMOV result.color, fragment.texcoord[0];\nEND\n");
    const CliRun f =
        run("eval fp " + quote(fp.string()) +
            " --attrib 'fragment.texcoord[0]=0x3eaaaaab,0x00800000,0xbf800000' --json");
    ASSERT_EQ(f.rc, 0) << f.err;
    const json jf = json::parse(f.out);
    EXPECT_EQ(jf["bits"]["result.color"][0], "0x3eaaaaab");
    EXPECT_EQ(jf["bits"]["result.color"][1], "0x00800000");
    EXPECT_EQ(jf["bits"]["result.color"][2], "0xbf800000");
    // Combiners: 0x3f000000 = 0.5 exactly → the 9-bit code round(0.5·255) = 128.
    const fs::path rc = file("b.rc", "!!RC1.0\nout.rgb = col0;\nout.a = col0;\n");
    const CliRun c = run("eval combiners " + quote(rc.string()) +
                         " --reg col0=0x3f000000,0x3f800000,0,0x3f000000 --json");
    ASSERT_EQ(c.rc, 0) << c.err;
    const json jc = json::parse(c.out);
    EXPECT_EQ(jc["raw"]["out"][0], 128);
    EXPECT_EQ(jc["raw"]["out"][1], 255);
    // Texture shader: a coordinate given as bits is passed through exactly.
    const fs::path ts = file("b.ts", "!!TS1.0\npass_through();\nnop();\nnop();\nnop();\n");
    const CliRun t = run("eval texshader " + quote(ts.string()) +
                         " --coord 0=0x3eaaaaab,0x3f000000,0,0x3f800000 --json");
    ASSERT_EQ(t.rc, 0) << t.err;
    const json jt = json::parse(t.out);
    EXPECT_EQ(jt["stages"][0]["tex_bits"][0], "0x3eaaaaab") << t.out;
}

TEST(EvalBatch, VertexCasesInOneProcessWithLocatedErrors) {
    const fs::path vp =
        file("batch.vp", "!!VP1.0\nMOV o[HPOS], v[OPOS];\nRCP o[TEX0].x, v[TEX0].x;\nEND\n");
    const fs::path cases = file("cases.jsonl",
                                "{\"attrib\": [\"v[0]=1,2,3,1\", \"v[8]=3\"]}\n"
                                "\n"
                                "{\"attrib\": \"v[8]=4\", \"profile\": \"exact\"}\n"
                                "{\"attrib\": \"v[99]=1\"}\n"
                                "not json\n"
                                "{\"attrib\": \"v[8]=0x40000000\"}\n");
    const CliRun r = run("eval vp " + quote(vp.string()) + " --batch " + quote(cases.string()));
    EXPECT_EQ(r.rc, 1) << r.err;  // two cases failed
    const std::vector<json> out = jsonLines(r.out);
    ASSERT_EQ(out.size(), 5u) << r.out;
    EXPECT_EQ(out[0]["bits"]["HPOS"],
              json({"0x3f800000", "0x40000000", "0x40400000", "0x3f800000"}));
    EXPECT_EQ(out[0]["bits"]["TEX0"][0], "0x3eaaaaaa");  // gf3: 1/3 toward zero
    EXPECT_EQ(out[1]["arith"], "binary64");
    EXPECT_EQ(out[1]["outputs"]["TEX0"][0].get<double>(), 0.25);
    EXPECT_EQ(out[2]["line"], 4);
    EXPECT_NE(out[2]["error"].get<std::string>().find("v[99]"), std::string::npos);
    EXPECT_EQ(out[3]["line"], 5);
    EXPECT_EQ(out[4]["outputs"]["TEX0"][0].get<double>(), 0.5);  // the batch went on
    EXPECT_NE(r.err.find("cases.jsonl:4: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("cases.jsonl:5: "), std::string::npos) << r.err;
    // --stop-on-error ends at the first failure; stdin works as "-".
    const CliRun s = run("eval vp " + quote(vp.string()) + " --stop-on-error --batch - < " +
                         quote(cases.string()));
    EXPECT_EQ(s.rc, 1);
    EXPECT_EQ(jsonLines(s.out).size(), 3u) << s.out;
}

TEST(EvalBatch, EveryEvalCommandHasABatchMode) {
    const fs::path fp =
        file("bf.fp", "!!ARBfp1.0\nRCP result.color, fragment.texcoord[0].x;\nEND\n");
    const fs::path fc = file("bf.jsonl",
                             "{\"attrib\": \"fragment.texcoord[0]=4\"}\n"
                             "{\"attrib\": \"fragment.texcoord[0]=8\"}\n");
    const CliRun f = run("eval fp " + quote(fp.string()) + " --batch " + quote(fc.string()));
    ASSERT_EQ(f.rc, 0) << f.err;
    const auto fo = jsonLines(f.out);
    ASSERT_EQ(fo.size(), 2u);
    EXPECT_EQ(fo[0]["outputs"]["result.color"][0].get<double>(), 0.25);
    EXPECT_EQ(fo[1]["outputs"]["result.color"][0].get<double>(), 0.125);

    const fs::path rc = file("bc.rc", "!!RC1.0\nout.rgb = col0;\nout.a = col0;\n");
    const fs::path cc =
        file("bc.jsonl", "{\"reg\": \"col0=1,0,0,1\"}\n{\"reg\": \"col0=0,1,0,1\"}\n");
    const CliRun c = run("eval combiners " + quote(rc.string()) + " --batch " + quote(cc.string()));
    ASSERT_EQ(c.rc, 0) << c.err;
    const auto co = jsonLines(c.out);
    ASSERT_EQ(co.size(), 2u);
    EXPECT_EQ(co[0]["raw"]["out"][0], 255);
    EXPECT_EQ(co[1]["raw"]["out"][1], 255);

    const fs::path ts = file("bt.ts", "!!TS1.0\npass_through();\nnop();\nnop();\nnop();\n");
    const fs::path tc =
        file("bt.jsonl", "{\"coord\": \"0=0.25,0.5,0,1\"}\n{\"coord\": \"0=0.75,0,0,1\"}\n");
    const CliRun t = run("eval texshader " + quote(ts.string()) + " --batch " + quote(tc.string()));
    ASSERT_EQ(t.rc, 0) << t.err;
    const auto to = jsonLines(t.out);
    ASSERT_EQ(to.size(), 2u);
    EXPECT_EQ(to[0]["stages"][0]["tex"][0].get<double>(), 0.25);
    EXPECT_EQ(to[1]["stages"][0]["tex"][0].get<double>(), 0.75);
}

TEST(StartUp, CommandsWithoutImagesDoNotLoadTheImageCodecs) {
    // The dynamic loader names every object it maps (LD_DEBUG=files): OpenImageIO must come in
    // only with the image module, at the first image read or write.
    const fs::path vp = file("start.vp", "!!VP1.0\nMOV o[HPOS], v[OPOS];\nEND\n");
    // run() starts the binary once; the second, traced call is the one whose stderr is kept.
    const std::string traced = "; LD_DEBUG=files " + quote(tetrastBin().string());
    const CliRun r =
        run("--help >/dev/null" + traced + " eval vp " + quote(vp.string()) + " --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.err.find("libtbb"), std::string::npos) << "LD_DEBUG gave no file list";
    EXPECT_EQ(r.err.find("libOpenImageIO"), std::string::npos);
    EXPECT_EQ(r.err.find("libtetrast_imageio"), std::string::npos);
    const fs::path png = tmpDir() / "start.png";
    const fs::path scene = file("start.json", R"({"mesh": {"generate": "grid", "n": 3,
        "field": {"type": "sphere"}}, "transfer_function": {"preset": "hot"},
        "image": {"width": 8, "height": 8}})");
    const CliRun w = run("--help >/dev/null" + traced + " render " + quote(scene.string()) +
                         " -o " + quote(png.string()));
    ASSERT_EQ(w.rc, 0) << w.err.substr(0, 2000);
    EXPECT_NE(w.err.find("libtetrast_imageio"), std::string::npos);
}

}  // namespace
}  // namespace tetrast::test
