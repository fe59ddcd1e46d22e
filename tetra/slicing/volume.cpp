// The volume, its textures and its tetrahedral carrier (Venkataraman & Poston 1997 §2–3);
// see volume.h.
#include "tetra/slicing/volume.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <glm/mat3x3.hpp>

#include "core/error.h"
#include "tetra/mesh/structured.h"

namespace tetrast::tetra::slicing {

glm::dvec3 Volume::texCoord(const glm::dvec3& index) const {
    glm::dvec3 t;
    for (int c = 0; c < 3; ++c) t[c] = (index[c] + 0.5) / static_cast<double>(dims[size_t(c)]);
    return t;
}

double Volume::normalised(double value) const {
    return maxValue > minValue ? (value - minValue) / (maxValue - minValue) : 0.0;
}

namespace {

void setRange(Volume& v) {
    const auto [lo, hi] = std::minmax_element(v.values.begin(), v.values.end());
    v.minValue = *lo;
    v.maxValue = *hi;
}

// Points per axis of a grid in grid order: the run lengths of constant (y, z), then z.
std::array<uint32_t, 3> gridDims(const TetMesh& m, const std::string& what) {
    const size_t n = m.vertexCount();
    size_t ni = 1;
    while (ni < n && m.y[ni] == m.y[0] && m.z[ni] == m.z[0]) ++ni;
    size_t nj = 1;
    while (nj * ni < n && m.z[nj * ni] == m.z[0]) ++nj;
    if (ni < 2 || nj < 2 || n % (ni * nj) != 0 || n / (ni * nj) < 2 || n > 0xffffffffu)
        throw InputError(fmt::format(
            "{}: the mesh points are not a regular grid in grid order (x fastest; found rows of "
            "{} points, {} rows per plane, {} points): slicing needs a raw, structured-points "
            "VTK or generated grid source",
            what, ni, nj, n));
    return {uint32_t(ni), uint32_t(nj), uint32_t(n / (ni * nj))};
}

}  // namespace

Volume volumeFromGridMesh(const TetMesh& m, const std::string& what) {
    if (!m.hasScalar()) throw InputError(fmt::format("{}: the mesh has no scalar field", what));
    Volume v;
    v.dims = gridDims(m, what);
    const auto [ni, nj, nk] = v.dims;
    v.origin = m.position(0);
    const glm::dvec3 last = m.position(uint32_t(v.sampleCount() - 1));
    v.spacing = (last - v.origin) / glm::dvec3(ni - 1, nj - 1, nk - 1);
    if (!(v.spacing.x > 0 && v.spacing.y > 0 && v.spacing.z > 0))
        throw InputError(
            fmt::format("{}: the grid's spacing ({}, {}, {}) is not positive on every axis", what,
                        v.spacing.x, v.spacing.y, v.spacing.z));
    const double tol = 1e-9 * glm::length(last - v.origin);
    for (uint32_t k = 0, p = 0; k < nk; ++k)
        for (uint32_t j = 0; j < nj; ++j)
            for (uint32_t i = 0; i < ni; ++i, ++p) {
                const glm::dvec3 want = v.world(glm::dvec3(i, j, k));
                if (glm::length(m.position(p) - want) > tol)
                    throw InputError(fmt::format(
                        "{}: point {} at ({}, {}, {}) is off the regular grid (expected ({}, {}, "
                        "{}) for sample ({}, {}, {})): slicing needs a regular grid",
                        what, p, m.x[p], m.y[p], m.z[p], want.x, want.y, want.z, i, j, k));
            }
    const auto s = m.scalar();
    v.values.assign(s.begin(), s.begin() + std::ptrdiff_t(v.sampleCount()));
    setRange(v);
    return v;
}

Volume makeVolume(const std::array<uint32_t, 3>& dims, const glm::dvec3& lo, const glm::dvec3& hi,
                  const std::function<double(const glm::dvec3&)>& f) {
    Volume v;
    v.dims = dims;
    v.origin = lo;
    for (int c = 0; c < 3; ++c) {
        if (dims[size_t(c)] < 2) throw InputError("a volume needs at least 2 samples per axis");
        v.spacing[c] = (hi[c] - lo[c]) / double(dims[size_t(c)] - 1);
    }
    v.values.reserve(v.sampleCount());
    for (uint32_t k = 0; k < dims[2]; ++k)
        for (uint32_t j = 0; j < dims[1]; ++j)
            for (uint32_t i = 0; i < dims[0]; ++i) v.values.push_back(f(v.world({i, j, k})));
    setRange(v);
    return v;
}

raster::TexFormat texFormat(VolumeFormat f) {
    switch (f) {
        case VolumeFormat::L8:
            return raster::TexFormat::L8;
        case VolumeFormat::A8:
            return raster::TexFormat::A8;
        case VolumeFormat::Hilo16:
            return raster::TexFormat::HILO16;
    }
    return raster::TexFormat::L8;
}

std::shared_ptr<raster::Texture> scalarTexture(const Volume& vol, VolumeFormat f,
                                               const raster::TextureKnobs& knobs) {
    const raster::TexFormat fmt = texFormat(f);
    auto tex = std::make_shared<raster::Texture>(raster::TexTarget::Tex3D, fmt, int(vol.dims[0]),
                                                 int(vol.dims[1]), int(vol.dims[2]));
    const size_t comps = size_t(raster::componentCount(fmt));
    std::vector<float> texels(vol.sampleCount() * comps, 0.f);
    for (size_t i = 0; i < vol.sampleCount(); ++i)
        texels[i * comps] = static_cast<float>(vol.normalised(vol.values[i]));
    tex->uploadFloat(texels, knobs);
    return tex;
}

std::shared_ptr<raster::Texture> classifiedTexture(
    const Volume& vol, const std::function<std::array<float, 4>(double)>& classify,
    const raster::TextureKnobs& knobs) {
    auto tex =
        std::make_shared<raster::Texture>(raster::TexTarget::Tex3D, raster::TexFormat::RGBA8,
                                          int(vol.dims[0]), int(vol.dims[1]), int(vol.dims[2]));
    std::vector<float> texels(vol.sampleCount() * 4);
    for (size_t i = 0; i < vol.sampleCount(); ++i) {
        const std::array<float, 4> c = classify(vol.values[i]);
        std::copy(c.begin(), c.end(), texels.begin() + std::ptrdiff_t(i * 4));
    }
    tex->uploadFloat(texels, knobs);
    return tex;
}

namespace {

// Block vertex positions along one axis: 0, k, 2k, ..., and the last sample.
std::vector<uint32_t> blockStops(uint32_t n, uint32_t k) {
    std::vector<uint32_t> s;
    for (uint32_t i = 0; i < n - 1; i += k) s.push_back(i);
    s.push_back(n - 1);
    return s;
}

std::array<double, 2> blockRange(const Volume& v, const std::array<uint32_t, 3>& lo,
                                 const std::array<uint32_t, 3>& hi) {
    std::array<double, 2> r{v.at(lo[0], lo[1], lo[2]), v.at(lo[0], lo[1], lo[2])};
    for (uint32_t k = lo[2]; k <= hi[2]; ++k)
        for (uint32_t j = lo[1]; j <= hi[1]; ++j)
            for (uint32_t i = lo[0]; i <= hi[0]; ++i) {
                const double s = v.at(i, j, k);
                r[0] = std::min(r[0], s);
                r[1] = std::max(r[1], s);
            }
    return r;
}

}  // namespace

Carrier makeCarrier(const Volume& vol, int block, int split, const Morph& morph) {
    if (block < 1) throw InputError(fmt::format("carrier block must be ≥ 1 voxels, got {}", block));
    if (split != 5 && split != 6)
        throw InputError(fmt::format("carrier split must be 5 or 6 tets per block, got {}", split));
    if (morph.affine && !(glm::determinant(morph.matrix) > 0.0))
        throw InputError(fmt::format(
            "the affine morph has determinant {} (≤ 0): it folds every tet of the carrier",
            glm::determinant(morph.matrix)));
    Carrier c;
    c.block = block;
    c.split = split;
    std::array<std::vector<uint32_t>, 3> stops;
    for (size_t a = 0; a < 3; ++a) stops[a] = blockStops(vol.dims[a], uint32_t(block));
    const size_t mi = stops[0].size(), mj = stops[1].size(), mk = stops[2].size();
    for (size_t k = 0; k < mk; ++k)
        for (size_t j = 0; j < mj; ++j)
            for (size_t i = 0; i < mi; ++i) {
                const glm::dvec3 p(stops[0][i], stops[1][j], stops[2][k]);
                c.vertices.push_back({morph.apply(vol.world(p)), vol.texCoord(p)});
                c.index.push_back(p);
            }
    auto vid = [&](size_t i, size_t j, size_t k) { return uint32_t((k * mj + j) * mi + i); };
    for (size_t k = 0; k + 1 < mk; ++k)
        for (size_t j = 0; j + 1 < mj; ++j)
            for (size_t i = 0; i + 1 < mi; ++i) {
                std::array<uint32_t, 8> corner;
                for (size_t n = 0; n < 8; ++n)
                    corner[n] = vid(i + (n & 1), j + ((n >> 1) & 1), k + ((n >> 2) & 1));
                const auto range = blockRange(vol, {stops[0][i], stops[1][j], stops[2][k]},
                                              {stops[0][i + 1], stops[1][j + 1], stops[2][k + 1]});
                for (const Tet& t : splitHexahedron(corner, split, ((i + j + k) & 1u) != 0)) {
                    c.tets.push_back(t);
                    c.range.push_back(range);
                }
            }
    return c;
}

TetMesh carrierMesh(const Carrier& c) {
    TetMesh m;
    for (const SliceVertex& v : c.vertices) m.addVertex(v.X);
    m.tets = c.tets;
    for (size_t t = 0; t < m.tets.size(); ++t)
        if (m.signedVolume(t) < 0.0) std::swap(m.tets[t][2], m.tets[t][3]);
    m.fields.push_back({"carrier", std::vector<double>(m.vertexCount(), 0.0)});
    return m;
}

}  // namespace tetrast::tetra::slicing
