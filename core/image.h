// core::Image — float RGBA, linear, premultiplied alpha (docs/algorithms.md §1).
// PNG holds the framebuffer value itself (no gamma, no alpha un-premultiplication), so an
// 8-bit framebuffer value k/255 round-trips bit-exactly; EXR keeps the binary32 floats.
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

// Writes by extension: .png (8-bit, values quantised as floatToUnorm8, or 16-bit with
// bits16), .exr (half or float per `exrHalf`), .tif/.pfm where OpenImageIO supports it.
struct ImageWriteOptions {
    bool png16 = false;
    bool exrHalf = false;
};
void writeImage(const std::filesystem::path& path, const Image& img,
                const ImageWriteOptions& opt = {});

// Reads any format OpenImageIO knows; 1–4 channels expand to RGBA (L→LLL1, LA→LLLA,
// RGB→RGB1). Throws InputError naming the file on failure.
Image readImage(const std::filesystem::path& path);

}  // namespace tetrast
