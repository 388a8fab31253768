#include "Tracer.h"
#include "Texturing.h"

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
    const ClipRange clip{camera.eye, camera.forward, frame.near, frame.far};
    Hit hit = opaqueSurface(ray, i, j, clip, s);
    if (transparency.blends()) blendOver(ray, i, j, clip, hit, s);
    return s;
}

Hit Tracer::opaqueSurface(const Ray& ray, int i, int j, const ClipRange& clip, Sample& s) const {
    // Format 1.2: a mask's discarded samples and blend objects are not there for the nearest hit.
    const SurfaceFilter keep = [this](const Hit& h) { return keptSurface(shading, h); };
    Hit hit = nearestHit(ray, world, grid, i, j, clip, transparency.filtered ? &keep : nullptr);
    if (!hit.mesh) return hit;
    const WorldMesh& m = *hit.mesh;
    Shaded shaded = shade(shading, hit);
    s.color = glm::dvec4(shaded.color, 1.0);
    s.normalsMode = shading.resolved.objects[m.object].shading == ShadingMode::Normals;
    s.object = int(m.object);
    s.instance = int(m.instance);
    s.depth = glm::dot(hit.position - camera.eye, camera.forward);
    s.triangle = m.analyticSphere ? int64_t(m.object) << 32 : (int64_t(m.object) << 32) | int64_t(hit.triangle);
    s.normal = shaded.normal;
    s.uv = shaded.uv;
    return hit;
}

void Tracer::blendOver(const Ray& ray, int i, int j, const ClipRange& clip, const Hit& opaque, Sample& s) const {
    auto blending = [this](const WorldMesh& m) { return transparency.rank[m.placement] >= 0; };
    // Hits a little beyond the opaque surface too: a coplanar layer is a tie (compositeLayers).
    std::vector<Hit> hits = allHits(ray, world, grid, i, j, clip, blending, opaque.t * (1 + coplanarTolerance));
    if (hits.empty()) return;
    // The start: the opaque surface's (C, 1) (a normals-mode colour decoded, as a layer's), or the
    // background's (rgb·alpha, alpha).
    Composite start{glm::dvec3(s.color) * s.color.a, s.color.a, 0};
    if (s.normalsMode && scene.output.colorSpace == ColorSpace::Srgb) start.P = {srgbDecode(s.color.r), srgbDecode(s.color.g), srgbDecode(s.color.b)};
    Composite c = compositeLayers(shading, transparency, std::move(hits), opaque.t, start);
    if (c.layers == 0) return;
    // The Output rule's unpremultiply; where A is 0, the background's RGB.
    const Vec4& bg = scene.output.background;
    s.color = c.A > 0 ? glm::dvec4(c.P / c.A, c.A) : glm::dvec4(bg[0], bg[1], bg[2], 0.0);
    s.normalsMode = false;
    s.layers = c.layers;
}

} // namespace trompe::reference
