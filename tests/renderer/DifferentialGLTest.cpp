// The differential test: random valid scenes across the format (support/Differential.h),
// rendered by Trompe and by the CPU reference, compared by the Conformance rule. Three hundred seeds
// here; bench/differential runs thousands and reports a pass rate per feature.
#include "protocol/SceneParser.h"
#include "support/Differential.h"
#include "support/GLFixture.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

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
