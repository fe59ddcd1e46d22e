// Fragment ALU transcendentals (see fp_math.h).
#include "pipeline/fp_math.h"

#include <array>
#include <cstddef>
#include <cstdint>

#include "raster/fp32.h"

namespace tetrast::pipeline {

using raster::f64Bits;
using raster::f64FromBits;
using raster::isInf64;
using raster::isNaN64;

namespace {

constexpr double kNaN = __builtin_nan("");
constexpr double kInf = __builtin_inf();

// π/2 = kPio2A + kPio2B + kPio2C + kPio2D: A and B have 33 significant bits, C 29, so k·A,
// k·B, k·C are exact for |k| < 2^20 (the split was checked with exact rational arithmetic
// against a 110-digit π; fp_math_test bounds the resulting sin/cos error).
constexpr double kPio2A = 0x1.921fb544p+0;
constexpr double kPio2B = 0x1.0b4611a6p-34;
constexpr double kPio2C = 0x1.3198a2ep-69;
constexpr double kPio2D = 0x1.b839a252049c1p-104;
constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;

// c[0]·z^(N−1) + c[1]·z^(N−2) + ... + c[N−1] in Horner form, one rounding per step.
template <std::size_t N>
double horner(double z, const std::array<double, N>& c) {
    double p = c[0];
    for (std::size_t i = 1; i < N; ++i) p = p * z + c[i];
    return p;
}

// ±1/(lowest + 2i)! for i = N−1 .. 0 (highest power of z = r² first), the signs alternating,
// lowest's sign `lowestSign`. Every k! with k ≤ 22 is exact in binary64, so each coefficient is
// the correctly rounded 1/k! (as the literal 1.0 / 121645100408832000.0 is for 19!).
template <std::size_t N>
constexpr std::array<double, N> alternatingInverseFactorials(int lowest, double lowestSign) {
    std::array<double, N> c{};
    double sign = lowestSign;
    for (std::size_t i = 0; i < N; ++i) {
        double f = 1.0;
        for (int k = 2; k <= lowest + 2 * static_cast<int>(i); ++k) f *= k;
        c[N - 1 - i] = sign / f;
        sign = -sign;
    }
    return c;
}

// (r − sin r)/r³ = 1/3! − z/5! + ... + z^8/19!;  (cos r − 1)/r² = −1/2! + z/4! − ... + z^9/20!.
constexpr auto kSinTaylor = alternatingInverseFactorials<9>(3, 1.0);
constexpr auto kCosTaylor = alternatingInverseFactorials<10>(2, -1.0);
static_assert(kSinTaylor[0] == 1.0 / 121645100408832000.0 && kSinTaylor[8] == 1.0 / 6.0);
static_assert(kCosTaylor[0] == 1.0 / 2432902008176640000.0 && kCosTaylor[9] == -0.5);

// sin(r), cos(r) for |r| ≤ π/4 + ε: Taylor polynomials in Horner form (the first omitted
// terms r^21/21! and r^22/22! are below 2^-72 there).
double sinPoly(double r) {
    if (r == 0.0) return r;  // keeps the sign of zero
    const double z = r * r;
    return r - (r * z) * horner(z, kSinTaylor);
}

double cosPoly(double r) {
    const double z = r * r;
    return 1.0 + z * horner(z, kCosTaylor);
}

// 2/π = 0.b1 b2 b3 … in binary: b1 is the top bit of kTwoOverPiBits[0] (1280 bits, computed
// with integer Machin arithmetic; enough for every finite binary64 argument).
constexpr uint64_t kTwoOverPiBits[20] = {
    0xa2f9836e4e441529ull, 0xfc2757d1f534ddc0ull, 0xdb6295993c439041ull, 0xfe5163abdebbc561ull,
    0xb7246e3a424dd2e0ull, 0x06492eea09d1921cull, 0xfe1deb1cb129a73eull, 0xe88235f52ebb4484ull,
    0xe99c7026b45f7e41ull, 0x3991d639835339f4ull, 0x9c845f8bbdf9283bull, 0x1ff897ffde05980full,
    0xef2f118b5a0a6d1full, 0x6d367ecf27cb09b7ull, 0x4f463f669e5fea2dull, 0x7527bac7ebe5f17bull,
    0x3d0739f78a5292eaull, 0x6bfb5fb11f8d5d08ull, 0x56033046fc7b6babull, 0xf0cfbc209af4361dull};

// 64 bits of the 256-bit number p (4 limbs, little endian) starting at bit `pos`.
uint64_t bits64(const uint64_t p[4], int pos) {
    const int limb = pos / 64, off = pos % 64;
    uint64_t v = p[limb] >> off;
    if (off != 0 && limb + 1 < 4) v |= p[limb + 1] << (64 - off);
    return v;
}

// Payne–Hanek reduction of |x| ≥ 2^20: |x|·2/π = k + f with 128 fraction bits (the 192-bit
// window of 2/π leaves > 130 correct ones); returns k mod 4 and r = f·π/2 with f in [−½, ½).
int reduceLarge(double ax, double& r) {
    const uint64_t b = f64Bits(ax);
    const int e = static_cast<int>((b >> 52) & 0x7FF) - 1023;
    const uint64_t m = (b & 0x000FFFFFFFFFFFFFull) | (uint64_t{1} << 52);
    const int E = e - 52;  // ax = m·2^E
    // Bits b_i with E − i ≥ 2 contribute multiples of 4·m: drop them (start at s).
    const int s = E - 1 > 1 ? E - 1 : 1;
    const int start = s - 1, w = start / 64, o = start % 64;
    uint64_t c[3];
    for (int i = 0; i < 3; ++i) {
        const uint64_t hi = kTwoOverPiBits[w + i], lo = kTwoOverPiBits[w + i + 1];
        c[i] = o == 0 ? hi : (hi << o) | (lo >> (64 - o));
    }
    __extension__ typedef unsigned __int128 U128;
    const U128 t2 = U128(m) * c[2], t1 = U128(m) * c[1], t0 = U128(m) * c[0];
    uint64_t p[4];
    p[0] = static_cast<uint64_t>(t2);
    U128 acc = (t2 >> 64) + static_cast<uint64_t>(t1);
    p[1] = static_cast<uint64_t>(acc);
    acc = (acc >> 64) + (t1 >> 64) + static_cast<uint64_t>(t0);
    p[2] = static_cast<uint64_t>(acc);
    acc = (acc >> 64) + (t0 >> 64);
    p[3] = static_cast<uint64_t>(acc);
    // |x|·2/π = p / 2^sh (+ a tail below 2^-130).
    const int sh = s + 191 - E;
    int k = static_cast<int>((bits64(p, sh) & 3u));
    // 128 fraction bits; f ≥ ½ is taken as f − 1 by negating the fraction in integers, so
    // no bits cancel.
    U128 frac = (U128(bits64(p, sh - 64)) << 64) | bits64(p, sh - 128);
    const bool negative = (frac >> 127) != 0;
    if (negative) {
        frac = ~frac + 1;  // 2^128 − frac
        k = (k + 1) & 3;
    }
    double f = (static_cast<double>(static_cast<uint64_t>(frac >> 64)) +
                static_cast<double>(static_cast<uint64_t>(frac)) * 0x1p-64) *
               0x1p-64;
    if (negative) f = -f;
    r = f * kPio2A + f * kPio2B;
    return k;
}

// x = k·π/2 + r; returns k mod 4.
int reduce(double x, double& r) {
    const double ax = x < 0 ? -x : x;
    if (ax >= 0x1p20) {
        double rr;
        const int k = reduceLarge(ax, rr);
        r = x < 0 ? -rr : rr;
        return x < 0 ? (4 - k) & 3 : k;
    }
    const double k = raster::floorF64(x * kTwoOverPi + 0.5);
    r = ((((x - k * kPio2A) - k * kPio2B) - k * kPio2C) - k * kPio2D);
    const double k4 = k - 4.0 * raster::floorF64(k * 0.25);
    return static_cast<int>(k4) & 3;
}

}  // namespace

double fpEx2(double x) {
    if (isNaN64(x)) return x;
    return raster::exp2F64(x);  // −Inf → 0, +Inf / overflow → +Inf
}

double fpLg2(double x) {
    if (isNaN64(x)) return x;
    if (x == 0.0) return -kInf;  // both zeros
    if (x < 0.0) return kNaN;
    return raster::log2F64(x);
}

double fpPow(double a, double b) { return fpEx2(b * fpLg2(a)); }

void fpSinCos(double x, double& s, double& c) {
    if (isNaN64(x) || isInf64(x)) {
        s = c = kNaN;
        return;
    }
    double r;
    const int q = reduce(x, r);
    const double sr = sinPoly(r), cr = cosPoly(r);
    switch (q) {
        case 0:
            s = sr;
            c = cr;
            break;
        case 1:
            s = cr;
            c = -sr;
            break;
        case 2:
            s = -sr;
            c = -cr;
            break;
        default:
            s = -cr;
            c = sr;
            break;
    }
}

double fpSin(double x) {
    double s, c;
    fpSinCos(x, s, c);
    return s;
}

double fpCos(double x) {
    double s, c;
    fpSinCos(x, s, c);
    return c;
}

}  // namespace tetrast::pipeline
