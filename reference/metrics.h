// reference/metrics — image error metrics for emulator-vs-reference comparisons:
// RMSE, PSNR, max / mean absolute error, share of pixels over 1/255 and 4/255, and SSIM
// (Wang, Bovik, Sheikh & Simoncelli 2004: 11×11 Gaussian window, σ = 1.5, K1 = 0.01,
// K2 = 0.03, dynamic range L = 1, mean over the windows that fit inside the image ("valid"
// filtering as in the authors' reference code; an image smaller than the window uses one
// window clipped to the image). Images are compared as stored (linear, premultiplied).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>

#include "core/image.h"

namespace tetrast::reference {

enum class Channels { Rgba, Rgb, A };
// "rgba", "rgb" or "a"; throws UsageError otherwise.
Channels parseChannels(std::string_view name);
std::string_view toString(Channels c);

struct ImageMetrics {
    int width = 0, height = 0;
    Channels channels = Channels::Rgba;
    double rmse = 0;      // over every selected channel value
    double psnr = 0;      // 20·log10(1 / rmse), +inf when identical
    double maxAbs = 0;    // largest |a − b| of a selected channel
    double meanAbs = 0;   // mean |a − b| over the selected channel values
    double over1 = 0;     // share of pixels whose largest selected-channel error > 1/255
    double over4 = 0;     // ... > 4/255
    double ssimLuma = 0;  // SSIM of Rec. 709 luminance (0.2126 R + 0.7152 G + 0.0722 B); 1 if
                          // only alpha is selected (not defined: reported as NaN)
    std::array<double, 4> ssimChannel{};  // per channel R, G, B, A (NaN where not selected)
    int maxX = 0, maxY = 0;               // where maxAbs occurs
};

// Throws InputError naming both sizes when the images differ in size; NaN/Inf values are an
// InputError naming the pixel.
ImageMetrics compareImages(const Image& a, const Image& b, Channels ch = Channels::Rgba);

// SSIM of two single-channel images (row-major, w×h), exposed for tests.
double ssim(const float* a, const float* b, int w, int h);

// Heat map of the per-pixel largest selected-channel absolute error, scaled to [0, scale]
// (scale = the max error, or `fixedScale` when > 0); colour map black → blue → magenta →
// yellow → white. Returns the scale used.
Image diffHeatmap(const Image& a, const Image& b, Channels ch, double fixedScale, double& scale);

// Inserts the scale into a file name: diff.png → diff.scale-1.25e-03.png.
std::filesystem::path heatmapPath(const std::filesystem::path& p, double scale);

}  // namespace tetrast::reference
