#include "tetra/context.h"

#include "tetra/context_caches.h"

namespace tetrast::tetra {

namespace {

nlohmann::json counters(const CacheCounters& c) {
    return {{"size", c.size},
            {"capacity", c.capacity},
            {"hits", c.hits},
            {"misses", c.misses},
            {"evictions", c.evictions}};
}

}  // namespace

RenderContext::RenderContext(const RenderContextLimits& limits)
    : limits_(limits), caches_(std::make_unique<detail::ContextCaches>(limits)) {}

RenderContext::~RenderContext() = default;

RenderContext& RenderContext::process() {
    static RenderContext context;
    return context;
}

nlohmann::json RenderContext::cacheReport() const {
    const detail::ContextCaches& c = *caches_;
    return {{"tables", counters(c.tables.counters())},
            {"table_textures", counters(c.tableTextures.counters())},
            {"vicp_vertex_data", counters(c.vicpData.counters())},
            {"vicp_programs", counters(c.vicpPrograms.counters())},
            {"minimum_textures", counters(c.minimumTextures.counters())},
            {"sorters",
             {{"size", c.sorters.size()},
              {"capacity", c.sorters.capacity()},
              {"hits", c.sorters.hits()},
              {"misses", c.sorters.misses()}}},
            {"scratch_idle",
             {{"cells", c.cellArrays.idle()},
              {"pt", c.fanArrays.idle()},
              {"kraus", c.krausArrays.idle()},
              {"device", c.deviceScratch.idle()}}}};
}

void RenderContext::clear() {
    detail::ContextCaches& c = *caches_;
    c.tables.clear();
    c.tableTextures.clear();
    c.vicpData.clear();
    c.vicpPrograms.clear();
    c.minimumTextures.clear();
    c.sorters.clear();
}

}  // namespace tetrast::tetra
