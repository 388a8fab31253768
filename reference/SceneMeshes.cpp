#include "SceneMeshes.h"
#include "Primitives.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <variant>

namespace trompe::reference {

namespace {

// A primitive by the reference's tessellation, its doubles rounded to float as a vertex buffer.
SceneMesh primitiveMesh(const Primitive& primitive) {
    RefMesh ref = tessellate(primitive);
    SceneMesh d;
    for (size_t v = 0; v < ref.positions.size(); ++v) {
        for (int k = 0; k < 3; ++k) d.positions.push_back(float(ref.positions[v][k])), d.normals.push_back(float(ref.normals[v][k]));
        if (!ref.uvs.empty()) d.uvs.push_back(float(ref.uvs[v].x)), d.uvs.push_back(float(ref.uvs[v].y));
    }
    d.indices = std::move(ref.indices);
    for (int k = 0; k < 3; ++k) d.boundsMin[k] = INFINITY, d.boundsMax[k] = -INFINITY;
    for (const glm::dvec3& q : ref.positions)
        for (int k = 0; k < 3; ++k)
            d.boundsMin[k] = std::min(d.boundsMin[k], double(float(q[k]))), d.boundsMax[k] = std::max(d.boundsMax[k], double(float(q[k])));
    return d;
}

// An inline mesh's arrays as given, recentred on its bounding box in double first (the format's
// objects paragraph puts the local origin there: positions at 10⁶ keep float precision relative to
// the mesh); no indices: one triangle per three vertices.
SceneMesh inlineMesh(const InlineMesh& in) {
    SceneMesh d;
    std::array<double, 3> lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < in.positions.size(); ++i) lo[i % 3] = std::min(lo[i % 3], in.positions[i]), hi[i % 3] = std::max(hi[i % 3], in.positions[i]);
    for (int k = 0; k < 3; ++k) d.origin[k] = (lo[k] + hi[k]) / 2;
    d.positions.resize(in.positions.size());
    for (size_t i = 0; i < in.positions.size(); ++i) d.positions[i] = float(in.positions[i] - d.origin[i % 3]);
    d.normals = in.normals;
    d.uvs = in.uvs;
    d.colors = in.colors;
    d.indices = in.indices;
    if (d.indices.empty()) {
        d.indices.resize(d.vertexCount());
        for (size_t i = 0; i < d.indices.size(); ++i) d.indices[i] = uint32_t(i);
    }
    d.boundsMin = {HUGE_VAL, HUGE_VAL, HUGE_VAL};
    d.boundsMax = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < d.positions.size(); i += 3)
        for (int k = 0; k < 3; ++k)
            d.boundsMin[k] = std::min(d.boundsMin[k], double(d.positions[i + k])), d.boundsMax[k] = std::max(d.boundsMax[k], double(d.positions[i + k]));
    if (d.positions.empty()) d.boundsMin = d.boundsMax = {0, 0, 0};
    return d;
}

// compute_normals by the reference's own rule (cornerNormals): a vertex per triangle corner.
SceneMesh withCornerNormals(const SceneMesh& in, const Mesh& mesh) {
    std::vector<glm::dvec3> normals = cornerNormals(in.positions, in.indices, mesh.normalWeighting, mesh.creaseAngle);
    SceneMesh d;
    d.origin = in.origin, d.boundsMin = in.boundsMin, d.boundsMax = in.boundsMax;
    for (size_t corner = 0; corner < in.indices.size(); ++corner) {
        size_t v = in.indices[corner];
        d.positions.insert(d.positions.end(), in.positions.begin() + 3 * v, in.positions.begin() + 3 * v + 3);
        for (int k = 0; k < 3; ++k) d.normals.push_back(float(normals[corner][k]));
        if (!in.uvs.empty()) d.uvs.insert(d.uvs.end(), in.uvs.begin() + 2 * v, in.uvs.begin() + 2 * v + 2);
        if (!in.colors.empty()) d.colors.insert(d.colors.end(), in.colors.begin() + 4 * v, in.colors.begin() + 4 * v + 4);
        d.indices.push_back(uint32_t(corner));
    }
    return d;
}

} // namespace

SceneMeshes meshesOf(const Scene& scene, const ResolvedScene& resolved) {
    SceneMeshes meshes;
    for (const Object& object : scene.objects) {
        if (!object.visible || meshes.count(object.mesh)) continue;
        const Mesh& mesh = scene.meshes.at(object.mesh);
        auto* primitive = std::get_if<Primitive>(&mesh.source);
        auto* arrays = std::get_if<InlineMesh>(&mesh.source);
        assert(primitive || arrays || !"mesh files are imported as inline meshes before rendering");
        SceneMesh data = primitive ? primitiveMesh(*primitive) : inlineMesh(*arrays);
        meshes.emplace(object.mesh, resolved.meshes.at(object.mesh).computeNormals ? withCornerNormals(data, mesh) : std::move(data));
    }
    return meshes;
}

} // namespace trompe::reference
