// Automatic back-face culling (PlannedObject::autoCull) must change no pixel that a ray from the
// eye decides: every scene of a corpus renders with it and without it, and the two agree byte for
// byte except at a few silhouette pixels. There, without culling, a sample that lies exactly on an
// edge shared by a front and a back face of the same solid (both cover it, at one depth) goes to
// whichever llvmpipe draws first, or to the back face when float interpolation puts it a hair
// nearer; culled, the front face wins, as the first surface a ray meets. Those pixels are never
// where the Conformance rule applies (a 3×3 neighbourhood covered by one triangle), which the test
// checks with the reference, with a bound on their number. The corpus covers every example, every
// primitive from outside, from inside and cut by the near plane, mirrored, under MSAA, toon
// outlines, open and closed inline meshes and mesh files; and the test checks that culling was
// applied where it should be and refused where it must be, so that it cannot pass by never culling.
#include "assets/MeshImport.h"
#include "renderer/FramePlan.h"
#include "support/Differential.h"
#include "support/GLFixture.h"
#include "support/SceneSupport.h"

#include <nlohmann/json.hpp>

#include <filesystem>

using namespace trompe;
using trompe::testing::GLFixture;
using trompe::testing::readFile;
using trompe::testing::sceneFrom;

namespace {

struct Case {
    std::string name, json;
    int culled; // objects autoCull should hold for; -1: not checked (the examples)
};

// `output` and `top` add keys to the output object and to the scene; `transform` to the object.
std::string primitiveScene(const std::string& mesh, const std::string& camera, const std::string& output, const std::string& transform = "",
                           const std::string& top = "") {
    return R"({"version": 1, "output": {"width": 96, "height": 80)" + output + R"(}, "camera": )" + camera + top + R"(,
        "lights": [{"type": "ambient", "color": [0.2, 0.2, 0.2]}, {"type": "point", "position": [2, 3, 4]}],
        "materials": {"m": {"diffuse": [0.8, 0.4, 0.2], "specular": [0.5, 0.5, 0.5], "shininess": 20,
                            "toon": {"outline_width": 2}}},
        "meshes": {"a": )" +
           mesh + R"(}, "objects": [{"mesh": "a", "material": "m")" + transform + "}]}";
}

std::vector<Case> corpus() {
    std::vector<Case> cases;
    for (const auto& entry : std::filesystem::directory_iterator(std::string(TROMPE_SOURCE_DIR) + "/examples"))
        if (entry.path().extension() == ".json") cases.push_back({"example " + entry.path().stem().string(), readFile(entry.path().string()), -1});
    struct Primitive {
        const char* name;
        const char* json;
        bool closed;
    };
    const Primitive primitives[] = {
        {"sphere", R"({"primitive": "sphere", "slices": 20, "stacks": 10})", true},
        {"cube", R"({"primitive": "cube"})", true},
        {"torus", R"({"primitive": "torus", "radius": 0.8, "tube": 0.3, "slices": 24, "stacks": 12})", true},
        {"capped cylinder", R"({"primitive": "cylinder", "slices": 16})", true},
        {"open cylinder", R"({"primitive": "cylinder", "slices": 16, "caps": false})", false},
        {"capped cone", R"({"primitive": "cone", "slices": 16})", true},
        {"open cone", R"({"primitive": "cone", "slices": 16, "caps": false})", false},
        {"plane", R"({"primitive": "plane", "size": 2, "subdivisions": 3})", false},
        {"house", R"({"primitive": "house"})", true},
        {"open inline mesh", R"({"positions": [0,0,0, 1,0,0, 0,1,0, 0,0,1], "indices": [0,2,1, 0,1,3, 0,3,2]})", false},
        {"closed inline mesh", R"({"positions": [0,0,0, 1,0,0, 0,1,0, 0,0,1], "indices": [0,2,1, 0,1,3, 0,3,2, 1,2,3]})", true},
        {"inside-out inline mesh", R"({"positions": [0,0,0, 1,0,0, 0,1,0, 0,0,1], "indices": [0,1,2, 0,3,1, 0,2,3, 1,3,2]})", false},
    };
    const std::string outside = R"({"eye": [2.5, 1.5, 4], "target": [0, 0, 0]})", inside = R"({"eye": [0.05, 0.1, 0.02], "target": [1, 0.2, 0], "fov_y": 100})",
                      cut = R"({"eye": [0, 0.3, 2.2], "target": [0, 0, 0], "near": 1.9})", ortho = R"({"type": "orthographic", "eye": [3, 2, 4], "height": 3})";
    for (const Primitive& p : primitives) {
        std::string n = p.name;
        cases.push_back({n + " from outside", primitiveScene(p.json, outside, ""), p.closed});
        cases.push_back({n + " from outside, 4 samples, flat", primitiveScene(p.json, outside, R"(, "samples": 4)", "", R"(, "shading": "flat")"), p.closed});
        cases.push_back({n + " orthographic, toon outlines", primitiveScene(p.json, ortho, "", "", R"(, "shading": "toon")"), p.closed});
        cases.push_back({n + " mirrored", primitiveScene(p.json, outside, "", R"(, "transform": {"scale": [-1, 1, 1.5]})"), p.closed});
        cases.push_back({n + " from inside", primitiveScene(p.json, inside, ""), 0});
        cases.push_back({n + " cut by the near plane", primitiveScene(p.json, cut, ""), 0});
        cases.push_back({n + " with cull given as none", primitiveScene(p.json, outside, "", R"(, "cull": "none")"), 0});
    }
    return cases;
}

// The scene, with its mesh files read, and how many objects the plan would cull automatically.
Scene prepared(const Case& c, int& culled) {
    Scene scene = sceneFrom(c.json);
    EXPECT_TRUE(importMeshFiles(scene).empty()) << c.name;
    MeshCache meshes = buildMeshes(scene);
    FramePlan plan = planFrame(scene, meshes);
    culled = 0;
    for (const PlannedObject& o : plan.objects) culled += o.autoCull;
    return scene;
}

} // namespace

class AutoCullGLTest : public GLFixture {};

TEST_F(AutoCullGLTest, ChangesNoPixelOfTheCorpusAndCullsWhereItMay) {
    int scenes = 0, culledObjects = 0;
    size_t changedPixels = 0;
    for (const Case& c : corpus()) {
        SCOPED_TRACE(c.name);
        int culled = 0;
        Scene scene = prepared(c, culled);
        if (c.culled >= 0) {
            EXPECT_EQ(culled, c.culled) << "objects culled automatically";
        }
        culledObjects += culled;
        renderer->setAutoCull(true);
        Image with = render(scene);
        renderer->setAutoCull(false);
        Image without = render(scene);
        renderer->setAutoCull(true);
        ASSERT_EQ(with.pixels.size(), without.pixels.size());
        std::vector<std::pair<int, int>> differing;
        for (size_t i = 0; i < with.pixels.size(); i += 4)
            if (!std::equal(with.pixels.begin() + i, with.pixels.begin() + i + 4, without.pixels.begin() + i))
                differing.push_back({int(i / 4) % with.width, int(i / 4) / with.width});
        if (!differing.empty()) {
            reference::Result ref = reference::render(scene);
            auto interior = reference::interiorOf(ref, true);
            for (auto [x, y] : differing) EXPECT_FALSE(interior(x, y)) << "pixel (" << x << ", " << y << ") changed where one triangle covers it";
        }
        EXPECT_LE(differing.size(), 8u) << "silhouette ties are rare";
        changedPixels += differing.size();
        ++scenes;
    }
    EXPECT_GT(scenes, 70);
    EXPECT_GE(culledObjects, 24) << "the optimisation must actually apply";
    std::printf("%d scenes, %d objects culled automatically, %zu silhouette pixels changed\n", scenes, culledObjects, changedPixels);
}

TEST(AutoCullTest, ClosednessIsDecidedOverWeldedPositions) {
    Primitive sphere;
    MeshData mesh = tessellate(sphere);
    EXPECT_TRUE(isClosedTwoManifold(mesh)) << "its seam's vertices differ by ~1e-16 and weld";
    MeshData flipped = mesh;
    std::swap(flipped.indices[0], flipped.indices[1]);
    EXPECT_FALSE(isClosedTwoManifold(flipped)) << "one triangle wound the other way";
    MeshData holed = mesh;
    holed.indices.resize(holed.indices.size() - 3);
    EXPECT_FALSE(isClosedTwoManifold(holed)) << "one triangle missing";
    MeshData doubled = mesh;
    doubled.indices.insert(doubled.indices.end(), mesh.indices.begin(), mesh.indices.begin() + 3);
    doubled.indices.insert(doubled.indices.end(), {mesh.indices[0], mesh.indices[2], mesh.indices[1]});
    EXPECT_FALSE(isClosedTwoManifold(doubled)) << "an edge shared by four triangles";
    EXPECT_FALSE(isClosedTwoManifold(mesh, 100)) << "over the size examined";
    MeshData insideOut = mesh;
    for (size_t t = 0; t < insideOut.indices.size(); t += 3) std::swap(insideOut.indices[t + 1], insideOut.indices[t + 2]);
    EXPECT_FALSE(isClosedTwoManifold(insideOut)) << "closed, consistently wound, but facing in";
}

TEST(AutoCullTest, EachPrimitiveIsClosedExactlyWhenItsTessellationIs) {
    int checked = 0;
    for (PrimitiveKind kind : {PrimitiveKind::Sphere, PrimitiveKind::Cylinder, PrimitiveKind::Cone, PrimitiveKind::Cube, PrimitiveKind::Plane,
                               PrimitiveKind::Torus, PrimitiveKind::House})
        for (bool caps : {true, false})
            for (int slices : {3, 7, 64}) {
                Primitive p;
                p.kind = kind;
                p.caps = caps;
                p.slices = slices;
                p.stacks = std::max(3, slices / 2); // the parser's least for a torus
                p.subdivisions = slices / 3;
                MeshData mesh = tessellate(p);
                mesh.computeBounds();
                EXPECT_EQ(primitiveIsClosed(p), isClosedTwoManifold(mesh)) << int(kind) << " caps " << caps << " slices " << slices;
                ++checked;
            }
    EXPECT_EQ(checked, 42);
}

// The MSAA resolve reads only FramePlan::drawn, the pixels an object can reach, and clears the rest
// to the background (Readback.cpp): byte for byte what a resolve of the whole frame gives, for the
// corpus above under 4 samples (linear opaque: the blit; sRGB and a background not opaque:
// resolve.frag), and for objects at the frame's corners, partly outside it, behind the eye, under a
// pixel across, at 10¹⁷ units, a mesh bounded by its box; and the rectangle must be smaller than the frame somewhere, so that
// the test cannot pass by never narrowing.
TEST_F(AutoCullGLTest, TheResolveWithinTheDrawnPixelsChangesNoByte) {
    std::vector<Case> cases = corpus();
    auto objectAt = [](const std::string& name, const std::string& translate, double scale, const std::string& camera) {
        return Case{name,
                    R"({"version": 1, "output": {"width": 90, "height": 70}, "camera": )" + camera + R"(,
            "lights": [{"type": "point", "position": [2, 3, 4]}], "materials": {"m": {"diffuse": [0.3, 0.7, 0.5], "specular": [1, 1, 1], "shininess": 8}},
            "meshes": {"s": {"primitive": "sphere", "slices": 12, "stacks": 6}, "c": {"primitive": "cube"}},
            "objects": [{"mesh": "s", "material": "m", "transform": {"translate": )" +
                        translate + R"(, "scale": )" + std::to_string(scale) + R"(}},
                        {"mesh": "c", "material": "m", "transform": {"translate": [0.3, -0.2, 0], "scale": )" +
                        std::to_string(0.4 * scale) + R"(}}]})",
                    -1};
    };
    const std::string look = R"({"eye": [0, 0, 6], "target": [0, 0, 0], "fov_y": 40})";
    for (const char* corner : {"[-2.6, 1.9, 0]", "[2.6, 1.9, 0]", "[-2.6, -1.9, 0]", "[2.6, -1.9, 0]", "[3.4, 0, 0]", "[0, -2.8, 0]"})
        cases.push_back(objectAt(std::string("at ") + corner, corner, 1.0, look));
    cases.push_back(objectAt("under a pixel across", "[0.7, 0.4, -30]", 0.01, look));
    cases.push_back(objectAt("behind the eye and before it", "[0, 0, 7]", 1.0, look));
    cases.push_back(objectAt("offscreen", "[9, 0, 0]", 1.0, look));
    cases.push_back(objectAt("at 1e17 units", "[1e17, 2e16, 0]", 1e17, R"({"eye": [1e17, 0, 6e17], "target": [1e17, 0, 0], "fov_y": 40})"));
    // Past FramePlan's 16,384 vertices a mesh is bounded by its box's corners.
    cases.push_back({"a sphere of 33,024 vertices", primitiveScene(R"({"primitive": "sphere", "slices": 256, "stacks": 128})", look, ""), -1});
    int narrowed = 0, renders = 0;
    for (const Case& c : cases) {
        for (const char* output : {R"({"samples": 4})", R"({"samples": 4, "color_space": "srgb"})", R"({"samples": 4, "background": [0.7, 0.3, 0.1, 0.45]})",
                                   R"({"samples": 4, "color_space": "srgb", "background": [0.2, 0.7, 0.55, 1], "channels": 3})"}) {
            SCOPED_TRACE(c.name + " " + output);
            nlohmann::json j = nlohmann::json::parse(c.json);
            j["output"].update(nlohmann::json::parse(output));
            Scene scene = sceneFrom(j.dump());
            ASSERT_TRUE(importMeshFiles(scene).empty());
            FramePlan plan = planFrame(scene, buildMeshes(scene));
            narrowed += !plan.drawNothing && (plan.drawn.x1 - plan.drawn.x0) * (plan.drawn.y1 - plan.drawn.y0) < scene.output.width * scene.output.height;
            renderer->setResolveDrawnOnly(true);
            Image within = render(scene);
            renderer->setResolveDrawnOnly(false);
            Image whole = render(scene);
            renderer->setResolveDrawnOnly(true);
            ASSERT_EQ(within.pixels.size(), whole.pixels.size());
            size_t differing = 0;
            for (size_t i = 0; i < within.pixels.size(); ++i) differing += within.pixels[i] != whole.pixels[i];
            EXPECT_EQ(differing, 0u) << "bytes differ; drawn [" << plan.drawn.x0 << ", " << plan.drawn.x1 << ") × [" << plan.drawn.y0 << ", " << plan.drawn.y1
                                     << ")";
            ++renders;
        }
    }
    EXPECT_GT(narrowed, renders / 3) << "of " << renders;
    std::printf("%d scenes, the resolve narrowed in %d\n", renders, narrowed);
}
