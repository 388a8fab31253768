// The CPU reference itself, against values worked out by hand from SCENE-FORMAT.md's formulas.
#include "protocol/SceneParser.h"
#include "renderer/reference/ReferenceRenderer.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace trompe;

namespace {
Scene sceneFrom(const std::string& json) {
    ParseResult r = parseScene(json);
    EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].detail);
    return *r.scene;
}
} // namespace

TEST(ReferenceTest, PointLightWithAttenuationAndPhongSpecular) {
    Scene s = sceneFrom(R"({"version": 1, "lights": [{"type": "point", "position": [0, 0, 2], "attenuation": [1, 0.5, 0.25], "ambient": [0.1, 0.2, 0.3]}],
        "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})");
    double P[3] = {0, 0, 0}, N[3] = {0, 0, 1}, V[3] = {0, 0, 1};
    auto sums = reference::lightAt(s, 32, P, N, V);
    double att = 1 / (1 + 0.5 * 2 + 0.25 * 4); // d = 2
    EXPECT_DOUBLE_EQ(sums.diffuse[0], att);
    EXPECT_DOUBLE_EQ(sums.specular[0], att); // R = V: (R·V)^32 = 1
    EXPECT_DOUBLE_EQ(sums.ambient[1], att * 0.2);
}

TEST(ReferenceTest, SpotConeExponentAndShininessZero) {
    Scene s = sceneFrom(R"({"version": 1, "lights": [{"type": "spot", "position": [0, 0, 1], "direction": [0, 0, -1], "cutoff": 30, "exponent": 2}],
        "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})");
    double N[3] = {0, 0, 1}, V[3] = {0, 0, 1};
    // At 20° off axis: inside the cone, spot = cos²20°; N·L = cos 20°.
    double t = std::tan(20 * M_PI / 180);
    double inside[3] = {t, 0, 0};
    auto a = reference::lightAt(s, 0, inside, N, V);
    double c = std::cos(20 * M_PI / 180), d = 1 / c;
    EXPECT_NEAR(a.diffuse[0], c * c * c, 1e-12);
    EXPECT_NEAR(a.specular[0], c * c, 1e-12) << "shininess 0: 0⁰ = 1 wherever N·L > 0";
    (void)d;
    // At 40°: outside the cone, no light.
    double outside[3] = {std::tan(40 * M_PI / 180), 0, 0};
    EXPECT_EQ(reference::lightAt(s, 0, outside, N, V).diffuse[0], 0);
}

TEST(ReferenceTest, BlinnAndNoSpecularBelowTheHorizon) {
    Scene s = sceneFrom(R"({"version": 1, "specular_model": "blinn", "lights": [{"type": "directional", "direction": [-1, 0, -1]}],
        "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})");
    double P[3] = {0, 0, 0}, N[3] = {0, 0, 1}, V[3] = {0, 0, 1};
    auto sums = reference::lightAt(s, 10, P, N, V);
    double halfAngle = std::cos(22.5 * M_PI / 180);
    EXPECT_NEAR(sums.diffuse[0], std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(sums.specular[0], std::pow(halfAngle, 10), 1e-12);
    double down[3] = {0, 0, -1};
    auto below = reference::lightAt(s, 10, P, down, V);
    EXPECT_EQ(below.diffuse[0], 0);
    EXPECT_EQ(below.specular[0], 0);
}

TEST(ReferenceTest, AnalyticSphereCentrePixel) {
    // Unlit-free check of the whole pipeline: the centre pixel of a sphere lit from the eye is
    // Kd·1 + Ka·ambient + Ks, quantised ⌊255c + ½⌋.
    Scene s = sceneFrom(R"({"version": 1, "output": {"width": 33, "height": 33},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "directional", "direction": [0, 0, -1]}],
        "materials": {"m": {"diffuse": [0.5, 0.25, 0.1], "specular": [0.2, 0.2, 0.2]}},
        "meshes": {"b": {"primitive": "sphere"}}, "objects": [{"mesh": "b", "material": "m"}]})");
    auto r = reference::render(s, {.analyticSpheres = true});
    const uint8_t* c = r.image.at(16, 16);
    EXPECT_EQ(c[0], uint8_t(std::floor(255 * (0.5 + 0.05 + 0.2) + 0.5)));
    EXPECT_EQ(c[1], uint8_t(std::floor(255 * (0.25 + 0.025 + 0.2) + 0.5)));
    EXPECT_EQ(c[3], 255);
    EXPECT_EQ(r.image.at(0, 0)[3], 255); // background alpha 1
    EXPECT_EQ(r.triangle[0], -1);
}
