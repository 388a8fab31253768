// Assimp (mesh files other than PLY) lives in a module of its own, libtrompe-codecs.so, that a
// process opens on its first use: a scene without mesh files, and every process that only serves
// or validates, never loads it. The module holds only the calls into Assimp; every check and
// conversion stays on this side. (Images are read by libspng and libjpeg-turbo in the binary
// itself, ImageDecode.h; until 2026-12-17 OpenImageIO read them here, with its ~250 shared
// libraries: 300 ms and ~80 MB per process.)
#pragma once

#include "protocol/Expected.h"
#include "protocol/Scene.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace trompe::codecs {

// A material of a mesh file and its base-colour texture's bytes, or why there are none.
struct FileMaterial {
    std::string name;
    bool textured = false;
    std::string image;   // the image file's bytes
    std::string problem; // textured but unusable: why
};

struct ImportedFile {
    InlineMesh mesh;
    std::vector<FileMaterial> materials; // only when asked for
};

struct Module {
    // Assimp on files[mainName] (only the files given are ever opened), node transforms applied,
    // polygons fan-triangulated; `format` is the file's; materials only when asked. Errors name
    // the file "the file".
    Expected<ImportedFile> (*readMeshFile)(const std::map<std::string, std::string>& files, const std::string& mainName, MeshFileFormat format,
                                           bool wantMaterials);
};

// The module, opened on the first call (thread-safe): TROMPE_CODECS if set, else beside the
// executable, else where the build wrote it; why not, when it cannot be opened.
Expected<const Module*> module();

// Whether this process has opened the module yet (tests, /metrics).
bool loaded();

} // namespace trompe::codecs
