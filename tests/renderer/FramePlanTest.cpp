// FramePlan (renderer/FramePlan.cpp) against values computed by hand from SCENE-FORMAT.md: the
// matrices and mirroring of objects, lights in the eye-relative world, the reversed-depth
// projection, when nothing is drawn, and when back faces may be culled automatically.
#include "renderer/FramePlan.h"
#include "protocol/SceneParser.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

using namespace trompe;

namespace {

struct Planned {
    std::optional<Scene> scene;
    MeshCache meshes;
    FramePlan plan;
};

Planned plan(const std::string& json) {
    Planned p;
    ParseResult r = parseScene(json);
    EXPECT_TRUE(r.ok()) << json;
    if (!r.ok()) return p;
    p.scene = std::move(r.value);
    p.meshes = buildMeshes(*p.scene);
    p.plan = planFrame(*p.scene, p.meshes);
    return p;
}

void expectNear(const glm::dvec3& actual, const glm::dvec3& expected, const char* what) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(actual[k], expected[k], 1e-9) << what << " [" << k << "]";
}

} // namespace

TEST(FramePlanTest, ObjectMatricesAreTheTransformRelativeToTheEyeWithTheirInverseTranspose) {
    Planned p = plan(R"({"version": 1, "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]},
        "meshes": {"c": {"primitive": "cube"}},
        "objects": [{"mesh": "c", "transform": {"translate": [1, 2, 3], "scale": [2, 1, 1]}},
                    {"mesh": "c", "visible": false},
                    {"mesh": "c", "transform": {"scale": [-1, 1, 1]}}]})");
    ASSERT_EQ(p.plan.objects.size(), 2u) << "an invisible object is not planned";
    const PlannedObject& a = p.plan.objects[0];
    const PlannedObject& b = p.plan.objects[1];
    EXPECT_EQ(a.index, 0u);
    EXPECT_EQ(b.index, 2u) << "objects keep their index into the scene";
    // model = T·S (the cube's origin is 0): column 3 is the translation, less the eye from the eye.
    expectNear(glm::dvec3(a.model[3]), {1, 2, 3}, "model translation");
    expectNear(glm::dvec3(a.modelFromEye[3]), {1, 2, -2}, "eye-relative translation");
    expectNear(glm::dvec3(a.modelFromEye[0]), {2, 0, 0}, "the scale stays in the linear part");
    // The inverse transpose up to a positive factor: diag(1/2, 1, 1) × k.
    double k = a.normalMatrix[1][1];
    EXPECT_GT(k, 0);
    EXPECT_NEAR(a.normalMatrix[0][0] / k, 0.5, 1e-12);
    EXPECT_NEAR(a.normalMatrix[2][2] / k, 1.0, 1e-12);
    EXPECT_NEAR(a.normalMatrix[0][1], 0, 1e-12);
    EXPECT_FALSE(a.mirrored);
    EXPECT_TRUE(b.mirrored) << "a negative determinant flips which side is front";
    EXPECT_LT(b.normalMatrix[0][0], 0);
}

TEST(FramePlanTest, LightsAreEyeRelativeViewSpaceLightsFollowTheCameraAmbientLightsAdd) {
    // Eye on +x looking at the origin: view −z is world −x, view +x (right) is world −z.
    Planned p = plan(R"({"version": 1, "camera": {"eye": [5, 0, 0], "target": [0, 0, 0], "up": [0, 1, 0]},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "ambient", "color": [0.2, 0, 0]},
                   {"type": "point", "position": [3, 3, 5], "attenuation": [1, 0.5, 0]},
                   {"type": "point", "position": [9, 9, 9], "enabled": false},
                   {"type": "spot", "position": [1, 0, 0], "direction": [0, 0, -2], "cutoff": 60, "exponent": 4, "space": "view"},
                   {"type": "directional", "direction": [0, -3, 0], "ambient": [0.05, 0.05, 0.05]}],
        "meshes": {"c": {"primitive": "cube"}}, "objects": [{"mesh": "c"}]})");
    const FramePlan& f = p.plan;
    expectNear(f.ambientLight, {0.3, 0.1, 0.1}, "ambient lights summed");
    ASSERT_EQ(f.lights.size(), 3u) << "ambient and disabled lights are not in the list";
    expectNear(f.lights[0].position, {-2, 3, 5}, "point: position less the eye");
    expectNear(f.lights[0].attenuation, {1, 0.5, 0}, "attenuation");
    EXPECT_EQ(f.lights[1].type, LightType::Spot);
    expectNear(f.lights[1].position, {0, 0, -1}, "view-space position: view +x is world −z, at the eye");
    expectNear(f.lights[1].direction, {-1, 0, 0}, "view-space direction: view −z is world −x, normalised");
    EXPECT_NEAR(f.lights[1].cosCutoff, 0.5, 1e-12);
    EXPECT_EQ(f.lights[1].exponent, 4);
    expectNear(f.lights[2].direction, {0, -1, 0}, "directional: normalised");
    expectNear(f.lights[2].ambient, {0.05, 0.05, 0.05}, "a light's own ambient");
    expectNear(f.viewDirection, {-1, 0, 0}, "view direction");
}

TEST(FramePlanTest, ProjectionMapsNearToDepthOneAndFarToZero) {
    for (const char* camera : {R"("type": "perspective", "fov_y": 60)", R"("type": "orthographic", "height": 4)"}) {
        Planned p = plan(std::string(R"({"version": 1, "output": {"width": 200, "height": 100}, "camera": {)") + camera +
                         R"(, "eye": [0, 0, 10], "target": [0, 0, 0], "up": [0, 1, 0], "near": 2, "far": 50},
            "meshes": {"c": {"primitive": "cube"}}, "objects": [{"mesh": "c"}]})");
        SCOPED_TRACE(camera);
        const FramePlan& f = p.plan;
        EXPECT_FALSE(f.drawNothing);
        EXPECT_EQ(f.near, 2);
        EXPECT_EQ(f.far, 50);
        auto depth = [&](double z) {
            glm::dvec4 clip = f.projection * glm::dvec4(0, 0, -z, 1);
            return clip.z / clip.w;
        };
        EXPECT_NEAR(depth(2), 1, 1e-12) << "near → 1 (reversed depth)";
        EXPECT_NEAR(depth(50), 0, 1e-12) << "far → 0";
        EXPECT_GT(depth(10), depth(20)) << "nearer is greater";
        // The vertical extent at view depth 10: tan(30°)·10 in perspective, height/2 orthographic;
        // the horizontal one is twice that (aspect 2).
        bool perspective = std::string(camera).find("perspective") != std::string::npos;
        double top = perspective ? std::tan(M_PI / 6) * 10 : 2;
        glm::dvec4 corner = f.projection * glm::dvec4(2 * top, top, -10, 1);
        EXPECT_NEAR(corner.x / corner.w, 1, 1e-12);
        EXPECT_NEAR(corner.y / corner.w, 1, 1e-12);
    }
}

TEST(FramePlanTest, NothingIsDrawnWithoutAVisibleObjectOrAnEmptyViewVolume) {
    const std::string meshes = R"("meshes": {"c": {"primitive": "cube"}}, )";
    EXPECT_TRUE(plan(R"({"version": 1, )" + meshes + R"("objects": [{"mesh": "c", "visible": false}]})").plan.drawNothing);
    EXPECT_FALSE(plan(R"({"version": 1, "camera": {"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "near": 60, "far": 70}, )" + meshes +
                      R"("objects": [{"mesh": "c"}]})")
                     .plan.drawNothing)
        << "a given near and far draw even where nothing lies between them";
    EXPECT_TRUE(plan(R"({"version": 1, "camera": {"type": "orthographic", "height": 2, "eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0], "far": 3}, )" +
                     meshes + R"("objects": [{"mesh": "c"}]})")
                    .plan.drawNothing)
        << "an auto near (4.455) beyond the given far is an empty view volume";
    // Everything behind a perspective camera: auto far ≤ 0.
    EXPECT_TRUE(plan(R"({"version": 1, "camera": {"eye": [0, 0, 5], "target": [0, 0, 10], "up": [0, 1, 0]}, )" + meshes + R"("objects": [{"mesh": "c"}]})")
                    .plan.drawNothing);
    // Orthographic sees behind the eye: auto near may be negative.
    Planned behind = plan(R"({"version": 1, "camera": {"type": "orthographic", "height": 4, "eye": [0, 0, 5], "target": [0, 0, 10], "up": [0, 1, 0]}, )" +
                          meshes + R"("objects": [{"mesh": "c"}]})");
    EXPECT_FALSE(behind.plan.drawNothing);
    EXPECT_LT(behind.plan.near, 0);
}

TEST(FramePlanTest, BackFacesAreCulledAutomaticallyOnlyOnClosedSolidsWhollyBeyondTheNearPlane) {
    // Object 0: a cube in front; 1: the same with "cull" given; 2: an open plane; 3: a cube
    // flattened to nothing in z; 4: a mirrored cube; 5: a cube the given near plane cuts.
    Planned p = plan(R"({"version": 1, "camera": {"eye": [0, 0, 10], "target": [0, 0, 0], "up": [0, 1, 0], "near": 6, "far": 100},
        "meshes": {"c": {"primitive": "cube"}, "p": {"primitive": "plane"}},
        "objects": [{"mesh": "c"}, {"mesh": "c", "cull": "none"}, {"mesh": "p"},
                    {"mesh": "c", "transform": {"scale": [1, 1, 1e-9]}}, {"mesh": "c", "transform": {"scale": [-1, 1, 1]}},
                    {"mesh": "c", "transform": {"translate": [0, 0, 4]}}]})");
    ASSERT_EQ(p.plan.objects.size(), 6u);
    EXPECT_TRUE(p.plan.objects[0].autoCull) << "a closed cube wholly in front";
    EXPECT_FALSE(p.plan.objects[1].autoCull) << "a given cull always wins";
    EXPECT_FALSE(p.plan.objects[2].autoCull) << "an open mesh shows its back faces";
    EXPECT_FALSE(p.plan.objects[3].autoCull) << "a flattened solid has front and back faces at one depth";
    EXPECT_TRUE(p.plan.objects[4].autoCull) << "mirroring keeps a solid closed (its winding flips with it)";
    EXPECT_FALSE(p.plan.objects[5].autoCull) << "the near plane cuts it open: its corners reach depth 5.5 < 6";
}

// FramePlan::plainDirections: the shaders normalise plainly only where v·v stays within float's
// range; a scene at 1e25 or 1e-25 units, a light 1e30 away, a microscopic object or a light just
// outside an object take the scaled path (SAFE_DIRECTIONS). A light inside an object does not.
TEST(FramePlanTest, DirectionsAreNormalisedPlainlyOnlyWhereTheFramesMagnitudesAllowIt) {
    auto plainFor = [](const std::string& camera, const std::string& lights, const std::string& transform) {
        Planned p = plan(R"({"version": 1, "camera": )" + camera + R"(, "lights": [)" + lights +
                         R"(], "meshes": {"c": {"primitive": "cube"}}, "objects": [{"mesh": "c", "transform": )" + transform + "}]}");
        return p.plan.plainDirections;
    };
    const std::string unitCamera = R"({"eye": [0, 0, 5], "target": [0, 0, 0], "up": [0, 1, 0]})";
    const std::string light = R"({"type": "point", "position": [3, 3, 5]})";
    EXPECT_TRUE(plainFor(unitCamera, light, "{}"));
    EXPECT_TRUE(plainFor(unitCamera, R"({"type": "point", "position": [0.1, 0.2, 0.3]})", "{}")) << "a light inside the cube (size 2)";
    EXPECT_TRUE(plainFor(unitCamera, R"({"type": "directional", "direction": [0, 0, -1]})", "{}"));
    EXPECT_FALSE(plainFor(R"({"eye": [0, 0, 5e25], "target": [0, 0, 0], "up": [0, 1, 0]})", R"({"type": "point", "position": [3e25, 3e25, 5e25]})",
                          R"({"scale": [1e25, 1e25, 1e25]})"))
        << "at 1e25 units";
    EXPECT_FALSE(plainFor(R"({"eye": [0, 0, 5e-25], "target": [0, 0, 0], "up": [0, 1, 0]})", R"({"type": "point", "position": [3e-25, 3e-25, 5e-25]})",
                          R"({"scale": [1e-25, 1e-25, 1e-25]})"))
        << "at 1e-25 units";
    EXPECT_FALSE(plainFor(unitCamera, R"({"type": "point", "position": [1e30, 0, 0]})", "{}")) << "a light 1e30 away";
    EXPECT_FALSE(plainFor(unitCamera, light, R"({"scale": [1e-15, 1e-15, 1e-15]})")) << "a microscopic object";
    EXPECT_FALSE(plainFor(unitCamera, R"({"type": "point", "position": [1.0000000000001, 0, 0]})", "{}")) << "a light 1e-13 outside the cube (size 2)";
}
