// The scene with every default written out, as canonical JSON: what the ETag hashes, so that two
// spellings of one scene (a default omitted or written, 512 or 512.0, any key order) agree.
#include "SceneParser.h"

#include "Hash.h"

#include <nlohmann/json.hpp>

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

json materialJson(const Material& m) {
    Vec3 shadow = m.toon.shadow.value_or(Vec3{m.diffuse[0] * 0.4, m.diffuse[1] * 0.4, m.diffuse[2] * 0.4});
    return {{"diffuse", m.diffuse},
            {"ambient", m.ambientColor()},
            {"specular", m.specular},
            {"shininess", m.shininess},
            {"emission", m.emission},
            {"texture", m.texture ? json(*m.texture) : json(nullptr)},
            {"combine", code(m.combine)},
            {"blend_color", m.blendColor},
            {"vertex_colors", code(m.vertexColors)},
            {"toon",
             {{"shadow", shadow},
              {"threshold", m.toon.threshold},
              {"highlight", m.toon.highlight},
              {"highlight_threshold", m.toon.highlightThreshold},
              {"outline", m.toon.outline},
              {"outline_width", m.toon.outlineWidth}}}};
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
        out["compute_normals"] = m.computeNormals.value_or(false); // primitives have normals
    } else if (auto* in = std::get_if<InlineMesh>(&m.source)) {
        out["inline"] = {{"positions", digest(in->positions)},
                         {"indices", digest(in->indices)},
                         {"normals", digest(in->normals)},
                         {"uvs", digest(in->uvs)},
                         {"colors", digest(in->colors)}};
        out["compute_normals"] = m.computeNormals.value_or(in->normals.empty());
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

json objectJson(const Scene& scene, const Object& o) {
    // Omitted is every default, "type" omitted included.
    const UvMapping& u = o.uvMapping ? *o.uvMapping : UvMapping{};
    json mapping = {{"type", u.typeGiven ? json(code(u.type)) : json("default")},
                    {"axis", code(u.axis)},
                    {"center", u.center == MappingCenter::Point ? json(u.centerPoint) : json(code(u.center))},
                    {"vertex", u.perVertex},
                    {"scale", u.scale},
                    {"offset", u.offset}};
    return {{"mesh", o.mesh},           {"material", o.material ? json(*o.material) : json(nullptr)},
            {"transform", o.transform}, {"shading", code(scene.shadingOf(o))},
            {"uv_mapping", mapping},    {"cull", code(o.cull)},
            {"visible", o.visible}};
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
    const Camera& c = s.camera;
    out["camera"] = {{"type", code(c.type)},
                     {"eye", c.eye},
                     {"target", c.target},
                     {"up", c.up},
                     {"fov_y", c.fovY},
                     {"height", c.height},
                     {"near", c.near ? json(*c.near) : json("auto")},
                     {"far", c.far ? json(*c.far) : json("auto")}};
    out["specular_model"] = code(s.specularModel);
    out["separate_specular"] = s.separateSpecular;
    out["lights"] = json::array();
    for (const Light& l : s.lights) out["lights"].push_back(lightJson(l));
    out["materials"] = json::object();
    for (const auto& [name, m] : s.materials) out["materials"][name] = materialJson(m);
    out["textures"] = json::object();
    for (const auto& [name, t] : s.textures) out["textures"][name] = textureJson(t);
    out["meshes"] = json::object();
    for (const auto& [name, m] : s.meshes) out["meshes"][name] = meshJson(m);
    out["objects"] = json::array();
    for (const Object& o : s.objects) out["objects"].push_back(objectJson(s, o));
    return out.dump();
}

} // namespace trompe
