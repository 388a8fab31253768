// The PNG encoder (igzip and libdeflate, our chunks and filters) checked by an independent decoder: every
// image decodes, through OpenImageIO's libpng reader, to exactly the pixels written.
#include "assets/PngCodec.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

using namespace trompe;

namespace {

Image testImage(int width, int height, int channels, unsigned seed) {
    Image image;
    image.width = width;
    image.height = height;
    image.channels = channels;
    image.pixels.resize(size_t(width) * height * channels);
    std::mt19937 random(seed);
    // Half noise, half smooth ramps: each filter type wins on some rows.
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < channels; ++c) image.pixels[(size_t(y) * width + x) * channels + c] = uint8_t(y % 2 ? random() : (x * 3 + y * 5 + c * 40));
    return image;
}

// The chunk types in order, checking that each chunk's length stays inside the file.
std::vector<std::string> chunkTypes(const std::string& png) {
    std::vector<std::string> types;
    size_t at = 8;
    while (at + 12 <= png.size()) {
        uint32_t length = (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) | (uint32_t(uint8_t(png[at + 2])) << 8) |
                          uint32_t(uint8_t(png[at + 3]));
        types.push_back(png.substr(at + 4, 4));
        at += 12 + length;
    }
    EXPECT_EQ(at, png.size());
    return types;
}

} // namespace

TEST(PngCodecTest, EveryCompressionDecodesToTheSamePixelsWithAnIndependentDecoder) {
    for (int channels : {3, 4})
        for (auto [w, h] : {std::pair{1, 1}, std::pair{3, 5}, std::pair{17, 2}, std::pair{64, 33}})
            for (PngCompression compression : {PngCompression::Fast, PngCompression::Default, PngCompression::Small}) {
                SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(channels) + " compression " + std::to_string(int(compression)));
                Image image = testImage(w, h, channels, unsigned(w * 131 + h * 7 + channels));
                std::string png = encodePng(image, compression);
                ASSERT_EQ(png.compare(0, 8, "\x89PNG\r\n\x1a\n"), 0);
                auto decoded = decodePng(png);
                ASSERT_TRUE(decoded) << decoded.error();
                EXPECT_EQ(decoded->width, w);
                EXPECT_EQ(decoded->height, h);
                EXPECT_EQ(decoded->channels, channels);
                EXPECT_EQ(decoded->pixels, image.pixels);
            }
}

TEST(PngCodecTest, HasOnlyHeaderDataAndEndChunksSoNoColourChunk) {
    for (PngCompression compression : {PngCompression::Fast, PngCompression::Small}) {
        std::string png = encodePng(testImage(20, 10, 4, 1), compression);
        EXPECT_EQ(chunkTypes(png), (std::vector<std::string>{"IHDR", "IDAT", "IEND"}));
        // IHDR: 8-bit RGBA, deflate, adaptive filtering, no interlace.
        EXPECT_EQ(png.substr(24, 5), std::string("\x08\x06\x00\x00\x00", 5));
    }
    EXPECT_EQ(encodePng(testImage(20, 10, 3, 1), PngCompression::Fast)[25], '\x02'); // RGB
}

TEST(PngCodecTest, SmallerSettingsGiveSmallerFilesOfTheSameImage) {
    Image image = testImage(128, 128, 4, 9);
    for (int y = 0; y < 128; ++y) // smooth everywhere: filters pay
        for (int x = 0; x < 128 * 4; ++x) image.pixels[size_t(y) * 512 + x] = uint8_t((x / 4) + y);
    size_t fast = encodePng(image, PngCompression::Fast).size(), normal = encodePng(image, PngCompression::Default).size(),
           small = encodePng(image, PngCompression::Small).size();
    EXPECT_LE(normal, fast);
    EXPECT_LT(small, normal / 2) << "the adaptive filters should halve a smooth ramp";
}

// The scanlines of a PNG's one IDAT, inflated by zlib (not the encoder's library).
std::vector<uint8_t> scanlines(const std::string& png, size_t expected) {
    size_t at = 8 + 25;
    uint32_t length =
        (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) | (uint32_t(uint8_t(png[at + 2])) << 8) | uint32_t(uint8_t(png[at + 3]));
    EXPECT_EQ(png.substr(at + 4, 4), "IDAT");
    std::vector<uint8_t> raw(expected + 1);
    uLongf size = raw.size();
    EXPECT_EQ(uncompress(raw.data(), &size, reinterpret_cast<const Bytef*>(png.data() + at + 8), length), Z_OK);
    raw.resize(size);
    return raw;
}

// "fast" filters every row after the first with "up" (its difference from the row above), which
// igzip's matcher needs on smooth surfaces, and writes frames of every kind that decode exactly:
// mostly transparent black (long zero runs), incompressible noise (stored blocks), 16-bit, and
// widths that leave a tail of the 16-byte steps.
TEST(PngCodecTest, TheFastSettingFiltersUpAndDecodesExactlyOnEveryKindOfFrame) {
    Image sparse = testImage(64, 64, 4, 3);
    for (size_t i = 0; i < sparse.pixels.size(); ++i)
        if ((i / 4) % 64 > 8) sparse.pixels[i] = 0; // all but 9 columns transparent black
    Image noise = testImage(300, 200, 4, 5);
    std::mt19937 random(11);
    for (uint8_t& v : noise.pixels) v = uint8_t(random());
    Image deep = testImage(37, 19, 3, 7);
    deep.bitDepth = 16;
    deep.pixels.resize(deep.pixels.size() * 2);
    for (size_t i = 0; i < deep.pixels.size(); ++i) deep.pixels[i] = uint8_t(i * 7 + i / 111);
    Image narrow = testImage(17, 9, 3, 2);
    for (const Image* image : {&sparse, &noise, &deep, &narrow}) {
        SCOPED_TRACE(std::to_string(image->width) + "x" + std::to_string(image->height));
        std::string png = encodePng(*image, PngCompression::Fast);
        size_t stride = size_t(image->width) * image->pixelBytes();
        std::vector<uint8_t> raw = scanlines(png, (stride + 1) * image->height);
        ASSERT_EQ(raw.size(), (stride + 1) * image->height);
        for (int y = 0; y < image->height; ++y) {
            ASSERT_EQ(raw[y * (stride + 1)], y ? 2 : 0) << "row " << y;
            for (size_t i = 0; i < stride; ++i) {
                uint8_t above = y ? image->pixels[(y - 1) * stride + i] : 0;
                ASSERT_EQ(uint8_t(raw[y * (stride + 1) + 1 + i] + above), image->pixels[y * stride + i]) << "row " << y << " byte " << i;
            }
        }
        auto decoded = decodePng(png, true);
        ASSERT_TRUE(decoded) << decoded.error();
        EXPECT_EQ(decoded->pixels, image->pixels);
    }
    // Noise does not compress: the stream is stored blocks, a little over the scanlines' size.
    EXPECT_LT(encodePng(noise, PngCompression::Fast).size(), noise.pixels.size() + noise.pixels.size() / 100 + 1024);
}

// "fast" trades size for time, but on a smooth surface it gives none away: on a shaded sphere on
// black (what most frames hold), filter up makes its file no larger than default's (22.5 KB
// against 25.4). igzip's level 0 (static codes) would be 27.9 KB, filter none 34.7.
TEST(PngCodecTest, TheFastSettingIsNoLargerThanDefaultOnASmoothFrame) {
    Image sphere;
    sphere.width = sphere.height = 256;
    sphere.channels = 4;
    sphere.pixels.assign(size_t(256) * 256 * 4, 0);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
            double u = (x + 0.5) / 100 - 1.28, v = (y + 0.5) / 100 - 1.28, r2 = u * u + v * v;
            if (r2 >= 1) continue;
            double n = std::sqrt(1 - r2), lambert = std::max(0.0, 0.5 * u - 0.5 * v + 0.7 * n),
                   highlight = std::pow(std::max(0.0, 0.3 * u - 0.3 * v + 0.9 * n), 32);
            uint8_t* p = &sphere.pixels[(size_t(y) * 256 + x) * 4];
            for (int c = 0; c < 3; ++c) p[c] = uint8_t(std::min(255.0, std::floor(255 * (lambert * (c ? 0.3 : 0.8) + highlight) + 0.5)));
            p[3] = 255;
        }
    size_t fast = encodePng(sphere, PngCompression::Fast).size(), normal = encodePng(sphere, PngCompression::Default).size();
    EXPECT_LE(fast, normal) << "fast " << fast << " bytes, default " << normal;
}
