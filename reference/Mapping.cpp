#include "Mapping.h"

#include <algorithm>
#include <cmath>

namespace trompe::reference {

namespace {

constexpr double pi = 3.14159265358979323846;

glm::dvec3 axisVector(Axis a) {
    return a == Axis::X ? glm::dvec3(1, 0, 0) : a == Axis::Y ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
}

// "For axis a the plane basis (b, c) has b × c = a: y → (x, −z), z → (x, y), x → (−z, y)."
std::pair<glm::dvec3, glm::dvec3> planeBasis(Axis a) {
    if (a == Axis::Y) return {{1, 0, 0}, {0, 0, -1}};
    if (a == Axis::Z) return {{1, 0, 0}, {0, 1, 0}};
    return {{0, 0, -1}, {0, 1, 0}};
}

// p·d / size_d + ½, where size_d is the bounding box's size along the unit axis d; ½ for a zero size.
double across(const glm::dvec3& p, const glm::dvec3& d, const glm::dvec3& size) {
    double s = std::fabs(glm::dot(glm::abs(d), size));
    return s > 0 ? glm::dot(p, d) / s + 0.5 : 0.5;
}

glm::dvec2 planar(Axis a, const glm::dvec3& p, const glm::dvec3& size) {
    auto [b, c] = planeBasis(a);
    return {across(p, b, size), across(p, c, size)};
}

// "u = ½ + atan2(p·b′, p·c′)/2π with (b′, c′) = (x, z) for y, (y, x) for z, (z, y) for x".
double around(Axis a, const glm::dvec3& p) {
    if (a == Axis::Y) return 0.5 + std::atan2(p.x, p.z) / (2 * pi);
    if (a == Axis::Z) return 0.5 + std::atan2(p.y, p.x) / (2 * pi);
    return 0.5 + std::atan2(p.z, p.y) / (2 * pi);
}

// "The dominant axis of the triangle's geometric normal picks a face (ties: x, then y, then z),
// mapped planar along that axis; on the negative x and z faces u is mirrored (1 − u), on the −y face
// v is (1 − v)."
glm::dvec2 box(const glm::dvec3& p, const glm::dvec3& n, const glm::dvec3& size) {
    glm::dvec3 m = glm::abs(n);
    Axis a = m.x >= m.y && m.x >= m.z ? Axis::X : m.y >= m.z ? Axis::Y : Axis::Z;
    glm::dvec2 uv = planar(a, p, size);
    if (a == Axis::X && n.x < 0) uv.x = 1 - uv.x;
    if (a == Axis::Z && n.z < 0) uv.x = 1 - uv.x;
    if (a == Axis::Y && n.y < 0) uv.y = 1 - uv.y;
    return uv;
}

} // namespace

UvFrame referenceFrame(const UvMapping& mapping, const std::vector<glm::dvec3>& positions, const std::vector<uint32_t>& indices) {
    UvFrame f;
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::dvec3& p : positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    if (positions.empty()) lo = hi = glm::dvec3(0.0);
    f.size = hi - lo;
    f.center = (lo + hi) / 2.0;
    if (mapping.center == MappingCenter::Point) f.center = {mapping.centerPoint[0], mapping.centerPoint[1], mapping.centerPoint[2]};
    if (mapping.center == MappingCenter::Centroid) {
        // The area-weighted surface centroid: Σ area·(triangle's centroid) / Σ area.
        glm::dvec3 sum(0.0);
        double area = 0;
        for (size_t t = 0; t + 2 < indices.size(); t += 3) {
            const glm::dvec3 &a = positions[indices[t]], &b = positions[indices[t + 1]], &c = positions[indices[t + 2]];
            double w = glm::length(glm::cross(b - a, c - a)) / 2;
            sum += w * (a + b + c) / 3.0;
            area += w;
        }
        if (area > 0) f.center = sum / area;
    }
    return f;
}

glm::dvec2 referenceUv(const UvMapping& mapping, const UvFrame& frame, const glm::dvec3& point, const glm::dvec3& n) {
    glm::dvec3 p = point - frame.center, a = axisVector(mapping.axis);
    switch (mapping.type) {
    case UvMappingType::Given:
        return {0, 0};
    case UvMappingType::Planar:
        return planar(mapping.axis, p, frame.size);
    case UvMappingType::Box:
        return box(p, n, frame.size);
    case UvMappingType::Cylindrical: {
        // A cap: |n̂·a| > cos 45°, mapped like box on that face.
        double length = glm::length(n);
        if (length > 0 && std::fabs(glm::dot(n, a)) / length > std::cos(pi / 4)) return box(p, n, frame.size);
        return {around(mapping.axis, p), across(p, a, frame.size)};
    }
    case UvMappingType::Spherical: {
        double r = glm::length(p);
        if (r == 0) return {0.5, 0.5};
        double s = std::clamp(glm::dot(p, a) / r, -1.0, 1.0);
        return {std::fabs(s) == 1 ? 0.5 : around(mapping.axis, p), std::asin(s) / pi + 0.5};
    }
    }
    return {0, 0};
}

} // namespace trompe::reference
