// core::Image — float RGBA, linear, premultiplied (associated) alpha
// (docs/algorithms.md §1).
// Files follow their format's alpha convention (docs/output-formats.md): EXR stores the
// premultiplied floats as they are; PNG stores straight (unassociated) alpha, so writing
// un-premultiplies and reading premultiplies again. An image with light where alpha does not
// cover it (emission: colour > alpha) has no straight-alpha form; its PNG is written opaque
// RGB, the premultiplied colour composited over black.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace tetrast {

using Rgba = std::array<float, 4>;

class Image {
  public:
    Image() = default;
    Image(int width, int height, Rgba fill = {0.f, 0.f, 0.f, 0.f});

    int width() const { return width_; }
    int height() const { return height_; }
    bool empty() const { return width_ == 0 || height_ == 0; }
    size_t pixelCount() const { return static_cast<size_t>(width_) * static_cast<size_t>(height_); }

    // Row 0 is the top row of the picture (file order). Pixel (x, y) with y down.
    float* pixel(int x, int y) { return &data_[index(x, y)]; }
    const float* pixel(int x, int y) const { return &data_[index(x, y)]; }
    Rgba at(int x, int y) const;
    void set(int x, int y, const Rgba& v);

    std::span<float> data() { return data_; }
    std::span<const float> data() const { return data_; }

    bool operator==(const Image& o) const = default;

  private:
    size_t index(int x, int y) const {
        return (static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x)) * 4;
    }
    int width_ = 0, height_ = 0;
    std::vector<float> data_;
};

// Float → 8-bit as GL final colour conversion: clamp to [0,1], k = floor(c·255 + 0.5).
uint8_t floatToUnorm8(float c);

// How an 8/16-bit file with alpha (PNG, TGA) stores an image.
enum class AlphaStorage {
    Standard,  // straight alpha when every pixel has colour <= alpha, else opaque RGB
    Stored,    // the Image's values as they are, one to one (texture tables, not pictures)
};

// True when every pixel's colour channels lie within [0, alpha], so that un-premultiplying
// gives straight colours in [0, 1] (NaN counts as not representable).
bool straightAlphaRepresentable(const Image& img);

// The straight-alpha pixel (c/a, a) of a premultiplied one; colour 0 where alpha is 0.
Rgba unpremultiply(const Rgba& premultiplied);

// Writes by extension: .png (8-bit, values quantised as floatToUnorm8, or 16-bit with
// png16), .exr (half or float per `exrHalf`), .tif/.pfm where OpenImageIO supports it.
// Throws InputError naming the file when the file cannot be written completely.
struct ImageWriteOptions {
    bool png16 = false;
    bool exrHalf = false;
    AlphaStorage alpha = AlphaStorage::Standard;
};
void writeImage(const std::filesystem::path& path, const Image& img,
                const ImageWriteOptions& opt = {});

// Reads any format OpenImageIO knows; 1–4 channels expand to RGBA (L→LLL1, LA→LLLA,
// RGB→RGB1). Standard: straight-alpha files (PNG) are premultiplied on the way in, as every
// standard reader does; Stored: the file's values as they are (texture tables). Throws
// InputError naming the file on failure.
Image readImage(const std::filesystem::path& path, AlphaStorage alpha = AlphaStorage::Standard);

}  // namespace tetrast
