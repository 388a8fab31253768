#include "WorldMesh.h"
#include "Texturing.h"

#include <array>
#include <variant>

namespace trompe::reference {

using glm::dvec3;
using glm::dvec4;

namespace {

// Positions, normals and vertex colours in world space, from the reference's own mesh data.
void placeVertices(WorldMesh& m, const Scene& scene, const FrameObject& o) {
    const SceneMesh& data = *o.mesh;
    const Material& material = scene.materialOf(scene.objects[o.index]);
    bool useColors = !data.colors.empty() && material.vertexColors == VertexColors::Multiply;
    bool useAlpha = useColors && material.alphaMode != AlphaMode::Opaque;
    for (size_t v = 0; v < data.vertexCount(); ++v) {
        dvec3 p(data.positions[3 * v], data.positions[3 * v + 1], data.positions[3 * v + 2]);
        dvec3 n(data.normals[3 * v], data.normals[3 * v + 1], data.normals[3 * v + 2]);
        m.positions.push_back(dvec3(o.model * dvec4(p, 1.0)));
        m.normals.push_back(glm::normalize(o.normalMatrix * n));
        m.colors.push_back(useColors ? dvec3(data.colors[4 * v], data.colors[4 * v + 1], data.colors[4 * v + 2]) : dvec3(1.0));
        if (useAlpha) m.alphas.push_back(data.colors[4 * v + 3]);
    }
    m.indices = data.indices;
}

// The per-triangle choices (box face, cylinder cap) by the geometric normal: ties; and where the
// mapping is evaluated per vertex (or uvs are given), each corner's (u, v).
void mapCorners(WorldMesh& m, const SceneMesh& data) {
    bool given = m.mapping.type == UvMappingType::Given;
    auto objectNormal = [&](const uint32_t* idx) {
        return glm::cross(m.objectPositions[idx[1]] - m.objectPositions[idx[0]], m.objectPositions[idx[2]] - m.objectPositions[idx[0]]);
    };
    if (m.mapping.type == UvMappingType::Box || m.mapping.type == UvMappingType::Cylindrical)
        for (size_t t = 0; t < data.triangleCount(); ++t) m.mappingTie.push_back(mappingTie(m.mapping, objectNormal(&data.indices[3 * t])));
    if (!given && !m.mapping.perVertex) return;
    for (size_t t = 0; t < data.triangleCount(); ++t) {
        const uint32_t* idx = &data.indices[3 * t];
        dvec3 n = objectNormal(idx);
        for (int k = 0; k < 3; ++k) {
            // `given` on a mesh without uvs is a 422 before any render (protocol/README.md):
            // (0, 0) only keeps the reference total.
            std::array<double, 2> uv{0, 0};
            if (given && !data.uvs.empty()) uv = {data.uvs[2 * size_t(idx[k])], data.uvs[2 * size_t(idx[k]) + 1]};
            if (!given) {
                glm::dvec2 w = referenceUv(m.mapping, m.frame, m.objectPositions[idx[k]] + m.origin, n);
                uv = {w.x, w.y};
            }
            m.cornerUvs.insert(m.cornerUvs.end(), {uv[0], uv[1]});
        }
    }
}

// The object's mapping in effect and its frame (Mapping.cpp, not the product's UvMapping).
void attachMapping(WorldMesh& m, const ResolvedObject& object, const SceneMesh& data) {
    m.mapped = true;
    m.mapping = object.uvMapping;
    m.origin = dvec3(data.origin[0], data.origin[1], data.origin[2]);
    std::vector<dvec3> objectSpace;
    for (size_t v = 0; v < data.vertexCount(); ++v) {
        m.objectPositions.push_back({data.positions[3 * v], data.positions[3 * v + 1], data.positions[3 * v + 2]});
        objectSpace.push_back(m.objectPositions.back() + m.origin);
    }
    m.frame = referenceFrame(m.mapping, objectSpace, data.indices);
    mapCorners(m, data);
}

// The object's texture; one that does not decode leaves the object untextured, as the product's
// upload stage does.
void attachTexture(WorldMesh& m, const Scene& scene, const ResolvedObject& object, TexelCache& texels) {
    const std::string& name = *object.material->texture;
    auto found = texels.find(name);
    if (found == texels.end()) {
        auto decoded = texelsOf(scene.textures.at(name));
        if (decoded) found = texels.emplace(name, std::move(decoded).value()).first;
    }
    if (found == texels.end()) return;
    m.texture = &scene.textures.at(name);
    m.texels = &found->second;
}

} // namespace

WorldMesh worldMeshOf(const Scene& scene, const ResolvedScene& resolved, const FrameObject& o, bool analyticSpheres, TexelCache& texels) {
    WorldMesh m;
    m.object = o.index;
    m.instance = o.instance;
    m.placement = o.placement;
    m.model = o.model;
    m.inverseModel = glm::inverse(o.model);
    m.normalMatrix = o.normalMatrix;
    m.mirrored = o.mirrored;
    m.cull = scene.objects[o.index].cull;
    const Mesh& mesh = scene.meshes.at(scene.objects[o.index].mesh);
    if (auto* prim = std::get_if<Primitive>(&mesh.source); prim && prim->kind == PrimitiveKind::Sphere && analyticSpheres) {
        m.analyticSphere = true;
        m.radius = prim->radius;
    }
    placeVertices(m, scene, o);
    const ResolvedObject& object = resolved.objects[o.index];
    if (object.textured) attachTexture(m, scene, object, texels);
    // Format 1.2's uv buffer shows the mapping of untextured objects too.
    if (m.texture || scene.output.wants(Buffer::Uv)) attachMapping(m, object, *o.mesh);
    return m;
}

} // namespace trompe::reference
