#include "Geometry.h"

#include "protocol/Resolve.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <tuple>
#include <unordered_map>
#include <vector>

namespace trompe {

namespace {

using D3 = std::array<double, 3>;

D3 sub(const D3& a, const D3& b) {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
D3 cross(const D3& a, const D3& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const D3& a, const D3& b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double norm(const D3& a) {
    return std::sqrt(dot(a, a));
}

class Builder {
public:
    explicit Builder(MeshData& mesh) : mesh_(mesh) {}

    uint32_t vertex(const D3& p, const D3& n, double u, double v) {
        for (int k = 0; k < 3; ++k) mesh_.positions.push_back(float(p[k]));
        double l = norm(n);
        for (int k = 0; k < 3; ++k) mesh_.normals.push_back(float(n[k] / l));
        mesh_.uvs.push_back(float(u));
        mesh_.uvs.push_back(float(v));
        return uint32_t(mesh_.positions.size() / 3 - 1);
    }

    // Emits the triangle {a, b, c}, wound counter-clockwise seen from outside, "outside" being
    // the side the vertex normals point to.
    void triangle(uint32_t a, uint32_t b, uint32_t c) {
        D3 pa = position(a), pb = position(b), pc = position(c);
        D3 n = cross(sub(pb, pa), sub(pc, pa));
        D3 outward{};
        for (uint32_t i : {a, b, c})
            for (int k = 0; k < 3; ++k) outward[k] += mesh_.normals[3 * i + k];
        if (dot(n, outward) < 0) std::swap(b, c);
        mesh_.indices.insert(mesh_.indices.end(), {a, b, c});
    }

    // A grid quad a = (i, j), b = (i, j+1), c = (i+1, j+1), d = (i+1, j), split along a–c.
    void quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d, bool dropAbc = false, bool dropAcd = false) {
        if (!dropAbc) triangle(a, b, c);
        if (!dropAcd) triangle(a, c, d);
    }

private:
    D3 position(size_t i) const { return {mesh_.positions[3 * i], mesh_.positions[3 * i + 1], mesh_.positions[3 * i + 2]}; }
    MeshData& mesh_;
};

double phiOf(double i, int slices) {
    return -M_PI + 2 * M_PI * i / slices;
}

void sphere(Builder& b, double r, int slices, int stacks) {
    auto index = [&](int i, int j) { return uint32_t(j * (slices + 1) + i); };
    for (int j = 0; j <= stacks; ++j) {
        double theta = M_PI * j / stacks;
        for (int i = 0; i <= slices; ++i) {
            double phi = phiOf(i, slices), u = double(i) / slices;
            // Pole vertices serve one slice each: (i, 0) slice i, (i, stacks) slice i − 1.
            if (j == 0) phi = phiOf(i + 0.5, slices), u = (i + 0.5) / slices;
            if (j == stacks) phi = phiOf(i - 0.5, slices), u = (i - 0.5) / slices;
            D3 n{std::sin(theta) * std::sin(phi), std::cos(theta), std::sin(theta) * std::cos(phi)};
            if (j == 0) n = {0, 1, 0};
            if (j == stacks) n = {0, -1, 0};
            b.vertex({r * n[0], r * n[1], r * n[2]}, n, u, 1.0 - double(j) / stacks);
        }
    }
    for (int j = 0; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) b.quad(index(i, j), index(i, j + 1), index(i + 1, j + 1), index(i + 1, j), j == stacks - 1, j == 0);
}

void cylinderOrCone(Builder& b, const Primitive& p, bool cone) {
    double r = p.radius, h = p.height;
    int slices = p.slices;
    uint32_t first = 0;
    for (int j = 0; j <= 1; ++j) {
        double y = j == 0 ? h / 2 : -h / 2;
        for (int i = 0; i <= slices; ++i) {
            double phi = phiOf(i, slices), u = double(i) / slices;
            bool apex = cone && j == 0;
            if (apex) phi = phiOf(i + 0.5, slices), u = (i + 0.5) / slices;
            D3 n = cone ? D3{h * std::sin(phi), r, h * std::cos(phi)} : D3{std::sin(phi), 0, std::cos(phi)};
            D3 pos = apex ? D3{0, y, 0} : D3{r * std::sin(phi), y, r * std::cos(phi)};
            uint32_t v = b.vertex(pos, n, u, (y + h / 2) / h);
            if (j == 0 && i == 0) first = v;
        }
    }
    auto index = [&](int i, int j) { return first + uint32_t(j * (slices + 1) + i); };
    for (int i = 0; i < slices; ++i) b.quad(index(i, 0), index(i, 1), index(i + 1, 1), index(i + 1, 0), false, cone);
    if (!p.caps) return;
    for (int top = 1; top >= 0; --top) {
        if (cone && top) continue; // a cone has only its base cap
        double y = top ? h / 2 : -h / 2;
        D3 n{0, top ? 1.0 : -1.0, 0};
        double vs = top ? -1.0 : 1.0; // v = ½ − z/2r on top, ½ + z/2r on the bottom
        uint32_t centre = b.vertex({0, y, 0}, n, 0.5, 0.5);
        std::vector<uint32_t> ring;
        for (int i = 0; i <= slices; ++i) {
            double phi = phiOf(i, slices), x = r * std::sin(phi), z = r * std::cos(phi);
            ring.push_back(b.vertex({x, y, z}, n, 0.5 + x / (2 * r), 0.5 + vs * z / (2 * r)));
        }
        for (int i = 0; i < slices; ++i) b.triangle(centre, ring[i], ring[i + 1]);
    }
}

void cube(Builder& b, double size) {
    struct Face {
        D3 n, uDir, vDir;
    };
    // Each face reads unmirrored from outside, with uDir × vDir = n: the box mapping of that face.
    const Face faces[] = {{{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}, {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}}, {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},
                          {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}, {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}}};
    double h = size / 2;
    for (const Face& f : faces) {
        uint32_t v[2][2];
        for (int i = 0; i <= 1; ++i)
            for (int j = 0; j <= 1; ++j) {
                D3 p{};
                for (int k = 0; k < 3; ++k) p[k] = f.n[k] * h + f.uDir[k] * size * (i - 0.5) + f.vDir[k] * size * (j - 0.5);
                v[i][j] = b.vertex(p, f.n, i, j);
            }
        b.quad(v[0][0], v[0][1], v[1][1], v[1][0]);
    }
}

void plane(Builder& b, double size, int n) {
    auto index = [&](int i, int j) { return uint32_t(j * (n + 1) + i); };
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            double u = double(i) / n, v = double(j) / n;
            b.vertex({size * (u - 0.5), 0, -size * (v - 0.5)}, {0, 1, 0}, u, v);
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) b.quad(index(i, j), index(i, j + 1), index(i + 1, j + 1), index(i + 1, j));
}

void torus(Builder& b, double R, double t, int slices, int stacks) {
    auto index = [&](int i, int j) { return uint32_t(j * (slices + 1) + i); };
    for (int j = 0; j <= stacks; ++j) {
        double psi = 2 * M_PI * j / stacks;
        for (int i = 0; i <= slices; ++i) {
            double phi = phiOf(i, slices);
            D3 n{std::cos(psi) * std::sin(phi), std::sin(psi), std::cos(psi) * std::cos(phi)};
            D3 p{(R + t * std::cos(psi)) * std::sin(phi), t * std::sin(psi), (R + t * std::cos(psi)) * std::cos(phi)};
            b.vertex(p, n, double(i) / slices, double(j) / stacks);
        }
    }
    for (int j = 0; j < stacks; ++j)
        for (int i = 0; i < slices; ++i) b.quad(index(i, j), index(i, j + 1), index(i + 1, j + 1), index(i + 1, j));
}

// The lecture's house, exactly as SCENE-FORMAT.md lists it: a unit-cube body, x, y, z ∈ [−1, 1],
// under a gable roof whose ridge runs from (0, 2, −1) to (0, 2, 1); 9 faces in the listed order,
// each with its own vertices and its flat normal, each a fan from its first vertex (16 triangles,
// already counter-clockwise seen from outside). The diagonals matter for flat and gouraud.
void house(Builder& b) {
    auto face = [&](const std::vector<D3>& corners, D3 n) {
        std::vector<uint32_t> v;
        v.reserve(corners.size());
        for (const D3& p : corners) v.push_back(b.vertex(p, n, 0, 0));
        for (size_t i = 1; i + 1 < v.size(); ++i) b.triangle(v[0], v[i], v[i + 1]);
    };
    const double s = 1 / std::sqrt(2.0);
    face({{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}}, {0, 0, 1});      // front wall
    face({{-1, 1, 1}, {1, 1, 1}, {0, 2, 1}}, {0, 0, 1});                    // front gable
    face({{-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}, {1, -1, -1}}, {0, 0, -1}); // back wall
    face({{-1, 1, -1}, {0, 2, -1}, {1, 1, -1}}, {0, 0, -1});                // back gable
    face({{1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}}, {1, 0, 0});      // right wall
    face({{1, 1, 1}, {1, 1, -1}, {0, 2, -1}, {0, 2, 1}}, {s, s, 0});        // right roof
    face({{-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}, {-1, -1, -1}}, {-1, 0, 0}); // left wall
    face({{-1, 1, 1}, {0, 2, 1}, {0, 2, -1}, {-1, 1, -1}}, {-s, s, 0});     // left roof
    face({{-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}}, {0, -1, 0}); // floor
}

D3 positionOf(const MeshData& m, size_t i) {
    return {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
}

} // namespace

void MeshData::computeBounds() {
    boundsMin = {HUGE_VAL, HUGE_VAL, HUGE_VAL};
    boundsMax = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (size_t i = 0; i < positions.size(); i += 3)
        for (int k = 0; k < 3; ++k) {
            boundsMin[k] = std::min(boundsMin[k], double(positions[i + k]));
            boundsMax[k] = std::max(boundsMax[k], double(positions[i + k]));
        }
    if (positions.empty()) boundsMin = boundsMax = {0, 0, 0};
}

bool isClosedTwoManifold(const MeshData& mesh, size_t maxTriangles) {
    size_t triangles = mesh.triangleCount();
    if (triangles < 4 || triangles > maxTriangles) return false;
    double extent = 0;
    for (int k = 0; k < 3; ++k) extent = std::max(extent, mesh.boundsMax[k] - mesh.boundsMin[k]);
    if (!(extent > 0)) return false;
    // Weld: positions on a grid of extent·1e-9 (seam vertices differ by ~1e-16 of it); a pair
    // that straddles a grid line stays apart, which can only make the mesh look open.
    const double cell = extent * 1e-9;
    struct Key {
        int64_t x, y, z;
        bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
    };
    struct KeyHash {
        size_t operator()(const Key& k) const { return size_t(k.x * 73856093) ^ size_t(k.y * 19349663) ^ size_t(k.z * 83492791); }
    };
    std::unordered_map<Key, uint32_t, KeyHash> ids;
    ids.reserve(mesh.vertexCount());
    std::vector<uint32_t> welded(mesh.vertexCount());
    for (size_t v = 0; v < mesh.vertexCount(); ++v) {
        Key key{};
        int64_t* c[3] = {&key.x, &key.y, &key.z};
        for (int k = 0; k < 3; ++k) *c[k] = int64_t(std::llround((mesh.positions[3 * v + k] - mesh.boundsMin[k]) / cell));
        welded[v] = ids.emplace(key, uint32_t(ids.size())).first->second;
    }
    std::vector<uint64_t> edges;
    edges.reserve(3 * triangles);
    for (size_t t = 0; t < triangles; ++t) {
        uint32_t a = welded[mesh.indices[3 * t]], b = welded[mesh.indices[3 * t + 1]], c = welded[mesh.indices[3 * t + 2]];
        if (a == b || b == c || c == a) continue; // no area: never drawn
        for (auto [from, to] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) edges.push_back(uint64_t(from) << 32 | to);
    }
    if (edges.empty()) return false;
    // Closed and consistently wound: the edges, sorted, are their own reverses, sorted, and none repeats.
    std::vector<uint64_t> reversed(edges.size());
    for (size_t i = 0; i < edges.size(); ++i) reversed[i] = (edges[i] << 32) | (edges[i] >> 32);
    std::sort(edges.begin(), edges.end());
    std::sort(reversed.begin(), reversed.end());
    if (edges != reversed) return false;
    if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return false;
    // Facing out: each connected part's signed volume (divergence theorem) is positive.
    std::vector<uint32_t> parent(ids.size());
    for (uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
    auto root = [&](uint32_t i) {
        while (parent[i] != i) i = parent[i] = parent[parent[i]];
        return i;
    };
    for (size_t t = 0; t < triangles; ++t) {
        uint32_t a = root(welded[mesh.indices[3 * t]]);
        for (int k = 1; k < 3; ++k) parent[root(welded[mesh.indices[3 * t + k]])] = a;
    }
    std::unordered_map<uint32_t, double> volume;
    D3 centre{};
    for (int k = 0; k < 3; ++k) centre[k] = (mesh.boundsMin[k] + mesh.boundsMax[k]) / 2;
    for (size_t t = 0; t < triangles; ++t) {
        D3 p[3];
        for (int k = 0; k < 3; ++k) p[k] = sub(positionOf(mesh, mesh.indices[3 * t + k]), centre);
        volume[root(welded[mesh.indices[3 * t]])] += dot(p[0], cross(p[1], p[2])) / 6;
    }
    for (auto [part, v] : volume)
        if (!(v > 1e-12 * extent * extent * extent)) return false;
    return true;
}

bool primitiveIsClosed(const Primitive& p) {
    switch (p.kind) {
    case PrimitiveKind::Plane:
        return false;
    case PrimitiveKind::Cylinder:
    case PrimitiveKind::Cone:
        return p.caps;
    default:
        return true;
    }
}

MeshData tessellate(const Primitive& p) {
    MeshData mesh;
    Builder b(mesh);
    switch (p.kind) {
    case PrimitiveKind::Sphere:
        sphere(b, p.radius, p.slices, p.stacks);
        break;
    case PrimitiveKind::Cylinder:
        cylinderOrCone(b, p, false);
        break;
    case PrimitiveKind::Cone:
        cylinderOrCone(b, p, true);
        break;
    case PrimitiveKind::Cube:
        cube(b, p.size);
        break;
    case PrimitiveKind::Plane:
        plane(b, p.size, p.subdivisions);
        break;
    case PrimitiveKind::Torus:
        torus(b, p.radius, p.tube, p.slices, p.stacks);
        break;
    case PrimitiveKind::House:
        house(b);
        mesh.uvs.clear(); // no natural uvs
        break;
    }
    mesh.computeBounds();
    return mesh;
}

namespace {

// A triangle corner's share of its vertex normal: 1 (uniform), the triangle's area, or the
// corner's angle. `area2` is twice the area.
double cornerWeightOf(NormalWeighting weighting, const D3 p[3], int c, double area2) {
    if (weighting == NormalWeighting::Area) return area2 / 2;
    if (weighting != NormalWeighting::Angle) return 1;
    D3 e1 = sub(p[(c + 1) % 3], p[c]), e2 = sub(p[(c + 2) % 3], p[c]);
    double l1 = norm(e1), l2 = norm(e2);
    return (l1 > 0 && l2 > 0) ? std::acos(std::clamp(dot(e1, e2) / (l1 * l2), -1.0, 1.0)) : 0;
}

// Normals split at creases: each triangle corner averages (with the weighting) the faces around
// its welded vertex whose normals are within `creaseDegrees` of its own face's; corners of one
// vertex with different results become separate vertices.
void computeCreasedNormals(MeshData& mesh, NormalWeighting weighting, double creaseDegrees, const std::vector<uint32_t>& weld) {
    size_t triangles = mesh.triangleCount();
    std::vector<D3> faceNormal(triangles, D3{0, 0, 0});
    std::vector<std::array<double, 3>> cornerWeight(triangles, {0, 0, 0});
    std::vector<std::vector<size_t>> cornersAt(mesh.vertexCount());
    for (size_t t = 0; t < triangles; ++t) {
        const uint32_t* idx = &mesh.indices[3 * t];
        D3 p[3] = {positionOf(mesh, idx[0]), positionOf(mesh, idx[1]), positionOf(mesh, idx[2])};
        D3 n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
        double area2 = norm(n);
        if (!(area2 > 0) || !std::isfinite(area2)) continue;
        faceNormal[t] = {n[0] / area2, n[1] / area2, n[2] / area2};
        for (int c = 0; c < 3; ++c) {
            double w = cornerWeightOf(weighting, p, c, area2);
            cornerWeight[t][c] = w;
            cornersAt[weld[idx[c]]].push_back(3 * t + size_t(c));
        }
    }
    const double cosCrease = std::cos(creaseDegrees * M_PI / 180.0);
    MeshData out;
    out.indices.resize(mesh.indices.size());
    std::map<std::tuple<uint32_t, float, float, float>, uint32_t> split; // (vertex, normal) → new vertex
    for (size_t corner = 0; corner < mesh.indices.size(); ++corner) {
        size_t t = corner / 3;
        size_t v = mesh.indices[corner];
        D3 sum{0, 0, 0};
        const D3& own = faceNormal[t];
        bool degenerate = norm(own) == 0;
        for (size_t other : cornersAt[weld[v]]) {
            const D3& n = faceNormal[other / 3];
            if (!degenerate && dot(own, n) < cosCrease - 1e-12) continue;
            for (int k = 0; k < 3; ++k) sum[k] += cornerWeight[other / 3][other % 3] * n[k];
        }
        double l = norm(sum);
        if (!(l > 1e-12) || !std::isfinite(l)) sum = degenerate ? D3{0, 0, 1} : own, l = norm(sum);
        float n[3] = {float(sum[0] / l), float(sum[1] / l), float(sum[2] / l)};
        auto [it, fresh] = split.emplace(std::make_tuple(v, n[0], n[1], n[2]), uint32_t(out.positions.size() / 3));
        if (fresh) {
            out.positions.insert(out.positions.end(), mesh.positions.begin() + 3 * v, mesh.positions.begin() + 3 * v + 3);
            out.normals.insert(out.normals.end(), n, n + 3);
            if (!mesh.uvs.empty()) out.uvs.insert(out.uvs.end(), mesh.uvs.begin() + 2 * v, mesh.uvs.begin() + 2 * v + 2);
            if (!mesh.colors.empty()) out.colors.insert(out.colors.end(), mesh.colors.begin() + 4 * v, mesh.colors.begin() + 4 * v + 4);
        }
        out.indices[corner] = it->second;
    }
    out.origin = mesh.origin;
    out.boundsMin = mesh.boundsMin;
    out.boundsMax = mesh.boundsMax;
    mesh = std::move(out);
}

} // namespace

void computeNormals(MeshData& mesh, NormalWeighting weighting, double creaseDegrees) {
    size_t count = mesh.vertexCount();
    // Weld equal positions: each vertex maps to the first vertex with its position.
    std::map<std::tuple<float, float, float>, uint32_t> firstAt;
    std::vector<uint32_t> weld(count);
    for (uint32_t i = 0; i < count; ++i) {
        size_t at = 3 * size_t(i);
        auto key = std::make_tuple(mesh.positions[at] + 0.0f, mesh.positions[at + 1] + 0.0f, mesh.positions[at + 2] + 0.0f);
        weld[i] = firstAt.emplace(key, i).first->second;
    }
    if (creaseDegrees < 180) return computeCreasedNormals(mesh, weighting, creaseDegrees, weld);
    std::vector<D3> sum(count, D3{0, 0, 0});
    std::vector<D3> fallback(count, D3{0, 0, 0});
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        uint32_t idx[3] = {mesh.indices[t], mesh.indices[t + 1], mesh.indices[t + 2]};
        D3 p[3] = {positionOf(mesh, idx[0]), positionOf(mesh, idx[1]), positionOf(mesh, idx[2])};
        D3 n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
        double area2 = norm(n);
        if (!(area2 > 0) || !std::isfinite(area2)) continue; // zero-area: no direction to give
        D3 unit{n[0] / area2, n[1] / area2, n[2] / area2};
        for (int c = 0; c < 3; ++c) {
            double w = cornerWeightOf(weighting, p, c, area2);
            uint32_t v = weld[idx[c]];
            for (int k = 0; k < 3; ++k) sum[v][k] += w * unit[k];
            if (norm(fallback[v]) == 0) fallback[v] = unit;
        }
    }
    mesh.normals.assign(3 * count, 0.0f);
    for (size_t i = 0; i < count; ++i) {
        uint32_t v = weld[i];
        D3 n = sum[v];
        double l = norm(n);
        // A sum that (nearly) cancels, e.g. two opposite faces, has no reliable direction.
        if (!(l > 1e-12) || !std::isfinite(l)) n = fallback[v], l = norm(n);
        if (!(l > 0)) n = {0, 0, 1}, l = 1;
        for (int k = 0; k < 3; ++k) mesh.normals[3 * i + k] = float(n[k] / l);
    }
}

MeshData buildMesh(const Mesh& mesh) {
    MeshData data;
    if (auto* prim = std::get_if<Primitive>(&mesh.source)) {
        data = tessellate(*prim);
    } else if (auto* in = std::get_if<InlineMesh>(&mesh.source)) {
        // Recentre in double: positions far from the origin (1e6) keep their float precision
        // relative to the mesh, and the offset goes into the model matrix (FramePlan).
        std::array<double, 3> lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
        for (size_t i = 0; i < in->positions.size(); ++i) lo[i % 3] = std::min(lo[i % 3], in->positions[i]), hi[i % 3] = std::max(hi[i % 3], in->positions[i]);
        for (int k = 0; k < 3; ++k) data.origin[k] = (lo[k] + hi[k]) / 2;
        data.positions.resize(in->positions.size());
        for (size_t i = 0; i < in->positions.size(); ++i) data.positions[i] = float(in->positions[i] - data.origin[i % 3]);
        data.normals = in->normals;
        data.uvs = in->uvs;
        data.colors = in->colors;
        data.indices = in->indices;
        if (data.indices.empty()) {
            data.indices.resize(data.vertexCount());
            for (size_t i = 0; i < data.indices.size(); ++i) data.indices[i] = uint32_t(i);
        }
        data.computeBounds();
    } else {
        assert(!"mesh files are refused by the parser");
    }
    if (resolveMesh(mesh).computeNormals) computeNormals(data, mesh.normalWeighting, mesh.creaseAngle);
    return data;
}

} // namespace trompe
