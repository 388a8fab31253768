// The built-in primitives, tessellated from SCENE-FORMAT.md's text alone (meshes, "Primitives"),
// without the product's tessellator: what the reference renders, so that a bug in
// renderer/Geometry.cpp shows as a difference instead of being rendered on both sides.
#include "Primitives.h"

#include <algorithm>
#include <cmath>
#include <map>

namespace trompe::reference {

namespace {

using glm::dvec2;
using glm::dvec3;

struct Builder {
    RefMesh mesh;
    uint32_t vertex(dvec3 p, dvec3 n, std::optional<dvec2> uv) {
        mesh.positions.push_back(p);
        mesh.normals.push_back(glm::normalize(n));
        if (uv) mesh.uvs.push_back(*uv);
        return uint32_t(mesh.positions.size() - 1);
    }
    // "Each wound counter-clockwise seen from outside": the corners ordered so that the geometric
    // normal points the way the vertex normals do.
    void triangle(uint32_t a, uint32_t b, uint32_t c) {
        const auto& p = mesh.positions;
        dvec3 g = glm::cross(p[b] - p[a], p[c] - p[a]);
        dvec3 n = mesh.normals[a] + mesh.normals[b] + mesh.normals[c];
        if (glm::dot(g, n) < 0) std::swap(b, c);
        mesh.indices.insert(mesh.indices.end(), {a, b, c});
    }
};

constexpr double pi = 3.14159265358979323846;

// φ of column i (the seam at −z), and the middle of slice i (where pole and apex vertices stand).
double phiAt(double i, int slices) {
    return -pi + 2 * pi * i / slices;
}

// A grid of (columns + 1) × (rows + 1) vertices given by `at`, quads split along a–c; `pole(j)`
// says whether row j is a pole or apex row, whose vertex i serves slice i only.
template <typename At> void grid(Builder& b, int columns, int rows, At at, bool topPole = false, bool bottomPole = false) {
    std::vector<std::vector<uint32_t>> v(size_t(columns) + 1, std::vector<uint32_t>(size_t(rows) + 1));
    for (int i = 0; i <= columns; ++i)
        for (int j = 0; j <= rows; ++j) v[size_t(i)][size_t(j)] = at(i, j);
    // Row by row (j, then i within the row): the contract fixes each quad's triangles but not the
    // quads' order, which format 1.2's blend layers draw in ("mesh order"): a torus's front faces
    // overlap each other. Trompe's order, documented in protocol/README.md.
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < columns; ++i) {
            uint32_t a = v[size_t(i)][size_t(j)], bb = v[size_t(i)][size_t(j) + 1], c = v[size_t(i) + 1][size_t(j) + 1], d = v[size_t(i) + 1][size_t(j)];
            // The triangle with two vertices of a pole or apex row is dropped: {a, c, d} at the top
            // row (a and d), {a, b, c} at the bottom row (b and c).
            if (topPole && j == 0) {
                b.triangle(a, bb, c);
                continue;
            }
            if (bottomPole && j == rows - 1) {
                b.triangle(a, c, d);
                continue;
            }
            b.triangle(a, bb, c);
            b.triangle(a, c, d);
        }
}

// A cap: a fan (centre, ring i, ring i + 1), axial normal, the box mapping's uvs of that face.
void cap(Builder& b, double r, double y, int slices, bool top) {
    dvec3 n(0, top ? 1 : -1, 0);
    uint32_t centre = b.vertex({0, y, 0}, n, dvec2(0.5, 0.5));
    std::vector<uint32_t> ring;
    for (int i = 0; i <= slices; ++i) {
        double phi = phiAt(i, slices), x = r * std::sin(phi), z = r * std::cos(phi);
        ring.push_back(b.vertex({x, y, z}, n, dvec2(0.5 + x / (2 * r), top ? 0.5 - z / (2 * r) : 0.5 + z / (2 * r))));
    }
    for (int i = 0; i < slices; ++i) b.triangle(centre, ring[size_t(i)], ring[size_t(i) + 1]);
}

RefMesh sphere(const Primitive& p) {
    Builder b;
    const double r = p.radius;
    const int slices = p.slices, stacks = p.stacks;
    grid(
        b, slices, stacks,
        [&](int i, int j) {
            // Pole vertex (i, 0) serves slice i, (i, stacks) slice i − 1: that slice's middle φ and u.
            double column = j == 0 ? i + 0.5 : j == stacks ? i - 0.5 : i;
            double theta = pi * j / stacks, phi = phiAt(column, slices);
            dvec3 n(std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi));
            return b.vertex(r * n, n, dvec2(column / slices, 1 - double(j) / stacks));
        },
        true, true);
    return b.mesh;
}

RefMesh cylinderOrCone(const Primitive& p, bool cone) {
    Builder b;
    const double r = p.radius, h = p.height;
    const int slices = p.slices;
    grid(
        b, slices, 1,
        [&](int i, int j) {
            // j = 0 the top row (the cone's apex, one vertex per slice at its middle), j = 1 the bottom.
            double column = cone && j == 0 ? i + 0.5 : i, phi = phiAt(column, slices);
            double y = j == 0 ? h / 2 : -h / 2;
            dvec3 n = cone ? dvec3(h * std::sin(phi), r, h * std::cos(phi)) / std::sqrt(h * h + r * r) : dvec3(std::sin(phi), 0, std::cos(phi));
            dvec3 position = cone && j == 0 ? dvec3(0, y, 0) : dvec3(r * std::sin(phi), y, r * std::cos(phi));
            return b.vertex(position, n, dvec2(column / slices, (y + h / 2) / h));
        },
        cone, false);
    if (p.caps) {
        if (!cone) cap(b, r, h / 2, slices, true);
        cap(b, r, -h / 2, slices, false);
    }
    return b.mesh;
}

RefMesh cube(const Primitive& p) {
    Builder b;
    const double s = p.size / 2;
    // Each face: its outward normal, and the directions of u and v seen from outside, unmirrored
    // (sides with v up, the top with v toward −z, the bottom with v toward +z).
    struct Face {
        dvec3 n, u, v;
    };
    const Face faces[] = {{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}}, {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}},
                          {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}}, {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},  {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}};
    for (const Face& f : faces) grid(b, 1, 1, [&](int i, int j) { return b.vertex(s * (f.n + (2.0 * i - 1) * f.u + (2.0 * j - 1) * f.v), f.n, dvec2(i, j)); });
    return b.mesh;
}

RefMesh plane(const Primitive& p) {
    Builder b;
    const int n = p.subdivisions;
    grid(b, n, n, [&](int i, int j) {
        double u = double(i) / n, v = double(j) / n;
        return b.vertex({p.size * (u - 0.5), 0, -p.size * (v - 0.5)}, {0, 1, 0}, dvec2(u, v));
    });
    return b.mesh;
}

RefMesh torus(const Primitive& p) {
    Builder b;
    const double R = p.radius, t = p.tube;
    grid(b, p.slices, p.stacks, [&](int i, int j) {
        double phi = phiAt(i, p.slices), psi = 2 * pi * j / p.stacks;
        dvec3 n(std::cos(psi) * std::sin(phi), std::sin(psi), std::cos(psi) * std::cos(phi));
        dvec3 position((R + t * std::cos(psi)) * std::sin(phi), t * std::sin(psi), (R + t * std::cos(psi)) * std::cos(phi));
        return b.vertex(position, n, dvec2(double(i) / p.slices, double(j) / p.stacks));
    });
    return b.mesh;
}

// The lecture's house: 9 faces, each a fan from its first vertex, flat normals, no uvs.
RefMesh house() {
    const std::vector<std::vector<dvec3>> faces = {{{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}},     {{-1, 1, 1}, {1, 1, 1}, {0, 2, 1}},
                                                   {{-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}, {1, -1, -1}}, {{-1, 1, -1}, {0, 2, -1}, {1, 1, -1}},
                                                   {{1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}},     {{1, 1, 1}, {1, 1, -1}, {0, 2, -1}, {0, 2, 1}},
                                                   {{-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}, {-1, -1, -1}}, {{-1, 1, 1}, {0, 2, 1}, {0, 2, -1}, {-1, 1, -1}},
                                                   {{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}}};
    RefMesh mesh;
    for (const auto& face : faces) {
        dvec3 n = glm::normalize(glm::cross(face[1] - face[0], face[2] - face[0]));
        auto first = uint32_t(mesh.positions.size());
        for (const dvec3& q : face) mesh.positions.push_back(q), mesh.normals.push_back(n);
        for (uint32_t k = 1; k + 1 < face.size(); ++k) mesh.indices.insert(mesh.indices.end(), {first, first + k, first + k + 1});
    }
    return mesh;
}

} // namespace

RefMesh tessellate(const Primitive& p) {
    switch (p.kind) {
    case PrimitiveKind::Sphere:
        return sphere(p);
    case PrimitiveKind::Cylinder:
        return cylinderOrCone(p, false);
    case PrimitiveKind::Cone:
        return cylinderOrCone(p, true);
    case PrimitiveKind::Cube:
        return cube(p);
    case PrimitiveKind::Plane:
        return plane(p);
    case PrimitiveKind::Torus:
        return torus(p);
    case PrimitiveKind::House:
        return house();
    }
    return {};
}

} // namespace trompe::reference

namespace trompe::reference {

std::vector<glm::dvec3> cornerNormals(const std::vector<float>& positions, const std::vector<uint32_t>& indices, NormalWeighting weighting,
                                      double creaseDegrees) {
    using glm::dvec3;
    auto at = [&](uint32_t v) { return dvec3(positions[3 * size_t(v)], positions[3 * size_t(v) + 1], positions[3 * size_t(v) + 2]); };
    // Welded: one id per distinct position (−0 and 0 alike).
    std::map<std::array<double, 3>, uint32_t> ids;
    std::vector<uint32_t> weld(positions.size() / 3);
    for (size_t v = 0; v < weld.size(); ++v) {
        dvec3 p = at(uint32_t(v)) + dvec3(0.0);
        weld[v] = ids.emplace(std::array<double, 3>{p.x, p.y, p.z}, uint32_t(ids.size())).first->second;
    }
    const size_t triangles = indices.size() / 3;
    std::vector<dvec3> face(triangles, dvec3(0.0));
    std::vector<std::array<double, 3>> weight(triangles, {0, 0, 0});
    std::vector<std::vector<size_t>> around(ids.size()); // triangles with a corner at each welded position, in order
    for (size_t t = 0; t < triangles; ++t) {
        dvec3 p[3] = {at(indices[3 * t]), at(indices[3 * t + 1]), at(indices[3 * t + 2])};
        dvec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
        double twiceArea = glm::length(n);
        if (!(twiceArea > 0) || !std::isfinite(twiceArea)) continue; // zero area: no direction
        face[t] = n / twiceArea;
        for (int c = 0; c < 3; ++c) {
            // uniform: 1; area: the triangle's area; angle: the corner's angle.
            dvec3 e1 = p[(c + 1) % 3] - p[c], e2 = p[(c + 2) % 3] - p[c];
            double angle = glm::length(e1) > 0 && glm::length(e2) > 0 ? std::acos(std::clamp(glm::dot(glm::normalize(e1), glm::normalize(e2)), -1.0, 1.0)) : 0;
            weight[t][c] = weighting == NormalWeighting::Area ? twiceArea / 2 : weighting == NormalWeighting::Angle ? angle : 1;
            std::vector<size_t>& list = around[weld[indices[3 * t + c]]];
            if (list.empty() || list.back() != t) list.push_back(t);
        }
    }
    const double cosCrease = std::cos(creaseDegrees * pi / 180);
    std::vector<dvec3> out(indices.size(), dvec3(0, 0, 1));
    for (size_t t = 0; t < triangles; ++t)
        for (int c = 0; c < 3; ++c) {
            uint32_t w = weld[indices[3 * t + c]];
            bool flat = glm::length(face[t]) == 0; // a zero-area triangle's corner: every face around it
            dvec3 sum(0.0);
            for (size_t u : around[w]) {
                if (creaseDegrees < 180 && !flat && glm::dot(face[t], face[u]) < cosCrease - 1e-12) continue;
                for (int k = 0; k < 3; ++k)
                    if (weld[indices[3 * u + size_t(k)]] == w) sum += weight[u][k] * face[u];
            }
            double l = glm::length(sum);
            if (l > 1e-12 && std::isfinite(l))
                out[3 * t + size_t(c)] = sum / l;
            else if (!around[w].empty())
                out[3 * t + size_t(c)] = face[around[w].front()];
        }
    return out;
}

} // namespace trompe::reference
