// The volume D and its tetrahedral carrier for 3D-texture slicing (Venkataraman & Poston
// 1997 §2–3): D is a regular grid of samples, stored once as a 3D texture of the emulated
// texture unit and sampled trilinearly at each fragment's texture coordinate x; the carrier
// splits blocks of k×k×k voxels into 5 or 6 tets whose vertices carry x (unmorphed) and the
// display position X = F(world position of x), F the morph (identity or affine).
//
// Texture coordinates are normalised the GL way: sample (i, j, k) sits at the texel centre
// ((i + ½)/ni, (j + ½)/nj, (k + ½)/nk), so a vertex at a sample reads exactly that sample.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>
#include <memory>
#include <string>
#include <vector>

#include "core/tet_mesh.h"
#include "raster/texture.h"
#include "tetra/slicing/slice_geometry.h"

namespace tetrast::tetra::slicing {

struct Volume {
    std::array<uint32_t, 3> dims{};  // samples per axis (≥ 2 each)
    glm::dvec3 origin{0.0};          // world position of sample (0, 0, 0)
    glm::dvec3 spacing{1.0};         // world distance between samples per axis (> 0)
    std::vector<double> values;      // x fastest, then y, then z
    double minValue = 0, maxValue = 1;

    size_t sampleCount() const { return size_t{dims[0]} * dims[1] * dims[2]; }
    double at(uint32_t i, uint32_t j, uint32_t k) const {
        return values[(size_t{k} * dims[1] + j) * dims[0] + i];
    }
    // World position of a point in sample-index space (i, j, k real).
    glm::dvec3 world(const glm::dvec3& index) const { return origin + index * spacing; }
    // Normalised texture coordinate of a point in sample-index space.
    glm::dvec3 texCoord(const glm::dvec3& index) const;
    // (value − min)/(max − min), the texture's normalised scalar (0 for a constant volume).
    double normalised(double value) const;
};

// The volume of a mesh whose points form a regular grid in grid order (x fastest): what the
// raw reader, structured-points VTK and the `grid` generator produce. InputError (naming
// `what`) when the points are not such a grid (the first point that is off it) or the mesh
// has no scalar.
Volume volumeFromGridMesh(const TetMesh& mesh, const std::string& what);

// A volume of dims samples over [lo, hi] with D(p) = f(world position) (tests, generators).
Volume makeVolume(const std::array<uint32_t, 3>& dims, const glm::dvec3& lo, const glm::dvec3& hi,
                  const std::function<double(const glm::dvec3&)>& f);

// The scalar texture formats (post-classification): LUMINANCE8, ALPHA8, or HILO16 with the
// scalar in HI and LO = 0 (the texture unit's 16-bit scalar format).
enum class VolumeFormat : uint8_t { L8, A8, Hilo16 };
raster::TexFormat texFormat(VolumeFormat f);
// D normalised to [0, 1] as a 3D texture of format f (the quantising upload of knobs).
std::shared_ptr<raster::Texture> scalarTexture(const Volume& vol, VolumeFormat f,
                                               const raster::TextureKnobs& knobs);
// An RGBA8 3D texture of classify(D) per sample (pre-classification): classify returns
// premultiplied (r, g, b, a) in [0, 1].
std::shared_ptr<raster::Texture> classifiedTexture(
    const Volume& vol, const std::function<std::array<float, 4>(double)>& classify,
    const raster::TextureKnobs& knobs);

// The morph F from world positions of the unmorphed volume to display positions.
struct Morph {
    bool affine = false;
    glm::dmat3 matrix{1.0};  // X = matrix · w + offset (affine)
    glm::dvec3 offset{0.0};
    glm::dvec3 apply(const glm::dvec3& w) const { return affine ? matrix * w + offset : w; }
};

struct Carrier {
    std::vector<SliceVertex> vertices;  // X = F(world), x = normalised texture coordinate
    std::vector<glm::dvec3> index;      // each vertex in sample-index space (the reference's x)
    std::vector<std::array<uint32_t, 4>> tets;
    // Per tet: min and max of the samples of the block it splits (trilinear values inside
    // the block lie in this range: the TF-based cull uses it).
    std::vector<std::array<double, 2>> range;
    int block = 1, split = 5;
};

// The blocks of `block` samples per axis (the last block of an axis takes what is left),
// each split into `split` = 5 or 6 tets (5: the central tet alternating by block parity).
// InputError when block < 1, split ∉ {5, 6}, or an affine morph folds the tets (det ≤ 0).
Carrier makeCarrier(const Volume& vol, int block, int split, const Morph& morph);

// The carrier as a TetMesh at the display positions (tets positively oriented, a zero field
// "carrier" so mesh consumers that need a scalar accept it): what the reference traces.
TetMesh carrierMesh(const Carrier& c);

}  // namespace tetrast::tetra::slicing
