// The slicing volume (a regular grid read back from the grid meshes the readers build), its
// textures on the emulated texture unit, and the block carrier with identity and affine
// morphs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"
#include "raster/texture.h"
#include "tests/test_data.h"
#include "tetra/mesh/mesh_io.h"
#include "tetra/mesh/structured.h"
#include "tetra/slicing/volume.h"

namespace tetrast::tetra::slicing {
namespace {

TetMesh linearGridMesh(const GridDims& d, const glm::dvec3& lo, const glm::dvec3& hi) {
    TetMesh m = makeGrid(d, lo, hi, 5);
    std::vector<double> s(m.vertexCount());
    for (uint32_t p = 0; p < m.vertexCount(); ++p) {
        const glm::dvec3 q = m.position(p);
        s[p] = q.x + 2 * q.y + 4 * q.z;
    }
    m.fields.push_back({"scalar", std::move(s)});
    m.activeField = 0;
    return m;
}

TEST(SlicingVolume, ReadsTheGridBackFromAGridMesh) {
    const TetMesh m = linearGridMesh({5, 4, 3}, {-1, 0, 2}, {1, 3, 4});
    const Volume v = volumeFromGridMesh(m, "test");
    EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{5, 4, 3}));
    EXPECT_EQ(v.origin, glm::dvec3(-1, 0, 2));
    EXPECT_EQ(v.spacing, glm::dvec3(0.5, 1, 1));
    EXPECT_DOUBLE_EQ(v.at(4, 3, 2), 1 + 2 * 3 + 4 * 4);
    EXPECT_DOUBLE_EQ(v.at(2, 1, 1), 0 + 2 * 1 + 4 * 3);
    EXPECT_DOUBLE_EQ(v.minValue, -1 + 8);
    EXPECT_DOUBLE_EQ(v.maxValue, 1 + 6 + 16);
    EXPECT_EQ(v.texCoord({0, 0, 0}), glm::dvec3(0.1, 0.125, 1.0 / 6.0));
}

TEST(SlicingVolume, AMeshOffTheGridIsALocatedError) {
    TetMesh m = linearGridMesh({3, 3, 3}, {0, 0, 0}, {2, 2, 2});
    m.x[13] += 0.25;  // the centre point
    try {
        volumeFromGridMesh(m, "scene.json:3");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("scene.json:3: point 13 at (1.25, 1, 1) is off the "
                                             "regular grid"),
                  std::string::npos)
            << e.what();
    }
}

TEST(SlicingVolume, BuckyBallRawIsA32CubedVolume) {
    TETRAST_REQUIRE_DATA(file, "bucky/Bucky.raw");
    RawVolume rv;
    rv.dims = {32, 32, 32};
    const Volume v = volumeFromGridMesh(readRaw(file, rv), "bucky");
    EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{32, 32, 32}));
    EXPECT_EQ(v.spacing, glm::dvec3(1, 1, 1));
    EXPECT_GE(v.minValue, 0);
    EXPECT_LE(v.maxValue, 255);
}

TEST(SlicingVolume, IronProtStructuredPointsIsA68CubedVolume) {
    TETRAST_REQUIRE_DATA(file, "ironprot/ironProt.vtk");
    const Volume v = volumeFromGridMesh(readMesh(file), "ironprot");
    EXPECT_EQ(v.dims, (std::array<uint32_t, 3>{68, 68, 68}));
    EXPECT_LT(v.minValue, v.maxValue);
}

TEST(SlicingVolume, ScalarTextureHoldsTheNormalisedSamplesAtTexelCentres) {
    const Volume v = makeVolume({4, 3, 2}, {0, 0, 0}, {3, 2, 1}, [](const glm::dvec3& p) {
        return 10 + p.x + 4 * p.y + 12 * p.z;  // 10 .. 33: codes of (s − 10)/23
    });
    const raster::TextureKnobs knobs;  // gf3: 8 weight bits, 8-bit results
    for (VolumeFormat f : {VolumeFormat::L8, VolumeFormat::A8, VolumeFormat::Hilo16}) {
        const auto tex = scalarTexture(v, f, knobs);
        raster::SamplerState smp;
        smp.wrap = {raster::WrapMode::ClampToEdge, raster::WrapMode::ClampToEdge,
                    raster::WrapMode::ClampToEdge};
        const raster::SamplerParams p = deriveSampler(*tex, smp, knobs);
        const double scale = f == VolumeFormat::Hilo16 ? 65535.0 : 255.0;
        for (uint32_t k = 0; k < 2; ++k)
            for (uint32_t j = 0; j < 3; ++j)
                for (uint32_t i = 0; i < 4; ++i) {
                    const glm::dvec3 t = v.texCoord({i, j, k});
                    const auto c = raster::sampleGeneric<double>(p, *tex, t.x, t.y, t.z, true);
                    const double want = std::floor(v.normalised(v.at(i, j, k)) * scale + 0.5);
                    // Combiner consumer: L → (L, L, L, 1), A → (0, 0, 0, A), HILO → 0s; read
                    // the stored component back from the raw texel instead for HILO.
                    if (f == VolumeFormat::L8) {
                        EXPECT_EQ(c[0], want / 255.0);
                    }
                    if (f == VolumeFormat::A8) {
                        EXPECT_EQ(c[3], want / 255.0);
                    }
                    if (f == VolumeFormat::Hilo16) {
                        const uint8_t* px = tex->texelPtr(int(i), int(j), int(k));
                        uint16_t hi = 0;
                        std::memcpy(&hi, px, 2);
                        EXPECT_EQ(hi, uint16_t(want));
                    }
                }
    }
}

TEST(SlicingVolume, CarrierBlocksCoverTheGridWithTexelCentreCoordinates) {
    const Volume v =
        makeVolume({32, 32, 32}, {0, 0, 0}, {31, 31, 31}, [](const glm::dvec3& p) { return p.x; });
    const Carrier c1 = makeCarrier(v, 1, 5, {});
    EXPECT_EQ(c1.tets.size(), 31u * 31 * 31 * 5);
    EXPECT_EQ(c1.vertices.size(), 32u * 32 * 32);
    const Carrier c4 = makeCarrier(v, 4, 6, {});
    // stops 0, 4, ..., 28, 31: 8 blocks per axis, the last one 3 samples wide
    EXPECT_EQ(c4.tets.size(), 8u * 8 * 8 * 6);
    EXPECT_EQ(c4.vertices.size(), 9u * 9 * 9);
    const SliceVertex& last = c4.vertices.back();
    EXPECT_EQ(last.X, glm::dvec3(31, 31, 31));
    EXPECT_EQ(last.x, glm::dvec3(31.5 / 32));
    EXPECT_EQ(c4.vertices[1].X, glm::dvec3(4, 0, 0));
    EXPECT_EQ(c4.vertices[1].x, glm::dvec3(4.5 / 32, 0.5 / 32, 0.5 / 32));
    // block ranges: D = x, so the first block spans samples x = 0..4
    EXPECT_EQ(c4.range[0], (std::array<double, 2>{0, 4}));
    // total volume of the tets = the grid's
    double vol = 0;
    for (const auto& t : c4.tets) {
        const glm::dvec3 a = c4.vertices[t[0]].X;
        vol += std::abs(glm::dot(c4.vertices[t[1]].X - a,
                                 glm::cross(c4.vertices[t[2]].X - a, c4.vertices[t[3]].X - a))) /
               6.0;
    }
    EXPECT_NEAR(vol, 31.0 * 31 * 31, 1e-9);
}

TEST(SlicingVolume, AffineMorphMovesDisplayPositionsOnly) {
    const Volume v =
        makeVolume({3, 3, 3}, {0, 0, 0}, {2, 2, 2}, [](const glm::dvec3& p) { return p.z; });
    Morph m;
    m.affine = true;
    m.matrix = glm::dmat3(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0.5, 2));
    m.offset = glm::dvec3(1, 2, 3);
    const Carrier c = makeCarrier(v, 1, 5, m);
    // sample (1, 2, 1): w = (1, 2, 1) → X = (0·1 − 1·2 + 0, 1·1 + 0 + 0.5·1, 2·1) + offset
    const size_t p = (1 * 3 + 2) * 3 + 1;
    EXPECT_EQ(c.vertices[p].X, glm::dvec3(-2 + 1, 1.5 + 2, 2 + 3));
    EXPECT_EQ(c.vertices[p].x, v.texCoord({1, 2, 1}));
    Morph fold = m;
    fold.matrix[0] = -fold.matrix[0];
    EXPECT_THROW(makeCarrier(v, 1, 5, fold), InputError);
    EXPECT_THROW(makeCarrier(v, 0, 5, {}), InputError);
    EXPECT_THROW(makeCarrier(v, 1, 4, {}), InputError);
}

}  // namespace
}  // namespace tetrast::tetra::slicing
