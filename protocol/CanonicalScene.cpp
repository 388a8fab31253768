// The scene with every default written out, as canonical JSON: what the ETag hashes, so that two
// spellings of one scene (a default omitted or written, 512 or 512.0, any key order) agree.
#include "CanonicalScene.h"

#include "Hash.h"
#include "JsonText.h"
#include "Resolve.h"

#include <nlohmann/json.hpp>

#include <charconv>
#include <string>

namespace trompe {

namespace {

using json = nlohmann::json; // objects keep their keys sorted: canonical by construction

template <class E> int code(E e) {
    return int(e);
}

// Large contents (inline arrays, file data, images) by their digest: the canonical text stays
// small and one pass over the bytes is all it costs.
template <class T> std::string digest(const std::vector<T>& values) {
    return hashHex(std::string_view(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T)));
}

json lightJson(const Light& l) {
    return {{"type", code(l.type)}, {"color", l.color},       {"position", l.position}, {"direction", l.direction}, {"attenuation", l.attenuation},
            {"cutoff", l.cutoff},   {"exponent", l.exponent}, {"ambient", l.ambient},   {"enabled", l.enabled},     {"view_space", l.viewSpace}};
}

// Format 1.2's light and object keys only where they differ from their defaults, so that a scene
// without them keeps its ETag.
json lightJsonOf(const Light& l) {
    json out = lightJson(l);
    if (l.shadows) out["shadows"] = true;
    return out;
}

json materialJson(const Material& m) {
    const ResolvedMaterial r = resolveMaterial(m);
    json out = {{"diffuse", m.diffuse},
                {"ambient", r.ambient},
                {"specular", m.specular},
                {"shininess", m.shininess},
                {"emission", m.emission},
                {"texture", m.texture ? json(*m.texture) : json(nullptr)},
                {"combine", code(m.combine)},
                {"blend_color", m.blendColor},
                {"vertex_colors", code(m.vertexColors)},
                {"toon",
                 {{"shadow", r.toonShadow},
                  {"threshold", m.toon.threshold},
                  {"highlight", m.toon.highlight},
                  {"highlight_threshold", m.toon.highlightThreshold},
                  {"outline", m.toon.outline},
                  {"outline_width", m.toon.outlineWidth}}}};
    // Format 1.2's transparency only where it is not the default, so that an opaque scene keeps
    // its ETag; opacity and the cutoff only where the mode reads them.
    if (m.alphaMode != AlphaMode::Opaque) out["alpha_mode"] = m.alphaMode == AlphaMode::Mask ? "mask" : "blend";
    if (m.alphaMode != AlphaMode::Opaque && m.opacity != 1) out["opacity"] = m.opacity;
    if (m.alphaMode == AlphaMode::Mask) out["alpha_cutoff"] = m.alphaCutoff;
    return out;
}

json textureJson(const Texture& t) {
    json source;
    if (auto* s = std::get_if<ImageSource>(&t.source))
        source = {{"image", hashHex(s->dataUri)}, {"bytes", hashHex(s->bytes)}};
    else if (auto* s = std::get_if<TexelSource>(&t.source))
        source = {{"texels", {{"width", s->width}, {"height", s->height}, {"rgba8", digest(s->rgba8)}}}};
    else if (auto* s = std::get_if<CheckerSource>(&t.source))
        source = {{"checker", {{"size", {s->width, s->height}}, {"cells", {s->cellsX, s->cellsY}}, {"colors", {s->color0, s->color1}}}}};
    else if (auto* s = std::get_if<UvGridSource>(&t.source))
        source = {{"uv_grid", {{"size", {s->width, s->height}}}}};
    else if (auto* s = std::get_if<EmbeddedSource>(&t.source))
        source = {{"embedded", {{"mesh", s->mesh}, {"material", s->material ? json(*s->material) : json(nullptr)}}}};
    return {{"source", source},
            {"wrap", {code(t.wrapS), code(t.wrapT)}},
            {"border_color", t.borderColor},
            {"filter", code(t.filter)},
            {"anisotropy", t.anisotropy}};
}

json meshJson(const Mesh& m) {
    json out = {{"normal_weighting", code(m.normalWeighting)}, {"crease_angle", m.creaseAngle}};
    if (auto* p = std::get_if<Primitive>(&m.source)) {
        out["primitive"] = {{"kind", code(p->kind)}, {"radius", p->radius}, {"height", p->height}, {"size", p->size},
                            {"tube", p->tube},       {"slices", p->slices}, {"stacks", p->stacks}, {"subdivisions", p->subdivisions},
                            {"caps", p->caps}};
        out["compute_normals"] = resolveMesh(m).computeNormals;
    } else if (auto* in = std::get_if<InlineMesh>(&m.source)) {
        out["inline"] = {{"positions", digest(in->positions)},
                         {"indices", digest(in->indices)},
                         {"normals", digest(in->normals)},
                         {"uvs", digest(in->uvs)},
                         {"colors", digest(in->colors)}};
        out["compute_normals"] = resolveMesh(m).computeNormals;
    } else {
        const auto& file = std::get<MeshFile>(m.source);
        json files = json::object();
        for (const auto& [name, content] : file.files) files[name] = hashHex(content);
        out["file"] = {{"format", code(file.format)}, {"data", hashHex(file.data)}, {"files", files}};
        // Whether the file has normals is known only once it is read: "as the file says".
        out["compute_normals"] = m.computeNormals ? json(*m.computeNormals) : json("file");
    }
    return out;
}

// An object as canonical text, written directly: a scene may have 100,000 of them, and building
// each as a json value (some 30 allocations) made this the slowest step of parsing such a scene.
// Keys sorted, as json's objects would have them; numbers in the shortest form that reads back.
void appendNumber(std::string& out, double v) {
    char buffer[32];
    auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
    out.append(buffer, end);
}

template <class Array> void appendNumbers(std::string& out, const Array& values) {
    out += '[';
    for (size_t i = 0; i < values.size(); ++i) {
        if (i) out += ',';
        appendNumber(out, double(values[i]));
    }
    out += ']';
}

void appendObject(std::string& out, const Scene& scene, const Object& o) {
    // Omitted is every default, "type" omitted included.
    const UvMapping& u = o.uvMapping ? *o.uvMapping : UvMapping{};
    out += o.castShadows ? "{" : "{\"cast_shadows\":false,"; // format 1.2's keys only where not the default
    out += "\"cull\":" + std::to_string(code(o.cull));
    out += ",\"material\":" + (o.material ? jsonText(json(*o.material)) : std::string("null"));
    out += ",\"mesh\":" + jsonText(json(o.mesh));
    out += ",\"name\":" + (o.name ? jsonText(json(*o.name)) : std::string("null"));
    if (!o.instances.empty()) out += ",\"instances\":\"" + digest(o.instances) + "\"";
    if (!o.receiveShadows) out += ",\"receive_shadows\":false";
    out += ",\"shading\":" + std::to_string(code(resolveShading(scene, o)));
    out += ",\"transform\":";
    appendNumbers(out, o.transform);
    out += ",\"uv_mapping\":{\"axis\":" + std::to_string(code(u.axis)) + ",\"center\":";
    if (u.center == MappingCenter::Point)
        appendNumbers(out, u.centerPoint);
    else
        out += std::to_string(code(u.center));
    out += ",\"offset\":";
    appendNumbers(out, u.offset);
    out += ",\"scale\":";
    appendNumbers(out, u.scale);
    out += ",\"type\":" + (u.typeGiven ? std::to_string(code(u.type)) : std::string("\"default\""));
    out += std::string(",\"vertex\":") + (u.perVertex ? "true" : "false") + "}";
    out += std::string(",\"visible\":") + (o.visible ? "true" : "false") + "}";
}

} // namespace

std::string canonicalSceneJson(const Scene& s) {
    json out;
    out["version"] = s.version;
    out["output"] = {{"width", s.output.width},
                     {"height", s.output.height},
                     {"samples", s.output.samples},
                     {"background", s.output.background},
                     {"channels", s.output.channels},
                     {"color_space", code(s.output.colorSpace)},
                     {"png_compression", code(s.output.pngCompression)}};
    if (s.output.bitDepth != 8) out["output"]["bit_depth"] = s.output.bitDepth; // format 1.2's, only where not the default
    // Format 1.1's buffers and views only where given, so that a version 1 scene keeps its ETag.
    if (s.severalImages() || !s.views.empty()) {
        out["output"]["buffers"] = json::array();
        for (Buffer b : s.output.buffers) out["output"]["buffers"].push_back(bufferName(b));
    }
    auto cameraJson = [](const Camera& c) {
        return json{{"type", code(c.type)},
                    {"eye", c.eye},
                    {"target", c.target},
                    {"up", c.up},
                    {"fov_y", c.fovY},
                    {"height", c.height},
                    {"near", c.near ? json(*c.near) : json("auto")},
                    {"far", c.far ? json(*c.far) : json("auto")}};
    };
    if (s.views.empty()) {
        out["camera"] = cameraJson(s.camera);
    } else {
        out["views"] = json::array();
        for (const View& v : s.views) out["views"].push_back({{"name", v.name}, {"camera", cameraJson(v.camera)}});
    }
    out["specular_model"] = code(s.specularModel);
    out["separate_specular"] = s.separateSpecular;
    out["lights"] = json::array();
    for (const Light& l : s.lights) out["lights"].push_back(lightJsonOf(l));
    out["materials"] = json::object();
    for (const auto& [name, m] : s.materials) out["materials"][name] = materialJson(m);
    out["textures"] = json::object();
    for (const auto& [name, t] : s.textures) out["textures"][name] = textureJson(t);
    out["meshes"] = json::object();
    for (const auto& [name, m] : s.meshes) out["meshes"][name] = meshJson(m);
    // The objects are spliced in where json puts the key "objects" (keys are sorted): the pattern
    // cannot occur anywhere else, since quotes inside a string are escaped.
    out["objects"] = "\x01";
    std::string text = jsonText(out);
    const std::string placeholder = "\"objects\":\"\\u0001\"";
    size_t at = text.find(placeholder);
    std::string objects = "\"objects\":[";
    objects.reserve(s.objects.size() * 200);
    for (size_t i = 0; i < s.objects.size(); ++i) {
        if (i) objects += ',';
        appendObject(objects, s, s.objects[i]);
    }
    objects += ']';
    text.replace(at, placeholder.size(), objects);
    return text;
}

} // namespace trompe
