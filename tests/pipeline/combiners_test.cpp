// NV_register_combiners / 2 (pipeline/combiners.h, docs/pipeline.md §8): every input
// mapping on every 9-bit value against an independent rational model, the spec-derived cases
// of §7.6, parallel reads, per-stage constants, the read mask, and the specialised routine
// against the generic one on random setups (bit for bit).
#include "pipeline/combiners.h"

#include <gtest/gtest.h>

#include <cstring>
#include <numeric>
#include <random>

#include "core/error.h"
#include "pipeline/profile.h"
#include "raster/formats.h"

namespace tetrast::pipeline {
namespace {

using M = CombMapping;
using R = CombReg;
using U = CombUsage;

// ---- independent model: exact rationals, the §7.2 table written literally -----------------
struct Q {
    int64_t n, d;  // d > 0
};
Q norm(Q a) {
    const int64_t g = std::gcd(a.n < 0 ? -a.n : a.n, a.d);
    return g ? Q{a.n / g, a.d / g} : a;
}
Q operator+(Q a, Q b) { return norm({a.n * b.d + b.n * a.d, a.d * b.d}); }
Q operator-(Q a, Q b) { return norm({a.n * b.d - b.n * a.d, a.d * b.d}); }
Q operator*(Q a, Q b) { return norm({a.n * b.n, a.d * b.d}); }
bool operator<(Q a, Q b) { return a.n * b.d < b.n * a.d; }
Q qmax(Q a, Q b) { return a < b ? b : a; }
Q qmin(Q a, Q b) { return a < b ? a : b; }
Q clampQ(Q x, Q lo, Q hi) { return qmin(qmax(x, lo), hi); }
int64_t floorQ(Q a) {
    int64_t q = a.n / a.d;
    if (a.n % a.d != 0 && a.n < 0) --q;
    return q;
}
const Q kZero{0, 1}, kOne{1, 1}, kHalf{1, 2}, kTwo{2, 1};

Q modelMap(M m, Q e) {
    switch (m) {
        case M::UnsignedIdentity:
            return qmax(kZero, e);
        case M::UnsignedInvert:
            return kOne - clampQ(e, kZero, kOne);
        case M::ExpandNormal:
            return kTwo * qmax(kZero, e) - kOne;
        case M::ExpandNegate:
            return kZero - kTwo * qmax(kZero, e) + kOne;
        case M::HalfBiasNormal:
            return qmax(kZero, e) - kHalf;
        case M::HalfBiasNegate:
            return kZero - qmax(kZero, e) + kHalf;
        case M::SignedIdentity:
            return e;
        case M::SignedNegate:
            return kZero - e;
    }
    return kZero;
}
// Register write: clamp to [−1,1], k = floor(x·255 + ½) or floor(x·255).
int64_t modelWrite(Q x, bool truncate) {
    x = clampQ(x, Q{-1, 1}, kOne);
    const Q y = x * Q{255, 1};
    return truncate ? floorQ(y) : floorQ(y + kHalf);
}

CombinerKnobs fixedKnobs(CombRound r = CombRound::WriteNearest) {
    CombinerKnobs k;
    k.round = r;
    return k;
}
CombinerKnobs floatKnobs() {
    CombinerKnobs k;
    k.arith = CombArith::Float;
    return k;
}

template <class Real>
void fillAll(CombinerQuadRegs<Real>& regs, Real v) {
    for (auto& r : regs.v)
        for (auto& c : r)
            for (auto& l : c) l = v;
}

// Loads (r,g,b,a) into every lane of register `reg`.
template <class Real>
void loadSame(const CombinerProgram& p, CombinerQuadRegs<Real>& regs, R reg,
              std::array<double, 4> v) {
    raster::QuadColor<Real> c;
    for (int l = 0; l < 4; ++l) {
        c.r[l] = static_cast<Real>(v[0]);
        c.g[l] = static_cast<Real>(v[1]);
        c.b[l] = static_cast<Real>(v[2]);
        c.a[l] = static_cast<Real>(v[3]);
    }
    p.load(regs, reg, c);
}

// A setup with one stage whose RGB and alpha portions are "out = A·1" (B = ZERO inverted).
CombinerSetup passThrough(CombInput rgbA, CombInput alphaA, R out, CombScale s = CombScale::One,
                          CombBias b = CombBias::None) {
    CombinerSetup st;
    for (int alpha = 0; alpha < 2; ++alpha) {
        CombPortion& p = alpha ? st.general[0].alpha : st.general[0].rgb;
        const U u = alpha ? U::Alpha : U::Rgb;
        p.a = alpha ? alphaA : rgbA;
        p.b = {R::Zero, M::UnsignedInvert, u};
        p.c = p.d = {R::Zero, M::UnsignedIdentity, u};
        p.abOutput = out;
        p.sumOutput = R::Discard;
        p.scale = s;
        p.bias = b;
    }
    return st;
}

// ---- every mapping × every 9-bit value ---------------------------------------------------

TEST(Combiners, EveryMappingOnEveryNineBitValueMatchesTheRationalModel) {
    for (CombRound round : {CombRound::WriteNearest, CombRound::WriteTruncate}) {
        const bool trunc = round == CombRound::WriteTruncate;
        for (int mi = 0; mi < kCombMappings; ++mi) {
            const M m = static_cast<M>(mi);
            for (CombScale sc : {CombScale::One, CombScale::Two, CombScale::Half}) {
                const CombinerProgram p =
                    CombinerProgram::compile(passThrough({R::Texture0, m, U::Rgb},
                                                         {R::Texture0, m, U::Alpha}, R::Spare1, sc),
                                             fixedKnobs(round));
                const Q scaleQ = sc == CombScale::Two ? kTwo : sc == CombScale::Half ? kHalf : kOne;
                for (int k = raster::kComb9Min; k <= raster::kComb9Max; k += 4) {
                    // Four consecutive codes in the four lanes, rgb and alpha.
                    CombinerQuadRegs<double> regs;
                    fillAll(regs, 0.0);
                    raster::QuadColor<double> c;
                    for (int l = 0; l < 4; ++l) {
                        const double v = raster::decodeComb9(static_cast<int16_t>(k + l));
                        c.r[l] = c.g[l] = c.b[l] = c.a[l] = v;
                    }
                    p.load(regs, R::Texture0, c);
                    for (int l = 0; l < 4; ++l) ASSERT_EQ(p.rawOf(regs.v[8][0][l]), k + l);
                    raster::QuadColor<double> out;
                    p.run(regs, out);
                    for (int l = 0; l < 4; ++l) {
                        const int64_t want = modelWrite(modelMap(m, Q{k + l, 255}) * scaleQ, trunc);
                        for (int ch = 0; ch < 4; ++ch)
                            ASSERT_EQ(p.rawOf(regs.v[static_cast<int>(R::Spare1)][ch][l]), want)
                                << toString(m) << " k=" << k + l << " channel " << ch
                                << (trunc ? " truncate" : " nearest");
                    }
                }
            }
        }
    }
}

TEST(Combiners, EveryMappingInFloatArithmeticIsTheTableFormula) {
    for (int mi = 0; mi < kCombMappings; ++mi) {
        const M m = static_cast<M>(mi);
        const CombinerProgram p = CombinerProgram::compile(
            passThrough({R::Texture0, m, U::Rgb}, {R::Texture0, m, U::Alpha}, R::Spare1),
            floatKnobs());
        for (int k = -256; k <= 255; ++k) {
            const double e = std::max(-1.0, k / 255.0);
            CombinerQuadRegs<double> regs;
            fillAll(regs, 0.0);
            loadSame(p, regs, R::Texture0, {e, e, e, e});
            raster::QuadColor<double> out;
            p.run(regs, out);
            const double pe = e > 0 ? e : 0.0;
            double want = 0;
            switch (m) {
                case M::UnsignedIdentity:
                    want = pe;
                    break;
                case M::UnsignedInvert:
                    want = 1.0 - pe;
                    break;
                case M::ExpandNormal:
                    want = 2.0 * pe - 1.0;
                    break;
                case M::ExpandNegate:
                    want = 1.0 - 2.0 * pe;
                    break;
                case M::HalfBiasNormal:
                    want = pe - 0.5;
                    break;
                case M::HalfBiasNegate:
                    want = 0.5 - pe;
                    break;
                case M::SignedIdentity:
                    want = e;
                    break;
                case M::SignedNegate:
                    want = -e;
                    break;
            }
            ASSERT_EQ(regs.v[static_cast<int>(R::Spare1)][0][0], want + 0.0) << toString(m) << k;
            ASSERT_EQ(regs.v[static_cast<int>(R::Spare1)][3][2], want + 0.0) << toString(m) << k;
        }
    }
}

// ---- §7.6 -----------------------------------------------------------------------------------

// Runs "spare1 = map(tex0)·1" on (x, x, x, x) and returns spare1.r.
double mapOne(M m, double x, const CombinerKnobs& k) {
    const CombinerProgram p = CombinerProgram::compile(
        passThrough({R::Texture0, m, U::Rgb}, {R::Texture0, m, U::Alpha}, R::Spare1), k);
    CombinerQuadRegs<double> regs;
    fillAll(regs, 0.0);
    loadSame(p, regs, R::Texture0, {x, x, x, x});
    raster::QuadColor<double> out;
    p.run(regs, out);
    return regs.v[static_cast<int>(R::Spare1)][0][0];
}

TEST(Combiners, Spec76Item1MappingValues) {
    const CombinerKnobs f = floatKnobs();
    EXPECT_EQ(mapOne(M::UnsignedIdentity, -0.5, f), 0.0);
    EXPECT_EQ(mapOne(M::UnsignedInvert, 0.25, f), 0.75);
    EXPECT_EQ(mapOne(M::UnsignedInvert, -0.5, f), 1.0);
    EXPECT_EQ(mapOne(M::ExpandNormal, 0.5, f), 0.0);
    EXPECT_EQ(mapOne(M::ExpandNormal, 1.0, f), 1.0);
    EXPECT_EQ(mapOne(M::ExpandNormal, 0.0, f), -1.0);
    EXPECT_EQ(mapOne(M::ExpandNormal, -0.3, f), -1.0);
    EXPECT_EQ(mapOne(M::ExpandNegate, 0.75, f), -0.5);
    EXPECT_EQ(mapOne(M::HalfBiasNormal, 0.25, f), -0.25);
    EXPECT_EQ(mapOne(M::HalfBiasNegate, 0.25, f), 0.25);
    EXPECT_EQ(mapOne(M::SignedNegate, -0.5, f), 0.5);
    // The 9-bit grid: values exact on it map as in the spec; 0.5 loads as 128/255, so
    // EXPAND_NORMAL(0.5) is 1/255 there (the grid has no exact ½).
    const CombinerKnobs g = fixedKnobs();
    EXPECT_EQ(mapOne(M::UnsignedIdentity, -0.5, g), 0.0);
    EXPECT_EQ(mapOne(M::UnsignedInvert, -0.5, g), 1.0);
    EXPECT_EQ(mapOne(M::ExpandNormal, 1.0, g), 1.0);
    EXPECT_EQ(mapOne(M::ExpandNormal, 0.0, g), -1.0);
    EXPECT_EQ(mapOne(M::ExpandNormal, -0.3, g), -1.0);
    EXPECT_EQ(mapOne(M::ExpandNormal, 0.5, g), 1.0 / 255.0);
    EXPECT_EQ(mapOne(M::SignedNegate, -1.0, g), 1.0);
    // 0.25 → k = 64 (63.75 rounded): invert = 191/255, half-bias = (128 − 255)/510 → write
    // rounds −63.5 half up to −63.
    EXPECT_EQ(mapOne(M::UnsignedInvert, 0.25, g), 191.0 / 255.0);
    EXPECT_EQ(mapOne(M::HalfBiasNormal, 0.25, g), -63.0 / 255.0);
}

TEST(Combiners, Spec76Item2BiasScaleAndClamp) {
    for (const CombinerKnobs& k : {floatKnobs(), fixedKnobs()}) {
        // AB = 0.75 (tex0 · 1), bias −½, scale 2 → 0.5. On the grid 0.75 → 191/255, which
        // gives (191/255 − ½)·2 = 127/255.
        CombinerSetup st = passThrough({R::Texture0, M::UnsignedIdentity, U::Rgb},
                                       {R::Texture0, M::UnsignedIdentity, U::Alpha}, R::Spare1,
                                       CombScale::Two, CombBias::MinusHalf);
        CombinerProgram p = CombinerProgram::compile(st, k);
        CombinerQuadRegs<double> regs;
        fillAll(regs, 0.0);
        loadSame(p, regs, R::Texture0, {0.75, 0.75, 0.75, 0.75});
        raster::QuadColor<double> out;
        p.run(regs, out);
        const double want = p.fixedPoint() ? 127.0 / 255.0 : 0.5;
        EXPECT_EQ(regs.v[static_cast<int>(R::Spare1)][1][3], want);
        EXPECT_EQ(regs.v[static_cast<int>(R::Spare1)][3][0], want);

        // AB + CD = 1.5 → 1 and −1.5 → −1 (sum output).
        for (double sign : {1.0, -1.0}) {
            CombinerSetup s2;
            CombPortion& q = s2.general[0].rgb;
            const M m = sign > 0 ? M::SignedIdentity : M::SignedNegate;
            q.a = {R::Texture0, m, U::Rgb};  // ±1
            q.b = {R::Zero, M::UnsignedInvert, U::Rgb};
            q.c = {R::Texture1, m, U::Rgb};  // ±0.5
            q.d = {R::Zero, M::UnsignedInvert, U::Rgb};
            q.sumOutput = R::Spare0;
            CombinerProgram p2 = CombinerProgram::compile(s2, k);
            fillAll(regs, 0.0);
            loadSame(p2, regs, R::Texture0, {1, 1, 1, 1});
            loadSame(p2, regs, R::Texture1, {0.5, 0.5, 0.5, 0.5});
            p2.run(regs, out);
            EXPECT_EQ(regs.v[static_cast<int>(R::Spare0)][0][0], sign);
        }
    }
}

TEST(Combiners, Spec76Item3MuxComparesSpare0AlphaOnEntryWithHalf) {
    for (const CombinerKnobs& k : {floatKnobs(), fixedKnobs()}) {
        CombinerSetup st;
        CombPortion& q = st.general[0].rgb;
        q.a = {R::Texture1, M::UnsignedIdentity, U::Rgb};  // AB = tex1
        q.b = {R::Zero, M::UnsignedInvert, U::Rgb};
        q.c = {R::Texture2, M::UnsignedIdentity, U::Rgb};  // CD = tex2
        q.d = {R::Zero, M::UnsignedInvert, U::Rgb};
        q.mux = true;
        q.sumOutput = R::Spare1;
        // The alpha portion overwrites SPARE0.alpha in the same stage: MUX must not see it.
        CombPortion& a = st.general[0].alpha;
        a.a = {R::Zero, M::UnsignedInvert, U::Alpha};
        a.b = {R::Zero, M::UnsignedInvert, U::Alpha};
        a.abOutput = R::Spare0;
        a.sumOutput = R::Discard;
        CombinerProgram p = CombinerProgram::compile(st, k);
        CombinerQuadRegs<double> regs;
        fillAll(regs, 0.0);
        raster::QuadColor<double> t0;
        const double alphas[4] = {0.49, 0.5, 0.0, 1.0};
        for (int l = 0; l < 4; ++l) {
            t0.r[l] = t0.g[l] = t0.b[l] = 0;
            t0.a[l] = alphas[l];  // SPARE0.alpha starts as TEXTURE0.alpha
        }
        p.load(regs, R::Texture0, t0);
        loadSame(p, regs, R::Texture1, {0.2, 0.2, 0.2, 0});
        loadSame(p, regs, R::Texture2, {0.8, 0.8, 0.8, 0});
        raster::QuadColor<double> out;
        p.run(regs, out);
        const double ab = p.quantize(0.2), cd = p.quantize(0.8);
        const int s1 = static_cast<int>(R::Spare1);
        EXPECT_EQ(regs.v[s1][0][0], ab);  // 0.49 < ½
        EXPECT_EQ(regs.v[s1][0][1], cd);  // exactly ½ (or 128/255) → CD
        EXPECT_EQ(regs.v[s1][1][2], ab);
        EXPECT_EQ(regs.v[s1][2][3], cd);
        EXPECT_EQ(regs.v[static_cast<int>(R::Spare0)][3][0], 1.0);  // the alpha write happened
        EXPECT_TRUE(p.readsRegister(R::Texture0));
    }
}

TEST(Combiners, Spec76Item4DotProductOfExpandedNormals) {
    for (const CombinerKnobs& k : {floatKnobs(), fixedKnobs()}) {
        CombinerSetup st;
        CombPortion& q = st.general[0].rgb;
        q.a = {R::Texture0, M::ExpandNormal, U::Rgb};
        q.b = {R::Texture0, M::ExpandNormal, U::Rgb};
        q.abDot = true;
        q.abOutput = R::Spare0;
        q.sumOutput = R::Discard;
        CombinerProgram p = CombinerProgram::compile(st, k);
        CombinerQuadRegs<double> regs;
        fillAll(regs, 0.0);
        loadSame(p, regs, R::Texture0, {1, 0.5, 0.5, 1});
        raster::QuadColor<double> out;
        p.run(regs, out);
        for (int ch = 0; ch < 3; ++ch) EXPECT_EQ(regs.v[static_cast<int>(R::Spare0)][ch][2], 1.0);
    }
    // A dot product below 1 on the grid: (0.6, 0.8, 0) as codes → exact rational check.
    CombinerSetup st;
    CombPortion& q = st.general[0].rgb;
    q.a = {R::Texture0, M::SignedIdentity, U::Rgb};
    q.b = {R::Texture1, M::SignedIdentity, U::Rgb};
    q.abDot = true;
    q.abOutput = R::Spare0;
    q.sumOutput = R::Discard;
    CombinerProgram p = CombinerProgram::compile(st, fixedKnobs());
    CombinerQuadRegs<double> regs;
    fillAll(regs, 0.0);
    loadSame(p, regs, R::Texture0, {0.6, 0.8, -0.3, 0});
    loadSame(p, regs, R::Texture1, {0.5, -0.25, 0.9, 0});
    raster::QuadColor<double> out;
    p.run(regs, out);
    Q dot = kZero;
    const double a[3] = {0.6, 0.8, -0.3}, b[3] = {0.5, -0.25, 0.9};
    for (int i = 0; i < 3; ++i) dot = dot + Q{p.encode(a[i]), 255} * Q{p.encode(b[i]), 255};
    EXPECT_EQ(p.rawOf(regs.v[static_cast<int>(R::Spare0)][1][0]), modelWrite(dot, false));
}

TEST(Combiners, Spec76Item5DefaultStateIsPrimaryThenFogColourSum) {
    const CombinerSetup st;  // GL initial state
    for (const CombinerKnobs& k : {floatKnobs(), fixedKnobs()}) {
        CombinerProgram p = CombinerProgram::compile(st, k);
        EXPECT_TRUE(p.readsRegister(R::Primary));
        EXPECT_TRUE(p.readsRegister(R::Secondary));
        EXPECT_TRUE(p.readsRegister(R::Fog));
        EXPECT_FALSE(p.readsRegister(R::Texture0));
        EXPECT_FALSE(p.readsRegister(R::Texture1));
        CombinerQuadRegs<double> regs;
        fillAll(regs, 0.0);
        const std::array<double, 4> prim{0.2, 0.4, 0.6, 0.8}, sec{0.1, 0.3, 0.5, 0},
            fog{0.9, 0.7, 0.5, 0.25};
        loadSame(p, regs, R::Primary, prim);
        loadSame(p, regs, R::Secondary, sec);
        loadSame(p, regs, R::Fog, fog);
        raster::QuadColor<double> out;
        p.run(regs, out);
        for (int ch = 0; ch < 4; ++ch)
            EXPECT_EQ(regs.v[static_cast<int>(R::Spare0)][ch][1],
                      regs.v[static_cast<int>(R::Primary)][ch][1]);
        const double* o[3] = {out.r, out.g, out.b};
        for (int ch = 0; ch < 3; ++ch) {
            if (p.fixedPoint()) {
                // Exact model on codes: f·(s0 + sec) + (1 − f)·fogc, then k/255 half up.
                const int64_t f = p.encode(fog[3]), s0 = p.encode(prim[size_t(ch)]),
                              s1 = p.encode(sec[size_t(ch)]), fc = p.encode(fog[size_t(ch)]);
                const Q x = qmin(Q{f, 255} * Q{s0 + s1, 255} + Q{255 - f, 255} * Q{fc, 255}, kOne);
                EXPECT_EQ(p.rawOf(o[ch][3]), floorQ(x * Q{255, 1} + kHalf)) << ch;
            } else {
                const double want = std::min(fog[3] * (prim[size_t(ch)] + sec[size_t(ch)]) +
                                                 (1.0 - fog[3]) * fog[size_t(ch)],
                                             1.0);
                EXPECT_EQ(o[ch][3], want) << ch;
            }
        }
        EXPECT_EQ(out.a[0], regs.v[static_cast<int>(R::Primary)][3][0]);
    }
}

TEST(Combiners, Spec76Item6FinalCombinerSaturatesAndInvertsNegativeProducts) {
    for (const CombinerKnobs& k : {floatKnobs(), fixedKnobs()}) {
        CombinerSetup st;
        st.general[0].rgb.sumOutput = R::Discard;
        st.general[0].alpha.sumOutput = R::Discard;
        FinalCombiner& f = st.final;
        f.a = {R::Texture0, M::UnsignedIdentity, U::Rgb};  // 0.25
        f.b = {R::Zero, M::UnsignedInvert, U::Rgb};        // 1
        f.c = {R::Texture1, M::UnsignedIdentity, U::Rgb};  // 0.5
        f.d = {R::Texture1, M::UnsignedIdentity, U::Rgb};  // 0.5
        f.g = {R::Texture2, M::UnsignedInvert, U::Alpha};  // 1 − clamp(−0.5) = 1
        CombinerProgram p = CombinerProgram::compile(st, k);
        CombinerQuadRegs<double> regs;
        fillAll(regs, 0.0);
        loadSame(p, regs, R::Texture0, {0.25, 0.25, 0.25, 0});
        loadSame(p, regs, R::Texture1, {0.5, 0.5, 0.5, 0});
        loadSame(p, regs, R::Texture2, {0, 0, 0, -0.5});
        raster::QuadColor<double> out;
        p.run(regs, out);
        EXPECT_EQ(out.r[0], 1.0);  // min(0.25 + 0.375 + 0.5, 1)
        EXPECT_EQ(out.b[3], 1.0);
        EXPECT_EQ(out.a[2], 1.0);

        // E·F of a negative E under UNSIGNED_INVERT: E = 1 − clamp(−0.5, 0, 1) = 1, F = 1,
        // D = E_TIMES_F → 1; A = E_TIMES_F inverted → 0.
        f.a = {R::EfProduct, M::UnsignedInvert, U::Rgb};
        f.b = {R::Texture1, M::UnsignedIdentity, U::Rgb};
        f.c = {R::Zero, M::UnsignedIdentity, U::Rgb};
        f.d = {R::EfProduct, M::UnsignedIdentity, U::Rgb};
        f.e = {R::Texture2, M::UnsignedInvert, U::Alpha};
        f.f = {R::Zero, M::UnsignedInvert, U::Rgb};
        loadSame(p, regs, R::Texture2, {0, 0, 0, -0.5});
        p = CombinerProgram::compile(st, k);
        p.run(regs, out);
        EXPECT_EQ(out.g[1], 1.0);
        // Now E = 0.25 (tex0): A = 1 − 0.25 = 0.75, B = 0.5, D = 0.25 → 0.625.
        f.e = {R::Texture0, M::UnsignedIdentity, U::Rgb};
        p = CombinerProgram::compile(st, k);
        p.run(regs, out);
        if (p.fixedPoint()) {
            const int64_t e = p.encode(0.25), b = p.encode(0.5);
            const Q x = Q{255 - e, 255} * Q{b, 255} + Q{e, 255};
            EXPECT_EQ(p.rawOf(out.r[0]), floorQ(x * Q{255, 1} + kHalf));
        } else {
            EXPECT_EQ(out.r[0], 0.625);
        }
    }
}

TEST(Combiners, Spec76Item7NineBitGrid) {
    const CombinerProgram p = CombinerProgram::compile(CombinerSetup{}, fixedKnobs());
    EXPECT_EQ(p.gridScale(), 255);
    EXPECT_EQ(p.encode(1.0), 255);
    EXPECT_EQ(p.encode(-1.0), -255);
    EXPECT_EQ(p.encode(-2.0), -256);
    EXPECT_NEAR(p.quantize(-2.0), -1.00392, 5e-6);
    EXPECT_EQ(p.quantize(-256.0 / 255.0), -256.0 / 255.0);
    EXPECT_NEAR(raster::decodeSnorm8(127, raster::SignedDecode::Nvidia), 0.99219, 5e-6);
    EXPECT_EQ(raster::decodeSnorm8(-128, raster::SignedDecode::Nvidia), -1.0f);
    EXPECT_NEAR(raster::decodeSnorm16(32767, raster::SignedDecode::Nvidia), 0.99997, 5e-6);
    // Signed texels enter the registers on the 9-bit grid: 127/128 → 253/255 (252.98).
    EXPECT_EQ(p.encode(raster::decodeSnorm8(127, raster::SignedDecode::Nvidia)), 253);
    EXPECT_EQ(p.encode(raster::decodeSnorm8(-128, raster::SignedDecode::Nvidia)), -255);
    // Every 8-bit colour is exact; binary32 decoded grid values load back to themselves,
    // also under truncation.
    const CombinerProgram t =
        CombinerProgram::compile(CombinerSetup{}, fixedKnobs(CombRound::WriteTruncate));
    for (int k = -256; k <= 255; ++k) {
        EXPECT_EQ(p.encode(raster::decodeComb9f(static_cast<int16_t>(k))), k);
        EXPECT_EQ(t.encode(raster::decodeComb9f(static_cast<int16_t>(k))), k);
        EXPECT_EQ(p.encode(raster::decodeComb9(static_cast<int16_t>(k))),
                  raster::encodeComb9(raster::decodeComb9(static_cast<int16_t>(k))));
    }
    EXPECT_EQ(p.encode(0.5), 128);  // 127.5 half up
    EXPECT_EQ(t.encode(0.5), 127);  // floor
    EXPECT_EQ(p.encode(std::numeric_limits<double>::quiet_NaN()), 0);
    // Other widths: bits = 10 → k/511.
    CombinerKnobs k10 = fixedKnobs();
    k10.bits = 10;
    const CombinerProgram p10 = CombinerProgram::compile(CombinerSetup{}, k10);
    EXPECT_EQ(p10.gridScale(), 511);
    EXPECT_EQ(p10.encode(0.5), 256);
    EXPECT_EQ(p10.encode(-5.0), -512);
}

void expectInvalid(const CombinerSetup& st, const std::string& what) {
    try {
        (void)CombinerProgram::compile(st, fixedKnobs());
        ADD_FAILURE() << "accepted; expected an error containing '" << what << "'";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
}

TEST(Combiners, Spec76Item8InvalidSetupsAreLocatedErrors) {
    CombinerSetup st;
    st.general[0].rgb.scale = CombScale::Four;
    st.general[0].rgb.bias = CombBias::MinusHalf;
    expectInvalid(st, "general combiner 0 rgb: bias -1/2 is not allowed with scale 1/2 or 4");
    st = CombinerSetup{};
    st.general[0].alpha.scale = CombScale::Half;
    st.general[0].alpha.bias = CombBias::MinusHalf;
    expectInvalid(st, "general combiner 0 alpha: bias -1/2");
    st = CombinerSetup{};
    st.general[0].alpha.abDot = true;
    expectInvalid(st, "dot products are allowed only in the RGB portion");
    st = CombinerSetup{};
    st.numGeneral = 2;
    st.general[1].rgb.c = {R::Fog, M::UnsignedIdentity, U::Alpha};
    expectInvalid(st, "general combiner 1 rgb variable C: FOG alpha is readable only");
    st = CombinerSetup{};
    st.general[0].rgb.abOutput = R::Spare1;
    st.general[0].rgb.cdOutput = R::Spare1;
    expectInvalid(st, "AB output and CD output both write SPARE1");
    st = CombinerSetup{};
    st.general[0].rgb.b = {R::Texture0, M::UnsignedIdentity, U::Blue};
    expectInvalid(st, "variable B: BLUE component usage in the RGB portion");
    st = CombinerSetup{};
    st.general[0].alpha.d = {R::Texture0, M::UnsignedIdentity, U::Rgb};
    expectInvalid(st, "general combiner 0 alpha variable D: RGB component usage");
    st = CombinerSetup{};
    st.general[0].rgb.sumOutput = R::Constant0;
    expectInvalid(st, "sum output CONSTANT_COLOR0 is not a writable register");
    st = CombinerSetup{};
    st.general[0].rgb.a = {R::EfProduct, M::UnsignedIdentity, U::Rgb};
    expectInvalid(st, "E_TIMES_F is a final-combiner input only");
    st = CombinerSetup{};
    st.final.a = {R::Spare0PlusSecondary, M::UnsignedIdentity, U::Rgb};
    expectInvalid(st, "final combiner variable A: SPARE0_PLUS_SECONDARY_COLOR");
    st = CombinerSetup{};
    st.final.e = {R::EfProduct, M::UnsignedIdentity, U::Rgb};
    expectInvalid(st, "final combiner variable E: E_TIMES_F is not an input of E, F or G");
    st = CombinerSetup{};
    st.final.c = {R::Texture0, M::ExpandNormal, U::Rgb};
    expectInvalid(st, "final combiner variable C: mapping EXPAND_NORMAL");
    st = CombinerSetup{};
    st.final.g = {R::Texture0, M::UnsignedIdentity, U::Rgb};
    expectInvalid(st, "G takes ALPHA or BLUE");
    st = CombinerSetup{};
    st.numGeneral = 9;
    expectInvalid(st, "NUM_GENERAL_COMBINERS: 9 is outside 1..8");
    CombinerKnobs two = fixedKnobs();
    two.stages = 2;
    st.numGeneral = 3;
    EXPECT_THROW((void)CombinerProgram::compile(st, two), InputError);
}

// ---- registers, constants --------------------------------------------------------------------

TEST(Combiners, StagesReadRegistersInParallelAndForwardWrites) {
    for (const CombinerKnobs& k : {floatKnobs(), fixedKnobs()}) {
        CombinerSetup st;
        st.numGeneral = 2;
        // Stage 0: SPARE0 = tex1, SPARE1 = SPARE0 (the value on entry: 0) — same stage.
        CombPortion& q = st.general[0].rgb;
        q.a = {R::Texture1, M::UnsignedIdentity, U::Rgb};
        q.b = {R::Zero, M::UnsignedInvert, U::Rgb};
        q.c = {R::Spare0, M::SignedIdentity, U::Rgb};
        q.d = {R::Zero, M::UnsignedInvert, U::Rgb};
        q.abOutput = R::Spare0;
        q.cdOutput = R::Spare1;
        q.sumOutput = R::Discard;
        // Stage 1: PRIMARY = SPARE0 (written by stage 0) · ½ via scale.
        CombPortion& r1 = st.general[1].rgb;
        r1.a = {R::Spare0, M::SignedIdentity, U::Rgb};
        r1.b = {R::Zero, M::UnsignedInvert, U::Rgb};
        r1.c = r1.d = {R::Zero, M::UnsignedIdentity, U::Rgb};
        r1.abOutput = R::Primary;
        r1.sumOutput = R::Discard;
        r1.scale = CombScale::Half;
        st.general[0].alpha.sumOutput = R::Discard;
        st.general[1].alpha.sumOutput = R::Discard;
        CombinerProgram p = CombinerProgram::compile(st, k);
        EXPECT_FALSE(p.readsRegister(R::Primary));  // written before the final reads it? no:
        // the final combiner reads SPARE0 (written) and SECONDARY/FOG.
        EXPECT_TRUE(p.readsRegister(R::Texture1));
        EXPECT_EQ(p.writeMask(), combBit(R::Spare0) | combBit(R::Spare1) | combBit(R::Primary));
        CombinerQuadRegs<double> regs;
        fillAll(regs, 0.0);
        loadSame(p, regs, R::Texture1, {0.6, 0.4, 0.2, 0});
        raster::QuadColor<double> out;
        p.run(regs, out);
        const int s0 = static_cast<int>(R::Spare0), s1 = static_cast<int>(R::Spare1),
                  pr = static_cast<int>(R::Primary);
        EXPECT_EQ(regs.v[s0][0][0], p.quantize(0.6));
        EXPECT_EQ(regs.v[s1][0][0], 0.0);
        EXPECT_EQ(regs.v[s1][2][0], 0.0);
        if (p.fixedPoint()) {
            EXPECT_EQ(p.rawOf(regs.v[pr][0][0]), (p.encode(0.6) + 1) / 2);  // 153/2 half up
        } else {
            EXPECT_EQ(regs.v[pr][0][0], 0.3);
        }
    }
}

TEST(Combiners, PerStageConstantsAndGlobalConstantsInTheFinalCombiner) {
    CombinerSetup st;
    st.numGeneral = 2;
    st.constant0 = {0.1, 0.2, 0.3, 0.4};
    st.general[0].constant0 = {1.0, 0.5, 0.0, 1.0};
    st.general[1].constant0 = {0.0, 0.25, 2.0, -1.0};  // clamped to [0,1]
    for (int s = 0; s < 2; ++s) {
        CombPortion& q = st.general[size_t(s)].rgb;
        q.a = {R::Constant0, M::UnsignedIdentity, U::Rgb};
        q.b = {R::Zero, M::UnsignedInvert, U::Rgb};
        q.abOutput = s == 0 ? R::Spare1 : R::Texture3;
        q.sumOutput = R::Discard;
        st.general[size_t(s)].alpha.sumOutput = R::Discard;
    }
    st.final.a = st.final.b = st.final.c = {R::Zero, M::UnsignedIdentity, U::Rgb};
    st.final.d = {R::Constant0, M::UnsignedIdentity, U::Rgb};
    for (bool perStage : {false, true}) {
        st.perStageConstants = perStage;
        CombinerProgram p = CombinerProgram::compile(st, fixedKnobs());
        CombinerQuadRegs<float> regs;
        fillAll(regs, 0.0f);
        raster::QuadColor<float> out;
        p.run(regs, out);
        const int s1 = static_cast<int>(R::Spare1), t3 = static_cast<int>(R::Texture3);
        const double c0[3] = {0.1, 0.2, 0.3};
        const double st0[3] = {1.0, 0.5, 0.0}, st1[3] = {0.0, 0.25, 1.0};
        const float* o[3] = {out.r, out.g, out.b};
        for (int ch = 0; ch < 3; ++ch) {
            EXPECT_EQ(p.rawOf(regs.v[s1][ch][0]), p.encode(perStage ? st0[ch] : c0[ch]));
            EXPECT_EQ(p.rawOf(regs.v[t3][ch][1]), p.encode(perStage ? st1[ch] : c0[ch]));
            EXPECT_EQ(p.rawOf(o[ch][2]), p.encode(c0[ch]));  // final: always the globals
        }
    }
}

TEST(Combiners, ProductRoundingModeRoundsEachProductOntoTheGrid) {
    // (100/255)·(100/255) = 39.2157/255 → 39; with product rounding the sum of two such
    // products is 78, with write rounding round(78.43) = 78 too; three-way differences show
    // with truncation: 39.2157·2 = 78.43 → 78 vs floor each: 39 + 39 = 78; pick 0.3.
    CombinerSetup st;
    CombPortion& q = st.general[0].rgb;
    q.a = q.b = q.c = q.d = {R::Texture0, M::UnsignedIdentity, U::Rgb};
    q.sumOutput = R::Spare1;
    const int64_t k = 150;  // (150/255)² = 88.235/255: two products 176.47 → 176 / floor 88+88
    for (CombRound r : {CombRound::WriteNearest, CombRound::WriteTruncate,
                        CombRound::ProductNearest, CombRound::ProductTruncate}) {
        CombinerProgram p = CombinerProgram::compile(st, fixedKnobs(r));
        CombinerQuadRegs<double> regs;
        fillAll(regs, 0.0);
        const double v = static_cast<double>(k) / 255.0;
        loadSame(p, regs, R::Texture0, {v, v, v, v});
        raster::QuadColor<double> out;
        p.run(regs, out);
        const Q prod = Q{k, 255} * Q{k, 255};
        const bool trunc = combRoundTruncates(r);
        const bool perProduct = r == CombRound::ProductNearest || r == CombRound::ProductTruncate;
        int64_t want;
        if (perProduct) {
            const int64_t pk = modelWrite(prod, trunc);
            want = modelWrite(Q{2 * pk, 255}, trunc);
        } else {
            want = modelWrite(prod + prod, trunc);
        }
        EXPECT_EQ(p.rawOf(regs.v[static_cast<int>(R::Spare1)][0][0]), want) << static_cast<int>(r);
    }
}

TEST(Combiners, ProfilesSetTheCombinerKnobs) {
    EXPECT_EQ(Profile::gf3().combiner.stages, 8);
    EXPECT_EQ(Profile::gf3().combiner.bits, 9);
    EXPECT_EQ(Profile::gf3().combiner.arith, CombArith::Fixed);
    EXPECT_EQ(Profile::nv40().combiner.arith, CombArith::Fixed);
    EXPECT_EQ(Profile::exact().combiner.arith, CombArith::Float);
    Profile p = Profile::gf3();
    p.setKnob("combiner.round", "product_truncate");
    EXPECT_EQ(p.combiner.round, CombRound::ProductTruncate);
    p.setKnob("combiner.bits", "12");
    EXPECT_EQ(CombinerProgram::compile(CombinerSetup{}, p).gridScale(), 2047);
    EXPECT_THROW(p.setKnob("combiner.stages", "1"), InputError);
    EXPECT_THROW(p.setKnob("combiner.arith", "double"), InputError);
}

// ---- specialised == generic on random setups ------------------------------------------------

CombInput randomGeneralInput(std::mt19937& rng, bool alpha) {
    static const R regs[] = {R::Zero,     R::Constant0, R::Constant1, R::Fog,
                             R::Primary,  R::Secondary, R::Spare0,    R::Spare1,
                             R::Texture0, R::Texture1,  R::Texture2,  R::Texture3};
    CombInput in;
    in.reg = regs[rng() % 12];
    in.mapping = static_cast<M>(rng() % 8);
    if (alpha) {
        in.usage = rng() % 3 == 0 ? U::Blue : U::Alpha;
        if (in.reg == R::Fog) in.usage = U::Blue;
    } else {
        in.usage = rng() % 4 == 0 && in.reg != R::Fog ? U::Alpha : U::Rgb;
    }
    return in;
}

CombReg randomOutput(std::mt19937& rng) {
    static const R outs[] = {R::Discard, R::Discard,  R::Primary,  R::Secondary, R::Spare0,
                             R::Spare1,  R::Texture0, R::Texture1, R::Texture2,  R::Texture3};
    return outs[rng() % 10];
}

CombinerSetup randomSetup(std::mt19937& rng) {
    CombinerSetup st;
    st.numGeneral = 1 + static_cast<int>(rng() % 8);
    std::uniform_real_distribution<double> u(-0.2, 1.2);
    for (double& c : st.constant0) c = u(rng);
    for (double& c : st.constant1) c = u(rng);
    st.perStageConstants = rng() % 2;
    st.colorSumClamp = rng() % 2;
    for (int s = 0; s < st.numGeneral; ++s) {
        GeneralCombiner& g = st.general[size_t(s)];
        for (double& c : g.constant0) c = u(rng);
        for (double& c : g.constant1) c = u(rng);
        for (int alpha = 0; alpha < 2; ++alpha) {
            CombPortion& p = alpha ? g.alpha : g.rgb;
            p.a = randomGeneralInput(rng, alpha);
            p.b = randomGeneralInput(rng, alpha);
            p.c = randomGeneralInput(rng, alpha);
            p.d = randomGeneralInput(rng, alpha);
            if (!alpha) {
                p.abDot = rng() % 3 == 0;
                p.cdDot = rng() % 3 == 0;
            }
            p.mux = rng() % 3 == 0;
            p.scale = static_cast<CombScale>(rng() % 4);
            p.bias = rng() % 3 == 0 ? CombBias::MinusHalf : CombBias::None;
            if (p.bias == CombBias::MinusHalf &&
                (p.scale == CombScale::Half || p.scale == CombScale::Four))
                p.scale = CombScale::Two;
            p.abOutput = randomOutput(rng);
            p.cdOutput = randomOutput(rng);
            p.sumOutput = randomOutput(rng);
            if (p.cdOutput == p.abOutput) p.cdOutput = R::Discard;
            if (p.sumOutput == p.abOutput || p.sumOutput == p.cdOutput) p.sumOutput = R::Discard;
        }
    }
    auto finalInput = [&](bool allowEf, bool allowSum) {
        static const R regs[] = {R::Zero,      R::Constant0,          R::Constant1, R::Fog,
                                 R::Primary,   R::Secondary,          R::Spare0,    R::Spare1,
                                 R::Texture0,  R::Texture1,           R::Texture2,  R::Texture3,
                                 R::EfProduct, R::Spare0PlusSecondary};
        CombInput in;
        do {
            in.reg = regs[rng() % 14];
        } while ((!allowEf && in.reg == R::EfProduct) ||
                 (!allowSum && in.reg == R::Spare0PlusSecondary));
        in.mapping = rng() % 2 ? M::UnsignedInvert : M::UnsignedIdentity;
        in.usage = rng() % 4 == 0 ? U::Alpha : U::Rgb;
        return in;
    };
    st.final.a = finalInput(true, false);
    st.final.b = finalInput(true, true);
    st.final.c = finalInput(true, true);
    st.final.d = finalInput(true, true);
    st.final.e = finalInput(false, false);
    st.final.f = finalInput(false, false);
    st.final.g = finalInput(false, false);
    st.final.g.usage = rng() % 2 ? U::Alpha : U::Blue;
    return st;
}

template <class Real>
void differential(uint32_t seed, int setups) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.1, 1.1);
    int compared = 0;
    for (int i = 0; i < setups; ++i) {
        const CombinerSetup st = randomSetup(rng);
        CombinerKnobs k;
        k.arith = rng() % 3 == 0 ? CombArith::Float : CombArith::Fixed;
        static const int bits[] = {9, 9, 8, 10, 12, 16};
        k.bits = bits[rng() % 6];
        k.round = static_cast<CombRound>(rng() % 4);
        const CombinerProgram p = CombinerProgram::compile(st, k);
        for (int rep = 0; rep < 4; ++rep) {
            CombinerQuadRegs<Real> regs;
            fillAll(regs, Real(0));
            for (int r = 0; r < kCombRegs; ++r) {
                raster::QuadColor<Real> c;
                for (int l = 0; l < 4; ++l) {
                    // Mix grid values, arbitrary reals, 0, ±1 and exact halves.
                    auto pick = [&]() -> Real {
                        switch (rng() % 5) {
                            case 0:
                                return Real(0);
                            case 1:
                                return Real(rng() % 2 ? 1 : -1);
                            case 2:
                                return Real(0.5);
                            default:
                                return static_cast<Real>(u(rng));
                        }
                    };
                    c.r[l] = pick();
                    c.g[l] = pick();
                    c.b[l] = pick();
                    c.a[l] = pick();
                }
                p.load(regs, static_cast<R>(r), c);
            }
            CombinerQuadRegs<Real> a = regs, b = regs;
            raster::QuadColor<Real> oa, ob;
            p.run(a, oa);
            p.runGeneric(b, ob);
            ASSERT_EQ(std::memcmp(&oa, &ob, sizeof oa), 0)
                << "final colour differs, seed " << seed << " setup " << i;
            for (int r = 0; r < kCombRegs; ++r) {
                if (!(p.writeMask() & (1u << r))) continue;
                ASSERT_EQ(std::memcmp(a.v[r], b.v[r], sizeof a.v[r]), 0)
                    << "register " << toString(static_cast<R>(r)) << " differs, seed " << seed
                    << " setup " << i;
            }
            ++compared;
        }
    }
    EXPECT_EQ(compared, setups * 4);
}

TEST(Combiners, SpecialisedEqualsGenericOnRandomSetupsBinary32) {
    differential<float>(20261213u, 1500);
}
TEST(Combiners, SpecialisedEqualsGenericOnRandomSetupsBinary64) {
    differential<double>(777u, 1500);
}

}  // namespace
}  // namespace tetrast::pipeline
