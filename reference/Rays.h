// Stage 1, camera rays: the camera's basis and the ray through a point of the image, in world space.
#pragma once

#include "protocol/Scene.h"

#include <glm/glm.hpp>

namespace trompe::reference {

inline glm::dvec3 vec(const Vec3& v) {
    return {v[0], v[1], v[2]};
}

// The camera as rays need it (trompe::Camera is the format's; this is its orthonormal basis).
struct RayCamera {
    glm::dvec3 eye, forward, right, up;
    bool orthographic;
    double halfHeight, halfWidth; // tan(fov/2)-scaled (perspective) or world units (orthographic)
};

RayCamera cameraOf(const Scene& scene, const Camera& camera);
// The scene's own camera (render() has already put a view's camera there).
RayCamera cameraOf(const Scene& scene);

struct Ray {
    glm::dvec3 origin, direction;
};

// The ray through (ndcX, ndcY) in [−1, 1]²; unit direction.
Ray rayThrough(const RayCamera& c, double ndcX, double ndcY);

// The ray through the point (i + ½ + dx, j + ½ + dy), in pixels from the top left, of a W×H image.
inline Ray pixelRay(const RayCamera& c, int i, int j, double dx, double dy, int W, int H) {
    return rayThrough(c, (2.0 * (i + dx) + 1) / W - 1, 1 - (2.0 * (j + dy) + 1) / H);
}

} // namespace trompe::reference
