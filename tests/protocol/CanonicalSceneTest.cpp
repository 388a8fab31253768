// canonicalSceneJson (protocol/CanonicalScene.cpp): one text per scene, whatever its spelling, so
// that the ETag and the response cache see one scene; any change of meaning changes the text.
#include "protocol/CanonicalScene.h"
#include "protocol/SceneParser.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>

using namespace trompe;

namespace {

const std::string minimal = R"({"version": 1, "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball"}]})";

std::string canonical(const std::string& text) {
    ParseResult r = parseScene(text);
    EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].detail) << "\n" << text;
    return r.ok() ? canonicalSceneJson(*r.value) : std::string();
}

// The minimal scene with `members` at the top level and `object` in its one object.
std::string scene(const std::string& members, const std::string& object = "") {
    return R"({"version": 1, "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball")" + object + "}]" + members + "}";
}

} // namespace

TEST(CanonicalSceneTest, EveryDefaultIsWrittenOutAndKeyOrderAndNumberSpellingDoNotMatter) {
    std::string a = canonical(minimal);
    EXPECT_EQ(a, canonical(R"({"objects": [{"mesh": "ball", "cull": "none"}], "meshes": {"ball": {"primitive": "sphere", "slices": 64.0}},
                              "version": 1, "output": {"width": 512}, "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]},
                              {"type": "point", "position": [3, 3, 5]}], "materials": {}})"));
    EXPECT_NE(a, canonical(scene(R"(, "output": {"width": 511})")));
    EXPECT_NE(a, canonical(R"({"version": 1, "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball"}], "lights": []})"));
    // Large contents count by digest: one changed position changes the text.
    std::string t0 = canonical(R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,0]}}, "objects": [{"mesh": "t"}]})");
    std::string t1 = canonical(R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,0.5]}}, "objects": [{"mesh": "t"}]})");
    EXPECT_NE(t0, t1);
    EXPECT_LT(t0.size(), 2000u) << "arrays by digest";
}

TEST(CanonicalSceneTest, DefaultsThatDependOnOtherValuesAreWrittenAsTheyResolve) {
    // The toon shadow defaults to 0.4 × diffuse, the ambient colour to the diffuse.
    const std::string material = R"(, "materials": {"m": {"diffuse": [0.5, 0.25, 1]}})";
    std::string implicit = canonical(scene(R"(, "shading": "toon")" + material, R"(, "material": "m")"));
    EXPECT_EQ(implicit, canonical(scene(R"(, "shading": "toon", "materials": {"m": {"diffuse": [0.5, 0.25, 1], "ambient": [0.5, 0.25, 1],
        "toon": {"shadow": [0.2, 0.1, 0.4]}}})",
                                        R"(, "material": "m")")));
    EXPECT_NE(implicit, canonical(scene(R"(, "shading": "toon", "materials": {"m": {"diffuse": [0.5, 0.25, 1], "toon": {"shadow": [0.2, 0.1, 0.5]}}})",
                                        R"(, "material": "m")")));
    // An object's shading defaults to the scene's: resolved into each object, the scene's own is
    // no longer part of the text; another resolved shading is.
    std::string flat = canonical(scene(R"(, "shading": "flat")"));
    EXPECT_EQ(flat, canonical(scene(R"(, "shading": "flat")", R"(, "shading": "flat")")));
    EXPECT_EQ(flat, canonical(scene(R"(, "shading": "phong")", R"(, "shading": "flat")")));
    EXPECT_NE(flat, canonical(scene(R"(, "shading": "flat")", R"(, "shading": "gouraud")")));
}

TEST(CanonicalSceneTest, NamesAreMeaningEvenWhereNoPixelChanges) {
    const std::string cube = R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": )";
    std::string named = canonical(cube + R"([{"name": "a", "mesh": "b"}]})");
    EXPECT_NE(named, canonical(cube + R"([{"mesh": "b"}]})"));
    EXPECT_NE(named, canonical(cube + R"([{"name": "c", "mesh": "b"}]})"));
}

// Format 1.2's shadow keys change the text where they change the render, and a version 1 scene
// (or one spelling the defaults) keeps its text, so its ETag and cached answers stay.
TEST(CanonicalSceneTest, ShadowKeysCountOnlyWhereTheyAreNotTheDefault) {
    std::string plain = canonical(minimal);
    EXPECT_EQ(plain, canonical(scene("", R"(, "cast_shadows": true, "receive_shadows": true)")));
    EXPECT_EQ(plain, canonical(R"({"version": 1.2, "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball"}]})"));
    EXPECT_EQ(plain,
              canonical(scene(R"(, "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": [3, 3, 5], "shadows": false}])")));
    std::string shadowed =
        canonical(scene(R"(, "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": [3, 3, 5], "shadows": true}])"));
    std::string noCast = canonical(scene("", R"(, "cast_shadows": false)"));
    std::string noReceive = canonical(scene("", R"(, "receive_shadows": false)"));
    EXPECT_NE(plain, shadowed);
    EXPECT_NE(plain, noCast);
    EXPECT_NE(plain, noReceive);
    EXPECT_NE(noCast, noReceive);
    EXPECT_TRUE(nlohmann::json::accept(noCast));
    EXPECT_TRUE(nlohmann::json::accept(noReceive));
}

TEST(CanonicalSceneTest, AlphaKeysCountOnlyWhereTheModeReadsThem) {
    std::string plain = canonical(minimal);
    auto withMaterial = [](const std::string& m) {
        return R"({"version": 1.2, "meshes": {"ball": {"primitive": "sphere"}}, "materials": {"m": )" + m +
               R"(}, "objects": [{"mesh": "ball", "material": "m"}]})";
    };
    std::string opaque = canonical(withMaterial("{}"));
    EXPECT_EQ(opaque, canonical(withMaterial(R"({"alpha_mode": "opaque", "opacity": 0.3, "alpha_cutoff": 0.2})")));
    EXPECT_NE(opaque, canonical(withMaterial(R"({"alpha_mode": "blend", "opacity": 0.3})")));
    EXPECT_NE(canonical(withMaterial(R"({"alpha_mode": "mask", "alpha_cutoff": 0.2})")), canonical(withMaterial(R"({"alpha_mode": "mask"})")));
    EXPECT_EQ(canonical(withMaterial(R"({"alpha_mode": "blend", "alpha_cutoff": 0.2})")), canonical(withMaterial(R"({"alpha_mode": "blend"})")));
    EXPECT_NE(plain, opaque);
}

TEST(CanonicalSceneTest, BitDepthCountsOnlyWhereNotTheDefault) {
    std::string plain = canonical(minimal);
    EXPECT_EQ(plain, canonical(scene(R"(, "output": {"bit_depth": 8})")));
    EXPECT_NE(plain, canonical(scene(R"(, "output": {"bit_depth": 16})")));
    EXPECT_NE(canonical(scene(R"(, "output": {"buffers": ["color", "uv"]})")), canonical(scene(R"(, "output": {"buffers": ["color", "normal"]})")));
}
