#include "Resolve.h"

#include <set>
#include <string_view>

namespace trompe {

namespace {

size_t primitiveTriangles(const Primitive& prim) {
    const size_t slices = size_t(prim.slices), stacks = size_t(prim.stacks), n = size_t(prim.subdivisions);
    switch (prim.kind) {
    case PrimitiveKind::Sphere:
        return 2 * slices * stacks - 2 * slices;
    case PrimitiveKind::Cylinder:
        return 2 * slices + (prim.caps ? 2 * slices : 0);
    case PrimitiveKind::Cone:
        return slices + (prim.caps ? slices : 0);
    case PrimitiveKind::Cube:
        return 12;
    case PrimitiveKind::Plane:
        return 2 * n * n;
    case PrimitiveKind::Torus:
        return 2 * slices * stacks;
    case PrimitiveKind::House:
        return 16; // the format's list: 9 faces, 7 quads and 2 gables
    }
    return 0;
}

} // namespace

ResolvedMesh resolveMesh(const Mesh& mesh) {
    ResolvedMesh r;
    if (auto* prim = std::get_if<Primitive>(&mesh.source)) {
        r.hasNormals = true;
        r.hasUvs = prim->kind != PrimitiveKind::House; // the house has no natural uvs
        r.triangles = primitiveTriangles(*prim);
    } else if (auto* in = std::get_if<InlineMesh>(&mesh.source)) {
        r.hasNormals = !in->normals.empty();
        r.hasUvs = !in->uvs.empty();
        r.triangles = (in->indices.empty() ? in->positions.size() / 3 : in->indices.size()) / 3;
    } else {
        r.file = true;
    }
    r.computeNormals = mesh.computeNormals.value_or(!r.file && !r.hasNormals);
    return r;
}

ResolvedMaterial resolveMaterial(const Material& m) {
    ResolvedMaterial r;
    r.ambient = m.ambient.value_or(m.diffuse);
    r.toonShadow = m.toon.shadow.value_or(Vec3{m.diffuse[0] * 0.4, m.diffuse[1] * 0.4, m.diffuse[2] * 0.4});
    return r;
}

ShadingMode resolveShading(const Scene& scene, const Object& object) {
    return object.shading.value_or(scene.shading);
}

size_t visibleTriangles(const Scene& scene) {
    size_t triangles = 0;
    std::set<std::string_view> counted;
    for (const Object& object : scene.objects) {
        auto mesh = scene.meshes.find(object.mesh);
        if (!object.visible || mesh == scene.meshes.end()) continue;
        // Format 1.2: an instanced object's triangles count once per instance.
        if (!object.instances.empty())
            triangles += resolveMesh(mesh->second).triangles * object.instances.size();
        else if (counted.insert(object.mesh).second)
            triangles += resolveMesh(mesh->second).triangles;
    }
    return triangles;
}

ResolvedScene resolve(const Scene& scene) {
    ResolvedScene r;
    for (const auto& [name, mesh] : scene.meshes) r.meshes.emplace(name, resolveMesh(mesh));
    for (const auto& [name, material] : scene.materials) r.materials.emplace(name, resolveMaterial(material));
    r.defaultMaterial = resolveMaterial(Material{});
    r.objects.reserve(scene.objects.size());
    r.visibleTriangles = visibleTriangles(scene);
    for (const Object& object : scene.objects) {
        ResolvedObject o;
        o.shading = resolveShading(scene, object);
        o.material = &scene.materialOf(object);
        auto named = object.material ? r.materials.find(*object.material) : r.materials.end();
        o.materialDefaults = named != r.materials.end() ? named->second : r.defaultMaterial;
        o.textured = o.material->texture.has_value() && o.shading != ShadingMode::Normals;
        if (object.uvMapping) o.uvMapping = *object.uvMapping;
        auto mesh = r.meshes.find(object.mesh);
        const bool hasUvs = mesh != r.meshes.end() && mesh->second.hasUvs;
        if (!o.uvMapping.typeGiven) o.uvMapping.type = hasUvs ? UvMappingType::Given : UvMappingType::Spherical;
        r.objects.push_back(o);
    }
    return r;
}

} // namespace trompe
