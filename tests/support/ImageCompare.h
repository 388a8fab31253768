// Image comparison for tests: errors over a mask, PSNR, and writing actual/diff images on failure.
#pragma once

#include "assets/Image.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace trompe::testing {

struct ImageError {
    size_t pixels = 0;  // compared pixels
    int maxAbs = 0;     // 0..255 over RGB
    double meanAbs = 0; // 0..255
    double rmse = 0;    // 0..1
    size_t over1 = 0;   // pixels with a channel off by more than 1 level
    double psnr() const { return rmse > 0 ? 20 * std::log10(1 / rmse) : INFINITY; }
};

// Compares RGB where `include(x, y)` holds.
ImageError compareRgb(const Image& a, const Image& b, const std::function<bool(int, int)>& include);

// Writes `name`.actual.png and `name`.diff.png (|a − b| × 8) beside the golden, for review.
void writeFailureImages(const std::string& goldenPath, const Image& actual, const Image& expected);

// Reads a PNG file; an empty image when it does not exist.
Image readPng(const std::string& path);
void writePng(const std::string& path, const Image& image);

} // namespace trompe::testing
