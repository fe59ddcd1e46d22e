// `tetrast report EXPERIMENT -o DIR [--frames N] [--json]` and `tetrast bench EXPERIMENT
// [--json]` (docs/experiment-format.md): run an experiment's scenes × variants. For each
// scene the Embree reference is rendered once and cached under a hash of everything that
// changes it; each variant is rendered warm-up + N times and timed (medians, split as
// tetra::RenderStats splits them), compared against the reference with reference/metrics.h,
// and written with its difference heat map. A variant that cannot render is a row with the
// error text. Outputs: DIR/index.html, results.csv, results.json (report_output.cpp).
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/scene/experiment.h"
#include "apps/scene/scene.h"
#include "apps/tetrast/commands.h"
#include "apps/tetrast/report.h"
#include "core/error.h"
#include "core/file_output.h"
#include "core/image.h"
#include "core/parallel.h"
#include "reference/metrics.h"
#include "reference/renderer.h"
#include "tetra/render.h"

namespace tetrast::cli {

namespace fs = std::filesystem;
using report::Report;
using report::SceneResult;
using report::VariantResult;

namespace {

struct ReportArgs {
    std::string experiment;
    std::string output;
    int frames = 0;   // 0: the experiment's
    int warmup = -1;  // -1: the experiment's
    std::string cache;
    bool noCache = false;
    bool json = false;
    bool bench = false;
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// What a browser shows: the premultiplied image composited over black, opaque.
Image overBlack(const Image& img) {
    Image o = img;
    for (int y = 0; y < o.height(); ++y)
        for (int x = 0; x < o.width(); ++x) o.pixel(x, y)[3] = 1.0f;
    return o;
}

// The scene's reference image, from the cache when its hash is there.
Image referenceImage(const scene::Experiment& e, const scene::ExperimentScene& es,
                     const TetMesh& mesh, const Camera& cam, const fs::path& cacheDir,
                     bool useCache, SceneResult& sr) {
    sr.referenceHash = scene::referenceHash(es, mesh, cam, e.reference);
    const fs::path cached = cacheDir / (sr.referenceHash + ".exr");
    if (useCache && fs::exists(cached)) {
        try {
            Image img = readImage(cached);
            if (img.width() == cam.width && img.height() == cam.height) {
                sr.referenceCached = true;
                return img;
            }
        } catch (const InputError&) {
            // a damaged cache file: render again and replace it
        }
    }
    reference::RenderOptions ro;
    ro.spp = e.reference.spp;
    ro.integrator.mode = e.reference.mode;
    ro.integrator.epsilon = e.reference.epsilon;
    ro.integrator.quadratureTolerance = e.reference.tolerance;
    const reference::Renderer r(mesh, es.scene.tf, es.scene.optics, ro);
    reference::RenderOutput out = r.render(cam, es.scene.background);
    sr.referenceSeconds = out.stats.seconds;
    if (useCache) {
        // Written under a temporary name and renamed: a concurrent or interrupted run never
        // leaves a half-written file under the hash.
        fs::create_directories(cacheDir);
        const fs::path tmp =
            cacheDir / fmt::format("{}.tmp-{}.exr", sr.referenceHash, static_cast<long>(getpid()));
        writeImage(tmp, out.image, ImageWriteOptions{false, false});
        fs::rename(tmp, cached);
    }
    return std::move(out.image);
}

// Renders one variant warm-up + N times; fills the timing fields, returns the last image.
Image runVariant(const tetra::RenderRequest& rq, int warmup, int frames, Progress& progress,
                 VariantResult& vr) {
    Image img;
    std::vector<double> prepare, sort, tables, draw;
    for (int f = 0; f < warmup + frames; ++f) {
        tetra::RenderStats st;
        const auto t0 = std::chrono::steady_clock::now();
        img = tetra::render(rq, &st);
        const double sec =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        progress.add(1);
        if (f < warmup) continue;
        vr.frameSeconds.push_back(sec);
        prepare.push_back(st.prepareSeconds);
        sort.push_back(st.sortSeconds);
        tables.push_back(st.tablesSeconds);
        draw.push_back(st.drawSeconds);
        vr.sortMethod = st.sortMethod;
        vr.tetsDrawn = st.tetsDrawn;
        vr.tetsCulled = st.tetsCulled;
        vr.fragments = static_cast<unsigned long long>(st.draw.fragments);
    }
    vr.seconds = median(vr.frameSeconds);
    vr.prepare = median(prepare);
    vr.sort = median(sort);
    vr.tables = median(tables);
    vr.draw = median(draw);
    return img;
}

SceneResult runScene(const scene::Experiment& e, const scene::ExperimentScene& es,
                     const ReportArgs& a, const fs::path& outDir, const fs::path& cacheDir,
                     int warmup, int frames, Progress& progress) {
    SceneResult sr;
    sr.name = es.name;
    sr.file = es.source;
    sr.description = es.scene.description;
    tetra::LoadReport lr;
    const TetMesh mesh = scene::loadSceneMesh(es.scene, &lr);
    const MeshTopology topo = buildTopology(mesh);
    const Camera cam = scene::sceneCamera(es.scene, mesh);
    sr.width = cam.width;
    sr.height = cam.height;
    sr.tets = mesh.tetCount();
    const fs::path dir = outDir / es.name;
    Image ref;
    if (!a.bench) {
        fs::create_directories(dir);
        ref = referenceImage(e, es, mesh, cam, cacheDir, !a.noCache, sr);
        sr.referenceExr = (fs::path(es.name) / "reference.exr").string();
        sr.referenceImage = (fs::path(es.name) / "reference.png").string();
        writeImage(outDir / sr.referenceExr, ref, ImageWriteOptions{false, false});
        writeImage(outDir / sr.referenceImage, overBlack(ref));
    }
    progress.add(static_cast<size_t>(warmup + frames));  // the reference's share

    std::vector<Image> images;
    std::optional<scene::SceneVolume> volume;  // built on the first slicing variant
    for (size_t k : es.variants) {
        const scene::ExperimentVariant& ev = e.variants[k];
        VariantResult vr;
        vr.name = ev.name;
        vr.description = ev.description;
        for (const auto& [key, val] : es.scene.set) vr.set.emplace_back(key, val);
        for (const auto& [key, val] : ev.set) vr.set.emplace_back(key, val);
        Image img;
        try {
            scene::ResolvedVariant rv = scene::resolveVariant(e, es, ev);
            vr.variant = rv.variant.toJson();
            vr.changedKnobs = rv.variant.algorithm() + "/" + rv.variant.method();
            for (const tetra::VariantKnobInfo& ki : rv.variant.info().knobs)
                if (const std::string& x = rv.variant.get(ki.name); x != ki.defaultValue)
                    vr.changedKnobs += " " + ki.name + "=" + x;
            vr.profile = rv.profile.name;
            vr.knobs = rv.profile.knobValues();
            tetra::RenderRequest rq;
            rq.mesh = &mesh;
            rq.topo = &topo;
            rq.camera = cam;
            rq.tf = es.scene.tf;
            rq.optics = es.scene.optics;
            rq.background = es.scene.background;
            rq.variant = std::move(rv.variant);
            rq.profile = std::move(rv.profile);
            scene::attachSceneVolume(rq, es.scene, mesh, volume);
            img = runVariant(rq, warmup, frames, progress, vr);
            vr.ok = true;
        } catch (const UnsupportedError& err) {
            vr.error = err.what();
        } catch (const InputError& err) {
            vr.error = err.what();
        }
        if (!vr.ok) {
            progress.add(static_cast<size_t>(warmup + frames) - vr.frameSeconds.size());
        } else if (!a.bench) {
            vr.metrics = reference::compareImages(img, ref);
            vr.hasMetrics = true;
            vr.exr = (fs::path(es.name) / (ev.name + ".exr")).string();
            vr.image = (fs::path(es.name) / (ev.name + ".png")).string();
            writeImage(outDir / vr.exr, img, ImageWriteOptions{false, false});
            writeImage(outDir / vr.image, overBlack(img));
        }
        images.push_back(std::move(img));
        sr.variants.push_back(std::move(vr));
    }

    if (!a.bench) {
        // Heat maps: one scale per scene (comparable across variants) unless asked otherwise.
        double sceneScale = 0;
        for (const VariantResult& v : sr.variants)
            if (v.ok) sceneScale = std::max(sceneScale, v.metrics.maxAbs);
        for (size_t i = 0; i < sr.variants.size(); ++i) {
            VariantResult& v = sr.variants[i];
            if (!v.ok) continue;
            const double fixed = e.heatmap == scene::HeatmapScale::Fixed   ? e.heatmapFixed
                                 : e.heatmap == scene::HeatmapScale::Scene ? sceneScale
                                                                           : 0.0;
            const Image h = reference::diffHeatmap(images[i], ref, reference::Channels::Rgba, fixed,
                                                   v.diffScale);
            v.diff = (fs::path(es.name) / (v.name + ".diff.png")).string();
            writeImage(outDir / v.diff, h);
        }
        report::makeChart(sr, outDir);
    }
    return sr;
}

void printScene(const SceneResult& s, bool bench) {
    if (bench)
        std::printf("%s (%dx%d, %zu tets)\n", s.name.c_str(), s.width, s.height, s.tets);
    else
        std::printf(
            "%s (%dx%d, %zu tets), reference %s\n", s.name.c_str(), s.width, s.height, s.tets,
            s.referenceCached ? "from the cache"
                              : fmt::format("rendered in {:.3f} s", s.referenceSeconds).c_str());
    for (const VariantResult& v : s.variants) {
        if (!v.ok) {
            std::printf("  %-20s failed: %s\n", v.name.c_str(), v.error.c_str());
            continue;
        }
        std::printf("  %-20s %9.2f ms (sort %.2f, tables %.2f, draw %.2f)", v.name.c_str(),
                    1e3 * v.seconds, 1e3 * v.sort, 1e3 * v.tables, 1e3 * v.draw);
        if (v.hasMetrics)
            std::printf("  rmse %.3e  max %.3e  mean %.3e  >1/255 %.2f%%  ssim %.4f",
                        v.metrics.rmse, v.metrics.maxAbs, v.metrics.meanAbs, 100 * v.metrics.over1,
                        v.metrics.ssimLuma);
        std::printf("\n");
    }
}

void runReport(const ReportArgs& a) {
    if (!a.bench && a.output.empty()) throw UsageError("report: -o DIR is required");
    const scene::Experiment e = scene::loadExperiment(a.experiment);
    const int frames = a.frames > 0 ? a.frames : e.frames;
    const int warmup = a.warmup >= 0 ? a.warmup : e.warmup;
    const fs::path outDir = a.bench ? fs::path() : fs::path(a.output);
    const fs::path cacheDir = !a.cache.empty() ? fs::path(a.cache) : outDir / "cache";
    if (!a.bench) fs::create_directories(outDir);

    Report r;
    r.experiment = e.file.string();
    r.description = e.description;
    r.frames = frames;
    r.warmup = warmup;
    r.threads = threadCount();
    r.bench = a.bench;
    size_t units = 0;
    for (const auto& s : e.scenes)
        units += (1 + s.variants.size()) * static_cast<size_t>(warmup + frames);
    {
        Progress progress(a.bench ? "bench" : "report", units, progressWanted(a.json));
        for (const auto& s : e.scenes) {
            r.scenes.push_back(runScene(e, s, a, outDir, cacheDir, warmup, frames, progress));
            if (!a.json) printScene(r.scenes.back(), a.bench);
        }
    }
    const nlohmann::json j = report::toJson(r);
    if (!a.bench) {
        writeFileAtomically(outDir / "results.json", j.dump(2) + "\n");
        report::writeCsv(r, outDir / "results.csv");
        report::writeHtml(r, outDir / "index.html");
    }
    if (a.json)
        std::cout << j.dump(2) << "\n";
    else if (!a.bench)
        std::printf("report in %s\n", (outDir / "index.html").string().c_str());
}

}  // namespace

void addReportCommands(CLI::App& app) {
    auto ra = std::make_shared<ReportArgs>();
    CLI::App* rep = app.add_subcommand(
        "report", "run an experiment (scenes x variants) against the reference; HTML report");
    rep->add_option("experiment", ra->experiment, "experiment file (.json)")
        ->required()
        ->check(CLI::ExistingFile);
    rep->add_option("-o,--output", ra->output, "report directory")->required();
    rep->add_option("--frames", ra->frames, "timed frames per variant (default: the experiment's)")
        ->check(CLI::Range(1, 1000));
    rep->add_option("--warmup", ra->warmup, "untimed frames first (default: the experiment's)")
        ->check(CLI::Range(0, 1000));
    rep->add_option("--cache", ra->cache, "reference cache directory (default DIR/cache)");
    rep->add_flag("--no-cache", ra->noCache, "render every reference, read and write no cache");
    rep->add_flag("--json", ra->json, "print results.json to stdout instead of the summary");
    rep->callback([ra] { runReport(*ra); });

    auto ba = std::make_shared<ReportArgs>();
    ba->bench = true;
    CLI::App* bench = app.add_subcommand(
        "bench", "time an experiment's scenes x variants (no reference, no images)");
    bench->add_option("experiment", ba->experiment, "experiment file (.json)")
        ->required()
        ->check(CLI::ExistingFile);
    bench->add_option("--frames", ba->frames, "timed frames per variant")
        ->check(CLI::Range(1, 1000));
    bench->add_option("--warmup", ba->warmup, "untimed frames first")->check(CLI::Range(0, 1000));
    bench->add_flag("--json", ba->json, "print the timings as JSON");
    bench->callback([ba] { runReport(*ba); });
}

}  // namespace tetrast::cli
