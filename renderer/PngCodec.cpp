#include "PngCodec.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <vector>

namespace trompe {

namespace OIIO = OIIO_NAMESPACE;

std::string encodePng(const Image& image, PngCompression compression) {
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput proxy(bytes);
    auto out = OIIO::ImageOutput::create("out.png", &proxy);
    if (!out) return {};
    OIIO::ImageSpec spec(image.width, image.height, image.channels, OIIO::TypeDesc::UINT8);
    // Our alpha is straight (unassociated) already: without this OIIO would divide it out again.
    spec.attribute("oiio:UnassociatedAlpha", 1);
    // Filter "none" (8) with a low zlib level is ~4x faster than OIIO's defaults at 512²
    // (bench/png_settings); "small" spends the time for the smallest file.
    switch (compression) {
    case PngCompression::Fast:
        spec.attribute("png:filter", 8);
        spec.attribute("png:compressionLevel", 1);
        break;
    case PngCompression::Default:
        spec.attribute("png:filter", 8);
        spec.attribute("png:compressionLevel", 6);
        break;
    case PngCompression::Small:
        spec.attribute("png:compressionLevel", 9);
        break;
    }
    if (!out->open("out.png", spec)) return {};
    if (!out->write_image(OIIO::TypeDesc::UINT8, image.pixels.data())) return {};
    out->close();
    return std::string(bytes.begin(), bytes.end());
}

std::optional<Image> decodePng(std::string_view bytes, std::string* error) {
    OIIO::Filesystem::IOMemReader proxy(const_cast<char*>(bytes.data()), bytes.size());
    OIIO::ImageSpec config;
    void* proxyPointer = &proxy; // a PTR attribute holds the pointer's value
    config.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &proxyPointer);
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open("in.png", &config);
    if (!in) {
        if (error) *error = OIIO::geterror();
        return std::nullopt;
    }
    const OIIO::ImageSpec& spec = in->spec();
    Image image;
    image.width = spec.width;
    image.height = spec.height;
    image.channels = spec.nchannels;
    image.pixels.resize(size_t(spec.width) * spec.height * spec.nchannels);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, image.pixels.data())) {
        if (error) *error = in->geterror();
        return std::nullopt;
    }
    return image;
}

} // namespace trompe
