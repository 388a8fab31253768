#include "Lighting.h"
#include "Rays.h"
#include "Ties.h"

#include <algorithm>
#include <cmath>

namespace trompe::reference {

using glm::dvec3;

constinit thread_local uint32_t lightsShadowed = 0;

bool lightVisible(const ShadowBvh* shadows, const Light& light, const dvec3& position, const dvec3& direction, const dvec3& P, const dvec3& N) {
    if (!shadows || !light.shadows) return true;
    dvec3 from = P + shadows->offset() * N;
    if (light.type == LightType::Directional) return !shadows->rayBlocked(from, -direction);
    return !shadows->segmentBlocked(from, position);
}

namespace {

// Calls visit(light, weight, N·L, specular base) for every enabled non-ambient light at P, where
// weight = att·spot and the specular base is max(R·V, 0) (or max(N·H, 0) for Blinn). The shadow
// query is asked only where the light would add light (N·L > 0, weight > 0).
template <class Visit> void forEachLight(const Scene& scene, const ShadowBvh* shadows, const dvec3& P, const dvec3& N, const dvec3& V, Visit visit) {
    // View-space lights need the camera's basis: view → world.
    RayCamera cam = cameraOf(scene);
    for (size_t index = 0; index < scene.lights.size(); ++index) {
        const Light& light = scene.lights[index];
        if (!light.enabled || light.type == LightType::Ambient) continue;
        auto toWorld = [&](const Vec3& v, bool point) {
            dvec3 w = cam.right * v[0] + cam.up * v[1] - cam.forward * v[2];
            return point ? cam.eye + w : w;
        };
        dvec3 position = light.viewSpace ? toWorld(light.position, true) : vec(light.position);
        dvec3 direction = glm::normalize(light.viewSpace ? toWorld(light.direction, false) : vec(light.direction));
        dvec3 L;
        double weight = 1;
        if (light.type == LightType::Directional) {
            L = -direction;
        } else {
            dvec3 toLight = position - P;
            double d = glm::length(toLight);
            L = d > 0 ? toLight / d : N;
            weight = 1 / (light.attenuation[0] + light.attenuation[1] * d + light.attenuation[2] * d * d);
            if (light.type == LightType::Spot) {
                double c = glm::dot(-L, direction);
                noteTie(c, std::cos(light.cutoff * M_PI / 180));
                weight *= c >= std::cos(light.cutoff * M_PI / 180) ? (light.exponent == 0 ? 1.0 : std::pow(std::max(c, 0.0), light.exponent)) : 0.0;
            }
        }
        // A shadowed light lights P as one facing away from it would: no diffuse, no specular.
        double nl = glm::dot(N, L);
        if (nl > 0 && weight > 0 && !lightVisible(shadows, light, position, direction, P, N)) nl = 0, lightsShadowed |= uint32_t(1) << index;
        double r = 0;
        if (nl > 0) {
            if (scene.specularModel == SpecularModel::Blinn) {
                dvec3 H = L + V;
                r = glm::length(H) > 0 ? std::max(glm::dot(N, glm::normalize(H)), 0.0) : 0.0;
            } else {
                r = std::max(glm::dot(2 * nl * N - L, V), 0.0);
            }
        }
        visit(light, weight, nl, r);
    }
}

// 0⁰ = 1.
double powZero(double x, double e) {
    return e == 0 ? 1.0 : std::pow(x, e);
}

} // namespace

ToonTerms toonTerms(const Scene& scene, const ShadowBvh* shadows, double shininess, const dvec3& P, const dvec3& N, const dvec3& V) {
    ToonTerms t;
    forEachLight(scene, shadows, P, N, V, [&](const Light&, double weight, double nl, double r) {
        if (nl <= 0) return;
        t.dt = std::max(t.dt, weight * nl);
        t.st = std::max(t.st, weight * powZero(r, shininess));
    });
    return t;
}

LightSums lightAt(const Scene& scene, double shininess, const double Pp[3], const double Np[3], const double Vp[3]) {
    return lightAt(scene, nullptr, shininess, dvec3(Pp[0], Pp[1], Pp[2]), dvec3(Np[0], Np[1], Np[2]), dvec3(Vp[0], Vp[1], Vp[2]));
}

LightSums lightAt(const Scene& scene, const ShadowBvh* shadows, double shininess, const dvec3& P, const dvec3& N, const dvec3& V) {
    LightSums s{};
    for (const Light& light : scene.lights)
        if (light.enabled && light.type == LightType::Ambient)
            for (int k = 0; k < 3; ++k) s.ambient[k] += light.color[k];
    forEachLight(scene, shadows, P, N, V, [&](const Light& light, double weight, double nl, double r) {
        for (int k = 0; k < 3; ++k) s.ambient[k] += weight * light.ambient[k];
        if (nl <= 0) return;
        double spec = powZero(r, shininess);
        for (int k = 0; k < 3; ++k) {
            s.diffuse[k] += weight * light.color[k] * nl;
            s.specular[k] += weight * light.color[k] * spec;
        }
    });
    return s;
}

} // namespace trompe::reference
