// PLY files (ascii and binary, either byte order) read into an inline mesh, in bounded time.
// Trompe reads PLY itself because Assimp 5.2.5's reader spins forever or for minutes on small
// malformed headers and list counts (found by fuzzing; MeshImportTest.PlyInputsAssimpHangsOn).
#pragma once

#include "protocol/Expected.h"
#include "protocol/Scene.h"

#include <string>
#include <string_view>

namespace trompe {

// The vertex element's x, y, z (required), nx, ny, nz, texture coordinates (s/t, u/v,
// texture_u/texture_v, texture_s/texture_t or tx/ty) and colours (red, green, blue, alpha, or
// diffuse_red..., or r, g, b, a; integer types divided by their maximum), the face element's vertex_indices (or vertex_index) lists,
// fan-triangulated. Other elements and properties are read past. Every count is checked against
// the bytes that remain, so work is linear in the file's size. The error says what and where.
Expected<InlineMesh> readPly(std::string_view bytes);

} // namespace trompe
