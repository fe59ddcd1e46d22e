// Batch interpreter for decoded ARB fragment programs (arithmetic: fragment_program.h).
// A call runs the program over every fragment of up to kQuadBatch quads at once: each
// register component is an array over the lanes (SoA), one pass over the instructions per
// batch.  The register format is a template parameter (round<A>), so the generic loop is
// instantiated once per (quad real type, format).
#include "pipeline/fragment_program.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <type_traits>

#include "core/error.h"
#include "pipeline/fp_math.h"
#include "raster/formats.h"
#include "raster/fp32.h"
#include "raster/fp32_sse2.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tetrast::pipeline {

using namespace tetrast::raster;

FragmentProgram::FragmentProgram(DecodedFragmentProgram decoded)
    : decoded_(std::make_shared<const DecodedFragmentProgram>(std::move(decoded))),
      locals_(kFpMaxEnv, VpVec4{}) {}

void FragmentProgram::setLocal(int index, const VpVec4& v) {
    if (index < 0 || index >= kFpMaxEnv)
        throw InputError(
            fmt::format("program.local[{}] out of range (0..{})", index, kFpMaxEnv - 1));
    locals_[static_cast<size_t>(index)] = v;
}

void FpEnvironment::set(int index, const VpVec4& v) {
    if (index < 0 || index >= kFpMaxEnv)
        throw InputError(fmt::format("program.env[{}] out of range (0..{})", index, kFpMaxEnv - 1));
    env_[static_cast<size_t>(index)] = v;
}

namespace {

constexpr int kLanes = kQuadBatch * 4;

// Rounds a binary64 value into the register format (to nearest even).
template <FpArith A>
inline double roundTo(double x) noexcept {
    if constexpr (A == FpArith::Binary64) {
        return x;
    } else if constexpr (A == FpArith::Binary32) {
        return static_cast<double>(flushDenormal(static_cast<float>(x)));
    } else if constexpr (A == FpArith::Fp24) {
        return static_cast<double>(decodeFp24(encodeFp24(x)));
    } else {
        return static_cast<double>(decodeHalf(encodeHalf(x)));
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

double roundAny(FpArith a, double x) {
    return withArith(a, [x](auto A) { return roundTo<decltype(A)::value>(x); });
}

// _SAT: clamp to [0, 1]; NaN → +0 (and −0 → +0).
inline double saturate(double x) noexcept { return x > 0.0 ? (x < 1.0 ? x : 1.0) : 0.0; }

inline double absBits(double x) noexcept { return f64FromBits(f64Bits(x) & ~(uint64_t{1} << 63)); }

// Per-thread register file, grown on a thread's first call only.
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
thread_local Scratch tScratch;

inline double* lanePtr(double* base, int reg, int comp) {
    return base + (size_t(reg) * 4 + size_t(comp)) * kLanes;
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

}  // namespace

struct FpCompiledProgram {
    std::vector<CInstruction> code;
    std::vector<MicroOp> ops;        // the routine (micro-ops and fallbacks, in program order)
    std::vector<double> constLanes;  // [slots][kLanes]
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

namespace {

CShape shapeOf(FpOpcode op) {
    switch (op) {
        case FpOpcode::MOV:
        case FpOpcode::SWZ:
        case FpOpcode::ABS:
        case FpOpcode::ADD:
        case FpOpcode::SUB:
        case FpOpcode::MUL:
        case FpOpcode::MAD:
        case FpOpcode::LRP:
        case FpOpcode::CMP:
        case FpOpcode::MIN:
        case FpOpcode::MAX:
        case FpOpcode::SLT:
        case FpOpcode::SGE:
        case FpOpcode::FLR:
        case FpOpcode::FRC:
            return CShape::CompWise;
        case FpOpcode::RCP:
        case FpOpcode::RSQ:
        case FpOpcode::EX2:
        case FpOpcode::LG2:
        case FpOpcode::POW:
        case FpOpcode::SIN:
        case FpOpcode::COS:
            return CShape::Scalar;
        case FpOpcode::DP3:
        case FpOpcode::DP4:
        case FpOpcode::DPH:
            return CShape::Dot;
        case FpOpcode::TEX:
        case FpOpcode::TXP:
            return CShape::Tex;
        default:
            return CShape::Step;
    }
}

// Source components instruction `ins` of shape `sh` reads from source i when it writes the
// components `mask`.
uint8_t componentsRead(const FpInstruction& ins, CShape sh, int i, uint8_t mask) {
    switch (sh) {
        case CShape::CompWise:
            return mask;
        case CShape::Scalar:
            return 0x1;
        case CShape::Dot:
            if (ins.op == FpOpcode::DP4 || (ins.op == FpOpcode::DPH && i == 1)) return 0xF;
            return 0x7;
        case CShape::Tex:  // (s, t, r) whatever the target, as `texture`; TXP also q
            return ins.op == FpOpcode::TXP ? 0xF : 0x7;
        case CShape::Step:
            break;
    }
    return 0xF;
}

void buildMicroOps(FpCompiledProgram& cp, FpArith arith);

// Per instruction, the components of its destination the compiled routine computes: for a
// temporary written by a compiled shape, those some later instruction reads before they are
// written again (temporaries die at END, so the others never reach an output); all written
// components otherwise.  A backward liveness pass over the straight-line code, with the reads
// of `componentsRead` (a `step` instruction fetches all four swizzled components).
std::vector<uint8_t> liveWriteMasks(const DecodedFragmentProgram& d) {
    std::vector<uint8_t> masks(d.code.size());
    std::vector<uint8_t> live(size_t(d.tempsUsed), 0);
    for (size_t k = d.code.size(); k-- > 0;) {
        const FpInstruction& ins = d.code[k];
        const CShape sh = shapeOf(ins.op);
        uint8_t mask = ins.dst.mask;
        if (ins.op != FpOpcode::KIL && ins.dst.file == VpFile::Temp) {
            uint8_t surely = mask;  // XPD keeps w, SCS keeps z and w
            if (ins.op == FpOpcode::XPD) surely &= 0x7;
            if (ins.op == FpOpcode::SCS) surely &= 0x3;
            if (sh != CShape::Step) mask &= live[ins.dst.index];
            live[ins.dst.index] &= uint8_t(~surely);
        }
        masks[k] = mask;
        // An ALU instruction left with nothing to write reads nothing either.
        if (mask == 0 && (sh == CShape::CompWise || sh == CShape::Scalar || sh == CShape::Dot))
            continue;
        for (int i = 0; i < ins.srcCount; ++i) {
            const VpSrc& src = ins.src[i];
            if (src.file != VpFile::Temp) continue;
            const uint8_t need = componentsRead(ins, sh, i, mask);
            for (int c = 0; c < 4; ++c) {
                const uint8_t sel = src.swizzle[c];
                if ((need >> c & 1) && sel != kSelZero && sel != kSelOne)
                    live[src.index] |= uint8_t(1u << sel);
            }
        }
    }
    return masks;
}

std::shared_ptr<const FpCompiledProgram> compileProgram(const DecodedFragmentProgram& d,
                                                        const std::vector<double>& table,
                                                        FpArith arith) {
    auto cp = std::make_shared<FpCompiledProgram>();
    cp->attribComps.assign(kFpAttribs, 0);
    cp->tempZero.assign(size_t(d.tempsUsed), 0);
    std::vector<uint8_t> written(size_t(d.tempsUsed), 0);
    const std::vector<uint8_t> liveMasks = liveWriteMasks(d);
    for (size_t k = 0; k < d.code.size(); ++k) {
        const FpInstruction& ins = d.code[k];
        CInstruction ci;
        ci.shape = shapeOf(ins.op);
        ci.op = ins.op;
        ci.saturate = ins.saturate;
        ci.mask = liveMasks[k];
        ci.dstTemp = ins.dst.file == VpFile::Temp ? 1 : 0;
        ci.dstIndex = ins.dst.index;
        ci.srcCount = ins.srcCount;
        ci.unit = ins.unit;
        ci.target = ins.target;
        for (int i = 0; i < ins.srcCount; ++i) {
            const VpSrc& s = ins.src[i];
            COperand& o = ci.src[i];
            o.file = s.file;
            o.index = s.index;
            const uint8_t need = componentsRead(ins, ci.shape, i, ci.mask);
            for (int c = 0; c < 4; ++c) {
                const uint8_t sel = s.swizzle[c];
                const bool neg = ((s.negate >> c) & 1) != 0;
                o.neg[c] = neg ? 1 : 0;
                if (sel == kSelZero || sel == kSelOne || s.file == VpFile::Param) {
                    const double v = sel == kSelZero  ? 0.0
                                     : sel == kSelOne ? 1.0
                                                      : table[size_t(s.index) * 4 + sel];
                    o.isConst[c] = 1;
                    o.value[c] = neg ? -v : v;
                } else {
                    o.comp[c] = sel;
                    if (s.file == VpFile::Attrib && (need >> c & 1))
                        cp->attribComps[s.index] |= uint8_t(1u << sel);
                }
            }
            if (s.file == VpFile::Attrib && ci.shape == CShape::Step)
                cp->attribComps[s.index] = 0xF;
            if (s.file == VpFile::Temp) {
                // `step` fetches all four swizzled components; the compiled shapes `need`.
                const uint8_t fetched = ci.shape == CShape::Step ? 0xF : need;
                uint8_t comps = 0;
                for (int c = 0; c < 4; ++c)
                    if ((fetched >> c & 1) && !o.isConst[c]) comps |= uint8_t(1u << o.comp[c]);
                cp->tempZero[s.index] |= uint8_t(comps & ~written[s.index]);
            }
        }
        if (ins.op != FpOpcode::KIL) {
            // Components surely written (XPD keeps w, SCS keeps z and w).
            uint8_t m = ins.dst.mask;
            if (ins.op == FpOpcode::XPD) m &= 0x7;
            if (ins.op == FpOpcode::SCS) m &= 0x3;
            if (ci.dstTemp) written[ins.dst.index] |= m;
            if (ins.dst.file == VpFile::Output && ins.dst.index == kFpOutColor)
                cp->colorWritten |= m;
        }
        cp->code.push_back(ci);
    }
    for (size_t i = 0; i + 1 < d.code.size(); ++i) {
        const FpInstruction& a = d.code[i];
        const FpInstruction& b = d.code[i + 1];
        if ((a.op != FpOpcode::TEX && a.op != FpOpcode::TXP) || b.op != a.op || a.unit == b.unit ||
            a.target != b.target)
            continue;
        const VpSrc& sa = a.src[0];
        const VpSrc& sb = b.src[0];
        const bool sameSource = sa.file == sb.file && sa.index == sb.index &&
                                sa.offset == sb.offset && sa.arraySize == sb.arraySize &&
                                sa.negate == sb.negate &&
                                std::equal(sa.swizzle, sa.swizzle + 4, sb.swizzle);
        // The first lookup writing (any component of) the register the second reads would
        // change the second's coordinates: no sharing.
        const bool aliases =
            a.dst.file == VpFile::Temp && sb.file == VpFile::Temp && a.dst.index == sb.index;
        if (sameSource && !aliases) cp->code[i].pairNext = 1;
    }
    buildMicroOps(*cp, arith);
    return cp;
}

// t[l] = fpRsq(x[l]) for n lanes (n a multiple of 2), two lanes per SSE2 operation.
inline void rsqLanes(int n, const double* x, double* t) {
#if defined(__SSE2__)
    const __m128d one = _mm_set1_pd(1.0);
    const __m128d absMask = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFll));
    for (int l = 0; l < n; l += 2) {
        const __m128d v = _mm_loadu_pd(x + l);
        const __m128d r = _mm_div_pd(one, _mm_sqrt_pd(_mm_and_pd(v, absMask)));
        const __m128d nan = _mm_cmpunord_pd(v, v);  // NaN stays as is
        _mm_storeu_pd(t + l, _mm_or_pd(_mm_and_pd(nan, v), _mm_andnot_pd(nan, r)));
    }
#else
    for (int l = 0; l < n; ++l) t[l] = fpRsq(x[l]);
#endif
}

// ---- micro-op kernels (see MicroOp) --------------------------------------------------------
template <FpArith A, bool Sat, class F>
inline void lanesTo(double* d, int n, F f) {
    for (int l = 0; l < n; ++l) {
        const double x = roundTo<A>(f(l));
        d[l] = Sat ? saturate(x) : x;
    }
}

#if defined(__SSE2__)
// lanesTo for binary32 on packed doubles: f(l) gives the binary64 results of lanes l and
// l + 1 (the same operations as the scalar lambdas), four lanes per iteration rounded by
// roundF32FlushPd4 (= roundTo<Binary32> lane by lane) and saturated by saturatePd
// (= saturate).  n is a multiple of 4 (whole quads); d may be a source (lanes are read
// before they are written).
template <bool Sat, class F>
inline void lanesTo32(double* d, int n, F f) {
    for (int l = 0; l < n; l += 4) {
        __m128d v0 = f(l), v1 = f(l + 2);
        roundF32FlushPd4(v0, v1);
        if constexpr (Sat) {
            v0 = saturatePd(v0);
            v1 = saturatePd(v1);
        }
        _mm_storeu_pd(d + l, v0);
        _mm_storeu_pd(d + l + 2, v1);
    }
}

// The component-wise opcodes with a packed form (all of them).
template <FpOpcode Op>
constexpr bool kPackedComp =
    Op == FpOpcode::MOV || Op == FpOpcode::SWZ || Op == FpOpcode::ABS || Op == FpOpcode::ADD ||
    Op == FpOpcode::SUB || Op == FpOpcode::MUL || Op == FpOpcode::MAD || Op == FpOpcode::LRP ||
    Op == FpOpcode::CMP || Op == FpOpcode::MIN || Op == FpOpcode::MAX || Op == FpOpcode::SLT ||
    Op == FpOpcode::SGE || Op == FpOpcode::FLR || Op == FpOpcode::FRC;

// compKernel's operation on lanes l, l + 1.  MIN = x > y ? y : x is minpd(y, x) (minpd(a, b)
// = a < b ? a : b), MAX = x > y ? x : y is maxpd(x, y): the same operand for NaN and ±0.
// SLT / SGE: cmpltpd / cmpgepd are false for NaN, as < and >=.
template <FpOpcode Op>
inline __m128d packedComp(const double* x, const double* y, const double* z, int l) {
    const __m128d a = _mm_loadu_pd(x + l);
    if constexpr (Op == FpOpcode::MOV || Op == FpOpcode::SWZ) {
        return a;
    } else if constexpr (Op == FpOpcode::FLR) {
        return floorPd(a);  // floorF64
    } else if constexpr (Op == FpOpcode::FRC) {
        return _mm_sub_pd(a, floorPd(a));  // x − floorF64(x)
    } else if constexpr (Op == FpOpcode::ABS) {
        return _mm_and_pd(a, _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFll)));
    } else {
        const __m128d b = _mm_loadu_pd(y + l);
        if constexpr (Op == FpOpcode::ADD) {
            return _mm_add_pd(a, b);
        } else if constexpr (Op == FpOpcode::SUB) {
            return _mm_sub_pd(a, b);
        } else if constexpr (Op == FpOpcode::MUL) {
            return _mm_mul_pd(a, b);
        } else if constexpr (Op == FpOpcode::MAD) {
            return _mm_add_pd(_mm_mul_pd(a, b), _mm_loadu_pd(z + l));
        } else if constexpr (Op == FpOpcode::LRP) {
            return _mm_add_pd(_mm_mul_pd(a, b),
                              _mm_mul_pd(_mm_sub_pd(_mm_set1_pd(1.0), a), _mm_loadu_pd(z + l)));
        } else if constexpr (Op == FpOpcode::CMP) {
            const __m128d neg = _mm_cmplt_pd(a, _mm_setzero_pd());
            return _mm_or_pd(_mm_and_pd(neg, b), _mm_andnot_pd(neg, _mm_loadu_pd(z + l)));
        } else if constexpr (Op == FpOpcode::MIN) {
            return _mm_min_pd(b, a);
        } else if constexpr (Op == FpOpcode::MAX) {
            return _mm_max_pd(a, b);
        } else if constexpr (Op == FpOpcode::SLT) {
            return _mm_and_pd(_mm_cmplt_pd(a, b), _mm_set1_pd(1.0));
        } else {
            static_assert(Op == FpOpcode::SGE);
            return _mm_and_pd(_mm_cmpge_pd(a, b), _mm_set1_pd(1.0));
        }
    }
}
#endif

// One component of a component-wise opcode: d[l] = round(op(x[l], y[l], z[l])); the same
// binary64 operations as `step`.  d may be one of the sources (lane l is read before it is
// written).
template <FpArith A, FpOpcode Op, bool Sat>
void compKernel(const MicroOp& m, const Banks& b, int n) {
    double* d = wr(b, m.dst);
    const double* x = rd(b, m.src[0]);
    const double* y = rd(b, m.src[1]);
    const double* z = rd(b, m.src[2]);
#if defined(__SSE2__)
    if constexpr (A == FpArith::Binary32 && kPackedComp<Op>) {
        lanesTo32<Sat>(d, n, [&](int l) { return packedComp<Op>(x, y, z, l); });
        return;
    }
#endif
    if constexpr (Op == FpOpcode::MOV || Op == FpOpcode::SWZ) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l]; });
    } else if constexpr (Op == FpOpcode::ABS) {
        lanesTo<A, Sat>(d, n, [&](int l) { return absBits(x[l]); });
    } else if constexpr (Op == FpOpcode::ADD) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] + y[l]; });
    } else if constexpr (Op == FpOpcode::SUB) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] - y[l]; });
    } else if constexpr (Op == FpOpcode::MUL) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] * y[l]; });
    } else if constexpr (Op == FpOpcode::MAD) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] * y[l] + z[l]; });
    } else if constexpr (Op == FpOpcode::LRP) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] * y[l] + (1.0 - x[l]) * z[l]; });
    } else if constexpr (Op == FpOpcode::CMP) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] < 0.0 ? y[l] : z[l]; });
    } else if constexpr (Op == FpOpcode::MIN) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] > y[l] ? y[l] : x[l]; });
    } else if constexpr (Op == FpOpcode::MAX) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] > y[l] ? x[l] : y[l]; });
    } else if constexpr (Op == FpOpcode::SLT) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] < y[l] ? 1.0 : 0.0; });
    } else if constexpr (Op == FpOpcode::SGE) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] >= y[l] ? 1.0 : 0.0; });
    } else if constexpr (Op == FpOpcode::FLR) {
        lanesTo<A, Sat>(d, n, [&](int l) { return floorF64(x[l]); });
    } else if constexpr (Op == FpOpcode::FRC) {
        lanesTo<A, Sat>(d, n, [&](int l) { return x[l] - floorF64(x[l]); });
    }
}

// The scalar result of a scalar or dot-product opcode into one component, rounded once.
template <FpArith A, FpOpcode Op, bool Sat>
void scalarKernel(const MicroOp& m, const Banks& b, int n) {
    double* d = wr(b, m.dst);
    const double* x = rd(b, m.src[0]);
#if defined(__SSE2__)
    // Binary32: the same operations two lanes at a time (fpRcp = 1/x; fpRsq as rsqLanes;
    // the dot products summed left to right), rounded by lanesTo32.
    if constexpr (A == FpArith::Binary32 && Op == FpOpcode::RCP) {
        const __m128d one = _mm_set1_pd(1.0);
        lanesTo32<Sat>(d, n, [&](int l) { return _mm_div_pd(one, _mm_loadu_pd(x + l)); });
        return;
    } else if constexpr (A == FpArith::Binary32 && Op == FpOpcode::RSQ) {
        const __m128d one = _mm_set1_pd(1.0);
        const __m128d magnitude = _mm_castsi128_pd(_mm_set1_epi64x(0x7FFFFFFFFFFFFFFFll));
        lanesTo32<Sat>(d, n, [&](int l) {
            const __m128d v = _mm_loadu_pd(x + l);
            const __m128d r = _mm_div_pd(one, _mm_sqrt_pd(_mm_and_pd(v, magnitude)));
            const __m128d nan = _mm_cmpunord_pd(v, v);  // NaN stays as is
            return _mm_or_pd(_mm_and_pd(nan, v), _mm_andnot_pd(nan, r));
        });
        return;
    } else if constexpr (A == FpArith::Binary32 && Op == FpOpcode::LG2) {
        double t[kLanes];
        log2F64Lanes(x, t, n);
        lanesTo32<Sat>(d, n, [&](int l) { return _mm_loadu_pd(t + l); });
        return;
    } else if constexpr (A == FpArith::Binary32 &&
                         (Op == FpOpcode::DP3 || Op == FpOpcode::DP4 || Op == FpOpcode::DPH)) {
        const double *a0 = x, *a1 = rd(b, m.src[1]), *a2 = rd(b, m.src[2]);
        const double *b0 = rd(b, m.src[4]), *b1 = rd(b, m.src[5]), *b2 = rd(b, m.src[6]);
        const double *a3 = rd(b, m.src[3]), *b3 = rd(b, m.src[7]);
        lanesTo32<Sat>(d, n, [&](int l) {
            auto ld = [l](const double* p) { return _mm_loadu_pd(p + l); };
            __m128d acc = _mm_mul_pd(ld(a0), ld(b0));
            acc = _mm_add_pd(acc, _mm_mul_pd(ld(a1), ld(b1)));
            acc = _mm_add_pd(acc, _mm_mul_pd(ld(a2), ld(b2)));
            if constexpr (Op == FpOpcode::DP4) acc = _mm_add_pd(acc, _mm_mul_pd(ld(a3), ld(b3)));
            if constexpr (Op == FpOpcode::DPH) acc = _mm_add_pd(acc, ld(b3));
            return acc;
        });
        return;
    }
#endif
    if constexpr (Op == FpOpcode::RCP) {
        lanesTo<A, Sat>(d, n, [&](int l) { return fpRcp(x[l]); });
    } else if constexpr (Op == FpOpcode::RSQ) {
        double t[kLanes];
        rsqLanes(n, x, t);
        lanesTo<A, Sat>(d, n, [&](int l) { return t[l]; });
    } else if constexpr (Op == FpOpcode::LG2) {
        // fpLg2 is log2F64 (NaN returned as is by both).
        double t[kLanes];
        log2F64Lanes(x, t, n);
        lanesTo<A, Sat>(d, n, [&](int l) { return t[l]; });
    } else if constexpr (Op == FpOpcode::EX2) {
        lanesTo<A, Sat>(d, n, [&](int l) { return fpEx2(x[l]); });
    } else if constexpr (Op == FpOpcode::POW) {
        const double* y = rd(b, m.src[1]);
        lanesTo<A, Sat>(d, n, [&](int l) { return fpPow(x[l], y[l]); });
    } else if constexpr (Op == FpOpcode::SIN) {
        lanesTo<A, Sat>(d, n, [&](int l) { return fpSin(x[l]); });
    } else if constexpr (Op == FpOpcode::COS) {
        lanesTo<A, Sat>(d, n, [&](int l) { return fpCos(x[l]); });
    } else {
        const double *a0 = x, *a1 = rd(b, m.src[1]), *a2 = rd(b, m.src[2]);
        const double *b0 = rd(b, m.src[4]), *b1 = rd(b, m.src[5]), *b2 = rd(b, m.src[6]);
        if constexpr (Op == FpOpcode::DP3) {
            lanesTo<A, Sat>(d, n, [&](int l) {
                double acc = a0[l] * b0[l];
                acc = acc + a1[l] * b1[l];
                return acc + a2[l] * b2[l];
            });
        } else if constexpr (Op == FpOpcode::DP4) {
            const double *a3 = rd(b, m.src[3]), *b3 = rd(b, m.src[7]);
            lanesTo<A, Sat>(d, n, [&](int l) {
                double acc = a0[l] * b0[l];
                acc = acc + a1[l] * b1[l];
                acc = acc + a2[l] * b2[l];
                return acc + a3[l] * b3[l];
            });
        } else if constexpr (Op == FpOpcode::DPH) {
            const double* bw = rd(b, m.src[7]);
            lanesTo<A, Sat>(d, n, [&](int l) {
                double acc = a0[l] * b0[l];
                acc = acc + a1[l] * b1[l];
                acc = acc + a2[l] * b2[l];
                return acc + bw[l];
            });
        }
    }
}

// Copies lanes already in the register format (replicated scalar results, deferred writes).
void copyKernel(const MicroOp& m, const Banks& b, int n) {
    std::memmove(wr(b, m.dst), rd(b, m.src[0]), sizeof(double) * size_t(n));  // MOV t.x, t.x
}

// A negated register operand (as `view` forms it).
void negKernel(const MicroOp& m, const Banks& b, int n) {
    double* d = wr(b, m.dst);
    const double* x = rd(b, m.src[0]);
    for (int l = 0; l < n; ++l) d[l] = -x[l];
}

// The registered form of a kernel: micro-op m and the group − 1 that follow it (same kernel),
// one after the other exactly as separate calls would run them — one indirect call per run
// of equal kernels (the components of an instruction, consecutive RCPs, ...).
template <void (*One)(const MicroOp&, const Banks&, int)>
void grouped(const MicroOp& m, const Banks& b, int n) {
    const MicroOp* p = &m;
    for (int j = 0; j < m.group; ++j) One(p[j], b, n);
}
constexpr MicroOp::Fn kCopyOp = &grouped<&copyKernel>;
constexpr MicroOp::Fn kNegOp = &grouped<&negKernel>;

template <FpArith A, bool Sat>
MicroOp::Fn kernelFor(FpOpcode op) {
    switch (op) {
#define TETRAST_FP_COMP(OP) \
    case FpOpcode::OP:      \
        return &grouped<&compKernel<A, FpOpcode::OP, Sat>>;
        TETRAST_FP_COMP(MOV)
        TETRAST_FP_COMP(SWZ)
        TETRAST_FP_COMP(ABS)
        TETRAST_FP_COMP(ADD)
        TETRAST_FP_COMP(SUB)
        TETRAST_FP_COMP(MUL)
        TETRAST_FP_COMP(MAD)
        TETRAST_FP_COMP(LRP)
        TETRAST_FP_COMP(CMP)
        TETRAST_FP_COMP(MIN)
        TETRAST_FP_COMP(MAX)
        TETRAST_FP_COMP(SLT)
        TETRAST_FP_COMP(SGE)
        TETRAST_FP_COMP(FLR)
        TETRAST_FP_COMP(FRC)
#undef TETRAST_FP_COMP
#define TETRAST_FP_SCALAR(OP) \
    case FpOpcode::OP:        \
        return &grouped<&scalarKernel<A, FpOpcode::OP, Sat>>;
        TETRAST_FP_SCALAR(RCP)
        TETRAST_FP_SCALAR(RSQ)
        TETRAST_FP_SCALAR(EX2)
        TETRAST_FP_SCALAR(LG2)
        TETRAST_FP_SCALAR(POW)
        TETRAST_FP_SCALAR(SIN)
        TETRAST_FP_SCALAR(COS)
        TETRAST_FP_SCALAR(DP3)
        TETRAST_FP_SCALAR(DP4)
        TETRAST_FP_SCALAR(DPH)
#undef TETRAST_FP_SCALAR
        default:
            return nullptr;
    }
}

MicroOp::Fn kernelFor(FpArith a, FpOpcode op, bool sat) {
    // Every lane array a micro-op reads holds values of the register format (attributes,
    // parameters and texels are rounded when loaded, results when written, and the format
    // is closed under negation), on which roundTo is the identity: MOV and SWZ without _SAT
    // are copies.
    if ((op == FpOpcode::MOV || op == FpOpcode::SWZ) && !sat) return kCopyOp;
    switch (a) {
        case FpArith::Binary32:
            return sat ? kernelFor<FpArith::Binary32, true>(op)
                       : kernelFor<FpArith::Binary32, false>(op);
        case FpArith::Fp24:
            return sat ? kernelFor<FpArith::Fp24, true>(op) : kernelFor<FpArith::Fp24, false>(op);
        case FpArith::Binary16:
            return sat ? kernelFor<FpArith::Binary16, true>(op)
                       : kernelFor<FpArith::Binary16, false>(op);
        case FpArith::Binary64:
            return sat ? kernelFor<FpArith::Binary64, true>(op)
                       : kernelFor<FpArith::Binary64, false>(op);
    }
    return nullptr;
}

inline uint32_t laneRef(uint32_t bank, size_t offset) {
    return (bank << kBankShift) | static_cast<uint32_t>(offset);
}
inline uint32_t registerRef(VpFile file, int index, int comp) {
    const uint32_t bank = file == VpFile::Temp     ? kBankTemp
                          : file == VpFile::Output ? kBankOut
                                                   : kBankAttrib;
    return laneRef(bank, (size_t(index) * 4 + size_t(comp)) * kLanes);
}

// Lane arrays a micro-op may read / writes.  Kernels: their refs (unused source refs are 0,
// an attribute lane, never a temporary or an output).  Fallbacks (Tex, step): every
// component of every register source (step fetches all four), the components written.
bool opReads(const FpCompiledProgram& cp, const MicroOp& m, uint32_t ref) {
    if (m.fn != nullptr)
        return std::find(std::begin(m.src), std::end(m.src), ref) != std::end(m.src);
    const CInstruction& ci = cp.code[m.ins];
    for (int i = 0; i < ci.srcCount; ++i) {
        const COperand& o = ci.src[i];
        if (o.file != VpFile::Temp && o.file != VpFile::Attrib) continue;
        for (int c = 0; c < 4; ++c)
            if (!o.isConst[c] && registerRef(o.file, o.index, o.comp[c]) == ref) return true;
    }
    return false;
}
// `surely`: only the components every run writes (XPD keeps w, SCS keeps z and w).
bool opWrites(const FpCompiledProgram& cp, const MicroOp& m, uint32_t ref, bool surely = false) {
    if (m.fn != nullptr) return m.dst == ref;
    const CInstruction& ci = cp.code[m.ins];
    if (ci.op == FpOpcode::KIL) return false;
    uint8_t mask = ci.mask;
    if (surely && ci.op == FpOpcode::XPD) mask &= 0x7;
    if (surely && ci.op == FpOpcode::SCS) mask &= 0x3;
    const VpFile file = ci.dstTemp ? VpFile::Temp : VpFile::Output;
    for (int c = 0; c < 4; ++c)
        if ((mask >> c & 1) && registerRef(file, ci.dstIndex, c) == ref) return true;
    return false;
}

// Copy propagation over the micro-ops: after a copy D ← S into a temporary (MOV / SWZ
// without _SAT), kernels read S instead of D until either is written again; the copy goes
// when nothing reads D any more (a fallback reads the register file, so one reading D keeps
// it).  A final copy into result.color goes too when nothing writes the component or S
// after it: colorRef points the copy-out at S.  Every value read is the one the copy would
// have made available; only copies are dropped.
void propagateCopies(FpCompiledProgram& cp) {
    std::vector<MicroOp>& ops = cp.ops;
    std::vector<uint8_t> drop(ops.size(), 0);
    for (size_t k = 0; k < ops.size(); ++k) {
        if (ops[k].fn != kCopyOp || (ops[k].dst >> kBankShift) != kBankTemp) continue;
        const uint32_t d = ops[k].dst, s = ops[k].src[0];
        bool stillRead = false;
        for (size_t j = k + 1; j < ops.size(); ++j) {
            MicroOp& m = ops[j];
            if (m.fn != nullptr) {
                for (uint32_t& r : m.src)
                    if (r == d) r = s;  // read before the op's own write
            } else if (opReads(cp, m, d)) {
                stillRead = true;
            }
            if (opWrites(cp, m, d) || opWrites(cp, m, s)) {
                // D's value lives on past here unless this op surely overwrote it.
                if (!opWrites(cp, m, d, true))
                    for (size_t i = j + 1; i < ops.size() && !stillRead; ++i) {
                        if (opReads(cp, ops[i], d)) stillRead = true;
                        if (opWrites(cp, ops[i], d, true)) break;
                    }
                break;
            }
        }
        if (!stillRead) drop[k] = 1;
    }
    for (int c = 0; c < 4; ++c) {
        const uint32_t out = registerRef(VpFile::Output, kFpOutColor, c);
        cp.colorRef[c] = out;
        size_t last = ops.size();
        for (size_t j = 0; j < ops.size(); ++j)
            if (!drop[j] && opWrites(cp, ops[j], out)) last = j;
        if (last == ops.size() || ops[last].fn != kCopyOp) continue;
        const uint32_t s = ops[last].src[0];
        bool overwritten = false;
        for (size_t j = last + 1; j < ops.size(); ++j)
            if (!drop[j] && opWrites(cp, ops[j], s)) overwritten = true;
        if (overwritten) continue;
        cp.colorRef[c] = s;
        drop[last] = 1;
    }
    size_t w = 0;
    for (size_t j = 0; j < ops.size(); ++j)
        if (!drop[j]) ops[w++] = ops[j];
    ops.resize(w);
}

// The CompWise / Scalar / Dot instructions of cp.code as micro-ops; the others as fallbacks.
void buildMicroOps(FpCompiledProgram& cp, FpArith arith) {
    std::vector<uint64_t> constBits;  // slot → bit pattern
    auto constRef = [&](double v) {
        const uint64_t bits = f64Bits(v);
        size_t slot = 0;
        while (slot < constBits.size() && constBits[slot] != bits) ++slot;
        if (slot == constBits.size()) {
            constBits.push_back(bits);
            cp.constLanes.insert(cp.constLanes.end(), kLanes, v);
        }
        return laneRef(kBankConst, slot * kLanes);
    };
    auto auxRef = [&] { return laneRef(kBankAux, size_t(cp.auxSlots++) * kLanes); };
    // Operand component c of o as a lane array: constants from constLanes, negated register
    // components through a negKernel into an auxiliary array (emitted before the
    // instruction's own micro-ops, so it reads the value from before the instruction).
    auto operand = [&](const COperand& o, int c) {
        if (o.isConst[c]) return constRef(o.value[c]);
        const uint32_t ref = registerRef(o.file, o.index, o.comp[c]);
        if (!o.neg[c]) return ref;
        MicroOp m;
        m.fn = kNegOp;
        m.dst = auxRef();
        m.src[0] = ref;
        cp.ops.push_back(m);
        return m.dst;
    };
    for (size_t i = 0; i < cp.code.size(); ++i) {
        const CInstruction& ci = cp.code[i];
        const VpFile dstFile = ci.dstTemp ? VpFile::Temp : VpFile::Output;
        const MicroOp::Fn fn =
            ci.shape == CShape::CompWise || ci.shape == CShape::Scalar || ci.shape == CShape::Dot
                ? kernelFor(arith, ci.op, ci.saturate != 0)
                : nullptr;
        if (fn == nullptr) {
            MicroOp m;
            m.ins = static_cast<uint16_t>(i);
            cp.ops.push_back(m);
            continue;
        }
        if (ci.shape == CShape::CompWise) {
            MicroOp comp[4];
            // A component read after this instruction wrote it: all results go to auxiliary
            // arrays first and are copied at the end (as `step` writes after reading).
            bool deferred = false;
            uint8_t writtenSoFar = 0;
            for (int c = 0; c < 4; ++c) {
                if (((ci.mask >> c) & 1) == 0) continue;
                comp[c].fn = fn;
                for (int s = 0; s < ci.srcCount; ++s) {
                    const COperand& o = ci.src[s];
                    comp[c].src[s] = operand(o, c);
                    if (ci.dstTemp && o.file == VpFile::Temp && o.index == ci.dstIndex &&
                        !o.isConst[c] && !o.neg[c] && ((writtenSoFar >> o.comp[c]) & 1))
                        deferred = true;
                }
                writtenSoFar |= uint8_t(1u << c);
            }
            uint32_t target[4] = {};
            for (int c = 0; c < 4; ++c) {
                if (((ci.mask >> c) & 1) == 0) continue;
                target[c] = registerRef(dstFile, ci.dstIndex, c);
                comp[c].dst = deferred ? auxRef() : target[c];
                cp.ops.push_back(comp[c]);
            }
            if (deferred)
                for (int c = 0; c < 4; ++c) {
                    if (((ci.mask >> c) & 1) == 0) continue;
                    MicroOp m;
                    m.fn = kCopyOp;
                    m.dst = target[c];
                    m.src[0] = comp[c].dst;
                    cp.ops.push_back(m);
                }
            continue;
        }
        // Scalar and Dot: one rounded value into the first written component, copied into
        // the others.  Every lane is read before it is written, so the destination may be a
        // source.
        MicroOp m;
        m.fn = fn;
        if (ci.shape == CShape::Scalar) {
            m.src[0] = operand(ci.src[0], 0);
            if (ci.srcCount > 1) m.src[1] = operand(ci.src[1], 0);
        } else {
            const int nc = ci.op == FpOpcode::DP4 ? 4 : 3;
            for (int c = 0; c < nc; ++c) {
                m.src[c] = operand(ci.src[0], c);
                m.src[4 + c] = operand(ci.src[1], c);
            }
            if (ci.op == FpOpcode::DPH) m.src[7] = operand(ci.src[1], 3);
        }
        int first = -1;
        for (int c = 0; c < 4; ++c) {
            if (((ci.mask >> c) & 1) == 0) continue;
            if (first < 0) {
                first = c;
                m.dst = registerRef(dstFile, ci.dstIndex, c);
                cp.ops.push_back(m);
            } else {
                MicroOp copy;
                copy.fn = kCopyOp;
                copy.dst = registerRef(dstFile, ci.dstIndex, c);
                copy.src[0] = m.dst;
                cp.ops.push_back(copy);
            }
        }
    }
    propagateCopies(cp);
    // Runs of equal kernels become groups (a group runs its micro-ops in program order, so
    // any run may be grouped, across instructions too).
    for (size_t i = 0; i < cp.ops.size();) {
        size_t j = i + 1;
        if (cp.ops[i].fn != nullptr)
            while (j < cp.ops.size() && cp.ops[j].fn == cp.ops[i].fn && j - i < 255) ++j;
        cp.ops[i].group = static_cast<uint8_t>(j - i);
        i = j;
    }
}

// d[k] = roundTo<A>(src[k]) for the four lanes of a quad.  binary32 into binary32 is the
// denormal flush alone: done on the four floats at once (bit mask), then widened.
template <class Real, FpArith A>
inline void loadQuad(const Real* src, double* d) {
#if defined(__SSE2__)
    if constexpr (std::is_same_v<Real, float> && A == FpArith::Binary32) {
        const __m128 f = flushDenormalPs(_mm_loadu_ps(src));
        _mm_storeu_pd(d, _mm_cvtps_pd(f));
        _mm_storeu_pd(d + 2, _mm_cvtps_pd(_mm_movehl_ps(f, f)));
        return;
    }
#endif
    for (int k = 0; k < 4; ++k) d[k] = roundTo<A>(static_cast<double>(src[k]));
}

template <class Real, FpArith A>
struct Interp {
    const DecodedFragmentProgram& prog;
    const std::vector<double>& table;
    const TextureAccess<Real>& tex;
    Scratch& r;
    int n;  // lanes in use (4 per quad)

    void fetch(const VpSrc& s, double dst[4][kLanes]) const {
        for (int c = 0; c < 4; ++c) {
            const uint8_t sel = s.swizzle[c];
            double* d = dst[c];
            if (sel == kSelZero || sel == kSelOne) {
                std::fill_n(d, n, sel == kSelOne ? 1.0 : 0.0);
            } else if (s.file == VpFile::Temp) {
                std::memcpy(d, lanePtr(r.temp, s.index, sel), sizeof(double) * size_t(n));
            } else if (s.file == VpFile::Attrib) {
                std::memcpy(d, lanePtr(r.attrib, s.index, sel), sizeof(double) * size_t(n));
            } else {
                std::fill_n(d, n, table[size_t(s.index) * 4 + sel]);
            }
            if ((s.negate >> c) & 1)
                for (int l = 0; l < n; ++l) d[l] = -d[l];
        }
    }

    // Texture lookup of one instruction over all lanes; res receives texel values.
    void texture(const FpInstruction& ins, double s[4][kLanes], double res[4][kLanes]) const {
        const auto& unit = tex.units[ins.unit];
        const bool complete = unit.texture && unit.texture->target() == ins.target;
        // Texels expand as a fragment program sees them (HILO → (hi, lo, 1, 1);
        // raster/texture.h), whatever consumer the device derived the unit for.
        SamplerParams p = unit.params;
        p.consumer = raster::TexConsumer::FragmentProgram;
        for (int q = 0; q * 4 < n; ++q) {
            const int b = q * 4;
            if (!complete) {
                for (int k = 0; k < 4; ++k) {
                    res[0][b + k] = res[1][b + k] = res[2][b + k] = 0.0;
                    res[3][b + k] = 1.0;
                }
                continue;
            }
            QuadCoords<Real> qc;
            for (int k = 0; k < 4; ++k) {
                double x = s[0][b + k], y = s[1][b + k], z = s[2][b + k];
                if (ins.op == FpOpcode::TXP) {
                    const double w = s[3][b + k];
                    x = roundTo<A>(x / w);
                    y = roundTo<A>(y / w);
                    z = roundTo<A>(z / w);
                }
                qc.s[k] = static_cast<Real>(x);
                qc.t[k] = static_cast<Real>(y);
                qc.r[k] = static_cast<Real>(z);
            }
            QuadColor<Real> out;
            if (ins.op == FpOpcode::TXB && p.minLinear != p.magLinear) {
                // λ' = log2 ρ + bias: magnify iff ρ² ≤ (2^(c − bias))², per fragment.
                const double rho2 = quadRho2<Real>(p, qc);
                for (int k = 0; k < 4; ++k) {
                    double bias = s[3][b + k];
                    bias = bias > kFpMaxLodBias ? kFpMaxLodBias
                                                : (bias < -kFpMaxLodBias ? -kFpMaxLodBias : bias);
                    if (bias != bias) bias = 0.0;
                    const double limit = exp2F64(2.0 * (double(p.magMinSwitch) - bias));
                    const bool magnify = !(rho2 > limit);
                    const auto v =
                        sampleGeneric<Real>(p, *unit.texture, qc.s[k], qc.t[k], qc.r[k],
                                            magnify ? p.magLinear != 0 : p.minLinear != 0);
                    out.r[k] = v[0];
                    out.g[k] = v[1];
                    out.b[k] = v[2];
                    out.a[k] = v[3];
                }
            } else if (tex.generic) {
                tex.sample(ins.unit, qc, out, 0xF, raster::TexConsumer::FragmentProgram);
            } else {
                // What tex.sample does off the generic routine, without copying the unit's
                // sampler for every quad.
                raster::sampleQuad<Real>(p, *unit.texture, qc, out, 0xF);
            }
            for (int k = 0; k < 4; ++k) {
                res[0][b + k] = static_cast<double>(out.r[k]);
                res[1][b + k] = static_cast<double>(out.g[k]);
                res[2][b + k] = static_cast<double>(out.b[k]);
                res[3][b + k] = static_cast<double>(out.a[k]);
            }
        }
    }

    // One instruction the generic way: every source fetched in full (swizzle, negation),
    // all four result components computed, then rounded and written under the mask.
    void step(const FpInstruction& ins, double s[3][4][kLanes], double res[4][kLanes],
              uint64_t& kill) const {
        {
            for (int i = 0; i < ins.srcCount; ++i) fetch(ins.src[i], s[i]);
            uint8_t mask = ins.dst.mask;
            auto each = [&](auto f) {
                for (int c = 0; c < 4; ++c)
                    for (int l = 0; l < n; ++l) res[c][l] = f(c, l);
            };
            auto scalar = [&](auto f) {
                for (int l = 0; l < n; ++l) res[0][l] = res[1][l] = res[2][l] = res[3][l] = f(l);
            };
            switch (ins.op) {
                case FpOpcode::MOV:
                case FpOpcode::SWZ:
                    each([&](int c, int l) { return s[0][c][l]; });
                    break;
                case FpOpcode::ABS:
                    each([&](int c, int l) { return absBits(s[0][c][l]); });
                    break;
                case FpOpcode::ADD:
                    each([&](int c, int l) { return s[0][c][l] + s[1][c][l]; });
                    break;
                case FpOpcode::SUB:
                    each([&](int c, int l) { return s[0][c][l] - s[1][c][l]; });
                    break;
                case FpOpcode::MUL:
                    each([&](int c, int l) { return s[0][c][l] * s[1][c][l]; });
                    break;
                case FpOpcode::MAD:
                    each([&](int c, int l) { return s[0][c][l] * s[1][c][l] + s[2][c][l]; });
                    break;
                case FpOpcode::LRP:
                    each([&](int c, int l) {
                        const double a = s[0][c][l];
                        return a * s[1][c][l] + (1.0 - a) * s[2][c][l];
                    });
                    break;
                case FpOpcode::CMP:
                    each([&](int c, int l) { return s[0][c][l] < 0.0 ? s[1][c][l] : s[2][c][l]; });
                    break;
                case FpOpcode::MIN:
                    each([&](int c, int l) {
                        return s[0][c][l] > s[1][c][l] ? s[1][c][l] : s[0][c][l];
                    });
                    break;
                case FpOpcode::MAX:
                    each([&](int c, int l) {
                        return s[0][c][l] > s[1][c][l] ? s[0][c][l] : s[1][c][l];
                    });
                    break;
                case FpOpcode::SLT:
                    each([&](int c, int l) { return s[0][c][l] < s[1][c][l] ? 1.0 : 0.0; });
                    break;
                case FpOpcode::SGE:
                    each([&](int c, int l) { return s[0][c][l] >= s[1][c][l] ? 1.0 : 0.0; });
                    break;
                case FpOpcode::FLR:
                    each([&](int c, int l) { return floorF64(s[0][c][l]); });
                    break;
                case FpOpcode::FRC:
                    each([&](int c, int l) { return s[0][c][l] - floorF64(s[0][c][l]); });
                    break;
                case FpOpcode::DP3:
                case FpOpcode::DP4:
                case FpOpcode::DPH:
                    scalar([&](int l) {
                        double acc = s[0][0][l] * s[1][0][l];
                        acc = acc + s[0][1][l] * s[1][1][l];
                        acc = acc + s[0][2][l] * s[1][2][l];
                        if (ins.op == FpOpcode::DP4) acc = acc + s[0][3][l] * s[1][3][l];
                        if (ins.op == FpOpcode::DPH) acc = acc + s[1][3][l];
                        return acc;
                    });
                    break;
                case FpOpcode::DST:
                    for (int l = 0; l < n; ++l) {
                        res[0][l] = 1.0;
                        res[1][l] = s[0][1][l] * s[1][1][l];
                        res[2][l] = s[0][2][l];
                        res[3][l] = s[1][3][l];
                    }
                    break;
                case FpOpcode::XPD:
                    for (int l = 0; l < n; ++l) {
                        auto a = [&](int c) { return s[0][c][l]; };
                        auto b = [&](int c) { return s[1][c][l]; };
                        res[0][l] = a(1) * b(2) - a(2) * b(1);
                        res[1][l] = a(2) * b(0) - a(0) * b(2);
                        res[2][l] = a(0) * b(1) - a(1) * b(0);
                    }
                    mask &= 0x7;  // w undefined: the destination keeps its w
                    break;
                case FpOpcode::LIT:
                    for (int l = 0; l < n; ++l) {
                        constexpr double kLimit = 127.99609375;  // 128 − 1/256
                        const double x = s[0][0][l] > 0.0 ? s[0][0][l] : 0.0;
                        const double y = s[0][1][l] > 0.0 ? s[0][1][l] : 0.0;
                        double w = s[0][3][l];
                        w = w < -kLimit ? -kLimit : (w > kLimit ? kLimit : w);
                        res[0][l] = 1.0;
                        res[1][l] = x;
                        res[2][l] = x > 0.0 ? (w == 0.0 ? 1.0 : fpPow(y, w)) : 0.0;
                        res[3][l] = 1.0;
                    }
                    break;
                case FpOpcode::RCP:
                    scalar([&](int l) { return fpRcp(s[0][0][l]); });
                    break;
                case FpOpcode::RSQ:
                    scalar([&](int l) { return fpRsq(s[0][0][l]); });
                    break;
                case FpOpcode::EX2:
                    scalar([&](int l) { return fpEx2(s[0][0][l]); });
                    break;
                case FpOpcode::LG2:
                    scalar([&](int l) { return fpLg2(s[0][0][l]); });
                    break;
                case FpOpcode::POW:
                    scalar([&](int l) { return fpPow(s[0][0][l], s[1][0][l]); });
                    break;
                case FpOpcode::SIN:
                    scalar([&](int l) { return fpSin(s[0][0][l]); });
                    break;
                case FpOpcode::COS:
                    scalar([&](int l) { return fpCos(s[0][0][l]); });
                    break;
                case FpOpcode::SCS:
                    for (int l = 0; l < n; ++l) fpSinCos(s[0][0][l], res[1][l], res[0][l]);
                    mask &= 0x3;  // z, w undefined: the destination keeps them
                    break;
                case FpOpcode::TEX:
                case FpOpcode::TXP:
                case FpOpcode::TXB:
                    texture(ins, s[0], res);
                    break;
                case FpOpcode::KIL:
                    for (int l = 0; l < n; ++l)
                        if (s[0][0][l] < 0.0 || s[0][1][l] < 0.0 || s[0][2][l] < 0.0 ||
                            s[0][3][l] < 0.0)
                            kill |= uint64_t{1} << l;
                    return;
            }
            double* dstBase = ins.dst.file == VpFile::Temp ? r.temp : r.out;
            for (int c = 0; c < 4; ++c) {
                if (((mask >> c) & 1) == 0) continue;
                double* d = lanePtr(dstBase, ins.dst.index, c);
                if (ins.saturate) {
                    for (int l = 0; l < n; ++l) d[l] = saturate(roundTo<A>(res[c][l]));
                } else {
                    for (int l = 0; l < n; ++l) d[l] = roundTo<A>(res[c][l]);
                }
            }
        }
    }

    // Component c of a compiled operand as a lane array: the register's own lanes when it
    // is read as is, else `buf` filled with the constant or the negated lanes.
    const double* view(const COperand& o, int c, double* buf) const {
        if (o.isConst[c]) {
            std::fill_n(buf, n, o.value[c]);
            return buf;
        }
        const double* p = lanePtr(o.file == VpFile::Temp ? r.temp : r.attrib, o.index, o.comp[c]);
        if (!o.neg[c]) return p;
        for (int l = 0; l < n; ++l) buf[l] = -p[l];
        return buf;
    }

    // Where a compiled TEX / TXP writes: the written components' lane arrays, texels rounded
    // into the register format (and saturated under _SAT) as `step` writes them.
    struct TexDst {
        double* d[4] = {nullptr, nullptr, nullptr, nullptr};
        bool sat = false;
        void put(int c, int b, const Real* v) const {
            if (d[c] == nullptr) return;
            loadQuad<Real, A>(v, d[c] + b);  // roundTo<A>
            if (sat)
                for (int k = 0; k < 4; ++k) d[c][b + k] = saturate(d[c][b + k]);
        }
        void putQuad(int b, const QuadColor<Real>& out) const {
            put(0, b, out.r);
            put(1, b, out.g);
            put(2, b, out.b);
            put(3, b, out.a);
        }
    };
    TexDst texDst(const CInstruction& ci) const {
        TexDst t;
        double* dstBase = ci.dstTemp ? r.temp : r.out;
        for (int c = 0; c < 4; ++c)
            if ((ci.mask >> c) & 1) t.d[c] = lanePtr(dstBase, ci.dstIndex, c);
        t.sat = ci.saturate != 0;
        return t;
    }

    // The source operand of a compiled TEX / TXP as lane arrays (x, y, z; w for TXP only).
    struct TexCoordLanes {
        const double* x;
        const double* y;
        const double* z;
        const double* w;
        bool projective;
        // Quad b's coordinates as `texture` forms them (TXP: each divided by q, rounded).
        void quad(int b, QuadCoords<Real>& qc) const {
#if defined(__SSE2__)
            if constexpr (std::is_same_v<Real, float>) {
                if (!projective) {  // static_cast<float> four lanes at a time (cvtpd2ps)
                    auto narrow = [b](const double* p, float* out) {
                        _mm_storeu_ps(out, _mm_movelh_ps(_mm_cvtpd_ps(_mm_loadu_pd(p + b)),
                                                         _mm_cvtpd_ps(_mm_loadu_pd(p + b + 2))));
                    };
                    narrow(x, qc.s);
                    narrow(y, qc.t);
                    narrow(z, qc.r);
                    return;
                }
            }
#endif
            for (int k = 0; k < 4; ++k) {
                double cx = x[b + k], cy = y[b + k], cz = z[b + k];
                if (projective) {
                    const double q = w[b + k];
                    cx = roundTo<A>(cx / q);
                    cy = roundTo<A>(cy / q);
                    cz = roundTo<A>(cz / q);
                }
                qc.s[k] = static_cast<Real>(cx);
                qc.t[k] = static_cast<Real>(cy);
                qc.r[k] = static_cast<Real>(cz);
            }
        }
    };
    TexCoordLanes texCoords(const CInstruction& ci, double buf[4][kLanes]) const {
        const bool projective = ci.op == FpOpcode::TXP;
        return {view(ci.src[0], 0, buf[0]), view(ci.src[0], 1, buf[1]), view(ci.src[0], 2, buf[2]),
                projective ? view(ci.src[0], 3, buf[3]) : nullptr, projective};
    }

    // TEX / TXP as `texture` and `step` compute them, with the coordinates read in place
    // and the texels rounded straight into the written components, quad by quad (a quad
    // reads only its own lanes, so a destination that is also the source is safe).
    void textureCompiled(const CInstruction& ci, double buf[4][kLanes]) const {
        const auto& unit = tex.units[ci.unit];
        const TexDst dst = texDst(ci);
        if (!unit.texture || unit.texture->target() != ci.target) {
            const Real zero[4] = {0, 0, 0, 0}, one[4] = {1, 1, 1, 1};
            for (int b = 0; b < n; b += 4)
                for (int c = 0; c < 4; ++c) dst.put(c, b, c == 3 ? one : zero);
            return;
        }
        SamplerParams p = unit.params;
        p.consumer = raster::TexConsumer::FragmentProgram;
        const TexCoordLanes co = texCoords(ci, buf);
        for (int b = 0; b < n; b += 4) {
            QuadCoords<Real> qc;
            co.quad(b, qc);
            QuadColor<Real> out;
            raster::sampleQuad<Real>(p, *unit.texture, qc, out, 0xF);
            dst.putQuad(b, out);
        }
    }

    // Two consecutive lookups a, b marked pairNext (same source, same opcode and target,
    // a's destination not b's source) when both units hold complete HILO16 textures that
    // raster::hilo16PairApplies to: the coordinates are formed once per quad and the filter
    // setup is shared (raster::sampleTrilinearHilo16Pair, bit-identical to the two
    // sampleQuad calls textureCompiled makes). a's texels are written before b's, as in
    // program order; b's coordinates are read before either write, which is what b reads
    // unfused too (a does not write them). Returns false (nothing done) otherwise.
    bool texturePairCompiled(const CInstruction& a, const CInstruction& b,
                             double buf[4][kLanes]) const {
        if constexpr (!std::is_same_v<Real, float>) {
            (void)a;
            (void)b;
            (void)buf;
            return false;
        } else {
            const auto& ua = tex.units[a.unit];
            const auto& ub = tex.units[b.unit];
            if (!ua.texture || ua.texture->target() != a.target || !ub.texture ||
                ub.texture->target() != b.target)
                return false;
            SamplerParams pa = ua.params, pb = ub.params;
            pa.consumer = raster::TexConsumer::FragmentProgram;
            pb.consumer = raster::TexConsumer::FragmentProgram;
            if (!raster::hilo16PairApplies(pa, pb)) return false;
            const TexDst da = texDst(a), db = texDst(b);
            const TexCoordLanes co = texCoords(a, buf);
            for (int q = 0; q < n; q += 4) {
                QuadCoords<float> qc;
                co.quad(q, qc);
                QuadColor<float> oa, ob;
                raster::sampleTrilinearHilo16Pair(pa, *ua.texture, pb, *ub.texture, qc, oa, ob);
                da.putQuad(q, oa);
                db.putQuad(q, ob);
            }
            return true;
        }
    }

    uint64_t executeCompiled(const FpCompiledProgram& cp) const {
        double s[3][4][kLanes];
        double res[4][kLanes];
        uint64_t kill = 0;
        const Banks banks{{r.attrib, r.temp, r.out, nullptr, r.aux},
                          {r.attrib, r.temp, r.out, cp.constLanes.data(), r.aux}};
        for (size_t j = 0; j < cp.ops.size(); ++j) {
            const MicroOp& m = cp.ops[j];
            if (m.fn != nullptr) {
                m.fn(m, banks, n);
                j += m.group - 1u;
                continue;
            }
            const CInstruction& ci = cp.code[m.ins];
            if (ci.shape != CShape::Tex) {
                step(prog.code[m.ins], s, res, kill);
                continue;
            }
            // A Tex instruction is a single micro-op, so the next one is instruction ins + 1.
            if (ci.pairNext && texturePairCompiled(ci, cp.code[size_t(m.ins) + 1], s[0])) {
                ++j;
                continue;
            }
            textureCompiled(ci, s[0]);
        }
        return kill;
    }

    uint64_t execute() const {
        double s[3][4][kLanes];
        double res[4][kLanes];
        uint64_t kill = 0;
        for (const FpInstruction& ins : prog.code) step(ins, s, res, kill);
        return kill;
    }
};

// The lane array of a micro-op reference (bank, offset) in this thread's register file.
inline const double* laneAt(const Scratch& r, const FpCompiledProgram& cp, uint32_t ref) {
    const double* base[5] = {r.attrib, r.temp, r.out, cp.constLanes.data(), r.aux};
    return base[ref >> kBankShift] + (ref & kOffsetMask);
}

// result.color component c's lanes after a pass (the compiled routine may leave them in the
// register they were copied from).
inline const double* colorLanes(const Scratch& r, const FpCompiledProgram* compiled, int c) {
    return compiled ? laneAt(r, *compiled, compiled->colorRef[size_t(c)])
                    : lanePtr(r.out, kFpOutColor, c);
}

// One pass of the program over nq quads of lanes (≤ kQuadBatch): src(a, c, q) gives the four
// lanes of attribute a, component c of quad q; emit(r, kill) takes the outputs.
// compiled == nullptr: the generic interpreter (`step` per instruction, every attribute
// component loaded); else the compiled routine.
template <class Real, FpArith A, class Src, class Emit>
void runPass(const DecodedFragmentProgram& prog, const FpCompiledProgram* compiled,
             const std::vector<double>& table, size_t nq, const TextureAccess<Real>& tex,
             const Src& src, const Emit& emit) {
    Scratch& r = tScratch;
    r.ensure(prog.tempsUsed, compiled ? compiled->auxSlots : 0);
    const int n = static_cast<int>(nq * 4);
    for (int a = 0; a < kFpAttribs; ++a) {
        if (((prog.attribsRead >> a) & 1) == 0) continue;
        const uint8_t comps = compiled ? compiled->attribComps[size_t(a)] : 0xF;
        for (int c = 0; c < 4; ++c) {
            if (((comps >> c) & 1) == 0) continue;
            double* d = lanePtr(r.attrib, a, c);
            for (size_t q = 0; q < nq; ++q) loadQuad<Real, A>(src(a, c, q), d + q * 4);
        }
    }
    for (int t = 0; t < prog.tempsUsed; ++t) {
        const uint8_t zero = compiled ? compiled->tempZero[size_t(t)] : 0xF;
        for (int c = 0; c < 4; ++c)
            if ((zero >> c) & 1) std::fill_n(lanePtr(r.temp, t, c), n, 0.0);
    }
    const uint8_t colorFill = compiled ? uint8_t(~compiled->colorWritten & 0xF) : 0xF;
    for (int c = 0; c < 4; ++c)
        if ((colorFill >> c) & 1)
            std::fill_n(lanePtr(r.out, kFpOutColor, c), n, c == 3 ? 1.0 : 0.0);
    if (prog.writesDepth) {
        double* dz = lanePtr(r.out, kFpOutDepth, 2);
        for (size_t q = 0; q < nq; ++q)
            for (int k = 0; k < 4; ++k)
                dz[q * 4 + size_t(k)] = static_cast<double>(src(kFpAttribPosition, 2, q)[k]);
    }
    const Interp<Real, A> in{prog, table, tex, r, n};
    const uint64_t kill = compiled ? in.executeCompiled(*compiled) : in.execute();
    emit(r, kill);
}

template <class Real, FpArith A>
void runBatch(const DecodedFragmentProgram& prog, const FpCompiledProgram* compiled,
              const std::vector<double>& table, std::span<const FragmentQuad<Real>> quads,
              const TextureAccess<Real>& tex, std::span<FragmentResult<Real>> results) {
    for (size_t q0 = 0; q0 < quads.size(); q0 += kQuadBatch) {
        const size_t nq = std::min<size_t>(kQuadBatch, quads.size() - q0);
        auto src = [&](int a, int c, size_t q) -> const Real* {
            const FragmentQuad<Real>& fq = quads[q0 + q];
            return a == kFpAttribPosition ? fq.pos[c] : fq.v[a][c];
        };
        auto emit = [&](const Scratch& r, uint64_t kill) {
            for (size_t q = 0; q < nq; ++q) {
                FragmentResult<Real>& res = results[q0 + q];
                Real* col[4] = {res.color.r, res.color.g, res.color.b, res.color.a};
                for (int c = 0; c < 4; ++c) {
                    const double* s = colorLanes(r, compiled, c);
                    for (int k = 0; k < 4; ++k) col[c][k] = static_cast<Real>(s[q * 4 + size_t(k)]);
                }
                if (prog.writesDepth) {
                    const double* dz = lanePtr(r.out, kFpOutDepth, 2);
                    for (int k = 0; k < 4; ++k)
                        res.depth[k] = static_cast<Real>(saturate(dz[q * 4 + size_t(k)]));
                }
                res.kill = static_cast<uint32_t>((kill >> (q * 4)) & 0xF);
            }
        };
        runPass<Real, A>(prog, compiled, table, nq, tex, src, emit);
    }
}

// The same on packed lanes (FragmentStage::runLanes): one pass, no quad records.
template <class Real, FpArith A>
void runLaneBatch(const DecodedFragmentProgram& prog, const FpCompiledProgram* compiled,
                  const std::vector<double>& table, const FragmentLanes<Real>& in,
                  const TextureAccess<Real>& tex, LaneResults<Real>& out) {
    const size_t nq = size_t(in.n) / 4;
    auto src = [&](int a, int c, size_t q) -> const Real* {
        return (a == kFpAttribPosition ? in.pos[c] : in.v[a][c]) + q * 4;
    };
    auto emit = [&](const Scratch& r, uint64_t kill) {
        for (int c = 0; c < 4; ++c) {
            const double* s = colorLanes(r, compiled, c);
            for (int l = 0; l < in.n; ++l) out.color[c][l] = static_cast<Real>(s[l]);
        }
        if (prog.writesDepth) {
            const double* dz = lanePtr(r.out, kFpOutDepth, 2);
            for (int l = 0; l < in.n; ++l) out.depth[l] = static_cast<Real>(saturate(dz[l]));
        }
        out.kill = kill;
    };
    runPass<Real, A>(prog, compiled, table, nq, tex, src, emit);
}

}  // namespace

FragmentProgramStage::FragmentProgramStage(const FragmentProgram& program, const FpEnvironment& env,
                                           const FragmentKnobs& knobs,
                                           const VpMatrixState& matrices,
                                           const VpStateVectors& stateVectors)
    : decoded_(std::make_shared<const DecodedFragmentProgram>(program.decoded())),
      arith_(program.decoded().hint == FpPrecisionHint::Fastest ? knobs.fastest : knobs.arith) {
    const DecodedFragmentProgram& d = *decoded_;
    table_.assign(d.params.size() * 4, 0.0);
    for (size_t i = 0; i < d.params.size(); ++i) {
        const VpParamBinding& b = d.params[i];
        VpVec4 v{};
        switch (b.kind) {
            case VpParamBinding::Kind::Constant:
                v = b.value;
                break;
            case VpParamBinding::Kind::Env:
                v = env.all()[b.index];
                break;
            case VpParamBinding::Kind::Local:
                v = program.locals()[b.index];
                break;
            case VpParamBinding::Kind::MatrixRow:
                v = matrices.get(b.matrix, b.index, b.transform)[b.row];
                break;
            case VpParamBinding::Kind::StateVector: {
                const auto it = stateVectors.find(b.stateKey);
                if (it == stateVectors.end())
                    TETRAST_UNSUPPORTED(b.stateKey + " (the device did not supply this state)");
                v = it->second;
                break;
            }
        }
        for (size_t c = 0; c < 4; ++c) table_[i * 4 + c] = roundAny(arith_, v[c]);
    }
    compiled_ = compileProgram(d, table_, arith_);
}

FragmentProgramStage::~FragmentProgramStage() = default;

VaryingSpec FragmentProgramStage::inputs() const {
    VaryingSpec s;
    s.groups = uint16_t(decoded_->attribsRead & ((1u << kVaryingGroups) - 1));
    s.linear = 0;      // perspective-correct (GL eq. 3.6)
    s.projective = 0;  // fragment.texcoord is (s, t, r, q); TXP divides
    return s;
}

template <class Real>
void FragmentProgramStage::runT(std::span<const FragmentQuad<Real>> quads,
                                const TextureAccess<Real>& tex,
                                std::span<FragmentResult<Real>> results) const {
    // The device's generic routine (fast paths off) runs the generic interpreter too.
    const FpCompiledProgram* cp = tex.generic ? nullptr : compiled_.get();
    withArith(arith_, [&](auto A) {
        runBatch<Real, decltype(A)::value>(*decoded_, cp, table_, quads, tex, results);
    });
}

void FragmentProgramStage::run(std::span<const FragmentQuad<float>> quads,
                               const TextureAccess<float>& tex,
                               std::span<FragmentResult<float>> results) const {
    runT<float>(quads, tex, results);
}

void FragmentProgramStage::run(std::span<const FragmentQuad<double>> quads,
                               const TextureAccess<double>& tex,
                               std::span<FragmentResult<double>> results) const {
    runT<double>(quads, tex, results);
}

template <class Real>
void FragmentProgramStage::runLanesT(const FragmentLanes<Real>& in, const TextureAccess<Real>& tex,
                                     LaneResults<Real>& out) const {
    const FpCompiledProgram* cp = tex.generic ? nullptr : compiled_.get();
    withArith(arith_, [&](auto A) {
        runLaneBatch<Real, decltype(A)::value>(*decoded_, cp, table_, in, tex, out);
    });
}

void FragmentProgramStage::runLanes(const FragmentLanes<float>& in, const TextureAccess<float>& tex,
                                    LaneResults<float>& out) const {
    runLanesT<float>(in, tex, out);
}

void FragmentProgramStage::runLanes(const FragmentLanes<double>& in,
                                    const TextureAccess<double>& tex,
                                    LaneResults<double>& out) const {
    runLanesT<double>(in, tex, out);
}

namespace {
template <class Real>
FpOneResult runOnce(const FragmentProgramStage& stage,
                    const std::array<VpVec4, kFpAttribs>& attribs, const TextureAccess<Real>& tex) {
    FragmentQuad<Real> q{};
    q.mask = 0xF;
    for (int k = 0; k < 4; ++k) {
        for (int c = 0; c < 4; ++c) {
            q.pos[c][k] = static_cast<Real>(attribs[kFpAttribPosition][size_t(c)]);
            for (int g = 0; g < kVaryingGroups; ++g)
                q.v[g][c][k] = static_cast<Real>(attribs[size_t(g)][size_t(c)]);
        }
    }
    FragmentResult<Real> r{};
    stage.run(std::span<const FragmentQuad<Real>>(&q, 1), tex,
              std::span<FragmentResult<Real>>(&r, 1));
    FpOneResult out;
    out.color = {static_cast<double>(r.color.r[0]), static_cast<double>(r.color.g[0]),
                 static_cast<double>(r.color.b[0]), static_cast<double>(r.color.a[0])};
    out.depth =
        stage.writesDepth() ? static_cast<double>(r.depth[0]) : static_cast<double>(q.pos[2][0]);
    out.killed = (r.kill & 1u) != 0;
    return out;
}
}  // namespace

FpOneResult runFragmentOnce(const FragmentProgramStage& stage,
                            const std::array<VpVec4, kFpAttribs>& attribs,
                            const TextureAccess<double>& tex) {
    return runOnce<double>(stage, attribs, tex);
}

FpOneResult runFragmentOnce(const FragmentProgramStage& stage,
                            const std::array<VpVec4, kFpAttribs>& attribs,
                            const TextureAccess<float>& tex) {
    return runOnce<float>(stage, attribs, tex);
}

}  // namespace tetrast::pipeline
