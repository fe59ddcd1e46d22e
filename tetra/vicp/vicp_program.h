// The vertex program of Weiler, Kraus & Ertl 2002 (tetra/programs/vicp_gf3.vp) and the
// program parameters a draw binds (docs/algorithms.md §5.1; their §4.2–4.3). The data it reads is
// tetra/vicp/vicp_data.h; the texture-shader stages it feeds are pipeline::weilerFigure8Setup with
// stages 1 and 2 producing s_f and s_b (the order of our tables' axes: front, back, length).
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "core/optical_model.h"
#include "pipeline/vertex_program.h"
#include "tetra/vicp/vicp_data.h"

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
    // the normalised gradient turned towards the viewer. Needs
    // assembleVicpVertexProgram(lights.size()).
    std::vector<DirectionalLight> lights;
    double big = 4.0;     // entering / unbounded ray parameters become big·q (> 1 after /q)
    bool edgeFix = true;  // §4.3
    // The eye of the per-fragment form (vicp_fragment.vp c[13]): (eye, 1) when perspective,
    // else the point at infinity (-viewDir, 0).
    bool perspective = false;
};

// The two forms of the algorithm: the GeForce3 vertex program (vicp_gf3.vp, orthographic)
// and the vertex half of the per-fragment form (vicp_fragment.vp, their §8).
enum class VicpForm { Gf3, Fragment };

// The ratio clamp R of vicp_fragment.vp (c[14] = (-R, R, 0, 0)).
inline constexpr double kVicpRatioClamp = 1099511627776.0;  // 2^40

// The parameter registers c[] and matrices the program reads for `data`'s layout: the short
// layout's decode scales are folded into the scalar/gradient coefficients. MVP is tracked
// (TrackMatrixNV(0, MVP)) from the matrix state (modelview = identity, projection = mvp).
void vicpProgramState(const VicpVertexData& data, const VicpProgramParams& p,
                      pipeline::VpParameterState& params, pipeline::VpMatrixState& matrices);

inline constexpr int kVicpMaxLights = 16;  // 62 + 7 + 3·16 = 117 ≤ 128 instructions

// vicp_gf3.vp (or vicp_fragment.vp), with `lights` directional lights (0: the text as it is;
// n > 0: the normal and three instructions per light inserted at its `# @lights` line),
// assembled. More than kVicpMaxLights: InputError.
pipeline::VertexProgram assembleVicpVertexProgram(int lights = 0, VicpForm form = VicpForm::Gf3);
// The same, assembled once per (lights, form) and kept in `cache` (tetra::RenderContext's).
using VicpProgramCache = LruCache<std::pair<int, VicpForm>, pipeline::VertexProgram>;
std::shared_ptr<const pipeline::VertexProgram> vicpVertexProgram(VicpProgramCache& cache,
                                                                 int lights, VicpForm form);
// The program text assembleVicpVertexProgram(lights, form) assembles.
std::string vicpProgramSource(int lights, VicpForm form = VicpForm::Gf3);

// vicp_fragment.fp cut to a variant (selectProgramText): `perspective` picks proj, `model` is
// emission | absorption | mip | emission_absorption | isosurface | thickness, and the table
// target follows from it (3D for absorption and emission_absorption, none for thickness, else
// 2D).
std::string vicpFragmentProgramSource(bool perspective, std::string_view model);

// InputError unless the camera is orthographic: the per-vertex ray parameters of the GeForce3
// form are linear over a face only under orthographic projection (their §4).
void requireOrthographic(const Camera& camera, const char* what);

}  // namespace tetrast::tetra
