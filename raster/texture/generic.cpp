// The generic sampling routine, the specification the quad routine and fast paths are
// tested against (texture.h: sampleGeneric).
#include "raster/texture.h"
#include "raster/texture/internal.h"

namespace tetrast::raster {

using namespace texture_detail;

namespace {

// The face of a cube-map direction and its face coordinates (texture.h, sampleGeneric).
template <typename T>
int cubeFace(T rx, T ry, T rz, T& s, T& t) noexcept {
    if (!(rx == rx)) rx = T(0);
    if (!(ry == ry)) ry = T(0);
    if (!(rz == rz)) rz = T(0);
    const T ax = rx < T(0) ? -rx : rx, ay = ry < T(0) ? -ry : ry, az = rz < T(0) ? -rz : rz;
    int face;
    T sc, tc, ma;
    if (ax >= ay && ax >= az) {
        face = rx < T(0) ? 1 : 0;
        sc = rx < T(0) ? rz : -rz;
        tc = -ry;
        ma = ax;
    } else if (ay >= az) {
        face = ry < T(0) ? 3 : 2;
        sc = rx;
        tc = ry < T(0) ? -rz : rz;
        ma = ay;
    } else {
        face = rz < T(0) ? 5 : 4;
        sc = rz < T(0) ? -rx : rx;
        tc = -ry;
        ma = az;
    }
    // ma = 0 (the zero direction): 0/0 = NaN samples as coordinate 0 (sanitize).
    s = (sc / ma + T(1)) * T(0.5);
    t = (tc / ma + T(1)) * T(0.5);
    return face;
}

template <typename T>
std::array<T, 4> sampleImage(const SamplerParams& p, const Texture& tex, T s, T t, T r, bool linear,
                             int32_t layer) noexcept;

}  // namespace

template <typename T>
std::array<T, 4> sampleGeneric(const SamplerParams& p, const Texture& tex, T s, T t, T r,
                               bool linear) noexcept {
    if (p.target == TexTarget::CubeMap) {
        T fs, ft;
        const int face = cubeFace(s, t, r, fs, ft);
        return sampleImage(p, tex, fs, ft, T(0), linear, face);
    }
    return sampleImage(p, tex, s, t, r, linear, 0);
}

namespace {

// NEAREST: the decoded components of the texel the coordinates select (stored order; the
// components a format lacks 0).
template <typename T>
std::array<T, 4> nearestComponents(const SamplerParams& p, const Texture& tex, const T coord[3],
                                   int32_t layer) noexcept {
    const bool rect = p.target == TexTarget::Rectangle;
    int32_t idx[3] = {0, 0, layer};
    for (int a = 0; a < p.dims; ++a)
        idx[a] = nearestAxis(coord[a], p.size[static_cast<size_t>(a)],
                             p.wrap[static_cast<size_t>(a)], rect);
    std::array<T, 4> comps{T(0), T(0), T(0), T(0)};
    if (isFloatFormat(p.format)) {
        T v[4];
        loadFloats(p, tex, idx[0], idx[1], idx[2], v);
        for (int c = 0; c < 4; ++c) comps[static_cast<size_t>(c)] = v[c];
    } else {
        const ComponentGrid g = componentGrid(p, componentBits(p.format), 0);
        int32_t codes[4];
        loadCodes(p, tex, idx[0], idx[1], idx[2], codes);
        for (int c = 0; c < componentCount(p.format); ++c)
            comps[static_cast<size_t>(c)] = decodeCode<T>(g.fd[c], codes[c]);
    }
    return comps;
}

// The LINEAR taps of the three axes; an axis the target lacks has the single tap 0.
template <typename T>
void linearAxes(const SamplerParams& p, const T coord[3], LinearAxis<T> ax[3]) noexcept {
    const bool rect = p.target == TexTarget::Rectangle;
    for (int a = 0; a < 3; ++a) {
        if (a < p.dims) {
            ax[a] = linearAxis(coord[a], p.size[static_cast<size_t>(a)],
                               p.wrap[static_cast<size_t>(a)], rect, p.weightBits);
        } else {
            ax[a] = LinearAxis<T>{0, 0, 0, T(0)};
        }
    }
}

// LINEAR on a float format or with exact weights (weightBits = 0): Σ w·τ in T, taps in order
// i fastest, weight (wi·wj)·wk; a fixed-point format's value then rounded (half up) onto the
// result grid when it has one.
template <typename T>
std::array<T, 4> linearComponentsInT(const SamplerParams& p, const Texture& tex,
                                     const LinearAxis<T> ax[3], int32_t layer) noexcept {
    const bool isFloat = isFloatFormat(p.format);
    const int nc = componentCount(p.format);
    const int nx = 2, ny = p.dims >= 2 ? 2 : 1, nz = p.dims >= 3 ? 2 : 1;
    const ComponentGrid g =
        isFloat ? ComponentGrid{} : componentGrid(p, componentBits(p.format), p.resultBits);
    T acc[4] = {T(0), T(0), T(0), T(0)};
    for (int k = 0; k < nz; ++k) {
        const T wk = nz == 1 ? T(1) : (k ? ax[2].alpha : T(1) - ax[2].alpha);
        const int32_t iz = nz == 1 ? layer : (k ? ax[2].i1 : ax[2].i0);
        for (int j = 0; j < ny; ++j) {
            const T wj = ny == 1 ? T(1) : (j ? ax[1].alpha : T(1) - ax[1].alpha);
            const int32_t iy = ny == 1 ? 0 : (j ? ax[1].i1 : ax[1].i0);
            for (int i = 0; i < nx; ++i) {
                const T wi = i ? ax[0].alpha : T(1) - ax[0].alpha;
                const int32_t ix = i ? ax[0].i1 : ax[0].i0;
                const T w = (wi * wj) * wk;
                T v[4];
                if (isFloat) {
                    loadFloats(p, tex, ix, iy, iz, v);
                } else {
                    int32_t codes[4];
                    loadCodes(p, tex, ix, iy, iz, codes);
                    for (int c = 0; c < 4; ++c) v[c] = decodeCode<T>(g.fd[c], codes[c]);
                }
                for (int c = 0; c < nc; ++c) acc[c] = acc[c] + w * v[c];
            }
        }
    }
    if (!isFloat && p.resultBits > 0) {
        for (int c = 0; c < nc; ++c) {
            // code = round((v·C' − B)/A)
            const FixedDecode& rd = g.rd[c];
            const double x = (static_cast<double>(acc[c]) * static_cast<double>(rd.C) -
                              static_cast<double>(rd.B)) /
                             static_cast<double>(rd.A);
            int64_t code = roundToInt(x, FixRound::NearestHalfUp);
            code = code < g.lo[c] ? g.lo[c] : (code > g.hi[c] ? g.hi[c] : code);
            acc[c] = decodeCode<T>(rd, code);
        }
    }
    std::array<T, 4> comps{T(0), T(0), T(0), T(0)};
    for (int c = 0; c < nc; ++c) comps[static_cast<size_t>(c)] = acc[c];
    return comps;
}

// The exact integer sum S[c] = Σ w·code of a fixed-point format with quantised weights
// (weights in units of 2^−b, their products in units of 2^−(dims·b)).
template <typename T>
void exactFixedSum(const SamplerParams& p, const Texture& tex, const LinearAxis<T> ax[3],
                   int32_t layer, Int128 S[4]) noexcept {
    const int nc = componentCount(p.format);
    const int nx = 2, ny = p.dims >= 2 ? 2 : 1, nz = p.dims >= 3 ? 2 : 1;
    const int64_t one = int64_t{1} << p.weightBits;
    for (int c = 0; c < 4; ++c) S[c] = 0;
    for (int k = 0; k < nz; ++k) {
        const int64_t wk = nz == 1 ? 1 : (k ? ax[2].a : one - ax[2].a);
        const int32_t iz = nz == 1 ? layer : (k ? ax[2].i1 : ax[2].i0);
        for (int j = 0; j < ny; ++j) {
            const int64_t wj = ny == 1 ? 1 : (j ? ax[1].a : one - ax[1].a);
            const int32_t iy = ny == 1 ? 0 : (j ? ax[1].i1 : ax[1].i0);
            for (int i = 0; i < nx; ++i) {
                const int64_t wi = i ? ax[0].a : one - ax[0].a;
                const int32_t ix = i ? ax[0].i1 : ax[0].i0;
                int32_t codes[4];
                loadCodes(p, tex, ix, iy, iz, codes);
                const int64_t w = wi * wj * wk;
                for (int c = 0; c < nc; ++c) S[c] += static_cast<Int128>(w) * codes[c];
            }
        }
    }
}

// LINEAR on a fixed-point format with quantised weights: the exact sum S with W = 2^(dims·b)
// decoded in one rounding (no result grid), or rounded once onto the result grid.
template <typename T>
std::array<T, 4> linearComponentsFixed(const SamplerParams& p, const Texture& tex,
                                       const LinearAxis<T> ax[3], int32_t layer) noexcept {
    const int nc = componentCount(p.format);
    const int dims = p.dims, b = p.weightBits;
    Int128 S[4];
    exactFixedSum(p, tex, ax, layer, S);
    const int bits = componentBits(p.format);
    const ComponentGrid g = componentGrid(p, bits, p.resultBits);
    const Int128 W = static_cast<Int128>(1) << (dims * b);
    std::array<T, 4> comps{T(0), T(0), T(0), T(0)};
    if (p.resultBits == 0) {
        for (int c = 0; c < nc; ++c) {
            const FixedDecode& fd = g.fd[c];
            const auto num = static_cast<double>(fd.A * S[c] + fd.B * W);
            const auto den = static_cast<double>(fd.C * W);
            comps[static_cast<size_t>(c)] = static_cast<T>(num / den);
        }
        return comps;
    }
    for (int c = 0; c < nc; ++c) {
        const FixedDecode &fd = g.fd[c], &rd = g.rd[c];
        const int64_t lo = g.lo[c], hi = g.hi[c];
        // code' = round((C'(A·S + B·W) − B·C·W) / (A·C·W)), exact. On the format's own
        // grid (C' = C) this is round(S/W) for every convention (GL: (2S+W−W)/(2W)), a
        // shift since W = 2^(dims·b).
        int64_t code;
        if (p.resultBits == bits) {
            code = static_cast<int64_t>((S[c] + (W >> 1)) >> (dims * b));  // floor
        } else {
            const Int128 num = rd.C * (fd.A * S[c] + fd.B * W) - rd.B * fd.C * W;
            const Int128 den = rd.A * fd.C * W;
            code = roundRational(num, den, FixRound::NearestHalfUp);
        }
        code = code < lo ? lo : (code > hi ? hi : code);
        comps[static_cast<size_t>(c)] = decodeCode<T>(rd, code);
    }
    return comps;
}

// One image of the texture: `layer` is the z slice of a 2D image (the cube face; 0 else).
template <typename T>
std::array<T, 4> sampleImage(const SamplerParams& p, const Texture& tex, T s, T t, T r, bool linear,
                             int32_t layer) noexcept {
    const T coord[3] = {s, t, r};
    std::array<T, 4> comps;
    if (!linear) {
        comps = nearestComponents(p, tex, coord, layer);
    } else {
        LinearAxis<T> ax[3];
        linearAxes(p, coord, ax);
        comps = isFloatFormat(p.format) || p.weightBits == 0
                    ? linearComponentsInT(p, tex, ax, layer)
                    : linearComponentsFixed(p, tex, ax, layer);
    }
    return expandBaseFormat(baseFormat(p.format), p.consumer, comps);
}

}  // namespace

}  // namespace tetrast::raster

namespace tetrast::raster::texture_detail {

template <typename T>
void sampleLanesGeneric(const SamplerParams& p, const Texture& tex, const QuadCoords<T>& coords,
                        QuadColor<T>& out, bool linear) noexcept {
    for (int l = 0; l < 4; ++l) {
        const auto v = sampleGeneric<T>(p, tex, coords.s[l], coords.t[l], coords.r[l], linear);
        out.r[l] = v[0];
        out.g[l] = v[1];
        out.b[l] = v[2];
        out.a[l] = v[3];
    }
}

template void sampleLanesGeneric<float>(const SamplerParams&, const Texture&,
                                        const QuadCoords<float>&, QuadColor<float>&, bool) noexcept;
template void sampleLanesGeneric<double>(const SamplerParams&, const Texture&,
                                         const QuadCoords<double>&, QuadColor<double>&,
                                         bool) noexcept;

}  // namespace tetrast::raster::texture_detail

namespace tetrast::raster {

template std::array<float, 4> sampleGeneric<float>(const SamplerParams&, const Texture&, float,
                                                   float, float, bool) noexcept;
template std::array<double, 4> sampleGeneric<double>(const SamplerParams&, const Texture&, double,
                                                     double, double, bool) noexcept;

}  // namespace tetrast::raster
