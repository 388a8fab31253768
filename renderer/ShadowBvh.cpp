#include "ShadowBvh.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace trompe {

namespace {

constexpr int kBins = 16;
constexpr size_t kMaxLeaf = 7;     // the leaf word's three bits
constexpr int kSahDepth = 48;      // below it, object-median splits: the depth stays logarithmic
constexpr float kTraversal = 1.0f; // SAH costs of a box test and of a triangle test
constexpr float kIntersect = 0.6f;

struct Box {
    glm::vec3 lo{std::numeric_limits<float>::infinity()}, hi{-std::numeric_limits<float>::infinity()};
    void grow(const glm::vec3& p) { lo = glm::min(lo, p), hi = glm::max(hi, p); }
    void grow(const Box& b) { lo = glm::min(lo, b.lo), hi = glm::max(hi, b.hi); }
    bool empty() const { return lo.x > hi.x; }
    float area() const {
        if (empty()) return 0;
        glm::vec3 e = hi - lo;
        return e.x * e.y + e.y * e.z + e.z * e.x;
    }
};

float bitsOf(int32_t v) {
    return std::bit_cast<float>(v);
}

// The triangles in normalised float coordinates, and the tree over them.
struct Builder {
    std::vector<std::array<glm::vec3, 3>> corners;
    std::vector<Box> boxes;
    std::vector<glm::vec3> centroids;
    std::vector<uint32_t> order;
    std::vector<int32_t> objects; // per triangle, as collected
    ShadowBvh& out;

    void leaf(size_t node, size_t begin, size_t end);
    // The split of [begin, end): the position in `order` where the right half starts, or begin
    // where a leaf is cheaper (only where it fits one).
    size_t split(size_t begin, size_t end, const Box& bounds, int depth);
    void build(size_t begin, size_t end, int depth);
};

// A box a little larger than the float one: the shaders' slab test rounds, and a flat triangle
// (a ground plane) has a box of no thickness. 10⁻⁶ of the scene's diagonal prunes as well.
Box padded(Box b) {
    glm::vec3 pad = 1e-6f * (1.0f + glm::max(glm::abs(b.lo), glm::abs(b.hi)));
    b.lo -= pad, b.hi += pad;
    return b;
}

void writeNode(ShadowBvh& out, size_t node, const Box& bounds, size_t escape, int32_t leafWord) {
    Box b = padded(bounds);
    out.nodes[2 * node] = glm::vec4(b.lo, bitsOf(int32_t(escape)));
    out.nodes[2 * node + 1] = glm::vec4(b.hi, bitsOf(leafWord));
}

void Builder::leaf(size_t node, size_t begin, size_t end) {
    Box bounds;
    const size_t first = out.triangleCount();
    for (size_t i = begin; i < end; ++i) {
        const auto& c = corners[order[i]];
        bounds.grow(boxes[order[i]]);
        out.triangles.emplace_back(c[0], 0.0f);
        out.triangles.emplace_back(c[1] - c[0], 0.0f);
        out.triangles.emplace_back(c[2] - c[0], 0.0f);
        out.objects.push_back(objects[order[i]]);
    }
    writeNode(out, node, bounds, node + 1, int32_t(first * 8 + (end - begin)));
}

size_t Builder::split(size_t begin, size_t end, const Box& bounds, int depth) {
    const size_t count = end - begin;
    Box centres;
    for (size_t i = begin; i < end; ++i) centres.grow(centroids[order[i]]);
    glm::vec3 extent = centres.hi - centres.lo;
    int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    auto median = [&]() {
        size_t mid = begin + count / 2;
        std::nth_element(order.begin() + long(begin), order.begin() + long(mid), order.begin() + long(end),
                         [&](uint32_t a, uint32_t b) { return centroids[a][axis] < centroids[b][axis]; });
        return mid;
    };
    if (!(extent[axis] > 0)) return count <= kMaxLeaf ? begin : begin + count / 2; // one centroid: any halves
    if (depth >= kSahDepth) return median();
    const float k = float(kBins) / extent[axis];
    auto binOf = [&](uint32_t t) { return std::min(kBins - 1, int((centroids[t][axis] - centres.lo[axis]) * k)); };
    std::array<Box, kBins> binBox;
    std::array<size_t, kBins> binCount{};
    for (size_t i = begin; i < end; ++i) {
        int b = binOf(order[i]);
        binBox[b].grow(boxes[order[i]]);
        ++binCount[b];
    }
    // Sweep: the cost of each split between bins b − 1 and b.
    std::array<float, kBins> rightCost{};
    Box right;
    size_t rightN = 0;
    for (int b = kBins - 1; b > 0; --b) {
        right.grow(binBox[b]), rightN += binCount[b];
        rightCost[b] = right.area() * float(rightN);
    }
    Box left;
    size_t leftN = 0;
    float best = std::numeric_limits<float>::infinity();
    int bestBin = -1;
    for (int b = 1; b < kBins; ++b) {
        left.grow(binBox[b - 1]), leftN += binCount[b - 1];
        float cost = left.area() * float(leftN) + rightCost[b];
        if (leftN > 0 && leftN < count && cost < best) best = cost, bestBin = b;
    }
    const float area = std::max(bounds.area(), std::numeric_limits<float>::min());
    if (bestBin < 0) return count <= kMaxLeaf ? begin : median();
    if (count <= kMaxLeaf && float(count) * kIntersect <= kTraversal + kIntersect * best / area) return begin;
    auto mid = std::partition(order.begin() + long(begin), order.begin() + long(end), [&](uint32_t t) { return binOf(t) < bestBin; });
    return size_t(mid - order.begin());
}

void Builder::build(size_t begin, size_t end, int depth) {
    const size_t node = out.nodeCount();
    out.nodes.resize(out.nodes.size() + 2);
    Box bounds;
    for (size_t i = begin; i < end; ++i) bounds.grow(boxes[order[i]]);
    size_t mid = end - begin <= 1 ? begin : split(begin, end, bounds, depth);
    if (mid == begin) {
        leaf(node, begin, end);
        return;
    }
    build(begin, mid, depth + 1);
    build(mid, end, depth + 1);
    writeNode(out, node, bounds, out.nodeCount(), -1);
}

glm::dvec3 cornerOf(const MeshData& m, int corner) {
    return {corner & 1 ? m.boundsMax[0] : m.boundsMin[0], corner & 2 ? m.boundsMax[1] : m.boundsMin[1], corner & 4 ? m.boundsMax[2] : m.boundsMin[2]};
}

// The casting objects' triangles, normalised, in float: what the shaders test.
void collectTriangles(const Scene& scene, const FramePlan& plan, const ShadowBvh& frame, Builder& b) {
    std::vector<glm::vec3> vertices;
    for (const PlannedObject& o : plan.objects) {
        if (!scene.objects[o.index].castShadows) continue;
        const MeshData& m = *o.mesh;
        vertices.resize(m.vertexCount());
        for (size_t v = 0; v < vertices.size(); ++v) {
            glm::dvec3 p(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
            vertices[v] = glm::vec3(frame.normalised(glm::dvec3(o.model * glm::dvec4(p, 1.0))));
        }
        for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            std::array<glm::vec3, 3> c{vertices[m.indices[t]], vertices[m.indices[t + 1]], vertices[m.indices[t + 2]]};
            Box box;
            for (const glm::vec3& p : c) box.grow(p);
            b.corners.push_back(c);
            b.objects.push_back(int32_t(&o - plan.objects.data()));
            b.boxes.push_back(box);
            b.centroids.push_back((c[0] + c[1] + c[2]) / 3.0f);
        }
    }
}

} // namespace

bool sceneHasShadows(const Scene& scene) {
    return std::any_of(scene.lights.begin(), scene.lights.end(), [](const Light& l) { return l.enabled && l.shadows && l.type != LightType::Ambient; });
}

void shadowSpace(const FramePlan& plan, glm::dvec3& centre, double& diagonal) {
    glm::dvec3 lo(HUGE_VAL), hi(-HUGE_VAL);
    for (const PlannedObject& o : plan.objects)
        for (int corner = 0; corner < 8; ++corner) {
            glm::dvec3 p(o.model * glm::dvec4(cornerOf(*o.mesh, corner), 1.0));
            lo = glm::min(lo, p), hi = glm::max(hi, p);
        }
    if (plan.objects.empty()) lo = hi = glm::dvec3(0.0);
    centre = 0.5 * lo + 0.5 * hi;
    // The diagonal without overflow or underflow (boxes of 10²⁰ or 10⁻²⁰ units).
    glm::dvec3 e = hi - lo;
    double m = std::max({e.x, e.y, e.z});
    diagonal = m > 0 ? m * glm::length(e / m) : 0.0;
}

ShadowBvh buildShadowBvh(const Scene& scene, const FramePlan& plan) {
    ShadowBvh bvh;
    double diagonal = 0;
    shadowSpace(plan, bvh.centre, diagonal);
    bvh.scale = diagonal > 0 && std::isfinite(1 / diagonal) ? 1 / diagonal : 1.0;
    Builder b{.out = bvh};
    collectTriangles(scene, plan, bvh, b);
    b.order.resize(b.corners.size());
    for (size_t i = 0; i < b.order.size(); ++i) b.order[i] = uint32_t(i);
    bvh.triangles.reserve(3 * b.corners.size());
    if (!b.order.empty()) b.build(0, b.order.size(), 0);
    return bvh;
}

bool shadowTriangleBlocks(const ShadowBvh& bvh, size_t t, const glm::vec3& from, const glm::vec3& d) {
    const glm::vec3 v0(bvh.triangles[3 * t]), e1(bvh.triangles[3 * t + 1]), e2(bvh.triangles[3 * t + 2]);
    const glm::vec3 p = glm::cross(d, e2);
    const float det = glm::dot(e1, p);
    const glm::vec3 s = from - v0, q = glm::cross(s, e1);
    // u, v and the segment parameter times det, compared with det's sign: no division.
    const float sign = det > 0 ? 1.0f : -1.0f, a = std::fabs(det);
    const float u = glm::dot(s, p) * sign, v = glm::dot(d, q) * sign, t01 = glm::dot(e2, q) * sign;
    return a > 0 && u >= 0 && v >= 0 && u + v <= a && t01 > 0 && t01 < a;
}

bool shadowSegmentBlocked(const ShadowBvh& bvh, const glm::vec3& from, const glm::vec3& to) {
    const glm::vec3 d = to - from;
    const glm::vec3 safe(std::fabs(d.x) > 1e-30f ? d.x : 1e-30f, std::fabs(d.y) > 1e-30f ? d.y : 1e-30f, std::fabs(d.z) > 1e-30f ? d.z : 1e-30f);
    const glm::vec3 inv = 1.0f / safe;
    size_t i = 0;
    while (i < bvh.nodeCount()) {
        const glm::vec4 lo = bvh.nodes[2 * i], hi = bvh.nodes[2 * i + 1];
        glm::vec3 t0 = (glm::vec3(lo) - from) * inv, t1 = (glm::vec3(hi) - from) * inv;
        glm::vec3 near = glm::min(t0, t1), far = glm::max(t0, t1);
        float enter = std::max({near.x, near.y, near.z, 0.0f}), exit = std::min({far.x, far.y, far.z, 1.0f});
        const int32_t leafWord = std::bit_cast<int32_t>(hi.w);
        if (enter > exit) {
            i = size_t(std::bit_cast<int32_t>(lo.w));
            continue;
        }
        if (leafWord < 0) {
            ++i;
            continue;
        }
        for (int32_t t = leafWord >> 3, last = t + (leafWord & 7); t < last; ++t)
            if (shadowTriangleBlocks(bvh, size_t(t), from, d)) return true;
        i = size_t(std::bit_cast<int32_t>(lo.w));
    }
    return false;
}

} // namespace trompe
