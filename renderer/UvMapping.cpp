#include "UvMapping.h"

#include <algorithm>
#include <cmath>

namespace trompe {

namespace {

int axisIndex(Axis a) {
    return a == Axis::X ? 0 : a == Axis::Y ? 1 : 2;
}

// The plane basis (b, c) of axis a with b × c = a, as (index, sign) pairs: y → (x, −z), z → (x, y), x → (−z, y).
struct Basis {
    int b, c;
    double bs, cs;
};
Basis basisOf(Axis a) {
    switch (a) {
    case Axis::Y:
        return {0, 2, 1, -1};
    case Axis::Z:
        return {0, 1, 1, 1};
    case Axis::X:
        return {2, 1, -1, 1};
    }
    return {0, 1, 1, 1};
}

double ratio(double x, double size) {
    return size > 0 ? x / size + 0.5 : 0.5;
}

std::array<double, 2> planar(Axis a, const std::array<double, 3>& p, const std::array<double, 3>& size) {
    Basis k = basisOf(a);
    return {size[k.b] > 0 ? k.bs * p[k.b] / size[k.b] + 0.5 : 0.5, size[k.c] > 0 ? k.cs * p[k.c] / size[k.c] + 0.5 : 0.5};
}

// u of the cylindrical and spherical mappings: ½ + atan2(p·b′, p·c′)/2π with (b′, c′) = (x, z) for y,
// (y, x) for z, (z, y) for x.
double aroundAxis(Axis a, const std::array<double, 3>& p) {
    int b = a == Axis::Y ? 0 : a == Axis::Z ? 1 : 2;
    int c = a == Axis::Y ? 2 : a == Axis::Z ? 0 : 1;
    return 0.5 + std::atan2(p[b], p[c]) / (2 * M_PI);
}

std::array<double, 2> box(const std::array<double, 3>& p, const std::array<double, 3>& n, const std::array<double, 3>& size) {
    // The dominant axis of the geometric normal picks the face; ties go to x, then y, then z.
    int dominant = 0;
    for (int k = 1; k < 3; ++k)
        if (std::fabs(n[k]) > std::fabs(n[dominant])) dominant = k;
    Axis a = dominant == 0 ? Axis::X : dominant == 1 ? Axis::Y : Axis::Z;
    auto uv = planar(a, p, size);
    bool negative = n[dominant] < 0;
    if (negative && (dominant == 0 || dominant == 2)) uv[0] = 1 - uv[0]; // unmirrored seen from outside
    if (negative && dominant == 1) uv[1] = 1 - uv[1];
    return uv;
}

} // namespace

MappingFrame mappingFrameOf(const UvMapping& mapping, const MeshData& mesh) {
    MappingFrame f;
    for (int k = 0; k < 3; ++k) {
        f.size[k] = mesh.boundsMax[k] - mesh.boundsMin[k];
        f.center[k] = mesh.origin[k] + (mesh.boundsMin[k] + mesh.boundsMax[k]) / 2;
    }
    if (mapping.center == MappingCenter::Point) f.center = mapping.centerPoint;
    if (mapping.center == MappingCenter::Centroid) {
        std::array<double, 3> sum{0, 0, 0};
        double area = 0;
        for (size_t t = 0; t < mesh.triangleCount(); ++t) {
            std::array<double, 3> q[3];
            for (int c = 0; c < 3; ++c)
                for (int k = 0; k < 3; ++k) q[c][k] = mesh.positions[3 * mesh.indices[3 * t + c] + k];
            double e1[3] = {q[1][0] - q[0][0], q[1][1] - q[0][1], q[1][2] - q[0][2]}, e2[3] = {q[2][0] - q[0][0], q[2][1] - q[0][1], q[2][2] - q[0][2]};
            double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2], cz = e1[0] * e2[1] - e1[1] * e2[0];
            double a = std::sqrt(cx * cx + cy * cy + cz * cz) / 2;
            for (int k = 0; k < 3; ++k) sum[k] += a * (q[0][k] + q[1][k] + q[2][k]) / 3;
            area += a;
        }
        if (area > 0)
            for (int k = 0; k < 3; ++k) f.center[k] = mesh.origin[k] + sum[k] / area;
    }
    return f;
}

std::array<double, 2> mapUv(const UvMapping& m, const MappingFrame& f, const std::array<double, 3>& point, const std::array<double, 3>& n) {
    std::array<double, 3> p{point[0] - f.center[0], point[1] - f.center[1], point[2] - f.center[2]};
    int a = axisIndex(m.axis);
    switch (m.type) {
    case UvMappingType::Given:
        return {0, 0}; // the mesh's own uvs: not computed here
    case UvMappingType::Planar:
        return planar(m.axis, p, f.size);
    case UvMappingType::Box:
        return box(p, n, f.size);
    case UvMappingType::Cylindrical: {
        double nl = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (nl > 0 && std::fabs(n[a]) / nl > std::cos(M_PI / 4)) return box(p, n, f.size); // a cap
        return {aroundAxis(m.axis, p), ratio(p[a], f.size[a])};
    }
    case UvMappingType::Spherical: {
        double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        if (r == 0) return {0.5, 0.5};
        double s = std::clamp(p[a] / r, -1.0, 1.0);
        double u = std::fabs(s) == 1 ? 0.5 : aroundAxis(m.axis, p);
        return {u, std::asin(s) / M_PI + 0.5};
    }
    }
    return {0, 0};
}

} // namespace trompe
