// `tetrast render` as a process: --list, a small generated scene to PNG with --json
// statistics, and located errors for bad variants and knobs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "apps/cli_run.h"
#include "core/image.h"

namespace tetrast::test {
namespace {

std::string smallScene(const std::string& variant) {
    return R"({
  "mesh": {"generate": "grid", "n": [6, 6, 6], "bounds": [[-1, -1, -1], [1, 1, 1]],
           "field": {"type": "sphere"}, "split": 5},
  "transfer_function": {"points": [[0.0, 1.0, 0.5, 0.2, 2.0], [1.8, 0.2, 0.4, 1.0, 0.5]]},
  "model": "emission_absorption",
  "camera": {"projection": "perspective", "fit": true, "fov_y_deg": 30},
  "image": {"width": 64, "height": 48},
  "variant": )" +
           variant + R"(
})";
}

TEST(RenderCli, ListNamesEveryMethodAndKnob) {
    const CliRun r = run("render --list");
    ASSERT_EQ(r.rc, 0) << r.err;
    for (const char* s : {"pt/classic", "pt/preint", "lut_scale", "gf3", "raster.subpixel_bits"})
        EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

TEST(RenderCli, RendersASceneAndReportsStatistics) {
    const fs::path scene = tmpDir() / "small.json", png = tmpDir() / "small.png";
    writeText(scene, smallScene(R"({"algorithm": "pt", "method": "preint", "lut_size": 64})"));
    const CliRun r = run("render " + quote(scene.string()) +
                         " --set raster.subpixel_bits=6 --json -o " + quote(png.string()));
    ASSERT_EQ(r.rc, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    for (const char* k :
         {"seconds", "tets_drawn", "tets_culled", "triangles", "fragments", "tets_per_second"})
        EXPECT_TRUE(j.contains(k)) << k;
    for (const char* k : {"prepare", "sort", "tables", "draw"})
        EXPECT_TRUE(j["seconds"].contains(k)) << k;
    EXPECT_EQ(j["tets_drawn"].get<int>(), 5 * 5 * 5 * 5);
    EXPECT_EQ(j["knobs"]["raster.subpixel_bits"], "6");
    EXPECT_GT(j["fragments"].get<int>(), 0);
    const Image img = readImage(png);
    EXPECT_EQ(img.width(), 64);
    EXPECT_EQ(img.height(), 48);
    EXPECT_GT(img.at(32, 24)[3], 0.1f);  // the grid covers the image centre
}

TEST(RenderCli, BadVariantsAndKnobsAreLocatedErrors) {
    const fs::path scene = tmpDir() / "bad.json", png = tmpDir() / "bad.png";
    writeText(scene, smallScene(R"({"algorithm": "pt", "method": "preint", "lut": "rgba9"})"));
    expectInputError(run("render " + quote(scene.string()) + " -o " + quote(png.string())),
                     "bad.json:8: key 'variant.lut'", "auto | rgba8 | float");
    writeText(scene, smallScene(R"({"algorithm": "pt", "method": "classic"})"));
    expectInputError(
        run("render " + quote(scene.string()) + " --variant nope=1 -o " + quote(png.string())),
        "nope", "knobs:");
    expectInputError(run("render " + quote(scene.string()) + " --set raster.subpixel_bits=99 -o " +
                         quote(png.string())),
                     "raster.subpixel_bits", "99");
    const CliRun usage = run("render " + quote(scene.string()));
    EXPECT_EQ(usage.rc, 2) << usage.err;
}

}  // namespace
}  // namespace tetrast::test
