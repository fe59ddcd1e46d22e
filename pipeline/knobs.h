// Precision knobs of the programmable stages: vertex programs (docs/pipeline.md §2),
// fragment programs (§9) and register combiners (§8).
// The Profile (pipeline/profile.h) embeds these; stage code reads knobs, never profile names.
#pragma once

#include <cstdint>

#include "core/enum_names.h"

namespace tetrast::pipeline {

// Arithmetic of a vertex program's ALU.
enum class VpArith {
    Binary32Rtz,  // IEEE binary32, round toward zero, denormals flushed (NV_vertex_program)
    Binary32Rne,  // IEEE binary32, round to nearest even (ARB_vertex_program default)
    Binary64,     // `exact` profile
};
// RCP/RSQ: correctly rounded in the ALU's rounding mode, or mantissa truncated to 22 bits
// to mimic weaker hardware (the spec allows |err| < 2^-22).
enum class VpRcp { Exact, Approx22 };
// EXP.z / LOG.z / LIT power: accurate, or a deterministic perturbation just under the
// spec's 2^-11 bound (for artifact studies).
enum class VpExpLog { Accurate, SpecWorst };
// Data moves (MOV, SWZ, DST's copied components) in an ALU that flushes denormals: the spec
// treats a denormal input as 0.0 in every instruction (flush), or the move copies the bit
// pattern unchanged (keep).  ALUs that keep denormals (binary64, ARB round-to-nearest) copy.
enum class VpDenormMoves { Flush, Keep };

struct VertexKnobs {
    VpArith nvArith = VpArith::Binary32Rtz;            // vp.nv_arith
    VpArith arbArith = VpArith::Binary32Rne;           // vp.arb_arith
    VpRcp rcp = VpRcp::Exact;                          // vp.rcp = exact | approx22
    VpExpLog explog = VpExpLog::Accurate;              // vp.explog = accurate | spec_worst
    VpDenormMoves denormMoves = VpDenormMoves::Flush;  // vp.denorm_moves = flush | keep
};

// Register combiner arithmetic (pipeline/combiners.h, §7.5).
enum class CombArith : uint8_t {
    Fixed,  // signed fixed point k/S, S = 2^(bits-1) - 1, on every register write
    Float,  // binary64, clamps only as the spec writes them (`exact` profile)
};
// Where and how fixed-point combiner values are rounded onto the grid: on the register write
// only (products and sums exact), or also after every product / dot product; nearest (half
// up) or truncating (floor, two's complement bits dropped).
enum class CombRound : uint8_t { WriteNearest, WriteTruncate, ProductNearest, ProductTruncate };
inline constexpr auto kCombRoundNames = enumNames<CombRound>(
    {"write_nearest", "write_truncate", "product_nearest", "product_truncate"});
inline constexpr bool combRoundTruncates(CombRound r) {
    return r == CombRound::WriteTruncate || r == CombRound::ProductTruncate;
}

struct CombinerKnobs {
    int stages = 8;                             // combiner.stages: MAX_GENERAL_COMBINERS (2..8)
    int bits = 9;                               // combiner.bits: signed width incl. sign (2..16)
    CombRound round = CombRound::WriteNearest;  // combiner.round
    CombArith arith = CombArith::Fixed;         // combiner.arith = fixed | float
};

}  // namespace tetrast::pipeline

namespace tetrast::pipeline {

// Texture shader stages (NV_texture_shader 1–3, docs/pipeline.md §7).
// Arithmetic of the shader coordinate math (dot products, divisions, offsets): the spec says
// only "floating point" [F]; gf3 binary32, exact binary64.
enum class TsArith { Binary32, Binary64 };
// RGB of an ALPHA-format texel in the texture unit RGBA result that reaches the combiners:
// (1,1,1,A) per NV_texture_shader Table 3.E, or (0,0,0,A) as the combiners read an ALPHA
// texture without shaders — the two specs disagree (docs/pipeline.md §7.4).
enum class TsAlphaRgb { One, Zero };

struct TextureShaderKnobs {
    int stages = 4;                         // ts.stages: texture shader stages (GeForce3: 4)
    int version = 2;                        // ts.version: NV_texture_shader level 1, 2 or 3
    TsArith arith = TsArith::Binary32;      // ts.arith
    TsAlphaRgb alphaRgb = TsAlphaRgb::One;  // ts.alpha_rgb
};

// Register format of an ARB fragment program's ALU (docs/pipeline.md §9.1).  Every
// instruction evaluates its result in binary64 and rounds it once, to nearest even, into
// this format when it is written (data moves keep their bits); MAD and the dot products
// round their intermediate products and sums as fp.mad says.
enum class FpArith {
    Binary32,  // IEEE binary32, denormals flushed on load and on every result (NV_fp fp32)
    Fp24,      // s1e7m16, no denormals (an R300-like option; raster/formats.h encodeFp24)
    Binary16,  // IEEE binary16 with denormals, |x| >= 65520 -> Inf (NV_fp fp16)
    Binary64,  // `exact` profile
};

// The knob spelling of a register format (fp.arith): "binary32", "fp24", "binary16", "binary64".
inline constexpr auto kFpArithNames =
    enumNames<FpArith>({"binary32", "fp24", "binary16", "binary64"});
constexpr const char* fpArithName(FpArith a) { return kFpArithNames.name(a); }

// How MAD and the dot products DP3/DP4/DPH combine products and sums (fp.mad); the spec
// writes them as `a * b + c` without saying whether the product is rounded.
enum class FpMad : uint8_t {
    Separate,  // every product and every sum rounded into the register format (the default)
    Fused,     // each multiply-add rounded once (dot products: MUL, then a MAD per term)
    Wide,      // the whole expression evaluated in binary64 and rounded once
};
// FRC's result for inputs whose x − floor(x) rounds to 1.0 (tiny negative x): the spec says
// [0, 1), so the largest register value below 1 (BelowOne), or the rounded 1.0 (Rounded).
enum class FpFrc : uint8_t { BelowOne, Rounded };

// Resource limits of ARB_fragment_program (MAX_PROGRAM_*_ARB).  Defaults are the spec's
// minimums (ARB_fragment_program.txt, Issues section, item 14); a profile may raise them.
struct FpLimits {
    int instructions = 72;  // fp.max_instructions (ALU + texture)
    int alu = 48;           // fp.max_alu
    int tex = 24;           // fp.max_tex (TEX TXP TXB KIL)
    int indirections = 4;   // fp.max_indirections
    int temps = 16;         // fp.max_temps
    int params = 24;        // fp.max_params (allocated parameter slots)
    int attribs = 10;       // fp.max_attribs (distinct fragment.* inputs)
    int env = 24;           // fp.max_env (program.env[0..n-1])
    int local = 24;         // fp.max_local (program.local[0..n-1])
};

struct FragmentKnobs {
    // fp.available: the profile's GPU exposes ARB_fragment_program (false on gf3: NV2x has
    // texture shaders and register combiners only). Read by the algorithms that need it
    // (vicp/fragment refuses to run without it); the emulated stage itself runs on any
    // profile, so programs can still be studied under the gf3 numerics.
    bool available = true;
    FpArith arith = FpArith::Binary32;    // fp.arith
    FpArith fastest = FpArith::Binary32;  // fp.fastest: programs with ARB_precision_hint_fastest
    FpLimits limits;                      // fp.max_*
    FpMad mad = FpMad::Separate;          // fp.mad = separate | fused | wide
    FpFrc frc = FpFrc::BelowOne;          // fp.frc = below_one | rounded
};

}  // namespace tetrast::pipeline
