// The frame, from the scene and the format rather than the product's FramePlan: every visible
// object with its model matrix (the transform, then the mesh's local origin), normal matrix and
// mirroring, and near/far.
#pragma once

#include "Rays.h"
#include "SceneMeshes.h"

#include <vector>

namespace trompe::reference {

struct FrameObject {
    size_t index; // in Scene::objects
    const SceneMesh* mesh;
    glm::dmat4 model;
    glm::dmat3 normalMatrix;
    bool mirrored;
};

struct Frame {
    std::vector<FrameObject> objects; // the visible ones, in order
    double near = 0, far = 0;
    bool drawNothing = false;
};

Frame frameOf(const Scene& scene, const RayCamera& camera, const SceneMeshes& meshes);

} // namespace trompe::reference
