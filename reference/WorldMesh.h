// One placement of a visible object in world space (the object, or one of format 1.2's instances of
// it), as the ray stages need it: world positions and unit normals, vertex colours, culling and
// mirroring, an analytic sphere's matrices, and its texturing.
#pragma once

#include "Frame.h"
#include "Mapping.h"

#include "assets/TextureImage.h"
#include "protocol/Resolve.h"

#include <map>
#include <string>
#include <vector>

namespace trompe::reference {

struct WorldMesh {
    // Texturing (null texture: untextured).
    const Texture* texture = nullptr;
    const TextureTexels* texels = nullptr;
    // The mapping in effect, set up where a texture or format 1.2's uv buffer reads it.
    bool mapped = false;
    UvMapping mapping;
    UvFrame frame{};
    glm::dvec3 origin{0.0};
    std::vector<glm::dvec3> objectPositions; // relative to origin
    std::vector<double> cornerUvs;           // 6 per triangle: given uvs or the mapping per corner
    // The index in Scene::objects (what the object_id buffer, outlines and materials see); format
    // 1.2: the instance in that object's instances (0 where it has none), and the placement's index
    // in Frame::objects and the world meshes (what the blend order and the surfaces tell apart).
    size_t object;
    size_t instance = 0, placement = 0;
    std::vector<glm::dvec3> positions, normals, colors; // world positions, world unit vertex normals, vertex colours (RGB)
    // Format 1.2: the vertex colours' alpha where the material is mask or blend and multiplies
    // vertex colours on a coloured mesh; else empty (alpha 1).
    std::vector<double> alphas;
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

// Texture name → its texels, decoded once per render.
using TexelCache = std::map<std::string, TextureTexels>;

// The placement `o` in world space; a sphere primitive is an analytic one when `analyticSpheres`.
WorldMesh worldMeshOf(const Scene& scene, const ResolvedScene& resolved, const FrameObject& o, bool analyticSpheres, TexelCache& texels);

} // namespace trompe::reference
