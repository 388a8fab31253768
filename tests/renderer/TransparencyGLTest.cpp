// Format 1.2's transparency on GL (SCENE-FORMAT.md, "Transparency, normative"): the Bars, mask per
// sample and in the ids, blend's order, compositing over a transparent background and in sRGB,
// each against values worked out by hand.
#include "support/GLFixture.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace trompe;
using trompe::testing::sceneFrom;

namespace {

class TransparencyGLTest : public trompe::testing::GLFixture {};

// Two unlit squares facing an orthographic camera, `front` (x > −0.55) before `back` (x < 0.55):
// the middle column of the view shows both, the sides one each.
std::string twoSquares(const std::string& output, const std::string& front, const std::string& back, const std::string& extra = "") {
    return R"({"version": 1.2, "output": )" + output + R"(,
      "camera": {"type": "orthographic", "eye": [0, 0, 5], "height": 2},
      "meshes": {"p": {"primitive": "plane", "size": 1.5}},
      "materials": {"front": )" +
           front + R"(, "back": )" + back + R"(},
      "objects": [{"mesh": "p", "material": "front", "shading": "unlit", "transform": {"translate": [0.2, 0, 1], "rotate": {"axis": [1, 0, 0], "angle": 90}}},
                  {"mesh": "p", "material": "back", "shading": "unlit", "transform": {"translate": [-0.2, 0, 0], "rotate": {"axis": [1, 0, 0], "angle": 90}}})" +
           extra + "]}";
}

std::array<int, 4> pixel(const Image& image, int x, int y) {
    std::array<int, 4> p{0, 0, 0, 0};
    for (int c = 0; c < image.channels; ++c) p[size_t(c)] = image.bitDepth == 16 ? image.sample16(x, y, c) : image.at(x, y)[c];
    return p;
}

// The Bar: a red plane at opacity 0.25 over a blue one gives (64, 0, 191), whatever the samples,
// and ⌊65535·0.25 + ½⌋, ⌊65535·0.75 + ½⌋ at 16 bits; over the black background (64, 0, 0).
TEST_F(TransparencyGLTest, RedAtAQuarterOverBlueIsTheBar) {
    for (const char* output :
         {R"({"width": 64, "height": 64})", R"({"width": 64, "height": 64, "samples": 4})", R"({"width": 64, "height": 64, "bit_depth": 16})"}) {
        SCOPED_TRACE(output);
        Image image = render(sceneFrom(twoSquares(output, R"({"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.25})", R"({"diffuse": [0, 0, 1]})")));
        const bool deep = image.bitDepth == 16;
        const int top = deep ? 65535 : 255;
        EXPECT_EQ(pixel(image, 32, 32), (std::array<int, 4>{deep ? 16384 : 64, 0, deep ? 49151 : 191, top}));
        EXPECT_EQ(pixel(image, 54, 32), (std::array<int, 4>{deep ? 16384 : 64, 0, 0, top}));
        EXPECT_EQ(pixel(image, 10, 32), (std::array<int, 4>{0, 0, top, top})) << "the blue square alone";
        EXPECT_EQ(pixel(image, 2, 2), (std::array<int, 4>{0, 0, 0, top})) << "the background";
    }
}

// Opacity 0 adds nothing and opacity 1 hides what is behind, exactly; the order in the array does
// not matter (farthest first by the box centre).
TEST_F(TransparencyGLTest, OpacityZeroAndOneAreExactAndTheOrderIsByDepth) {
    const std::string output = R"({"width": 64, "height": 64})";
    Image none = render(sceneFrom(twoSquares(output, R"({"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0})", R"({"diffuse": [0, 0, 1]})")));
    EXPECT_EQ(pixel(none, 32, 32), (std::array<int, 4>{0, 0, 255, 255}));
    EXPECT_EQ(pixel(none, 54, 32), (std::array<int, 4>{0, 0, 0, 255}));
    Image all = render(sceneFrom(twoSquares(output, R"({"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 1})", R"({"diffuse": [0, 0, 1]})")));
    EXPECT_EQ(pixel(all, 32, 32), (std::array<int, 4>{255, 0, 0, 255}));
    // Both blended: the back (blue, 0.5) first, then the front (red, 0.25) over it, in either array order.
    const std::string red = R"({"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.25})",
                      blue = R"({"diffuse": [0, 0, 1], "alpha_mode": "blend", "opacity": 0.5})";
    Image both = render(sceneFrom(twoSquares(output, red, blue)));
    // P = 0.25·(1,0,0) + 0.75·(0.5·(0,0,1)) = (0.25, 0, 0.375), A = 1 (the opaque black background).
    EXPECT_EQ(pixel(both, 32, 32), (std::array<int, 4>{64, 0, 96, 255}));
    std::string swapped = twoSquares(output, blue, red);
    // The same squares with the materials swapped and the objects' order reversed: the red one in front still.
    swapped.replace(swapped.find(R"("translate": [0.2, 0, 1])"), 24, R"("translate": [0.2, 0, 0])");
    swapped.replace(swapped.find(R"("translate": [-0.2, 0, 0])"), 25, R"("translate": [-0.2, 0, 1])");
    Image reversed = render(sceneFrom(swapped));
    EXPECT_EQ(pixel(reversed, 32, 32), (std::array<int, 4>{64, 0, 96, 255})) << "farthest first, not array order";
}

// Over a transparent background the layers composite premultiplied; the output is unpremultiplied.
TEST_F(TransparencyGLTest, OverATransparentBackgroundTheAlphaAccumulates) {
    for (int samples : {1, 4}) {
        SCOPED_TRACE(samples);
        const std::string output = R"({"width": 64, "height": 64, "background": [0, 1, 0, 0.5], "samples": )" + std::to_string(samples) + "}";
        Image image = render(sceneFrom(twoSquares(output, R"({"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.25})", R"({"diffuse": [0, 0, 1]})")));
        // Red alone over the background: P = 0.25·(1,0,0) + 0.75·0.5·(0,1,0) = (0.25, 0.375, 0), A = 0.625:
        // unpremultiplied (0.4, 0.6, 0) → (102, 153, 0, 159).
        EXPECT_EQ(pixel(image, 54, 32), (std::array<int, 4>{102, 153, 0, 159}));
        EXPECT_EQ(pixel(image, 2, 2), (std::array<int, 4>{0, 255, 0, 128})) << "the background as it is";
        EXPECT_EQ(pixel(image, 32, 32), (std::array<int, 4>{64, 0, 191, 255})) << "over an opaque square";
    }
}

// sRGB output: the layers composite in linear values, then the encode.
TEST_F(TransparencyGLTest, SrgbCompositesInLinear) {
    Image image = render(sceneFrom(twoSquares(R"({"width": 64, "height": 64, "color_space": "srgb"})",
                                              R"({"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.25})", R"({"diffuse": [0, 0, 1]})")));
    auto encode = [](double c) { return int(std::floor(255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055) + 0.5)); };
    EXPECT_EQ(pixel(image, 32, 32), (std::array<int, 4>{encode(0.25), 0, encode(0.75), 255}));
}

// A mask cuts where alpha < alpha_cutoff: an alpha-0 texel shows what is behind it, in the colour
// and in the ids (object_id), with one sample (the ids drawn beside the colour), four (the
// object-depth pass) and without colour. Blend objects never reach the ids.
TEST_F(TransparencyGLTest, AMaskCutsColourAndIdsAndBlendIsNotInTheIds) {
    // Texel 0 (s < ½: the left half of the front square) has alpha 0, texel 1 alpha 255.
    const std::string texture = R"(, "textures": {"t": {"source": {"texels": {"width": 2, "height": 1, "rgba8": [255, 255, 0, 0, 255, 255, 0, 255]}},
                                                        "filter": "nearest", "wrap": "clamp"}})";
    for (const char* output :
         {R"({"width": 64, "height": 64, "buffers": ["color", "object_id"]})",
          R"({"width": 64, "height": 64, "samples": 4, "buffers": ["color", "object_id"]})", R"({"width": 64, "height": 64, "buffers": ["object_id"]})"}) {
        SCOPED_TRACE(output);
        std::string json = twoSquares(output, R"({"diffuse": [1, 1, 1], "texture": "t", "alpha_mode": "mask"})", R"({"diffuse": [0, 0, 1]})");
        json.insert(json.rfind('}'), texture);
        RenderResult r = renderer->render(sceneFrom(json));
        ASSERT_FALSE(r.problem) << r.problem->detail;
        const auto& images = r.views.at(0).images;
        const Image& ids = images.back().image;
        ASSERT_EQ(images.back().buffer, Buffer::ObjectId);
        // x = 22: the front square's left half over the back square; x = 42: its right half.
        EXPECT_EQ(ids.sample16(22, 32, 0), 2) << "the cut texel shows the back square's id";
        EXPECT_EQ(ids.sample16(42, 32, 0), 1);
        EXPECT_EQ(ids.sample16(10, 32, 0), 2);
        if (images.front().buffer == Buffer::Color) {
            EXPECT_EQ(pixel(images.front().image, 22, 32), (std::array<int, 4>{0, 0, 255, 255}));
            EXPECT_EQ(pixel(images.front().image, 42, 32), (std::array<int, 4>{255, 255, 0, 255}));
        }
    }
    // Blend in front: the ids show the opaque square behind it, and the background beside it.
    RenderResult blend =
        renderer->render(sceneFrom(twoSquares(R"({"width": 64, "height": 64, "buffers": ["color", "object_id"]})",
                                              R"({"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.25})", R"({"diffuse": [0, 0, 1]})")));
    ASSERT_FALSE(blend.problem);
    const Image& ids = blend.views.at(0).images.at(1).image;
    EXPECT_EQ(ids.sample16(32, 32, 0), 2);
    EXPECT_EQ(ids.sample16(54, 32, 0), 0);
    EXPECT_EQ(pixel(blend.views[0].images[0].image, 32, 32), (std::array<int, 4>{64, 0, 191, 255}));
}

// alpha_cutoff 0 keeps everything (a ≥ 0) and 1 keeps only a = 1; opacity multiplies before the cut.
TEST_F(TransparencyGLTest, CutoffsZeroAndOneAreExact) {
    const std::string output = R"({"width": 64, "height": 64})";
    auto front = [&](const std::string& material) { return pixel(render(sceneFrom(twoSquares(output, material, R"({"diffuse": [0, 0, 1]})"))), 32, 32); };
    EXPECT_EQ(front(R"({"diffuse": [1, 0, 0], "alpha_mode": "mask", "opacity": 0, "alpha_cutoff": 0})"), (std::array<int, 4>{255, 0, 0, 255}));
    EXPECT_EQ(front(R"({"diffuse": [1, 0, 0], "alpha_mode": "mask", "opacity": 0.999, "alpha_cutoff": 1})"), (std::array<int, 4>{0, 0, 255, 255}));
    EXPECT_EQ(front(R"({"diffuse": [1, 0, 0], "alpha_mode": "mask", "opacity": 1, "alpha_cutoff": 1})"), (std::array<int, 4>{255, 0, 0, 255}));
    EXPECT_EQ(front(R"({"diffuse": [1, 0, 0], "alpha_mode": "mask", "opacity": 0.4})"), (std::array<int, 4>{0, 0, 255, 255})) << "0.4 < 0.5";
    EXPECT_EQ(front(R"({"diffuse": [1, 0, 0], "alpha_mode": "opaque", "opacity": 0})"), (std::array<int, 4>{255, 0, 0, 255})) << "opaque ignores alpha";
}

// A blend sphere: its back faces, then its front faces, each a layer over the square behind it.
TEST_F(TransparencyGLTest, ABlendSolidShowsItsBackFacesThenItsFrontFaces) {
    Scene scene = sceneFrom(R"({"version": 1.2, "output": {"width": 64, "height": 64},
      "camera": {"type": "orthographic", "eye": [0, 0, 5], "height": 3},
      "meshes": {"s": {"primitive": "sphere"}, "p": {"primitive": "plane", "size": 3}},
      "materials": {"glass": {"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.4}, "wall": {"diffuse": [0, 0, 1]}},
      "objects": [{"mesh": "s", "material": "glass", "shading": "unlit"},
                  {"mesh": "p", "material": "wall", "shading": "unlit", "transform": {"translate": [0, 0, -2], "rotate": {"axis": [1, 0, 0], "angle": 90}}}]})");
    // Two red layers at 0.4 over blue: the back face's (0.4, 0, 0.6), then the front face's
    // (0.4 + 0.6·0.4, 0, 0.6·0.6) = (0.64, 0, 0.36).
    EXPECT_EQ(pixel(render(scene), 32, 32), (std::array<int, 4>{163, 0, 92, 255}));
    scene.objects[0].cull = Cull::Back;
    EXPECT_EQ(pixel(render(scene), 32, 32), (std::array<int, 4>{102, 0, 153, 255})) << "its cull keeps the front faces alone";
}

// A normals-mode object in a composited sRGB frame shows its value as it is (never encoded), as it
// does in a frame without blend objects.
TEST_F(TransparencyGLTest, NormalsModeIsNotEncodedInACompositedFrame) {
    auto scene = [](bool withBlend) {
        return R"({"version": 1.2, "output": {"width": 64, "height": 64, "color_space": "srgb"}, "camera": {"eye": [0, 0, 4]},
          "meshes": {"s": {"primitive": "sphere"}, "p": {"primitive": "plane", "size": 0.2}},
          "materials": {"g": {"alpha_mode": ")" +
               std::string(withBlend ? "blend" : "opaque") + R"(", "opacity": 0.5}},
          "objects": [{"mesh": "s", "shading": "normals"}, {"mesh": "p", "material": "g", "transform": {"translate": [1.3, 1.3, 0]}}]})";
    };
    Image plain = render(sceneFrom(scene(false))), composited = render(sceneFrom(scene(true)));
    int worst = 0;
    for (int y = 16; y < 48; ++y)
        for (int x = 16; x < 48; ++x)
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(pixel(plain, x, y)[size_t(c)] - pixel(composited, x, y)[size_t(c)]));
    EXPECT_LE(worst, 1);
}

// Stress scenes against the reference, by the Conformance rule (its edge pixels: a 3×3 neighbourhood
// without one sequence of surfaces): a blend sphere inside another, a blend object behind an
// opaque one and one beyond the far plane, a mirrored blend cube, mask and blend lit with shadows,
// a transparent background under sRGB.
TEST_F(TransparencyGLTest, StressScenesConformToTheReference) {
    const std::string common = R"("camera": {"eye": [0.5, 1.2, 4], "far": 6}, "lights": [{"type": "ambient", "color": [0.2, 0.2, 0.2]},
        {"type": "point", "position": [2, 3, 3], "shadows": true}], "meshes": {"s": {"primitive": "sphere", "slices": 24, "stacks": 12},
        "c": {"primitive": "cube"}, "p": {"primitive": "plane", "size": 6}},
      "materials": {"glass": {"diffuse": [0.2, 0.5, 0.9], "specular": [1, 1, 1], "alpha_mode": "blend", "opacity": 0.35},
                    "tint": {"diffuse": [0.9, 0.3, 0.1], "alpha_mode": "blend", "opacity": 0.6},
                    "cut": {"diffuse": [0.9, 0.9, 0.2], "alpha_mode": "mask", "opacity": 0.7, "alpha_cutoff": 0.65},
                    "floor": {"diffuse": [0.7, 0.7, 0.7]}},
      "objects": [{"mesh": "p", "material": "floor", "transform": {"translate": [0, -1, 0]}},
                  {"mesh": "s", "material": "glass", "transform": {"scale": 1.1}},
                  {"mesh": "s", "material": "tint", "transform": {"scale": 0.5, "translate": [0.1, 0, 0.2]}},
                  {"mesh": "c", "material": "tint", "transform": {"translate": [-1.6, -0.3, -0.5], "scale": [-0.5, 0.5, 0.5]}},
                  {"mesh": "c", "material": "cut", "transform": {"translate": [1.6, -0.4, 0.3], "scale": 0.4}},
                  {"mesh": "c", "material": "glass", "transform": {"translate": [0, 0, -3], "scale": 0.4}},
                  {"mesh": "s", "material": "glass", "transform": {"translate": [0, 0, -30]}}]})";
    for (const char* output : {R"({"width": 96, "height": 80})", R"({"width": 96, "height": 80, "color_space": "srgb", "background": [0.2, 0.1, 0, 0.3]})",
                               R"({"width": 96, "height": 80, "bit_depth": 16})"}) {
        SCOPED_TRACE(output);
        Scene scene = sceneFrom(R"({"version": 1.2, "output": )" + std::string(output) + ", " + common);
        reference::Result ref = reference::render(scene);
        trompe::testing::Conformance c = trompe::testing::conformance(render(scene), ref, true, scene.output.bitDepth == 16 ? 8 : 1);
        EXPECT_GT(c.pixels, 1500u);
        EXPECT_EQ(c.over, 0u) << "worst " << c.worst << " beyond, first at " << c.firstX << "," << c.firstY;
    }
}

// Differential seeds, shrunk: 1021, a mask cube whose cut texels show its back faces (a closed
// opaque mesh's back faces are culled, never a mask's or a blend's); 901, a blend torus at opacity
// 1, whose front faces overlap each other and draw in mesh order (a primitive's quads row by row).
TEST_F(TransparencyGLTest, DifferentialSeedsConformToTheReference) {
    for (
        const char* json :
        {R"({"materials":{"glass":{"alpha_mode":"mask","texture":"alpha_texture"}},"meshes":{"glass":{"primitive":"cube"}},"objects":[{"material":"glass","mesh":"glass"}],"textures":{"alpha_texture":{"filter":"nearest","source":{"texels":{"height":1,"rgba8":[224,23,93,183,37,40,25,255,59,132,115,0],"width":3}}}},"version":1.2})",
         R"({"materials":{"m1":{"alpha_mode":"blend"}},"meshes":{"g1":{"primitive":"torus"}},"objects":[{"material":"m1","mesh":"g1"}],"version":1.2})"}) {
        SCOPED_TRACE(json);
        Scene scene = sceneFrom(json); // at 512², as shrunk: the torus's layers agree on a 3×3 neighbourhood at few pixels
        trompe::testing::Conformance c = trompe::testing::conformance(render(scene), reference::render(scene), true, 1);
        EXPECT_GT(c.pixels, 10u);
        EXPECT_EQ(c.over, 0u) << "worst " << c.worst << " beyond, first at " << c.firstX << "," << c.firstY;
    }
}

} // namespace
