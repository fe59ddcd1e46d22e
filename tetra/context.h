// RenderContext — the owner of everything a render keeps from one frame to the next: the
// pre-integration tables and their textures, the view-independent vertex arrays, assembled
// programs, the minimum textures, the visibility sorters, the per-frame scratch arrays and the
// Devices' per-draw buffers.
// Each cache is bounded (RenderContextLimits) and reports its size and hit counts
// (cacheReport). Renderers receive a context; render(request) without one uses the process's
// default context, RenderContext::process(), which the CLI uses too.
//
// A context may be shared by renders on several threads (every cache locks); nothing in it
// changes an image — a cached value is exactly what a fresh build would give.
#pragma once

#include <cstddef>
#include <memory>
#include <nlohmann/json.hpp>

namespace tetrast::tetra {

namespace detail {
struct ContextCaches;  // tetra/context_caches.h
}

struct RenderContextLimits {
    size_t tables = 16;          // pre-integration tables (tetra/tables/preint.h)
    size_t tableTextures = 4;    // their quantised textures
    size_t vicpVertexData = 2;   // view-independent vertex arrays (tetra/vicp)
    size_t vicpPrograms = 8;     // assembled vicp vertex programs
    size_t minimumTextures = 4;  // vicp/gf3's minimum textures
    size_t sorters = 4;          // visibility sorters with their cell graphs (sort/)
};

class RenderContext {
  public:
    explicit RenderContext(const RenderContextLimits& limits = {});
    ~RenderContext();
    RenderContext(const RenderContext&) = delete;
    RenderContext& operator=(const RenderContext&) = delete;

    // The process's default context (render() without a context, the CLI).
    static RenderContext& process();

    const RenderContextLimits& limits() const { return limits_; }
    // {"tables": {"size", "capacity", "hits", "misses", "evictions"}, ...}: one object per
    // cache, plus the idle buffers of each scratch pool.
    nlohmann::json cacheReport() const;
    // Drops every cached value (scratch buffers in use stay with their users).
    void clear();

    detail::ContextCaches& caches() { return *caches_; }

  private:
    RenderContextLimits limits_;
    std::unique_ptr<detail::ContextCaches> caches_;
};

}  // namespace tetrast::tetra
