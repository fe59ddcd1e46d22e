// Framebuffer — see framebuffer.h.
#include "raster/framebuffer.h"

#include <fmt/format.h>

#include "core/error.h"

namespace tetrast::raster {

const char* toString(DepthFormat f) { return f == DepthFormat::Fixed24 ? "depth24" : "depth64f"; }

Framebuffer::Framebuffer(int width, int height, ColorFormat color, DepthFormat depth)
    : width_(width), height_(height), color_(color), depth_(depth) {
    if (width < 1 || width > 16384 || height < 1 || height > 16384)
        throw InputError(
            fmt::format("framebuffer size {}x{}: expected 1..16384 in each axis", width, height));
    const size_t n = static_cast<size_t>(width) * static_cast<size_t>(height);
    switch (color) {
        case ColorFormat::RGBA8:
            c8_.assign(4 * n, 0);
            break;
        case ColorFormat::RGBA16F:
            c16_.assign(4 * n, 0);
            break;
        case ColorFormat::RGBA32F:
            c32_.assign(4 * n, 0.f);
            break;
        case ColorFormat::RGBA64F:
            c64_.assign(4 * n, 0.0);
            break;
    }
    if (depth == DepthFormat::Fixed24) {
        z24_.assign(n, kDepth24Max);
    } else {
        z64_.assign(n, 1.0);
    }
}

void Framebuffer::clearColor(const std::array<double, 4>& rgba, const ColorKnobs& knobs) {
    const size_t n = static_cast<size_t>(width_) * static_cast<size_t>(height_);
    for (size_t c = 0; c < 4; ++c) {
        const double v = rgba[c];
        switch (color_) {
            case ColorFormat::RGBA8: {
                const auto k = static_cast<uint8_t>(encodeUnorm(v, 8, knobs.tie));
                for (size_t i = 0; i < n; ++i) c8_[4 * i + c] = k;
                break;
            }
            case ColorFormat::RGBA16F: {
                const uint16_t h = encodeHalf(v);
                for (size_t i = 0; i < n; ++i) c16_[4 * i + c] = h;
                break;
            }
            case ColorFormat::RGBA32F: {
                const auto f = static_cast<float>(v);
                for (size_t i = 0; i < n; ++i) c32_[4 * i + c] = f;
                break;
            }
            case ColorFormat::RGBA64F:
                for (size_t i = 0; i < n; ++i) c64_[4 * i + c] = v;
                break;
        }
    }
}

void Framebuffer::clearDepth(double z) {
    if (!(z > 0.0)) z = 0.0;
    if (z > 1.0) z = 1.0;
    if (depth_ == DepthFormat::Fixed24) {
        const uint32_t k = encodeDepth24(z);
        for (auto& d : z24_) d = k;
    } else {
        for (auto& d : z64_) d = z;
    }
}

std::array<double, 4> Framebuffer::colorAt(int x, int y) const {
    std::array<double, 4> out{};
    for (size_t c = 0; c < 4; ++c) {
        switch (color_) {
            case ColorFormat::RGBA8:
                out[c] = decodeUnorm8d(rgba8(x, y)[c]);
                break;
            case ColorFormat::RGBA16F:
                out[c] = static_cast<double>(decodeHalf(rgba16f(x, y)[c]));
                break;
            case ColorFormat::RGBA32F:
                out[c] = static_cast<double>(rgba32f(x, y)[c]);
                break;
            case ColorFormat::RGBA64F:
                out[c] = rgba64f(x, y)[c];
                break;
        }
    }
    return out;
}

double Framebuffer::depthAt(int x, int y) const {
    return depth_ == DepthFormat::Fixed24 ? decodeDepth24(*depth24(x, y)) : *depth64(x, y);
}

Image Framebuffer::readBack() const {
    Image img(width_, height_);
    for (int y = 0; y < height_; ++y) {
        float* row = img.pixel(0, height_ - 1 - y);
        for (int x = 0; x < width_; ++x) {
            for (size_t c = 0; c < 4; ++c) {
                float v = 0.f;
                switch (color_) {
                    case ColorFormat::RGBA8:
                        v = decodeUnorm8(rgba8(x, y)[c]);
                        break;
                    case ColorFormat::RGBA16F:
                        v = decodeHalf(rgba16f(x, y)[c]);
                        break;
                    case ColorFormat::RGBA32F:
                        v = rgba32f(x, y)[c];
                        break;
                    case ColorFormat::RGBA64F:
                        v = static_cast<float>(rgba64f(x, y)[c]);
                        break;
                }
                row[4 * static_cast<size_t>(x) + c] = v;
            }
        }
    }
    return img;
}

Image Framebuffer::readBackDepth() const {
    Image img(width_, height_);
    for (int y = 0; y < height_; ++y) {
        for (int x = 0; x < width_; ++x) {
            const auto z = static_cast<float>(depthAt(x, y));
            img.set(x, height_ - 1 - y, {z, z, z, z});
        }
    }
    return img;
}

}  // namespace tetrast::raster
