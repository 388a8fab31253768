#include "ImageDecode.h"

#include <spng.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <jpeglib.h>
#include <memory>
#include <string>

namespace trompe {

namespace {

// The channels a PNG stores, as OpenImageIO's reader (libpng) gave them: colour type 0 grey, 2
// RGB, 3 palette (RGB), 4 grey + alpha, 6 RGBA, and one more for a tRNS chunk's alpha.
int pngChannels(const spng_ihdr& ihdr, bool trns) {
    switch (ihdr.color_type) {
    case SPNG_COLOR_TYPE_GRAYSCALE:
        return trns ? 2 : 1;
    case SPNG_COLOR_TYPE_TRUECOLOR:
    case SPNG_COLOR_TYPE_INDEXED:
        return trns ? 4 : 3;
    case SPNG_COLOR_TYPE_GRAYSCALE_ALPHA:
        return 2;
    default:
        return 4;
    }
}

// The stored channels out of an RGBA row of n pixels, in place (grey is R, its alpha A).
template <class T> void keepChannels(std::vector<T>& rgba, size_t pixels, int channels) {
    if (channels == 4) return;
    static const int pick[5][4] = {{}, {0}, {0, 3}, {0, 1, 2}, {}};
    for (size_t i = 0; i < pixels; ++i)
        for (int c = 0; c < channels; ++c) rgba[i * size_t(channels) + size_t(c)] = rgba[i * 4 + size_t(pick[channels][c])];
    rgba.resize(pixels * size_t(channels));
}

struct JpegError {
    jpeg_error_mgr manager;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX];
};

[[noreturn]] void onJpegError(j_common_ptr info) {
    auto* error = reinterpret_cast<JpegError*>(info->err);
    (*info->err->format_message)(info, error->message);
    std::longjmp(error->jump, 1);
}

void onJpegMessage(j_common_ptr, int) {} // warnings: a corrupt but decodable file is decoded, as libjpeg does

} // namespace

Expected<StoredImage> readPngFile(std::string_view bytes) {
    std::unique_ptr<spng_ctx, decltype(&spng_ctx_free)> ctx(spng_ctx_new(0), &spng_ctx_free);
    if (!ctx) return unexpected("the PNG reader could not start");
    // Ancillary chunks with a bad CRC are dropped, as libpng does; critical ones are an error.
    spng_set_crc_action(ctx.get(), SPNG_CRC_ERROR, SPNG_CRC_DISCARD);
    spng_set_chunk_limits(ctx.get(), size_t(64) << 20, size_t(64) << 20); // text and other chunks: bounded
    auto fail = [](const char* what, int rc) { return unexpected(std::string("the image could not be decoded: ") + what + ": " + spng_strerror(rc)); };
    if (int rc = spng_set_png_buffer(ctx.get(), bytes.data(), bytes.size())) return fail("the PNG stream", rc);
    spng_ihdr ihdr{};
    if (int rc = spng_get_ihdr(ctx.get(), &ihdr)) return fail("its header", rc);
    spng_trns trns{};
    const bool hasTrns = spng_get_trns(ctx.get(), &trns) == 0;
    const bool sixteen = ihdr.bit_depth == 16;
    const int format = sixteen ? SPNG_FMT_RGBA16 : SPNG_FMT_RGBA8;
    size_t size = 0;
    if (int rc = spng_decoded_image_size(ctx.get(), format, &size)) return fail("its size", rc);
    StoredImage out;
    out.width = int(ihdr.width), out.height = int(ihdr.height);
    out.channels = pngChannels(ihdr, hasTrns);
    const size_t pixels = size_t(ihdr.width) * ihdr.height;
    if (sixteen) {
        out.pixels16.resize(size / 2);
        if (int rc = spng_decode_image(ctx.get(), out.pixels16.data(), size, format, SPNG_DECODE_TRNS)) return fail("its pixels", rc);
        keepChannels(out.pixels16, pixels, out.channels);
    } else {
        out.pixels8.resize(size);
        if (int rc = spng_decode_image(ctx.get(), out.pixels8.data(), size, format, SPNG_DECODE_TRNS)) return fail("its pixels", rc);
        keepChannels(out.pixels8, pixels, out.channels);
    }
    // The rest of the file to IEND: the image data's CRC and the chunks after it.
    if (int rc = spng_decode_chunks(ctx.get())) return fail("the chunks after its pixels", rc);
    return out;
}

Expected<StoredImage> readJpegFile(std::string_view bytes) {
    // libjpeg reports errors by longjmp: nothing with a destructor lives in this frame between
    // setjmp and the end but what is on the heap behind `out`, whose pointer does not change.
    auto out = std::make_unique<StoredImage>();
    jpeg_decompress_struct info{};
    JpegError error{};
    info.err = jpeg_std_error(&error.manager);
    error.manager.error_exit = onJpegError;
    error.manager.emit_message = onJpegMessage;
    if (setjmp(error.jump)) { // NOLINT(cert-err52-cpp): libjpeg's error protocol
        jpeg_destroy_decompress(&info);
        return unexpected(std::string("the image could not be decoded: ") + error.message);
    }
    jpeg_create_decompress(&info);
    jpeg_mem_src(&info, reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<unsigned long>(bytes.size()));
    jpeg_read_header(&info, TRUE);
    const bool cmyk = info.jpeg_color_space == JCS_CMYK || info.jpeg_color_space == JCS_YCCK;
    info.out_color_space = cmyk ? JCS_CMYK : info.num_components == 1 ? JCS_GRAYSCALE : JCS_RGB;
    jpeg_start_decompress(&info);
    const int components = info.output_components;
    out->width = int(info.output_width), out->height = int(info.output_height);
    out->channels = cmyk ? 3 : components;
    const size_t row = size_t(info.output_width) * size_t(components);
    std::vector<uint8_t>& pixels = out->pixels8;
    pixels.resize(row * info.output_height);
    while (info.output_scanline < info.output_height) {
        JSAMPROW line = pixels.data() + size_t(info.output_scanline) * row;
        jpeg_read_scanlines(&info, &line, 1);
    }
    if (cmyk) {
        // Adobe's files store CMYK inverted (the usual case); others as ink amounts.
        const bool inverted = info.saw_Adobe_marker;
        size_t n = size_t(info.output_width) * info.output_height;
        for (size_t i = 0; i < n; ++i) {
            const uint8_t* p = pixels.data() + 4 * i;
            int k = inverted ? p[3] : 255 - p[3];
            uint8_t rgb[3];
            for (int c = 0; c < 3; ++c) rgb[c] = uint8_t(((inverted ? p[c] : 255 - p[c]) * k + 127) / 255);
            std::copy(rgb, rgb + 3, pixels.data() + 3 * i);
        }
        pixels.resize(3 * n);
    }
    jpeg_finish_decompress(&info);
    jpeg_destroy_decompress(&info);
    return std::move(*out);
}

} // namespace trompe
