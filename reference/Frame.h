// The frame, from the scene and the format rather than the product's FramePlan: every placement of
// a visible object (the object once with its transform, or format 1.2's instances: once per
// instance, with that instance's transform) with its model matrix (the transform, then the mesh's
// local origin), normal matrix and mirroring, and near/far.
#pragma once

#include "Rays.h"
#include "SceneMeshes.h"

#include <vector>

namespace trompe::reference {

// One placement: what the format calls "every instance counts as an object" (auto near/far, the
// shadows' box and casters, the blend order), drawn with the object's mesh, material and settings.
struct FrameObject {
    size_t index;     // in Scene::objects
    size_t instance;  // in that object's instances (0 where it has none)
    size_t placement; // in Frame::objects: object order, then instance order
    const SceneMesh* mesh;
    glm::dmat4 model;
    glm::dmat3 normalMatrix;
    bool mirrored;
};

struct Frame {
    std::vector<FrameObject> objects; // the visible ones' placements, in order (object, then instance)
    double near = 0, far = 0;
    bool drawNothing = false;
    bool instanced = false; // some visible object has format 1.2's instances
};

Frame frameOf(const Scene& scene, const RayCamera& camera, const SceneMeshes& meshes);

} // namespace trompe::reference
