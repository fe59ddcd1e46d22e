// The fixed-point LINEAR fast path: the generic routine's exact integer sum in int64 with the
// texel layout known at compile time (texture_detail::sampleLinearFixedQuad).
#include <cstring>
#include <type_traits>

#include "raster/texture.h"
#include "raster/texture/internal.h"

namespace tetrast::raster::texture_detail {

namespace {

// LINEAR on any fixed-point format with 1..8 weight bits and a result on the format's own
// grid: the generic routine's exact sum in int64 (≤ 3·8 + 16 + 1 bits) with the texel
// layout known at compile time. Identical to sampleGeneric (same axis code, same integer).
// SignMask: components stored unsigned in Store but read as signed (the DSDT_MAG formats'
// ds, dt next to an unsigned magnitude); 0 for the uniform formats, whose Store carries the
// sign.
template <typename Store, int NC, unsigned SignMask = 0, typename T>
void sampleLinearFixed(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                       QuadColor<T>& out) noexcept {
    const bool rect = p.target == TexTarget::Rectangle;
    const int dims = p.dims, b = p.weightBits;
    const int64_t one = int64_t{1} << b;
    const int shift = dims * b;
    const int64_t half = (int64_t{1} << shift) >> 1;
    const int bits = componentBits(p.format);
    const ComponentGrid g = componentGrid(p, bits, bits);
    const BaseFormat base = baseFormat(p.format);
    const T* cs[3] = {coords.s, coords.t, coords.r};
    const int nz = dims >= 3 ? 2 : 1, ny = dims >= 2 ? 2 : 1;
    for (int l = 0; l < 4; ++l) {
        LinearAxis<T> ax[3];
        for (int a = 0; a < 3; ++a)
            ax[a] = a < dims ? linearAxis(cs[a][l], p.size[static_cast<size_t>(a)],
                                          p.wrap[static_cast<size_t>(a)], rect, b)
                             : LinearAxis<T>{0, 0, 0, T(0)};
        int64_t S[static_cast<size_t>(NC)] = {};
        for (int k = 0; k < nz; ++k) {
            const int64_t wk = nz == 1 ? 1 : (k ? ax[2].a : one - ax[2].a);
            const int32_t iz = nz == 1 ? 0 : (k ? ax[2].i1 : ax[2].i0);
            for (int j = 0; j < ny; ++j) {
                const int64_t wj = ny == 1 ? 1 : (j ? ax[1].a : one - ax[1].a);
                const int32_t iy = ny == 1 ? 0 : (j ? ax[1].i1 : ax[1].i0);
                for (int i = 0; i < 2; ++i) {
                    const int64_t w = (i ? ax[0].a : one - ax[0].a) * wj * wk;
                    const int32_t ix = i ? ax[0].i1 : ax[0].i0;
                    if (ix < 0 || iy < 0 || iz < 0) {
                        for (int c = 0; c < NC; ++c)
                            S[c] += w * p.borderCode[static_cast<size_t>(c)];
                    } else {
                        const uint8_t* t = tex.texelPtr(ix, iy, iz);
                        for (int c = 0; c < NC; ++c) {
                            Store v;
                            std::memcpy(&v, t + static_cast<size_t>(c) * sizeof(Store),
                                        sizeof(Store));
                            int64_t code = static_cast<int64_t>(v);
                            if constexpr (SignMask != 0)
                                if ((SignMask >> c) & 1u)
                                    code = static_cast<int64_t>(
                                        static_cast<std::make_signed_t<Store>>(v));
                            S[c] += w * code;
                        }
                    }
                }
            }
        }
        std::array<T, 4> comps{T(0), T(0), T(0), T(0)};
        for (int c = 0; c < NC; ++c) {
            int64_t code = (S[c] + half) >> shift;
            code = code < g.lo[c] ? g.lo[c] : (code > g.hi[c] ? g.hi[c] : code);
            comps[static_cast<size_t>(c)] = decodeCode<T>(g.fd[c], code);
        }
        const auto v = expandBaseFormat(base, p.consumer, comps);
        out.r[l] = v[0];
        out.g[l] = v[1];
        out.b[l] = v[2];
        out.a[l] = v[3];
    }
}

}  // namespace

template <typename T>
void sampleLinearFixedQuad(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                           QuadColor<T>& out) noexcept {
    switch (p.format) {
        case TexFormat::RGBA8:
            return sampleLinearFixed<uint8_t, 4>(p, tex, coords, out);
        case TexFormat::LA8:
            return sampleLinearFixed<uint8_t, 2>(p, tex, coords, out);
        case TexFormat::L8:
        case TexFormat::A8:
        case TexFormat::I8:
            return sampleLinearFixed<uint8_t, 1>(p, tex, coords, out);
        case TexFormat::SIGNED_RGBA8:
            return sampleLinearFixed<int8_t, 4>(p, tex, coords, out);
        case TexFormat::DSDT8:
            return sampleLinearFixed<int8_t, 2>(p, tex, coords, out);
        case TexFormat::DSDT8_MAG8:
            return sampleLinearFixed<uint8_t, 3, 0b0011u>(p, tex, coords, out);
        case TexFormat::DSDT8_MAG8_INTENSITY8:
            return sampleLinearFixed<uint8_t, 4, 0b0011u>(p, tex, coords, out);
        case TexFormat::HILO16:
            return sampleLinearFixed<uint16_t, 2>(p, tex, coords, out);
        case TexFormat::SIGNED_HILO16:
            return sampleLinearFixed<int16_t, 2>(p, tex, coords, out);
        case TexFormat::RGBA16F:  // float formats: never LinearFixed (linearFixedApplies)
        case TexFormat::RGBA32F:
            return sampleLanesGeneric(p, tex, coords, out, true);
    }
}

template void sampleLinearFixedQuad<float>(const SamplerParams&, const Texture&,
                                           const QuadCoords<float>&, QuadColor<float>&) noexcept;
template void sampleLinearFixedQuad<double>(const SamplerParams&, const Texture&,
                                            const QuadCoords<double>&, QuadColor<double>&) noexcept;

}  // namespace tetrast::raster::texture_detail
