// NV_register_combiners / 2: validation, compilation and evaluation (see combiners.h and
// docs/pipeline.md §8).
#include "pipeline/combiners.h"

#include <fmt/format.h>

#include <algorithm>
#include <type_traits>

#include "core/error.h"
#include "pipeline/profile.h"
#include "raster/formats.h"

namespace tetrast::pipeline {

CombinerSetup::CombinerSetup() {
    for (GeneralCombiner& g : general) {
        for (CombPortion* p : {&g.rgb, &g.alpha}) {
            const CombUsage u = p == &g.rgb ? CombUsage::Rgb : CombUsage::Alpha;
            p->a = {CombReg::Primary, CombMapping::UnsignedIdentity, u};
            p->b = {CombReg::Zero, CombMapping::UnsignedInvert, u};
            p->c = {CombReg::Zero, CombMapping::UnsignedIdentity, u};
            p->d = {CombReg::Zero, CombMapping::UnsignedIdentity, u};
            p->sumOutput = CombReg::Spare0;
        }
    }
    final.a = {CombReg::Fog, CombMapping::UnsignedIdentity, CombUsage::Alpha};
    final.b = {CombReg::Spare0PlusSecondary, CombMapping::UnsignedIdentity, CombUsage::Rgb};
    final.c = {CombReg::Fog, CombMapping::UnsignedIdentity, CombUsage::Rgb};
    final.d = final.e = final.f = {CombReg::Zero, CombMapping::UnsignedIdentity, CombUsage::Rgb};
    final.g = {CombReg::Spare0, CombMapping::UnsignedIdentity, CombUsage::Alpha};
}

namespace {

constexpr int idx(CombReg r) { return static_cast<int>(r); }
bool inRegFile(CombReg r) { return idx(r) < kCombRegs; }
// The writable registers are PRIMARY_COLOR .. TEXTURE3, contiguous in CombReg.
bool writable(CombReg r) { return r >= CombReg::Primary && r <= CombReg::Texture3; }

// ---- validation (the spec's INVALID_ENUM / INVALID_OPERATION cases, §7.6 item 8) ----------

[[noreturn]] void invalid(const std::string& where, const std::string& what) {
    throw InputError(fmt::format("register combiners: {}: {}", where, what));
}

void checkGeneralInput(const CombInput& in, const std::string& where, bool alphaPortion) {
    if (in.reg == CombReg::Discard) invalid(where, "DISCARD is not a readable register");
    if (!inRegFile(in.reg))
        invalid(where, fmt::format("{} is a final-combiner input only", toString(in.reg)));
    if (!alphaPortion && in.usage == CombUsage::Blue)
        invalid(where, "BLUE component usage in the RGB portion");
    if (alphaPortion && in.usage == CombUsage::Rgb)
        invalid(where, "RGB component usage in the alpha portion");
    if (in.reg == CombReg::Fog && in.usage == CombUsage::Alpha)
        invalid(where, "FOG alpha is readable only in the final combiner");
}

void checkPortion(const CombPortion& p, int stage, bool alphaPortion) {
    const std::string where =
        fmt::format("general combiner {} {}", stage, alphaPortion ? "alpha" : "rgb");
    const char* names = "ABCD";
    const CombInput* ins[4] = {&p.a, &p.b, &p.c, &p.d};
    for (int i = 0; i < 4; ++i)
        checkGeneralInput(*ins[i], fmt::format("{} variable {}", where, names[i]), alphaPortion);
    if (alphaPortion && (p.abDot || p.cdDot))
        invalid(where, "dot products are allowed only in the RGB portion");
    if (p.bias == CombBias::MinusHalf && (p.scale == CombScale::Half || p.scale == CombScale::Four))
        invalid(where, "bias -1/2 is not allowed with scale 1/2 or 4");
    const CombReg outs[3] = {p.abOutput, p.cdOutput, p.sumOutput};
    const char* outNames[3] = {"AB output", "CD output", "sum output"};
    for (int i = 0; i < 3; ++i) {
        if (outs[i] != CombReg::Discard && !writable(outs[i]))
            invalid(where, fmt::format("{} {} is not a writable register", outNames[i],
                                       toString(outs[i])));
        for (int j = 0; j < i; ++j)
            if (outs[i] != CombReg::Discard && outs[i] == outs[j])
                invalid(where, fmt::format("{} and {} both write {}", outNames[j], outNames[i],
                                           toString(outs[i])));
    }
}

void checkFinal(const FinalCombiner& f) {
    const char* names = "ABCDEFG";
    const CombInput* ins[7] = {&f.a, &f.b, &f.c, &f.d, &f.e, &f.f, &f.g};
    for (int i = 0; i < 7; ++i) {
        const CombInput& in = *ins[i];
        const std::string where = fmt::format("final combiner variable {}", names[i]);
        if (in.reg == CombReg::Discard) invalid(where, "DISCARD is not a readable register");
        if (in.mapping != CombMapping::UnsignedIdentity &&
            in.mapping != CombMapping::UnsignedInvert)
            invalid(where, fmt::format("mapping {} (only UNSIGNED_IDENTITY or UNSIGNED_INVERT)",
                                       toString(in.mapping)));
        if (i < 6 && in.usage == CombUsage::Blue)
            invalid(where, "BLUE component usage is allowed only for G");
        if (i == 6 && in.usage == CombUsage::Rgb)
            invalid(where, "G takes ALPHA or BLUE component usage, not RGB");
        const bool pseudo = in.reg == CombReg::EfProduct || in.reg == CombReg::Spare0PlusSecondary;
        if (i >= 4 && pseudo)
            invalid(where, fmt::format("{} is not an input of E, F or G", toString(in.reg)));
        if (i == 0 && in.reg == CombReg::Spare0PlusSecondary)
            invalid(where, "SPARE0_PLUS_SECONDARY_COLOR is not an input of A");
    }
}

// ---- arithmetic ----------------------------------------------------------------------------

// floor(a/d), d > 0.
inline int64_t floorDiv(int64_t a, int64_t d) {
    int64_t q = a / d;
    if ((a % d) != 0 && a < 0) --q;
    return q;
}
// a/d rounded onto an integer: floor (truncate) or half up.
inline int64_t roundDiv(int64_t a, int64_t d, bool truncate) {
    return truncate ? floorDiv(a, d) : floorDiv(2 * a + d, 2 * d);
}

// Fixed-point arithmetic. Register values are codes k (value k/S); mapped inputs are in units
// 1/(2S), products and sums in units 1/(4S²).
struct FixedAr {
    using V = int64_t;
    int64_t S;
    bool truncate;
    bool productRound;

    V mapped(V k, CombMapping m) const {  // the table of §7.2, exactly
        const V p = k > 0 ? k : 0;        // max(0, e); e ≤ 1 always
        switch (m) {
            case CombMapping::UnsignedIdentity:
                return 2 * p;
            case CombMapping::UnsignedInvert:
                return 2 * S - 2 * std::min(p, S);
            case CombMapping::ExpandNormal:
                return 4 * p - 2 * S;
            case CombMapping::ExpandNegate:
                return 2 * S - 4 * p;
            case CombMapping::HalfBiasNormal:
                return 2 * p - S;
            case CombMapping::HalfBiasNegate:
                return S - 2 * p;
            case CombMapping::SignedIdentity:
                return 2 * k;
            case CombMapping::SignedNegate:
                return -2 * k;
        }
        return 0;
    }
    V product(V a, V b) const { return a * b; }
    // A finished product or dot product (rounded onto the grid in the product_* modes).
    V productDone(V p) const { return productRound ? roundDiv(p, 4 * S, truncate) * 4 * S : p; }
    V add(V a, V b) const { return a + b; }
    bool muxSelectsAb(V spare0Alpha) const { return 2 * spare0Alpha < S; }  // k/S < ½
    // clamp((x + bias)·scale, −1, 1), rounded onto the grid: the register write.
    V write(V x, bool biasHalf, int scaleMul, bool halfScale) const {
        if (biasHalf) x -= 2 * S * S;
        x *= scaleMul;
        const int64_t lim = (halfScale ? 8 : 4) * S * S;
        x = std::clamp(x, -lim, lim);
        return roundDiv(x, (halfScale ? 8 : 4) * S, truncate);
    }
    // Final combiner. Register codes k → units 1/S²; E·F is exact in those units.
    V finalFromReg(V k) const { return k * S; }
    V finalEf(V e, V f) const { return e * f; }  // mapped E, F (units 1/S) → units 1/S²
    V finalMapE(V k, CombMapping m) const {      // E, F (and G) mapped, units 1/S
        const V p = k > 0 ? k : 0;
        return m == CombMapping::UnsignedInvert ? S - std::min(p, S) : p;
    }
    V finalSum(V spare0, V secondary, bool clamp) const {  // codes → units 1/S²
        V s = ((spare0 > 0 ? spare0 : 0) + (secondary > 0 ? secondary : 0)) * S;
        return clamp ? std::min(s, S * S) : s;
    }
    V finalMap(V x, CombMapping m) const {  // x in units 1/S²
        const V one = S * S;
        const V p = x > 0 ? x : 0;
        return m == CombMapping::UnsignedInvert ? one - std::min(p, one) : p;
    }
    V finalRgb(V a, V b, V c, V d) const {  // A·B + (1−A)·C + D, min 1, onto the grid
        const V one = S * S;
        V x = a * b + (one - a) * c + d * one;
        x = std::min(x, one * one);
        return roundDiv(x, one * S, truncate);
    }
    V finalAlpha(V k, CombMapping m) const { return finalMapE(k, m); }
};

// Binary64 arithmetic (`combiner.arith = float`): values as they are, clamps as written.
struct FloatAr {
    using V = double;
    V mapped(V e, CombMapping m) const {
        const V p = e > 0 ? e : 0.0;
        switch (m) {
            case CombMapping::UnsignedIdentity:
                return p;
            case CombMapping::UnsignedInvert:
                return 1.0 - std::min(p, 1.0);
            case CombMapping::ExpandNormal:
                return 2.0 * p - 1.0;
            case CombMapping::ExpandNegate:
                return -2.0 * p + 1.0;
            case CombMapping::HalfBiasNormal:
                return p - 0.5;
            case CombMapping::HalfBiasNegate:
                return -p + 0.5;
            case CombMapping::SignedIdentity:
                return e;
            case CombMapping::SignedNegate:
                return -e;
        }
        return 0;
    }
    V product(V a, V b) const { return a * b; }
    V productDone(V p) const { return p; }
    V add(V a, V b) const { return a + b; }
    bool muxSelectsAb(V spare0Alpha) const { return spare0Alpha < 0.5; }
    V write(V x, bool biasHalf, int scaleMul, bool halfScale) const {
        if (biasHalf) x = x - 0.5;
        x = halfScale ? x * 0.5 : x * static_cast<double>(scaleMul);
        x = x < -1.0 ? -1.0 : x > 1.0 ? 1.0 : x;  // NaN stays NaN (inputs are never NaN)
        return x + 0.0;                           // no −0 in a register
    }
    V finalFromReg(V v) const { return v; }
    V finalEf(V e, V f) const { return e * f; }
    V finalMapE(V v, CombMapping m) const {
        const V p = v > 0 ? v : 0.0;
        return m == CombMapping::UnsignedInvert ? 1.0 - std::min(p, 1.0) : p;
    }
    V finalSum(V spare0, V secondary, bool clamp) const {
        V s = (spare0 > 0 ? spare0 : 0.0) + (secondary > 0 ? secondary : 0.0);
        return clamp ? std::min(s, 1.0) : s;
    }
    V finalMap(V x, CombMapping m) const { return finalMapE(x, m); }
    V finalRgb(V a, V b, V c, V d) const {
        V x = a * b + (1.0 - a) * c + d;
        return std::min(x, 1.0) + 0.0;
    }
    V finalAlpha(V v, CombMapping m) const { return finalMapE(v, m) + 0.0; }
};

int componentOf(CombUsage u, int channel) {
    return u == CombUsage::Rgb ? channel : u == CombUsage::Alpha ? 3 : 2;
}

// A register value in the caller's type: code k → k/S (correctly rounded), or the binary64 value.
template <class Real>
Real toRealValue(int64_t k, int64_t S) {
    return static_cast<Real>(k) / static_cast<Real>(S);
}
template <class Real>
Real toRealValue(double v, int64_t) {
    return static_cast<Real>(v);
}

// Nearest code of a (grid) register value; NaN → 0.
inline int64_t nearestCode(double x, int64_t S) {
    double y = x * static_cast<double>(S);
    const double lo = -static_cast<double>(S + 1), hi = static_cast<double>(S);
    if (!(y >= lo)) y = y == y ? lo : 0.0;
    if (y > hi) y = hi;
    return y >= 0 ? static_cast<int64_t>(y + 0.5) : -static_cast<int64_t>(-y + 0.5);
}

}  // namespace

// ---- loading values --------------------------------------------------------------------------

int32_t CombinerProgram::encode(double x) const noexcept {
    if (!fixedPoint()) return 0;
    const int64_t S = scale_;
    if (x != x) return 0;
    const double lo = -static_cast<double>(S + 1) / static_cast<double>(S);
    x = x < lo ? lo : x > 1.0 ? 1.0 : x;
    const bool trunc = combRoundTruncates(knobs_.round);
    // roundScaled is exact: c·mul rounded without an intermediate binary64 rounding.
    const int64_t kn = raster::roundScaled(x, S, 0, 1, raster::FixRound::NearestHalfUp);
    if (!trunc) return static_cast<int32_t>(std::clamp<int64_t>(kn, -S - 1, S));
    const int64_t fine = raster::roundScaled(x, 256 * S, 0, 1, raster::FixRound::NearestHalfUp);
    const int64_t d = fine - 256 * kn;
    const int64_t k =
        (d >= -1 && d <= 1) ? kn : raster::roundScaled(x, S, 0, 1, raster::FixRound::Floor);
    return static_cast<int32_t>(std::clamp<int64_t>(k, -S - 1, S));
}

double CombinerProgram::quantize(double x) const noexcept {
    if (fixedPoint()) return static_cast<double>(encode(x)) / static_cast<double>(scale_);
    if (x != x) return 0.0;
    return (x < -1.0 ? -1.0 : x > 1.0 ? 1.0 : x) + 0.0;
}

int32_t CombinerProgram::rawOf(double v) const noexcept {
    return static_cast<int32_t>(nearestCode(v, scale_));
}

template <class Real>
void CombinerProgram::load(CombinerQuadRegs<Real>& regs, CombReg r,
                           const raster::QuadColor<Real>& c) const noexcept {
    const int ri = idx(r);
    for (int l = 0; l < 4; ++l) {
        regs.v[ri][0][l] = static_cast<Real>(quantize(static_cast<double>(c.r[l])));
        regs.v[ri][1][l] = static_cast<Real>(quantize(static_cast<double>(c.g[l])));
        regs.v[ri][2][l] = static_cast<Real>(quantize(static_cast<double>(c.b[l])));
        regs.v[ri][3][l] = static_cast<Real>(quantize(static_cast<double>(c.a[l])));
    }
}

// ---- compile -------------------------------------------------------------------------------

CombinerProgram CombinerProgram::compile(const CombinerSetup& setup, const Profile& profile) {
    return compile(setup, profile.combiner);
}

namespace {

using OpInput = CombinerProgram::OpInput;
using OpPortion = CombinerProgram::OpPortion;
using Constants = std::array<double, 4>;

// The knobs and the setup's GL INVALID_VALUE / INVALID_OPERATION rules.
void validateSetup(const CombinerSetup& setup, const CombinerKnobs& knobs) {
    if (knobs.stages < 2 || knobs.stages > kMaxGeneralCombiners)
        throw InputError(fmt::format("combiner.stages = {}: expected 2..{}", knobs.stages,
                                     kMaxGeneralCombiners));
    if (knobs.bits < 2 || knobs.bits > 16)
        throw InputError(fmt::format("combiner.bits = {}: expected 2..16", knobs.bits));
    if (setup.numGeneral < 1 || setup.numGeneral > knobs.stages)
        invalid("NUM_GENERAL_COMBINERS",
                fmt::format("{} is outside 1..{} (MAX_GENERAL_COMBINERS, combiner.stages)",
                            setup.numGeneral, knobs.stages));
    for (int s = 0; s < setup.numGeneral; ++s) {
        checkPortion(setup.general[size_t(s)].rgb, s, false);
        checkPortion(setup.general[size_t(s)].alpha, s, true);
    }
    checkFinal(setup.final);
}

// The constant colours clamped to [0, 1] (NaN → 0).
void clampConstants(CombinerSetup& setup) {
    auto clamp01 = [](Constants& c) {
        for (double& x : c) x = x != x ? 0.0 : std::clamp(x, 0.0, 1.0);
    };
    clamp01(setup.constant0);
    clamp01(setup.constant1);
    for (GeneralCombiner& g : setup.general) {
        clamp01(g.constant0);
        clamp01(g.constant1);
    }
}

// The read set, built in stage order: a register read before a stage wrote that component
// group (rgb or alpha) comes from the caller; SPARE0's alpha read before a write is
// TEXTURE0's alpha.
struct ReadSet {
    CombRegMask read = 0, writtenRgb = 0, writtenAlpha = 0;
    void note(CombReg r, bool alphaGroup) {
        if (!inRegFile(r) || r == CombReg::Zero || r == CombReg::Constant0 ||
            r == CombReg::Constant1 || r == CombReg::Spare1)
            return;
        const bool done = ((alphaGroup ? writtenAlpha : writtenRgb) & combBit(r)) != 0;
        if (done) return;
        if (r == CombReg::Spare0) {
            if (alphaGroup) read |= combBit(CombReg::Texture0);
            return;
        }
        read |= combBit(r);
    }
    void noteInput(const CombInput& in) { note(in.reg, in.usage == CombUsage::Alpha); }
};

// The input mapping as mapped = mul·x + add: fixed in units of 1/(2S), and float.
void setMapping(OpInput& oi, CombMapping m, int32_t Si) {
    switch (m) {
        case CombMapping::UnsignedIdentity:
            oi.mulFixed = 2, oi.addFixed = 0;
            oi.mulFloat = 1, oi.addFloat = 0;
            break;
        case CombMapping::UnsignedInvert:
            oi.mulFixed = -2, oi.addFixed = 2 * Si;
            oi.mulFloat = -1, oi.addFloat = 1;
            break;
        case CombMapping::ExpandNormal:
            oi.mulFixed = 4, oi.addFixed = -2 * Si;
            oi.mulFloat = 2, oi.addFloat = -1;
            break;
        case CombMapping::ExpandNegate:
            oi.mulFixed = -4, oi.addFixed = 2 * Si;
            oi.mulFloat = -2, oi.addFloat = 1;
            break;
        case CombMapping::HalfBiasNormal:
            oi.mulFixed = 2, oi.addFixed = -Si;
            oi.mulFloat = 1, oi.addFloat = -0.5;
            break;
        case CombMapping::HalfBiasNegate:
            oi.mulFixed = -2, oi.addFixed = Si;
            oi.mulFloat = -1, oi.addFloat = 0.5;
            break;
        case CombMapping::SignedIdentity:
            oi.mulFixed = 2, oi.addFixed = 0;
            oi.mulFloat = 1, oi.addFloat = 0;
            break;
        case CombMapping::SignedNegate:
            oi.mulFixed = -2, oi.addFixed = 0;
            oi.mulFloat = -1, oi.addFloat = 0;
            break;
    }
}

// One variable (A..D) of a portion; a constant register is folded into konst. Returns
// whether the input is the constant 0 in every channel.
bool compileInput(const CombinerProgram& p, int64_t S, const CombInput& in, bool alpha,
                  const Constants& c0, const Constants& c1, OpInput& oi) {
    for (int ch = 0; ch < 3; ++ch)
        oi.comp[ch] = static_cast<uint8_t>(componentOf(in.usage, alpha ? 3 : ch));
    const CombMapping m = in.mapping;
    oi.isSigned = m == CombMapping::SignedIdentity || m == CombMapping::SignedNegate;
    setMapping(oi, m, static_cast<int32_t>(S));
    const bool isConst =
        in.reg == CombReg::Zero || in.reg == CombReg::Constant0 || in.reg == CombReg::Constant1;
    if (!isConst) {
        oi.reg = static_cast<int8_t>(idx(in.reg));
        return false;
    }
    oi.reg = -1;
    bool zero = true;
    for (int ch = 0; ch < 3; ++ch) {
        const int comp = oi.comp[ch];
        const double val = in.reg == CombReg::Zero        ? 0.0
                           : in.reg == CombReg::Constant0 ? c0[size_t(comp)]
                                                          : c1[size_t(comp)];
        if (p.fixedPoint()) {
            const FixedAr ar{S, false, false};
            oi.konstFixed[ch] = ar.mapped(p.encode(val), m);
            if (oi.konstFixed[ch] != 0) zero = false;
        } else {
            oi.konstFloat[ch] = FloatAr{}.mapped(p.quantize(val), m);
            if (oi.konstFloat[ch] != 0) zero = false;
        }
    }
    return zero;
}

// The rgb or alpha portion of a general stage; its reads into `reads`, the registers it
// writes into `written`.
OpPortion compilePortion(const CombinerProgram& p, int64_t S, const CombPortion& src, bool alpha,
                         const Constants& c0, const Constants& c1, ReadSet& reads,
                         CombRegMask& written) {
    OpPortion op;
    auto outIdx = [](CombReg r) -> int8_t {
        return r == CombReg::Discard ? int8_t(-1) : static_cast<int8_t>(idx(r));
    };
    op.abOut = outIdx(src.abOutput);
    op.cdOut = outIdx(src.cdOutput);
    op.sumOut = outIdx(src.sumOutput);
    op.active = op.abOut >= 0 || op.cdOut >= 0 || op.sumOut >= 0;
    op.abDot = src.abDot;
    op.cdDot = src.cdDot;
    op.mux = src.mux;
    op.needAb = op.abOut >= 0 || op.sumOut >= 0;
    op.needCd = op.cdOut >= 0 || op.sumOut >= 0;
    op.scaleMul = src.scale == CombScale::Two ? 2 : src.scale == CombScale::Four ? 4 : 1;
    op.halfScale = src.scale == CombScale::Half;
    op.biasHalf = src.bias == CombBias::MinusHalf;
    const CombInput* ins[4] = {&src.a, &src.b, &src.c, &src.d};
    bool zero[4] = {false, false, false, false};
    for (int v = 0; v < 4; ++v) {
        zero[v] = compileInput(p, S, *ins[v], alpha, c0, c1, op.in[v]);
        if (op.in[v].reg >= 0 && op.active && ((v < 2 && op.needAb) || (v >= 2 && op.needCd)))
            reads.noteInput(*ins[v]);
    }
    // A product with a constant-0 factor is 0 (x·0 = 0 exactly in both arithmetics up to the
    // sign of zero, which the register write removes).
    op.abZero = zero[0] || zero[1];
    op.cdZero = zero[2] || zero[3];
    if (op.active && op.mux && op.sumOut >= 0) reads.note(CombReg::Spare0, true);
    for (int8_t o : {op.abOut, op.cdOut, op.sumOut})
        if (o >= 0) written |= static_cast<CombRegMask>(1u << o);
    return op;
}

// The final combiner's reads (E, F only when EF_PRODUCT is used; SPARE0 and SECONDARY when
// SPARE0_PLUS_SECONDARY is).
void noteFinalReads(const FinalCombiner& f, ReadSet& reads) {
    const bool efUsed = f.a.reg == CombReg::EfProduct || f.b.reg == CombReg::EfProduct ||
                        f.c.reg == CombReg::EfProduct || f.d.reg == CombReg::EfProduct;
    const bool ssUsed = f.b.reg == CombReg::Spare0PlusSecondary ||
                        f.c.reg == CombReg::Spare0PlusSecondary ||
                        f.d.reg == CombReg::Spare0PlusSecondary;
    for (const CombInput* in : {&f.a, &f.b, &f.c, &f.d}) reads.noteInput(*in);
    reads.note(f.g.reg, f.g.usage == CombUsage::Alpha);
    if (efUsed) {
        reads.noteInput(f.e);
        reads.noteInput(f.f);
    }
    if (ssUsed) {
        reads.note(CombReg::Spare0, false);
        reads.note(CombReg::Secondary, false);
    }
}

}  // namespace

CombinerProgram CombinerProgram::compile(const CombinerSetup& setupIn, const CombinerKnobs& knobs) {
    validateSetup(setupIn, knobs);
    CombinerProgram p;
    p.setup_ = setupIn;
    p.knobs_ = knobs;
    p.scale_ = (1 << (knobs.bits - 1)) - 1;
    clampConstants(p.setup_);
    const int64_t S = p.scale_;
    ReadSet reads;
    for (int s = 0; s < p.setup_.numGeneral; ++s) {
        const GeneralCombiner& g = p.setup_.general[size_t(s)];
        const auto& c0 = p.setup_.perStageConstants ? g.constant0 : p.setup_.constant0;
        const auto& c1 = p.setup_.perStageConstants ? g.constant1 : p.setup_.constant1;
        OpStage st;
        CombRegMask stageRgb = 0, stageAlpha = 0;
        st.rgb = compilePortion(p, S, g.rgb, false, c0, c1, reads, stageRgb);
        st.alpha = compilePortion(p, S, g.alpha, true, c0, c1, reads, stageAlpha);
        reads.writtenRgb |= stageRgb;
        reads.writtenAlpha |= stageAlpha;
        p.stages_.push_back(st);
    }
    p.writeMask_ = reads.writtenRgb | reads.writtenAlpha;
    noteFinalReads(p.setup_.final, reads);
    p.readMask_ = reads.read;
    return p;
}

// ---- the generic (specification) routine -----------------------------------------------------

namespace {

template <class Ar>
using RegLane = typename Ar::V[kCombRegs][4];

// One portion of a general stage for one lane: reads `r` (values on entry), writes `nr`.
template <class Ar>
void genericPortion(const Ar& ar, const CombPortion& p, bool alpha, const RegLane<Ar>& r,
                    RegLane<Ar>& nr) {
    using V = typename Ar::V;
    const int nch = alpha ? 1 : 3;
    auto in = [&](const CombInput& ci, int ch) {
        const int comp = componentOf(ci.usage, alpha ? 3 : ch);
        return ar.mapped(r[idx(ci.reg)][comp], ci.mapping);
    };
    V ab[3], cd[3], sum[3];
    auto prod = [&](const CombInput& x, const CombInput& y, bool dot, V* outv) {
        if (dot) {
            V acc = ar.product(in(x, 0), in(y, 0));
            acc = ar.add(acc, ar.product(in(x, 1), in(y, 1)));
            acc = ar.add(acc, ar.product(in(x, 2), in(y, 2)));
            acc = ar.productDone(acc);
            for (int ch = 0; ch < nch; ++ch) outv[ch] = acc;
        } else {
            for (int ch = 0; ch < nch; ++ch)
                outv[ch] = ar.productDone(ar.product(in(x, ch), in(y, ch)));
        }
    };
    prod(p.a, p.b, p.abDot, ab);
    prod(p.c, p.d, p.cdDot, cd);
    const bool selAb = ar.muxSelectsAb(r[idx(CombReg::Spare0)][3]);
    for (int ch = 0; ch < nch; ++ch)
        sum[ch] = p.mux ? (selAb ? ab[ch] : cd[ch]) : ar.add(ab[ch], cd[ch]);
    const int scaleMul = p.scale == CombScale::Two ? 2 : p.scale == CombScale::Four ? 4 : 1;
    const bool half = p.scale == CombScale::Half, biasHalf = p.bias == CombBias::MinusHalf;
    auto store = [&](CombReg o, const V* v) {
        if (o == CombReg::Discard) return;
        for (int ch = 0; ch < nch; ++ch)
            nr[idx(o)][alpha ? 3 : ch] = ar.write(v[ch], biasHalf, scaleMul, half);
    };
    store(p.abOutput, ab);
    store(p.cdOutput, cd);
    store(p.sumOutput, sum);
}

template <class Ar>
void genericFinal(const Ar& ar, const CombinerSetup& s, const RegLane<Ar>& r, typename Ar::V rgb[3],
                  typename Ar::V& alpha) {
    using V = typename Ar::V;
    const FinalCombiner& f = s.final;
    auto regVal = [&](const CombInput& ci, int ch) {
        return r[idx(ci.reg)][componentOf(ci.usage, ch)];
    };
    auto input = [&](const CombInput& ci, int ch) -> V {
        V x;
        if (ci.reg == CombReg::EfProduct) {
            x = ci.usage == CombUsage::Alpha
                    ? V(0)
                    : ar.finalEf(ar.finalMapE(regVal(f.e, ch), f.e.mapping),
                                 ar.finalMapE(regVal(f.f, ch), f.f.mapping));
        } else if (ci.reg == CombReg::Spare0PlusSecondary) {
            x = ci.usage == CombUsage::Alpha
                    ? V(0)
                    : ar.finalSum(r[idx(CombReg::Spare0)][ch], r[idx(CombReg::Secondary)][ch],
                                  s.colorSumClamp);
        } else {
            x = ar.finalFromReg(regVal(ci, ch));
        }
        return ar.finalMap(x, ci.mapping);
    };
    for (int ch = 0; ch < 3; ++ch)
        rgb[ch] = ar.finalRgb(input(f.a, ch), input(f.b, ch), input(f.c, ch), input(f.d, ch));
    alpha = ar.finalAlpha(r[idx(f.g.reg)][componentOf(f.g.usage, 3)], f.g.mapping);
}

}  // namespace

template <class Real>
void CombinerProgram::runGeneric(CombinerQuadRegs<Real>& regs,
                                 raster::QuadColor<Real>& out) const noexcept {
    const bool fixed = fixedPoint();
    const int64_t S = scale_;
    const bool trunc = combRoundTruncates(knobs_.round);
    const bool prodRound =
        knobs_.round == CombRound::ProductNearest || knobs_.round == CombRound::ProductTruncate;
    auto laneRun = [&](const auto& ar, int l) {
        using Ar = std::decay_t<decltype(ar)>;
        using V = typename Ar::V;
        V r[kCombRegs][4];
        auto fromReal = [&](double x) -> V {
            if constexpr (std::is_same_v<V, int64_t>)
                return nearestCode(x, S);
            else
                return quantize(x);
        };
        auto fromConst = [&](double x) -> V {
            if constexpr (std::is_same_v<V, int64_t>)
                return encode(x);
            else
                return quantize(x);
        };
        for (int i = 0; i < kCombRegs; ++i)
            for (int c = 0; c < 4; ++c) r[i][c] = fromReal(static_cast<double>(regs.v[i][c][l]));
        for (int c = 0; c < 4; ++c) {
            r[idx(CombReg::Zero)][c] = V(0);
            r[idx(CombReg::Spare0)][c] = c == 3 ? r[idx(CombReg::Texture0)][3] : V(0);
            r[idx(CombReg::Spare1)][c] = V(0);
        }
        auto setConsts = [&](const std::array<double, 4>& c0, const std::array<double, 4>& c1) {
            for (int c = 0; c < 4; ++c) {
                r[idx(CombReg::Constant0)][c] = fromConst(c0[size_t(c)]);
                r[idx(CombReg::Constant1)][c] = fromConst(c1[size_t(c)]);
            }
        };
        for (int s = 0; s < setup_.numGeneral; ++s) {
            const GeneralCombiner& g = setup_.general[size_t(s)];
            if (setup_.perStageConstants)
                setConsts(g.constant0, g.constant1);
            else
                setConsts(setup_.constant0, setup_.constant1);
            V nr[kCombRegs][4];
            std::copy(&r[0][0], &r[0][0] + kCombRegs * 4, &nr[0][0]);
            genericPortion(ar, g.rgb, false, r, nr);
            genericPortion(ar, g.alpha, true, r, nr);
            std::copy(&nr[0][0], &nr[0][0] + kCombRegs * 4, &r[0][0]);
        }
        setConsts(setup_.constant0, setup_.constant1);
        V rgb[3], alpha;
        genericFinal(ar, setup_, r, rgb, alpha);
        auto toReal = [&](V v) { return toRealValue<Real>(v, S); };
        for (int i = 0; i < kCombRegs; ++i)
            if (writeMask_ & (1u << i))
                for (int c = 0; c < 4; ++c) regs.v[i][c][l] = toReal(r[i][c]);
        out.r[l] = toReal(rgb[0]);
        out.g[l] = toReal(rgb[1]);
        out.b[l] = toReal(rgb[2]);
        out.a[l] = toReal(alpha);
    };
    for (int l = 0; l < 4; ++l) {
        if (fixed)
            laneRun(FixedAr{S, trunc, prodRound}, l);
        else
            laneRun(FloatAr{}, l);
    }
}

// ---- the specialised routine: pre-decoded ops over SoA lanes ---------------------------------

namespace {

template <class Ar, class Prog>
struct Specialised {
    using V = typename Ar::V;
    using OpInput = typename Prog::OpInput;
    using OpPortion = typename Prog::OpPortion;
    static constexpr bool kFixed = std::is_same_v<V, int64_t>;

    // Mapped input of variable `oi` for channel ch over the 4 lanes.
    static void mappedIn(const OpInput& oi, int ch, const V (&r)[kCombRegs][4][4], V out[4]) {
        if (oi.reg < 0) {
            const V k = kFixed ? V(oi.konstFixed[ch]) : V(oi.konstFloat[ch]);
            for (int l = 0; l < 4; ++l) out[l] = k;
            return;
        }
        const V* x = r[oi.reg][oi.comp[ch]];
        if constexpr (kFixed) {
            const V mul = oi.mulFixed, add = oi.addFixed;
            if (oi.isSigned) {
                for (int l = 0; l < 4; ++l) out[l] = mul * x[l] + add;
            } else {
                for (int l = 0; l < 4; ++l) out[l] = mul * (x[l] > 0 ? x[l] : 0) + add;
            }
        } else {
            const V mul = oi.mulFloat, add = oi.addFloat;
            if (oi.isSigned) {
                for (int l = 0; l < 4; ++l) out[l] = mul * x[l] + add;
            } else {
                for (int l = 0; l < 4; ++l) out[l] = mul * (x[l] > 0 ? x[l] : 0.0) + add;
            }
        }
    }

    // AB (or CD) over lanes: out[ch][lane].
    static void product(const Ar& ar, const OpInput& x, const OpInput& y, bool dot, bool zero,
                        int nch, const V (&r)[kCombRegs][4][4], V out[3][4]) {
        if (zero) {
            for (int ch = 0; ch < nch; ++ch)
                for (int l = 0; l < 4; ++l) out[ch][l] = V(0);
            return;
        }
        V a[4], b[4];
        if (dot) {
            V acc[4];
            for (int ch = 0; ch < 3; ++ch) {
                mappedIn(x, ch, r, a);
                mappedIn(y, ch, r, b);
                for (int l = 0; l < 4; ++l)
                    acc[l] =
                        ch == 0 ? ar.product(a[l], b[l]) : ar.add(acc[l], ar.product(a[l], b[l]));
            }
            for (int l = 0; l < 4; ++l) acc[l] = ar.productDone(acc[l]);
            for (int ch = 0; ch < nch; ++ch)
                for (int l = 0; l < 4; ++l) out[ch][l] = acc[l];
            return;
        }
        for (int ch = 0; ch < nch; ++ch) {
            mappedIn(x, ch, r, a);
            mappedIn(y, ch, r, b);
            for (int l = 0; l < 4; ++l) out[ch][l] = ar.productDone(ar.product(a[l], b[l]));
        }
    }

    // Computes a portion into its (up to 3) pending writes.
    struct Pending {
        int8_t reg[3] = {-1, -1, -1};
        V v[3][3][4] = {};  // [output][channel][lane]
    };
    static void portion(const Ar& ar, const OpPortion& op, bool alpha,
                        const V (&r)[kCombRegs][4][4], Pending& pend) {
        if (!op.active) return;
        const int nch = alpha ? 1 : 3;
        V ab[3][4], cd[3][4];
        if (op.needAb) product(ar, op.in[0], op.in[1], op.abDot, op.abZero, nch, r, ab);
        if (op.needCd) product(ar, op.in[2], op.in[3], op.cdDot, op.cdZero, nch, r, cd);
        auto emit = [&](int slot, int8_t reg, const V(&src)[3][4]) {
            pend.reg[slot] = reg;
            for (int ch = 0; ch < nch; ++ch)
                for (int l = 0; l < 4; ++l)
                    pend.v[slot][ch][l] =
                        ar.write(src[ch][l], op.biasHalf, op.scaleMul, op.halfScale);
        };
        if (op.abOut >= 0) emit(0, op.abOut, ab);
        if (op.cdOut >= 0) emit(1, op.cdOut, cd);
        if (op.sumOut >= 0) {
            V sum[3][4];
            if (op.mux) {
                const V* s0a = r[idx(CombReg::Spare0)][3];
                for (int l = 0; l < 4; ++l) {
                    const bool selAb = ar.muxSelectsAb(s0a[l]);
                    for (int ch = 0; ch < nch; ++ch) sum[ch][l] = selAb ? ab[ch][l] : cd[ch][l];
                }
            } else {
                for (int ch = 0; ch < nch; ++ch)
                    for (int l = 0; l < 4; ++l) sum[ch][l] = ar.add(ab[ch][l], cd[ch][l]);
            }
            emit(2, op.sumOut, sum);
        }
    }
    static void commit(const Pending& pend, bool alpha, V (&r)[kCombRegs][4][4]) {
        for (int slot = 0; slot < 3; ++slot) {
            if (pend.reg[slot] < 0) continue;
            for (int ch = 0; ch < (alpha ? 1 : 3); ++ch)
                for (int l = 0; l < 4; ++l)
                    r[pend.reg[slot]][alpha ? 3 : ch][l] = pend.v[slot][ch][l];
        }
    }
};

}  // namespace

template <class Real>
void CombinerProgram::run(CombinerQuadRegs<Real>& regs,
                          raster::QuadColor<Real>& out) const noexcept {
    const int64_t S = scale_;
    auto go = [&](const auto& ar) {
        using Ar = std::decay_t<decltype(ar)>;
        using V = typename Ar::V;
        using Sp = Specialised<Ar, CombinerProgram>;
        constexpr bool kFixed = Sp::kFixed;
        V r[kCombRegs][4][4];
        const CombRegMask need = readMask_ | writeMask_;
        for (int i = 0; i < kCombRegs; ++i) {
            if (!(need & (1u << i))) continue;
            for (int c = 0; c < 4; ++c)
                for (int l = 0; l < 4; ++l) {
                    const double x = static_cast<double>(regs.v[i][c][l]);
                    if constexpr (kFixed)
                        r[i][c][l] = nearestCode(x, S);
                    else
                        r[i][c][l] = quantize(x);
                }
        }
        for (int c = 0; c < 4; ++c)
            for (int l = 0; l < 4; ++l) {
                r[idx(CombReg::Zero)][c][l] = V(0);
                r[idx(CombReg::Spare1)][c][l] = V(0);
                r[idx(CombReg::Spare0)][c][l] = V(0);
            }
        // SPARE0.alpha = TEXTURE0.alpha (read even when TEXTURE0 is not in the read mask: the
        // value is then only visible in the written SPARE0 of the report).
        for (int l = 0; l < 4; ++l) {
            const double x = static_cast<double>(regs.v[idx(CombReg::Texture0)][3][l]);
            if constexpr (kFixed)
                r[idx(CombReg::Spare0)][3][l] = nearestCode(x, S);
            else
                r[idx(CombReg::Spare0)][3][l] = quantize(x);
        }
        for (const OpStage& st : stages_) {
            typename Sp::Pending prgb, palpha;
            Sp::portion(ar, st.rgb, false, r, prgb);
            Sp::portion(ar, st.alpha, true, r, palpha);
            Sp::commit(prgb, false, r);
            Sp::commit(palpha, true, r);
        }
        // Final combiner: global constants.
        auto constVal = [&](CombReg reg, int comp) -> V {
            const auto& c = reg == CombReg::Constant0 ? setup_.constant0 : setup_.constant1;
            if constexpr (kFixed)
                return encode(c[size_t(comp)]);
            else
                return quantize(c[size_t(comp)]);
        };
        const FinalCombiner& f = setup_.final;
        auto regLanes = [&](const CombInput& ci, int comp, V outv[4]) {
            if (ci.reg == CombReg::Constant0 || ci.reg == CombReg::Constant1) {
                const V k = constVal(ci.reg, comp);
                for (int l = 0; l < 4; ++l) outv[l] = k;
            } else {
                for (int l = 0; l < 4; ++l) outv[l] = r[idx(ci.reg)][comp][l];
            }
        };
        auto input = [&](const CombInput& ci, int ch, V outv[4]) {
            if (ci.reg == CombReg::EfProduct || ci.reg == CombReg::Spare0PlusSecondary) {
                if (ci.usage == CombUsage::Alpha) {
                    for (int l = 0; l < 4; ++l) outv[l] = ar.finalMap(V(0), ci.mapping);
                    return;
                }
                V x[4];
                if (ci.reg == CombReg::EfProduct) {
                    V e[4], fv[4];
                    regLanes(f.e, componentOf(f.e.usage, ch), e);
                    regLanes(f.f, componentOf(f.f.usage, ch), fv);
                    for (int l = 0; l < 4; ++l)
                        x[l] = ar.finalEf(ar.finalMapE(e[l], f.e.mapping),
                                          ar.finalMapE(fv[l], f.f.mapping));
                } else {
                    for (int l = 0; l < 4; ++l)
                        x[l] = ar.finalSum(r[idx(CombReg::Spare0)][ch][l],
                                           r[idx(CombReg::Secondary)][ch][l], setup_.colorSumClamp);
                }
                for (int l = 0; l < 4; ++l) outv[l] = ar.finalMap(x[l], ci.mapping);
                return;
            }
            V k[4];
            regLanes(ci, componentOf(ci.usage, ch), k);
            for (int l = 0; l < 4; ++l) outv[l] = ar.finalMap(ar.finalFromReg(k[l]), ci.mapping);
        };
        auto toReal = [&](V v) { return toRealValue<Real>(v, S); };
        Real* dst[3] = {out.r, out.g, out.b};
        for (int ch = 0; ch < 3; ++ch) {
            V a[4], b[4], c[4], d[4];
            input(f.a, ch, a);
            input(f.b, ch, b);
            input(f.c, ch, c);
            input(f.d, ch, d);
            for (int l = 0; l < 4; ++l) dst[ch][l] = toReal(ar.finalRgb(a[l], b[l], c[l], d[l]));
        }
        {
            V g[4];
            regLanes(f.g, componentOf(f.g.usage, 3), g);
            for (int l = 0; l < 4; ++l) out.a[l] = toReal(ar.finalAlpha(g[l], f.g.mapping));
        }
        for (int i = 0; i < kCombRegs; ++i)
            if (writeMask_ & (1u << i))
                for (int c = 0; c < 4; ++c)
                    for (int l = 0; l < 4; ++l) regs.v[i][c][l] = toReal(r[i][c][l]);
    };
    if (fixedPoint()) {
        const bool prodRound =
            knobs_.round == CombRound::ProductNearest || knobs_.round == CombRound::ProductTruncate;
        go(FixedAr{S, combRoundTruncates(knobs_.round), prodRound});
    } else {
        go(FloatAr{});
    }
}

template void CombinerProgram::run<float>(CombinerQuadRegs<float>&,
                                          raster::QuadColor<float>&) const noexcept;
template void CombinerProgram::run<double>(CombinerQuadRegs<double>&,
                                           raster::QuadColor<double>&) const noexcept;
template void CombinerProgram::runGeneric<float>(CombinerQuadRegs<float>&,
                                                 raster::QuadColor<float>&) const noexcept;
template void CombinerProgram::runGeneric<double>(CombinerQuadRegs<double>&,
                                                  raster::QuadColor<double>&) const noexcept;
template void CombinerProgram::load<float>(CombinerQuadRegs<float>&, CombReg,
                                           const raster::QuadColor<float>&) const noexcept;
template void CombinerProgram::load<double>(CombinerQuadRegs<double>&, CombReg,
                                            const raster::QuadColor<double>&) const noexcept;

}  // namespace tetrast::pipeline
