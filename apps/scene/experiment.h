// The experiment file (docs/experiment-format.md): a list of scenes × a list of
// named variants, read by `tetrast report` and `tetrast bench`. Loaded with the same strict
// JSON and validation as scene files: every error is "FILE:LINE: key 'a.b': ...". Each
// variant is resolved against each of its scenes at load time, so an unknown knob or profile
// is an error before anything is rendered; combinations an algorithm cannot render
// (UnsupportedError at render time) are left to the runner, which reports them as a row.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/scene/scene.h"
#include "core/camera.h"
#include "core/tet_mesh.h"
#include "pipeline/profile.h"
#include "reference/integrator.h"
#include "tetra/variant.h"

namespace tetrast::scene {

// One named variant of the experiment: applied on top of each scene's own variant, profile
// and knob overrides.
struct ExperimentVariant {
    std::string name;
    std::string description;
    nlohmann::json variant = nlohmann::json::object();  // knobs, values kept as in the file
    std::string profile;                                // empty: the scene's profile
    std::map<std::string, std::string> set;             // knob overrides after the scene's own
    std::string pointer;                                // "/variants/3", for located errors
};

// The reference options (those of `tetrast reference`).
struct ReferenceSpec {
    int spp = 1;
    reference::IntegrationMode mode = reference::IntegrationMode::Exact;
    double epsilon = 1e-6;
    double tolerance = 1e-11;
};

struct ExperimentScene {
    std::string name;    // unique; a directory name in the report
    std::string source;  // for people: "a.json", "a.json + override", "inline"
    Scene scene;         // validated (overrides applied)
    // The scene document as rendered (overrides applied, mesh paths absolute): the parts
    // that change the reference are hashed from it (referenceHash).
    nlohmann::json json;
    std::vector<size_t> variants;  // indices into Experiment::variants, in order
};

enum class HeatmapScale { Scene, Variant, Fixed };

struct Experiment {
    std::filesystem::path file;
    std::string description;
    int frames = 5;  // timed frames per variant (the median is reported)
    int warmup = 1;  // untimed frames before them
    ReferenceSpec reference;
    HeatmapScale heatmap = HeatmapScale::Scene;
    double heatmapFixed = 0;  // HeatmapScale::Fixed
    std::vector<ExperimentScene> scenes;
    std::vector<ExperimentVariant> variants;
    std::map<std::string, int64_t> lines;  // JSON pointer → line in `file`
};

Experiment loadExperiment(const std::filesystem::path& file);
// `name` is used in error messages; relative paths resolve against its directory.
Experiment parseExperiment(const std::string& text, const std::filesystem::path& name);

// What one variant renders a scene with: the scene's variant with the experiment's knobs
// applied on top (algorithm and method first; switching method keeps the knobs the new
// method also has), the experiment's profile (or the scene's) with the scene's `set` and
// then the experiment's `set` applied. Errors are located in the scene or experiment file.
struct ResolvedVariant {
    tetra::Variant variant;
    pipeline::Profile profile;
};
ResolvedVariant resolveVariant(const Experiment& e, const ExperimentScene& s,
                               const ExperimentVariant& v);

// A hex digest of everything that changes a scene's reference image: the mesh as loaded
// (positions, tets, the rendered scalar), the transfer function and model as written, the
// camera as framed, the image size and background, and the reference options. Used as the
// reference cache key.
std::string referenceHash(const ExperimentScene& s, const TetMesh& mesh, const Camera& camera,
                          const ReferenceSpec& ref);

}  // namespace tetrast::scene
