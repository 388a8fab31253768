// The parser: every default, and every kind of invalid value with its status and JSON Pointer.
#include "protocol/SceneParser.h"
#include "protocol/Readers.h"

#include <gtest/gtest.h>

#include <string>
#include <tuple>
#include <vector>

using namespace trompe;

namespace {

const std::string minimal = R"({"version": 1, "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball"}]})";

// A minimal scene with `patch` merged in at the top level (a JSON member list, no braces).
std::string with(const std::string& members) {
    return R"({"version": 1, "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball"}], )" + members + "}";
}

ParseResult parse(const std::string& text) {
    return parseScene(text);
}

// Expects a failure whose first problem (in document order) is at `pointer`.
void expectProblem(const std::string& text, int status, const std::string& pointer) {
    ParseResult r = parse(text);
    ASSERT_EQ(r.status(), status) << text;
    ASSERT_FALSE(r.problems.empty());
    EXPECT_EQ(r.problems.front().pointer, pointer) << r.problems.front().detail;
}

} // namespace

TEST(SceneParserTest, MinimalSceneTakesEveryDefault) {
    ParseResult r = parse(minimal);
    ASSERT_TRUE(r.ok()) << (r.problems.empty() ? "" : r.problems[0].detail);
    const Scene& s = *r.value;
    EXPECT_EQ(s.output.width, 512);
    EXPECT_EQ(s.output.height, 512);
    EXPECT_EQ(s.output.samples, 1);
    EXPECT_EQ(s.output.background, (Vec4{0, 0, 0, 1}));
    EXPECT_EQ(s.output.channels, 4);
    EXPECT_EQ(s.output.colorSpace, ColorSpace::Linear);
    EXPECT_EQ(s.output.pngCompression, PngCompression::Fast);
    EXPECT_EQ(s.camera.type, CameraType::Perspective);
    EXPECT_EQ(s.camera.eye, (Vec3{0, 0, 5}));
    EXPECT_EQ(s.camera.target, (Vec3{0, 0, 0}));
    EXPECT_EQ(s.camera.up, (Vec3{0, 1, 0}));
    EXPECT_EQ(s.camera.fovY, 45);
    EXPECT_FALSE(s.camera.near.has_value());
    EXPECT_FALSE(s.camera.far.has_value());
    EXPECT_EQ(s.shading, ShadingMode::Phong);
    EXPECT_EQ(s.specularModel, SpecularModel::Phong);
    EXPECT_TRUE(s.separateSpecular);
    ASSERT_EQ(s.lights.size(), 2u);
    EXPECT_EQ(s.lights[0].type, LightType::Ambient);
    EXPECT_EQ(s.lights[0].color, (Vec3{0.1, 0.1, 0.1}));
    EXPECT_EQ(s.lights[1].type, LightType::Point);
    EXPECT_EQ(s.lights[1].position, (Vec3{3, 3, 5}));
    EXPECT_EQ(s.lights[1].color, (Vec3{1, 1, 1}));
    EXPECT_EQ(s.lights[1].attenuation, (Vec3{1, 0, 0}));
    const Primitive& p = std::get<Primitive>(s.meshes.at("ball").source);
    EXPECT_EQ(p.radius, 1);
    EXPECT_EQ(p.slices, 64);
    EXPECT_EQ(p.stacks, 32);
    const Object& o = s.objects[0];
    EXPECT_EQ(o.cull, Cull::None);
    EXPECT_TRUE(o.visible);
    EXPECT_FALSE(o.shading.has_value());
    EXPECT_EQ(o.transform, (Mat4{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}));
    const Material& m = s.materialOf(o);
    EXPECT_EQ(m.diffuse, (Vec3{0.8, 0.8, 0.8}));
    EXPECT_FALSE(m.ambient.has_value()) << "omitted: resolveMaterial makes it the diffuse (ResolveTest)";
    EXPECT_EQ(m.specular, (Vec3{0, 0, 0}));
    EXPECT_EQ(m.shininess, 32);
    EXPECT_EQ(m.emission, (Vec3{0, 0, 0}));
    EXPECT_EQ(m.combine, Combine::Modulate);
    EXPECT_EQ(m.vertexColors, VertexColors::Multiply);
    EXPECT_EQ(m.toon.threshold, 0.5);
    EXPECT_EQ(m.toon.outlineWidth, 2);
}

TEST(SceneParserTest, PrimitiveDefaults) {
    ParseResult r = parse(R"({"version": 1, "meshes": {"c": {"primitive": "cylinder"}, "k": {"primitive": "cone"}, "b": {"primitive": "cube"},
        "p": {"primitive": "plane"}, "t": {"primitive": "torus"}}, "objects": [{"mesh": "c"}]})");
    ASSERT_TRUE(r.ok());
    auto prim = [&](const char* name) { return std::get<Primitive>(r.value->meshes.at(name).source); };
    EXPECT_EQ(prim("c").radius, 1);
    EXPECT_EQ(prim("c").height, 2);
    EXPECT_EQ(prim("c").slices, 64);
    EXPECT_TRUE(prim("c").caps);
    EXPECT_EQ(prim("k").height, 2);
    EXPECT_EQ(prim("b").size, 2);
    EXPECT_EQ(prim("p").size, 2);
    EXPECT_EQ(prim("p").subdivisions, 1);
    EXPECT_EQ(prim("t").radius, 1);
    EXPECT_EQ(prim("t").tube, 0.25);
    EXPECT_EQ(prim("t").slices, 64);
    EXPECT_EQ(prim("t").stacks, 32);
}

TEST(SceneParserTest, EmptyLightsMeansNoLight) {
    ParseResult r = parse(with(R"("lights": [])"));
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r.value->lights.empty());
}

TEST(SceneParserTest, IntegersMayBeWrittenWithAZeroFraction) {
    ParseResult r = parse(with(R"("output": {"width": 512.0, "height": 64})"));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value->output.width, 512);
    expectProblem(with(R"("output": {"width": 512.5})"), 422, "/output/width");
}

TEST(SceneParserTest, NotJsonIs400WithOffset) {
    ParseResult r = parse(R"({"version": 1, "meshes": )");
    EXPECT_EQ(r.status(), 400);
    ASSERT_TRUE(r.byteOffset.has_value());
    EXPECT_GE(*r.byteOffset, 20u);
    EXPECT_EQ(parse(R"({"version": NaN})").status(), 400);
    EXPECT_EQ(parse(R"({"version": Infinity})").status(), 400);
    EXPECT_EQ(parse(R"({"version": 1e999})").status(), 400);
    EXPECT_EQ(parse("{\"version\": \"\xff\xfe\"}").status(), 400) << "bad UTF-8";
    EXPECT_EQ(parse("").status(), 400);
    EXPECT_NE(parse("").problems.at(0).detail.find("the body is empty"), std::string::npos) << "curl -X POST without -d";
    EXPECT_NE(parse(" \r\n").problems.at(0).detail.find("only whitespace"), std::string::npos);
}

TEST(SceneParserTest, DuplicateKeysAre400AtTheDuplicate) {
    std::string text = R"({"version": 1, "version": 1, "meshes": {}, "objects": []})";
    ParseResult r = parse(text);
    EXPECT_EQ(r.status(), 400);
    ASSERT_TRUE(r.byteOffset.has_value());
    EXPECT_GE(*r.byteOffset, text.find("\"version\": 1,", 5));
    EXPECT_NE(r.problems[0].detail.find("duplicate key"), std::string::npos);
    EXPECT_EQ(parse(R"({"version": 1, "meshes": {"a": {"primitive": "sphere", "radius": 1, "radius": 2}}, "objects": []})").status(), 400);
}

TEST(SceneParserTest, DeepNestingIs400NotACrash) {
    std::string text(100000, '[');
    EXPECT_EQ(parse(text).status(), 400);
}

TEST(SceneParserTest, UnknownKeysPointAtTheKey) {
    expectProblem(with(R"("colour": 1)"), 422, "/colour");
    expectProblem(with(R"("output": {"widht": 5})"), 422, "/output/widht");
    expectProblem(R"({"version": 1, "meshes": {"ball": {"primitive": "sphere", "slices": 8, "height": 3}}, "objects": [{"mesh": "ball"}]})", 422,
                  "/meshes/ball/height");
    expectProblem(with(R"("views": [])"), 422, "/views");
}

TEST(SceneParserTest, ReservedNamesSayWhyNotJustUnknown) {
    auto detail = [](const std::string& text, const std::string& pointer) {
        ParseResult r = parseScene(text);
        EXPECT_EQ(r.status(), 422);
        for (const auto& p : r.problems)
            if (p.pointer == pointer) return p.detail;
        ADD_FAILURE() << "no problem at " << pointer;
        return std::string();
    };
    EXPECT_NE(detail(with(R"("materials": {"m": {"normal_scale": 2}})"), "/materials/m/normal_scale").find("reserved for a later version"), std::string::npos);
    EXPECT_NE(detail(with(R"("lights": [{"type": "ambient", "shadows": true}])"), "/lights/0/shadows").find("ambient light has no position"),
              std::string::npos);
    EXPECT_NE(detail(with(R"("environment": {"texture": "t"})"), "/environment").find("reserved for a later version"), std::string::npos);
    // Elsewhere the same names are plain unknown keys, with the choices.
    EXPECT_NE(detail(with(R"("output": {"views": 1})"), "/output/views").find("expected one of"), std::string::npos);
    // $schema and extras are allowed at any level.
    EXPECT_TRUE(parse(with(R"("$schema": "x", "extras": {"any": [1]}, "output": {"extras": 5})")).ok());
}

// Format 1.2 is in the contract but not in this build: each of its fields is a 422 at the field that
// says so, never a scene rendered as if the field were not there.
TEST(SceneParserTest, FormatOneTwoIsRefusedAtEachFieldUntilItLands) {
    auto detailAt = [](const std::string& text, const std::string& pointer) {
        ParseResult r = parseScene(text);
        EXPECT_EQ(r.status(), 422) << text;
        for (const auto& p : r.problems)
            if (p.pointer == pointer) return p.detail;
        ADD_FAILURE() << "no problem at " << pointer << " for " << text;
        return std::string();
    };
    const std::string scene = R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b"}], )";
    const std::pair<std::string, std::string> fields[] = {
        {R"("materials": {"m": {"normal_texture": "t"}})", "/materials/m/normal_texture"},
        {R"("materials": {"m": {"normal_scale": 2}})", "/materials/m/normal_scale"},
        {R"("materials": {"m": {"environment": {"texture": "t"}}})", "/materials/m/environment"},
        {R"("environment": {"texture": "t", "background": true})", "/environment"},
        {R"("textures": {"t": {"source": {"cube": {}}}})", "/textures/t/source/cube"},
    };
    for (const auto& [members, pointer] : fields)
        EXPECT_NE(detailAt(scene + members + "}", pointer).find("later version of the format (1.2)"), std::string::npos) << pointer;
}

// Format 1.2's instances: every transform form, streamed (InstanceStream) to the very matrices an
// object's `transform` gives; every refusal where it stands, found by the readers once the
// stream gives up (JsonReader.h).
TEST(SceneParserTest, InstancesOfFormatOneTwo) {
    const std::vector<std::string> forms = {R"({"translate": [1, -2.5, 1e-3]})",
                                            R"({"translate": [-0.0, 0, 3], "scale": 2})",
                                            R"({"rotate": {"axis": [1, 1, 0], "angle": 33}, "scale": [1, -1, 2]})",
                                            R"({"rotate": {"quaternion": [0, 0.3826834, 0, 0.9238795]}, "translate": [4, 5, 6]})",
                                            R"({"matrix": [2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 7, 8, 9, 1]})",
                                            R"({})"};
    std::string instances, objects;
    for (size_t i = 0; i < forms.size(); ++i) {
        instances += (i ? ", " : "") + forms[i];
        objects += R"(, {"mesh": "ball", "transform": )" + forms[i] + "}";
    }
    ParseResult r = parse(R"({"version": 1.2, "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball", "instances": [)" + instances + "]}" +
                          objects + "]}");
    ASSERT_TRUE(r.ok()) << r.problems.at(0).pointer << " " << r.problems.at(0).detail;
    const Object& o = r.value->objects[0];
    ASSERT_EQ(o.instances.size(), forms.size());
    EXPECT_EQ(o.instanceCount(), forms.size());
    for (size_t i = 0; i < forms.size(); ++i) {
        EXPECT_EQ(o.instances[i], r.value->objects[i + 1].transform) << forms[i];
        EXPECT_EQ(&o.transformOf(i), &o.instances[i]);
    }
    EXPECT_EQ(r.value->objects[1].instanceCount(), 1u);
    EXPECT_EQ(&r.value->objects[1].transformOf(0), &r.value->objects[1].transform);
    // The same document inside a compare request is read as a DOM (no stream): the same matrices.
    ParseResult unstreamed = parsing::parseSceneDocument(std::get<parsing::json>(parsing::parseJson(
        R"({"version": 1.2, "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball", "instances": [)" + instances + "]}]}")));
    ASSERT_TRUE(unstreamed.ok());
    EXPECT_EQ(unstreamed.value->objects[0].instances, o.instances);

    const std::string head = R"({"version": 1.2, "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball"}, {"mesh": "ball", )";
    for (const auto& [members, status, pointer] : std::vector<std::tuple<std::string, int, std::string>>{
             {R"("instances": [{"translate": [1, 2, 3]}], "transform": {"translate": [1, 2, 3]})", 422, "/objects/1/transform"},
             {R"("instances": [])", 422, "/objects/1/instances"},
             {R"("instances": {"translate": [1, 2, 3]})", 422, "/objects/1/instances"},
             {R"("instances": [{"translate": [1, 2, 3]}, 4])", 422, "/objects/1/instances/1"},
             {R"("instances": [{"translate": [1, 2, 3]}, [1, 2, 3]])", 422, "/objects/1/instances/1"},
             {R"("instances": [{"translate": [1, 2]}])", 422, "/objects/1/instances/0/translate"},
             {R"("instances": [{"translate": [1, 2, 3]}, {"translate": [1, 2, "3"]}])", 422, "/objects/1/instances/1/translate/2"},
             {R"("instances": [{"scale": 0}])", 422, "/objects/1/instances/0/scale"},
             {R"("instances": [{"rotate": {"axis": [0, 0, 0], "angle": 1}}])", 422, "/objects/1/instances/0/rotate/axis"},
             {R"("instances": [{"matrix": [1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}])", 422, "/objects/1/instances/0/matrix"},
             {R"("instances": [{"matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "translate": [1, 2, 3]}])", 422,
              "/objects/1/instances/0/translate"},
             {R"("instances": [{"translate": [1, 2, 3], "spin": 2}])", 422, "/objects/1/instances/0/spin"},
             {R"("instances": [{"translate": [1, 2, 3], "translate": [1, 2, 3]}])", 400, ""},
         })
        expectProblem(head + members + "}]}", status, pointer);
    // One more than an object may have: refused at the array, with the count.
    std::string many = head + R"("instances": [)";
    for (size_t i = 0; i <= Limits::maxInstances; ++i) many += i ? ",{}" : "{}";
    ParseResult tooMany = parse(many + "]}]}");
    ASSERT_EQ(tooMany.status(), 422);
    EXPECT_EQ(tooMany.problems.at(0).pointer, "/objects/1/instances");
    EXPECT_NE(tooMany.problems.at(0).detail.find("1048577 instances"), std::string::npos) << tooMany.problems.at(0).detail;
    // An instanced object's triangles count once per instance (the triangle limit).
    std::string heavy =
        R"({"version": 1.2, "meshes": {"ball": {"primitive": "sphere", "slices": 4096, "stacks": 2048}}, "objects": [{"mesh": "ball", "instances": [{}, {}]}]})";
    EXPECT_EQ(parse(heavy).status(), 422);
    EXPECT_TRUE(
        parse(
            R"({"version": 1.2, "meshes": {"ball": {"primitive": "sphere", "slices": 4096, "stacks": 2048}}, "objects": [{"mesh": "ball"}, {"mesh": "ball"}]})")
            .ok());
}

// Format 1.2's transparency: the three keys, their defaults, the cutoff allowed (and ignored) beside
// another mode, and the refusals at the value.
TEST(SceneParserTest, AlphaModesOfFormatOneTwo) {
    ParseResult r = parse(with(R"("materials": {"a": {"alpha_mode": "blend", "opacity": 0.25}, "b": {"alpha_mode": "mask", "alpha_cutoff": 0},
                                                 "c": {}, "d": {"alpha_cutoff": 0.3}})"));
    ASSERT_TRUE(r.ok());
    const auto& m = r.value->materials;
    EXPECT_EQ(m.at("a").alphaMode, AlphaMode::Blend);
    EXPECT_EQ(m.at("a").opacity, 0.25);
    EXPECT_EQ(m.at("b").alphaMode, AlphaMode::Mask);
    EXPECT_EQ(m.at("b").alphaCutoff, 0);
    EXPECT_EQ(m.at("c").alphaMode, AlphaMode::Opaque);
    EXPECT_EQ(m.at("c").opacity, 1);
    EXPECT_EQ(m.at("c").alphaCutoff, 0.5);
    EXPECT_EQ(m.at("d").alphaMode, AlphaMode::Opaque) << "alpha_cutoff without mask is allowed, and ignored (glTF's rule)";
    for (const auto& [bad, pointer] : std::vector<std::pair<std::string, std::string>>{{R"({"alpha_mode": "translucent"})", "/materials/m/alpha_mode"},
                                                                                       {R"({"alpha_mode": 1})", "/materials/m/alpha_mode"},
                                                                                       {R"({"opacity": 1.5})", "/materials/m/opacity"},
                                                                                       {R"({"opacity": -0.1})", "/materials/m/opacity"},
                                                                                       {R"({"alpha_cutoff": 2})", "/materials/m/alpha_cutoff"},
                                                                                       {R"({"opacity": "half"})", "/materials/m/opacity"}}) {
        ParseResult refused = parseScene(with(R"("materials": {"m": )" + bad + "}"));
        ASSERT_EQ(refused.status(), 422) << bad;
        EXPECT_EQ(refused.problems.at(0).pointer, pointer) << bad;
    }
}

// Format 1.2's 16-bit colour and uv buffer: the values, their defaults, and the refusals at the value.
TEST(SceneParserTest, BitDepthAndTheUvBufferOfFormatOneTwo) {
    ParseResult r = parse(with(R"("output": {"bit_depth": 16, "buffers": ["uv", "color"]})"));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value->output.bitDepth, 16);
    EXPECT_EQ(r.value->output.buffers, (std::vector<Buffer>{Buffer::Uv, Buffer::Color}));
    EXPECT_EQ(parse(with(R"("output": {"bit_depth": 8.0})")).value->output.bitDepth, 8);
    EXPECT_EQ(parse(with(R"("output": {})")).value->output.bitDepth, 8);
    for (const char* bad : {R"({"bit_depth": 12})", R"({"bit_depth": 32})", R"({"bit_depth": "16"})", R"({"bit_depth": 16.5})", R"({"bit_depth": true})"}) {
        ParseResult refused = parseScene(with(std::string(R"("output": )") + bad));
        ASSERT_EQ(refused.status(), 422) << bad;
        EXPECT_EQ(refused.problems.at(0).pointer, "/output/bit_depth") << bad;
    }
    ParseResult twice = parseScene(with(R"("output": {"buffers": ["uv", "uv"]})"));
    ASSERT_EQ(twice.status(), 422);
    EXPECT_EQ(twice.problems.at(0).pointer, "/output/buffers/1");
}

// Format 1.2's shadows: the light's flag and the object's two, their defaults, and the one refusal.
TEST(SceneParserTest, ShadowsOfFormatOneTwo) {
    ParseResult r = parse(R"({"version": 1.2, "meshes": {"b": {"primitive": "cube"}},
        "lights": [{"type": "point", "position": [1, 2, 3], "shadows": true}, {"type": "directional", "direction": [0, -1, 0]},
                   {"type": "spot", "position": [0, 3, 0], "direction": [0, -1, 0], "cutoff": 30, "shadows": false}],
        "objects": [{"mesh": "b", "cast_shadows": false}, {"mesh": "b", "receive_shadows": false}, {"mesh": "b"}]})");
    ASSERT_TRUE(r.ok());
    const Scene& s = *r.value;
    EXPECT_TRUE(s.lights[0].shadows);
    EXPECT_FALSE(s.lights[1].shadows);
    EXPECT_FALSE(s.lights[2].shadows);
    EXPECT_FALSE(s.objects[0].castShadows);
    EXPECT_TRUE(s.objects[0].receiveShadows);
    EXPECT_TRUE(s.objects[1].castShadows);
    EXPECT_FALSE(s.objects[1].receiveShadows);
    EXPECT_TRUE(s.objects[2].castShadows && s.objects[2].receiveShadows);
    // Not booleans: 422 at the value.
    for (const char* bad : {R"("lights": [{"type": "point", "position": [1, 2, 3], "shadows": 1}])"})
        EXPECT_EQ(parseScene(with(bad)).problems.at(0).pointer, "/lights/0/shadows");
    ParseResult notBool = parseScene(R"({"version": 1.2, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "receive_shadows": "no"}]})");
    ASSERT_FALSE(notBool.problems.empty());
    EXPECT_EQ(notBool.problems[0].pointer, "/objects/0/receive_shadows");
}

TEST(SceneParserTest, ViewsAndBuffersOfFormatOneOne) {
    ParseResult r = parse(
        R"({"version": 1.1, "meshes": {"ball": {"primitive": "sphere"}}, "objects": [{"mesh": "ball"}], "output": {"buffers": ["depth", "color", "object_id"]},
        "views": [{"name": "front", "camera": {"eye": [0, 0, 4]}}, {"name": "top", "camera": {"type": "orthographic", "eye": [0, 5, 0], "up": [0, 0, -1], "height": 3}}]})");
    ASSERT_TRUE(r.ok());
    const Scene& s = *r.value;
    ASSERT_EQ(s.views.size(), 2u);
    EXPECT_EQ(s.views[0].name, "front");
    EXPECT_EQ(s.views[0].camera.eye, (Vec3{0, 0, 4}));
    EXPECT_EQ(s.views[0].camera.fovY, 45);
    EXPECT_EQ(s.views[1].camera.type, CameraType::Orthographic);
    EXPECT_EQ(s.views[1].camera.height, 3);
    EXPECT_EQ(s.output.buffers, (std::vector<Buffer>{Buffer::Depth, Buffer::Color, Buffer::ObjectId}));
    EXPECT_TRUE(s.severalImages());
    EXPECT_EQ(s.renderedViews().size(), 2u);

    // No views: one view named "default" with the scene's camera, and one colour image.
    const Scene plain = *parse(minimal).value;
    ASSERT_EQ(plain.renderedViews().size(), 1u);
    EXPECT_EQ(plain.renderedViews()[0].name, "default");
    EXPECT_FALSE(plain.severalImages());
    // One named view with colour alone is still one image; one view with depth is two.
    EXPECT_FALSE(parse(with(R"("views": [{"name": "a", "camera": {}}])")).value->severalImages());
    EXPECT_TRUE(parse(with(R"("output": {"buffers": ["depth"]})")).value->severalImages());
    EXPECT_FALSE(parse(with(R"("output": {"buffers": ["color"]})")).value->severalImages());

    // Every rule, at its pointer.
    expectProblem(with(R"("views": [{"name": "a", "camera": {}}], "camera": {})"), 422, "/camera");
    expectProblem(with(R"("views": [])"), 422, "/views");
    expectProblem(with(R"("views": {})"), 422, "/views");
    expectProblem(with(R"("views": [{"camera": {}}])"), 422, "/views/0");
    expectProblem(with(R"("views": [{"name": "a"}])"), 422, "/views/0");
    expectProblem(with(R"("views": [{"name": "a b", "camera": {}}])"), 422, "/views/0/name");
    expectProblem(with(R"("views": [{"name": "a", "camera": {}}, {"name": "a", "camera": {}}])"), 422, "/views/1/name");
    expectProblem(with(R"("views": [{"name": "a", "camera": {"eye": [0, 0, 0]}}])"), 422, "/views/0/camera/eye");
    expectProblem(with(R"("views": [{"name": "a", "camera": {"fov_y": 180}}])"), 422, "/views/0/camera/fov_y");
    expectProblem(with(R"("views": [{"name": "a", "camera": {"height": 2}}])"), 422, "/views/0/camera/height");
    expectProblem(with(R"("views": [{"name": "a", "camera": {}, "fov": 1}])"), 422, "/views/0/fov");
    std::string many = R"("views": [)";
    for (int i = 0; i < 65; ++i) many += std::string(i ? "," : "") + R"({"name": "v)" + std::to_string(i) + R"(", "camera": {}})";
    expectProblem(with(many + "]"), 422, "/views/64");
    expectProblem(with(R"("output": {"buffers": []})"), 422, "/output/buffers");
    expectProblem(with(R"("output": {"buffers": "depth"})"), 422, "/output/buffers");
    expectProblem(with(R"("output": {"buffers": ["depth", "depth"]})"), 422, "/output/buffers/1");
    expectProblem(with(R"("output": {"buffers": ["color", 3]})"), 422, "/output/buffers/1");
    expectProblem(R"({"version": 1.3, "meshes": {}, "objects": []})", 422, "/version");
    EXPECT_TRUE(parse(R"({"version": 1.2, "meshes": {}, "objects": []})").ok()) << "1.2 reads as 1 and 1.1 do";
    std::string crowd = R"({"version": 1, "output": {"buffers": ["object_id"]}, "meshes": {"b": {"primitive": "cube"}}, "objects": [)";
    for (int i = 0; i < 65535; ++i) crowd += std::string(i ? "," : "") + R"({"mesh": "b"})";
    expectProblem(crowd + "]}", 422, "/output/buffers");
}

TEST(SceneParserTest, WrongTypes) {
    expectProblem(with(R"("output": {"width": "512"})"), 422, "/output/width");
    expectProblem(with(R"("output": [])"), 422, "/output");
    expectProblem(with(R"("separate_specular": 1)"), 422, "/separate_specular");
    expectProblem(with(R"("materials": {"m": {"diffuse": [1, 0]}})"), 422, "/materials/m/diffuse");
    expectProblem(with(R"("materials": {"m": {"diffuse": [1, 0, "x"]}})"), 422, "/materials/m/diffuse/2");
    expectProblem(R"({"version": 1, "meshes": [], "objects": []})", 422, "/meshes");
    expectProblem(R"([])", 422, "");
}

TEST(SceneParserTest, MissingRequiredKeysPointAtTheParent) {
    expectProblem(R"({"meshes": {}, "objects": []})", 422, "");
    expectProblem(R"({"version": 1, "objects": []})", 422, "");
    expectProblem(with(R"("lights": [{"type": "point"}])"), 422, "/lights/0");
    expectProblem(with(R"("lights": [{"type": "spot", "position": [0,0,0], "direction": [0,0,-1]}])"), 422, "/lights/0");
    expectProblem(R"({"version": 1, "meshes": {"m": {"indices": [0,1,2]}}, "objects": []})", 422, "/meshes/m");
}

TEST(SceneParserTest, OutOfRangeNumbers) {
    expectProblem(R"({"version": 2, "meshes": {}, "objects": []})", 422, "/version");
    expectProblem(with(R"("output": {"width": 0})"), 422, "/output/width");
    expectProblem(with(R"("output": {"width": 8193})"), 422, "/output/width");
    expectProblem(with(R"("output": {"width": 8192, "height": 8192})"), 422, "/output/height");
    expectProblem(with(R"("output": {"samples": 2})"), 422, "/output/samples");
    expectProblem(with(R"("output": {"background": [0, 0, 0, 1.5]})"), 422, "/output/background/3");
    expectProblem(with(R"("camera": {"fov_y": 180})"), 422, "/camera/fov_y");
    expectProblem(with(R"("materials": {"m": {"shininess": 1001}})"), 422, "/materials/m/shininess");
    expectProblem(with(R"("materials": {"m": {"diffuse": [0, 0, -0.1]}})"), 422, "/materials/m/diffuse/2");
    expectProblem(with(R"("lights": [{"type": "spot", "position": [0,0,0], "direction": [0,0,-1], "cutoff": 91}])"), 422, "/lights/0/cutoff");
    expectProblem(with(R"("lights": [{"type": "point", "position": [0,0,0], "attenuation": [0, 0, 0]}])"), 422, "/lights/0/attenuation");
    expectProblem(R"({"version": 1, "meshes": {"ball": {"primitive": "sphere", "slices": 2}}, "objects": []})", 422, "/meshes/ball/slices");
    expectProblem(R"({"version": 1, "meshes": {"ball": {"primitive": "sphere", "radius": 0}}, "objects": []})", 422, "/meshes/ball/radius");
}

TEST(SceneParserTest, BadEnums) {
    expectProblem(with(R"("shading": "smooth")"), 422, "/shading");
    expectProblem(with(R"("output": {"color_space": "rgb"})"), 422, "/output/color_space");
    expectProblem(with(R"("camera": {"type": "fisheye"})"), 422, "/camera/type");
    expectProblem(with(R"("lights": [{"type": "area"}])"), 422, "/lights/0/type");
    expectProblem(R"({"version": 1, "meshes": {"b": {"primitive": "teapot"}}, "objects": []})", 422, "/meshes/b/primitive");
}

TEST(SceneParserTest, CameraConsistency) {
    expectProblem(with(R"("camera": {"type": "orthographic", "fov_y": 30})"), 422, "/camera/fov_y");
    expectProblem(with(R"("camera": {"height": 3})"), 422, "/camera/height");
    expectProblem(with(R"("camera": {"eye": [1, 2, 3], "target": [1, 2, 3]})"), 422, "/camera/target");
    expectProblem(with(R"("camera": {"eye": [0, 5, 0], "up": [0, 1, 0]})"), 422, "/camera/up");
    expectProblem(with(R"("camera": {"near": 0})"), 422, "/camera/near");
    expectProblem(with(R"("camera": {"near": 5, "far": 2})"), 422, "/camera/far");
    expectProblem(with(R"("camera": {"near": "far"})"), 422, "/camera/near");
    ParseResult r = parse(with(R"("camera": {"type": "orthographic", "height": 4, "near": -1, "far": 10})"));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value->camera.height, 4);
    EXPECT_EQ(*r.value->camera.near, -1);
}

TEST(SceneParserTest, LightsAreNormalisedAndCounted) {
    ParseResult r = parse(with(R"("lights": [{"type": "directional", "direction": [0, 0, -2]}])"));
    ASSERT_TRUE(r.ok());
    EXPECT_EQ(r.value->lights[0].direction, (Vec3{0, 0, -1}));
    expectProblem(with(R"("lights": [{"type": "directional", "direction": [0, 0, 0]}])"), 422, "/lights/0/direction");
    std::string many = "[";
    for (int i = 0; i < 17; ++i) many += std::string(i ? "," : "") + R"({"type": "ambient"})";
    expectProblem(with(R"("lights": )" + many + "]"), 422, "/lights/16");
    expectProblem(with(R"("lights": [{"type": "ambient", "position": [0, 0, 0]}])"), 422, "/lights/0/position");
}

TEST(SceneParserTest, InlineMeshes) {
    std::string tri = R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,0]}}, "objects": [{"mesh": "t"}]})";
    ASSERT_TRUE(parse(tri).ok());
    expectProblem(R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1]}}, "objects": []})", 422, "/meshes/t/positions");
    expectProblem(R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,0], "indices": [0, 1, 3]}}, "objects": []})", 422, "/meshes/t/indices/2");
    expectProblem(R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,0], "indices": [0, 1, 1.5]}}, "objects": []})", 422,
                  "/meshes/t/indices/2");
    expectProblem(R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,0], "normals": [0,0,1, 0,0,0, 0,0,1]}}, "objects": []})", 422,
                  "/meshes/t/normals/3");
    expectProblem(R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,0], "uvs": [0,0, 1,0]}}, "objects": []})", 422, "/meshes/t/uvs");
    expectProblem(R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,0, 1,1,0]}}, "objects": []})", 422, "/meshes/t/positions");
    expectProblem(R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,1e39]}}, "objects": []})", 422, "/meshes/t/positions/8");
    ParseResult r = parse(R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,0], "normals": [0,0,2, 0,0,1, 0,0,1],
        "colors": [1,0,0, 0,1,0, 0,0,1]}}, "objects": [{"mesh": "t"}]})");
    ASSERT_TRUE(r.ok());
    const InlineMesh& m = std::get<InlineMesh>(r.value->meshes.at("t").source);
    EXPECT_EQ(m.normals[2], 1.0f) << "normals are normalised";
    ASSERT_EQ(m.colors.size(), 12u) << "RGB colours get alpha 1";
    EXPECT_EQ(m.colors[3], 1.0f);
    // Colours are in [0, 1], each out-of-range one at its own index.
    const std::string coloured = R"({"version": 1, "meshes": {"t": {"positions": [0,0,0, 1,0,0, 0,1,0], "colors": )";
    expectProblem(coloured + R"([1,0,0, 0,1.0001,0, 0,0,1]}}, "objects": []})", 422, "/meshes/t/colors/4");
    expectProblem(coloured + R"([1,0,0, 0,1,0, 0,0,-0.5]}}, "objects": []})", 422, "/meshes/t/colors/8");
    expectProblem(coloured + R"([1,0,0,1, 0,1,0,1, 0,0,1,2]}}, "objects": []})", 422, "/meshes/t/colors/11");
    EXPECT_TRUE(parse(coloured + R"([1,0,0,0, 0,1,0,1, 0,0,1,0.5]}}, "objects": []})").ok()) << "RGBA";
}

TEST(SceneParserTest, CrossReferences) {
    expectProblem(R"({"version": 1, "meshes": {}, "objects": [{"mesh": "nope"}]})", 422, "/objects/0/mesh");
    expectProblem(with(R"("materials": {}, "x": 1)"), 422, "/x");
    expectProblem(R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "material": "gold"}]})", 422, "/objects/0/material");
}

TEST(SceneParserTest, Transforms) {
    ParseResult r = parse(R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [
        {"mesh": "b", "transform": {"translate": [1, 2, 3], "rotate": {"axis": [0, 0, 1], "angle": 90}, "scale": 2}}]})");
    ASSERT_TRUE(r.ok());
    const Mat4& m = r.value->objects[0].transform;
    // T·R·S applied to x̂: scale 2, rotate +90° about z (to +y), translate.
    EXPECT_NEAR(m[0] * 1 + m[12], 1, 1e-12);
    EXPECT_NEAR(m[1] * 1 + m[13], 4, 1e-12);
    EXPECT_NEAR(m[2] * 1 + m[14], 3, 1e-12);
    auto object = [](const std::string& transform) {
        return R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "transform": )" + transform + "}]}";
    };
    ParseResult q = parse(object(R"({"rotate": {"quaternion": [0, 0, 0.7071067811865476, 0.7071067811865476]}})"));
    ASSERT_TRUE(q.ok());
    EXPECT_NEAR(q.value->objects[0].transform[1], 1, 1e-12) << "quaternion: x̂ → ŷ";
    expectProblem(object(R"({"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1], "scale": 2})"), 422, "/objects/0/transform/scale");
    expectProblem(object(R"({"matrix": [1,0,0,1, 0,1,0,0, 0,0,1,0, 0,0,0,1]})"), 422, "/objects/0/transform/matrix");
    expectProblem(object(R"({"matrix": [1,0,0,0, 0,0,0,0, 0,0,1,0, 0,0,0,1]})"), 422, "/objects/0/transform/matrix");
    expectProblem(object(R"({"scale": [1, 0, 1]})"), 422, "/objects/0/transform/scale");
    expectProblem(object(R"({"rotate": {"axis": [0, 0, 0], "angle": 10}})"), 422, "/objects/0/transform/rotate/axis");
    expectProblem(object(R"({"rotate": {"quaternion": [0, 0, 0, 0]}})"), 422, "/objects/0/transform/rotate/quaternion");
}

TEST(SceneParserTest, FormerlyUnsupportedFeaturesParse) {
    EXPECT_TRUE(parse(with(R"("shading": "toon")")).ok());
    EXPECT_TRUE(parse(R"({"version": 1, "meshes": {"h": {"primitive": "house", "crease_angle": 30}}, "objects": [{"mesh": "h"}]})").ok());
    EXPECT_TRUE(parse(R"({"version": 1, "meshes": {"f": {"format": "obj", "data": "v 0 0 0"}}, "objects": [{"mesh": "f"}]})").ok())
        << "a file's content is checked when it is imported";
    expectProblem(R"({"version": 1, "meshes": {"f": {"format": "fbx", "data": ""}}, "objects": [{"mesh": "f"}]})", 422, "/meshes/f/format");
    expectProblem(R"({"version": 1, "meshes": {"b": {"primitive": "sphere", "crease_angle": 190}}, "objects": [{"mesh": "b"}]})", 422,
                  "/meshes/b/crease_angle");
}

TEST(SceneParserTest, Textures) {
    ParseResult r = parse(with(R"("textures": {"c": {"source": {"checker": {"size": [64, 32], "cells": [4, 2], "colors": [[1, 0, 0], [0, 0, 1]]}},
        "wrap": {"s": "clamp", "t": "mirrored_repeat"}, "filter": "linear", "anisotropy": 4}, "g": {"source": {"uv_grid": {"size": [16, 16]}}}},
        "materials": {"m": {"texture": "c"}})"));
    ASSERT_TRUE(r.ok()) << r.problems[0].detail;
    const Texture& c = r.value->textures.at("c");
    EXPECT_EQ(c.wrapS, Wrap::Clamp);
    EXPECT_EQ(c.wrapT, Wrap::MirroredRepeat);
    EXPECT_EQ(c.filter, Filter::Linear);
    EXPECT_EQ(std::get<CheckerSource>(c.source).cellsY, 2);
    const Texture& g = r.value->textures.at("g");
    EXPECT_EQ(g.filter, Filter::Trilinear) << "the default filter";
    EXPECT_EQ(g.wrapS, Wrap::Repeat);
    expectProblem(with(R"("textures": {"t": {"source": {"texels": {"width": 2, "height": 1, "rgba8": [1, 2, 3]}}}})"), 422, "/textures/t/source/texels/rgba8");
    expectProblem(with(R"("textures": {"t": {"source": {"texels": {"width": 1, "height": 1, "rgba8": [1, 2, 3, 256]}}}})"), 422,
                  "/textures/t/source/texels/rgba8/3");
    expectProblem(with(R"("textures": {"t": {"source": {"image": "/etc/passwd"}}})"), 422, "/textures/t/source/image");
    expectProblem(with(R"("textures": {"t": {"source": {"image": "data:image/gif;base64,R0lG"}}})"), 422, "/textures/t/source/image");
    expectProblem(with(R"("textures": {"t": {"source": {"checker": {}, "uv_grid": {}}}})"), 422, "/textures/t/source");
    expectProblem(with(R"("textures": {"t": {"source": {"uv_grid": {"size": [8192, 8]}}}})"), 422, "/textures/t/source/uv_grid/size/0");
    expectProblem(with(R"("textures": {"t": {"source": {"uv_grid": {}}, "wrap": "wrap"}})"), 422, "/textures/t/wrap");
    expectProblem(with(R"("textures": {"t": {"source": {"uv_grid": {}}, "anisotropy": 32}})"), 422, "/textures/t/anisotropy");
    expectProblem(with(R"("materials": {"m": {"texture": "missing"}})"), 422, "/materials/m/texture");
}

TEST(SceneParserTest, ProblemsAreListedInDocumentOrder) {
    ParseResult r = parse(R"({"version": 1, "output": {"width": -1}, "meshes": {"a": {"primitive": "sphere", "radius": -1}},
        "objects": [{"mesh": "zz"}], "bogus": 1})");
    ASSERT_EQ(r.status(), 422);
    ASSERT_EQ(r.problems.size(), 4u);
    EXPECT_EQ(r.problems[0].pointer, "/output/width");
    EXPECT_EQ(r.problems[1].pointer, "/meshes/a/radius");
    EXPECT_EQ(r.problems[2].pointer, "/objects/0/mesh");
    EXPECT_EQ(r.problems[3].pointer, "/bogus");
}

TEST(SceneParserTest, PointerTokensAreEscaped) {
    expectProblem(R"({"version": 1, "meshes": {"a/b~c": {"primitive": "sphere", "radius": -1}}, "objects": []})", 422, "/meshes/a~1b~0c/radius");
    EXPECT_EQ(escapePointerToken("a/b~"), "a~1b~0");
}

TEST(SceneParserTest, MessagesNameThePlaceAndTheValues) {
    ParseResult r = parse(R"({"version": 1, "meshes": {"ball": {"positions": [0,0,0, 1,0,0, 0,1,0], "indices": [0, 1, 812]}}, "objects": []})");
    ASSERT_EQ(r.status(), 422);
    EXPECT_EQ(r.problems[0].detail, "meshes/ball/indices: index 812 out of range (vertex count 3)");
}

TEST(SceneParserTest, TriangleBudgetCountsEachVisibleMeshOnce) {
    // 4096 × 4096 sphere: 33,546,240 triangles, over the 16 Mi budget.
    expectProblem(R"({"version": 1, "meshes": {"b": {"primitive": "sphere", "slices": 4096, "stacks": 4096}}, "objects": [{"mesh": "b"}]})", 422, "/meshes");
    // 2048 × 2048 (8 M triangles) used by many objects is fine: they share one mesh.
    EXPECT_TRUE(parseScene(R"({"version": 1, "meshes": {"b": {"primitive": "sphere", "slices": 2048, "stacks": 2048}},
        "objects": [{"mesh": "b"}, {"mesh": "b"}, {"mesh": "b"}, {"mesh": "b"}, {"mesh": "b"}]})")
                    .ok());
    // An invisible object's mesh is not built.
    EXPECT_TRUE(
        parseScene(R"({"version": 1, "meshes": {"b": {"primitive": "sphere", "slices": 4096, "stacks": 4096}}, "objects": [{"mesh": "b", "visible": false}]})")
            .ok());
}

TEST(SceneParserTest, EmbeddedTextureSourcesAndMeshFilesAreChecked) {
    auto scene = [](const std::string& mesh, const std::string& source) {
        return R"({"version": 1, "meshes": {"m": )" + mesh + R"(, "ball": {"primitive": "sphere"}}, "textures": {"t": {"source": {"embedded": )" + source +
               R"(}}}, "objects": [{"mesh": "ball"}]})";
    };
    const std::string obj = R"({"format": "obj", "data": "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "files": {"a.mtl": "newmtl x\n"}})";
    ParseResult ok = parse(scene(obj, R"({"mesh": "m", "material": "x"})"));
    ASSERT_TRUE(ok.ok()) << ok.problems[0].pointer << ": " << ok.problems[0].detail;
    const auto& source = std::get<EmbeddedSource>(ok.value->textures.at("t").source);
    EXPECT_EQ(source.mesh, "m");
    EXPECT_EQ(source.material, "x");
    EXPECT_EQ(std::get<MeshFile>(ok.value->meshes.at("m").source).files.at("a.mtl"), "newmtl x\n");

    expectProblem(scene(obj, R"({"mesh": "nowhere"})"), 422, "/textures/t/source/embedded/mesh");
    expectProblem(scene(obj, R"({"mesh": "ball"})"), 422, "/textures/t/source/embedded/mesh"); // a primitive carries no texture
    expectProblem(scene(obj, R"({"material": "x"})"), 422, "/textures/t/source/embedded");
    expectProblem(scene(obj, R"({"mesh": "m", "uv": 1})"), 422, "/textures/t/source/embedded/uv");
    expectProblem(scene(obj, R"({"mesh": "m", "material": 2})"), 422, "/textures/t/source/embedded/material");
    expectProblem(scene(R"({"format": "gltf", "data": "x", "files": {}})", R"({"mesh": "m"})"), 422, "/meshes/m/files");
    expectProblem(scene(R"({"format": "obj", "data": "x", "files": {"a.mtl": 5}})", R"({"mesh": "m"})"), 422, "/meshes/m/files/a.mtl");
    expectProblem(scene(R"({"format": "obj", "data": "x", "files": {"": "x"}})", R"({"mesh": "m"})"), 422, "/meshes/m/files/");
    expectProblem(scene(R"({"format": "obj", "data": "x", "files": []})", R"({"mesh": "m"})"), 422, "/meshes/m/files");
}

TEST(SceneParserTest, TinyAndHugeValuesAreNormalisedExactlyOrRefusedClearly) {
    auto object = [](const std::string& transform) {
        return R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": [{"mesh": "b", "transform": )" + transform + "}]}";
    };
    // Not zero, so not "zero": squaring 1e-300 underflows, and a naive length said so.
    ParseResult q = parse(object(R"({"rotate": {"quaternion": [0, 0, 1e-300, 1e-300]}})"));
    ASSERT_TRUE(q.ok()) << q.problems.front().detail;
    EXPECT_NEAR(q.value->objects[0].transform[1], 1, 1e-12) << "the same rotation as [0, 0, 0.7071, 0.7071]";
    ParseResult a = parse(object(R"({"rotate": {"axis": [0, 0, 1e-300], "angle": 90}})"));
    ASSERT_TRUE(a.ok()) << a.problems.front().detail;
    EXPECT_NEAR(a.value->objects[0].transform[1], 1, 1e-12);
    ParseResult d = parse(with(R"("lights": [{"type": "directional", "direction": [0, -1e-300, 0]}])"));
    ASSERT_TRUE(d.ok());
    EXPECT_EQ(d.value->lights[0].direction[1], -1.0);
    ParseResult far = parse(with(R"("camera": {"eye": [0, 0, 1e300], "far": 1e300})"));
    EXPECT_TRUE(far.ok()) << "the up vector is not parallel to a view direction of length 1e300";
    // The GPU renders in float: lengths beyond 1e-30..1e30 are refused, each at its value.
    expectProblem(R"({"version": 1, "meshes": {"b": {"primitive": "sphere", "radius": 1e31}}, "objects": [{"mesh": "b"}]})", 422, "/meshes/b/radius");
    expectProblem(R"({"version": 1, "meshes": {"b": {"primitive": "torus", "tube": 1e-31}}, "objects": [{"mesh": "b"}]})", 422, "/meshes/b/tube");
    expectProblem(object(R"({"scale": [1, 1e-31, 1]})"), 422, "/objects/0/transform/scale");
    expectProblem(object(R"({"matrix": [1e-200,0,0,0, 0,1e-200,0,0, 0,0,1e-200,0, 0,0,0,1]})"), 422, "/objects/0/transform/matrix");
    expectProblem(R"({"version": 1, "meshes": {"b": {"positions": [0,0,0, 2e30,0,0, 0,1,0]}}, "objects": [{"mesh": "b"}]})", 422, "/meshes/b/positions/3");
    expectProblem(with(R"("camera": {"type": "orthographic", "height": 1e-31})"), 422, "/camera/height");
    EXPECT_TRUE(parse(object(R"({"matrix": [1e-20,0,0,0, 0,1e-20,0,0, 0,0,1e-20,0, 0,0,0,1]})")).ok()) << "determinant 1e-60: fine";
    EXPECT_TRUE(parse(object(R"({"scale": [1e29, 1e-29, 1]})")).ok());
}

TEST(SceneParserTest, ObjectNamesAreCheckedUniqueAndCanonical) {
    auto objects = [](const std::string& list) { return R"({"version": 1, "meshes": {"b": {"primitive": "cube"}}, "objects": )" + list + "}"; };
    ParseResult ok = parse(objects(R"([{"name": "left-wall_1.v2", "mesh": "b"}, {"mesh": "b"}, {"name": ")" + std::string(64, 'z') + R"(", "mesh": "b"}])"));
    ASSERT_TRUE(ok.ok()) << ok.problems.front().detail;
    EXPECT_EQ(ok.value->objects[0].name, "left-wall_1.v2");
    EXPECT_FALSE(ok.value->objects[1].name.has_value());
    expectProblem(objects(R"([{"name": "", "mesh": "b"}])"), 422, "/objects/0/name");
    expectProblem(objects(R"([{"name": ")" + std::string(65, 'z') + R"(", "mesh": "b"}])"), 422, "/objects/0/name");
    expectProblem(objects(R"([{"mesh": "b"}, {"name": "a b", "mesh": "b"}])"), 422, "/objects/1/name");
    expectProblem(objects(R"([{"name": "caf\u00e9", "mesh": "b"}])"), 422, "/objects/0/name");
    expectProblem(objects(R"([{"name": "a/b", "mesh": "b"}])"), 422, "/objects/0/name");
    expectProblem(objects(R"([{"name": 7, "mesh": "b"}])"), 422, "/objects/0/name");
    // A duplicate is the second's problem, naming the first.
    ParseResult dup = parse(objects(R"([{"name": "a", "mesh": "b"}, {"name": "x", "mesh": "b"}, {"name": "a", "mesh": "b"}])"));
    ASSERT_EQ(dup.status(), 422);
    ASSERT_EQ(dup.problems.size(), 1u);
    EXPECT_EQ(dup.problems[0].pointer, "/objects/2/name");
    EXPECT_NE(dup.problems[0].detail.find("objects/0"), std::string::npos) << dup.problems[0].detail;
    // The name is part of the scene's canonical text too (CanonicalSceneTest).
}
