// Assimp runs in a child process of its own, forked for each file it reads: a file that makes
// it crash or write out of bounds (Assimp 5.2's OBJ reader dereferences null on an MTL statement
// before any `newmtl`; memory safety on hostile input is not among its promises) ends that child
// alone, never the worker with its GL context and caches, and leaves no corrupted heap behind.
// The answer comes back on a pipe; a crash is the file's problem ("the importer crashed on it").
// Costs one fork of the calling process per file read (the import cache spares repeats). The child
// has a CPU budget (a CPU-time timer, RLIMIT_CPU behind it): a file that sends Assimp into an endless loop (a 124-byte PLY
// given as glTF did) is refused when it is spent, instead of holding the worker to its deadline.
#pragma once

#include "Codecs.h"
#include <chrono>

namespace trompe::codecs {

// The child's CPU budget (default 20 s: a 64 MiB OBJ reads in a few; under the default 30 s
// render deadline, so that such a file gets its 422 rather than a 504). At least 1 ms.
void setImportCpuBudget(std::chrono::milliseconds budget);

// module.readMeshFile(files, mainName, format, wantMaterials), in a child process.
Expected<ImportedFile> readMeshFileIsolated(const Module& module, const std::map<std::string, std::string>& files, const std::string& mainName,
                                            MeshFileFormat format, bool wantMaterials);

} // namespace trompe::codecs
