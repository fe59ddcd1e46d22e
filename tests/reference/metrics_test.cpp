// Image metrics: closed-form values on constructed images, SSIM against a direct
// brute-force evaluation of Wang et al.'s definition, errors and the heat map.
#include "reference/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"

namespace tetrast::reference {
namespace {

Image randomImage(int w, int h, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    Image img(w, h);
    for (float& v : img.data()) v = u(rng);
    return img;
}

TEST(Metrics, IdenticalImages) {
    const Image a = randomImage(20, 17, 1);
    const ImageMetrics m = compareImages(a, a);
    EXPECT_EQ(m.rmse, 0.0);
    EXPECT_TRUE(std::isinf(m.psnr));
    EXPECT_EQ(m.maxAbs, 0.0);
    EXPECT_EQ(m.over1, 0.0);
    EXPECT_NEAR(m.ssimLuma, 1.0, 1e-12);
    for (double s : m.ssimChannel) EXPECT_NEAR(s, 1.0, 1e-12);
}

TEST(Metrics, ClosedFormOffsets) {
    // b = a + 0.125 on red in the left half, + 2/255 on alpha in one pixel.
    Image a(8, 4, {0.25f, 0.5f, 0.75f, 1.0f}), b = a;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) b.pixel(x, y)[0] += 0.125f;
    b.pixel(7, 3)[3] -= 2.0f / 255.0f;
    const ImageMetrics m = compareImages(a, b, Channels::Rgba);
    const double d = 2.0 / 255.0;
    EXPECT_NEAR(m.rmse, std::sqrt((16 * 0.125 * 0.125 + d * d) / 128.0), 1e-9);
    EXPECT_NEAR(m.psnr, 20 * std::log10(1 / m.rmse), 1e-12);
    EXPECT_DOUBLE_EQ(m.maxAbs, 0.125);
    EXPECT_NEAR(m.meanAbs, (16 * 0.125 + d) / 128.0, 1e-9);
    EXPECT_DOUBLE_EQ(m.over1, 17.0 / 32.0);
    EXPECT_DOUBLE_EQ(m.over4, 16.0 / 32.0);
    const ImageMetrics rgb = compareImages(a, b, Channels::Rgb);
    EXPECT_NEAR(rgb.rmse, std::sqrt(16 * 0.125 * 0.125 / 96.0), 1e-9);
    EXPECT_DOUBLE_EQ(rgb.over1, 0.5);
    EXPECT_TRUE(std::isnan(rgb.ssimChannel[3]));
    const ImageMetrics al = compareImages(a, b, Channels::A);
    EXPECT_NEAR(al.maxAbs, d, 1e-7);
    EXPECT_DOUBLE_EQ(al.over1, 1.0 / 32.0);
    EXPECT_DOUBLE_EQ(al.over4, 0.0);
    EXPECT_TRUE(std::isnan(al.ssimLuma));
}

// Brute force: every 11×11 window, Gaussian weights from the definition.
double ssimBrute(const std::vector<float>& af, const std::vector<float>& bf, int w, int h) {
    const std::vector<double> a(af.begin(), af.end()), b(bf.begin(), bf.end());
    double wsum = 0, g[11][11];
    for (int i = 0; i < 11; ++i)
        for (int j = 0; j < 11; ++j) {
            g[i][j] = std::exp(-((i - 5) * (i - 5) + (j - 5) * (j - 5)) / (2 * 2.25));
            wsum += g[i][j];
        }
    double total = 0;
    int n = 0;
    for (int y = 5; y < h - 5; ++y)
        for (int x = 5; x < w - 5; ++x) {
            double ma = 0, mb = 0;
            for (int i = 0; i < 11; ++i)
                for (int j = 0; j < 11; ++j) {
                    const size_t k = static_cast<size_t>((y + i - 5) * w + (x + j - 5));
                    ma += g[i][j] / wsum * a[k];
                    mb += g[i][j] / wsum * b[k];
                }
            double va = 0, vb = 0, cv = 0;
            for (int i = 0; i < 11; ++i)
                for (int j = 0; j < 11; ++j) {
                    const size_t k = static_cast<size_t>((y + i - 5) * w + (x + j - 5));
                    va += g[i][j] / wsum * (a[k] - ma) * (a[k] - ma);
                    vb += g[i][j] / wsum * (b[k] - mb) * (b[k] - mb);
                    cv += g[i][j] / wsum * (a[k] - ma) * (b[k] - mb);
                }
            const double c1 = 1e-4, c2 = 9e-4;
            total +=
                (2 * ma * mb + c1) * (2 * cv + c2) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
            ++n;
        }
    return total / n;
}

TEST(Metrics, SsimMatchesBruteForce) {
    const int w = 23, h = 19;
    std::mt19937_64 rng(99);
    std::normal_distribution<float> noise(0.0f, 0.05f);
    std::vector<float> a(static_cast<size_t>(w * h)), b(a.size());
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t k = static_cast<size_t>(y * w + x);
            a[k] = 0.5f + 0.4f * std::sin(0.3f * static_cast<float>(x)) *
                              std::cos(0.2f * static_cast<float>(y));
            b[k] = a[k] * 0.9f + noise(rng);
        }
    const double fast = ssim(a.data(), b.data(), w, h), slow = ssimBrute(a, b, w, h);
    EXPECT_NEAR(fast, slow, 1e-9);
    EXPECT_LT(fast, 0.99);
    EXPECT_GT(fast, 0.3);
    // Symmetric, and 1 for identical inputs.
    EXPECT_NEAR(ssim(b.data(), a.data(), w, h), fast, 1e-12);
    EXPECT_NEAR(ssim(a.data(), a.data(), w, h), 1.0, 1e-12);
    // A small image (< 11 pixels) uses one clipped window and stays defined.
    EXPECT_NEAR(ssim(a.data(), a.data(), 5, 3), 1.0, 1e-12);
}

TEST(Metrics, Errors) {
    EXPECT_THROW(compareImages(Image(4, 4), Image(4, 5)), InputError);
    Image a(2, 2), b(2, 2);
    b.pixel(1, 1)[2] = std::nanf("");
    EXPECT_THROW(compareImages(a, b), InputError);
    EXPECT_THROW(parseChannels("rg"), UsageError);
    EXPECT_EQ(parseChannels("a"), Channels::A);
}

TEST(Metrics, HeatmapScaleAndName) {
    Image a(4, 1, {0, 0, 0, 1}), b = a;
    b.pixel(1, 0)[1] = 0.25f;
    b.pixel(3, 0)[0] = 0.5f;
    double scale = 0;
    const Image h = diffHeatmap(a, b, Channels::Rgba, 0, scale);
    EXPECT_DOUBLE_EQ(scale, 0.5);
    EXPECT_EQ(h.at(0, 0), (Rgba{0, 0, 0, 1}));  // zero error: black
    EXPECT_EQ(h.at(3, 0), (Rgba{1, 1, 1, 1}));  // full scale: white
    EXPECT_EQ(h.at(1, 0), (Rgba{1, 0, 1, 1}));  // half scale: magenta
    EXPECT_EQ(heatmapPath("out/diff.png", 0.5).string(), "out/diff.scale-5.000e-01.png");
}

}  // namespace
}  // namespace tetrast::reference
