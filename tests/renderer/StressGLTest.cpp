// Numerical stability under stress. Each case says what "right" means and checks it; every render
// here reads back as floats (background alpha < 1) so that a NaN or infinity would be counted.
#include "assets/MeshImport.h"
#include "protocol/SceneParser.h"
#include "reference/ReferenceRenderer.h"
#include "renderer/GlRenderer.h"
#include "support/GLFixture.h"
#include "support/ImageCompare.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <sstream>

using namespace trompe;
using trompe::testing::compareRgb;
using trompe::testing::ImageError;
using trompe::testing::interiorOf;
using trompe::testing::sceneFrom;

namespace {

std::string num(double v) {
    std::ostringstream s;
    s.precision(17);
    s << v;
    return s.str();
}

std::string vec(double x, double y, double z) {
    return "[" + num(x) + ", " + num(y) + ", " + num(z) + "]";
}

} // namespace

class StressGLTest : public trompe::testing::GLFixture {};

namespace {

// A sphere, a torus and an inline tetrahedron (with a crease) around `centre`, everything —
// camera, lights, objects, inline positions — offset by `centre` and scaled by `scale`.
std::string offsetScene(double cx, double cy, double cz, double scale) {
    auto p = [&](double x, double y, double z) { return vec(cx + scale * x, cy + scale * y, cz + scale * z); };
    std::string tetra = "[";
    const double t[4][3] = {{0, 1, 0}, {-0.9, -0.5, 0.5}, {0.9, -0.5, 0.5}, {0, -0.5, -1}};
    for (int i = 0; i < 4; ++i) {
        tetra += (i ? ", " : "") + num(cx + scale * (t[i][0] + 1.6)) + ", " + num(cy + scale * t[i][1]) + ", " + num(cz + scale * t[i][2]);
    }
    tetra += "]";
    return R"({"version": 1, "output": {"width": 200, "height": 120, "background": [0, 0, 0, 0.5]},
        "camera": {"eye": )" +
           p(0, 1, 5) + R"(, "target": )" + p(0, 0, 0) + R"(},
        "lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "point", "position": )" +
           p(3, 3, 5) + R"(},
                   {"type": "spot", "position": )" +
           p(-2, 2, 3) + R"(, "direction": [0.5, -0.5, -0.6], "cutoff": 40, "color": [0.3, 0.3, 0.6]}],
        "materials": {"m": {"diffuse": [0.8, 0.4, 0.3], "specular": [0.8, 0.8, 0.8], "shininess": 40}},
        "meshes": {"ball": {"primitive": "sphere", "radius": )" +
           num(scale) + R"(},
                   "ring": {"primitive": "torus", "radius": )" +
           num(0.8 * scale) + R"(, "tube": )" + num(0.2 * scale) + R"(},
                   "tetra": {"positions": )" +
           tetra + R"(, "indices": [0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2], "crease_angle": 30}},
        "objects": [{"mesh": "ball", "material": "m", "transform": {"translate": )" +
           p(-1.6, 0, 0) + R"(}},
                    {"mesh": "ring", "material": "m", "transform": {"translate": )" +
           p(0, 0, 0) + R"(, "rotate": {"axis": [1, 0, 0], "angle": 60}}},
                    {"mesh": "tetra", "material": "m", "shading": "flat"}]})";
}

} // namespace

TEST_F(StressGLTest, FarFromTheOriginAndTinyScalesMatchTheSceneAtTheOrigin) {
    // Right: the same pixels as at the origin, up to a level of float rounding; at 1e6 a naive
    // float model-view would move vertices by ~0.06 and shade with a cancelled light vector.
    Image atOrigin = render(sceneFrom(offsetScene(0, 0, 0, 1)));
    for (auto [c, scale] : {std::pair{1.0e6, 1.0}, std::pair{0.0, 1.0e-4}, std::pair{-3.0e5, 1.0e-2}}) {
        Image moved = render(sceneFrom(offsetScene(c, c / 2, -c, scale)));
        ImageError e = compareRgb(moved, atOrigin, [](int, int) { return true; });
        std::printf("offset %g scale %g vs origin: max %d, mean %.4f, %zu px > 1 level\n", c, scale, e.maxAbs, e.meanAbs, e.over1);
        // Edges may move by a fraction of a pixel: few pixels differ, and only there.
        // Measured: max 1 level, 0 pixels over 1, mean under 0.0001, for every case.
        EXPECT_LE(e.maxAbs, 1) << "offset " << c << " scale " << scale;
        EXPECT_LE(e.over1, 2u) << "offset " << c << " scale " << scale;
    }
}

TEST_F(StressGLTest, ASceneDrawnAt1eMinus29To1e29UnitsShadesAsAtOne) {
    // Right: scaling a whole scene (camera, lights, geometry; constant attenuation) changes no
    // pixel. In float, length() squares its argument: beyond ~1e19 or below ~1e-19 units the light
    // and view vectors overflowed or vanished (at 1e20 no diffuse light, at 1e-20 every pixel lit
    // as if the light sat on the surface). Lengths outside 1e-30..1e30 are refused (ParserTest).
    Image unit = render(sceneFrom(offsetScene(0, 0, 0, 1)));
    // 1e-11 and 1e17: near the edges of the plain path (FramePlan::plainDirections); the others scale.
    for (double scale : {1e-29, 1e-20, 1e-11, 1e17, 1e20, 1e29}) { // its tube is 0.2 and its eye 5: inside the limits
        Image scaled = render(sceneFrom(offsetScene(0, 0, 0, scale)));
        ImageError e = compareRgb(scaled, unit, [](int, int) { return true; });
        std::printf("scale %g vs 1: max %d, mean %.4f, %zu px > 1 level\n", scale, e.maxAbs, e.meanAbs, e.over1);
        // Measured: max 1 level, 0 pixels over 1, mean under 0.0001, for every scale.
        EXPECT_LE(e.maxAbs, 1) << "scale " << scale;
        EXPECT_LE(e.over1, 2u) << "scale " << scale;
    }
}

TEST_F(StressGLTest, ExtremeNearFarRatiosStillResolveDepth) {
    // Right: a red card 0.001 in front of a blue wall, 5.5 from the eye, shows red, with near/far
    // ratios of 10¹⁰. With a conventional [−1, 1] float depth the two are ~7·10⁻¹⁰ apart near 1,
    // where floats are 6·10⁻⁸ apart: the wall would win or z-fight. Reversed depth keeps them apart.
    for (auto [near, far] : {std::pair{1e-5, 1e5}, std::pair{1e-3, 1e7}}) {
        Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 160, "height": 120, "background": [0, 0, 0, 0.5]}, "shading": "unlit",
            "camera": {"eye": [0, 0, 5], "near": )" +
                                num(near) + R"(, "far": )" + num(far) + R"(},
            "materials": {"red": {"diffuse": [1, 0, 0]}, "blue": {"diffuse": [0, 0, 1]}},
            "meshes": {"card": {"primitive": "plane", "size": 1}, "wall": {"primitive": "plane", "size": 4}},
            "objects": [{"mesh": "wall", "material": "blue", "transform": {"translate": [0, 0, -0.5], "rotate": {"axis": [1, 0, 0], "angle": 90}}},
                        {"mesh": "card", "material": "red", "transform": {"translate": [0, 0, -0.499], "rotate": {"axis": [1, 0, 0], "angle": 90}}}]})");
        Image gl = render(scene);
        reference::Result ref = reference::render(scene);
        ImageError e = compareRgb(gl, ref.image, interiorOf(ref, true));
        EXPECT_GT(e.pixels, 1000u);
        EXPECT_LE(e.maxAbs, 1) << "near " << near << " far " << far;
        EXPECT_EQ(gl.at(80, 60)[0], 255) << "the card is in front";
        EXPECT_EQ(gl.at(80, 60)[2], 0) << "the card is in front";
    }
}

TEST_F(StressGLTest, ShininessZeroAndAThousandConform) {
    // Right: the reference within one level (0⁰ = 1: shininess 0 adds Ks·C wherever N·L > 0).
    for (int shininess : {0, 1, 1000}) {
        Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 160, "height": 120, "background": [0, 0, 0, 0.5]},
            "camera": {"eye": [0, 0, 3.2]}, "lights": [{"type": "point", "position": [1, 1, 3]}],
            "materials": {"m": {"diffuse": [0.4, 0.3, 0.2], "specular": [0.5, 0.5, 0.5], "shininess": )" +
                                std::to_string(shininess) + R"(}},
            "meshes": {"ball": {"primitive": "sphere", "slices": 24, "stacks": 12}}, "objects": [{"mesh": "ball", "material": "m"}]})");
        Image gl = render(scene);
        reference::Result ref = reference::render(scene);
        ImageError e = compareRgb(gl, ref.image, interiorOf(ref, true));
        EXPECT_GT(e.pixels, 2000u);
        EXPECT_LE(e.maxAbs, 1) << "shininess " << shininess;
    }
}

TEST_F(StressGLTest, ALightOnTheSurfaceAndTheEyeInsideGiveNoNaN) {
    // A point light exactly on the sphere's surface (d = 0 at one point), seen from outside; and
    // the eye at the centre of a sphere, which it sees from inside (two-sided, every pixel covered).
    Scene onSurface = sceneFrom(R"({"version": 1, "output": {"width": 101, "height": 101, "background": [0, 0, 0, 0.5]},
        "camera": {"eye": [0, 0, 3]}, "lights": [{"type": "point", "position": [0, 0, 1], "attenuation": [0, 0, 1]}],
        "materials": {"m": {"specular": [1, 1, 1]}}, "meshes": {"ball": {"primitive": "sphere", "slices": 32, "stacks": 16}},
        "objects": [{"mesh": "ball", "material": "m"}]})");
    Image a = render(onSurface);
    reference::Result refA = reference::render(onSurface);
    // Right: like the reference away from the singular point, where 1/d² is unbounded anyway.
    ImageError ea = compareRgb(a, refA.image, [&](int x, int y) { return interiorOf(refA, true)(x, y) && std::hypot(x - 50, y - 50) > 12; });
    EXPECT_LE(ea.maxAbs, 1);
    Scene inside = sceneFrom(R"({"version": 1, "output": {"width": 120, "height": 90, "background": [0, 0, 0, 0.5]},
        "camera": {"eye": [0, 0, 0], "target": [0, 0, -1], "fov_y": 90}, "lights": [{"type": "point", "position": [0, 0.5, 0]}],
        "materials": {"m": {"diffuse": [0.5, 0.7, 0.9], "specular": [0.3, 0.3, 0.3]}},
        "meshes": {"room": {"primitive": "sphere", "radius": 5, "slices": 32, "stacks": 16}}, "objects": [{"mesh": "room", "material": "m"}]})");
    Image b = render(inside);
    reference::Result refB = reference::render(inside);
    for (int y = 0; y < b.height; ++y)
        for (int x = 0; x < b.width; ++x) ASSERT_EQ(b.at(x, y)[3], 255) << "the inside covers every pixel (" << x << ", " << y << ")";
    EXPECT_LE(compareRgb(b, refB.image, interiorOf(refB, true)).maxAbs, 1);
}

TEST_F(StressGLTest, AMillionTriangles) {
    // Right: a 1000×500 sphere (998,000 triangles) is the exact sphere to within a level.
    Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 128, "height": 128, "background": [0, 0, 0, 0.5]}, "camera": {"eye": [0, 0, 3.2]},
        "materials": {"m": {"diffuse": [0.8, 0.3, 0.3], "specular": [1, 1, 1]}},
        "meshes": {"ball": {"primitive": "sphere", "slices": 1000, "stacks": 500}}, "objects": [{"mesh": "ball", "material": "m"}]})");
    Image gl = render(scene);
    reference::Result ref = reference::render(scene, {.analyticSpheres = true});
    ImageError e = compareRgb(gl, ref.image, interiorOf(ref, false));
    std::printf("1M-triangle sphere vs analytic: PSNR %.1f dB, max %d\n", e.psnr(), e.maxAbs);
    // Measured 64.2 dB, max 1 level.
    EXPECT_GE(e.psnr(), 62);
    EXPECT_LE(e.maxAbs, 1);
}

TEST_F(StressGLTest, SliversAndZeroAreaTrianglesShadeWithoutNaN) {
    // A fan of needle-thin slivers (aspect 1e-6) plus zero-area and repeated-vertex triangles,
    // normals computed. Right: no NaN anywhere, and the reference within a level on the fan.
    std::string positions = "0, 0, 0", indices;
    int n = 10;
    for (int i = 0; i <= n; ++i) {
        double a = M_PI * i / n;
        positions += ", " + num(std::cos(a)) + ", " + num(std::sin(a)) + ", " + num(0.2 * std::sin(3 * a));
    }
    for (int i = 0; i < n; ++i) indices += (i ? ", " : "") + std::string("0, ") + std::to_string(i + 1) + ", " + std::to_string(i + 2);
    // Slivers: nearly collinear with the first edge; degenerate: repeated vertices.
    positions += ", 1, 1e-7, 0, 2, 2e-7, 0";
    int s0 = n + 2;
    indices += ", 0, " + std::to_string(s0) + ", " + std::to_string(s0 + 1) + ", 1, 1, 1, 0, 0, 2";
    for (std::string weighting : {"uniform", "area", "angle"}) {
        Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 320, "height": 200, "background": [0, 0, 0, 0.5]}, "camera": {"eye": [0, 0.5, 3]},
            "materials": {"m": {"diffuse": [0.6, 0.6, 0.3], "specular": [0.5, 0.5, 0.5]}},
            "meshes": {"fan": {"positions": [)" +
                                positions + R"(], "indices": [)" + indices + R"(], "normal_weighting": ")" + weighting + R"("}},
            "objects": [{"mesh": "fan", "material": "m", "transform": {"translate": [0, -0.5, 0]}}]})");
        Image gl = render(scene);
        reference::Result ref = reference::render(scene);
        ImageError e = compareRgb(gl, ref.image, interiorOf(ref, true));
        EXPECT_GT(e.pixels, 500u);
        EXPECT_LE(e.maxAbs, 1) << weighting;
    }
}
