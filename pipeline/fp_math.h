// Transcendental and reciprocal functions of the emulated fragment ALU (ARB_fragment_program
// EX2 LG2 POW RCP RSQ SIN COS SCS; docs/pipeline.md §9).  Bit-defined binary64
// routines without libm; the fragment interpreter rounds their results once into the register
// format.  Special values follow the NV_fragment_program table (IEEE-like):
//   fpEx2:  NaN → NaN, −Inf → +0, +Inf → +Inf, overflow → +Inf, underflow → 0 / denormal.
//   fpLg2:  ±0 → −Inf, x < 0 → NaN, +Inf → +Inf, NaN → NaN; exact for powers of two.
//   fpRcp:  1/x, IEEE division (correctly rounded; ±0 → ±Inf, ±Inf → ±0, 1 → 1 exactly).
//   fpRsq:  1/sqrt(|x|) correctly rounded (ARB RSQ takes |x|): ±0 → +Inf, ±Inf → +0.
//   fpPow:  fpEx2(b · fpLg2(a)) (ARB's ApproxPower; a < 0 → NaN, POW(0, 0) = NaN).
//   fpSin/fpCos: ±Inf, NaN → NaN.
// Accuracy (tests/pipeline/fp_math_test.cpp measures it over dense sweeps against an
// independent reference):
//   fpEx2 / fpLg2: relative error < 2^-50 (raster/fp32.h exp2F64 / log2F64).
//   fpSin / fpCos: absolute error < 2^-50 for every finite x: reduction by π/2 with a
//     four-part Cody–Waite constant for |x| < 2^20 and Payne–Hanek (1280 bits of 2/π) above,
//     then degree-19/20 Taylor polynomials on [−π/4, π/4].  (ARB SIN/COS take any angle;
//     NV_fp states its 2^-22 bound on [0, 2π), ARB SCS only [−π, π].)
// All far inside the 2^-22 that NV_fragment_program asks of fp32 and the 1-in-10^5 of GL.
#pragma once

#include "raster/fp32.h"

namespace tetrast::pipeline {

double fpEx2(double x);
double fpLg2(double x);
// Inline (with raster::log2F64Normal for LG2) so the fragment interpreter's lane loops over
// them vectorise.
inline double fpRcp(double x) { return 1.0 / x; }
// 1/sqrt(|x|) as raster::rsqrtF64 (sqrt then divide, each correctly rounded); that already
// gives +Inf for ±0 and +0 for ±Inf, so only NaN (returned as is) is special.
inline double fpRsq(double x) {
    if (raster::isNaN64(x)) return x;
    return raster::rsqrtF64(raster::f64FromBits(raster::f64Bits(x) & ~(uint64_t{1} << 63)));
}
double fpPow(double a, double b);
double fpSin(double x);
double fpCos(double x);
// SCS: cos in c, sin in s (one reduction).
void fpSinCos(double x, double& s, double& c);

}  // namespace tetrast::pipeline
