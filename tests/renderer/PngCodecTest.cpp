// The PNG encoder (libdeflate, our chunks and filters) checked by an independent decoder: every
// image decodes, through OpenImageIO's libpng reader, to exactly the pixels written.
#include "renderer/PngCodec.h"

#include <gtest/gtest.h>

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

// libdeflate's level 1 is slow on long runs of zero bytes (a transparent black background), so
// "fast" takes level 2 for a frame that is mostly such runs (bench/output-kinds). The zlib header
// says which: FLEVEL (the top two bits of its second byte) is 0 for level 1 and 1 for levels 2-5.
TEST(PngCodecTest, AFastFrameOfMostlyZeroRunsTakesTheLevelThatIsFastOnThemAndDecodesTheSame) {
    Image sparse = testImage(64, 64, 4, 3);
    for (size_t i = 0; i < sparse.pixels.size(); ++i)
        if ((i / 4) % 64 > 8) sparse.pixels[i] = 0; // all but 9 columns transparent black
    auto flevelOf = [](const std::string& png) { return (uint8_t(png[8 + 25 + 8 + 1]) >> 6) & 3; };
    std::string png = encodePng(sparse, PngCompression::Fast);
    ASSERT_EQ(png.substr(8 + 25 + 4, 4), "IDAT");
    EXPECT_EQ(flevelOf(png), 1);
    auto decoded = decodePng(png);
    ASSERT_TRUE(decoded) << decoded.error();
    EXPECT_EQ(decoded->pixels, sparse.pixels);
    EXPECT_EQ(flevelOf(encodePng(testImage(64, 64, 4, 3), PngCompression::Fast)), 0) << "any other frame: level 1";
}
