// The render driver (design.md §2): validation common to every algorithm, then the
// algorithm's entry point (tetra/render_detail.h). The shared prepare + sort step lives here
// too, so every algorithm culls and orders cells the same way and counts the same skips.
#include "tetra/render.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>

#include "core/error.h"
#include "core/parallel.h"
#include "sort/sorter.h"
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
            {"tets_drawn", tetsDrawn},
            {"tets_culled", tetsCulled},
            {"tets_behind_eye", tetsBehindEye},
            {"class1", class1},
            {"class2", class2},
            {"sort", sortMethod},
            {"cells_in_cycles", cellsInCycles},
            {"triangles", draw.triangles},
            {"fragments", draw.fragments},
            {"tiles_touched", draw.tilesTouched},
            {"tets_per_second", tetsPerSecond()}};
}

namespace detail {

PreparedCells prepareCells(const RenderRequest& rq, bool orderIndependent, RenderStats& st) {
    const TetMesh& mesh = *rq.mesh;
    const Variant& var = rq.variant;
    // ---- prepare: cull cells the TF makes invisible ------------------------------------
    auto t0 = Clock::now();
    const auto s = mesh.scalar();
    const size_t nt = mesh.tetCount();
    std::vector<uint8_t> visible(nt, 1);
    const bool cull = var.get("cull") == "on";
    if (cull) {
        parallelFor(nt, 4096, [&](size_t b, size_t e) {
            for (size_t t = b; t < e; ++t) {
                const Tet& v = mesh.tets[t];
                double lo = s[v[0]], hi = s[v[0]];
                for (int k = 1; k < 4; ++k) {
                    lo = std::min(lo, s[v[static_cast<size_t>(k)]]);
                    hi = std::max(hi, s[v[static_cast<size_t>(k)]]);
                }
                visible[t] = rq.tf.invisibleOver(lo, hi) ? 0 : 1;
            }
        });
    }
    st.prepareSeconds = since(t0);

    // ---- sort (order-dependent models only) --------------------------------------------
    t0 = Clock::now();
    std::vector<uint32_t> order;
    std::string sortName = var.get("sort");
    if (sortName == "auto")
        sortName = orderIndependent ? "none" : (rq.topo->convex ? "mpvo" : "mpvonc");
    if (sortName == "none") {
        order.resize(nt);
        for (uint32_t t = 0; t < nt; ++t) order[t] = t;
    } else {
        auto sorter = sort::makeSorter(sort::parseMethod(sortName), mesh, *rq.topo);
        sorter->sort(rq.camera, order);
        st.cellsInCycles = sorter->stats().tetsInCycles;
    }
    st.sortMethod = sortName;
    std::vector<uint32_t> drawList;
    drawList.reserve(nt);
    for (uint32_t t : order) {
        if (visible[t])
            drawList.push_back(t);
        else
            ++st.tetsCulled;
    }
    st.sortSeconds = since(t0);

    PreparedCells pc;
    pc.drawList = std::move(drawList);
    double sMin = s[0], sMax = s[0], lMax = 0.0;
    for (double v : s) {
        sMin = std::min(sMin, v);
        sMax = std::max(sMax, v);
    }
    if (!(sMax > sMin)) sMax = sMin + std::max(1e-6, std::abs(sMin) * 1e-6);
    for (uint32_t t : pc.drawList) {
        const Tet& v = mesh.tets[t];
        for (int a = 0; a < 4; ++a)
            for (int b = a + 1; b < 4; ++b)
                lMax = std::max(lMax, glm::length(mesh.position(v[static_cast<size_t>(a)]) -
                                                  mesh.position(v[static_cast<size_t>(b)])));
    }
    if (!(lMax > 0.0)) lMax = 1.0;
    pc.sMin = sMin;
    pc.sMax = sMax;
    pc.lMax = lMax;
    return pc;
}

}  // namespace detail

Image render(const RenderRequest& rq, RenderStats* statsOut) {
    RenderStats st;
    TETRAST_CHECK(rq.mesh && rq.topo);
    rq.camera.validate();
    if (!rq.mesh->hasScalar()) throw InputError("the mesh has no scalar field to render");
    const std::string& algorithm = rq.variant.algorithm();
    Image img;
    if (algorithm == "pt")
        img =
            rq.variant.method() == "kraus" ? detail::renderKraus(rq, st) : detail::renderPt(rq, st);
    else if (algorithm == "vicp")
        img = detail::renderVicp(rq, st);
    else
        throw InputError(fmt::format("algorithm '{}' is not implemented yet", algorithm));
    if (statsOut) *statsOut = st;
    return img;
}

}  // namespace tetrast::tetra
