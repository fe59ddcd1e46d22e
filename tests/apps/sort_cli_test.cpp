// `tetrast sort` end to end: runs the CLI binary ($TETRAST_BIN, set by ctest; cli_run.h) on
// generated scenes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "apps/cli_run.h"
#include "test_data.h"

namespace tetrast::test {
namespace {

fs::path writeScene(const std::string& name, const std::string& mesh, const std::string& camera,
                    const std::string& variant = "{\"algorithm\": \"pt\"}") {
    const fs::path f = tmpDir() / name;
    std::ofstream(f) << "{\n  \"mesh\": " << mesh
                     << ",\n  \"transfer_function\": {\"points\": [[0, 0,0,0, 0], [1, 1,1,1, "
                        "1]]},\n  \"model\": \"emission_absorption\",\n  \"camera\": "
                     << camera
                     << ",\n  \"image\": {\"width\": 64, \"height\": 48},\n  \"variant\": "
                     << variant << "\n}\n";
    return f;
}

const char* kGrid =
    "{\"generate\": \"grid\", \"n\": [7, 7, 7], \"bounds\": [[-1,-1,-1],[1,1,1]], "
    "\"field\": {\"type\": \"linear\", \"gradient\": [1,0,0], \"offset\": 0}, \"split\": 5}";
const char* kCamera =
    "{\"projection\": \"perspective\", \"eye\": [3, 2, 4], \"target\": [0, 0, 0], \"up\": [0, "
    "1, 0], \"fov_y_deg\": 40}";

TEST(SortCli, JsonReportForAConvexGrid) {
    const fs::path scene = writeScene("grid.json", kGrid, kCamera);
    for (const char* m : {"centroid", "mpvo", "mpvonc", "convexify"}) {
        const CliRun r = run("sort " + scene.string() + " --method " + m + " --verify --json");
        ASSERT_EQ(r.rc, 0) << r.out << r.err;
        const nlohmann::json j = nlohmann::json::parse(r.out);
        EXPECT_EQ(j["method"], m);
        EXPECT_EQ(j["cells"], 5 * 6 * 6 * 6);
        EXPECT_EQ(j["aux_cells"], 0);
        EXPECT_EQ(j["cycles"], 0);
        EXPECT_EQ(j["cells_in_cycles"], 0);
        EXPECT_TRUE(j["convex"].get<bool>());
        EXPECT_GT(j["rays_checked"].get<int>(), 100);
        for (const char* k : {"preprocess_seconds", "sort_seconds", "cells_per_second",
                              "rays_with_violations", "inverted_pairs"})
            EXPECT_TRUE(j.contains(k)) << k;
        if (std::string(m) != "centroid") {
            EXPECT_EQ(j["inverted_pairs"], 0) << m;
            EXPECT_EQ(j["rays_with_violations"], 0) << m;
        }
    }
}

TEST(SortCli, MethodFromTheSceneAndOrderFile) {
    const fs::path scene =
        writeScene("grid_centroid.json", kGrid, kCamera,
                   "{\"algorithm\": \"pt\", \"method\": \"classic\", \"sort\": \"centroid\"}");
    const fs::path order = scene.parent_path() / "order.txt";
    const CliRun r = run("sort " + scene.string() + " --json --order " + order.string());
    ASSERT_EQ(r.rc, 0) << r.out << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["method"], "centroid");
    EXPECT_EQ(j["method_source"], "scene variant.sort");
    std::ifstream in(order);
    size_t lines = 0;
    std::string line;
    while (std::getline(in, line)) ++lines;
    EXPECT_EQ(lines, 5u * 6 * 6 * 6);
}

// SPX through the CLI: the convexify switches reach the sorter and the report adds up
// (aux cells = exterior leaves − merges; no merging keeps every leaf; merging only lowers
// the count).
TEST(SortCli, ConvexifySwitchesOnSpx) {
    TETRAST_REQUIRE_DATA(file, "spx/spx.vtk");
    const std::string mesh = "{\"file\": \"" + file.string() + "\", \"scalar\": \"scalars\"}";
    const fs::path scene =
        writeScene("spx.json", mesh, "{\"fit\": true, \"azimuth_deg\": 20, \"elevation_deg\": 15}");
    auto report = [&](const std::string& flags) {
        const CliRun r = run("sort " + scene.string() + " --method convexify --json " + flags);
        EXPECT_EQ(r.rc, 0) << r.out << r.err;
        return nlohmann::json::parse(r.out);
    };
    const nlohmann::json merged = report("");
    const nlohmann::json plain = report("--no-merge --any-cut");
    EXPECT_TRUE(merged["merge"].get<bool>());
    EXPECT_TRUE(merged["concavity_cuts"].get<bool>());
    EXPECT_FALSE(plain["merge"].get<bool>());
    EXPECT_FALSE(plain["concavity_cuts"].get<bool>());
    EXPECT_EQ(plain["merges"], 0);
    EXPECT_EQ(plain["aux_cells"], plain["exterior_leaves"]);
    EXPECT_GT(merged["merges"].get<int>(), 0);
    EXPECT_EQ(merged["aux_cells"].get<int>() + merged["merges"].get<int>(),
              merged["exterior_leaves"].get<int>());
    EXPECT_LT(merged["aux_cells"].get<int>(), plain["aux_cells"].get<int>());
    EXPECT_EQ(merged["cells"], 12936);
    EXPECT_EQ(merged["cutting"], "bsp");
    EXPECT_EQ(merged["exterior_cuts"], 0);
    // The seed's exterior-only cutting: cuts and free separations; every cell is one
    // connected convex sub-volume, so cells <= cuts + separations + 1 − merges.
    const nlohmann::json ext = report("--exterior --verify --rays 4096");
    EXPECT_EQ(ext["cutting"], "exterior");
    EXPECT_GT(ext["exterior_cuts"].get<int>(), 0);
    EXPECT_GT(ext["separations"].get<int>(), 0);
    EXPECT_LE(ext["aux_cells"].get<int>() + ext["merges"].get<int>(),
              ext["exterior_cuts"].get<int>() + ext["separations"].get<int>() + 1);
    // --verify reports the violations outside the cycles: zero for a graph order.
    EXPECT_GT(ext["rays_checked"].get<int>(), 200);
    EXPECT_EQ(ext["rays_with_violations_outside_cycles"], 0);
    EXPECT_EQ(ext["inverted_pairs_outside_cycles"], 0);
    EXPECT_LE(ext["inverted_pairs_outside_cycles"].get<int>(), ext["inverted_pairs"].get<int>());
}

TEST(SortCli, UsageErrors) {
    const fs::path scene = writeScene("grid2.json", kGrid, kCamera);
    CliRun r = run("sort " + scene.string() + " --method bsp");
    EXPECT_EQ(r.rc, 2) << r.out << r.err;
    r = run("sort " + scene.string() + " --method convexify --cut-candidates 0");
    EXPECT_EQ(r.rc, 2) << r.out << r.err;
    r = run("sort " + (scene.parent_path() / "missing.json").string());
    EXPECT_NE(r.rc, 0) << r.out << r.err;
}

}  // namespace
}  // namespace tetrast::test
