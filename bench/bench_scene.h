// Scene loading and the render-request set-up shared by the whole-frame render benchmarks
// (render_bench, vicp_bench).
#pragma once

#include <filesystem>
#include <memory>

#include "apps/scene/scene.h"
#include "tetra/render.h"

namespace tetrast::bench {

struct LoadedScene {
    scene::Scene sc;
    TetMesh mesh;
    MeshTopology topo;
    Camera camera;
};

// scenes/<file> of the source tree; `adjust(scene)` runs before the mesh loads (image size,
// projection, model). nullptr when the scene or its data set cannot be read.
template <class Adjust>
std::unique_ptr<LoadedScene> loadBenchScene(const char* file, Adjust adjust) {
    const auto path = std::filesystem::path(TETRAST_SOURCE_DIR) / "scenes" / file;
    auto p = std::make_unique<LoadedScene>();
    try {
        p->sc = scene::loadScene(path);
        adjust(p->sc);
        p->mesh = scene::loadSceneMesh(p->sc);
    } catch (const std::exception&) {
        return nullptr;
    }
    p->topo = buildTopology(p->mesh);
    p->camera = scene::sceneCamera(p->sc, p->mesh);
    return p;
}

// The whole scene (mesh, topology, camera, TF, optical model) with the given method.
inline tetra::RenderRequest sceneRequest(const LoadedScene& l, const char* algorithm,
                                         const char* method) {
    tetra::RenderRequest rq;
    rq.mesh = &l.mesh;
    rq.topo = &l.topo;
    rq.camera = l.camera;
    rq.tf = l.sc.tf;
    rq.optics = l.sc.optics;
    rq.variant = tetra::Variant::make(algorithm, method);
    return rq;
}

}  // namespace tetrast::bench
