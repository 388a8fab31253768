// Format 1.1's extra buffers (depth, normal, object id) and views against the CPU reference, by the
// Conformance rule for buffers: every value equals the exact evaluation's (±1 in 16 bits for depth
// and normal) at pixels whose 3×3 neighbourhood one triangle covers; object ids exactly.
#include "reference/ReferenceRenderer.h"
#include "support/GLFixture.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using namespace trompe;
using trompe::testing::sceneFrom;

namespace {

struct Case {
    std::string name, mesh;
};

void PrintTo(const Case& c, std::ostream* os) {
    *os << c.name;
}

// The primitive turned, a flat mirrored cube in front of part of it, an invisible object before
// both (ids count every object), and two views: a perspective one and an orthographic one from
// below (back faces of open meshes on screen).
std::string sceneOf(const Case& c) {
    return R"({"version": 1.1, "output": {"width": 160, "height": 128, "buffers": ["depth", "normal", "object_id", "color"]},
      "views": [{"name": "persp", "camera": {"eye": [1.5, 2, 4.5], "fov_y": 50}},
                {"name": "ortho", "camera": {"type": "orthographic", "eye": [-3, -2.5, 2], "height": 3.2}}],
      "meshes": {"m": )" +
           c.mesh + R"(, "box": {"primitive": "cube", "size": 0.5}},
      "objects": [{"mesh": "box", "visible": false},
                  {"mesh": "m", "transform": {"rotate": {"axis": [1, 0.5, 0], "angle": 25}}},
                  {"mesh": "box", "shading": "flat", "transform": {"translate": [0.55, 0.1, 1.1], "scale": [-1, 1.2, 1]}}]})";
}

class BuffersGLTest : public trompe::testing::GLFixture, public ::testing::WithParamInterface<Case> {};

TEST_P(BuffersGLTest, DepthNormalAndObjectIdConformInEveryView) {
    Scene scene = sceneFrom(sceneOf(GetParam()));
    RenderResult gl = renderer->render(scene);
    ASSERT_FALSE(gl.problem) << gl.problem->detail;
    ASSERT_EQ(gl.views.size(), 2u);
    for (size_t v = 0; v < scene.views.size(); ++v) {
        SCOPED_TRACE(scene.views[v].name);
        const RenderedView& view = gl.views[v];
        EXPECT_EQ(view.name, scene.views[v].name);
        ASSERT_EQ(view.images.size(), 4u);
        reference::Options options;
        options.jitter = 0;
        options.camera = &scene.views[v].camera;
        reference::Result ref = reference::render(scene, options);
        ASSERT_TRUE(view.near && view.far);
        EXPECT_DOUBLE_EQ(*view.near, ref.near);
        EXPECT_DOUBLE_EQ(*view.far, ref.far);
        auto interior = reference::interiorOf(ref, true);
        const int W = scene.output.width, H = scene.output.height;
        // Object ids are compared wherever the 3×3 neighbourhood shows one object (or only background).
        auto oneObject = [&](int x, int y) {
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    int u = std::clamp(x + dx, 0, W - 1), w = std::clamp(y + dy, 0, H - 1);
                    if (ref.object[size_t(w) * W + u] != ref.object[size_t(y) * W + x]) return false;
                }
            return true;
        };
        size_t compared = 0, objectPixels[4] = {0, 0, 0, 0};
        for (const RenderedImage& image : view.images) {
            if (image.buffer == Buffer::Color) continue;
            Image expected = reference::bufferImage(ref, image.buffer, W, H);
            ASSERT_EQ(image.image.bitDepth, 16);
            ASSERT_EQ(image.image.channels, expected.channels);
            const bool ids = image.buffer == Buffer::ObjectId;
            int worst = 0;
            for (int y = 0; y < H; ++y)
                for (int x = 0; x < W; ++x) {
                    if (ids ? !oneObject(x, y) : !interior(x, y)) continue;
                    for (int c = 0; c < expected.channels; ++c) {
                        int d = std::abs(int(image.image.sample16(x, y, c)) - int(expected.sample16(x, y, c)));
                        worst = std::max(worst, d);
                        if (ids)
                            ASSERT_EQ(d, 0) << "object id at " << x << "," << y;
                        else
                            ASSERT_LE(d, 1) << bufferName(image.buffer) << " at " << x << "," << y << " channel " << c;
                    }
                    if (image.buffer == Buffer::Depth) ++compared;
                    if (ids) ++objectPixels[std::min<int>(3, expected.sample16(x, y, 0))];
                }
            RecordProperty(std::string(bufferName(image.buffer)) + "_worst", worst);
        }
        std::printf("%s %s: %zu depth/normal pixels; ids: %zu background, %zu primitive, %zu cube\n", GetParam().name.c_str(), view.name.c_str(), compared,
                    objectPixels[0], objectPixels[2], objectPixels[3]);
        // Floors ~10 % under the fewest measured over the cases and views (printed above): 245 depth
        // and normal pixels (the torus in perspective), 7,769 background (the house from below),
        // 927 of the primitive (the cone), 354 of the cube (in front of the house).
        EXPECT_GT(compared, 220u);
        EXPECT_GT(objectPixels[0], 7000u) << "the background";
        EXPECT_GT(objectPixels[2], 830u) << "objects[1]";
        EXPECT_GT(objectPixels[3], 310u) << "objects[2]";
        EXPECT_EQ(objectPixels[1], 0u) << "the invisible objects[0]";
    }
}

INSTANTIATE_TEST_SUITE_P(EveryPrimitive, BuffersGLTest,
                         ::testing::Values(Case{"sphere", R"({"primitive": "sphere", "slices": 32, "stacks": 16})"},
                                           Case{"cylinder_open", R"({"primitive": "cylinder", "caps": false, "slices": 24})"},
                                           Case{"cone", R"({"primitive": "cone", "slices": 24})"}, Case{"cube", R"({"primitive": "cube", "size": 1.6})"},
                                           Case{"plane", R"({"primitive": "plane", "size": 2.5, "subdivisions": 3})"},
                                           Case{"torus", R"({"primitive": "torus", "radius": 0.9, "tube": 0.35})"}, Case{"house", R"({"primitive": "house"})"}),
                         [](const auto& info) { return info.param.name; });

// Views share the preparation but not the camera: a view's images are those of the scene with that
// camera alone, byte for byte, and asking for extra buffers changes no colour pixel. A single-sample
// colour pass writes the buffers itself; alone, or with MSAA, a pass of their own does: the same
// values either way.
TEST_F(BuffersGLTest, EachViewIsTheSceneWithItsCameraAndBuffersChangeNoColour) {
    Scene scene = sceneFrom(sceneOf(Case{"torus", R"({"primitive": "torus"})"}));
    scene.objects[1].shading = ShadingMode::Toon; // the outline pass and the buffer pass are one
    RenderResult all = renderer->render(scene);
    ASSERT_FALSE(all.problem);
    for (size_t v = 0; v < scene.views.size(); ++v) {
        Scene alone = scene;
        alone.views.clear();
        alone.camera = scene.views[v].camera;
        alone.output.buffers = {Buffer::Color};
        Image colour = render(alone);
        EXPECT_EQ(all.views[v].images[3].image.pixels, colour.pixels) << scene.views[v].name;
        for (int b = 0; b < 3; ++b) {
            alone.output.buffers = {all.views[v].images[size_t(b)].buffer};
            RenderResult one = renderer->render(alone);
            ASSERT_EQ(one.views.size(), 1u);
            EXPECT_EQ(one.views[0].images[0].image.pixels, all.views[v].images[size_t(b)].image.pixels) << bufferName(alone.output.buffers[0]);
        }
    }
    Scene msaa = scene;
    msaa.output.samples = 4;
    RenderResult four = renderer->render(msaa);
    ASSERT_FALSE(four.problem);
    for (size_t v = 0; v < scene.views.size(); ++v)
        for (int b = 0; b < 3; ++b)
            EXPECT_EQ(four.views[v].images[size_t(b)].image.pixels, all.views[v].images[size_t(b)].image.pixels)
                << scene.views[v].name << " " << bufferName(all.views[v].images[size_t(b)].buffer) << " with 4 samples";
}

// Nothing visible: the buffers are their backgrounds, and near/far are not invented.
TEST_F(BuffersGLTest, AnEmptyViewGivesBackgroundBuffers) {
    Scene scene = sceneFrom(R"({"version": 1, "output": {"width": 8, "height": 6, "buffers": ["depth", "normal", "object_id"]},
        "meshes": {"b": {"primitive": "sphere"}}, "objects": [{"mesh": "b", "visible": false}]})");
    RenderResult r = renderer->render(scene);
    ASSERT_EQ(r.views.size(), 1u);
    EXPECT_EQ(r.views[0].name, "default");
    EXPECT_FALSE(r.views[0].near);
    for (const RenderedImage& image : r.views[0].images)
        for (int y = 0; y < 6; ++y)
            for (int x = 0; x < 8; ++x)
                for (int c = 0; c < image.image.channels; ++c) EXPECT_EQ(image.image.sample16(x, y, c), image.buffer == Buffer::Depth ? 65535 : 0);
}

} // namespace
