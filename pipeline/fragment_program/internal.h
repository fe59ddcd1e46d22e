// What the units of the fragment-program stage share (arithmetic: pipeline/fragment_program.h).
// A call runs the program over every fragment of up to kQuadBatch quads at once: each
// register component is an array over the lanes (SoA), one pass over the instructions per
// batch.  The register format is a template parameter (roundTo<A>), so each loop is
// instantiated once per (quad real type, format): TETRAST_FP_INSTANCES lists the pairs.
//   compiler.cpp     the program decoded once more into the compiled routine (CInstruction,
//                    liveness, copy propagation, micro-ops)
//   kernels.cpp      the micro-op kernels (MicroOp::Fn) and their choice per opcode
//   interpreter.cpp  the generic interpreter (Interpreter::step): the specification
//   routine.h        running the compiled routine (micro-ops, compiled TEX/TXP, fallbacks),
//                    included by stage.cpp: the pass calls it once per batch
//   stage.cpp        FragmentProgram, FpEnvironment, FragmentProgramStage: parameters,
//                    register file set-up, run / runLanes
// Internal to pipeline/fragment_program/.
#pragma once

#include <cstdint>
#include <memory>
#include <type_traits>
#include <vector>

#include "pipeline/fragment_program.h"
#include "raster/formats.h"
#include "raster/fp32.h"
#include "raster/fp32_sse2.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tetrast::pipeline {

namespace fprog {

constexpr int kLanes = kQuadBatch * 4;

// Rounds a binary64 value into the register format (to nearest even).
template <FpArith A>
inline double roundTo(double x) noexcept {
    if constexpr (A == FpArith::Binary64) {
        return x;
    } else if constexpr (A == FpArith::Binary32) {
        return static_cast<double>(raster::flushDenormal(static_cast<float>(x)));
    } else if constexpr (A == FpArith::Fp24) {
        return static_cast<double>(raster::decodeFp24(raster::encodeFp24(x)));
    } else {
        return static_cast<double>(raster::decodeHalf(raster::encodeHalf(x)));
    }
}

// f(std::integral_constant<FpArith, a>{}): a run-time register format as a template argument.
template <class F>
decltype(auto) withArith(FpArith a, F&& f) {
    switch (a) {
        case FpArith::Binary32:
            return f(std::integral_constant<FpArith, FpArith::Binary32>{});
        case FpArith::Fp24:
            return f(std::integral_constant<FpArith, FpArith::Fp24>{});
        case FpArith::Binary16:
            return f(std::integral_constant<FpArith, FpArith::Binary16>{});
        case FpArith::Binary64:
            break;
    }
    return f(std::integral_constant<FpArith, FpArith::Binary64>{});
}

// The opcode families, as the interpreter computes them and the compiler shapes them.
// Component-wise: result component c from component c of each source.
constexpr bool isComponentWise(FpOpcode op) {
    return op == FpOpcode::MOV || op == FpOpcode::SWZ || op == FpOpcode::ABS ||
           op == FpOpcode::ADD || op == FpOpcode::SUB || op == FpOpcode::MUL ||
           op == FpOpcode::MAD || op == FpOpcode::LRP || op == FpOpcode::CMP ||
           op == FpOpcode::MIN || op == FpOpcode::MAX || op == FpOpcode::SLT ||
           op == FpOpcode::SGE || op == FpOpcode::FLR || op == FpOpcode::FRC;
}
// A scalar function of source component x (POW: of a.x and b.x), replicated.
constexpr bool isScalarFunction(FpOpcode op) {
    return op == FpOpcode::RCP || op == FpOpcode::RSQ || op == FpOpcode::EX2 ||
           op == FpOpcode::LG2 || op == FpOpcode::POW || op == FpOpcode::SIN || op == FpOpcode::COS;
}
// A dot product (one sum, replicated).
constexpr bool isDotProduct(FpOpcode op) {
    return op == FpOpcode::DP3 || op == FpOpcode::DP4 || op == FpOpcode::DPH;
}

// The largest value of the register format below 1 (FRC's bound, fp.frc = below_one).
template <FpArith A>
constexpr double kBelowOne = A == FpArith::Binary32   ? 1 - 0x1p-24
                             : A == FpArith::Fp24     ? 1 - 0x1p-17
                             : A == FpArith::Binary16 ? 1 - 0x1p-11
                                                      : 1 - 0x1p-53;

// FRC with fp.frc = below_one: x − floor(x), at most kBelowOne<A> (NaN passes).
template <FpArith A>
inline double frcBelowOne(double x) noexcept {
    const double v = x - raster::floorF64(x);
    return v > kBelowOne<A> ? kBelowOne<A> : v;
}

// a·b + c for fp.mad = fused: binary64 fma; for the narrower formats (operands of at most 24
// significant bits, so a·b is exact in binary64) a·b + c rounded to binary64 by rounding to
// odd (TwoSum residual as the sticky bit), on which roundTo<A> gives the correctly rounded
// a·b + c (53 >= p + 2).
template <FpArith A>
inline double fusedMad(double a, double b, double c) noexcept {
    if constexpr (A == FpArith::Binary64) {
        return __builtin_fma(a, b, c);
    } else {
        const double p = a * b;
        const double s = p + c;
        if (!(s - s == 0.0)) return s;  // Inf or NaN
        const double bb = s - p;
        const double err = (p - (s - bb)) + (c - bb);
        if (err == 0.0) return s;
        uint64_t bits = raster::f64Bits(s);
        if ((err < 0.0) != (s < 0.0)) bits -= 1;  // |a·b + c| < |s|: truncate toward zero
        return raster::f64FromBits(bits | 1u);
    }
}

// MAD per fp.mad (the result before the write's rounding into the register format).
template <FpArith A>
inline double madOp(FpMad m, double a, double b, double c) noexcept {
    if (m == FpMad::Separate) return roundTo<A>(a * b) + c;
    if (m == FpMad::Fused) return fusedMad<A>(a, b, c);
    return a * b + c;
}

// DP3 / DP4 / DPH per fp.mad, summed left to right (DPH: a.xyz·b.xyz + b.w, a3 unused):
// separate rounds every product and partial sum, fused runs MUL then one MAD per term, wide
// keeps binary64 throughout.  The last operation is rounded by the write.
template <FpArith A>
inline double dotOp(FpMad m, FpOpcode op, double a0, double a1, double a2, double a3, double b0,
                    double b1, double b2, double b3) noexcept {
    if (m == FpMad::Wide) {
        double acc = a0 * b0;
        acc = acc + a1 * b1;
        acc = acc + a2 * b2;
        if (op == FpOpcode::DP4) acc = acc + a3 * b3;
        if (op == FpOpcode::DPH) acc = acc + b3;
        return acc;
    }
    auto term = [m](double acc, double x, double y) {
        return m == FpMad::Fused ? fusedMad<A>(x, y, acc) : acc + roundTo<A>(x * y);
    };
    double acc = roundTo<A>(a0 * b0);
    acc = roundTo<A>(term(acc, a1, b1));
    if (op == FpOpcode::DP3) return term(acc, a2, b2);
    acc = roundTo<A>(term(acc, a2, b2));
    if (op == FpOpcode::DP4) return term(acc, a3, b3);
    return acc + b3;
}

// _SAT: clamp to [0, 1]; NaN → +0 (and −0 → +0).
inline double saturate(double x) noexcept { return x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0; }

inline double absBits(double x) noexcept {
    return raster::f64FromBits(raster::f64Bits(x) & ~(uint64_t{1} << 63));
}

// A thread's register file (stage.cpp keeps one per thread, grown on its first call only).
struct Scratch {
    std::vector<double> data;
    double* attrib = nullptr;  // [kFpAttribs][4][kLanes]
    double* temp = nullptr;    // [temps][4][kLanes]
    double* out = nullptr;     // [2][4][kLanes]
    double* aux = nullptr;     // [auxSlots][kLanes]: the compiled routine's micro-op lanes
    void ensure(int temps, int auxSlots) {
        const size_t need = size_t(kFpAttribs + temps + 2) * 4 * kLanes + size_t(auxSlots) * kLanes;
        if (data.size() < need) data.resize(need);
        attrib = data.data();
        temp = attrib + size_t(kFpAttribs) * 4 * kLanes;
        out = temp + size_t(temps) * 4 * kLanes;
        aux = out + size_t(2) * 4 * kLanes;
    }
};

inline double* lanePtr(double* base, int reg, int comp) {
    return base + (size_t(reg) * 4 + size_t(comp)) * kLanes;
}

// d[k] = roundTo<A>(src[k]) for the four lanes of a quad.  binary32 into binary32 is the
// denormal flush alone: done on the four floats at once (bit mask), then widened.
template <class Real, FpArith A>
inline void loadQuad(const Real* src, double* d) {
#if defined(__SSE2__)
    if constexpr (std::is_same_v<Real, float> && A == FpArith::Binary32) {
        const __m128 f = raster::flushDenormalPs(_mm_loadu_ps(src));
        _mm_storeu_pd(d, _mm_cvtps_pd(f));
        _mm_storeu_pd(d + 2, _mm_cvtps_pd(_mm_movehl_ps(f, f)));
        return;
    }
#endif
    for (int k = 0; k < 4; ++k) d[k] = roundTo<A>(static_cast<double>(src[k]));
}

// ---- the compiled routine -------------------------------------------------------------
// The program decoded once more, at stage construction, into what each instruction really
// needs: the components its write mask (or its opcode) consumes from each source, constants
// with their negation folded in.  It executes the same binary64 operations on the same
// operands in the same order as `step`, and rounds each result once into the register format
// as `step` does — only the work whose result is never written or never read (masked-out
// components, four copies of a scalar result, fetches of unused source components, copies of
// unnegated register operands, rounding of values already in the format, components of
// temporaries no later instruction reads: liveWriteMasks, lane copies whose destination can
// be read at their source instead: propagateCopies) is left out.  The ALU shapes run as
// micro-ops (MicroOp below; binary32 on packed doubles, raster/fp32_sse2.h), TEX/TXP as
// textureCompiled; the other opcodes (DST XPD LIT SCS TXB KIL) run `step` itself.
enum class CShape : uint8_t { Step, CompWise, Scalar, Dot, Tex };

struct COperand {
    // Per component: the lane array (file Temp/Attrib, index, component) or a constant.
    uint8_t isConst[4] = {0, 0, 0, 0};
    uint8_t neg[4] = {0, 0, 0, 0};
    uint8_t comp[4] = {0, 0, 0, 0};
    double value[4] = {0, 0, 0, 0};  // constants, negation applied
    VpFile file = VpFile::None;
    uint16_t index = 0;
};

struct CInstruction {
    CShape shape = CShape::Step;
    FpOpcode op = FpOpcode::MOV;
    uint8_t saturate = 0;
    uint8_t mask = 0;     // components written
    uint8_t dstTemp = 0;  // destination file Temp (else Output)
    uint16_t dstIndex = 0;
    uint8_t srcCount = 0;
    uint8_t unit = 0;                   // Tex
    FpTarget target = FpTarget::Tex2D;  // Tex
    // Tex: the next instruction is a TEX/TXP of the same opcode and target on another unit
    // with the same source operand, which this one's destination does not alias: the two may
    // share the coordinate setup (texturePairCompiled, if the samplers allow it at run time).
    uint8_t pairNext = 0;
    COperand src[3];
};

// ---- micro-ops --------------------------------------------------------------------------
// The ALU instructions of the compiled routine, expanded once more into calls of small
// kernels specialised on (register format, opcode, _SAT), each over the lanes of one lane
// array: one indirect call per written component instead of a dispatch on the opcode, the
// saturation and every operand's kind.  Operands are lane arrays addressed as (bank, offset):
// 0 attributes, 1 temporaries, 2 outputs (the per-thread Scratch), 3 constants (the
// compiled program's constLanes: every distinct constant, negation applied, replicated over
// all lanes; shared and read-only), 4 auxiliary lanes (Scratch::aux: negated register
// operands, and the results of an instruction that reads a component it already wrote).
enum : uint32_t { kBankAttrib = 0, kBankTemp, kBankOut, kBankConst, kBankAux };
constexpr uint32_t kBankShift = 28;
constexpr uint32_t kOffsetMask = (1u << kBankShift) - 1;

struct Banks {
    double* w[5];        // writable banks (no constants)
    const double* r[5];  // readable banks
};

struct MicroOp {
    using Fn = void (*)(const MicroOp&, const Banks&, int n);
    Fn fn = nullptr;   // nullptr: instruction `ins` runs through textureCompiled or step
    uint16_t ins = 0;  // the instruction (fallbacks)
    // A run of `group` consecutive micro-ops with the same fn (set on the first of the run
    // by groupMicroOps): one call of fn runs them all, in order (see grouped).
    uint8_t group = 1;
    uint32_t dst = 0;
    uint32_t src[8] = {};  // DP4: a.xyzw, b.xyzw; DP3/DPH: a.xyz -, b.xyz(w)
};

inline const double* rd(const Banks& b, uint32_t ref) {
    return b.r[ref >> kBankShift] + (ref & kOffsetMask);
}
inline double* wr(const Banks& b, uint32_t ref) {
    return b.w[ref >> kBankShift] + (ref & kOffsetMask);
}

// kernels.cpp: the kernel of an ALU opcode in register format `a` (with or without _SAT);
// nullptr for the opcodes without one.  MOV / SWZ without _SAT are kCopyOp.
MicroOp::Fn kernelFor(FpArith a, FpOpcode op, bool sat);
extern const MicroOp::Fn kCopyOp;  // lanes copied as they are
extern const MicroOp::Fn kNegOp;   // a negated register operand

}  // namespace fprog

struct FpCompiledProgram {
    std::vector<fprog::CInstruction> code;
    std::vector<fprog::MicroOp> ops;  // the routine (micro-ops and fallbacks, in program order)
    std::vector<double> constLanes;   // [slots][kLanes]
    int auxSlots = 0;
    std::vector<uint8_t> attribComps;  // per attribute: components any instruction reads
    // Per temporary: components some instruction reads before any instruction wrote them
    // (they must start at 0 as in the generic interpreter; the others are always written
    // first — the program is straight-line code).
    std::vector<uint8_t> tempZero;
    // Components of result.color every run writes (their (0, 0, 0, 1) fill is skipped).
    uint8_t colorWritten = 0;
    // Where result.color's components are read from after the run (propagateCopies may leave
    // a final MOV result.color, t out and read t's lanes instead); kBankOut lanes otherwise.
    uint32_t colorRef[4] = {};
};

namespace fprog {

// compiler.cpp: the compiled routine of `d` with the parameter table `table` (4 per slot,
// rounded into the register format `arith`).
std::shared_ptr<const FpCompiledProgram> compileProgram(const DecodedFragmentProgram& d,
                                                        const std::vector<double>& table,
                                                        FpArith arith);

// interpreter.cpp: the generic interpreter over the n lanes of one batch in register file r.
template <class Real, FpArith A>
struct Interpreter {
    const DecodedFragmentProgram& prog;
    const std::vector<double>& table;
    const TextureAccess<Real>& tex;
    Scratch& r;
    int n;  // lanes in use (4 per quad)

    // The whole program, `step` per instruction; returns the kill mask (bit l: lane l).
    uint64_t execute() const;
    // One instruction the generic way: every source fetched in full into s (swizzle,
    // negation), all four result components computed into res, then rounded and written
    // under the mask; KIL sets the lanes' bits of `kill`.
    void step(const FpInstruction& ins, double s[3][4][kLanes], double res[4][kLanes],
              uint64_t& kill) const;

  private:
    void fetch(const VpSrc& s, double dst[4][kLanes]) const;
    void componentWise(FpOpcode op, double s[3][4][kLanes], double res[4][kLanes]) const;
    void scalarResult(FpOpcode op, double s[3][4][kLanes], double res[4][kLanes]) const;
    void dst(double s[3][4][kLanes], double res[4][kLanes]) const;
    void xpd(double s[3][4][kLanes], double res[4][kLanes]) const;
    void lit(double s[3][4][kLanes], double res[4][kLanes]) const;
    void scs(double s[3][4][kLanes], double res[4][kLanes]) const;
    uint64_t kil(double s[4][kLanes]) const;
    void texture(const FpInstruction& ins, double s[4][kLanes], double res[4][kLanes]) const;
    void write(const FpInstruction& ins, uint8_t mask, double res[4][kLanes]) const;
};

// The (quad real type, register format) pairs the stage instantiates: X(Real, A) for each.
#define TETRAST_FP_INSTANCES(X)                       \
    X(float, ::tetrast::pipeline::FpArith::Binary32)  \
    X(float, ::tetrast::pipeline::FpArith::Fp24)      \
    X(float, ::tetrast::pipeline::FpArith::Binary16)  \
    X(float, ::tetrast::pipeline::FpArith::Binary64)  \
    X(double, ::tetrast::pipeline::FpArith::Binary32) \
    X(double, ::tetrast::pipeline::FpArith::Fp24)     \
    X(double, ::tetrast::pipeline::FpArith::Binary16) \
    X(double, ::tetrast::pipeline::FpArith::Binary64)

}  // namespace fprog

}  // namespace tetrast::pipeline
