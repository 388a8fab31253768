#include "Hits.h"

namespace trompe::reference {

using glm::dvec3;
using glm::dvec4;

namespace {

// Möller–Trumbore: the ray's hit on triangle t of m where it is unculled, unclipped and no farther
// than `limit`; false where there is none.
bool triangleHit(const Ray& ray, const WorldMesh& m, size_t t, const ClipRange& clip, double limit, Hit& out) {
    const dvec3& p0 = m.positions[m.indices[3 * t]];
    const dvec3& p1 = m.positions[m.indices[3 * t + 1]];
    const dvec3& p2 = m.positions[m.indices[3 * t + 2]];
    dvec3 e1 = p1 - p0, e2 = p2 - p0;
    dvec3 pv = glm::cross(ray.direction, e2);
    double det = glm::dot(e1, pv);
    if (std::fabs(det) < 1e-300) return false;
    double inv = 1 / det;
    dvec3 tv = ray.origin - p0;
    double u = glm::dot(tv, pv) * inv;
    if (u < 0 || u > 1) return false;
    dvec3 qv = glm::cross(tv, e1);
    double v = glm::dot(ray.direction, qv) * inv;
    if (v < 0 || u + v > 1) return false;
    double dist = glm::dot(e2, qv) * inv;
    if (dist <= 0 || dist > limit || clip.clipped(ray.origin + dist * ray.direction)) return false;
    bool front = (glm::dot(glm::cross(e1, e2), ray.direction) < 0) != m.mirrored;
    if (m.cull != Cull::None && m.culled(front)) return false;
    out.t = dist;
    out.mesh = &m;
    out.triangle = t;
    out.b[0] = 1 - u - v;
    out.b[1] = u;
    out.b[2] = v;
    out.position = ray.origin + dist * ray.direction;
    out.clip = clip;
    out.front = front;
    return true;
}

// Keeps `hit` where this triangle is not nearer (or `keep` refuses it).
void intersectTriangle(const Ray& ray, const WorldMesh& m, size_t t, Hit& hit, const SurfaceFilter* keep) {
    Hit candidate;
    if (!triangleHit(ray, m, t, hit.clip, hit.t * (1 + coplanarTolerance), candidate) || (keep && !(*keep)(candidate))) return;
    double dist = candidate.t;
    // Another object's surface as near as this one (format 1.2: another instance's too, a draw of
    // its own): a coplanar overlap, which the Conformance rule leaves out (the depth test decides it
    // either way). Two instances of one object placed alike are one surface drawn twice: either
    // wins with the same values, no tie.
    bool coplanar =
        hit.mesh && hit.mesh != &m && std::fabs(dist - hit.t) <= coplanarTolerance * dist && !(hit.mesh->object == m.object && hit.mesh->model == m.model);
    if (dist >= hit.t) {
        hit.coplanar = hit.coplanar || coplanar;
        return;
    }
    candidate.coplanar = coplanar;
    hit = candidate;
}

// The sphere's unculled, unclipped roots nearer than `limit`, the nearer first, into out; their count.
// The sphere is intersected in its object space (the model matrix's inverse).
int sphereHits(const Ray& ray, const WorldMesh& m, const ClipRange& clip, double limit, Hit out[2]) {
    dvec3 o = dvec3(m.inverseModel * dvec4(ray.origin, 1.0));
    dvec3 d = dvec3(m.inverseModel * dvec4(ray.direction, 0.0)); // not unit: t stays the world parameter
    double a = glm::dot(d, d), b = glm::dot(o, d), c = glm::dot(o, o) - m.radius * m.radius;
    double disc = b * b - a * c;
    if (disc < 0) return 0;
    double s = std::sqrt(disc);
    int n = 0;
    for (double t : {(-b - s) / a, (-b + s) / a}) {
        if (t <= 0 || t >= limit || clip.clipped(ray.origin + t * ray.direction)) continue;
        dvec3 p = o + t * d, normal = glm::normalize(m.normalMatrix * (p / m.radius));
        bool front = glm::dot(normal, ray.direction) < 0;
        if (m.cull != Cull::None && m.culled(front)) continue;
        Hit& hit = out[n++];
        hit.t = t;
        hit.mesh = &m;
        hit.position = ray.origin + t * ray.direction;
        hit.sphereNormal = normal;
        hit.clip = clip;
        hit.front = front;
    }
    return n;
}

// The nearer unculled root that `keep` accepts.
void intersectSphere(const Ray& ray, const WorldMesh& m, Hit& hit, const SurfaceFilter* keep) {
    Hit roots[2];
    int n = sphereHits(ray, m, hit.clip, hit.t, roots);
    for (int k = 0; k < n; ++k)
        if (!keep || (*keep)(roots[k])) {
            hit = roots[k];
            return;
        }
}

} // namespace

Hit nearestHit(const Ray& ray, const std::vector<WorldMesh>& world, const TileGrid& grid, int i, int j, const ClipRange& clip, const SurfaceFilter* keep) {
    Hit hit;
    hit.clip = clip;
    for (const WorldMesh& m : world)
        if (m.analyticSphere) intersectSphere(ray, m, hit, keep);
    for (auto& [m, t] : grid.at(i, j)) intersectTriangle(ray, *m, t, hit, keep);
    for (auto& [m, t] : grid.everywhere()) intersectTriangle(ray, *m, t, hit, keep);
    return hit;
}

std::vector<Hit> allHits(const Ray& ray, const std::vector<WorldMesh>& world, const TileGrid& grid, int i, int j, const ClipRange& clip,
                         const std::function<bool(const WorldMesh&)>& which, double limit) {
    std::vector<Hit> hits;
    for (const WorldMesh& m : world)
        if (m.analyticSphere && which(m)) {
            Hit roots[2];
            hits.insert(hits.end(), roots, roots + sphereHits(ray, m, clip, limit, roots));
        }
    Hit hit;
    for (const std::vector<TriangleRef>* refs : {&grid.at(i, j), &grid.everywhere()})
        for (auto& [m, t] : *refs)
            if (which(*m) && triangleHit(ray, *m, t, clip, limit, hit) && hit.t < limit) hits.push_back(hit);
    return hits;
}

} // namespace trompe::reference
