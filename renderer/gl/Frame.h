// What one render's views share: the scene's GPU meshes and textures, prepared once (the upload
// stage, prepareFrame), and the colour target they are drawn into.
#pragma once

#include "RenderCache.h"
#include "RenderTargets.h"
#include "protocol/Expected.h"

#include <deque>
#include <map>
#include <optional>
#include <string>
#include <tuple>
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
    using MeshKey = std::tuple<const MeshData*, bool, std::string>;
    std::map<MeshKey, const GpuMesh*> gpuMeshes; // one per (mesh, layout, uvs) the visible objects use
    std::map<std::string, GLuint> textures;      // the visible objects' textures, uploaded
    std::deque<GpuMesh> uncachedMeshes;          // with no cache: this frame's only
    std::deque<Texture> uncachedTextures;        // likewise
    size_t mipmappedTextures = 0;                // trilinear textures minified somewhere

    // The object's own culling, or back faces where that provably changes no pixel (FramePlan.h).
    Cull cullOf(const PlannedObject& o) const { return autoCull && o.autoCull ? Cull::Back : scene.objects[o.index].cull; }
    const GpuMesh& gpuOf(const PlannedObject& o) const {
        Texturing t = texturingOf(resolved, o);
        return *gpuMeshes.at(MeshKey{o.mesh, t.faceAttributes, t.uvKey});
    }
};

// An expected failure of the upload stage, for a 422: the problem and its JSON Pointer.
struct FrameProblem {
    std::string error, pointer;
};

// The meshes that own the plans' MeshData (the GPU cache keeps a mesh alive while it holds its buffers).
using MeshOwners = std::map<const MeshData*, std::shared_ptr<const MeshData>>;

// Uploads (or finds in `cache`) the GPU mesh of every visible object and, when colour is drawn,
// every texture they use, mipmapped where any view minifies it.
Expected<void, FrameProblem> prepareFrame(Frame& frame, const std::vector<FramePlan>& plans, const MeshOwners& owners, RenderCache& cache, bool wantColor);

} // namespace trompe::gl
