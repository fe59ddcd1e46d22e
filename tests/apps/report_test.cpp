// The experiment file (located errors, how variants combine with scenes, the reference hash)
// and `tetrast report` as a process on a tiny generated scene: the files it writes, numbers
// equal to `tetrast compare` on the written images, a failed variant as a row, and the
// reference cache (hit on the second run, missed after a TF change).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/cli_run.h"
#include "apps/scene/experiment.h"
#include "core/image.h"
#include "reference/metrics.h"

namespace tetrast::test {
namespace {

using nlohmann::json;

const char* kTinyScene = R"({
  "mesh": {"generate": "grid", "n": [6, 6, 6], "field": {"type": "sphere"}},
  "transfer_function": {"points": [[0.0, 1.0, 0.5, 0.2, 2.0], [1.8, 0.2, 0.4, 1.0, 0.5]]},
  "image": {"width": 64, "height": 64},
  "variant": {"method": "preint", "lut_size": 64}
})";

// A directory of its own per test (the report writes many files).
fs::path freshDir(const std::string& name) {
    const fs::path d = tmpDir() / name;
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

std::string errorOf(const std::string& text, const fs::path& name) {
    try {
        scene::parseExperiment(text, name);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// An experiment over tiny.json (written beside it), `body` inserted after line 3.
std::string experiment(const std::string& variants, const std::string& sceneExtra = "") {
    return "{\n"
           "  \"frames\": 2,\n"
           "  \"scenes\": [{\"file\": \"tiny.json\"" +
           sceneExtra +
           "}],\n"
           "  \"variants\": [\n" +
           variants + "\n  ]\n}\n";
}

class ExperimentFile : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = freshDir("experiment_file");
        writeText(dir_ / "tiny.json", kTinyScene);
    }
    std::string err(const std::string& text) { return errorOf(text, dir_ / "e.json"); }
    fs::path dir_;
};

TEST_F(ExperimentFile, ValuesAndDefaults) {
    const scene::Experiment e = scene::parseExperiment(
        experiment(R"(    {"name": "a", "variant": {"method": "classic"}},
    {"name": "b", "profile": "exact", "set": {"raster.subpixel_bits": 6}})",
                   R"(, "name": "small", "override": {"image": {"width": 32}})"),
        dir_ / "e.json");
    EXPECT_EQ(e.frames, 2);
    EXPECT_EQ(e.warmup, 1);
    ASSERT_EQ(e.scenes.size(), 1u);
    EXPECT_EQ(e.scenes[0].name, "small");
    EXPECT_EQ(e.scenes[0].scene.camera.camera.width, 32);   // the override
    EXPECT_EQ(e.scenes[0].scene.camera.camera.height, 64);  // merged, not replaced
    EXPECT_EQ(e.scenes[0].variants, (std::vector<size_t>{0, 1}));
    // Variant a switches the scene's preint to classic: lut_size (preint only) is dropped.
    const scene::ResolvedVariant a = scene::resolveVariant(e, e.scenes[0], e.variants[0]);
    EXPECT_EQ(a.variant.method(), "classic");
    EXPECT_EQ(a.variant.values().count("lut_size"), 0u);
    EXPECT_EQ(a.profile.name, "gf3");
    // Variant b keeps the scene's method and knob, takes its profile and knob.
    const scene::ResolvedVariant b = scene::resolveVariant(e, e.scenes[0], e.variants[1]);
    EXPECT_EQ(b.variant.method(), "preint");
    EXPECT_EQ(b.variant.get("lut_size"), "64");
    EXPECT_EQ(b.profile.name, "exact");
    EXPECT_EQ(b.profile.knob("raster.subpixel_bits"), "6");
}

TEST_F(ExperimentFile, ErrorsNameTheLine) {
    const std::string ok = R"(    {"name": "a"})";
    EXPECT_NE(err("{\n  \"scenes\": [\"tiny.json\"], \"variants\": [{\"name\": \"a\"}],\n"
                  "  \"framez\": 3\n}")
                  .find("e.json:3: key 'framez': unknown key in the experiment (did you mean "
                        "'frames'?"),
              std::string::npos);
    EXPECT_NE(err("{\n  \"frames\": 0,\n  \"scenes\": []\n}").find("e.json:2: key 'frames'"),
              std::string::npos);
    EXPECT_NE(err("{\n  \"variants\": [{\"name\": \"a\"}]\n}").find("key 'scenes': missing"),
              std::string::npos);
    // Line 6: the second variant. An unknown knob value, located at its key.
    EXPECT_NE(err(experiment(ok + ",\n    {\"name\": \"b\", \"variant\": {\"lut\": \"rgba9\"}}"))
                  .find("e.json:6: key 'variants[1].variant.lut'"),
              std::string::npos);
    EXPECT_NE(err(experiment(ok + ",\n    {\"name\": \"b\", \"variant\": {\"lutt\": 4}}"))
                  .find("e.json:6:"),
              std::string::npos);
    EXPECT_NE(err(experiment(ok + ",\n    {\"name\": \"a\"}"))
                  .find("e.json:6: key 'variants[1].name': "
                        "variant name 'a' is used twice"),
              std::string::npos);
    EXPECT_NE(err(experiment(ok + ",\n    {\"name\": \"b\", \"profile\": \"gf4\"}"))
                  .find("e.json:6: key 'variants[1].profile': unknown profile 'gf4'"),
              std::string::npos);
    EXPECT_NE(err(experiment(ok + ",\n    {\"name\": \"b\", \"set\": {\"raster.nope\": 1}}"))
                  .find("e.json:6: key 'variants[1].set.raster.nope'"),
              std::string::npos);
    EXPECT_NE(err(experiment(ok + ",\n    {\"name\": \"b/c\"}")).find("not a usable name"),
              std::string::npos);
    // Line 3: the scene entry.
    EXPECT_NE(err(experiment(ok, R"(, "variants": ["a", "clasic"])"))
                  .find("e.json:3: key 'scenes[0].variants[1]': no variant named 'clasic' "
                        "(expected one of: a)"),
              std::string::npos);
    EXPECT_NE(err(experiment(ok, R"(, "override": {"image": {"width": 0}})"))
                  .find("e.json:3: key 'image.width': expected an integer in [1, 8192], got 0"),
              std::string::npos);
    EXPECT_NE(err(experiment(ok, R"(, "overide": {})")).find("did you mean 'override'?"),
              std::string::npos);
    const std::string missing =
        err("{\n  \"scenes\": [\n    \"nope.json\"\n  ],\n"
            "  \"variants\": [{\"name\": \"a\"}]\n}");
    EXPECT_NE(missing.find("e.json:3: cannot open scene file"), std::string::npos) << missing;
    // An inline scene is validated with the experiment's lines.
    const std::string inl = err(
        "{\n  \"variants\": [{\"name\": \"a\"}],\n  \"scenes\": [{\"name\": \"x\", \"scene\": {\n"
        "    \"mesh\": {\"generate\": \"grid\", \"n\": 1},\n"
        "    \"transfer_function\": {\"preset\": \"hot\"}}}]\n}");
    EXPECT_NE(inl.find("e.json:4: key 'mesh.n'"), std::string::npos) << inl;
    // An error inside the scene file names the scene file.
    writeText(dir_ / "broken.json",
              "{\"mesh\": {\"generate\": \"grid\"},\n \"transfer_function\": {\"preset\": "
              "\"hot\"},\n \"imgae\": {}\n}");
    const std::string broken =
        err("{\"scenes\": [\"broken.json\"], \"variants\": [{\"name\": \"a\"}]}");
    EXPECT_NE(broken.find("broken.json:3: key 'imgae'"), std::string::npos) << broken;
}

TEST_F(ExperimentFile, ReferenceHashFollowsWhatChangesTheReference) {
    auto hashOf = [&](const std::string& override, const std::string& variant = "{}") {
        const scene::Experiment e =
            scene::parseExperiment(experiment("    {\"name\": \"a\", \"variant\": " + variant + "}",
                                              ", \"override\": " + override),
                                   dir_ / "e.json");
        const scene::ExperimentScene& s = e.scenes[0];
        const TetMesh mesh = scene::loadSceneMesh(s.scene);
        return scene::referenceHash(s, mesh, scene::sceneCamera(s.scene, mesh), e.reference);
    };
    const std::string base = hashOf("{}");
    EXPECT_EQ(base.size(), 16u);
    EXPECT_EQ(hashOf("{}"), base);
    EXPECT_EQ(hashOf("{}", R"({"method": "classic"})"), base);  // variants do not matter
    EXPECT_EQ(hashOf(R"({"profile": "exact"})"), base);
    EXPECT_NE(hashOf(R"({"transfer_function": {"tau_scale": 2}})"), base);
    EXPECT_NE(hashOf(R"({"image": {"width": 65}})"), base);
    EXPECT_NE(hashOf(R"({"image": {"background": [0, 0, 0, 1]}})"), base);
    EXPECT_NE(hashOf(R"({"mesh": {"field": {"type": "linear"}}})"), base);  // mesh content
    EXPECT_NE(hashOf(R"({"camera": {"fit": true, "azimuth_deg": 31}})"), base);
}

// ---------------------------------------------------------------------------------------
// tetrast report as a process

const char* kTinyExperiment = R"({
  "frames": 2,
  "warmup": 0,
  "heatmap_scale": "variant",
  "scenes": [{"file": "tiny.json", "name": "tiny"}],
  "variants": [
    {"name": "preint", "variant": {"method": "preint"}},
    {"name": "classic", "variant": {"method": "classic"}},
    {"name": "preint_exact", "variant": {"method": "preint"}, "profile": "exact"},
    {"name": "kraus_gf3", "variant": {"method": "kraus"}, "profile": "gf3"}
  ]
})";

json compareJson(const fs::path& a, const fs::path& b) {
    const CliRun r = run("compare --json " + quote(a.string()) + " " + quote(b.string()));
    EXPECT_EQ(r.rc, 0) << r.err;
    return json::parse(r.out);
}

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> v;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) v.push_back(l);
    return v;
}

TEST(ReportCli, WritesTheReportWithNumbersOfCompare) {
    const fs::path dir = freshDir("report_cli"), out = dir / "out";
    writeText(dir / "tiny.json", kTinyScene);
    writeText(dir / "e.json", kTinyExperiment);
    const CliRun r = run("report " + quote((dir / "e.json").string()) + " -o " +
                         quote(out.string()) + " --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(json::parse(slurp(out / "results.json")), j);
    EXPECT_EQ(j["frames"], 2);
    ASSERT_EQ(j["scenes"].size(), 1u);
    const json& s = j["scenes"][0];
    EXPECT_EQ(s["width"], 64);
    EXPECT_EQ(s["tets"], 5 * 5 * 5 * 5);
    EXPECT_FALSE(s["reference"]["cached"].get<bool>());
    ASSERT_EQ(s["variants"].size(), 4u);
    const fs::path ref = out / s["reference"]["exr"].get<std::string>();
    for (size_t i = 0; i < 3; ++i) {
        const json& v = s["variants"][i];
        SCOPED_TRACE(v["name"].get<std::string>());
        ASSERT_EQ(v["status"], "ok");
        EXPECT_EQ(v["frame_seconds"].size(), 2u);
        EXPECT_GT(v["seconds"].get<double>(), 0.0);
        EXPECT_EQ(v["tets_drawn"], 5 * 5 * 5 * 5);
        // The numbers are those of `tetrast compare` on the written images (the process
        // for the first variant, its function for the others: a process costs a second).
        const fs::path exr = out / v["exr"].get<std::string>();
        if (i == 0) {
            const json c = compareJson(exr, ref);
            for (const char* k : {"rmse", "max_abs", "mean_abs", "over_1_255", "ssim_luma"})
                EXPECT_EQ(v[k].get<double>(), c[k].get<double>()) << k;
        }
        const reference::ImageMetrics m = reference::compareImages(readImage(exr), readImage(ref));
        EXPECT_EQ(v["rmse"].get<double>(), m.rmse);
        EXPECT_EQ(v["max_abs"].get<double>(), m.maxAbs);
        EXPECT_EQ(v["mean_abs"].get<double>(), m.meanAbs);
        EXPECT_EQ(v["over_1_255"].get<double>(), m.over1);
        EXPECT_EQ(v["ssim_luma"].get<double>(), m.ssimLuma);
        EXPECT_GT(v["rmse"].get<double>(), 0.0);  // an emulation is never exact
        // The heat map's scale is in its own file name, as `compare --diff` makes it.
        EXPECT_EQ(v["diff_scale"].get<double>(), v["max_abs"].get<double>());
        EXPECT_TRUE(fs::exists(out / v["diff"].get<std::string>()));
        EXPECT_EQ(readImage(out / v["image"].get<std::string>()).width(), 64);
    }
    EXPECT_EQ(s["variants"][1]["variant"]["method"], "classic");
    EXPECT_EQ(s["variants"][2]["profile"], "exact");
    // pt/kraus needs ARB_fragment_program, which gf3 does not expose: a failed row.
    EXPECT_EQ(s["variants"][3]["status"], "failed");
    EXPECT_NE(s["variants"][3]["error"].get<std::string>().find("ARB_fragment_program"),
              std::string::npos);

    const std::vector<std::string> csv = lines(slurp(out / "results.csv"));
    ASSERT_EQ(csv.size(), 5u);
    EXPECT_EQ(csv[0].rfind("scene,variant,status,algorithm,method,", 0), 0u);
    EXPECT_EQ(csv[1].rfind("tiny,preint,ok,pt,preint,", 0), 0u) << csv[1];
    EXPECT_EQ(csv[2].rfind("tiny,classic,ok,pt,classic,", 0), 0u) << csv[2];
    EXPECT_EQ(csv[4].rfind("tiny,kraus_gf3,failed,pt,kraus,", 0), 0u) << csv[4];
    EXPECT_NE(csv[1].find(fmt::format(",{:.9g},", s["variants"][0]["rmse"].get<double>())),
              std::string::npos)
        << csv[1];

    const std::string html = slurp(out / "index.html");
    for (const char* f : {"tiny/reference.png", "tiny/preint.png", "tiny/preint.diff.png",
                          "tiny/classic.diff.png", "failed: "})
        EXPECT_NE(html.find(f), std::string::npos) << f;
    if (s["chart"].is_string()) {  // gnuplot installed
        const std::string svg = slurp(out / s["chart"].get<std::string>());
        EXPECT_NE(svg.find("<svg"), std::string::npos);
        EXPECT_NE(svg.find("preint_exact"), std::string::npos);  // a point label
        EXPECT_NE(html.find("tiny/chart.svg"), std::string::npos);
    } else {
        EXPECT_NE(html.find("no chart: gnuplot is not installed"), std::string::npos);
    }
}

TEST(ReportCli, ReferenceCacheIsHitAndInvalidatedByTheTransferFunction) {
    const fs::path dir = freshDir("report_cache"), out = dir / "out";
    writeText(dir / "tiny.json", kTinyScene);
    writeText(dir / "e.json", R"({"frames": 1, "warmup": 0, "scenes": ["tiny.json"],
        "variants": [{"name": "classic", "variant": {"method": "classic"}}]})");
    const std::string cmd =
        "report " + quote((dir / "e.json").string()) + " -o " + quote(out.string()) + " --json";
    auto runOnce = [&] {
        const CliRun r = run(cmd);
        EXPECT_EQ(r.rc, 0) << r.err;
        return json::parse(r.out)["scenes"][0];
    };
    const json first = runOnce();
    EXPECT_FALSE(first["reference"]["cached"].get<bool>());
    EXPECT_GT(first["reference"]["seconds"].get<double>(), 0.0);
    const std::string hash = first["reference"]["hash"];
    EXPECT_TRUE(fs::exists(out / "cache" / (hash + ".exr")));

    const json second = runOnce();
    EXPECT_TRUE(second["reference"]["cached"].get<bool>());
    EXPECT_EQ(second["reference"]["hash"], hash);
    EXPECT_EQ(second["reference"]["seconds"].get<double>(), 0.0);
    EXPECT_EQ(second["variants"][0]["rmse"], first["variants"][0]["rmse"]);

    std::string changed = kTinyScene;
    changed.replace(changed.find("2.0]"), 4, "3.0]");  // the first TF point's tau
    writeText(dir / "tiny.json", changed);
    const json third = runOnce();
    EXPECT_FALSE(third["reference"]["cached"].get<bool>());
    EXPECT_NE(third["reference"]["hash"], hash);
}

TEST(ReportCli, ExperimentErrorsAreLocated) {
    const fs::path dir = freshDir("report_errors");
    writeText(dir / "tiny.json", kTinyScene);
    writeText(dir / "e.json",
              "{\"scenes\": [\"tiny.json\"],\n \"variants\": [{\"name\": \"a\",\n"
              "  \"variant\": {\"sort\": \"bogus\"}}]}");
    expectInputError(
        run("report " + quote((dir / "e.json").string()) + " -o " + quote((dir / "out").string())),
        "e.json:3: key 'variants[0].variant.sort'", "bogus");
}

}  // namespace
}  // namespace tetrast::test
