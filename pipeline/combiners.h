// NV_register_combiners / NV_register_combiners2 (docs/pipeline.md §8): general combiner
// stages with RGB and alpha portions, the final combiner, and their arithmetic in the 9-bit
// signed combiner format (§7.5) or in binary64 (`combiner.arith = float`).
//
// The C++ API mirrors the GL entry points: a CombinerSetup holds what glCombinerParameter*NV,
// glCombinerInputNV, glCombinerOutputNV, glFinalCombinerInputNV and
// glCombinerStageParameterfvNV set (field names follow the spec). CombinerProgram::compile
// validates it (every INVALID_ENUM / INVALID_OPERATION of the spec is an InputError naming the
// stage, portion and variable) and pre-decodes it into an op list with constant-folded inputs;
// run() evaluates the 4 lanes of a quad. runGeneric() is the specification routine (a direct,
// per-lane reading of the setup) which run() must equal bit for bit.
//
// Arithmetic (combiner.arith = fixed, all hardware profiles; [R] of §7.5):
//  * A register holds k/S, S = 2^(bits−1) − 1, k ∈ [−S−1, S] (bits = combiner.bits, 9: k/255,
//    k ∈ [−256, 255]). Values enter through quantize()/load(): clamp to [−(S+1)/S, 1], then the
//    nearest grid value (or floor, see combiner.round).
//  * Input mappings, products, dot products, SUM/MUX, bias and scale are computed exactly
//    (integers in units of 1/(4S²); HALF_BIAS values (k − S/2)/S stay exact), then
//    clamp((x + bias)·scale, −1, 1) and ONE rounding onto the grid on the register write
//    (combiner.round = write_nearest: half up, write_truncate: floor). product_nearest /
//    product_truncate additionally round every product and dot product onto the grid before
//    the sum (a narrower multiplier; freedom of §7.5 [F]).
//  * Final combiner: E·F, SPARE0+SECONDARY, A·B + (1−A)·C + D exactly, min(·, 1), then the
//    rgb result rounds onto k/S (8-bit k/255 for 9 bits) with the same rule; alpha = G.
// combiner.arith = float (`exact` profile): the same formulas in binary64 with the clamps of the
// spec only (register values in [−1, 1], no grid); −0 results are written as +0.
//
// Registers are read in parallel: a stage's inputs (both portions, and MUX's SPARE0 alpha) are
// the values on entry to the stage. At the start of run() SPARE0 = (0, 0, 0, TEXTURE0.alpha)
// and SPARE1 = 0 (the spec leaves their other components undefined); ZERO and the constant
// colours come from the setup, whatever the caller stored in those slots.
//
// run() is const, thread safe and does not allocate.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/enum_names.h"
#include "pipeline/knobs.h"
#include "raster/texture.h"

namespace tetrast::pipeline {

struct Profile;

inline constexpr int kMaxGeneralCombiners = 8;  // COMBINER0..7 of NV_register_combiners2
inline constexpr int kCombinerTextureUnits = 4;

// Register names (GL_ZERO, CONSTANT_COLOR0_NV, ..., TEXTURE3_ARB). The first kCombRegs are the
// register file of CombinerQuadRegs; EfProduct and Spare0PlusSecondary are final-combiner
// pseudo-inputs (E_TIMES_F_NV, SPARE0_PLUS_SECONDARY_COLOR_NV), Discard is an output only.
enum class CombReg : uint8_t {
    Zero,
    Constant0,
    Constant1,
    Fog,
    Primary,
    Secondary,
    Spare0,
    Spare1,
    Texture0,
    Texture1,
    Texture2,
    Texture3,
    EfProduct,
    Spare0PlusSecondary,
    Discard,
};
inline constexpr int kCombRegs = 12;
inline constexpr CombReg combTexture(int unit) {
    return static_cast<CombReg>(static_cast<int>(CombReg::Texture0) + unit);
}
inline constexpr auto kCombRegNames =
    enumNames<CombReg>({"ZERO", "CONSTANT_COLOR0", "CONSTANT_COLOR1", "FOG", "PRIMARY_COLOR",
                        "SECONDARY_COLOR", "SPARE0", "SPARE1", "TEXTURE0", "TEXTURE1", "TEXTURE2",
                        "TEXTURE3", "E_TIMES_F", "SPARE0_PLUS_SECONDARY_COLOR", "DISCARD"});
// GL spelling without the suffix: "SPARE0", "TEXTURE1", ...
inline const char* toString(CombReg r) { return kCombRegNames.name(r); }
// nvparse `!!RC1.0` spelling (fog, col0, tex1, ...; `one` is a pseudo-register of the parser).
inline constexpr auto kCombRegNvparseNames =
    enumNames<CombReg>({"zero", "const0", "const1", "fog", "col0", "col1", "spare0", "spare1",
                        "tex0", "tex1", "tex2", "tex3", "final_product", "color_sum", "discard"});

enum class CombMapping : uint8_t {
    UnsignedIdentity,
    UnsignedInvert,
    ExpandNormal,
    ExpandNegate,
    HalfBiasNormal,
    HalfBiasNegate,
    SignedIdentity,
    SignedNegate,
};
inline constexpr int kCombMappings = 8;
inline constexpr auto kCombMappingNames = enumNames<CombMapping>(
    {"UNSIGNED_IDENTITY", "UNSIGNED_INVERT", "EXPAND_NORMAL", "EXPAND_NEGATE", "HALF_BIAS_NORMAL",
     "HALF_BIAS_NEGATE", "SIGNED_IDENTITY", "SIGNED_NEGATE"});
inline const char* toString(CombMapping m) { return kCombMappingNames.name(m); }

enum class CombUsage : uint8_t { Rgb, Alpha, Blue };  // COMPONENT_USAGE: RGB, ALPHA, BLUE
enum class CombScale : uint8_t { One, Two, Four, Half };
enum class CombBias : uint8_t { None, MinusHalf };  // NONE, BIAS_BY_NEGATIVE_ONE_HALF_NV
inline constexpr auto kCombUsageNames = enumNames<CombUsage>({"RGB", "ALPHA", "BLUE"});
inline const char* toString(CombUsage u) { return kCombUsageNames.name(u); }

struct CombInput {
    CombReg reg = CombReg::Zero;
    CombMapping mapping = CombMapping::UnsignedIdentity;
    CombUsage usage = CombUsage::Rgb;
};

// One portion (RGB or alpha) of a general combiner: glCombinerInputNV for A..D and
// glCombinerOutputNV.
struct CombPortion {
    CombInput a, b, c, d;
    CombReg abOutput = CombReg::Discard;
    CombReg cdOutput = CombReg::Discard;
    CombReg sumOutput = CombReg::Discard;
    bool abDot = false;  // AB = A∘B (RGB portion only), else A·B
    bool cdDot = false;
    bool mux = false;  // sum output = SPARE0.alpha < ½ ? AB : CD, else AB + CD
    CombScale scale = CombScale::One;
    CombBias bias = CombBias::None;
};

struct GeneralCombiner {
    CombPortion rgb, alpha;
    // NV_register_combiners2 per-stage constants (used when perStageConstants), clamped to [0,1].
    std::array<double, 4> constant0{0, 0, 0, 0};
    std::array<double, 4> constant1{0, 0, 0, 0};
};

// glFinalCombinerInputNV: A..F (rgb), G (alpha).
struct FinalCombiner {
    CombInput a, b, c, d, e, f, g;
};

struct CombinerSetup {
    int numGeneral = 1;  // NUM_GENERAL_COMBINERS_NV
    std::array<GeneralCombiner, kMaxGeneralCombiners> general{};
    FinalCombiner final{};
    bool colorSumClamp = false;                   // COLOR_SUM_CLAMP_NV
    bool perStageConstants = false;               // PER_STAGE_CONSTANTS_NV (combiners2)
    std::array<double, 4> constant0{0, 0, 0, 0};  // CONSTANT_COLOR0_NV, clamped to [0,1]
    std::array<double, 4> constant1{0, 0, 0, 0};

    // The GL initial state (§7.2): every general stage computes PRIMARY·1 into SPARE0 (RGB
    // and alpha; sum output SPARE0), the final combiner is the fog + colour sum:
    // A = FOG.alpha, B = SPARE0_PLUS_SECONDARY, C = FOG.rgb, D = E = F = ZERO, G = SPARE0.alpha.
    CombinerSetup();
};

// Register file of one quad: v[reg][component r,g,b,a][lane]. Values are real numbers; in
// fixed arithmetic they must be on the combiner grid (store them with load()). run() reads the
// registers of readMask() | writeMask() and TEXTURE0's alpha: those must hold initialised
// values (value-initialise the struct once, `CombinerQuadRegs<Real> regs{};`, and load() what
// readMask() asks for); only the final colour is guaranteed not to depend on unread registers.
template <class Real>
struct CombinerQuadRegs {
    Real v[kCombRegs][4][4];
};

// Per-register written mask.
using CombRegMask = uint16_t;
inline constexpr CombRegMask combBit(CombReg r) {
    return static_cast<CombRegMask>(1u << static_cast<int>(r));
}

class CombinerProgram {
  public:
    // Validates `setup` against the spec and the knobs (NUM_GENERAL_COMBINERS ≤ combiner.stages)
    // and pre-decodes it. Throws InputError naming the faulty setting.
    static CombinerProgram compile(const CombinerSetup& setup, const CombinerKnobs& knobs);
    static CombinerProgram compile(const CombinerSetup& setup, const Profile& profile);

    // Runs the general stages and the final combiner on the 4 lanes. regs: inputs in, every
    // written register updated; out: the final colour (rgb ∈ [0,1], alpha = G).
    template <class Real>
    void run(CombinerQuadRegs<Real>& regs, raster::QuadColor<Real>& out) const noexcept;
    // The specification routine (scalar, interprets the setup); run() equals it bit for bit.
    template <class Real>
    void runGeneric(CombinerQuadRegs<Real>& regs, raster::QuadColor<Real>& out) const noexcept;

    // The value a register holds after loading the real value x (colour from the interpolator
    // in [0,1], texel from the texture shader: unsigned [0,1] or signed [−1,1]):
    //  fixed: x clamped to [−(S+1)/S, 1], then k = round(x·S) (write_* / product_* nearest:
    //         half up; truncate: floor, except that a value within 1/256 LSB of a grid point
    //         takes that point, so decoded binary32 grid values load back to themselves);
    //         returns k/S in binary64. NaN → 0.
    //  float: x clamped to [−1, 1]; NaN → 0.
    double quantize(double x) const noexcept;
    // The raw code k of quantize(x) (fixed arithmetic; float arithmetic returns 0).
    int32_t encode(double x) const noexcept;
    // k of a register value already on the grid (nearest; for reports).
    int32_t rawOf(double v) const noexcept;
    // Loads a quad of values into register r (quantize() per component).
    template <class Real>
    void load(CombinerQuadRegs<Real>& regs, CombReg r,
              const raster::QuadColor<Real>& c) const noexcept;

    // Registers run() reads (bit combBit(r)): the glue skips texture units and colours that are
    // not needed. Texture0 is included when SPARE0's alpha is read before it is written.
    CombRegMask readMask() const { return readMask_; }
    bool readsRegister(CombReg r) const { return (readMask_ & combBit(r)) != 0; }
    // Registers some general stage writes (their values in regs change in run()).
    CombRegMask writeMask() const { return writeMask_; }

    const CombinerSetup& setup() const { return setup_; }
    const CombinerKnobs& knobs() const { return knobs_; }
    bool fixedPoint() const { return knobs_.arith == CombArith::Fixed; }
    int gridScale() const { return scale_; }  // S = 2^(bits−1) − 1 (255 for 9 bits)

    // Compiled form (public so the implementation's free functions can read it).
    struct OpInput {
        int8_t reg = -1;       // register index, −1: constant (value in konst)
        uint8_t comp[3]{};     // component read for output channel 0..2 (alpha portion: [0])
        uint8_t isSigned = 0;  // mapping reads e (else max(0, e))
        int32_t mulFixed = 0, addFixed = 0;  // fixed: mapped = mul·x + add, units 1/(2S)
        double mulFloat = 0, addFloat = 0;   // float: mapped = mul·x + add
        int64_t konstFixed[3]{};             // constant-folded mapped value per channel
        double konstFloat[3]{};
    };
    struct OpPortion {
        bool active = false;  // some output is not DISCARD
        bool needAb = false, needCd = false;
        bool abZero = false, cdZero = false;  // a factor is the constant 0
        bool abDot = false, cdDot = false, mux = false;
        int8_t abOut = -1, cdOut = -1, sumOut = -1;
        OpInput in[4];
        int scaleMul = 1;  // 1, 2, 4 (scale ½: 1 with halfScale)
        bool halfScale = false;
        bool biasHalf = false;
    };
    struct OpStage {
        OpPortion rgb, alpha;
    };

  private:
    CombinerSetup setup_;
    CombinerKnobs knobs_;
    int scale_ = 255;
    CombRegMask readMask_ = 0, writeMask_ = 0;
    std::vector<OpStage> stages_;
};

// Parses an nvparse `!!RC1.0` register-combiner script (pipeline/front/rc_parser.cpp; grammar of
// NVIDIA SDK nvparse rc1.0): optional global `const0 = (r, g, b, a);` / `const1`, up to 8 general
// combiners `{ [const0 = ...;] rgb { spare0 = expand(tex0) . col0; ... [scale_by_two();] }
// alpha { ... } }` with `reg = a * b;`, `reg = a . b;`, `reg = a;`, `reg = mux();`,
// `reg = sum();`, then the final combiner `final_product = e * f;`, `clamp_color_sum();`,
// `out.rgb = lerp(a, b, c) + d;` (or `a * b + d`, `a + b`, `a`, ...) and `out.a = g;`.
// Stage-local constants turn on PER_STAGE_CONSTANTS (stages without one use the global
// value, as nvparse does). `//`, `/* */` and `#` comments. Errors are ProgramError
// (an InputError: "FILE:LINE: column C: message (at 'TOKEN')").
CombinerSetup parseRegisterCombiners(std::string_view source, const std::string& fileName);

}  // namespace tetrast::pipeline
