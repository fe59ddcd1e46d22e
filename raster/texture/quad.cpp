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

template <typename T>
void sampleQuad(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                QuadColor<T>& out, uint32_t mask) noexcept {
    (void)mask;  // helper lanes are sampled too (their coordinates are valid)
    bool linear = p.minLinear != 0;
    if (p.target == TexTarget::CubeMap) {  // a face per lane; min = mag (deriveSampler)
        for (int l = 0; l < 4; ++l) {
            const auto v = sampleGeneric<T>(p, tex, coords.s[l], coords.t[l], coords.r[l], linear);
            out.r[l] = v[0];
            out.g[l] = v[1];
            out.b[l] = v[2];
            out.a[l] = v[3];
        }
        return;
    }
    if (p.minLinear != p.magLinear) {
        const double rho2 = quadRho2(p, coords);
        const double limit = p.magMinSwitch == 0.f ? 1.0 : 2.0;  // (2^c)²
        const bool magnify = !(rho2 > limit);                    // NaN → magnify
        linear = magnify ? p.magLinear != 0 : p.minLinear != 0;
    }
    if constexpr (std::is_same_v<T, float>) {
        if (linear && trilinearRgba8FastPathApplies(p)) {
            sampleTrilinearRgba8(p, tex, coords, out);
            return;
        }
        if (linear && hilo16EdgeApplies(p)) {
            sampleTrilinearHilo16(p, tex, coords, out);
            return;
        }
    }
    if (linear && sampleLinearFixedFast(p, tex, coords, out)) return;
    for (int l = 0; l < 4; ++l) {
        const auto v = sampleGeneric<T>(p, tex, coords.s[l], coords.t[l], coords.r[l], linear);
        out.r[l] = v[0];
        out.g[l] = v[1];
        out.b[l] = v[2];
        out.a[l] = v[3];
    }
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
