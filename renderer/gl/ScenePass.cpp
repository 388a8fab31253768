#include "ScenePass.h"

#include "ColorConversion.h"
#include "Shadows.h"
#include "ViewState.h"
#include "renderer/UvMapping.h"

#include <glm/gtc/type_ptr.hpp>

namespace trompe::gl {

namespace {

void setVec3(GLuint program, GLint location, const glm::dvec3& v) {
    if (location >= 0) glProgramUniform3f(program, location, float(v.x), float(v.y), float(v.z));
}

glm::dvec3 toDvec3(const Vec3& v) {
    return {v[0], v[1], v[2]};
}

void setVec3(GLuint program, GLint location, const Vec3& v) {
    setVec3(program, location, toDvec3(v));
}

// One object's program and uniforms, for the opaque pass or the blend pass (which then draws it).
// `instanced`: its transforms are the instance attributes of a run (MeshUpload.h), not uniforms.
void drawObject(const Frame& f, const FramePlan& plan, ProgramCache& programs, const PlannedObject& o, IdTarget* extras, bool extraNormals,
                bool instanced = false) {
    const Scene& scene = f.scene;
    glm::mat4 viewProjectionF(plan.projection * plan.viewRotation);
    glm::mat3 viewRotationF(glm::dmat3(plan.viewRotation));
    const ResolvedObject& object = f.resolved.objects[o.index];
    const Material& material = *object.material;
    ShadingMode mode = object.shading;
    const Texturing& t = f.texturingOf(o);
    ShaderFeatures features = colorFeatures(scene, f.resolved, plan, o, t);
    if (!f.shadows) features.shadowLights = 0; // nothing casts
    for (size_t i = 0; i < plan.lights.size(); ++i)
        if (features.shadowLights & (1u << i))
            features.flags.set(ShaderFlag::ShadowWalk, features.flags.contains(ShaderFlag::ShadowWalk) || !usesCells(*f.shadows, plan, i));
    features.flags.set(ShaderFlag::ExtraBuffers, extras != nullptr);
    if (f.composited) { // linear values composited, encoded by the composite pass
        features.flags.set(ShaderFlag::NormalsLinearised, mode == ShadingMode::Normals && scene.output.colorSpace == ColorSpace::Srgb);
        features.flags.set(ShaderFlag::SrgbOutput, false);
    }
    features.flags.set(ShaderFlag::WriteNormal, extras && extraNormals);
    features.flags.set(ShaderFlag::Instanced, instanced);
    const ShaderProgram& p = programs.get(features);
    GLuint id = p.program.get();
    glUseProgram(id);
    if (extras) glProgramUniform1i(id, p.object, GLint(o.first + 1)); // every instance is its object
    if (p.opacity >= 0) glProgramUniform1f(id, p.opacity, float(material.opacity));
    if (p.alphaCutoff >= 0) glProgramUniform1f(id, p.alphaCutoff, float(material.alphaCutoff));
    if (!instanced) {
        glm::mat4 modelFromEye(o.modelFromEye);
        glm::mat3 normalMatrix(o.normalMatrix);
        glProgramUniformMatrix4fv(id, p.modelFromEye, 1, GL_FALSE, glm::value_ptr(modelFromEye));
        glProgramUniformMatrix3fv(id, p.normalMatrix, 1, GL_FALSE, glm::value_ptr(normalMatrix));
    }
    glProgramUniformMatrix4fv(id, p.viewProjection, 1, GL_FALSE, glm::value_ptr(viewProjectionF));
    if (p.viewRotation >= 0) glProgramUniformMatrix3fv(id, p.viewRotation, 1, GL_FALSE, glm::value_ptr(viewRotationF));
    setVec3(id, p.viewDirection, plan.viewDirection);
    // The material's colours times the lights' (lighting.glsl's LightSums), in double.
    const glm::dvec3 kd = toDvec3(material.diffuse), ka = toDvec3(object.materialDefaults.ambient), ks = toDvec3(material.specular);
    setVec3(id, p.kaAmbient, ka * plan.ambientLight);
    if (p.shininess >= 0) glProgramUniform1f(id, p.shininess, float(material.shininess));
    setVec3(id, p.kd, material.diffuse);
    setVec3(id, p.emission, material.emission);
    if (mode == ShadingMode::Toon) {
        const Toon& toon = material.toon;
        Vec3 shadow = object.materialDefaults.toonShadow;
        glProgramUniform1f(id, p.toonThreshold, float(toon.threshold));
        glProgramUniform1f(id, p.toonHighlightThreshold, float(toon.highlightThreshold));
        setVec3(id, p.toonHighlight, toon.highlight);
        setVec3(id, p.toonShadow, shadow);
    }
    for (size_t i = 0; i < plan.lights.size(); ++i) {
        const PlannedLight& l = plan.lights[i];
        // Element i of a uniform array; an array the shader does not use stays at −1.
        auto element = [i](GLint location) { return location < 0 ? -1 : location + GLint(i); };
        bool directional = l.type == LightType::Directional;
        glProgramUniform4f(id, element(p.lightPosition), float(l.position.x), float(l.position.y), float(l.position.z), directional ? 0.0f : 1.0f);
        setVec3(id, element(p.lightDirection), l.direction);
        setVec3(id, element(p.lightDiffuse), kd * l.color);
        setVec3(id, element(p.lightSpecular), ks * l.color);
        setVec3(id, element(p.lightAmbient), ka * l.ambient);
        setVec3(id, element(p.lightAttenuation), l.attenuation);
        glProgramUniform2f(id, element(p.lightSpot), float(l.cosCutoff), float(l.exponent));
        if (features.shadowLights & (1u << i)) {
            glm::vec4 light(shadowLight(*f.shadows, plan, l));
            glProgramUniform4f(id, element(p.shadowLight), light.x, light.y, light.z, light.w);
            // The cells were built for the first view's lights: a view-space light of another view walks the BVH.
            const ShadowGrid& grid = f.shadows->grids[i];
            glProgramUniform2i(id, element(p.shadowGrid), grid.headerBase, usesCells(*f.shadows, plan, i) ? grid.size : 0);
            glm::vec4 u(grid.u), v(grid.v);
            glProgramUniform4f(id, element(p.shadowU), u.x, u.y, u.z, u.w);
            glProgramUniform4f(id, element(p.shadowV), v.x, v.y, v.z, v.w);
        }
    }
    if (features.shadowLights) {
        glm::mat4 shadowFrom(shadowFromObject(*f.shadows, o));
        glProgramUniformMatrix4fv(id, p.shadowFromObject, 1, GL_FALSE, glm::value_ptr(shadowFrom));
        glProgramUniform1i(id, p.shadowNodeCount, f.shadows->nodeCount);
        glProgramUniform1i(id, p.shadowNodes, kShadowNodeUnit);
        glProgramUniform1i(id, p.shadowTriangles, kShadowTriangleUnit);
        glProgramUniform1i(id, p.shadowHeaders, kShadowHeaderUnit);
        glProgramUniform1i(id, p.shadowEntries, kShadowEntryUnit);
        const size_t k = size_t(&o - plan.objects.data());
        glProgramUniform1i(id, p.shadowObject, GLint(k));
        glm::vec4 plane(f.shadows->planes.size() > k ? f.shadows->planes[k] : glm::dvec4(0.0));
        glProgramUniform4f(id, p.shadowPlane, plane.x, plane.y, plane.z, plane.w);
    }
    if (material.texture && f.textures.count(*material.texture)) {
        glBindTextureUnit(0, f.textures.at(*material.texture));
        setUvMapping(p, t.mapping, *o.mesh);
        setVec3(id, p.blendColor, material.blendColor);
    }
}

} // namespace

void drawColor(const Frame& f, const FramePlan& plan, ProgramCache& programs, IdTarget* extras, bool extraNormals, GLuint instances) {
    const Scene& scene = f.scene;
    glBindFramebuffer(GL_FRAMEBUFFER, f.fbo);
    glViewport(0, 0, scene.output.width, scene.output.height);
    // The background in the output's colour space (it is opaque here: a blit's mean or a single
    // sample shows it as it is); 0 where readback paints the uncovered pixels
    // (Frame::coverageAlpha) or the resolve pass weighs them (Frame::shaderResolve); premultiplied
    // and linear where layers are composited over it (Frame::composited).
    if (f.composited) {
        const Vec4& bg = scene.output.background;
        auto c = [&](int k) { return float(std::clamp(bg[k], 0.0, 1.0) * std::clamp(bg[3], 0.0, 1.0)); };
        glClearColor(c(0), c(1), c(2), float(std::clamp(bg[3], 0.0, 1.0)));
    } else if (f.coverageAlpha || f.shaderResolve) {
        glClearColor(0, 0, 0, 0);
    } else {
        // Its levels as k/255, as Readback.cpp clears the resolved frame outside the drawn pixels.
        const std::array<float, 4> levels = backgroundLevels(scene.output);
        glClearColor(levels[0], levels[1], levels[2], 1.0f);
    }
    // Reversed depth (see FramePlan): clear to 0, nearer is greater. GREATER rejects ties as LESS
    // does, so the format's "depth test LESS, objects in array order" holds.
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    glClearDepth(0.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (extras) {
        // The single-sample pass's attachments beside the colour; only the object is cleared
        // (0: the background), as that pass does. glClear left them alone: it ran first.
        glNamedFramebufferRenderbuffer(f.fbo, GL_COLOR_ATTACHMENT1, GL_RENDERBUFFER, extras->depthColor.get());
        glNamedFramebufferRenderbuffer(f.fbo, GL_COLOR_ATTACHMENT2, GL_RENDERBUFFER, extras->idColor.get());
        if (extraNormals) glNamedFramebufferRenderbuffer(f.fbo, GL_COLOR_ATTACHMENT3, GL_RENDERBUFFER, extras->normalColor.get());
        const GLenum buffers[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2, GL_COLOR_ATTACHMENT3};
        glNamedFramebufferDrawBuffers(f.fbo, extraNormals ? 4 : 3, buffers);
        const GLint background[] = {0, 0, 0, 0};
        glClearBufferiv(GL_COLOR, 2, background);
    }
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);
    if (f.msaa)
        glEnable(GL_MULTISAMPLE);
    else
        glDisable(GL_MULTISAMPLE);
    if (plan.drawNothing) return;

    if (f.shadows) bindShadows(*f.shadows);
    for (size_t k = 0; k < plan.objects.size();) {
        const PlannedObject& o = plan.objects[k];
        const AlphaMode mode = f.resolved.objects[o.index].material->alphaMode;
        if (mode == AlphaMode::Blend) { // the blend pass's
            ++k;
            continue;
        }
        const InstanceRun run = f.instanceRun(plan, k, instances, true);
        k += run.count;
        // A mask is cut per sample: with MSAA the shader runs at each sample's position.
        if (mode == AlphaMode::Mask && f.msaa) glEnable(GL_SAMPLE_SHADING), glMinSampleShading(1.0f);
        drawObject(f, plan, programs, o, extras, extraNormals, run.instanced());
        draw(f.gpuOf(o), f.cullOf(o), o.mirrored, run);
        glDisable(GL_SAMPLE_SHADING);
    }
    glBindVertexArray(0);
}

void setUvMapping(const ShaderProgram& p, const UvMapping& mapping, const MeshData& mesh) {
    const GLuint id = p.program.get();
    glProgramUniform2f(id, p.uvScale, float(mapping.scale[0]), float(mapping.scale[1]));
    glProgramUniform2f(id, p.uvOffset, float(mapping.offset[0]), float(mapping.offset[1]));
    MappingFrame frame = mappingFrameOf(mapping, mesh);
    setVec3(id, p.mappingCenter, glm::dvec3(frame.center[0] - mesh.origin[0], frame.center[1] - mesh.origin[1], frame.center[2] - mesh.origin[2]));
    setVec3(id, p.mappingSize, glm::dvec3(frame.size[0], frame.size[1], frame.size[2]));
}

void blendPass(ViewState& view) {
    const Frame& f = view.frame;
    const FramePlan& plan = view.plan;
    if (!f.composited || plan.drawNothing) return;
    // Farthest first by the view depth of each blend object's world-space box centre (the centre
    // of the box around a box's affine image is the image of its centre); ties in object order.
    std::vector<std::pair<double, const PlannedObject*>> layers;
    for (const PlannedObject& o : plan.objects) {
        if (f.resolved.objects[o.index].material->alphaMode != AlphaMode::Blend) continue;
        const MeshData& m = *o.mesh;
        const glm::dvec4 centre((m.boundsMin[0] + m.boundsMax[0]) / 2, (m.boundsMin[1] + m.boundsMax[1]) / 2, (m.boundsMin[2] + m.boundsMax[2]) / 2, 1.0);
        layers.emplace_back(glm::dot(glm::dvec3(o.modelFromEye * centre), plan.viewDirection), &o);
    }
    std::stable_sort(layers.begin(), layers.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    glBindFramebuffer(GL_FRAMEBUFFER, f.fbo);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER); // the opaque surfaces' depth, never written
    glDepthMask(GL_FALSE);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    if (f.shadows) bindShadows(*f.shadows);
    for (const auto& [depth, o] : layers) {
        // Its back faces, then its front faces, of those its own cull keeps (never the automatic
        // culling of closed opaque meshes: a blend object's back faces show through).
        const Cull cull = f.scene.objects[o->index].cull;
        drawObject(f, plan, view.programs, *o, nullptr, false);
        if (cull != Cull::Back) draw(f.gpuOf(*o), Cull::Front, o->mirrored);
        if (cull != Cull::Front) draw(f.gpuOf(*o), Cull::Back, o->mirrored);
    }
    glBindVertexArray(0);
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
}

void opaquePass(ViewState& view) {
    const Output& output = view.frame.scene.output;
    if (!output.wants(trompe::Buffer::Color)) return;
    IdTarget* ids = view.idsInColorPass ? &view.targets.ids(output.width, output.height, view.normals) : nullptr;
    drawColor(view.frame, view.plan, view.programs, ids, view.normals, view.instances.get());
}

} // namespace trompe::gl
