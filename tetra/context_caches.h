// What a tetra::RenderContext holds (tetra/context.h): one bounded cache per kind of value a
// render keeps across frames, and the scratch pools of the per-frame arrays. Renderers reach
// it through their Frame (tetra/frame.h). Not public API: include only from tetra/ sources.
#pragma once

#include "core/lru_cache.h"
#include "core/scratch_pool.h"
#include "pipeline/device.h"
#include "pipeline/texture_shader.h"
#include "raster/texture.h"
#include "sort/sorter.h"
#include "tetra/context.h"
#include "tetra/frame.h"
#include "tetra/pt/arrays.h"
#include "tetra/tables/preint.h"
#include "tetra/vicp/vicp_data.h"
#include "tetra/vicp/vicp_program.h"

namespace tetrast::tetra::detail {

// vicp/gf3's minimum texture: built once per (size, texel layout, upload rounding), the only
// texture knob its upload reads.
struct MinimumTextureKey {
    int n = 0;
    pipeline::MinimumTextureLayout layout{};
    raster::FixRound round{};
    bool operator==(const MinimumTextureKey&) const = default;
};
using MinimumTextureCache = LruCache<MinimumTextureKey, raster::Texture>;

struct ContextCaches {
    explicit ContextCaches(const RenderContextLimits& l)
        : tables(l.tables),
          tableTextures(l.tableTextures),
          vicpData(l.vicpVertexData),
          vicpPrograms(l.vicpPrograms),
          minimumTextures(l.minimumTextures),
          sorters(l.sorters) {}
    TableCache tables;
    TableTextureCache tableTextures;
    VicpDataCache vicpData;
    VicpProgramCache vicpPrograms;
    MinimumTextureCache minimumTextures;
    sort::SorterCache sorters;
    ScratchPool<PreparedCells::Arrays> cellArrays;
    ScratchPool<FanArrays> fanArrays;
    ScratchPool<KrausArrays> krausArrays;
    pipeline::DeviceScratch deviceScratch;  // the Devices' per-draw buffers
};

}  // namespace tetrast::tetra::detail
