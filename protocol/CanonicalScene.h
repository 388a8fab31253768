// The ETag's text: a scene with every default written out, so that two spellings of one scene
// (a default omitted or written, 512 or 512.0, any key order) give the same text.
#pragma once

#include "Scene.h"

#include <string>

namespace trompe {

// The scene with every default written out, as canonical JSON text (sorted keys; large arrays and
// file contents by digest): what the ETag hashes (protocol/CanonicalScene.cpp).
std::string canonicalSceneJson(const Scene& scene);

} // namespace trompe
