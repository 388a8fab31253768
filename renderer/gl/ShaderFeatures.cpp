#include "ShaderFeatures.h"

#include <algorithm>

namespace trompe::gl {

namespace {

const char* shadingDefine(ShadingMode mode) {
    switch (mode) {
    case ShadingMode::Flat:
        return "SHADING_FLAT";
    case ShadingMode::Gouraud:
        return "SHADING_GOURAUD";
    case ShadingMode::Phong:
        return "SHADING_PHONG";
    case ShadingMode::Unlit:
        return "SHADING_UNLIT";
    case ShadingMode::Normals:
        return "SHADING_NORMALS";
    case ShadingMode::Toon:
        return "SHADING_TOON";
    }
    return "SHADING_UNLIT";
}

bool isZero(const Vec3& v) {
    return v[0] == 0 && v[1] == 0 && v[2] == 0;
}

} // namespace

ShaderFeatures colorFeatures(const Scene& scene, const ResolvedScene& resolved, const FramePlan& plan, const PlannedObject& planned) {
    const ResolvedObject& object = resolved.objects[planned.index];
    const Material& material = *object.material;
    ShaderFeatures f;
    f.shading = object.shading;
    ShadingMode mode = f.shading;
    bool lit = mode == ShadingMode::Flat || mode == ShadingMode::Gouraud || mode == ShadingMode::Phong || mode == ShadingMode::Toon;
    f.lights = lit ? int(plan.lights.size()) : 0;
    f.specular = f.lights > 0 && !isZero(material.specular) && mode != ShadingMode::Toon;
    f.blinn = scene.specularModel == SpecularModel::Blinn;
    f.orthographic = plan.orthographic;
    auto any = [&](auto predicate) { return std::any_of(plan.lights.begin(), plan.lights.end(), predicate); };
    auto all = [&](auto predicate) { return std::all_of(plan.lights.begin(), plan.lights.end(), predicate); };
    auto directional = [](const PlannedLight& l) { return l.type == LightType::Directional; };
    // Light code only for what the scene's lights use: one unattenuated point light runs no
    // attenuation, spot or directional code.
    f.lightAmbient = any([](const PlannedLight& l) { return l.ambient != glm::dvec3(0.0); });
    f.spotLights = any([](const PlannedLight& l) { return l.type == LightType::Spot; });
    f.attenuation = any([](const PlannedLight& l) { return l.type != LightType::Directional && l.attenuation != glm::dvec3(1, 0, 0); });
    f.allDirectional = all(directional);
    f.allPositional = all([&](const PlannedLight& l) { return !directional(l); });
    f.safeDirections = lit && !plan.plainDirections;
    f.srgbOutput = scene.output.colorSpace == ColorSpace::Srgb && f.shading != ShadingMode::Normals;
    f.vertexColors = !planned.mesh->colors.empty() && material.vertexColors == VertexColors::Multiply;
    Texturing t = texturingOf(resolved, planned);
    f.faceAttributes = t.faceAttributes;
    f.textured = t.textured;
    if (t.textured) {
        f.combine = material.combine;
        f.separateSpecular = scene.separateSpecular;
        f.mappingFragment = t.fragment;
        if (t.fragment) f.mapping = t.mapping.type, f.axis = t.mapping.axis;
    }
    return f;
}

ShaderFeatures objectDepthFeatures(bool normals, bool flat) {
    ShaderFeatures f;
    f.pass = Pass::ObjectDepth;
    f.writeNormal = normals;
    f.faceNormal = normals && flat;
    return f;
}

ShaderFeatures resolveFeatures(bool srgb, int step) {
    ShaderFeatures f;
    f.pass = Pass::Resolve;
    f.srgbOutput = srgb;
    f.resolveStep = step;
    return f;
}

std::string ShaderFeatures::defines() const {
    auto line = [](const char* name) { return std::string("#define ") + name + "\n"; };
    if (pass == Pass::ObjectDepth) return writeNormal ? line("WRITE_NORMAL") + (faceNormal ? line("FACE_NORMAL") : "") : "";
    if (pass == Pass::Resolve)
        return "#define SAMPLES 4\n" + (srgbOutput ? line("SRGB_OUTPUT") : "") + (resolveStep == 1 ? line("RESOLVE_MARK") : "") +
               (resolveStep == 2 ? line("RESOLVE_EDGES") : "");
    std::string d = line(shadingDefine(shading));
    d += "#define NUM_LIGHTS " + std::to_string(lights) + "\n";
    if (specular) d += line("HAS_SPECULAR");
    if (blinn) d += line("SPECULAR_BLINN");
    if (orthographic) d += line("ORTHOGRAPHIC");
    if (lightAmbient) d += line("HAS_LIGHT_AMBIENT");
    if (spotLights) d += line("HAS_SPOT_LIGHTS");
    if (attenuation) d += line("HAS_ATTENUATION");
    if (allDirectional) d += line("ALL_DIRECTIONAL");
    if (allPositional) d += line("ALL_POSITIONAL");
    if (safeDirections) d += line("SAFE_DIRECTIONS");
    if (srgbOutput) d += line("SRGB_OUTPUT");
    if (vertexColors) d += line("HAS_VERTEX_COLORS");
    if (faceAttributes) d += line("FACE_ATTRIBUTES");
    if (textured) {
        d += line("HAS_TEXTURE");
        const char* combineName[] = {"COMBINE_MODULATE", "COMBINE_REPLACE", "COMBINE_BLEND", "COMBINE_DECAL"};
        d += line(combineName[int(combine)]);
        if (separateSpecular) d += line("SEPARATE_SPECULAR");
        if (mappingFragment) {
            const char* type[] = {"MAPPING_GIVEN", "MAPPING_PLANAR", "MAPPING_CYLINDRICAL", "MAPPING_SPHERICAL", "MAPPING_BOX"};
            d += line("MAPPING_FRAGMENT") + line(type[int(mapping)]);
            d += "#define MAPPING_AXIS " + std::to_string(axis == Axis::X ? 0 : axis == Axis::Y ? 1 : 2) + "\n";
        }
    }
    if (extraBuffers) d += writeNormal ? "#define EXTRA_BUFFERS\n#define WRITE_NORMAL\n" : "#define EXTRA_BUFFERS\n";
    return d;
}

} // namespace trompe::gl
