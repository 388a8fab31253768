// The GLSL sources under renderer/shaders, embedded at build time (cmake/EmbedText.cmake).
#pragma once

namespace trompe::shaders {
extern const char* const lighting;
extern const char* const sceneVert;
extern const char* const sceneFrag;
extern const char* const objectDepthVert;
extern const char* const objectDepthFrag;
extern const char* const mapping;
extern const char* const color;
extern const char* const resolveVert;
extern const char* const resolveFrag;
extern const char* const shadow;
extern const char* const texture;
extern const char* const compositeFrag;
} // namespace trompe::shaders
