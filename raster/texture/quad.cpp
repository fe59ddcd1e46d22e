// The quad routine (texture.h: sampleQuad) and its coordinate helpers.
#include <type_traits>

#include "raster/texture.h"
#include "raster/texture/internal.h"

namespace tetrast::raster {

using namespace texture_detail;

template <typename T>
void projectCoords(const T s[4], const T t[4], const T r[4], const T q[4],
                   QuadCoords<T>& out) noexcept {
    for (int l = 0; l < 4; ++l) {
        out.s[l] = s[l] / q[l];
        out.t[l] = t[l] / q[l];
        out.r[l] = r[l] / q[l];
    }
}

template <typename T>
double quadRho2(const SamplerParams& p, const QuadCoords<T>& coords) noexcept {
    const bool rect = p.target == TexTarget::Rectangle;
    const T* c[3] = {coords.s, coords.t, coords.r};
    double rx = 0, ry = 0;
    for (int a = 0; a < p.dims; ++a) {
        const double n = rect ? 1.0 : static_cast<double>(p.size[static_cast<size_t>(a)]);
        const double dx = (static_cast<double>(c[a][1]) - static_cast<double>(c[a][0])) * n;
        const double dy = (static_cast<double>(c[a][2]) - static_cast<double>(c[a][0])) * n;
        rx += dx * dx;
        ry += dy * dy;
    }
    return rx > ry ? rx : ry;
}

namespace {

// The filter of a quad: the one filter when min = mag; else magnification (ρ² ≤ (2^c)², a NaN
// ρ² magnifies) takes the mag filter and minification the min filter.
template <typename T>
bool quadLinear(const SamplerParams& p, const QuadCoords<T>& coords) noexcept {
    if (p.minLinear == p.magLinear) return p.minLinear != 0;
    const double rho2 = quadRho2(p, coords);
    const double limit = p.magMinSwitch == 0.f ? 1.0 : 2.0;  // (2^c)²
    const bool magnify = !(rho2 > limit);
    return magnify ? p.magLinear != 0 : p.minLinear != 0;
}

}  // namespace

template <typename T>
void sampleQuad(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                QuadColor<T>& out, uint32_t mask) noexcept {
    (void)mask;  // helper lanes are sampled too (their coordinates are valid)
    constexpr bool f32 = std::is_same_v<T, float>;
    switch (p.quadPath) {
        case QuadPath::Specification:
            return sampleLanesGeneric(p, tex, coords, out, quadLinear(p, coords));
        case QuadPath::Rgba8Trilinear:
            if constexpr (f32) return sampleTrilinearRgba8(p, tex, coords, out);
            break;  // binary64: the state qualifies for the fixed-point routine too
        case QuadPath::Hilo16Edge:
            if constexpr (f32) return sampleTrilinearHilo16(p, tex, coords, out);
            break;
        case QuadPath::LinearFixed:
            break;
        case QuadPath::SwitchHilo16Edge:
            if (!quadLinear(p, coords)) return sampleLanesGeneric(p, tex, coords, out, false);
            if constexpr (f32) return sampleTrilinearHilo16(p, tex, coords, out);
            break;
        case QuadPath::SwitchLinearFixed:
            if (!quadLinear(p, coords)) return sampleLanesGeneric(p, tex, coords, out, false);
            break;
    }
    // LinearFixed, a LINEAR quad of SwitchLinearFixed, and the binary64 form of the RGBA8 and
    // HILO16 paths.
    sampleLinearFixedQuad(p, tex, coords, out);
}

template void projectCoords<float>(const float[4], const float[4], const float[4], const float[4],
                                   QuadCoords<float>&) noexcept;
template void projectCoords<double>(const double[4], const double[4], const double[4],
                                    const double[4], QuadCoords<double>&) noexcept;
template double quadRho2<float>(const SamplerParams&, const QuadCoords<float>&) noexcept;
template double quadRho2<double>(const SamplerParams&, const QuadCoords<double>&) noexcept;
template void sampleQuad<float>(const SamplerParams&, const Texture&, const QuadCoords<float>&,
                                QuadColor<float>&, uint32_t) noexcept;
template void sampleQuad<double>(const SamplerParams&, const Texture&, const QuadCoords<double>&,
                                 QuadColor<double>&, uint32_t) noexcept;

}  // namespace tetrast::raster
