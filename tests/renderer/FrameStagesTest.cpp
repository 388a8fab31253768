// The GL renderer's stages that need no context (renderer/gl/): colour conversion, the shader
// feature set that keys the program cache, the vertex layout, the render cache's LRU rule.
#include "protocol/SceneParser.h"
#include "renderer/FramePlan.h"
#include "renderer/gl/ColorConversion.h"
#include "renderer/gl/MeshUpload.h"
#include "renderer/gl/RenderCache.h"
#include "renderer/gl/ShaderFeatures.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <set>
#include <string>
#include <vector>

using namespace trompe;

namespace {

std::optional<Scene> parsed(const std::string& json) {
    ParseResult r = parseScene(json);
    EXPECT_TRUE(r.ok()) << json;
    return r.value;
}

} // namespace

TEST(ColorConversionTest, QuantiseRoundsHalfUpAndSrgbHasItsLinearSegment) {
    EXPECT_EQ(gl::quantize(0.5 / 255), 1);
    EXPECT_EQ(gl::quantize(0.4999 / 255), 0);
    EXPECT_EQ(gl::quantize(0.5), 128);
    EXPECT_EQ(gl::quantize(-1), 0);
    EXPECT_EQ(gl::quantize(2), 255);
    EXPECT_DOUBLE_EQ(gl::srgbEncode(0.002), 12.92 * 0.002);
    EXPECT_NEAR(gl::srgbEncode(0.5), 0.735356983, 1e-9); // 1.055·0.5^(1/2.4) − 0.055
    EXPECT_NEAR(gl::srgbEncode(1.0), 1.0, 1e-12);
    EXPECT_EQ(gl::outputLevel(0.5, ColorSpace::Linear), 128);
    EXPECT_EQ(gl::outputLevel(0.5, ColorSpace::Srgb), 188);
}

TEST(ColorConversionTest, ByteRowsKeepTheirBytes) {
    const uint8_t rgba[] = {1, 2, 3, 4, 5, 6, 7, 8};
    uint8_t rgb[6], out[8];
    gl::convertByteRow(rgba, 2, 3, rgb);
    EXPECT_EQ(std::vector<uint8_t>(rgb, rgb + 6), (std::vector<uint8_t>{1, 2, 3, 5, 6, 7}));
    gl::convertByteRow(rgba, 2, 4, out);
    EXPECT_EQ(std::vector<uint8_t>(out, out + 8), std::vector<uint8_t>(rgba, rgba + 8));
}

TEST(ColorConversionTest, ACoverageByteRowPaintsTheBackgroundWhereNothingCovers) {
    const uint8_t rgba[] = {10, 20, 30, 255, 0, 0, 0, 0, 200, 100, 50, 255};
    const uint8_t background[] = {26, 230, 77, 128};
    uint8_t out4[12], out3[9];
    gl::convertCoverageByteRow(rgba, 3, 4, background, out4);
    EXPECT_EQ(std::vector<uint8_t>(out4, out4 + 12), (std::vector<uint8_t>{10, 20, 30, 255, 26, 230, 77, 128, 200, 100, 50, 255}));
    gl::convertCoverageByteRow(rgba, 3, 3, background, out3);
    EXPECT_EQ(std::vector<uint8_t>(out3, out3 + 9), (std::vector<uint8_t>{10, 20, 30, 26, 230, 77, 200, 100, 50}));
}

// The features of the first object of a scene, as the colour pass computes them.
gl::ShaderFeatures featuresOf(const std::string& json) {
    auto scene = parsed(json);
    if (!scene) return {};
    MeshCache meshes = buildMeshes(*scene);
    FramePlan plan = planFrame(*scene, meshes);
    if (plan.objects.empty()) return ADD_FAILURE() << "nothing visible: " << json, gl::ShaderFeatures{};
    const ResolvedScene resolved = resolve(*scene);
    const PlannedObject& first = plan.objects.front();
    return gl::colorFeatures(*scene, resolved, plan, first, gl::texturingOf(resolved.objects[first.index]));
}

TEST(ShaderFeaturesTest, ShadersCompileOnlyWhatTheSceneUses) {
    // S1: one unattenuated point light, a specular Phong material: no attenuation, spot or directional code.
    gl::ShaderFeatures s1 = featuresOf(R"({"version": 1, "lights": [{"type": "point", "position": [3, 3, 5]}],
        "materials": {"m": {"specular": [1, 1, 1], "shininess": 32}}, "meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s", "material": "m"}]})");
    EXPECT_EQ(s1.defines(), "#define SHADING_PHONG\n#define NUM_LIGHTS 1\n#define HAS_SPECULAR\n#define ALL_POSITIONAL\n");
    // The same at 1e25 units: directions are normalised with scaling (FramePlan::plainDirections).
    gl::ShaderFeatures huge = featuresOf(R"({"version": 1, "camera": {"eye": [0, 0, 5e25], "target": [0, 0, 0], "up": [0, 1, 0]},
        "lights": [{"type": "point", "position": [3e25, 3e25, 5e25]}], "materials": {"m": {"specular": [1, 1, 1], "shininess": 32}},
        "meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s", "material": "m", "transform": {"scale": [1e25, 1e25, 1e25]}}]})");
    EXPECT_EQ(huge.defines(), "#define SHADING_PHONG\n#define NUM_LIGHTS 1\n#define HAS_SPECULAR\n#define ALL_POSITIONAL\n#define SAFE_DIRECTIONS\n");
    // Toon ignores the specular term; a directional light is neither attenuated nor positional.
    gl::ShaderFeatures toon = featuresOf(R"({"version": 1, "shading": "toon", "lights": [{"type": "directional", "direction": [0, 0, -1]}],
        "materials": {"m": {"specular": [1, 1, 1]}}, "meshes": {"s": {"primitive": "sphere"}}, "objects": [{"mesh": "s", "material": "m"}]})");
    EXPECT_EQ(toon.defines(), "#define SHADING_TOON\n#define NUM_LIGHTS 1\n#define ALL_DIRECTIONAL\n");
    // Unlit runs no light code at all; a texture mapped per fragment names its mapping and axis.
    gl::ShaderFeatures unlit =
        featuresOf(R"({"version": 1, "shading": "unlit", "lights": [{"type": "spot", "position": [0, 0, 5], "direction": [0, 0, -1], "cutoff": 30}],
        "textures": {"t": {"source": {"checker": {}}}}, "materials": {"m": {"texture": "t", "combine": "decal"}},
        "meshes": {"s": {"primitive": "cube"}}, "objects": [{"mesh": "s", "material": "m", "uv_mapping": {"type": "cylindrical", "axis": "z"}}]})");
    EXPECT_EQ(unlit.lights, 0);
    EXPECT_TRUE(unlit.has(gl::ShaderFlag::SpotLights)) << "the light code's flags describe the scene's lights; NUM_LIGHTS 0 compiles them out";
    EXPECT_TRUE(unlit.has(gl::ShaderFlag::FaceAttributes)) << "cylindrical mapping needs the face normal";
    EXPECT_EQ(unlit.mapping, UvMappingType::Cylindrical);
    EXPECT_EQ(unlit.axis, Axis::Z);
    EXPECT_NE(unlit.defines().find("#define COMBINE_DECAL\n"), std::string::npos);
    EXPECT_NE(unlit.defines().find("#define MAPPING_FRAGMENT\n#define MAPPING_CYLINDRICAL\n#define MAPPING_AXIS 2\n"), std::string::npos);
    // The object-depth pass is its own program, whatever its text.
    EXPECT_EQ(gl::objectDepthFeatures(false, true).defines(), "");
    EXPECT_EQ(gl::objectDepthFeatures(true, true).defines(), "#define WRITE_NORMAL\n#define FACE_NORMAL\n");
    EXPECT_NE(gl::objectDepthFeatures(false, false), gl::ShaderFeatures{}) << "the colour pass with no features and the object-depth pass share no program";
}

TEST(ShaderFeaturesTest, TwoFeatureSetsAreEqualExactlyWhenTheirShaderTextIs) {
    // The cache's key is the typed set; two sets that compile the same text must be one program,
    // and two different texts never one. Over shading modes × textures × mappings × lights.
    std::vector<gl::ShaderFeatures> corpus;
    const char* lights[] = {R"([])", R"([{"type": "point", "position": [3, 3, 5], "attenuation": [1, 0.1, 0]}])",
                            R"([{"type": "directional", "direction": [0, -1, -1], "ambient": [0.1, 0.1, 0.1]}])"};
    const char* shadings[] = {"flat", "gouraud", "phong", "toon", "unlit", "normals"};
    const char* mappings[] = {"", R"(, "uv_mapping": {"type": "planar"})", R"(, "uv_mapping": {"type": "spherical", "evaluate": "vertex"})",
                              R"(, "uv_mapping": {"type": "box", "axis": "y"})"};
    for (const char* light : lights)
        for (const char* shading : shadings)
            for (const char* mapping : mappings)
                for (bool textured : {false, true}) {
                    std::string material = textured ? R"({"texture": "t", "combine": "blend"})" : R"({"specular": [0.5, 0.5, 0.5]})";
                    corpus.push_back(featuresOf(std::string(R"({"version": 1, "shading": ")") + shading + R"(", "lights": )" + light +
                                                R"(, "textures": {"t": {"source": {"uv_grid": {}}}}, "materials": {"m": )" + material +
                                                R"(}, "meshes": {"s": {"primitive": "torus"}}, "objects": [{"mesh": "s", "material": "m")" + mapping + "}]}"));
                }
    for (bool normals : {false, true})
        for (bool flat : {false, true}) corpus.push_back(gl::objectDepthFeatures(normals, flat));
    std::set<std::string> texts;
    for (const gl::ShaderFeatures& a : corpus) {
        texts.insert((a.pass == gl::Pass::ObjectDepth ? "depth pass\n" : "") + a.defines());
        for (const gl::ShaderFeatures& b : corpus)
            if (a.pass == b.pass) {
                EXPECT_EQ(a == b, a.defines() == b.defines()) << a.defines() << "against\n" << b.defines();
            }
    }
    EXPECT_GT(texts.size(), 40u) << "the corpus covers many programs";
}

TEST(VertexLayoutTest, LayoutsWhoseCornerUvsDifferNeverShareAGpuMesh) {
    // The string key before the typed layout wrote the centre point with std::to_string (six
    // decimals): two objects of one mesh mapped per corner about centres 1e-7 apart shared a GPU
    // mesh, one drawn with the other's uvs.
    auto scene = parsed(R"({"version": 1, "textures": {"t": {"source": {"checker": {}}}}, "materials": {"m": {"texture": "t"}},
        "meshes": {"s": {"primitive": "sphere"}}, "objects": [
        {"mesh": "s", "material": "m", "uv_mapping": {"type": "spherical", "evaluate": "vertex", "center": [0, 0, 0]}},
        {"mesh": "s", "material": "m", "uv_mapping": {"type": "spherical", "evaluate": "vertex", "center": [1e-7, 0, 0]}},
        {"mesh": "s", "material": "m", "uv_mapping": {"type": "spherical", "evaluate": "vertex", "center": [0, 0, 0], "scale": [2, 2]}}]})");
    ASSERT_TRUE(scene);
    const ResolvedScene resolved = resolve(*scene);
    const gl::VertexLayout a = gl::texturingOf(resolved.objects[0]).layout, b = gl::texturingOf(resolved.objects[1]).layout;
    const gl::VertexLayout scaled = gl::texturingOf(resolved.objects[2]).layout;
    EXPECT_EQ(a.uvs, gl::UvSource::Corners);
    EXPECT_NE(a, b);
    EXPECT_NE(a.cacheKey(), b.cacheKey());
    EXPECT_EQ(a, scaled) << "scale and offset are uniforms: the vertices are the same";
    EXPECT_EQ(a.cacheKey(), scaled.cacheKey());
    gl::VertexLayout none;
    EXPECT_NE(none.cacheKey(), a.cacheKey());
    none.uvs = gl::UvSource::Given;
    EXPECT_NE(none.cacheKey(), gl::VertexLayout{}.cacheKey());
}

TEST(MeshUploadTest, VerticesAreInterleavedIndexedOrPerFaceWithFaceNormalAndCentroid) {
    auto scene = parsed(R"({"version": 1, "meshes": {"t": {"positions": [0, 0, 0, 2, 0, 0, 0, 2, 0], "indices": [0, 1, 2],
        "uvs": [0, 0, 1, 0, 0, 1], "colors": [1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 0.5]}}, "objects": [{"mesh": "t"}]})");
    ASSERT_TRUE(scene);
    auto mesh = buildMeshData(scene->meshes.at("t"));
    ASSERT_EQ(mesh->vertexCount(), 3u);
    gl::VertexLayout given;
    given.uvs = gl::UvSource::Given;
    gl::VertexData indexed = gl::interleave(*mesh, given);
    EXPECT_TRUE(indexed.indexed);
    ASSERT_EQ(indexed.stride, 12);
    ASSERT_EQ(indexed.floats.size(), 36u);
    // Vertex 1: position (2, 0, 0) less the mesh's origin, normal +z, colour green, uv (1, 0).
    const float* v1 = indexed.floats.data() + 12;
    EXPECT_FLOAT_EQ(v1[0] + float(mesh->origin[0]), 2.0f);
    EXPECT_FLOAT_EQ(v1[5], 1.0f);
    EXPECT_EQ(std::vector<float>(v1 + 6, v1 + 10), (std::vector<float>{0, 1, 0, 1}));
    EXPECT_EQ(std::vector<float>(v1 + 10, v1 + 12), (std::vector<float>{1, 0}));

    gl::VertexLayout face;
    face.faceAttributes = true;
    gl::VertexData flat = gl::interleave(*mesh, face);
    EXPECT_FALSE(flat.indexed);
    ASSERT_EQ(flat.stride, 18);
    ASSERT_EQ(flat.floats.size(), 54u);
    for (int c = 0; c < 3; ++c) {
        const float* v = flat.floats.data() + 18 * c;
        EXPECT_EQ(std::vector<float>(v + 10, v + 13), (std::vector<float>{0, 0, 1})) << "corner " << c << ": the face normal";
        EXPECT_NEAR(v[13] + mesh->origin[0], 2.0 / 3, 1e-6) << "corner " << c << ": the centroid";
        EXPECT_NEAR(v[14] + mesh->origin[1], 2.0 / 3, 1e-6);
        EXPECT_EQ(std::vector<float>(v + 16, v + 18), (std::vector<float>{0, 0})) << "no uvs asked for";
    }
    EXPECT_EQ(std::vector<float>(flat.floats.begin() + 36 + 6, flat.floats.begin() + 36 + 10), (std::vector<float>{0, 0, 1, 0.5f})) << "corner 2's colour";
}

TEST(RenderCacheTest, TheLeastRecentlyUsedGoFirstAndAKeyHasOneEntry) {
    gl::RenderCache cache;
    auto entry = [](size_t bytes) {
        gl::RenderCache::Entry e;
        e.bytes = bytes;
        return e;
    };
    cache.budget = 3 * (1000 + 1 + 128);
    cache.insert("a", entry(1000));
    cache.insert("b", entry(1000));
    cache.insert("c", entry(1000));
    EXPECT_EQ(cache.bytes(), 3u * 1129) << "an entry counts its key and 128 bytes of bookkeeping";
    cache.trim();
    EXPECT_EQ(cache.size(), 3u) << "at the budget, nothing goes";
    ASSERT_NE(cache.find("a"), nullptr); // a is now the most recent
    cache.insert("d", entry(1000));
    cache.trim();
    EXPECT_EQ(cache.find("b"), nullptr) << "b was the least recently used";
    EXPECT_NE(cache.find("a"), nullptr);
    EXPECT_EQ(cache.statsNow().evictions, 1u);
    cache.insert("a", entry(10)); // replaced, not added
    EXPECT_EQ(cache.size(), 3u);
    EXPECT_EQ(cache.bytes(), 2u * 1129 + 10 + 1 + 128);
    cache.budget = 0;
    cache.trim();
    EXPECT_EQ(cache.size(), 0u);
    EXPECT_EQ(cache.bytes(), 0u);
    EXPECT_EQ(cache.statsNow().evictions, 4u);
}
