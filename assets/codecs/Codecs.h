// The heavy codecs, OpenImageIO (image textures, PNG decoding) and Assimp (mesh files), live in a
// module of their own, libtrompe-codecs.so, that a process opens on its first use: a scene that
// uses neither, and every process that only serves or validates, never loads their ~250 shared
// libraries (300 ms and ~80 MB). The module holds only the calls into those libraries; every check
// and conversion stays on this side.
#pragma once

#include "protocol/Expected.h"
#include "protocol/Scene.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace trompe::codecs {

// An image as its file stores it: 1 to 4 channels of 8 or 16 bits, top row first.
struct StoredImage {
    int width = 0, height = 0, channels = 0;
    std::vector<uint8_t> pixels8;   // 8-bit files
    std::vector<uint16_t> pixels16; // deeper files, read as 16 bits
};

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
    // OpenImageIO's PNG reader (png) or JPEG reader, and no other; values as stored, alpha not
    // multiplied in.
    Expected<StoredImage> (*readImage)(const std::string& bytes, bool png);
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
