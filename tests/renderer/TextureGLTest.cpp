// Texture mapping against the CPU reference: orientation, wrap modes, mapping functions, combine modes.
#include "assets/PngCodec.h"
#include "assets/TextureImage.h"
#include "protocol/SceneParser.h"
#include "renderer/GlRenderer.h"

#include "reference/ReferenceRenderer.h"
#include "support/GLFixture.h"
#include "support/Glb.h"
#include "support/SceneSupport.h"
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <memory>

using namespace trompe;
using trompe::testing::base64;
using trompe::testing::sceneFrom;

namespace {

struct Mismatch {
    size_t pixels = 0, over = 0;
};

// Covered pixels (by the reference) whose 3×3 neighbourhood is one object, and how many of them
// differ by more than `levels` in some channel.
Mismatch mismatch(const Image& gl, const reference::Result& ref, int levels, const std::function<bool(int, int)>& also = nullptr) {
    Mismatch m;
    for (int y = 1; y < gl.height - 1; ++y)
        for (int x = 1; x < gl.width - 1; ++x) {
            bool inside = true;
            for (int dy = -1; dy <= 1 && inside; ++dy)
                for (int dx = -1; dx <= 1 && inside; ++dx) inside = ref.object[size_t(y + dy) * gl.width + x + dx] == ref.object[size_t(y) * gl.width + x];
            if (!inside || ref.object[size_t(y) * gl.width + x] < 0 || (also && !also(x, y))) continue;
            ++m.pixels;
            int worst = 0;
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(gl.at(x, y)[c]) - int(ref.image.at(x, y)[c])));
            m.over += worst > levels;
        }
    return m;
}

} // namespace

class TextureGLTest : public trompe::testing::GLFixture {};

TEST_F(TextureGLTest, OrientationIsPinnedForTexelsAndImages) {
    // A plane seen from above with v up the screen: t = 0 at the bottom. Texels row 0 (red, green)
    // is t = 0; an image's bottom row is t = 0.
    Image png;
    png.width = 2, png.height = 2, png.channels = 4;
    png.pixels = {0,   0, 255, 255, 255, 255, 255, 255,  // top row: blue, white
                  255, 0, 0,   255, 0,   255, 0,   255}; // bottom row: red, green
    std::string uri = "data:image/png;base64," + base64(encodePng(png, PngCompression::Fast));
    for (std::string source : {std::string(R"({"texels": {"width": 2, "height": 2, "rgba8": [255,0,0,255, 0,255,0,255, 0,0,255,255, 255,255,255,255]}})"),
                               R"({"image": ")" + uri + R"("})"}) {
        Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 64, "height": 64}, "shading": "unlit",
            "camera": {"type": "orthographic", "eye": [0, 5, 0], "up": [0, 0, -1], "height": 2},
            "textures": {"t": {"source": )" +
                                source + R"(, "filter": "nearest"}}, "materials": {"m": {"diffuse": [1, 1, 1], "texture": "t"}},
            "meshes": {"p": {"primitive": "plane"}}, "objects": [{"mesh": "p", "material": "m"}]})");
        Image gl = render(scene);
        auto rgb = [&](int x, int y) { return std::array<int, 3>{gl.at(x, y)[0], gl.at(x, y)[1], gl.at(x, y)[2]}; };
        EXPECT_EQ(rgb(8, 56), (std::array<int, 3>{255, 0, 0})) << "bottom left: texel (0, 0)";
        EXPECT_EQ(rgb(56, 56), (std::array<int, 3>{0, 255, 0})) << "bottom right: texel (1, 0)";
        EXPECT_EQ(rgb(8, 8), (std::array<int, 3>{0, 0, 255})) << "top left: texel (0, 1)";
        EXPECT_EQ(rgb(56, 8), (std::array<int, 3>{255, 255, 255})) << "top right";
    }
}

TEST_F(TextureGLTest, WrapModesAreTexelExactWithNearest) {
    for (std::string wrap : {"repeat", "mirrored_repeat", "clamp", "clamp_to_border"}) {
        Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 160, "height": 160}, "shading": "unlit",
            "camera": {"type": "orthographic", "eye": [0, 5, 0], "up": [0, 0, -1], "height": 2.2},
            "textures": {"t": {"source": {"uv_grid": {"size": [16, 16]}}, "filter": "nearest", "wrap": ")" +
                                wrap + R"(", "border_color": [1, 0, 1, 1]}},
            "materials": {"m": {"diffuse": [1, 1, 1], "texture": "t"}}, "meshes": {"p": {"primitive": "plane"}},
            "objects": [{"mesh": "p", "material": "m", "uv_mapping": {"type": "given", "scale": [2.5, 2.5], "offset": [-0.7, -0.45]}}]})");
        Image gl = render(scene);
        reference::Result ref = reference::render(scene);
        Mismatch m = mismatch(gl, ref, 1);
        std::printf("wrap %-16s: %zu of %zu pixels differ\n", wrap.c_str(), m.over, m.pixels);
        EXPECT_GT(m.pixels, 15000u);
        // Only pixel centres on a texel boundary may round the other way: measured 0 of 20,736 for
        // every mode.
        EXPECT_LE(m.over, 4u) << wrap;
    }
}

TEST_F(TextureGLTest, SphericalCheckerSphereMatchesTheReferenceSeamAndPolesIncluded) {
    // The issue's bar: ≤ 1 % of interior pixels off by more than 8/255, the seam and pole regions
    // no worse than the rest. The sphere is turned so that its seam (−z) and a pole face the eye.
    Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 256, "height": 256}, "camera": {"eye": [0, 2.5, -4]},
        "textures": {"c": {"source": {"checker": {"size": [256, 128], "cells": [16, 8]}}, "filter": "nearest"}},
        "materials": {"m": {"diffuse": [1, 1, 1], "texture": "c"}}, "meshes": {"b": {"primitive": "sphere"}},
        "objects": [{"mesh": "b", "material": "m", "uv_mapping": {"type": "spherical"}}]})");
    Image gl = render(scene);
    reference::Result ref = reference::render(scene);
    Mismatch all = mismatch(gl, ref, 8);
    // Where each pixel's ray meets the unit sphere (camera: eye (0, 2.5, −4) looking at the origin,
    // fov 45°): the seam is the −z meridian (|x| small, z < 0), the pole the cap around +y.
    glm::dvec3 eye(0, 2.5, -4), forward = glm::normalize(-eye), right = glm::normalize(glm::cross(forward, glm::dvec3(0, 1, 0))),
                                up = glm::cross(right, forward);
    double t = std::tan(22.5 * M_PI / 180);
    auto hitAt = [&](int x, int y) {
        glm::dvec3 d = glm::normalize(forward + right * (((2.0 * x + 1) / 256 - 1) * t) + up * ((1 - (2.0 * y + 1) / 256) * t));
        double b = glm::dot(eye, d), c = glm::dot(eye, eye) - 1, disc = b * b - c;
        return disc < 0 ? glm::dvec3(9) : eye + (-b - std::sqrt(disc)) * d;
    };
    Mismatch seam = mismatch(gl, ref, 8, [&](int x, int y) {
        glm::dvec3 p = hitAt(x, y);
        return std::fabs(p.x) < 0.15 && p.z < 0;
    });
    Mismatch pole = mismatch(gl, ref, 8, [&](int x, int y) { return hitAt(x, y).y > 0.85 && hitAt(x, y).y < 2; });
    std::printf("spherical checker: %zu of %zu interior pixels off by > 8/255; seam %zu of %zu; pole %zu of %zu\n", all.over, all.pixels, seam.over,
                seam.pixels, pole.over, pole.pixels);
    // Measured 4 of 13,564 interior pixels (cell edges), 0 of 3,036 at the seam, 0 of 1,752 at the pole.
    EXPECT_LE(all.over, 16u);
    EXPECT_GT(all.pixels, 12000u);
    EXPECT_GT(seam.pixels, 2700u);
    EXPECT_GT(pole.pixels, 1500u);
    EXPECT_LE(seam.over, 4u) << "the seam is no worse than the rest";
    EXPECT_LE(pole.over, 4u) << "the poles are no worse than the rest";
}

TEST_F(TextureGLTest, EveryMappingAndCombineModeMatchesTheReference) {
    for (std::string mapping : {"planar", "cylindrical", "spherical", "box"})
        for (std::string combine : {"modulate", "replace", "blend", "decal"}) {
            Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 200, "height": 200}, "camera": {"eye": [3, 2.5, 4.5], "target": [0, 0.4, 0]},
                "separate_specular": )" +
                                    std::string(combine == "blend" ? "false" : "true") + R"(,
                "textures": {"g": {"source": {"texels": {"width": 2, "height": 2, "rgba8": [255,40,40,255, 40,255,40,128, 40,40,255,0, 250,250,60,200]}},
                             "filter": "nearest", "wrap": "repeat"}},
                "materials": {"m": {"diffuse": [0.8, 0.7, 0.6], "specular": [0.4, 0.4, 0.4], "texture": "g", "combine": ")" +
                                    combine + R"(", "blend_color": [0.2, 0.3, 1]}},
                "meshes": {"h": {"primitive": "house"}},
                "objects": [{"mesh": "h", "material": "m", "uv_mapping": {"type": ")" +
                                    mapping + R"(", "scale": [3, 3], "offset": [0.1, 0.1]}}]})");
            Image gl = render(scene);
            reference::Result ref = reference::render(scene);
            Mismatch m = mismatch(gl, ref, 1);
            EXPECT_GT(m.pixels, 8000u);
            EXPECT_LT(double(m.over), 0.01 * m.pixels) << mapping << " " << combine << ": " << m.over << " of " << m.pixels;
        }
}

TEST(TextureImageTest, AnImageDeclaringAHugeSizeIsRefusedBeforeDecoding) {
    // 1 KB that claims to be a 65535² PNG: refused from its header, nothing allocated.
    std::string png("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\xff\xff\0\0\xff\xff\x08\x06\0\0\0", 29);
    png.resize(1024, '\0');
    Texture t;
    t.source = ImageSource{"data:image/png;base64," + base64(png)};
    auto decoded = decodeTexture(t);
    ASSERT_FALSE(decoded);
    EXPECT_NE(decoded.error().find("65535"), std::string::npos);
    t.source = ImageSource{"data:image/png;base64," + base64("GIF89a not a png")};
    EXPECT_FALSE(decodeTexture(t)) << "only PNG and JPEG, by magic bytes";
}

TEST_F(TextureGLTest, TheSeamColumnLooksLikeAnyOtherWithMipmaps) {
    // Trilinear filtering chooses its mip level from derivatives; u jumps from 1 to 0 at the seam,
    // so naive derivatives pick the smallest mip there (a blurred strip). Turning the sphere by 45°
    // (8 of 64 slices, 2 of 16 checker cells) leaves the image the same except where the seam is:
    // seam-free derivatives must make the two renders agree everywhere.
    auto scene = [&](double angle) {
        return sceneFrom(R"({"version": 1, "output": {"width": 200, "height": 200}, "camera": {"eye": [0, 0.8, -4]},
            "textures": {"c": {"source": {"checker": {"size": [512, 256], "cells": [16, 8]}}, "filter": "trilinear", "anisotropy": 1}},
            "materials": {"m": {"diffuse": [1, 1, 1], "texture": "c"}}, "meshes": {"b": {"primitive": "sphere"}},
            "objects": [{"mesh": "b", "material": "m", "uv_mapping": {"type": "spherical"}, "transform": {"rotate": {"axis": [0, 1, 0], "angle": )" +
                         std::to_string(angle) + R"(}}}]})");
    };
    Image seamInView = render(scene(0)), seamAway = render(scene(45));
    int worst = 0;
    size_t over = 0;
    for (size_t i = 0; i < seamInView.pixels.size(); ++i) {
        int d = std::abs(int(seamInView.pixels[i]) - int(seamAway.pixels[i]));
        worst = std::max(worst, d);
        over += d > 2;
    }
    std::printf("seam in view vs turned away: max %d levels, %zu channel values differ by > 2\n", worst, over);
    EXPECT_LT(over, 30u);
}

TEST(TextureImageTest, JpegAnd16BitPngDecodeToTheStoredValues) {
    namespace OIIO = OIIO_NAMESPACE;
    auto encode = [](const char* name, OIIO::TypeDesc type, const void* pixels, int channels, int w) {
        std::vector<unsigned char> bytes;
        OIIO::Filesystem::IOVecOutput proxy(bytes);
        auto out = OIIO::ImageOutput::create(name, &proxy);
        OIIO::ImageSpec spec(w, 1, channels, type);
        spec.attribute("oiio:UnassociatedAlpha", 1);
        if (std::string(name).find("jpg") != std::string::npos) spec.attribute("Compression", "jpeg:100");
        out->open(name, spec);
        out->write_image(type, pixels);
        out->close();
        return std::string(bytes.begin(), bytes.end());
    };
    const uint16_t sixteen[8] = {65535, 0, 32896, 65535, 257, 514, 771, 32767}; // 2×1 RGBA16
    Texture t;
    t.source = ImageSource{"data:image/png;base64," + base64(encode("x.png", OIIO::TypeDesc::UINT16, sixteen, 4, 2))};
    auto png = decodeTexture(t);
    ASSERT_TRUE(png) << png.error();
    const TextureTexels& p = *png;
    EXPECT_EQ(p.rgba8[0], 255);
    EXPECT_EQ(p.rgba8[2], 128) << "round(32896/257)";
    EXPECT_EQ(p.rgba8[4], 1);
    EXPECT_EQ(p.rgba8[7], 127) << "round(32767/257)";
    uint8_t rgb[48];
    for (int i = 0; i < 16; ++i) rgb[3 * i] = 200, rgb[3 * i + 1] = 30, rgb[3 * i + 2] = 30;
    t.source = ImageSource{"data:image/jpeg;base64," + base64(encode("x.jpg", OIIO::TypeDesc::UINT8, rgb, 3, 16))};
    auto jpg = decodeTexture(t);
    ASSERT_TRUE(jpg) << jpg.error();
    const TextureTexels& j = *jpg;
    EXPECT_EQ(j.width, 16);
    EXPECT_EQ(j.rgba8[3], 255) << "opaque";
    EXPECT_GT(j.rgba8[0], j.rgba8[2]) << "lossy, but red stays red";
}

TEST_F(TextureGLTest, TexturedGouraudFlatAndToonAndEveryCentreMatchTheReference) {
    for (std::string mode : {"gouraud", "flat", "toon"})
        for (std::string centre : {R"("bbox")", R"("centroid")", R"([0.2, 0.3, 0])"}) {
            Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 200, "height": 200}, "shading": ")" + mode + R"(",
                "camera": {"eye": [3, 2.5, 4.5], "target": [0, 0.4, 0]},
                "textures": {"g": {"source": {"checker": {"size": [64, 64], "cells": [4, 4], "colors": [[1, 1, 1], [0.2, 0.4, 0.9]]}}, "filter": "nearest"}},
                "materials": {"m": {"diffuse": [0.8, 0.7, 0.6], "specular": [0.4, 0.4, 0.4], "texture": "g", "toon": {"outline_width": 0}}},
                "meshes": {"h": {"primitive": "house"}},
                "objects": [{"mesh": "h", "material": "m", "uv_mapping": {"type": "spherical", "center": )" +
                                    centre + R"(, "offset": [0.01, 0.01]}}]})");
            Image gl = render(scene);
            reference::Result ref = reference::render(scene);
            Mismatch m = mismatch(gl, ref, 1);
            EXPECT_GT(m.pixels, 8000u);
            EXPECT_LT(double(m.over), 0.01 * m.pixels) << mode << " centre " << centre << ": " << m.over << " of " << m.pixels;
        }
}

TEST_F(TextureGLTest, MipmapsAreBuiltOnlyForMinifiedTextures) {
    auto scene = [&](double size, int texels) {
        return sceneFrom(R"({"version": 1, "output": {"width": 128, "height": 128}, "shading": "unlit",
            "camera": {"type": "orthographic", "eye": [0, 5, 0], "up": [0, 0, -1], "height": 2.2},
            "textures": {"t": {"source": {"uv_grid": {"size": [)" +
                         std::to_string(texels) + ", " + std::to_string(texels) + R"(]}}}},
            "materials": {"m": {"diffuse": [1, 1, 1], "texture": "t"}}, "meshes": {"p": {"primitive": "plane", "size": )" +
                         std::to_string(size) + R"(}},
            "objects": [{"mesh": "p", "material": "m"}]})");
    };
    // 64 texels over ~116 pixels: magnified, no mipmaps; 1024 texels over ~116 or 12 pixels: minified.
    RenderResult magnified = renderer->render(scene(2, 64));
    RenderResult minified = renderer->render(scene(2, 1024));
    RenderResult tiny = renderer->render(scene(0.2, 64));
    EXPECT_EQ(magnified.mipmappedTextures, 0u);
    EXPECT_EQ(minified.mipmappedTextures, 1u);
    EXPECT_EQ(tiny.mipmappedTextures, 1u);
    // Without mipmaps trilinear is the linear filter: the same bytes.
    Scene linear = scene(2, 64);
    linear.textures.at("t").filter = Filter::Linear;
    EXPECT_EQ(render(linear).pixels, magnified.image.pixels);
}

TEST_F(TextureGLTest, TexturesEmbeddedInObjAndGlbFilesMapThroughTheSamePath) {
    // One 8×8 image, three ways: as the texture's own image on an inline quad, as the map_Kd of an
    // OBJ's MTL (both given in the mesh's files), and as the baseColorTexture in a .glb's BIN chunk
    // (glTF's v runs down the image: its uvs are (u, 1 − v)). All three must be the same image.
    Image png;
    png.width = 8, png.height = 8, png.channels = 4;
    for (int i = 0; i < 64; ++i) png.pixels.insert(png.pixels.end(), {uint8_t(i * 4), uint8_t(255 - i * 3), uint8_t((i * 37) % 256), 255});
    std::string pngBytes = encodePng(png, PngCompression::Fast);
    std::string uri = "data:image/png;base64," + base64(pngBytes);
    std::vector<float> positions = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0};
    trompe::testing::GlbTexture embedded;
    embedded.image = pngBytes;
    std::string glbUri = "data:model/gltf-binary;base64," + base64(trompe::testing::glb(positions, {0, 1, 1, 1, 1, 0, 0, 0}, {0, 1, 2, 0, 2, 3}, &embedded));
    std::string head = R"({"version": 1, "output": {"width": 96, "height": 96}, "camera": {"type": "orthographic", "eye": [0, 0, 5], "height": 2.2},
        "materials": {"m": {"diffuse": [1, 1, 1], "specular": [0.5, 0.5, 0.5], "texture": "t"}}, "objects": [{"mesh": "q", "material": "m"}],)";
    Scene inlineScene = sceneFrom(head + R"("textures": {"t": {"source": {"image": ")" + uri + R"("}, "filter": "nearest"}},
        "meshes": {"q": {"positions": [-1,-1,0, 1,-1,0, 1,1,0, -1,1,0], "indices": [0,1,2, 0,2,3], "uvs": [0,0, 1,0, 1,1, 0,1]}}})");
    Scene objScene = sceneFrom(head + R"("textures": {"t": {"source": {"embedded": {"mesh": "q"}}, "filter": "nearest"}},
        "meshes": {"q": {"format": "obj", "data": "mtllib q.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl paint\nf 1/1 2/2 3/3 4/4\n",
                         "files": {"q.mtl": "newmtl paint\nmap_Kd paint.png\n", "paint.png": ")" +
                               uri + R"("}}}})");
    Scene glbScene = sceneFrom(head + R"("textures": {"t": {"source": {"embedded": {"mesh": "q", "material": "skin"}}, "filter": "nearest"}},
        "meshes": {"q": {"format": "gltf", "data": ")" +
                               glbUri + R"("}}})");
    Image expected = render(inlineScene);
    reference::Result ref = reference::render(inlineScene);
    Mismatch m = mismatch(expected, ref, 1);
    EXPECT_GT(m.pixels, 6000u);
    EXPECT_LT(double(m.over), 0.005 * m.pixels) << "the inline quad against the reference";
    std::printf("embedded: inline quad vs reference %zu of %zu interior pixels off by > 1 level\n", m.over, m.pixels);
    for (const Scene* scene : {&objScene, &glbScene}) {
        Image gl = render(*scene);
        size_t differ = 0;
        for (size_t i = 0; i < gl.pixels.size(); ++i) differ += gl.pixels[i] != expected.pixels[i];
        EXPECT_EQ(differ, 0u) << (scene == &objScene ? "OBJ/MTL" : "glb") << ": values differing from the inline quad";
        Mismatch own = mismatch(gl, reference::render(*scene), 1);
        std::printf("embedded %s: %zu of %zu values differ from the inline quad; vs reference %zu of %zu pixels off by > 1\n",
                    scene == &objScene ? "OBJ/MTL" : "glb", differ, gl.pixels.size(), own.over, own.pixels);
        EXPECT_LT(double(own.over), 0.005 * own.pixels) << "against the reference";
    }
}

// The Conformance rule: filtering 8-bit textures is exact (a filtered value is not rounded to
// 8 bits before it is lit). Dark texels magnified 50× under a directional light of colour 3:
// an 8-bit filter's rounding (±0.5/255) comes out ×2.7, 2–3 levels (38 % of pixels before the fix).
TEST_F(TextureGLTest, LinearFilteringOfEightBitTexturesIsExactUnderABrightLight) {
    for (std::string space : {"linear", "srgb"})
        for (std::string source : {"texels", "image", "checker"}) {
            const uint8_t rgba[64] = {0,  10, 80, 255, 70, 3,  33, 200, 17, 60, 5,  255, 44, 44, 1,  90,  //
                                      9,  80, 27, 255, 61, 12, 70, 255, 2,  31, 77, 128, 80, 0,  40, 255, //
                                      33, 66, 11, 255, 5,  5,  79, 255, 71, 20, 2,  255, 13, 50, 63, 255, //
                                      80, 80, 0,  255, 1,  2,  3,  255, 40, 72, 19, 255, 25, 9,  66, 255};
            std::string json;
            for (int i = 0; i < 64; ++i) json += (i ? "," : "") + std::to_string(rgba[i]);
            std::string src;
            if (source == "checker") {
                src = R"({"checker": {"size": [4, 4], "cells": [2, 2], "colors": [[0.3127, 0.0123, 0.2987], [0.0411, 0.3001, 0.1777]]}})";
            } else if (source == "texels") {
                src = R"({"texels": {"width": 4, "height": 4, "rgba8": [)" + json + "]}}";
            } else {
                std::vector<uint8_t> flipped(64); // an image's bottom row is t = 0, as texel row 0
                for (int y = 0; y < 4; ++y) std::copy_n(rgba + 16 * (3 - y), 16, flipped.begin() + 16 * y);
                Image img{4, 4, 4, flipped};
                src = R"({"image": "data:image/png;base64,)" + base64(encodePng(img, PngCompression::Fast)) + R"("})";
            }
            Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 200, "height": 200, "color_space": ")" + space + R"("},
                "camera": {"eye": [0, 2.5, 0], "target": [0, 0, 0], "up": [0, 0, -1]},
                "lights": [{"type": "directional", "direction": [0, -1, 0], "color": [3, 3, 3]}],
                "textures": {"t": {"source": )" +
                                    src + R"(, "filter": "linear", "wrap": "clamp"}},
                "materials": {"m": {"diffuse": [0.9, 0.9, 0.9], "texture": "t"}},
                "meshes": {"p": {"primitive": "plane"}}, "objects": [{"mesh": "p", "material": "m"}]})");
            Image gl = render(scene);
            reference::Result ref = reference::render(scene);
            Mismatch m = mismatch(gl, ref, 1);
            EXPECT_GT(m.pixels, 25000u);
            EXPECT_EQ(m.over, 0u) << space << " " << source << ": " << m.over << " of " << m.pixels << " off by more than 1 level";
        }
}
