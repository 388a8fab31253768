// The readers of the scene's parts (internal to protocol/), one per kind of object in
// SCENE-FORMAT.md: each reports every problem at its pointer and fills what it could read.
#pragma once

#include "ObjectReader.h"
#include "SceneParser.h"

namespace trompe::parsing {

// materials/<name>, with its toon block; `textures` is the document's textures (for names).
void readMaterial(Problems& p, const json& v, const std::string& ptr, const json* textures, Material& out);
// textures/<name>; `meshes` is the document's meshes (for an embedded texture's mesh).
void readTexture(Problems& p, const json& v, const std::string& ptr, const json* meshes, Texture& out);
// meshes/<name>: a primitive, an inline mesh or a mesh file, and its normal rules.
void readMesh(Problems& p, const json& v, const std::string& ptr, Mesh& out);

// A scene from its parsed JSON: every problem, in document order, or the scene.
// `streamed`: the instances parseJson streamed (InstanceStream), which `doc` holds as stand-ins.
ParseResult parseSceneDocument(const json& doc, std::vector<std::vector<Mat4>>* streamed = nullptr);
// The 400 for text that is not JSON.
ParseResult syntaxFailure(const JsonSyntaxError& syntax);

} // namespace trompe::parsing
