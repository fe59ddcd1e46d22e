// Output files of the CLI as other programs see them: the PNG of `render` read by
// OpenImageIO's default path (oiiotool, not our reader) against the EXR of the same render,
// an emission-only PNG that is visible, /dev/full reported, `mesh convert` onto its own input,
// and `mesh info` / `mesh convert` conventions.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "apps/cli_run.h"
#include "core/image.h"

namespace tetrast::test {
namespace {

std::string gridScene(const std::string& model, const std::string& tf, const std::string& extra) {
    return R"({
  "mesh": {"generate": "grid", "n": [6, 6, 6], "bounds": [[-1, -1, -1], [1, 1, 1]],
           "field": {"type": "sphere"}, "split": 5},
  "transfer_function": )" +
           tf + R"(,
  "model": ")" +
           model +
           R"(",
  "camera": {"projection": "orthographic", "fit": true},
  "image": {"width": 48, "height": 40)" +
           extra + R"(},
  "variant": )" +
           (model == "emission"
                ? std::string(R"({"algorithm": "vicp", "method": "gf3"})")
                : std::string(R"({"algorithm": "pt", "method": "preint", "lut_size": 64})")) +
           R"(
})";
}

const char* kTf = R"({"points": [[0.0, 1.0, 0.5, 0.2, 2.0], [1.8, 0.2, 0.4, 1.0, 0.5]]})";

bool haveOiiotool() { return std::system("oiiotool --help >/dev/null 2>&1") == 0; }

// The PNG as OpenImageIO's default reading gives it (associated alpha, or RGB), stored as
// float EXR by oiiotool so that our reader only has to read back floats.
Image pngThroughOiio(const fs::path& png) {
    const fs::path exr = png.string() + ".oiio.exr";
    const std::string cmd =
        "oiiotool " + quote(png.string()) + " -d float -o " + quote(exr.string()) + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return readImage(exr);
}

void renderBoth(const fs::path& scene, const fs::path& png, const fs::path& exr) {
    const CliRun a = run("render " + quote(scene.string()) + " -o " + quote(png.string()));
    ASSERT_EQ(a.rc, 0) << a.err;
    const CliRun b = run("render " + quote(scene.string()) + " -o " + quote(exr.string()));
    ASSERT_EQ(b.rc, 0) << b.err;
}

TEST(OutputCli, PngReadByOpenImageIoMatchesTheExrWithinOneStep) {
    if (!haveOiiotool()) GTEST_SKIP() << "oiiotool (openimageio-tools) is not installed";
    const fs::path scene = tmpDir() / "straight.json", png = tmpDir() / "straight.png",
                   exr = tmpDir() / "straight.exr";
    writeText(scene, gridScene("emission_absorption", kTf, ""));
    renderBoth(scene, png, exr);
    const Image ref = readImage(exr);  // premultiplied floats
    ASSERT_TRUE(straightAlphaRepresentable(ref));
    const Image got = pngThroughOiio(png);  // OIIO premultiplies the straight PNG
    ASSERT_EQ(got.width(), ref.width());
    double maxErr = 0, maxAlpha = 0;
    for (size_t i = 0; i < ref.data().size(); ++i)
        maxErr = std::max(maxErr, std::abs(double{got.data()[i]} - double{ref.data()[i]}));
    for (size_t i = 3; i < ref.data().size(); i += 4)
        maxAlpha = std::max(maxAlpha, double{ref.data()[i]});
    EXPECT_GT(maxAlpha, 0.2);  // the volume covers part of the image
    // Straight colour and alpha each within half a step; their product within one step.
    EXPECT_LE(maxErr, 1.0 / 255.0 + 1e-6);
    // `tetrast compare` reads the PNG the same standard way: it agrees with the EXR too.
    const CliRun c = run("compare " + quote(png.string()) + " " + quote(exr.string()) + " --json");
    ASSERT_EQ(c.rc, 0) << c.err;
    EXPECT_LE(nlohmann::json::parse(c.out)["max_abs"].get<double>(), 1.0 / 255.0 + 1e-6);
}

TEST(OutputCli, EmissionOnlyPngIsOpaqueAndVisible) {
    if (!haveOiiotool()) GTEST_SKIP() << "oiiotool (openimageio-tools) is not installed";
    const fs::path scene = tmpDir() / "emission.json", png = tmpDir() / "emission.png",
                   exr = tmpDir() / "emission.exr";
    writeText(
        scene,
        gridScene("emission",
                  R"({"points": [[0.0, 1.0, 0.5, 0.2, 0.3], [1.8, 0.2, 0.4, 1.0, 0.1]]})", ""));
    renderBoth(scene, png, exr);
    const Image ref = readImage(exr);
    ASSERT_FALSE(straightAlphaRepresentable(ref));  // light with alpha 0
    const Image got = pngThroughOiio(png);
    double maxErr = 0, maxColour = 0;
    for (size_t i = 0; i < ref.pixelCount(); ++i) {
        EXPECT_EQ(got.data()[4 * i + 3], 1.f) << "pixel " << i << " is not opaque";
        for (size_t c = 0; c < 3; ++c) {
            // Documented: the premultiplied colour over black, i.e. the EXR's colour.
            const double want = std::min(1.0, std::max(0.0, double{ref.data()[4 * i + c]}));
            maxErr = std::max(maxErr, std::abs(double{got.data()[4 * i + c]} - want));
            maxColour = std::max(maxColour, double{got.data()[4 * i + c]});
        }
    }
    EXPECT_GT(maxColour, 0.1);  // visible, not black
    EXPECT_LE(maxErr, 0.5 / 255.0 + 1e-6);
    // The file itself has no alpha channel (iinfo reports 3 channels).
    const fs::path info = tmpDir() / "iinfo.txt";
    ASSERT_EQ(std::system(("iinfo " + quote(png.string()) + " > " + quote(info.string())).c_str()),
              0);
    EXPECT_NE(slurp(info).find("3 channel"), std::string::npos) << slurp(info);
}

TEST(OutputCli, FullDiskIsAnErrorNotSuccess) {
    if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
    const fs::path scene = tmpDir() / "full.json", link = tmpDir() / "full.png";
    writeText(scene, gridScene("emission_absorption", kTf, ""));
    fs::remove(link);
    fs::create_symlink("/dev/full", link);
    const CliRun r = run("render " + quote(scene.string()) + " -o " + quote(link.string()));
    EXPECT_EQ(r.rc, 1) << r.out;
    EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
    const fs::path vtk = tmpDir() / "full.vtk";
    fs::remove(vtk);
    fs::create_symlink("/dev/full", vtk);
    const CliRun s = run("mesh generate grid --n 3 -o " + quote(vtk.string()));
    EXPECT_EQ(s.rc, 1) << s.out;
    EXPECT_NE(s.err.find("No space left on device"), std::string::npos) << s.err;
}

TEST(OutputCli, MeshConvertOntoItsInputKeepsItReadable) {
    const fs::path vtk = tmpDir() / "self.vtk";
    ASSERT_EQ(run("mesh generate grid --n 4 -o " + quote(vtk.string())).rc, 0);
    const CliRun r = run("mesh convert " + quote(vtk.string()) + " " + quote(vtk.string()));
    ASSERT_EQ(r.rc, 0) << r.err;
    const CliRun info = run("mesh info " + quote(vtk.string()) + " --json");
    ASSERT_EQ(info.rc, 0) << info.err;
    EXPECT_EQ(nlohmann::json::parse(info.out)["tets"].get<int>(), 3 * 3 * 3 * 5);
    // A failing conversion leaves the input as it was.
    const std::string before = slurp(vtk);
    const CliRun bad = run("mesh convert " + quote(vtk.string()) + " " +
                           quote((tmpDir() / "no" / "dir" / "x.vtk").string()));
    EXPECT_EQ(bad.rc, 1);
    EXPECT_EQ(slurp(vtk), before);
}

TEST(OutputCli, MeshConvertToSurfaceReportsTriangles) {
    const fs::path vtk = tmpDir() / "cube.vtk", stl = tmpDir() / "cube.stl";
    ASSERT_EQ(run("mesh generate grid --n 3 -o " + quote(vtk.string())).rc, 0);
    const CliRun r = run("mesh convert " + quote(vtk.string()) + " " + quote(stl.string()));
    ASSERT_EQ(r.rc, 0) << r.err;
    // A 2×2×2-cell cube: 6 faces × 4 squares × 2 triangles = 48 boundary triangles, and the
    // binary STL holds 80 + 4 + 50 bytes per triangle.
    EXPECT_NE(r.out.find("48 triangles"), std::string::npos) << r.out;
    EXPECT_EQ(fs::file_size(stl), 84u + 50u * 48u);
}

TEST(OutputCli, MeshInfoOfASceneNeedsNoTransferFunction) {
    const fs::path scene = tmpDir() / "meshonly.json";
    writeText(scene, R"({"mesh": {"generate": "grid", "n": 3, "field": {"type": "sphere"}}})");
    const CliRun r = run("mesh info " + quote(scene.string()) + " --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["vertices"].get<int>(), 27);
    // A bad mesh object is still a located error.
    writeText(scene, "{\n  \"mesh\": {\"generate\": \"grid\", \"n\": -3}\n}\n");
    const CliRun bad = run("mesh info " + quote(scene.string()));
    EXPECT_EQ(bad.rc, 1);
    EXPECT_NE(bad.err.find("meshonly.json:2"), std::string::npos) << bad.err;
}

TEST(OutputCli, GlobalOptionsAreAcceptedAfterTheSubcommand) {
    const fs::path scene = tmpDir() / "threads.json", png = tmpDir() / "threads.png";
    writeText(scene, gridScene("emission_absorption", kTf, ""));
    const CliRun r = run("render " + quote(scene.string()) + " -o " + quote(png.string()) +
                         " --threads 1 --no-progress");
    EXPECT_EQ(r.rc, 0) << r.err;
    const CliRun m = run("mesh info " + quote(scene.string()) + " --threads 2");
    EXPECT_EQ(m.rc, 0) << m.err;
    EXPECT_EQ(run("render " + quote(scene.string()) + " -o x.png --no-such-option").rc, 2);
}

TEST(OutputCli, ProgressBarOnlyWhenAskedOffATerminal) {
    const fs::path scene = tmpDir() / "progress.json", exr = tmpDir() / "progress.exr";
    writeText(scene, gridScene("emission_absorption", kTf, ""));
    // The tests' stderr is a file, not a terminal: no bar unless --progress forces one.
    const CliRun quiet = run("reference " + quote(scene.string()) + " -o " + quote(exr.string()));
    ASSERT_EQ(quiet.rc, 0) << quiet.err;
    EXPECT_EQ(quiet.err.find("reference ["), std::string::npos) << quiet.err;
    const CliRun forced =
        run("reference " + quote(scene.string()) + " -o " + quote(exr.string()) + " --progress");
    ASSERT_EQ(forced.rc, 0) << forced.err;
    EXPECT_NE(forced.err.find("reference ["), std::string::npos) << forced.err;
    EXPECT_NE(forced.err.find("100%"), std::string::npos) << forced.err;
    EXPECT_NE(forced.err.find("ETA"), std::string::npos) << forced.err;
    EXPECT_EQ(forced.out.find("ETA"), std::string::npos);  // never on stdout
    const CliRun sorted = run("sort " + quote(scene.string()) + " --verify --progress");
    ASSERT_EQ(sorted.rc, 0) << sorted.err;
    EXPECT_NE(sorted.err.find("verify ["), std::string::npos) << sorted.err;
    EXPECT_EQ(run("render " + quote(scene.string()) + " -o x.png --progress --no-progress").rc, 2);
}

}  // namespace
}  // namespace tetrast::test
