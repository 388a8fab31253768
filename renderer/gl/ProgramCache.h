// Linked programs, one per feature set, kept for the context's life.
#pragma once

#include "ShaderFeatures.h"
#include "renderer/Gl.h"

#include <map>
#include <memory>

namespace trompe::gl {

// A linked program and its uniform locations (−1 where the features compiled a uniform out).
struct ShaderProgram {
    Program program;
    GLint modelFromEye, normalMatrix, viewProjection, viewRotation, viewDirection;
    GLint kaAmbient, shininess, kd, emission;
    GLint lightPosition, lightDirection, lightDiffuse, lightSpecular, lightAmbient, lightAttenuation, lightSpot;
    GLint toonThreshold, toonHighlightThreshold, toonHighlight, toonShadow, object;
    GLint uvScale, uvOffset, blendColor, mappingCenter, mappingSize;
    GLint samples, background, backgroundOut, decode;                                   // the resolve pass's
    GLint shadowNodeCount, shadowFromObject, shadowLight, shadowNodes, shadowTriangles; // format 1.2's shadows (shadow.glsl)
    GLint shadowHeaders, shadowEntries, shadowGrid, shadowU, shadowV, shadowObject, shadowPlane;
    GLint opacity, alphaCutoff; // format 1.2's alpha modes
};

class ProgramCache {
public:
    // Compiles and links on first use (llvmpipe compiles its draw-time variant on the first draw).
    // Throws std::logic_error if the shaders do not compile: a bug, never the scene's fault.
    const ShaderProgram& get(const ShaderFeatures& features);
    size_t size() const { return programs_.size(); }

private:
    std::map<ShaderFeatures, std::unique_ptr<ShaderProgram>> programs_;
};

} // namespace trompe::gl
