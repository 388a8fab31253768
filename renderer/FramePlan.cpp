#include "FramePlan.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <tuple>
#include <variant>

namespace trompe {

glm::dmat4 toGlm(const Mat4& m) {
    glm::dmat4 out;
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) out[c][r] = m[c * 4 + r];
    return out;
}

std::shared_ptr<const MeshData> buildMeshData(const Mesh& mesh) {
    auto built = std::make_shared<MeshData>(buildMesh(mesh));
    auto* primitive = std::get_if<Primitive>(&mesh.source);
    built->closed = primitive ? primitiveIsClosed(*primitive) : isClosedTwoManifold(*built);
    return built;
}

MeshCache buildMeshes(const Scene& scene, const MeshBuilder& build) {
    MeshCache cache;
    using PrimitiveKey = std::tuple<int, double, double, double, double, int, int, int, bool, int, int, double>;
    std::map<PrimitiveKey, std::shared_ptr<const MeshData>> primitives;
    for (const Object& object : scene.objects) {
        if (!object.visible || cache.count(object.mesh)) continue;
        const Mesh& mesh = scene.meshes.at(object.mesh);
        std::shared_ptr<const MeshData>* shared = nullptr;
        if (auto* p = std::get_if<Primitive>(&mesh.source)) {
            PrimitiveKey key{int(p->kind),
                             p->radius,
                             p->height,
                             p->size,
                             p->tube,
                             p->slices,
                             p->stacks,
                             p->subdivisions,
                             p->caps,
                             mesh.computeNormals ? int(*mesh.computeNormals) : -1,
                             int(mesh.normalWeighting),
                             mesh.creaseAngle};
            shared = &primitives[key];
        }
        if (shared && *shared) {
            cache.emplace(object.mesh, *shared);
            continue;
        }
        std::shared_ptr<const MeshData> data = build(mesh);
        if (shared) *shared = data;
        cache.emplace(object.mesh, std::move(data));
    }
    return cache;
}

namespace {

glm::dvec3 vec(const Vec3& v) {
    return {v[0], v[1], v[2]};
}

// The inverse transpose, up to a positive factor (normals are renormalised after it): computed on
// unit columns and rescaled, so that a scale of 1e-200 (determinant 1e-600, 0 in a double) still
// gives finite normals pointing the right way.
double hypot3(const glm::dvec3& v) {
    return std::hypot(v.x, v.y, v.z); // glm::length would underflow to 0 at 1e-200
}

glm::dmat3 normalMatrixOf(const glm::dmat3& m) {
    glm::dvec3 lengths{hypot3(m[0]), hypot3(m[1]), hypot3(m[2])};
    glm::dmat3 unit{m[0] / lengths[0], m[1] / lengths[1], m[2] / lengths[2]};
    double shortest = std::min({lengths[0], lengths[1], lengths[2]});
    // M = U·D, so M^{-T} = U^{-T}·D^{-1}; D^{-1} is scaled by the shortest length to stay ≤ 1.
    glm::dmat3 inverseLengths(1.0);
    for (int k = 0; k < 3; ++k) inverseLengths[k][k] = shortest / lengths[k];
    return glm::transpose(glm::inverse(unit)) * inverseLengths;
}

// near/far "auto" (SCENE-FORMAT.md, camera): over the 8 transformed bounding-box corners.
bool autoDepthRange(const Camera& camera, const FramePlan& plan, double& near, double& far) {
    double zMin = HUGE_VAL, zMax = -HUGE_VAL;
    for (const PlannedObject& o : plan.objects) {
        for (int corner = 0; corner < 8; ++corner) {
            glm::dvec4 p{corner & 1 ? o.mesh->boundsMax[0] : o.mesh->boundsMin[0], corner & 2 ? o.mesh->boundsMax[1] : o.mesh->boundsMin[1],
                         corner & 4 ? o.mesh->boundsMax[2] : o.mesh->boundsMin[2], 1.0};
            double z = -(plan.viewRotation * (o.modelFromEye * p)).z;
            zMin = std::min(zMin, z);
            zMax = std::max(zMax, z);
        }
    }
    if (plan.objects.empty()) return false;
    far = zMax + 0.01 * std::fabs(zMax);
    near = zMin - 0.01 * std::fabs(zMin);
    if (camera.type == CameraType::Perspective) {
        if (far <= 0) return false;
        near = std::max(near, far / 1e4);
    }
    if (near >= far) {
        double widen = 0.01 * std::max(1.0, std::fabs(near));
        near -= widen;
        far += widen;
        if (camera.type == CameraType::Perspective) near = std::max(near, far / 1e4);
    }
    return true;
}

// PlannedObject::autoCull, once near is known.
bool mayCullBackFaces(const Scene& scene, const Object& object, const PlannedObject& o, const FramePlan& plan) {
    if (object.cullGiven || object.cull != Cull::None || !o.mesh->closed) return false;
    // Through a mask's holes and a blend object's surface, the back faces show (format 1.2).
    if (scene.materialOf(object).alphaMode != AlphaMode::Opaque) return false;
    // Far from singular: a flattened solid has its front and back faces at one depth.
    glm::dmat3 m(o.model);
    double columns = hypot3(m[0]) * hypot3(m[1]) * hypot3(m[2]);
    double shortest = std::min({hypot3(m[0]), hypot3(m[1]), hypot3(m[2])}), longest = std::max({hypot3(m[0]), hypot3(m[1]), hypot3(m[2])});
    if (!(columns > 0) || !(std::fabs(glm::determinant(m)) / columns > 1e-3) || !(shortest > 1e-3 * longest)) return false;
    // Beyond the near plane by a margin: the bounding box's corners enclose every vertex.
    double margin = 1e-6 * std::max(std::fabs(plan.near), std::fabs(plan.far));
    for (int corner = 0; corner < 8; ++corner) {
        glm::dvec4 p{corner & 1 ? o.mesh->boundsMax[0] : o.mesh->boundsMin[0], corner & 2 ? o.mesh->boundsMax[1] : o.mesh->boundsMin[1],
                     corner & 4 ? o.mesh->boundsMax[2] : o.mesh->boundsMin[2], 1.0};
        double depth = -(plan.viewRotation * (o.modelFromEye * p)).z;
        if (!(depth > plan.near + margin)) return false;
    }
    return true;
}

// FramePlan::plainDirections, once near is known.
bool plainDirectionsFor(const FramePlan& plan, bool perspective) {
    const double high = std::ldexp(1.0, 60), low = std::ldexp(1.0, -40);
    if (perspective && !(plan.near >= low)) return false;
    for (const PlannedLight& l : plan.lights)
        if (l.type != LightType::Directional && !(std::max({std::fabs(l.position.x), std::fabs(l.position.y), std::fabs(l.position.z)}) <= high)) return false;
    for (const PlannedObject& o : plan.objects) {
        glm::dvec3 lo(HUGE_VAL), hi(-HUGE_VAL);
        for (int corner = 0; corner < 8; ++corner) {
            glm::dvec4 p{corner & 1 ? o.mesh->boundsMax[0] : o.mesh->boundsMin[0], corner & 2 ? o.mesh->boundsMax[1] : o.mesh->boundsMin[1],
                         corner & 4 ? o.mesh->boundsMax[2] : o.mesh->boundsMin[2], 1.0};
            glm::dvec3 q(o.modelFromEye * p);
            lo = glm::min(lo, q), hi = glm::max(hi, q);
        }
        if (!(std::max({std::fabs(lo.x), std::fabs(lo.y), std::fabs(lo.z), std::fabs(hi.x), std::fabs(hi.y), std::fabs(hi.z)}) <= high)) return false;
        if (!(hypot3(hi - lo) >= low)) return false;
        for (const PlannedLight& l : plan.lights) {
            if (l.type == LightType::Directional) continue;
            double gap = hypot3(glm::max(glm::max(lo - l.position, l.position - hi), glm::dvec3(0.0)));
            if (gap > 0 && gap < low) return false;
        }
    }
    return true;
}

// FramePlan::drawn, once the projection is known (for MSAA frames; others get the whole frame).
// The GPU computes clip = VP·(M·p) in float:
// each component is off by at most a few float ulps of the sum of its terms' magnitudes
// (|VP|·(|M|·|p|)), bounded here by 10⁻⁵ of it (float's ulp is 6·10⁻⁸); a corner's window position
// is then within the quotient of the widened x (y) and the narrowed w.
glm::dmat4 elementwiseAbs(const glm::dmat4& m) {
    glm::dmat4 out;
    for (int c = 0; c < 4; ++c) out[c] = glm::abs(m[c]);
    return out;
}

PixelRect drawnPixels(const FramePlan& plan, int width, int height, int samples) {
    PixelRect whole{0, 0, width, height};
    if (plan.drawNothing) return {};
    if (samples == 1) return whole; // only the MSAA resolve reads it
    // Vertices projected, per frame: a mesh's count comes out of it, and one that no longer fits
    // (or has more than a mesh may: 16,384) takes its box's 8 corners. A scene of 100,000 small
    // objects so costs ~1 ms here, not the projection of every vertex.
    size_t vertexBudget = 65536;
    const size_t maxVerticesProjected = 16384;
    const glm::dmat4 viewProjection = plan.projection * plan.viewRotation;
    const glm::dmat4 absViewProjection = elementwiseAbs(viewProjection);
    const double slack = 1e-5;
    double lo[2] = {HUGE_VAL, HUGE_VAL}, hi[2] = {-HUGE_VAL, -HUGE_VAL};
    // Widens lo/hi by one object-space point's window position; false where it reaches the eye plane.
    auto widen = [&](const glm::dmat4& model, const glm::dmat4& absModel, const glm::dvec4& p) {
        glm::dvec4 clip = viewProjection * (model * p);
        glm::dvec4 error = slack * (absViewProjection * (absModel * glm::abs(p)));
        double w = clip.w - error.w;
        if (!(w > 0) || !std::isfinite(clip.x) || !std::isfinite(clip.y) || !std::isfinite(error.x) || !std::isfinite(error.y)) return false;
        for (int k = 0; k < 2; ++k) {
            double low = clip[k] - error[k], high = clip[k] + error[k];
            // The extremes of (x ± e)/(w ± e_w) over the four quotients.
            for (double q : {low / w, high / w, low / (clip.w + error.w), high / (clip.w + error.w)}) lo[k] = std::min(lo[k], q), hi[k] = std::max(hi[k], q);
        }
        return true;
    };
    for (const PlannedObject& o : plan.objects) {
        const glm::dmat4 absModel = elementwiseAbs(o.modelFromEye);
        // A small mesh by its vertices (as the GPU gets them: float, relative to the origin), whose
        // hull is tighter than its box's (a sphere's covers two thirds of the area); a large one,
        // where that would cost more than it saves, by its box's corners.
        const std::vector<float>& positions = o.mesh->positions;
        const size_t vertices = positions.size() / 3;
        if (vertices <= maxVerticesProjected && vertices <= vertexBudget) {
            vertexBudget -= vertices;
            for (size_t v = 0; v + 2 < positions.size(); v += 3)
                if (!widen(o.modelFromEye, absModel, glm::dvec4(positions[v], positions[v + 1], positions[v + 2], 1.0))) return whole;
            continue;
        }
        for (int corner = 0; corner < 8; ++corner) {
            glm::dvec4 p{corner & 1 ? o.mesh->boundsMax[0] : o.mesh->boundsMin[0], corner & 2 ? o.mesh->boundsMax[1] : o.mesh->boundsMin[1],
                         corner & 4 ? o.mesh->boundsMax[2] : o.mesh->boundsMin[2], 1.0};
            if (!widen(o.modelFromEye, absModel, p)) return whole;
        }
    }
    auto toPixels = [](double lowNdc, double highNdc, int size, int& from, int& to) {
        double a = std::floor((lowNdc + 1) * 0.5 * size) - 2, b = std::ceil((highNdc + 1) * 0.5 * size) + 2;
        from = int(std::clamp(a, 0.0, double(size)));
        to = int(std::clamp(b, 0.0, double(size)));
    };
    PixelRect r;
    toPixels(lo[0], hi[0], width, r.x0, r.x1);
    toPixels(lo[1], hi[1], height, r.y0, r.y1);
    if (r.empty()) return {};
    return r;
}

} // namespace

FramePlan planFrame(const Scene& scene, const MeshCache& meshes) {
    return planFrame(scene, meshes, scene.views.empty() ? scene.camera : scene.views.front().camera);
}

FramePlan planFrame(const Scene& scene, const MeshCache& meshes, const Camera& camera) {
    FramePlan plan;
    plan.orthographic = camera.type == CameraType::Orthographic;
    plan.eye = vec(camera.eye);
    plan.viewDirection = glm::normalize(vec(camera.target) - plan.eye);
    plan.viewRotation = glm::lookAt(glm::dvec3(0.0), plan.viewDirection, vec(camera.up));
    glm::dmat4 viewToWorld = glm::inverse(plan.viewRotation); // view → eye-relative world

    size_t placements = 0;
    for (const Object& object : scene.objects) placements += object.visible ? object.instanceCount() : 0;
    plan.objects.reserve(placements);
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& object = scene.objects[i];
        if (!object.visible) continue;
        const MeshData* mesh = meshes.at(object.mesh).get();
        const glm::dmat4 origin = glm::translate(glm::dmat4(1.0), glm::dvec3(mesh->origin[0], mesh->origin[1], mesh->origin[2]));
        const size_t first = plan.objects.size(), count = object.instanceCount();
        plan.instanced |= count > 1;
        const bool blend = scene.materialOf(object).alphaMode == AlphaMode::Blend;
        for (size_t instance = 0; instance < count; ++instance) {
            // An opaque or mask instance placed as the one before it draws the same fragments at
            // the same depths, which LESS rejects: it changes no pixel, and casts no other shadow.
            // (A blend layer composites again: kept.)
            if (instance > 0 && !blend && object.instances[instance] == object.instances[instance - 1]) continue;
            PlannedObject o;
            o.index = i;
            o.instance = instance;
            o.first = first;
            o.mesh = mesh;
            // The mesh's positions are relative to its origin: fold that offset in here, in double.
            o.model = toGlm(object.transformOf(instance)) * origin;
            // T(−eye)·model, with the translation subtracted directly so large offsets cancel in double.
            o.modelFromEye = o.model;
            o.modelFromEye[3] = glm::dvec4(glm::dvec3(o.model[3]) - plan.eye, 1.0);
            o.normalMatrix = normalMatrixOf(glm::dmat3(o.model));
            // The normal matrix is the inverse transpose times a positive factor: its determinant has
            // the model's sign, without the model's determinant underflowing.
            o.mirrored = glm::determinant(o.normalMatrix) < 0;
            plan.objects.push_back(o);
        }
    }

    for (const Light& light : scene.lights) {
        if (!light.enabled) continue;
        if (light.type == LightType::Ambient) {
            plan.ambientLight += vec(light.color);
            continue;
        }
        PlannedLight l{};
        l.type = light.type;
        l.color = vec(light.color);
        l.ambient = vec(light.ambient);
        l.attenuation = vec(light.attenuation);
        l.cosCutoff = light.type == LightType::Spot ? std::cos(light.cutoff * M_PI / 180.0) : -2.0;
        l.exponent = light.type == LightType::Spot ? light.exponent : 0.0;
        l.shadows = light.shadows;
        glm::dvec3 position = vec(light.position), direction = vec(light.direction);
        if (light.viewSpace) {
            l.position = glm::dvec3(viewToWorld * glm::dvec4(position, 1.0));
            l.direction = glm::normalize(glm::dvec3(viewToWorld * glm::dvec4(direction, 0.0)));
        } else {
            l.position = position - plan.eye;
            l.direction = direction;
        }
        plan.lights.push_back(l);
    }

    double aspect = double(scene.output.width) / scene.output.height;
    double near = 0, far = 0;
    bool haveAuto = autoDepthRange(camera, plan, near, far);
    if (camera.near) near = *camera.near;
    if (camera.far) far = *camera.far;
    if ((!camera.near || !camera.far) && !haveAuto) plan.drawNothing = true;
    if (!(near < far) || (camera.type == CameraType::Perspective && !(near > 0))) plan.drawNothing = true;
    if (plan.objects.empty()) plan.drawNothing = true;
    plan.near = near;
    plan.far = far;
    for (PlannedObject& o : plan.objects) o.autoCull = !plan.drawNothing && mayCullBackFaces(scene, scene.objects[o.index], o, plan);
    plan.plainDirections = plainDirectionsFor(plan, camera.type == CameraType::Perspective);
    if (camera.type == CameraType::Perspective) {
        plan.projection = glm::perspective(glm::radians(camera.fovY), aspect, near, far);
        // Reversed depth, [0, 1] from far to near: with a float depth buffer the precision is then
        // nearly uniform in view depth, so near/far ratios of 10¹⁰ still resolve (GL 4.5 §13.6, glClipControl).
        plan.projection[2][2] = near / (far - near);
        plan.projection[3][2] = near * far / (far - near);
    } else {
        double h = camera.height / 2, w = h * aspect;
        plan.projection = glm::ortho(-w, w, -h, h, near, far);
        plan.projection[2][2] = 1 / (far - near); // reversed [0, 1] depth, as above
        plan.projection[3][2] = far / (far - near);
    }
    plan.drawn = drawnPixels(plan, scene.output.width, scene.output.height, scene.output.samples);
    return plan;
}

} // namespace trompe
