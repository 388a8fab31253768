// The CPU reference itself, against values worked out by hand from SCENE-FORMAT.md's formulas.
#include "assets/MeshImport.h"
#include "protocol/Resolve.h"
#include "protocol/SceneParser.h"
#include "reference/Primitives.h"
#include "reference/ReferenceRenderer.h"
#include "renderer/FramePlan.h"
#include "renderer/Geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace trompe;

namespace {
Scene sceneFrom(const std::string& json) {
    ParseResult r = parseScene(json);
    EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].detail);
    return *r.value;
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

// The product's tessellator (renderer/Geometry.cpp) against the reference's, written from the
// format's text alone: the same triangles, each with the same three corners (position, normal, uv)
// in the same winding, whatever order either lists them in.
TEST(ReferenceTessellationTest, EveryPrimitiveHasTheFormatsTrianglesInTheProductAndTheReference) {
    std::vector<Primitive> cases;
    for (PrimitiveKind kind : {PrimitiveKind::Sphere, PrimitiveKind::Cylinder, PrimitiveKind::Cone, PrimitiveKind::Cube, PrimitiveKind::Plane,
                               PrimitiveKind::Torus, PrimitiveKind::House}) {
        Primitive p;
        p.kind = kind;
        p.slices = 12, p.stacks = 7, p.subdivisions = 3;
        cases.push_back(p);
        p.radius = 0.7, p.height = 3, p.size = 1.5, p.tube = 0.4, p.slices = 5, p.stacks = 3, p.subdivisions = 1, p.caps = false;
        cases.push_back(p);
    }
    for (const Primitive& p : cases) {
        SCOPED_TRACE("kind " + std::to_string(int(p.kind)) + ", slices " + std::to_string(p.slices) + (p.caps ? "" : ", no caps"));
        MeshData product = tessellate(p);
        reference::RefMesh ref = reference::tessellate(p);
        ASSERT_EQ(product.triangleCount(), ref.indices.size() / 3);
        ASSERT_EQ(product.uvs.empty(), ref.uvs.empty());
        Mesh mesh;
        mesh.source = p;
        ASSERT_EQ(resolveMesh(mesh).hasUvs, !ref.uvs.empty()) << "the uv mapping's default follows it (protocol/Resolve.h)";
        ASSERT_EQ(resolveMesh(mesh).triangles, ref.indices.size() / 3);
        // A corner as 8 numbers: position, normal, uv (the product's relative to its origin).
        auto productCorner = [&](uint32_t v) {
            std::array<double, 8> c{};
            for (int k = 0; k < 3; ++k) c[k] = product.positions[3 * v + k] + product.origin[k], c[3 + k] = product.normals[3 * v + k];
            if (!product.uvs.empty()) c[6] = product.uvs[2 * v], c[7] = product.uvs[2 * v + 1];
            return c;
        };
        auto refCorner = [&](uint32_t v) {
            std::array<double, 8> c{ref.positions[v].x, ref.positions[v].y, ref.positions[v].z, ref.normals[v].x, ref.normals[v].y, ref.normals[v].z, 0, 0};
            if (!ref.uvs.empty()) c[6] = ref.uvs[v].x, c[7] = ref.uvs[v].y;
            return c;
        };
        auto distance = [](const std::array<double, 8>& a, const std::array<double, 8>& b) {
            double d = 0;
            for (int k = 0; k < 8; ++k) d = std::max(d, std::fabs(a[k] - b[k]));
            return d;
        };
        std::vector<bool> used(product.triangleCount(), false);
        size_t unmatched = 0;
        for (size_t t = 0; t < ref.indices.size() / 3; ++t) {
            std::array<std::array<double, 8>, 3> r{refCorner(ref.indices[3 * t]), refCorner(ref.indices[3 * t + 1]), refCorner(ref.indices[3 * t + 2])};
            bool found = false;
            for (size_t u = 0; u < product.triangleCount() && !found; ++u) {
                if (used[u]) continue;
                std::array<std::array<double, 8>, 3> q{productCorner(product.indices[3 * u]), productCorner(product.indices[3 * u + 1]),
                                                       productCorner(product.indices[3 * u + 2])};
                for (int rot = 0; rot < 3 && !found; ++rot) // the same winding, any first corner
                    if (distance(r[0], q[rot]) < 1e-5 && distance(r[1], q[(rot + 1) % 3]) < 1e-5 && distance(r[2], q[(rot + 2) % 3]) < 1e-5)
                        found = used[u] = true;
            }
            if (!found && ++unmatched <= 3)
                ADD_FAILURE() << "reference triangle " << t << " at (" << r[0][0] << ", " << r[0][1] << ", " << r[0][2] << "), (" << r[1][0] << ", " << r[1][1]
                              << ", " << r[1][2] << "), (" << r[2][0] << ", " << r[2][1] << ", " << r[2][2] << ") uv (" << r[0][6] << ", " << r[0][7]
                              << ") has no match in the product";
        }
        EXPECT_EQ(unmatched, 0u);
    }
}

// The reference plans its frame itself (model matrices from the transforms and the meshes' local
// origins, near/far "auto" from the format's rule) rather than taking the product's FramePlan:
// both must find the same near and far for every example, seen from its own camera and from
// cameras inside, behind and far from the scene.
TEST(ReferenceFrameTest, NearAndFarAutoAreThoseOfTheProductsFramePlan) {
    size_t compared = 0;
    for (const auto& entry : std::filesystem::directory_iterator(std::string(TROMPE_SOURCE_DIR) + "/examples")) {
        if (entry.path().extension() != ".json") continue;
        std::ifstream in(entry.path());
        std::stringstream text;
        text << in.rdbuf();
        ParseResult parsed = parseScene(text.str());
        ASSERT_TRUE(parsed.ok()) << entry.path();
        Scene scene = std::move(*parsed.value);
        ASSERT_TRUE(importMeshFiles(scene).empty()) << entry.path();
        if (!scene.views.empty()) scene.camera = scene.views.front().camera, scene.views.clear();
        scene.output.width = 24, scene.output.height = 18, scene.output.samples = 1;
        scene.output.buffers = {Buffer::Color};
        Camera original = scene.camera;
        for (int variant = 0; variant < 4; ++variant) {
            scene.camera = original;
            if (variant == 1) scene.camera.eye = {0.1, 0.2, 0.3};                                                        // inside or among the objects
            if (variant == 2) scene.camera.eye = {1e4, -3e3, 2e4};                                                       // far away
            if (variant == 3) scene.camera.eye = {original.target[0], original.target[1] + 7, original.target[2] + 0.5}; // above
            SCOPED_TRACE(entry.path().filename().string() + " variant " + std::to_string(variant));
            MeshCache meshes = buildMeshes(scene);
            FramePlan plan = planFrame(scene, meshes);
            reference::Result r = reference::render(scene);
            if (plan.drawNothing) continue;
            double scale = std::max({1.0, std::fabs(plan.near), std::fabs(plan.far)});
            EXPECT_NEAR(r.near, plan.near, 1e-6 * scale);
            EXPECT_NEAR(r.far, plan.far, 1e-6 * scale);
            ++compared;
        }
    }
    EXPECT_GE(compared, 30u);
}

// compute_normals: the product's (Geometry.cpp, which splits vertices at creases) against the
// reference's per-corner rule, corner by corner, on meshes with shared, welded, sharp and
// degenerate corners, for every weighting and crease angles from 0 to 180.
TEST(ReferenceNormalsTest, ComputedNormalsAgreeCornerByCornerForEveryWeightingAndCrease) {
    std::vector<MeshData> meshes;
    {
        // A pyramid over a square, its apex off-centre, with its base split in two and a repeated
        // (unwelded) copy of one corner: sharp edges, unequal areas and angles, a weld.
        MeshData m;
        m.positions = {0, 0, 0, 2, 0, 0, 2, 0, 2, 0, 0, 2, 0.5f, 1.5f, 0.8f, 2, 0, 0};
        m.indices = {0, 4, 5, 1, 4, 2, 2, 4, 3, 3, 4, 0, 0, 2, 1, 0, 3, 2, 0, 0, 4};
        meshes.push_back(m);
    }
    for (int seed = 1; seed <= 4; ++seed) {
        // A bumpy grid: smooth enough that a crease of 30° splits some corners and not others.
        MeshData m;
        const int n = 6;
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i)
                m.positions.insert(m.positions.end(), {float(i), float(0.4 * std::sin(seed * i * 1.3) * std::cos(seed * j * 0.7)), float(j)});
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + n + 2, d = a + n + 1;
                m.indices.insert(m.indices.end(), {a, d, c, a, c, b});
            }
        meshes.push_back(m);
    }
    size_t corners = 0;
    for (size_t k = 0; k < meshes.size(); ++k)
        for (NormalWeighting weighting : {NormalWeighting::Uniform, NormalWeighting::Area, NormalWeighting::Angle})
            for (double crease : {0.0, 10.0, 30.0, 60.0, 120.0, 179.0, 180.0}) {
                SCOPED_TRACE("mesh " + std::to_string(k) + ", weighting " + std::to_string(int(weighting)) + ", crease " + std::to_string(crease));
                MeshData product = meshes[k];
                computeNormals(product, weighting, crease);
                std::vector<glm::dvec3> ref = reference::cornerNormals(meshes[k].positions, meshes[k].indices, weighting, crease);
                ASSERT_EQ(product.indices.size(), ref.size());
                for (size_t corner = 0; corner < ref.size(); ++corner) {
                    uint32_t t = uint32_t(corner / 3);
                    const float* p = &meshes[k].positions[3 * meshes[k].indices[3 * t]];
                    const float* q = &meshes[k].positions[3 * meshes[k].indices[3 * t + 1]];
                    const float* r = &meshes[k].positions[3 * meshes[k].indices[3 * t + 2]];
                    glm::dvec3 e1(q[0] - p[0], q[1] - p[1], q[2] - p[2]), e2(r[0] - p[0], r[1] - p[1], r[2] - p[2]);
                    if (glm::length(glm::cross(e1, e2)) == 0) continue; // a zero-area triangle draws nothing
                    const float* n = &product.normals[3 * product.indices[corner]];
                    EXPECT_NEAR(n[0], ref[corner].x, 1e-6) << "corner " << corner;
                    EXPECT_NEAR(n[1], ref[corner].y, 1e-6) << "corner " << corner;
                    EXPECT_NEAR(n[2], ref[corner].z, 1e-6) << "corner " << corner;
                    ++corners;
                }
            }
    EXPECT_GT(corners, 2000u);
}
