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

// Each flag's #define, in the order the text has them.
struct FlagDefine {
    ShaderFlag flag;
    const char* name;
};
// clang-format off
constexpr FlagDefine flagDefines[] = {
    {ShaderFlag::Specular, "HAS_SPECULAR"},
    {ShaderFlag::SpecularBlinn, "SPECULAR_BLINN"},
    {ShaderFlag::Orthographic, "ORTHOGRAPHIC"},
    {ShaderFlag::LightAmbient, "HAS_LIGHT_AMBIENT"},
    {ShaderFlag::SpotLights, "HAS_SPOT_LIGHTS"},
    {ShaderFlag::Attenuation, "HAS_ATTENUATION"},
    {ShaderFlag::AllDirectional, "ALL_DIRECTIONAL"},
    {ShaderFlag::AllPositional, "ALL_POSITIONAL"},
    {ShaderFlag::SafeDirections, "SAFE_DIRECTIONS"},
    {ShaderFlag::SrgbOutput, "SRGB_OUTPUT"},
    {ShaderFlag::VertexColors, "HAS_VERTEX_COLORS"},
    {ShaderFlag::FaceAttributes, "FACE_ATTRIBUTES"},
    {ShaderFlag::Textured, "HAS_TEXTURE"},
    {ShaderFlag::SeparateSpecular, "SEPARATE_SPECULAR"},
    {ShaderFlag::MappingFragment, "MAPPING_FRAGMENT"},
    {ShaderFlag::ExtraBuffers, "EXTRA_BUFFERS"},
    {ShaderFlag::WriteNormal, "WRITE_NORMAL"},
    {ShaderFlag::FaceNormal, "FACE_NORMAL"},
    {ShaderFlag::ShadowWalk, "SHADOW_WALK"},
    {ShaderFlag::Color16, "COLOR_16"},
    {ShaderFlag::WriteUv, "WRITE_UV"},
    {ShaderFlag::AlphaMask, "ALPHA_MASK"},
    {ShaderFlag::AlphaBlend, "ALPHA_BLEND"},
    {ShaderFlag::NormalsLinearised, "NORMALS_LINEARISED"},
    {ShaderFlag::Instanced, "INSTANCED"},
};
// clang-format on

bool isZero(const Vec3& v) {
    return v[0] == 0 && v[1] == 0 && v[2] == 0;
}

} // namespace

ShaderFeatures colorFeatures(const Scene& scene, const ResolvedScene& resolved, const FramePlan& plan, const PlannedObject& planned, const Texturing& t) {
    const ResolvedObject& object = resolved.objects[planned.index];
    const Material& material = *object.material;
    ShaderFeatures f;
    f.shading = object.shading;
    ShadingMode mode = f.shading;
    bool lit = mode == ShadingMode::Flat || mode == ShadingMode::Gouraud || mode == ShadingMode::Phong || mode == ShadingMode::Toon;
    f.lights = lit ? int(plan.lights.size()) : 0;
    auto any = [&](auto predicate) { return std::any_of(plan.lights.begin(), plan.lights.end(), predicate); };
    auto all = [&](auto predicate) { return std::all_of(plan.lights.begin(), plan.lights.end(), predicate); };
    auto directional = [](const PlannedLight& l) { return l.type == LightType::Directional; };
    ShaderFlags& flags = f.flags;
    flags.set(ShaderFlag::Specular, f.lights > 0 && !isZero(material.specular) && mode != ShadingMode::Toon);
    flags.set(ShaderFlag::SpecularBlinn, scene.specularModel == SpecularModel::Blinn);
    flags.set(ShaderFlag::Orthographic, plan.orthographic);
    // Light code only for what the scene's lights use: one unattenuated point light runs no
    // attenuation, spot or directional code.
    flags.set(ShaderFlag::LightAmbient, any([](const PlannedLight& l) { return l.ambient != glm::dvec3(0.0); }));
    flags.set(ShaderFlag::SpotLights, any([](const PlannedLight& l) { return l.type == LightType::Spot; }));
    flags.set(ShaderFlag::Attenuation, any([](const PlannedLight& l) { return l.type != LightType::Directional && l.attenuation != glm::dvec3(1, 0, 0); }));
    flags.set(ShaderFlag::AllDirectional, all(directional));
    flags.set(ShaderFlag::AllPositional, all([&](const PlannedLight& l) { return !directional(l); }));
    flags.set(ShaderFlag::SafeDirections, lit && !plan.plainDirections);
    flags.set(ShaderFlag::SrgbOutput, scene.output.colorSpace == ColorSpace::Srgb && f.shading != ShadingMode::Normals);
    flags.set(ShaderFlag::Color16, scene.output.bitDepth == 16 && flags.contains(ShaderFlag::SrgbOutput));
    flags.set(ShaderFlag::VertexColors, !planned.mesh->colors.empty() && material.vertexColors == VertexColors::Multiply);
    flags.set(ShaderFlag::FaceAttributes, t.layout.faceAttributes);
    for (size_t i = 0; i < plan.lights.size() && f.lights > 0 && scene.objects[planned.index].receiveShadows; ++i)
        if (plan.lights[i].shadows) f.shadowLights |= 1u << i;
    flags.set(ShaderFlag::AlphaMask, material.alphaMode == AlphaMode::Mask);
    flags.set(ShaderFlag::AlphaBlend, material.alphaMode == AlphaMode::Blend);
    if (t.textured) {
        flags.set(ShaderFlag::Textured);
        f.combine = material.combine;
        flags.set(ShaderFlag::SeparateSpecular, scene.separateSpecular);
        flags.set(ShaderFlag::MappingFragment, t.fragment);
        if (t.fragment) f.mapping = t.mapping.type, f.axis = t.mapping.axis;
    }
    return f;
}

ShaderFeatures objectDepthFeatures(bool normals, bool flat, const Texturing* uv) {
    ShaderFeatures f;
    f.pass = Pass::ObjectDepth;
    f.flags.set(ShaderFlag::WriteNormal, normals);
    f.flags.set(ShaderFlag::FaceNormal, normals && flat);
    if (uv) {
        f.flags.set(ShaderFlag::WriteUv);
        f.flags.set(ShaderFlag::FaceAttributes, uv->layout.faceAttributes);
        f.flags.set(ShaderFlag::MappingFragment, uv->fragment);
        if (uv->fragment) f.mapping = uv->mapping.type, f.axis = uv->mapping.axis;
    }
    return f;
}

void addMask(ShaderFeatures& f, const Texturing& t, Combine combine, bool vertexAlpha) {
    f.flags.set(ShaderFlag::AlphaMask);
    f.flags.set(ShaderFlag::VertexColors, vertexAlpha);
    const bool textureAlpha = t.textured && (combine == Combine::Modulate || combine == Combine::Replace);
    if (!textureAlpha) return;
    f.flags.set(ShaderFlag::Textured);
    f.combine = combine;
    f.flags.set(ShaderFlag::FaceAttributes, t.layout.faceAttributes);
    f.flags.set(ShaderFlag::MappingFragment, t.fragment);
    if (t.fragment) f.mapping = t.mapping.type, f.axis = t.mapping.axis;
}

ShaderFeatures compositeFeatures(bool multisample, bool srgb, bool deep) {
    ShaderFeatures f;
    f.pass = Pass::Composite;
    f.flags.set(ShaderFlag::SrgbOutput, srgb);
    f.flags.set(ShaderFlag::Color16, srgb && deep);
    f.resolveStep = multisample ? 4 : 1; // the samples per pixel
    return f;
}

ShaderFeatures resolveFeatures(bool srgb, bool deep, int step) {
    ShaderFeatures f;
    f.pass = Pass::Resolve;
    f.flags.set(ShaderFlag::SrgbOutput, srgb);
    f.flags.set(ShaderFlag::Color16, srgb && deep);
    f.resolveStep = step;
    return f;
}

std::string ShaderFeatures::defines() const {
    auto line = [](const std::string& name) { return "#define " + name + "\n"; };
    std::string d;
    if (pass == Pass::Resolve) d = line("SAMPLES 4");
    if (pass == Pass::Composite) d = line("SAMPLES " + std::to_string(resolveStep));
    if (pass == Pass::Color) d = line(shadingDefine(shading)) + line("NUM_LIGHTS " + std::to_string(lights));
    for (const FlagDefine& flag : flagDefines) {
        if (!has(flag.flag)) continue;
        d += line(flag.name);
        if (flag.flag == ShaderFlag::Textured) {
            const char* combineName[] = {"COMBINE_MODULATE", "COMBINE_REPLACE", "COMBINE_BLEND", "COMBINE_DECAL"};
            d += line(combineName[int(combine)]);
        }
        if (flag.flag == ShaderFlag::MappingFragment) {
            const char* type[] = {"MAPPING_GIVEN", "MAPPING_PLANAR", "MAPPING_CYLINDRICAL", "MAPPING_SPHERICAL", "MAPPING_BOX"};
            d += line(type[int(mapping)]) + line("MAPPING_AXIS " + std::to_string(axis == Axis::X ? 0 : axis == Axis::Y ? 1 : 2));
        }
    }
    if (shadowLights) d += line("HAS_SHADOWS") + line("SHADOW_LIGHTS " + std::to_string(shadowLights) + "u");
    if (pass == Pass::Composite && resolveStep > 1) d += line("MULTISAMPLE_INPUT");
    if (pass == Pass::Resolve && resolveStep == 1) d += line("RESOLVE_MARK");
    if (pass == Pass::Resolve && resolveStep == 2) d += line("RESOLVE_EDGES");
    return d;
}

} // namespace trompe::gl
