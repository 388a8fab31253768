// Format 1.2's instances on GL (SCENE-FORMAT.md, §Version 1.2, objects[].instances): an object drawn
// once per instance is the same image, byte for byte, as the same objects one by one (every mode,
// culling, mirroring, mask, blend, shadows, MSAA, 16 bits and the extra buffers), except where the
// format says an instance is its object: the object_id buffer and the toon outline.
#include "support/GLFixture.h"
#include "support/SceneSupport.h"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

using namespace trompe;
using trompe::testing::sceneFrom;

namespace {

class InstancesGLTest : public trompe::testing::GLFixture {};

// Transforms of every form, mirrored ones among them (front faces flip), in a 4 × 3 grid.
std::vector<std::string> transforms() {
    std::vector<std::string> out;
    for (int i = 0; i < 12; ++i) {
        const std::string at = std::to_string(-1.65 + 1.1 * (i % 4)) + ", " + std::to_string(-1.0 + 1.0 * (i / 4)) + ", " + std::to_string(-0.3 * (i % 3));
        switch (i % 4) {
        case 0:
            out.push_back(R"({"translate": [)" + at + "]}");
            break;
        case 1:
            out.push_back(R"({"translate": [)" + at + R"(], "rotate": {"axis": [1, 1, 0], "angle": )" + std::to_string(25 * i) +
                          R"(}, "scale": [1, -0.8, 1]})");
            break;
        case 2:
            out.push_back(R"({"translate": [)" + at + R"(], "rotate": {"quaternion": [0, 0.38, 0, 0.92]}, "scale": 0.8})");
            break;
        default:
            out.push_back(R"({"matrix": [0.9, 0, 0, 0, 0, 0.9, 0, 0, 0, 0, -0.9, 0, )" + at + ", 1]}");
            break;
        }
    }
    return out;
}

// The same twelve placements as one object's instances, or as twelve objects.
std::string scene(bool instanced, const std::string& output, const std::string& object, const std::string& material = "{}", const std::string& extra = "") {
    const std::vector<std::string> at = transforms();
    std::string objects;
    if (instanced) {
        objects = R"({"mesh": "m", "material": "m", )" + object + R"("instances": [)";
        for (size_t i = 0; i < at.size(); ++i) objects += (i ? ", " : "") + at[i];
        objects += "]}";
    } else {
        for (size_t i = 0; i < at.size(); ++i)
            objects += std::string(i ? ", " : "") + R"({"mesh": "m", "material": "m", )" + object + R"("transform": )" + at[i] + "}";
    }
    return R"({"version": 1.2, "output": )" + output + R"(, "camera": {"eye": [0.3, 0.8, 6], "target": [0, 0, 0]},
      "textures": {"t": {"source": {"texels": {"width": 2, "height": 2, "rgba8": [255, 255, 255, 255, 50, 100, 255, 40, 50, 100, 255, 40, 255, 255, 255, 255]}}, "filter": "nearest"}},
      "meshes": {"m": {"primitive": "torus", "radius": 0.35, "tube": 0.15, "slices": 24, "stacks": 12}, "ground": {"primitive": "plane", "size": 8}},
      "materials": {"m": )" +
           material + R"(, "g": {"diffuse": [0.6, 0.6, 0.6]}}, )" + extra + R"(
      "objects": [{"mesh": "ground", "material": "g", "transform": {"translate": [0, -1.6, 0]}}, )" +
           objects + "]}";
}

std::vector<RenderedImage> imagesOf(const RenderResult& r) {
    if (r.views.empty()) return {RenderedImage{Buffer::Color, r.image}};
    return r.views.at(0).images;
}

} // namespace

TEST_F(InstancesGLTest, InstancesAreTheSameImageAsTheSameObjects) {
    struct Case {
        const char *output, *object, *material, *extra;
    };
    const Case cases[] = {
        {R"({"width": 96, "height": 64})", "", R"({"diffuse": [0.8, 0.3, 0.2], "specular": [1, 1, 1], "texture": "t"})", ""},
        {R"({"width": 96, "height": 64, "samples": 4, "color_space": "srgb"})", R"("shading": "flat", )", "{}", ""},
        {R"({"width": 96, "height": 64, "bit_depth": 16})", R"("shading": "gouraud", "cull": "back", )", "{}", ""},
        {R"({"width": 96, "height": 64, "buffers": ["color", "depth", "normal", "uv"]})", R"("uv_mapping": {"type": "spherical"}, )", R"({"texture": "t"})",
         ""},
        {R"({"width": 96, "height": 64, "samples": 4})", "", R"({"texture": "t", "alpha_mode": "mask"})", ""},
        {R"({"width": 96, "height": 64, "background": [0, 0, 0, 0]})", "", R"({"diffuse": [0.2, 0.5, 1], "alpha_mode": "blend", "opacity": 0.6})", ""},
        {R"({"width": 96, "height": 64})", R"("shading": "toon", )", R"({"toon": {"outline_width": 0}})",
         R"("lights": [{"type": "ambient", "color": [0.1, 0.1, 0.1]}, {"type": "spot", "position": [1, 5, 3], "direction": [-0.2, -1, -0.5], "cutoff": 40, "shadows": true}],)"},
        {R"({"width": 96, "height": 64})", "", "{}", R"("lights": [{"type": "directional", "direction": [0.3, -1, -0.4], "shadows": true}],)"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(c.output) + " " + c.object + " " + c.material + " " + c.extra);
        RenderResult a = renderer->render(sceneFrom(scene(true, c.output, c.object, c.material, c.extra)));
        RenderResult b = renderer->render(sceneFrom(scene(false, c.output, c.object, c.material, c.extra)));
        ASSERT_FALSE(a.problem || b.problem);
        std::vector<RenderedImage> x = imagesOf(a), y = imagesOf(b);
        ASSERT_EQ(x.size(), y.size());
        for (size_t i = 0; i < x.size(); ++i) {
            ASSERT_EQ(x[i].image.pixels.size(), y[i].image.pixels.size());
            EXPECT_TRUE(x[i].image.pixels == y[i].image.pixels) << "buffer " << i << " differs";
        }
        // Something of the instances shows (not a blank frame on both sides).
        size_t differentFromCorner = 0;
        for (int px = 0; px < x[0].image.width; ++px) differentFromCorner += x[0].image.at(px, 24) != x[0].image.at(0, 0);
        EXPECT_GT(differentFromCorner, 20u);
    }
}

// object_id gives every instance its object's k + 1; the same placements as objects give each its own.
TEST_F(InstancesGLTest, EveryInstanceIsItsObjectInTheObjectIdBuffer) {
    for (const char* output :
         {R"({"width": 96, "height": 64, "buffers": ["color", "object_id"]})", R"({"width": 96, "height": 64, "samples": 4, "buffers": ["object_id"]})"}) {
        SCOPED_TRACE(output);
        RenderResult a = renderer->render(sceneFrom(scene(true, output, "")));
        RenderResult b = renderer->render(sceneFrom(scene(false, output, "")));
        const Image ia = imagesOf(a).back().image, ib = imagesOf(b).back().image;
        std::set<int> idsA, idsB;
        for (int y = 0; y < ia.height; ++y)
            for (int x = 0; x < ia.width; ++x) {
                const int p = ia.sample16(x, y, 0), q = ib.sample16(x, y, 0);
                idsA.insert(p), idsB.insert(q);
                EXPECT_EQ(p == 0, q == 0) << x << "," << y << ": the same pixels are covered";
                EXPECT_EQ(p == 1, q == 1) << x << "," << y << ": the ground is object 0";
            }
        EXPECT_EQ(idsA, (std::set<int>{0, 1, 2})) << "the background, the ground and the instanced object";
        EXPECT_GT(idsB.size(), 8u) << "each object its own";
    }
}

// The toon outline's "that toon object" is the object: an edge of one instance paints the pixels of
// another instance of it within the width, where the same placements as objects paint only their own.
TEST_F(InstancesGLTest, TheOutlineSeesTheObjectNotTheInstance) {
    // Two spheres, the second behind and beside the first: the first's contour over the second.
    auto twoSpheres = [](bool instanced) {
        const std::string a = R"({"translate": [0, 0, 0]})", b = R"({"translate": [0.6, 0.1, -1.5]})";
        const std::string objects = instanced ? R"({"mesh": "m", "material": "m", "shading": "toon", "instances": [)" + a + ", " + b + "]}"
                                              : R"({"mesh": "m", "material": "m", "shading": "toon", "transform": )" + a +
                                                    R"(}, {"mesh": "m", "material": "m", "shading": "toon", "transform": )" + b + "}";
        return R"({"version": 1.2, "output": {"width": 128, "height": 96}, "camera": {"eye": [0, 0, 6], "target": [0, 0, 0], "fov_y": 30},
          "meshes": {"m": {"primitive": "sphere", "radius": 0.6}},
          "materials": {"m": {"diffuse": [0.2, 0.8, 0.3], "toon": {"outline": [1, 0, 1], "outline_width": 3}}},
          "objects": [)" +
               objects + "]}";
    };
    Image a = renderer->render(sceneFrom(twoSpheres(true))).image;
    Image b = renderer->render(sceneFrom(twoSpheres(false))).image;
    size_t onlyA = 0, onlyB = 0, both = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            auto outlined = [&](const Image& im) { return im.at(x, y)[0] == 255 && im.at(x, y)[1] == 0 && im.at(x, y)[2] == 255; };
            onlyA += outlined(a) && !outlined(b), onlyB += outlined(b) && !outlined(a), both += outlined(a) && outlined(b);
        }
    EXPECT_GT(both, 300u);
    EXPECT_EQ(onlyB, 0u) << "every ring of an object is a ring of the object its instances make";
    EXPECT_GT(onlyA, 10u) << "the near instance's contour paints the far one's pixels beside it";
}

// A million coincident instances are one object: depth LESS keeps the first at every tie, so the
// image is the single object's, byte for byte (and the million render within the test's time).
TEST_F(InstancesGLTest, AMillionCoincidentInstancesAreOneObject) {
    auto cube = [](const std::string& placement) {
        return R"({"version": 1.2, "output": {"width": 64, "height": 48, "samples": 4}, "camera": {"eye": [2, 1.5, 3], "target": [0, 0, 0]},
          "meshes": {"c": {"primitive": "cube"}}, "materials": {"m": {"diffuse": [0.3, 0.6, 0.9], "specular": [1, 1, 1]}},
          "objects": [{"mesh": "c", "material": "m", )" +
               placement + "}]}";
    };
    std::string instances = R"("instances": [)";
    instances.reserve(40u << 20);
    for (int i = 0; i < 1000000; ++i) instances += i ? R"(, {"rotate": {"axis": [0, 1, 0], "angle": 20}})" : R"({"rotate": {"axis": [0, 1, 0], "angle": 20}})";
    Image many = render(sceneFrom(cube(instances + "]")));
    Image one = render(sceneFrom(cube(R"("transform": {"rotate": {"axis": [0, 1, 0], "angle": 20}})")));
    EXPECT_TRUE(many.pixels == one.pixels);
    EXPECT_NE(one.at(32, 24)[2], one.at(0, 0)[2]) << "the cube shows";
}
