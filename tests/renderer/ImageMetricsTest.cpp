// The metrics of POST /v1/compare against values worked out by hand or by a naive implementation.
#include "renderer/ImageMetrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace trompe;

namespace {

Image filled(int w, int h, uint8_t r, uint8_t g, uint8_t b) {
    Image image;
    image.width = w, image.height = h, image.channels = 4;
    for (int i = 0; i < w * h; ++i) image.pixels.insert(image.pixels.end(), {r, g, b, 255});
    return image;
}

uint8_t* px(Image& image, int x, int y) {
    return image.pixels.data() + (size_t(y) * image.width + x) * image.channels;
}

// SSIM as the paper writes it: every window that fits, weights summed in place.
double naiveSsim(const Image& a, const Image& b) {
    double g[11][11], sum = 0;
    for (int i = 0; i < 11; ++i)
        for (int j = 0; j < 11; ++j) sum += g[i][j] = std::exp(-((i - 5) * (i - 5) + (j - 5) * (j - 5)) / (2 * 1.5 * 1.5));
    auto y = [](const Image& im, int x, int yy) {
        const uint8_t* p = im.at(x, yy);
        return (0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]) / 255;
    };
    double total = 0;
    int n = 0;
    for (int cy = 5; cy + 5 < a.height; ++cy)
        for (int cx = 5; cx + 5 < a.width; ++cx) {
            double ma = 0, mb = 0, saa = 0, sbb = 0, sab = 0;
            for (int i = 0; i < 11; ++i)
                for (int j = 0; j < 11; ++j) {
                    double w = g[i][j] / sum, va = y(a, cx + j - 5, cy + i - 5), vb = y(b, cx + j - 5, cy + i - 5);
                    ma += w * va, mb += w * vb, saa += w * va * va, sbb += w * vb * vb, sab += w * va * vb;
                }
            double c1 = 1e-4, c2 = 9e-4;
            total += (2 * ma * mb + c1) * (2 * (sab - ma * mb) + c2) / ((ma * ma + mb * mb + c1) * (saa - ma * ma + sbb - mb * mb + c2));
            ++n;
        }
    return total / n;
}

} // namespace

TEST(ImageMetricsTest, IdenticalImages) {
    Image a = filled(16, 12, 10, 200, 30);
    ImageComparison c = compareImages(a, a, {});
    EXPECT_EQ(c.pixels, 192u);
    EXPECT_EQ(c.rmse, 0.0);
    EXPECT_FALSE(c.psnr.has_value()) << "psnr is null when rmse = 0";
    EXPECT_DOUBLE_EQ(*c.ssim, 1.0);
    EXPECT_EQ(c.maxAbs, 0);
    EXPECT_EQ(c.meanAbs, 0.0);
    EXPECT_EQ(c.tolerantMeanAbs, 0.0);
    EXPECT_EQ(c.pixelsOver, 0u);
}

TEST(ImageMetricsTest, AConstantOffsetByHand) {
    Image a = filled(20, 20, 100, 100, 100), b = filled(20, 20, 110, 110, 110);
    ImageComparison c = compareImages(a, b, {});
    EXPECT_NEAR(*c.rmse, 10.0 / 255, 1e-12);
    EXPECT_NEAR(*c.psnr, 20 * std::log10(25.5), 1e-9);
    EXPECT_EQ(c.maxAbs, 10);
    EXPECT_DOUBLE_EQ(*c.meanAbs, 10.0);
    EXPECT_DOUBLE_EQ(*c.tolerantMeanAbs, 10.0);
    EXPECT_EQ(c.pixelsOver, 400u) << "10 levels > 8/255";
    // Flat images: σ = 0, so SSIM is the luminance term alone.
    double ma = 100.0 / 255, mb = 110.0 / 255;
    EXPECT_NEAR(*c.ssim, (2 * ma * mb + 1e-4) / (ma * ma + mb * mb + 1e-4), 1e-12);
    CompareOptions strict;
    strict.threshold = 10.0 / 255;
    EXPECT_EQ(compareImages(a, b, strict).pixelsOver, 0u) << "more than the threshold, not as much";
}

TEST(ImageMetricsTest, SsimAgreesWithTheNaiveSumOnNoise) {
    std::mt19937 rng(7);
    Image a = filled(37, 23, 0, 0, 0), b = a;
    for (size_t i = 0; i < a.pixels.size(); ++i)
        if (i % 4 != 3) a.pixels[i] = uint8_t(rng() % 256), b.pixels[i] = uint8_t(std::clamp(int(a.pixels[i]) + int(rng() % 61) - 30, 0, 255));
    double fast = *compareImages(a, b, {}).ssim, naive = naiveSsim(a, b);
    EXPECT_NEAR(fast, naive, 1e-9);
    EXPECT_LT(fast, 0.99);
    EXPECT_FALSE(compareImages(filled(10, 30, 1, 2, 3), filled(10, 30, 1, 2, 3), {}).ssim.has_value()) << "no 11×11 window fits";
}

TEST(ImageMetricsTest, TolerantMeanAbsForgivesAOnePixelShift) {
    Image a = filled(12, 8, 0, 0, 0), b = a;
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 12; ++x) {
            if (x >= 6) px(a, x, y)[0] = px(a, x, y)[1] = px(a, x, y)[2] = 255;
            if (x >= 7) px(b, x, y)[0] = px(b, x, y)[1] = px(b, x, y)[2] = 255; // the edge a pixel to the right
        }
    ImageComparison c = compareImages(a, b, {});
    EXPECT_EQ(c.maxAbs, 255);
    EXPECT_DOUBLE_EQ(*c.meanAbs, 255.0 * 8 / 96) << "one column of 12 differs";
    EXPECT_EQ(c.tolerantMeanAbs, 0.0) << "every pixel of `actual` has its match within one pixel";
    EXPECT_EQ(c.pixelsOver, 8u);
}

TEST(ImageMetricsTest, MaskAndHeatmap) {
    Image a = filled(4, 2, 0, 0, 0), b = a;
    px(b, 0, 0)[0] = 255; // outside the mask
    px(b, 3, 1)[1] = 16;  // inside: 16 levels → heat 8·16/255 ≈ 0.5
    std::vector<uint8_t> mask = {0, 1, 1, 1, 1, 1, 1, 1};
    CompareOptions o;
    o.mask = &mask;
    o.heatmap = true;
    ImageComparison c = compareImages(a, b, o);
    EXPECT_EQ(c.pixels, 7u);
    EXPECT_EQ(c.maxAbs, 16) << "the masked-out pixel does not count";
    EXPECT_NEAR(*c.meanAbs, 16.0 / 21, 1e-12);
    ASSERT_EQ(c.heatmap.pixels.size(), 24u);
    EXPECT_EQ(c.heatmap.at(0, 0)[2], 64) << "outside the mask: dark blue";
    EXPECT_EQ(c.heatmap.at(1, 0)[0], 0) << "no difference: black";
    EXPECT_EQ(c.heatmap.at(3, 1)[0], 255);
    EXPECT_EQ(c.heatmap.at(3, 1)[1], 1) << "just past the middle of black → red → yellow";
    std::vector<uint8_t> none(8, 0);
    o.mask = &none;
    ImageComparison empty = compareImages(a, b, o);
    EXPECT_EQ(empty.pixels, 0u);
    EXPECT_FALSE(empty.rmse.has_value());
    EXPECT_FALSE(empty.meanAbs.has_value());
}
