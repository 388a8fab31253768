// Which vertices a GPU mesh holds (MeshUpload.h's interleave): indexed or de-indexed with face
// attributes, and which uvs. GL-free. Typed, so that it keys the frame's and the cache's GPU meshes
// by exactly what changes the vertices (the uvs computed per corner depend on the mapping's type,
// axis and centre; its scale and offset are uniforms).
#pragma once

#include "protocol/Scene.h"

#include <charconv>
#include <compare>
#include <string>

namespace trompe::gl {

enum class UvSource {
    None,    // (0, 0) in every vertex: untextured, or mapped per fragment
    Given,   // the mesh's own uvs
    Corners, // the mapping at each triangle corner, computed on the CPU (evaluate: "vertex")
};

struct VertexLayout {
    bool faceAttributes = false; // de-indexed, with each triangle's face normal and centroid
    UvSource uvs = UvSource::None;
    // UvSource::Corners only (left at their defaults otherwise): the mapping the corners' uvs come from.
    UvMappingType mapping = UvMappingType::Given;
    Axis axis = Axis::Y;
    MappingCenter center = MappingCenter::Bbox;
    Vec3 centerPoint{0, 0, 0};

    auto operator<=>(const VertexLayout&) const = default; // NOLINT(modernize-use-nullptr): clang-tidy 14 reads the 0 of the defaulted <=> as a null pointer

    // The mapping as mapUv reads it (UvMapping.h), before scale and offset.
    UvMapping cornerMapping() const {
        UvMapping m;
        m.type = mapping, m.axis = axis, m.center = center, m.centerPoint = centerPoint;
        m.perVertex = true;
        return m;
    }
    // The layout as text for RenderCache's keys: every field, the centre point exactly (shortest
    // round-trip digits), so that two layouts share a key only when they are equal.
    std::string cacheKey() const {
        std::string key = faceAttributes ? "face" : "indexed";
        if (uvs == UvSource::Given) key += " given";
        if (uvs != UvSource::Corners) return key;
        key += " corners " + std::to_string(int(mapping)) + " " + std::to_string(int(axis)) + " " + std::to_string(int(center));
        for (double c : centerPoint) {
            char digits[32];
            key += ' ';
            key.append(digits, std::to_chars(digits, digits + sizeof digits, c).ptr);
        }
        return key;
    }
};

} // namespace trompe::gl
