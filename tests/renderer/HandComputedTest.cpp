// The parts the CPU reference shares with the product (tessellation, normals, procedural texels,
// mapping functions, auto near/far), pinned by values computed by hand from SCENE-FORMAT.md: a bug
// there would pass every reference comparison, since both sides would be wrong together.
#include "assets/TextureImage.h"
#include "protocol/SceneParser.h"
#include "renderer/FramePlan.h"
#include "renderer/Geometry.h"
#include "renderer/UvMapping.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

using namespace trompe;

namespace {

struct Vertex {
    double p[3], n[3], uv[2];
};

// The vertex at position p whose normal is n (primitives duplicate positions along seams, caps
// and faces); nullopt if none.
std::optional<Vertex> vertexAt(const MeshData& m, std::array<double, 3> p, std::array<double, 3> n) {
    for (size_t v = 0; v < m.vertexCount(); ++v) {
        bool same = true;
        for (int k = 0; k < 3; ++k) same = same && std::fabs(m.positions[3 * v + k] - p[k]) < 1e-6 && std::fabs(m.normals[3 * v + k] - n[k]) < 1e-6;
        if (same) return Vertex{{p[0], p[1], p[2]}, {n[0], n[1], n[2]}, {m.uvs[2 * v], m.uvs[2 * v + 1]}};
    }
    return std::nullopt;
}

void expectUv(const MeshData& m, std::array<double, 3> p, std::array<double, 3> n, double u, double v, const char* what) {
    auto found = vertexAt(m, p, n);
    ASSERT_TRUE(found.has_value()) << what << ": no vertex at that position with that normal";
    EXPECT_NEAR(found->uv[0], u, 1e-6) << what << " u";
    EXPECT_NEAR(found->uv[1], v, 1e-6) << what << " v";
}

Primitive primitive(PrimitiveKind kind, int slices = 4, int stacks = 2) {
    Primitive p;
    p.kind = kind, p.slices = slices, p.stacks = stacks;
    return p;
}

const double s2 = std::sqrt(0.5);

} // namespace

TEST(HandComputedTest, SphereVerticesUvsAndPoles) {
    MeshData m = tessellate(primitive(PrimitiveKind::Sphere, 4, 2));
    // (i, j) = (1, 1): θ = π/2, φ = −π/2 → (−1, 0, 0), uv (1/4, 1/2).
    expectUv(m, {-1, 0, 0}, {-1, 0, 0}, 0.25, 0.5, "(1, 1)");
    // (2, 1): φ = 0 → (0, 0, 1), uv (1/2, 1/2); (3, 1): φ = π/2 → (1, 0, 0).
    expectUv(m, {0, 0, 1}, {0, 0, 1}, 0.5, 0.5, "(2, 1)");
    expectUv(m, {1, 0, 0}, {1, 0, 0}, 0.75, 0.5, "(3, 1)");
    // The seam at −z twice: u = 0 and u = 1.
    expectUv(m, {0, 0, -1}, {0, 0, -1}, 0, 0.5, "(0, 1)");
    // Pole vertices: one per slice, at the slice's middle u; the north pole has v = 1.
    size_t north = 0;
    for (size_t v = 0; v < m.vertexCount(); ++v)
        if (std::fabs(m.positions[3 * v + 1] - 1) < 1e-9) {
            ++north;
            double u = m.uvs[2 * v];
            EXPECT_NEAR(std::fmod(u * 4, 1.0), 0.5, 1e-9) << "a slice's middle";
            EXPECT_NEAR(m.uvs[2 * v + 1], 1, 1e-9);
        }
    EXPECT_GE(north, 4u);
    EXPECT_EQ(m.triangleCount(), 2u * 4 * 2 - 2 * 4) << "2·slices·stacks less a triangle per slice at each pole";
}

TEST(HandComputedTest, TorusCylinderConeCubePlane) {
    Primitive torus = primitive(PrimitiveKind::Torus, 4, 4);
    torus.radius = 1, torus.tube = 0.25;
    MeshData t = tessellate(torus);
    // (i, j) = (1, 1): φ = −π/2, ψ = π/2: p = ((1 + 0)·(−1), 0.25, 0), n = (0, 1, 0), uv (1/4, 1/4).
    expectUv(t, {-1, 0.25, 0}, {0, 1, 0}, 0.25, 0.25, "torus (1, 1)");
    // (2, 2): φ = 0, ψ = π: p = (0, 0, 0.75), n = (0, 0, −1), uv (1/2, 1/2).
    expectUv(t, {0, 0, 0.75}, {0, 0, -1}, 0.5, 0.5, "torus (2, 2)");

    Primitive cylinder = primitive(PrimitiveKind::Cylinder, 4);
    cylinder.radius = 1, cylinder.height = 2;
    MeshData c = tessellate(cylinder);
    expectUv(c, {-1, 1, 0}, {-1, 0, 0}, 0.25, 1, "cylinder side, top row");
    expectUv(c, {-1, -1, 0}, {-1, 0, 0}, 0.25, 0, "cylinder side, bottom row");
    expectUv(c, {0, 1, 1}, {0, 1, 0}, 0.5, 0, "top cap: (½ + x/2r, ½ − z/2r)");
    expectUv(c, {0, -1, 1}, {0, -1, 0}, 0.5, 1, "bottom cap: (½ + x/2r, ½ + z/2r)");
    expectUv(c, {1, 1, 0}, {0, 1, 0}, 1, 0.5, "top cap at +x");

    Primitive cone = primitive(PrimitiveKind::Cone, 4);
    cone.radius = 1, cone.height = 2;
    MeshData k = tessellate(cone);
    // Base ring at φ = −π/2: n = (h sinφ, r, h cosφ)/√(h² + r²) = (−2, 1, 0)/√5, uv (1/4, 0).
    expectUv(k, {-1, -1, 0}, {-2 / std::sqrt(5.0), 1 / std::sqrt(5.0), 0}, 0.25, 0, "cone base ring");
    // The apex vertex of slice 0 has the slice's middle φ = −3π/4 and u = 1/8.
    double sx = std::sin(-0.75 * M_PI), cz = std::cos(-0.75 * M_PI);
    expectUv(k, {0, 1, 0}, {2 * sx / std::sqrt(5.0), 1 / std::sqrt(5.0), 2 * cz / std::sqrt(5.0)}, 0.125, 1, "cone apex, slice 0");

    Primitive cube = primitive(PrimitiveKind::Cube);
    cube.size = 2;
    MeshData q = tessellate(cube);
    EXPECT_EQ(q.vertexCount(), 24u);
    // Each face's uvs are its box mapping, unmirrored from outside: +x reads (−z, y), −x (z, y),
    // +y (x, −z), −y (x, z), +z (x, y), −z (−x, y).
    expectUv(q, {1, 1, 1}, {1, 0, 0}, 0, 1, "+x at (1, 1, 1)");
    expectUv(q, {-1, 1, 1}, {-1, 0, 0}, 1, 1, "−x at (−1, 1, 1)");
    expectUv(q, {1, 1, 1}, {0, 1, 0}, 1, 0, "+y at (1, 1, 1)");
    expectUv(q, {1, -1, 1}, {0, -1, 0}, 1, 1, "−y at (1, −1, 1)");
    expectUv(q, {1, 1, 1}, {0, 0, 1}, 1, 1, "+z at (1, 1, 1)");
    expectUv(q, {1, 1, -1}, {0, 0, -1}, 0, 1, "−z at (1, 1, −1)");

    Primitive plane = primitive(PrimitiveKind::Plane);
    plane.size = 2, plane.subdivisions = 2;
    MeshData p = tessellate(plane);
    // (i, j) = (2, 2): u = v = 1, p = (size·½, 0, −size·½) = (1, 0, −1); (1, 0): (0, 0, 1), uv (½, 0).
    expectUv(p, {1, 0, -1}, {0, 1, 0}, 1, 1, "plane (2, 2)");
    expectUv(p, {0, 0, 1}, {0, 1, 0}, 0.5, 0, "plane (1, 0)");
    EXPECT_EQ(p.triangleCount(), 8u);
}

TEST(HandComputedTest, UniformAreaAndAngleWeightsAndCreases) {
    // Two triangles at vertex 0: A = (0,0,0) (2,0,0) (1,2,0), normal +z, area 2, angle at 0
    // atan2(2, 1) = 1.10715; B = (0,0,0) (0,1,0) (0,0,1), normal +x, area ½, angle π/2.
    auto mesh = [] {
        MeshData m;
        m.positions = {0, 0, 0, 2, 0, 0, 1, 2, 0, 0, 1, 0, 0, 0, 1};
        m.indices = {0, 1, 2, 0, 3, 4};
        return m;
    };
    auto normalAt0 = [](const MeshData& m, size_t corner) {
        uint32_t v = m.indices[corner];
        return std::array<double, 3>{m.normals[3 * v], m.normals[3 * v + 1], m.normals[3 * v + 2]};
    };
    auto expectNormal = [](std::array<double, 3> n, double x, double y, double z, const char* what) {
        double l = std::sqrt(x * x + y * y + z * z);
        EXPECT_NEAR(n[0], x / l, 1e-6) << what;
        EXPECT_NEAR(n[1], y / l, 1e-6) << what;
        EXPECT_NEAR(n[2], z / l, 1e-6) << what;
    };
    MeshData uniform = mesh(), area = mesh(), angle = mesh(), creased = mesh();
    computeNormals(uniform, NormalWeighting::Uniform);
    computeNormals(area, NormalWeighting::Area);
    computeNormals(angle, NormalWeighting::Angle);
    expectNormal(normalAt0(uniform, 0), 1, 0, 1, "uniform: (+z + +x)/‖·‖");
    expectNormal(normalAt0(area, 0), 0.5, 0, 2, "area: 2·(+z) + ½·(+x)");
    expectNormal(normalAt0(angle, 0), M_PI / 2, 0, std::atan2(2.0, 1.0), "angle: 1.107·(+z) + 1.571·(+x)");
    expectNormal(normalAt0(area, 1), 0, 0, 1, "a vertex of A alone");
    // At a crease angle below the faces' 90°, vertex 0 splits: each corner keeps its face's normal.
    computeNormals(creased, NormalWeighting::Uniform, 60);
    expectNormal(normalAt0(creased, 0), 0, 0, 1, "creased, A's corner");
    expectNormal(normalAt0(creased, 3), 1, 0, 0, "creased, B's corner");
    // 90° is within a crease angle of 90 (inclusive): not split.
    MeshData ninety = mesh();
    computeNormals(ninety, NormalWeighting::Uniform, 90);
    expectNormal(normalAt0(ninety, 3), 1, 0, 1, "crease 90, faces at 90°");
}

TEST(HandComputedTest, CheckerAndUvGridTexels) {
    auto texels = [](const std::string& source) {
        ParseResult r =
            parseScene(R"({"version": 1, "textures": {"t": {"source": )" + source +
                       R"(}}, "materials": {"m": {"texture": "t"}}, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "material": "m"}]})");
        EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].detail);
        Expected<TextureTexels> decoded = decodeTexture(r.value->textures.at("t"));
        EXPECT_TRUE(decoded) << (decoded ? "" : decoded.error());
        return decoded.value_or(TextureTexels{});
    };
    // texel (x, y) = colors[(⌊x·cx/W⌋ + ⌊y·cy/H⌋) mod 2], y from t = 0.
    TextureTexels c = texels(R"({"checker": {"size": [6, 4], "cells": [3, 2], "colors": [[1, 0, 0], [0, 0, 1]]}})");
    ASSERT_EQ(c.width, 6);
    ASSERT_EQ(c.height, 4);
    auto red = [&](int x, int y) { return c.at(x, y)[0] == 1 && c.at(x, y)[2] == 0; };
    EXPECT_TRUE(red(0, 0));
    EXPECT_TRUE(red(1, 1));
    EXPECT_FALSE(red(2, 0)) << "⌊2·3/6⌋ = 1";
    EXPECT_FALSE(red(1, 2)) << "⌊2·2/4⌋ = 1";
    EXPECT_TRUE(red(2, 3)) << "1 + 1";
    EXPECT_TRUE(red(5, 0)) << "⌊5·3/6⌋ = 2";
    // uv_grid: (⌊8x/W⌋/7, ⌊8y/H⌋/7, 0.5), black where x mod (W/8) = 0 or y mod (H/8) = 0.
    TextureTexels g = texels(R"({"uv_grid": {"size": [16, 32]}})");
    auto at = [&](int x, int y) { return g.at(x, y); };
    EXPECT_NEAR(at(3, 5)[0], 1 / 7.0, 1e-3);
    EXPECT_NEAR(at(3, 5)[1], 1 / 7.0, 1e-3) << "⌊8·5/32⌋ = 1";
    EXPECT_NEAR(at(3, 5)[2], 0.5, 1e-3);
    EXPECT_NEAR(at(15, 31)[0], 1, 1e-3);
    EXPECT_NEAR(at(15, 31)[1], 1, 1e-3);
    for (auto [x, y] : {std::pair{2, 5}, {3, 4}, {0, 9}, {14, 0}}) EXPECT_EQ(at(x, y)[0] + at(x, y)[1] + at(x, y)[2], 0) << x << "," << y << " is a grid line";
    EXPECT_EQ(at(2, 5)[3], 1) << "opaque";
}

TEST(HandComputedTest, MappingFunctionsAtChosenPoints) {
    MappingFrame unit{{0, 0, 0}, {2, 2, 2}};
    UvMapping m;
    m.type = UvMappingType::Box;
    auto box = [&](std::array<double, 3> p, std::array<double, 3> n) { return mapUv(m, unit, p, n); };
    // −y face: planar along y is (x, −z)/size + ½, then v mirrored: (x/2 + ½, 1 − (−z/2 + ½)).
    auto uv = box({0.5, -1, 0.5}, {0, -1, 0});
    EXPECT_NEAR(uv[0], 0.75, 1e-12);
    EXPECT_NEAR(uv[1], 0.75, 1e-12);
    // −x face: planar along x is (−z, y), u mirrored.
    uv = box({-1, 0.5, 0.5}, {-1, 0, 0});
    EXPECT_NEAR(uv[0], 0.75, 1e-12);
    EXPECT_NEAR(uv[1], 0.75, 1e-12);
    // Ties go to x, then y: a normal at 45° between x and y picks x.
    uv = box({1, 0.5, 0.5}, {s2, s2, 0});
    EXPECT_NEAR(uv[0], 0.25, 1e-12) << "planar along x: −z/2 + ½";
    m.type = UvMappingType::Spherical;
    uv = mapUv(m, unit, {0, 0, 1}, {0, 0, 1});
    EXPECT_NEAR(uv[0], 0.5, 1e-12) << "½ + atan2(0, 1)/2π";
    EXPECT_NEAR(uv[1], 0.5, 1e-12);
    uv = mapUv(m, unit, {1, 1, 0}, {1, 0, 0});
    EXPECT_NEAR(uv[0], 0.75, 1e-12) << "½ + atan2(1, 0)/2π";
    EXPECT_NEAR(uv[1], 0.75, 1e-12) << "asin(1/√2)/π + ½";
    m.type = UvMappingType::Cylindrical;
    uv = mapUv(m, unit, {-1, 0.5, 0}, {-1, 0, 0});
    EXPECT_NEAR(uv[0], 0.25, 1e-12);
    EXPECT_NEAR(uv[1], 0.75, 1e-12) << "y/size + ½";
}

TEST(HandComputedTest, AutoNearFarFromTheBoundingBoxes) {
    auto plan = [](const std::string& camera, const std::string& objects) {
        ParseResult r = parseScene(R"({"version": 1, "camera": )" + camera + R"(, "meshes": {"b": {"primitive": "cube"}}, "objects": )" + objects + "}");
        EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].detail);
        return planFrame(*r.value, buildMeshes(*r.value));
    };
    // A cube (±1) at the origin seen from z = 5: view depths 4..6 → far = 6 + 0.06, near = 4 − 0.04.
    FramePlan a = plan(R"({"eye": [0, 0, 5]})", R"([{"mesh": "b"}])");
    EXPECT_NEAR(a.far, 6.06, 1e-9);
    EXPECT_NEAR(a.near, 3.96, 1e-9);
    // The eye inside the box: z_min < 0, so near is far/10⁴ (perspective).
    FramePlan b = plan(R"({"eye": [0, 0, 0.5]})", R"([{"mesh": "b", "transform": {"scale": 3}}])");
    EXPECT_NEAR(b.far, 3.5 * 1.01, 1e-9);
    EXPECT_NEAR(b.near, 3.5 * 1.01 / 1e4, 1e-12);
    // Orthographic: near may be negative, no far/10⁴ floor.
    FramePlan c = plan(R"({"type": "orthographic", "eye": [0, 0, 0.5]})", R"([{"mesh": "b"}])");
    EXPECT_NEAR(c.near, -0.5 - 0.005, 1e-9);
    EXPECT_NEAR(c.far, 1.5 + 0.015, 1e-9);
    // Invisible objects do not count.
    FramePlan d = plan(R"({"eye": [0, 0, 5]})", R"([{"mesh": "b"}, {"mesh": "b", "visible": false, "transform": {"translate": [0, 0, -20]}}])");
    EXPECT_NEAR(d.far, 6.06, 1e-9);
}
