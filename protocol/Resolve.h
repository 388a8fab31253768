// The resolve step, between parsing (and reading mesh files) and rendering: every default of the
// format that depends on other data, filled in one place, so that each such rule is written once
// and the GL renderer, the CPU reference, the budget checks and the canonical scene read the same
// answer (SCENE-FORMAT.md):
// - an object's shading: its own, else the scene's;
// - whether its material's texture applies: a texture, and not the "normals" mode;
// - its uv mapping in effect: as given; "type" omitted, "given" on a mesh with uvs, else "spherical";
// - a material's ambient (default: its diffuse) and toon shadow (default: 0.4 × diffuse);
// - of a mesh: whether it has uvs and normals (every primitive has normals; every one but the house
//   has uvs), whether its normals are computed (compute_normals; default: exactly when it has
//   none), and its triangles (the format's tessellations), without building it.
// A mesh file is known once read: importMeshFiles turns it into an inline mesh. Resolved before
// that, a file has no triangles, uvs or normals yet (`file`), which the parser's budget and the
// canonical scene (hashed before files are read) expect. Near and far are not here: their
// automatic values need the built geometry, and each renderer plans them (ReferenceFrameTest checks
// that the two agree).
#pragma once

#include "Scene.h"

#include <map>
#include <string>
#include <vector>

namespace trompe {

struct ResolvedMesh {
    bool file = false; // a mesh file, not yet read
    bool hasUvs = false, hasNormals = false;
    bool computeNormals = false;
    size_t triangles = 0;
};

struct ResolvedMaterial {
    Vec3 ambient{0, 0, 0};
    Vec3 toonShadow{0, 0, 0};
};

struct ResolvedObject {
    ShadingMode shading = ShadingMode::Phong;
    const Material* material = nullptr; // the named one, or the default material (in the scene's keeping)
    ResolvedMaterial materialDefaults;  // its ambient and toon shadow
    bool textured = false;              // the material has a texture and the shading uses it
    UvMapping uvMapping;                // its type the one in effect on the object's mesh
};

struct ResolvedScene {
    std::map<std::string, ResolvedMesh> meshes;
    std::map<std::string, ResolvedMaterial> materials;
    ResolvedMaterial defaultMaterial;
    std::vector<ResolvedObject> objects; // one per scene.objects, in order
    size_t visibleTriangles = 0;         // of the distinct meshes that visible objects use, each counted once; an instanced object's once per instance
};

// Parts of resolve, for those that need only one answer (the canonical scene, per object).
ResolvedMesh resolveMesh(const Mesh& mesh);
ResolvedMaterial resolveMaterial(const Material& material);
ShadingMode resolveShading(const Scene& scene, const Object& object);
size_t visibleTriangles(const Scene& scene); // ResolvedScene::visibleTriangles
// Points into `scene` (ResolvedObject::material): keep the scene alive and unchanged while it is used.
ResolvedScene resolve(const Scene& scene);

} // namespace trompe
