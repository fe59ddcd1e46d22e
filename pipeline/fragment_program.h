// Programmable fragment stage: decoded ARB_fragment_program 1.0 and a batch interpreter over
// SoA lanes (up to kQuadBatch quads × 4 fragments), attached to the Device as a FragmentStage.
// Sources: OpenGL-Registry extensions/ARB/ARB_fragment_program.txt §3.11, NV_fragment_program
// for the nv3x/nv40 numerics; our docs/pipeline.md §9.
//
// The program reuses the vertex stage's operand model (VpSrc/VpDst/VpParamBinding of
// vertex_program.h, parsed by the shared ARB grammar of front/arb_program_parser.h).
//
// Arithmetic (knobs.h FragmentKnobs; fp.arith, or fp.fastest for programs with
// OPTION ARB_precision_hint_fastest):
//  - registers hold values of the register format (binary32 without denormals, fp24 s1e7m16
//    without denormals, binary16 with denormals, or binary64); attributes, parameters and
//    texel results are rounded (to nearest even) into it when they are loaded;
//  - every instruction computes its result in binary64 from its (format) operands, each
//    internal operation rounded to binary64 (DP4 summed left to right, LRP = a·b + (1−a)·c
//    as written), and rounds the result ONCE into the register format when it is written;
//    MAD and DP3/DP4/DPH follow fp.mad: `separate` (default) rounds every product and every
//    partial sum into the register format too, `fused` rounds each multiply-add a·b + c
//    once (binary64 round-to-odd, then the format: the correctly rounded result), `wide`
//    keeps the binary64 intermediates;
//  - FRC: x − floor(x), and a result that would round to 1.0 gives the largest register
//    value below 1 (fp.frc = below_one; `rounded` keeps the 1.0).  For a single +, −, ×, ÷ the
//    binary64 intermediate is innocuous (53 ≥ 2p+2 for p = 24, 17, 11: Figueroa 1995), so
//    ADD/MUL/RCP equal the correctly rounded operation of the format.  MOV, SWZ, ABS, negation,
//    CMP, MIN/MAX keep bits;
//  - IEEE special values as NV_fragment_program states them (0·Inf = NaN, −0 == +0 in
//    comparisons, LG2(±0) = −Inf, LG2(x<0) = NaN, EX2(−Inf) = +0, POW(0,0) = NaN);
//    RSQ takes |x| (ARB_fp §3.11.5.22): RSQ(±0) = +Inf;
//  - transcendentals are our own routines (pipeline/fp_math.h), binary64 within the
//    accuracy stated there, then rounded into the format;
//  - _SAT clamps the written value to [0, 1] after rounding; NaN saturates to +0;
//  - MIN = a > b ? b : a, MAX = a > b ? a : b (IEEE comparisons, as ARB_vertex_program);
//  - undefined results we define: XPD.w and SCS.z/w leave the destination unchanged; LIT
//    with exponent 0 gives 1 (0^0 = 1, as the vertex stage); unwritten result.color is
//    (0, 0, 0, 1); TXP with q ≤ 0 uses the IEEE quotient.
// Textures: TEX/TXP/TXB sample through the Device's texture units (TextureAccess), texels
// expanded for raster::TexConsumer::FragmentProgram (ALPHA (0,0,0,A), HILO16 (hi, lo, 1, 1)). A
// unit whose bound texture has a different target than the instruction names, or no texture,
// returns (0, 0, 0, 1) (the incomplete-texture rule).  TXB's bias changes λ only; with no
// mipmaps emulated it decides magnification vs minification when the unit's MIN and MAG
// filters differ (bias clamped to ±kFpMaxLodBias).  CUBE targets are unsupported (no cube
// textures are emulated): load error UnsupportedError.
// Outputs: result.color goes to the framebuffer unclamped (the colour write clamps/converts
// per buffer format); result.depth.z is clamped to [0, 1]; KIL sets the kill mask.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "pipeline/knobs.h"
#include "pipeline/stages.h"
#include "pipeline/vertex_program.h"

namespace tetrast::pipeline {

// Fragment attributes: indices 0..10 are the Varying groups (Col0, Col1, Fogc, Tex0..7),
// 11 is fragment.position.
inline constexpr int kFpAttribs = 12;
inline constexpr int kFpAttribPosition = 11;
inline constexpr int kFpOutColor = 0;          // result.color
inline constexpr int kFpOutDepth = 1;          // result.depth
inline constexpr int kFpMaxEnv = 512;          // storage for program.env / program.local
inline constexpr double kFpMaxLodBias = 15.0;  // MAX_TEXTURE_LOD_BIAS [?]

enum class FpOpcode : uint8_t {
    ABS,
    ADD,
    CMP,
    COS,
    DP3,
    DP4,
    DPH,
    DST,
    EX2,
    FLR,
    FRC,
    KIL,
    LG2,
    LIT,
    LRP,
    MAD,
    MAX,
    MIN,
    MOV,
    MUL,
    POW,
    RCP,
    RSQ,
    SCS,
    SGE,
    SIN,
    SLT,
    SUB,
    SWZ,
    TEX,
    TXB,
    TXP,
    XPD,
};
const char* opcodeName(FpOpcode op);
bool isTextureOp(FpOpcode op);  // TEX TXP TXB KIL

using FpTarget = raster::TexTarget;  // 1D, 2D, 3D, RECT

struct FpInstruction {
    FpOpcode op = FpOpcode::MOV;
    uint8_t saturate = 0;
    uint8_t srcCount = 0;
    uint8_t unit = 0;                   // TEX/TXP/TXB: texture image unit
    FpTarget target = FpTarget::Tex2D;  // TEX/TXP/TXB
    VpDst dst;                          // file Temp or Output (KIL: None)
    VpSrc src[3];                       // file Temp, Attrib or Param
};

enum class FpPrecisionHint : uint8_t { None, Fastest, Nicest };
enum class FpFog : uint8_t { None, Exp, Exp2, Linear };

struct DecodedFragmentProgram {
    std::vector<FpInstruction> code;  // fog options are appended as instructions
    std::vector<VpParamBinding> params;
    uint16_t attribsRead = 0;  // bit a: attribute a read
    bool writesColor = false;
    bool writesDepth = false;
    int tempsUsed = 0;  // including the hidden temporaries of a fog option
    FpPrecisionHint hint = FpPrecisionHint::None;
    FpFog fog = FpFog::None;
    // Resource counts as ARB_fragment_program defines them (fog instructions excluded).
    int aluInstructions = 0;
    int texInstructions = 0;
    int indirections = 1;
    std::array<int8_t, kMaxTextureUnits> unitTarget{-1, -1, -1, -1, -1, -1, -1, -1};
    // Arithmetic a FragmentProgramStage binds from its knobs (fp.mad, fp.frc) into its own
    // copy; the assembler leaves the defaults.
    FpMad mad = FpMad::Separate;
    FpFrc frc = FpFrc::BelowOne;
};

// Assembles `!!ARBfp1.0` source.  Throws ProgramError (line, column, token) for every
// load-time rule, with `limits` as the implementation's MAX_PROGRAM_* values, and
// UnsupportedError for CUBE targets.  Defined in front/fp_assembler.cpp.
DecodedFragmentProgram assembleFragmentProgram(std::string_view source,
                                               const std::string& fileName = "<program>",
                                               const FpLimits& limits = {});

// Name of an attribute index ("fragment.color", "fragment.texcoord[3]", ...).
std::string fpAttribName(int attrib);

// A program object with its program.local[] values (ProgramLocalParameter4*ARB).
class FragmentProgram {
  public:
    explicit FragmentProgram(DecodedFragmentProgram decoded);
    static FragmentProgram assemble(std::string_view source,
                                    const std::string& fileName = "<program>",
                                    const FpLimits& limits = {}) {
        return FragmentProgram(assembleFragmentProgram(source, fileName, limits));
    }
    const DecodedFragmentProgram& decoded() const { return *decoded_; }
    void setLocal(int index, const VpVec4& v);  // InputError outside 0..kFpMaxEnv-1
    const std::vector<VpVec4>& locals() const { return locals_; }

  private:
    std::shared_ptr<const DecodedFragmentProgram> decoded_;
    std::vector<VpVec4> locals_;
};

// program.env[] of the fragment-program target (ProgramEnvParameter4*ARB), shared by all
// fragment programs.
class FpEnvironment {
  public:
    FpEnvironment() : env_(kFpMaxEnv, VpVec4{}) {}
    void set(int index, const VpVec4& v);  // InputError outside 0..kFpMaxEnv-1
    const std::vector<VpVec4>& all() const { return env_; }

  private:
    std::vector<VpVec4> env_;
};

struct FpCompiledProgram;  // fragment_program/internal.h: the program decoded for the fast routine

// Everything one fragment-program draw binds: parameters resolved and rounded into the
// register format.  Construction resolves state.* bindings from `matrices` and
// `stateVectors` (UnsupportedError naming a binding the caller did not supply).
// The stage is const and thread safe; run() allocates nothing after a thread's first call.
// run() uses a compiled routine (the program decoded once more into the components each
// instruction really reads and writes) unless `tex.generic` is set (the device's generic
// routine), in which case it runs the generic interpreter; both give identical bits.
class FragmentProgramStage final : public FragmentStage {
  public:
    FragmentProgramStage(const FragmentProgram& program, const FpEnvironment& env,
                         const FragmentKnobs& knobs, const VpMatrixState& matrices = {},
                         const VpStateVectors& stateVectors = {});
    ~FragmentProgramStage() override;
    const char* name() const override { return "ARB_fragment_program"; }
    // Perspective-correct interpolation of every fragment.* varying the program reads
    // (texture coordinates are not divided by q: TXP does that).
    VaryingSpec inputs() const override;
    bool writesDepth() const override { return decoded_->writesDepth; }
    void run(std::span<const FragmentQuad<float>> quads, const TextureAccess<float>& tex,
             std::span<FragmentResult<float>> results) const override;
    void run(std::span<const FragmentQuad<double>> quads, const TextureAccess<double>& tex,
             std::span<FragmentResult<double>> results) const override;
    // ARB_fragment_program has no derivative instructions; only a lookup whose unit can pick
    // minification or magnification (min filter ≠ mag filter) reads the quad's other lanes.
    bool lanesIndependent(const TextureAccess<float>& tex) const override {
        return lanesIndependentT(tex);
    }
    bool lanesIndependent(const TextureAccess<double>& tex) const override {
        return lanesIndependentT(tex);
    }
    void runLanes(const FragmentLanes<float>& in, const TextureAccess<float>& tex,
                  LaneResults<float>& out) const override;
    void runLanes(const FragmentLanes<double>& in, const TextureAccess<double>& tex,
                  LaneResults<double>& out) const override;

    const DecodedFragmentProgram& decoded() const { return *decoded_; }
    FpArith arith() const { return arith_; }
    // Parameter slot values after rounding into the register format.
    const std::vector<double>& paramTable() const { return table_; }  // 4 per slot

  private:
    template <class Real>
    void runT(std::span<const FragmentQuad<Real>> quads, const TextureAccess<Real>& tex,
              std::span<FragmentResult<Real>> results) const;
    template <class Real>
    void runLanesT(const FragmentLanes<Real>& in, const TextureAccess<Real>& tex,
                   LaneResults<Real>& out) const;
    template <class Real>
    bool lanesIndependentT(const TextureAccess<Real>& tex) const {
        for (const FpInstruction& ins : decoded_->code) {
            if (ins.op != FpOpcode::TEX && ins.op != FpOpcode::TXP && ins.op != FpOpcode::TXB)
                continue;
            const auto& u = tex.units[static_cast<size_t>(ins.unit)];
            if (u.texture && u.texture->target() == ins.target &&
                u.params.minLinear != u.params.magLinear)
                return false;
        }
        return true;
    }
    std::shared_ptr<const DecodedFragmentProgram> decoded_;
    FpArith arith_;
    std::vector<double> table_;
    std::shared_ptr<const FpCompiledProgram> compiled_;
};

// One fragment through a program (the CLI's `eval fp` and tests): attributes by index
// (0..10 varyings, 11 position), textures as units.  The four lanes of the quad are the same
// fragment, so derivatives are zero (magnification).
struct FpOneResult {
    std::array<double, 4> color{};
    double depth = 0.0;
    bool killed = false;
};
FpOneResult runFragmentOnce(const FragmentProgramStage& stage,
                            const std::array<VpVec4, kFpAttribs>& attribs,
                            const TextureAccess<double>& tex);
FpOneResult runFragmentOnce(const FragmentProgramStage& stage,
                            const std::array<VpVec4, kFpAttribs>& attribs,
                            const TextureAccess<float>& tex);

}  // namespace tetrast::pipeline
