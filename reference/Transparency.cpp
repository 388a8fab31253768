#include "Transparency.h"
#include "Texturing.h"
#include "Ties.h"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace trompe::reference {

using glm::dvec3;

namespace {

const Material& materialOf(const ShadingContext& x, const Hit& hit) {
    return *x.resolved.objects[hit.mesh->object].material;
}

// The view depth of a placement's world-space bounding-box centre: its model matrix (an instance's
// own) takes the object-space box's centre there (the transformed corners' box has that centre).
double centreDepth(const FrameObject& o, const RayCamera& camera) {
    const SceneMesh& mesh = *o.mesh;
    glm::dvec3 centre((mesh.boundsMin[0] + mesh.boundsMax[0]) / 2, (mesh.boundsMin[1] + mesh.boundsMax[1]) / 2, (mesh.boundsMin[2] + mesh.boundsMax[2]) / 2);
    // The eye subtracted from the translation first, as auto near/far does (large offsets cancel).
    return glm::dot(glm::dmat3(o.model) * centre + (glm::dvec3(o.model[3]) - camera.eye), camera.forward);
}

// Two hits of one placement's triangles on the edge they share (both with a barycentric of 0 there,
// at one distance and facing): the GL covers the sample with one of them, and so does the reference.
bool sharedEdge(const Hit& a, const Hit& b) {
    auto onEdge = [](const Hit& h) { return std::min({h.b[0], h.b[1], h.b[2]}) <= 1e-9; };
    return a.mesh == b.mesh && a.front == b.front && !a.mesh->analyticSphere && std::fabs(a.t - b.t) <= coplanarTolerance * a.t && onEdge(a) && onEdge(b);
}

// Every blend placement (object or instance) in drawing order, then each one's back-facing surfaces
// in mesh order, then its front-facing ones in mesh order; a triangle met again on a shared edge
// drawn once.
std::vector<Hit> drawingOrder(const Transparency& transparency, std::vector<Hit> hits) {
    auto key = [&](const Hit& h) { return std::tuple(transparency.rank[h.mesh->placement], h.front, h.triangle); };
    std::sort(hits.begin(), hits.end(), [&](const Hit& a, const Hit& b) { return key(a) < key(b); });
    std::vector<Hit> drawn;
    for (const Hit& h : hits)
        if (std::none_of(drawn.begin(), drawn.end(), [&](const Hit& d) { return sharedEdge(d, h); })) drawn.push_back(h);
    return drawn;
}

// Ties of the sort by box-centre depth that the GL's rounding could turn round: two placements whose
// depths differ by no more than 10⁻⁵ relative (equal depths go by object, then instance index, in any
// arithmetic).
void noteOrderTies(const Transparency& transparency, const std::vector<Hit>& layers) {
    for (size_t k = 1; k < layers.size(); ++k) {
        double a = transparency.depth[size_t(transparency.rank[layers[k - 1].mesh->placement])];
        double b = transparency.depth[size_t(transparency.rank[layers[k].mesh->placement])];
        if (a != b && std::fabs(a - b) <= tieTolerance * std::max({1.0, std::fabs(a), std::fabs(b)})) tieSeen = true;
    }
}

// splitmix64's finaliser.
uint64_t mixed(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

// The layer's identity folded into the hash of a sequence; an instance other than the first folds
// its index in first (an object without instances hashes as it did before them).
uint64_t folded(uint64_t hash, const Hit& h) {
    if (h.mesh->instance) hash = mixed(hash ^ uint64_t(h.mesh->instance) * 0xD1B54A32D192ED03ull);
    return mixed(hash ^ ((uint64_t(h.mesh->object) << 33) + (uint64_t(h.triangle) << 1) + uint64_t(h.front)) * 0x9E3779B97F4A7C15ull);
}

// A layer's colour as compositing takes it: the shading result, clamped; a normals-mode colour,
// which the output writes unencoded, decoded first where the output is sRGB.
dvec3 layerColour(const ShadingContext& x, const Hit& hit) {
    dvec3 c = shade(x, hit).color;
    if (x.scene.output.colorSpace != ColorSpace::Srgb || x.resolved.objects[hit.mesh->object].shading != ShadingMode::Normals) return c;
    return {srgbDecode(c.r), srgbDecode(c.g), srgbDecode(c.b)};
}

// A layer's facing decides whether it draws with the back faces or the front ones: a triangle seen
// within the Conformance rule's 10⁻⁵ of edge-on may be either (the GL takes it from the winding of
// its projection, the reference from its normal).
void noteFacingTie(const RayCamera& camera, const Hit& h) {
    const WorldMesh& m = *h.mesh;
    if (m.analyticSphere) return;
    const dvec3 &p0 = m.positions[m.indices[3 * h.triangle]], &p1 = m.positions[m.indices[3 * h.triangle + 1]],
                &p2 = m.positions[m.indices[3 * h.triangle + 2]];
    const dvec3 n = glm::cross(p1 - p0, p2 - p0);
    const dvec3 d = camera.orthographic ? camera.forward : h.position - camera.eye;
    const double scale = glm::length(n) * glm::length(d);
    if (scale > 0) noteTie(glm::dot(n, d) / scale, 0);
}

} // namespace

Transparency transparencyOf(const ResolvedScene& resolved, const RayCamera& camera, const Frame& frame) {
    Transparency t;
    t.rank.assign(frame.objects.size(), -1);
    // (depth, placement): placements run in object order, then instance order, so that the
    // placement index breaks ties as "object index, then instance index".
    std::vector<std::pair<double, size_t>> blends;
    for (const FrameObject& o : frame.objects) {
        AlphaMode mode = resolved.objects[o.index].material->alphaMode;
        t.filtered = t.filtered || mode != AlphaMode::Opaque;
        if (mode == AlphaMode::Blend) blends.emplace_back(centreDepth(o, camera), o.placement);
    }
    std::sort(blends.begin(), blends.end(), [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
    for (const auto& [depth, placement] : blends) {
        t.rank[placement] = int(t.depth.size());
        t.depth.push_back(depth);
    }
    return t;
}

bool keptSurface(const ShadingContext& context, const Hit& hit) {
    const Material& m = materialOf(context, hit);
    if (m.alphaMode == AlphaMode::Blend) return false;
    return m.alphaMode != AlphaMode::Mask || alphaAt(context, hit) >= m.alphaCutoff;
}

Composite compositeLayers(const ShadingContext& context, const Transparency& transparency, std::vector<Hit> hits, double limit, Composite start) {
    Composite c = start;
    std::vector<Hit> layers;
    for (const Hit& h : drawingOrder(transparency, std::move(hits))) {
        // A layer as near as the opaque surface: the depth test (LESS) decides it either way.
        if (std::fabs(h.t - limit) <= coplanarTolerance * h.t) tieSeen = true;
        if (h.t < limit) layers.push_back(h);
    }
    noteOrderTies(transparency, layers);
    for (const Hit& h : layers) {
        noteFacingTie(context.camera, h);
        double a = alphaAt(context, h);
        c.P = a * layerColour(context, h) + (1 - a) * c.P;
        c.A = a + (1 - a) * c.A;
        c.layers = folded(c.layers, h);
    }
    if (!layers.empty() && c.layers == 0) c.layers = 1; // 0 stays "no layer"
    return c;
}

} // namespace trompe::reference
