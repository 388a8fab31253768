// The resolve step (protocol/Resolve.h): each default of the format that depends on other data,
// as SCENE-FORMAT.md states it.
#include "protocol/Resolve.h"
#include "protocol/SceneParser.h"

#include <gtest/gtest.h>

using namespace trompe;

namespace {

Scene parsed(const std::string& json) {
    ParseResult r = parseScene(json);
    EXPECT_TRUE(r.ok()) << json;
    return r.ok() ? std::move(*r.value) : Scene{};
}

} // namespace

TEST(ResolveTest, AnObjectsShadingIsItsOwnElseTheScenes) {
    Scene scene = parsed(R"({"version": 1, "shading": "gouraud", "meshes": {"m": {"primitive": "cube"}},
                            "objects": [{"mesh": "m"}, {"mesh": "m", "shading": "toon"}]})");
    ResolvedScene r = resolve(scene);
    ASSERT_EQ(r.objects.size(), 2u);
    EXPECT_EQ(r.objects[0].shading, ShadingMode::Gouraud);
    EXPECT_EQ(r.objects[1].shading, ShadingMode::Toon);
    EXPECT_EQ(resolve(parsed(R"({"version": 1, "meshes": {"m": {"primitive": "cube"}}, "objects": [{"mesh": "m"}]})")).objects[0].shading, ShadingMode::Phong);
}

TEST(ResolveTest, AmbientAndToonShadowFollowTheDiffuseUnlessGiven) {
    Scene scene = parsed(R"({"version": 1, "meshes": {"m": {"primitive": "cube"}},
                            "materials": {"red": {"diffuse": [1, 0.5, 0.25]},
                                          "given": {"diffuse": [1, 0.5, 0.25], "ambient": [0.1, 0.2, 0.3], "toon": {"shadow": [0, 0, 1]}}},
                            "objects": [{"mesh": "m", "material": "red"}, {"mesh": "m", "material": "given"}, {"mesh": "m"}]})");
    ResolvedScene r = resolve(scene);
    EXPECT_EQ(r.objects[0].materialDefaults.ambient, (Vec3{1, 0.5, 0.25}));
    EXPECT_EQ(r.objects[0].materialDefaults.toonShadow, (Vec3{0.4, 0.2, 0.1}));
    EXPECT_EQ(r.objects[1].materialDefaults.ambient, (Vec3{0.1, 0.2, 0.3}));
    EXPECT_EQ(r.objects[1].materialDefaults.toonShadow, (Vec3{0, 0, 1}));
    // No material: the default one (diffuse 0.8 grey).
    EXPECT_EQ(r.objects[2].material->diffuse, (Vec3{0.8, 0.8, 0.8}));
    EXPECT_EQ(r.objects[2].materialDefaults.ambient, (Vec3{0.8, 0.8, 0.8}));
    EXPECT_NEAR(r.objects[2].materialDefaults.toonShadow[0], 0.32, 1e-15);
    EXPECT_EQ(r.materials.at("red").ambient, (Vec3{1, 0.5, 0.25}));
}

TEST(ResolveTest, TheUvMappingOmittedIsGivenOnAMeshWithUvsElseSpherical) {
    Scene scene = parsed(R"({"version": 1, "textures": {"t": {"source": {"checker": {}}}}, "materials": {"m": {"texture": "t"}},
        "meshes": {"ball": {"primitive": "sphere"}, "house": {"primitive": "house"},
                   "bare": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0]},
                   "uvs": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "uvs": [0, 0, 1, 0, 0, 1]}},
        "objects": [{"mesh": "ball", "material": "m"}, {"mesh": "house", "material": "m"}, {"mesh": "bare", "material": "m"},
                    {"mesh": "uvs", "material": "m"}, {"mesh": "uvs", "material": "m", "uv_mapping": {"type": "planar", "axis": "x"}},
                    {"mesh": "house", "material": "m", "uv_mapping": {"axis": "z"}}]})");
    ResolvedScene r = resolve(scene);
    EXPECT_EQ(r.objects[0].uvMapping.type, UvMappingType::Given);
    EXPECT_EQ(r.objects[1].uvMapping.type, UvMappingType::Spherical) << "the house has no natural uvs";
    EXPECT_EQ(r.objects[2].uvMapping.type, UvMappingType::Spherical);
    EXPECT_EQ(r.objects[3].uvMapping.type, UvMappingType::Given);
    EXPECT_EQ(r.objects[4].uvMapping.type, UvMappingType::Planar);
    EXPECT_EQ(r.objects[4].uvMapping.axis, Axis::X);
    EXPECT_EQ(r.objects[5].uvMapping.type, UvMappingType::Spherical) << "type omitted, the rest kept";
    EXPECT_EQ(r.objects[5].uvMapping.axis, Axis::Z);
}

TEST(ResolveTest, ATextureAppliesInEveryModeButNormals) {
    Scene scene = parsed(R"({"version": 1, "textures": {"t": {"source": {"checker": {}}}}, "materials": {"tex": {"texture": "t"}, "plain": {}},
        "meshes": {"m": {"primitive": "cube"}},
        "objects": [{"mesh": "m", "material": "tex"}, {"mesh": "m", "material": "tex", "shading": "normals"},
                    {"mesh": "m", "material": "tex", "shading": "unlit"}, {"mesh": "m", "material": "plain"}]})");
    ResolvedScene r = resolve(scene);
    EXPECT_TRUE(r.objects[0].textured);
    EXPECT_FALSE(r.objects[1].textured);
    EXPECT_TRUE(r.objects[2].textured);
    EXPECT_FALSE(r.objects[3].textured);
}

TEST(ResolveTest, NormalsAreComputedExactlyWhenTheMeshHasNoneUnlessSaid) {
    Scene scene = parsed(R"({"version": 1, "meshes": {
        "ball": {"primitive": "sphere"}, "smoothed": {"primitive": "cube", "compute_normals": true},
        "bare": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0]},
        "given": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "normals": [0, 0, 1, 0, 0, 1, 0, 0, 1]},
        "kept": {"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "compute_normals": false},
        "file": {"format": "stl", "data": "solid x\nendsolid x\n"}},
        "objects": [{"mesh": "ball"}]})");
    ResolvedScene r = resolve(scene);
    EXPECT_FALSE(r.meshes.at("ball").computeNormals);
    EXPECT_TRUE(r.meshes.at("smoothed").computeNormals);
    EXPECT_TRUE(r.meshes.at("bare").computeNormals);
    EXPECT_FALSE(r.meshes.at("given").computeNormals);
    EXPECT_FALSE(r.meshes.at("kept").computeNormals);
    EXPECT_TRUE(r.meshes.at("file").file);
    EXPECT_FALSE(r.meshes.at("file").computeNormals) << "not known before the file is read (it is then an inline mesh)";
}

TEST(ResolveTest, TheBudgetCountsEachVisibleMeshOnce) {
    Scene scene = parsed(R"({"version": 1, "meshes": {"ball": {"primitive": "sphere", "slices": 8, "stacks": 4}, "house": {"primitive": "house"},
                                                     "hidden": {"primitive": "cube"}},
                            "objects": [{"mesh": "ball"}, {"mesh": "ball"}, {"mesh": "house"}, {"mesh": "hidden", "visible": false}]})");
    ResolvedScene r = resolve(scene);
    EXPECT_EQ(r.meshes.at("ball").triangles, 2u * 8 * 4 - 2 * 8);
    EXPECT_EQ(r.meshes.at("house").triangles, 16u);
    EXPECT_EQ(r.visibleTriangles, 48u + 16u);
    EXPECT_EQ(visibleTriangles(scene), r.visibleTriangles);
}
