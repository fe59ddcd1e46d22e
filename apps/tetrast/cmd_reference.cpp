// `tetrast reference` and `tetrast compare`: render a scene with the exact Embree
// ground truth into a float EXR, and compare two images with the metrics of
// reference/metrics.h (plus an optional difference heat map).
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/scene/scene.h"
#include "apps/tetrast/commands.h"
#include "core/error.h"
#include "core/image.h"
#include "core/parallel.h"
#include "reference/metrics.h"
#include "reference/renderer.h"
#include "reference/volume_integrator.h"
#include "tetra/slicing/volume.h"
#include "tetra/variant.h"

namespace tetrast::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct ReferenceOptions {
    std::string scene;
    std::string output;
    int spp = 1;
    std::string mode = "exact";
    double epsilon = 1e-6;
    double tolerance = 1e-11;
    std::string segments;
    bool json = false;
    bool strict = false;
    std::vector<std::string> variants;  // --variant k=v: algorithm=slicing integrates the volume
};

// The trilinear-volume reference: the carrier traced, its texture field integrated.
struct VolumeReference {
    scene::SceneVolume volume;
    TetMesh carrier;
    std::unique_ptr<reference::VolumeIntegrator> integrator;
    VolumeReference(const scene::Scene& sc, const TetMesh& mesh, const reference::RenderOptions& ro)
        : volume(scene::loadSceneVolume(sc, mesh)),
          carrier(tetra::slicing::carrierMesh(volume.carrier)),
          integrator(std::make_unique<reference::VolumeIntegrator>(
              sc.tf, sc.optics,
              reference::TrilinearVolume{volume.volume.dims, volume.volume.values}, carrier,
              volume.carrier.index, ro.integrator)) {}
};

json finiteOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

void runReference(const ReferenceOptions& o) {
    if (o.mode != "exact" && o.mode != "quadrature")
        throw UsageError(fmt::format("--mode: '{}' is not one of exact, quadrature", o.mode));
    const scene::Scene sc = scene::loadScene(o.scene);
    tetra::LoadReport rep;
    const TetMesh mesh = scene::loadSceneMesh(sc, &rep, o.strict);
    const Camera cam = scene::sceneCamera(sc, mesh);
    reference::RenderOptions ro;
    ro.spp = o.spp;
    ro.integrator.mode = o.mode == "exact" ? reference::IntegrationMode::Exact
                                           : reference::IntegrationMode::Quadrature;
    ro.integrator.epsilon = o.epsilon;
    ro.integrator.quadratureTolerance = o.tolerance;
    auto bar = std::make_unique<Progress>("reference", 0, progressWanted(o.json));
    if (bar->enabled()) ro.onProgress = bar->callback();
    std::unique_ptr<VolumeReference> vol;
    // The algorithm tells the reference which field to integrate (slicing: the trilinear
    // volume on its carrier).
    if (scene::sceneVariant(sc, o.variants).algorithm() == "slicing") {
        vol = std::make_unique<VolumeReference>(sc, mesh, ro);
        ro.volume = vol->integrator.get();
    }
    const reference::Renderer r(vol ? vol->carrier : mesh, sc.tf, sc.optics, ro);
    const reference::RenderOutput out = r.render(cam, sc.background);
    bar.reset();  // the finished bar line comes before the summary
    writeImage(o.output, out.image, ImageWriteOptions{false, false});
    if (!o.segments.empty()) writeImage(o.segments, out.segments, ImageWriteOptions{false, false});
    const reference::RenderStats& s = out.stats;
    if (s.walkFailures > 0)
        std::fprintf(stderr,
                     "tetrast: warning: %llu rays had a tet without exit face (mesh not "
                     "conforming?); their segments stop there\n",
                     static_cast<unsigned long long>(s.walkFailures));
    if (o.json) {
        json j = {{"scene", o.scene},
                  {"output", o.output},
                  {"width", cam.width},
                  {"height", cam.height},
                  {"spp", o.spp},
                  {"mode", o.mode},
                  {"epsilon", o.epsilon},
                  {"model", std::string(toString(sc.optics.model))},
                  {"field", vol ? "trilinear volume (exact optical depth, adaptive G7/K15 "
                                  "emission; max_error_bound per pixel)"
                                : "piecewise linear"},
                  {"quadrature_tolerance", o.tolerance},
                  {"tets", vol ? vol->carrier.tetCount() : mesh.tetCount()},
                  {"boundary_faces", r.tracer().boundaryFaceCount()},
                  {"threads", threadCount()},
                  {"rays", s.rays},
                  {"seconds", s.seconds},
                  {"rays_per_second", s.raysPerSecond()},
                  {"segments", s.segments},
                  {"segments_per_ray", s.segmentsPerRay()},
                  {"entries_per_ray",
                   s.rays ? static_cast<double>(s.entries) / static_cast<double>(s.rays) : 0.0},
                  {"terminated_rays", s.terminated},
                  {"max_error_bound", s.maxErrorBound},
                  {"walk_failures", s.walkFailures}};
        if (!o.segments.empty()) j["segments_image"] = o.segments;
        std::printf("%s\n", j.dump(2).c_str());
    } else {
        std::printf("reference: %s -> %s (%dx%d, spp %dx%d, %s, %s)\n", o.scene.c_str(),
                    o.output.c_str(), cam.width, cam.height, o.spp, o.spp, o.mode.c_str(),
                    std::string(toString(sc.optics.model)).c_str());
        std::printf("  %zu tets, %zu boundary faces, %d threads\n", mesh.tetCount(),
                    r.tracer().boundaryFaceCount(), threadCount());
        std::printf(
            "  %llu rays in %.3f s (%.0f rays/s), %.2f segments/ray, %llu terminated early\n",
            static_cast<unsigned long long>(s.rays), s.seconds, s.raysPerSecond(),
            s.segmentsPerRay(), static_cast<unsigned long long>(s.terminated));
        std::printf("  max error bound %.3e (epsilon %.1e)\n", s.maxErrorBound, o.epsilon);
        if (!o.segments.empty())
            std::printf("  segments image %s (R segments/ray, G error bound, B entries/ray)\n",
                        o.segments.c_str());
    }
}

struct CompareOptions {
    std::string a, b;
    bool json = false;
    std::string diff;
    std::string channels = "rgba";
    double diffScale = 0;
};

void runCompare(const CompareOptions& o) {
    const reference::Channels ch = reference::parseChannels(o.channels);
    const Image a = readImage(o.a), b = readImage(o.b);
    if (a.width() != b.width() || a.height() != b.height())
        throw InputError(fmt::format("{} is {}x{} but {} is {}x{}: images must have the same size",
                                     o.a, a.width(), a.height(), o.b, b.width(), b.height()));
    const reference::ImageMetrics m = reference::compareImages(a, b, ch);
    std::string diffPath;
    double scale = 0;
    if (!o.diff.empty()) {
        const Image h = reference::diffHeatmap(a, b, ch, o.diffScale, scale);
        diffPath = reference::heatmapPath(o.diff, scale).string();
        writeImage(diffPath, h);
    }
    const char* names[4] = {"r", "g", "b", "a"};
    if (o.json) {
        json ssim = json::object();
        for (int c = 0; c < 4; ++c)
            if (!std::isnan(m.ssimChannel[static_cast<size_t>(c)]))
                ssim[names[c]] = m.ssimChannel[static_cast<size_t>(c)];
        json j = {{"a", o.a},
                  {"b", o.b},
                  {"width", m.width},
                  {"height", m.height},
                  {"channels", std::string(reference::toString(ch))},
                  {"identical", m.maxAbs == 0.0},
                  {"rmse", m.rmse},
                  {"psnr", finiteOrNull(m.psnr)},
                  {"max_abs", m.maxAbs},
                  {"max_at", {m.maxX, m.maxY}},
                  {"mean_abs", m.meanAbs},
                  {"over_1_255", m.over1},
                  {"over_4_255", m.over4},
                  {"ssim_luma", finiteOrNull(m.ssimLuma)},
                  {"ssim", ssim}};
        if (!diffPath.empty()) {
            j["diff"] = diffPath;
            j["diff_scale"] = scale;
        }
        std::printf("%s\n", j.dump(2).c_str());
        return;
    }
    std::printf("compare %s vs %s (%dx%d, channels %s)\n", o.a.c_str(), o.b.c_str(), m.width,
                m.height, std::string(reference::toString(ch)).c_str());
    std::printf("  rmse       %.6e\n", m.rmse);
    if (std::isfinite(m.psnr))
        std::printf("  psnr       %.3f dB\n", m.psnr);
    else
        std::printf("  psnr       inf (identical)\n");
    std::printf("  max abs    %.6e at (%d, %d)\n", m.maxAbs, m.maxX, m.maxY);
    std::printf("  mean abs   %.6e\n", m.meanAbs);
    std::printf("  > 1/255    %.4f%% of pixels\n", 100.0 * m.over1);
    std::printf("  > 4/255    %.4f%% of pixels\n", 100.0 * m.over4);
    if (!std::isnan(m.ssimLuma)) std::printf("  ssim luma  %.6f\n", m.ssimLuma);
    for (int c = 0; c < 4; ++c)
        if (!std::isnan(m.ssimChannel[static_cast<size_t>(c)]))
            std::printf("  ssim %s     %.6f\n", names[c], m.ssimChannel[static_cast<size_t>(c)]);
    if (!diffPath.empty())
        std::printf("  diff       %s (heat map of max channel |a - b|, black 0 -> white %.3e)\n",
                    diffPath.c_str(), scale);
}

}  // namespace

void addReferenceCommands(CLI::App& app) {
    auto ro = std::make_shared<ReferenceOptions>();
    CLI::App* ref = app.add_subcommand(
        "reference", "render a scene with the exact Embree ground truth (float EXR)");
    ref->add_option("scene", ro->scene, "scene file (.json)")->required()->check(CLI::ExistingFile);
    ref->add_option("-o,--output", ro->output, "output image (.exr: binary32 RGBA, premultiplied)")
        ->required();
    ref->add_option("--spp", ro->spp, "N: N x N stratified samples per pixel (1..64)")
        ->check(CLI::Range(1, 64));
    ref->add_option("--mode", ro->mode, "exact (closed forms) or quadrature (adaptive G7/K15)")
        ->check(CLI::IsMember({"exact", "quadrature"}));
    ref->add_option("--epsilon", ro->epsilon,
                    "early ray termination once transmittance < E (0 = never; default 1e-6)")
        ->check(CLI::Range(0.0, 0.999999));
    ref->add_option("--tolerance", ro->tolerance,
                    "quadrature mode: relative tolerance per piece (default 1e-11)")
        ->check(CLI::Range(1e-15, 0.1));
    ref->add_option("--segments", ro->segments,
                    "also write a per-pixel image: R segments/ray, G error bound, B entries/ray");
    ref->add_flag("--json", ro->json, "print statistics as JSON (no progress bar)");
    ref->add_flag("--strict", ro->strict, "make every mesh repair an error");
    ref->add_option("--variant", ro->variants,
                    "variant knob k=v (repeatable): algorithm=slicing integrates the trilinear "
                    "volume of a grid scene on its carrier");
    ref->callback([ro] { runReference(*ro); });

    auto co = std::make_shared<CompareOptions>();
    CLI::App* cmp = app.add_subcommand(
        "compare", "image metrics of A against B: RMSE, PSNR, max/mean abs, >1/255, >4/255, SSIM");
    cmp->add_option("a", co->a, "first image")->required()->check(CLI::ExistingFile);
    cmp->add_option("b", co->b, "second image")->required()->check(CLI::ExistingFile);
    cmp->add_flag("--json", co->json, "print the metrics as JSON");
    cmp->add_option("--diff", co->diff,
                    "write a heat map; its scale goes into the file name (DIFF.scale-S.png)");
    cmp->add_option("--diff-scale", co->diffScale, "fixed heat-map scale (default: the max error)")
        ->check(CLI::NonNegativeNumber);
    cmp->add_option("--channels", co->channels, "rgba, rgb or a")
        ->check(CLI::IsMember({"rgba", "rgb", "a"}));
    cmp->callback([co] { runCompare(*co); });
}

}  // namespace tetrast::cli
