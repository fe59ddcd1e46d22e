// tetra::render — one straight trip from a prepared scene to an image:
// prepare (topology, cells the TF makes invisible culled), sort (only for order-dependent
// models), the algorithm's tables and device state, the draw on the emulated device, and
// read-back. Every skip is counted in RenderStats.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "core/camera.h"
#include "core/image.h"
#include "core/optical_model.h"
#include "core/tet_mesh.h"
#include "core/transfer_function.h"
#include "pipeline/device.h"
#include "pipeline/profile.h"
#include "tetra/context.h"
#include "tetra/variant.h"

namespace tetrast::tetra {

namespace slicing {
struct Volume;
struct Carrier;
}  // namespace slicing

struct RenderRequest {
    const TetMesh* mesh = nullptr;       // validated, positively oriented, scalar active
    const MeshTopology* topo = nullptr;  // buildTopology(*mesh)
    Camera camera;
    TransferFunction tf;
    OpticalParams optics;
    Rgba background{0, 0, 0, 0};
    Variant variant;
    pipeline::Profile profile = pipeline::Profile::gf3();
    // algorithm=slicing: the volume D and its carrier (tetra/slicing/volume.h); both must
    // outlive the render. Unused by the other algorithms.
    const slicing::Volume* volume = nullptr;
    const slicing::Carrier* carrier = nullptr;
};

struct RenderStats {
    // The phases of a frame; totalSeconds() is their sum.
    double prepareSeconds = 0, sortSeconds = 0, tablesSeconds = 0, drawSeconds = 0;
    // Parts of those phases (JSON "seconds_detail"): building the sorter (part of sort; 0
    // when the context's sorter cache already held it), the CPU per-cell work of
    // the PT variants — classification / object-space split and index building — (part of
    // draw), the device set-up — programs, device, state, textures bound — (part of draw) and
    // Device::draw with read-back (part of draw). vicp has no CPU per-cell work (split 0).
    double sortBuildSeconds = 0, splitSeconds = 0, setupSeconds = 0, deviceSeconds = 0;
    size_t tetsDrawn = 0;
    size_t tetsCulled =
        0;  // cannot contribute: TF invisible over its range (isosurface: no isovalue in it)
    size_t tetsBehindEye = 0;  // a vertex at or behind the eye plane (perspective): skipped
    size_t class1 = 0, class2 = 0;
    std::string sortMethod;  // "none" when the model is order independent
    size_t cellsInCycles = 0;
    size_t slices = 0, slicePolygons = 0;  // slicing: planes drawn, plane-tet polygons
    double sliceSpacing = 0;               // slicing: δ between drawn planes (world units)
    pipeline::DrawStats draw;
    double totalSeconds() const {
        return prepareSeconds + sortSeconds + tablesSeconds + drawSeconds;
    }
    double tetsPerSecond() const;
    nlohmann::json toJson() const;
};

// Renders the request with the caches of `context` (null: RenderContext::process()).
// Unsupported combinations (a model the variant cannot render, a table format the profile
// cannot sample) are InputError / UnsupportedError before any drawing.
Image render(const RenderRequest& request, RenderStats* stats = nullptr,
             RenderContext* context = nullptr);

}  // namespace tetrast::tetra
