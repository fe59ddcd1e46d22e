// reference::Renderer — the Embree ground-truth renderer (docs/algorithms.md §7): one ray per
// pixel centre, or an N×N stratified supersample, through Tracer (exact walk) and Integrator
// (exact or quadrature integration), background composited last. Parallel over pixel tiles
// with TBB; every pixel is computed independently, so images are bit-identical for any
// thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "core/optical_model.h"
#include "core/progress.h"
#include "core/tet_mesh.h"
#include "core/transfer_function.h"
#include "reference/integrator.h"
#include "reference/tracer.h"

namespace tetrast::reference {

class VolumeIntegrator;  // reference/volume_integrator.h

struct RenderOptions {
    int spp = 1;  // N: N×N stratified samples per pixel (sample centres (i + (a + ½)/N, ...))
    IntegratorOptions integrator;
    int tileSize = 16;
    // Called with the tiles done and the tile count as tiles finish (from worker threads).
    ProgressCallback onProgress{};
    // When set, every ray's segments are integrated by this trilinear-volume integrator
    // (the traced mesh is its carrier) instead of the mesh's piecewise-linear field. It must
    // outlive the renderer.
    const VolumeIntegrator* volume = nullptr;
};

struct RenderStats {
    uint64_t rays = 0;
    uint64_t segments = 0;
    uint64_t entries = 0;       // boundary entries (re-entries for non-convex meshes)
    uint64_t steps = 0;         // tets visited
    uint64_t walkFailures = 0;  // must be 0 (a tet without exit face / step limit)
    uint64_t terminated = 0;    // rays stopped by early termination
    double maxErrorBound = 0;   // max per-pixel bound (termination + quadrature estimate)
    double seconds = 0;
    double raysPerSecond() const { return seconds > 0 ? static_cast<double>(rays) / seconds : 0; }
    double segmentsPerRay() const {
        return rays ? static_cast<double>(segments) / static_cast<double>(rays) : 0;
    }
};

struct RenderOutput {
    Image image;  // premultiplied RGBA, background composited
    // Per pixel: R = segments per ray (mean over the pixel's samples), G = error bound (max
    // over samples), B = boundary entries per ray (mean), A = 1.
    Image segments;
    RenderStats stats;
};

class Renderer {
  public:
    // Builds the boundary BVH once; the mesh must outlive the renderer.
    Renderer(const TetMesh& mesh, const TransferFunction& tf, const OpticalParams& optics,
             const RenderOptions& opt = {});

    RenderOutput render(const Camera& camera, const Rgba& background) const;

    // One ray (tests, tools): segments in `segs`, result before the background.
    RayResult traceRay(const Ray& ray, const Camera& camera, std::vector<Segment>& segs,
                       TraceStats& stats) const;

    const Tracer& tracer() const { return tracer_; }
    const Integrator& integrator() const { return integrator_; }

  private:
    Integrator integrator_;
    Tracer tracer_;
    RenderOptions opt_;
};

// The ray interval a camera ray covers: [tNear plane, far plane].
void rayRange(const Camera& camera, const Ray& ray, double& tMin, double& tMax);

}  // namespace tetrast::reference
