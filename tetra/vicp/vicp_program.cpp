#include "tetra/vicp/vicp_program.h"

#include <fmt/format.h>

#include <glm/geometric.hpp>
#include <memory>

#include "core/error.h"
#include "tetra/programs.h"

namespace tetrast::tetra {

void vicpProgramState(const VicpVertexData& data, const VicpProgramParams& p,
                      pipeline::VpParameterState& params, pipeline::VpMatrixState& matrices) {
    using pipeline::VpMat4;
    VpMat4 m{};
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) m[size_t(r)][size_t(c)] = p.mvp[c][r];
    matrices.modelview = pipeline::identityMat4();
    matrices.projection = m;
    params.trackMatrix(0, pipeline::VpMatrix::Mvp);
    params.updateTracked(matrices);
    params.set(4, {p.viewDir.x, p.viewDir.y, p.viewDir.z, 0.0});
    params.set(5, {0.0, 1.0, p.big, 0.0});
    // Scalar code c decodes to s = scalarOffset + c·scalarScale (float layout: 0 + s·1).
    const double sA = p.sAlpha * data.scalarScale;
    const double sB = p.sBeta + p.sAlpha * data.scalarOffset;
    const double gA = p.sAlpha * data.gradientScale;
    params.set(6, {sA, sB, gA, 0.0});
    params.set(7, {data.normalScale, data.edgeScale, 0.0, 0.0});
    params.set(8, {p.lKappa, p.lBeta, p.emissionScale, p.colorOffset});
    params.set(9, {p.edgeFix ? 1.0 : 0.0, 0.0, 0.0, 0.0});
    if (p.depthCue) {
        const DepthCue& c = *p.depthCue;
        const double span = c.farDepth - c.nearDepth;
        const double inv = span != 0.0 ? 1.0 / span : 0.0;
        const glm::dvec3 d = p.viewDir * inv;
        params.set(10, {d.x, d.y, d.z, -(glm::dot(p.viewDir, p.eye) + c.nearDepth) * inv});
        params.set(11, {p.colorScale * (c.farFactor - 1.0), p.colorScale, 0.0, 0.0});
    } else {
        params.set(10, {0, 0, 0, 0});
        params.set(11, {0, p.colorScale, 0, 0});
    }
    params.set(12, {-2.0, 1.0, 0.0, 0.0});
    if (p.lights.size() > size_t(kVicpMaxLights))
        throw InputError(fmt::format("vicp: {} lights, at most {} fit the 128-instruction program",
                                     p.lights.size(), kVicpMaxLights));
    for (size_t i = 0; i < p.lights.size(); ++i) {
        const double len = glm::length(p.lights[i].direction);
        const glm::dvec3 L = len > 0.0 ? p.lights[i].direction / len : glm::dvec3(0.0);
        params.set(24 + 2 * int(i), {L.x, L.y, L.z, 0.0});
        params.set(25 + 2 * int(i), {p.lights[i].diffuse, 0.0, 0.0, 0.0});
    }
    if (p.perspective)
        params.set(13, {p.eye.x, p.eye.y, p.eye.z, 1.0});
    else
        params.set(13, {-p.viewDir.x, -p.viewDir.y, -p.viewDir.z, 0.0});
    params.set(14, {-kVicpRatioClamp, kVicpRatioClamp, 0.0, 0.0});
    params.set(18, {1, 0, 0, 0});
    params.set(19, {0, 1, 0, 0});
    params.set(20, {0, 0, 1, 0});
    params.set(21, {0, 0, 1, 0});
    params.set(22, {1, 0, 0, 0});
    params.set(23, {0, 1, 0, 0});
}

namespace {
const char* vertexProgramName(VicpForm form) {
    return form == VicpForm::Gf3 ? "vicp_gf3.vp" : "vicp_fragment.vp";
}
}  // namespace

std::string vicpProgramSource(int lights, VicpForm form) {
    if (lights < 0 || lights > kVicpMaxLights)
        throw InputError(fmt::format("vicp: {} lights, at most {} fit the 128-instruction program",
                                     lights, kVicpMaxLights));
    std::string text(programText(vertexProgramName(form)));
    if (lights == 0) return text;
    std::string block =
        "DP3 R7.z, v[COL0], v[COL0];\n"
        "RSQ R7.z, R7.z;\n"
        "MUL R6.xyz, v[COL0], R7.z;\n"  // n = g / |g| (g = 0 gives 0: 0·Inf = 0)
        "DP3 R7.w, R6, c[4];\n"
        "SLT R7.w, c[5].x, R7.w;\n"            // 1 when n·d > 0 (n faces away)
        "MAD R7.w, R7.w, c[12].x, c[12].y;\n"  // ±1
        "MUL R6.xyz, R6, R7.w;\n";
    for (int i = 0; i < lights; ++i)
        block += fmt::format(
            "DP3 R11.y, R6, c[{0}];\nMAX R11.y, R11.y, c[5].x;\nMAD R10.xyz, R11.y, c[{1}].x, "
            "R10;\n",
            24 + 2 * i, 25 + 2 * i);
    // the marker line (not a mention of it in a comment)
    const size_t at = text.find("\n# @lights");
    TETRAST_CHECK(at != std::string::npos);
    return text.insert(at + 1, block);
}

pipeline::VertexProgram assembleVicpVertexProgram(int lights, VicpForm form) {
    return pipeline::VertexProgram::assemble(vicpProgramSource(lights, form),
                                             vertexProgramName(form));
}

std::shared_ptr<const pipeline::VertexProgram> vicpVertexProgram(VicpProgramCache& cache,
                                                                 int lights, VicpForm form) {
    return cache.getOrBuild({lights, form},
                            [&] { return assembleVicpVertexProgram(lights, form); });
}

std::string vicpFragmentProgramSource(bool perspective, std::string_view model) {
    const bool known = model == "emission" || model == "absorption" || model == "mip" ||
                       model == "emission_absorption" || model == "isosurface" ||
                       model == "thickness";
    if (!known) throw InputError(fmt::format("vicp/fragment: no program for model '{}'", model));
    const char* table = model == "thickness"                                      ? "none"
                        : model == "absorption" || model == "emission_absorption" ? "3d"
                                                                                  : "2d";
    return selectProgramText(programText("vicp_fragment.fp"), "vicp_fragment.fp",
                             {{"proj", perspective ? "perspective" : "orthographic"},
                              {"model", std::string(model)},
                              {"table", table}});
}

void requireOrthographic(const Camera& camera, const char* what) {
    if (camera.projection != Projection::Orthographic)
        throw InputError(fmt::format(
            "{} is orthographic only (Weiler et al. 2002 §4: the ray parameters are computed per "
            "vertex and interpolated, which is exact only for parallel rays); use an orthographic "
            "camera or the per-fragment form vicp/fragment",
            what));
}

}  // namespace tetrast::tetra
