#include "Frame.h"

#include <algorithm>
#include <cmath>

namespace trompe::reference {

namespace {

// SCENE-FORMAT.md, objects: "applied as T·R·S" (the parser's matrix, column-major as GL), "normals
// use the inverse transpose; a negative determinant flips which side is front"; format 1.2's
// instances: "drawn once per instance, in array order, with that instance's transform" (each its own
// model, normal matrix and mirroring).
FrameObject placed(size_t index, size_t instance, size_t placement, const Object& object, const SceneMesh& mesh) {
    const Mat4& m = object.transformOf(instance);
    glm::dmat4 transform;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) transform[c][r] = m[size_t(c) * 4 + size_t(r)];
    glm::dmat4 local(1.0);
    local[3] = glm::dvec4(mesh.origin[0], mesh.origin[1], mesh.origin[2], 1.0);
    glm::dmat3 linear(transform);
    return {index, instance, placement, &mesh, transform * local, glm::transpose(glm::inverse(linear)), glm::determinant(linear) < 0};
}

// The camera's near/far "auto": "over the 8 transformed bounding-box corners of every visible
// object" (format 1.2: of every instance, each counting as an object), "with z = view depth,
// far = z_max + 0.01·|z_max| and near = z_min − 0.01·|z_min| (perspective: at least far/10⁴); where
// near = far both widen by 0.01·max(1, |z|); with nothing visible, or far ≤ 0 in perspective, only
// the background".
void setDepthRange(Frame& f, const Camera& camera, const RayCamera& cam) {
    bool perspective = camera.type == CameraType::Perspective;
    double zMin = INFINITY, zMax = -INFINITY;
    for (const FrameObject& o : f.objects)
        for (int corner = 0; corner < 8; ++corner) {
            glm::dvec3 q(corner & 1 ? o.mesh->boundsMax[0] : o.mesh->boundsMin[0], corner & 2 ? o.mesh->boundsMax[1] : o.mesh->boundsMin[1],
                         corner & 4 ? o.mesh->boundsMax[2] : o.mesh->boundsMin[2]);
            // The view depth, with the eye subtracted from the translation first (large offsets cancel).
            glm::dvec3 fromEye = glm::dmat3(o.model) * q + (glm::dvec3(o.model[3]) - cam.eye);
            double z = glm::dot(fromEye, cam.forward);
            zMin = std::min(zMin, z), zMax = std::max(zMax, z);
        }
    bool haveAuto = !f.objects.empty();
    double near = zMin - 0.01 * std::fabs(zMin), far = zMax + 0.01 * std::fabs(zMax);
    if (haveAuto && perspective && far <= 0) haveAuto = false;
    if (haveAuto && perspective) near = std::max(near, far / 1e4);
    if (haveAuto && near >= far) {
        double widen = 0.01 * std::max(1.0, std::fabs(near));
        near -= widen, far += widen;
        if (perspective) near = std::max(near, far / 1e4);
    }
    f.near = camera.near ? *camera.near : near;
    f.far = camera.far ? *camera.far : far;
    f.drawNothing = f.objects.empty() || ((!camera.near || !camera.far) && !haveAuto) || !(f.near < f.far) || (perspective && !(f.near > 0));
}

} // namespace

Frame frameOf(const Scene& scene, const RayCamera& camera, const SceneMeshes& meshes) {
    Frame f;
    for (size_t k = 0; k < scene.objects.size(); ++k) {
        const Object& object = scene.objects[k];
        if (!object.visible) continue;
        f.instanced = f.instanced || !object.instances.empty();
        const SceneMesh& mesh = meshes.at(object.mesh);
        for (size_t i = 0; i < object.instanceCount(); ++i) f.objects.push_back(placed(k, i, f.objects.size(), object, mesh));
    }
    setDepthRange(f, scene.camera, camera);
    return f;
}

} // namespace trompe::reference
