// Format 1.2's 16-bit colour (output.bit_depth 16) and uv buffer on GL: the 16-bit image against
// the 8-bit one through every output path, exact levels where the value is known, and the uv
// buffer against its analytic value.
#include "assets/PngCodec.h"
#include "support/GLFixture.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace trompe;
using trompe::testing::sceneFrom;

namespace {

class DeepColorGLTest : public trompe::testing::GLFixture {};

// Lit, textured (filtered and nearest), vertex-coloured, toon-outlined and flat objects, with
// silhouettes against the background and each other.
std::string mixedScene(const std::string& output) {
    return R"({"version": 1.2, "output": )" + output + R"(,
      "camera": {"eye": [0.6, 1.4, 4.2], "fov_y": 48},
      "meshes": {"s": {"primitive": "sphere", "slices": 24, "stacks": 12}, "t": {"primitive": "torus", "slices": 24, "stacks": 12},
                 "c": {"primitive": "cube", "size": 1}, "p": {"primitive": "plane", "size": 5},
                 "tri": {"positions": [-2, 0.2, 0.5, -0.8, 0.2, 1.2, -1.5, 1.4, 0.6], "colors": [1, 0.1, 0.1, 0.2, 1, 0.3, 0.1, 0.3, 1]}},
      "textures": {"k": {"source": {"checker": {"size": [32, 32], "cells": [4, 4], "colors": [[0.9, 0.8, 0.2], [0.05, 0.1, 0.3]]}}, "filter": "linear"},
                   "g": {"source": {"uv_grid": {"size": [64, 64]}}, "filter": "nearest"}},
      "materials": {"lit": {"diffuse": [0.7, 0.4, 0.25], "specular": [0.6, 0.6, 0.6], "shininess": 30, "texture": "k"},
                    "toon": {"diffuse": [0.2, 0.6, 0.9], "toon": {"outline_width": 2, "outline": [0.9, 0.1, 0.4]}},
                    "grid": {"texture": "g", "combine": "modulate"}},
      "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]}, {"type": "point", "position": [3, 4, 3], "color": [0.9, 0.9, 0.8]}],
      "objects": [{"mesh": "s", "material": "lit", "shading": "phong", "transform": {"translate": [-0.9, 0.3, 0]}},
                  {"mesh": "t", "material": "toon", "shading": "toon", "transform": {"translate": [0.9, 0.2, 0.2], "rotate": {"axis": [1, 0, 0], "angle": 60}}},
                  {"mesh": "c", "material": "grid", "shading": "gouraud", "transform": {"translate": [0.2, -0.3, 1.2], "rotate": {"axis": [0, 1, 0], "angle": 30}}},
                  {"mesh": "p", "shading": "flat", "transform": {"translate": [0, -0.8, 0]}},
                  {"mesh": "tri", "shading": "unlit"}]})";
}

// The Bar: a 16-bit image divided by 257 is the 8-bit image ± 1, in both colour spaces, one and
// four samples, opaque and transparent backgrounds, three and four channels.
TEST_F(DeepColorGLTest, SixteenBitsOver257AreTheEightBitLevelsWithinOne) {
    for (const char* space : {"linear", "srgb"})
        for (int samples : {1, 4})
            for (const char* background : {"[0.1, 0.2, 0.3, 1]", "[0.6, 0.3, 0.1, 0.4]", "[0, 0, 0, 0]"})
                for (int channels : {4, 3}) {
                    const std::string output = R"({"width": 120, "height": 96, "color_space": ")" + std::string(space) + R"(", "samples": )" +
                                               std::to_string(samples) + R"(, "background": )" + background + R"(, "channels": )" + std::to_string(channels);
                    SCOPED_TRACE(output);
                    Image eight = render(sceneFrom(mixedScene(output + "}")));
                    Image sixteen = render(sceneFrom(mixedScene(output + R"(, "bit_depth": 16})")));
                    ASSERT_EQ(eight.bitDepth, 8);
                    ASSERT_EQ(sixteen.bitDepth, 16);
                    ASSERT_EQ(sixteen.channels, channels);
                    ASSERT_EQ(sixteen.pixels.size(), 2 * eight.pixels.size());
                    int worst = 0;
                    size_t exact = 0;
                    for (int y = 0; y < eight.height; ++y)
                        for (int x = 0; x < eight.width; ++x)
                            for (int c = 0; c < channels; ++c) {
                                const int down = int(std::lround(sixteen.sample16(x, y, c) / 257.0));
                                const int d = std::abs(down - int(eight.at(x, y)[c]));
                                worst = std::max(worst, d);
                                exact += d == 0;
                            }
                    EXPECT_LE(worst, 1);
                    // Most levels agree exactly: the 16-bit path is not merely near the 8-bit one.
                    EXPECT_GT(double(exact), 0.97 * double(eight.pixels.size()));
                }
}

// Where the value is known exactly (an unlit colour, the background, an outline), the 16-bit level
// is ⌊65535·c + ½⌋ of it after the encode, within the float conversion's one level.
TEST_F(DeepColorGLTest, KnownColoursGetTheirSixteenBitLevels) {
    for (const char* space : {"linear", "srgb"}) {
        SCOPED_TRACE(space);
        const bool srgb = std::string(space) == "srgb";
        Scene scene = sceneFrom(R"({"version": 1.2, "output": {"width": 64, "height": 64, "bit_depth": 16, "color_space": ")" + std::string(space) +
                                R"(", "background": [0.3, 0.0123, 0.77, 0.4321]},
          "camera": {"type": "orthographic", "eye": [0, 0, 5], "height": 2},
          "meshes": {"q": {"primitive": "plane", "size": 1}, "t": {"primitive": "torus", "radius": 0.35, "tube": 0.1}},
          "materials": {"u": {"diffuse": [0.123456, 0.654321, 0.0021]}, "o": {"toon": {"outline_width": 2, "outline": [0.87, 0.002, 0.4444]}}},
          "objects": [{"mesh": "q", "material": "u", "shading": "unlit", "transform": {"translate": [-0.5, 0, 0], "rotate": {"axis": [1, 0, 0], "angle": 90}}},
                      {"mesh": "t", "material": "o", "shading": "toon", "transform": {"translate": [0.45, 0, 0], "rotate": {"axis": [1, 0, 0], "angle": 90}}}]})");
        Image image = render(scene);
        ASSERT_EQ(image.bitDepth, 16);
        auto level = [&](double c, bool encode) {
            if (encode && srgb) c = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
            return int(std::floor(65535 * c + 0.5));
        };
        auto expectPixel = [&](int x, int y, std::array<double, 4> c) {
            for (int k = 0; k < 4; ++k) EXPECT_NEAR(image.sample16(x, y, k), level(c[size_t(k)], k < 3), 1) << x << "," << y << " channel " << k;
        };
        expectPixel(2, 2, {0.3, 0.0123, 0.77, 0.4321});         // the background
        expectPixel(16, 32, {0.123456, 0.654321, 0.0021, 1.0}); // the unlit square's middle
        // The torus's outer ring at its rightmost point is painted outline, the outline's levels.
        int x = 63;
        while (x > 32 && image.sample16(x, 32, 3) != 65535) --x;
        ASSERT_GT(x, 40) << "no torus on row 32";
        expectPixel(x, 32, {0.87, 0.002, 0.4444, 1.0});
    }
}

// The uv buffer of a square facing an orthographic camera, mapped planar with a scale and an
// offset: R and G are the fractions of u′ and v′ at the pixel centre, B 65535, the background 0.
TEST_F(DeepColorGLTest, UvBufferIsTheMappingsFractionAtEachPixel) {
    for (const char* evaluate : {"fragment", "vertex"}) {
        SCOPED_TRACE(evaluate);
        const int W = 80, H = 64;
        Scene scene = sceneFrom(R"({"version": 1.2, "output": {"width": 80, "height": 64, "buffers": ["uv", "color"]},
          "camera": {"type": "orthographic", "eye": [0, 0, 5], "height": 2},
          "meshes": {"q": {"primitive": "plane", "size": 1.5, "subdivisions": 3}},
          "objects": [{"mesh": "q", "shading": "unlit", "transform": {"rotate": {"axis": [1, 0, 0], "angle": 90}},
                       "uv_mapping": {"type": "planar", "axis": "y", "scale": [3, -2], "offset": [0.25, 0.1], "evaluate": ")" +
                                std::string(evaluate) + R"("}}]})");
        RenderResult r = renderer->render(scene);
        ASSERT_FALSE(r.problem) << r.problem->detail;
        ASSERT_EQ(r.views.at(0).images.size(), 2u);
        const RenderedImage& uv = r.views[0].images[0];
        ASSERT_EQ(uv.buffer, Buffer::Uv);
        ASSERT_EQ(uv.image.bitDepth, 16);
        ASSERT_EQ(uv.image.channels, 3);
        size_t compared = 0;
        int worst = 0;
        for (int j = 0; j < H; ++j)
            for (int i = 0; i < W; ++i) {
                // The pixel centre in world units: the view is 2 high and 2.5 wide.
                const double x = ((2.0 * i + 1) / W - 1) * 1.25, y = 1 - (2.0 * j + 1) / H;
                const bool inside = std::fabs(x) < 0.75 && std::fabs(y) < 0.75;
                const bool edge = std::fabs(std::fabs(x) - 0.75) < 0.05 || std::fabs(std::fabs(y) - 0.75) < 0.05;
                if (edge) continue;
                if (!inside) {
                    for (int c = 0; c < 3; ++c) ASSERT_EQ(uv.image.sample16(i, j, c), 0) << i << "," << j;
                    continue;
                }
                const double u = 3 * (x / 1.5 + 0.5) + 0.25, v = -2 * (y / 1.5 + 0.5) + 0.1;
                auto fraction = [](double t) { return t - std::floor(t); };
                if (fraction(u) < 1e-3 || fraction(u) > 1 - 1e-3 || fraction(v) < 1e-3 || fraction(v) > 1 - 1e-3) continue; // crossing an integer
                worst = std::max(worst, std::abs(int(uv.image.sample16(i, j, 0)) - int(std::floor(65535 * fraction(u) + 0.5))));
                worst = std::max(worst, std::abs(int(uv.image.sample16(i, j, 1)) - int(std::floor(65535 * fraction(v) + 0.5))));
                ASSERT_EQ(uv.image.sample16(i, j, 2), 65535);
                ++compared;
            }
        EXPECT_GT(compared, size_t(W * H / 4));
        EXPECT_LE(worst, 2) << "the Conformance rule's 2 levels";
    }
}

// An untextured object whose mapping is `given` on a mesh without uvs cannot be evaluated: a 422
// at the mapping, only where the uv buffer asks for it.
TEST_F(DeepColorGLTest, UvBufferOfAGivenMappingWithoutUvsIsRefused) {
    const std::string scene = R"({"version": 1.2, "output": {"width": 16, "height": 16, "buffers": BUFFERS},
        "meshes": {"h": {"primitive": "house"}}, "objects": [{"mesh": "h", "uv_mapping": {"type": "given"}}]})";
    auto with = [&](const std::string& buffers) { return std::string(scene).replace(scene.find("BUFFERS"), 7, buffers); };
    RenderResult refused = renderer->render(sceneFrom(with(R"(["color", "uv"])")));
    ASSERT_TRUE(refused.problem);
    EXPECT_EQ(refused.problem->pointer, "/objects/0/uv_mapping/type");
    EXPECT_NE(refused.problem->detail.find("uv buffer"), std::string::npos);
    RenderResult colour = renderer->render(sceneFrom(with(R"(["color"])")));
    EXPECT_FALSE(colour.problem) << "without the uv buffer the mapping is never evaluated";
}

// Differential seed 1552, shrunk (512², the default size): a spherical mapping per fragment under a linear-filtered grid,
// where llvmpipe's asin put v 10⁻⁴ off and a grid line's texels 32 levels of 65535 beyond the rule.
TEST_F(DeepColorGLTest, SixteenBitsConformWhereASphericalMappingMeetsSteepTexels) {
    Scene scene = sceneFrom(R"({"version": 1.2, "output": {"bit_depth": 16},
        "textures": {"t": {"filter": "linear", "source": {"uv_grid": {}}}}, "materials": {"m": {"texture": "t"}},
        "meshes": {"h": {"primitive": "house"}}, "objects": [{"mesh": "h", "material": "m"}]})");
    trompe::testing::Conformance c = trompe::testing::conformance(render(scene), reference::render(scene), true, 8);
    EXPECT_GT(c.pixels, 1000u);
    EXPECT_EQ(c.over, 0u) << "worst " << c.worst << " levels beyond, first at " << c.firstX << "," << c.firstY;
}

// The 16-bit image reaches the PNG as 16 bits per sample, and decodes back to the same samples.
TEST_F(DeepColorGLTest, SixteenBitColourIsASixteenBitPng) {
    Image image = render(sceneFrom(mixedScene(R"({"width": 40, "height": 30, "bit_depth": 16, "channels": 3})")));
    std::string png = encodePng(image, PngCompression::Fast);
    ASSERT_GT(png.size(), 26u);
    EXPECT_EQ(int(uint8_t(png[24])), 16) << "IHDR bit depth";
    EXPECT_EQ(int(uint8_t(png[25])), 2) << "IHDR colour type RGB";
    Expected<Image> back = decodePng(png, true);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->bitDepth, 16);
    EXPECT_EQ(back->pixels, image.pixels);
}

} // namespace
