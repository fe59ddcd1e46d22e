// `tetrast render SCENE [--variant k=v]... [--profile P] [--set k=v]... -o OUT [--json]`
// and `tetrast render --list` (README.md, docs/algorithms.md).
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/scene/scene.h"
#include "apps/tetrast/commands.h"
#include "core/error.h"
#include "core/image.h"
#include "core/progress.h"
#include "pipeline/profile.h"
#include "tetra/render.h"
#include "tetra/variant.h"

namespace tetrast::cli {

namespace {

struct RenderArgs {
    std::string scene;
    std::vector<std::string> variants;
    std::string profile;
    std::vector<std::string> sets;
    std::string output;
    bool json = false;
    bool list = false;
};

void listEverything() {
    std::printf("Algorithms, methods and their knobs (--variant k=v):\n%s\n",
                tetra::variantHelp().c_str());
    std::string presets;
    for (const auto& n : pipeline::Profile::presetNames())
        presets += (presets.empty() ? "" : ", ") + n;
    std::printf("Profiles (--profile): %s\n\nProfile knobs (--set k=v):\n%s", presets.c_str(),
                pipeline::knobHelp().c_str());
}

void runRender(const RenderArgs& a) {
    if (a.list) {
        listEverything();
        return;
    }
    if (a.scene.empty()) throw UsageError("render: a SCENE file is required (or --list)");
    if (a.output.empty()) throw UsageError("render: -o OUT.png|OUT.exr is required");
    const scene::Scene sc = scene::loadScene(a.scene);
    // The steps of a render: mesh, topology, frame, image file (no step splits further).
    auto bar = std::make_unique<Progress>("render", 4, progressWanted(a.json));
    tetra::LoadReport report;
    const TetMesh mesh = scene::loadSceneMesh(sc, &report);
    bar->add(1);
    const MeshTopology topo = buildTopology(mesh);
    bar->add(1);

    tetra::RenderRequest rq;
    rq.mesh = &mesh;
    rq.topo = &topo;
    rq.camera = scene::sceneCamera(sc, mesh);
    rq.tf = sc.tf;
    rq.optics = sc.optics;
    rq.background = sc.background;
    rq.variant = scene::sceneVariant(sc, a.variants);
    try {
        rq.profile = pipeline::Profile::preset(a.profile.empty() ? sc.profile : a.profile);
        for (const auto& [k, v] : sc.set) rq.profile.setKnob(k, v);
    } catch (const InputError& e) {
        throw scene::sceneError(sc, a.profile.empty() ? "/profile" : "/set", e.message());
    }
    for (const auto& s : a.sets) rq.profile.setKnobAssignment(s);
    std::optional<scene::SceneVolume> volume;  // algorithm=slicing: the grid as a volume
    scene::attachSceneVolume(rq, sc, mesh, volume);

    tetra::RenderStats st;
    Image img;
    try {
        img = tetra::render(rq, &st);
    } catch (const InputError& e) {
        throw scene::sceneRenderError(sc, e);
    }
    bar->add(1);
    writeImage(a.output, img);
    bar->add(1);
    bar.reset();  // the finished bar line comes before the summary
    if (a.json) {
        nlohmann::json j = st.toJson();
        j["output"] = a.output;
        j["variant"] = rq.variant.toJson();
        j["profile"] = rq.profile.name;
        nlohmann::json knobs = nlohmann::json::object();
        for (const auto& [k, v] : rq.profile.knobValues()) knobs[k] = v;
        j["knobs"] = knobs;
        j["width"] = img.width();
        j["height"] = img.height();
        std::cout << j.dump(2) << "\n";
    } else {
        std::printf(
            "%s/%s on %s: %zu tets drawn, %zu culled, %llu fragments, %.3f s "
            "(prepare %.3f, sort %.3f [%s], tables %.3f, draw %.3f) -> %s\n",
            rq.variant.algorithm().c_str(), rq.variant.method().c_str(), rq.profile.name.c_str(),
            st.tetsDrawn, st.tetsCulled, static_cast<unsigned long long>(st.draw.fragments),
            st.totalSeconds(), st.prepareSeconds, st.sortSeconds, st.sortMethod.c_str(),
            st.tablesSeconds, st.drawSeconds, a.output.c_str());
    }
}

}  // namespace

void addRenderCommands(CLI::App& app) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App* cmd = app.add_subcommand("render", "render a scene on the emulated device");
    cmd->add_option("scene", args->scene, "scene file (.json)");
    cmd->add_option("--variant", args->variants, "variant knob k=v (repeatable)");
    cmd->add_option("--profile", args->profile, "precision profile (gf3, nv3x, nv40, exact)");
    cmd->add_option("--set", args->sets, "profile knob k=v (repeatable)");
    cmd->add_option("-o,--output", args->output, "output image (.png or .exr)");
    cmd->add_flag("--json", args->json, "print statistics as one JSON object");
    cmd->add_flag("--list", args->list, "list algorithms, methods, profiles and knobs");
    cmd->callback([args] { runRender(*args); });
}

}  // namespace tetrast::cli
