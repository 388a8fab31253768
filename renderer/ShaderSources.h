// The GLSL sources under renderer/shaders, embedded at build time (cmake/EmbedText.cmake).
#pragma once

namespace trompe::shaders {
extern const char* const lighting;
extern const char* const sceneVert;
extern const char* const sceneFrag;
extern const char* const objectDepthVert;
extern const char* const objectDepthFrag;
extern const char* const mapping;
} // namespace trompe::shaders
