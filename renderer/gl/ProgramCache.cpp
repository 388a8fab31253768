#include "ProgramCache.h"

#include "renderer/ShaderSources.h"

#include <stdexcept>
#include <string>

namespace trompe::gl {

namespace {

Shader compile(GLenum stage, const std::string& source) {
    Shader shader(glCreateShader(stage));
    const char* text = source.c_str();
    glShaderSource(shader.get(), 1, &text, nullptr);
    glCompileShader(shader.get());
    GLint ok = 0;
    glGetShaderiv(shader.get(), GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetShaderInfoLog(shader.get(), sizeof log, nullptr, log);
        throw std::logic_error(std::string("shader compile failed: ") + log);
    }
    return shader;
}

} // namespace

const ShaderProgram& ProgramCache::get(const ShaderFeatures& features) {
    auto it = programs_.find(features);
    if (it != programs_.end()) return *it->second;
    std::string header = "#version 450 core\n" + features.defines() + "#line 1\n";
    std::string vertex, fragment;
    switch (features.pass) {
    case Pass::Color:
        vertex = header + shaders::shadow + shaders::lighting + shaders::sceneVert;
        fragment = header + shaders::shadow + shaders::lighting + shaders::mapping + shaders::texture + shaders::color + shaders::sceneFrag;
        break;
    case Pass::ObjectDepth:
        vertex = header + shaders::objectDepthVert;
        fragment = header + shaders::mapping + shaders::texture + shaders::objectDepthFrag;
        break;
    case Pass::Resolve:
        vertex = header + shaders::resolveVert;
        fragment = header + shaders::color + shaders::resolveFrag;
        break;
    case Pass::Composite:
        vertex = header + shaders::resolveVert;
        fragment = header + shaders::color + shaders::compositeFrag;
        break;
    }
    Shader vs = compile(GL_VERTEX_SHADER, vertex);
    Shader fs = compile(GL_FRAGMENT_SHADER, fragment);
    auto p = std::make_unique<ShaderProgram>();
    p->program = Program(glCreateProgram());
    GLuint id = p->program.get();
    glAttachShader(id, vs.get());
    glAttachShader(id, fs.get());
    glLinkProgram(id);
    GLint ok = 0;
    glGetProgramiv(id, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[4096];
        glGetProgramInfoLog(id, sizeof log, nullptr, log);
        throw std::logic_error(std::string("program link failed: ") + log);
    }
    auto loc = [&](const char* name) { return glGetUniformLocation(id, name); };
    p->modelFromEye = loc("uModelFromEye");
    p->normalMatrix = loc("uNormalMatrix");
    p->viewProjection = loc("uViewProjection");
    p->viewRotation = loc("uViewRotation");
    p->viewDirection = loc("uViewDirection");
    p->kaAmbient = loc("uKaAmbient");
    p->shininess = loc("uShininess");
    p->kd = loc("uKd");
    p->emission = loc("uEmission");
    p->lightPosition = loc("uLightPosition");
    p->lightDirection = loc("uLightDirection");
    p->lightDiffuse = loc("uLightDiffuse");
    p->lightSpecular = loc("uLightSpecular");
    p->lightAmbient = loc("uLightAmbient");
    p->lightAttenuation = loc("uLightAttenuation");
    p->lightSpot = loc("uLightSpot");
    p->toonThreshold = loc("uToonThreshold");
    p->toonHighlightThreshold = loc("uToonHighlightThreshold");
    p->toonHighlight = loc("uToonHighlight");
    p->toonShadow = loc("uToonShadow");
    p->object = loc("uObject");
    p->uvScale = loc("uUvScale");
    p->uvOffset = loc("uUvOffset");
    p->blendColor = loc("uBlendColor");
    p->mappingCenter = loc("uMappingCenter");
    p->mappingSize = loc("uMappingSize");
    p->samples = loc("uSamples");
    p->background = loc("uBackground");
    p->backgroundOut = loc("uBackgroundOut");
    p->decode = loc("uDecode");
    p->shadowNodeCount = loc("uShadowNodeCount");
    p->shadowFromObject = loc("uShadowFromObject");
    p->shadowLight = loc("uShadowLight");
    p->shadowNodes = loc("uShadowNodes");
    p->shadowTriangles = loc("uShadowTriangles");
    p->shadowHeaders = loc("uShadowHeaders");
    p->shadowEntries = loc("uShadowEntries");
    p->shadowGrid = loc("uShadowGrid");
    p->shadowU = loc("uShadowU");
    p->shadowV = loc("uShadowV");
    p->shadowObject = loc("uShadowObject");
    p->shadowPlane = loc("uShadowPlane");
    p->opacity = loc("uOpacity");
    p->alphaCutoff = loc("uAlphaCutoff");
    return *programs_.emplace(features, std::move(p)).first->second;
}

} // namespace trompe::gl
