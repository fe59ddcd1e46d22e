// Framebuffer of the emulated device (docs/pipeline.md §10, §11; GL 1.5 §4.2,
// NV_float_buffer, ARB_color_buffer_float): one colour buffer (RGBA8, RGBA16F, RGBA32F, or
// binary64 for the `exact` profile) plus a depth buffer (24-bit fixed, or binary64).
//
// Coordinates are GL window coordinates: pixel (x, y) with y = 0 the BOTTOM row. Storage is
// row-major from the bottom row, 4 components per pixel. readBack() flips to core::Image
// (row 0 = top).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/enum_names.h"
#include "core/image.h"
#include "raster/formats.h"

namespace tetrast::raster {

enum class ColorFormat : uint8_t { RGBA8, RGBA16F, RGBA32F, RGBA64F };
enum class DepthFormat : uint8_t { Fixed24, Float64 };
inline constexpr auto kColorFormatNames =
    enumNames<ColorFormat>({"rgba8", "rgba16f", "rgba32f", "rgba64f"});
inline const char* toString(ColorFormat f) { return kColorFormatNames.name(f); }
const char* toString(DepthFormat f);
inline bool isFloatBuffer(ColorFormat f) { return f != ColorFormat::RGBA8; }

class Framebuffer {
  public:
    Framebuffer() = default;
    // Throws InputError for sizes outside [1, 16384].
    Framebuffer(int width, int height, ColorFormat color = ColorFormat::RGBA8,
                DepthFormat depth = DepthFormat::Fixed24);

    int width() const { return width_; }
    int height() const { return height_; }
    ColorFormat colorFormat() const { return color_; }
    DepthFormat depthFormat() const { return depth_; }

    // Clear colour: RGBA8 clamps to [0,1] and rounds (knobs.tie); RGBA16F rounds RNE
    // (unclamped, ARB_color_buffer_float); RGBA32F/RGBA64F store the value.
    void clearColor(const std::array<double, 4>& rgba, const ColorKnobs& knobs = {});
    // Clear depth: clamped to [0,1]; Fixed24 → round(z·(2^24−1)).
    void clearDepth(double z);

    size_t pixelIndex(int x, int y) const {
        return static_cast<size_t>(y) * static_cast<size_t>(width_) + static_cast<size_t>(x);
    }
    // Raw colour storage (4 components per pixel). Only the one matching colorFormat() is
    // non-empty.
    uint8_t* rgba8(int x, int y) { return &c8_[pixelIndex(x, y) * 4]; }
    uint16_t* rgba16f(int x, int y) { return &c16_[pixelIndex(x, y) * 4]; }
    float* rgba32f(int x, int y) { return &c32_[pixelIndex(x, y) * 4]; }
    double* rgba64f(int x, int y) { return &c64_[pixelIndex(x, y) * 4]; }
    const uint8_t* rgba8(int x, int y) const { return &c8_[pixelIndex(x, y) * 4]; }
    const uint16_t* rgba16f(int x, int y) const { return &c16_[pixelIndex(x, y) * 4]; }
    const float* rgba32f(int x, int y) const { return &c32_[pixelIndex(x, y) * 4]; }
    const double* rgba64f(int x, int y) const { return &c64_[pixelIndex(x, y) * 4]; }
    uint32_t* depth24(int x, int y) { return &z24_[pixelIndex(x, y)]; }
    double* depth64(int x, int y) { return &z64_[pixelIndex(x, y)]; }
    const uint32_t* depth24(int x, int y) const { return &z24_[pixelIndex(x, y)]; }
    const double* depth64(int x, int y) const { return &z64_[pixelIndex(x, y)]; }

    // The colour at (x, y) as binary64 (RGBA8 → k/255, RGBA16F exact, …).
    std::array<double, 4> colorAt(int x, int y) const;
    // The depth at (x, y) in [0,1] (Fixed24 → k/(2^24−1)).
    double depthAt(int x, int y) const;

    // core::Image, row 0 = top (window row height−1). RGBA8 → k/255 correctly rounded
    // binary32; RGBA16F exact; RGBA32F as is; RGBA64F rounded to nearest binary32.
    Image readBack() const;
    // Depth as a one-channel picture in all four channels (row 0 = top), for debugging.
    Image readBackDepth() const;

    bool operator==(const Framebuffer& o) const = default;

  private:
    int width_ = 0, height_ = 0;
    ColorFormat color_ = ColorFormat::RGBA8;
    DepthFormat depth_ = DepthFormat::Fixed24;
    std::vector<uint8_t> c8_;
    std::vector<uint16_t> c16_;
    std::vector<float> c32_;
    std::vector<double> c64_;
    std::vector<uint32_t> z24_;
    std::vector<double> z64_;
};

}  // namespace tetrast::raster
