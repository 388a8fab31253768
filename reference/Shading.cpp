#include "Shading.h"
#include "Lighting.h"
#include "Texturing.h"
#include "Ties.h"

namespace trompe::reference {

using glm::dvec3;
using glm::dvec4;

namespace {

dvec3 shadeSums(const LightSums& s, const ResolvedObject& object, const dvec3& vc, bool withSpecular) {
    const Material& m = *object.material;
    dvec3 c = vec(m.emission);
    for (int k = 0; k < 3; ++k) {
        c[k] += object.materialDefaults.ambient[k] * vc[k] * s.ambient[k] + m.diffuse[k] * vc[k] * s.diffuse[k];
        if (withSpecular) c[k] += m.specular[k] * s.specular[k];
    }
    return c;
}

// The view direction at a point: towards the eye, or the camera's backward axis (orthographic).
dvec3 toViewer(const RayCamera& cam, const dvec3& point) {
    return cam.orthographic ? -cam.forward : glm::normalize(cam.eye - point);
}

// The shadow rays a surface of `object` receives: none where its receive_shadows is false.
const ShadowBvh* shadowsOn(const ShadingContext& x, size_t object) {
    return x.scene.objects[object].receiveShadows ? x.shadows : nullptr;
}

LightSums lightSums(const ShadingContext& x, size_t object, const Material& material, const dvec3& point, const dvec3& normal) {
    return lightAt(x.scene, shadowsOn(x, object), material.shininess, point, normal, toViewer(x.camera, point));
}

dvec3 toon(const ShadingContext& x, size_t index, const ResolvedObject& object, const dvec3& point, const dvec3& normal, const dvec3& vc) {
    const Material& material = *object.material;
    auto [dt, st] = toonTerms(x.scene, shadowsOn(x, index), material.shininess, point, normal, toViewer(x.camera, point));
    const Toon& t = material.toon;
    noteTie(st, t.highlightThreshold);
    if (st <= t.highlightThreshold) noteTie(dt, t.threshold);
    if (st > t.highlightThreshold) return vec(t.highlight);
    if (dt > t.threshold) return vec(material.diffuse) * vc;
    return vec(object.materialDefaults.toonShadow) * vc;
}

// The normals mode's colour: the view-space normal mapped to [0, 1].
dvec3 normalColor(const RayCamera& cam, const dvec3& N) {
    return 0.5 + 0.5 * dvec3(glm::dot(N, cam.right), glm::dot(N, cam.up), -glm::dot(N, cam.forward));
}

// u′ = u·scale + offset, v′ likewise.
glm::dvec2 scaled(const UvMapping& mapping, const glm::dvec2& uv) {
    return {uv.x * mapping.scale[0] + mapping.offset[0], uv.y * mapping.scale[1] + mapping.offset[1]};
}

// An analytic sphere's (u′, v′), per fragment at its object-space point, whose normal stands in
// for the triangle's: its natural uvs (`given`) are the spherical mapping about +y around its centre
// (SCENE-FORMAT.md, the sphere primitive's uvs away from the poles).
glm::dvec2 sphereUv(const WorldMesh& m, const dvec3& P) {
    dvec3 q = dvec3(m.inverseModel * dvec4(P, 1.0));
    UvMapping mapping = m.mapping;
    UvFrame frame = m.frame;
    if (mapping.type == UvMappingType::Given) mapping.type = UvMappingType::Spherical, mapping.axis = Axis::Y, frame.center = m.origin;
    return scaled(m.mapping, referenceUv(mapping, frame, q + m.origin, q));
}

dvec3 sphereColor(const ShadingContext& x, const ResolvedObject& object, const Hit& hit, const dvec3& N) {
    const dvec3& P = hit.position;
    switch (object.shading) {
    case ShadingMode::Toon:
        return toon(x, hit.mesh->object, object, P, N, dvec3(1.0));
    case ShadingMode::Unlit:
        return vec(object.material->diffuse);
    case ShadingMode::Normals:
        return normalColor(x.camera, N);
    default:
        return shadeSums(lightSums(x, hit.mesh->object, *object.material, P, N), object, dvec3(1.0), true);
    }
}

Shaded shadeSphere(const ShadingContext& x, const ResolvedObject& object, const Hit& hit) {
    dvec3 toEye = x.camera.orthographic ? -x.camera.forward : x.camera.eye - hit.position;
    dvec3 N = hit.sphereNormal;
    if (!(glm::dot(N, toEye) > 0)) N = -N; // seen from inside: the inner side's normal
    return {sphereColor(x, object, hit, N), N, hit.mesh->mapped ? sphereUv(*hit.mesh, hit.position) : glm::dvec2(0.0)};
}

// One triangle hit's geometry: corners, the flip to the side seen, interpolated colour and normal.
struct Surface {
    const uint32_t* idx;
    dvec3 geometric; // the face normal (unnormalised), mirrored objects' turned back
    double sign;     // +1 seen from the front, −1 from the back
    dvec3 vc, N;
};

Surface surfaceAt(const RayCamera& cam, const Hit& hit) {
    const WorldMesh& m = *hit.mesh;
    Surface s;
    s.idx = &m.indices[3 * hit.triangle];
    const dvec3 &p0 = m.positions[s.idx[0]], &p1 = m.positions[s.idx[1]], &p2 = m.positions[s.idx[2]];
    s.geometric = glm::cross(p1 - p0, p2 - p0);
    if (m.mirrored) s.geometric = -s.geometric;
    dvec3 toEye = cam.orthographic ? -cam.forward : cam.eye - hit.position;
    s.sign = glm::dot(s.geometric, toEye) > 0 ? 1 : -1;
    s.vc = hit.b[0] * m.colors[s.idx[0]] + hit.b[1] * m.colors[s.idx[1]] + hit.b[2] * m.colors[s.idx[2]];
    s.N = glm::normalize(hit.b[0] * m.normals[s.idx[0]] + hit.b[1] * m.normals[s.idx[1]] + hit.b[2] * m.normals[s.idx[2]]) * s.sign;
    return s;
}

// Base and specular apart, so that a texture can combine with base alone.
struct Lit {
    dvec3 base{0.0}, spec{0.0};
};

Lit litTriangle(const ShadingContext& x, const ResolvedObject& object, const Hit& hit, const Surface& s) {
    const Material& material = *object.material;
    const WorldMesh& m = *hit.mesh;
    auto split = [&](const LightSums& sums, const dvec3& vcolor) {
        return Lit{shadeSums(sums, object, vcolor, false), vec(material.specular) * dvec3(sums.specular[0], sums.specular[1], sums.specular[2])};
    };
    switch (object.shading) {
    case ShadingMode::Unlit:
        return {vec(material.diffuse) * s.vc};
    case ShadingMode::Normals:
        return {normalColor(x.camera, s.N)};
    case ShadingMode::Phong:
        return split(lightSums(x, m.object, material, hit.position, s.N), s.vc);
    case ShadingMode::Flat: {
        const dvec3 &p0 = m.positions[s.idx[0]], &p1 = m.positions[s.idx[1]], &p2 = m.positions[s.idx[2]];
        return split(lightSums(x, m.object, material, (p0 + p1 + p2) / 3.0, glm::normalize(s.geometric) * s.sign), s.vc);
    }
    case ShadingMode::Gouraud: {
        Lit sum;
        for (int k = 0; k < 3; ++k) {
            Lit corner = split(lightSums(x, m.object, material, m.positions[s.idx[k]], m.normals[s.idx[k]] * s.sign), m.colors[s.idx[k]]);
            sum.base += hit.b[k] * corner.base;
            sum.spec += hit.b[k] * corner.spec;
        }
        return sum;
    }
    case ShadingMode::Toon:
        return {toon(x, m.object, object, hit.position, s.N, s.vc)};
    }
    return {};
}

// (u′, v′): the mesh's uvs or the mapping per corner, interpolated, or the mapping at the point;
// then scale and offset.
glm::dvec2 mappedUv(const Hit& hit, const uint32_t* idx) {
    const WorldMesh& m = *hit.mesh;
    glm::dvec2 uv{0, 0};
    if (!m.cornerUvs.empty()) {
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 2; ++a) uv[a] += hit.b[k] * m.cornerUvs[6 * hit.triangle + 2 * size_t(k) + size_t(a)];
        return scaled(m.mapping, uv);
    }
    // The object-space point by barycentrics (as the GL interpolates it), not by inverting the
    // model matrix, which would add rounding on faces like x = 1.
    const dvec3 &o0 = m.objectPositions[idx[0]], &o1 = m.objectPositions[idx[1]], &o2 = m.objectPositions[idx[2]];
    dvec3 q = hit.b[0] * o0 + hit.b[1] * o1 + hit.b[2] * o2;
    return scaled(m.mapping, referenceUv(m.mapping, m.frame, q + m.origin, glm::cross(o1 - o0, o2 - o0)));
}

// The texture's texel at (u′, v′) combined with the lit colour by the material's combine mode.
dvec3 textured(const ShadingContext& x, const Material& material, const Hit& hit, const glm::dvec2& uv, Lit lit) {
    const WorldMesh& m = *hit.mesh;
    dvec4 T = sampleTexture(*m.texture, *m.texels, uv.x, uv.y, x.scene.output.colorSpace == ColorSpace::Srgb);
    dvec3 t3(T);
    if (!x.scene.separateSpecular) lit.base += lit.spec, lit.spec = dvec3(0.0);
    switch (material.combine) {
    case Combine::Modulate:
        return lit.base * t3 + lit.spec;
    case Combine::Replace:
        return t3;
    case Combine::Blend:
        return lit.base * (1.0 - t3) + vec(material.blendColor) * t3 + lit.spec;
    case Combine::Decal:
        return lit.base * (1.0 - T.a) + t3 * T.a + lit.spec;
    }
    return lit.base + lit.spec;
}

Shaded shadeTriangle(const ShadingContext& x, const ResolvedObject& object, const Hit& hit) {
    Surface s = surfaceAt(x.camera, hit);
    dvec3 normal = object.shading == ShadingMode::Flat ? glm::normalize(s.geometric) * s.sign : s.N;
    glm::dvec2 uv = hit.mesh->mapped ? mappedUv(hit, s.idx) : glm::dvec2(0.0);
    Lit lit = litTriangle(x, object, hit, s);
    if (hit.mesh->texture && object.shading != ShadingMode::Normals) return {textured(x, *object.material, hit, uv, lit), normal, uv};
    return {lit.base + lit.spec, normal, uv};
}

} // namespace

Shaded shade(const ShadingContext& context, const Hit& hit) {
    const WorldMesh& m = *hit.mesh;
    if (!m.mappingTie.empty() && !m.analyticSphere && m.mappingTie[hit.triangle]) tieSeen = true;
    if (hit.coplanar) tieSeen = true;
    const ResolvedObject& object = context.resolved.objects[m.object];
    Shaded shaded = m.analyticSphere ? shadeSphere(context, object, hit) : shadeTriangle(context, object, hit);
    shaded.color = glm::clamp(shaded.color, 0.0, 1.0);
    return shaded;
}

double alphaAt(const ShadingContext& context, const Hit& hit) {
    const WorldMesh& m = *hit.mesh;
    const Material& material = *context.resolved.objects[m.object].material;
    double a = material.opacity;
    if (m.analyticSphere) return a;
    const uint32_t* idx = &m.indices[3 * hit.triangle];
    if (!m.alphas.empty()) a *= hit.b[0] * m.alphas[idx[0]] + hit.b[1] * m.alphas[idx[1]] + hit.b[2] * m.alphas[idx[2]];
    if (m.texture && (material.combine == Combine::Modulate || material.combine == Combine::Replace)) {
        glm::dvec2 uv = mappedUv(hit, idx);
        a *= sampleTexture(*m.texture, *m.texels, uv.x, uv.y, context.scene.output.colorSpace == ColorSpace::Srgb).a;
    }
    return a;
}

} // namespace trompe::reference
