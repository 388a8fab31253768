#include "Rays.h"

#include <cmath>

namespace trompe::reference {

RayCamera cameraOf(const Scene& scene, const Camera& camera) {
    RayCamera c;
    c.eye = vec(camera.eye);
    c.forward = glm::normalize(vec(camera.target) - c.eye);
    c.right = glm::normalize(glm::cross(c.forward, vec(camera.up)));
    c.up = glm::cross(c.right, c.forward);
    c.orthographic = camera.type == CameraType::Orthographic;
    double aspect = double(scene.output.width) / scene.output.height;
    c.halfHeight = c.orthographic ? camera.height / 2 : std::tan(camera.fovY * M_PI / 360.0);
    c.halfWidth = c.halfHeight * aspect;
    return c;
}

RayCamera cameraOf(const Scene& scene) {
    return cameraOf(scene, scene.camera);
}

Ray rayThrough(const RayCamera& c, double ndcX, double ndcY) {
    if (c.orthographic) return {c.eye + c.right * (ndcX * c.halfWidth) + c.up * (ndcY * c.halfHeight), c.forward};
    return {c.eye, glm::normalize(c.forward + c.right * (ndcX * c.halfWidth) + c.up * (ndcY * c.halfHeight))};
}

} // namespace trompe::reference
