#include "Lighting.h"
#include "Rays.h"
#include "Ties.h"

#include <algorithm>
#include <cmath>

namespace trompe::reference {

using glm::dvec3;

bool lightVisible(const Light&, const dvec3&, const dvec3&) {
    return true;
}

namespace {

// Calls visit(light, weight, N·L, specular base) for every enabled non-ambient light at P, where
// weight = att·spot and the specular base is max(R·V, 0) (or max(N·H, 0) for Blinn).
template <class Visit> void forEachLight(const Scene& scene, const dvec3& P, const dvec3& N, const dvec3& V, Visit visit) {
    // View-space lights need the camera's basis: view → world.
    RayCamera cam = cameraOf(scene);
    for (const Light& light : scene.lights) {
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
        double nl = lightVisible(light, P, L) ? glm::dot(N, L) : 0.0;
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

std::pair<double, double> toonTerms(const Scene& scene, double shininess, const dvec3& P, const dvec3& N, const dvec3& V) {
    double dt = 0, st = 0;
    forEachLight(scene, P, N, V, [&](const Light&, double weight, double nl, double r) {
        if (nl <= 0) return;
        dt = std::max(dt, weight * nl);
        st = std::max(st, weight * powZero(r, shininess));
    });
    return {dt, st};
}

LightSums lightAt(const Scene& scene, double shininess, const double Pp[3], const double Np[3], const double Vp[3]) {
    dvec3 P(Pp[0], Pp[1], Pp[2]), N(Np[0], Np[1], Np[2]), V(Vp[0], Vp[1], Vp[2]);
    LightSums s{};
    for (const Light& light : scene.lights)
        if (light.enabled && light.type == LightType::Ambient)
            for (int k = 0; k < 3; ++k) s.ambient[k] += light.color[k];
    forEachLight(scene, P, N, V, [&](const Light& light, double weight, double nl, double r) {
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
