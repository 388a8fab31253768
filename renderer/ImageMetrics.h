// Image differences for POST /v1/compare, on RGB in [0, 1] (alpha ignored); no GL, no JSON.
#pragma once

#include "assets/Image.h"

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace trompe {

struct CompareOptions {
    double threshold = 8.0 / 255;               // pixels_over: some channel differs by more
    const std::vector<uint8_t>* mask = nullptr; // per pixel, nonzero = compared; null: all
    bool heatmap = false;
    bool ssim = true, tolerant = true; // the two costly metrics, computed only when asked for
};

struct ImageComparison {
    size_t pixels = 0;                     // compared (the mask's)
    std::optional<double> rmse;            // over the compared pixels' RGB; none without pixels
    std::optional<double> psnr;            // 20·log10(1/rmse); none when rmse = 0
    std::optional<double> ssim;            // Wang et al. 2004, Rec. 601 luma, 11×11 Gaussian σ = 1.5, over the
                                           // windows that fit (centres in the mask); none below 11×11
    int maxAbs = 0;                        // levels 0..255
    std::optional<double> meanAbs;         // levels, per channel
    std::optional<double> tolerantMeanAbs; // levels: per pixel of `actual`, the smallest mean channel
                                           // difference to the expected 3×3 neighbourhood
    size_t pixelsOver = 0;
    Image heatmap; // RGB: max channel difference ×8 on black → red → yellow; dark blue outside the mask
};

// The heatmap's colour for a pixel whose largest channel difference is `levels` (0..255): black →
// red (16 levels) → yellow (32 and more); what compareImages paints and a legend shows.
std::array<uint8_t, 3> heatmapColor(int levels);

// Both images the same size (the caller checks), 3 or 4 channels.
ImageComparison compareImages(const Image& expected, const Image& actual, const CompareOptions& options);

} // namespace trompe
