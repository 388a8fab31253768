#include "ReferenceRenderer.h"
#include "Frame.h"
#include "Output.h"
#include "Rays.h"
#include "SceneMeshes.h"
#include "ShadowBvh.h"
#include "TileGrid.h"
#include "Tracer.h"
#include "WorldMesh.h"

#include "protocol/Resolve.h"

#include <algorithm>
#include <optional>

namespace trompe::reference {

// The stages, in order: the scene's meshes and frame (near/far, model matrices), the objects'
// placements (format 1.2: one per instance) in world space, the camera rays' tiles, the shadow rays'
// BVH and the blend placements' order, then every pixel through rays → hits → shading → blend layers
// → output, and the outlines over the finished image.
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
    const RayCamera camera = cameraOf(scene);
    const SceneMeshes meshes = meshesOf(scene, resolved);
    const Frame frame = frameOf(scene, camera, meshes);
    TexelCache texels;
    std::vector<WorldMesh> world;
    world.reserve(frame.objects.size());
    for (const FrameObject& o : frame.objects) world.push_back(worldMeshOf(scene, resolved, o, options.analyticSpheres, texels));
    const TileGrid grid = tileGridOf(camera, world, scene.output.width, scene.output.height);
    // Format 1.2: the shadow rays' BVH, only where some light asks for it (otherwise nothing costs).
    std::optional<ShadowBvh> shadows;
    if (std::ranges::any_of(scene.lights, [](const Light& l) { return l.enabled && l.shadows; })) shadows.emplace(scene, world, worldBoxOf(frame));
    const Transparency transparency = transparencyOf(resolved, camera, frame);
    const Tracer tracer{scene, camera, frame, world, grid, {scene, resolved, camera, shadows ? &*shadows : nullptr}, transparency};
    std::vector<bool> uncertainCover;
    Result result = renderPixels(scene, tracer, options, uncertainCover);
    paintOutlines(scene, resolved, result, uncertainCover);
    return result;
}

} // namespace trompe::reference
