// Batch interpreter for decoded vertex programs (see vertex_program.h for the arithmetic).
// One decoded program runs over chunks of kLanes vertices; every register component is an
// array over the lanes (SoA).  The ALU is a policy class per (number format, rounding,
// special-value rules); the generic loop is the specification and is instantiated six times.
#include "pipeline/vertex_program.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <type_traits>

#include "core/error.h"
#include "core/parallel.h"
#include "pipeline/fixed_function.h"
#include "raster/fp32.h"
#include "raster/fp32_nan.h"

namespace tetrast::pipeline {

using namespace tetrast::raster;

const char* opcodeName(VpOpcode op) {
    static constexpr const char* kNames[] = {"ABS", "ADD", "ARL", "DP3", "DP4", "DPH", "DST",
                                             "EX2", "EXP", "FLR", "FRC", "LG2", "LIT", "LOG",
                                             "MAD", "MAX", "MIN", "MOV", "MUL", "POW", "RCC",
                                             "RCP", "RSQ", "SGE", "SLT", "SUB", "SWZ", "XPD"};
    return kNames[static_cast<size_t>(op)];
}

const char* outputName(int out) {
    static constexpr const char* kNames[kVpOutputs] = {"HPOS", "COL0", "COL1", "BFC0", "BFC1",
                                                       "FOGC", "PSIZ", "TEX0", "TEX1", "TEX2",
                                                       "TEX3", "TEX4", "TEX5", "TEX6", "TEX7"};
    return kNames[out];
}

const char* arbOutputName(int out) {
    static constexpr const char* kNames[kVpOutputs] = {"result.position",
                                                       "result.color",
                                                       "result.color.secondary",
                                                       "result.color.back",
                                                       "result.color.back.secondary",
                                                       "result.fogcoord",
                                                       "result.pointsize",
                                                       "result.texcoord[0]",
                                                       "result.texcoord[1]",
                                                       "result.texcoord[2]",
                                                       "result.texcoord[3]",
                                                       "result.texcoord[4]",
                                                       "result.texcoord[5]",
                                                       "result.texcoord[6]",
                                                       "result.texcoord[7]"};
    return kNames[out];
}

const char* attribName(int attrib) {
    static constexpr const char* kNames[kVpAttribs] = {
        "OPOS", "WGHT", "NRML", "COL0", "COL1", "FOGC", "6",    "7",
        "TEX0", "TEX1", "TEX2", "TEX3", "TEX4", "TEX5", "TEX6", "TEX7"};
    return kNames[attrib];
}

// ---- disassembly ---------------------------------------------------------------------------
namespace {

std::string srcText(const DecodedVertexProgram& p, const VpSrc& s, bool swz) {
    static constexpr char kComp[] = "xyzw01";
    const bool arb = p.isArb();
    std::string reg;
    switch (s.file) {
        case VpFile::Temp:
            reg = fmt::format("R{}", s.index);
            break;
        case VpFile::Attrib:
            reg = arb ? fmt::format("vertex.attrib[{}]", s.index) : fmt::format("v[{}]", s.index);
            break;
        case VpFile::Param:
            reg = arb ? fmt::format("p[{}]", s.index) : fmt::format("c[{}]", s.index);
            break;
        case VpFile::ParamRel: {
            const std::string base = arb ? fmt::format("p{}", s.index) : std::string("c");
            reg = s.offset == 0 ? fmt::format("{}[A0.x]", base)
                                : fmt::format("{}[A0.x {} {}]", base, s.offset < 0 ? '-' : '+',
                                              std::abs(int(s.offset)));
            break;
        }
        default:
            reg = "?";
    }
    const bool allNeg = s.negate == 0xF;
    if (!swz) {  // SWZ: components listed separately
        std::string out = reg;
        for (int c = 0; c < 4; ++c)
            out += fmt::format(", {}{}", ((s.negate >> c) & 1) ? "-" : "", kComp[s.swizzle[c]]);
        return out;
    }
    std::string sw;
    const bool identity = s.swizzle[0] == kSelX && s.swizzle[1] == kSelY && s.swizzle[2] == kSelZ &&
                          s.swizzle[3] == kSelW;
    const bool replicate = s.swizzle[0] == s.swizzle[1] && s.swizzle[1] == s.swizzle[2] &&
                           s.swizzle[2] == s.swizzle[3];
    if (replicate) {
        sw = fmt::format(".{}", kComp[s.swizzle[0]]);
    } else if (!identity) {
        sw = ".";
        for (int c = 0; c < 4; ++c) sw += kComp[s.swizzle[c]];
    }
    return (allNeg ? "-" : "") + reg + sw;
}

std::string dstText(const DecodedVertexProgram& p, const VpDst& d) {
    std::string reg;
    switch (d.file) {
        case VpFile::Temp:
            reg = fmt::format("R{}", d.index);
            break;
        case VpFile::Output:
            reg = p.isArb() ? std::string(arbOutputName(d.index))
                            : fmt::format("o[{}]", outputName(d.index));
            break;
        case VpFile::Param:
            reg = fmt::format("c[{}]", d.index);
            break;
        case VpFile::Address:
            return "A0.x";
        default:
            reg = "?";
    }
    if (d.mask != 0xF) {
        reg += '.';
        for (int c = 0; c < 4; ++c)
            if ((d.mask >> c) & 1) reg += "xyzw"[c];
    }
    return reg;
}

}  // namespace

std::string disassemble(const DecodedVertexProgram& p) {
    std::string out;
    switch (p.language) {
        case VpLanguage::NV10:
            out = "!!VP1.0\n";
            break;
        case VpLanguage::NV11:
            out = "!!VP1.1\n";
            break;
        case VpLanguage::NVState10:
            out = "!!VSP1.0\n";
            break;
        case VpLanguage::ARB10:
            out = "!!ARBvp1.0\n";
            break;
    }
    if (p.positionInvariant)
        out += p.isArb() ? "OPTION ARB_position_invariant;\n" : "OPTION NV_position_invariant;\n";
    for (size_t i = 0; i < p.params.size(); ++i) {
        const VpParamBinding& b = p.params[i];
        std::string what;
        switch (b.kind) {
            case VpParamBinding::Kind::Constant:
                what = fmt::format("{{{}, {}, {}, {}}}", b.value[0], b.value[1], b.value[2],
                                   b.value[3]);
                break;
            case VpParamBinding::Kind::Env:
                what = fmt::format("program.env[{}]", b.index);
                break;
            case VpParamBinding::Kind::Local:
                what = fmt::format("program.local[{}]", b.index);
                break;
            case VpParamBinding::Kind::MatrixRow: {
                static constexpr const char* kMat[] = {"?",   "modelview", "projection",
                                                       "mvp", "texture",   "program"};
                static constexpr const char* kTf[] = {"", ".inverse", ".transpose", ".invtrans"};
                const bool unit = b.matrix == VpMatrix::Texture || b.matrix == VpMatrix::Program;
                what = fmt::format("state.matrix.{}{}{}.row[{}]", kMat[size_t(b.matrix)],
                                   unit ? fmt::format("[{}]", b.index) : std::string(),
                                   kTf[size_t(b.transform)], b.row);
                break;
            }
            case VpParamBinding::Kind::StateVector:
                what = b.stateKey;
                break;
        }
        out += fmt::format("# slot {}: {}\n", i, what);
    }
    for (const VpInstruction& ins : p.code) {
        out += opcodeName(ins.op);
        out += ' ';
        out += dstText(p, ins.dst);
        for (int i = 0; i < ins.srcCount; ++i)
            out += ", " + srcText(p, ins.src[i], ins.op != VpOpcode::SWZ);
        out += ";\n";
    }
    out += "END\n";
    return out;
}

// ---- matrices ---------------------------------------------------------------------------

VpMat4 identityMat4() {
    VpMat4 m{};
    for (size_t i = 0; i < 4; ++i) m[i][i] = 1.0;
    return m;
}

VpMat4 multiply(const VpMat4& a, const VpMat4& b) {
    VpMat4 r{};
    for (size_t i = 0; i < 4; ++i)
        for (size_t j = 0; j < 4; ++j) {
            double s = 0.0;
            for (size_t k = 0; k < 4; ++k) s += a[i][k] * b[k][j];
            r[i][j] = s;
        }
    return r;
}

VpMat4 transpose(const VpMat4& m) {
    VpMat4 r{};
    for (size_t i = 0; i < 4; ++i)
        for (size_t j = 0; j < 4; ++j) r[i][j] = m[j][i];
    return r;
}

VpMat4 inverse(const VpMat4& m) {
    VpMat4 a = m;
    VpMat4 inv = identityMat4();
    for (size_t col = 0; col < 4; ++col) {
        size_t piv = col;
        for (size_t r = col + 1; r < 4; ++r)
            if (std::abs(a[r][col]) > std::abs(a[piv][col])) piv = r;
        if (a[piv][col] == 0.0) return VpMat4{};
        std::swap(a[piv], a[col]);
        std::swap(inv[piv], inv[col]);
        const double d = a[col][col];
        for (size_t j = 0; j < 4; ++j) {
            a[col][j] /= d;
            inv[col][j] /= d;
        }
        for (size_t r = 0; r < 4; ++r) {
            if (r == col) continue;
            const double f = a[r][col];
            if (f == 0.0) continue;
            for (size_t j = 0; j < 4; ++j) {
                a[r][j] -= f * a[col][j];
                inv[r][j] -= f * inv[col][j];
            }
        }
    }
    return inv;
}

VpMat4 VpMatrixState::get(VpMatrix which, int unit, VpMatrixTransform tf) const {
    VpMat4 m;
    switch (which) {
        case VpMatrix::Modelview:
            m = modelview;
            break;
        case VpMatrix::Projection:
            m = projection;
            break;
        case VpMatrix::Mvp:
            m = mvp();
            break;
        case VpMatrix::Texture:
            m = texture.at(static_cast<size_t>(unit));
            break;
        case VpMatrix::Program:
            m = program.at(static_cast<size_t>(unit));
            break;
        case VpMatrix::None:
            return VpMat4{};
    }
    switch (tf) {
        case VpMatrixTransform::Identity:
            return m;
        case VpMatrixTransform::Inverse:
            return inverse(m);
        case VpMatrixTransform::Transpose:
            return transpose(m);
        case VpMatrixTransform::InverseTranspose:
            return transpose(inverse(m));
    }
    return m;
}

// ---- parameters ---------------------------------------------------------------------------

VpParameterState::VpParameterState() = default;

void VpParameterState::set(int index, const VpVec4& v) {
    if (index < 0 || index >= kVpParams)
        throw InputError(fmt::format("program parameter c[{}] out of range (0..95)", index));
    c_[static_cast<size_t>(index)] = v;
}

void VpParameterState::trackMatrix(int address, VpMatrix matrix, int unit,
                                   VpMatrixTransform transform) {
    if (address < 0 || address >= kVpParams || address % 4 != 0)
        throw InputError(
            fmt::format("TrackMatrixNV address {} must be a multiple of 4 in 0..92", address));
    const int limit = matrix == VpMatrix::Texture ? kVpTextureUnits : kVpProgramMatrices;
    if ((matrix == VpMatrix::Texture || matrix == VpMatrix::Program) && (unit < 0 || unit >= limit))
        throw InputError(
            fmt::format("TrackMatrixNV matrix unit {} out of range (0..{})", unit, limit - 1));
    track_[static_cast<size_t>(address / 4)] = {matrix, unit, transform};
}

void VpParameterState::updateTracked(const VpMatrixState& matrices) {
    for (size_t b = 0; b < track_.size(); ++b) {
        const Track& t = track_[b];
        if (t.matrix == VpMatrix::None) continue;
        const VpMat4 m = matrices.get(t.matrix, t.unit, t.transform);
        for (size_t r = 0; r < 4; ++r) c_[b * 4 + r] = m[r];  // row-wise
    }
}

void VpParameterState::applyStateProgramResult(const std::bitset<kVpParams>& written,
                                               const std::array<VpVec4, kVpParams>& values) {
    for (size_t i = 0; i < static_cast<size_t>(kVpParams); ++i)
        if (written.test(i)) c_[i] = values[i];
}

VertexProgram::VertexProgram(DecodedVertexProgram decoded)
    : decoded_(std::make_shared<const DecodedVertexProgram>(std::move(decoded))) {}

void VertexProgram::setLocal(int index, const VpVec4& v) {
    if (index < 0 || index >= kVpParams)
        throw InputError(fmt::format("program.local[{}] out of range (0..95)", index));
    locals_[static_cast<size_t>(index)] = v;
}

// ---- the ALU --------------------------------------------------------------------------------
namespace {

constexpr int kLanes = 64;  // vertices per chunk: amortises the per-instruction dispatch

template <class T>
struct Bits;
template <>
struct Bits<float> {
    using U = uint32_t;
    static constexpr int kFracBits = 23;
    static constexpr int kMinExp = -126, kMaxExp = 127;
};
template <>
struct Bits<double> {
    using U = uint64_t;
    static constexpr int kFracBits = 52;
    static constexpr int kMinExp = -1022, kMaxExp = 1023;
};

template <class T>
typename Bits<T>::U bitsOf(T x) {
    return std::bit_cast<typename Bits<T>::U>(x);
}
template <class T>
T fromBitsT(typename Bits<T>::U b) {
    return std::bit_cast<T>(b);
}
template <class T>
bool isNaNT(T x) {
    return x != x;
}
template <class T>
bool isInfT(T x) {
    return x == std::numeric_limits<T>::infinity() || x == -std::numeric_limits<T>::infinity();
}
template <class T>
bool signT(T x) {
    return (bitsOf(x) >> (sizeof(T) * 8 - 1)) != 0;
}
template <class T>
T clearSign(T x) {
    using U = typename Bits<T>::U;
    return fromBitsT<T>(bitsOf(x) & ~(U{1} << (sizeof(T) * 8 - 1)));
}

struct RunKnobs {
    bool approx22 = false;
    bool specWorst = false;
    bool keepDenormMoves = false;  // vp.denorm_moves = keep
};

// One ALU: number format T, round-toward-zero (binary32 only) or nearest, NV or ARB rules.
template <class T, bool kRtz, bool kNv>
struct Alu {
    static_assert(!kRtz || std::is_same_v<T, float>);
    using U = typename Bits<T>::U;
    static constexpr bool kFtz = (kNv && std::is_same_v<T, float>) || kRtz;
    static constexpr T kInf = std::numeric_limits<T>::infinity();

    static T in(T x) { return kFtz ? flushDenormal(x) : x; }
    static T out(T x) {
        if (kFtz) x = flushDenormal(x);
        if (kNv && isNaNT(x)) return std::numeric_limits<T>::quiet_NaN();  // +NaN
        return x;
    }
    // Rounds a binary64 value (exact or approximate) into the format.
    static T fromDouble(double d) {
        if constexpr (std::is_same_v<T, double>) {
            return d;
        } else if constexpr (kRtz) {
            return roundToF32Rtz(d);
        } else {
            return static_cast<float>(d);
        }
    }
    static T addRaw(T a, T b) {
        if constexpr (kRtz) {
            return addRtz(a, b);
        } else {
            return a + b;
        }
    }
    static T mulRaw(T a, T b) {
        if constexpr (kRtz) {
            return mulRtz(a, b);
        } else {
            return a * b;
        }
    }
    static T add(T a, T b) { return out(addRaw(in(a), in(b))); }
    static T mul(T a, T b) {
        a = in(a);
        b = in(b);
        if constexpr (kNv) {
            if (a == T(0) || b == T(0)) return T(0);  // 0·x = +0 for every x, incl. Inf/NaN
        }
        return out(mulRaw(a, b));
    }
    // NV total order key: −NaN < −Inf < … < −0 < +0 < … < +Inf < +NaN.
    static U key(T x) {
        const U b = bitsOf(x);
        const U sign = U{1} << (sizeof(T) * 8 - 1);
        return (b & sign) ? ~b : (b | sign);
    }
    static bool lt(T a, T b) {
        a = in(a);
        b = in(b);
        if constexpr (kNv) {
            return key(a) < key(b);
        } else {
            return a < b;
        }
    }
    static bool ge(T a, T b) {
        a = in(a);
        b = in(b);
        if constexpr (kNv) {
            return key(a) >= key(b);
        } else {
            return a >= b;
        }
    }
    // NV MIN/MAX: the RTL's `(t < u) ? t : u` / `(t >= u) ? t : u` with IEEE comparisons
    // (the total order is SLT/SGE's only); a selected NaN is written as +NaN.
    static T minOp(T a, T b) {
        a = in(a);
        b = in(b);
        if constexpr (kNv) {
            return out(a < b ? a : b);
        } else {
            return a > b ? b : a;
        }
    }
    static T maxOp(T a, T b) {
        a = in(a);
        b = in(b);
        if constexpr (kNv) {
            return out(a >= b ? a : b);
        } else {
            return a > b ? a : b;
        }
    }
    // NV_vertex_program1_1 ABS: `(t >= 0) ? t : -t` (keeps −0; NaN → +NaN); ARB: fabs.
    static T absOp(T a) {
        a = in(a);
        if constexpr (kNv) {
            return out(a >= T(0) ? a : -a);
        } else {
            return clearSign(a);
        }
    }
    // A data move: denormals read as 0 in a flushing ALU unless vp.denorm_moves = keep; other
    // bit patterns (NaN included) are copied.
    static T move(T a, const RunKnobs& k) { return kFtz && !k.keepDenormMoves ? in(a) : a; }
    static constexpr bool movesCopy(const RunKnobs& k) { return !kFtz || k.keepDenormMoves; }
    // Truncates the last binary32 mantissa bit (22 fraction bits kept): |rel err| < 2^-22.
    static T approx22(T x, const RunKnobs& k) {
        if (!k.approx22 || isNaNT(x) || isInfT(x) || x == T(0)) return x;
        const int drop = Bits<T>::kFracBits - 22;
        const U mask = ~((U{1} << drop) - 1);
        return fromBitsT<T>(bitsOf(x) & mask);
    }
    static T rcp(T x, const RunKnobs& k) {
        x = in(x);
        if (x == T(1)) return T(1);  // required exactly
        T r;
        if constexpr (kRtz) {
            r = divRtz(1.0f, x);
        } else {
            r = T(1) / x;
        }
        return out(approx22(r, k));
    }
    static T rsq(T x, const RunKnobs& k) {
        x = clearSign(in(x));  // RSQ uses |x|
        T r;
        if constexpr (std::is_same_v<T, double>) {
            r = rsqrtF64(x);
        } else if constexpr (kRtz) {
            r = rsqrtRtz(x);
        } else {
            r = rsqrtRne(x);
        }
        return out(approx22(r, k));
    }
    static T floorOp(T x) {
        x = in(x);
        if constexpr (std::is_same_v<T, double>) {
            return floorF64(x);
        } else {
            return floorF32(x);
        }
    }
    // 2^n as T, or 0 / +Inf beyond the exponent range (denormals only without FTZ).
    static T pow2(double n) {
        if (n > Bits<T>::kMaxExp) return kInf;
        const int minExp = kFtz ? Bits<T>::kMinExp : Bits<T>::kMinExp - Bits<T>::kFracBits;
        if (n < minExp) return T(0);
        return fromDouble(scaleF64(1.0, static_cast<int>(n)));
    }
    static constexpr double kWorst = 0x1p-11 - 0x1p-17;
    // EXP.z-style 2^s: accurate or the spec_worst perturbation.
    static T exp2Partial(T s, const RunKnobs& k) {
        const double d = static_cast<double>(s);
        if (!k.specWorst) return out(fromDouble(exp2F64(d)));
        if (isNaNT(s) || isInfT(s)) return out(fromDouble(exp2F64(d)));
        const double n = floorF64(d);
        const double f = d - n;
        const double v = exp2F64(f) - kWorst * 4.0 * f * (1.0 - f);
        return out(fromDouble(scaleF64(v, n > 4000 ? 4000 : (n < -4000 ? -4000 : int(n)))));
    }
    // LOG.z-style log2|s|.
    static T log2Partial(T a, const RunKnobs& k) {
        const double d = static_cast<double>(a);
        if (!k.specWorst || isNaNT(a) || isInfT(a) || a == T(0)) return out(fromDouble(log2F64(d)));
        int e;
        double m;
        mantExp(a, m, e);
        const double v = static_cast<double>(e) + log2F64(m) + kWorst * 4.0 * (m - 1.0) * (2.0 - m);
        return out(fromDouble(v));
    }
    // a = m · 2^e, m in [1, 2), for finite non-zero a >= 0 (exact).
    static void mantExp(T a, double& m, int& e) {
        double d = static_cast<double>(a);
        e = 0;
        if ((f64Bits(d) & 0x7FF0000000000000ull) == 0) {
            d *= 0x1p54;
            e -= 54;
        }
        const uint64_t b = f64Bits(d);
        e += static_cast<int>((b >> 52) & 0x7FF) - 1023;
        m = f64FromBits((b & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull);
    }
    static void expOp(T s, T r[4], const RunKnobs& k) {
        s = in(s);
        r[3] = T(1);
        if (isNaNT(s)) {
            r[0] = r[1] = r[2] = std::numeric_limits<T>::quiet_NaN();
            return;
        }
        const T fl = floorOp(s);
        const T x = isInfT(s) ? (s > 0 ? kInf : T(0)) : pow2(static_cast<double>(fl));
        if (x == T(0)) {  // −Inf or underflow
            r[0] = r[1] = r[2] = T(0);
            return;
        }
        if (isInfT(x)) {  // +Inf or overflow
            r[0] = kInf;
            r[1] = T(0);
            r[2] = kInf;
            return;
        }
        r[0] = x;
        r[1] = add(s, -fl);
        r[2] = exp2Partial(s, k);
    }
    static void logOp(T s, T r[4], const RunKnobs& k) {
        const T a = clearSign(in(s));
        r[3] = T(1);
        if (isNaNT(a)) {
            r[0] = r[1] = r[2] = std::numeric_limits<T>::quiet_NaN();
            return;
        }
        if (a == T(0)) {
            r[0] = -kInf;
            r[1] = T(1);
            r[2] = -kInf;
            return;
        }
        if (isInfT(a)) {
            r[0] = kInf;
            r[1] = T(1);
            r[2] = kInf;
            return;
        }
        double m;
        int e;
        mantExp(a, m, e);
        r[0] = static_cast<T>(e);
        r[1] = static_cast<T>(m);
        r[2] = log2Partial(a, k);
    }
    // The RTL with IEEE comparisons: NaN and −0 pass the clamps unchanged, so y = out(x)
    // keeps −0 and a NaN x, y or w reaches the power (x = NaN fails `t.x > 0`: z = 0).
    static void litOp(const T src[4], T r[4], const RunKnobs& k) {
        constexpr T kLimit = T(127.99609375);  // 128 − 1/256
        T x = in(src[0]), y = in(src[1]), w = in(src[3]);
        if (x < T(0)) x = T(0);
        if (y < T(0)) y = T(0);
        if (w < -kLimit) {
            w = -kLimit;
        } else if (w > kLimit) {
            w = kLimit;
        }
        r[0] = T(1);
        r[1] = out(x);
        r[3] = T(1);
        if (x > T(0)) {
            if (w == T(0)) {
                r[2] = T(1);  // 0^0 = 1 (GL §2.1.1); also what 0·LOG(0) = +0 gives on NV
            } else {
                T l[4];
                logOp(y, l, k);
                T e[4];
                expOp(mul(w, l[2]), e, k);
                r[2] = e[2];
            }
        } else {
            r[2] = T(0);
        }
    }
    static T ex2(T s) { return out(fromDouble(exp2F64(static_cast<double>(in(s))))); }
    static T lg2(T s) { return out(fromDouble(log2F64(static_cast<double>(in(s))))); }
    static T powOp(T a, T b) {
        a = in(a);
        b = in(b);
        if (b == T(0)) return T(1);
        return out(fromDouble(exp2F64(static_cast<double>(b) * log2F64(static_cast<double>(a)))));
    }
    static T rcc(T x, const RunKnobs& k) {
        const T r = rcp(x, k);
        if (isNaNT(r)) return r;
        const T hi = T(0x1p64), lo = T(0x1p-64);
        const T mag = clearSign(r);
        const T c = mag > hi ? hi : (mag < lo ? lo : mag);
        return signT(r) ? -c : c;
    }
    static int32_t arl(T s) {
        const T f = floorOp(s);
        if (isNaNT(f)) return 1 << 20;  // reads through it give 0
        if (f > T(1 << 20)) return 1 << 20;
        if (f < T(-(1 << 20))) return -(1 << 20);
        return static_cast<int32_t>(f);
    }
};

template <class T>
struct Regs {
    T attrib[kVpAttribs][4][kLanes];
    T temp[kVpTemps][4][kLanes];
    T out[kVpOutputs][4][kLanes];
    int32_t a0[kLanes];
};

template <class T>
struct Prepared {
    T params[kVpParams][4];
};

// Components c with bit c of `need` set are fetched (the others are left as they are).
template <class T>
void fetch(const VpSrc& s, const Regs<T>& r, const Prepared<T>& p, int n, T dst[4][kLanes],
           uint8_t need = 0xF) {
    for (int c = 0; c < 4; ++c) {
        if (((need >> c) & 1) == 0) continue;
        const uint8_t sel = s.swizzle[c];
        T* d = dst[c];
        if (sel == kSelZero || sel == kSelOne) {
            const T v = sel == kSelOne ? T(1) : T(0);
            for (int l = 0; l < n; ++l) d[l] = v;
        } else {
            switch (s.file) {
                case VpFile::Temp:
                    std::memcpy(d, r.temp[s.index][sel], sizeof(T) * size_t(n));
                    break;
                case VpFile::Attrib:
                    std::memcpy(d, r.attrib[s.index][sel], sizeof(T) * size_t(n));
                    break;
                case VpFile::Param: {
                    const T v = p.params[s.index][sel];
                    for (int l = 0; l < n; ++l) d[l] = v;
                    break;
                }
                case VpFile::ParamRel:
                    for (int l = 0; l < n; ++l) {
                        const int64_t e = int64_t(r.a0[l]) + s.offset;
                        d[l] = (e >= 0 && e < s.arraySize) ? p.params[s.index + e][sel] : T(0);
                    }
                    break;
                default:
                    TETRAST_UNREACHABLE();
            }
        }
        if ((s.negate >> c) & 1)
            for (int l = 0; l < n; ++l) d[l] = -d[l];
    }
}

// Opcodes whose result component c depends only on component c of each source: for them only
// the components of the write mask are fetched and computed (the others would never be stored,
// so the registers hold exactly what the full computation gives).
bool componentwise(VpOpcode op) {
    switch (op) {
        case VpOpcode::MOV:
        case VpOpcode::SWZ:
        case VpOpcode::ABS:
        case VpOpcode::ADD:
        case VpOpcode::SUB:
        case VpOpcode::MUL:
        case VpOpcode::MAD:
        case VpOpcode::MIN:
        case VpOpcode::MAX:
        case VpOpcode::SLT:
        case VpOpcode::SGE:
        case VpOpcode::FLR:
        case VpOpcode::FRC:
            return true;
        default:
            return false;
    }
}

// The component-wise opcodes, for the components of `live` only.
template <class T, class A>
void componentwiseOp(VpOpcode op, uint8_t live, T s[3][4][kLanes], T res[4][kLanes],
                     const RunKnobs& k, int n) {
    for (int c = 0; c < 4; ++c) {
        if (((live >> c) & 1) == 0) continue;
        switch (op) {
            case VpOpcode::MOV:
            case VpOpcode::SWZ:
                if (A::movesCopy(k)) {
                    std::memcpy(res[c], s[0][c], sizeof(T) * size_t(n));
                } else {
                    for (int l = 0; l < n; ++l) res[c][l] = A::move(s[0][c][l], k);
                }
                break;
            case VpOpcode::ABS:
                for (int l = 0; l < n; ++l) res[c][l] = A::absOp(s[0][c][l]);
                break;
            case VpOpcode::ADD:
                for (int l = 0; l < n; ++l) res[c][l] = A::add(s[0][c][l], s[1][c][l]);
                break;
            case VpOpcode::SUB:
                for (int l = 0; l < n; ++l) res[c][l] = A::add(s[0][c][l], -s[1][c][l]);
                break;
            case VpOpcode::MUL:
                for (int l = 0; l < n; ++l) res[c][l] = A::mul(s[0][c][l], s[1][c][l]);
                break;
            case VpOpcode::MAD:
                for (int l = 0; l < n; ++l)
                    res[c][l] = A::add(A::mul(s[0][c][l], s[1][c][l]), s[2][c][l]);
                break;
            case VpOpcode::MIN:
                for (int l = 0; l < n; ++l) res[c][l] = A::minOp(s[0][c][l], s[1][c][l]);
                break;
            case VpOpcode::MAX:
                for (int l = 0; l < n; ++l) res[c][l] = A::maxOp(s[0][c][l], s[1][c][l]);
                break;
            case VpOpcode::SLT:
                for (int l = 0; l < n; ++l) res[c][l] = A::lt(s[0][c][l], s[1][c][l]) ? T(1) : T(0);
                break;
            case VpOpcode::SGE:
                for (int l = 0; l < n; ++l) res[c][l] = A::ge(s[0][c][l], s[1][c][l]) ? T(1) : T(0);
                break;
            case VpOpcode::FLR:
                for (int l = 0; l < n; ++l) res[c][l] = A::floorOp(s[0][c][l]);
                break;
            case VpOpcode::FRC:
                for (int l = 0; l < n; ++l) res[c][l] = A::add(s[0][c][l], -A::floorOp(s[0][c][l]));
                break;
            default:
                break;
        }
    }
}

// res[c][l] = f(l) for every component c: a scalar result replicated.
template <class T, class F>
inline void replicate(T res[4][kLanes], int n, F f) {
    for (int l = 0; l < n; ++l) res[0][l] = res[1][l] = res[2][l] = res[3][l] = f(l);
}

// The opcodes with one scalar result replicated into all four components: the dot products
// and the scalar functions of source component x (POW: of a.x and b.x).
template <class T, class A>
void scalarOp(VpOpcode op, T s[3][4][kLanes], T res[4][kLanes], const RunKnobs& k, int n) {
    switch (op) {
        case VpOpcode::DP3:
        case VpOpcode::DP4:
        case VpOpcode::DPH:
            replicate(res, n, [&](int l) {
                T acc = A::mul(s[0][0][l], s[1][0][l]);
                acc = A::add(acc, A::mul(s[0][1][l], s[1][1][l]));
                acc = A::add(acc, A::mul(s[0][2][l], s[1][2][l]));
                if (op == VpOpcode::DP4) acc = A::add(acc, A::mul(s[0][3][l], s[1][3][l]));
                if (op == VpOpcode::DPH) acc = A::add(acc, s[1][3][l]);
                return acc;
            });
            break;
        case VpOpcode::RCP:
            replicate(res, n, [&](int l) { return A::rcp(s[0][0][l], k); });
            break;
        case VpOpcode::RCC:
            replicate(res, n, [&](int l) { return A::rcc(s[0][0][l], k); });
            break;
        case VpOpcode::RSQ:
            replicate(res, n, [&](int l) { return A::rsq(s[0][0][l], k); });
            break;
        case VpOpcode::EX2:
            replicate(res, n, [&](int l) { return A::ex2(s[0][0][l]); });
            break;
        case VpOpcode::LG2:
            replicate(res, n, [&](int l) { return A::lg2(s[0][0][l]); });
            break;
        case VpOpcode::POW:
            replicate(res, n, [&](int l) { return A::powOp(s[0][0][l], s[1][0][l]); });
            break;
        default:
            break;
    }
}

// The opcodes whose result components differ per component: DST, EXP, LOG, LIT, XPD (w
// not computed).
template <class T, class A>
void vectorOp(VpOpcode op, T s[3][4][kLanes], T res[4][kLanes], const RunKnobs& k, int n) {
    switch (op) {
        case VpOpcode::DST:
            for (int l = 0; l < n; ++l) {
                res[0][l] = T(1);
                res[1][l] = A::mul(s[0][1][l], s[1][1][l]);
                res[2][l] = A::move(s[0][2][l], k);
                res[3][l] = A::move(s[1][3][l], k);
            }
            break;
        case VpOpcode::EXP:
        case VpOpcode::LOG:
            for (int l = 0; l < n; ++l) {
                T v[4];
                if (op == VpOpcode::EXP) {
                    A::expOp(s[0][0][l], v, k);
                } else {
                    A::logOp(s[0][0][l], v, k);
                }
                for (int c = 0; c < 4; ++c) res[c][l] = v[c];
            }
            break;
        case VpOpcode::LIT:
            for (int l = 0; l < n; ++l) {
                const T in4[4] = {s[0][0][l], s[0][1][l], s[0][2][l], s[0][3][l]};
                T v[4];
                A::litOp(in4, v, k);
                for (int c = 0; c < 4; ++c) res[c][l] = v[c];
            }
            break;
        case VpOpcode::XPD:
            for (int l = 0; l < n; ++l) {
                auto a = [&](int c) { return s[0][c][l]; };
                auto b = [&](int c) { return s[1][c][l]; };
                res[0][l] = A::add(A::mul(a(1), b(2)), -A::mul(a(2), b(1)));
                res[1][l] = A::add(A::mul(a(2), b(0)), -A::mul(a(0), b(2)));
                res[2][l] = A::add(A::mul(a(0), b(1)), -A::mul(a(1), b(0)));
            }
            break;
        default:
            break;
    }
}

// The components of `mask` of res into the destination: a temporary or an output over the
// lanes, or (VSP1.0) the parameter c[] from lane 0.
template <class T>
void store(const VpDst& d, uint8_t mask, T res[4][kLanes], const Prepared<T>& p, Regs<T>& r,
           int n) {
    T(*dst)[kLanes] = nullptr;
    switch (d.file) {
        case VpFile::Temp:
            dst = r.temp[d.index];
            break;
        case VpFile::Output:
            dst = r.out[d.index];
            break;
        case VpFile::Param: {  // VSP1.0 writes c[]: handled by the state-program runner
            T(&pv)[kVpParams][4] = const_cast<Prepared<T>&>(p).params;
            for (int c = 0; c < 4; ++c)
                if ((mask >> c) & 1) pv[d.index][c] = res[c][0];
            return;
        }
        default:
            TETRAST_UNREACHABLE();
    }
    for (int c = 0; c < 4; ++c)
        if ((mask >> c) & 1) std::memcpy(dst[c], res[c], sizeof(T) * size_t(n));
}

template <class T, class A>
void execute(const DecodedVertexProgram& prog, const Prepared<T>& p, const RunKnobs& k, Regs<T>& r,
             int n) {
    T s[3][4][kLanes];
    T res[4][kLanes];
    for (const VpInstruction& ins : prog.code) {
        uint8_t mask = ins.dst.mask;
        // componentwise ops: only the written components (`live`), every component otherwise
        const uint8_t live = componentwise(ins.op) ? mask : uint8_t(0xF);
        for (int i = 0; i < ins.srcCount; ++i) fetch(ins.src[i], r, p, n, s[i], live);
        if (componentwise(ins.op)) {
            componentwiseOp<T, A>(ins.op, live, s, res, k, n);
        } else {
            switch (ins.op) {
                case VpOpcode::DP3:
                case VpOpcode::DP4:
                case VpOpcode::DPH:
                case VpOpcode::RCP:
                case VpOpcode::RCC:
                case VpOpcode::RSQ:
                case VpOpcode::EX2:
                case VpOpcode::LG2:
                case VpOpcode::POW:
                    scalarOp<T, A>(ins.op, s, res, k, n);
                    break;
                case VpOpcode::DST:
                case VpOpcode::EXP:
                case VpOpcode::LOG:
                case VpOpcode::LIT:
                case VpOpcode::XPD:
                    vectorOp<T, A>(ins.op, s, res, k, n);
                    // XPD's w is undefined: we leave the destination's w unchanged
                    if (ins.op == VpOpcode::XPD) mask &= 0x7;
                    break;
                case VpOpcode::ARL:
                    for (int l = 0; l < n; ++l) r.a0[l] = A::arl(s[0][0][l]);
                    continue;
                default:
                    break;
            }
        }
        store(ins.dst, mask, res, p, r, n);
    }
}

template <class T>
T toT(double d) {
    // binary32: round to nearest (exact for binary32 data); a NaN keeps its bits (a
    // signalling NaN stays signalling, as a register load does not convert).
    if constexpr (std::is_same_v<T, float>) {
        return narrowF64(d);
    } else {
        return d;
    }
}

// The register value as the binary64 the routine reports (NaN bits kept, see toT).
template <class T>
double fromT(T v) {
    if constexpr (std::is_same_v<T, float>) {
        return widenF32(v);
    } else {
        return v;
    }
}

// Runs a whole batch with one ALU.
template <class T, class A>
void runAll(const DecodedVertexProgram& prog, const std::array<VpVec4, kVpParams>& table,
            const VpMat4& mvp, const RunKnobs& k, const VpRoutine::Input& in,
            const VpRoutine::Output& out, bool parallel) {
    Prepared<T> p;
    for (size_t i = 0; i < size_t(kVpParams); ++i)
        for (size_t c = 0; c < 4; ++c) p.params[i][c] = toT<T>(table[i][c]);
    T mvpT[4][4];
    for (size_t i = 0; i < 4; ++i)
        for (size_t j = 0; j < 4; ++j) mvpT[i][j] = toT<T>(mvp[i][j]);
    const size_t chunks = (in.count + kLanes - 1) / kLanes;
    const uint32_t writtenMask = prog.outputsWritten;
    auto body = [&](size_t c0, size_t c1) {
        auto regs = std::make_unique<Regs<T>>();
        for (size_t chunk = c0; chunk < c1; ++chunk) {
            const size_t base = chunk * kLanes;
            const int n = static_cast<int>(std::min<size_t>(kLanes, in.count - base));
            Regs<T>& r = *regs;
            for (int a = 0; a < kVpAttribs; ++a) {
                if (((prog.attribsRead >> a) & 1) == 0 && !(prog.positionInvariant && a == 0))
                    continue;
                for (int c = 0; c < 4; ++c) {
                    const double* src = in.attrib[size_t(a)][size_t(c)];
                    T* d = r.attrib[a][c];
                    if (src == nullptr) {
                        const T v = toT<T>(in.current[size_t(a)][size_t(c)]);
                        for (int l = 0; l < n; ++l) d[l] = v;
                    } else {
                        for (int l = 0; l < n; ++l) d[l] = toT<T>(src[base + size_t(l)]);
                    }
                }
            }
            for (int t = 0; t < prog.tempsUsed; ++t)
                for (int c = 0; c < 4; ++c) std::fill_n(r.temp[t][c], n, T(0));
            for (int o = 0; o < kVpOutputs; ++o)  // unwritten outputs are stored directly
                if ((writtenMask >> o) & 1)
                    for (int c = 0; c < 4; ++c) std::fill_n(r.out[o][c], n, c == 3 ? T(1) : T(0));
            std::fill_n(r.a0, n, 0);
            execute<T, A>(prog, p, k, r, n);
            if (prog.positionInvariant) {
                // Fixed-function transform, evaluated as DP4 rows of MVP in this ALU.
                for (int row = 0; row < 4; ++row)
                    for (int l = 0; l < n; ++l) {
                        T acc = A::mul(mvpT[row][0], r.attrib[0][0][l]);
                        for (int c = 1; c < 4; ++c)
                            acc = A::add(acc, A::mul(mvpT[row][c], r.attrib[0][c][l]));
                        r.out[kOutHPOS][row][l] = acc;
                    }
            }
            for (int o = 0; o < kVpOutputs; ++o)
                for (int c = 0; c < 4; ++c) {
                    double* d = out.out[size_t(o)][size_t(c)];
                    if (d == nullptr) continue;
                    if (((writtenMask >> o) & 1) == 0) {
                        std::fill_n(d + base, n, c == 3 ? 1.0 : 0.0);
                        continue;
                    }
                    for (int l = 0; l < n; ++l) d[base + size_t(l)] = fromT<T>(r.out[o][c][l]);
                }
        }
    };
    if (parallel && chunks > 8) {
        parallelFor(chunks, 64, body);
    } else {
        body(0, chunks);
    }
}

template <class T, class A>
std::array<VpVec4, kVpParams> runState(const DecodedVertexProgram& prog,
                                       const std::array<VpVec4, kVpParams>& table,
                                       const RunKnobs& k, const VpVec4& v0) {
    Prepared<T> p;
    for (size_t i = 0; i < size_t(kVpParams); ++i)
        for (size_t c = 0; c < 4; ++c) p.params[i][c] = toT<T>(table[i][c]);
    auto regs = std::make_unique<Regs<T>>();
    Regs<T>& r = *regs;
    std::memset(&r, 0, sizeof(Regs<T>));
    for (size_t c = 0; c < 4; ++c) r.attrib[0][c][0] = toT<T>(v0[c]);
    execute<T, A>(prog, p, k, r, 1);
    std::array<VpVec4, kVpParams> res{};
    for (size_t i = 0; i < size_t(kVpParams); ++i)
        for (size_t c = 0; c < 4; ++c) res[i][c] = fromT<T>(p.params[i][c]);
    return res;
}

template <template <class, class> class Fn, class... Args>
auto dispatch(VpArith arith, bool nv, Args&&... args) {
    switch (arith) {
        case VpArith::Binary32Rtz:
            return nv ? Fn<float, Alu<float, true, true>>::run(args...)
                      : Fn<float, Alu<float, true, false>>::run(args...);
        case VpArith::Binary32Rne:
            return nv ? Fn<float, Alu<float, false, true>>::run(args...)
                      : Fn<float, Alu<float, false, false>>::run(args...);
        case VpArith::Binary64:
            return nv ? Fn<double, Alu<double, false, true>>::run(args...)
                      : Fn<double, Alu<double, false, false>>::run(args...);
    }
    TETRAST_UNREACHABLE();
}

template <class T, class A>
struct RunAllFn {
    template <class... Args>
    static int run(Args&&... args) {
        runAll<T, A>(args...);
        return 0;
    }
};
template <class T, class A>
struct RunStateFn {
    template <class... Args>
    static std::array<VpVec4, kVpParams> run(Args&&... args) {
        return runState<T, A>(args...);
    }
};

}  // namespace

VpRoutine::VpRoutine(const VertexProgram& program, const VpParameterState& params,
                     const VpMatrixState& matrices, const VertexKnobs& knobs,
                     const VpStateVectors& stateVectors)
    : decoded_(std::make_shared<const DecodedVertexProgram>(program.decoded())),
      arith_(program.decoded().isArb() ? knobs.arbArith : knobs.nvArith),
      knobs_(knobs),
      mvp_(matrices.mvp()) {
    const DecodedVertexProgram& d = *decoded_;
    if (!d.isArb()) {
        table_ = params.all();
        return;
    }
    for (size_t i = 0; i < d.params.size(); ++i) {
        const VpParamBinding& b = d.params[i];
        switch (b.kind) {
            case VpParamBinding::Kind::Constant:
                table_[i] = b.value;
                break;
            case VpParamBinding::Kind::Env:
                table_[i] = params.get(b.index);
                break;
            case VpParamBinding::Kind::Local:
                table_[i] = program.locals()[b.index];
                break;
            case VpParamBinding::Kind::MatrixRow:
                table_[i] = matrices.get(b.matrix, b.index, b.transform)[b.row];
                break;
            case VpParamBinding::Kind::StateVector: {
                const auto it = stateVectors.find(b.stateKey);
                if (it == stateVectors.end())
                    TETRAST_UNSUPPORTED(b.stateKey + " (the device did not supply this state)");
                table_[i] = it->second;
                break;
            }
        }
    }
}

void VpRoutine::runBatch(const Input& in, const Output& out, bool parallel) const {
    RunKnobs k;
    k.approx22 = knobs_.rcp == VpRcp::Approx22;
    k.specWorst = knobs_.explog == VpExpLog::SpecWorst;
    k.keepDenormMoves = knobs_.denormMoves == VpDenormMoves::Keep;
    TETRAST_CHECK(!decoded_->isStateProgram());
    dispatch<RunAllFn>(arith_, !decoded_->isArb(), *decoded_, table_, mvp_, k, in, out, parallel);
}

std::array<VpVec4, kVpOutputs> VpRoutine::runOne(
    const std::array<VpVec4, kVpAttribs>& attribs) const {
    Input in;
    in.count = 1;
    in.current = attribs;
    std::array<VpVec4, kVpOutputs> res{};
    Output out;
    for (size_t o = 0; o < size_t(kVpOutputs); ++o)
        for (size_t c = 0; c < 4; ++c) out.out[o][c] = &res[o][c];
    runBatch(in, out, false);
    return res;
}

std::array<VpVec4, kVpParams> VpRoutine::runStateProgram(const VpVec4& v0) const {
    TETRAST_CHECK(decoded_->isStateProgram());
    RunKnobs k;
    k.approx22 = knobs_.rcp == VpRcp::Approx22;
    k.specWorst = knobs_.explog == VpExpLog::SpecWorst;
    k.keepDenormMoves = knobs_.denormMoves == VpDenormMoves::Keep;
    return dispatch<RunStateFn>(arith_, true, *decoded_, table_, k, v0);
}

static_assert(kVpAttribs == kVertexAttribs && kVpOutputs == kVertexOutputs);
static_assert(int(kOutHPOS) == int(kOutHpos) && int(kOutTEX0) == int(kOutTex0) &&
              int(kOutPSIZ) == int(kOutPsiz));

VertexProgramStage::VertexProgramStage(VpRoutine routine, Precision ffTransform, bool parallel)
    : routine_(std::move(routine)), parallel_(parallel) {
    if (routine_.decoded().positionInvariant) {
        glm::dmat4 g(1.0);  // column-major
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) g[c][r] = routine_.mvp()[size_t(r)][size_t(c)];
        fixedPosition_ = std::make_unique<FixedFunctionVertexStage>(g, ffTransform);
    }
}

VertexProgramStage::~VertexProgramStage() = default;

const char* VertexProgramStage::name() const {
    switch (routine_.decoded().language) {
        case VpLanguage::NV10:
            return "NV_vertex_program 1.0";
        case VpLanguage::NV11:
            return "NV_vertex_program 1.1";
        case VpLanguage::NVState10:
            return "NV vertex state program";
        case VpLanguage::ARB10:
            return "ARB_vertex_program";
    }
    return "vertex program";
}

void VertexProgramStage::run(const VertexStageInput& in, const VertexStageOutput& out) const {
    VpRoutine::Input vin;
    vin.count = in.count;
    vin.attrib = in.attrib;
    vin.current = in.current;
    VpRoutine::Output vout;
    vout.out = out.out;
    routine_.runBatch(vin, vout, parallel_);
    if (fixedPosition_) {
        VertexStageOutput pos;
        pos.out[size_t(kOutHpos)] = out.out[size_t(kOutHpos)];
        // Other outputs null: the fixed-function stage writes only HPOS here.
        fixedPosition_->run(in, pos);
    }
}

}  // namespace tetrast::pipeline
