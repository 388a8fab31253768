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

namespace {

// ⌊65535·fract(w) + ½⌋: the uv buffer's level for a coordinate w (SCENE-FORMAT.md, version 1.2).
int fractLevel(double w) {
    return int(std::floor(65535 * (w - std::floor(w)) + 0.5));
}

// A plane of size 2 turned to face +z, filling an orthographic view of height 2 seen from +z:
// object space (X, 0, Z) is seen at world (X, −Z), pixel (i, j) of a 32×32 image at world
// ((2i + 1)/32 − 1, 1 − (2j + 1)/32).
std::string facingPlane(const std::string& uvMapping) {
    return R"({"version": 1.2, "output": {"width": 32, "height": 32, "buffers": ["color", "uv"]},
        "camera": {"type": "orthographic", "eye": [0, 0, 5], "height": 2},
        "meshes": {"p": {"primitive": "plane", "size": 2}},
        "objects": [{"mesh": "p", "transform": {"rotate": {"axis": [1, 0, 0], "angle": 90}}, "uv_mapping": )" +
           uvMapping + "}]}";
}

} // namespace

// Planar along y: u = X/2 + ½, v = −Z/2 + ½, i.e. u = (2i + 1)/64 and v = 1 − (2j + 1)/64; then
// scale and offset, and the buffer shows their fracts, B = 65535. The object is untextured: the
// uv buffer shows its mapping all the same.
TEST(ReferenceUvTest, APlanarMappedPlaneShowsFractOfItsScaledAndOffsetUvs) {
    struct Case {
        const char* mapping;
        double scale, offset;
    };
    for (const Case& c :
         {Case{R"({"type": "planar"})", 1, 0}, Case{R"({"type": "planar", "offset": [0.25, 0.25]})", 1, 0.25},
          Case{R"({"type": "planar", "scale": [3, 3]})", 3, 0}, Case{R"({"type": "planar", "scale": [3, 3], "offset": [-0.6, -0.6]})", 3, -0.6}}) {
        SCOPED_TRACE(c.mapping);
        Scene s = sceneFrom(facingPlane(c.mapping));
        auto r = reference::render(s, {.jitter = 0});
        Image uv = reference::bufferImage(r, Buffer::Uv, 32, 32);
        ASSERT_EQ(uv.channels, 3);
        ASSERT_EQ(uv.bitDepth, 16);
        for (int j = 1; j < 31; j += 3)
            for (int i = 1; i < 31; i += 3) {
                double u = (2 * i + 1) / 64.0, v = 1 - (2 * j + 1) / 64.0;
                EXPECT_NEAR(uv.sample16(i, j, 0), fractLevel(c.scale * u + c.offset), 1) << i << "," << j;
                EXPECT_NEAR(uv.sample16(i, j, 1), fractLevel(c.scale * v + c.offset), 1) << i << "," << j;
                EXPECT_EQ(uv.sample16(i, j, 2), 65535);
            }
    }
}

// The mapping in effect without uv_mapping: an untextured house (no natural uvs) is mapped
// spherically about its bounding-box centre (0, ½, 0); its front wall z = 1 faces the view.
TEST(ReferenceUvTest, AHouseWithoutUvsShowsItsDefaultSphericalMapping) {
    Scene s = sceneFrom(R"({"version": 1.2, "output": {"width": 40, "height": 40, "buffers": ["uv"]},
        "camera": {"type": "orthographic", "eye": [0, 0, 5], "target": [0, 0, 0], "height": 2},
        "meshes": {"h": {"primitive": "house"}}, "objects": [{"mesh": "h"}]})");
    auto r = reference::render(s, {.jitter = 0});
    Image uv = reference::bufferImage(r, Buffer::Uv, 40, 40);
    for (int j = 2; j < 38; j += 5)
        for (int i = 2; i < 38; i += 5) {
            double x = (2 * i + 1) / 40.0 - 1, y = 1 - (2 * j + 1) / 40.0;
            double px = x, py = y - 0.5, pz = 1, len = std::sqrt(px * px + py * py + pz * pz);
            EXPECT_NEAR(uv.sample16(i, j, 0), fractLevel(0.5 + std::atan2(px, pz) / (2 * M_PI)), 1) << i << "," << j;
            EXPECT_NEAR(uv.sample16(i, j, 1), fractLevel(std::asin(py / len) / M_PI + 0.5), 1) << i << "," << j;
        }
}

// `evaluate: "vertex"` interpolates the corners' (u, v) perspective-correctly: for the planar
// mapping, linear in object space, that is the fragment evaluation's value at every pixel (a
// screen-linear interpolation would not be, on a plane seen at a slant).
TEST(ReferenceUvTest, VertexEvaluationIsInterpolatedPerspectiveCorrectly) {
    auto uvOf = [](const char* type, const char* evaluate) {
        Scene s = sceneFrom(std::string(R"({"version": 1.2, "output": {"width": 48, "height": 48, "buffers": ["uv"]},
            "camera": {"eye": [0, 0.4, 1.6], "target": [0, 0, -0.4], "fov_y": 70},
            "meshes": {"p": {"primitive": "plane", "size": 2}},
            "objects": [{"mesh": "p", "transform": {"rotate": {"axis": [1, 0, 0], "angle": 20}}, "uv_mapping": {"scale": [2, 2], "type": ")") +
                            type + R"(", "evaluate": ")" + evaluate + R"("}}]})");
        auto r = reference::render(s, {.jitter = 0});
        return reference::bufferImage(r, Buffer::Uv, 48, 48);
    };
    Image vertex = uvOf("planar", "vertex"), fragment = uvOf("planar", "fragment");
    size_t compared = 0;
    for (int j = 0; j < 48; ++j)
        for (int i = 0; i < 48; ++i) {
            if (fragment.sample16(i, j, 2) == 0) continue;
            for (int c = 0; c < 2; ++c) EXPECT_NEAR(vertex.sample16(i, j, c), fragment.sample16(i, j, c), 1) << i << "," << j;
            ++compared;
        }
    EXPECT_GT(compared, 1000u);
    // The spherical mapping is not linear: per vertex, its two triangles show the classic
    // per-vertex result in u (v, on the mapping's equator, is constant), not the fragment's.
    Image sphericalVertex = uvOf("spherical", "vertex"), sphericalFragment = uvOf("spherical", "fragment");
    size_t differ = 0;
    for (int j = 0; j < 48; ++j)
        for (int i = 0; i < 48; ++i) differ += std::abs(sphericalVertex.sample16(i, j, 0) - sphericalFragment.sample16(i, j, 0)) > 100;
    EXPECT_GT(differ, 500u);
}

// The sphere's natural uvs, tessellated or analytic: the view's centre sees the point (0, 0, 1),
// at u = ½ + atan2(0, 1)/2π = ½ and v = ½ (a vertex of the 64 × 32 tessellation).
TEST(ReferenceUvTest, TheSphereFacingTheViewShowsUvOneHalfAtItsCentre) {
    Scene s = sceneFrom(R"({"version": 1.2, "output": {"width": 33, "height": 33, "buffers": ["color", "uv"]},
        "meshes": {"b": {"primitive": "sphere"}}, "objects": [{"mesh": "b"}]})");
    for (bool analytic : {false, true}) {
        auto r = reference::render(s, {.analyticSpheres = analytic, .jitter = 0});
        Image uv = reference::bufferImage(r, Buffer::Uv, 33, 33);
        EXPECT_NEAR(uv.sample16(16, 16, 0), 32768, 1) << "analytic " << analytic;
        EXPECT_NEAR(uv.sample16(16, 16, 1), 32768, 1) << "analytic " << analytic;
        EXPECT_EQ(uv.sample16(16, 16, 2), 65535);
        for (int c = 0; c < 3; ++c) EXPECT_EQ(uv.sample16(0, 0, c), 0) << "the background";
    }
}

namespace {

double srgb(double c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

} // namespace

// bit_depth 16: q = ⌊65535·c + ½⌋ after the colour-space encode, alpha linear, big-endian samples;
// the Conformance range holds the same levels.
TEST(ReferenceSixteenBitTest, AFlatColourIsQuantisedToSixteenBitsExactly) {
    for (const char* space : {"linear", "srgb"})
        for (int channels : {3, 4}) {
            SCOPED_TRACE(std::string(space) + ", " + std::to_string(channels) + " channels");
            Scene s = sceneFrom(std::string(R"({"version": 1.2, "output": {"width": 9, "height": 9, "bit_depth": 16, "color_space": ")") + space +
                                R"(", "channels": )" + std::to_string(channels) + R"(, "background": [0.6, 0.05, 1, 0.3]},
                "shading": "unlit", "materials": {"m": {"diffuse": [0.3, 0.7071, 0.002]}},
                "meshes": {"b": {"primitive": "cube", "size": 1}}, "objects": [{"mesh": "b", "material": "m"}]})");
            auto r = reference::render(s);
            ASSERT_EQ(r.image.bitDepth, 16);
            ASSERT_EQ(r.image.pixels.size(), size_t(9 * 9 * channels * 2));
            bool encoded = std::string(space) == "srgb";
            auto q = [&](double c) { return int(std::floor(65535 * (encoded ? srgb(c) : c) + 0.5)); };
            const double object[3] = {0.3, 0.7071, 0.002}, background[3] = {0.6, 0.05, 1};
            for (int c = 0; c < 3; ++c) {
                EXPECT_EQ(r.image.sample16(4, 4, c), q(object[c])) << "channel " << c;
                EXPECT_EQ(r.image.sample16(0, 0, c), q(background[c])) << "channel " << c;
                EXPECT_EQ(r.low[size_t(4 * 9 + 4) * channels + c], q(object[c]));
                EXPECT_EQ(r.high[size_t(4 * 9 + 4) * channels + c], q(object[c]));
            }
            if (channels == 4) {
                EXPECT_EQ(r.image.sample16(4, 4, 3), 65535);
                EXPECT_EQ(r.image.sample16(0, 0, 3), int(std::floor(65535 * 0.3 + 0.5))) << "alpha is never encoded";
            }
        }
}

// The same lit sphere at 8 and 16 bits: q₈ = round(q₁₆/257) within 1 (both round one exact value),
// yet the 16-bit image carries levels that no 8-bit one has (it is not an 8-bit image widened);
// every pixel lies within its own Conformance range.
TEST(ReferenceSixteenBitTest, TheEightBitImageIsTheSixteenBitOneRoundedToEightBits) {
    const std::string scene = R"({"version": 1.2, "output": {"width": 40, "height": 40, "color_space": "srgb", "bit_depth": BITS},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": [2, 3, 4]}],
        "materials": {"m": {"diffuse": [0.8, 0.4, 0.2], "specular": [0.5, 0.5, 0.5], "shininess": 20}},
        "meshes": {"b": {"primitive": "sphere", "slices": 24, "stacks": 12}}, "objects": [{"mesh": "b", "material": "m"}]})";
    auto withBits = [&](int bits) {
        std::string text = scene;
        text.replace(text.find("BITS"), 4, std::to_string(bits));
        return reference::render(sceneFrom(text));
    };
    reference::Result r8 = withBits(8), r16 = withBits(16);
    ASSERT_EQ(r8.image.bitDepth, 8);
    ASSERT_EQ(r16.image.bitDepth, 16);
    size_t between = 0;
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 40; ++x)
            for (int c = 0; c < 4; ++c) {
                int q16 = r16.image.sample16(x, y, c), q8 = r8.image.at(x, y)[c];
                EXPECT_NEAR(q8, std::lround(q16 / 257.0), 1) << x << "," << y << " channel " << c;
                size_t k = size_t(y * 40 + x) * 4 + size_t(c);
                EXPECT_LE(r16.low[k], q16);
                EXPECT_GE(r16.high[k], q16);
                EXPECT_LE(r16.high[k], 65535);
                EXPECT_LE(r8.high[k], 255) << "8-bit scenes keep 8-bit levels in the range";
                between += q16 % 257 != 0;
            }
    EXPECT_GT(between, 500u); // measured: 901 of the 6,400 samples
}

// A toon outline paints its colour at the output's depth too, into the image and the range.
TEST(ReferenceSixteenBitTest, AToonOutlineIsPaintedInSixteenBitLevels) {
    Scene s = sceneFrom(R"({"version": 1.2, "output": {"width": 40, "height": 40, "bit_depth": 16}, "shading": "toon",
        "materials": {"m": {"toon": {"outline": [0.2, 0.45, 0.9], "outline_width": 2}}},
        "meshes": {"b": {"primitive": "sphere"}}, "objects": [{"mesh": "b", "material": "m"}]})");
    auto r = reference::render(s);
    size_t outlined = 0;
    const double outline[3] = {0.2, 0.45, 0.9};
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < 40; ++x) {
            size_t p = size_t(y * 40 + x);
            if (!r.outline[p]) continue;
            ++outlined;
            for (int c = 0; c < 3; ++c) {
                int q = int(std::floor(65535 * outline[c] + 0.5));
                EXPECT_EQ(r.image.sample16(x, y, c), q);
                EXPECT_EQ(r.low[4 * p + size_t(c)], q);
                EXPECT_EQ(r.high[4 * p + size_t(c)], q);
            }
            EXPECT_EQ(r.image.sample16(x, y, 3), 65535);
        }
    EXPECT_GT(outlined, 50u);
}

// fract at the edge of its range: a u′ just below an integer shows 65535 (never wraps to 0 by
// rounding, never goes negative), and a negative u′ its positive fract.
TEST(ReferenceUvTest, FractsOfNegativeAndNearlyIntegerCoordinates) {
    reference::Result r;
    r.object = {0, 0, 0, -1};
    r.uv = {-1e-20, -0.25, 2 - 1e-9, 7.0, -3.75, 0.5, 0.1, 0.2};
    Image uv = reference::bufferImage(r, Buffer::Uv, 4, 1);
    EXPECT_EQ(uv.sample16(0, 0, 0), 65535);
    EXPECT_EQ(uv.sample16(0, 0, 1), 49151);
    EXPECT_EQ(uv.sample16(1, 0, 0), 65535);
    EXPECT_EQ(uv.sample16(1, 0, 1), 0);
    EXPECT_EQ(uv.sample16(2, 0, 0), 16384);
    EXPECT_EQ(uv.sample16(2, 0, 1), 32768);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(uv.sample16(3, 0, c), 0) << "the background";
}
