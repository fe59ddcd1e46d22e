// `tetrast eval texshader` as a process: the Weiler minimum texture and a dependent 2D lookup
// into an image table (the paper's 2D-table variant of Fig. 8), depth replace and cull,
// located script errors, unsupported ops and usage errors.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "apps/cli_run.h"
#include "core/image.h"

namespace tetrast::test {
namespace {

fs::path script(const std::string& name, const std::string& text) {
    const fs::path p = tmpDir() / name;
    writeText(p, text);
    return p;
}

TEST(EvalTexShaderCli, MinimumTextureAndDependentTableLookup) {
    // 8×8 table: texel (x, y) = (30x, 30y, 7, 255)/255; NEAREST.
    Image table(8, 8);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            table.set(x, y, {float(30 * x) / 255.f, float(30 * y) / 255.f, 7.f / 255.f, 1.f});
    const fs::path png = tmpDir() / "table.png";
    writeImage(png, table, ImageWriteOptions{false, false, AlphaStorage::Stored});
    const fs::path ts = script("fig8_2d.ts", R"(!!TS1.0
texture_3d();                // minimum texture, q = w divides
dot_product_2d_1of2(tex0);   // s_b = g_d*l + s_f
dot_product_2d_2of2(tex0);   // s_f, and the lookup at (s_b, s_f)
nop();
)");
    // Ray parameters at texel centres (3.5, 7.5, 10.5)/16 times w = 2; g_d = 0.5, s_f = 0.3.
    const CliRun r = run("eval texshader " + quote(ts.string()) +
                         " --tex 0=generated:min-rgba:16 --tex " + quote("2=" + png.string()) +
                         "@nearest --coord 0=0.4375,0.9375,1.3125,2 --coord 1=1,0,0.3 "
                         "--coord 2=0,0,0.3 --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["profile"], "gf3");
    EXPECT_EQ(j["arith"], "binary32");
    const auto& st = j["stages"];
    ASSERT_EQ(st.size(), 4u);
    EXPECT_EQ(st[0]["op"], "TEXTURE_3D");
    EXPECT_EQ(st[0]["type"], "unsigned_rgba");
    // min = 3.5/16 stored as round(0.21875·255) = 56 → l/w = 56/255.
    EXPECT_EQ(st[0]["tex"][0].get<double>(), double(56.f / 255.f));
    EXPECT_EQ(st[0]["tex"][2].get<double>(), 1.0);
    EXPECT_EQ(st[1]["type"], "float");
    EXPECT_EQ(st[1]["shader"][0].get<double>(), double(56.f / 255.f + 0.3f));
    EXPECT_EQ(st[1]["tex"], nlohmann::json({0.0, 0.0, 0.0, 0.0}));
    // s_b = 0.5196 → column 4, s_f = 0.3 → row 2.
    EXPECT_EQ(st[2]["op"], "DOT_PRODUCT_TEXTURE_2D_NV");
    EXPECT_EQ(st[2]["tex"][0].get<double>(), double(120.f / 255.f));
    EXPECT_EQ(st[2]["tex"][1].get<double>(), double(60.f / 255.f));
    EXPECT_EQ(st[2]["tex_bits"][3], "0x3f800000");
    EXPECT_EQ(j["kill"], false);
    EXPECT_TRUE(j["depth"].is_null());

    // Text form prints every stage with bit patterns.
    const CliRun t = run("eval texshader " + quote(ts.string()) +
                         " --tex 0=generated:min-rgba:16 --coord 0=0.4375,0.9375,1.3125,2");
    ASSERT_EQ(t.rc, 0) << t.err;
    EXPECT_NE(t.out.find("unit 0  TEXTURE_3D  unsigned_rgba"), std::string::npos) << t.out;
    EXPECT_NE(t.out.find("inconsistent"), std::string::npos) << t.out;  // unit 2: no texture
    EXPECT_NE(t.out.find("0x3f800000"), std::string::npos) << t.out;
}

TEST(EvalTexShaderCli, DepthReplaceAndCull) {
    const fs::path ts = script("depth.ts",
                               "!!TS1.0\npass_through();\ndot_product_depth_replace_1of2(tex0);\n"
                               "dot_product_depth_replace_2of2(tex0);\n");
    const CliRun r = run("eval texshader " + quote(ts.string()) +
                         " --coord 0=1,0,0,1 --coord 1=1,0,0 --coord 2=2,0,0 --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["depth"].get<double>(), 0.5);
    EXPECT_EQ(j["depth_bits"], "0x3f000000");
    EXPECT_EQ(j["kill"], false);
    const fs::path cull =
        script("cull.ts",
               "!!TS1.0\ncull_fragment(LESS_THAN_ZERO, GEQUAL_TO_ZERO, GEQUAL_TO_ZERO, "
               "GEQUAL_TO_ZERO);\n");
    EXPECT_EQ(nlohmann::json::parse(
                  run("eval texshader " + quote(cull.string()) + " --coord 0=0,0,0,0 --json")
                      .out)["kill"],
              true);
}

// OFFSET_TEXTURE_2D_SCALE with a generated DSDT8_MAG8 texel: offset (0.125, −0.25), magnitude
// 0, scale 2, bias 0.5 → the table texel at (0.425, 0.45) with RGB × 0.5.
TEST(EvalTexShaderCli, Offset2DScaleWithAGeneratedDsdtMagTexel) {
    Image table(8, 8);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            table.set(x, y, {float(30 * x) / 255.f, float(30 * y) / 255.f, 7.f / 255.f, 1.f});
    const fs::path png = tmpDir() / "scale_table.png";
    writeImage(png, table, ImageWriteOptions{false, false, AlphaStorage::Stored});
    const fs::path ts =
        script("scale.ts", "!!TS1.0\ntexture_2d();\noffset_2d_scale(tex0, 1, 0, 0, 1, 2, 0.5);\n");
    const std::string base = "eval texshader " + quote(ts.string()) + " --tex " +
                             quote("1=" + png.string()) +
                             "@nearest --coord 0=0.5,0.5 --coord "
                             "1=0.3,0.7 --json --tex 0=";
    const CliRun r = run(base + "generated:dsdt-mag:0.125,-0.25,0");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const auto& st = j["stages"];
    EXPECT_EQ(st[0]["type"], "dsdt_mag");
    EXPECT_EQ(st[0]["shader"], nlohmann::json({0.125, -0.25, 0.0, 0.0}));
    EXPECT_EQ(st[0]["tex"], nlohmann::json({0.0, 0.0, 0.0, 0.0}));
    EXPECT_EQ(st[1]["op"], "OFFSET_TEXTURE_2D_SCALE_NV");
    EXPECT_EQ(st[1]["consistent"], true);
    const double half = double(90.f / 255.f * 0.5f);
    EXPECT_EQ(st[1]["tex"], nlohmann::json({half, half, double(7.f / 255.f * 0.5f), 1.0}));
    EXPECT_EQ(st[1]["shader"][0].get<double>(), double(90.f / 255.f));  // unscaled
    // DSDT8 has no magnitude: the _SCALE stage is inconsistent (NONE).
    const auto d = nlohmann::json::parse(run(base + "generated:dsdt:0.125,-0.25").out);
    EXPECT_EQ(d["stages"][1]["consistent"], false);
    EXPECT_EQ(d["stages"][1]["tex"], nlohmann::json({0.0, 0.0, 0.0, 0.0}));
    // The vibrance reaches TEXTURE0 as alpha: 0.2 → code 51.
    const auto v =
        nlohmann::json::parse(run(base + "generated:dsdt-mag-vib:0.125,-0.25,0,0.2").out);
    EXPECT_EQ(v["stages"][0]["tex"][3].get<double>(), double(51.f / 255.f));
    EXPECT_EQ(v["stages"][1]["tex"][0].get<double>(), half);
    const CliRun bad = run(base + "generated:dsdt-mag:0.125,-0.25");
    EXPECT_EQ(bad.rc, 2);
    EXPECT_NE(bad.err.find("DS,DT,MAG"), std::string::npos) << bad.err;
}

TEST(EvalTexShaderCli, ErrorsAreLocatedUnsupportedNamedAndUsageExitsTwo) {
    const fs::path bad = script("bad.ts", "!!TS1.0\ntexture_2d();\ntexture_9d();\n");
    expectInputError(run("eval texshader " + quote(bad.string())), "bad.ts:3: column 1",
                     "unknown texture shader instruction");
    const fs::path cube =
        script("cube.ts",
               "!!TS1.0\ntexture_2d();\ndot_product_cube_map_and_reflect_cube_map_eye_from_qs_"
               "1of3(tex0);\ndot_product_cube_map_and_reflect_cube_map_eye_from_qs_2of3(tex0);\n"
               "dot_product_cube_map_and_reflect_cube_map_eye_from_qs_3of3(tex0);\n");
    const CliRun c = run("eval texshader " + quote(cube.string()));
    EXPECT_EQ(c.rc, 1);
    EXPECT_NE(c.err.find("DOT_PRODUCT_DIFFUSE_CUBE_MAP_NV"), std::string::npos) << c.err;
    EXPECT_NE(c.err.find("unsupported"), std::string::npos) << c.err;
    // Usage is checked before the script is read.
    EXPECT_EQ(run("eval texshader " + quote(bad.string()) + " --tex 9=generated:min:4").rc, 2);
}

}  // namespace
}  // namespace tetrast::test
