#include "Texturing.h"

#include "renderer/UvMapping.h"

#include <cmath>

namespace trompe::gl {

namespace {

Texturing texturingOf(const ResolvedObject& object, bool textured) {
    Texturing t;
    t.textured = textured;
    t.mapping = object.uvMapping;
    const bool given = t.mapping.type == UvMappingType::Given;
    const bool needsFace = t.mapping.type == UvMappingType::Box || t.mapping.type == UvMappingType::Cylindrical;
    VertexLayout& layout = t.layout;
    if (t.textured) {
        t.fragment = !given && !t.mapping.perVertex;
        if (given) layout.uvs = UvSource::Given;
        if (!given && t.mapping.perVertex) {
            layout.uvs = UvSource::Corners;
            layout.mapping = t.mapping.type, layout.axis = t.mapping.axis, layout.center = t.mapping.center, layout.centerPoint = t.mapping.centerPoint;
        }
    }
    layout.faceAttributes = object.shading == ShadingMode::Flat || (t.textured && !given && (needsFace || t.mapping.perVertex));
    return t;
}

} // namespace

Texturing texturingOf(const ResolvedObject& object) {
    return texturingOf(object, object.textured);
}

Texturing uvTexturingOf(const ResolvedObject& object) {
    return texturingOf(object, true);
}

bool isMinified(const ResolvedScene& resolved, const std::vector<Texturing>& texturingOf, const FramePlan& plan, const std::string& name,
                const TextureTexels& texels, int width, int height) {
    glm::dmat4 viewProjection = plan.projection * plan.viewRotation;
    for (const PlannedObject& o : plan.objects) {
        if (resolved.objects[o.index].material->texture != name) continue;
        const Texturing& t = texturingOf[o.index];
        if (!t.textured) continue;
        const MeshData& mesh = *o.mesh;
        MappingFrame frame = mappingFrameOf(t.mapping, mesh);
        glm::dmat4 toClip = viewProjection * o.modelFromEye;
        double texelScale = texels.width * std::fabs(t.mapping.scale[0]) * texels.height * std::fabs(t.mapping.scale[1]);
        for (size_t tri = 0; tri < mesh.triangleCount(); ++tri) {
            glm::dvec2 screen[3], uv[3];
            glm::dvec3 p[3];
            for (int c = 0; c < 3; ++c) {
                size_t v = mesh.indices[3 * tri + c];
                p[c] = {mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]};
            }
            glm::dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
            for (int c = 0; c < 3; ++c) {
                glm::dvec4 clip = toClip * glm::dvec4(p[c], 1.0);
                if (clip.w <= 1e-12) return true;
                screen[c] = {(clip.x / clip.w + 1) * width / 2, (clip.y / clip.w + 1) * height / 2};
                size_t v = mesh.indices[3 * tri + c];
                if (t.mapping.type == UvMappingType::Given) {
                    uv[c] = {mesh.uvs[2 * v], mesh.uvs[2 * v + 1]};
                } else {
                    auto m = mapUv(t.mapping, frame, {p[c].x + mesh.origin[0], p[c].y + mesh.origin[1], p[c].z + mesh.origin[2]}, {n.x, n.y, n.z});
                    uv[c] = {m[0], m[1]};
                }
            }
            auto area = [](const glm::dvec2* q) { return std::fabs((q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[2].x - q[0].x) * (q[1].y - q[0].y)) / 2; };
            if (area(uv) * texelScale > area(screen)) return true;
        }
    }
    return false;
}

} // namespace trompe::gl
