#include "TextureImage.h"

#include "Base64.h"
#include "MeshImport.h"

#include "ImageDecode.h"

#include <cmath>
#include <cstring>

namespace trompe {

std::array<double, 4> TextureTexels::at(int x, int y) const {
    size_t i = (size_t(y) * width + x) * 4;
    if (encoded()) return {rgba8[i] / 255.0, rgba8[i + 1] / 255.0, rgba8[i + 2] / 255.0, rgba8[i + 3] / 255.0};
    return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

std::optional<DeclaredImage> declaredImage(const std::string& b) {
    auto u8 = [&](size_t i) { return i < b.size() ? uint32_t(uint8_t(b[i])) : 0u; };
    if (b.size() >= 24 && std::memcmp(b.data(), "\x89PNG\r\n\x1a\n", 8) == 0 && std::memcmp(b.data() + 12, "IHDR", 4) == 0) {
        return DeclaredImage{int((u8(16) << 24) | (u8(17) << 16) | (u8(18) << 8) | u8(19)), int((u8(20) << 24) | (u8(21) << 16) | (u8(22) << 8) | u8(23)),
                             true};
    }
    if (b.size() >= 4 && u8(0) == 0xFF && u8(1) == 0xD8 && u8(2) == 0xFF) {
        // Walk the markers to the first start-of-frame (SOF0..SOF15 but DHT, JPG, DAC).
        size_t i = 2;
        while (i + 9 < b.size()) {
            if (u8(i) != 0xFF) return std::nullopt;
            uint32_t marker = u8(i + 1);
            if (marker == 0xFF) {
                ++i;
                continue;
            }
            size_t length = (u8(i + 2) << 8) | u8(i + 3);
            if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
                return DeclaredImage{int((u8(i + 7) << 8) | u8(i + 8)), int((u8(i + 5) << 8) | u8(i + 6)), false};
            }
            if (length < 2) return std::nullopt;
            i += 2 + length;
        }
    }
    return std::nullopt;
}

namespace {

// PNG or JPEG bytes to RGBA8 after checking the magic bytes and declared size; only the reader
// the magic names is used.
Expected<Image> decodeRgba8(const std::string& bytes, int maxSide, size_t maxBytes, bool pngOnly, bool bottomFirst) {
    std::optional<DeclaredImage> declared = declaredImage(bytes);
    if (!declared || (pngOnly && !declared->png))
        return unexpected(pngOnly ? "the image is not a PNG (by its magic bytes and header)"
                                  : "the image is neither a PNG nor a JPEG (by its magic bytes and header)");
    const int width = declared->width, height = declared->height;
    if (width < 1 || height < 1 || width > maxSide || height > maxSide || size_t(width) * size_t(height) * 4 > maxBytes)
        return unexpected("the image declares " + std::to_string(width) + "×" + std::to_string(height) + " pixels; at most " + std::to_string(maxSide) +
                          " per side and " + std::to_string(maxBytes >> 20) + " MiB decoded are allowed");
    Expected<StoredImage> read = declared->png ? readPngFile(bytes) : readJpegFile(bytes);
    if (!read) return unexpected(read.error());
    const StoredImage& stored = *read;
    if (stored.width != width || stored.height != height)
        return unexpected("the image's header and contents disagree (" + std::to_string(stored.width) + "×" + std::to_string(stored.height) + ")");
    int channels = stored.channels;
    Image image;
    image.width = width, image.height = height, image.channels = 4;
    std::vector<uint8_t>& rgba8 = image.pixels;
    rgba8.resize(size_t(width) * height * 4);
    // To RGBA8, rows flipped when asked: grey replicated, alpha 255 when absent.
    auto expand = [&](const auto* pixels, auto to8) {
        for (int y = 0; y < height; ++y) {
            const auto* src = pixels + size_t(bottomFirst ? height - 1 - y : y) * width * channels;
            uint8_t* dst = rgba8.data() + size_t(y) * width * 4;
            for (int x = 0; x < width; ++x, src += channels, dst += 4) {
                uint8_t c[4] = {to8(src[0]), 0, 0, 255};
                if (channels >= 3)
                    c[1] = to8(src[1]), c[2] = to8(src[2]);
                else
                    c[1] = c[2] = c[0];
                if (channels == 4) c[3] = to8(src[3]);
                if (channels == 2) c[3] = to8(src[1]);
                std::memcpy(dst, c, 4);
            }
        }
    };
    if (!stored.pixels8.empty())
        expand(stored.pixels8.data(), [](uint8_t v) { return v; });
    else // 16-bit channels: round(v/257), as the format says.
        expand(stored.pixels16.data(), [](uint16_t v) { return uint8_t((v + 128) / 257); });
    return image;
}

Expected<TextureTexels> decodeImage(const ImageSource& source) {
    std::string decoded;
    if (source.bytes.empty()) {
        Expected<std::string> bytes = decodeDataUri(source.dataUri);
        if (!bytes) return unexpected("the image is not valid base64");
        decoded = std::move(bytes).value();
    }
    // The bottom row is t = 0.
    Expected<Image> image = decodeRgba8(source.bytes.empty() ? decoded : source.bytes, Limits::maxTextureSide, Limits::maxTextureBytes, false, true);
    if (!image) return unexpected(image.error());
    TextureTexels t;
    t.width = image->width, t.height = image->height;
    t.rgba8 = std::move(image->pixels);
    return t;
}

} // namespace

Expected<TextureTexels> decodeTexture(const Texture& texture) {
    if (auto* image = std::get_if<ImageSource>(&texture.source)) return decodeImage(*image);
    if (std::holds_alternative<EmbeddedSource>(texture.source))
        return unexpected("the mesh file's texture was not read (importMeshFiles resolves embedded sources)");
    TextureTexels t;
    if (auto* texels = std::get_if<TexelSource>(&texture.source)) {
        t.width = texels->width;
        t.height = texels->height;
        t.rgba8 = texels->rgba8;
        return t;
    }
    if (auto* checker = std::get_if<CheckerSource>(&texture.source)) {
        t.width = checker->width;
        t.height = checker->height;
        t.rgba.resize(size_t(t.width) * t.height * 4);
        for (int y = 0; y < t.height; ++y)
            for (int x = 0; x < t.width; ++x) {
                int k = (int64_t(x) * checker->cellsX / t.width + int64_t(y) * checker->cellsY / t.height) % 2;
                const Vec3& c = k ? checker->color1 : checker->color0;
                float* p = t.rgba.data() + (size_t(y) * t.width + x) * 4;
                p[0] = float(c[0]), p[1] = float(c[1]), p[2] = float(c[2]), p[3] = 1;
            }
        return t;
    }
    const auto& grid = std::get<UvGridSource>(texture.source);
    t.width = grid.width;
    t.height = grid.height;
    t.rgba.resize(size_t(t.width) * t.height * 4);
    int stepX = std::max(1, t.width / 8), stepY = std::max(1, t.height / 8);
    for (int y = 0; y < t.height; ++y)
        for (int x = 0; x < t.width; ++x) {
            float* p = t.rgba.data() + (size_t(y) * t.width + x) * 4;
            bool line = x % stepX == 0 || y % stepY == 0;
            int bandX = 8 * x / t.width, bandY = 8 * y / t.height; // eight bands a side
            p[0] = line ? 0 : float(bandX / 7.0);
            p[1] = line ? 0 : float(bandY / 7.0);
            p[2] = line ? 0 : 0.5f;
            p[3] = 1;
        }
    return t;
}

Expected<Image> decodeUntrustedPng(const std::string& dataUri, int maxSide, size_t maxPixels) {
    Expected<std::string> bytes = decodeDataUri(dataUri);
    if (!bytes) return unexpected("the PNG is not valid base64");
    return decodeRgba8(*bytes, maxSide, maxPixels * 4, true, false);
}

} // namespace trompe
