// Mesh files (OBJ, glTF .glb, PLY, STL) read with Assimp into inline meshes, validated; no GL.
#pragma once

#include "protocol/Expected.h"
#include "protocol/Problem.h"
#include "protocol/Scene.h"

#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace trompe {

// Replaces every MeshFile in the scene by the InlineMesh it holds. Files a library rejects, or
// whose content is invalid (non-finite values, out-of-range indices, no triangles), become
// problems at /meshes/<name>/data with the reason; the scene is then not to be rendered.
[[nodiscard]] std::vector<Problem> importMeshFiles(Scene& scene);

// A mesh file's bytes as its reader gets them: `files` holds the file itself, decoded, under
// `mainName` (the name its format's reader expects), and the files beside it under the names the
// file uses; a .glb's header and chunk lengths already checked. What importMeshFiles reads.
struct MeshFileBytes {
    std::map<std::string, std::string> files;
    std::string mainName;
};
Expected<MeshFileBytes> meshFileBytes(const MeshFile& file);

// importMeshFiles keeps what it read, by the files' full content, for the next scene that gives
// the same file (least recently used out; default 64 MiB per process; 0 keeps nothing).
void setImportCacheBudget(size_t bytes);
struct ImportCacheStats {
    uint64_t hits = 0, misses = 0;
    size_t bytes = 0;
};
ImportCacheStats importCacheStats();

// The CPU time the importer's child process may spend on one file (codecs/Isolated.h; default 20 s).
void setImportCpuBudget(std::chrono::milliseconds budget);

} // namespace trompe
