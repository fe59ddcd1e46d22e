// Cube-map textures (ARB_texture_cube_map, GL 1.3 §3.8.6 Table 3.19): face selection by the
// major axis, face coordinates (sc/|ma| + 1)/2, (tc/|ma| + 1)/2, and 2D sampling of the face.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "core/error.h"
#include "raster/texture.h"

namespace tetrast::raster {
namespace {

constexpr int kN = 4;

// Face f, texel (i, j): codes (40f, 30i, 30j, 255).
Texture codedCube() {
    Texture t(TexTarget::CubeMap, TexFormat::RGBA8, kN, kN, 6);
    std::vector<uint8_t> raw;
    for (int f = 0; f < 6; ++f)
        for (int j = 0; j < kN; ++j)
            for (int i = 0; i < kN; ++i) {
                raw.push_back(uint8_t(40 * f));
                raw.push_back(uint8_t(30 * i));
                raw.push_back(uint8_t(30 * j));
                raw.push_back(255);
            }
    t.uploadRaw(raw);
    return t;
}

SamplerState filter(TexFilter f) {
    SamplerState s;
    s.wrap = {WrapMode::ClampToEdge, WrapMode::ClampToEdge, WrapMode::ClampToEdge};
    s.minFilter = s.magFilter = f;
    return s;
}

std::array<double, 4> texel(int f, int i, int j) {
    return {40.0 * f / 255.0, 30.0 * i / 255.0, 30.0 * j / 255.0, 1.0};
}

TEST(CubeMap, FaceSelectionAndFaceCoordinates) {
    const Texture cube = codedCube();
    const SamplerParams p = deriveSampler(cube, filter(TexFilter::Nearest), {});
    struct Case {
        std::array<double, 3> dir;
        int face, i, j;
    };
    const Case cases[] = {
        // Axis directions hit the face centre (s, t) = (½, ½): texel (2, 2).
        {{1, 0, 0}, 0, 2, 2},
        {{-1, 0, 0}, 1, 2, 2},
        {{0, 1, 0}, 2, 2, 2},
        {{0, -1, 0}, 3, 2, 2},
        {{0, 0, 1}, 4, 2, 2},
        {{0, 0, -1}, 5, 2, 2},
        // Table 3.19 orientation, one off-centre direction per face (|ma| = 1, offsets ±½ →
        // s or t = ¼ or ¾ → texel 1 or 3).
        {{1, -0.5, -0.5}, 0, 3, 3},   // +X: sc = −rz, tc = −ry
        {{-1, 0.5, -0.5}, 1, 1, 1},   // −X: sc = +rz, tc = −ry
        {{0.5, 1, -0.5}, 2, 3, 1},    // +Y: sc = +rx, tc = +rz
        {{0.5, -1, -0.5}, 3, 3, 3},   // −Y: sc = +rx, tc = −rz
        {{-0.5, 0.5, 1}, 4, 1, 1},    // +Z: sc = +rx, tc = −ry
        {{-0.5, -0.5, -1}, 5, 3, 3},  // −Z: sc = −rx, tc = −ry
        // |ma| ≠ 1, and the tie rule (x before y before z).
        {{2, 1, -0.5}, 0, 2, 1},
        {{0, -3, 0.5}, 3, 2, 1},
        {{-1, 0, 1}, 1, 3, 2},
        {{1, 1, 0.5}, 0, 1, 0},  // x/y tie: +X, sc = −0.5, tc = −1
    };
    for (const Case& c : cases) {
        const auto v = sampleGeneric<double>(p, cube, c.dir[0], c.dir[1], c.dir[2], false);
        EXPECT_EQ(v, texel(c.face, c.i, c.j))
            << "direction (" << c.dir[0] << ", " << c.dir[1] << ", " << c.dir[2] << ")";
        const auto f =
            sampleGeneric<float>(p, cube, float(c.dir[0]), float(c.dir[1]), float(c.dir[2]), false);
        EXPECT_EQ(double(f[1]), double(float(30.0 * c.i / 255.0)));
    }
}

// LINEAR filters inside one face exactly like a 2D texture holding that face, and the quad
// routine (a face per lane) equals the per-lane generic routine.
TEST(CubeMap, LinearSamplesTheFaceAsA2DImage) {
    const Texture cube = codedCube();
    const SamplerParams p = deriveSampler(cube, filter(TexFilter::Linear), {});
    Texture face(TexTarget::Tex2D, TexFormat::RGBA8, kN, kN);
    const size_t faceBytes = size_t(kN) * kN * 4;
    std::vector<uint8_t> raw(cube.raw().begin() + 4 * faceBytes,
                             cube.raw().begin() + 5 * faceBytes);  // +Z
    face.uploadRaw(raw);
    const SamplerParams q = deriveSampler(face, filter(TexFilter::Linear), {});
    for (double rx : {-0.7, -0.3, 0.1, 0.45})
        for (double ry : {-0.6, 0.2, 0.8}) {
            const double sf = (rx + 1) * 0.5, tf = (-ry + 1) * 0.5;  // +Z, |ma| = 1
            EXPECT_EQ(sampleGeneric<double>(p, cube, rx, ry, 1.0, true),
                      sampleGeneric<double>(q, face, sf, tf, 0.0, true))
                << rx << ", " << ry;
        }
    QuadCoords<float> c{};
    const float dirs[4][3] = {{1, 0.2f, 0.3f}, {-0.1f, -2, 0.4f}, {0.3f, 0.3f, -1}, {-5, 1, 1}};
    for (int l = 0; l < 4; ++l) {
        c.s[l] = dirs[l][0];
        c.t[l] = dirs[l][1];
        c.r[l] = dirs[l][2];
    }
    QuadColor<float> out{};
    sampleQuad(p, cube, c, out);
    for (int l = 0; l < 4; ++l) {
        const auto g = sampleGeneric<float>(p, cube, c.s[l], c.t[l], c.r[l], true);
        EXPECT_EQ((std::array<float, 4>{out.r[l], out.g[l], out.b[l], out.a[l]}), g) << l;
    }
    EXPECT_FALSE(trilinearRgba8FastPathApplies(p));
}

TEST(CubeMap, BadShapesAndFilterMixesAreRefused) {
    EXPECT_THROW(Texture(TexTarget::CubeMap, TexFormat::RGBA8, 4, 2, 6), InputError);
    EXPECT_THROW(Texture(TexTarget::CubeMap, TexFormat::RGBA8, 4, 4, 1), InputError);
    const Texture cube = codedCube();
    SamplerState mixed = filter(TexFilter::Linear);
    mixed.magFilter = TexFilter::Nearest;
    EXPECT_THROW((void)deriveSampler(cube, mixed, {}), UnsupportedError);
    // The zero direction (and NaN) samples as coordinate 0 of the +X face, no crash.
    const SamplerParams p = deriveSampler(cube, filter(TexFilter::Nearest), {});
    EXPECT_EQ(sampleGeneric<double>(p, cube, 0.0, 0.0, 0.0, false), texel(0, 0, 0));
}

}  // namespace
}  // namespace tetrast::raster
