// The fixed-function stages of the emulated device, expressed through the stage interfaces
// of pipeline/stages.h so the draw loop treats them like programs:
//  * vertex: o[HPOS] = MVP · v[OPOS] (GL 1.5 §2.10; binary32 or binary64 per ff.transform,
//    round to nearest, row dot products summed left to right, no FMA); COL0, COL1, FOGC,
//    TEX0..7 passed through from v[COL0], v[COL1], v[FOGC], v[TEX0..7] (texture matrices
//    are identity; lighting and texgen are not emulated).
//  * fragment: texture environment per enabled unit in unit order (GL 1.5 §3.8.13,
//    Table 3.22: REPLACE, MODULATE, DECAL, ADD for ALPHA / LUMINANCE / LUMINANCE_ALPHA /
//    INTENSITY / RGBA base formats), starting from the primary colour; arithmetic in the
//    interpolator precision (binary32 or binary64), ADD clamped to [0, 1]. Undefined table
//    entries (DECAL on a non-RGBA base) and HILO textures are rejected as unsupported.
#pragma once

#include <array>
#include <cstdint>
#include <glm/mat4x4.hpp>

#include "core/enum_names.h"
#include "pipeline/profile.h"
#include "pipeline/stages.h"

namespace tetrast::pipeline {

enum class TexEnvMode : uint8_t { Modulate, Replace, Decal, Add };
inline constexpr auto kTexEnvModeNames =
    enumNames<TexEnvMode>({"MODULATE", "REPLACE", "DECAL", "ADD"});
inline const char* toString(TexEnvMode m) { return kTexEnvModeNames.name(m); }

class FixedFunctionVertexStage final : public VertexStage {
  public:
    // mvp: column-major (glm) clip-from-object matrix.
    FixedFunctionVertexStage(const glm::dmat4& mvp, Precision precision);
    const char* name() const override { return "fixed-function vertex"; }
    uint16_t outputsWritten() const override;
    void run(const VertexStageInput& in, const VertexStageOutput& out) const override;

  private:
    std::array<std::array<double, 4>, 4> rows_{};  // rows_[r][c], rounded per precision
    Precision precision_;
};

// Per-unit fixed-function fragment configuration (part of the device's fragment key).
struct TexEnvUnit {
    uint8_t enabled = 0;
    TexEnvMode mode = TexEnvMode::Modulate;
    raster::BaseFormat base = raster::BaseFormat::Rgba;
};

// Throws UnsupportedError for undefined (mode, base) pairs.
void validateTexEnv(int unit, const TexEnvUnit& u);

// Applies one texture environment to a quad: Cf (in/out) with texel Ct (expanded for the
// combiner consumer: ALPHA (0,0,0,A), L (L,L,L,1), LA (L,L,L,A), I (I,I,I,I)).
template <class Real>
void applyTexEnv(TexEnvMode mode, raster::BaseFormat base, const raster::QuadColor<Real>& ct,
                 raster::QuadColor<Real>& cf) noexcept;

class FixedFunctionFragmentStage final : public FragmentStage {
  public:
    explicit FixedFunctionFragmentStage(const std::array<TexEnvUnit, kMaxTextureUnits>& units);
    const char* name() const override { return "fixed-function fragment"; }
    VaryingSpec inputs() const override;
    void run(std::span<const FragmentQuad<float>> quads, const TextureAccess<float>& tex,
             std::span<FragmentResult<float>> results) const override;
    void run(std::span<const FragmentQuad<double>> quads, const TextureAccess<double>& tex,
             std::span<FragmentResult<double>> results) const override;

    template <class Real>
    void runT(std::span<const FragmentQuad<Real>> quads, const TextureAccess<Real>& tex,
              std::span<FragmentResult<Real>> results) const noexcept;

  private:
    std::array<TexEnvUnit, kMaxTextureUnits> units_;
};

}  // namespace tetrast::pipeline
