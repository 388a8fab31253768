#include "ImageMetrics.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>

namespace trompe {

namespace {

double luma(const uint8_t* p) {
    return (0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]) / 255.0;
}

// Mean SSIM over every 11×11 window that fits, Gaussian weights σ = 1.5, on Rec. 601 luma
// (Wang et al. 2004, as their reference code and scikit-image with gaussian_weights,
// use_sample_covariance=False, data_range=1 compute it). Rows are filtered horizontally into a
// ring of 11, then vertically: memory is 11 rows, not the image.
std::optional<double> ssim(const Image& a, const Image& b, const std::vector<uint8_t>* mask) {
    constexpr int radius = 5, taps = 2 * radius + 1;
    const int width = a.width, height = a.height;
    if (width < taps || height < taps) return std::nullopt;
    std::array<double, taps> g{};
    double sum = 0;
    for (int i = 0; i < taps; ++i) sum += g[i] = std::exp(-double((i - radius) * (i - radius)) / (2 * 1.5 * 1.5));
    for (double& w : g) w /= sum;
    const int outW = width - 2 * radius;
    // ring[row % taps][quantity][x]: μa, μb, E[a²], E[b²], E[ab] filtered along the row.
    std::vector<std::array<std::vector<double>, 5>> ring(taps);
    for (auto& row : ring)
        for (auto& q : row) q.assign(outW, 0);
    std::vector<double> la(width), lb(width);
    double total = 0;
    size_t count = 0;
    const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) la[x] = luma(a.at(x, y)), lb[x] = luma(b.at(x, y));
        auto& row = ring[y % taps];
        for (int x = 0; x < outW; ++x) {
            double s[5] = {0, 0, 0, 0, 0};
            for (int k = 0; k < taps; ++k) {
                double va = la[x + k], vb = lb[x + k], w = g[k];
                s[0] += w * va, s[1] += w * vb, s[2] += w * va * va, s[3] += w * vb * vb, s[4] += w * va * vb;
            }
            for (int q = 0; q < 5; ++q) row[q][x] = s[q];
        }
        if (y < taps - 1) continue;
        int cy = y - radius; // the centre row of the windows now complete
        for (int x = 0; x < outW; ++x) {
            if (mask && !(*mask)[size_t(cy) * width + x + radius]) continue;
            double s[5] = {0, 0, 0, 0, 0};
            for (int k = 0; k < taps; ++k) {
                const auto& r = ring[(y - (taps - 1) + k) % taps];
                for (int q = 0; q < 5; ++q) s[q] += g[k] * r[q][x];
            }
            double ma = s[0], mb = s[1];
            double va = s[2] - ma * ma, vb = s[3] - mb * mb, cov = s[4] - ma * mb;
            total += ((2 * ma * mb + c1) * (2 * cov + c2)) / ((ma * ma + mb * mb + c1) * (va + vb + c2));
            ++count;
        }
    }
    if (count == 0) return std::nullopt;
    return total / double(count);
}

} // namespace

std::array<uint8_t, 3> heatmapColor(int levels) {
    double s = std::min(1.0, 8.0 * levels / 255.0);
    return {uint8_t(std::lround(255 * std::min(1.0, 2 * s))), uint8_t(std::lround(255 * std::max(0.0, 2 * s - 1))), 0};
}

ImageComparison compareImages(const Image& expected, const Image& actual, const CompareOptions& options) {
    ImageComparison out;
    const int width = expected.width, height = expected.height;
    const std::vector<uint8_t>* mask = options.mask;
    auto compared = [&](int x, int y) { return !mask || (*mask)[size_t(y) * width + x]; };
    double squares = 0, absolute = 0, tolerant = 0;
    if (options.heatmap) {
        out.heatmap.width = width, out.heatmap.height = height, out.heatmap.channels = 3;
        out.heatmap.pixels.assign(size_t(width) * height * 3, 0);
    }
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            uint8_t* heat = options.heatmap ? out.heatmap.pixels.data() + (size_t(y) * width + x) * 3 : nullptr;
            if (!compared(x, y)) {
                if (heat) heat[2] = 64;
                continue;
            }
            ++out.pixels;
            const uint8_t *e = expected.at(x, y), *a = actual.at(x, y);
            int worst = 0;
            for (int c = 0; c < 3; ++c) {
                int d = std::abs(int(e[c]) - int(a[c]));
                worst = std::max(worst, d);
                absolute += d;
                squares += double(d) * d;
            }
            out.maxAbs = std::max(out.maxAbs, worst);
            out.pixelsOver += double(worst) / 255 > options.threshold;
            if (options.tolerant) {
                // The closest pixel of the expected 3×3 neighbourhood, by mean channel difference.
                int best = 3 * 255;
                for (int qy = std::max(0, y - 1); qy <= std::min(height - 1, y + 1); ++qy)
                    for (int qx = std::max(0, x - 1); qx <= std::min(width - 1, x + 1); ++qx) {
                        const uint8_t* q = expected.at(qx, qy);
                        best = std::min(best, std::abs(int(q[0]) - int(a[0])) + std::abs(int(q[1]) - int(a[1])) + std::abs(int(q[2]) - int(a[2])));
                    }
                tolerant += best / 3.0;
            }
            if (heat) {
                std::array<uint8_t, 3> rgb = heatmapColor(worst);
                std::copy(rgb.begin(), rgb.end(), heat);
            }
        }
    if (out.pixels > 0) {
        double n = double(out.pixels);
        out.rmse = std::sqrt(squares / (3 * n)) / 255.0;
        if (*out.rmse > 0) out.psnr = 20 * std::log10(1 / *out.rmse);
        out.meanAbs = absolute / (3 * n);
        if (options.tolerant) out.tolerantMeanAbs = tolerant / n;
    }
    if (options.ssim) out.ssim = ssim(expected, actual, mask);
    return out;
}

} // namespace trompe
