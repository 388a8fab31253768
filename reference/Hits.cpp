#include "Hits.h"

namespace trompe::reference {

using glm::dvec3;
using glm::dvec4;

namespace {

// Möller–Trumbore, keeping `hit` where this triangle is not nearer.
void intersectTriangle(const Ray& ray, const WorldMesh& m, size_t t, Hit& hit) {
    const dvec3& p0 = m.positions[m.indices[3 * t]];
    const dvec3& p1 = m.positions[m.indices[3 * t + 1]];
    const dvec3& p2 = m.positions[m.indices[3 * t + 2]];
    dvec3 e1 = p1 - p0, e2 = p2 - p0;
    dvec3 pv = glm::cross(ray.direction, e2);
    double det = glm::dot(e1, pv);
    if (std::fabs(det) < 1e-300) return;
    double inv = 1 / det;
    dvec3 tv = ray.origin - p0;
    double u = glm::dot(tv, pv) * inv;
    if (u < 0 || u > 1) return;
    dvec3 qv = glm::cross(tv, e1);
    double v = glm::dot(ray.direction, qv) * inv;
    if (v < 0 || u + v > 1) return;
    double dist = glm::dot(e2, qv) * inv;
    if (dist <= 0 || dist > hit.t * (1 + coplanarTolerance) || hit.clip.clipped(ray.origin + dist * ray.direction)) return;
    if (m.cull != Cull::None && m.culled((glm::dot(glm::cross(e1, e2), ray.direction) < 0) != m.mirrored)) return;
    // Another object's surface as near as this one: a coplanar overlap, which the Conformance
    // rule leaves out (the depth test decides it either way).
    bool coplanar = hit.mesh && hit.mesh->object != m.object && std::fabs(dist - hit.t) <= coplanarTolerance * dist;
    if (dist >= hit.t) {
        hit.coplanar = hit.coplanar || coplanar;
        return;
    }
    hit.coplanar = coplanar;
    hit.t = dist;
    hit.mesh = &m;
    hit.triangle = t;
    hit.b[0] = 1 - u - v;
    hit.b[1] = u;
    hit.b[2] = v;
    hit.position = ray.origin + dist * ray.direction;
}

// The sphere in its object space (the model matrix's inverse), the nearer unculled root first.
void intersectSphere(const Ray& ray, const WorldMesh& m, Hit& hit) {
    dvec3 o = dvec3(m.inverseModel * dvec4(ray.origin, 1.0));
    dvec3 d = dvec3(m.inverseModel * dvec4(ray.direction, 0.0)); // not unit: t stays the world parameter
    double a = glm::dot(d, d), b = glm::dot(o, d), c = glm::dot(o, o) - m.radius * m.radius;
    double disc = b * b - a * c;
    if (disc < 0) return;
    double s = std::sqrt(disc);
    for (double t : {(-b - s) / a, (-b + s) / a}) {
        if (t <= 0 || t >= hit.t || hit.clip.clipped(ray.origin + t * ray.direction)) continue;
        dvec3 p = o + t * d, normal = glm::normalize(m.normalMatrix * (p / m.radius));
        if (m.cull != Cull::None && m.culled(glm::dot(normal, ray.direction) < 0)) continue;
        hit.t = t;
        hit.mesh = &m;
        hit.position = ray.origin + t * ray.direction;
        hit.sphereNormal = normal;
        return;
    }
}

} // namespace

Hit nearestHit(const Ray& ray, const std::vector<WorldMesh>& world, const TileGrid& grid, int i, int j, const ClipRange& clip) {
    Hit hit;
    hit.clip = clip;
    for (const WorldMesh& m : world)
        if (m.analyticSphere) intersectSphere(ray, m, hit);
    for (auto& [m, t] : grid.at(i, j)) intersectTriangle(ray, *m, t, hit);
    for (auto& [m, t] : grid.everywhere()) intersectTriangle(ray, *m, t, hit);
    return hit;
}

} // namespace trompe::reference
