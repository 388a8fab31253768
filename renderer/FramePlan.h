// What a frame needs before any GL call: meshes built once, camera matrices and near/far, lights in
// the eye-relative world space the shaders use. Computed in double on the CPU.
#pragma once

#include "Geometry.h"
#include "protocol/Scene.h"

#include <glm/glm.hpp>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace trompe {

// A light as the shaders see it; positions relative to the eye (world orientation), so that
// scenes far from the origin lose no precision in float.
struct PlannedLight {
    LightType type;
    glm::dvec3 position;  // point, spot (eye-relative)
    glm::dvec3 direction; // directional, spot: the way the light travels (unit)
    glm::dvec3 color;
    glm::dvec3 ambient;
    glm::dvec3 attenuation;
    double cosCutoff;
    double exponent;
    bool shadows; // format 1.2: its diffuse and specular terms are multiplied by a ray cast's visibility
};

// One placement of a visible object: the object itself, or one of its instances (format 1.2), each
// planned as an object of its own (near/far, culling, sorting and shadows see every instance).
struct PlannedObject {
    size_t index;        // into scene.objects
    size_t instance = 0; // into its instances (0 without)
    size_t first = 0;    // the plan index of the object's first placement: the object's id in a frame's id buffers
    const MeshData* mesh;
    glm::dmat4 model;        // object → world
    glm::dmat4 modelFromEye; // object → eye-relative world (T(−eye)·model)
    glm::dmat3 normalMatrix; // inverse transpose of model's 3×3
    bool mirrored;           // det < 0: front faces are clockwise
    // Back faces may be culled without changing a pixel: no "cull" given, the mesh closed
    // (MeshData::closed), its transform far from singular, and all of it beyond the near plane
    // (so the eye is outside it and no cut opens it). Every ray into it then meets a front face
    // of it first, so no back face of it is ever the nearest.
    bool autoCull = false;
};

// Pixels in GL window coordinates, [x0, x1) × [y0, y1) (y up).
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool empty() const { return x0 >= x1 || y0 >= y1; }
};

struct FramePlan {
    bool drawNothing = false;     // nothing visible, or the view volume is empty
    glm::dmat4 viewRotation{1.0}; // eye-relative world → view (rotation only)
    glm::dmat4 projection{1.0};   // reversed depth: near → 1, far → 0 (glClipControl ZERO_TO_ONE, depth test GREATER)
    glm::dvec3 eye{0.0};
    glm::dvec3 viewDirection{0, 0, -1}; // world, unit
    double near = 0.1, far = 100;
    bool orthographic = false;
    glm::dvec3 ambientLight{0.0}; // Σ colours of enabled ambient lights
    // The frame's magnitudes let the shaders normalise a light or view vector plainly (v·v in float
    // neither overflows nor underflows): every eye-relative bounding-box corner and light within
    // 2^60 of the eye, a perspective near of at least 2^-40, no object smaller than 2^-40 across, no
    // light outside an object nearer to it than 2^-40. Otherwise they scale first (SAFE_DIRECTIONS).
    bool plainDirections = true;
    // Every pixel a visible object can reach: its projected vertices (up to 16,384 of a mesh and
    // 65,536 of a frame) or bounding-box corners, widened by the float error of the GPU's transform
    // and two pixels; the whole frame where one reaches the eye plane (perspective), and for a
    // single-sample frame.
    // Outside it a pixel is the background, so the MSAA resolve reads only this (Readback.cpp).
    // Empty when nothing is drawn.
    PixelRect drawn;
    std::vector<PlannedLight> lights;   // enabled lights other than ambient ones
    std::vector<PlannedObject> objects; // visible objects, in array order, each instance in its order
    bool instanced = false;             // some object has more than one instance
};

// Meshes built from the scene, keyed by name; built once per render.
// Mesh name → its data. Meshes with the same primitive definition share one MeshData (and so one
// set of GPU buffers): a scene of 100,000 identical cubes under different names tessellates once.
using MeshCache = std::map<std::string, std::shared_ptr<const MeshData>>;

// Builds one mesh of a scene (tessellation or inline arrays, normals, MeshData::closed). The GL
// renderer passes one that keeps meshes across renders (GlRenderer's mesh cache).
using MeshBuilder = std::function<std::shared_ptr<const MeshData>(const Mesh& mesh)>;
std::shared_ptr<const MeshData> buildMeshData(const Mesh& mesh);

MeshCache buildMeshes(const Scene& scene, const MeshBuilder& build = buildMeshData);
// The frame of one camera: the scene's own, or the first view's.
FramePlan planFrame(const Scene& scene, const MeshCache& meshes);
// The frame of one view (format 1.1): everything but the camera is the scene's.
FramePlan planFrame(const Scene& scene, const MeshCache& meshes, const Camera& camera);

glm::dmat4 toGlm(const Mat4& m);

} // namespace trompe
