// The differential test: random valid scenes across the format (support/Differential.h),
// rendered by Trompe and by the CPU reference, compared by the Conformance rule. Three hundred seeds
// here; bench/differential runs thousands and reports a pass rate per feature.
#include "protocol/SceneParser.h"
#include "support/Differential.h"
#include "support/GLFixture.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

#include <map>

using namespace trompe;

class DifferentialGLTest : public trompe::testing::GLFixture {};

namespace {

// The image of `buffer` in a render: its single colour image, or its first view's (buffers other
// than ["color"] come as a view); empty where there is none.
Image imageOf(const RenderResult& r, Buffer buffer) {
    if (r.views.empty()) return buffer == Buffer::Color ? r.image : Image{};
    for (const RenderedImage& image : r.views[0].images)
        if (image.buffer == buffer) return image.image;
    return {};
}

} // namespace

TEST_F(DifferentialGLTest, ThreeHundredRandomScenesConform) {
    size_t compared = 0;
    std::set<std::string> features;
    for (uint64_t seed = 1; seed <= 300; ++seed) {
        auto random = reference::randomScene(seed);
        features.insert(random.features.begin(), random.features.end());
        Scene scene = trompe::testing::sceneFrom(random.scene.dump());
        RenderResult gl = renderer->render(scene);
        EXPECT_FALSE(gl.problem) << "seed " << seed << ": " << (gl.problem ? gl.problem->detail : "");
        reference::Result ref = reference::render(scene);
        // Conformance, version 1.2: bit_depth 16 within 8 levels of 65535; the uv buffer by its rule.
        std::vector<reference::Conformance> checks = {reference::conformance(imageOf(gl, Buffer::Color), ref, true, scene.output.bitDepth == 16 ? 8 : 1)};
        if (scene.output.wants(Buffer::Uv)) checks.push_back(reference::uvConformance(imageOf(gl, Buffer::Uv), ref));
        if (scene.output.wants(Buffer::ObjectId)) checks.push_back(reference::idConformance(imageOf(gl, Buffer::ObjectId), ref));
        for (const reference::Conformance& c : checks) {
            compared += c.pixels;
            EXPECT_EQ(c.over, 0u) << "seed " << seed << ", " << c.image << ": " << c.error << " " << c.over << " of " << c.pixels
                                  << " pixels beyond the rule's levels (first at " << c.firstX << "," << c.firstY << "; `bench/differential --seed " << seed
                                  << " --scenes 1 --out DIR` saves it shrunk)\n"
                                  << random.scene.dump().substr(0, 2000);
        }
    }
    // Not vacuous: the scenes cover the format and leave pixels to compare (measured: 75 features, 290,268 pixels).
    EXPECT_GE(features.size(), 70u);
    EXPECT_GT(compared, 250000u);
}

TEST(DifferentialTest, ScenesAreValidAndAPureFunctionOfTheSeed) {
    for (uint64_t seed = 1; seed <= 300; ++seed) {
        auto a = reference::randomScene(seed);
        ParseResult r = parseScene(a.scene.dump());
        ASSERT_TRUE(r.ok()) << "seed " << seed << ": " << r.problems[0].pointer << " " << r.problems[0].detail << "\n" << a.scene.dump();
        EXPECT_EQ(a.scene, reference::randomScene(seed).scene);
    }
    EXPECT_NE(reference::randomScene(1).scene, reference::randomScene(2).scene);
}

TEST(DifferentialTest, AThirdOfTheScenesOrMoreCastShadowsOfEveryKind) {
    // Measured over seeds 1..300: 140 with shadows; every light type, ground planes, the
    // self-shadowing shapes and objects that neither cast nor receive.
    std::map<std::string, int> count;
    for (uint64_t seed = 1; seed <= 300; ++seed)
        for (const std::string& f : reference::randomScene(seed).features) ++count[f];
    EXPECT_GE(count["shadows"], 100);
    for (const char* f : {"shadows:directional", "shadows:point", "shadows:spot", "shadows:no_cast", "shadows:no_receive", "shadows:ground",
                          "shadows:self_torus", "shadows:self_house", "shadows:self_cube", "shadows:gouraud", "shadows:flat", "shadows:toon"})
        EXPECT_GE(count[f], 10) << f;
}

TEST(DifferentialTest, ANeighbourhoodWithTwoShadowDecisionsIsAnEdge) {
    // Conformance, version 1.2: one triangle everywhere, but the light's decision changes between
    // columns 2 and 3: the pixels on either side of that line are edges, the rest interior.
    reference::Result r;
    r.image.width = 6, r.image.height = 3;
    r.triangle.assign(18, 0);
    r.shadowed.assign(18, 0);
    for (int y = 0; y < 3; ++y)
        for (int x = 3; x < 6; ++x) r.shadowed[size_t(y) * 6 + x] = 2;
    auto interior = reference::interiorOf(r, true);
    EXPECT_TRUE(interior(1, 1));
    EXPECT_FALSE(interior(2, 1));
    EXPECT_FALSE(interior(3, 1));
    EXPECT_TRUE(interior(4, 1));
}

TEST(DifferentialTest, ShrinkingKeepsTheFailureAndRemovesTheRest) {
    // "Fails" while some object uses a torus mesh: the shrunk scene keeps one such object and little else.
    nlohmann::json scene = nlohmann::json::parse(R"({"version": 1, "shading": "toon", "lights": [{"type": "ambient"}, {"type": "point", "position": [1, 2, 3]}],
        "materials": {"m": {"diffuse": [1, 0, 0], "shininess": 4}}, "meshes": {"a": {"primitive": "sphere"}, "t": {"primitive": "torus", "slices": 12}},
        "objects": [{"mesh": "a", "material": "m"}, {"mesh": "t", "material": "m", "transform": {"translate": [1, 0, 0]}}, {"mesh": "a"}]})");
    auto fails = [](const nlohmann::json& s) {
        for (const auto& o : s["objects"])
            if (o["mesh"] == "t") return true;
        return false;
    };
    nlohmann::json small = reference::shrink(scene, fails);
    EXPECT_TRUE(fails(small));
    EXPECT_EQ(small["objects"].size(), 1u) << small.dump();
    EXPECT_EQ(small["objects"][0], (nlohmann::json{{"mesh", "t"}})) << small.dump();
    EXPECT_FALSE(small.contains("shading")) << small.dump();
    EXPECT_FALSE(small["meshes"]["t"].contains("slices")) << small.dump();
    EXPECT_TRUE(parseScene(small.dump()).ok());
}

TEST(DifferentialTest, AboutOneSceneInEightAsksForSixteenBitsAndOneInEightForTheUvBuffer) {
    int deep = 0, uv = 0;
    for (uint64_t seed = 1; seed <= 300; ++seed) {
        auto random = reference::randomScene(seed);
        const nlohmann::json& output = random.scene["output"];
        bool d = random.features.count("bit_depth:16") > 0, u = random.features.count("buffer:uv") > 0;
        bool ids = random.features.count("buffer:object_id") > 0; // instance scenes ask for it too
        EXPECT_EQ(d, output.value("bit_depth", 8) == 16) << "seed " << seed;
        EXPECT_EQ(u || ids, output.contains("buffers")) << "seed " << seed;
        if (output.contains("buffers")) {
            nlohmann::json expected = nlohmann::json::array({"color"});
            if (ids) expected.push_back("object_id");
            if (u) expected.push_back("uv");
            EXPECT_EQ(output["buffers"], expected) << "seed " << seed;
        }
        deep += d, uv += u;
    }
    // 37.5 of 300 expected each (measured: 50 at 16 bits, 36 with the uv buffer).
    EXPECT_GE(deep, 20);
    EXPECT_LE(deep, 60);
    EXPECT_GE(uv, 20);
    EXPECT_LE(uv, 60);
}

namespace {

// A 16-bit image of `channels` channels, every sample `level`.
Image image16(int width, int height, int channels, uint16_t level) {
    Image image{width, height, channels, std::vector<uint8_t>(size_t(width) * height * channels * 2), 16};
    for (size_t k = 0; k < image.pixels.size(); k += 2) image.pixels[k] = uint8_t(level >> 8), image.pixels[k + 1] = uint8_t(level);
    return image;
}

void setSample16(Image& image, int x, int y, int c, uint16_t level) {
    uint8_t* p = image.pixels.data() + (size_t(y) * image.width + x) * image.pixelBytes() + 2 * size_t(c);
    p[0] = uint8_t(level >> 8), p[1] = uint8_t(level);
}

// A reference result of one triangle over a width × height image.
reference::Result oneTriangle(int width, int height, int channels, int bitDepth) {
    reference::Result r;
    r.image = Image{width, height, channels, {}, bitDepth};
    const size_t pixels = size_t(width) * height;
    r.triangle.assign(pixels, 0);
    r.object.assign(pixels, 0);
    r.tie.assign(pixels, false);
    r.low.assign(pixels * size_t(channels), 0);
    r.high.assign(pixels * size_t(channels), 0);
    return r;
}

} // namespace

TEST(DifferentialTest, SixteenBitColourIsComparedInItsOwnLevels) {
    // One interior pixel, (1, 1), accepting [1000, 1200] in 16-bit levels, checked within 8.
    reference::Result r = oneTriangle(3, 3, 3, 16);
    std::fill(r.low.begin(), r.low.end(), 1000);
    std::fill(r.high.begin(), r.high.end(), 1200);
    auto c = reference::conformance(image16(3, 3, 3, 1208), r, true, 8);
    EXPECT_TRUE(c.error.empty()) << c.error;
    EXPECT_EQ(c.pixels, 1u);
    EXPECT_EQ(c.over, 0u);
    EXPECT_EQ(c.worst, 8);
    Image low = image16(3, 3, 3, 1100);
    setSample16(low, 1, 1, 2, 991);
    c = reference::conformance(low, r, true, 8);
    EXPECT_EQ(c.over, 1u);
    EXPECT_EQ(c.worst, 9);
    // An 8-bit image for a 16-bit reference is a failure, not a comparison of unlike levels.
    c = reference::conformance(Image{3, 3, 3, std::vector<uint8_t>(27, 4)}, r, true, 8);
    EXPECT_EQ(c.over, 1u);
    EXPECT_FALSE(c.error.empty());
}

TEST(DifferentialTest, TheUvBufferIsComparedWhereUAndVCrossNoInteger) {
    // u′ = 0.75 + 0.05·x crosses 1 at x = 5: the neighbourhoods of x = 4 and 5 are left out;
    // v′ = 2.5 everywhere; x = 1..3 on row 1 are compared.
    reference::Result r = oneTriangle(7, 3, 4, 8);
    r.uv.resize(2 * 21);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 7; ++x) r.uv[2 * size_t(y * 7 + x)] = 0.75 + 0.05 * x, r.uv[2 * size_t(y * 7 + x) + 1] = 2.5;
    Image expected = reference::bufferImage(r, Buffer::Uv, 7, 3);
    ASSERT_EQ(expected.sample16(3, 1, 0), uint16_t(std::floor(65535 * 0.9 + 0.5)));
    ASSERT_EQ(expected.sample16(3, 1, 1), 32768);
    ASSERT_EQ(expected.sample16(3, 1, 2), 65535);
    auto c = reference::uvConformance(expected, r);
    EXPECT_EQ(c.image, "uv");
    EXPECT_EQ(c.pixels, 3u);
    EXPECT_EQ(c.over, 0u);
    Image wrapped = expected;
    setSample16(wrapped, 5, 1, 0, 65535); // fract(1.0) read as 1: where u′ crosses 1, either conforms
    setSample16(wrapped, 2, 1, 1, 32770); // 2 levels off: within the rule
    EXPECT_EQ(reference::uvConformance(wrapped, r).over, 0u);
    Image off = expected;
    setSample16(off, 3, 1, 0, uint16_t(expected.sample16(3, 1, 0) + 3));
    c = reference::uvConformance(off, r);
    EXPECT_EQ(c.over, 1u);
    EXPECT_EQ(c.firstX, 3);
    Image uncovered = expected;
    setSample16(uncovered, 1, 1, 2, 0); // B is 65535 on objects
    EXPECT_EQ(reference::uvConformance(uncovered, r).over, 1u);
    EXPECT_EQ(reference::uvConformance(image16(7, 3, 1, 0), r).over, 1u) << "a grey image is not the uv buffer";
}
