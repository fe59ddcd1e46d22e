// Adaptive Gauss–Kronrod 7/15 quadrature shared by the reference's integrators
// (integrator.cpp: the quadrature mode; volume_integrator.cpp: the trilinear volume).
#pragma once

#include <array>
#include <cmath>
#include <cstddef>

namespace tetrast::reference::detail {

// Gauss–Kronrod 7/15 nodes and weights on [−1, 1].
inline constexpr std::array<double, 8> kXk = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
inline constexpr std::array<double, 8> kWk = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
inline constexpr std::array<double, 4> kWg = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

// Adaptive G7/K15 of a vector integrand f(t, out[N]) over [a, b].
template <size_t N, typename F>
void gk15(const F& f, double a, double b, double relTol, double absTol, int depth,
          std::array<double, N>& result, double& err) {
    const double c = 0.5 * (a + b), hw = 0.5 * (b - a);
    std::array<double, N> k{}, g{}, fv{};
    f(c, fv.data());
    for (size_t n = 0; n < N; ++n) {
        k[n] = kWk[7] * fv[n];
        g[n] = kWg[3] * fv[n];
    }
    for (size_t j = 0; j < 7; ++j) {
        std::array<double, N> f1{}, f2{};
        f(c - hw * kXk[j], f1.data());
        f(c + hw * kXk[j], f2.data());
        for (size_t n = 0; n < N; ++n) {
            const double s = f1[n] + f2[n];
            k[n] += kWk[j] * s;
            if (j % 2 == 1) g[n] += kWg[j / 2] * s;
        }
    }
    double e = 0.0, mag = 0.0;
    for (size_t n = 0; n < N; ++n) {
        k[n] *= hw;
        g[n] *= hw;
        e = std::max(e, std::fabs(k[n] - g[n]));
        mag = std::max(mag, std::fabs(k[n]));
    }
    if (e <= std::max(relTol * mag, absTol) || depth >= 40) {
        for (size_t n = 0; n < N; ++n) result[n] += k[n];
        err += e;
        return;
    }
    gk15<N>(f, a, c, relTol, absTol * 0.5, depth + 1, result, err);
    gk15<N>(f, c, b, relTol, absTol * 0.5, depth + 1, result, err);
}

}  // namespace tetrast::reference::detail
