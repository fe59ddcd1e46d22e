// The results of `tetrast report` / `tetrast bench` (cmd_report.cpp) and their outputs
// (report_output.cpp): results.json, results.csv, index.html and the gnuplot charts.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "reference/metrics.h"

namespace tetrast::cli::report {

struct VariantResult {
    std::string name, description;
    bool ok = false;
    std::string error;         // why the variant could not render (when !ok)
    nlohmann::json variant;    // the resolved variant (algorithm, method, knobs)
    std::string changedKnobs;  // "method=classic sort=mpvonc": knobs off their defaults
    std::string profile;
    std::vector<std::pair<std::string, std::string>> set;    // knob overrides applied
    std::vector<std::pair<std::string, std::string>> knobs;  // every profile knob's value
    // Medians over the timed frames (seconds); frameSeconds lists every timed frame.
    double seconds = 0, prepare = 0, sort = 0, tables = 0, draw = 0;
    std::vector<double> frameSeconds;
    std::string sortMethod;
    size_t tetsDrawn = 0, tetsCulled = 0;
    unsigned long long fragments = 0;
    bool hasMetrics = false;  // false for `bench` (no reference)
    reference::ImageMetrics metrics;
    // Paths relative to the report directory.
    std::string image, exr, diff;
    double diffScale = 0;
};

struct SceneResult {
    std::string name, file, description;
    int width = 0, height = 0;
    size_t tets = 0;
    std::string referenceHash;
    bool referenceCached = false;
    double referenceSeconds = 0;  // 0 when cached
    std::string referenceImage, referenceExr;
    std::vector<VariantResult> variants;
    std::string chart;      // relative path of the SVG, empty if none
    std::string chartNote;  // why there is no chart
};

struct Report {
    std::string experiment, description;
    int frames = 0, warmup = 0, threads = 0;
    bool bench = false;  // timing only
    std::vector<SceneResult> scenes;
};

nlohmann::json toJson(const Report& r);
void writeCsv(const Report& r, const std::filesystem::path& file);
void writeHtml(const Report& r, const std::filesystem::path& file);
// Time against error (RMSE) for one scene's variants, drawn by gnuplot into
// DIR/<scene>/chart.svg. Sets s.chart, or s.chartNote when gnuplot is missing or fails.
void makeChart(SceneResult& s, const std::filesystem::path& dir);

}  // namespace tetrast::cli::report
