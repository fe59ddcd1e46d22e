// Attribute and depth interpolation inside a triangle (OpenGL 1.5 §3.5.1 eq. 3.6,
// docs/pipeline.md §4). Everything here is a function of the exact integer edge
// values of a fragment centre and per-vertex values, computed in `Real` (binary32 for the
// gf3/nv3x/nv40 interpolators, binary64 for `exact`) in a fixed operation order:
//
//   λ_i  = Real(E_i) · rA,               rA = 1 / Real(area)          (barycentrics)
//   D    = (λ_0·iw_0 + λ_1·iw_1) + λ_2·iw_2,  iw_i = 1/w_i               (interpolated 1/w)
//   p_i  = (λ_i·iw_i) · (1/D)                                          (perspective weights)
//   f    = (p_0·f_0 + p_1·f_1) + p_2·f_2          perspective-correct
//   f    = (λ_0·f_0 + λ_1·f_1) + λ_2·f_2          screen-linear (and depth, always)
//
// Perspective weights are eq. 3.6 with α = 1, computed as hardware does with one
// reciprocal per fragment. For texture coordinates eq. 3.6 uses α = q: that equals
// (Σ p_i s_i)/(Σ p_i q_i), so a projective group interpolates s, t, r, q with the weights
// above and then divides s, t, r by the interpolated q (`projectiveDivide`).
// Colours may then be quantised to k/(2^m − 1) (`quantizeUnorm`, round half up).
#pragma once

#include <cstdint>

#include "raster/formats.h"
#include "raster/rasterizer.h"

namespace tetrast::raster {

enum class InterpMode : uint8_t { Perspective, Linear };

// Per-lane barycentrics of a quad, in setup vertex order.
template <class Real>
inline void barycentrics(const QuadEdges& q, Real rArea, Real lam[3][4]) {
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 4; ++k) lam[i][k] = static_cast<Real>(q.e[i][k]) * rArea;
}

// Perspective weights p[i][k] and the interpolated 1/w (D) per lane.
template <class Real>
inline void perspectiveWeights(const Real lam[3][4], const Real iw[3], Real p[3][4], Real invW[4]) {
    for (int k = 0; k < 4; ++k) {
        const Real a = lam[0][k] * iw[0], b = lam[1][k] * iw[1], c = lam[2][k] * iw[2];
        const Real d = (a + b) + c;
        const Real r = Real(1) / d;
        invW[k] = d;
        p[0][k] = a * r;
        p[1][k] = b * r;
        p[2][k] = c * r;
    }
}

template <class Real>
inline Real interpolate3(const Real w[3][4], int k, Real f0, Real f1, Real f2) {
    return (w[0][k] * f0 + w[1][k] * f1) + w[2][k] * f2;
}

// s, t, r ← s/q, t/q, r/q (the α = q form of eq. 3.6); q kept.
template <class Real>
inline void projectiveDivide(Real v[4]) {
    const Real q = v[3];
    v[0] = v[0] / q;
    v[1] = v[1] / q;
    v[2] = v[2] / q;
}

// Clamp to [0,1] and round to the nearest k/(2^m − 1) with tie rule `tie` (color.tie),
// decoded back to the nearest `Real`; NaN → 0. m in 1..16. The exact rounding of the
// binary32/binary64 input (formats.h encodeUnorm), so fast paths can inline the same rule.
template <class Real>
inline Real quantizeUnorm(Real c, int m, FixRound tie = FixRound::NearestHalfUp) {
    const uint32_t k = encodeUnorm(static_cast<double>(c), m, tie);
    if constexpr (sizeof(Real) == sizeof(float)) {
        if (m == 8) return decodeUnorm8(static_cast<uint8_t>(k));
        if (m == 16) return decodeUnorm16(static_cast<uint16_t>(k));
        return static_cast<float>(k) / static_cast<float>((1u << m) - 1u);  // correctly rounded
    } else {
        return decodeUnormd(k, m);
    }
}

}  // namespace tetrast::raster
