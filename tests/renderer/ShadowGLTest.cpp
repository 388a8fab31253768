// Format 1.2's shadows in the GL renderer against the analytic answer: a unit sphere whose centre
// is 2 above a ground plane, under a shadowed light 6 above it, seen from straight above. The
// plane's shadow is the disc of radius 6·tan(asin ¼) (the cone from the light tangent to the
// sphere), ambient only; the rest of the plane is lit by the formula. Every other test changes one
// thing of that scene and says what the plane must show.
#include "protocol/SceneParser.h"
#include "reference/ReferenceRenderer.h"
#include "renderer/GlRenderer.h"
#include "support/Differential.h"
#include "support/GLFixture.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

using namespace trompe;
using trompe::testing::sceneFrom;

namespace {

constexpr int kSize = 256;
constexpr double kView = 8; // the orthographic view's height: 32 pixels a unit

// The plane point that pixel (i, j) shows, seen from +y with −z up.
void planePoint(int i, int j, double& x, double& z) {
    x = ((2.0 * i + 1) / kSize - 1) * kView / 2;
    z = -(1 - (2.0 * j + 1) / kSize) * kView / 2;
}

struct Overrides {
    std::string light = R"({"type": "point", "position": [0, 6, 0], "shadows": true})";
    std::string ball = "";   // members of the ball's object
    std::string ground = ""; // ...and of the ground's
    std::string shading = "phong";
    int subdivisions = 1;
    double scale = 1; // the whole scene, camera and light scaled
};

std::string number(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

std::string discScene(const Overrides& o) {
    std::string s = number(o.scale);
    return R"({"version": 1.2, "output": {"width": 256, "height": 256}, "shading": ")" + o.shading + R"(",
        "camera": {"type": "orthographic", "eye": [0, )" +
           number(10 * o.scale) + R"(, 0], "target": [0, 0, 0], "up": [0, 0, -1], "height": )" + number(kView * o.scale) + R"(},
        "lights": [{"type": "ambient", "color": [0.2, 0.2, 0.2]}, )" +
           o.light + R"(],
        "materials": {"grey": {"diffuse": [0.8, 0.8, 0.8]}},
        "meshes": {"ground": {"primitive": "plane", "size": 12, "subdivisions": )" +
           std::to_string(o.subdivisions) + R"(}, "ball": {"primitive": "sphere"}},
        "objects": [{"mesh": "ground", "material": "grey", "transform": {"scale": )" +
           s + "}" + o.ground + R"(},
                    {"mesh": "ball", "material": "grey", "transform": {"translate": [0, )" +
           number(2 * o.scale) + R"(, 0], "scale": )" + s + "}" + o.ball + "}]}";
}

Scene scaled(const Overrides& o) {
    std::string text = discScene(o);
    if (o.scale != 1) { // the light's position too
        const std::string from = "[0, 6, 0]";
        if (size_t at = text.find(from); at != std::string::npos) text.replace(at, from.size(), "[0, " + number(6 * o.scale) + ", 0]");
    }
    return sceneFrom(text);
}

const double kDisc = 6 * std::tan(std::asin(0.25)); // 1.549...

// The plane's level at (x, z): ambient 0.8·0.2, plus 0.8·N·L of a light 6 above the centre where lit.
int planeLevel(double x, double z, bool lit) {
    double c = 0.16 + (lit ? 0.8 * 6 / std::sqrt(x * x + z * z + 36) : 0.0);
    return int(std::floor(255 * c + 0.5));
}

struct Count {
    int shadowed = 0, lit = 0, wrong = 0;
    std::string first;
};

// Each plane pixel at least 2 pixels from the sphere's outline and from the edge of `inShadow`
// against the formula: ambient only inside, lit outside. Red channel (the scene is grey).
Count classify(const Image& image, const std::function<double(double, double)>& edgeDistance) {
    Count c;
    const double margin = 2.0 / (kSize / kView);
    for (int j = 0; j < kSize; ++j)
        for (int i = 0; i < kSize; ++i) {
            double x, z;
            planePoint(i, j, x, z);
            if (std::hypot(x, z) < 1 + margin) continue; // the sphere, seen from above
            double d = edgeDistance(x, z);               // < 0 inside the shadow
            if (std::fabs(d) < margin) continue;
            int expected = planeLevel(x, z, d > 0);
            int got = image.pixels[(size_t(j) * kSize + i) * image.channels];
            (d > 0 ? c.lit : c.shadowed) += 1;
            if (std::abs(got - expected) > 1) {
                if (c.wrong++ == 0)
                    c.first = "pixel " + std::to_string(i) + "," + std::to_string(j) + ": " + std::to_string(got) + " for " + std::to_string(expected);
            }
        }
    return c;
}

double disc(double x, double z) {
    return std::hypot(x, z) - kDisc;
}
double noShadow(double, double) {
    return 1e9;
}

} // namespace

class ShadowGLTest : public trompe::testing::GLFixture {};

TEST_F(ShadowGLTest, ThePointLightsShadowIsTheExactDisc) {
    Count c = classify(render(scaled({})), disc);
    EXPECT_EQ(c.wrong, 0) << c.first;
    EXPECT_GT(c.shadowed, 3000); // the ring between radius 1.06 and 1.49 (the margins off): π(1.49² − 1.06²)·32² ≈ 3470 pixels
    EXPECT_GT(c.lit, 40000);
}

TEST_F(ShadowGLTest, ASpotLightShadowsAsThePointLightAndADirectionalOneCastsAnEllipse) {
    Overrides spot;
    spot.light = R"({"type": "spot", "position": [0, 6, 0], "direction": [0, -1, 0], "cutoff": 60, "shadows": true})";
    Count c = classify(render(scaled(spot)), disc);
    EXPECT_EQ(c.wrong, 0) << c.first;
    EXPECT_GT(c.shadowed, 3000);
    // Travelling at 45° toward +x: the sphere's shadow is the ellipse ((x − 2)/√2)² + z² < 1, and
    // the lit plane has N·L = cos 45° everywhere.
    Overrides directional;
    directional.light = R"({"type": "directional", "direction": [1, -1, 0], "shadows": true})";
    Image image = render(scaled(directional));
    int shadowed = 0, lit = 0, wrong = 0;
    for (int j = 0; j < kSize; ++j)
        for (int i = 0; i < kSize; ++i) {
            double x, z;
            planePoint(i, j, x, z);
            if (std::hypot(x, z) < 1.07) continue;
            double r = std::hypot((x - 2) / std::sqrt(2.0), z) - 1; // in units of the minor axis
            if (std::fabs(r) < 0.09) continue;
            int expected = int(std::floor(255 * (0.16 + (r > 0 ? 0.8 * std::sqrt(0.5) : 0.0)) + 0.5));
            int got = image.pixels[(size_t(j) * kSize + i) * image.channels];
            (r > 0 ? lit : shadowed) += 1;
            wrong += std::abs(got - expected) > 1;
        }
    EXPECT_EQ(wrong, 0);
    EXPECT_GT(shadowed, 3000);
    EXPECT_GT(lit, 40000);
}

TEST_F(ShadowGLTest, ReceiveAndCastSwitchOffTheShadowAndNoShadowKeysChangeNoByte) {
    Overrides noReceive, noCast, off, plain;
    noReceive.ground = R"(, "receive_shadows": false)";
    noCast.ball = R"(, "cast_shadows": false)";
    off.light = R"({"type": "point", "position": [0, 6, 0], "shadows": false})";
    plain.light = R"({"type": "point", "position": [0, 6, 0]})";
    for (const Overrides* o : {&noReceive, &noCast, &off}) {
        Count c = classify(render(scaled(*o)), noShadow);
        EXPECT_EQ(c.wrong, 0) << c.first;
    }
    // A scene without shadows renders the bytes it did before them, and so does one whose only
    // caster casts nothing or whose receivers receive nothing.
    Image before = render(scaled(plain));
    EXPECT_EQ(render(scaled(off)).pixels, before.pixels);
    Overrides nothingCasts;
    nothingCasts.ball = noCast.ball;
    nothingCasts.ground = R"(, "cast_shadows": false)";
    EXPECT_EQ(render(scaled(nothingCasts)).pixels, before.pixels);
}

TEST_F(ShadowGLTest, GouraudAndFlatDecideAtTheirVerticesAndCentroids) {
    // The lecture's point: a plane of one quad has its vertices and centroids far outside the
    // disc, so per-vertex and per-triangle shadows miss the sphere's shadow entirely.
    for (const char* mode : {"gouraud", "flat"}) {
        Overrides coarse, plain;
        coarse.shading = plain.shading = mode;
        plain.light = R"({"type": "point", "position": [0, 6, 0]})";
        Image shadowed = render(scaled(coarse)), unshadowed = render(scaled(plain));
        // Only the sphere may differ (its lower half is in its own shadow, but N·L ≤ 0 there anyway).
        for (int j = 0; j < kSize; ++j)
            for (int i = 0; i < kSize; ++i) {
                double x, z;
                planePoint(i, j, x, z);
                if (std::hypot(x, z) < 1.1) continue;
                size_t at = (size_t(j) * kSize + i) * 4;
                ASSERT_EQ(shadowed.pixels[at], unshadowed.pixels[at]) << mode << " pixel " << i << "," << j;
            }
    }
    // Subdivided finely, gouraud's shadow is blocky but there: the quad between x = 1.25 and 1.5
    // next to z = 0 has its four vertices inside the disc (r ≤ 1.52 < 1.549): ambient only, while
    // the exact shadow's colour would be the same there, and a phong plane's too.
    Overrides fine;
    fine.shading = "gouraud";
    fine.subdivisions = 48; // a vertex every 0.25
    Image image = render(scaled(fine));
    EXPECT_EQ(image.pixels[(size_t(kSize / 2) * kSize + kSize / 2 + 40) * 4], planeLevel(1.27, 0, false));
    // ...and the quad from 1.5 to 1.75 straddles the disc's edge: its colour runs from ambient to
    // lit across it, where phong's shadow has a sharp edge at 1.549.
    int level = image.pixels[(size_t(kSize / 2) * kSize + kSize / 2 + 52) * 4]; // x ≈ 1.64
    EXPECT_GT(level, planeLevel(1.64, 0, false) + 5);
    EXPECT_LT(level, planeLevel(1.64, 0, true) - 5);
}

TEST_F(ShadowGLTest, ALightInsideAClosedCubeLightsNothingOutside) {
    const std::string cube = R"({"version": 1.2, "output": {"width": 64, "height": 64},
        "camera": {"type": "orthographic", "eye": [0, 10, 0], "target": [0, 0, 0], "up": [0, 0, -1], "height": 8},
        "lights": [{"type": "ambient", "color": [0.2, 0.2, 0.2]}, {"type": "point", "position": [0.1, 0.2, 0.3], "shadows": SHADOWS}],
        "materials": {"grey": {"diffuse": [0.8, 0.8, 0.8]}},
        "meshes": {"ground": {"primitive": "plane", "size": 12}, "box": {"primitive": "cube"}},
        "objects": [{"mesh": "ground", "material": "grey", "transform": {"translate": [0, -3, 0]}}, {"mesh": "box", "material": "grey"}]})";
    auto with = [&](const char* shadows) {
        std::string s = cube;
        s.replace(s.find("SHADOWS"), 7, shadows);
        return sceneFrom(s);
    };
    Image inside = render(with("true")), open = render(with("false"));
    int ambientOnly = 0;
    for (size_t p = 0; p < inside.pixels.size(); p += 4) {
        ASSERT_EQ(inside.pixels[p], 41) << "pixel " << p / 4 << ": ambient only (0.16) everywhere, the cube's top faces away from the light";
        ambientOnly += open.pixels[p] > 41;
    }
    EXPECT_GT(ambientOnly, 2000) << "without shadows the plane is lit";
    // From inside the cube its walls are lit as without shadows: nothing is between them and the light.
    Scene fromInside = with("true"), reference = with("false");
    for (Scene* s : {&fromInside, &reference})
        s->camera = Camera{.type = CameraType::Perspective, .eye = {0.5, 0.3, 0.2}, .target = {-1, -0.5, 0}, .up = {0, 1, 0}};
    Image a = render(fromInside), b = render(reference);
    int differ = 0;
    for (size_t p = 0; p < a.pixels.size(); ++p) differ += std::abs(int(a.pixels[p]) - int(b.pixels[p])) > 1;
    EXPECT_EQ(differ, 0);
}

TEST_F(ShadowGLTest, AnyScaleCastsAsUnitScale) {
    Image unit = render(scaled({}));
    for (double scale : {1e-20, 1e20}) {
        Overrides o;
        o.scale = scale;
        Image image = render(scaled(o));
        int differ = 0;
        for (size_t p = 0; p < unit.pixels.size(); ++p) differ += std::abs(int(image.pixels[p]) - int(unit.pixels[p])) > 1;
        EXPECT_LE(differ, 40) << "scale " << scale << ": at most the disc's edge pixels";
        Count c = classify(image, disc);
        EXPECT_EQ(c.wrong, 0) << "scale " << scale << ": " << c.first;
    }
}

// Numerical stress, each scene against the independent reference by the Conformance rule (shadow
// edges left out as it says): a light on a surface, coplanar casters, slivers, a receiver touching
// its caster, the terminator of a coarse sphere, and the whole of it at 10⁻²⁰ and 10²⁰ units.
TEST_F(ShadowGLTest, StressScenesConformToTheReference) {
    auto scene = [](const std::string& lights, const std::string& meshes, const std::string& objects, double scale = 1) {
        std::string s = number(scale);
        std::string text = R"({"version": 1.2, "output": {"width": 96, "height": 96},
            "camera": {"eye": [)" +
                           number(2.5 * scale) + ", " + number(3 * scale) + ", " + number(4 * scale) + R"(], "target": [0, 0, 0]},
            "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]}, )" +
                           lights + R"(],
            "materials": {"m": {"diffuse": [0.7, 0.6, 0.5], "specular": [0.4, 0.4, 0.4], "shininess": 20}},
            "meshes": )" + meshes +
                           R"(, "objects": )" + objects + "}";
        return trompe::testing::sceneFrom(text);
    };
    const std::string ground = R"("ground": {"primitive": "plane", "size": 5, "subdivisions": 4})";
    struct Case {
        const char* name;
        Scene scene;
        size_t minPixels = 1500, minShadowed = 20;
    };
    std::vector<Case> cases;
    // A point light exactly on the ground plane (the segment's end on a caster), and one at a vertex of the cube.
    cases.push_back({"light on a surface",
                     scene(R"({"type": "point", "position": [0.7, 0, 0.3], "shadows": true}, {"type": "point", "position": [1, 1, 1], "shadows": true})",
                           "{" + ground + R"(, "c": {"primitive": "cube"}})",
                           R"([{"mesh": "ground", "material": "m"}, {"mesh": "c", "material": "m", "transform": {"translate": [0, 1, 0], "scale": 0.5}}])"),
                     400}); // measured 500: the light on the plane shadows most of it, with edges everywhere
    // Two coplanar casters (a plane drawn twice) over the ground, under a spot.
    cases.push_back(
        {"coplanar casters", scene(R"({"type": "spot", "position": [0.3, 4, 0.2], "direction": [0, -1, 0], "cutoff": 50, "shadows": true})",
                                   "{" + ground + R"(, "card": {"primitive": "plane", "size": 1.2}})",
                                   R"([{"mesh": "ground", "material": "m", "transform": {"translate": [0, -1, 0]}}, {"mesh": "card", "material": "m"},
                                                   {"mesh": "card", "material": "m", "transform": {"rotate": {"axis": [0, 1, 0], "angle": 30}}}])")});
    // Slivers: triangles a thousandth as wide as they are long, casting onto the ground.
    cases.push_back({"slivers",
                     scene(R"({"type": "directional", "direction": [-0.3, -1, -0.2], "shadows": true})",
                           "{" + ground + R"(, "s": {"positions": [-1, 0.5, 0, 1, 0.5, 0.001, 1, 0.5, -0.001, 0, 0.8, -1, 0.001, 0.8, 1, -0.001, 0.8, 1]}})",
                           R"([{"mesh": "ground", "material": "m"}, {"mesh": "s", "material": "m"}])"),
                     1500, 1}); // a sliver's shadow is a pixel wide: nearly all edge
    // A cube resting on the ground (the receiver touching its caster) and a torus through it.
    cases.push_back(
        {"touching", scene(R"({"type": "point", "position": [-2, 3, 1.5], "shadows": true})",
                           "{" + ground + R"(, "c": {"primitive": "cube"}, "t": {"primitive": "torus", "radius": 0.9, "tube": 0.2}})",
                           R"([{"mesh": "ground", "material": "m"}, {"mesh": "c", "material": "m", "transform": {"translate": [0, 0.5, 0], "scale": 0.5}},
                                           {"mesh": "t", "material": "m", "transform": {"translate": [0, 0.2, 0]}}])")});
    // The terminator of a coarse sphere under phong and toon: its smooth normals light points its
    // flat faces shadow.
    for (const char* mode : {"phong", "toon", "gouraud", "flat"})
        cases.push_back(
            {mode,
             scene(R"({"type": "point", "position": [3, 0.5, 0.2], "shadows": true})", R"({"b": {"primitive": "sphere", "slices": 10, "stacks": 5}})",
                   std::string(R"([{"mesh": "b", "material": "m", "shading": ")") + mode + R"("}])"),
             // A convex mesh shadows itself only where smooth normals light what its faces do not: a
             // few pixels at phong's and toon's terminator, none at gouraud's vertices or flat's centroids.
             300, std::string(mode) == "phong" || std::string(mode) == "toon" ? 1u : 0u});
    for (double scale : {1e-20, 1e20}) {
        std::string s = number(scale);
        cases.push_back({scale < 1 ? "1e-20 units" : "1e20 units", scene(R"({"type": "point", "position": [)" + number(-2 * scale) + ", " + number(3 * scale) +
                                                                             ", " + number(1.5 * scale) + R"(], "shadows": true})",
                                                                         "{" + ground + R"(, "c": {"primitive": "cube"}})",
                                                                         R"([{"mesh": "ground", "material": "m", "transform": {"scale": )" + s +
                                                                             R"(}}, {"mesh": "c", "material": "m", "transform": {"translate": [0, )" +
                                                                             number(0.5 * scale) + R"(, 0], "scale": )" + number(0.5 * scale) + "}}]",
                                                                         scale)});
    }
    for (const Case& c : cases) {
        Image gl = render(c.scene);
        reference::Result ref = reference::render(c.scene);
        reference::Conformance result = reference::conformance(gl, ref);
        EXPECT_EQ(result.over, 0u) << c.name << ": " << result.over << " of " << result.pixels << " pixels over, first at " << result.firstX << ","
                                   << result.firstY;
        size_t shadowedPixels = std::count_if(ref.shadowed.begin(), ref.shadowed.end(), [](uint32_t bits) { return bits != 0; });
        std::printf("%-18s %zu pixels compared, %zu shadowed in the reference\n", c.name, result.pixels, shadowedPixels);
        EXPECT_GT(result.pixels, c.minPixels) << c.name << ": pixels left to compare";
        EXPECT_GE(shadowedPixels, c.minShadowed) << c.name << ": the reference sees shadows to compare";
    }
}
