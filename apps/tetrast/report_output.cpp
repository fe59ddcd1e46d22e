// Outputs of `tetrast report`: results.json (everything), results.csv (one row per scene ×
// variant), index.html (images, heat maps, table, chart) and the gnuplot time-vs-error chart.
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "apps/tetrast/report.h"
#include "core/error.h"
#include "core/file_output.h"

namespace tetrast::cli::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json finiteOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json pairsToJson(const std::vector<std::pair<std::string, std::string>>& v) {
    json j = json::object();
    for (const auto& [k, x] : v) j[k] = x;
    return j;
}

std::string html(const std::string& s) {
    std::string o;
    for (char c : s) {
        switch (c) {
            case '&':
                o += "&amp;";
                break;
            case '<':
                o += "&lt;";
                break;
            case '>':
                o += "&gt;";
                break;
            case '"':
                o += "&quot;";
                break;
            default:
                o += c;
        }
    }
    return o;
}

std::string csv(const std::string& s) {
    if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
    std::string o = "\"";
    for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
    return o + "\"";
}

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string joinPairs(const std::vector<std::pair<std::string, std::string>>& v) {
    std::string s;
    for (const auto& [k, x] : v) s += (s.empty() ? "" : " ") + k + "=" + x;
    return s;
}

std::string variantText(const VariantResult& v) {
    std::string s;
    if (v.variant.is_object())
        for (const auto& [k, x] : v.variant.items())
            s += (s.empty() ? "" : " ") + k + "=" +
                 (x.is_string() ? x.get<std::string>() : x.dump());
    return s;
}

void writeFile(const fs::path& file, const std::string& text) { writeFileAtomically(file, text); }

std::string ms(double seconds) { return fmt::format("{:.2f}", 1e3 * seconds); }

}  // namespace

json toJson(const Report& r) {
    json scenes = json::array();
    for (const SceneResult& s : r.scenes) {
        json vars = json::array();
        for (const VariantResult& v : s.variants) {
            json j = {{"name", v.name},
                      {"description", v.description},
                      {"status", v.ok ? "ok" : "failed"},
                      {"variant", v.variant},
                      {"profile", v.profile},
                      {"set", pairsToJson(v.set)}};
            if (!v.ok) {
                j["error"] = v.error;
                vars.push_back(j);
                continue;
            }
            j["knobs"] = pairsToJson(v.knobs);
            j["seconds"] = v.seconds;
            j["prepare_seconds"] = v.prepare;
            j["sort_seconds"] = v.sort;
            j["tables_seconds"] = v.tables;
            j["draw_seconds"] = v.draw;
            j["frame_seconds"] = v.frameSeconds;
            j["sort_method"] = v.sortMethod;
            j["tets_drawn"] = v.tetsDrawn;
            j["tets_culled"] = v.tetsCulled;
            j["fragments"] = v.fragments;
            if (v.hasMetrics) {
                const reference::ImageMetrics& m = v.metrics;
                j["rmse"] = m.rmse;
                j["psnr"] = finiteOrNull(m.psnr);
                j["max_abs"] = m.maxAbs;
                j["max_at"] = {m.maxX, m.maxY};
                j["mean_abs"] = m.meanAbs;
                j["over_1_255"] = m.over1;
                j["over_4_255"] = m.over4;
                j["ssim_luma"] = finiteOrNull(m.ssimLuma);
                j["image"] = v.image;
                j["exr"] = v.exr;
                j["diff"] = v.diff;
                j["diff_scale"] = v.diffScale;
            }
            vars.push_back(j);
        }
        json sj = {{"name", s.name},   {"file", s.file},     {"description", s.description},
                   {"width", s.width}, {"height", s.height}, {"tets", s.tets},
                   {"variants", vars}};
        if (!r.bench) {
            sj["reference"] = {{"hash", s.referenceHash},
                               {"cached", s.referenceCached},
                               {"seconds", s.referenceSeconds},
                               {"image", s.referenceImage},
                               {"exr", s.referenceExr}};
            sj["chart"] = s.chart.empty() ? json(nullptr) : json(s.chart);
            if (!s.chartNote.empty()) sj["chart_note"] = s.chartNote;
        }
        scenes.push_back(sj);
    }
    return {{"experiment", r.experiment},
            {"description", r.description},
            {"frames", r.frames},
            {"warmup", r.warmup},
            {"threads", r.threads},
            {"mode", r.bench ? "bench" : "report"},
            {"scenes", scenes}};
}

void writeCsv(const Report& r, const fs::path& file) {
    std::ostringstream o;
    o << "scene,variant,status,algorithm,method,variant_knobs,profile,set,seconds,prepare_"
         "seconds,sort_seconds,tables_seconds,draw_seconds,sort_method,tets_drawn,fragments";
    if (!r.bench) o << ",rmse,max_abs,mean_abs,over_1_255,ssim_luma,image,diff";
    o << ",error\n";
    for (const SceneResult& s : r.scenes) {
        for (const VariantResult& v : s.variants) {
            auto field = [&](const char* k) {
                return v.variant.contains(k) ? v.variant[k].get<std::string>() : std::string();
            };
            o << csv(s.name) << ',' << csv(v.name) << ',' << (v.ok ? "ok" : "failed") << ','
              << csv(field("algorithm")) << ',' << csv(field("method")) << ','
              << csv(variantText(v)) << ',' << csv(v.profile) << ',' << csv(joinPairs(v.set));
            if (v.ok) {
                o << fmt::format(",{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{},{}", v.seconds,
                                 v.prepare, v.sort, v.tables, v.draw, csv(v.sortMethod),
                                 v.tetsDrawn, v.fragments);
                if (!r.bench && v.hasMetrics)
                    o << fmt::format(",{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{},{}", v.metrics.rmse,
                                     v.metrics.maxAbs, v.metrics.meanAbs, v.metrics.over1,
                                     v.metrics.ssimLuma, csv(v.image), csv(v.diff));
                o << ",\n";
            } else {
                o << ",,,,,,,," << (r.bench ? "" : ",,,,,,,") << ',' << csv(v.error) << '\n';
            }
        }
    }
    writeFile(file, o.str());
}

void makeChart(SceneResult& s, const fs::path& dir) {
    std::ostringstream dat;
    bool logY = true;
    int points = 0;
    for (const VariantResult& v : s.variants) {
        if (!v.ok || !v.hasMetrics) continue;
        // Names are [A-Za-z0-9_.-] (checked by the loader): safe as gnuplot strings.
        dat << fmt::format("\"{}\" {:.9g} {:.9g}\n", v.name, 1e3 * v.seconds, v.metrics.rmse);
        if (!(v.metrics.rmse > 0)) logY = false;
        ++points;
    }
    if (points == 0) {
        s.chartNote = "no variant rendered, so there is nothing to chart";
        return;
    }
    if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
        s.chartNote =
            "gnuplot is not installed (Debian package gnuplot-nox; scripts/install-deps.sh)";
        return;
    }
    const fs::path sceneDir = dir / s.name;
    writeFile(sceneDir / "chart.dat", dat.str());
    std::string gp = fmt::format(
        "set terminal svg size 720,420 dynamic font 'sans,12' background '#ffffff'\n"
        "set output 'chart.svg'\n"
        "set title 'scene {}: time against error' noenhanced\n"
        "set xlabel 'median frame time (ms)'\n"
        "set ylabel 'RMSE against the reference'\n"
        "set grid\n"
        "set key off\n"
        "set offsets graph 0.1, graph 0.25, graph 0.1, graph 0.1\n"
        "{}"
        "plot 'chart.dat' using 2:3 with points pointtype 7 pointsize 1.2 linecolor rgb "
        "'#1f5fa8', '' using 2:3:1 with labels offset char 0.8,0.6 left noenhanced\n",
        s.name, logY ? "set logscale y\nset format y '%.0e'\n" : "");
    writeFile(sceneDir / "chart.gp", gp);
    const std::string cmd =
        fmt::format("cd {} && gnuplot chart.gp > chart.log 2>&1", shellQuote(sceneDir.string()));
    if (std::system(cmd.c_str()) != 0 || !fs::exists(sceneDir / "chart.svg")) {
        s.chartNote = "gnuplot failed, see " + (fs::path(s.name) / "chart.log").string();
        return;
    }
    s.chart = (fs::path(s.name) / "chart.svg").string();
}

void writeHtml(const Report& r, const fs::path& file) {
    std::ostringstream o;
    o << R"(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>tetrast report: )"
      << html(r.experiment) << R"(</title>
<style>
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; margin: 0.8em 0; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }
th { background: #eee; } td.l, th.l { text-align: left; }
tr.failed td { color: #a00; }
.strip { display: flex; flex-wrap: wrap; gap: 1em; align-items: flex-start; }
figure { margin: 0; } figcaption { font-size: 0.85em; max-width: 320px; }
img.shot { max-width: 320px; height: auto; image-rendering: pixelated; border: 1px solid #999;
           background: #000; }
.pair { display: flex; gap: 0.3em; }
.note { color: #666; font-size: 0.9em; }
</style></head><body>
<h1>tetrast report</h1>
<p>)" << html(r.experiment);
    if (!r.description.empty()) o << " — " << html(r.description);
    o << fmt::format(
        "<br><span class=\"note\">median of {} frames after {} warm-up, {} threads. "
        "Images are shown composited over black; heat maps show the largest "
        "channel error per pixel, black 0 → blue → magenta → yellow → white = the "
        "scale given.</span></p>\n",
        r.frames, r.warmup, r.threads);
    for (const SceneResult& s : r.scenes) {
        o << "<section id=\"" << html(s.name) << "\"><h2>" << html(s.name) << "</h2>\n";
        o << "<p class=\"note\">" << html(s.file)
          << fmt::format(" — {}×{}, {} tets", s.width, s.height, s.tets);
        if (!s.description.empty()) o << " — " << html(s.description);
        if (!r.bench)
            o << (s.referenceCached
                      ? fmt::format("; reference from the cache ({})", s.referenceHash)
                      : fmt::format("; reference rendered in {:.3f} s ({})", s.referenceSeconds,
                                    s.referenceHash));
        o << "</p>\n<table><tr><th class=\"l\">variant</th><th class=\"l\">method, knobs off "
             "default</th><th "
             "class=\"l\">profile</th><th>time ms</th><th>sort</th><th>tables</th><th>draw</th>";
        if (!r.bench)
            o << "<th>RMSE</th><th>max</th><th>mean abs</th><th>&gt; 1/255</th><th>SSIM</th>";
        o << "</tr>\n";
        for (const VariantResult& v : s.variants) {
            std::string knobs = v.changedKnobs.empty() ? variantText(v) : v.changedKnobs;
            if (!v.set.empty()) knobs += " | " + joinPairs(v.set);
            o << (v.ok ? "<tr>" : "<tr class=\"failed\">") << "<td class=\"l\">" << html(v.name)
              << "</td><td class=\"l\">" << html(knobs) << "</td><td class=\"l\">"
              << html(v.profile) << "</td>";
            if (!v.ok) {
                o << "<td class=\"l\" colspan=\"" << (r.bench ? 4 : 9)
                  << "\">failed: " << html(v.error) << "</td></tr>\n";
                continue;
            }
            o << "<td>" << ms(v.seconds) << "</td><td>" << ms(v.sort) << "</td><td>" << ms(v.tables)
              << "</td><td>" << ms(v.draw) << "</td>";
            if (!r.bench && v.hasMetrics)
                o << fmt::format(
                    "<td>{:.3e}</td><td>{:.3e}</td><td>{:.3e}</td><td>{:.2f}%</td><td>{:.4f}</td>",
                    v.metrics.rmse, v.metrics.maxAbs, v.metrics.meanAbs, 100 * v.metrics.over1,
                    v.metrics.ssimLuma);
            o << "</tr>\n";
        }
        o << "</table>\n";
        if (!r.bench) {
            if (!s.chart.empty())
                o << "<p><img class=\"chart\" src=\"" << html(s.chart)
                  << "\" alt=\"time against error\"></p>\n";
            else
                o << "<p class=\"note\">no chart: " << html(s.chartNote) << "</p>\n";
            o << "<div class=\"strip\">\n<figure><a href=\"" << html(s.referenceImage)
              << "\"><img class=\"shot\" src=\"" << html(s.referenceImage)
              << "\" alt=\"reference\"></a><figcaption>reference (Embree, exact)</figcaption>"
                 "</figure>\n";
            for (const VariantResult& v : s.variants) {
                if (!v.ok) continue;
                o << "<figure><div class=\"pair\"><a href=\"" << html(v.image)
                  << "\"><img class=\"shot\" src=\"" << html(v.image) << "\" alt=\"" << html(v.name)
                  << "\"></a><a href=\"" << html(v.diff) << "\"><img class=\"shot\" src=\""
                  << html(v.diff) << "\" alt=\"" << html(v.name)
                  << " difference\"></a></div><figcaption>" << html(v.name)
                  << fmt::format(": {} ms, RMSE {:.3e}; heat map scale {:.3e}", ms(v.seconds),
                                 v.metrics.rmse, v.diffScale)
                  << "</figcaption></figure>\n";
            }
            o << "</div>\n";
        }
        o << "</section>\n";
    }
    // Counts the images that loaded (scripts/browser-test.sh reads the result from the DOM).
    o << "<p class=\"note\">results.csv and results.json hold the same numbers.</p>\n"
         "<p class=\"note\" id=\"image-check\"></p>\n"
         "<script>\nwindow.addEventListener('load', function () {\n"
         "  var imgs = document.images, ok = 0, bad = [];\n"
         "  for (var i = 0; i < imgs.length; ++i) {\n"
         "    if (imgs[i].complete && imgs[i].naturalWidth > 0) ++ok;\n"
         "    else bad.push(imgs[i].getAttribute('src'));\n  }\n"
         "  var p = document.getElementById('image-check');\n"
         "  p.setAttribute('data-loaded', ok);\n"
         "  p.setAttribute('data-total', imgs.length);\n"
         "  p.textContent = 'images loaded: ' + ok + ' of ' + imgs.length +\n"
         "      (bad.length ? ' (missing: ' + bad.join(', ') + ')' : '');\n"
         "});\n</script>\n"
         "</body></html>\n";
    writeFile(file, o.str());
}

}  // namespace tetrast::cli::report
