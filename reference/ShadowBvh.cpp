#include "ShadowBvh.h"
#include "Ties.h"

#include <algorithm>

namespace trompe::reference {

using glm::dvec3;
using glm::dvec4;

namespace {

// The Conformance rule lets a shadow decision be taken with the hit's segment parameter or its
// barycentric coordinates perturbed by up to 10⁻⁵.
constexpr double margin = 1e-5;
constexpr uint32_t leafSize = 4;

using Verdict = ShadowVerdict;

// From t (the parameter along the query) and the smallest barycentric coordinate (or, for a
// sphere, the scaled tangency): whether the query's open interval (0, tMax) holds a hit, and
// whether a perturbation of 10⁻⁵ could change that.
Verdict verdictOf(double t, double inside, double tMax) {
    bool hit = inside >= 0 && t > 0 && t < tMax;
    if (inside > margin && t > margin && t < tMax - margin) return Verdict::Hit;
    bool near = inside >= -margin && t >= -margin && t <= tMax + margin;
    if (!near) return Verdict::Miss;
    return hit ? Verdict::MarginalHit : Verdict::Marginal;
}

// Möller–Trumbore in double, either facing; o and d in the BVH's normalised coordinates.
Verdict triangleVerdict(const dvec3& p0, const dvec3& e1, const dvec3& e2, const dvec3& o, const dvec3& d, double tMax) {
    dvec3 pv = glm::cross(d, e2);
    double det = glm::dot(e1, pv);
    // Parallel to the plane (or degenerate): the segment meets no area of it.
    if (!(std::fabs(det) > 1e-300)) return Verdict::Miss;
    double inv = 1 / det;
    dvec3 tv = o - p0;
    double u = glm::dot(tv, pv) * inv;
    dvec3 qv = glm::cross(tv, e1);
    double v = glm::dot(d, qv) * inv;
    double t = glm::dot(e2, qv) * inv;
    double inside = std::min({u, v, 1 - u - v});
    if (!std::isfinite(inside) || !std::isfinite(t)) return Verdict::Miss;
    return verdictOf(t, inside, tMax);
}

// An analytic sphere (its surface, as its triangles would be): in its object space, where the
// parameter t along the query is the world one.
Verdict sphereVerdict(const WorldMesh& m, const dvec3& from, const dvec3& direction, double tMax) {
    dvec3 o = dvec3(m.inverseModel * dvec4(from, 1.0)), d = dvec3(m.inverseModel * dvec4(direction, 0.0));
    double a = glm::dot(d, d);
    if (!(a > 0)) return Verdict::Miss;
    double tc = -glm::dot(o, d) / a;
    dvec3 closest = o + tc * d;
    // h: 1 − (closest distance / r)², the tangency (> 0: the line crosses the sphere).
    double r2 = m.radius * m.radius, h = (r2 - glm::dot(closest, closest)) / r2;
    if (h < -2 * margin) return Verdict::Miss;
    double s = std::sqrt(std::max(h, 0.0) * r2 / a);
    Verdict a1 = verdictOf(tc - s, h / 2, tMax), a2 = verdictOf(tc + s, h / 2, tMax);
    return std::max(a1, a2);
}

// The slab test, over [−margin, tMax + margin] (marginal hits count).
bool crosses(const dvec3& lo, const dvec3& hi, const dvec3& o, const dvec3& d, const dvec3& inv, double tMax) {
    double t0 = -margin, t1 = tMax + margin;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0) {
            if (o[a] < lo[a] || o[a] > hi[a]) return false;
            continue;
        }
        double ta = (lo[a] - o[a]) * inv[a], tb = (hi[a] - o[a]) * inv[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta), t1 = std::min(t1, tb);
        if (t0 > t1) return false;
    }
    return true;
}

} // namespace

WorldBox worldBoxOf(const Frame& frame) {
    WorldBox box;
    for (const FrameObject& o : frame.objects)
        for (int corner = 0; corner < 8; ++corner) {
            const SceneMesh& m = *o.mesh;
            dvec3 q(corner & 1 ? m.boundsMax[0] : m.boundsMin[0], corner & 2 ? m.boundsMax[1] : m.boundsMin[1], corner & 4 ? m.boundsMax[2] : m.boundsMin[2]);
            dvec3 p = dvec3(o.model * dvec4(q, 1.0));
            box.min = glm::min(box.min, p), box.max = glm::max(box.max, p);
        }
    return box;
}

ShadowBvh::ShadowBvh(const Scene& scene, const std::vector<WorldMesh>& world, const WorldBox& box) {
    double D = box.diagonal();
    offset_ = 1e-4 * D;
    scale_ = D > 0 ? D : 1.0;
    centre_ = box.centre();
    std::vector<Box> boxes;
    for (const WorldMesh& m : world) {
        if (!scene.objects[m.object].castShadows) continue;
        if (m.analyticSphere) {
            spheres_.push_back(&m);
            continue;
        }
        for (size_t t = 0; t < m.indices.size() / 3; ++t) {
            dvec3 p[3];
            for (int k = 0; k < 3; ++k) p[k] = (m.positions[m.indices[3 * t + k]] - centre_) / scale_;
            triangles_.push_back({p[0], p[1] - p[0], p[2] - p[0]});
            // Padded, so that the hits a perturbation of the barycentrics gives stay inside.
            dvec3 lo = glm::min(p[0], glm::min(p[1], p[2])), hi = glm::max(p[0], glm::max(p[1], p[2]));
            dvec3 pad(4 * margin * std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z}) + 1e-300);
            boxes.push_back({lo - pad, hi + pad});
        }
    }
    if (triangles_.empty()) return;
    std::vector<uint32_t> order(triangles_.size());
    for (uint32_t k = 0; k < order.size(); ++k) order[k] = k;
    nodes_.reserve(2 * triangles_.size() / leafSize + 2);
    nodes_.push_back({});
    build(order, boxes, 0, 0, uint32_t(order.size()));
    std::vector<Triangle> sorted;
    sorted.reserve(order.size());
    for (uint32_t k : order) sorted.push_back(triangles_[k]);
    triangles_ = std::move(sorted);
}

// Median split of the triangles' centres along the widest axis of their spread: O(n log n), and
// never deeper than log₂ n.
void ShadowBvh::build(std::vector<uint32_t>& order, const std::vector<Box>& boxes, uint32_t node, uint32_t first, uint32_t count) {
    dvec3 lo(HUGE_VAL), hi(-HUGE_VAL), cLo(HUGE_VAL), cHi(-HUGE_VAL);
    for (uint32_t k = first; k < first + count; ++k) {
        const Box& b = boxes[order[k]];
        lo = glm::min(lo, b[0]), hi = glm::max(hi, b[1]);
        cLo = glm::min(cLo, b[0] + b[1]), cHi = glm::max(cHi, b[0] + b[1]);
    }
    nodes_[node].min = lo, nodes_[node].max = hi;
    if (count <= leafSize) {
        nodes_[node].first = first, nodes_[node].count = count;
        return;
    }
    dvec3 spread = cHi - cLo;
    int axis = spread.x >= spread.y && spread.x >= spread.z ? 0 : spread.y >= spread.z ? 1 : 2;
    uint32_t half = count / 2;
    auto begin = order.begin() + first;
    std::nth_element(begin, begin + half, begin + count,
                     [&](uint32_t a, uint32_t b) { return boxes[a][0][axis] + boxes[a][1][axis] < boxes[b][0][axis] + boxes[b][1][axis]; });
    auto left = uint32_t(nodes_.size());
    nodes_.push_back({});
    nodes_.push_back({});
    nodes_[node].first = left, nodes_[node].count = 0;
    build(order, boxes, left, first, half);
    build(order, boxes, left + 1, first + half, count - half);
}

ShadowVerdict ShadowBvh::treeVerdict(const dvec3& o, const dvec3& d, double tMax) const {
    Verdict worst = Verdict::Miss;
    if (nodes_.empty()) return worst;
    dvec3 inv = 1.0 / d;
    uint32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& n = nodes_[stack[--top]];
        if (!crosses(n.min, n.max, o, d, inv, tMax)) continue;
        if (n.count == 0) {
            stack[top++] = n.first, stack[top++] = n.first + 1;
            continue;
        }
        for (uint32_t k = n.first; k < n.first + n.count; ++k) {
            const Triangle& tri = triangles_[k];
            Verdict v = triangleVerdict(tri.p0, tri.e1, tri.e2, o, d, tMax);
            if (v == Verdict::Hit) return v;
            worst = std::max(worst, v);
        }
    }
    return worst;
}

bool ShadowBvh::blocked(const dvec3& from, const dvec3& direction, double tMax) const {
    Verdict worst = Verdict::Miss;
    for (const WorldMesh* m : spheres_) {
        Verdict v = sphereVerdict(*m, from, direction, tMax);
        if (v == Verdict::Hit) return true;
        worst = std::max(worst, v);
    }
    Verdict tree = treeVerdict((from - centre_) / scale_, direction / scale_, tMax);
    if (tree == Verdict::Hit) return true;
    worst = std::max(worst, tree);
    // Only hits a 10⁻⁵ perturbation could add or remove decide: either answer conforms.
    if (worst != Verdict::Miss) tieSeen = true;
    return worst == Verdict::MarginalHit;
}

bool ShadowBvh::segmentBlocked(const dvec3& from, const dvec3& to) const {
    return blocked(from, to - from, 1.0);
}

bool ShadowBvh::rayBlocked(const dvec3& from, const dvec3& direction) const {
    double length = glm::length(direction);
    if (!(length > 0) || !std::isfinite(length)) return false;
    // t in units of D, so that the 10⁻⁵ of a perturbed parameter is a length of the scene's.
    return blocked(from, direction / length * scale_, HUGE_VAL);
}

} // namespace trompe::reference
