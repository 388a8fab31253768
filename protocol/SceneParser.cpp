// The scene's top level (output, camera, views, lights, objects with their transforms and uv
// mappings), the defaults that need the whole document, and the parse entry points.
#include "SceneParser.h"

#include "JsonScan.h"
#include "Readers.h"
#include "Resolve.h"
#include "Transforms.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_map>
#include <utility>

namespace trompe {

namespace parsing {

namespace {

const EnumTable<ShadingMode> shadingTable = {{"flat", ShadingMode::Flat}, {"gouraud", ShadingMode::Gouraud}, {"phong", ShadingMode::Phong},
                                             {"toon", ShadingMode::Toon}, {"unlit", ShadingMode::Unlit},     {"normals", ShadingMode::Normals}};

void readShading(ObjectReader& r, const char* key, std::optional<ShadingMode>& out) {
    ShadingMode mode{};
    if (r.enumeration(key, mode, shadingTable)) out = mode;
}

// A direction: finite, non-zero, normalised.
bool readDirection(ObjectReader& r, const char* key, Vec3& out) {
    Vec3 v{};
    if (!r.vector(key, v)) return false;
    if (!(length(v) > 0) || !std::isfinite(length(v))) {
        r.problems().add(r.at(key), place(r.at(key)) + " must be a non-zero vector");
        return false;
    }
    out = normalized(v);
    return true;
}

// ---------------------------------------------------------------------------------------------

void readOutput(Problems& p, const json& v, Output& out) {
    ObjectReader r(p, v, "/output", {"width", "height", "samples", "background", "channels", "color_space", "png_compression", "buffers", "bit_depth"});
    if (!r.ok()) return;
    bool w = r.integer("width", out.width, 1, Limits::maxImageSide);
    bool h = r.integer("height", out.height, 1, Limits::maxImageSide);
    if ((w || h) && int64_t(out.width) * out.height > int64_t(Limits::maxImagePixels))
        p.add(r.at(h ? "height" : "width"), "output: width × height is " + std::to_string(int64_t(out.width) * out.height) + " pixels, at most " +
                                                std::to_string(Limits::maxImagePixels) + " allowed");
    if (r.has("samples")) {
        int s = 1;
        if (r.integer("samples", s, 1, 4)) {
            if (s != 1 && s != 4)
                p.add(r.at("samples"), "output/samples is " + std::to_string(s) + ", must be 1 or 4 (llvmpipe's MSAA modes)");
            else
                out.samples = s;
        }
    }
    r.vector("background", out.background, 0, 1);
    if (r.has("bit_depth")) {
        int d = 8;
        if (r.integer("bit_depth", d, 8, 16)) {
            if (d != 8 && d != 16)
                p.add(r.at("bit_depth"), "output/bit_depth is " + std::to_string(d) + ", must be 8 or 16 (the colour image's bits per channel)");
            else
                out.bitDepth = d;
        }
    }
    if (r.has("channels")) {
        int c = 4;
        if (r.integer("channels", c, 3, 4)) out.channels = c;
    }
    r.enumeration<ColorSpace>("color_space", out.colorSpace, {{"linear", ColorSpace::Linear}, {"srgb", ColorSpace::Srgb}});
    r.enumeration<PngCompression>("png_compression", out.pngCompression,
                                  {{"fast", PngCompression::Fast}, {"default", PngCompression::Default}, {"small", PngCompression::Small}});
    if (r.has("buffers")) {
        const json& list = r.get("buffers");
        const std::string at = r.at("buffers");
        if (!list.is_array()) {
            p.add(at, "output/buffers must be an array, not " + std::string(typeName(list)));
        } else if (list.empty()) {
            p.add(at, "output/buffers is empty; it lists the images to produce, at least one of color, depth, normal, object_id");
        } else {
            std::vector<Buffer> buffers;
            for (size_t i = 0; i < list.size(); ++i) {
                Buffer b = Buffer::Color;
                if (!ObjectReader::readEnum<Buffer>(
                        p, list[i], join(at, i), b,
                        {{"color", Buffer::Color}, {"depth", Buffer::Depth}, {"normal", Buffer::Normal}, {"object_id", Buffer::ObjectId}, {"uv", Buffer::Uv}}))
                    continue;
                if (std::find(buffers.begin(), buffers.end(), b) != buffers.end()) {
                    p.add(join(at, i), place(join(at, i)) + ": \"" + bufferName(b) + "\" is already listed (each buffer at most once)");
                    continue;
                }
                buffers.push_back(b);
            }
            if (!buffers.empty()) out.buffers = buffers;
        }
    }
}

void readNearFar(ObjectReader& r, const char* key, std::optional<double>& out) {
    if (!r.has(key)) return;
    const json& v = r.get(key);
    if (v.is_string()) {
        if (v.get<std::string>() == "auto") return;
        r.problems().add(r.at(key), place(r.at(key)) + " must be a number or \"auto\", not \"" + v.get<std::string>() + "\"");
        return;
    }
    double d = 0;
    if (r.readNumber(v, r.at(key), d, -inf, inf, false)) out = d; // any far works: depth is reversed
}

void readCamera(Problems& p, const json& v, const std::string& ptr, Camera& out) {
    if (!v.is_object()) {
        ObjectReader notAnObject(p, v, ptr, {}); // reports what v is instead
        return;
    }
    // The type decides which keys are allowed, so read it first.
    if (v.contains("type"))
        ObjectReader::readEnum<CameraType>(p, v["type"], join(ptr, "type"), out.type,
                                           {{"perspective", CameraType::Perspective}, {"orthographic", CameraType::Orthographic}});
    bool perspective = out.type == CameraType::Perspective;
    ObjectReader r = perspective ? ObjectReader(p, v, ptr, {"type", "eye", "target", "up", "fov_y", "near", "far"})
                                 : ObjectReader(p, v, ptr, {"type", "eye", "target", "up", "height", "near", "far"});
    const std::string where = place(ptr);
    bool eye = r.vector("eye", out.eye);
    bool target = r.vector("target", out.target);
    r.vector("up", out.up);
    if (perspective)
        r.number("fov_y", out.fovY, 1, 179);
    else
        r.number("height", out.height, Limits::minLength, Limits::maxLength);
    readNearFar(r, "near", out.near);
    readNearFar(r, "far", out.far);

    Vec3 view{out.target[0] - out.eye[0], out.target[1] - out.eye[1], out.target[2] - out.eye[2]};
    if (length(view) == 0) {
        p.add(r.at(target || !eye ? "target" : "eye"), where + ": eye and target are the same point, so there is no view direction");
    } else if (length(out.up) == 0 || length(cross(normalized(view), normalized(out.up))) < 1e-9) {
        p.add(r.at("up"), where + "/up is parallel to the view direction (or zero)");
    }
    if (out.near && out.far && !(*out.near < *out.far))
        p.add(r.at("far"), where + ": far (" + formatNumber(*out.far) + ") must exceed near (" + formatNumber(*out.near) + ")");
    if (perspective && out.near && !(*out.near > 0))
        p.add(r.at("near"), where + "/near is " + formatNumber(*out.near) + ", must be > 0 for a perspective camera");
    if (perspective && out.far && !(*out.far > 0)) p.add(r.at("far"), where + "/far is " + formatNumber(*out.far) + ", must be > 0 for a perspective camera");
}

void readLight(Problems& p, const json& v, const std::string& ptr, Light& out) {
    if (!v.is_object()) {
        ObjectReader notAnObject(p, v, ptr, {}); // reports what v is instead
        return;
    }
    if (!v.contains("type")) {
        p.add(ptr, place(ptr) + ": missing required key \"type\"");
        return;
    }
    if (!ObjectReader::readEnum<LightType>(
            p, v["type"], join(ptr, "type"), out.type,
            {{"ambient", LightType::Ambient}, {"directional", LightType::Directional}, {"point", LightType::Point}, {"spot", LightType::Spot}}))
        return;
    auto reader = [&]() {
        switch (out.type) {
        case LightType::Ambient:
            return ObjectReader(p, v, ptr, {"type", "color", "ambient", "enabled", "space", "shadows"});
        case LightType::Directional:
            return ObjectReader(p, v, ptr, {"type", "direction", "color", "ambient", "enabled", "space", "shadows"});
        case LightType::Point:
            return ObjectReader(p, v, ptr, {"type", "position", "color", "attenuation", "ambient", "enabled", "space", "shadows"});
        case LightType::Spot:
            return ObjectReader(p, v, ptr,
                                {"type", "position", "direction", "cutoff", "exponent", "color", "attenuation", "ambient", "enabled", "space", "shadows"});
        }
        return ObjectReader(p, v, ptr, {});
    };
    ObjectReader r = reader();
    r.vector("color", out.color, 0, inf);
    r.vector("ambient", out.ambient, 0, inf);
    r.boolean("enabled", out.enabled);
    if (r.boolean("shadows", out.shadows) && out.type == LightType::Ambient) {
        p.add(r.at("shadows"), place(r.at("shadows")) + ": an ambient light has no position or direction to cast a shadow from (shadows is for "
                                                        "directional, point and spot lights)");
        out.shadows = false;
    }
    bool view = false;
    if (r.enumeration<bool>("space", view, {{"world", false}, {"view", true}})) out.viewSpace = view;
    if (out.type == LightType::Directional || out.type == LightType::Spot) {
        if (r.require("direction")) readDirection(r, "direction", out.direction);
    }
    if (out.type == LightType::Point || out.type == LightType::Spot) {
        if (r.require("position")) r.vector("position", out.position);
        if (r.vector("attenuation", out.attenuation, 0, inf) && out.attenuation[0] + out.attenuation[1] + out.attenuation[2] == 0)
            p.add(r.at("attenuation"), place(r.at("attenuation")) + ": the terms must not all be zero");
    }
    if (out.type == LightType::Spot) {
        if (r.require("cutoff")) r.number("cutoff", out.cutoff, 0, 90);
        r.number("exponent", out.exponent, 0, 1000);
    }
}

void readTransform(Problems& p, const json& v, const std::string& ptr, Mat4& out) {
    ObjectReader r(p, v, ptr, {"matrix", "translate", "rotate", "scale"});
    if (!r.ok()) return;
    if (r.has("matrix")) {
        for (const char* other : {"translate", "rotate", "scale"})
            if (r.has(other)) p.add(r.at(other), place(ptr) + ": \"matrix\" cannot be combined with \"" + other + "\"");
        Mat4 m{};
        if (!r.vector("matrix", m)) return;
        if (m[3] != 0 || m[7] != 0 || m[11] != 0 || m[15] != 1) {
            p.add(r.at("matrix"), place(r.at("matrix")) + ": the last row (entries 3, 7, 11, 15) must be 0, 0, 0, 1");
            return;
        }
        if (Expected<void> usable = checkMatrix(m); !usable) {
            p.add(r.at("matrix"), place(r.at("matrix")) + ": " + usable.error());
            return;
        }
        out = m;
        return;
    }
    Mat4 t = identityMatrix;
    Mat4 rot = t, s = t;
    Vec3 translate{};
    if (r.vector("translate", translate)) t[12] = translate[0], t[13] = translate[1], t[14] = translate[2];
    if (r.has("rotate")) {
        const json& rv = r.get("rotate");
        std::string rp = r.at("rotate");
        if (rv.is_object() && rv.contains("quaternion")) {
            ObjectReader rr(p, rv, rp, {"quaternion"});
            Vec4 q{};
            if (rr.vector("quaternion", q)) {
                // Scaled by its largest entry first, so that neither 1e-300 nor 1e300 loses it.
                double big = std::max({std::fabs(q[0]), std::fabs(q[1]), std::fabs(q[2]), std::fabs(q[3])});
                for (double& e : q) e = big > 0 ? e / big : 0;
                double l = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
                if (!(l > 0))
                    p.add(rr.at("quaternion"), place(rr.at("quaternion")) + " must be non-zero");
                else
                    rot = rotationFromQuaternion({q[0] / l, q[1] / l, q[2] / l, q[3] / l});
            }
        } else {
            ObjectReader rr(p, rv, rp, {"axis", "angle"});
            Vec3 axis{0, 1, 0};
            double angle = 0;
            bool a = rr.require("axis") && readDirection(rr, "axis", axis);
            bool g = rr.require("angle") && rr.number("angle", angle, -inf, inf);
            if (a && g) rot = rotation(axis, angle);
        }
    }
    if (r.has("scale")) {
        const json& sv = r.get("scale");
        Vec3 scale{1, 1, 1};
        bool good = false;
        if (sv.is_number()) {
            double k = 1;
            good = r.number("scale", k, -inf, inf);
            scale = {k, k, k};
        } else {
            good = r.vector("scale", scale);
        }
        auto outside = [](double k) { return !(std::fabs(k) >= Limits::minLength && std::fabs(k) <= Limits::maxLength); };
        if (good && (scale[0] == 0 || scale[1] == 0 || scale[2] == 0))
            p.add(r.at("scale"), place(r.at("scale")) + " must be non-zero on every axis");
        else if (good && (outside(scale[0]) || outside(scale[1]) || outside(scale[2])))
            p.add(r.at("scale"), place(r.at("scale")) + " must lie within 1e-30..1e30 in magnitude on every axis (the GPU renders in float)");
        else if (good)
            s[0] = scale[0], s[5] = scale[1], s[10] = scale[2];
    }
    out = multiply(t, multiply(rot, s));
}

void readUvMapping(Problems& p, const json& v, const std::string& ptr, UvMapping& out) {
    ObjectReader r(p, v, ptr, {"type", "axis", "center", "evaluate", "scale", "offset"});
    if (!r.ok()) return;
    out.typeGiven = r.enumeration<UvMappingType>("type", out.type,
                                                 {{"given", UvMappingType::Given},
                                                  {"planar", UvMappingType::Planar},
                                                  {"cylindrical", UvMappingType::Cylindrical},
                                                  {"spherical", UvMappingType::Spherical},
                                                  {"box", UvMappingType::Box}});
    r.enumeration<Axis>("axis", out.axis, {{"x", Axis::X}, {"y", Axis::Y}, {"z", Axis::Z}});
    if (r.has("center")) {
        if (r.get("center").is_array()) {
            if (r.vector("center", out.centerPoint)) out.center = MappingCenter::Point;
        } else {
            r.enumeration<MappingCenter>("center", out.center, {{"bbox", MappingCenter::Bbox}, {"centroid", MappingCenter::Centroid}});
        }
    }
    r.enumeration<bool>("evaluate", out.perVertex, {{"fragment", false}, {"vertex", true}});
    r.vector("scale", out.scale);
    r.vector("offset", out.offset);
}

// An object's or a view's name (SCENE-FORMAT.md, objects): 1..64 characters of A-Z a-z 0-9 _ . -
bool validName(const std::string& s) {
    if (s.empty() || s.size() > 64) return false;
    for (unsigned char c : s)
        if (!std::isalnum(c) && c != '_' && c != '.' && c != '-') return false;
    return true;
}

// A `name` (of an object or a view): read and checked; nullopt when absent or invalid (reported).
std::optional<std::string> readName(Problems& p, ObjectReader& r) {
    std::string name;
    if (!r.string("name", name)) return std::nullopt;
    if (validName(name)) return name;
    p.add(r.at("name"), place(r.at("name")) + " must be 1 to 64 characters from A-Z a-z 0-9 _ . - (it is " + std::to_string(name.size()) + " bytes)");
    return std::nullopt;
}

// Names are unique within their collection ("objects", "views"): the second use is the problem.
void checkUnique(Problems& p, std::unordered_map<std::string, size_t>& named, const std::string& name, const char* collection, size_t index) {
    auto [first, inserted] = named.emplace(name, index);
    if (inserted) return;
    std::string pointer = join(std::string("/") + collection, index) + "/name";
    p.add(pointer, place(pointer) + ": \"" + name + "\" is already the name of " + collection + "/" + std::to_string(first->second) + " (" +
                       (std::string(collection) == "views" ? "view" : "object") + " names are unique)");
}

// views (format 1.1): 1..64, each a unique name and a camera.
void readViews(Problems& p, const json& v, std::vector<View>& out) {
    if (!v.is_array()) {
        p.add("/views", "views must be an array, not " + std::string(typeName(v)));
        return;
    }
    if (v.empty() || v.size() > Limits::maxViews) {
        p.add(v.empty() ? "/views" : join("/views", Limits::maxViews),
              "views: " + std::to_string(v.size()) + " views, from 1 to " + std::to_string(Limits::maxViews) + " allowed");
        return;
    }
    std::unordered_map<std::string, size_t> named;
    for (size_t i = 0; i < v.size(); ++i) {
        const std::string ptr = join("/views", i);
        ObjectReader r(p, v[i], ptr, {"name", "camera"});
        if (!r.ok()) continue;
        View view;
        if (r.require("name"))
            if (auto name = readName(p, r)) {
                view.name = *name;
                checkUnique(p, named, view.name, "views", i);
            }
        if (r.require("camera")) readCamera(p, r.get("camera"), r.at("camera"), view.camera);
        out.push_back(std::move(view));
    }
}

// One streamed instance (InstanceStream): true with its matrix, false where it has any problem.
// A lone translate, the commonest, without an ObjectReader's pointers, to the same matrix.
bool readInstance(const json& element, Mat4& out) {
    static const Mat4 rotateScale = multiply(identityMatrix, identityMatrix); // readTransform's R·S without rotate and scale
    if (element.size() == 1) {
        const auto& [key, value] = *element.get_ptr<const json::object_t*>()->begin();
        if (key == "translate" && value.is_array() && value.size() == 3 && value[0].is_number() && value[1].is_number() && value[2].is_number()) {
            Mat4 t = identityMatrix;
            t[12] = value[0].get<double>(), t[13] = value[1].get<double>(), t[14] = value[2].get<double>();
            out = multiply(t, rotateScale);
            return true;
        }
    }
    Problems p;
    readTransform(p, element, "", out);
    return p.empty();
}

// Format 1.2's instances: 1..Limits::maxInstances transforms, each of the `transform` forms.
// `streamed`: the arrays parseJson read as they streamed (InstanceStream), which the document holds as binary stand-ins.
void readInstances(Problems& p, const json& v, const std::string& ptr, std::vector<Mat4>& out, std::vector<std::vector<Mat4>>* streamed) {
    if (v.is_binary() && streamed && v.get_binary().subtype() < streamed->size()) {
        out = std::move((*streamed)[v.get_binary().subtype()]);
        return;
    }
    if (!v.is_array()) {
        p.add(ptr, place(ptr) + " must be an array of transforms, not " + std::string(typeName(v)));
        return;
    }
    if (v.empty() || v.size() > Limits::maxInstances) {
        p.add(ptr, place(ptr) + ": " + std::to_string(v.size()) + " instances; an object has 1 to " + std::to_string(Limits::maxInstances));
        return;
    }
    out.assign(v.size(), identityMatrix);
    for (size_t i = 0; i < v.size(); ++i) readTransform(p, v[i], join(ptr, i), out[i]);
}

void readObject(Problems& p, const json& v, const std::string& ptr, const Scene& scene, Object& out, std::vector<std::vector<Mat4>>* streamed) {
    ObjectReader r(p, v, ptr,
                   {"name", "mesh", "material", "transform", "instances", "shading", "uv_mapping", "cull", "visible", "cast_shadows", "receive_shadows"});
    if (!r.ok()) return;
    out.name = readName(p, r);
    if (r.require("mesh") && r.string("mesh", out.mesh) && !scene.meshes.count(out.mesh))
        p.add(r.at("mesh"), place(r.at("mesh")) + ": no mesh named \"" + out.mesh + "\" in meshes");
    std::string material;
    if (r.string("material", material)) {
        if (!scene.materials.count(material)) p.add(r.at("material"), place(r.at("material")) + ": no material named \"" + material + "\" in materials");
        out.material = material;
    }
    if (r.has("instances")) {
        if (r.has("transform"))
            p.add(r.at("transform"), place(r.at("transform")) + ": an object with \"instances\" has no \"transform\" (each instance has its own)");
        readInstances(p, r.get("instances"), r.at("instances"), out.instances, streamed);
    } else if (r.has("transform")) {
        readTransform(p, r.get("transform"), r.at("transform"), out.transform);
    }
    readShading(r, "shading", out.shading);
    if (r.has("uv_mapping")) {
        UvMapping mapping;
        readUvMapping(p, r.get("uv_mapping"), r.at("uv_mapping"), mapping);
        out.uvMapping = mapping;
    }
    out.cullGiven = r.has("cull");
    r.enumeration<Cull>("cull", out.cull, {{"none", Cull::None}, {"back", Cull::Back}, {"front", Cull::Front}});
    r.boolean("visible", out.visible);
    r.boolean("cast_shadows", out.castShadows);
    r.boolean("receive_shadows", out.receiveShadows);
}

std::vector<Light> defaultLights() {
    Light ambient;
    ambient.type = LightType::Ambient;
    ambient.color = {0.1, 0.1, 0.1};
    Light point;
    point.type = LightType::Point;
    point.position = {3, 3, 5};
    return {ambient, point};
}

} // namespace

// A scene from its parsed JSON: every problem, in document order, or the scene.
ParseResult parseSceneDocument(const json& doc, std::vector<std::vector<Mat4>>* streamed) {
    ParseResult result;
    Problems p;
    Scene scene;
    ObjectReader top(
        p, doc, "",
        {"version", "output", "camera", "views", "shading", "specular_model", "separate_specular", "lights", "materials", "textures", "meshes", "objects"});
    if (top.ok()) {
        if (top.require("version")) {
            // 1.1 names the format with its additions (views, buffers); both read the same.
            const json& given = top.get("version");
            int version = 0;
            // 1.2 too: its fields this build does not have yet are refused where they stand (laterVersionNote).
            bool named = given.is_number_float() && (given.get<double>() == 1.1 || given.get<double>() == 1.2);
            if (!named && top.integer("version", version, 1, 1)) scene.version = version;
        }
        if (top.has("output")) readOutput(p, top.get("output"), scene.output);
        if (top.has("camera")) readCamera(p, top.get("camera"), "/camera", scene.camera);
        if (top.has("views")) {
            readViews(p, top.get("views"), scene.views);
            if (top.has("camera"))
                p.add("/camera", "camera: a scene with views gives each view its camera (views/N/camera), so the top-level camera is not allowed");
        }
        std::optional<ShadingMode> shading;
        readShading(top, "shading", shading);
        if (shading) scene.shading = *shading;
        top.enumeration<SpecularModel>("specular_model", scene.specularModel, {{"phong", SpecularModel::Phong}, {"blinn", SpecularModel::Blinn}});
        top.boolean("separate_specular", scene.separateSpecular);

        if (!top.has("lights")) {
            scene.lights = defaultLights();
        } else if (!top.get("lights").is_array()) {
            p.add("/lights", "lights must be an array, not " + std::string(typeName(top.get("lights"))));
        } else {
            const json& lights = top.get("lights");
            if (lights.size() > size_t(Limits::maxLights))
                p.add(join("/lights", size_t(Limits::maxLights)), "lights: " + std::to_string(lights.size()) + " lights, at most 16 allowed");
            for (size_t i = 0; i < lights.size() && i < size_t(Limits::maxLights); ++i) {
                Light light;
                readLight(p, lights[i], join("/lights", i), light);
                scene.lights.push_back(light);
            }
        }

        const json* textures = top.has("textures") ? &top.get("textures") : nullptr;
        if (textures) {
            if (!textures->is_object()) {
                p.add("/textures", "textures must be an object, not " + std::string(typeName(*textures)));
            } else {
                if (textures->size() > size_t(Limits::maxTextures))
                    p.add("/textures", "textures: " + std::to_string(textures->size()) + " textures, at most 16 allowed");
                const json* meshes = top.has("meshes") ? &top.get("meshes") : nullptr;
                for (auto& [name, value] : textures->items()) readTexture(p, value, join("/textures", name), meshes, scene.textures[name]);
            }
        }

        if (top.has("materials")) {
            const json& materials = top.get("materials");
            if (!materials.is_object())
                p.add("/materials", "materials must be an object, not " + std::string(typeName(materials)));
            else
                for (auto& [name, value] : materials.items()) readMaterial(p, value, join("/materials", name), textures, scene.materials[name]);
        }

        if (top.require("meshes")) {
            const json& meshes = top.get("meshes");
            if (!meshes.is_object())
                p.add("/meshes", "meshes must be an object, not " + std::string(typeName(meshes)));
            else
                for (auto& [name, value] : meshes.items()) readMesh(p, value, join("/meshes", name), scene.meshes[name]);
        }

        if (top.require("objects")) {
            const json& objects = top.get("objects");
            if (!objects.is_array()) {
                p.add("/objects", "objects must be an array, not " + std::string(typeName(objects)));
            } else if (objects.size() > Limits::maxObjects) {
                p.add(join("/objects", Limits::maxObjects), "objects: " + std::to_string(objects.size()) + " objects, at most 100000 allowed");
            } else {
                scene.objects.resize(objects.size());
                std::unordered_map<std::string, size_t> named; // name → the first object carrying it
                for (size_t i = 0; i < objects.size(); ++i) {
                    readObject(p, objects[i], join("/objects", i), scene, scene.objects[i], streamed);
                    if (const auto& name = scene.objects[i].name) checkUnique(p, named, *name, "objects", i);
                }
            }
        }
    }
    if (p.empty() && scene.output.wants(Buffer::ObjectId) && scene.objects.size() > Limits::maxObjectIds)
        p.add("/output/buffers", "output/buffers asks for object_id, a 16-bit image, but the scene has " + std::to_string(scene.objects.size()) +
                                     " objects; it can tell at most " + std::to_string(Limits::maxObjectIds) + " apart");
    // The meshes the objects use must fit in memory: a budget on their triangles, summed once
    // per mesh (objects share a mesh's buffers).
    if (p.empty()) {
        const size_t triangles = visibleTriangles(scene); // mesh files count once read (Admission)
        if (triangles > Limits::maxSceneTriangles)
            p.add("/meshes", "meshes: the visible objects use " + std::to_string(triangles) + " triangles, at most " +
                                 std::to_string(Limits::maxSceneTriangles) + " allowed");
    }
    if (!p.empty()) {
        result.problems = inDocumentOrder(doc, std::move(p.list()));
        return result;
    }
    result.value = std::move(scene);
    return result;
}

ParseResult syntaxFailure(const JsonSyntaxError& syntax) {
    ParseResult result;
    result.problems.push_back({.pointer = "",
                               .detail = syntax.detail + " (at byte " + std::to_string(syntax.offset) + ")",
                               .status = 400,
                               .type = "invalid-json",
                               .title = "The body is not valid JSON"});
    result.byteOffset = syntax.offset;
    return result;
}

} // namespace parsing

using namespace parsing;

Problem overBudgetProblem(std::string pointer, std::string detail) {
    return {.pointer = std::move(pointer), .detail = std::move(detail), .status = 422, .type = "over-budget", .title = overBudgetTitle};
}

Expected<void, Problem> checkParseBudget(std::string_view body, const ParseBudget& budget) {
    if (budget.maxValues == SIZE_MAX) return {};
    return checkParseBudget(countJsonValues(body), budget, false);
}

Expected<void, Problem> checkParseBudget(const ValueCount& count, const ParseBudget& budget, bool partial) {
    if (count.total <= budget.maxValues) return {};
    std::string pointer = count.biggest > 0 ? "/" + escapePointerToken(count.biggestKey) : "";
    std::string where = count.biggest > 0 ? " (" + std::to_string(count.biggest) + " of them under " + pointer + ")" : "";
    return unexpected(overBudgetProblem(pointer, std::string(partial ? "the document holds at least " : "the document holds ") + std::to_string(count.total) +
                                                     " JSON values" + where + (partial ? ", counted as it arrived" : "") + "; a request may hold at most " +
                                                     std::to_string(budget.maxValues) + " (the memory budget per render, --max-scene-memory, at " +
                                                     std::to_string(bytesPerJsonValue) + " bytes a value)"));
}

ParseResult parseScene(std::string_view body, const ParseBudget& budget) {
    if (Expected<void, Problem> within = checkParseBudget(body, budget); !within) {
        ParseResult result;
        result.problems.push_back(within.error());
        return result;
    }
    InstanceStream instances{.read = readInstance, .maxCount = Limits::maxInstances};
    auto parsed = parseJson(body, &instances);
    if (auto* syntax = std::get_if<JsonSyntaxError>(&parsed)) return syntaxFailure(*syntax);
    return parseSceneDocument(std::get<json>(parsed), &instances.tables);
}

} // namespace trompe
