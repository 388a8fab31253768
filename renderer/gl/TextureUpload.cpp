#include "TextureUpload.h"

#include "ColorConversion.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace trompe::gl {

GLenum wrapOf(Wrap w) {
    switch (w) {
    case Wrap::Repeat:
        return GL_REPEAT;
    case Wrap::MirroredRepeat:
        return GL_MIRRORED_REPEAT;
    case Wrap::Clamp:
        return GL_CLAMP_TO_EDGE;
    case Wrap::ClampToBorder:
        return GL_CLAMP_TO_BORDER;
    }
    return GL_REPEAT;
}

Texture uploadTexture(const trompe::Texture& texture, const TextureTexels& texels, bool srgbOutput, bool minified, bool deep) {
    GLuint name = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &name);
    Texture tex(name);
    // Mipmaps only where the texture is minified somewhere; otherwise every lookup is a
    // magnification (λ ≤ 0), for which trilinear is the linear filter on level 0 anyway.
    bool mips = texture.filter == Filter::Trilinear && minified;
    GLsizei levels = mips ? GLsizei(std::floor(std::log2(std::max(texels.width, texels.height)))) + 1 : 1;
    // Filtering must be exact (SCENE-FORMAT.md, Conformance): llvmpipe filters RGBA8 in 8-bit fixed
    // point, rounding the filtered value to 8 bits before it is lit, so filtered 8-bit texels are
    // stored as RGBA16 (v·257, exact) and filtered in float; nearest lookups stay RGBA8. sRGB
    // texels are decoded to float by GL before filtering, so SRGB8_ALPHA8 is exact to 8 bits.
    // Procedural texels (float colours) are half floats, within 2⁻¹¹ of their value: a fraction
    // of an 8-bit level, but up to 32 of 16 bits' (format 1.2's bit_depth 16), which takes floats.
    // llvmpipe decodes sRGB8 texels by a polynomial good to an 8-bit level, not to 16 bits: a
    // 16-bit output decodes them here, in double, to floats.
    const bool decodeHere = deep && srgbOutput && texels.encoded();
    GLenum format = GL_SRGB8_ALPHA8;
    if (!texels.encoded() || decodeHere)
        format = deep ? GL_RGBA32F : GL_RGBA16F;
    else if (!srgbOutput)
        format = texture.filter == Filter::Nearest ? GL_RGBA8 : GL_RGBA16;
    glTextureStorage2D(name, levels, format, texels.width, texels.height);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // Row 0 is t = 0, as GL's first row.
    if (decodeHere) {
        const std::array<float, 256>& decoded = srgbLevelsDecoded();
        std::vector<float> linear(texels.rgba8.size());
        for (size_t i = 0; i < linear.size(); ++i) linear[i] = i % 4 == 3 ? float(texels.rgba8[i] / 255.0) : decoded[texels.rgba8[i]];
        glTextureSubImage2D(name, 0, 0, 0, texels.width, texels.height, GL_RGBA, GL_FLOAT, linear.data());
    } else if (texels.encoded()) {
        glTextureSubImage2D(name, 0, 0, 0, texels.width, texels.height, GL_RGBA, GL_UNSIGNED_BYTE, texels.rgba8.data());
    } else {
        glTextureSubImage2D(name, 0, 0, 0, texels.width, texels.height, GL_RGBA, GL_FLOAT, texels.rgba.data());
    }
    if (mips) glGenerateTextureMipmap(name); // 2×2 box levels, sizes floored
    glTextureParameteri(name, GL_TEXTURE_WRAP_S, GLint(wrapOf(texture.wrapS)));
    glTextureParameteri(name, GL_TEXTURE_WRAP_T, GLint(wrapOf(texture.wrapT)));
    const float border[4] = {float(texture.borderColor[0]), float(texture.borderColor[1]), float(texture.borderColor[2]), float(texture.borderColor[3])};
    glTextureParameterfv(name, GL_TEXTURE_BORDER_COLOR, border);
    GLint minFilter = texture.filter == Filter::Nearest ? GL_NEAREST : mips ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR;
    glTextureParameteri(name, GL_TEXTURE_MIN_FILTER, minFilter);
    glTextureParameteri(name, GL_TEXTURE_MAG_FILTER, texture.filter == Filter::Nearest ? GL_NEAREST : GL_LINEAR);
    if (texture.anisotropy > 1) glTextureParameterf(name, 0x84FE /* GL_TEXTURE_MAX_ANISOTROPY */, float(texture.anisotropy));
    return tex;
}

} // namespace trompe::gl
