// Meshes: inline arrays, primitives and mesh files, with their normal rules.
#include "Readers.h"
#include "Transforms.h"

#include <algorithm>

namespace trompe::parsing {

namespace {

// Reads a flat array of numbers whose length is a multiple of `group`; reports the first bad entries.
template <class T> bool readFloats(ObjectReader& r, const char* key, size_t group, size_t maxCount, std::vector<T>& out) {
    const json& v = r.get(key);
    std::string ptr = r.at(key);
    if (!v.is_array()) {
        r.problems().add(ptr, place(ptr) + " must be an array of numbers, not " + typeName(v));
        return false;
    }
    if (v.size() > maxCount) {
        r.problems().add(ptr, place(ptr) + " has " + std::to_string(v.size()) + " numbers, at most " + std::to_string(maxCount) + " allowed");
        return false;
    }
    if (v.size() % group != 0) {
        r.problems().add(ptr, place(ptr) + " has " + std::to_string(v.size()) + " numbers, not a multiple of " + std::to_string(group));
        return false;
    }
    out.resize(v.size());
    int bad = 0;
    for (size_t i = 0; i < v.size() && bad < 10; ++i) {
        const json& x = v[i];
        if (!x.is_number()) {
            r.problems().add(join(ptr, i), place(join(ptr, i)) + " must be a number, not " + typeName(x));
            ++bad;
            continue;
        }
        double d = x.get<double>();
        if (!std::isfinite(d) || std::fabs(d) > 3.0e38) {
            r.problems().add(join(ptr, i), place(join(ptr, i)) + " is " + formatNumber(d) + ", outside the range of a float");
            ++bad;
            continue;
        }
        out[i] = T(d);
    }
    return bad == 0;
}

void readInlineMesh(ObjectReader& r, InlineMesh& out) {
    Problems& p = r.problems();
    if (!r.require("positions")) return;
    if (!readFloats(r, "positions", 3, Limits::maxVertices * 3, out.positions)) return;
    for (size_t i = 0; i < out.positions.size(); ++i)
        if (std::fabs(out.positions[i]) > Limits::maxLength) {
            std::string at = join(r.at("positions"), std::to_string(i));
            p.add(at, place(at) + " is " + formatNumber(out.positions[i]) + ", beyond ±1e30 (the GPU renders in float)");
            return;
        }
    size_t count = out.positions.size() / 3;
    if (count == 0) {
        p.add(r.at("positions"), place(r.at("positions")) + " is empty: a mesh needs at least one triangle");
        return;
    }
    if (r.has("indices")) {
        const json& v = r.get("indices");
        std::string ptr = r.at("indices");
        if (!v.is_array()) {
            p.add(ptr, place(ptr) + " must be an array of integers, not " + typeName(v));
        } else if (v.size() > Limits::maxIndices) {
            p.add(ptr, place(ptr) + " has " + std::to_string(v.size()) + " entries, at most " + std::to_string(Limits::maxIndices) + " allowed");
        } else if (v.size() % 3 != 0 || v.empty()) {
            p.add(ptr, place(ptr) + " has " + std::to_string(v.size()) + " entries, must be a non-zero multiple of 3 (triangles)");
        } else {
            out.indices.resize(v.size());
            int bad = 0;
            for (size_t i = 0; i < v.size() && bad < 10; ++i) {
                const json& x = v[i];
                std::string at = join(ptr, i);
                if (!x.is_number() || !isInteger(x) || x.get<double>() < 0) {
                    p.add(at, place(at) + " must be a non-negative integer");
                    ++bad;
                } else if (x.get<double>() >= double(count)) {
                    p.add(at, place(ptr) + ": index " + formatNumber(x.get<double>()) + " out of range (vertex count " + std::to_string(count) + ")");
                    ++bad;
                } else {
                    out.indices[i] = uint32_t(x.get<double>());
                }
            }
        }
    } else if (count % 3 != 0) {
        p.add(r.at("positions"),
              place(r.at("positions")) + ": without indices the vertex count must be a multiple of 3 (a triangle list), not " + std::to_string(count));
    }
    if (r.has("normals") && readFloats(r, "normals", 3, Limits::maxVertices * 3, out.normals)) {
        if (out.normals.size() != out.positions.size()) {
            p.add(r.at("normals"),
                  place(r.at("normals")) + " has " + std::to_string(out.normals.size() / 3) + " normals for " + std::to_string(count) + " vertices");
        } else {
            int bad = 0;
            for (size_t i = 0; i < count && bad < 10; ++i) {
                Vec3 n{out.normals[3 * i], out.normals[3 * i + 1], out.normals[3 * i + 2]};
                double l = length(n);
                if (!(l > 1e-30) || !std::isfinite(l)) {
                    p.add(join(r.at("normals"), 3 * i), place(r.at("normals")) + ": normal " + std::to_string(i) + " is zero");
                    ++bad;
                    continue;
                }
                for (int k = 0; k < 3; ++k) out.normals[3 * i + k] = float(n[k] / l);
            }
        }
    }
    if (r.has("uvs") && readFloats(r, "uvs", 2, Limits::maxVertices * 2, out.uvs) && out.uvs.size() / 2 != count)
        p.add(r.at("uvs"), place(r.at("uvs")) + " has " + std::to_string(out.uvs.size() / 2) + " uv pairs for " + std::to_string(count) + " vertices");
    if (r.has("colors")) {
        std::vector<float> colors;
        if (readFloats(r, "colors", 1, Limits::maxVertices * 4, colors)) {
            size_t components = colors.size() == 3 * count ? 3 : colors.size() == 4 * count ? 4 : 0;
            if (components == 0) {
                p.add(r.at("colors"), place(r.at("colors")) + " has " + std::to_string(colors.size()) + " numbers; RGB or RGBA for " + std::to_string(count) +
                                          " vertices needs " + std::to_string(3 * count) + " or " + std::to_string(4 * count));
            } else {
                auto bad = std::find_if(colors.begin(), colors.end(), [](float c) { return c < 0 || c > 1; });
                if (bad != colors.end()) {
                    size_t i = size_t(bad - colors.begin());
                    p.add(join(r.at("colors"), i), place(join(r.at("colors"), i)) + " is " + formatNumber(*bad) + ", must be in [0, 1]");
                } else {
                    out.colors.resize(4 * count);
                    for (size_t i = 0; i < count; ++i)
                        for (size_t k = 0; k < 4; ++k) out.colors[4 * i + k] = k < components ? colors[components * i + k] : 1.0f;
                }
            }
        }
    }
}

void readPrimitive(Problems& p, const json& v, const std::string& ptr, Primitive& out) {
    if (!ObjectReader::readEnum<PrimitiveKind>(p, v["primitive"], join(ptr, "primitive"), out.kind,
                                               {{"sphere", PrimitiveKind::Sphere},
                                                {"cylinder", PrimitiveKind::Cylinder},
                                                {"cone", PrimitiveKind::Cone},
                                                {"cube", PrimitiveKind::Cube},
                                                {"plane", PrimitiveKind::Plane},
                                                {"torus", PrimitiveKind::Torus},
                                                {"house", PrimitiveKind::House}}))
        return;
    auto reader = [&]() {
        switch (out.kind) {
        case PrimitiveKind::Sphere:
            return ObjectReader(p, v, ptr, {"primitive", "radius", "slices", "stacks", "compute_normals", "normal_weighting", "crease_angle"});
        case PrimitiveKind::Cylinder:
        case PrimitiveKind::Cone:
            return ObjectReader(p, v, ptr, {"primitive", "radius", "height", "slices", "caps", "compute_normals", "normal_weighting", "crease_angle"});
        case PrimitiveKind::Cube:
            return ObjectReader(p, v, ptr, {"primitive", "size", "compute_normals", "normal_weighting", "crease_angle"});
        case PrimitiveKind::Plane:
            return ObjectReader(p, v, ptr, {"primitive", "size", "subdivisions", "compute_normals", "normal_weighting", "crease_angle"});
        case PrimitiveKind::Torus:
            return ObjectReader(p, v, ptr, {"primitive", "radius", "tube", "slices", "stacks", "compute_normals", "normal_weighting", "crease_angle"});
        case PrimitiveKind::House:
            return ObjectReader(p, v, ptr, {"primitive", "compute_normals", "normal_weighting", "crease_angle"});
        }
        return ObjectReader(p, v, ptr, {});
    };
    ObjectReader r = reader();
    for (auto [key, length] : {std::pair{"radius", &out.radius}, {"height", &out.height}, {"size", &out.size}, {"tube", &out.tube}})
        r.number(key, *length, Limits::minLength, Limits::maxLength);
    r.integer("slices", out.slices, 3, Limits::maxSlices);
    r.integer("stacks", out.stacks, out.kind == PrimitiveKind::Torus ? 3 : 2, Limits::maxStacks);
    r.integer("subdivisions", out.subdivisions, 1, Limits::maxSubdivisions);
    r.boolean("caps", out.caps);
}

} // namespace

void readMesh(Problems& p, const json& v, const std::string& ptr, Mesh& out) {
    if (!v.is_object()) {
        ObjectReader notAnObject(p, v, ptr, {}); // reports what v is instead
        return;
    }
    if (v.contains("primitive")) {
        Primitive prim;
        readPrimitive(p, v, ptr, prim);
        out.source = prim;
    } else if (v.contains("format") || v.contains("data")) {
        ObjectReader r(p, v, ptr, {"format", "data", "files", "compute_normals", "normal_weighting", "crease_angle"});
        MeshFile file;
        // The file's content is read and checked when the scene is rendered (assets/MeshImport).
        if (r.require("format"))
            r.enumeration<MeshFileFormat>(
                "format", file.format,
                {{"obj", MeshFileFormat::Obj}, {"gltf", MeshFileFormat::Gltf}, {"ply", MeshFileFormat::Ply}, {"stl", MeshFileFormat::Stl}});
        if (r.require("data")) r.string("data", file.data);
        if (r.has("files")) {
            const json& files = r.get("files");
            if (file.format != MeshFileFormat::Obj) {
                p.add(r.at("files"), place(r.at("files")) + " is for obj files only (a .glb embeds its buffers and images)");
            } else if (!files.is_object()) {
                p.add(r.at("files"), place(r.at("files")) + " must be an object of file names to contents, not " + std::string(typeName(files)));
            } else if (files.size() > size_t(Limits::maxMeshFiles)) {
                p.add(r.at("files"),
                      place(r.at("files")) + ": " + std::to_string(files.size()) + " files, at most " + std::to_string(Limits::maxMeshFiles) + " allowed");
            } else {
                for (auto& [name, content] : files.items()) {
                    std::string at = join(r.at("files"), name);
                    if (name.empty())
                        p.add(at, place(at) + ": a file name must not be empty");
                    else if (!content.is_string())
                        p.add(at, place(at) + " must be a string (a data URI or the file's text), not " + std::string(typeName(content)));
                    else
                        file.files[name] = content.get<std::string>();
                }
            }
        }
        out.source = std::move(file);
    } else {
        ObjectReader r(p, v, ptr, {"positions", "indices", "normals", "uvs", "colors", "compute_normals", "normal_weighting", "crease_angle"});
        InlineMesh mesh;
        readInlineMesh(r, mesh);
        out.source = std::move(mesh);
    }
    // The keys every kind of mesh shares; unknown keys were reported above.
    ObjectReader shared(p, json::object(), ptr, {});
    if (v.contains("compute_normals")) {
        const json& c = v["compute_normals"];
        if (!c.is_boolean())
            p.add(join(ptr, "compute_normals"), place(join(ptr, "compute_normals")) + " must be true or false, not " + typeName(c));
        else
            out.computeNormals = c.get<bool>();
    }
    if (v.contains("normal_weighting"))
        ObjectReader::readEnum<NormalWeighting>(p, v["normal_weighting"], join(ptr, "normal_weighting"), out.normalWeighting,
                                                {{"uniform", NormalWeighting::Uniform}, {"area", NormalWeighting::Area}, {"angle", NormalWeighting::Angle}});
    if (v.contains("crease_angle")) shared.readNumber(v["crease_angle"], join(ptr, "crease_angle"), out.creaseAngle, 0, 180, false);
}

} // namespace trompe::parsing
