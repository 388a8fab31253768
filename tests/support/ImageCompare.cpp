#include "ImageCompare.h"

#include "assets/PngCodec.h"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace trompe::testing {

ImageError compareRgb(const Image& a, const Image& b, const std::function<bool(int, int)>& include) {
    ImageError e;
    double sumSq = 0, sumAbs = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            if (!include(x, y)) continue;
            const uint8_t *pa = a.at(x, y), *pb = b.at(x, y);
            int worst = 0;
            for (int c = 0; c < 3; ++c) {
                int d = std::abs(int(pa[c]) - int(pb[c]));
                worst = std::max(worst, d);
                sumAbs += d;
                sumSq += (d / 255.0) * (d / 255.0);
            }
            e.maxAbs = std::max(e.maxAbs, worst);
            if (worst > 1) ++e.over1;
            ++e.pixels;
        }
    if (e.pixels) {
        e.meanAbs = sumAbs / (3.0 * e.pixels);
        e.rmse = std::sqrt(sumSq / (3.0 * e.pixels));
    }
    return e;
}

Image readPng(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return {};
    std::ostringstream s;
    s << in.rdbuf();
    auto image = decodePng(s.str());
    return image ? *image : Image{};
}

void writePng(const std::string& path, const Image& image) {
    std::string bytes = encodePng(image, PngCompression::Fast);
    std::ofstream(path, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

void writeFailureImages(const std::string& goldenPath, const Image& actual, const Image& expected) {
    std::string stem = goldenPath.substr(0, goldenPath.size() - 4);
    writePng(stem + ".actual.png", actual);
    if (expected.width != actual.width || expected.height != actual.height || expected.channels != actual.channels) return;
    Image diff = actual;
    for (size_t i = 0; i < diff.pixels.size(); ++i) {
        bool alpha = actual.channels == 4 && i % 4 == 3;
        diff.pixels[i] = alpha ? 255 : uint8_t(std::min(255, 8 * std::abs(int(actual.pixels[i]) - int(expected.pixels[i]))));
    }
    writePng(stem + ".diff.png", diff);
}

} // namespace trompe::testing
