// Format 1.2's transparency in the CPU reference, against values worked out by hand from
// SCENE-FORMAT.md ("Transparency, normative" and the Output rule): unlit planes facing an
// orthographic camera, so that every layer's colour is its diffuse and every pixel's value is the
// premultiplied compositing of a few known layers.
#include "protocol/SceneParser.h"
#include "reference/ReferenceRenderer.h"

#include <gtest/gtest.h>

#include <array>
#include <string>

using namespace trompe;

namespace {

Scene sceneFrom(const std::string& json) {
    ParseResult r = parseScene(json);
    EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].pointer + " " + r.problems[0].detail);
    return *r.value;
}

constexpr int side = 16;

// An unlit scene (without lights, unless `lights` says) seen along −z by an orthographic camera 2
// high, side × side pixels, with the given materials, textures, objects and output keys; meshes "plane" (size 4, turned to face +z: u along
// +x, v along +y), "ball" (a unit sphere) and "pane" (a quad of 4 × 4 with RGBA vertex colours
// `paneColour`, facing +z, uvs 0..1).
std::string scene(const std::string& materials, const std::string& objects, const std::string& output = R"("background": [0, 0, 0, 1])",
                  const std::string& textures = "{}", const std::string& paneColour = "1, 1, 1, 1", const std::string& lights = "[]") {
    std::string colours;
    for (int k = 0; k < 4; ++k) colours += (k ? ", " : "") + paneColour;
    return R"({"version": 1.2, "output": {"width": 16, "height": 16, )" + output + R"(}, "shading": "unlit", "lights": )" + lights + R"(,
        "camera": {"type": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "height": 2},
        "materials": )" +
           materials + R"(, "textures": )" + textures + R"(,
        "meshes": {"plane": {"primitive": "plane", "size": 4}, "ball": {"primitive": "sphere", "radius": 0.8, "slices": 48, "stacks": 24},
                   "pane": {"positions": [-2, -2, 0, 2, -2, 0, 2, 2, 0, -2, 2, 0], "indices": [0, 1, 2, 0, 2, 3],
                            "uvs": [0, 0, 1, 0, 1, 1, 0, 1], "colors": [)" +
           colours + R"(]}},
        "objects": )" +
           objects + "}";
}

// A plane facing the camera at depth z (0 nearest the camera's target), of `material`.
std::string planeAt(double z, const std::string& material, const std::string& mesh = "plane") {
    std::string turn = mesh == "plane" ? R"(, "rotate": {"axis": [1, 0, 0], "angle": 90})" : "";
    return R"({"mesh": ")" + mesh + R"(", "material": ")" + material + R"(", "transform": {"translate": [0, 0, )" + std::to_string(z) + "]" + turn + "}}";
}

const std::string blueBehind = planeAt(0, "blue");
const std::string blue = R"("blue": {"diffuse": [0, 0, 1]})";

// The 8-bit RGBA levels at pixel (x, y).
std::array<int, 4> rgba(const reference::Result& r, int x, int y) {
    const uint8_t* p = r.image.at(x, y);
    return {p[0], p[1], p[2], r.image.channels == 4 ? p[3] : -1};
}

using Levels = std::array<int, 4>;

// Every pixel of the render shows `expected`.
void expectEverywhere(const reference::Result& r, const Levels& expected) {
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) ASSERT_EQ(rgba(r, x, y), expected) << "pixel " << x << "," << y;
}

} // namespace

TEST(ReferenceTransparencyTest, ARedPlaneAtOpacityAQuarterOverABlueOneGives64_0_191) {
    // P = 0.25·(1, 0, 0) + 0.75·(0, 0, 1): 0.25·255 = 63.75 → 64, 0.75·255 = 191.25 → 191; A = 1.
    // Listed before the blue plane, drawn after it: blend objects draw after every opaque one.
    reference::Result r = reference::render(sceneFrom(scene(R"({"red": {"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.25}, )" + blue + "}",
                                                            "[" + planeAt(0.5, "red") + ", " + blueBehind + "]")));
    expectEverywhere(r, {64, 0, 191, 255});
    // The extra buffers see the opaque plane alone: object 1 at depth 5 everywhere.
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
            size_t p = size_t(y) * side + x;
            EXPECT_EQ(r.object[p], 1);
            EXPECT_DOUBLE_EQ(r.viewDepth[p], 5);
            EXPECT_EQ(r.triangle[p] >> 32, 1);
            EXPECT_NE(r.layers[p], 0u);
        }
}

TEST(ReferenceTransparencyTest, OpacityZeroAndOneExactly) {
    for (const char* mode : {"blend", "mask"})
        for (int opacity : {0, 1}) {
            SCOPED_TRACE(std::string(mode) + " at opacity " + std::to_string(opacity));
            std::string red = R"("red": {"diffuse": [1, 0, 0], "alpha_mode": ")" + std::string(mode) + R"(", "opacity": )" + std::to_string(opacity) + "}";
            reference::Result r = reference::render(sceneFrom(scene("{" + red + ", " + blue + "}", "[" + planeAt(0.5, "red") + ", " + blueBehind + "]")));
            expectEverywhere(r, opacity ? Levels{255, 0, 0, 255} : Levels{0, 0, 255, 255});
        }
}

TEST(ReferenceTransparencyTest, AlphaCutoffZeroKeepsEverythingAndOneDiscardsEveryAlphaBelowOne) {
    auto render = [](double opacity, double cutoff) {
        std::string red = R"("red": {"diffuse": [1, 0, 0], "alpha_mode": "mask", "opacity": )" + std::to_string(opacity) + R"(, "alpha_cutoff": )" +
                          std::to_string(cutoff) + "}";
        return reference::render(sceneFrom(scene("{" + red + ", " + blue + "}", "[" + planeAt(0.5, "red") + ", " + blueBehind + "]")));
    };
    // a ≥ 0 always: at cutoff 0 even opacity 0 is kept, and drawn opaque.
    expectEverywhere(render(0, 0), {255, 0, 0, 255});
    // At cutoff 1 only a = 1 stays.
    expectEverywhere(render(0.999, 1), {0, 0, 255, 255});
    expectEverywhere(render(1, 1), {255, 0, 0, 255});
    // A kept mask sample is opaque whatever its alpha.
    expectEverywhere(render(0.3, 0.25), {255, 0, 0, 255});
}

TEST(ReferenceTransparencyTest, AMaskTexelOfAlphaZeroShowsWhatIsBehindIt) {
    // Two texels: s < ½ is green of alpha 0, s ≥ ½ red of alpha 255. The plane's u = x/4 + ½ puts the
    // left half of the view (x < 0) on the first texel: there the blue plane shows, with its buffers.
    std::string textures = R"({"holes": {"source": {"texels": {"width": 2, "height": 1, "rgba8": [0, 255, 0, 0, 255, 0, 0, 255]}}, "filter": "nearest"}})";
    for (const char* combine : {"modulate", "replace"}) {
        SCOPED_TRACE(combine);
        std::string cut = R"("cut": {"diffuse": [1, 1, 1], "texture": "holes", "combine": ")" + std::string(combine) + R"(", "alpha_mode": "mask"})";
        reference::Result r = reference::render(sceneFrom(scene("{" + cut + ", " + blue + "}", "[" + planeAt(0.5, "cut") + ", " + blueBehind + "]",
                                                                R"("background": [0, 0, 0, 1], "buffers": ["color", "depth", "object_id"])", textures)));
        for (int y = 0; y < side; ++y)
            for (int x = 0; x < side; ++x) {
                bool hole = x < side / 2;
                ASSERT_EQ(rgba(r, x, y), (hole ? Levels{0, 0, 255, 255} : Levels{255, 0, 0, 255})) << "pixel " << x << "," << y;
                size_t p = size_t(y) * side + x;
                EXPECT_EQ(r.object[p], hole ? 1 : 0);
                EXPECT_DOUBLE_EQ(r.viewDepth[p], hole ? 5 : 4.5);
            }
        // No blend object: no layers to record.
        EXPECT_TRUE(r.layers.empty());
    }
}

TEST(ReferenceTransparencyTest, AlphaIsOpacityTimesVertexAlphaTimesTextureAlphaWhereTheCombineUsesIt) {
    // Opacity 0.5, vertex alpha 0.5, texel (255, 0, 0, 204): T.a = 0.8, over the opaque black background.
    std::string textures = R"({"red": {"source": {"texels": {"width": 1, "height": 1, "rgba8": [255, 0, 0, 204]}}, "filter": "nearest"}})";
    auto render = [&](const std::string& extra) {
        std::string m = R"({"glass": {"diffuse": [1, 1, 1], "texture": "red", "alpha_mode": "blend", "opacity": 0.5)" + extra + "}}";
        return reference::render(sceneFrom(scene(m, "[" + planeAt(0.5, "glass", "pane") + "]", R"("background": [0, 0, 0, 1])", textures, "1, 1, 1, 0.5")));
    };
    // modulate: a = 0.2, C = (1, 0, 0): 0.2·255 = 51.
    expectEverywhere(render(""), {51, 0, 0, 255});
    // replace: C = T, a = 0.2 as well.
    expectEverywhere(render(R"(, "combine": "replace")"), {51, 0, 0, 255});
    // decal: T.a is not alpha (a = 0.25); C = white·0.2 + red·0.8 = (1, 0.2, 0.2): 63.75 → 64, 12.75 → 13.
    expectEverywhere(render(R"(, "combine": "decal")"), {64, 13, 13, 255});
    // vertex_colors "ignore": no vertex alpha (a = 0.4): 0.4·255 = 102.
    expectEverywhere(render(R"(, "vertex_colors": "ignore")"), {102, 0, 0, 255});
}

TEST(ReferenceTransparencyTest, NormalsModeIgnoresTheTextureAlphaButNotTheVertexAlpha) {
    std::string textures = R"({"red": {"source": {"texels": {"width": 1, "height": 1, "rgba8": [255, 0, 0, 204]}}, "filter": "nearest"}})";
    std::string m = R"({"glass": {"texture": "red", "alpha_mode": "blend", "opacity": 0.5}})";
    std::string pane = R"([{"mesh": "pane", "material": "glass", "shading": "normals"}])";
    reference::Result r = reference::render(sceneFrom(scene(m, pane, R"("background": [0, 0, 0, 1])", textures, "1, 1, 1, 0.5")));
    // a = 0.25, C = 0.5 + 0.5·(0, 0, 1): 0.125·255 = 31.875 → 32, 0.25·255 = 63.75 → 64.
    expectEverywhere(r, {32, 32, 64, 255});
}

TEST(ReferenceTransparencyTest, ABlendSphereDrawsItsBackFacesThenItsFrontFaces) {
    std::string red = R"("red": {"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.5})";
    std::string ball = R"({"mesh": "ball", "material": "red", "transform": {"translate": [0, 0, 1]}})";
    std::string culled = R"({"mesh": "ball", "material": "red", "cull": "back", "transform": {"translate": [0, 0, 1]}})";
    for (bool analytic : {false, true}) {
        SCOPED_TRACE(analytic ? "analytic sphere" : "tessellated sphere");
        // A red sphere at opacity 0.5 over the blue plane: inside its outline two layers,
        // P = 0.5·red + 0.5·(0.5·red + 0.5·blue) = (0.75, 0, 0.25): 191.25 → 191, 63.75 → 64.
        reference::Result r =
            reference::render(sceneFrom(scene("{" + red + ", " + blue + "}", "[" + ball + ", " + blueBehind + "]")), {.analyticSpheres = analytic});
        EXPECT_EQ(rgba(r, 8, 8), (Levels{191, 0, 64, 255}));
        EXPECT_EQ(rgba(r, 5, 10), (Levels{191, 0, 64, 255}));
        // Outside the sphere (radius 0.8 of the view's half-height 1): the plane alone.
        EXPECT_EQ(rgba(r, 0, 0), (Levels{0, 0, 255, 255}));
        EXPECT_EQ(r.layers[0], 0u);
        // Culling the back faces leaves the front layer alone: 0.5·red + 0.5·blue, 127.5 → 128.
        reference::Result front =
            reference::render(sceneFrom(scene("{" + red + ", " + blue + "}", "[" + culled + ", " + blueBehind + "]")), {.analyticSpheres = analytic});
        EXPECT_EQ(rgba(front, 8, 8), (Levels{128, 0, 128, 255}));
    }
}

TEST(ReferenceTransparencyTest, TheBackFaceLayerDrawsBeforeTheFrontFaceLayer) {
    // A point light at the sphere's centre lights the inside of its far side (the back face, its
    // normal flipped towards the eye and the light: N·L = 1) and not its near side (N·L < 0): green
    // at 0.5, then black at 0.5, over the unlit blue plane: P = 0.5·(0.5·green + 0.5·blue) =
    // (0, 0.25, 0.25): 64, 64. The other order would give (0, 128, 64).
    std::string green = R"("green": {"diffuse": [0, 1, 0], "alpha_mode": "blend", "opacity": 0.5})";
    std::string ball = R"({"mesh": "ball", "material": "green", "shading": "phong", "transform": {"translate": [0, 0, 1]}})";
    std::string light = R"([{"type": "point", "position": [0, 0, 1]}])";
    for (bool analytic : {false, true}) {
        SCOPED_TRACE(analytic ? "analytic sphere" : "tessellated sphere");
        Scene s =
            sceneFrom(scene("{" + green + ", " + blue + "}", "[" + ball + ", " + blueBehind + "]", R"("background": [0, 0, 0, 1])", "{}", "1, 1, 1, 1", light));
        EXPECT_EQ(rgba(reference::render(s, {.analyticSpheres = analytic}), 8, 8), (Levels{0, 64, 64, 255}));
    }
}

TEST(ReferenceTransparencyTest, OverATransparentBackgroundTheAlphaIsTheLayersAndTheColourUnpremultiplied) {
    // Background (0, 1, 0, 0): P starts at 0, A at 0. A blue layer (0.5) then a red one (0.5):
    // P = (0.5, 0, 0.25), A = 0.75; stored P/A = (2/3, 0, 1/3): 170, 0, 85; alpha 191.25 → 191.
    std::string m = R"({"red": {"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.5},
                        "blue": {"diffuse": [0, 0, 1], "alpha_mode": "blend", "opacity": 0.5},
                        "clear": {"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0}})";
    std::string objects = "[" + planeAt(0.5, "red") + ", " + planeAt(0, "blue") + "]";
    expectEverywhere(reference::render(sceneFrom(scene(m, objects, R"("background": [0, 1, 0, 0])"))), {170, 0, 85, 191});
    // One red layer at 0.25: alpha 64, the colour red itself.
    std::string quarter = R"({"red": {"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.25}})";
    expectEverywhere(reference::render(sceneFrom(scene(quarter, "[" + planeAt(0.5, "red") + "]", R"("background": [0, 1, 0, 0])"))), {255, 0, 0, 64});
    // A layer of opacity 0 leaves A = 0: the background's RGB.
    expectEverywhere(reference::render(sceneFrom(scene(m, "[" + planeAt(0.5, "clear") + "]", R"("background": [0, 1, 0, 0])"))), {0, 255, 0, 0});
    // Three channels: the alpha dropped, the colour as with four.
    expectEverywhere(reference::render(sceneFrom(scene(m, objects, R"("background": [0, 1, 0, 0], "channels": 3)"))), {170, 0, 85, -1});
}

TEST(ReferenceTransparencyTest, BlendObjectsAreAbsentFromTheObjectIdAndDepthBuffers) {
    std::string red = R"("red": {"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.5})";
    std::string ball = R"({"mesh": "ball", "material": "red", "transform": {"translate": [0, 0, 1]}})";
    Scene s = sceneFrom(scene("{" + red + ", " + blue + "}", "[" + ball + ", " + blueBehind + "]", R"("buffers": ["color", "object_id", "depth"])"));
    reference::Result r = reference::render(s);
    Image ids = reference::bufferImage(r, Buffer::ObjectId, side, side), depth = reference::bufferImage(r, Buffer::Depth, side, side);
    for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x) {
            EXPECT_EQ(ids.sample16(x, y, 0), 2) << "pixel " << x << "," << y << ": the blue plane's id (object 1 + 1)";
            EXPECT_EQ(depth.sample16(x, y, 0), depth.sample16(0, 0, 0)) << "pixel " << x << "," << y << ": the plane's depth";
        }
    EXPECT_EQ(rgba(r, 8, 8), (Levels{191, 0, 64, 255})); // the sphere is there in colour
}

TEST(ReferenceTransparencyTest, ABlendObjectBehindAnOpaqueOneAddsNothing) {
    std::string red = R"("red": {"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.5})";
    reference::Result r = reference::render(sceneFrom(scene("{" + red + ", " + blue + "}", "[" + planeAt(-0.5, "red") + ", " + blueBehind + "]")));
    expectEverywhere(r, {0, 0, 255, 255});
    for (uint64_t layers : r.layers) EXPECT_EQ(layers, 0u);
}

TEST(ReferenceTransparencyTest, BlendObjectsDrawFarthestBoxCentreFirstWhateverTheirOrder) {
    // Red at z = 0.5 and blue at z = −0.5, both at 0.5, over black: blue first then red gives
    // P = (0.5, 0, 0.25): 127.5 → 128, 63.75 → 64; the other order would give (64, 0, 128).
    std::string m = R"({"red": {"diffuse": [1, 0, 0], "alpha_mode": "blend", "opacity": 0.5},
                        "blue": {"diffuse": [0, 0, 1], "alpha_mode": "blend", "opacity": 0.5}})";
    for (const std::string& objects :
         {"[" + planeAt(0.5, "red") + ", " + planeAt(-0.5, "blue") + "]", "[" + planeAt(-0.5, "blue") + ", " + planeAt(0.5, "red") + "]"}) {
        SCOPED_TRACE(objects);
        expectEverywhere(reference::render(sceneFrom(scene(m, objects))), {128, 0, 64, 255});
    }
    // The sort is by the box centre, not per pixel: a red plane tilted through the blue one, its
    // centre nearer, draws after the blue one also where its surface lies behind it.
    std::string tilted = R"({"mesh": "plane", "material": "red", "transform": {"translate": [0, 0, 0.2], "rotate": {"axis": [1, 0, 0], "angle": 60}}})";
    reference::Result r = reference::render(sceneFrom(scene(m, "[" + tilted + ", " + planeAt(0, "blue") + "]")));
    EXPECT_EQ(rgba(r, 8, 1), (Levels{128, 0, 64, 255}));
    EXPECT_EQ(rgba(r, 8, 14), (Levels{128, 0, 64, 255}));
}
