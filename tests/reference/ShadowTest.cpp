// Format 1.2's shadows in the CPU reference, against geometry worked out by hand from
// SCENE-FORMAT.md ("Shadows, normative"): a sphere's shadow disc, ellipse and spot-lit disc on a
// plane seen from above, receive_shadows and cast_shadows, a light inside a closed cube, Gouraud's
// per-vertex and flat's per-centroid decisions, scales of 1e-20 and 1e20, and the BVH itself.
#include "protocol/SceneParser.h"
#include "reference/ReferenceRenderer.h"
#include "reference/ShadowBvh.h"
#include "reference/Ties.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <iomanip>
#include <random>
#include <sstream>

using namespace trompe;
using glm::dvec3;

namespace {

Scene sceneFrom(const std::string& json) {
    ParseResult r = parseScene(json);
    EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].pointer + " " + r.problems[0].detail);
    return *r.value;
}

constexpr int side = 64;

// A number as JSON text, all its digits (std::to_string writes 1e-20 as 0.000000).
std::string num(double v) {
    std::ostringstream out;
    out << std::setprecision(17) << v;
    return out.str();
}

// A plane of size 20 at y = 0 (object 0) and a sphere of radius 1 centred at (0, 2, 0) (object 1),
// seen from straight above by an orthographic camera 8 wide; ambient 0.1 and `light` (lights[1]).
// Every length is multiplied by `s`.
std::string discScene(const std::string& light, double s = 1, const std::string& planeExtra = "", const std::string& sphereExtra = "") {
    auto n = [s](double v) { return num(v * s); };
    return R"({"version": 1.2, "output": {"width": 64, "height": 64},
        "camera": {"type": "orthographic", "eye": [0, )" +
           n(10) + R"(, 0], "target": [0, 0, 0], "up": [0, 0, -1], "height": )" + n(8) + R"(},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, )" +
           light + R"(],
        "meshes": {"ground": {"primitive": "plane", "size": )" +
           n(20) + R"(}, "ball": {"primitive": "sphere", "radius": )" + n(1) + R"(}},
        "objects": [{"mesh": "ground")" +
           planeExtra + R"(}, {"mesh": "ball", "transform": {"translate": [0, )" + n(2) + R"(, 0]})" + sphereExtra + "}]}";
}

// The world point of plane pixel (i, j) under discScene's camera (scale 1).
dvec3 planePoint(int i, int j) {
    return {((2.0 * i + 1) / side - 1) * 4, 0, -(1 - (2.0 * j + 1) / side) * 4};
}

// The distance from c to the segment (or, with an infinite end, the ray) from a along d, t ∈ [0, tMax].
double distanceTo(const dvec3& c, const dvec3& a, const dvec3& d, double tMax) {
    double t = std::clamp(glm::dot(c - a, d) / glm::dot(d, d), 0.0, tMax);
    return glm::length(a + t * d - c);
}

// For every plane pixel outside the sphere's image: classify(P) is 1 (in shadow), 0 (lit) or −1
// (too near an edge to say); a shadowed pixel shows `dark`, a lit one lit(P), and Result::shadowed
// says which (lights[1], bit 1). Returns the pixels of each class.
std::pair<int, int> expectClasses(const reference::Result& r, const std::function<int(const dvec3&)>& classify, double dark,
                                  const std::function<double(const dvec3&)>& lit) {
    int shadowed = 0, lighted = 0;
    for (int j = 0; j < side; ++j)
        for (int i = 0; i < side; ++i) {
            size_t p = size_t(j) * side + i;
            dvec3 P = planePoint(i, j);
            if (r.object[p] != 0 || std::hypot(P.x, P.z) < 1.05) continue;
            int c = classify(P);
            if (c < 0) continue;
            double expected = std::min(c == 1 ? dark : lit(P), 1.0); // the output clamps
            (c == 1 ? shadowed : lighted)++;
            EXPECT_NEAR(r.image.at(i, j)[0], 255 * expected, 1.0) << "pixel " << i << "," << j << (c == 1 ? " in shadow" : " lit");
            EXPECT_EQ(r.shadowed[p], c == 1 ? 2u : 0u) << "pixel " << i << "," << j;
        }
    return {shadowed, lighted};
}

// The point light at (0, 6, 0): the shadow cone's half-angle is asin(1/4) (the sphere's centre 4
// below it), so the disc on the plane has radius 6·tan(asin ¼) ≈ 1.549.
const dvec3 bulb(0, 6, 0);
int pointClass(const dvec3& P) {
    double d = distanceTo(dvec3(0, 2, 0), P, bulb - P, 1);
    return std::fabs(d - 1) < 0.03 ? -1 : d < 1 ? 1 : 0;
}
double pointLit(const dvec3& P, double ambient) {
    return 0.8 * ambient + 0.8 * glm::normalize(bulb - P).y;
}

} // namespace

TEST(ReferenceShadowTest, SphereOverAPlaneCastsTheExactDiscUnderAPointLight) {
    const double discRadius = 6 * std::tan(std::asin(0.25));
    for (bool analytic : {true, false}) {
        SCOPED_TRACE(analytic ? "analytic sphere" : "tessellated sphere");
        // The light's own ambient term (0.2) is never shadowed: the disc shows Ka·(0.1 + 0.2).
        Scene s = sceneFrom(discScene(R"({"type": "point", "position": [0, 6, 0], "shadows": true, "ambient": [0.2, 0.2, 0.2]})"));
        reference::Result r = reference::render(s, {.analyticSpheres = analytic});
        auto [dark, lit] = expectClasses(r, pointClass, 0.8 * 0.3, [](const dvec3& P) { return pointLit(P, 0.3); });
        // The ring between the sphere's image (radius 1) and the disc (1.549) is dark.
        EXPECT_GT(dark, 80);
        EXPECT_GT(lit, 2000);
        int i = int(std::floor((1.3 / 4 + 1) * side / 2)); // x = 1.3: inside the disc
        EXPECT_LT(1.3, discRadius);
        EXPECT_NEAR(r.image.at(i, side / 2)[0], 255 * 0.24, 1.0);
    }
}

TEST(ReferenceShadowTest, WithoutShadowsOrReceiveOrCastTheDiscIsLit) {
    const std::string light = R"({"type": "point", "position": [0, 6, 0], "shadows": true})";
    for (int variant = 0; variant < 3; ++variant) {
        SCOPED_TRACE("variant " + std::to_string(variant));
        std::string scene = variant == 0   ? discScene(R"({"type": "point", "position": [0, 6, 0]})")
                            : variant == 1 ? discScene(light, 1, R"(, "receive_shadows": false)")
                                           : discScene(light, 1, "", R"(, "cast_shadows": false)");
        reference::Result r = reference::render(sceneFrom(scene));
        auto [dark, lit] = expectClasses(
            r, [](const dvec3& P) { return pointClass(P) < 0 ? -1 : 0; }, 0, [](const dvec3& P) { return pointLit(P, 0.1); });
        EXPECT_EQ(dark, 0);
        EXPECT_GT(lit, 2000);
    }
}

TEST(ReferenceShadowTest, DirectionalLightCastsTheSpheresCylinder) {
    const dvec3 direction = glm::normalize(dvec3(1, -2, 0.5));
    Scene s = sceneFrom(discScene(R"({"type": "directional", "direction": [1, -2, 0.5], "shadows": true})"));
    reference::Result r = reference::render(s, {.analyticSpheres = true});
    auto classify = [&](const dvec3& P) {
        double d = distanceTo(dvec3(0, 2, 0), P, -direction, HUGE_VAL);
        return std::fabs(d - 1) < 0.03 ? -1 : d < 1 ? 1 : 0;
    };
    auto [dark, lit] = expectClasses(r, classify, 0.08, [&](const dvec3&) { return 0.08 + 0.8 * -direction.y; });
    EXPECT_GT(dark, 100); // the ellipse, 1.25 long beyond the sphere's image
    EXPECT_GT(lit, 2000);
}

TEST(ReferenceShadowTest, SpotLightShadowsInsideItsConeOnly) {
    Scene s = sceneFrom(discScene(R"({"type": "spot", "position": [0, 6, 0], "direction": [0, -1, 0], "cutoff": 25, "shadows": true})"));
    reference::Result r = reference::render(s, {.analyticSpheres = true});
    const double cone = 6 * std::tan(25 * M_PI / 180);
    // Outside the cone the light adds nothing and no shadow is asked (bit clear): ambient only.
    auto classify = [&](const dvec3& P) { return std::fabs(std::hypot(P.x, P.z) - cone) < 0.03 ? -1 : std::hypot(P.x, P.z) > cone ? 0 : pointClass(P); };
    auto lit = [&](const dvec3& P) { return std::hypot(P.x, P.z) > cone ? 0.08 : pointLit(P, 0.1); };
    auto [dark, lighted] = expectClasses(r, classify, 0.08, lit);
    EXPECT_GT(dark, 80);
    EXPECT_GT(lighted, 2000);
}

TEST(ReferenceShadowTest, ViewSpaceLightShadowsAsTheSameWorldLight) {
    // The camera at (0, 10, 0) looks down −y: view-space (0, 0, −4) is world (0, 6, 0).
    reference::Result world = reference::render(sceneFrom(discScene(R"({"type": "point", "position": [0, 6, 0], "shadows": true})")));
    reference::Result view = reference::render(sceneFrom(discScene(R"({"type": "point", "position": [0, 0, -4], "space": "view", "shadows": true})")));
    ASSERT_EQ(world.image.pixels.size(), view.image.pixels.size());
    for (size_t k = 0; k < world.image.pixels.size(); ++k) EXPECT_NEAR(world.image.pixels[k], view.image.pixels[k], 1) << "byte " << k;
    EXPECT_EQ(world.shadowed, view.shadowed);
    EXPECT_GT(std::count(world.shadowed.begin(), world.shadowed.end(), 2u), 80);
}

TEST(ReferenceShadowTest, LightInsideAClosedCubeLightsTheInsideAndNothingOutside) {
    const std::string objects = R"("meshes": {"ground": {"primitive": "plane", "size": 20}, "box": {"primitive": "cube"}},
        "objects": [{"mesh": "ground"}, {"mesh": "box", "transform": {"translate": [0, 2, 0]}}]})";
    const std::string lights =
        R"("lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": [0.2, 2.1, -0.1], "shadows": true}],)";
    // From above: the plane around the cube gets no light at all.
    reference::Result outside = reference::render(sceneFrom(R"({"version": 1.2, "output": {"width": 32, "height": 32},
        "camera": {"type": "orthographic", "eye": [0, 10, 0], "target": [0, 0, 0], "up": [0, 0, -1], "height": 8}, )" +
                                                            lights + objects));
    int plane = 0;
    for (size_t p = 0; p < outside.object.size(); ++p) {
        if (outside.object[p] != 0) continue;
        ++plane;
        EXPECT_NEAR(outside.linear[4 * p], 0.08, 1e-12) << "pixel " << p;
        EXPECT_EQ(outside.shadowed[p], 2u) << "pixel " << p;
    }
    EXPECT_GT(plane, 500);
    // From inside: every wall seen (its inner side, after the two-sided flip) is lit, none shadowed.
    reference::Result inside = reference::render(sceneFrom(R"({"version": 1.2, "output": {"width": 32, "height": 32},
        "camera": {"eye": [0, 2, 0.5], "target": [0, 2, -1], "fov_y": 90}, )" +
                                                           lights + objects));
    for (size_t p = 0; p < inside.object.size(); ++p) {
        ASSERT_EQ(inside.object[p], 1) << "pixel " << p;
        EXPECT_EQ(inside.shadowed[p], 0u) << "pixel " << p;
        EXPECT_GT(inside.linear[4 * p], 0.08 + 0.1) << "pixel " << p;
    }
}

TEST(ReferenceShadowTest, LightsOnASurfaceOrAtAVertexGiveNoNaN) {
    for (const char* position : {"[0, 3, 0]", "[0, 0, 0]", "[1, 3, 1]", "[0, 1, 0]"}) {
        SCOPED_TRACE(position);
        reference::Result r = reference::render(sceneFrom(R"({"version": 1.2, "output": {"width": 24, "height": 24},
            "camera": {"eye": [3, 6, 5], "target": [0, 1, 0]},
            "lights": [{"type": "point", "position": )" + std::string(position) +
                                                          R"(, "shadows": true}, {"type": "spot", "position": )" + position +
                                                          R"(, "direction": [0, -1, 0], "cutoff": 80, "shadows": true}],
            "meshes": {"ground": {"primitive": "plane", "size": 6}, "box": {"primitive": "cube"}},
            "objects": [{"mesh": "ground"}, {"mesh": "box", "transform": {"translate": [0, 2, 0]}}]})"));
        for (double v : r.linear) ASSERT_TRUE(std::isfinite(v));
    }
}

namespace {

// A plane of size 4 in 2×2 quads (its centre vertex at the origin), shaded `mode`, a small cube
// (size `cube`) at `at` + (0, 1, 0) and a point light at `at` + (0, 3, 0); seen from above.
Scene smallShadowScene(const std::string& mode, int subdivisions, dvec3 at, double cube, bool shadows) {
    auto v = [](const dvec3& p) { return "[" + std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + "]"; };
    return sceneFrom(R"({"version": 1.2, "output": {"width": 64, "height": 64}, "shading": ")" + mode + R"(",
        "camera": {"type": "orthographic", "eye": [0, 10, 0], "target": [0, 0, 0], "up": [0, 0, -1], "height": 4.4},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": )" +
                     v(at + dvec3(0, 3, 0)) + R"(, "shadows": )" + (shadows ? "true" : "false") + R"(}],
        "meshes": {"ground": {"primitive": "plane", "size": 4, "subdivisions": )" +
                     std::to_string(subdivisions) + R"(}, "box": {"primitive": "cube", "size": )" + std::to_string(cube) + R"(}},
        "objects": [{"mesh": "ground"}, {"mesh": "box", "transform": {"translate": )" +
                     v(at + dvec3(0, 1, 0)) + "}}]}");
}

dvec3 smallPoint(int i, int j) {
    return {((2.0 * i + 1) / side - 1) * 2.2, 0, -(1 - (2.0 * j + 1) / side) * 2.2};
}

} // namespace

TEST(ReferenceShadowTest, GouraudShadowsPerVertexAndInterpolates) {
    // The cube's shadow covers the centre vertex only (|x|, |z| < 0.16 around it): Gouraud loses
    // that vertex's diffuse term, 0.8·N·L·att = 0.8, weighted by its barycentric coordinate over
    // the whole star of triangles around it, far beyond the shadow itself; elsewhere nothing.
    reference::Result with = reference::render(smallShadowScene("gouraud", 2, dvec3(0), 0.2, true));
    reference::Result without = reference::render(smallShadowScene("gouraud", 2, dvec3(0), 0.2, false));
    int far = 0;
    for (int j = 0; j < side; ++j)
        for (int i = 0; i < side; ++i) {
            size_t p = size_t(j) * side + i;
            dvec3 P = smallPoint(i, j);
            if (with.object[p] != 0 || std::max(std::fabs(P.x), std::fabs(P.z)) > 1.98) continue;
            // The centre vertex's barycentric coordinate: the plane's diagonals run from (x, z) to
            // (x + 2, z − 2), so its star is a hexagon.
            double hat = std::max(0.0, P.x * P.z < 0 ? 1 - std::max(std::fabs(P.x), std::fabs(P.z)) / 2 : 1 - (std::fabs(P.x) + std::fabs(P.z)) / 2);
            EXPECT_NEAR(without.linear[4 * p] - with.linear[4 * p], 0.8 * hat, 1e-6) << "pixel " << i << "," << j;
            if (hat > 0.3 && std::hypot(P.x, P.z) > 0.5) ++far;
        }
    EXPECT_GT(far, 300);
}

TEST(ReferenceShadowTest, FlatShadowsAtTheCentroid) {
    // Plane triangles {a, b, c} (x + z < 0) and {a, c, d} (x + z > 0), centroids ∓(2/3, 0, 2/3):
    // the cube above the first centroid darkens that whole triangle and nothing of the other.
    // (The light is placed at 6 decimals, the plane in float: agreement to 10⁻⁶.)
    const dvec3 centroid(-2.0 / 3, 0, -2.0 / 3), other(2.0 / 3, 0, 2.0 / 3), light = centroid + dvec3(0, 3, 0);
    reference::Result r = reference::render(smallShadowScene("flat", 1, centroid, 0.3, true));
    const double lit = 0.08 + 0.8 * glm::normalize(light - other).y;
    int dark = 0, lighted = 0;
    for (int j = 0; j < side; ++j)
        for (int i = 0; i < side; ++i) {
            size_t p = size_t(j) * side + i;
            dvec3 P = smallPoint(i, j);
            if (r.object[p] != 0 || std::max(std::fabs(P.x), std::fabs(P.z)) > 1.98 || std::fabs(P.x + P.z) < 0.05) continue;
            bool first = P.x + P.z < 0;
            EXPECT_NEAR(r.linear[4 * p], first ? 0.08 : lit, 1e-6) << "pixel " << i << "," << j;
            (first ? dark : lighted)++;
        }
    EXPECT_GT(dark, 1000);
    EXPECT_GT(lighted, 1000);
}

TEST(ReferenceShadowTest, ScalesOf1e20And1eMinus20GiveTheImageOfScale1) {
    const std::string light = R"({"type": "point", "position": [0, 6, 0], "shadows": true})";
    reference::Result one = reference::render(sceneFrom(discScene(light)));
    for (double s : {1e-20, 1e20}) {
        SCOPED_TRACE("scale " + std::to_string(s));
        std::string scaled = R"({"type": "point", "position": [0, )" + num(6 * s) + R"(, 0], "shadows": true})";
        reference::Result r = reference::render(sceneFrom(discScene(scaled, s)));
        ASSERT_EQ(r.image.pixels.size(), one.image.pixels.size());
        int differ = 0;
        for (size_t k = 0; k < r.image.pixels.size(); ++k) differ += std::abs(int(r.image.pixels[k]) - int(one.image.pixels[k])) > 1;
        EXPECT_EQ(differ, 0);
        EXPECT_EQ(std::count(r.shadowed.begin(), r.shadowed.end(), 2u), std::count(one.shadowed.begin(), one.shadowed.end(), 2u));
    }
    EXPECT_GT(std::count(one.shadowed.begin(), one.shadowed.end(), 2u), 80);
}

namespace {

// Random small triangles in the unit cube, as one world mesh of one casting object.
reference::WorldMesh triangleSoup(size_t count, double size, uint64_t seed) {
    std::mt19937_64 random(seed);
    std::uniform_real_distribution<double> unit(0, 1), edge(-size, size);
    reference::WorldMesh m;
    m.object = 0;
    for (size_t t = 0; t < count; ++t) {
        dvec3 p(unit(random), unit(random), unit(random));
        for (int k = 0; k < 3; ++k) {
            m.positions.push_back(k == 0 ? p : p + dvec3(edge(random), edge(random), edge(random)));
            m.indices.push_back(uint32_t(m.positions.size() - 1));
        }
    }
    return m;
}

// Möller–Trumbore over every triangle: the open segment from a to b meets one.
bool bruteForce(const reference::WorldMesh& m, const dvec3& a, const dvec3& b) {
    dvec3 d = b - a;
    for (size_t t = 0; t < m.indices.size() / 3; ++t) {
        dvec3 p0 = m.positions[3 * t], e1 = m.positions[3 * t + 1] - p0, e2 = m.positions[3 * t + 2] - p0;
        dvec3 pv = glm::cross(d, e2);
        double det = glm::dot(e1, pv);
        if (det == 0) continue;
        dvec3 tv = a - p0, qv = glm::cross(tv, e1);
        double u = glm::dot(tv, pv) / det, v = glm::dot(d, qv) / det, s = glm::dot(e2, qv) / det;
        if (u >= 0 && v >= 0 && u + v <= 1 && s > 0 && s < 1) return true;
    }
    return false;
}

} // namespace

TEST(ReferenceShadowBvhTest, AgreesWithEveryTriangleTestedAlone) {
    Scene scene = sceneFrom(R"({"version": 1.2, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})");
    std::vector<reference::WorldMesh> world{triangleSoup(5000, 0.1, 7)};
    reference::ShadowBvh bvh(scene, world, {dvec3(0), dvec3(1)});
    std::mt19937_64 random(11);
    std::uniform_real_distribution<double> unit(-0.1, 1.1);
    int blocked = 0, compared = 0;
    for (int q = 0; q < 3000; ++q) {
        dvec3 a(unit(random), unit(random), unit(random)), b(unit(random), unit(random), unit(random));
        b = a + (b - a) * 0.3;
        reference::tieSeen = false;
        bool got = bvh.segmentBlocked(a, b);
        if (reference::tieSeen) continue; // within 10⁻⁵ of deciding otherwise
        ++compared;
        blocked += got;
        EXPECT_EQ(got, bruteForce(world[0], a, b)) << "query " << q;
    }
    EXPECT_GT(compared, 2900);
    EXPECT_GT(blocked, 300);
    EXPECT_GT(compared - blocked, 300);
}

TEST(ReferenceShadowBvhTest, AMillionTrianglesBuildAndAnswerInSeconds) {
    Scene scene = sceneFrom(R"({"version": 1.2, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}]})");
    std::vector<reference::WorldMesh> world{triangleSoup(1 << 20, 0.02, 3)};
    auto start = std::chrono::steady_clock::now();
    reference::ShadowBvh bvh(scene, world, {dvec3(0), dvec3(1)});
    std::mt19937_64 random(5);
    std::uniform_real_distribution<double> unit(0, 1);
    int blocked = 0;
    for (int q = 0; q < 100000; ++q) blocked += bvh.segmentBlocked(dvec3(unit(random), unit(random), unit(random)), dvec3(unit(random), 2, unit(random)));
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(bvh.triangleCount(), size_t(1) << 20);
    EXPECT_GT(blocked, 90000); // a million triangles of ~0.0004 area: nearly every segment is blocked
    // Measured about 1 s (RelWithDebInfo); a BVH that degenerates to a list takes hours.
    EXPECT_LT(seconds, 20) << seconds << " s";
    std::cout << "1M triangles: build and 100,000 queries in " << seconds << " s\n";
}
