#include "PngCodec.h"

#include "assets/ImageDecode.h"

#include <isa-l/igzip_lib.h>
#include <libdeflate.h>

#include <algorithm>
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

// Filter 2 (up) of a row: 16 bytes at a time (GCC's vectors, any target), the tail byte by byte.
void subtractRow(uint8_t* __restrict out, const uint8_t* __restrict row, const uint8_t* __restrict above, size_t n) {
    using Lanes = uint8_t __attribute__((vector_size(16)));
    size_t i = 0;
    for (; i + 16 <= n; i += 16) {
        Lanes r, a;
        std::memcpy(&r, row + i, 16);
        std::memcpy(&a, above + i, 16);
        r -= a;
        std::memcpy(out + i, &r, 16);
    }
    for (; i < n; ++i) out[i] = uint8_t(row[i] - above[i]);
}

// An uninitialised byte buffer: the filtered scanlines and the compressed stream are written
// whole before they are read, so zeroing them first (a vector's resize) only costs time.
struct Bytes {
    std::unique_ptr<uint8_t[]> data;
    size_t size = 0;
    explicit Bytes(size_t n) : data(new uint8_t[n]), size(n) {}
};

// The filtered scanlines, by setting: for fast, filter 2 (up) on every row after the first (igzip's
// matcher then finds a smooth surface's repeats: S1's RGB frame 32 KB against filter none's 38 KB,
// in the time a copy takes); for default, filter none; for small, per row the filter whose bytes, read as
// signed, have the least sum of magnitudes (libpng's heuristic).
Bytes filtered(const Image& image, PngCompression compression) {
    size_t stride = size_t(image.width) * image.pixelBytes();
    const int bpp = int(image.pixelBytes());
    Bytes out((stride + 1) * image.height);
    std::vector<uint8_t> trial(compression == PngCompression::Small ? stride : 0);
    for (int y = 0; y < image.height; ++y) {
        const uint8_t* row = image.pixels.data() + y * stride;
        const uint8_t* above = y > 0 ? row - stride : nullptr;
        uint8_t* dst = out.data.get() + y * (stride + 1);
        if (compression == PngCompression::Fast && above) {
            dst[0] = 2;
            subtractRow(dst + 1, row, above, stride);
        } else if (compression != PngCompression::Small) {
            dst[0] = 0;
            std::memcpy(dst + 1, row, stride);
        } else {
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
    }
    return out;
}

// `raw` as a zlib stream into `out`, by ISA-L's igzip at its level 1 in one call: S1 in about a
// sixth of libdeflate's time at its levels 1 and 2, and as fast on long zero runs (a transparent
// black background) as on any frame (bench/stage-timings). 0 if igzip cannot.
size_t igzipZlib(const Bytes& raw, Bytes& out) {
    if (raw.size > UINT32_MAX / 2) return 0;
    std::unique_ptr<uint8_t[]> levelBuffer(new uint8_t[ISAL_DEF_LVL1_DEFAULT]);
    isal_zstream stream;
    isal_deflate_stateless_init(&stream);
    stream.level = 1;
    stream.level_buf = levelBuffer.get();
    stream.level_buf_size = ISAL_DEF_LVL1_DEFAULT;
    stream.gzip_flag = IGZIP_ZLIB;
    stream.next_in = raw.data.get();
    stream.avail_in = uint32_t(raw.size);
    stream.next_out = out.data.get();
    stream.avail_out = uint32_t(std::min<size_t>(out.size, UINT32_MAX));
    stream.flush = NO_FLUSH;
    stream.end_of_stream = 1;
    if (isal_deflate_stateless(&stream) != COMP_OK || stream.avail_in != 0) return 0;
    return stream.total_out;
}

} // namespace

std::string encodePng(const Image& image, PngCompression compression) {
    // fast: igzip; default and small: libdeflate's levels 6 and 9 (and its level 1 should igzip
    // fail), each compressing the whole image in one call (bench/stage-timings compares them with
    // OpenImageIO's).
    Bytes raw = filtered(image, compression);
    // Stored blocks at worst: 5 bytes each 65,535, the zlib header and trailer; libdeflate's bound
    // where it writes.
    Bytes idat(raw.size + raw.size / 8192 + 1024);
    size_t size = compression == PngCompression::Fast ? igzipZlib(raw, idat) : 0;
    if (size == 0) {
        int level = compression == PngCompression::Small ? 9 : compression == PngCompression::Default ? 6 : 1;
        std::unique_ptr<libdeflate_compressor, decltype(&libdeflate_free_compressor)> compressor(libdeflate_alloc_compressor(level),
                                                                                                 &libdeflate_free_compressor);
        if (!compressor) return {};
        if (size_t bound = libdeflate_zlib_compress_bound(compressor.get(), raw.size); bound > idat.size) idat = Bytes(bound);
        size = libdeflate_zlib_compress(compressor.get(), raw.data.get(), raw.size, idat.data.get(), idat.size);
        if (size == 0) return {};
    }
    std::string out("\x89PNG\r\n\x1a\n", 8);
    out.reserve(8 + 25 + size + 12 + 12);
    uint8_t header[13] = {};
    for (int i = 0; i < 4; ++i) header[i] = uint8_t(uint32_t(image.width) >> (24 - 8 * i)), header[4 + i] = uint8_t(uint32_t(image.height) >> (24 - 8 * i));
    header[8] = uint8_t(image.bitDepth);                               // 8 or 16
    header[9] = image.channels == 4 ? 6 : image.channels == 3 ? 2 : 0; // RGBA, RGB or grey; compression, filter, interlace: 0
    chunk(out, "IHDR", header, sizeof header);
    chunk(out, "IDAT", idat.data.get(), size);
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
