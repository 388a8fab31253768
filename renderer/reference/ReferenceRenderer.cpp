#include "ReferenceRenderer.h"
#include "Mapping.h"
#include "Primitives.h"

#include "assets/TextureImage.h"
#include "protocol/Resolve.h"
#include "renderer/FramePlan.h"
#include "renderer/Geometry.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace trompe::reference {

namespace {

using glm::dvec3;
using glm::dvec4;

dvec3 vec(const Vec3& v) {
    return {v[0], v[1], v[2]};
}

struct Camera {
    dvec3 eye, forward, right, up;
    bool orthographic;
    double halfHeight, halfWidth; // tan(fov/2)-scaled (perspective) or world units (orthographic)
};

Camera cameraOf(const Scene& scene, const trompe::Camera& camera) {
    Camera c;
    c.eye = vec(camera.eye);
    c.forward = glm::normalize(vec(camera.target) - c.eye);
    c.right = glm::normalize(glm::cross(c.forward, vec(camera.up)));
    c.up = glm::cross(c.right, c.forward);
    c.orthographic = camera.type == CameraType::Orthographic;
    double aspect = double(scene.output.width) / scene.output.height;
    c.halfHeight = c.orthographic ? camera.height / 2 : std::tan(camera.fovY * M_PI / 360.0);
    c.halfWidth = c.halfHeight * aspect;
    return c;
}

Camera cameraOf(const Scene& scene) {
    return cameraOf(scene, scene.camera);
}

struct Ray {
    dvec3 origin, direction;
};

Ray rayThrough(const Camera& c, double ndcX, double ndcY) {
    if (c.orthographic) return {c.eye + c.right * (ndcX * c.halfWidth) + c.up * (ndcY * c.halfHeight), c.forward};
    return {c.eye, glm::normalize(c.forward + c.right * (ndcX * c.halfWidth) + c.up * (ndcY * c.halfHeight))};
}

// Set by any discrete choice (texel, toon band, spot cone edge) whose deciding quantity lies within
// the Conformance rule's 10⁻⁵ of its tie, during one pixel's evaluations: either side conforms.
thread_local bool tieSeen = false;
constexpr double tieTolerance = 1e-5;
void noteTie(double quantity, double threshold, double tolerance = tieTolerance) {
    if (std::fabs(quantity - threshold) <= tolerance) tieSeen = true;
}

// The box face (the dominant axis of n, ties x, y, z) or the cylinder cap (|n̂·a| > cos 45°) of a
// triangle with geometric normal n, within 10⁻⁵ of its tie.
bool mappingTie(const UvMapping& mapping, const dvec3& n) {
    double l = glm::length(n);
    if (l == 0) return false;
    dvec3 a = glm::abs(n / l);
    double along = a[mapping.axis == Axis::X ? 0 : mapping.axis == Axis::Y ? 1 : 2];
    bool capTie = std::fabs(along - std::sqrt(0.5)) <= tieTolerance;
    double hi = std::max({a.x, a.y, a.z}), mid = a.x + a.y + a.z - hi - std::min({a.x, a.y, a.z});
    bool faceTie = hi - mid <= tieTolerance;
    return mapping.type == UvMappingType::Box ? faceTie : capTie || (along > std::sqrt(0.5) && faceTie);
}

double srgbEncode(double c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

// One object in world space.
struct WorldMesh {
    // Texturing (null texture: untextured).
    const Texture* texture = nullptr;
    const TextureTexels* texels = nullptr;
    UvMapping mapping;
    UvFrame frame{};
    dvec3 origin{0.0};
    std::vector<dvec3> objectPositions; // relative to origin
    std::vector<double> cornerUvs;      // 6 per triangle: given uvs or the mapping per corner
    size_t object;
    std::vector<dvec3> positions, normals, colors; // world positions, world unit vertex normals, vertex colours (RGB)
    std::vector<uint32_t> indices;
    bool mirrored;
    Cull cull = Cull::None;
    std::vector<bool> mappingTie; // per triangle: its box face or cylinder cap is within 10⁻⁵ of a tie
    // Culling as glCullFace: a surface facing the ray (front) or not, per the object's setting.
    bool culled(bool front) const { return (cull == Cull::Back && !front) || (cull == Cull::Front && front); }
    bool analyticSphere = false;
    glm::dmat4 model, inverseModel;
    glm::dmat3 normalMatrix;
    double radius = 1;
};

constexpr double coplanarTolerance = 1e-5; // relative, in ray distance

struct Hit {
    double t = HUGE_VAL;
    const WorldMesh* mesh = nullptr;
    size_t triangle = 0;
    double b[3] = {0, 0, 0}; // barycentrics
    dvec3 position{0.0};
    dvec3 sphereNormal{0.0}; // analytic sphere: world unit normal
    // Clipping, as the GL clips: only surfaces with view depth (P − eye)·forward in [near, far].
    dvec3 eye{0.0}, forward{0.0};
    double near = -HUGE_VAL, far = HUGE_VAL;
    bool coplanar = false; // another object's surface within coplanarTolerance of this one
    bool clipped(const dvec3& p) const {
        double z = glm::dot(p - eye, forward);
        return z < near || z > far;
    }
};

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
    if (dist <= 0 || dist > hit.t * (1 + coplanarTolerance) || hit.clipped(ray.origin + dist * ray.direction)) return;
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

void intersectSphere(const Ray& ray, const WorldMesh& m, Hit& hit) {
    dvec3 o = dvec3(m.inverseModel * dvec4(ray.origin, 1.0));
    dvec3 d = dvec3(m.inverseModel * dvec4(ray.direction, 0.0)); // not unit: t stays the world parameter
    double a = glm::dot(d, d), b = glm::dot(o, d), c = glm::dot(o, o) - m.radius * m.radius;
    double disc = b * b - a * c;
    if (disc < 0) return;
    double s = std::sqrt(disc);
    for (double t : {(-b - s) / a, (-b + s) / a}) {
        if (t <= 0 || t >= hit.t || hit.clipped(ray.origin + t * ray.direction)) continue;
        dvec3 p = o + t * d, normal = glm::normalize(m.normalMatrix * (p / m.radius));
        if (m.cull != Cull::None && m.culled(glm::dot(normal, ray.direction) < 0)) continue;
        hit.t = t;
        hit.mesh = &m;
        hit.position = ray.origin + t * ray.direction;
        hit.sphereNormal = normal;
        return;
    }
}

// Per-pixel tiles of candidate triangles, so that each ray tests only what projects near it.
class TileGrid {
public:
    TileGrid(int width, int height) : width_(width), height_(height), tilesX_((width + 7) / 8), tilesY_((height + 7) / 8), tiles_(size_t(tilesX_) * tilesY_) {}

    void add(const Camera& c, const WorldMesh& m, size_t t) {
        double minX = HUGE_VAL, maxX = -HUGE_VAL, minY = HUGE_VAL, maxY = -HUGE_VAL;
        for (int k = 0; k < 3; ++k) {
            dvec3 rel = m.positions[m.indices[3 * t + k]] - c.eye;
            double z = glm::dot(rel, c.forward);
            if (!c.orthographic && z <= 1e-9) return addEverywhere(m, t); // crosses the eye plane
            double x = glm::dot(rel, c.right) / ((c.orthographic ? 1 : z) * c.halfWidth);
            double y = glm::dot(rel, c.up) / ((c.orthographic ? 1 : z) * c.halfHeight);
            minX = std::min(minX, x), maxX = std::max(maxX, x), minY = std::min(minY, y), maxY = std::max(maxY, y);
        }
        // NDC → pixel columns/rows, padded by a pixel for rounding.
        int x0 = int(std::floor((minX + 1) / 2 * width_)) - 1, x1 = int(std::floor((maxX + 1) / 2 * width_)) + 1;
        int y0 = int(std::floor((1 - maxY) / 2 * height_)) - 1, y1 = int(std::floor((1 - minY) / 2 * height_)) + 1;
        x0 = std::max(x0, 0), y0 = std::max(y0, 0), x1 = std::min(x1, width_ - 1), y1 = std::min(y1, height_ - 1);
        for (int ty = y0 / 8; ty <= y1 / 8 && y0 <= y1; ++ty)
            for (int tx = x0 / 8; tx <= x1 / 8 && x0 <= x1; ++tx) tiles_[size_t(ty) * tilesX_ + tx].push_back({&m, t});
    }

    const std::vector<std::pair<const WorldMesh*, size_t>>& at(int x, int y) const { return tiles_[size_t(y / 8) * tilesX_ + x / 8]; }
    const std::vector<std::pair<const WorldMesh*, size_t>>& everywhere() const { return everywhere_; }

private:
    void addEverywhere(const WorldMesh& m, size_t t) { everywhere_.push_back({&m, t}); }
    int width_, height_, tilesX_, tilesY_;
    std::vector<std::vector<std::pair<const WorldMesh*, size_t>>> tiles_;
    std::vector<std::pair<const WorldMesh*, size_t>> everywhere_;
};

double srgbDecode(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// Texel index i on an axis of n texels under a wrap mode; −1: the border.
int wrapIndex(int i, int n, Wrap w) {
    switch (w) {
    case Wrap::Repeat:
        return ((i % n) + n) % n;
    case Wrap::MirroredRepeat: {
        int m = ((i % (2 * n)) + 2 * n) % (2 * n);
        return m < n ? m : 2 * n - 1 - m;
    }
    case Wrap::Clamp:
        return std::clamp(i, 0, n - 1);
    case Wrap::ClampToBorder:
        return i < 0 || i >= n ? -1 : i;
    }
    return 0;
}

// GL's nearest or bilinear lookup on level 0 (trilinear is approximated by linear: it is not
// reference-exact by the format), texels decoded from sRGB when the output is sRGB.
dvec4 sampleTexture(const Texture& tex, const TextureTexels& t, double u, double v, bool srgb) {
    auto texel = [&](int x, int y) {
        int i = wrapIndex(x, t.width, tex.wrapS), j = wrapIndex(y, t.height, tex.wrapT);
        if (i < 0 || j < 0) return dvec4(tex.borderColor[0], tex.borderColor[1], tex.borderColor[2], tex.borderColor[3]);
        auto c = t.at(i, j);
        dvec4 out(c[0], c[1], c[2], c[3]);
        if (srgb && t.encoded()) out = dvec4(srgbDecode(out.r), srgbDecode(out.g), srgbDecode(out.b), out.a);
        return out;
    };
    double x = u * t.width, y = v * t.height;
    if (tex.filter == Filter::Nearest) {
        // The texel is chosen by u and v: a perturbation of 10⁻⁵ moves x by 10⁻⁵·W texels.
        noteTie(x, std::round(x), tieTolerance * t.width);
        noteTie(y, std::round(y), tieTolerance * t.height);
        return texel(int(std::floor(x)), int(std::floor(y)));
    }
    double fx = x - 0.5, fy = y - 0.5;
    int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    double ax = fx - x0, ay = fy - y0;
    return (1 - ax) * (1 - ay) * texel(x0, y0) + ax * (1 - ay) * texel(x0 + 1, y0) + (1 - ax) * ay * texel(x0, y0 + 1) + ax * ay * texel(x0 + 1, y0 + 1);
}

dvec3 shadeSums(const LightSums& s, const ResolvedObject& object, const dvec3& vc, bool withSpecular) {
    const Material& m = *object.material;
    dvec3 c = vec(m.emission);
    for (int k = 0; k < 3; ++k) {
        c[k] += object.materialDefaults.ambient[k] * vc[k] * s.ambient[k] + m.diffuse[k] * vc[k] * s.diffuse[k];
        if (withSpecular) c[k] += m.specular[k] * s.specular[k];
    }
    return c;
}

} // namespace

namespace {

// Calls visit(light, weight, N·L, specular base) for every enabled non-ambient light at P, where
// weight = att·spot and the specular base is max(R·V, 0) (or max(N·H, 0) for Blinn).
template <class Visit> void forEachLight(const Scene& scene, const dvec3& P, const dvec3& N, const dvec3& V, Visit visit) {
    // View-space lights need the camera's basis: view → world.
    Camera cam = cameraOf(scene);
    for (const Light& light : scene.lights) {
        if (!light.enabled || light.type == LightType::Ambient) continue;
        auto toWorld = [&](const Vec3& v, bool point) {
            dvec3 w = cam.right * v[0] + cam.up * v[1] - cam.forward * v[2];
            return point ? cam.eye + w : w;
        };
        dvec3 position = light.viewSpace ? toWorld(light.position, true) : vec(light.position);
        dvec3 direction = glm::normalize(light.viewSpace ? toWorld(light.direction, false) : vec(light.direction));
        dvec3 L;
        double weight = 1;
        if (light.type == LightType::Directional) {
            L = -direction;
        } else {
            dvec3 toLight = position - P;
            double d = glm::length(toLight);
            L = d > 0 ? toLight / d : N;
            weight = 1 / (light.attenuation[0] + light.attenuation[1] * d + light.attenuation[2] * d * d);
            if (light.type == LightType::Spot) {
                double c = glm::dot(-L, direction);
                noteTie(c, std::cos(light.cutoff * M_PI / 180));
                weight *= c >= std::cos(light.cutoff * M_PI / 180) ? (light.exponent == 0 ? 1.0 : std::pow(std::max(c, 0.0), light.exponent)) : 0.0;
            }
        }
        double nl = glm::dot(N, L);
        double r = 0;
        if (nl > 0) {
            if (scene.specularModel == SpecularModel::Blinn) {
                dvec3 H = L + V;
                r = glm::length(H) > 0 ? std::max(glm::dot(N, glm::normalize(H)), 0.0) : 0.0;
            } else {
                r = std::max(glm::dot(2 * nl * N - L, V), 0.0);
            }
        }
        visit(light, weight, nl, r);
    }
}

double powZero(double x, double e) {
    return e == 0 ? 1.0 : std::pow(x, e);
} // 0⁰ = 1

// Toon: dt = max att·spot·max(N·L, 0); st = max att·spot·r^shininess where N·L > 0.
std::pair<double, double> toonTerms(const Scene& scene, double shininess, const dvec3& P, const dvec3& N, const dvec3& V) {
    double dt = 0, st = 0;
    forEachLight(scene, P, N, V, [&](const Light&, double weight, double nl, double r) {
        if (nl <= 0) return;
        dt = std::max(dt, weight * nl);
        st = std::max(st, weight * powZero(r, shininess));
    });
    return {dt, st};
}

} // namespace

LightSums lightAt(const Scene& scene, double shininess, const double Pp[3], const double Np[3], const double Vp[3]) {
    dvec3 P(Pp[0], Pp[1], Pp[2]), N(Np[0], Np[1], Np[2]), V(Vp[0], Vp[1], Vp[2]);
    LightSums s{};
    for (const Light& light : scene.lights)
        if (light.enabled && light.type == LightType::Ambient)
            for (int k = 0; k < 3; ++k) s.ambient[k] += light.color[k];
    forEachLight(scene, P, N, V, [&](const Light& light, double weight, double nl, double r) {
        for (int k = 0; k < 3; ++k) s.ambient[k] += weight * light.ambient[k];
        if (nl <= 0) return;
        double spec = powZero(r, shininess);
        for (int k = 0; k < 3; ++k) {
            s.diffuse[k] += weight * light.color[k] * nl;
            s.specular[k] += weight * light.color[k] * spec;
        }
    });
    return s;
}

namespace {

// The toon outline by the letter of SCENE-FORMAT.md, on the per-pixel object and view depth:
// for each toon pixel p, look for an edge pixel e of its object with Chebyshev distance < width.
// Where an edge decision is uncertain (a pixel of the 3×3 whose coverage changes within the jitter,
// or a depth ratio within 10⁻⁵ of 1.1), every pixel of the object that the decision could paint
// is a tie: the outline follows coverage, which the Conformance rule leaves to either side.
void paintOutlines(const Scene& scene, const ResolvedScene& resolved, Result& r, const std::vector<bool>& uncertainCover) {
    const int W = r.image.width, H = r.image.height;
    auto widthOf = [&](int object) {
        if (object < 0) return 0;
        const ResolvedObject& o = resolved.objects[size_t(object)];
        return o.shading == ShadingMode::Toon ? o.material->toon.outlineWidth : 0;
    };
    std::vector<char> uncertain(size_t(W) * H, 0);
    auto isEdge = [&](int x, int y) {
        size_t p = size_t(y) * W + x;
        bool edge = false;
        if (uncertainCover[p]) uncertain[p] = 1;
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                int qx = x + dx, qy = y + dy;
                if ((dx || dy) && qx >= 0 && qy >= 0 && qx < W && qy < H) {
                    size_t q = size_t(qy) * W + qx;
                    if (uncertainCover[q] || (r.object[q] >= 0 && std::fabs(r.viewDepth[q] - 1.1 * r.viewDepth[p]) <= 1e-5 * std::fabs(1.1 * r.viewDepth[p])))
                        uncertain[p] = 1;
                    if (r.object[q] < 0 || r.viewDepth[q] > 1.1 * r.viewDepth[p]) edge = true;
                }
            }
        return edge;
    };
    std::vector<char> edge(size_t(W) * H, 0);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) edge[size_t(y) * W + x] = widthOf(r.object[size_t(y) * W + x]) > 0 && isEdge(x, y);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            int w = widthOf(r.object[size_t(y) * W + x]);
            for (int ey = std::max(0, y - w + 1); ey <= std::min(H - 1, y + w - 1) && w > 0; ++ey)
                for (int ex = std::max(0, x - w + 1); ex <= std::min(W - 1, x + w - 1); ++ex)
                    if (uncertain[size_t(ey) * W + ex]) r.tie[size_t(y) * W + x] = true;
        }
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            size_t p = size_t(y) * W + x;
            int object = r.object[p], w = widthOf(object);
            bool painted = false;
            for (int ey = std::max(0, y - w + 1); ey <= std::min(H - 1, y + w - 1) && !painted && w > 0; ++ey)
                for (int ex = std::max(0, x - w + 1); ex <= std::min(W - 1, x + w - 1) && !painted; ++ex) {
                    size_t e = size_t(ey) * W + ex;
                    painted = edge[e] && r.object[e] == object;
                }
            if (!painted) continue;
            r.outline[p] = true;
            const Vec3& c = scene.materialOf(scene.objects[size_t(object)]).toon.outline;
            uint8_t* out = r.image.pixels.data() + p * r.image.channels;
            for (int k = 0; k < 3; ++k) {
                double v = scene.output.colorSpace == ColorSpace::Srgb ? srgbEncode(c[k]) : c[k];
                out[k] = uint8_t(std::floor(255 * v + 0.5));
                r.linear[4 * p + k] = c[k];
            }
            if (r.image.channels == 4) out[3] = 255;
            std::copy_n(out, r.image.channels, r.low.data() + p * r.image.channels);
            std::copy_n(out, r.image.channels, r.high.data() + p * r.image.channels);
        }
}

} // namespace

namespace {

struct FrameObject {
    size_t index;
    const MeshData* mesh;
    glm::dmat4 model;
    glm::dmat3 normalMatrix;
    bool mirrored;
};

struct Frame {
    std::vector<FrameObject> objects; // the visible ones, in order
    double near = 0, far = 0;
    bool drawNothing = false;
};

// SCENE-FORMAT.md, objects ("applied as T·R·S", the parser's matrix; "normals use the inverse
// transpose; a negative determinant flips which side is front") and camera (near/far "auto": "over
// the 8 transformed bounding-box corners of every visible object, with z = view depth, far = z_max +
// 0.01·|z_max| and near = z_min − 0.01·|z_min| (perspective: at least far/10⁴); where near = far both
// widen by 0.01·max(1, |z|); with nothing visible, or far ≤ 0 in perspective, only the background").
template <typename MeshOf> Frame frameOf(const Scene& scene, const Camera& cam, MeshOf meshOf) {
    Frame f;
    for (size_t k = 0; k < scene.objects.size(); ++k) {
        const Object& object = scene.objects[k];
        if (!object.visible) continue;
        const MeshData& mesh = meshOf(object.mesh);
        glm::dmat4 transform;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) transform[c][r] = object.transform[size_t(c) * 4 + size_t(r)]; // column-major, as GL
        glm::dmat4 local(1.0);
        local[3] = glm::dvec4(mesh.origin[0], mesh.origin[1], mesh.origin[2], 1.0);
        glm::dmat3 linear(transform);
        f.objects.push_back({k, &mesh, transform * local, glm::transpose(glm::inverse(linear)), glm::determinant(linear) < 0});
    }
    const trompe::Camera& camera = scene.camera;
    bool perspective = camera.type == CameraType::Perspective;
    double zMin = INFINITY, zMax = -INFINITY;
    for (const FrameObject& o : f.objects)
        for (int corner = 0; corner < 8; ++corner) {
            dvec3 q(corner & 1 ? o.mesh->boundsMax[0] : o.mesh->boundsMin[0], corner & 2 ? o.mesh->boundsMax[1] : o.mesh->boundsMin[1],
                    corner & 4 ? o.mesh->boundsMax[2] : o.mesh->boundsMin[2]);
            // The view depth, with the eye subtracted from the translation first (large offsets cancel).
            dvec3 fromEye = glm::dmat3(o.model) * q + (dvec3(o.model[3]) - cam.eye);
            double z = glm::dot(fromEye, cam.forward);
            zMin = std::min(zMin, z), zMax = std::max(zMax, z);
        }
    bool haveAuto = !f.objects.empty();
    double near = zMin - 0.01 * std::fabs(zMin), far = zMax + 0.01 * std::fabs(zMax);
    if (haveAuto && perspective && far <= 0) haveAuto = false;
    if (haveAuto && perspective) near = std::max(near, far / 1e4);
    if (haveAuto && near >= far) {
        double widen = 0.01 * std::max(1.0, std::fabs(near));
        near -= widen, far += widen;
        if (perspective) near = std::max(near, far / 1e4);
    }
    f.near = camera.near ? *camera.near : near;
    f.far = camera.far ? *camera.far : far;
    f.drawNothing = f.objects.empty() || ((!camera.near || !camera.far) && !haveAuto) || !(f.near < f.far) || (perspective && !(f.near > 0));
    return f;
}

} // namespace

namespace {

// A texture's texels: the procedurals from the format's formulas (textures, "checker" and
// "uv_grid"), here rather than by the product's generator; images and texel arrays as decoded.
Expected<TextureTexels> texelsOf(const Texture& texture) {
    auto procedural = [](int width, int height, auto colour) {
        TextureTexels t;
        t.width = width, t.height = height;
        t.rgba.resize(size_t(width) * height * 4);
        for (int y = 0; y < height; ++y) // y counted from t = 0
            for (int x = 0; x < width; ++x) {
                std::array<double, 3> c = colour(x, y);
                float* p = t.rgba.data() + (size_t(y) * width + x) * 4;
                p[0] = float(c[0]), p[1] = float(c[1]), p[2] = float(c[2]), p[3] = 1;
            }
        return t;
    };
    if (auto* checker = std::get_if<CheckerSource>(&texture.source))
        return procedural(checker->width, checker->height, [&](int x, int y) {
            // colors[(⌊x·cx/W⌋ + ⌊y·cy/H⌋) mod 2]
            long cell = long(std::floor(double(x) * checker->cellsX / checker->width)) + long(std::floor(double(y) * checker->cellsY / checker->height));
            const Vec3& c = cell % 2 ? checker->color1 : checker->color0;
            return std::array<double, 3>{c[0], c[1], c[2]};
        });
    if (auto* grid = std::get_if<UvGridSource>(&texture.source))
        return procedural(grid->width, grid->height, [&](int x, int y) {
            // (⌊8x/W⌋/7, ⌊8y/H⌋/7, 0.5), black where x mod (W/8) = 0 or y mod (H/8) = 0 (integer division)
            int cellW = grid->width / 8, cellH = grid->height / 8;
            bool line = (cellW == 0 || x % cellW == 0) || (cellH == 0 || y % cellH == 0);
            if (line) return std::array<double, 3>{0, 0, 0};
            return std::array<double, 3>{std::floor(8.0 * x / grid->width) / 7, std::floor(8.0 * y / grid->height) / 7, 0.5};
        });
    return decodeTexture(texture);
}

} // namespace

Result render(const Scene& given, const Options& options) {
    // A view renders the scene as if its camera were the scene's (view-space lights included).
    if (options.camera || !given.views.empty()) {
        Scene scene = given;
        scene.camera = options.camera ? *options.camera : given.views.front().camera;
        scene.views.clear();
        Options rest = options;
        rest.camera = nullptr;
        return render(scene, rest);
    }
    const Scene& scene = given;
    const ResolvedScene resolved = resolve(scene);
    const int W = scene.output.width, H = scene.output.height;
    Camera cam = cameraOf(scene);
    MeshCache meshes = buildMeshes(scene);

    std::map<std::string, TextureTexels> texels; // decoded once per texture
    std::map<std::string, MeshData> own;         // by mesh name: primitives tessellated here, meshes whose normals are computed here
    // compute_normals by the reference's own rule (cornerNormals), a vertex per triangle corner.
    auto withCornerNormals = [](const MeshData& in, const Mesh& mesh) {
        std::vector<glm::dvec3> normals = cornerNormals(in.positions, in.indices, mesh.normalWeighting, mesh.creaseAngle);
        MeshData d;
        d.origin = in.origin, d.boundsMin = in.boundsMin, d.boundsMax = in.boundsMax;
        for (size_t corner = 0; corner < in.indices.size(); ++corner) {
            size_t v = in.indices[corner];
            d.positions.insert(d.positions.end(), in.positions.begin() + 3 * v, in.positions.begin() + 3 * v + 3);
            for (int k = 0; k < 3; ++k) d.normals.push_back(float(normals[corner][k]));
            if (!in.uvs.empty()) d.uvs.insert(d.uvs.end(), in.uvs.begin() + 2 * v, in.uvs.begin() + 2 * v + 2);
            if (!in.colors.empty()) d.colors.insert(d.colors.end(), in.colors.begin() + 4 * v, in.colors.begin() + 4 * v + 4);
            d.indices.push_back(uint32_t(corner));
        }
        return d;
    };
    for (const auto& [name, mesh] : scene.meshes) {
        const bool computed = resolved.meshes.at(name).computeNormals;
        if (auto* prim = std::get_if<Primitive>(&mesh.source)) {
            RefMesh ref = reference::tessellate(*prim);
            MeshData d;
            for (size_t v = 0; v < ref.positions.size(); ++v) {
                for (int k = 0; k < 3; ++k) d.positions.push_back(float(ref.positions[v][k])), d.normals.push_back(float(ref.normals[v][k]));
                if (!ref.uvs.empty()) d.uvs.push_back(float(ref.uvs[v].x)), d.uvs.push_back(float(ref.uvs[v].y));
            }
            d.indices = std::move(ref.indices);
            for (int k = 0; k < 3; ++k) d.boundsMin[k] = INFINITY, d.boundsMax[k] = -INFINITY;
            for (const glm::dvec3& q : ref.positions)
                for (int k = 0; k < 3; ++k)
                    d.boundsMin[k] = std::min(d.boundsMin[k], double(float(q[k]))), d.boundsMax[k] = std::max(d.boundsMax[k], double(float(q[k])));
            own[name] = computed ? withCornerNormals(d, mesh) : std::move(d);
        } else if (std::holds_alternative<InlineMesh>(mesh.source) && computed && meshes.count(name)) {
            own[name] = withCornerNormals(*meshes.at(name), mesh);
        }
    }
    std::vector<WorldMesh> world;
    // The frame, from the scene and the format rather than the product's FramePlan: every visible
    // object with its model matrix (the transform, then the mesh's local origin), normal matrix and
    // mirroring, and near/far.
    Frame plan = frameOf(scene, cam, [&](const std::string& name) -> const MeshData& { return own.count(name) ? own.at(name) : *meshes.at(name); });
    world.reserve(plan.objects.size());
    for (const FrameObject& o : plan.objects) {
        WorldMesh m;
        m.object = o.index;
        m.model = o.model;
        m.inverseModel = glm::inverse(o.model);
        m.normalMatrix = o.normalMatrix;
        m.mirrored = o.mirrored;
        m.cull = scene.objects[o.index].cull;
        const Mesh& mesh = scene.meshes.at(scene.objects[o.index].mesh);
        if (auto* prim = std::get_if<Primitive>(&mesh.source); prim && prim->kind == PrimitiveKind::Sphere && options.analyticSpheres) {
            m.analyticSphere = true;
            m.radius = prim->radius;
        }
        // A primitive as the reference tessellates it from the format's text (Primitives.cpp), not as
        // the product does; inline meshes and files as read (their arrays are the data).
        const MeshData& data = *o.mesh;
        for (size_t v = 0; v < data.vertexCount(); ++v) {
            dvec3 p(data.positions[3 * v], data.positions[3 * v + 1], data.positions[3 * v + 2]);
            dvec3 n(data.normals[3 * v], data.normals[3 * v + 1], data.normals[3 * v + 2]);
            m.positions.push_back(dvec3(o.model * dvec4(p, 1.0)));
            m.normals.push_back(glm::normalize(o.normalMatrix * n));
            const Material& material = scene.materialOf(scene.objects[o.index]);
            bool useColors = !data.colors.empty() && material.vertexColors == VertexColors::Multiply;
            m.colors.push_back(useColors ? dvec3(data.colors[4 * v], data.colors[4 * v + 1], data.colors[4 * v + 2]) : dvec3(1.0));
        }
        m.indices = data.indices;
        const ResolvedObject& object = resolved.objects[o.index];
        const Material& material = *object.material;
        if (object.textured) {
            auto found = texels.find(*material.texture);
            if (found == texels.end()) {
                auto decoded = texelsOf(scene.textures.at(*material.texture));
                if (decoded) found = texels.emplace(*material.texture, std::move(decoded).value()).first;
            }
            if (found != texels.end()) {
                m.texture = &scene.textures.at(*material.texture);
                m.texels = &found->second;
                m.mapping = object.uvMapping;
                m.origin = dvec3(data.origin[0], data.origin[1], data.origin[2]);
                std::vector<dvec3> objectSpace;
                for (size_t v = 0; v < data.vertexCount(); ++v) {
                    m.objectPositions.push_back({data.positions[3 * v], data.positions[3 * v + 1], data.positions[3 * v + 2]});
                    objectSpace.push_back(m.objectPositions.back() + m.origin);
                }
                m.frame = referenceFrame(m.mapping, objectSpace, data.indices); // Mapping.cpp, not the product's UvMapping
                bool given = m.mapping.type == UvMappingType::Given;
                // The per-triangle choices (box face, cylinder cap) by the geometric normal: ties.
                if (m.mapping.type == UvMappingType::Box || m.mapping.type == UvMappingType::Cylindrical)
                    for (size_t t = 0; t < data.triangleCount(); ++t) {
                        const uint32_t* idx = &data.indices[3 * t];
                        dvec3 n = glm::cross(m.objectPositions[idx[1]] - m.objectPositions[idx[0]], m.objectPositions[idx[2]] - m.objectPositions[idx[0]]);
                        m.mappingTie.push_back(mappingTie(m.mapping, n));
                    }
                if (given || m.mapping.perVertex) {
                    for (size_t t = 0; t < data.triangleCount(); ++t) {
                        const uint32_t* idx = &data.indices[3 * t];
                        dvec3 n = glm::cross(m.objectPositions[idx[1]] - m.objectPositions[idx[0]], m.objectPositions[idx[2]] - m.objectPositions[idx[0]]);
                        for (int k = 0; k < 3; ++k) {
                            std::array<double, 2> uv{0, 0};
                            if (given && !data.uvs.empty()) uv = {data.uvs[2 * size_t(idx[k])], data.uvs[2 * size_t(idx[k]) + 1]};
                            if (!given) {
                                dvec3 q = m.objectPositions[idx[k]] + m.origin;
                                glm::dvec2 w = referenceUv(m.mapping, m.frame, q, n);
                                uv = {w.x, w.y};
                            }
                            m.cornerUvs.insert(m.cornerUvs.end(), {uv[0], uv[1]});
                        }
                    }
                }
            }
        }
        world.push_back(std::move(m));
    }
    TileGrid grid(W, H);
    for (const WorldMesh& m : world)
        if (!m.analyticSphere)
            for (size_t t = 0; t < m.indices.size() / 3; ++t) grid.add(cam, m, t);

    Result result;
    result.image.width = W;
    result.image.height = H;
    result.image.channels = scene.output.channels;
    result.image.pixels.resize(size_t(W) * H * scene.output.channels);
    result.linear.resize(size_t(W) * H * 4);
    result.triangle.assign(size_t(W) * H, -1);
    result.viewDepth.assign(size_t(W) * H, 0.0);
    result.object.assign(size_t(W) * H, -1);
    result.normal.assign(size_t(W) * H * 3, 0.0);
    result.near = plan.near, result.far = plan.far;
    result.outline.assign(size_t(W) * H, false);
    const Vec4& bg = scene.output.background;

    // One exact evaluation at (i + ½ + dx, j + ½ + dy) in pixels; only the centre's (dx = dy = 0)
    // fills the per-pixel buffers. Returns the colour and whether it is written as is (normals).
    auto evaluate = [&](int i, int j, double dx, double dy) -> std::tuple<dvec4, bool, int, double> {
        const bool centre = dx == 0 && dy == 0;
        const size_t pixel = size_t(j) * W + i;
        Ray ray = rayThrough(cam, (2.0 * (i + dx) + 1) / W - 1, 1 - (2.0 * (j + dy) + 1) / H);
        Hit hit;
        hit.eye = cam.eye, hit.forward = cam.forward, hit.near = plan.near, hit.far = plan.far;
        if (!plan.drawNothing) {
            for (const WorldMesh& m : world)
                if (m.analyticSphere) intersectSphere(ray, m, hit);
            for (auto& [m, t] : grid.at(i, j)) intersectTriangle(ray, *m, t, hit);
            for (auto& [m, t] : grid.everywhere()) intersectTriangle(ray, *m, t, hit);
        }
        dvec4 color(bg[0], bg[1], bg[2], bg[3]);
        if (hit.mesh && centre) {
            result.viewDepth[pixel] = glm::dot(hit.position - cam.eye, cam.forward);
            result.object[pixel] = int(hit.mesh->object);
        }
        if (hit.mesh) {
            const WorldMesh& m = *hit.mesh;
            if (!m.mappingTie.empty() && !m.analyticSphere && m.mappingTie[hit.triangle]) tieSeen = true;
            if (hit.coplanar) tieSeen = true;
            const ResolvedObject& resolvedObject = resolved.objects[m.object];
            const Material& material = *resolvedObject.material;
            ShadingMode mode = resolvedObject.shading;
            dvec3 P = hit.position;
            dvec3 toEye = cam.orthographic ? -cam.forward : cam.eye - P;
            dvec3 c(0.0);
            auto toon = [&](const dvec3& point, const dvec3& normal, const dvec3& vc) {
                dvec3 v = cam.orthographic ? -cam.forward : glm::normalize(cam.eye - point);
                auto [dt, st] = toonTerms(scene, material.shininess, point, normal, v);
                const Toon& t = material.toon;
                noteTie(st, t.highlightThreshold);
                if (st <= t.highlightThreshold) noteTie(dt, t.threshold);
                if (st > t.highlightThreshold) return vec(t.highlight);
                if (dt > t.threshold) return vec(material.diffuse) * vc;
                return vec(resolvedObject.materialDefaults.toonShadow) * vc;
            };
            auto light = [&](const dvec3& point, const dvec3& normal) {
                dvec3 v = cam.orthographic ? -cam.forward : glm::normalize(cam.eye - point);
                return lightAt(scene, material.shininess, &point[0], &normal[0], &v[0]);
            };
            // The normal buffer's value: the shading normal in view space after the flip.
            auto noteNormal = [&](const dvec3& N) {
                if (!centre) return;
                dvec3 view(glm::dot(N, cam.right), glm::dot(N, cam.up), -glm::dot(N, cam.forward));
                std::copy_n(&glm::normalize(view)[0], 3, result.normal.data() + 3 * pixel);
            };
            if (m.analyticSphere) {
                dvec3 N = hit.sphereNormal;
                bool front = glm::dot(N, toEye) > 0;
                if (!front) N = -N;
                noteNormal(N);
                if (centre) result.triangle[pixel] = int64_t(m.object) << 32;
                if (mode == ShadingMode::Toon)
                    c = toon(P, N, dvec3(1.0));
                else if (mode == ShadingMode::Unlit)
                    c = vec(material.diffuse);
                else if (mode == ShadingMode::Normals)
                    c = 0.5 + 0.5 * dvec3(glm::dot(N, cam.right), glm::dot(N, cam.up), -glm::dot(N, cam.forward));
                else
                    c = shadeSums(light(P, N), resolvedObject, dvec3(1.0), true);
            } else {
                const uint32_t* idx = &m.indices[3 * hit.triangle];
                const dvec3 &p0 = m.positions[idx[0]], &p1 = m.positions[idx[1]], &p2 = m.positions[idx[2]];
                dvec3 geometric = glm::cross(p1 - p0, p2 - p0);
                if (m.mirrored) geometric = -geometric;
                bool front = glm::dot(geometric, toEye) > 0;
                double sign = front ? 1 : -1;
                if (centre) result.triangle[pixel] = (int64_t(m.object) << 32) | int64_t(hit.triangle);
                dvec3 vc = hit.b[0] * m.colors[idx[0]] + hit.b[1] * m.colors[idx[1]] + hit.b[2] * m.colors[idx[2]];
                dvec3 N = glm::normalize(hit.b[0] * m.normals[idx[0]] + hit.b[1] * m.normals[idx[1]] + hit.b[2] * m.normals[idx[2]]) * sign;
                noteNormal(mode == ShadingMode::Flat ? glm::normalize(geometric) * sign : N);
                // base and specular apart, so that a texture can combine with base alone.
                dvec3 base(0.0), spec(0.0);
                auto split = [&](const LightSums& s, const dvec3& vcolor, dvec3& b, dvec3& sp) {
                    b = shadeSums(s, resolvedObject, vcolor, false);
                    sp = vec(material.specular) * dvec3(s.specular[0], s.specular[1], s.specular[2]);
                };
                switch (mode) {
                case ShadingMode::Unlit:
                    base = vec(material.diffuse) * vc;
                    break;
                case ShadingMode::Normals:
                    base = 0.5 + 0.5 * dvec3(glm::dot(N, cam.right), glm::dot(N, cam.up), -glm::dot(N, cam.forward));
                    break;
                case ShadingMode::Phong:
                    split(light(P, N), vc, base, spec);
                    break;
                case ShadingMode::Flat: {
                    dvec3 faceNormal = glm::normalize(geometric) * sign;
                    split(light((p0 + p1 + p2) / 3.0, faceNormal), vc, base, spec);
                    break;
                }
                case ShadingMode::Gouraud: {
                    for (int k = 0; k < 3; ++k) {
                        dvec3 b, sp;
                        split(light(m.positions[idx[k]], m.normals[idx[k]] * sign), m.colors[idx[k]], b, sp);
                        base += hit.b[k] * b;
                        spec += hit.b[k] * sp;
                    }
                    break;
                }
                case ShadingMode::Toon:
                    base = toon(P, N, vc);
                    break;
                }
                c = base + spec;
                if (m.texture && mode != ShadingMode::Normals) {
                    // (u, v): the mesh's, the mapping per corner interpolated, or the mapping at the point.
                    std::array<double, 2> uv{0, 0};
                    if (!m.cornerUvs.empty()) {
                        for (int k = 0; k < 3; ++k)
                            for (int a = 0; a < 2; ++a) uv[a] += hit.b[k] * m.cornerUvs[6 * hit.triangle + 2 * size_t(k) + size_t(a)];
                    } else {
                        // The object-space point by barycentrics (as the GL interpolates it), not by
                        // inverting the model matrix, which would add rounding on faces like x = 1.
                        const dvec3 &o0 = m.objectPositions[idx[0]], &o1 = m.objectPositions[idx[1]], &o2 = m.objectPositions[idx[2]];
                        dvec3 q = hit.b[0] * o0 + hit.b[1] * o1 + hit.b[2] * o2;
                        dvec3 n = glm::cross(o1 - o0, o2 - o0);
                        glm::dvec2 w = referenceUv(m.mapping, m.frame, q + m.origin, n);
                        uv = {w.x, w.y};
                    }
                    double u = uv[0] * m.mapping.scale[0] + m.mapping.offset[0], v = uv[1] * m.mapping.scale[1] + m.mapping.offset[1];
                    dvec4 T = sampleTexture(*m.texture, *m.texels, u, v, scene.output.colorSpace == ColorSpace::Srgb);
                    dvec3 t3(T);
                    if (!scene.separateSpecular) base += spec, spec = dvec3(0.0);
                    switch (material.combine) {
                    case Combine::Modulate:
                        c = base * t3 + spec;
                        break;
                    case Combine::Replace:
                        c = t3;
                        break;
                    case Combine::Blend:
                        c = base * (1.0 - t3) + vec(material.blendColor) * t3 + spec;
                        break;
                    case Combine::Decal:
                        c = base * (1.0 - T.a) + t3 * T.a + spec;
                        break;
                    }
                }
            }
            c = glm::clamp(c, 0.0, 1.0);
            color = dvec4(c, 1.0);
        }
        bool normalsMode = hit.mesh && resolved.objects[hit.mesh->object].shading == ShadingMode::Normals;
        return {color, normalsMode, hit.mesh ? int(hit.mesh->object) : -1, hit.mesh ? glm::dot(hit.position - cam.eye, cam.forward) : 0.0};
    };
    // The output rule's quantisation: clamp, encode, ⌊255·c + ½⌋.
    auto quantise = [&](const dvec4& color, bool normalsMode, uint8_t* out) {
        for (int k = 0; k < 3; ++k) {
            double v = std::clamp(color[k], 0.0, 1.0);
            if (scene.output.colorSpace == ColorSpace::Srgb && !normalsMode) v = srgbEncode(v);
            out[k] = uint8_t(std::floor(255 * v + 0.5));
        }
        if (scene.output.channels == 4) out[3] = uint8_t(std::floor(255 * std::clamp(color[3], 0.0, 1.0) + 0.5));
    };
    const int channels = scene.output.channels;
    result.low.resize(result.image.pixels.size());
    result.high.resize(result.image.pixels.size());
    result.tie.assign(size_t(W) * H, false);
    std::vector<bool> uncertainCover(size_t(W) * H, false); // another surface (or none) within the jitter
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            size_t pixel = size_t(j) * W + i;
            tieSeen = false;
            auto [color, normalsMode, object, depth] = evaluate(i, j, 0, 0);
            for (int k = 0; k < 4; ++k) result.linear[4 * pixel + k] = color[k];
            uint8_t* out = result.image.pixels.data() + pixel * channels;
            quantise(color, normalsMode, out);
            uint8_t *low = result.low.data() + pixel * channels, *high = result.high.data() + pixel * channels;
            std::copy_n(out, channels, low);
            std::copy_n(out, channels, high);
            // The Conformance rule's "any point within 0.02 pixel of the centre": the range of the
            // quantised values at the centre and four points at that distance.
            if (options.jitter > 0)
                for (auto [dx, dy] : {std::pair{options.jitter, 0.0}, {-options.jitter, 0.0}, {0.0, options.jitter}, {0.0, -options.jitter}}) {
                    auto [c, n, o, z] = evaluate(i, j, dx, dy);
                    // Another object, or another surface of this one (a fold's silhouette: a depth jump).
                    if (o != object || std::fabs(z - depth) > 0.01 * std::fabs(depth)) uncertainCover[pixel] = true;
                    uint8_t q[4];
                    quantise(c, n, q);
                    for (int k = 0; k < channels; ++k) low[k] = std::min(low[k], q[k]), high[k] = std::max(high[k], q[k]);
                }
            result.tie[pixel] = tieSeen;
        }
    paintOutlines(scene, resolved, result, uncertainCover);
    return result;
}

Image bufferImage(const Result& result, Buffer buffer, int width, int height) {
    Image image;
    image.width = width, image.height = height, image.bitDepth = 16;
    image.channels = buffer == Buffer::Normal ? 3 : 1;
    image.pixels.resize(size_t(width) * height * image.pixelBytes());
    auto level = [](double x) { return uint16_t(std::clamp(std::floor(65535 * x + 0.5), 0.0, 65535.0)); };
    uint8_t* out = image.pixels.data();
    auto put = [&out](uint16_t v) { *out++ = uint8_t(v >> 8), *out++ = uint8_t(v); };
    for (size_t p = 0; p < size_t(width) * height; ++p) {
        bool covered = result.object[p] >= 0;
        if (buffer == Buffer::Depth) put(covered ? level((result.viewDepth[p] - result.near) / (result.far - result.near)) : 65535);
        if (buffer == Buffer::ObjectId) put(covered ? uint16_t(result.object[p] + 1) : 0);
        if (buffer == Buffer::Normal)
            for (int c = 0; c < 3; ++c) put(covered ? level(0.5 + 0.5 * result.normal[3 * p + size_t(c)]) : 0);
    }
    return image;
}

} // namespace trompe::reference
