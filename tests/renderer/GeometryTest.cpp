// Tessellations exactly as SCENE-FORMAT.md says, and computed normals that are never NaN.
#include "renderer/Geometry.h"
#include "protocol/Resolve.h"
#include "protocol/SceneParser.h"
#include "renderer/FramePlan.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <cmath>

using namespace trompe;

namespace {

glm::dvec3 position(const MeshData& m, uint32_t i) {
    return {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
}
glm::dvec3 normal(const MeshData& m, uint32_t i) {
    return {m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]};
}

// Every triangle wound counter-clockwise seen from outside: its geometric normal agrees with its
// vertex normals (closed convex primitives), and no triangle is degenerate.
void expectOutwardWinding(const MeshData& m) {
    for (size_t t = 0; t < m.triangleCount(); ++t) {
        uint32_t a = m.indices[3 * t], b = m.indices[3 * t + 1], c = m.indices[3 * t + 2];
        glm::dvec3 n = glm::cross(position(m, b) - position(m, a), position(m, c) - position(m, a));
        ASSERT_GT(glm::length(n), 0) << "triangle " << t << " is degenerate";
        glm::dvec3 avg = normal(m, a) + normal(m, b) + normal(m, c);
        EXPECT_GT(glm::dot(n, avg), 0) << "triangle " << t << " is wound inward";
    }
}

void expectUnitNormals(const MeshData& m) {
    for (size_t v = 0; v < m.vertexCount(); ++v) {
        double l = glm::length(normal(m, uint32_t(v)));
        ASSERT_TRUE(std::isfinite(l)) << "vertex " << v;
        EXPECT_NEAR(l, 1, 1e-6) << "vertex " << v;
    }
}

Primitive primitive(PrimitiveKind kind) {
    Primitive p;
    p.kind = kind;
    return p;
}

} // namespace

TEST(GeometryTest, SphereCountsAndPoleRule) {
    Primitive p = primitive(PrimitiveKind::Sphere);
    p.slices = 16;
    p.stacks = 8;
    MeshData m = tessellate(p);
    EXPECT_EQ(m.vertexCount(), size_t(17 * 9));
    // Two triangles per quad, less one per pole quad.
    EXPECT_EQ(m.triangleCount(), size_t(2 * 16 * 8 - 2 * 16));
    expectOutwardWinding(m);
    expectUnitNormals(m);
    // Vertex (i, j) = j·(slices+1) + i; pole vertex (i, 0) serves slice i with u = (i+½)/slices.
    EXPECT_FLOAT_EQ(m.uvs[2 * 3], 3.5f / 16);
    EXPECT_FLOAT_EQ(m.uvs[2 * 3 + 1], 1.0f);
    // Pole vertex (i, stacks) serves slice i − 1.
    uint32_t bottom = 8 * 17 + 3;
    EXPECT_FLOAT_EQ(m.uvs[2 * bottom], 2.5f / 16);
    // Vertex (0, 4): θ = π/2, φ = −π → (0, 0, −1) (the seam at −z), uv (0, ½).
    uint32_t seam = 4 * 17;
    EXPECT_NEAR(position(m, seam).z, -1, 1e-6);
    EXPECT_NEAR(position(m, seam).x, 0, 1e-6);
    EXPECT_FLOAT_EQ(m.uvs[2 * seam + 1], 0.5f);
    // Quads split along a–c: the first triangle of quad (i, j=1) is {a, b, c}.
    bool found = false;
    uint32_t a = 1 * 17 + 2, b = 2 * 17 + 2, c = 2 * 17 + 3;
    for (size_t t = 0; t < m.triangleCount(); ++t) {
        std::array<uint32_t, 3> tri{m.indices[3 * t], m.indices[3 * t + 1], m.indices[3 * t + 2]};
        std::sort(tri.begin(), tri.end());
        if (tri == std::array<uint32_t, 3>{a, b, c}) found = true;
    }
    EXPECT_TRUE(found) << "the a–c diagonal split";
}

TEST(GeometryTest, CylinderConeAndCaps) {
    Primitive p = primitive(PrimitiveKind::Cylinder);
    p.slices = 12;
    MeshData cyl = tessellate(p);
    EXPECT_EQ(cyl.triangleCount(), size_t(2 * 12 + 2 * 12));
    expectOutwardWinding(cyl);
    // Top cap uv = (½ + x/2r, ½ − z/2r).
    bool checkedCap = false;
    for (size_t v = 0; v < cyl.vertexCount(); ++v) {
        if (cyl.normals[3 * v + 1] != 1.0f) continue;
        glm::dvec3 q = position(cyl, uint32_t(v));
        EXPECT_NEAR(cyl.uvs[2 * v], 0.5 + q.x / 2, 1e-6);
        EXPECT_NEAR(cyl.uvs[2 * v + 1], 0.5 - q.z / 2, 1e-6);
        checkedCap = true;
    }
    EXPECT_TRUE(checkedCap);
    Primitive k = primitive(PrimitiveKind::Cone);
    k.slices = 12;
    MeshData cone = tessellate(k);
    EXPECT_EQ(cone.triangleCount(), size_t(12 + 12)); // side (one per slice) + base cap
    expectOutwardWinding(cone);
    expectUnitNormals(cone);
    // The apex row: one vertex per slice at the middle φ, normal (h sinφ, r, h cosφ)/√(h²+r²).
    double phi = -M_PI + 2 * M_PI * 0.5 / 12;
    glm::dvec3 expected = glm::normalize(glm::dvec3(2 * std::sin(phi), 1, 2 * std::cos(phi)));
    EXPECT_NEAR(glm::length(normal(cone, 0) - expected), 0, 1e-6);
    EXPECT_NEAR(position(cone, 0).y, 1, 1e-9);
}

TEST(GeometryTest, CubePlaneTorus) {
    MeshData cube = tessellate(primitive(PrimitiveKind::Cube));
    EXPECT_EQ(cube.vertexCount(), 24u);
    EXPECT_EQ(cube.triangleCount(), 12u);
    expectOutwardWinding(cube);
    // +z face: u = x/2 + ½, v = y/2 + ½ (the box mapping of that face).
    for (size_t v = 0; v < 24; ++v)
        if (cube.normals[3 * v + 2] == 1.0f) {
            EXPECT_NEAR(cube.uvs[2 * v], cube.positions[3 * v] / 2 + 0.5, 1e-6);
            EXPECT_NEAR(cube.uvs[2 * v + 1], cube.positions[3 * v + 1] / 2 + 0.5, 1e-6);
        }
    Primitive pl = primitive(PrimitiveKind::Plane);
    pl.subdivisions = 3;
    MeshData plane = tessellate(pl);
    EXPECT_EQ(plane.vertexCount(), 16u);
    EXPECT_EQ(plane.triangleCount(), 18u);
    expectOutwardWinding(plane);
    // Vertex (i, j) at p = (size(u − ½), 0, −size(v − ½)).
    EXPECT_NEAR(position(plane, 4 * 1 + 2).x, 2 * (2.0 / 3 - 0.5), 1e-6);
    EXPECT_NEAR(position(plane, 4 * 1 + 2).z, -2 * (1.0 / 3 - 0.5), 1e-6);
    MeshData torus = tessellate(primitive(PrimitiveKind::Torus));
    EXPECT_EQ(torus.triangleCount(), size_t(2 * 64 * 32));
    expectOutwardWinding(torus);
    expectUnitNormals(torus);
}

TEST(GeometryTest, ComputedUniformNormalsAverageFaceNormals) {
    // Two triangles folded along the x axis at 90°: the shared vertices get the normalised mean.
    MeshData m;
    m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    m.indices = {0, 1, 2, 4, 3, 5};
    computeNormals(m, NormalWeighting::Uniform);
    glm::dvec3 shared = normal(m, 0);
    EXPECT_NEAR(glm::length(shared - glm::normalize(glm::dvec3(0, 1, 1))), 0, 1e-6) << "welded equal positions";
    EXPECT_NEAR(glm::length(normal(m, 2) - glm::dvec3(0, 0, 1)), 0, 1e-6);
}

TEST(GeometryTest, DegenerateInputNeverGivesNaN) {
    MeshData m;
    // A zero-area triangle, two opposite faces summing to zero, and an unreferenced vertex.
    m.positions = {0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 5, 5, 5};
    m.indices = {0, 1, 2, 5, 3, 4, 5, 4, 3};
    for (auto w : {NormalWeighting::Uniform, NormalWeighting::Area, NormalWeighting::Angle}) {
        computeNormals(m, w);
        expectUnitNormals(m);
    }
}

TEST(GeometryTest, HouseIsTheLecturesHouse) {
    MeshData h = tessellate(primitive(PrimitiveKind::House));
    EXPECT_TRUE(h.uvs.empty()) << "no natural uvs";
    EXPECT_EQ(h.triangleCount(), 16u); // 2 walls × (2 + 1 gable) + 2 sides × 2 + 2 roofs × 2 + floor 2
    expectOutwardWinding(h);
    EXPECT_EQ(h.boundsMin, (std::array<double, 3>{-1, -1, -1}));
    EXPECT_EQ(h.boundsMax, (std::array<double, 3>{1, 2, 1}));
    // The ridge: vertices at y = 2 have x = 0, and the roof normals are (±1, 1, 0)/√2.
    for (size_t v = 0; v < h.vertexCount(); ++v) {
        if (h.positions[3 * v + 1] == 2.0f) {
            EXPECT_EQ(h.positions[3 * v], 0.0f);
        }
        glm::dvec3 n = normal(h, uint32_t(v));
        if (n.y > 0.1 && n.y < 0.9) {
            EXPECT_NEAR(std::fabs(n.x), std::sqrt(0.5), 1e-6);
        }
    }
}

TEST(GeometryTest, CreaseAngleSplitsSharpEdgesOnly) {
    // An 8-vertex cube (shared corners): smooth at 180°, split into face normals below 90°.
    MeshData cube;
    for (int i = 0; i < 8; ++i) cube.positions.insert(cube.positions.end(), {float(i & 1 ? 1 : -1), float(i & 2 ? 1 : -1), float(i & 4 ? 1 : -1)});
    cube.indices = {0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5};
    MeshData smooth = cube;
    computeNormals(smooth, NormalWeighting::Angle, 180);
    EXPECT_EQ(smooth.vertexCount(), 8u);
    EXPECT_NEAR(glm::length(normal(smooth, 7) - glm::normalize(glm::dvec3(1, 1, 1))), 0, 1e-6);
    MeshData creased = cube;
    computeNormals(creased, NormalWeighting::Uniform, 60);
    EXPECT_EQ(creased.vertexCount(), 24u) << "each corner splits into its three faces";
    expectOutwardWinding(creased);
    for (size_t t = 0; t < creased.triangleCount(); ++t) {
        uint32_t a = creased.indices[3 * t], b = creased.indices[3 * t + 1], c = creased.indices[3 * t + 2];
        glm::dvec3 n = glm::normalize(glm::cross(position(creased, b) - position(creased, a), position(creased, c) - position(creased, a)));
        for (uint32_t v : {a, b, c}) EXPECT_NEAR(glm::length(normal(creased, v) - n), 0, 1e-6) << "flat faces";
    }
    // A gently curved surface keeps shared normals under the same crease angle: the sphere.
    Primitive p = primitive(PrimitiveKind::Sphere);
    p.slices = 32;
    p.stacks = 16;
    MeshData sphere = tessellate(p);
    size_t before = sphere.vertexCount();
    computeNormals(sphere, NormalWeighting::Uniform, 60);
    EXPECT_LE(sphere.vertexCount(), before) << "no splits, and the seam's duplicates are welded";
    expectUnitNormals(sphere);
}

TEST(GeometryTest, MeshesWithOneDefinitionShareTheirData) {
    // Right: names are labels; the same primitive under two names is one tessellation (and so one
    // set of GPU buffers), while any parameter or normal setting that differs is its own.
    ParseResult r = parseScene(R"({"version": 1, "meshes": {
        "a": {"primitive": "sphere", "slices": 12, "stacks": 6}, "b": {"primitive": "sphere", "stacks": 6, "slices": 12.0},
        "c": {"primitive": "sphere", "slices": 12, "stacks": 7}, "d": {"primitive": "sphere", "slices": 12, "stacks": 6, "crease_angle": 30},
        "e": {"positions": [0,0,0, 1,0,0, 0,1,0]}, "f": {"positions": [0,0,0, 1,0,0, 0,1,0]}},
        "objects": [{"mesh": "a"}, {"mesh": "b"}, {"mesh": "c"}, {"mesh": "d"}, {"mesh": "e"}, {"mesh": "f"}, {"mesh": "a"}]})");
    ASSERT_TRUE(r.ok());
    MeshCache meshes = buildMeshes(*r.value);
    ASSERT_EQ(meshes.size(), 6u);
    EXPECT_EQ(meshes.at("a"), meshes.at("b"));
    EXPECT_NE(meshes.at("a"), meshes.at("c"));
    EXPECT_NE(meshes.at("a"), meshes.at("d"));
    EXPECT_NE(meshes.at("e"), meshes.at("f")) << "inline meshes are not compared (that would cost a pass over their data)";
    EXPECT_EQ(meshes.at("a")->indices.size(), 3u * 12 * (2 * 6 - 2));
    FramePlan plan = planFrame(*r.value, meshes);
    EXPECT_EQ(plan.objects[0].mesh, plan.objects[1].mesh);
    EXPECT_EQ(plan.objects[0].mesh, plan.objects[6].mesh);
}

// SCENE-FORMAT.md lists the house's 9 faces; each is a fan from its first vertex. The 16
// triangles, in order and with their vertex order, are pinned here from that list, typed anew.
TEST(GeometryTest, HouseIsTheFormatsSixteenTrianglesInOrder) {
    using P = glm::dvec3;
    const std::vector<std::vector<P>> faces = {{{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},     {{-1, 1, 1}, {1, 1, 1}, {0, 2, 1}},
                                               {{-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}, {1, -1, -1}}, {{-1, 1, -1}, {0, 2, -1}, {1, 1, -1}},
                                               {{1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}},     {{1, 1, 1}, {1, 1, -1}, {0, 2, -1}, {0, 2, 1}},
                                               {{-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}, {-1, -1, -1}}, {{-1, 1, 1}, {0, 2, 1}, {0, 2, -1}, {-1, 1, -1}},
                                               {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}}};
    std::vector<std::array<P, 3>> expected;
    for (const auto& f : faces)
        for (size_t i = 1; i + 1 < f.size(); ++i) expected.push_back({f[0], f[i], f[i + 1]});
    ASSERT_EQ(expected.size(), 16u);
    MeshData m = tessellate(primitive(PrimitiveKind::House));
    ASSERT_EQ(m.triangleCount(), 16u);
    for (size_t t = 0; t < 16; ++t)
        for (int c = 0; c < 3; ++c) {
            uint32_t v = m.indices[3 * t + c];
            EXPECT_EQ(position(m, v), expected[t][c]) << "triangle " << t << " corner " << c;
            // The face's own flat normal: the listed winding's normal, counter-clockwise from outside.
            glm::dvec3 n = glm::normalize(glm::cross(expected[t][1] - expected[t][0], expected[t][2] - expected[t][0]));
            EXPECT_NEAR(glm::distance(normal(m, v), n), 0, 1e-6) << "triangle " << t << " corner " << c;
        }
    // Each face has its own vertices: 4·7 + 3·2 = 34, none shared between faces.
    EXPECT_EQ(m.vertexCount(), 34u);
    // Outward: every face normal points away from the body's centre (0, 0.5, 0).
    for (size_t t = 0; t < 16; ++t) {
        glm::dvec3 centroid = (expected[t][0] + expected[t][1] + expected[t][2]) / 3.0;
        glm::dvec3 n = glm::cross(expected[t][1] - expected[t][0], expected[t][2] - expected[t][0]);
        EXPECT_GT(glm::dot(n, centroid - glm::dvec3(0, 0.5, 0)), 0) << "triangle " << t;
    }
}

// What the resolve step says of a mesh without building it (protocol/Resolve.cpp) must be what
// building it gives: the budget's triangle count (a budget that undercounts admits more than it
// says; the house once counted as 0), and whether it has uvs, on which the uv mapping's default
// depends.
TEST(GeometryTest, TheResolvedTrianglesAndUvsAreTheTessellations) {
    const char* meshes[] = {
        R"({"primitive": "sphere"})",
        R"({"primitive": "sphere", "slices": 3, "stacks": 2})",
        R"({"primitive": "sphere", "slices": 17, "stacks": 9})",
        R"({"primitive": "cylinder", "slices": 5})",
        R"({"primitive": "cylinder", "slices": 5, "caps": false})",
        R"({"primitive": "cone", "slices": 7})",
        R"({"primitive": "cone", "slices": 7, "caps": false})",
        R"({"primitive": "cube"})",
        R"({"primitive": "plane"})",
        R"({"primitive": "plane", "subdivisions": 5})",
        R"({"primitive": "torus", "slices": 6, "stacks": 4})",
        R"({"primitive": "house"})",
        R"({"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0], "indices": [0, 1, 2, 2, 1, 3]})",
        R"({"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0]})",
        R"({"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "uvs": [0, 0, 1, 0, 0, 1]})",
        R"({"positions": [0, 0, 0, 1, 0, 0, 0, 1, 0], "normals": [0, 0, 1, 0, 0, 1, 0, 0, 1], "compute_normals": true})",
        R"({"primitive": "sphere", "compute_normals": true, "crease_angle": 30})",
    };
    for (const char* mesh : meshes) {
        ParseResult r = parseScene(std::string(R"({"version": 1, "meshes": {"m": )") + mesh + R"(}, "objects": [{"mesh": "m"}]})");
        ASSERT_TRUE(r.ok()) << mesh;
        const Mesh& m = r.value->meshes.at("m");
        const ResolvedMesh resolved = resolveMesh(m);
        const MeshData built = buildMesh(m);
        EXPECT_EQ(resolved.triangles, built.triangleCount()) << mesh;
        EXPECT_EQ(resolved.hasUvs, !built.uvs.empty()) << mesh;
        EXPECT_FALSE(built.normals.empty()) << mesh << ": every built mesh has normals, given or computed";
    }
}
