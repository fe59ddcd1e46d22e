// The vertex program of Weiler, Kraus & Ertl 2002 (tetra/programs/vicp_gf3.vp) and the
// program parameters a draw binds (papers.md §1, §4.2–4.3). The data it reads is
// tetra/vicp_data.h; the texture-shader stages it feeds are pipeline::weilerFigure8Setup with
// stages 1 and 2 producing s_f and s_b (the order of our tables' axes: front, back, length).
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/optical_model.h"
#include "pipeline/vertex_program.h"
#include "tetra/vicp_data.h"

namespace tetrast::tetra {

struct VicpProgramParams {
    glm::dmat4 mvp{1.0};               // clip from object (column-major glm)
    glm::dvec3 viewDir{0, 0, -1};      // unit view direction in object space (orthographic)
    double sAlpha = 1.0, sBeta = 0.0;  // table coordinate of a scalar: s·sAlpha + sBeta
    double lKappa = 1.0, lBeta = 0.0;  // table coordinate of a length: l·lKappa + lBeta
    double emissionScale = 0.0;        // COL0.rgb = (q·emissionScale + colorOffset)·cue
    double colorOffset = 1.0;
    // Intensity depth cueing (their §5.1), per vertex: cue = DepthCue::factor of the eye
    // depth dot(viewDir, p − eye) (orthographic). Absent: cue = 1.
    std::optional<DepthCue> depthCue;
    glm::dvec3 eye{0.0};
    double colorScale = 1.0;  // k: COL0.rgb ·= k (the isosurface shade is sent halved)
    // Flat shading of isosurfaces (§5.2): shade = colorOffset + Σ diffuse·max(0, n·L) with n
    // the normalised gradient turned towards the viewer. Needs vicpVertexProgram(lights.size()).
    std::vector<DirectionalLight> lights;
    double big = 4.0;     // entering / unbounded ray parameters become big·q (> 1 after /q)
    bool edgeFix = true;  // §4.3
};

// The parameter registers c[] and matrices the program reads for `data`'s layout: the short
// layout's decode scales are folded into the scalar/gradient coefficients. MVP is tracked
// (TrackMatrixNV(0, MVP)) from the matrix state (modelview = identity, projection = mvp).
void vicpProgramState(const VicpVertexData& data, const VicpProgramParams& p,
                      pipeline::VpParameterState& params, pipeline::VpMatrixState& matrices);

inline constexpr int kVicpMaxLights = 16;  // 62 + 7 + 3·16 = 117 ≤ 128 instructions

// vicp_gf3.vp, with `lights` directional lights (0: the text as it is; n > 0: the normal and
// three instructions per light inserted at its `# @lights` line), assembled once per count.
// More than kVicpMaxLights: InputError.
const pipeline::VertexProgram& vicpVertexProgram(int lights = 0);
// The program text vicpVertexProgram(lights) assembles.
std::string vicpProgramSource(int lights);

// InputError unless the camera is orthographic: the per-vertex ray parameters of the GeForce3
// form are linear over a face only under orthographic projection (their §4).
void requireOrthographic(const Camera& camera, const char* what);

}  // namespace tetrast::tetra
