// The shadow BVH (renderer/ShadowBvh.h) walked on the CPU as the shaders walk it: every segment's
// answer equals the brute-force test of every triangle with the same float arithmetic, so the
// tree only prunes; its frame normalises any scale; it holds only what casts.
#include "renderer/ShadowBvh.h"
#include "protocol/SceneParser.h"
#include "renderer/FramePlan.h"
#include "renderer/ShadowCells.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <bit>
#include <random>

using namespace trompe;

namespace {

Scene sceneOf(const std::string& text) {
    ParseResult r = parseScene(text);
    EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].detail);
    return *r.value;
}

// Every triangle tested, as shadow.glsl tests one.
bool bruteForce(const ShadowBvh& bvh, const glm::vec3& from, const glm::vec3& to) {
    for (size_t t = 0; t < bvh.triangleCount(); ++t)
        if (shadowTriangleBlocks(bvh, t, from, to - from)) return true;
    return false;
}

std::string shadowedScene(const std::string& objects, const std::string& meshes) {
    return R"({"version": 1.2, "lights": [{"type": "point", "position": [0, 6, 0], "shadows": true}], "meshes": )" + meshes + R"(, "objects": )" + objects +
           "}";
}

// A ground plane, a sphere above it, a torus and a house: flat, curved, holed and creased casters.
Scene fourCasters() {
    return sceneOf(shadowedScene(
        R"([{"mesh": "ground"}, {"mesh": "ball", "transform": {"translate": [0, 2, 0]}}, {"mesh": "ring", "transform": {"translate": [1.5, 0.5, -1], "rotate": {"axis": [1, 0, 0], "angle": 60}}},
            {"mesh": "house", "transform": {"translate": [-2, 1, 1], "scale": 0.5}}])",
        R"({"ground": {"primitive": "plane", "size": 8, "subdivisions": 5}, "ball": {"primitive": "sphere", "slices": 24, "stacks": 12},
            "ring": {"primitive": "torus"}, "house": {"primitive": "house"}})"));
}

} // namespace

TEST(ShadowBvhTest, EverySegmentAnswersAsTestingEveryTriangle) {
    Scene scene = fourCasters();
    MeshCache meshes = buildMeshes(scene);
    ShadowBvh bvh = buildShadowBvh(scene, planFrame(scene, meshes));
    ASSERT_EQ(bvh.triangleCount(), size_t(50 + 24 * 12 * 2 - 2 * 24 + 64 * 32 * 2 + 16));
    ASSERT_GT(bvh.nodeCount(), 20u);
    std::mt19937 random(7);
    std::uniform_real_distribution<float> coordinate(-0.6f, 0.6f);
    int blocked = 0, clear = 0;
    for (int i = 0; i < 20000; ++i) {
        glm::vec3 from(coordinate(random), coordinate(random), coordinate(random)), to(coordinate(random), coordinate(random), coordinate(random));
        bool expected = bruteForce(bvh, from, to);
        ASSERT_EQ(shadowSegmentBlocked(bvh, from, to), expected) << "segment " << i;
        (expected ? blocked : clear) += 1;
    }
    EXPECT_GT(blocked, 2000); // both answers well represented
    EXPECT_GT(clear, 2000);
}

TEST(ShadowBvhTest, TheTreeIsWellFormed) {
    Scene scene = sceneOf(shadowedScene(R"([{"mesh": "ball"}])", R"({"ball": {"primitive": "sphere", "slices": 200, "stacks": 100}})"));
    MeshCache meshes = buildMeshes(scene);
    ShadowBvh bvh = buildShadowBvh(scene, planFrame(scene, meshes));
    // Each leaf holds 1..7 triangles, the leaves hold each triangle once, escapes point forward.
    size_t inLeaves = 0;
    for (size_t i = 0; i < bvh.nodeCount(); ++i) {
        int escape = std::bit_cast<int32_t>(bvh.nodes[2 * i].w), leaf = std::bit_cast<int32_t>(bvh.nodes[2 * i + 1].w);
        ASSERT_GT(escape, int(i));
        ASSERT_LE(escape, int(bvh.nodeCount()));
        if (leaf < 0) continue;
        ASSERT_GE(leaf & 7, 1);
        ASSERT_EQ(size_t(leaf >> 3), inLeaves) << "leaves in depth-first order hold consecutive triangles";
        inLeaves += size_t(leaf & 7);
        ASSERT_EQ(escape, int(i) + 1);
    }
    EXPECT_EQ(inLeaves, bvh.triangleCount());
    // Leaves of two triangles or so (a node test costs the shaders about what a triangle test does),
    // and the root's box the scene's normalised box.
    EXPECT_LT(double(bvh.nodeCount()), 1.25 * double(bvh.triangleCount()));
    EXPECT_NEAR(glm::length(glm::vec3(bvh.nodes[1]) - glm::vec3(bvh.nodes[0])), 1.0f, 1e-4f);
}

TEST(ShadowBvhTest, OnlyCastersAndAnyScaleNormalisesToOne) {
    const std::string objects =
        R"([{"mesh": "a", "cast_shadows": false}, {"mesh": "a", "transform": {"translate": [3, 0, 0]}}, {"mesh": "a", "visible": false}])";
    for (double scale : {1e-20, 1.0, 1e20}) {
        std::string text = shadowedScene(objects, R"({"a": {"primitive": "cube"}})");
        Scene scene = sceneOf(text);
        for (Object& o : scene.objects) {
            o.transform[12] *= scale;
            for (int k : {0, 5, 10}) o.transform[k] = scale;
        }
        MeshCache meshes = buildMeshes(scene);
        ShadowBvh bvh = buildShadowBvh(scene, planFrame(scene, meshes));
        EXPECT_EQ(bvh.triangleCount(), 12u) << "one cube casts: the other does not, the third is not visible";
        // The two visible cubes' box, [−1, 4] × [−1, 1]², has diagonal √33 in any unit.
        EXPECT_NEAR(bvh.scale * scale * std::sqrt(33.0), 1.0, 1e-12);
        EXPECT_NEAR(bvh.centre.x / scale, 1.5, 1e-12);
        // Normalised, the casting cube spans x ∈ [2, 4] of the box: (2 − 1.5)/√33 ...
        EXPECT_NEAR(bvh.nodes[0].x, float(0.5 / std::sqrt(33.0)), 1e-5f);
    }
    Scene none = sceneOf(shadowedScene(R"([{"mesh": "a", "cast_shadows": false}])", R"({"a": {"primitive": "cube"}})"));
    MeshCache meshes = buildMeshes(none);
    EXPECT_EQ(buildShadowBvh(none, planFrame(none, meshes)).nodeCount(), 0u);
    EXPECT_TRUE(sceneHasShadows(none));
    none.lights[0].enabled = false;
    EXPECT_FALSE(sceneHasShadows(none));
}

// The cells (renderer/ShadowCells.h) answer every segment to a light as testing every triangle
// does: for point lights inside and outside the scene and a directional light, from random points
// (the segments end at the light: that is what makes one cell enough).
TEST(ShadowCellsTest, EverySegmentToTheLightAnswersAsTestingEveryTriangle) {
    Scene scene = fourCasters();
    MeshCache meshes = buildMeshes(scene);
    FramePlan plan = planFrame(scene, meshes);
    ShadowBvh bvh = buildShadowBvh(scene, plan);
    std::vector<ShadowLight> lights = {{false, bvh.normalised({0, 6, 0})},
                                       {false, bvh.normalised({0.3, 1.0, 0.2})},
                                       {true, glm::normalize(glm::dvec3(0.3, -1, 0.2))},
                                       {false, bvh.normalised({-2, 1.5, 1})}}; // the last inside the house: nearly everything is dark
    ShadowCells cells = buildShadowCells(bvh, plan.objects.size(), lights, size_t(1) << 24);
    ASSERT_EQ(cells.grids.size(), lights.size());
    // Only the ground is flat.
    EXPECT_NE(cells.planes[0], glm::dvec4(0.0));
    for (size_t k = 1; k < cells.planes.size(); ++k) EXPECT_EQ(cells.planes[k], glm::dvec4(0.0)) << k;
    std::mt19937 random(11);
    std::uniform_real_distribution<float> coordinate(-0.5f, 0.5f);
    for (size_t l = 0; l < lights.size(); ++l) {
        ASSERT_GT(cells.grids[l].size, 0) << "light " << l << " has its cells";
        const glm::vec3 light(lights[l].vector);
        int blocked = 0, clear = 0;
        for (int i = 0; i < 20000; ++i) {
            glm::vec3 from(coordinate(random), coordinate(random), coordinate(random));
            glm::vec3 to = lights[l].directional ? from - 3.0f * light : light;
            bool expected = bruteForce(bvh, from, to);
            ASSERT_EQ(shadowCellsBlocked(bvh, cells, l, from), expected) << "light " << l << ", segment " << i;
            (expected ? blocked : clear) += 1;
        }
        EXPECT_GT(blocked, 500) << "light " << l;
        EXPECT_GT(clear, l == 3 ? 5 : 500) << "light " << l;
    }
}
