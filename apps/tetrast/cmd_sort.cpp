// `tetrast sort`: orders a scene's tets back to front with one of the visibility sorts of
// sort/sorter.h and, with --verify, measures the order against the true per-ray order
// (sort/checker.h). Prints a summary, or one JSON object with --json.
//
// JSON fields beyond the plain counts: with --verify, rays_with_violations_outside_cycles and
// inverted_pairs_outside_cycles count only pairs of tets that are in no strongly connected
// component of the frame (for a graph method these must be 0: every remaining violation is
// the cycle fall-back's); tet_only_cycles counts components without auxiliary cells;
// cutting ("bsp" or "exterior"), exterior_cuts and separations describe convexify's
// exterior decomposition; snap and min_contact echo the options.
#include <fmt/format.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/scene/scene.h"
#include "apps/tetrast/commands.h"
#include "core/error.h"
#include "core/file_output.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "sort/checker.h"
#include "sort/sorter.h"

namespace tetrast::cli {

namespace {

using nlohmann::json;

struct SortCliOptions {
    std::string scene;
    std::string method;  // empty: the scene's variant.sort, else auto
    bool verify = false;
    size_t rays = 16384;
    int cutCandidates = 10;
    std::string container = "hull";
    uint64_t seed = 1;
    bool noMerge = false;
    bool exterior = false;
    bool anyCut = false;
    double minContact = 0.0;
    double snap = 1e-9;
    int repeat = 1;
    std::string orderFile;
    bool json = false;
    bool strict = false;
};

// auto (and a scene's "none") picks what the renderers pick: mpvo for convex meshes,
// mpvonc otherwise.
sort::Method resolveMethod(const SortCliOptions& o, const scene::Scene& sc,
                           const MeshTopology& topo, std::string& source) {
    std::string name = o.method;
    source = "--method";
    if (name.empty()) {
        name = "auto";
        source = "default";
        if (sc.variant.is_object() && sc.variant.contains("sort") &&
            sc.variant["sort"].is_string()) {
            name = sc.variant["sort"].get<std::string>();
            source = "scene variant.sort";
        }
    }
    if (name == "auto" || name == "none") {
        source += " (" + name + ")";
        return topo.convex ? sort::Method::Mpvo : sort::Method::Mpvonc;
    }
    if (source == "scene variant.sort") {
        try {
            return sort::parseMethod(name);
        } catch (const InputError& e) {
            throw scene::sceneError(sc, "/variant/sort", e.message());
        }
    }
    return sort::parseMethod(name);
}

sort::SortOptions sortOptions(const SortCliOptions& o) {
    sort::SortOptions so;
    so.cutCandidates = o.cutCandidates;
    so.seed = o.seed;
    so.container = o.container == "box" ? sort::Container::Box : sort::Container::Hull;
    so.trueHull = o.container == "convex-hull";
    so.mergeAuxCells = !o.noMerge;
    so.exteriorCuts = o.exterior;
    so.concavityCuts = !o.anyCut;
    so.minContactRelative = o.minContact;
    so.snapRelative = o.snap;
    return so;
}

// What one `tetrast sort` run measured.
struct SortRun {
    const TetMesh& mesh;
    const Camera& cam;
    const MeshTopology& topo;
    sort::Method method{};
    std::string source{};  // where the method came from
    sort::SortStats stats{};
    double mean = 0, best = 1e300;  // sort seconds over the repeats
    double cellsPerSecond = 0;
    sort::CheckResult check{};  // with --verify
};

void writeOrder(const std::string& file, const std::vector<uint32_t>& order) {
    std::string text;
    for (uint32_t t : order) text.append(std::to_string(t)).push_back('\n');
    writeFileAtomically(file, text);
}

const char* projectionName(const Camera& cam) {
    return cam.projection == Projection::Perspective ? "perspective" : "orthographic";
}

void printSortJson(const SortCliOptions& o, const SortRun& run) {
    const sort::SortStats& st = run.stats;
    const sort::CheckResult& chk = run.check;
    json j = {{"scene", o.scene},
              {"method", std::string(sort::methodName(run.method))},
              {"method_source", run.source},
              {"projection", projectionName(run.cam)},
              {"cells", run.mesh.tetCount()},
              {"convex", run.topo.convex},
              {"components", run.topo.componentCount},
              {"boundary_faces", run.topo.boundary.size()},
              {"aux_cells", st.auxCells},
              {"aux_faces", st.auxFaces},
              {"cuts", st.cuts},
              {"cut_candidates", o.cutCandidates},
              {"container", o.container},
              {"exterior_leaves", st.exteriorLeaves},
              {"merges", st.merges},
              {"cutting", o.exterior ? "exterior" : "bsp"},
              {"exterior_cuts", st.exteriorCuts},
              {"separations", st.separations},
              {"merge", !o.noMerge},
              {"concavity_cuts", !o.anyCut},
              {"min_contact", o.minContact},
              {"snap", o.snap},
              {"dropped_contacts", st.droppedContacts},
              {"cycles", st.cycles},
              {"cells_in_cycles", st.cellsInCycles},
              {"tets_in_cycles", st.tetsInCycles},
              {"tet_only_cycles", st.tetOnlyCycles},
              {"forced_cells", st.forcedCells},
              {"resolved_cycles", st.resolvedCycles},
              {"preprocess_seconds", st.preprocessSeconds},
              {"sort_seconds", run.mean},
              {"sort_seconds_best", run.best},
              {"repeat", o.repeat},
              {"cells_per_second", run.cellsPerSecond},
              {"threads", threadCount()},
              {"verified", o.verify}};
    if (o.verify) {
        j["rays_cast"] = chk.raysCast;
        j["rays_checked"] = chk.raysChecked;
        j["rays_with_violations"] = chk.raysWithViolations;
        j["rays_degenerate"] = chk.raysDegenerate;
        j["violation_share"] = chk.violationShare();
        j["pairs_checked"] = chk.pairsChecked;
        j["inverted_pairs"] = chk.invertedPairs;
        j["rays_with_violations_outside_cycles"] = chk.raysWithViolationsOutsideCycles;
        j["inverted_pairs_outside_cycles"] = chk.invertedPairsOutsideCycles;
        j["max_tets_on_ray"] = chk.maxTetsOnRay;
        j["verify_seconds"] = chk.seconds;
    } else {
        j["rays_checked"] = nullptr;
        j["rays_with_violations"] = nullptr;
        j["inverted_pairs"] = nullptr;
        j["rays_with_violations_outside_cycles"] = nullptr;
        j["inverted_pairs_outside_cycles"] = nullptr;
    }
    if (!o.orderFile.empty()) j["order_file"] = o.orderFile;
    std::printf("%s\n", j.dump(2).c_str());
}

void printSortSummary(const SortCliOptions& o, const SortRun& run) {
    const sort::SortStats& st = run.stats;
    const sort::CheckResult& chk = run.check;
    const std::string name(sort::methodName(run.method));
    std::printf("sort: %s, method %s (%s), %s camera\n", o.scene.c_str(), name.c_str(),
                run.source.c_str(), projectionName(run.cam));
    std::printf("  %zu tets, %zu boundary faces, %u component(s), %s\n", run.mesh.tetCount(),
                run.topo.boundary.size(), run.topo.componentCount,
                run.topo.convex ? "convex" : "non-convex");
    if (run.method == sort::Method::Convexify && o.exterior)
        std::printf(
            "  convexify: %zu auxiliary cells (%.1f faces each; exterior-only cutting of %zu "
            "atoms: %zu cuts, %zu free separations, %zu merges), %zu graph faces, %d cut "
            "candidates\n",
            st.auxCells, st.averageAuxCellFaces, st.exteriorLeaves, st.exteriorCuts, st.separations,
            st.merges, st.auxFaces, o.cutCandidates);
    else if (run.method == sort::Method::Convexify)
        std::printf(
            "  convexify: %zu auxiliary cells (%.1f faces each; %zu exterior leaves, %zu "
            "merges), %zu graph faces, %zu cuts, %d cut candidates\n",
            st.auxCells, st.averageAuxCellFaces, st.exteriorLeaves, st.merges, st.auxFaces, st.cuts,
            o.cutCandidates);
    std::printf(
        "  preprocess %.3f ms, sort %.3f ms (best %.3f ms of %d), %.2f M cells/s, %d "
        "threads\n",
        st.preprocessSeconds * 1e3, run.mean * 1e3, run.best * 1e3, o.repeat,
        run.cellsPerSecond * 1e-6, threadCount());
    if (st.cycles > 0)
        std::printf(
            "  cycles: %zu strongly connected components with %zu cells (%zu tets; %zu "
            "components of tets only); %zu ordered exactly by exterior relations; fall-back "
            "forced %zu cells (Kahn inside each component, farthest first)\n",
            st.cycles, st.cellsInCycles, st.tetsInCycles, st.tetOnlyCycles, st.resolvedCycles,
            st.forcedCells);
    else
        std::printf("  cycles: none\n");
    if (o.verify)
        std::printf(
            "  verify: %zu rays cast, %zu cross >= 2 tets, %zu with violations (%.3f%%), "
            "%llu of %llu pairs inverted, %zu degenerate rays skipped (%.3f s)\n",
            chk.raysCast, chk.raysChecked, chk.raysWithViolations, 100.0 * chk.violationShare(),
            static_cast<unsigned long long>(chk.invertedPairs),
            static_cast<unsigned long long>(chk.pairsChecked), chk.raysDegenerate, chk.seconds);
    if (o.verify && st.cycles > 0)
        std::printf(
            "  verify outside cycles (pairs of tets not in any cycle; must be 0): %zu rays, "
            "%llu inverted pairs\n",
            chk.raysWithViolationsOutsideCycles,
            static_cast<unsigned long long>(chk.invertedPairsOutsideCycles));
    if (!o.orderFile.empty()) std::printf("  order written to %s\n", o.orderFile.c_str());
}

// Scene → mesh, camera, topology → the sorter, run `repeat` times → the optional check
// against the per-ray order → the order file → the report.
void runSort(const SortCliOptions& o) {
    const scene::Scene sc = scene::loadScene(o.scene);
    tetra::LoadReport rep;
    const TetMesh mesh = scene::loadSceneMesh(sc, &rep, o.strict);
    const Camera cam = scene::sceneCamera(sc, mesh);
    const MeshTopology topo = buildTopology(mesh);
    SortRun run{.mesh = mesh, .cam = cam, .topo = topo};
    run.method = resolveMethod(o, sc, topo, run.source);
    auto sorter = sort::makeSorter(run.method, mesh, topo, sortOptions(o));
    std::vector<uint32_t> order;
    double total = 0;
    for (int i = 0; i < o.repeat; ++i) {
        sorter->sort(cam, order);
        total += sorter->stats().sortSeconds;
        run.best = std::min(run.best, sorter->stats().sortSeconds);
    }
    run.stats = sorter->stats();
    run.mean = total / o.repeat;
    run.cellsPerSecond = run.mean > 0 ? static_cast<double>(mesh.tetCount()) / run.mean : 0.0;
    if (o.verify) {
        sort::CheckOptions co;
        co.rays = o.rays;
        co.cycleTets = sorter->cycleTetMask();
        Progress bar("verify", 0, progressWanted(o.json));
        if (bar.enabled()) co.onProgress = bar.callback();
        run.check = sort::checkOrder(mesh, cam, order, co);
    }
    if (!o.orderFile.empty()) writeOrder(o.orderFile, order);
    if (o.json)
        printSortJson(o, run);
    else
        printSortSummary(o, run);
}

}  // namespace

void addSortCommands(CLI::App& app) {
    auto o = std::make_shared<SortCliOptions>();
    CLI::App* cmd = app.add_subcommand(
        "sort",
        "order a scene's tets back to front (centroid, MPVO, MPVONC, convexify) and "
        "measure the order against the true per-ray order");
    cmd->add_option("scene", o->scene, "scene file (.json)")->required()->check(CLI::ExistingFile);
    cmd->add_option("--method", o->method,
                    "auto, centroid, mpvo, mpvonc or convexify (default: the scene's "
                    "variant.sort, else auto = mpvo if convex, mpvonc otherwise)")
        ->check(CLI::IsMember({"auto", "centroid", "mpvo", "mpvonc", "convexify"}));
    cmd->add_flag("--verify", o->verify,
                  "cast pixel-centre rays and count the pairs of tets the order inverts");
    cmd->add_option("--rays", o->rays, "--verify: about N rays on an even pixel sub-grid (16384)")
        ->check(CLI::Range(size_t{1}, size_t{1} << 26));
    cmd->add_option("--cut-candidates", o->cutCandidates,
                    "convexify: random cut candidates per cut (default 10)")
        ->check(CLI::Range(1, 1000));
    cmd->add_option("--container", o->container,
                    "convexify: convex container, hull (default: the box cut by the supporting "
                    "boundary triangles' planes), convex-hull (also by the true convex hull's "
                    "facets) or box (the bounding box)")
        ->check(CLI::IsMember({"hull", "convex-hull", "box"}));
    cmd->add_flag("--exterior", o->exterior,
                  "convexify: the seed's exterior-only cutting (one connected sub-volume at a "
                  "time, disconnected parts separated for free) instead of the BSP of the "
                  "whole container");
    cmd->add_flag("--no-merge", o->noMerge,
                  "convexify: keep every exterior cell (no merging of convex unions)");
    cmd->add_flag("--any-cut", o->anyCut,
                  "convexify: draw cut candidates from all fragments, not only those of "
                  "triangles at a concavity");
    cmd->add_option("--min-contact", o->minContact,
                    "convexify: drop auxiliary contacts smaller than X times the squared "
                    "bounding-box diagonal (default 0)")
        ->check(CLI::Range(0.0, 0.01));
    cmd->add_option("--snap", o->snap,
                    "convexify: vertices closer than X times the bounding-box diagonal to a "
                    "cutting plane count as on it (default 1e-9)")
        ->check(CLI::Range(0.0, 0.01));
    cmd->add_option("--seed", o->seed, "convexify: seed of the candidate choice (default 1)");
    cmd->add_option("--repeat", o->repeat, "sort N times, report mean and best time (default 1)")
        ->check(CLI::Range(1, 100000));
    cmd->add_option("--order", o->orderFile, "write the back-to-front order, one tet per line");
    cmd->add_flag("--json", o->json, "print one JSON object");
    cmd->add_flag("--strict", o->strict, "make every mesh repair an error");
    cmd->callback([o] { runSort(*o); });
}

}  // namespace tetrast::cli
