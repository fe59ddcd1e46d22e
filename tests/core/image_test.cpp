#include "core/image.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "core/error.h"

namespace tetrast {
namespace {

std::filesystem::path tmpFile(const std::string& name) {
    auto dir = std::filesystem::temp_directory_path() / "tetrast_core_tests";
    std::filesystem::create_directories(dir);
    return dir / name;
}

TEST(Unorm8, RoundsHalfUpAndClamps) {
    EXPECT_EQ(floatToUnorm8(0.f), 0);
    EXPECT_EQ(floatToUnorm8(1.f), 255);
    EXPECT_EQ(floatToUnorm8(-0.5f), 0);
    EXPECT_EQ(floatToUnorm8(2.f), 255);
    EXPECT_EQ(floatToUnorm8(std::numeric_limits<float>::quiet_NaN()), 0);
    for (int k = 0; k < 256; ++k) EXPECT_EQ(floatToUnorm8(static_cast<float>(k) / 255.f), k);
    // 0.5/255 ties round up.
    EXPECT_EQ(floatToUnorm8(static_cast<float>(0.5 / 255.0) + 1e-9f), 1);
}

TEST(Image, StoredPngRoundTripsEvery8BitValueBitExactly) {
    // Every 8-bit value in every channel, including alpha below colour: a texture table keeps
    // the file's values one to one.
    Image img(256, 4);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 256; ++x) {
            const float v = static_cast<float>(x) / 255.f;
            const float w = static_cast<float>(255 - x) / 255.f;
            img.set(x, y, {y == 0 ? v : w, y == 1 ? v : w, y == 2 ? v : w, y == 3 ? v : 0.5f});
        }
    const auto path = tmpFile("roundtrip.png");
    writeImage(path, img, ImageWriteOptions{false, false, AlphaStorage::Stored});
    Image back = readImage(path, AlphaStorage::Stored);
    ASSERT_EQ(back.width(), 256);
    ASSERT_EQ(back.height(), 4);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 256; ++x)
            for (int c = 0; c < 4; ++c)
                ASSERT_EQ(floatToUnorm8(back.pixel(x, y)[c]), floatToUnorm8(img.pixel(x, y)[c]))
                    << "x=" << x << " y=" << y << " c=" << c;
}

TEST(Image, PngStoresStraightAlphaAndReadsBackPremultiplied) {
    // Premultiplied (0.2, 0.1, 0, 0.4) is straight (0.5, 0.25, 0, 0.4): the file holds
    // round(0.5·255) = 128, round(0.25·255) = 64, 0, round(0.4·255) = 102.
    Image img(2, 1);
    img.set(0, 0, {0.2f, 0.1f, 0.f, 0.4f});
    img.set(1, 0, {0.f, 0.f, 0.f, 0.f});
    ASSERT_TRUE(straightAlphaRepresentable(img));
    const auto path = tmpFile("straight.png");
    writeImage(path, img);
    const Image stored = readImage(path, AlphaStorage::Stored);
    EXPECT_EQ(floatToUnorm8(stored.at(0, 0)[0]), 128);
    EXPECT_EQ(floatToUnorm8(stored.at(0, 0)[1]), 64);
    EXPECT_EQ(floatToUnorm8(stored.at(0, 0)[2]), 0);
    EXPECT_EQ(floatToUnorm8(stored.at(0, 0)[3]), 102);
    const Image back = readImage(path);  // standard reading premultiplies again
    EXPECT_NEAR(back.at(0, 0)[0], 0.2, 1.0 / 255);
    EXPECT_NEAR(back.at(0, 0)[1], 0.1, 1.0 / 255);
    EXPECT_NEAR(back.at(0, 0)[3], 0.4, 0.5 / 255);
    EXPECT_EQ(back.at(1, 0), (Rgba{0.f, 0.f, 0.f, 0.f}));
}

TEST(Image, EmissionPngIsOpaqueColourOverBlack) {
    // Colour above alpha (emission adds light without covering): no straight form exists, so
    // the PNG is opaque RGB holding the premultiplied colour, i.e. the image over black.
    Image img(2, 1);
    img.set(0, 0, {0.6f, 0.2f, 0.f, 0.f});
    img.set(1, 0, {0.1f, 0.1f, 0.1f, 0.5f});
    ASSERT_FALSE(straightAlphaRepresentable(img));
    const auto path = tmpFile("emission.png");
    writeImage(path, img);
    const Image back = readImage(path);
    EXPECT_NEAR(back.at(0, 0)[0], double{0.6f}, 0.5 / 255);
    EXPECT_NEAR(back.at(0, 0)[1], double{0.2f}, 0.5 / 255);
    EXPECT_EQ(back.at(0, 0)[3], 1.f);
    EXPECT_NEAR(back.at(1, 0)[0], double{0.1f}, 0.5 / 255 + 1e-6);  // 0.1f·255 is a tie
    EXPECT_EQ(back.at(1, 0)[3], 1.f);
}

TEST(Image, UnpremultiplyDividesByAlphaAndKeepsZeroAlphaBlack) {
    EXPECT_EQ(unpremultiply({0.25f, 0.5f, 0.f, 0.5f}), (Rgba{0.5f, 1.f, 0.f, 0.5f}));
    EXPECT_EQ(unpremultiply({0.f, 0.f, 0.f, 0.f}), (Rgba{0.f, 0.f, 0.f, 0.f}));
    Image nan(1, 1, {std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f, 1.f});
    EXPECT_FALSE(straightAlphaRepresentable(nan));
}

TEST(Image, WritingToAFullDiskIsAnError) {
    if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
    // A name with the format's extension that leads to the full device.
    const auto link = tmpFile("full.png");
    std::filesystem::remove(link);
    std::filesystem::create_symlink("/dev/full", link);
    const Image img(4, 4, {0.5f, 0.5f, 0.5f, 1.f});
    try {
        writeImage(link, img);
        FAIL() << "writing to /dev/full reported success";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos)
            << e.what();
    }
}

TEST(Image, ExrKeepsFloats) {
    Image img(3, 2);
    img.set(0, 0, {0.1f, 1e-7f, 3.5f, 0.25f});
    img.set(2, 1, {-1.f, 1e6f, 0.f, 1.f});
    const auto path = tmpFile("floats.exr");
    writeImage(path, img);
    Image back = readImage(path);
    EXPECT_EQ(back, img);
}

TEST(Image, ReadMissingFileIsInputError) {
    EXPECT_THROW(readImage("/nonexistent/x.png"), InputError);
}

}  // namespace
}  // namespace tetrast
