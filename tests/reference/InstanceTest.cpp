// Format 1.2's instances in the CPU reference, from SCENE-FORMAT.md ("objects[].instances" and the
// Transparency, Shadows and toon Outline paragraphs): an object of N instances renders every image
// and buffer as the same scene with N separate objects does, but for the object_id buffer (k + 1 on
// every instance) and the toon outline where instances meet (an edge pixel of one instance paints
// another instance of the same object, never another object); a mirrored instance beside an
// unmirrored one under cull back; blend instances at equal depth in instance order; every instance
// in auto near/far.
#include "protocol/SceneParser.h"
#include "reference/ReferenceRenderer.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace trompe;
using nlohmann::json;

namespace {

Scene sceneFrom(const json& scene) {
    ParseResult r = parseScene(scene.dump());
    EXPECT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].pointer + " " + r.problems[0].detail);
    return r.ok() ? *r.value : Scene{};
}

// The scene with objects[k]'s instances written as separate objects, one per instance, each with that
// instance's transform, in its place.
json separated(const json& scene, size_t k) {
    json out = scene;
    json objects = json::array();
    for (size_t i = 0; i < scene["objects"].size(); ++i) {
        const json& o = scene["objects"][i];
        if (i != k) {
            objects.push_back(o);
            continue;
        }
        for (size_t n = 0; n < o["instances"].size(); ++n) {
            json copy = o;
            copy.erase("instances");
            copy["transform"] = o["instances"][n];
            if (copy.contains("name")) copy["name"] = o["name"].get<std::string>() + "_" + std::to_string(n);
            objects.push_back(copy);
        }
    }
    out["objects"] = objects;
    return out;
}

// The object index a pixel of the separated scene shows, as the instanced scene numbers it: objects
// k .. k + n − 1 of the separated scene are objects[k]'s n instances.
int instancedObject(int separate, size_t k, size_t n) {
    if (separate < int(k)) return separate;
    if (separate < int(k + n)) return int(k);
    return separate - int(n) + 1;
}

const std::vector<Buffer> extraBuffers = {Buffer::Depth, Buffer::Normal, Buffer::Uv};

// Every output of the two renders agrees, but for the object numbering (object_id, triangle, layers'
// hashes), which is checked through instancedObject; and that the comparison means something: `seen`.
enum class Seen { TwoInstances, Layers, Anything }; // opaque or mask instances in view; blend layers; no check
void expectSameRender(const json& instanced, size_t k, Seen seen = Seen::TwoInstances, const reference::Options& options = {}) {
    const size_t n = instanced["objects"][k]["instances"].size();
    const Scene a = sceneFrom(instanced), b = sceneFrom(separated(instanced, k));
    ASSERT_EQ(a.objects.size() + n - 1, b.objects.size());
    ASSERT_EQ(a.objects[k].instances.size(), n);
    const reference::Result r = reference::render(a, options), s = reference::render(b, options);
    const int W = a.output.width, H = a.output.height;
    EXPECT_EQ(r.near, s.near);
    EXPECT_EQ(r.far, s.far);
    EXPECT_TRUE(r.image.pixels == s.image.pixels) << "colour";
    EXPECT_EQ(r.linear, s.linear);
    EXPECT_EQ(r.viewDepth, s.viewDepth);
    EXPECT_EQ(r.normal, s.normal);
    EXPECT_EQ(r.uv, s.uv);
    EXPECT_EQ(r.low, s.low);
    EXPECT_EQ(r.high, s.high);
    EXPECT_EQ(r.tie, s.tie);
    EXPECT_EQ(r.shadowed, s.shadowed);
    EXPECT_EQ(r.outline, s.outline);
    for (Buffer buffer : extraBuffers) {
        if (buffer == Buffer::Uv && !a.output.wants(Buffer::Uv)) continue;
        EXPECT_TRUE(reference::bufferImage(r, buffer, W, H).pixels == reference::bufferImage(s, buffer, W, H).pixels) << "buffer " << int(buffer);
    }
    ASSERT_EQ(r.instance.size(), size_t(W) * H);
    // A scene without instances keeps no instance per pixel.
    const bool othersInstanced = std::any_of(b.objects.begin(), b.objects.end(), [](const Object& o) { return !o.instances.empty(); });
    EXPECT_EQ(s.instance.empty(), !othersInstanced);
    ASSERT_EQ(r.layers.empty(), s.layers.empty());
    const Image ids = reference::bufferImage(r, Buffer::ObjectId, W, H);
    size_t onInstances[2] = {0, 0}, layered = 0;
    for (size_t p = 0; p < size_t(W) * H; ++p) {
        const int separate = s.object[p], expected = separate < 0 ? -1 : instancedObject(separate, k, n);
        ASSERT_EQ(r.object[p], expected) << "pixel " << p;
        // object_id: k + 1 on every instance, every other object renumbered as the scene numbers it.
        ASSERT_EQ(ids.sample16(int(p % W), int(p / W), 0), expected + 1) << "pixel " << p;
        const int instance = separate < 0 ? -1 : expected == int(k) ? separate - int(k) : s.instance.empty() ? 0 : s.instance[p];
        ASSERT_EQ(r.instance[p], instance) << "pixel " << p;
        ASSERT_EQ(r.triangle[p] & 0xFFFFFFFF, s.triangle[p] & 0xFFFFFFFF) << "pixel " << p;
        ASSERT_EQ(r.triangle[p] >> 32, s.triangle[p] < 0 ? -1 : expected) << "pixel " << p;
        if (!r.layers.empty()) {
            ASSERT_EQ(r.layers[p] == 0, s.layers[p] == 0) << "pixel " << p;
            layered += r.layers[p] != 0;
        }
        if (expected == int(k)) ++onInstances[r.instance[p] > 0];
    }
    // The comparison means something: the object and more than one of its instances are in view.
    if (seen == Seen::TwoInstances) {
        EXPECT_GT(onInstances[0], 0u);
        EXPECT_GT(onInstances[1], 0u);
    }
    if (seen == Seen::Layers) {
        EXPECT_GT(layered, 0u);
    }
}

// A scene of version 1.2, W × H, with the given camera, lights, materials, textures, meshes and objects.
json sceneOf(int W, int H, json camera, json lights, json materials, json meshes, json objects, json output = json::object(), json textures = json::object()) {
    output["width"] = W, output["height"] = H;
    return {{"version", 1.2},         {"output", output},     {"camera", camera}, {"lights", lights},
            {"materials", materials}, {"textures", textures}, {"meshes", meshes}, {"objects", objects}};
}

const json allBuffers = json::array({"color", "depth", "normal", "object_id", "uv"});

// An instance transform of every form: a general matrix (mirrored: a negative determinant), translate
// with an axis-angle rotation and a uniform scale, a quaternion with a vector scale, a mirrored scale.
const json instanceForms = json::array({
    {{"translate", {-1.3, 0.2, 0.1}}},
    {{"matrix", {0.0, 0.6, 0.1, 0, -0.7, 0.0, 0.0, 0, 0.0, 0.1, -0.6, 0, 1.2, 0.3, -0.4, 1}}}, // det < 0
    {{"translate", {0.2, -0.5, 0.9}}, {"rotate", {{"axis", {1, 1, 0}}, {"angle", 50}}}, {"scale", 0.6}},
    {{"translate", {0.3, 0.9, -0.8}}, {"rotate", {{"quaternion", {0.2, -0.4, 0.1, 0.9}}}}, {"scale", {0.7, 0.5, 0.8}}},
    {{"translate", {-0.4, -0.9, -1.0}}, {"scale", {-0.6, 0.6, 0.6}}}, // mirrored
});

const json perspective = {{"eye", {1.5, 2.5, 6}}, {"target", {0, 0, 0}}, {"fov_y", 50}};

} // namespace

TEST(ReferenceInstanceTest, LitTexturedShadowedInstancesRenderAsSeparateObjects) {
    // Phong, a checker texture and the uv buffer, a shadowing point light over a ground plane: the
    // instances cast on the ground and on each other, and their boxes count for δ and near/far.
    json materials = {{"checker", {{"diffuse", {0.9, 0.8, 0.7}}, {"specular", {0.5, 0.5, 0.5}}, {"shininess", 20}, {"texture", "c"}}},
                      {"plain", {{"diffuse", {0.5, 0.6, 0.8}}}}};
    json textures = {
        {"c", {{"source", {{"checker", {{"size", {8, 8}}, {"cells", {4, 4}}, {"colors", {{1, 1, 1}, {0.2, 0.3, 0.1}}}}}}}, {"filter", "nearest"}}}};
    json meshes = {{"ground", {{"primitive", "plane"}, {"size", 8}}},
                   {"ring", {{"primitive", "torus"}, {"radius", 0.8}, {"tube", 0.3}, {"slices", 16}, {"stacks", 8}}},
                   {"box", {{"primitive", "cube"}, {"size", 0.8}}}};
    json objects = json::array({{{"mesh", "ground"}, {"material", "plain"}, {"transform", {{"translate", {0, -1.6, 0}}}}},
                                {{"mesh", "ring"}, {"material", "checker"}, {"instances", instanceForms}, {"name", "rings"}},
                                {{"mesh", "box"}, {"material", "plain"}, {"transform", {{"translate", {1.8, 0.4, 1.2}}}}, {"cast_shadows", false}}});
    json lights = json::array({{{"type", "ambient"}, {"color", {0.1, 0.1, 0.1}}},
                               {{"type", "point"}, {"position", {1, 5, 2}}, {"shadows", true}},
                               {{"type", "directional"}, {"direction", {-0.3, -1, -0.2}}, {"color", {0.4, 0.4, 0.4}}, {"shadows", true}}});
    json scene = sceneOf(64, 48, perspective, lights, materials, meshes, objects, {{"buffers", allBuffers}}, textures);
    expectSameRender(scene, 1);
    // Vertex-evaluated box mapping and the other lit modes, per instance.
    for (std::string mode : {"flat", "gouraud", "normals", "unlit"}) {
        SCOPED_TRACE(mode);
        json variant = scene;
        variant["objects"][1]["shading"] = mode;
        variant["objects"][1]["uv_mapping"] = {{"type", "box"}, {"evaluate", "vertex"}, {"scale", {2, 1}}};
        expectSameRender(variant, 1);
    }
}

TEST(ReferenceInstanceTest, AnalyticSphereInstancesRenderAsSeparateObjects) {
    json meshes = {{"ball", {{"primitive", "sphere"}, {"radius", 0.7}}}, {"ground", {{"primitive", "plane"}, {"size", 8}}}};
    json objects = json::array({{{"mesh", "ground"}, {"transform", {{"translate", {0, -1.6, 0}}}}},
                                {{"mesh", "ball"}, {"material", "m"}, {"instances", instanceForms}, {"cull", "back"}}});
    json lights = json::array({{{"type", "point"}, {"position", {-2, 5, 3}}, {"shadows", true}}});
    json scene = sceneOf(48, 40, perspective, lights, {{"m", {{"diffuse", {0.8, 0.4, 0.3}}}}}, meshes, objects, {{"buffers", allBuffers}});
    expectSameRender(scene, 1, Seen::TwoInstances, {.analyticSpheres = true});
}

TEST(ReferenceInstanceTest, MaskAndBlendInstancesRenderAsSeparateObjects) {
    // Blend instances whose box-centre depths run against their array order (so that sorting them,
    // farthest first, reorders them), over an opaque cube; mask instances cut by a texture's alpha.
    json textures = {{"holes",
                      {{"source", {{"texels", {{"width", 2}, {"height", 2}, {"rgba8", {255, 0, 0, 255, 0, 255, 0, 0, 0, 0, 255, 255, 255, 255, 0, 40}}}}}},
                       {"filter", "nearest"}}}};
    json materials = {{"glass", {{"diffuse", {0.3, 0.7, 1}}, {"alpha_mode", "blend"}, {"opacity", 0.45}}},
                      {"fence", {{"diffuse", {1, 1, 1}}, {"texture", "holes"}, {"alpha_mode", "mask"}}},
                      {"solid", {{"diffuse", {0.9, 0.9, 0.2}}}}};
    json meshes = {{"ball", {{"primitive", "sphere"}, {"radius", 0.8}, {"slices", 16}, {"stacks", 8}}},
                   {"pane", {{"primitive", "plane"}, {"size", 1.6}}},
                   {"box", {{"primitive", "cube"}}}};
    json glass = json::array({{{"translate", {-0.8, 0, 1.5}}}, {{"translate", {0.6, 0.3, -1.0}}, {"scale", {-1, 1, 1}}}, {{"translate", {0.1, -0.4, 0.3}}}});
    json fences = json::array({{{"translate", {-1, 1, 0.5}}, {"rotate", {{"axis", {1, 0, 0}}, {"angle", 80}}}},
                               {{"translate", {1, -1, 0.8}}, {"rotate", {{"quaternion", {0.6, 0.1, 0, 0.8}}}}}});
    json objects = json::array({{{"mesh", "box"}, {"material", "solid"}},
                                {{"mesh", "ball"}, {"material", "glass"}, {"instances", glass}},
                                {{"mesh", "pane"}, {"material", "fence"}, {"instances", fences}}});
    json scene = sceneOf(56, 48, perspective, json::array({{{"type", "point"}, {"position", {2, 3, 5}}}}), materials, meshes, objects,
                         {{"buffers", allBuffers}, {"background", {0.2, 0.1, 0.3, 0.0}}}, textures);
    expectSameRender(scene, 1, Seen::Layers);
    expectSameRender(scene, 2);
}

TEST(ReferenceInstanceTest, ToonInstancesApartOutlineAsSeparateObjects) {
    // Instances that do not come within the outline's width of each other: the same rings.
    json materials = {{"ink", {{"diffuse", {0.9, 0.5, 0.2}}, {"toon", {{"outline", {0, 0, 1}}, {"outline_width", 2}}}}}};
    json meshes = {{"ring", {{"primitive", "torus"}, {"radius", 0.5}, {"tube", 0.2}, {"slices", 16}, {"stacks", 8}}}};
    json apart = json::array({{{"translate", {-1.6, 0, 0}}}, {{"translate", {1.6, 0, 0}}, {"rotate", {{"axis", {1, 0, 0}}, {"angle", 70}}}}});
    json objects = json::array({{{"mesh", "ring"}, {"material", "ink"}, {"instances", apart}, {"shading", "toon"}}});
    json camera = {{"eye", {0, 0, 6}}, {"target", {0, 0, 0}}, {"fov_y", 45}};
    json scene =
        sceneOf(64, 32, camera, json::array({{{"type", "directional"}, {"direction", {0, 0, -1}}}}), materials, meshes, objects, {{"buffers", allBuffers}});
    expectSameRender(scene, 0);
}

namespace {

// Toon planes facing an orthographic camera 4 high and 40 pixels wide (10 pixels a unit, pixel (i, j)
// centred at x = −2 + (i + ½)/10, y = 2 − (j + ½)/10), every edge on a pixel boundary: C (objects[0]),
// a plane covering the whole view at depth 9; B, x, y ∈ [−1, 1] at depth 8 (pixels 10..29); A,
// x ∈ [0.4, 1.6], y ∈ [−0.6, 0.6] at depth 4 (columns 24..35, rows 14..25), straddling B's right
// edge over C. All of one toon material, outline width 3. B and A are the two instances of
// objects[1] (instanced) or objects[1] and objects[2].
json toonPlanes(bool instanced) {
    auto plane = [](double x, double y, double z) { return json{{"translate", {x, y, z}}, {"rotate", {{"axis", {1, 0, 0}}, {"angle", 90}}}}; };
    json C = {{"mesh", "big"}, {"material", "ink"}, {"transform", plane(0, 0, -4)}};
    json B = {{"mesh", "square"}, {"material", "ink"}, {"transform", plane(0, 0, -3)}};
    json A = {{"mesh", "square"}, {"material", "ink"}, {"transform", plane(1, 0, 1)}};
    json objects = json::array({C, B, A});
    if (instanced) {
        // One mesh for both instances: the small one as the square scaled by 0.6.
        json a = plane(1, 0, 1);
        a["scale"] = 0.6;
        objects = json::array({C, {{"mesh", "square"}, {"material", "ink"}, {"instances", {B["transform"], a}}}});
    } else {
        objects[2]["transform"]["scale"] = 0.6;
    }
    json camera = {{"type", "orthographic"}, {"eye", {0, 0, 5}}, {"target", {0, 0, 0}}, {"up", {0, 1, 0}}, {"height", 4}};
    json materials = {{"ink", {{"diffuse", {0.9, 0.5, 0.2}}, {"toon", {{"shadow", {0.2, 0.6, 0.2}}, {"outline", {1, 0, 1}}, {"outline_width", 3}}}}}};
    json meshes = {{"big", {{"primitive", "plane"}, {"size", 8}}}, {"square", {{"primitive", "plane"}, {"size", 2}}}};
    json scene = sceneOf(40, 40, camera, json::array(), materials, meshes, objects, {{"buffers", {"color", "object_id"}}});
    scene["shading"] = "toon";
    return scene;
}

bool inRect(int i, int j, int x0, int x1, int y0, int y1) {
    return i >= x0 && i < x1 && j >= y0 && j < y1;
}

} // namespace

TEST(ReferenceInstanceTest, AnEdgePixelOfOneInstancePaintsAnotherInstanceButNeverAnotherObject) {
    const reference::Result inst = reference::render(sceneFrom(toonPlanes(true))), sep = reference::render(sceneFrom(toonPlanes(false)));
    const int W = 40;
    size_t extra = 0;
    for (int j = 0; j < W; ++j)
        for (int i = 0; i < W; ++i) {
            const size_t p = size_t(j) * W + i;
            const bool onA = inRect(i, j, 24, 36, 14, 26), onB = !onA && inRect(i, j, 10, 30, 10, 30);
            // The geometry is where the comment says: A over B over C.
            ASSERT_EQ(inst.object[p], onA || onB ? 1 : 0) << i << "," << j;
            ASSERT_EQ(inst.instance[p], onA ? 1 : 0) << i << "," << j;
            ASSERT_EQ(sep.object[p], onA ? 2 : onB ? 1 : 0) << i << "," << j;
            ASSERT_EQ(inst.viewDepth[p], sep.viewDepth[p]);
            EXPECT_NEAR(inst.viewDepth[p], onA ? 4 : onB ? 8 : 9, 1e-9);
            // Every border pixel of A is an edge pixel (B at 8 and C at 9 lie beyond 1.1·4), so A
            // has its ring of 3 in both scenes; B's outer border sees C at 9 > 1.1·8, so B has its
            // own ring; C sees nothing beyond it and has no edge pixel: no ring.
            const bool ringA = onA && !inRect(i, j, 27, 33, 17, 23);
            const bool ringB = onB && !inRect(i, j, 13, 27, 13, 27);
            EXPECT_EQ(sep.outline[p], ringA || ringB) << i << "," << j;
            // Instances: A's edge pixels also paint B's pixels within Chebyshev distance < 3 of
            // them (B, not A: the same object), the 2 pixels round A's rectangle; C's pixels
            // beside A are never painted (another object).
            const bool nearA = inRect(i, j, 22, 38, 12, 28);
            const bool painted = ringA || ringB || (onB && nearA);
            EXPECT_EQ(inst.outline[p], painted) << i << "," << j;
            if (painted && !ringB && onB) ++extra;
            if (!onA && !onB) {
                EXPECT_FALSE(inst.outline[p] || sep.outline[p]) << "C painted at " << i << "," << j;
            }
            // The colours: the outline's magenta where painted, else the shadow band (no lights).
            const uint8_t* c = inst.image.at(i, j);
            if (painted)
                EXPECT_EQ(std::vector<int>(c, c + 3), (std::vector<int>{255, 0, 255})) << i << "," << j;
            else
                EXPECT_EQ(std::vector<int>(c, c + 3), (std::vector<int>{51, 153, 51})) << i << "," << j;
        }
    // B's pixels that only the instance rule paints: columns 22 and 23 of rows 13..26, and rows 13
    // and 26 of columns 24..26 (the rest of the 2-pixel ring round A on B is B's own ring already).
    EXPECT_EQ(extra, 34u);
    // Apart from the outline the two renders are the same image.
    for (size_t p = 0; p < size_t(W) * W; ++p)
        if (inst.outline[p] == sep.outline[p]) {
            for (int k = 0; k < 4; ++k) ASSERT_EQ(inst.linear[4 * p + size_t(k)], sep.linear[4 * p + size_t(k)]) << "pixel " << p;
        }
}

TEST(ReferenceInstanceTest, AMirroredInstanceIsCulledByItsOwnFacing) {
    // Instance 0 mirrors a sphere at x = +1.2 (scale −1 along x), instance 1 is the plain sphere at
    // x = −1.2: the image is mirror-symmetric about the centre column. Under cull back both show their
    // near hemispheres (the mirrored one's front faces are clockwise as wound); under cull front both
    // their far ones. Were the mirroring taken once per object, one of the two would turn inside out.
    for (std::string cull : {"back", "front"}) {
        SCOPED_TRACE(cull);
        json instances = json::array({{{"translate", {1.2, 0, 0}}, {"scale", {-1, 1, 1}}}, {{"translate", {-1.2, 0, 0}}}});
        json objects = json::array({{{"mesh", "ball"}, {"instances", instances}, {"cull", cull}, {"shading", "normals"}}});
        json camera = {{"eye", {0, 0, 5}}, {"target", {0, 0, 0}}, {"up", {0, 1, 0}}, {"fov_y", 40}};
        json scene = sceneOf(48, 24, camera, json::array(), json::object(), {{"ball", {{"primitive", "sphere"}, {"slices", 24}, {"stacks", 12}}}}, objects,
                             {{"buffers", allBuffers}});
        const reference::Result r = reference::render(sceneFrom(scene));
        const int W = 48, H = 24;
        // Near hemisphere at 5 − 1 = 4 along the sphere's own axis (cull back), far at 6 (cull front).
        const double expected = cull == "back" ? 4 : 6;
        size_t compared = 0;
        for (int j = 0; j < H; ++j)
            for (int i = 0; i < W / 2; ++i) {
                const size_t p = size_t(j) * W + i, q = size_t(j) * W + size_t(W - 1 - i);
                ASSERT_EQ(r.object[p] < 0, r.object[q] < 0) << i << "," << j;
                if (r.object[p] < 0) continue;
                EXPECT_EQ(r.instance[p], 1) << i << "," << j; // the left is instance 1 (x = −1.2)
                EXPECT_EQ(r.instance[q], 0) << i << "," << j;
                EXPECT_NEAR(r.viewDepth[p], r.viewDepth[q], 1e-9 * r.viewDepth[p]) << i << "," << j;
                EXPECT_NEAR(r.normal[3 * p], -r.normal[3 * q], 1e-9) << i << "," << j;
                EXPECT_NEAR(r.normal[3 * p + 1], r.normal[3 * q + 1], 1e-9) << i << "," << j;
                EXPECT_NEAR(r.normal[3 * p + 2], r.normal[3 * q + 2], 1e-9) << i << "," << j;
                ++compared;
            }
        ASSERT_GT(compared, 100u);
        // The pixels nearest the spheres' centres: x = ±1.2 at depth 5 is NDC ±1.2/(5·2·tan 20°) ≈ ±0.33,
        // columns 16 and 31.
        EXPECT_NEAR(r.viewDepth[size_t(H / 2) * W + 16], expected, 0.1);
        EXPECT_NEAR(r.viewDepth[size_t(H / 2) * W + 31], expected, 0.1);
        expectSameRender(scene, 0);
    }
}

namespace {

// Panes facing +z (4 × 4, centred at the origin, so their box centres lie at the origin whatever the
// rotation about y) of one normals-mode blend material at opacity 0.6, seen along −z by an orthographic
// camera 2 high over black: every pixel sees every pane, each layer's colour 0.5 + 0.5·N with
// N = (sin θ, 0, cos θ) for a pane turned by θ about +y.
json panes(const std::vector<std::vector<double>>& objects, const std::vector<std::vector<double>>& depths = {}) {
    json list = json::array();
    for (size_t k = 0; k < objects.size(); ++k) {
        json instances = json::array();
        for (size_t n = 0; n < objects[k].size(); ++n) {
            double z = depths.empty() ? 0 : depths[k][n];
            instances.push_back({{"translate", {0, 0, z}}, {"rotate", {{"axis", {0, 1, 0}}, {"angle", objects[k][n]}}}});
        }
        list.push_back({{"mesh", "pane"}, {"material", "glass"}, {"instances", instances}});
    }
    json camera = {{"type", "orthographic"}, {"eye", {0, 0, 5}}, {"target", {0, 0, 0}}, {"up", {0, 1, 0}}, {"height", 2}};
    json materials = {{"glass", {{"alpha_mode", "blend"}, {"opacity", 0.6}}}};
    json meshes = {{"pane", {{"positions", {-2, -2, 0, 2, -2, 0, 2, 2, 0, -2, 2, 0}}, {"indices", {0, 1, 2, 0, 2, 3}}}}};
    json scene = sceneOf(8, 8, camera, json::array(), materials, meshes, list, {{"background", {0, 0, 0, 1}}});
    scene["shading"] = "normals";
    return scene;
}

// The red level of layers turned by `angles` (degrees), drawn in that order at opacity 0.6 over black.
int redOf(const std::vector<double>& angles) {
    double P = 0;
    for (double a : angles) P = 0.6 * (0.5 + 0.5 * std::sin(a * M_PI / 180)) + 0.4 * P;
    return int(std::floor(255 * P + 0.5));
}

// Every pixel's red level; the same at every pixel.
int redEverywhere(const reference::Result& r) {
    const int red = r.image.at(0, 0)[0];
    for (int j = 0; j < r.image.height; ++j)
        for (int i = 0; i < r.image.width; ++i) EXPECT_EQ(r.image.at(i, j)[0], red) << i << "," << j;
    return red;
}

} // namespace

TEST(ReferenceInstanceTest, BlendInstancesAtEqualDepthDrawByObjectThenInstanceIndex) {
    // Two instances at one box-centre depth: instance 0 first, then instance 1.
    ASSERT_NE(redOf({30, -30}), redOf({-30, 30})); // the order shows
    EXPECT_EQ(redEverywhere(reference::render(sceneFrom(panes({{30, -30}})))), redOf({30, -30}));
    EXPECT_EQ(redEverywhere(reference::render(sceneFrom(panes({{-30, 30}})))), redOf({-30, 30}));
    // Two objects of two instances each, all at one depth: object 0's instances, then object 1's
    // (not instance 0 of each, then instance 1 of each).
    ASSERT_NE(redOf({30, -60, -30, 60}), redOf({30, -30, -60, 60}));
    EXPECT_EQ(redEverywhere(reference::render(sceneFrom(panes({{30, -60}, {-30, 60}})))), redOf({30, -60, -30, 60}));
    // Depth first: instance 0 nearer than instance 1 draws after it, farthest first.
    EXPECT_EQ(redEverywhere(reference::render(sceneFrom(panes({{30, -30}}, {{0.5, -0.5}})))), redOf({-30, 30}));
    EXPECT_EQ(redEverywhere(reference::render(sceneFrom(panes({{30, -30}}, {{-0.5, 0.5}})))), redOf({30, -30}));
    // As separate objects, ties by object index: the same images.
    expectSameRender(panes({{30, -30}}), 0, Seen::Layers);
    expectSameRender(panes({{30, -60}, {-30, 60}}), 1, Seen::Layers);
}

TEST(ReferenceInstanceTest, EveryInstanceCountsForAutoNearAndFar) {
    json objects = json::array({{{"mesh", "ball"}, {"instances", {{{"translate", {0, 0, 0}}}, {{"translate", {0, 0, -20}}}}}}});
    json camera = {{"eye", {0, 0, 5}}, {"target", {0, 0, 0}}, {"up", {0, 1, 0}}, {"fov_y", 40}};
    json meshes = {{"ball", {{"primitive", "sphere"}, {"slices", 12}, {"stacks", 6}}}};
    json two = sceneOf(16, 16, camera, json::array(), json::object(), meshes, objects);
    json one = two;
    one["objects"][0]["instances"].erase(1);
    const reference::Result r2 = reference::render(sceneFrom(two)), r1 = reference::render(sceneFrom(one));
    // far = z_max + 0.01·|z_max|: the far instance's back at depth 26 in the one, the near one's at 6.
    EXPECT_DOUBLE_EQ(r2.far, 26 * 1.01);
    EXPECT_DOUBLE_EQ(r1.far, 6 * 1.01);
    EXPECT_DOUBLE_EQ(r2.near, r1.near);
    // An invisible object's instances count for nothing.
    json hidden = two;
    hidden["objects"].push_back({{"mesh", "ball"}, {"visible", false}, {"instances", {{{"translate", {0, 0, -50}}}}}});
    EXPECT_DOUBLE_EQ(reference::render(sceneFrom(hidden)).far, r2.far);
}

TEST(ReferenceInstanceTest, EveryInstanceCountsForTheShadowOffsetsBox) {
    // A ground plane under a lid 0.01 above it that the camera above cannot see (its back faces it,
    // culled) but that casts (shadows take either facing). δ = 10⁻⁴·D: D ≈ 2.8 for the ground and the
    // lid, δ ≈ 3·10⁻⁴ < 0.01 and the lid shadows the ground; a second ground instance 1000 away makes
    // D ≈ 1000, δ ≈ 0.1 > 0.01: P + δ·N lies above the lid, and the ground under it is lit.
    auto scene = [](bool far) {
        json ground = json::array({{{"translate", {0, 0, 0}}}});
        if (far) ground.push_back({{"translate", {1000, 0, 0}}});
        json objects =
            json::array({{{"mesh", "ground"}, {"instances", ground}},
                         {{"mesh", "lid"}, {"cull", "back"}, {"transform", {{"translate", {0, 0.01, 0}}, {"rotate", {{"axis", {1, 0, 0}}, {"angle", 180}}}}}}});
        json camera = {{"type", "orthographic"}, {"eye", {0, 5, 0}}, {"target", {0, 0, 0}}, {"up", {0, 0, -1}}, {"height", 2.4}};
        json meshes = {{"ground", {{"primitive", "plane"}, {"size", 2}}}, {"lid", {{"primitive", "plane"}, {"size", 1}}}};
        return sceneOf(24, 24, camera, json::array({{{"type", "directional"}, {"direction", {0, -1, 0}}, {"shadows", true}}}), json::object(), meshes, objects);
    };
    const reference::Result withFar = reference::render(sceneFrom(scene(true))), alone = reference::render(sceneFrom(scene(false)));
    size_t under = 0;
    for (int j = 0; j < 24; ++j)
        for (int i = 0; i < 24; ++i) {
            const size_t p = size_t(j) * 24 + i;
            const double x = -1.2 + (i + 0.5) / 10, z = -1.2 + (j + 0.5) / 10;
            ASSERT_EQ(withFar.object[p], std::max(std::fabs(x), std::fabs(z)) < 1 ? 0 : -1) << i << "," << j; // the lid is culled
            if (std::max(std::fabs(x), std::fabs(z)) > 0.45) continue;
            ++under;
            EXPECT_EQ(alone.shadowed[p], 1u) << i << "," << j;
            EXPECT_EQ(withFar.shadowed[p], 0u) << i << "," << j;
        }
    EXPECT_EQ(under, 100u);
    // As separate objects, the same (the far instance out of view).
    expectSameRender(scene(true), 0, Seen::Anything);
}

TEST(ReferenceInstanceTest, CoplanarInstancesOverlapAsCoplanarObjectsDo) {
    // Two instances of a plane in one plane, overlapping: either may win the depth test there, a tie
    // of the Conformance rule, as for two objects.
    json instances = json::array({{{"translate", {-0.3, 0, 0}}}, {{"translate", {0.3, 0, 0}}, {"rotate", {{"axis", {0, 1, 0}}, {"angle", 10}}}}});
    json objects = json::array({{{"mesh", "ground"}, {"instances", instances}, {"material", "m"}}});
    json camera = {{"type", "orthographic"}, {"eye", {0, 5, 0}}, {"target", {0, 0, 0}}, {"up", {0, 0, -1}}, {"height", 2.4}};
    json scene = sceneOf(24, 24, camera, json::array({{{"type", "directional"}, {"direction", {0.3, -1, 0}}}}), {{"m", {{"diffuse", {0.7, 0.7, 0.7}}}}},
                         {{"ground", {{"primitive", "plane"}, {"size", 1.2}}}}, objects, {{"buffers", allBuffers}});
    const reference::Result r = reference::render(sceneFrom(scene));
    // Pixel columns 12 and 11 (x = ±0.05) lie in both planes, at their middle rows.
    EXPECT_TRUE(r.tie[size_t(12) * 24 + 12]);
    EXPECT_TRUE(r.tie[size_t(12) * 24 + 11]);
    EXPECT_FALSE(r.tie[size_t(12) * 24 + 2]); // x = −0.95: the first instance alone
    expectSameRender(scene, 0);
}

TEST(ReferenceInstanceTest, InstancesPlacedAlikeAreOneSurfaceDrawnTwice) {
    // The second of two instances with one transform loses every depth test (LESS) to the first, with
    // the same values: no coplanar tie, and the image of the object drawn once.
    json objects = json::array({{{"mesh", "ball"}, {"material", "m"}, {"instances", {instanceForms[2], instanceForms[2]}}}});
    json scene = sceneOf(24, 24, perspective, json::array({{{"type", "point"}, {"position", {2, 3, 5}}}}), {{"m", {{"diffuse", {0.7, 0.5, 0.2}}}}},
                         {{"ball", {{"primitive", "sphere"}, {"slices", 16}, {"stacks", 8}}}}, objects, {{"buffers", allBuffers}});
    json once = scene;
    once["objects"][0]["instances"].erase(1);
    const reference::Result twice = reference::render(sceneFrom(scene)), one = reference::render(sceneFrom(once));
    EXPECT_TRUE(twice.image.pixels == one.image.pixels);
    EXPECT_EQ(twice.tie, one.tie);
    EXPECT_EQ(twice.low, one.low);
    EXPECT_EQ(twice.high, one.high);
    EXPECT_EQ(twice.instance, one.instance); // the first instance, everywhere
    EXPECT_GT(std::count(twice.instance.begin(), twice.instance.end(), 0), 10);
}
