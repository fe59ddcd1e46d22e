// The render driver: validation common to every algorithm, then the algorithm's entry point
// (tetra/render_detail.h) on a Frame that carries the request, the statistics and the
// context's caches. The steps every frame shares are in tetra/frame.cpp.
#include "tetra/render.h"

#include <fmt/format.h>

#include "core/error.h"
#include "tetra/context_caches.h"
#include "tetra/render_detail.h"

namespace tetrast::tetra {

double RenderStats::tetsPerSecond() const {
    const double t = sortSeconds + drawSeconds;
    return t > 0 ? static_cast<double>(tetsDrawn) / t : 0.0;
}

nlohmann::json RenderStats::toJson() const {
    return {{"seconds",
             {{"prepare", prepareSeconds},
              {"sort", sortSeconds},
              {"tables", tablesSeconds},
              {"draw", drawSeconds},
              {"total", totalSeconds()}}},
            {"seconds_detail",
             {{"sort_build", sortBuildSeconds},
              {"split", splitSeconds},
              {"setup", setupSeconds},
              {"device", deviceSeconds}}},
            {"tets_drawn", tetsDrawn},
            {"tets_culled", tetsCulled},
            {"tets_behind_eye", tetsBehindEye},
            {"class1", class1},
            {"class2", class2},
            {"sort", sortMethod},
            {"cells_in_cycles", cellsInCycles},
            {"slices", slices},
            {"slice_polygons", slicePolygons},
            {"slice_spacing", sliceSpacing},
            {"triangles", draw.triangles},
            {"fragments", draw.fragments},
            {"tiles_touched", draw.tilesTouched},
            {"tets_per_second", tetsPerSecond()}};
}

Image render(const RenderRequest& rq, RenderStats* statsOut, RenderContext* context) {
    RenderStats st;
    TETRAST_CHECK(rq.mesh && rq.topo);
    rq.camera.validate();
    if (!rq.mesh->hasScalar()) throw InputError("the mesh has no scalar field to render");
    const std::string& algorithm = rq.variant.algorithm();
    RenderContext& ctx = context ? *context : RenderContext::process();
    const detail::Frame frame{rq, st, ctx.caches()};
    Image img;
    if (algorithm == "pt")
        img = rq.variant.method() == "kraus" ? detail::renderKraus(frame) : detail::renderPt(frame);
    else if (algorithm == "vicp")
        img = detail::renderVicp(frame);
    else if (algorithm == "slicing")
        img = detail::renderSlicing(frame);
    else
        throw InputError(fmt::format("algorithm '{}' is not implemented yet", algorithm));
    if (statsOut) *statsOut = st;
    return img;
}

void detail::requireFragmentPrograms(const pipeline::Profile& profile, const char* name) {
    if (!profile.fp.available)
        throw InputError(
            fmt::format("{} needs ARB_fragment_program, which profile '{}' does not expose "
                        "(fp.available=false): use profile nv3x (or nv40, exact)",
                        name, profile.name));
}

}  // namespace tetrast::tetra
