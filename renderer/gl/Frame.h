// What one render's views share: the scene's GPU meshes and textures, prepared once (the upload
// stage, prepareFrame), and the colour target they are drawn into.
#pragma once

#include "GpuShadows.h"
#include "RenderCache.h"
#include "RenderTargets.h"
#include "Texturing.h"
#include "protocol/Expected.h"
#include "protocol/Problem.h"

#include <deque>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace trompe::gl {

struct Frame {
    const Scene& scene;
    const ResolvedScene& resolved; // resolve(scene): what the format's defaults make of it
    bool autoCull = true;
    GLuint fbo = 0; // the colour target's, when colour is asked for
    ColorTarget* target = nullptr;
    bool msaa = false;
    bool packInvert = false;    // GL_MESA_pack_invert: RGBA read top row first, straight into the image
    bool coverageAlpha = false; // one sample, a background not opaque: cleared to 0, painted on readback (convertCoverageByteRow)
    bool shaderResolve = false; // MSAA with sRGB output or a background not opaque: cleared to 0, resolved by resolve.frag
    // Format 1.2: a blend object is visible: linear premultiplied samples (RGBA32F) cleared to the
    // premultiplied background, resolved by composite.frag whatever the samples.
    bool composited = false;
    // Per scene object, filled by prepareFrame for the visible ones: its texturing (computed there
    // once, for every pass and view) and its GPU mesh.
    std::vector<Texturing> texturing;
    std::vector<const GpuMesh*> gpuMesh;
    // Format 1.2's uv buffer, where asked: the mapping in effect (uvTexturingOf) and the GPU mesh
    // in its layout (the colour's where that is the same).
    std::vector<Texturing> uvTexturing;
    std::vector<const GpuMesh*> uvMesh;
    using MeshKey = std::pair<const MeshData*, VertexLayout>;
    std::map<MeshKey, const GpuMesh*> gpuMeshes; // one per (mesh, layout) the visible objects use
    std::map<std::string, GLuint> textures;      // the visible objects' textures, uploaded
    std::deque<GpuMesh> uncachedMeshes;          // with no cache: this frame's only
    std::deque<Texture> uncachedTextures;        // likewise
    size_t mipmappedTextures = 0;                // trilinear textures minified somewhere
    const GpuShadows* shadows = nullptr;         // format 1.2: the casting triangles' BVH, where a light has shadows (Shadows.h)
    std::deque<GpuShadows> uncachedShadows;      // with no cache: this frame's only

    // The object's own culling, or back faces where that provably changes no pixel (FramePlan.h).
    Cull cullOf(const PlannedObject& o) const { return autoCull && o.autoCull ? Cull::Back : scene.objects[o.index].cull; }
    const Texturing& texturingOf(const PlannedObject& o) const { return texturing[o.index]; }
    const GpuMesh& gpuOf(const PlannedObject& o) const { return *gpuMesh[o.index]; }
    const GpuMesh& uvMeshOf(const PlannedObject& o) const { return *uvMesh[o.index]; }
    // Format 1.2: the planned objects from k on that one draw call can take (MeshUpload.h's
    // InstanceRun), their transforms from `instances` (uploadInstances; 0: none): consecutive
    // instances of its object with its winding and culling, where its pass needs nothing else per
    // instance (`shadowed`: the colour pass, whose rays do where the object receives shadows).
    // One plain draw for every object without instances.
    InstanceRun instanceRun(const FramePlan& plan, size_t k, GLuint instances, bool shadowed) const;
};

// The meshes that own the plans' MeshData (the GPU cache keeps a mesh alive while it holds its buffers).
using MeshOwners = std::map<const MeshData*, std::shared_ptr<const MeshData>>;

// Uploads (or finds in `cache`) the GPU mesh of every visible object and, when colour is drawn,
// every texture they use, mipmapped where any view minifies it, and with the uv buffer the meshes
// its mappings need. An expected failure (a texture that does not decode, uvs the mesh lacks) is a
// Problem, for a 422.
Expected<void, Problem> prepareFrame(Frame& frame, const std::vector<FramePlan>& plans, const MeshOwners& owners, RenderCache& cache, bool wantColor);

} // namespace trompe::gl
