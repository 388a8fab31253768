// The GL renderer on llvmpipe: against the CPU reference (is it right?) and against goldens (did it change?).
#include "assets/MeshImport.h"
#include "assets/PngCodec.h"
#include "protocol/SceneParser.h"
#include "reference/Primitives.h"
#include "reference/ReferenceRenderer.h"
#include "renderer/Geometry.h"
#include "renderer/GlRenderer.h"
#include "renderer/gl/ColorConversion.h"
#include "support/GLFixture.h"
#include "support/ImageCompare.h"
#include "support/SceneSupport.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

using namespace trompe;
using trompe::testing::compareRgb;
using trompe::testing::ImageError;
using trompe::testing::interiorOf;
using trompe::testing::readFile;
using trompe::testing::sceneFrom;

namespace {

// A lit sphere filling most of a W×H view; `extra` is merged into the top level.
std::string sphereScene(int width, int height, int slices, int stacks, const std::string& shading, const std::string& extra = "") {
    return R"({"version": 1, "output": {"width": )" + std::to_string(width) + R"(, "height": )" + std::to_string(height) +
           R"(}, "camera": {"eye": [0, 0, 3.2], "fov_y": 45}, "shading": ")" + shading +
           R"(", "materials": {"red": {"diffuse": [0.8, 0.3, 0.3], "specular": [0.6, 0.6, 0.6], "shininess": 16}},
           "meshes": {"ball": {"primitive": "sphere", "slices": )" +
           std::to_string(slices) + R"(, "stacks": )" + std::to_string(stacks) + R"(}}, "objects": [{"mesh": "ball", "material": "red"}])" + extra + "}";
}

} // namespace

class RendererGLTest : public trompe::testing::GLFixture {};

TEST_F(RendererGLTest, PhongSphereMatchesTheAnalyticReference) {
    // A Phong-shaded 128×64 sphere (64×32) against an exact sphere on interior pixels, the
    // tessellation's own error included. Measured 58.4 dB (max 1 level); the same sphere in
    // Gouraud measures 41.7 dB, so the bar sits between, just under what Phong gives.
    Scene scene = sceneFrom(sphereScene(128, 64, 64, 32, "phong"));
    Image gl = render(scene);
    reference::Result ref = reference::render(scene, {.analyticSpheres = true});
    ImageError e = compareRgb(gl, ref.image, interiorOf(ref, false));
    ASSERT_GT(e.pixels, 1500u);
    std::printf("phong 64x32 vs analytic sphere: PSNR %.2f dB, max %d, mean %.3f levels over %zu pixels\n", e.psnr(), e.maxAbs, e.meanAbs, e.pixels);
    EXPECT_GE(e.psnr(), 56.0);
    EXPECT_LE(e.maxAbs, 1);
}

TEST_F(RendererGLTest, GouraudErrsMoreThanPhongOnACoarseSphere) {
    // The lecture's point: on a 16×8 sphere Gouraud loses the highlight where Phong keeps it.
    Scene phong = sceneFrom(sphereScene(128, 64, 16, 8, "phong"));
    Scene gouraud = sceneFrom(sphereScene(128, 64, 16, 8, "gouraud"));
    reference::Result ref = reference::render(phong, {.analyticSpheres = true});
    ImageError ep = compareRgb(render(phong), ref.image, interiorOf(ref, false));
    ImageError eg = compareRgb(render(gouraud), ref.image, interiorOf(ref, false));
    std::printf("16x8 sphere vs analytic: phong %.2f dB (max %d), gouraud %.2f dB (max %d)\n", ep.psnr(), ep.maxAbs, eg.psnr(), eg.maxAbs);
    // Measured: Phong 39.5 dB (max 17 levels), Gouraud 22.9 dB (max 151): 6.8× the RMS error.
    EXPECT_GT(eg.rmse, 6 * ep.rmse);
    EXPECT_GT(eg.maxAbs, 8 * ep.maxAbs);
}

TEST_F(RendererGLTest, FlatGivesOneLitColourPerTriangle) {
    Scene scene = sceneFrom(sphereScene(256, 128, 16, 8, "flat"));
    Image gl = render(scene);
    reference::Result ref = reference::render(scene);
    auto interior = interiorOf(ref, true);
    std::map<int64_t, std::array<uint8_t, 3>> colourOf;
    size_t checked = 0;
    for (int y = 0; y < gl.height; ++y)
        for (int x = 0; x < gl.width; ++x) {
            if (!interior(x, y)) continue;
            int64_t id = ref.triangle[size_t(y) * gl.width + x];
            std::array<uint8_t, 3> c{gl.at(x, y)[0], gl.at(x, y)[1], gl.at(x, y)[2]};
            auto [it, fresh] = colourOf.emplace(id, c);
            ASSERT_EQ(it->second, c) << "triangle " << id << " has two colours, at (" << x << ", " << y << ")";
            for (int k = 0; k < 3; ++k) ASSERT_LE(std::abs(int(c[k]) - int(ref.image.at(x, y)[k])), 1) << "vs the reference at (" << x << ", " << y << ")";
            ++checked;
        }
    EXPECT_GT(colourOf.size(), 40u) << "enough triangles seen";
    EXPECT_GT(checked, 4000u);
}

TEST_F(RendererGLTest, EveryModeConformsToTheReferenceWithinOneLevel) {
    // SCENE-FORMAT.md, Conformance: ±1 level at pixels whose 3×3 neighbourhood is one triangle.
    const std::string extra = R"(, "lights": [{"type": "ambient", "color": [0.15, 0.15, 0.15]},
        {"type": "point", "position": [2, 3, 4], "color": [1, 1, 1], "attenuation": [1, 0.05, 0.01], "ambient": [0.05, 0.05, 0.05]},
        {"type": "spot", "position": [-3, 1, 4], "direction": [0.6, -0.2, -0.8], "cutoff": 25, "exponent": 4, "color": [0.4, 0.5, 1]},
        {"type": "directional", "direction": [1, -1, 0], "color": [0.3, 0.3, 0.2]}])";
    for (std::string mode : {"phong", "gouraud", "flat", "unlit", "normals"}) {
        for (std::string model : {"phong", "blinn"}) {
            Scene scene = sceneFrom(sphereScene(160, 120, 24, 12, mode, extra + R"(, "specular_model": ")" + model + "\""));
            Image gl = render(scene);
            reference::Result ref = reference::render(scene);
            ImageError e = compareRgb(gl, ref.image, interiorOf(ref, true));
            std::printf("%-8s %-6s vs tessellated reference: max %d, mean %.3f, PSNR %.1f dB, %zu px > 1 level of %zu\n", mode.c_str(), model.c_str(), e.maxAbs,
                        e.meanAbs, e.psnr(), e.over1, e.pixels);
            EXPECT_GT(e.pixels, 2000u) << mode;
            EXPECT_LE(e.maxAbs, 1) << mode << " " << model;
        }
    }
}

TEST_F(RendererGLTest, OrthographicTorusAndTransformsConform) {
    // An orthographic camera, a mirrored (negative determinant) transform and two-sided lighting
    // on a torus seen obliquely, all against the reference.
    Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 400, "height": 300},
        "camera": {"type": "orthographic", "eye": [0, 3, 4], "height": 3},
        "materials": {"m": {"diffuse": [0.3, 0.7, 0.4], "specular": [0.5, 0.5, 0.5], "shininess": 24}},
        "meshes": {"t": {"primitive": "torus", "slices": 32, "stacks": 16}},
        "objects": [{"mesh": "t", "material": "m", "transform": {"rotate": {"axis": [1, 0, 0], "angle": 20}, "scale": [-1, 1, 1]}}]})");
    Image gl = render(scene);
    reference::Result ref = reference::render(scene);
    ImageError e = compareRgb(gl, ref.image, interiorOf(ref, true));
    EXPECT_GT(e.pixels, 5000u);
    EXPECT_LE(e.maxAbs, 1);
}

TEST_F(RendererGLTest, HouseAndCreasedMeshesConform) {
    // The lecture's house, and a shared-corner cube whose normals are split at a 60° crease
    // (flat-looking) beside the same cube smoothed at 180°, under phong, against the reference.
    Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 360, "height": 200}, "camera": {"eye": [2, 3, 7], "target": [0, 0.3, 0]},
        "materials": {"m": {"diffuse": [0.7, 0.6, 0.5], "specular": [0.4, 0.4, 0.4], "shininess": 20}},
        "meshes": {"house": {"primitive": "house"},
                   "box": {"positions": [-1,-1,-1, 1,-1,-1, -1,1,-1, 1,1,-1, -1,-1,1, 1,-1,1, -1,1,1, 1,1,1],
                           "indices": [0,2,1, 1,2,3, 4,5,6, 5,7,6, 0,1,4, 1,5,4, 2,6,3, 3,6,7, 0,4,2, 2,4,6, 1,3,5, 3,7,5], "crease_angle": 60},
                   "smooth": {"positions": [-1,-1,-1, 1,-1,-1, -1,1,-1, 1,1,-1, -1,-1,1, 1,-1,1, -1,1,1, 1,1,1],
                           "indices": [0,2,1, 1,2,3, 4,5,6, 5,7,6, 0,1,4, 1,5,4, 2,6,3, 3,6,7, 0,4,2, 2,4,6, 1,3,5, 3,7,5]}},
        "objects": [{"mesh": "house", "material": "m"},
                    {"mesh": "box", "material": "m", "transform": {"translate": [-3, 0, 0], "scale": 0.7}},
                    {"mesh": "smooth", "material": "m", "transform": {"translate": [3, 0, 0], "scale": 0.7}}]})");
    Image gl = render(scene);
    reference::Result ref = reference::render(scene);
    ImageError e = compareRgb(gl, ref.image, interiorOf(ref, true));
    EXPECT_GT(e.pixels, 8000u);
    EXPECT_LE(e.maxAbs, 1);
}

TEST_F(RendererGLTest, FileMeshesRenderLikeTheSameInlineMesh) {
    // The same tetrahedron as OBJ, STL and PLY text and inline: identical pixels, with materials,
    // transforms and every lit mode alike (the files' vertices are welded as the inline mesh's).
    const std::string obj = "v 0 1 0\\nv -0.9 -0.5 0.5\\nv 0.9 -0.5 0.5\\nv 0 -0.5 -1\\nf 1 2 3\\nf 1 3 4\\nf 1 4 2\\nf 2 4 3\\n";
    const char* corners[4] = {"0 1 0", "-0.9 -0.5 0.5", "0.9 -0.5 0.5", "0 -0.5 -1"};
    const int faces[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {1, 3, 2}};
    std::string stl = "solid t\\n", ply = "ply\\nformat ascii 1.0\\nelement vertex 4\\nproperty float x\\nproperty float y\\nproperty float z\\n"
                                          "element face 4\\nproperty list uchar int vertex_indices\\nend_header\\n";
    for (const char* c : corners) ply += std::string(c) + "\\n";
    for (const auto& f : faces) {
        stl += "facet normal 0 0 0\\nouter loop\\n";
        for (int k : f) stl += std::string("vertex ") + corners[k] + "\\n";
        stl += "endloop\\nendfacet\\n";
        ply += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\\n";
    }
    stl += "endsolid t\\n";
    const std::string inlineMesh = R"({"positions": [0, 1, 0, -0.9, -0.5, 0.5, 0.9, -0.5, 0.5, 0, -0.5, -1], "indices": [0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2]})";
    for (std::string mode : {"flat", "gouraud", "phong", "toon"}) {
        auto scene = [&](const std::string& mesh) {
            return sceneFrom(R"({"version": 1, "output": {"width": 96, "height": 96}, "shading": ")" + mode + R"(",
                "materials": {"m": {"diffuse": [0.3, 0.6, 0.9], "specular": [0.5, 0.5, 0.5]}}, "meshes": {"t": )" +
                             mesh + R"(},
                "objects": [{"mesh": "t", "material": "m", "transform": {"rotate": {"axis": [0, 1, 0], "angle": 25}, "scale": 1.5}}]})");
        };
        Image fromInline = render(scene(inlineMesh));
        Image fromObj = render(scene(R"({"format": "obj", "data": ")" + obj + R"("})"));
        EXPECT_EQ(fromObj.pixels, fromInline.pixels) << mode << ": OBJ";
        EXPECT_EQ(render(scene(R"({"format": "stl", "data": ")" + stl + R"("})")).pixels, fromInline.pixels) << mode << ": STL";
        EXPECT_EQ(render(scene(R"({"format": "ply", "data": ")" + ply + R"("})")).pixels, fromInline.pixels) << mode << ": PLY";
        // Not vacuous: the tetrahedron covers pixels (the background is black, the material is not).
        size_t lit = 0;
        for (size_t i = 0; i < fromInline.pixels.size(); i += 4) lit += fromInline.pixels[i + 2] > 0;
        EXPECT_GT(lit, 1200u) << mode; // measured 1,337 of 9,216 (toon)
    }
}

TEST_F(RendererGLTest, InsideOfAnOpenCylinderIsLitTwoSided) {
    // Looking into an open cylinder: the inner wall is back-facing and must be lit with −N.
    Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 120, "height": 120}, "camera": {"eye": [0, 3, 0.01], "up": [0, 0, -1]},
        "lights": [{"type": "point", "position": [0, 0.5, 0]}],
        "meshes": {"c": {"primitive": "cylinder", "slices": 24, "caps": false}}, "objects": [{"mesh": "c"}]})");
    Image gl = render(scene);
    reference::Result ref = reference::render(scene);
    ImageError e = compareRgb(gl, ref.image, interiorOf(ref, true));
    EXPECT_GT(e.pixels, 1000u);
    EXPECT_LE(e.maxAbs, 1);
    // The lit inner wall is not black.
    int bright = 0;
    for (int x = 0; x < 120; ++x) bright += gl.at(x, 60)[0] > 40;
    EXPECT_GT(bright, 20);
}

TEST_F(RendererGLTest, RowZeroIsTheTopAndBackgroundIsExact) {
    // A small unlit white cube high in the view: it must appear in the top rows of the PNG.
    Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 64, "height": 64, "background": [0.2, 0.4, 0.6, 1]}, "shading": "unlit",
        "materials": {"w": {"diffuse": [1, 1, 1]}}, "meshes": {"b": {"primitive": "cube", "size": 0.5}},
        "objects": [{"mesh": "b", "material": "w", "transform": {"translate": [0, 1.2, 0]}}]})");
    Image gl = render(scene);
    int topWhite = 0, bottomWhite = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) (y < 32 ? topWhite : bottomWhite) += gl.at(x, y)[0] == 255;
    EXPECT_GT(topWhite, 20);
    EXPECT_EQ(bottomWhite, 0);
    const uint8_t* bg = gl.at(0, 63);
    EXPECT_EQ(bg[0], 51);
    EXPECT_EQ(bg[1], 102);
    EXPECT_EQ(bg[2], 153);
    EXPECT_EQ(bg[3], 255);
}

TEST_F(RendererGLTest, SrgbOutputEncodesWithTheIecCurve) {
    Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 32, "height": 32, "background": [0.5, 0.002, 0.2, 1], "color_space": "srgb", "channels": 3},
        "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "visible": false}]})");
    Image gl = render(scene);
    ASSERT_EQ(gl.channels, 3);
    auto encode = [](double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; };
    for (int k = 0; k < 3; ++k) EXPECT_EQ(gl.at(5, 5)[k], uint8_t(std::floor(255 * encode(scene.output.background[k]) + 0.5))) << "channel " << k;
}

// sRGB output is encoded per sample in the colour pass, into the 8-bit frame: exact at the
// level boundaries, where a rounding slip would show. 64 unlit squares, each one value 0.05 %
// below or above the linear value where the sRGB level changes; each expected level is the IEC
// curve's of that value, computed here in double (the half-float frame this replaced was one
// level off at 6 of the 64).
TEST_F(RendererGLTest, SrgbLevelsAreExactAtTheirBoundaries) {
    auto encode = [](double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; };
    auto decode = [](double e) { return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4); };
    for (const char* background : {"[0, 0, 0, 1]", "[0, 0, 0, 0]"}) {
        std::string materials, objects;
        std::vector<double> values;
        for (int k = 0; k < 64; ++k) {
            int level = 2 + 4 * k;
            double boundary = decode((level + 0.5) / 255), value = boundary * (k % 2 ? 1.0005 : 0.9995);
            values.push_back(value);
            char m[160];
            std::snprintf(m, sizeof m, R"(%s"m%d": {"diffuse": [%.17g, %.17g, %.17g]})", k ? ", " : "", k, value, value, value);
            materials += m;
            std::snprintf(m, sizeof m, R"(%s{"mesh": "q", "material": "m%d", "transform": {"translate": [%d, 0, %d]}})", k ? ", " : "", k, k % 8, k / 8);
            objects += m;
        }
        Scene scene = sceneFrom(
            std::string(R"({"version": 1, "output": {"width": 64, "height": 64, "color_space": "srgb", "background": )") + background +
            R"(}, "shading": "unlit", "camera": {"type": "orthographic", "eye": [3.5, 10, 3.5], "target": [3.5, 0, 3.5], "up": [0, 0, -1], "height": 8},
            "materials": {)" +
            materials + R"(}, "meshes": {"q": {"primitive": "plane", "size": 1}}, "objects": [)" + objects + "]}");
        Image gl = render(scene);
        for (int k = 0; k < 64; ++k) {
            // Square k's centre: column k % 8, row k / 8, 8 pixels each.
            const uint8_t* p = gl.at(8 * (k % 8) + 4, 8 * (k / 8) + 4);
            int expected = int(std::floor(255 * encode(values[k]) + 0.5));
            EXPECT_EQ(int(p[0]), expected) << "value " << values[k] << " on background " << background;
            EXPECT_EQ(int(p[3]), 255);
        }
    }
}

// One sample and a background that is not opaque: the frame is 8-bit (a pixel is covered or not,
// nothing to unpremultiply), cleared to 0 and painted with the background on readback. Exact to
// the Output rule on both sides: 64 unlit squares just below or above a level's boundary, and the
// background where nothing covers, its alpha included.
TEST_F(RendererGLTest, ATransparentBackgroundOfOneSampleIsExactOnBothSidesOfTheEdge) {
    for (int channels : {4, 3}) {
        std::string materials, objects;
        std::vector<double> values;
        for (int k = 0; k < 64; ++k) {
            int level = 1 + 4 * k;
            double value = (level + 0.5) / 255 * (k % 2 ? 1.0005 : 0.9995);
            values.push_back(value);
            char m[160];
            std::snprintf(m, sizeof m, R"(%s"m%d": {"diffuse": [%.17g, %.17g, %.17g]})", k ? ", " : "", k, value, 1 - value, value);
            materials += m;
            std::snprintf(m, sizeof m, R"(%s{"mesh": "q", "material": "m%d", "transform": {"translate": [%d, 0, %d], "scale": 0.7}})", k ? ", " : "", k, k % 8,
                          k / 8);
            objects += m;
        }
        Scene scene = sceneFrom(std::string(R"({"version": 1, "output": {"width": 64, "height": 64, "channels": )") + std::to_string(channels) +
                                R"(, "background": [0.1, 0.9, 0.3, 0.5]}, "shading": "unlit",
            "camera": {"type": "orthographic", "eye": [3.5, 10, 3.5], "target": [3.5, 0, 3.5], "up": [0, 0, -1], "height": 8},
            "materials": {)" + materials +
                                R"(}, "meshes": {"q": {"primitive": "plane", "size": 1}}, "objects": [)" + objects + "]}");
        Image gl = render(scene);
        ASSERT_EQ(gl.channels, channels);
        for (int k = 0; k < 64; ++k) {
            const uint8_t* p = gl.at(8 * (k % 8) + 4, 8 * (k / 8) + 4);
            EXPECT_EQ(int(p[0]), int(std::floor(255 * values[k] + 0.5))) << "value " << values[k];
            EXPECT_EQ(int(p[1]), int(std::floor(255 * (1 - values[k]) + 0.5))) << "value " << 1 - values[k];
            if (channels == 4) {
                EXPECT_EQ(int(p[3]), 255);
            }
        }
        // Between the squares (scaled 0.7: a gap of two pixels), nothing covers: the background.
        const uint8_t* gap = gl.at(0, 0);
        EXPECT_EQ(int(gap[0]), 26);
        EXPECT_EQ(int(gap[1]), 230);
        EXPECT_EQ(int(gap[2]), 77);
        if (channels == 4) {
            EXPECT_EQ(int(gap[3]), 128);
        }
    }
}

TEST_F(RendererGLTest, TransparentBackgroundWithMsaaIsUnpremultiplied) {
    Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 64, "height": 64, "samples": 4, "background": [0.1, 0.9, 0.3, 0]}, "shading": "unlit",
        "materials": {"w": {"diffuse": [1, 0.5, 0]}}, "meshes": {"b": {"primitive": "sphere", "slices": 16, "stacks": 8}},
        "objects": [{"mesh": "b", "material": "w"}]})");
    Image gl = render(scene);
    // Uncovered: the background's RGB with alpha 0; covered: the colour with alpha 1.
    EXPECT_EQ(gl.at(0, 0)[0], 26);
    EXPECT_EQ(gl.at(0, 0)[1], 230);
    EXPECT_EQ(gl.at(0, 0)[3], 0);
    EXPECT_EQ(gl.at(32, 32)[0], 255);
    EXPECT_EQ(gl.at(32, 32)[1], 128);
    EXPECT_EQ(gl.at(32, 32)[3], 255);
    // Edge pixels are partially covered: alpha is the covered fraction of the 4 samples, and their
    // colour is still the sphere's, exactly (unpremultiplied).
    int partial = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            const uint8_t* p = gl.at(x, y);
            if (p[3] > 0 && p[3] < 255) {
                ++partial;
                EXPECT_TRUE(p[3] == 64 || p[3] == 128 || p[3] == 191) << "alpha " << int(p[3]) << " at " << x << ", " << y;
                EXPECT_EQ(p[0], 255);
                EXPECT_EQ(p[1], 128);
                EXPECT_EQ(p[2], 0);
            }
        }
    EXPECT_GT(partial, 20);
}

// sRGB with MSAA: the mean is of linear values, the encode after it (SCENE-FORMAT.md, Output). A
// white sphere on black: a pixel half covered is encode(0.5) = level 188, where a mean of the
// encoded samples would give 128. Every edge pixel is one of encode(k/4) for k = 1, 2, 3 covered
// samples; the inside and the background are exact.
TEST_F(RendererGLTest, SrgbWithMsaaAveragesLinearValuesBeforeTheEncode) {
    for (const char* background : {"[0, 0, 0, 1]", "[0, 0, 0, 0.5]"}) {
        Scene scene = sceneFrom(std::string(R"({"version": 1, "output": {"width": 64, "height": 64, "samples": 4, "color_space": "srgb", "background": )") +
                                background + R"(}, "shading": "unlit", "materials": {"w": {"diffuse": [1, 1, 1]}},
            "meshes": {"b": {"primitive": "sphere", "slices": 16, "stacks": 8}}, "objects": [{"mesh": "b", "material": "w"}]})");
        const double bgAlpha = scene.output.background[3];
        Image gl = render(scene);
        EXPECT_EQ(gl.at(0, 0)[0], 0);
        EXPECT_EQ(gl.at(0, 0)[3], int(std::floor(255 * bgAlpha + 0.5)));
        EXPECT_EQ(gl.at(32, 32)[0], 255);
        EXPECT_EQ(gl.at(32, 32)[3], 255);
        std::set<int> levels;
        int partial = 0;
        for (int y = 0; y < 64; ++y)
            for (int x = 0; x < 64; ++x) {
                const uint8_t* p = gl.at(x, y);
                if (p[0] == 0 || p[0] == 255) continue;
                ++partial;
                levels.insert(p[0]);
                bool matched = false;
                for (int k = 1; k <= 3; ++k) {
                    // k covered samples of white, 4 − k of the background (black, its alpha): the
                    // premultiplied mean, unpremultiplied, then encoded.
                    double weight = k + (4 - k) * bgAlpha, c = k / weight;
                    matched |= p[0] == gl::outputLevel(c, ColorSpace::Srgb) && p[3] == int(std::floor(255 * weight / 4 + 0.5));
                }
                EXPECT_TRUE(matched) << "level " << int(p[0]) << ", alpha " << int(p[3]) << " at " << x << ", " << y << " on " << background;
            }
        EXPECT_GT(partial, 20);
        EXPECT_EQ(levels.size(), 3u) << "1, 2 and 3 covered samples";
    }
}

TEST_F(RendererGLTest, AutoNearFarWithNothingVisibleDrawsOnlyTheBackground) {
    Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 16, "height": 16, "background": [1, 0, 0, 1]},
        "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "transform": {"translate": [0, 0, 10]}}]})");
    Image gl = render(scene);
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) ASSERT_EQ(gl.at(x, y)[0], 255);
}

TEST_F(RendererGLTest, IdenticalScenesGiveIdenticalBytes) {
    Scene scene = sceneFrom(sphereScene(96, 96, 32, 16, "phong"));
    EXPECT_EQ(encodePng(render(scene), PngCompression::Fast), encodePng(render(scene), PngCompression::Fast));
}

// The last frame's target and readback buffer are kept (gl/RenderTargets.h) and its image given
// back (recycle): the next frame, of the same size or not, opaque or transparent, is what a fresh
// renderer draws, byte for byte: no pixel of the last one shows through.
TEST_F(RendererGLTest, AKeptTargetAndARecycledImageNeverCarryAFrameIntoTheNext) {
    const std::string transparent = R"(, "output": {"width": 96, "height": 96, "background": [0, 0, 0, 0]})";
    std::vector<Scene> scenes = {sceneFrom(sphereScene(96, 96, 32, 16, "phong")),
                                 sceneFrom(R"({"version": 1, "output": {"width": 96, "height": 96, "background": [0.2, 0.4, 0.6, 1]},
                                     "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "transform": {"scale": [0.3, 0.3, 0.3]}}]})"),
                                 sceneFrom(sphereScene(96, 96, 32, 16, "toon")),
                                 sceneFrom(sphereScene(64, 128, 16, 8, "flat")),
                                 sceneFrom(R"({"version": 1, "output": {"width": 96, "height": 96, "background": [1, 1, 1, 0]},
                                     "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "transform": {"scale": [0.2, 0.2, 0.2]}}]})"),
                                 sceneFrom(sphereScene(96, 96, 32, 16, "gouraud"))};
    // With a budget of 0 nothing is kept: every frame's targets and buffer are new.
    GlRenderer& kept = *renderer;
    const size_t budget = kept.targetStats().budget;
    kept.setTargetBudget(0);
    std::vector<std::string> fresh;
    for (const Scene& scene : scenes) {
        fresh.push_back(encodePng(kept.render(scene).image, PngCompression::Fast));
        ASSERT_EQ(kept.targetStats().bytes, 0u);
    }
    kept.setTargetBudget(budget);
    const uint64_t allocationsBefore = kept.targetStats().allocations;
    for (int round = 0; round < 2; ++round)
        for (size_t k = 0; k < scenes.size(); ++k) {
            RenderResult r = kept.render(scenes[k]);
            ASSERT_FALSE(r.problem) << r.problem->detail;
            EXPECT_EQ(encodePng(r.image, PngCompression::Fast), fresh[k]) << "scene " << k << ", round " << round;
            kept.recycle(std::move(r.image));
        }
    const gl::TargetStats stats = kept.targetStats();
    EXPECT_GT(stats.hits, 0u) << "frames of one size after another reuse the target";
    EXPECT_GT(stats.allocations - allocationsBefore, 3u) << "sizes and formats change: each change allocates";
    EXPECT_GT(stats.bytes, 0u);
}

TEST_F(RendererGLTest, PngCompressionChangesSizeNotPixels) {
    Scene scene = sceneFrom(sphereScene(96, 96, 32, 16, "phong"));
    Image image = render(scene);
    std::string fast = encodePng(image, PngCompression::Fast), small = encodePng(image, PngCompression::Small);
    EXPECT_LE(small.size(), fast.size());
    EXPECT_EQ(decodePng(fast)->pixels, decodePng(small)->pixels);
}

// Goldens: every example scene against tests/goldens/<name>.png. A golden says "unchanged",
// not "right"; the reference tests above say "right".
class ExampleGoldenGLTest : public RendererGLTest, public ::testing::WithParamInterface<std::string> {};

TEST_P(ExampleGoldenGLTest, MatchesGolden) {
    std::string name = GetParam();
    Scene scene = sceneFrom(readFile(std::string(TROMPE_SOURCE_DIR) + "/examples/" + name + ".json"));
    Image actual = render(scene);
    std::string goldenPath = std::string(TROMPE_SOURCE_DIR) + "/tests/goldens/" + name + ".png";
    Image golden = trompe::testing::readPng(goldenPath);
    if (golden.width == 0) {
        trompe::testing::writeFailureImages(goldenPath, actual, golden);
        FAIL() << "no golden " << goldenPath << "; review " << name << ".actual.png and run tests/promote-goldens.sh";
    }
    ASSERT_EQ(golden.width, actual.width);
    ASSERT_EQ(golden.height, actual.height);
    ASSERT_EQ(golden.channels, actual.channels);
    // All channels, alpha included. llvmpipe is deterministic for one build (measured: 0 pixels
    // differ, on every example); another LLVM may round a level here and there, so a pixel may be
    // off by 1 level, and at most 1 pixel in 2,000 may differ at all.
    size_t differing = 0;
    int worst = 0;
    for (size_t i = 0; i < actual.pixels.size(); i += size_t(actual.channels)) {
        int d = 0;
        for (int c = 0; c < actual.channels; ++c) d = std::max(d, std::abs(int(actual.pixels[i + c]) - int(golden.pixels[i + c])));
        worst = std::max(worst, d);
        differing += d > 0;
    }
    size_t pixels = size_t(actual.width) * actual.height;
    bool ok = worst <= 1 && differing * 2000 <= pixels;
    if (!ok) trompe::testing::writeFailureImages(goldenPath, actual, golden);
    EXPECT_TRUE(ok) << name << ": " << differing << " of " << pixels << " pixels differ, by up to " << worst << " levels; see " << name
                    << ".actual.png / .diff.png";
}

INSTANTIATE_TEST_SUITE_P(Examples, ExampleGoldenGLTest, ::testing::ValuesIn([] {
                             std::vector<std::string> names;
                             for (auto& entry : std::filesystem::directory_iterator(std::string(TROMPE_SOURCE_DIR) + "/examples"))
                                 if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
                             std::sort(names.begin(), names.end());
                             return names;
                         }()),
                         [](const auto& info) {
                             std::string n = info.param;
                             for (char& c : n)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return n;
                         });

namespace {

const std::string toonScene(int width, int height, int outline, int samples = 1) {
    return R"({"version": 1, "output": {"width": )" + std::to_string(width) + R"(, "height": )" + std::to_string(height) + R"(, "samples": )" +
           std::to_string(samples) + R"(, "background": [1, 1, 1, 1]}, "shading": "toon", "camera": {"eye": [0, 2, 4]},
        "lights": [{"type": "directional", "direction": [-1, -0.5, -0.6]}],
        "materials": {"t": {"diffuse": [0.9, 0.5, 0.2], "shininess": 30, "toon": {"outline_width": )" +
           std::to_string(outline) + R"(, "outline": [0, 0, 0.5]}}},
        "meshes": {"b": {"primitive": "sphere"}, "r": {"primitive": "torus", "radius": 1.2, "tube": 0.3}},
        "objects": [{"mesh": "b", "material": "t", "transform": {"translate": [-1.3, 0, 0], "scale": 0.8}},
                    {"mesh": "r", "material": "t", "transform": {"translate": [1.2, 0, 0], "rotate": {"axis": [1, 0, 0], "angle": 30}, "scale": 0.8}}]})";
}

bool isOutline(const Image& image, int x, int y) {
    const uint8_t* p = image.at(x, y);
    return p[0] == 0 && p[1] == 0 && p[2] == 128;
}

} // namespace

TEST_F(RendererGLTest, ToonMatchesTheReferenceBandsAndOutlines) {
    Scene scene = sceneFrom(toonScene(320, 240, 3));
    Image gl = render(scene);
    reference::Result ref = reference::render(scene);
    size_t covered = 0, differing = 0, outlineMismatch = 0, outlinePixels = 0;
    std::set<std::array<uint8_t, 3>> colours;
    for (int y = 0; y < gl.height; ++y)
        for (int x = 0; x < gl.width; ++x) {
            if (ref.object[size_t(y) * gl.width + x] < 0) continue;
            ++covered;
            const uint8_t *a = gl.at(x, y), *b = ref.image.at(x, y);
            colours.insert({a[0], a[1], a[2]});
            int d = std::max({std::abs(a[0] - b[0]), std::abs(a[1] - b[1]), std::abs(a[2] - b[2])});
            differing += d > 1;
            bool refOutline = ref.outline[size_t(y) * gl.width + x];
            outlinePixels += refOutline;
            outlineMismatch += refOutline != isOutline(gl, x, y);
        }
    std::printf("toon vs reference: %zu of %zu covered pixels differ by > 1 level; outline masks differ at %zu of %zu; %zu colours\n", differing, covered,
                outlineMismatch, outlinePixels, colours.size());
    // Rasterisation and ray casting may disagree on a pixel whose centre lies on an edge or a band
    // boundary; those are few. Measured 2 of 20,983 and 2 of 4,008 outline pixels.
    EXPECT_LE(differing, 8u);
    EXPECT_LE(outlineMismatch, 8u);
    EXPECT_GT(outlinePixels, 1000u);
    EXPECT_EQ(colours.size(), 4u) << "shadow, diffuse, highlight and outline, nothing else at 1 sample";
}

TEST_F(RendererGLTest, ObliqueTorusShowsItsInnerSilhouette) {
    Scene scene = sceneFrom(toonScene(320, 240, 2));
    Image gl = render(scene);
    // The hole: background not connected to the image border (flood fill from the border).
    const int W = gl.width, H = gl.height;
    auto background = [&](int x, int y) { return gl.at(x, y)[0] == 255 && gl.at(x, y)[1] == 255 && gl.at(x, y)[2] == 255; };
    std::vector<char> outside(size_t(W) * H, 0);
    std::vector<std::pair<int, int>> stack;
    for (int x = 0; x < W; ++x) stack.push_back({x, 0}), stack.push_back({x, H - 1});
    for (int y = 0; y < H; ++y) stack.push_back({0, y}), stack.push_back({W - 1, y});
    while (!stack.empty()) {
        auto [x, y] = stack.back();
        stack.pop_back();
        if (x < 0 || y < 0 || x >= W || y >= H || outside[size_t(y) * W + x] || !background(x, y)) continue;
        outside[size_t(y) * W + x] = 1;
        stack.insert(stack.end(), {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}});
    }
    int hole = 0, ringAroundHole = 0;
    for (int y = 1; y < H - 1; ++y)
        for (int x = 1; x < W - 1; ++x) {
            if (background(x, y) && !outside[size_t(y) * W + x]) ++hole;
            if (!isOutline(gl, x, y)) continue;
            bool touchesHole = false;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) touchesHole |= background(x + dx, y + dy) && !outside[size_t(y + dy) * W + x + dx];
            ringAroundHole += touchesHole;
        }
    EXPECT_GT(hole, 1000) << "the hole shows the background";
    EXPECT_GT(ringAroundHole, 150) << "the inner silhouette is outlined all around the hole";
}

TEST_F(RendererGLTest, ToonSphereRingWidthHoldsAtAnyResolution) {
    for (int size : {128, 512}) {
        for (int width : {1, 3, 6}) {
            Scene scene = sceneFrom(R"({"version": 1, "output": {"width": )" + std::to_string(size) + R"(, "height": )" + std::to_string(size) +
                                    R"(, "background": [1, 1, 1, 1]}, "shading": "toon", "lights": [{"type": "directional", "direction": [0, 0, -1]}],
                "materials": {"t": {"diffuse": [0.9, 0.5, 0.2], "toon": {"outline_width": )" +
                                    std::to_string(width) + R"(, "outline": [0, 0, 0.5], "highlight_threshold": 1}}},
                "meshes": {"b": {"primitive": "sphere"}}, "objects": [{"mesh": "b", "material": "t"}]})");
            Image gl = render(scene);
            // Every row through the sphere: from the background, exactly `width` outline pixels on
            // each side, then none (one ring, no gaps, no line across the interior).
            int rows = 0;
            for (int y = size / 2 - size / 6; y < size / 2 + size / 6; ++y) {
                std::vector<int> runs;
                int x = 0;
                while (x < size) {
                    if (!isOutline(gl, x, y)) {
                        ++x;
                        continue;
                    }
                    int run = 0;
                    while (x < size && isOutline(gl, x, y)) ++run, ++x;
                    runs.push_back(run);
                }
                ASSERT_EQ(runs.size(), 2u) << size << "² width " << width << " row " << y;
                EXPECT_GE(runs[0], width) << size << "² width " << width << " row " << y;
                EXPECT_LE(runs[0], 3 * width) << "steep parts of the contour run longer on a row";
                ++rows;
            }
            // On the centre row the contour is nearly vertical: the run is the width, or one more
            // where a diagonal neighbour of the second pixel is already background (8-neighbours).
            int y = size / 2, x0 = 0;
            while (!isOutline(gl, x0, y)) ++x0;
            int run = 0;
            while (isOutline(gl, x0 + run, y)) ++run;
            EXPECT_GE(run, width) << size << "² width " << width;
            EXPECT_LE(run, width + 1) << size << "² width " << width;
            EXPECT_EQ(rows, 2 * (size / 6));
        }
    }
}

TEST_F(RendererGLTest, GouraudIsExactAtVerticesAndWrongInside) {
    // The lecture: Gouraud evaluates the model at the vertices and interpolates, so it is right
    // there and wrong inside the triangles (the lost highlight). Measured against the exact sphere.
    const int W = 256, H = 192;
    Scene scene = sceneFrom(sphereScene(W, H, 16, 8, "gouraud"));
    Image gl = render(scene);
    reference::Result exact = reference::render(scene, {.analyticSpheres = true});
    reference::Result tessellated = reference::render(scene);
    // The reference's own triangles, whose ids its `triangle` buffer gives.
    reference::RefMesh mesh = reference::tessellate(std::get<Primitive>(scene.meshes.at("ball").source));
    auto errorAt = [&](int x, int y) {
        int worst = 0;
        for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(int(gl.at(x, y)[c]) - int(exact.image.at(x, y)[c])));
        return worst;
    };
    const double t = std::tan(22.5 * M_PI / 180), aspect = double(W) / H, eyeZ = 3.2;
    double atVertices = 0, atCentroids = 0;
    int vertices = 0, centroids = 0;
    auto project = [&](glm::dvec3 p, int& x, int& y) {
        double d = eyeZ - p.z;
        x = int(std::floor((p.x / (d * t * aspect) + 1) / 2 * W));
        y = int(std::floor((1 - p.y / (d * t)) / 2 * H));
    };
    for (size_t tri = 0; tri < mesh.indices.size() / 3; ++tri) {
        glm::dvec3 c(0.0);
        for (int k = 0; k < 3; ++k) {
            glm::dvec3 p = mesh.positions[mesh.indices[3 * tri + k]];
            c += p / 3.0;
            if (p.z < 0.5) continue; // facing the eye, away from the silhouette
            int x, y;
            project(p, x, y);
            atVertices += errorAt(x, y), ++vertices;
        }
        if (c.z < 0.5) continue;
        int x, y;
        project(c, x, y);
        if (tessellated.triangle[size_t(y) * W + x] != int64_t(tri)) continue;
        atCentroids += errorAt(x, y), ++centroids;
    }
    atVertices /= vertices;
    atCentroids /= centroids;
    std::printf("gouraud 16x8 vs exact sphere: mean error %.2f levels at vertices, %.2f at triangle centres\n", atVertices, atCentroids);
    EXPECT_GT(vertices, 30);
    EXPECT_GT(centroids, 20);
    // Measured 0.72 levels at the vertices, 11.16 at the centres.
    EXPECT_LT(atVertices, 1.0) << "right at the vertices (up to the pixel's offset from the vertex)";
    EXPECT_GT(atCentroids, 10 * atVertices) << "wrong inside";
}

TEST_F(RendererGLTest, CullVisibleAndDisabledLights) {
    auto scene = [&](const std::string& object, const std::string& lights) {
        return sceneFrom(R"({"version": 1, "output": {"width": 64, "height": 64}, "lights": )" + lights + R"(,
            "materials": {"m": {"diffuse": [1, 1, 1]}}, "meshes": {"b": {"primitive": "sphere", "slices": 16, "stacks": 8}},
            "objects": [)" +
                         object + "]}");
    };
    const std::string light = R"([{"type": "directional", "direction": [0, 0, -1]}])";
    auto centre = [](const Image& i) { return int(i.at(32, 32)[0]); };
    EXPECT_EQ(centre(render(scene(R"({"mesh": "b", "material": "m"})", light))), 255);
    EXPECT_EQ(centre(render(scene(R"({"mesh": "b", "material": "m", "visible": false})", light))), 0);
    // A light at the centre: the outside is dark, the inside lit (two-sided). Culling back faces
    // keeps the dark outside; culling front faces shows the lit inside of the far wall.
    const std::string inner = R"([{"type": "point", "position": [0, 0, 0]}])";
    EXPECT_EQ(centre(render(scene(R"({"mesh": "b", "material": "m"})", inner))), 0);
    EXPECT_EQ(centre(render(scene(R"({"mesh": "b", "material": "m", "cull": "back"})", inner))), 0);
    EXPECT_EQ(centre(render(scene(R"({"mesh": "b", "material": "m", "cull": "front"})", inner))), 255);
    EXPECT_EQ(centre(render(scene(R"({"mesh": "b", "material": "m"})", R"([{"type": "directional", "direction": [0, 0, -1], "enabled": false}])"))), 0);
    // A view-space headlight follows the camera: from the side, the lit spot is still at the centre.
    Scene side = sceneFrom(R"({"version": 1, "output": {"width": 64, "height": 64}, "camera": {"eye": [5, 0, 0]},
        "lights": [{"type": "directional", "direction": [0, 0, -1], "space": "view"}], "materials": {"m": {"diffuse": [1, 1, 1]}},
        "meshes": {"b": {"primitive": "sphere", "slices": 16, "stacks": 8}}, "objects": [{"mesh": "b", "material": "m"}]})");
    EXPECT_EQ(centre(render(side)), 255);
}
