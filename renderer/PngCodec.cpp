#include "PngCodec.h"

#include "assets/ImageDecode.h"

#include <libdeflate.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace trompe {

namespace {

void put32(std::string& out, uint32_t v) {
    const char b[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
    out.append(b, 4);
}

// One chunk: length, type, data, CRC-32 of type and data.
void chunk(std::string& out, const char type[4], const void* data, size_t size) {
    put32(out, uint32_t(size));
    size_t typeAt = out.size();
    out.append(type, 4);
    out.append(static_cast<const char*>(data), size);
    put32(out, uint32_t(libdeflate_crc32(0, out.data() + typeAt, size + 4)));
}

// PNG filter 4 (Paeth predictor).
inline uint8_t paeth(int a, int b, int c) {
    int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
    return uint8_t(pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
}

// Row `y` filtered by `type` into `out` (stride bytes), bpp bytes per pixel.
void filterRow(const uint8_t* row, const uint8_t* above, size_t stride, int bpp, int type, uint8_t* out) {
    for (size_t i = 0; i < stride; ++i) {
        int a = i >= size_t(bpp) ? row[i - bpp] : 0, b = above ? above[i] : 0, c = above && i >= size_t(bpp) ? above[i - bpp] : 0;
        int predicted = type == 1 ? a : type == 2 ? b : type == 3 ? (a + b) / 2 : type == 4 ? paeth(a, b, c) : 0;
        out[i] = uint8_t(row[i] - predicted);
    }
}

// The filtered scanlines: filter "none" for the fast settings (compression then costs least), or
// per row the filter whose bytes, read as signed, have the least sum of magnitudes (libpng's heuristic) for small.
std::vector<uint8_t> filtered(const Image& image, bool adaptive) {
    size_t stride = size_t(image.width) * image.pixelBytes();
    const int bpp = int(image.pixelBytes());
    std::vector<uint8_t> out((stride + 1) * image.height);
    std::vector<uint8_t> trial(stride);
    for (int y = 0; y < image.height; ++y) {
        const uint8_t* row = image.pixels.data() + y * stride;
        const uint8_t* above = y > 0 ? row - stride : nullptr;
        uint8_t* dst = out.data() + y * (stride + 1);
        if (!adaptive) {
            dst[0] = 0;
            std::memcpy(dst + 1, row, stride);
            continue;
        }
        uint64_t best = UINT64_MAX;
        for (int type = 0; type <= 4; ++type) {
            filterRow(row, above, stride, bpp, type, trial.data());
            uint64_t cost = 0;
            for (uint8_t v : trial) cost += v < 128 ? v : 256 - v;
            if (cost < best) {
                best = cost;
                dst[0] = uint8_t(type);
                std::memcpy(dst + 1, trial.data(), stride);
            }
        }
    }
    return out;
}

// Whether an eighth or more of `raw` lies in aligned 8-byte words of zeros (a transparent black
// background, say): libdeflate's level 1 takes 4–5× an opaque frame's time on such runs, its
// level 2 no longer than on any frame, and is smaller (bench/output-kinds).
bool mostlyZeroRuns(const std::vector<uint8_t>& raw) {
    size_t zeroWords = 0;
    for (size_t i = 0; i + 8 <= raw.size(); i += 8) {
        uint64_t word;
        std::memcpy(&word, raw.data() + i, 8);
        zeroWords += word == 0;
    }
    return zeroWords * 8 * 8 >= raw.size();
}

} // namespace

std::string encodePng(const Image& image, PngCompression compression) {
    // libdeflate compresses the whole image in one call; its levels 1, 6 and 12 for the three settings
    // (bench/stage-timings compares them with OpenImageIO's).
    int level = compression == PngCompression::Fast ? 1 : compression == PngCompression::Default ? 6 : 9;
    std::vector<uint8_t> raw = filtered(image, compression == PngCompression::Small);
    if (compression == PngCompression::Fast && mostlyZeroRuns(raw)) level = 2;
    std::unique_ptr<libdeflate_compressor, decltype(&libdeflate_free_compressor)> compressor(libdeflate_alloc_compressor(level), &libdeflate_free_compressor);
    if (!compressor) return {};
    std::string idat(libdeflate_zlib_compress_bound(compressor.get(), raw.size()), '\0');
    size_t size = libdeflate_zlib_compress(compressor.get(), raw.data(), raw.size(), idat.data(), idat.size());
    if (size == 0) return {};
    std::string out("\x89PNG\r\n\x1a\n", 8);
    out.reserve(8 + 25 + size + 12 + 12);
    uint8_t header[13] = {};
    for (int i = 0; i < 4; ++i) header[i] = uint8_t(uint32_t(image.width) >> (24 - 8 * i)), header[4 + i] = uint8_t(uint32_t(image.height) >> (24 - 8 * i));
    header[8] = uint8_t(image.bitDepth);                               // 8 or 16
    header[9] = image.channels == 4 ? 6 : image.channels == 3 ? 2 : 0; // RGBA, RGB or grey; compression, filter, interlace: 0
    chunk(out, "IHDR", header, sizeof header);
    chunk(out, "IDAT", idat.data(), size);
    chunk(out, "IEND", "", 0);
    return out;
}

Expected<Image> decodePng(std::string_view bytes, bool keepSixteenBits) {
    Expected<StoredImage> read = readPngFile(bytes);
    if (!read) return unexpected(read.error());
    StoredImage& stored = *read;
    Image image;
    image.width = stored.width;
    image.height = stored.height;
    image.channels = stored.channels;
    if (!stored.pixels8.empty()) {
        image.pixels = std::move(stored.pixels8);
    } else if (keepSixteenBits) {
        image.bitDepth = 16;
        image.pixels.resize(2 * stored.pixels16.size());
        for (size_t i = 0; i < stored.pixels16.size(); ++i)
            image.pixels[2 * i] = uint8_t(stored.pixels16[i] >> 8), image.pixels[2 * i + 1] = uint8_t(stored.pixels16[i]);
    } else {
        image.pixels.resize(stored.pixels16.size());
        for (size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = uint8_t((stored.pixels16[i] + 128) / 257);
    }
    return image;
}

} // namespace trompe
