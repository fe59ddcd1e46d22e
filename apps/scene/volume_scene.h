// The scene's volume objects for algorithm=slicing (docs/scene-format.md "volume, carrier,
// morph"): a scene whose mesh source is a regular grid is a volume D too; `carrier` says how
// its blocks are split into tets and `morph` maps them to display positions. Parsed and
// validated with the scene (located errors); built into a tetra::slicing::Volume and Carrier
// by loadSceneVolume.
#pragma once

#include <array>
#include <optional>

#include "core/tet_mesh.h"
#include "tetra/render.h"
#include "tetra/slicing/volume.h"

namespace tetrast::scene {

struct Scene;
namespace detail {
class Obj;
}

struct VolumeSpec {
    std::optional<std::array<double, 2>> range;  // volume.range: the texture's [lo, hi]
    int block = 1;                               // carrier.block (voxels per block side)
    int split = 5;                               // carrier.split
    tetra::slicing::Morph morph;                 // morph
};

// Reads the top-level keys `volume`, `carrier` and `morph` of a scene (each optional).
void parseVolumeKeys(detail::Obj& root, VolumeSpec& spec);

struct SceneVolume {
    tetra::slicing::Volume volume;
    tetra::slicing::Carrier carrier;
};

// The volume of the scene's grid mesh (`mesh` as loadSceneMesh built it) and its carrier.
// Errors are located at the scene's mesh / volume / carrier / morph keys.
SceneVolume loadSceneVolume(const Scene& s, const TetMesh& mesh);

// For a slicing variant: loads the scene's volume into `slot` (once; later requests of the
// same scene reuse it) and points the request at it. Other algorithms: nothing.
void attachSceneVolume(tetra::RenderRequest& rq, const Scene& s, const TetMesh& mesh,
                       std::optional<SceneVolume>& slot);

}  // namespace tetrast::scene
