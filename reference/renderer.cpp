#include "reference/renderer.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <glm/geometric.hpp>

#include "core/error.h"
#include "core/parallel.h"
#include "reference/volume_integrator.h"

namespace tetrast::reference {

void rayRange(const Camera& camera, const Ray& ray, double& tMin, double& tMax) {
    const double cosA = glm::dot(ray.dir, camera.viewDir());
    if (camera.projection == Projection::Perspective) {
        tMin = ray.tNear;
        tMax = camera.zFar / cosA;
    } else {
        tMin = ray.tNear;  // the ray starts on the near plane
        tMax = camera.zFar - camera.zNear;
    }
}

Renderer::Renderer(const TetMesh& mesh, const TransferFunction& tf, const OpticalParams& optics,
                   const RenderOptions& opt)
    : integrator_(tf, optics, opt.integrator),
      tracer_(mesh, TracerOptions{integrator_.needsVertexGradients()}),
      opt_(opt) {
    if (opt.spp < 1 || opt.spp > 64)
        throw InputError(fmt::format("reference: spp {} must be in [1, 64]", opt.spp));
    if (opt.tileSize < 1) throw InputError("reference: tile size must be >= 1");
}

RayResult Renderer::traceRay(const Ray& ray, const Camera& camera, std::vector<Segment>& segs,
                             TraceStats& stats) const {
    double tMin, tMax;
    rayRange(camera, ray, tMin, tMax);
    segs.clear();
    tracer_.trace(ray.origin, ray.dir, tMin, tMax, segs, stats);
    if (opt_.volume) return opt_.volume->integrate(segs, ray.origin, ray.dir);
    const glm::dvec3 f = camera.viewDir();
    RayInfo info{ray.dir, glm::dot(ray.origin - camera.eye, f), glm::dot(ray.dir, f)};
    return integrator_.integrate(segs, info, tracer_);
}

RenderOutput Renderer::render(const Camera& camera, const Rgba& bg) const {
    camera.validate();
    const auto start = std::chrono::steady_clock::now();
    const int w = camera.width, h = camera.height, ts = opt_.tileSize, n = opt_.spp;
    const int tx = (w + ts - 1) / ts, ty = (h + ts - 1) / ts;
    const size_t tiles = static_cast<size_t>(tx) * static_cast<size_t>(ty);
    RenderOutput out;
    out.image = Image(w, h);
    out.segments = Image(w, h);
    struct TileStats {
        RenderStats s;
    };
    std::vector<TileStats> tileStats(tiles);
    std::atomic<size_t> tilesDone{0};
    const double inv = 1.0 / (n * n);
    parallelFor(tiles, 1, [&](size_t begin, size_t end) {
        std::vector<Segment> segs;
        for (size_t tile = begin; tile < end; ++tile) {
            RenderStats& st = tileStats[tile].s;
            const int x0 = static_cast<int>(tile % static_cast<size_t>(tx)) * ts;
            const int y0 = static_cast<int>(tile / static_cast<size_t>(tx)) * ts;
            for (int y = y0; y < std::min(h, y0 + ts); ++y)
                for (int x = x0; x < std::min(w, x0 + ts); ++x) {
                    double acc[4] = {0, 0, 0, 0}, bound = 0, nseg = 0, nent = 0;
                    for (int b = 0; b < n; ++b)
                        for (int a = 0; a < n; ++a) {
                            const Ray ray = camera.ray(x + (a + 0.5) / n, y + (b + 0.5) / n);
                            TraceStats ts1;
                            const RayResult r = traceRay(ray, camera, segs, ts1);
                            const Rgba c = composite(r, bg);
                            for (int k = 0; k < 4; ++k) acc[k] += double{c[static_cast<size_t>(k)]};
                            bound = std::max(bound, r.errorBound);
                            nseg += static_cast<double>(segs.size());
                            nent += static_cast<double>(ts1.entries);
                            st.rays += 1;
                            st.segments += segs.size();
                            st.entries += ts1.entries;
                            st.steps += ts1.steps;
                            st.walkFailures += ts1.walkFailures;
                            st.terminated += r.terminated ? 1 : 0;
                        }
                    st.maxErrorBound = std::max(st.maxErrorBound, bound);
                    out.image.set(
                        x, y,
                        {static_cast<float>(acc[0] * inv), static_cast<float>(acc[1] * inv),
                         static_cast<float>(acc[2] * inv), static_cast<float>(acc[3] * inv)});
                    out.segments.set(x, y,
                                     {static_cast<float>(nseg * inv), static_cast<float>(bound),
                                      static_cast<float>(nent * inv), 1.0f});
                }
            if (opt_.onProgress) opt_.onProgress(++tilesDone, tiles);
        }
    });
    RenderStats& s = out.stats;
    for (const TileStats& t : tileStats) {
        s.rays += t.s.rays;
        s.segments += t.s.segments;
        s.entries += t.s.entries;
        s.steps += t.s.steps;
        s.walkFailures += t.s.walkFailures;
        s.terminated += t.s.terminated;
        s.maxErrorBound = std::max(s.maxErrorBound, t.s.maxErrorBound);
    }
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return out;
}

}  // namespace tetrast::reference
