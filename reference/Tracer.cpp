#include "Tracer.h"

namespace trompe::reference {

Sample Tracer::sample(int i, int j, double dx, double dy) const {
    const Vec4& bg = scene.output.background;
    Sample s;
    s.color = glm::dvec4(bg[0], bg[1], bg[2], bg[3]);
    if (frame.drawNothing) return s;
    Ray ray = pixelRay(camera, i, j, dx, dy, scene.output.width, scene.output.height);
    // An orthographic view sees what lies between near and far, behind the eye too (auto near is
    // negative where a box corner is behind it): its rays start behind near, the clip range decides.
    if (camera.orthographic && frame.near < 0) ray.origin += camera.forward * (2 * frame.near);
    Hit hit = nearestHit(ray, world, grid, i, j, {camera.eye, camera.forward, frame.near, frame.far});
    if (!hit.mesh) return s;
    const WorldMesh& m = *hit.mesh;
    Shaded shaded = shade(shading, hit);
    s.color = glm::dvec4(shaded.color, 1.0);
    s.normalsMode = shading.resolved.objects[m.object].shading == ShadingMode::Normals;
    s.object = int(m.object);
    s.depth = glm::dot(hit.position - camera.eye, camera.forward);
    s.triangle = m.analyticSphere ? int64_t(m.object) << 32 : (int64_t(m.object) << 32) | int64_t(hit.triangle);
    s.normal = shaded.normal;
    s.uv = shaded.uv;
    return s;
}

} // namespace trompe::reference
