// readPngFile and readJpegFile (assets/ImageDecode.cpp) on PNGs built here byte by byte, so that
// each colour type's rule is pinned: values as stored, palettes expanded, tRNS as alpha, low bit
// depths scaled, 16 bits kept, a corrupt critical chunk refused.
#include "assets/ImageDecode.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <string>
#include <vector>

using namespace trompe;

namespace {

void put32(std::string& out, uint32_t v) {
    for (int s = 24; s >= 0; s -= 8) out += char((v >> s) & 0xff);
}

void chunk(std::string& png, const char* type, const std::string& data, bool breakCrc = false) {
    put32(png, uint32_t(data.size()));
    std::string body = std::string(type) + data;
    png += body;
    uint32_t crc = uint32_t(crc32(0, reinterpret_cast<const Bytef*>(body.data()), uInt(body.size())));
    put32(png, breakCrc ? crc ^ 1 : crc);
}

// A PNG of `rows` (each already packed, without its filter byte), filter none.
std::string png(int width, int height, int bitDepth, int colorType, const std::vector<std::string>& rows, const std::string& plte = "",
                const std::string& trns = "", bool breakIdat = false) {
    std::string out = "\x89PNG\r\n\x1a\n", ihdr;
    put32(ihdr, uint32_t(width)), put32(ihdr, uint32_t(height));
    ihdr += char(bitDepth), ihdr += char(colorType), ihdr += std::string(3, '\0');
    chunk(out, "IHDR", ihdr);
    if (!plte.empty()) chunk(out, "PLTE", plte);
    if (!trns.empty()) chunk(out, "tRNS", trns);
    std::string raw;
    for (const std::string& row : rows) raw += '\0' + row;
    uLongf size = compressBound(uLong(raw.size()));
    std::string z(size, '\0');
    compress(reinterpret_cast<Bytef*>(z.data()), &size, reinterpret_cast<const Bytef*>(raw.data()), uLong(raw.size()));
    z.resize(size);
    chunk(out, "IDAT", z, breakIdat);
    chunk(out, "IEND", "");
    return out;
}

std::string bytes(std::initializer_list<int> values) {
    std::string s;
    for (int v : values) s += char(v);
    return s;
}

} // namespace

TEST(ImageDecodeTest, GreyBelowEightBitsIsScaledAndGreyAlphaKeepsTwoChannels) {
    Expected<StoredImage> one = readPngFile(png(8, 1, 1, 0, {bytes({0b10110000})}));
    ASSERT_TRUE(one) << one.error();
    EXPECT_EQ(one->channels, 1);
    EXPECT_EQ(one->pixels8, (std::vector<uint8_t>{255, 0, 255, 255, 0, 0, 0, 0}));
    Expected<StoredImage> ga = readPngFile(png(2, 1, 8, 4, {bytes({10, 20, 30, 40})}));
    ASSERT_TRUE(ga) << ga.error();
    EXPECT_EQ(ga->channels, 2);
    EXPECT_EQ(ga->pixels8, (std::vector<uint8_t>{10, 20, 30, 40}));
}

TEST(ImageDecodeTest, APaletteIsExpandedAndItsTrnsBecomesAlpha) {
    const std::string plte = bytes({255, 0, 0, 0, 0, 255});
    Expected<StoredImage> opaque = readPngFile(png(2, 2, 8, 3, {bytes({0, 1}), bytes({1, 0})}, plte));
    ASSERT_TRUE(opaque) << opaque.error();
    EXPECT_EQ(opaque->channels, 3);
    EXPECT_EQ(opaque->pixels8, (std::vector<uint8_t>{255, 0, 0, 0, 0, 255, 0, 0, 255, 255, 0, 0})) << "row 0 is the top";
    Expected<StoredImage> keyed = readPngFile(png(2, 1, 8, 3, {bytes({0, 1})}, plte, bytes({0})));
    ASSERT_TRUE(keyed) << keyed.error();
    EXPECT_EQ(keyed->channels, 4);
    EXPECT_EQ(keyed->pixels8, (std::vector<uint8_t>{255, 0, 0, 0, 0, 0, 255, 255})) << "index 0 transparent, index 1 opaque (no tRNS entry)";
    // An RGB colour key: the pixel of that colour is transparent, the others opaque.
    Expected<StoredImage> rgbKey = readPngFile(png(2, 1, 8, 2, {bytes({1, 2, 3, 4, 5, 6})}, "", bytes({0, 1, 0, 2, 0, 3})));
    ASSERT_TRUE(rgbKey) << rgbKey.error();
    EXPECT_EQ(rgbKey->channels, 4);
    EXPECT_EQ(rgbKey->pixels8, (std::vector<uint8_t>{1, 2, 3, 0, 4, 5, 6, 255}));
}

TEST(ImageDecodeTest, SixteenBitsAreKeptAsStored) {
    Expected<StoredImage> rgb = readPngFile(png(1, 1, 16, 2, {bytes({0x12, 0x34, 0xff, 0xff, 0x00, 0x01})}));
    ASSERT_TRUE(rgb) << rgb.error();
    EXPECT_EQ(rgb->channels, 3);
    EXPECT_TRUE(rgb->pixels8.empty());
    EXPECT_EQ(rgb->pixels16, (std::vector<uint16_t>{0x1234, 0xffff, 0x0001}));
}

TEST(ImageDecodeTest, CorruptOrForeignBytesAreRefusedWithAReason) {
    Expected<StoredImage> crc = readPngFile(png(1, 1, 8, 0, {bytes({7})}, "", "", true));
    ASSERT_FALSE(crc);
    EXPECT_NE(crc.error().find("could not be decoded"), std::string::npos) << crc.error();
    std::string truncated = png(4, 4, 8, 6, {std::string(16, 'a'), std::string(16, 'b'), std::string(16, 'c'), std::string(16, 'd')});
    truncated.resize(truncated.size() - 30);
    EXPECT_FALSE(readPngFile(truncated));
    EXPECT_FALSE(readPngFile("not a png at all"));
    Expected<StoredImage> jpeg = readJpegFile("\xff\xd8\xff\xe0 truncated");
    ASSERT_FALSE(jpeg);
    EXPECT_NE(jpeg.error().find("could not be decoded"), std::string::npos) << jpeg.error();
}
