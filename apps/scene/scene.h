// The scene file (docs/scene-format.md): loaded with full validation —
// unknown keys, wrong types, missing fields and bad values are InputErrors naming
// FILE:LINE: key 'x': .... This is an apps/ library reused by the CLI, tests and benchmarks.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/scene/volume_scene.h"
#include "core/camera.h"
#include "core/error.h"
#include "core/image.h"
#include "core/optical_model.h"
#include "core/tet_mesh.h"
#include "core/transfer_function.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/variant.h"

namespace tetrast::scene {

struct CameraSpec {
    Camera camera;               // width/height filled from the image block
    bool fit = false;            // frame the mesh bounds from azimuth/elevation (sceneCamera)
    double azimuthDeg = 30.0;    // about `up`, 0 = looking from +z (for up = +y), 90 = from +x
    double elevationDeg = 20.0;  // above the plane perpendicular to `up`, in (−90, 90)
    double margin = 1.0;         // fit: scale of the framed bounding sphere (> 0)
    bool nearFarGiven = false;   // fit: keep the scene's near/far instead of computing them
};

struct Scene {
    std::filesystem::path file;  // the scene file (empty for a built-in scene)
    std::string description;
    nlohmann::json mesh;  // the validated mesh object (paths made absolute)
    TransferFunction tf;
    OpticalParams optics;
    CameraSpec camera;
    Rgba background{0, 0, 0, 0};
    nlohmann::json variant = nlohmann::json::object();
    std::string profile = "gf3";
    std::map<std::string, std::string> set;  // knob overrides
    VolumeSpec volume;                       // volume, carrier, morph (algorithm=slicing)
    // Line of every value of the scene file, by JSON pointer ("/variant/lut", "/set/x"),
    // so later stages can locate their errors too (see sceneError).
    std::map<std::string, int64_t> lines;
};

// Loads and validates a scene file.
Scene loadScene(const std::filesystem::path& file);
// Parses a scene from text (`name` is used in error messages; relative paths in the scene
// are resolved against its directory).
Scene parseScene(const std::string& text, const std::filesystem::path& name);

struct JsonDoc;
// Parses a scene from a document already parsed with positions (json_lines.h), e.g. one
// assembled by the experiment loader; errors use `name` and the document's lines.
Scene parseSceneDoc(const JsonDoc& doc, const std::filesystem::path& name);

// Builds the scene's mesh (file or generator), validated, with the scene's scalar active.
// `strict` (or the mesh object's "strict") makes every repair an error.
TetMesh loadSceneMesh(const Scene& s, tetra::LoadReport* report = nullptr, bool strict = false);

// Builds the mesh of the scene file `file` from its "mesh" object alone (no transfer
// function or other render settings needed), e.g. for `tetrast mesh info SCENE`.
TetMesh loadSceneFileMesh(const std::filesystem::path& file, tetra::LoadReport* report = nullptr,
                          bool strict = false);

// The camera to render with: applies `fit` framing against the mesh bounds.
Camera sceneCamera(const Scene& s, const TetMesh& mesh);

// Builds a mesh from a mesh object of the scene schema outside any scene file (the CLI's
// `mesh generate`, tests). `name` prefixes error messages; relative paths resolve against
// `baseDir`.
TetMesh loadMeshObject(const nlohmann::json& meshObject, const std::filesystem::path& baseDir,
                       const std::string& name, tetra::LoadReport* report = nullptr,
                       bool strict = false);

// An InputError located at the scene value `pointer` (e.g. "/variant/lut"):
// "FILE:LINE: key 'variant.lut': msg". For algorithms validating the free-form variant.
InputError sceneError(const Scene& s, const std::string& pointer, const std::string& msg);

// The scene's `variant` with the command line's `--variant k=v` assignments applied; errors in
// the scene's variant are located at its keys.
tetra::Variant sceneVariant(const Scene& s, const std::vector<std::string>& assignments = {});
// An InputError raised while rendering that names no file (a variant that cannot draw the
// scene's model, lighting, depth cue or projection) located at the scene key it is about:
// the first of those keys the message names that the scene has, else the variant (or the
// file).
InputError sceneRenderError(const Scene& s, const InputError& e);
// The same for any document with a line map (the experiment file).
InputError locatedError(const std::filesystem::path& file,
                        const std::map<std::string, int64_t>& lines, const std::string& pointer,
                        const std::string& msg);

// Names of the transfer-function presets (docs/scene-format.md).
const std::vector<std::string>& tfPresetNames();
// A preset defined over [0, 1], mapped linearly onto [lo, hi], tau scaled by tauScale.
TransferFunction tfPreset(const std::string& name, double lo = 0.0, double hi = 1.0,
                          double tauScale = 1.0);

}  // namespace tetrast::scene
