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

TEST_F(DifferentialGLTest, ThreeHundredRandomScenesConform) {
    size_t compared = 0;
    std::set<std::string> features;
    for (uint64_t seed = 1; seed <= 300; ++seed) {
        auto random = reference::randomScene(seed);
        features.insert(random.features.begin(), random.features.end());
        Scene scene = trompe::testing::sceneFrom(random.scene.dump());
        Image gl = render(scene);
        reference::Result ref = reference::render(scene);
        auto c = reference::conformance(gl, ref);
        compared += c.pixels;
        EXPECT_EQ(c.over, 0u) << "seed " << seed << ": " << c.over << " of " << c.pixels << " pixels off by more than 1 level (first at " << c.firstX << ","
                              << c.firstY << "; `bench/differential --seed " << seed << " --scenes 1 --out DIR` saves it shrunk)\n"
                              << random.scene.dump().substr(0, 2000);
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
