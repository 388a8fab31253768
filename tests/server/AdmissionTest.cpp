// Admission by cost (server/Admission.h): each contributor's estimate from the cost model, and
// the 422 that names the biggest by pointer and says the budget.
#include "server/Admission.h"
#include "protocol/SceneParser.h"
#include "server/RenderJob.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

using namespace trompe;

namespace {

Scene sceneOf(const std::string& text) {
    ParseResult r = parseScene(text);
    EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems.front().detail);
    return r.ok() ? *r.value : Scene{};
}

double itemBytes(const SceneCost& cost, const std::string& pointer) {
    for (const CostItem& item : cost.items)
        if (item.pointer == pointer) return item.bytes;
    return -1;
}

} // namespace

TEST(AdmissionTest, EachContributorFollowsTheCostModel) {
    Scene scene = sceneOf(R"({"version": 1, "output": {"width": 100, "height": 50, "samples": 4},
        "meshes": {"s": {"primitive": "sphere", "slices": 10, "stacks": 5}, "h": {"primitive": "house"}, "unused": {"primitive": "torus"}},
        "textures": {"c": {"source": {"checker": {"size": [64, 32]}}, "filter": "linear"},
                     "g": {"source": {"uv_grid": {"size": [16, 16]}}},
                     "x": {"source": {"texels": {"width": 2, "height": 1, "rgba8": [1,2,3,4,5,6,7,8]}}, "filter": "nearest"}},
        "materials": {"mc": {"texture": "c"}, "mg": {"texture": "g"}, "mx": {"texture": "x"}},
        "objects": [{"mesh": "s", "material": "mc"}, {"mesh": "h", "material": "mg"}, {"mesh": "s", "material": "mx"}]})");
    SceneCost cost = estimateCost(scene);
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/output"), 5000 * (CostModel::perPixelBase + 4 * CostModel::perSample8Bit));
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/meshes/s"), (2 * 10 * 5 - 2 * 10) * CostModel::perTriangle) << "counted once for two objects";
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/meshes/h"), 16 * CostModel::perTriangle) << "the house's 16 triangles";
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/meshes/unused"), -1) << "no visible object uses it";
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/textures/c"), 64 * 32 * CostModel::perProceduralTexel);
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/textures/g"), 16 * 16 * CostModel::perProceduralTexel * CostModel::mipFactor) << "trilinear by default";
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/textures/x"), 2 * CostModel::perEncodedTexel);
    double sum = 0;
    for (const CostItem& item : cost.items) sum += item.bytes;
    EXPECT_DOUBLE_EQ(cost.total, sum);
    for (size_t i = 1; i < cost.items.size(); ++i) EXPECT_GE(cost.items[i - 1].bytes, cost.items[i].bytes) << "biggest first";
}

// Every frame is 8-bit (sRGB is encoded per sample, transparency resolved by a shader): sRGB costs
// what linear does; the toon outline pass costs more.
TEST(AdmissionTest, SrgbCostsWhatLinearDoesAndToonsOutlinePassCostsMore) {
    double linear = estimateCost(sceneOf(R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})")).items.front().bytes;
    double srgb = itemBytes(
        estimateCost(sceneOf(R"({"version": 1, "output": {"color_space": "srgb"}, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})")),
        "/output");
    double toon =
        itemBytes(estimateCost(sceneOf(R"({"version": 1, "shading": "toon", "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})")), "/output");
    const double pixels = 512 * 512;
    EXPECT_DOUBLE_EQ(linear, pixels * (CostModel::perPixelBase + CostModel::perSample8Bit));
    EXPECT_DOUBLE_EQ(srgb, linear);
    EXPECT_DOUBLE_EQ(toon, linear + pixels * CostModel::perPixelOutline);
    // Format 1.2: a visible blend object composites in float samples; a mask or an invisible blend does not.
    auto withMaterial = [](const std::string& material, const std::string& object) {
        return sceneOf(R"({"version": 1.2, "output": {"samples": 4}, "meshes": {"b": {"primitive": "cube"}}, "materials": {"m": )" + material +
                       R"(}, "objects": [{"mesh": "b", "material": "m")" + object + "}]}");
    };
    double opaque4 = itemBytes(estimateCost(withMaterial("{}", "")), "/output");
    EXPECT_DOUBLE_EQ(itemBytes(estimateCost(withMaterial(R"({"alpha_mode": "blend"})", "")), "/output"),
                     opaque4 + pixels * (CostModel::perPixelCompositedExtra + 4 * CostModel::perCompositedSampleExtra));
    EXPECT_DOUBLE_EQ(itemBytes(estimateCost(withMaterial(R"({"alpha_mode": "mask"})", "")), "/output"), opaque4);
    EXPECT_DOUBLE_EQ(itemBytes(estimateCost(withMaterial(R"({"alpha_mode": "blend"})", R"(, "visible": false)")), "/output"), opaque4);
}

TEST(AdmissionTest, OverBudgetNamesTheBiggestContributorAndTheBudget) {
    Scene scene = sceneOf(R"({"version": 1, "meshes": {"small": {"primitive": "cube"}, "big": {"primitive": "sphere", "slices": 1024, "stacks": 512}},
        "objects": [{"mesh": "small"}, {"mesh": "big"}]})");
    double total = estimateCost(scene).total;
    EXPECT_FALSE(admit(scene, size_t(total) + 1)) << "within budget";
    auto problem = admit(scene, size_t(total) - 1);
    ASSERT_TRUE(problem);
    EXPECT_EQ(problem->pointer, "/meshes/big");
    EXPECT_NE(problem->detail.find("budget of " + formatBytes(double(size_t(total) - 1))), std::string::npos) << problem->detail;
    auto job = admissionFailure(scene, JobLimits{size_t(total) - 1});
    ASSERT_TRUE(job);
    EXPECT_EQ(job->status(), 422);
    EXPECT_EQ(job->problems.front().type, "over-budget");
    EXPECT_EQ(job->problems.front().title, overBudgetTitle);
    EXPECT_FALSE(admissionFailure(scene, JobLimits{0})) << "no budget, as `trompe render` by default";
    EXPECT_EQ(admissionFailure(scene, JobLimits{1000}, "/expected")->problems.front().pointer, "/expected/meshes/big");
}

TEST(AdmissionTest, FormatsBytesForPeople) {
    EXPECT_EQ(formatBytes(768.0 * 1048576), "768 MiB");
    EXPECT_EQ(formatBytes(1.5 * 1073741824), "1.50 GiB");
    EXPECT_EQ(formatBytes(2048), "2 KiB");
}

TEST(AdmissionTest, ViewsAndBuffersCountEveryImageTheyHold) {
    std::string views;
    for (int i = 0; i < 64; ++i) views += std::string(i ? "," : "") + R"({"name": "v)" + std::to_string(i) + R"(", "camera": {"eye": [0, 0, 5]}})";
    Scene scene = sceneOf(R"({"version": 1.1, "output": {"width": 2048, "height": 1024, "buffers": ["color", "depth", "normal", "object_id"]},
        "views": [)" + views +
                          R"(], "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})");
    SceneCost cost = estimateCost(scene);
    const double pixels = 2048.0 * 1024;
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/views"), 64 * pixels * (4 + 2 + 6 + 2) * CostModel::perImageSampleByte);
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/output"),
                     pixels * (CostModel::perPixelBase + CostModel::perSample8Bit + CostModel::perPixelOutline + CostModel::perPixelNormalPass));
    auto problem = admit(scene, size_t(512) << 20);
    ASSERT_TRUE(problem);
    EXPECT_EQ(problem->pointer, "/views");
    EXPECT_NE(problem->detail.find("every view"), std::string::npos) << problem->detail;
    // One view with depth alone: the image is counted at its buffers; a plain scene counts none.
    Scene depth = sceneOf(R"({"version": 1, "output": {"buffers": ["depth"]}, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})");
    EXPECT_DOUBLE_EQ(itemBytes(estimateCost(depth), "/output/buffers"), 512.0 * 512 * 2 * CostModel::perImageSampleByte);
    Scene plain = sceneOf(R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})");
    EXPECT_DOUBLE_EQ(itemBytes(estimateCost(plain), "/output/buffers"), -1);
}

// An embedded texture is counted by the image its mesh file holds, once the file is read (the
// worker admits the scene again then, before decoding), not at a worst case before: the example
// mesh-textures.json (64² images) was refused under a 2 GiB container's 512 MiB per render.
TEST(AdmissionTest, AnEmbeddedTextureCountsByItsImageOnceItsMeshFileIsRead) {
    std::ifstream file(TROMPE_SOURCE_DIR "/examples/mesh-textures.json", std::ios::binary);
    std::ostringstream text;
    text << file.rdbuf();
    Scene scene = sceneOf(text.str());
    std::string embedded;
    for (const auto& [name, texture] : scene.textures)
        if (std::holds_alternative<EmbeddedSource>(texture.source)) embedded = name;
    ASSERT_FALSE(embedded.empty()) << "the example has an embedded texture";
    const std::string pointer = "/textures/" + embedded;
    EXPECT_EQ(itemBytes(estimateCost(scene), pointer), -1) << "not counted before its file is read";
    EXPECT_FALSE(admit(scene, size_t(512) << 20).has_value());
    // As importMeshFiles resolves it: the image's bytes, here a PNG header declaring 4096².
    std::string png = std::string("\x89PNG\r\n\x1a\n\0\0\0\x0dIHDR\0\0\x10\0\0\0\x10\0\x08\x06\0\0\0", 29) + std::string(4, '\0');
    scene.textures.at(embedded).source = ImageSource{"", png};
    double perTexel = CostModel::perEncodedTexel * (scene.textures.at(embedded).filter == Filter::Trilinear ? CostModel::mipFactor : 1);
    EXPECT_DOUBLE_EQ(itemBytes(estimateCost(scene), pointer), 4096.0 * 4096.0 * perTexel) << "counted by its declared size";
}

// Shadows cost a BVH over every casting object's triangles, per object (two objects of one mesh
// count twice), counted at the first shadowed light; nothing without a shadowed light.
TEST(AdmissionTest, ShadowsCountEveryCastingObjectsTriangles) {
    const std::string objects = R"("meshes": {"s": {"primitive": "sphere", "slices": 10, "stacks": 5}, "c": {"primitive": "cube"}},
        "objects": [{"mesh": "s"}, {"mesh": "s", "transform": {"translate": [3, 0, 0]}}, {"mesh": "c", "cast_shadows": false}, {"mesh": "c", "visible": false}]})";
    Scene shadowed = sceneOf(R"({"version": 1.2, "lights": [{"type": "ambient"}, {"type": "point", "position": [0, 5, 0]},
        {"type": "spot", "position": [0, 5, 0], "direction": [0, -1, 0], "cutoff": 30, "shadows": true}, {"type": "directional", "direction": [0, -1, 0], "shadows": true}], )" +
                             objects);
    SceneCost cost = estimateCost(shadowed);
    const double cellsPerLight = (6 * 128 * 128 + CostModel::cellEntriesPerTriangle * 160) * CostModel::perCellEntry;
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/lights/2/shadows"), 2 * 80 * CostModel::perShadowTriangle + 2 * cellsPerLight) << "two shadowed lights' cells";
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/lights/3/shadows"), -1) << "one BVH for every light";
    Scene plain = sceneOf(R"({"version": 1.2, "lights": [{"type": "point", "position": [0, 5, 0], "shadows": false}], )" + objects);
    for (const CostItem& item : estimateCost(plain).items) EXPECT_EQ(item.pointer.find("shadows"), std::string::npos) << item.pointer;
    // A million-triangle caster over a small budget: the 422 names the shadows.
    Scene big = sceneOf(R"({"version": 1.2, "lights": [{"type": "point", "position": [0, 5, 0], "shadows": true}],
        "meshes": {"b": {"primitive": "sphere", "slices": 1024, "stacks": 512}}, "objects": [{"mesh": "b"}, {"mesh": "b"}]})");
    auto problem = admit(big, size_t(256) << 20);
    ASSERT_TRUE(problem);
    EXPECT_EQ(problem->pointer, "/lights/0/shadows");
    EXPECT_NE(problem->detail.find("BVH"), std::string::npos) << problem->detail;
}

// Format 1.2's instances: each costs its matrix, its planned object and its GPU attributes, and
// casts as an object does (the shadow BVH holds its triangles once per instance).
TEST(AdmissionTest, InstancesCountEachInstance) {
    std::string instances;
    for (int i = 0; i < 1000; ++i) instances += std::string(i ? ", " : "") + R"({"translate": [)" + std::to_string(i) + ", 0, 0]}";
    Scene scene = sceneOf(R"({"version": 1.2, "lights": [{"type": "point", "position": [0, 5, 0], "shadows": true}],
        "meshes": {"c": {"primitive": "cube"}}, "objects": [{"mesh": "c", "instances": [)" +
                          instances + R"(]}, {"mesh": "c", "visible": false, "instances": [{}, {}]}]})");
    SceneCost cost = estimateCost(scene);
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/objects/0/instances"), 1000 * CostModel::perInstance);
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/objects/1/instances"), -1) << "an invisible object costs nothing";
    const double cells = (6 * 256 * 256 + CostModel::cellEntriesPerTriangle * 12000) * CostModel::perCellEntry;
    EXPECT_DOUBLE_EQ(itemBytes(cost, "/lights/0/shadows"), 12000 * CostModel::perShadowTriangle + cells) << "12 triangles a cube, once per instance";
    auto problem = admit(scene, size_t(1) << 20);
    ASSERT_TRUE(problem);
    EXPECT_EQ(problem->pointer, "/lights/0/shadows");
    Scene unshadowed =
        sceneOf(R"({"version": 1.2, "output": {"width": 16, "height": 16}, "meshes": {"c": {"primitive": "cube"}}, "objects": [{"mesh": "c", "instances": [)" +
                instances + "]}]}");
    problem = admit(unshadowed, size_t(256) << 10);
    ASSERT_TRUE(problem);
    EXPECT_EQ(problem->pointer, "/objects/0/instances");
    EXPECT_NE(problem->detail.find("the instances of objects/0"), std::string::npos) << problem->detail;
}
