// `tetrast reference` and `tetrast compare` end to end: the exact ground truth of a
// closed-form scene, the image metrics and their errors. Runs the binary named by
// $TETRAST_BIN (set by ctest; cli_run.h).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/cli_run.h"
#include "core/image.h"

namespace tetrast::test {
namespace {

TEST(ReferenceCli, CompareMetricsAndErrors) {
    const fs::path d = tmpDir();
    Image a(16, 12, {0.25f, 0.5f, 0.75f, 1.0f}), b = a;
    b.pixel(3, 4)[0] = 0.5f;
    writeImage(d / "a.exr", a);
    writeImage(d / "b.exr", b);
    writeImage(d / "c.exr", Image(8, 8));
    const CliRun r = run("compare " + (d / "a.exr").string() + " " + (d / "b.exr").string() +
                         " --json --diff " + (d / "diff.png").string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_DOUBLE_EQ(j["max_abs"].get<double>(), 0.25);
    EXPECT_NEAR(j["rmse"].get<double>(), std::sqrt(0.25 * 0.25 / (16 * 12 * 4)), 1e-12);
    EXPECT_DOUBLE_EQ(j["over_4_255"].get<double>(), 1.0 / 192.0);
    EXPECT_TRUE(fs::exists(d / "diff.scale-2.500e-01.png"));
    const CliRun bad = run("compare " + (d / "a.exr").string() + " " + (d / "c.exr").string());
    EXPECT_EQ(bad.rc, 1);
    EXPECT_NE(bad.err.find("same size"), std::string::npos) << bad.err;
    const CliRun usage =
        run("compare " + (d / "a.exr").string() + " " + (d / "b.exr").string() + " --channels rg");
    EXPECT_EQ(usage.rc, 2) << usage.out << usage.err;
    fs::remove_all(d);
}

TEST(ReferenceCli, ReferenceClosedFormScene) {
    const fs::path d = tmpDir();
    // Unit cube, s = x, tau = 1 + 2s, white, orthographic down −z: alpha = 1 − exp(−(1 + 2x)).
    std::ofstream(d / "cube.json") << R"({
  "mesh": {"generate": "grid", "n": [5, 5, 5], "bounds": [[0,0,0],[1,1,1]],
           "field": {"type": "linear", "gradient": [1, 0, 0], "offset": 0}, "split": 5},
  "transfer_function": {"points": [[0, 1, 1, 1, 1], [1, 1, 1, 1, 3]]},
  "model": "emission_absorption",
  "camera": {"projection": "orthographic", "eye": [0.5, 0.5, 3], "target": [0.5, 0.5, 0],
             "height": 1},
  "image": {"width": 8, "height": 8}
})";
    const CliRun r =
        run("reference " + (d / "cube.json").string() + " -o " + (d / "out.exr").string() +
            " --json --segments " + (d / "seg.exr").string() + " --epsilon 0");
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["rays"].get<int>(), 64);
    EXPECT_EQ(j["walk_failures"].get<int>(), 0);
    EXPECT_GT(j["segments_per_ray"].get<double>(), 1.0);
    const Image img = readImage(d / "out.exr");
    ASSERT_EQ(img.width(), 8);
    for (int x = 0; x < 8; ++x) {
        const double s = (x + 0.5) / 8.0;
        EXPECT_NEAR(img.at(x, 3)[3], 1.0 - std::exp(-(1.0 + 2.0 * s)), 1e-6);
        EXPECT_NEAR(img.at(x, 3)[0], 1.0 - std::exp(-(1.0 + 2.0 * s)), 1e-6);
    }
    const Image seg = readImage(d / "seg.exr");
    EXPECT_GE(seg.at(4, 4)[0], 1.0f);
    EXPECT_EQ(seg.at(4, 4)[2], 1.0f);  // one boundary entry
    // Quadrature mode agrees; bad options are usage errors.
    const CliRun q = run("reference " + (d / "cube.json").string() + " -o " +
                         (d / "q.exr").string() + " --mode quadrature --epsilon 0");
    ASSERT_EQ(q.rc, 0) << q.out << q.err;
    const CliRun cmp =
        run("compare " + (d / "out.exr").string() + " " + (d / "q.exr").string() + " --json");
    EXPECT_LT(nlohmann::json::parse(cmp.out)["max_abs"].get<double>(), 1e-6);
    EXPECT_EQ(run("reference " + (d / "cube.json").string() + " -o x.exr --mode fast").rc, 2);
    EXPECT_EQ(run("reference " + (d / "cube.json").string() + " -o x.exr --spp 0").rc, 2);
    fs::remove_all(d);
}

}  // namespace
}  // namespace tetrast::test
