// The GeForce3 fragment path (docs/pipeline.md §7–§8): NV_texture_shader stages
// feeding NV_register_combiners, as one FragmentStage the Device runs
// (Device::setFragmentStage). This is the glue only — texture_shader.h and combiners.h hold
// the two units and their arithmetic.
//
// Per quad:
//  1. TEXTUREi registers. With a texture-shader setup (GL_TEXTURE_SHADER_NV enabled) they are
//     the texture-unit results of TextureShaderProgram::run, and its kill mask / replaced depth
//     apply. Without one (conventional texturing, texture shaders disabled) unit i, when the
//     combiners read TEXTUREi and a texture is bound, is sampled at (s/q, t/q, r/q) of its
//     interpolated coordinates; an unbound unit reads (0, 0, 0, 1) — TextureAccess's
//     incomplete-texture rule. The texture environment (TexEnv) is bypassed, as it is when
//     register combiners are enabled.
//  2. PRIMARY / SECONDARY = the interpolated COL0 / COL1 (the Device quantises them to
//     raster.color_bits first), FOG = (fog colour, fog factor). The Device has no fog unit:
//     the factor is the constant `fogFactor` (1 = no fog, which makes the GL default final
//     combiner return the colour sum unchanged) and the colour `fogColor`.
//  3. Every register value enters the combiner format through CombinerProgram::load
//     (quantisation per combiner.bits / combiner.round, or clamping in float arithmetic), the
//     combiners run, and the final combiner's output is the fragment colour.
// Only the registers the combiners read are produced (CombinerProgram::readMask), so a setup
// that ignores a texture unit never samples it — unless a texture shader stage needs it.
#pragma once

#include <array>
#include <optional>

#include "pipeline/combiners.h"
#include "pipeline/profile.h"
#include "pipeline/stages.h"
#include "pipeline/texture_shader.h"

namespace tetrast::pipeline {

struct NvFragmentSetup {
    std::optional<TextureShaderSetup> textureShader;  // nullopt: texture shaders disabled
    CombinerSetup combiners;
    std::array<double, 3> fogColor{0, 0, 0};
    double fogFactor = 1.0;
};

class NvFragmentStage final : public FragmentStage {
  public:
    // Compiles both units against the profile (their InputError / UnsupportedError).
    NvFragmentStage(const NvFragmentSetup& setup, const Profile& profile);

    const char* name() const override { return "nv:texture_shader+register_combiners"; }
    VaryingSpec inputs() const override { return inputs_; }
    bool writesDepth() const override { return writesDepth_; }
    void run(std::span<const FragmentQuad<float>> quads, const TextureAccess<float>& tex,
             std::span<FragmentResult<float>> results) const override;
    void run(std::span<const FragmentQuad<double>> quads, const TextureAccess<double>& tex,
             std::span<FragmentResult<double>> results) const override;

    // Fused combiner forms, recognised from the setup at construction (a normalised key: only
    // what the result depends on is compared): one general stage writing TEXTURE0·ONE
    // (pass-through) or TEXTURE0·PRIMARY (modulate) to SPARE0.rgb and TEXTURE0.a·ONE to
    // SPARE0.a, the final combiner outputting SPARE0 (D and G; A, B, C zero), fixed arithmetic
    // — the pt/preint and pt/stein setups. They evaluate the register codes directly
    // (round(k_t·k_p/S) per combiner.round) instead of running the combiner program; the
    // texture-shader stages run as usual. Bit-identical to the program
    // (tests/pipeline/nv_fragment_test.cpp compares both on random setups and quads).
    enum class Fused : uint8_t { None, Texture0, Texture0TimesPrimary };
    Fused fused() const { return fused_; }
    // Testing: false runs the combiner program even for a fused form.
    void setFastPaths(bool on) { fastPaths_ = on; }

    const CombinerProgram& combiners() const { return rc_; }
    const std::optional<TextureShaderProgram>& textureShader() const { return ts_; }

  private:
    template <class Real>
    void runT(std::span<const FragmentQuad<Real>> quads, const TextureAccess<Real>& tex,
              std::span<FragmentResult<Real>> results) const;

    NvFragmentSetup setup_;
    std::optional<TextureShaderProgram> ts_;
    CombinerProgram rc_;
    VaryingSpec inputs_{};
    bool writesDepth_ = false;
    uint8_t texNeeded_ = 0;  // bit u: TEXTUREu is read by the combiners
    Fused fused_ = Fused::None;
    bool fastPaths_ = true;
};

}  // namespace tetrast::pipeline
